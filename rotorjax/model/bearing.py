"""Linear bearings: 12 coefficients (stiffness, damping, mass), constant or tabulated against speed.

A bearing acts on the translations (x, y) of a node, towards ground, towards a second node (an
inter-shaft bearing), or through a support (pedestal) with its own mass, stiffness and damping
(Hassan 2000 section 3.4 and case 6: coefficients tabulated at 2400, 6000 and 9600 rpm).  The force on
the journal is ``f = -K d - C d' - M d''`` with ``d`` the journal displacement relative to the other
side (ground, ``node2`` or the support).

Inside a :class:`~rotorjax.Rotor` the bearings are one :class:`BearingParams`: every coefficient is a
named ``(n_bearings, n_table)`` array, tables padded to the longest one (``n_table`` static, with the
true length of each bearing's table kept in ``BearingParams.count``), evaluated for all bearings by one
``vmap``-ped kernel (:func:`bearing_blocks`).  Supports are one :class:`SupportParams`.
"""
from __future__ import annotations

import warnings
from typing import Sequence

import numpy as np
import jax
import jax.numpy as jnp

from .._pytree import Leaf, PyTree, pytree_dataclass, static_field
from .._validate import check, finite, host_f64, integer, nonnegative, positive, real

__all__ = ["Bearing", "Support", "BearingParams", "SupportParams", "bearing_coefficients", "bearing_blocks",
           "stack_bearings", "stack_supports", "COEFFICIENTS", "INTERPOLATIONS"]

#: coefficient names in kernel order
COEFFICIENTS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy", "mxx", "mxy", "myx", "myy")
#: interpolation rules of tabulated coefficients
INTERPOLATIONS = ("linear", "pchip")


@pytree_dataclass
class Support(PyTree):
    """A pedestal between a bearing and ground: mass, stiffness and damping per direction.

    Parameters
    ----------
    m : float
        Pedestal mass [kg] (both directions).
    kxx, kyy : float
        Pedestal stiffness to ground [N/m]; ``kyy`` defaults to ``kxx``.
    cxx, cyy : float
        Pedestal damping to ground [N s/m]; ``cyy`` defaults to ``cxx``.
    """

    m: Leaf
    kxx: Leaf
    kyy: Leaf = None
    cxx: Leaf = 0.0
    cyy: Leaf = None

    def __post_init__(self):
        set_ = lambda f, v: object.__setattr__(self, f, v)  # noqa: E731
        set_("m", positive("Support.m", self.m))
        set_("kxx", positive("Support.kxx", self.kxx))
        set_("cxx", nonnegative("Support.cxx", self.cxx))
        set_("kyy", self.kxx if self.kyy is None else positive("Support.kyy", self.kyy))
        set_("cyy", self.cxx if self.cyy is None else nonnegative("Support.cyy", self.cyy))


@pytree_dataclass
class Bearing(PyTree):
    """A linear bearing with 12 stiffness, damping and mass coefficients.

    The force on the journal is ``f = -K d - C d' - M d''`` with ``d`` the journal displacement
    relative to ground, to ``node2`` or to the support.

    Parameters
    ----------
    node : int
        Node of the journal.
    kxx, kxy, kyx, kyy : float or array
        Stiffness coefficients [N/m]; ``kyy`` defaults to ``kxx``. Any sign (a magnetic bearing
        can have negative direct stiffness).
    cxx, cxy, cyx, cyy : float or array
        Damping coefficients [N s/m]; ``cyy`` defaults to ``cxx``. The direct ones (``cxx``,
        ``cyy``) must be non-negative (a negative direct damping is an energy source, refused as in
        :class:`Support`); the cross-coupled ones may have either sign (fluid-film bearings do).
    speeds : array, optional
        Speeds [rad/s] (strictly increasing) at which array-valued coefficients are tabulated;
        outside them coefficients are held at the end values.
    node2 : int, optional
        Second node, on another shaft (inter-shaft bearing; ``Rotor`` refuses two nodes of one
        shaft); omitted: the bearing acts to ground.
    support : Support, optional
        Pedestal between the bearing and ground (not with ``node2``).
    name : str, optional
    mxx, mxy, myx, myy : float or array, default 0
        Mass (fluid-inertia) coefficients [kg]; ``myy`` defaults to ``mxx``. They add to the mass
        matrix at the bearing's ports like ``K`` does to the stiffness matrix. Tabulated mass
        coefficients make the mass matrix speed-dependent: :func:`rotorjax.assemble` and the
        analyses built on it (modal, Campbell, critical speeds) handle them; the analyses that
        factor a speed-independent mass matrix once (forced response, transients, linear models)
        refuse them with a ``ValueError``.
    interpolation : {'linear', 'pchip'}, default 'linear'
        Interpolation of tabulated coefficients between ``speeds``: piecewise linear, or the
        monotone piecewise-cubic Hermite interpolant of Fritsch & Carlson (1980) with the end
        and interior slopes of ``scipy.interpolate.PchipInterpolator``.

    Notes
    -----
    Every number may be a traced value (``jit``, ``grad``, ``vmap``); ``node``, ``node2``,
    ``name``, ``interpolation`` and the table length are static. Value checks on traced numbers
    run at run time (:mod:`rotorjax._validate`).
    """

    node: int = static_field()
    kxx: Leaf = None
    kxy: Leaf = 0.0
    kyx: Leaf = 0.0
    kyy: Leaf = None
    cxx: Leaf = 0.0
    cxy: Leaf = 0.0
    cyx: Leaf = 0.0
    cyy: Leaf = None
    speeds: Leaf = None
    node2: int = static_field(default=None)
    support: Support | None = None
    name: str = static_field(default="")
    mxx: Leaf = 0.0
    mxy: Leaf = 0.0
    myx: Leaf = 0.0
    myy: Leaf = None
    interpolation: str = static_field(default="linear")

    def __post_init__(self):
        set_ = lambda f, v: object.__setattr__(self, f, v)  # noqa: E731
        set_("node", integer("Bearing.node", self.node))
        set_("node2", integer("Bearing.node2", self.node2, optional=True))
        if self.node2 is not None and self.node2 == self.node:
            raise ValueError(f"Bearing.node2: must differ from node ({self.node}), got {self.node2!r}")
        if self.node2 is not None and self.support is not None:
            raise ValueError("Bearing.support: an inter-shaft bearing (node2 given) cannot have a support")
        if self.support is not None and not isinstance(self.support, Support):
            raise ValueError(f"Bearing.support: expected a Support, got {self.support!r}")
        if self.interpolation not in INTERPOLATIONS:
            raise ValueError(f"Bearing.interpolation: must be one of {INTERPOLATIONS}, got {self.interpolation!r}")
        if not isinstance(self.name, str):
            raise ValueError(f"Bearing.name: must be a string, got {self.name!r}")
        for a, b in (("kyy", "kxx"), ("cyy", "cxx"), ("myy", "mxx")):
            if getattr(self, a) is None:
                set_(a, getattr(self, b))
        n = None
        if self.speeds is not None:
            sp = finite("Bearing.speeds", real("Bearing.speeds", self.speeds, ndim=1))
            if sp.shape[0] < 1:
                raise ValueError(f"Bearing.speeds: must be a non-empty 1-D array, got {self.speeds!r}")
            check("Bearing.speeds", sp, lambda xp, s: s >= 0, "must be non-negative")
            check("Bearing.speeds", sp, lambda xp, s: s[1:] > s[:-1], "must be strictly increasing")
            set_("speeds", sp)
            n = sp.shape[0]
        for f in COEFFICIENTS:
            v = finite(f"Bearing.{f}", real(f"Bearing.{f}", getattr(self, f), ndim=(0, 1)))
            if v.ndim == 1:
                if n is None:
                    raise ValueError(f"Bearing.{f}: a table of {v.shape[0]} values needs Bearing.speeds")
                if v.shape[0] != n:
                    raise ValueError(f"Bearing.{f}: table has {v.shape[0]} values but speeds has {n}")
            set_(f, v)
        for f in ("cxx", "cyy"):
            check(f"Bearing.{f}", getattr(self, f), lambda xp, c: c >= 0,
                  "direct damping must be non-negative (negative direct damping is an energy source; "
                  "cross-coupled cxy, cyx may be negative)")

    @property
    def table_length(self):
        """Number of tabulated speeds (1 for constant coefficients)."""
        return 1 if self.speeds is None else int(np.shape(self.speeds)[0])

    def coefficients(self, speed):
        """Stiffness and damping matrices ``(K, C)``, each (2, 2), at ``speed`` [rad/s]."""
        return bearing_coefficients(self, speed)

    def matrices(self, speed):
        """Stiffness, damping and mass matrices ``(K, C, M)``, each (2, 2), at ``speed`` [rad/s]."""
        K, C, M = bearing_blocks(stack_bearings([self]), speed)
        return K[0], C[0], M[0]


@pytree_dataclass
class SupportParams(PyTree):
    """Support (pedestal) parameters stacked over supports, each field shape ``(n_supports,)``."""

    m: Leaf
    kxx: Leaf
    kyy: Leaf
    cxx: Leaf
    cyy: Leaf


@pytree_dataclass
class BearingParams(PyTree):
    """Bearing coefficients stacked over bearings: one typed layout evaluated by one kernel.

    Attributes
    ----------
    kxx ... myy : (n_bearings, n_table) arrays
        The 12 coefficients (:data:`COEFFICIENTS`), tables padded to the common length ``n_table``
        (padding repeats the last value).
    speeds : (n_bearings, n_table) array
        Tabulation speeds [rad/s]; padded with increasing dummy speeds beyond ``count``.
    count : tuple of int (static)
        The true table length of each bearing (1 for constant coefficients).
    interpolation : tuple of str (static)
        ``'linear'`` or ``'pchip'`` per bearing.
    mass_table : tuple of bool (static)
        True for bearings whose mass coefficients are tabulated (a speed-dependent mass matrix).
    """

    kxx: Leaf
    kxy: Leaf
    kyx: Leaf
    kyy: Leaf
    cxx: Leaf
    cxy: Leaf
    cyx: Leaf
    cyy: Leaf
    mxx: Leaf
    mxy: Leaf
    myx: Leaf
    myy: Leaf
    speeds: Leaf
    count: tuple = static_field(default=())
    interpolation: tuple = static_field(default=())
    mass_table: tuple = static_field(default=())

    def __len__(self):
        return len(self.count)

    @property
    def n_table(self):
        """Common (padded) table length."""
        return int(np.shape(self.speeds)[-1]) if len(self.count) else 1

    @property
    def mass_varies(self):
        """True when some bearing has a tabulated (speed-dependent) mass coefficient."""
        return any(self.mass_table)

    def row(self, i):
        """Bearing ``i``'s numbers as a dict (unpadded tables; ``speeds`` None for constant ones)."""
        n = self.count[i]
        const = {f for f in COEFFICIENTS if n == 1 or (f[0] == "m" and not self.mass_table[i])}
        out = {f: (getattr(self, f)[i, 0] if f in const else getattr(self, f)[i, :n]) for f in COEFFICIENTS}
        out["speeds"] = None if n == 1 else self.speeds[i, :n]
        out["interpolation"] = self.interpolation[i]
        return out


def _pad_table(v, n, T, speeds=False):
    """A length-``n`` table (or a scalar when n == 1) padded to length ``T`` (traceable; numpy when concrete)."""
    xp = jnp if isinstance(v, jax.Array) else np         # tracers are jax.Arrays
    v = xp.atleast_1d(xp.asarray(v, dtype=xp.float64))
    if v.shape[0] == 1 and not speeds:       # a constant coefficient (of a constant or a tabulated bearing)
        return xp.broadcast_to(v, (T,))
    if T == n:
        return v
    if speeds:
        step = xp.arange(1, T - n + 1, dtype=xp.float64)
        return xp.concatenate([v, v[-1] + step])
    return xp.concatenate([v, xp.broadcast_to(v[-1:], (T - n,))])


def stack_bearings(bearings: "Sequence[Bearing | dict]", T: int | None = None) -> "BearingParams":
    """Stack :class:`Bearing` s (or rows of :meth:`BearingParams.row`) into one :class:`BearingParams`."""
    rows = [b if isinstance(b, dict) else {**{f: getattr(b, f) for f in COEFFICIENTS}, "speeds": b.speeds,
                                           "interpolation": b.interpolation} for b in bearings]
    counts = tuple(1 if r["speeds"] is None else int(np.shape(r["speeds"])[0]) for r in rows)
    T = max(counts + (1,)) if T is None else T
    if not rows:
        z = jnp.zeros((0, 1))
        return BearingParams(**{f: z for f in COEFFICIENTS}, speeds=z, count=(), interpolation=(), mass_table=())
    cols = {}
    for f in COEFFICIENTS:
        cols[f] = host_f64([_pad_table(r[f], n, T) for r, n in zip(rows, counts)])
    cols["speeds"] = host_f64([_pad_table(0.0 if r["speeds"] is None else r["speeds"], n, T, speeds=True)
                               for r, n in zip(rows, counts)])
    mass_table = tuple(any(np.ndim(r[f]) == 1 for f in ("mxx", "mxy", "myx", "myy")) for r in rows)
    return BearingParams(**cols, count=counts, interpolation=tuple(r.get("interpolation", "linear") for r in rows),
                         mass_table=mass_table)


def concat_bearings(a, b):
    """Concatenate two :class:`BearingParams` (tables re-padded to the longer length)."""
    return stack_bearings([a.row(i) for i in range(len(a))] + [b.row(i) for i in range(len(b))])


def stack_supports(supports):
    """Stack :class:`Support` s into one :class:`SupportParams`."""
    def col(f):
        return host_f64([getattr(s, f) for s in supports])
    return SupportParams(m=col("m"), kxx=col("kxx"), kyy=col("kyy"), cxx=col("cxx"), cyy=col("cyy"))


# ----------------------------------------------------------------------------------------- the kernel
def _edge_slope(h0, h1, m0, m1):
    """End slope of the monotone cubic (the three-point rule of scipy's PchipInterpolator).

    ``d = ((2 h0 + h1) m0 - h0 m1) / (h0 + h1)``, set to 0 when its sign differs from ``m0`` and
    limited to ``3 m0`` when the secants change sign (Fritsch & Carlson 1980, section 4).
    """
    d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    d = jnp.where(jnp.sign(d) != jnp.sign(m0), 0.0, d)
    return jnp.where((jnp.sign(m0) != jnp.sign(m1)) & (jnp.abs(d) > 3.0 * jnp.abs(m0)), 3.0 * m0, d)


def _table_kernel(speed, xs, Y, n, pchip):
    """Values of the tabulated rows ``Y`` (r, T) at ``speed``: linear or PCHIP, held beyond the ends.

    ``xs`` (T,) are the speeds (padded beyond ``n`` with increasing dummies), ``n`` the true table
    length (traced int under vmap) and ``pchip`` a bool. PCHIP slopes: weighted harmonic mean of the
    neighbouring secants where they have one sign, else 0 (Fritsch & Carlson 1980, eq. 3.4 with the
    Brodlie weights used by scipy).
    """
    T = xs.shape[0]
    k = jnp.arange(T)
    xc = jnp.clip(speed, xs[0], xs[n - 1])
    i = jnp.sum((xs <= xc) & (k >= 1) & (k <= n - 2))          # interval index, 0 .. max(n - 2, 0)
    h = xs[1:] - xs[:-1]                                        # (T-1,) > 0 (padding increases)
    m = (Y[:, 1:] - Y[:, :-1]) / h                              # (r, T-1) secants
    hi = h[i]
    t = (xc - xs[i]) / hi
    y0, y1 = Y[:, i], Y[:, i + 1]
    lin = y0 + t * (y1 - y0)
    # PCHIP node slopes
    if T >= 3:
        a, b, ha, hb = m[:, :-1], m[:, 1:], h[:-1], h[1:]
        w1, w2 = 2.0 * hb + ha, hb + 2.0 * ha
        same = jnp.sign(a) * jnp.sign(b) > 0
        sa, sb = jnp.where(same, a, 1.0), jnp.where(same, b, 1.0)
        inner = jnp.where(same, (w1 + w2) / (w1 / sa + w2 / sb), 0.0)        # (r, T-2) at nodes 1..T-2
        j0, j1 = jnp.maximum(n - 2, 0), jnp.maximum(n - 3, 0)
        d_first = _edge_slope(h[0], h[1], m[:, 0], m[:, 1])
        d_last = _edge_slope(h[j0], h[j1], m[:, j0], m[:, j1])
        inner = jnp.concatenate([d_first[:, None], inner, jnp.zeros_like(d_first)[:, None]], axis=1)  # (r, T)
        d = jnp.where(k[None, :] == n - 1, d_last[:, None], inner)
        d = jnp.where(n == 2, m[:, :1], d)                      # two points: the secant (linear)
    else:
        d = jnp.broadcast_to(m[:, :1], Y.shape)
    d0, d1 = d[:, i], d[:, i + 1]
    # cubic Hermite basis on the interval
    h00, h10 = (1 + 2 * t) * (1 - t) ** 2, t * (1 - t) ** 2
    h01, h11 = t**2 * (3 - 2 * t), t**2 * (t - 1)
    cub = h00 * y0 + h10 * hi * d0 + h01 * y1 + h11 * hi * d1
    return jnp.where(pchip, cub, lin)


def pchip_interp(xq, x, y):
    """Monotone cubic (PCHIP) interpolation of the table ``(x, y)`` at ``xq``, held beyond the ends.

    The kernel of tabulated coefficients (:func:`_table_kernel`) on one table; equals
    ``scipy.interpolate.PchipInterpolator`` inside the table (Fritsch & Carlson 1980).
    """
    x = jnp.asarray(x, dtype=float)
    Y = jnp.asarray(y, dtype=float)[None, :]
    f = lambda v: _table_kernel(v, x, Y, x.shape[0], True)[0]
    return jax.vmap(f)(jnp.atleast_1d(jnp.asarray(xq, dtype=float))).reshape(jnp.shape(xq))


def coefficient_values(bp: "BearingParams", speed: float | jax.Array) -> jax.Array:
    """The 12 coefficients of every bearing at ``speed``: array (n_bearings, 12) in :data:`COEFFICIENTS` order."""
    tab = jnp.stack([getattr(bp, f) for f in COEFFICIENTS], axis=-2)          # (nb, 12, T)
    speed = jnp.asarray(speed, dtype=jnp.float64)
    if bp.n_table == 1:
        return tab[..., 0] + 0.0 * speed
    counts = jnp.asarray(np.asarray(bp.count, dtype=np.int32))
    pchip = jnp.asarray(np.asarray([s == "pchip" for s in bp.interpolation], dtype=bool))
    return jax.vmap(_table_kernel, in_axes=(None, 0, 0, 0, 0))(speed, bp.speeds, tab, counts, pchip)


def bearing_blocks(bp: "BearingParams", speed: float | jax.Array) -> tuple[jax.Array, jax.Array, jax.Array]:
    """Stiffness, damping and mass matrices of every bearing at ``speed``: three (n_bearings, 2, 2) arrays."""
    v = coefficient_values(bp, speed)
    nb = v.shape[0]
    K, C, M = (v[:, 4 * j:4 * j + 4].reshape(nb, 2, 2) for j in range(3))
    return K, C, M


def bearing_coefficients(b: "Bearing | BearingParams | dict", speed: float | jax.Array) -> tuple[jax.Array, jax.Array]:
    """``(K, C)`` (2x2 each) of one bearing at ``speed`` (traceable).

    ``b`` is a :class:`Bearing`, a one-bearing :class:`BearingParams` or a row dict of
    :meth:`BearingParams.row`.
    """
    bp = b if isinstance(b, BearingParams) else stack_bearings([b])
    K, C, _ = bearing_blocks(bp, speed)
    return K[0], C[0]


def warn_duplicates(bearings):
    """Warn when two bearings act on the same journal (and the same other side): their coefficients add."""
    seen = {}
    for i, b in enumerate(bearings):
        key = (b.node, b.node2, b.support is None)
        if key in seen:
            warnings.warn(f"Rotor.bearings[{i}]: node {b.node} already has bearing {seen[key]}; the "
                          f"coefficients of both are added", UserWarning, stacklevel=4)
        else:
            seen[key] = i
