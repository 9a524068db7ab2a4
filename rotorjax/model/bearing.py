"""Linear bearings: 8 coefficients, constant or tabulated against speed.

A bearing acts on the translations (x, y) of a node, towards ground, towards a
second node (an inter-shaft bearing), or through a support (pedestal) with its
own mass, stiffness and damping (thesis 000 section 3.4 and case 6: coefficients
tabulated at 2400, 6000 and 9600 rpm).
"""
from __future__ import annotations

import numpy as np
import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .._validate import finite, nonnegative, positive

__all__ = ["Bearing", "Support", "bearing_coefficients", "pchip_interp"]

_NAMES = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


@pytree_dataclass(static=())
class Support:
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

    m: object
    kxx: object
    kyy: object = None
    cxx: object = 0.0
    cyy: object = None

    def __post_init__(self):
        positive("Support.m", self.m)
        positive("Support.kxx", self.kxx)
        object.__setattr__(self, "kyy", self.kxx if self.kyy is None else self.kyy)
        object.__setattr__(self, "cyy", self.cxx if self.cyy is None else self.cyy)
        positive("Support.kyy", self.kyy)
        nonnegative("Support.cxx", self.cxx)
        nonnegative("Support.cyy", self.cyy)


@pytree_dataclass(static=("node", "node2", "name", "interpolation"))
class Bearing:
    """A linear bearing with 8 stiffness and damping coefficients.

    The force on the journal is ``f = -K d - C d'`` with ``d`` the journal
    displacement relative to ground, to ``node2`` or to the support.

    Parameters
    ----------
    node : int
        Node of the journal.
    kxx, kxy, kyx, kyy : float or array
        Stiffness coefficients [N/m]; ``kyy`` defaults to ``kxx``.
    cxx, cxy, cyx, cyy : float or array
        Damping coefficients [N s/m]; ``cyy`` defaults to ``cxx``.
    speeds : array, optional
        Speeds [rad/s] (strictly increasing) at which array-valued coefficients
        are tabulated; between them coefficients are interpolated (see
        ``interpolation``), outside they are held at the end values.
    node2 : int, optional
        Second node, on another shaft (inter-shaft bearing; ``Rotor.build``
        refuses two nodes of one shaft); omitted: the bearing acts to ground.
    support : Support, optional
        Pedestal between the bearing and ground (not with ``node2``).
    name : str, optional
    mxx, mxy, myx, myy : float, default 0
        Mass coefficients [kg] (the force adds ``-M_b d''``); ``myy`` defaults to ``mxx``.
        Constant (a tabulated column must hold one value).
    interpolation : {'linear', 'pchip'}, default 'linear'
        Interpolation of tabulated coefficients: piecewise linear, or the monotone
        piecewise cubic Hermite interpolant of Fritsch & Carlson (1980) with
        SciPy's ``PchipInterpolator`` end slopes (linear for two points).
    """

    node: int
    kxx: object
    kxy: object = 0.0
    kyx: object = 0.0
    kyy: object = None
    cxx: object = 0.0
    cxy: object = 0.0
    cyx: object = 0.0
    cyy: object = None
    speeds: object = None
    node2: int = None
    support: Support = None
    name: str = ""
    mxx: object = 0.0
    mxy: object = 0.0
    myx: object = 0.0
    myy: object = None
    interpolation: str = "linear"

    def __post_init__(self):
        for f in ("node", "node2"):
            v = getattr(self, f)
            if v is not None and (int(v) != v or v < 0):
                raise ValueError(f"Bearing.{f}: must be a non-negative integer, got {v!r}")
        if self.node2 is not None and self.node2 == self.node:
            raise ValueError(f"Bearing.node2: must differ from node ({self.node}), got {self.node2!r}")
        if self.node2 is not None and self.support is not None:
            raise ValueError("Bearing.support: an inter-shaft bearing (node2 given) cannot have a support")
        if self.kyy is None:
            object.__setattr__(self, "kyy", self.kxx)
        if self.cyy is None:
            object.__setattr__(self, "cyy", self.cxx)
        n = None
        if self.speeds is not None:
            sp = np.asarray(self.speeds, dtype=float)
            if sp.ndim != 1 or sp.size < 1:
                raise ValueError(f"Bearing.speeds: must be a 1-D array, got {self.speeds!r}")
            finite("Bearing.speeds", sp)
            if np.any(sp < 0):
                raise ValueError(f"Bearing.speeds: must be non-negative, got {self.speeds!r}")
            if np.any(np.diff(sp) <= 0):
                raise ValueError(f"Bearing.speeds: must be strictly increasing, got {self.speeds!r}")
            n = sp.size
        for f in _NAMES:
            v = np.asarray(getattr(self, f), dtype=float)
            finite(f"Bearing.{f}", v)
            if v.ndim > 1:
                raise ValueError(f"Bearing.{f}: must be a scalar or a 1-D table, got shape {v.shape}")
            if v.ndim == 1:
                if n is None:
                    raise ValueError(f"Bearing.{f}: a table of {v.size} values needs Bearing.speeds")
                if v.size != n:
                    raise ValueError(f"Bearing.{f}: table has {v.size} values but speeds has {n}")
        if self.myy is None:
            object.__setattr__(self, "myy", self.mxx)
        for f in ("mxx", "mxy", "myx", "myy"):
            v = np.asarray(getattr(self, f), dtype=float)
            finite(f"Bearing.{f}", v)
            if v.ndim > 0 and (v.size == 0 or np.any(v != v.flat[0])):
                raise ValueError(f"Bearing.{f}: speed-dependent mass coefficients are not supported; give one "
                                 f"value, got {getattr(self, f)!r}")
            object.__setattr__(self, f, float(v.flat[0]) if v.ndim else getattr(self, f))
        if self.interpolation not in ("linear", "pchip"):
            raise ValueError(f"Bearing.interpolation: must be 'linear' or 'pchip', got {self.interpolation!r}")
        if self.support is not None and not isinstance(self.support, Support):
            raise ValueError(f"Bearing.support: expected a Support, got {self.support!r}")

    def coefficients(self, speed):
        """Stiffness and damping matrices ``(K, C)``, each (2, 2), at ``speed`` [rad/s]."""
        return bearing_coefficients(self, speed)


def bearing_coefficients(b, speed):
    """Interpolated ``(K, C)`` (2x2 each) at ``speed``; traceable.

    ``b`` is a :class:`Bearing` or the dict of its numbers held by a Rotor.
    Tabulated coefficients are interpolated linearly (or by PCHIP, when the
    bearing says so) and held constant beyond the ends of the table.
    """
    get = b.get if isinstance(b, dict) else lambda f: getattr(b, f)
    pchip = ("pchip" in b) if isinstance(b, dict) else b.interpolation == "pchip"

    def val(v):
        v = jnp.asarray(v, dtype=float)
        if v.ndim == 0:
            return v + 0.0 * speed
        if pchip:
            return pchip_interp(speed, jnp.asarray(get("speeds"), dtype=float), v)
        return jnp.interp(speed, jnp.asarray(get("speeds"), dtype=float), v)

    kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy = (val(get(f)) for f in _NAMES)
    K = jnp.stack([jnp.stack([kxx, kxy]), jnp.stack([kyx, kyy])])
    C = jnp.stack([jnp.stack([cxx, cxy]), jnp.stack([cyx, cyy])])
    return K, C


def _pchip_slopes(x, y):
    """Knot slopes of the monotone cubic Hermite interpolant (Fritsch & Carlson 1980).

    Interior: weighted harmonic mean of the adjacent secant slopes (Fritsch & Butland
    1984 weights ``2 h_k + h_{k-1}``, ``h_k + 2 h_{k-1}``), zero at a local extremum;
    ends: the three-point formula with the shape-preserving limits SciPy's
    ``PchipInterpolator`` applies.  Two points: the secant.
    """
    h = jnp.diff(x)
    m = jnp.diff(y) / h
    if x.shape[0] == 2:
        return jnp.stack([m[0], m[0]])
    w1, w2 = 2 * h[1:] + h[:-1], h[1:] + 2 * h[:-1]
    ok = (m[:-1] * m[1:]) > 0
    a = jnp.where(ok, m[:-1], 1.0)
    b = jnp.where(ok, m[1:], 1.0)
    inner = jnp.where(ok, (w1 + w2) / (w1 / a + w2 / b), 0.0)

    def edge(h0, h1, m0, m1):
        d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
        d = jnp.where(jnp.sign(d) != jnp.sign(m0), 0.0, d)
        return jnp.where((jnp.sign(m0) != jnp.sign(m1)) & (jnp.abs(d) > 3 * jnp.abs(m0)), 3 * m0, d)

    d0 = edge(h[0], h[1], m[0], m[1])
    dn = edge(h[-1], h[-2], m[-1], m[-2])
    return jnp.concatenate([d0[None], inner, dn[None]])


def pchip_interp(xq, x, y):
    """Monotone piecewise cubic Hermite interpolation of ``(x, y)`` at ``xq`` (traceable).

    Matches SciPy's ``PchipInterpolator`` inside ``[x[0], x[-1]]``; outside, the end
    values are held (as ``jnp.interp`` does).  ``x`` strictly increasing.
    """
    x, y = jnp.asarray(x, dtype=float), jnp.asarray(y, dtype=float)
    if x.shape[0] == 1:
        return y[0] + 0.0 * xq
    d = _pchip_slopes(x, y)
    xc = jnp.clip(xq, x[0], x[-1])
    i = jnp.clip(jnp.searchsorted(x, xc, side="right") - 1, 0, x.shape[0] - 2)
    hh = x[i + 1] - x[i]
    t = (xc - x[i]) / hh
    # cubic Hermite basis
    h00, h10 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t
    h01, h11 = -2 * t**3 + 3 * t**2, t**3 - t**2
    return h00 * y[i] + h10 * hh * d[i] + h01 * y[i + 1] + h11 * hh * d[i + 1]
