"""Unbalance definitions, their nodal force vectors, and API 684 peak analysis.

Convention (the same as ROSS' ``Rotor._unbalance_force``)
-----------------------------------------------------------
An unbalance ``m e`` [kg m] at angle ``phi`` [rad] on a shaft spinning at
``w`` [rad/s] (counter-clockwise seen with ``z`` towards the viewer, i.e. from
``x`` towards ``y``) exerts the rotating centrifugal force

    F(t) = m e w^2 (cos(w t + phi), sin(w t + phi))

on the shaft (Hassan 2000 eq. 3.60 and 3.64: ``F = Q_c cos(w t) + Q_s sin(w t)``).
With the complex convention ``f(t) = Re(F e^{i w t})`` used throughout
:mod:`rotorjax.analysis.linear.forced` this is

    Fx = m e w^2 e^{i phi},    Fy = -i m e w^2 e^{i phi}.

A shaft with a negative speed ratio ``r`` (counter-rotation) turns the other
way, ``F(t) = m e (r W)^2 (cos(-|r| W t + phi), sin(-|r| W t + phi))``, which
in the same convention (frequency ``|r| W``) is ``Fx = m e w^2 e^{-i phi}``,
``Fy = +i m e w^2 e^{-i phi}``.  Steady state at constant speed is assumed: the
tangential force of an angular acceleration (``m e W'``) is not included.

A distributed unbalance over a shaft element follows Hassan 2000 eq. 3.57-3.59:
the mass-centre eccentricity varies linearly along the element,
``e(s) = e_L (1 - s/L) + e_R s/L`` in each of the two transverse directions,
which in complex form is ``c(s) = e_L e^{i phi_L} (1 - s/L) + e_R e^{i phi_R} s/L``.
The consistent nodal force is the virtual-work integral of eq. 3.57,
``Q = w^2 int_0^L N_t(s)^T mu c(s) ds`` with ``N_t`` the element's (Nelson
Timoshenko) translational shape functions and ``mu`` its mass per unit length,
evaluated by Gauss quadrature exactly like the element mass matrix
(:mod:`rotorjax.model.shaft`); it reproduces the closed form of Hassan 2000
Appendix A.2 (checked in ``tests/test_forced.py``).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import jax
import jax.numpy as jnp

from ..._pytree import pytree_dataclass
from ..._validate import finite, integer, is_traced, nonnegative
from ...model.shaft import GAUSS_WEIGHTS as _GW
from ...model.shaft import GAUSS_POINTS as _GXI
from ...model.shaft import shape_functions, shear_coefficient

__all__ = ["Unbalance", "unbalance_load", "Peak", "peaks", "api684_required_margin"]

# Placement of one bending plane's 4 translational shape functions into the 8 element DOFs
# (x0, y0, alpha0, beta0, x1, y1, alpha1, beta1), the convention of rotorjax.model.shaft:
# plane x-z uses (x0, beta0, x1, beta1), plane y-z uses (y0, -alpha0, y1, -alpha1).
_PX = np.zeros((4, 8))
_PX[[0, 1, 2, 3], [0, 3, 4, 7]] = 1.0
_PY = np.zeros((4, 8))
_PY[[0, 1, 2, 3], [1, 2, 5, 6]] = [1.0, -1.0, 1.0, -1.0]


def _is_tracer(x):
    return any(isinstance(v, jax.core.Tracer) for v in jax.tree_util.tree_leaves(x))


@pytree_dataclass(static=("node", "element"))
class Unbalance:
    """A mass unbalance at a node or distributed over a shaft element.

    Build point unbalances with ``Unbalance(node=n, amount=me, phase=phi)``
    (or :meth:`at_disk`) and distributed ones with :meth:`distributed`.
    ``amount`` and ``phase`` are traced pytree leaves (``jax.grad`` works with
    respect to them); ``node``/``element`` are static.

    Parameters
    ----------
    node : int, optional
        Node of a point unbalance (``Unbalance(node, me, phase)`` positionally, as
        :class:`rotorjax.analysis.time.transient.Unbalance`).
    amount : float or (2,) array
        Point unbalance: ``m e`` [kg m]. Distributed unbalance: eccentricity of
        the mass centre at the element's left and right ends ``(e_L, e_R)`` [m].
    phase : float or (2,) array
        Angle of the unbalance [rad] from ``x`` towards ``y`` at ``t = 0``
        (distributed: ``(phi_L, phi_R)``).
    element : int, optional
        Index of the shaft element of a distributed unbalance (in the order the
        elements were given to :class:`~rotorjax.Rotor`).

    Notes
    -----
    Force convention: see :mod:`rotorjax.analysis.linear.unbalance`
    (``Fx = m e w^2 e^{i phi}, Fy = -i m e w^2 e^{i phi}``).
    """

    node: int = None
    amount: object = None
    phase: object = 0.0
    element: int = None

    def __post_init__(self):
        if self.amount is None:
            raise ValueError("Unbalance.amount: required (m e in kg m, or the end eccentricities of a "
                             "distributed unbalance)")
        if (self.node is None) == (self.element is None):
            raise ValueError("Unbalance: give exactly one of node= (point unbalance) or element= "
                             "(distributed unbalance)")
        for f in ("node", "element"):
            object.__setattr__(self, f, integer(f"Unbalance.{f}", getattr(self, f), optional=True))
        shape = () if self.node is not None else (2,)
        for f in ("amount", "phase"):
            a = finite(f"Unbalance.{f}", getattr(self, f))
            if self.element is not None and a.ndim == 0:
                a = jnp.stack([a, a]) if is_traced(a) else np.full(2, float(a))
            if a.shape != shape:
                what = "a scalar" if not shape else "a scalar or a pair (left, right)"
                raise ValueError(f"Unbalance.{f}: must be {what}, got shape {a.shape}")
            if f == "amount":
                nonnegative("Unbalance.amount", a)
            object.__setattr__(self, f, jnp.asarray(a))

    @classmethod
    def at_disk(cls, rotor, disk, amount, phase=0.0):
        """Point unbalance at the node of ``rotor``'s disk number ``disk``.

        Parameters
        ----------
        rotor : Rotor
        disk : int
            Index of the disk in the order given to the rotor.
        amount : float
            ``m e`` [kg m].
        phase : float
            [rad].
        """
        nodes = rotor.topology.disk_nodes
        if not isinstance(disk, (int, np.integer)) or not 0 <= disk < len(nodes):
            raise ValueError(f"Unbalance.at_disk: disk {disk!r} does not exist (the rotor has "
                             f"{len(nodes)} disks)")
        return cls(amount=amount, phase=phase, node=int(nodes[disk]))

    @classmethod
    def distributed(cls, element, eccentricity, phase=0.0):
        """Distributed unbalance with a linear eccentricity (Hassan 2000 eq. 3.59).

        Parameters
        ----------
        element : int
            Shaft element index.
        eccentricity : float or (e_L, e_R)
            Mass-centre eccentricity [m] at the left and right element ends (a
            scalar: uniform).
        phase : float or (phi_L, phi_R)
            Angular position [rad] of the eccentricity at the two ends.
        """
        return cls(amount=eccentricity, phase=phase, element=element)

    @property
    def me(self):
        """``amount`` (the name used by :class:`rotorjax.analysis.time.transient.Unbalance`)."""
        return self.amount

    @property
    def kind(self):
        """``'point'`` or ``'distributed'``."""
        return "point" if self.node is not None else "distributed"


def check_unbalances(rotor, unbalances):
    """Validate a sequence of unbalances against a rotor; returns them as a tuple.

    Raises
    ------
    ValueError
        Unknown node or element index, wrong type, or unbalances on shafts with
        different absolute speed ratios (different excitation frequencies).
    """
    if isinstance(unbalances, Unbalance):
        unbalances = (unbalances,)
    unbalances = tuple(unbalances)
    if not unbalances:
        raise ValueError("unbalances: give at least one Unbalance")
    topo = rotor.topology
    n_el = len(topo.element_nodes)
    for i, u in enumerate(unbalances):
        if not isinstance(u, Unbalance):
            raise ValueError(f"unbalances[{i}]: expected an Unbalance, got {type(u).__name__}")
        if u.node is not None and not 0 <= u.node < topo.n_nodes:
            raise ValueError(f"unbalances[{i}]: node {u.node} does not exist (the model has nodes "
                             f"0..{topo.n_nodes - 1})")
        if u.element is not None and not 0 <= u.element < n_el:
            raise ValueError(f"unbalances[{i}]: element {u.element} does not exist (the model has elements "
                             f"0..{n_el - 1})")
    if not _is_tracer(rotor.speed_ratios):
        r = np.abs(np.asarray(rotor.speed_ratios))[[_shaft_of(topo, u) for u in unbalances]]
        if not np.allclose(r, r[0], rtol=1e-12, atol=0.0):
            raise ValueError("unbalances: all unbalances of one response must be on shafts with the same "
                             f"|speed ratio| (one excitation frequency), got {r.tolist()}; run one "
                             "unbalance_response per shaft and add the time histories")
    return unbalances


def _shaft_of(topo, u):
    return topo.node_shaft[u.node] if u.node is not None else topo.element_shaft[u.element]


def _element_load(rotor, e, c):
    """Consistent load ``int N_t^T mu c(s) ds`` (8 element DOFs; x-plane and y-plane parts).

    ``c = (c_L, c_R)`` complex end eccentricities.  Returns ``(qx, qy)``, the
    8-vectors to be multiplied by the x- and y-direction load scales.
    5-point Gauss-Legendre (exact: cubic shape functions times a linear
    eccentricity), as for the mass matrix in :func:`rotorjax.model.shaft.shaft_element_matrices`.
    """
    s = rotor.shaft
    L, do, di, E, G, rho = s.L[e], s.outer_diameter[e], s.inner_diameter[e], s.E[e], s.G[e], s.rho[e]
    nu = E / (2.0 * G) - 1.0
    A = math.pi / 4.0 * (do**2 - di**2)
    I = math.pi / 64.0 * (do**4 - di**4)
    phi = s.shear[e] * 12.0 * E * I / (shear_coefficient(nu, di / do) * G * A * L**2)
    mu = s.inertia[e] * (rho * A + s.added_mass[e])
    xi = jnp.asarray(_GXI)
    Nt = shape_functions(xi, L, phi)[0]                       # (4, n_gauss) translational shape functions
    cs = c[0] * (1.0 - xi) + c[1] * xi                # Hassan 2000 eq. 3.59 (linear distribution)
    wq = jnp.asarray(_GW) * L * mu * cs              # quadrature weights times the load density
    qx = (Nt.T @ _PX).T @ wq                          # Hassan 2000 eq. 3.57-3.58: int N_t^T mu c(s) ds
    qy = (Nt.T @ _PY).T @ wq
    return qx, qy


def unbalance_load(rotor, unbalances):
    """Unbalance force per unit ``w^2`` on the free DOFs, and the excitation frequency ratio.

    Parameters
    ----------
    rotor : Rotor
    unbalances : sequence of Unbalance

    Returns
    -------
    f0 : (n_dof,) complex
        ``F = w^2 f0`` with ``w = ratio * speed`` (convention in the module
        docstring); traceable.
    ratio : scalar
        ``|speed ratio|`` of the shaft carrying the unbalances.
    """
    topo = rotor.topology
    f = jnp.zeros(topo.n_dof_all, dtype=complex)
    ratio = None
    for u in unbalances:
        r = rotor.speed_ratios[_shaft_of(topo, u)]
        sgn = jnp.sign(r)
        ratio = jnp.abs(r) if ratio is None else ratio
        c = u.amount * jnp.exp(1j * sgn * u.phase)       # complex unbalance (conjugated for counter-rotation)
        ky = -1j * sgn                                   # Fy = -i sgn Fx
        if u.node is not None:
            f = f.at[4 * u.node].add(c).at[4 * u.node + 1].add(ky * c)
        else:
            qx, qy = _element_load(rotor, u.element, c)
            dofs = 4 * topo.element_nodes[u.element] + np.arange(8)
            f = f.at[dofs].add(qx + ky * qy)
    return f[np.asarray(topo.free, dtype=int)], ratio


# ------------------------------------------------------------------ API 684 peaks
def api684_required_margin(af, side="below"):
    """Separation margin [%] required for a mode of amplification factor ``af`` (API 617 8th ed. 2.6.2.10,
    the rule API 684 section 2.8 applies).

    ``min(16, 17 (1 - 1 / (AF - 1.5)))`` for a critical speed below the operating range,
    ``min(26, 10 + 17 (1 - 1 / (AF - 1.5)))`` above it, 0 for ``AF < 2.5`` (critically damped modes).
    An undamped mode (``AF = inf``) takes the limits, 16 % and 26 %; None when ``af`` is unknown.
    """
    if side not in ("below", "above"):
        raise ValueError(f"api684_required_margin.side: 'below' or 'above', got {side!r}")
    if af is None or math.isnan(af):
        return None
    if af < 2.5:
        return 0.0
    base = 17.0 * (1.0 - 1.0 / (af - 1.5))
    return min(16.0, base) if side == "below" else min(26.0, 10.0 + base)


@dataclasses.dataclass(frozen=True)
class Peak:
    """One response peak of a Bode curve, in the API 684 manner (speeds in rad/s).

    Attributes
    ----------
    speed : float
        Peak speed ``N_c`` (refined between grid points, see :func:`peaks`).
    amplitude : float
        Peak amplitude (same units as the response).
    n1, n2 : float or None
        Half-power speeds where the amplitude is ``peak / sqrt(2)`` below and above
        the peak (None when the curve leaves the grid first).
    af : float or None
        Amplification factor ``N_c / (N_2 - N_1)`` (half-power method).
    margin : float or None
        Separation margin [%] from the operating range ``(lo, hi)``:
        ``100 (lo - N_c) / lo`` below it, ``100 (N_c - hi) / hi`` above it,
        negative (distance into the range) inside it.
    required : float or None
        API 684 required margin [%] for ``af`` (:func:`api684_required_margin`).
    index : int
        Grid index of the maximum.
    singular : bool
        True for a resonance that falls on a grid point where the response is singular
        (an undamped mode driven exactly at its natural frequency): ``amplitude`` and ``af``
        are ``inf``, ``speed`` is that grid speed (the middle one of a run of singular points).
    """

    speed: float
    amplitude: float
    n1: float
    n2: float
    af: float
    margin: float
    required: float
    index: int
    singular: bool = False

    @property
    def ok(self):
        """True when the margin meets the API 684 requirement (None when either is unknown)."""
        if self.margin is None or self.required is None:
            return None
        return self.margin >= self.required


def _local_poly(x, g, lo, hi, center):
    """Polynomial through ``g[lo:hi]`` (degree = points - 1, at most 4) in the scaled variable ``x - x_c``."""
    xs = x[lo:hi] - x[center]
    h = max(float(np.max(np.abs(xs))), 1e-300)
    c = np.polyfit(xs / h, g[lo:hi], len(xs) - 1)
    return c, h


def _crossing(x, y, level, i, step):
    """First crossing of ``y = level`` walking from the peak ``i`` by ``step`` (-1 or +1).

    Interpolates ``1/y^2`` (smooth and nearly quadratic through a resonance) with a cubic
    through the four grid points around the bracketing interval.
    """
    n = len(y)
    j = i
    while 0 <= j + step < n:
        k = j + step
        if not np.isfinite(y[k]):
            return None
        if y[k] <= level:
            a, b = min(j, k), max(j, k)
            lo, hi = max(0, a - 1), min(n, b + 2)
            g = 1.0 / np.asarray(y, dtype=float) ** 2
            if not np.all(np.isfinite(g[lo:hi])):
                lo, hi = a, b + 1
            c, h = _local_poly(x, g, lo, hi, a)
            c = c.copy()
            c[-1] -= 1.0 / level**2
            t = [float(r.real) * h for r in np.roots(c) if abs(r.imag) < 1e-9 and
                 -1e-9 <= r.real * h <= x[b] - x[a] + 1e-9 * h]
            if t:
                return float(x[a] + min(t, key=lambda v: abs(v - (x[b] - x[a]) / 2)))
            ga, gb = g[a], g[b]
            return float(x[a] + (1.0 / level**2 - ga) / (gb - ga) * (x[b] - x[a]))
        j = k
    return None


def _components(result, node, dof):
    """Complex series whose moduli make up the amplitude measure ``dof``, and how they combine."""
    if isinstance(dof, str) and dof in ("major", "minor", "forward", "backward"):
        X, Y = result.dof(node, "x"), result.dof(node, "y")
        zs = [0.5 * (X + 1j * Y), 0.5 * (X - 1j * Y)]         # forward and backward circles
        comb = {"major": lambda f, b: f + b, "minor": lambda f, b: np.abs(f - b),
                "forward": lambda f, b: f, "backward": lambda f, b: b}[dof]
        return zs, lambda mods: comb(mods[0], mods[1])
    return [result.dof(node, dof)], lambda mods: mods[0]


def _pole_model(x, z, i):
    """One-pole model ``z ~ a + b / (x - p)`` through the complex samples at ``i - 1, i, i + 1``.

    Near an isolated mode the response is a pole term plus a slowly varying rest, so
    the model locates a peak that the grid does not resolve (bandwidth below the step).
    Solves ``z_k x_k = p z_k + a x_k - c`` (``c = a p - b``) exactly; None if degenerate
    (a component that is zero at the three points, e.g. the backward circle of an
    isotropic rotor, is modelled as zero).
    """
    xs, zs = x[i - 1:i + 2], z[i - 1:i + 2]
    if np.max(np.abs(zs)) <= 1e-13 * max(np.max(np.abs(z[np.isfinite(z)]), initial=0.0), 1e-300):
        return lambda t: np.zeros_like(t, dtype=complex)       # a component that does not move
    A = np.stack([zs, xs.astype(complex), -np.ones(3, complex)], axis=1)
    try:
        p, a, c = np.linalg.solve(A, zs * xs)
    except np.linalg.LinAlgError:
        return None
    b = a * p - c
    if not (np.isfinite(p) and np.isfinite(a) and np.isfinite(b)):
        return None
    return lambda t: a + b / (t - p)


def _model_peak(x, result, node, dof, i, level_of=None):
    """Peak and half-power speeds from one-pole models of each component, on a dense local grid.

    Returns ``(nc, amp, n1, n2)`` with None for a half-power speed outside the model's range
    (``x[i-2] .. x[i+2]``), or None when a model cannot be built or its maximum is not interior.
    """
    zs, comb = _components(result, node, dof)
    models = [_pole_model(x, np.asarray(z, dtype=complex), i) for z in zs]
    if any(m is None for m in models):
        return None
    lo, hi = x[max(0, i - 2)], x[min(len(x) - 1, i + 2)]
    t = np.linspace(lo, hi, 8001)
    with np.errstate(all="ignore"):
        amp = comb([np.abs(m(t)) for m in models])
    k = int(np.nanargmax(amp))
    if not (x[i - 1] < t[k] < x[i + 1]) or not np.all(np.isfinite(amp)):
        return None
    if 0 < k < len(t) - 1:                          # parabola through the dense maximum
        y0, y1, y2 = amp[k - 1:k + 2]
        den = y0 - 2 * y1 + y2
        dk = 0.5 * (y0 - y2) / den if den < 0 else 0.0
        nc = float(t[k] + dk * (t[1] - t[0]))
        top = float(comb([np.abs(m(np.array([nc]))) for m in models])[0])
    else:
        nc, top = float(t[k]), float(amp[k])
    level = top / math.sqrt(2.0)

    def cross(step):
        j = k
        while 0 <= j + step < len(t):
            if amp[j + step] <= level:
                a0, a1 = amp[j], amp[j + step]
                return float(t[j] + (a0 - level) / (a0 - a1) * (t[j + step] - t[j]))
            j += step
        return None

    return nc, top, cross(-1), cross(+1)


def peaks(result, node, dof="major", operating=None, min_relative=1e-3):
    """Peaks of a Bode curve with half-power amplification factor and API 684 separation margin.

    Parameters
    ----------
    result : ForcedResponse
        From :func:`rotorjax.unbalance_response` (or :func:`rotorjax.harmonic_response`,
        then "speed" reads "frequency").
    node : int
    dof : str or float
        ``'x', 'y', 'alpha', 'beta'``, ``'major'``, ``'minor'``, ``'forward'``,
        ``'backward'``, or a probe angle [rad] (see ``ForcedResponse.amplitude``).
    operating : (lo, hi), optional
        Operating speed range [rad/s] for the separation margins.
    min_relative : float
        Ignore local maxima below this fraction of the largest amplitude.

    Returns
    -------
    list of Peak
        In increasing speed. Amplification factor by the half-power method
        ``AF = N_c / (N_2 - N_1)`` (API 684, half-power bandwidth method).

    Notes
    -----
    Refinement between grid points: each complex component of the amplitude
    (the DOF or probe; for orbit measures the forward and backward circles
    ``(X +- iY)/2``) is fitted at the grid maximum and its two neighbours by
    a one-pole model ``a + b / (W - p)``, exact for a single mode apart from
    the slowly varying rest; the peak and, when they fall within two grid
    steps, the half-power speeds are read from the model on a dense local
    grid. Half-power speeds further out (a well resolved peak) come from a
    cubic interpolation of ``1/A^2`` between grid points. The peak is thus
    located far below the grid step even for very sharp resonances; the
    amplification factor is reliable when the one-pole picture holds (no
    second mode within the half-power band).
    """
    x = np.asarray(result.x_axis, dtype=float)
    a = np.asarray(result.amplitude(node, dof), dtype=float)
    if operating is not None:
        lo, hi = (float(v) for v in operating)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo <= hi):
            raise ValueError(f"peaks.operating: need 0 <= lo <= hi, got {operating!r}")
    fin = np.isfinite(a)
    sing = np.asarray(result.singular, dtype=bool) if hasattr(result, "singular") else ~fin
    out = []
    # a resonance exactly on a grid point is singular there: report it, flagged, never drop it
    run = []
    for i in list(np.flatnonzero(sing)) + [None]:
        if run and (i is None or i != run[-1] + 1):
            k = run[len(run) // 2]
            margin, req = _separation(float(x[k]), math.inf, operating)
            out.append(Peak(speed=float(x[k]), amplitude=math.inf, n1=None, n2=None, af=math.inf, margin=margin,
                            required=req, index=int(k), singular=True))
            run = []
        if i is not None:
            run.append(int(i))
    if not np.any(fin):
        return out
    top = float(np.max(a[fin]))
    for i in range(1, len(a) - 1):
        if not (fin[i - 1] and fin[i] and fin[i + 1]):
            continue
        if not (a[i] > a[i - 1] and a[i] >= a[i + 1]) or a[i] < min_relative * top:
            continue
        fit = _model_peak(x, result, node, dof, i)
        if fit is None:
            nc, amp, n1, n2 = float(x[i]), float(a[i]), None, None
        else:
            nc, amp, n1, n2 = fit
            amp = max(amp, float(a[i]))
        level = amp / math.sqrt(2.0)
        with np.errstate(divide="ignore"):
            n1 = n1 if n1 is not None else _crossing(x, a, level, i, -1)
            n2 = n2 if n2 is not None else _crossing(x, a, level, i, +1)
        af = float(nc / (n2 - n1)) if n1 is not None and n2 is not None and n2 > n1 else None
        margin, req = _separation(nc, af, operating)
        out.append(Peak(speed=float(nc), amplitude=float(amp), n1=n1, n2=n2, af=af, margin=margin,
                        required=req, index=i))
    return sorted(out, key=lambda p: p.speed)


def _separation(nc, af, operating):
    """Separation margin [%] of a peak at ``nc`` from the operating range and the API 684 requirement."""
    if operating is None:
        return None, None
    lo, hi = (float(v) for v in operating)
    if nc < lo:
        margin = 100.0 * (lo - nc) / lo
    elif nc > hi:
        margin = 100.0 * (nc - hi) / hi
    else:
        margin = -100.0 * min((nc - lo) / max(lo, 1e-300), (hi - nc) / max(hi, 1e-300))
    side = "above" if nc > 0.5 * (lo + hi) else "below"
    return margin, api684_required_margin(af, side)
