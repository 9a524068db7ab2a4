"""Critical speeds, stability threshold and the undamped critical speed map.

* Critical speeds: crossings of a tracked mode's damped frequency with the
  excitation line ``k * Omega`` (thesis 002 section 3.1; thesis 000 section 5.2.1),
  bracketed on the Campbell grid and refined by safeguarded Newton iteration
  using the exact ``d lambda / d Omega`` from the eigenvalue derivative rule.
  On a multi-shaft rotor an excitation may follow any shaft: ``(k, s)`` is
  ``k`` times shaft ``s``'s speed, the line ``k |r_s| Omega`` (``r_s`` its speed
  ratio), turning with that shaft, i.e. backward relative to the reference
  spin for a counter-rotating shaft (paper 004 section 4, ``lambda = -1.6``).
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

from ..._config import require_x64
from ..._pytree import pytree_dataclass
from ..._results import RESULTS, HasResult, ResultError, check_result
from ..._validate import grid, positive
from .state_space import linear_model, node_xy_index
from .modal import STABILITY_TOL, modal_core, modal_quantities, whirl_of

__all__ = ["CriticalSpeed", "critical_speeds", "excitations", "excitation_label", "ThresholdResult",
           "stability_threshold",
           "CriticalSpeedMap", "critical_speed_map", "synchronous_critical_speeds"]

_WHIRL = {1: "forward", -1: "backward", 0: "mixed"}
_NEWTON_ITERS = 12
_UNSTABLE_TOL = STABILITY_TOL     # one tolerance (rotorjax.analysis.linear.modal.unstable_mask)


@dataclasses.dataclass(frozen=True)
class CriticalSpeed:
    """One crossing of a tracked mode with an excitation line.

    Attributes
    ----------
    harmonic : float
        Excitation order ``k``: ``k`` times the reference speed (``shaft`` None)
        or ``k`` times shaft ``shaft``'s speed.
    mode : int
        Tracked-mode index in the Campbell result.
    whirl : int
        Whirl of the mode at the crossing relative to the positive reference
        spin (the sense of a shaft with a positive speed ratio): +1 forward,
        -1 backward, 0 mixed.
    speed : float
        Reference speed [rad/s] of the crossing.
    frequency : float
        Damped natural frequency [rad/s] there (``order * speed``).
    log_dec, damping_ratio : float
    shaft : int or None
        Shaft whose speed the excitation follows; None: the reference speed itself.
    direction : int
        +1 if the excitation turns with the positive reference spin, -1 against
        it (a harmonic of a counter-rotating shaft).
    order : float, optional
        Slope of the excitation line, ``frequency / speed`` (``k |r_shaft|``;
        default ``harmonic``).
    """

    harmonic: float
    mode: int
    whirl: int
    speed: float
    frequency: float
    log_dec: float
    damping_ratio: float
    shaft: int = None
    direction: int = 1
    order: float = None

    def __post_init__(self):
        if self.order is None:
            object.__setattr__(self, "order", float(self.harmonic))

    @property
    def whirl_name(self):
        """'forward', 'backward' or 'mixed' (relative to the positive reference spin)."""
        return _WHIRL[int(self.whirl)]

    @property
    def shaft_whirl(self):
        """Whirl relative to the spin of the exciting shaft (``whirl * direction``): +1 means
        the mode whirls with the excitation (the crossing an unbalance of that shaft excites)."""
        return int(self.whirl) * int(self.direction)

    @property
    def shaft_whirl_name(self):
        """'forward', 'backward' or 'mixed' relative to the exciting shaft's spin."""
        return _WHIRL[self.shaft_whirl]

    @property
    def label(self):
        """'1X' for the reference speed, '1X shaft 1' for a harmonic of shaft 1."""
        return excitation_label(self.harmonic, self.shaft)


def excitation_label(k, shaft=None, shaft_names=None):
    """Label of an excitation line: ``'2X'``, ``'1X shaft 1'`` or ``'1X outer'`` (with ``shaft_names``)."""
    base = f"{float(k):g}X"
    if shaft is None:
        return base
    name = shaft_names[shaft] if shaft_names is not None else f"shaft {shaft}"
    return f"{base} {name}"


def excitations(harmonics, speed_ratios, where="critical_speeds.harmonics"):
    """Normalise excitation entries to ``(k, shaft, order, direction)``.

    Parameters
    ----------
    harmonics : sequence
        Each entry a number ``k > 0`` (``k`` times the reference speed, turning
        forward) or a pair ``(k, shaft)`` (``k`` times shaft ``shaft``'s speed).
    speed_ratios : sequence of float
        The rotor's speed ratios (one per shaft).
    where : str
        Field name for error messages.

    Returns
    -------
    list of (float, int or None, float, int)
        ``(k, shaft, order, direction)``: the line is ``frequency = order * speed``
        with ``order = k |r_shaft|`` (``k`` for the reference speed) and
        ``direction = sign(r_shaft)`` (+1 for the reference speed).

    Raises
    ------
    ValueError
        For a non-positive order, a malformed entry or a shaft that does not exist.
    """
    ratios = None if speed_ratios is None else np.asarray(speed_ratios, dtype=float).reshape(-1)
    out = []
    for i, h in enumerate(harmonics):
        if isinstance(h, (tuple, list)):
            if len(h) != 2:
                raise ValueError(f"{where}[{i}]: expected a number k or a pair (k, shaft), got {h!r}")
            k, sh = h
            if isinstance(sh, bool) or not isinstance(sh, (int, np.integer)):
                raise ValueError(f"{where}[{i}]: the shaft of (k, shaft) must be an integer, got {sh!r}")
            if ratios is None:
                raise ValueError(f"{where}[{i}]: ({k!r}, {sh}) names a shaft but the speed ratios are unknown")
            if not 0 <= sh < ratios.size:
                raise ValueError(f"{where}[{i}]: shaft {sh} does not exist (the rotor has shafts "
                                 f"0..{ratios.size - 1})")
            positive(f"{where}[{i}]", k)
            r = float(ratios[sh])
            out.append((float(k), int(sh), float(k) * abs(r), 1 if r > 0 else -1))
        else:
            positive(f"{where}[{i}]", h)
            out.append((float(h), None, float(h), 1))
    return out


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


def _check_same_rotor(where, rotor, basis, res):
    """Refuse a Campbell result computed for another rotor or basis (same topology, other numbers)."""
    from .campbell import fingerprint
    fp = getattr(res, "fingerprint", None)
    if fp is None:
        return
    mine = fingerprint(rotor, basis)
    if mine is not None and mine != fp:
        raise ValueError(f"{where}: this Campbell result was computed for another rotor (or another basis) "
                         "than the one passed; recompute it with rotorjax.campbell(rotor, ...)")


def critical_speeds(rotor, campbell_result, harmonics=(1,), basis=None, whirl="any"):
    """Crossings of the tracked modes with the excitation lines ``frequency = order * speed``.

    Parameters
    ----------
    rotor : Rotor
        The rotor the Campbell result was computed for.
    campbell_result : CampbellResult
    harmonics : sequence
        Excitations. A number ``k > 0`` is ``k`` times the reference speed (1
        synchronous, 2, 0.5, ...). A pair ``(k, shaft)`` is ``k`` times the speed
        of shaft ``shaft``: the line ``frequency = k |r| speed`` with ``r`` that
        shaft's speed ratio, turning with the shaft (backward relative to the
        reference spin when ``r < 0``). ``(1, 1)`` is the unbalance of shaft 1.
    basis : array, optional
        The reduced basis used for the Campbell result, if any.
    whirl : {'any', 'excitation'}
        'any' (default): crossings with every tracked mode, forward and backward.
        'excitation': only modes whose whirl at the crossing follows the
        excitation's sense (forward relative to the exciting shaft's spin;
        mixed modes are kept), the crossings an unbalance of that shaft excites
        in an axisymmetric rotor. For a counter-rotating shaft these are the
        modes that whirl backward relative to the reference spin.

    Returns
    -------
    list of CriticalSpeed, sorted by speed.
        ``whirl`` is relative to the positive reference spin; ``shaft_whirl``
        relative to the exciting shaft's spin.
    """
    require_x64()
    if whirl not in ("any", "excitation"):
        raise ValueError(f"critical_speeds.whirl: must be 'any' or 'excitation', got {whirl!r}")
    _check_same_rotor("critical_speeds.campbell_result", rotor, basis, campbell_result)
    out = []
    wd = np.asarray(campbell_result.wd)
    sp = np.asarray(campbell_result.speeds)
    for k, shaft, order, direction in excitations(harmonics, rotor.speed_ratios):
        br = [p for p in _brackets(sp, wd - order * sp[:, None]) if wd[p[0], p[1]] > 0]
        r = _solve_brackets(rotor, campbell_result, basis, br, 0.0, 1.0, order)
        if r is None:
            continue
        s, lam, rigid, wh, j = r
        wdv, _, zeta, ld = (np.asarray(x) for x in modal_quantities(jnp.asarray(lam), jnp.asarray(rigid)))
        for n in range(len(s)):
            if whirl == "excitation" and int(wh[n]) * direction < 0:
                continue
            out.append(CriticalSpeed(harmonic=k, mode=int(j[n]), whirl=int(wh[n]), speed=float(s[n]),
                                     frequency=float(wdv[n]), log_dec=float(ld[n]), damping_ratio=float(zeta[n]),
                                     shaft=shaft, direction=direction, order=order))
    return sorted(out, key=lambda c: (c.speed, c.harmonic, -1 if c.shaft is None else c.shaft))


_THRESHOLD_RESULT = {"threshold": RESULTS.successful, "stable": RESULTS.no_root_in_range,
                     "unstable_at_start": RESULTS.unstable_at_start}


@dataclasses.dataclass(frozen=True)
class ThresholdResult(HasResult):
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
    result : int (property)
        The status as a :data:`rotorjax.RESULTS` code: ``successful``, ``no_root_in_range``
        (stable over the range) or ``unstable_at_start``.
    """

    speed: float
    whirl_frequency: float
    mode: int
    whirl: int
    status: str

    @property
    def result(self):
        """The status as a :data:`rotorjax.RESULTS` code."""
        return np.int32(_THRESHOLD_RESULT[self.status])

    @property
    def whirl_ratio(self):
        """Whirl frequency divided by the threshold speed (about 0.5 for oil whip)."""
        return self.whirl_frequency / self.speed if np.isfinite(self.speed) and self.speed > 0 else np.nan


def stability_threshold(rotor, speeds, n_modes=12, basis=None, campbell_result=None, throw=False):
    """First speed at which a mode's real part crosses zero, root-found.

    Parameters
    ----------
    rotor : Rotor
    speeds : array or None
        Speed grid [rad/s] bracketing the search (increasing); with ``campbell_result`` it must
        equal that result's grid, or be None.
    n_modes : int
        Modes to track.
    basis : array, optional
        Reduced basis.
    campbell_result : CampbellResult, optional
        Reuse a Campbell sweep over ``speeds`` instead of computing one.

    throw : bool
        Raise :class:`rotorjax.ResultError` unless a threshold was found (``stable`` and
        ``unstable_at_start`` are outcomes, so the default ``False`` returns them).

    Returns
    -------
    ThresholdResult
    """
    require_x64()
    from .campbell import campbell
    if campbell_result is None:
        grid("stability_threshold.speeds", speeds)
    else:
        _check_same_rotor("stability_threshold.campbell_result", rotor, basis, campbell_result)
        if speeds is not None:
            given = np.atleast_1d(np.asarray(speeds, dtype=float))
            have = np.asarray(campbell_result.speeds)
            if given.shape != have.shape or not np.array_equal(given, have):
                raise ValueError("stability_threshold.speeds: differ from the speeds of campbell_result "
                                 f"({given.size} speeds {given[:1]}..{given[-1:]} vs {have.size} speeds "
                                 f"{have[:1]}..{have[-1:]}); pass speeds=None to use the result's grid")
    res = campbell_result if campbell_result is not None else campbell(rotor, speeds, n_modes, basis=basis)
    lam = np.asarray(res.eigenvalues)
    # a mode counts as unstable when its damping ratio is below -_UNSTABLE_TOL (round-off of
    # conservative systems gives |zeta| ~ 1e-13): re > 0 <=> Re(lambda)/|lambda| > _UNSTABLE_TOL
    # rigid-body modes (wn == 0) are neutral: their eigenvalues are round-off of zero (free-free rotor)
    a = np.abs(lam)
    re = np.where(a > 0, np.real(lam) / np.where(a > 0, a, 1.0), 0.0) - _UNSTABLE_TOL
    re = np.where(np.asarray(res.wn) > 0, re, -1.0)
    if np.any(re[0] > 0):
        j = int(np.argmax(re[0]))
        return _checked(ThresholdResult(float(res.speeds[0]), float(res.wd[0, j]), j, int(res.whirl[0, j]),
                                        "unstable_at_start"), throw)
    br = []
    for j in range(re.shape[1]):
        idx = np.nonzero(re[1:, j] > 0)[0]
        if idx.size:
            br.append((int(idx[0]), j))
    if not br:
        return _checked(ThresholdResult(float("inf"), float("nan"), -1, 0, "stable"), throw)
    first = min(i for i, _ in br)
    br = [p for p in br if p[0] == first]
    s, lam, rigid, whirl, j = _solve_brackets(rotor, res, basis, br, 1.0, 0.0, 0.0)
    n = int(np.argmin(s))
    return _checked(ThresholdResult(float(s[n]), float(abs(np.imag(lam[n]))), int(j[n]), int(whirl[n]),
                                    "threshold"), throw)


def _checked(res, throw):
    check_result(res.result, "stability_threshold", when=f"status {res.status!r}", throw=throw)
    return res


def synchronous_critical_speeds(rotor, n_modes=8, throw=True):
    """Undamped synchronous critical speeds from ``(K - Omega^2 (M - iG)) phi = 0``.

    Valid for a rotor whose stiffness is symmetric (no cross-coupling, no
    circulatory terms) and whose bearings are evaluated at speed 0. Damping is
    ignored. Massless DOFs are allowed.

    Returns
    -------
    speeds : (n_modes,) [rad/s] ascending
    whirl : (n_modes,) int, +1 forward, -1 backward

    Raises
    ------
    rotorjax.ResultError
        ``singular``: with ``throw=True`` (the default; outside jit) when ``K`` is indefinite (a negative
        stiffness, e.g. magnetic pull stronger than the supports), where no real critical speeds of this form
        exist. A free-free rotor (singular ``K``) is handled: its rigid-body modes are deflated (:func:`_sync`).
    """
    from ...model.assembly import assemble
    require_x64()
    s = assemble(rotor, 0.0)
    K = 0.5 * (s.K + s.K.T)
    if throw and not isinstance(K, jax.core.Tracer):
        ev = np.linalg.eigvalsh(np.asarray(K))
        if not np.all(np.isfinite(ev)) or ev[0] < -_NULL_TOL * max(abs(ev[-1]), 1e-300):
            raise ResultError(
                f"synchronous_critical_speeds: the stiffness matrix at speed 0 is indefinite (smallest eigenvalue "
                f"{ev[0]:.3g}, largest {ev[-1]:.3g}): a negative stiffness (e.g. magnetic pull) exceeds the "
                f"supports, and there are no undamped critical speeds of this form [result code "
                f"{RESULTS.singular}: singular]; throw=False returns the raw numbers.", RESULTS.singular)
    return _sync(s.M, s.G, K, n_modes, *node_xy_index(rotor))


_NULL_TOL = 1e-11     # stiffness eigenvalues below this fraction of the largest are rigid-body (free-free)


def _sync(M, G, K, n_modes, ix, iy):
    """Lowest synchronous critical speeds of ``(K - W^2 B) phi = 0``, ``B = M - i G`` (Hermitian pencil).

    ``mu = 1/W^2`` are the eigenvalues of ``L^-1 B L^-H`` with ``K = L L^H``.  An unsupported (free-free)
    rotor has a singular ``K``: its rigid-body null space ``Z`` (stiffness eigenvalues below ``_NULL_TOL``
    of the largest) is deflated by ``K_p = K + beta B Z Z^H B``.  Every elastic mode satisfies
    ``Z^H B phi = 0`` (premultiply ``K phi = W^2 B phi`` by ``Z^H``), so it is an eigenpair of
    ``(K_p, B)`` unchanged, and ``K_p`` is positive definite; the ``dim Z`` replacement modes lie in
    ``span Z`` and are dropped (``W = inf``), so rigid-body motion (``W = 0``) is not a critical speed.
    """
    kz, Q = jnp.linalg.eigh(K)
    null = kz <= _NULL_TOL * jnp.max(jnp.abs(kz))
    B = M.astype(complex) - 1j * G
    Zm = Q * null[None, :]                                   # null-space columns, the others zeroed
    BZ = B @ Zm
    beta = jnp.max(jnp.abs(kz)) / jnp.maximum(jnp.max(jnp.abs(B)) ** 2, 1e-300)
    Kp = jnp.where(jnp.any(null), K + beta * (BZ @ jnp.conj(BZ.T)), K.astype(complex))
    L = jnp.linalg.cholesky(Kp)
    Li = jax.scipy.linalg.solve_triangular(L, jnp.eye(K.shape[0], dtype=L.dtype), lower=True)
    H = Li @ B @ jnp.conj(Li.T)
    mu, Y = jnp.linalg.eigh(0.5 * (H + jnp.conj(H.T)))
    phi = jnp.conj(Li.T) @ Y
    # replacement modes of the deflated null space: Z^H B phi is not zero for them (0 for elastic modes)
    rz = jnp.linalg.norm(jnp.conj(Zm.T) @ (B @ phi), axis=0) / jnp.maximum(jnp.linalg.norm(B @ phi, axis=0), 1e-300)
    mu = jnp.where(rz > 1e-6, -jnp.inf, mu)
    order = jnp.argsort(-mu)
    mu, phi = mu[order], phi[:, order]
    pos = mu > 1e-300
    Om = jnp.where(pos, 1.0 / jnp.sqrt(jnp.where(pos, mu, 1.0)), jnp.inf)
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
        from ...plot import plot_critical_speed_map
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
    grid("critical_speed_map.stiffness", stiffness, strictly_positive=True, unit="N/m")
    nb = rotor.n_bearings
    bearings = tuple(range(nb)) if bearings is None else tuple(bearings)
    for i in bearings:
        if not 0 <= i < nb:
            raise ValueError(f"critical_speed_map.bearings: bearing {i} does not exist (rotor has {nb})")
    ix, iy = node_xy_index(rotor)
    from .campbell import _Key
    sp, wh = _ucs(rotor, jnp.asarray(stiffness, dtype=float), bearings, int(n_modes), _Key(ix), _Key(iy))
    return CriticalSpeedMap(stiffness=jnp.asarray(stiffness, dtype=float), speeds=sp, whirl=wh)


def _ucs_impl(rotor, ks, bearings, n_modes, ix, iy):
    from ...model.assembly import assemble
    z = jnp.zeros(())

    def one(k):
        r = rotor
        for i in bearings:
            r = r.with_bearing(i, kxx=k, kyy=k, kxy=z, kyx=z, cxx=z, cyy=z, cxy=z, cyx=z, speeds=None)
        s = assemble(r, 0.0)
        return _sync(s.M, s.G, 0.5 * (s.K + s.K.T), n_modes, np.asarray(ix), np.asarray(iy))

    return jax.vmap(one)(ks)


_ucs = jax.jit(_ucs_impl, static_argnums=(2, 3, 4, 5))
