"""Critical speeds, stability threshold and the undamped critical speed map.

* Critical speeds: crossings of a tracked mode's damped frequency with the
  excitation line ``k * Omega`` (thesis 002 section 3.1; thesis 000 section 5.2.1),
  bracketed on the Campbell grid and refined by safeguarded Newton iteration
  using the exact ``d lambda / d Omega`` from the eigenvalue derivative rule.
* Stability threshold: the first speed where a mode's real part crosses zero
  (thesis 000 section 5.2.1, Table 5.3), refined the same way.
* Undamped critical speed map: synchronous whirl ``omega = Omega`` of the
  undamped rotor satisfies ``(K - Omega^2 (M - i G)) phi = 0`` with ``M - iG``
  Hermitian, one Hermitian eigenproblem per stiffness, vectorised over the
  stiffness grid.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import jax
import jax.numpy as jnp

from .._config import require_x64
from .._pytree import pytree_dataclass
from .._validate import positive
from .linear import linear_model, node_xy_index
from .modal import modal_core, modal_quantities, whirl_of

__all__ = ["CriticalSpeed", "critical_speeds", "ThresholdResult", "stability_threshold",
           "CriticalSpeedMap", "critical_speed_map", "synchronous_critical_speeds"]

_WHIRL = {1: "forward", -1: "backward", 0: "mixed"}
_NEWTON_ITERS = 12
_UNSTABLE_TOL = 1e-9


@dataclasses.dataclass(frozen=True)
class CriticalSpeed:
    """One crossing of a tracked mode with an excitation line ``frequency = harmonic * speed``."""

    harmonic: float
    mode: int
    whirl: int
    speed: float
    frequency: float
    log_dec: float
    damping_ratio: float

    @property
    def whirl_name(self):
        """'forward', 'backward' or 'mixed'."""
        return _WHIRL[int(self.whirl)]


def _refine(lm, lo, hi, s0, ref, a, b, k, n_cand, ix, iy):
    """Safeguarded Newton on ``g = a Re(lambda) + b Im(lambda) - k Omega`` in [lo, hi]."""

    def lam_of(s, ref):
        r = modal_core(lm, s, n_cand, ix, iy)
        from .campbell import mac
        j = jnp.argmax(mac(ref[:, None], jax.lax.stop_gradient(r["shapes"]))[0])
        return r["eigenvalues"][j], (r["shapes"][:, j], r["rigid"][j], r["whirl"][j])

    def g_of(s, ref):
        lam, aux = lam_of(s, ref)
        return a * jnp.real(lam) + b * jnp.imag(lam) - k * s, (lam, aux)

    g_lo = g_of(lo, ref)[0]

    def body(_, c):
        s, lo, hi, g_lo, ref = c
        (g, (lam, (shape, _, _))), (dg, _) = _jvp(g_of, s, ref)
        same = jnp.sign(g) == jnp.sign(g_lo)
        lo2 = jnp.where(same, s, lo)
        hi2 = jnp.where(same, hi, s)
        g_lo2 = jnp.where(same, g, g_lo)
        step = s - g / jnp.where(dg == 0, 1e-300, dg)
        inside = (step > lo2) & (step < hi2)
        s_new = jnp.where(inside, step, 0.5 * (lo2 + hi2))
        return s_new, lo2, hi2, g_lo2, shape

    s, lo, hi, _, ref = jax.lax.fori_loop(0, _NEWTON_ITERS, body, (s0, lo, hi, g_lo, ref))
    lam, (shape, rigid, whirl) = lam_of(s, ref)
    return s, lam, rigid, whirl


def _jvp(g_of, s, ref):
    f = lambda t: g_of(t, ref)
    (g, aux), (dg, _) = jax.jvp(f, (s,), (jnp.ones_like(s),))
    return (g, aux), (dg, None)


def _refine_all(rotor, basis, lo, hi, s0, ref, a, b, k, n_cand, ix, iy):
    lm = linear_model(rotor, basis)
    ix, iy = np.asarray(ix), np.asarray(iy)
    f = jax.vmap(_refine, in_axes=(None, 0, 0, 0, 1, None, None, None, None, None, None))
    return f(lm, lo, hi, s0, ref, a, b, k, n_cand, ix, iy)


_refine_v = jax.jit(_refine_all, static_argnums=(6, 7, 9, 10, 11))
_PAD = 8      # brackets are padded to a multiple of this to limit recompilation


def _brackets(speeds, g):
    """Grid intervals (i, j) where ``g[:, j]`` changes sign (zero at a node counts once)."""
    out = []
    for j in range(g.shape[1]):
        gj = g[:, j]
        for i in range(len(speeds) - 1):
            if gj[i] == 0 or (gj[i] < 0) != (gj[i + 1] < 0) and gj[i + 1] != 0:
                out.append((i, j))
    return out


def _solve_brackets(rotor, res, basis, brackets, a, b, k):
    from .campbell import _Key, _n_candidates
    if not brackets:
        return None
    ix, iy = node_xy_index(rotor)
    m = rotor.n_dof if basis is None else basis.shape[1]
    n_cand = _n_candidates(m, res.wd.shape[1])
    sp = np.asarray(res.speeds)
    g = a * np.real(np.asarray(res.eigenvalues)) + b * np.imag(np.asarray(res.eigenvalues)) - k * sp[:, None]
    i = np.array([p[0] for p in brackets])
    j = np.array([p[1] for p in brackets])
    lo, hi = sp[i], sp[i + 1]
    g0, g1 = g[i, j], g[i + 1, j]
    s0 = np.where(g1 != g0, lo - g0 * (hi - lo) / np.where(g1 != g0, g1 - g0, 1.0), 0.5 * (lo + hi))
    s0 = np.clip(s0, lo, hi)
    ref = np.asarray(res.modes)[i, :, j].T
    nb = len(brackets)
    npad = -nb % _PAD
    pad = lambda x: np.concatenate([x, np.repeat(x[-1:], npad, axis=0)], axis=0)
    s, lam, rigid, whirl = _refine_v(rotor, basis, jnp.asarray(pad(lo)), jnp.asarray(pad(hi)), jnp.asarray(pad(s0)),
                                     jnp.asarray(pad(ref.T).T), float(a), float(b), float(k), n_cand,
                                     _Key(ix), _Key(iy))
    return np.asarray(s)[:nb], np.asarray(lam)[:nb], np.asarray(rigid)[:nb], np.asarray(whirl)[:nb], j


def critical_speeds(rotor, campbell_result, harmonics=(1,), basis=None):
    """Crossings of every tracked mode with the lines ``frequency = k * speed``.

    Parameters
    ----------
    rotor : Rotor
        The rotor the Campbell result was computed for.
    campbell_result : CampbellResult
    harmonics : sequence of float
        Excitation orders ``k > 0`` (1 synchronous, 2, 0.5, ...).
    basis : array, optional
        The reduced basis used for the Campbell result, if any.

    Returns
    -------
    list of CriticalSpeed, sorted by speed.
    """
    out = []
    for k in harmonics:
        positive("critical_speeds.harmonics", k)
        wd = np.asarray(campbell_result.wd)
        sp = np.asarray(campbell_result.speeds)
        br = [p for p in _brackets(sp, wd - k * sp[:, None]) if wd[p[0], p[1]] > 0]
        r = _solve_brackets(rotor, campbell_result, basis, br, 0.0, 1.0, k)
        if r is None:
            continue
        s, lam, rigid, whirl, j = r
        wdv, _, zeta, ld = (np.asarray(x) for x in modal_quantities(jnp.asarray(lam), jnp.asarray(rigid)))
        for n in range(len(s)):
            out.append(CriticalSpeed(harmonic=float(k), mode=int(j[n]), whirl=int(whirl[n]), speed=float(s[n]),
                                     frequency=float(wdv[n]), log_dec=float(ld[n]), damping_ratio=float(zeta[n])))
    return sorted(out, key=lambda c: (c.speed, c.harmonic))


@dataclasses.dataclass(frozen=True)
class ThresholdResult:
    """Onset of instability.

    Attributes
    ----------
    speed : float
        Threshold speed [rad/s] (``inf`` if every tracked mode is stable over the range).
    whirl_frequency : float
        Damped frequency of the destabilised mode at the threshold [rad/s].
    mode : int
        Tracked-mode index (-1 if none).
    whirl : int
        +1 forward, -1 backward, 0 mixed.
    status : str
        'threshold' (found and refined), 'stable' (no crossing in range) or
        'unstable_at_start' (a mode is already unstable at the first speed).
    """

    speed: float
    whirl_frequency: float
    mode: int
    whirl: int
    status: str

    @property
    def whirl_ratio(self):
        """Whirl frequency divided by the threshold speed (about 0.5 for oil whip)."""
        return self.whirl_frequency / self.speed if np.isfinite(self.speed) and self.speed > 0 else np.nan


def stability_threshold(rotor, speeds, n_modes=12, basis=None, campbell_result=None):
    """First speed at which a mode's real part crosses zero, root-found.

    Parameters
    ----------
    rotor : Rotor
    speeds : array
        Speed grid [rad/s] bracketing the search (increasing).
    n_modes : int
        Modes to track.
    basis : array, optional
        Reduced basis.
    campbell_result : CampbellResult, optional
        Reuse a Campbell sweep over ``speeds`` instead of computing one.

    Returns
    -------
    ThresholdResult
    """
    require_x64()
    from .campbell import campbell
    res = campbell_result if campbell_result is not None else campbell(rotor, speeds, n_modes, basis=basis)
    lam = np.asarray(res.eigenvalues)
    # a mode counts as unstable when its damping ratio is below -_UNSTABLE_TOL (round-off of
    # conservative systems gives |zeta| ~ 1e-13): re > 0 <=> Re(lambda)/|lambda| > _UNSTABLE_TOL
    a = np.abs(lam)
    re = np.where(a > 0, np.real(lam) / np.where(a > 0, a, 1.0), 0.0) - _UNSTABLE_TOL
    if np.any(re[0] > 0):
        j = int(np.argmax(re[0]))
        return ThresholdResult(float(res.speeds[0]), float(res.wd[0, j]), j, int(res.whirl[0, j]), "unstable_at_start")
    br = []
    for j in range(re.shape[1]):
        idx = np.nonzero(re[1:, j] > 0)[0]
        if idx.size:
            br.append((int(idx[0]), j))
    if not br:
        return ThresholdResult(float("inf"), float("nan"), -1, 0, "stable")
    first = min(i for i, _ in br)
    br = [p for p in br if p[0] == first]
    s, lam, rigid, whirl, j = _solve_brackets(rotor, res, basis, br, 1.0, 0.0, 0.0)
    n = int(np.argmin(s))
    return ThresholdResult(float(s[n]), float(abs(np.imag(lam[n]))), int(j[n]), int(whirl[n]), "threshold")


def synchronous_critical_speeds(rotor, n_modes=8):
    """Undamped synchronous critical speeds from ``(K - Omega^2 (M - iG)) phi = 0``.

    Valid for a rotor whose stiffness is symmetric (no cross-coupling, no
    circulatory terms) and whose bearings are evaluated at speed 0. Damping is
    ignored. Massless DOFs are allowed.

    Returns
    -------
    speeds : (n_modes,) [rad/s] ascending
    whirl : (n_modes,) int, +1 forward, -1 backward
    """
    from ..model.assembly import assemble
    s = assemble(rotor, 0.0)
    return _sync(s.M, s.G, 0.5 * (s.K + s.K.T), n_modes, *node_xy_index(rotor))


def _sync(M, G, K, n_modes, ix, iy):
    L = jnp.linalg.cholesky(K)
    B = M.astype(complex) - 1j * G
    Li = jax.scipy.linalg.solve_triangular(L, jnp.eye(K.shape[0]), lower=True)
    H = Li @ B @ Li.T
    mu, Y = jnp.linalg.eigh(0.5 * (H + jnp.conj(H.T)))
    mu, Y = mu[::-1], Y[:, ::-1]
    pos = mu > 1e-300
    Om = jnp.where(pos, 1.0 / jnp.sqrt(jnp.where(pos, mu, 1.0)), jnp.inf)
    phi = Li.T @ Y
    whirl, _ = whirl_of(phi, jnp.asarray(ix), jnp.asarray(iy))
    return Om[:n_modes], whirl[:n_modes]


@pytree_dataclass(static=())
class CriticalSpeedMap:
    """Undamped critical speeds against bearing stiffness.

    Attributes
    ----------
    stiffness : (n_k,) bearing stiffness [N/m]
    speeds : (n_k, n_modes) synchronous critical speeds [rad/s]
    whirl : (n_k, n_modes) +1 forward, -1 backward
    """

    stiffness: object
    speeds: object
    whirl: object

    def plot(self, unit="rpm", ax=None):
        """Log-log critical speed map; see :func:`rotorjax.plot.plot_critical_speed_map`."""
        from ..plot import plot_critical_speed_map
        return plot_critical_speed_map(self, unit=unit, ax=ax)


def critical_speed_map(rotor, stiffness, n_modes=4, bearings=None):
    """Undamped critical speed map: critical speeds against bearing stiffness.

    Parameters
    ----------
    rotor : Rotor
    stiffness : (n_k,) array
        Bearing stiffness values [N/m] (applied as ``kxx = kyy = k``, cross
        terms and damping zero) to the chosen bearings.
    n_modes : int
        Critical speeds per stiffness value.
    bearings : sequence of int, optional
        Bearing indices to vary (default all).

    Returns
    -------
    CriticalSpeedMap
    """
    require_x64()
    positive("critical_speed_map.stiffness", np.asarray(stiffness, dtype=float))
    nb = len(rotor.bearings[0])
    bearings = tuple(range(nb)) if bearings is None else tuple(bearings)
    for i in bearings:
        if not 0 <= i < nb:
            raise ValueError(f"critical_speed_map.bearings: bearing {i} does not exist (rotor has {nb})")
    ix, iy = node_xy_index(rotor)
    from .campbell import _Key
    sp, wh = _ucs(rotor, jnp.asarray(stiffness, dtype=float), bearings, int(n_modes), _Key(ix), _Key(iy))
    return CriticalSpeedMap(stiffness=jnp.asarray(stiffness, dtype=float), speeds=sp, whirl=wh)


def _ucs_impl(rotor, ks, bearings, n_modes, ix, iy):
    from ..model.assembly import assemble
    z = jnp.zeros(())

    def one(k):
        r = rotor
        for i in bearings:
            r = r.with_bearing(i, kxx=k, kyy=k, kxy=z, kyx=z, cxx=z, cyy=z, cxy=z, cyx=z, speeds=None)
        s = assemble(r, 0.0)
        return _sync(s.M, s.G, 0.5 * (s.K + s.K.T), n_modes, np.asarray(ix), np.asarray(iy))

    return jax.vmap(one)(ks)


_ucs = jax.jit(_ucs_impl, static_argnums=(2, 3, 4, 5))
