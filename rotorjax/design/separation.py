"""Critical-speed separation constraint for :func:`rotorjax.design.optimise_diameters`.

Chosen synchronous critical speeds must stay out of a speed band (the operating
range widened by API 684 separation margins, :func:`separation_band`). Each is
followed from the initial design by
:func:`rotorjax.design.sensitivity.track_critical_speed` (implicit derivatives)
and must stay on the side of the band it started on; the constraint enters an
augmented Lagrangian (Nocedal & Wright, *Numerical Optimization*, 2006, section
17.4; :func:`separation_objective`) that projected model steps minimise (a
gradient step for ``q*`` plus a Gauss-Newton step on the active penalty terms),
with step halving when the merit does not decrease and a multiplier update when a
sub-problem has converged.
"""
from __future__ import annotations

import math
import time

import numpy as np
import jax
import jax.numpy as jnp
import optax

from .._config import require_x64
from ..progress import as_progress
from ..analysis.linear.campbell import campbell
from ..analysis.linear.modal import FORWARD
from ._results import OptimisationResult
from .leakage import leakage_threshold
from .sensitivity import track_critical_speed

__all__ = ["separation_band", "separation_objective"]

_BACKOFF = 1e-4        # the optimiser aims this far (relative) inside the allowed region
_MAX_PENALTY = 1e8
_MAX_JUMP = 0.02       # a trial step moving a tracked critical speed more than this (relative) is rejected


def separation_band(separation, margin=0.0, name="separation_band"):
    """Band edges ``(lower, upper)`` [rad/s] that critical speeds must stay outside.

    Parameters
    ----------
    separation : (w_lo, w_hi) pair of floats
        Speed range [rad/s], ``0 <= w_lo <= w_hi`` (e.g. minimum operating speed and
        maximum continuous speed).
    margin : float or (m_below, m_above) pair
        Separation margins as fractions in ``[0, 1)``, in the API 684 sense: a critical
        speed below the range must satisfy ``w <= w_lo (1 - m_below)``, one above it
        ``w >= w_hi (1 + m_above)``.  One number applies to both sides.
    name : str
        Prefix of the error messages.

    Returns
    -------
    (lower, upper) : floats, ``w_lo (1 - m_below)`` and ``w_hi (1 + m_above)``.

    Raises
    ------
    ValueError
        For a range that is not a pair, not finite, negative, or with ``w_lo > w_hi``, and
        for a margin outside ``[0, 1)``.
    """
    require_x64()
    try:
        w_lo, w_hi = (float(v) for v in separation)
    except (TypeError, ValueError):
        raise ValueError(f"{name}.separation: expected a pair (w_lo, w_hi) of speeds [rad/s], "
                         f"got {separation!r}") from None
    if not (math.isfinite(w_lo) and math.isfinite(w_hi)):
        raise ValueError(f"{name}.separation: must be finite, got {(w_lo, w_hi)!r}")
    if w_lo < 0:
        raise ValueError(f"{name}.separation: lower end must be non-negative, got {w_lo!r}")
    if w_lo > w_hi:
        raise ValueError(f"{name}.separation: lower end {w_lo!r} above upper end {w_hi!r} [rad/s]")
    try:
        m = np.asarray(margin, dtype=float)
    except (TypeError, ValueError):
        m = None
    if m is None or m.ndim > 1 or m.size not in (1, 2):
        raise ValueError(f"{name}.margin: expected a number or a pair (below, above), got {margin!r}")
    m = np.broadcast_to(m.ravel(), (2,))
    if not np.all(np.isfinite(m)) or np.any(m < 0) or np.any(m >= 1):
        raise ValueError(f"{name}.margin: fractions must be in [0, 1), got {margin!r}")
    return w_lo * (1.0 - float(m[0])), w_hi * (1.0 + float(m[1]))


def _violation(w, lower, upper, below, xp=jnp):
    """Relative violations, ``<= 0`` when satisfied: ``w/lower - 1`` below, ``1 - w/upper`` above."""
    lower = lower if lower > 0 else 1.0          # no critical speed is kept below a band starting at 0
    return xp.where(below, w / lower - 1.0, 1.0 - w / upper)


def _al_term(c, mult, rho):
    """Powell-Hestenes-Rockafellar term of ``c <= 0``: ``sum(max(0, mult + rho c)^2 - mult^2) / (2 rho)``."""
    return jnp.sum(jnp.maximum(0.0, mult + rho * c) ** 2 - mult ** 2) / (2.0 * rho)


def _design_values(model, speed, rotor, s_prev, lam_prev, harmonics, basis, q_guess):
    """``q*`` and the critical speeds followed from ``(s_prev, lam_prev)`` (and their eigenvalues), traceable."""
    q = leakage_threshold(model, speed, rotor=rotor, basis=basis, q_guess=q_guess)
    roots = [track_critical_speed(rotor, s_prev[i], lam_prev[i], harmonics[i], basis) for i in range(len(harmonics))]
    return q, jnp.stack([r[0] for r in roots]), jnp.stack([r[1] for r in roots])


def _merit(model, speed, rotor, s_prev, lam_prev, harmonics, lower, upper, below, backoff, mult, rho, q_scale,
           basis, q_guess):
    """Augmented-Lagrangian merit and its parts (traceable in the rotor, seeds and multipliers)."""
    q, w, lam = _design_values(model, speed, rotor, s_prev, lam_prev, harmonics, basis, q_guess)
    c = _violation(w, lower, upper, below)
    merit = -q / q_scale + _al_term(c + backoff, mult, rho)
    return merit, (q, w, lam, c)


def _seed_arrays(seeds):
    s = np.array([float(c.speed) for c in seeds])
    lam = np.array([complex(-c.damping_ratio * c.frequency, c.frequency) for c in seeds])
    k = tuple(float(c.harmonic) for c in seeds)
    return s, lam, k


def _sides(w0, lower, upper):
    """True ('below') for a critical speed at or under ``lower``, False ('above') at or over ``upper``; one
    inside the band goes to the nearer edge in relative terms (``w0/lower - 1 < 1 - w0/upper``)."""
    w0 = np.asarray(w0, dtype=float)
    if lower <= 0:
        return np.zeros(w0.shape, dtype=bool)
    return np.where(w0 <= lower, True, np.where(w0 >= upper, False, w0 / lower - 1.0 < 1.0 - w0 / upper))


def separation_objective(model, speed, elements, d, seeds, separation, margin=0.0, multipliers=None, penalty=1e3,
                         q_scale=1.0, basis=None, q_guess=1e5, sides=None, backoff=0.0):
    """The augmented-Lagrangian merit that :func:`optimise_diameters` minimises with a separation constraint.

    ``L(d) = -q*(d) / q_scale + sum_i (max(0, mu_i + rho c_i(d))^2 - mu_i^2) / (2 rho)``

    with the relative violations ``c_i = w_i / lower - 1`` (critical speed ``w_i`` kept
    below the band) or ``c_i = 1 - w_i / upper`` (kept above), plus ``backoff``;
    ``c_i <= 0`` is satisfied.  ``L`` is continuously differentiable; ``jax.grad``
    w.r.t. ``d`` is exact (implicit derivatives of ``q*`` and of each ``w_i``).

    Parameters
    ----------
    model : LeakageModel
    speed : float
        Operating speed [rad/s] at which ``q*`` is evaluated.
    elements : sequence of int
        Shaft elements whose outer diameters are ``d``.
    d : array [m]
        Outer diameters of ``elements`` (traceable).
    seeds : sequence of CriticalSpeed
        The critical speeds to follow (each root is found near its seed).
    separation, margin
        As in :func:`separation_band`.
    multipliers : array, optional
        ``mu_i >= 0`` (default zeros).
    penalty : float
        ``rho > 0``.
    q_scale : float
        Scale of ``q*`` [N/m] (the optimiser uses the initial ``q*``).
    basis : array, optional
    q_guess : float
    sides : sequence of str, optional
        ``'below'`` / ``'above'`` per seed; default from the seeds' speeds (see
        :func:`optimise_diameters`).
    backoff : float
        Added to each ``c_i`` (the optimiser uses a small positive value so that it
        converges just inside the allowed region).

    Returns
    -------
    scalar merit (dimensionless).
    """
    lower, upper = separation_band(separation, margin, "separation_objective")
    idx = np.asarray(tuple(int(e) for e in elements))
    s0, lam0, k = _seed_arrays(seeds)
    if sides is None:
        below = _sides(s0, lower, upper)
    else:
        sides = tuple(sides)
        if len(sides) != len(k) or any(sd not in ("below", "above") for sd in sides):
            raise ValueError(f"separation_objective.sides: expected {len(k)} of 'below'/'above', got {sides!r}")
        below = np.asarray([sd == "below" for sd in sides])
        if lower <= 0 and np.any(below):
            raise ValueError("separation_objective.sides: no critical speed can stay below a band starting at 0")
    mult = jnp.zeros(len(k)) if multipliers is None else jnp.asarray(multipliers, dtype=float)
    rotor = model.rotor.with_shaft(outer_diameter=model.rotor.shaft.outer_diameter.at[idx].set(d))
    return _merit(model, speed, rotor, jnp.asarray(s0), jnp.asarray(lam0), k, lower, upper, jnp.asarray(below),
                  backoff, mult, penalty, q_scale, basis, q_guess)[0]


def check_seeds(critical):
    """``None`` for a sweep (``critical`` None or an int >= 1), else the list of seeds (checked)."""
    if critical is None:
        return None
    if isinstance(critical, (bool, np.bool_)):
        raise ValueError(f"optimise_diameters.critical: expected None, an int or CriticalSpeed seeds, got {critical!r}")
    if isinstance(critical, (int, np.integer)):
        if critical < 1:
            raise ValueError(f"optimise_diameters.critical: need at least 1 critical speed, got {critical!r}")
        return None
    seeds = [critical] if hasattr(critical, "speed") else list(critical)
    for c in seeds:
        if not all(hasattr(c, f) for f in ("speed", "frequency", "damping_ratio", "harmonic")):
            raise ValueError(f"optimise_diameters.critical: expected CriticalSpeed seeds, got {c!r}")
        if not (math.isfinite(float(c.speed)) and float(c.speed) > 0 and float(c.harmonic) > 0):
            raise ValueError(f"optimise_diameters.critical: seed speed and harmonic must be positive and finite, "
                             f"got speed {c.speed!r}, harmonic {c.harmonic!r}")
    if not seeds:
        raise ValueError("optimise_diameters.critical: no critical speed to track (empty sequence)")
    return seeds


def auto_seeds(rotor, critical, upper, basis):
    """Forward synchronous critical speeds of ``rotor`` from a Campbell sweep over ``[0, 2 upper]``."""
    m = rotor.n_dof if basis is None else basis.shape[1]
    n = None if critical is None else int(critical)
    n_modes = min(m, 12 if n is None else max(12, 2 * n + 4))
    top = 2.0 * upper if upper > 0 else 1.0
    res = campbell(rotor, np.linspace(0.0, top, 41), n_modes=n_modes, basis=basis, harmonics=(1,))
    fw = [c for c in res.critical if c.whirl == FORWARD and c.speed > 0]
    if n is not None:
        if len(fw) < n:
            raise ValueError(f"optimise_diameters.critical: asked for {n} forward critical speeds, a sweep over "
                             f"0..{top:.6g} rad/s found {len(fw)}; pass the seeds (CriticalSpeed) instead")
        fw = fw[:n]
    return fw


_INNER_MAX = 15


def _al_parts(q, dq, w, dw, lower, upper, below, backoff, mult, rho, q_scale):
    """Merit of :func:`separation_objective`, its gradient and the constraint Jacobian, from ``q*``, the
    critical speeds and their gradients (numpy; the same formula as ``_merit``)."""
    c = _violation(w, lower, upper, below, np)
    dc_dw = np.where(below, 1.0 / (lower if lower > 0 else 1.0), -1.0 / upper)
    t = np.maximum(0.0, mult + rho * (c + backoff))
    L = -q / q_scale + float(np.sum(t**2 - mult**2)) / (2.0 * rho)
    J = dc_dw[:, None] * dw
    g = -dq / q_scale + t @ J
    return L, g, c, J


def _model_step(dq_s, J, c, mult, rho, alpha):
    """Minimiser ``p`` of ``-dq_s.p + alpha |p|^2 / 2 + sum_i max(0, mult_i + rho (c_i + J_i p))^2 / (2 rho)``.

    The penalty terms are linearised (Gauss-Newton); the set of active terms at ``p`` is found by
    iterating (a semi-smooth Newton step), so a step stops at a constraint it would otherwise cross.
    """
    n = len(dq_s)
    t = mult + rho * c
    active = t > 0
    p = np.zeros(n)
    for _ in range(len(c) + 2):
        Ja, ta = J[active], t[active]
        H = alpha * np.eye(n) + rho * Ja.T @ Ja
        p = np.linalg.solve(H, dq_s - ta @ Ja)
        new = mult + rho * (c + J @ p) > 0
        if np.array_equal(new, active):
            break
        active = new
    return p


def optimise_separated(model, speed, rotor_of, project, x, d0, elements, seeds, band, max_iter, learning_rate,
                        optimizer, basis, q_guess, tol, penalty, rotor0, m_init, m_max, t0, progress=None):
    """Projected steps on the augmented Lagrangian of the separation constraint (see optimise_diameters)."""
    lower, upper = band
    s_seed, lam_seed, harmonics = _seed_arrays(seeds)
    d0j = jnp.asarray(d0)
    nc = len(harmonics)

    def values(x, s_prev, lam_prev):
        q, w, lam = _design_values(model, speed, rotor_of(x * d0j), s_prev, lam_prev, harmonics, basis, q_guess)
        v = jnp.concatenate([q[None], w])
        return v, (v, lam)

    jac = jax.jit(jax.jacrev(values, has_aux=True))

    def evaluate(x, w, lam):
        dv, (v, lam) = jac(x, jnp.asarray(w), jnp.asarray(lam))
        v, dv = np.asarray(v), np.asarray(dv)
        return float(v[0]), dv[0], v[1:], dv[1:], np.asarray(lam)

    # the first evaluation finds the initial roots (the seeds may be from a nearby design) and so the sides
    q, dq, w, dw, lam = evaluate(x, s_seed, lam_seed)
    n_eval = 1
    below = _sides(w, lower, upper)
    q_scale = max(abs(q), 1.0)
    mult, rho = np.zeros(nc), penalty
    parts = lambda q, dq, w, dw: _al_parts(q, dq, w, dw, lower, upper, below, _BACKOFF, mult, rho, q_scale)
    L, g, cv, J = parts(q, dq, w, dw)
    q_first, w_first = q, w.copy()
    hist, hist_w = [q], [w.copy()]
    feasible = lambda cv: bool(np.all(cv <= 0.0))
    best = (q, x, w) if feasible(cv) else None
    opt = optimizer
    state = opt.init(x) if opt is not None else None
    lr, inner, prev_viol, merits, u_scale = learning_rate, 0, np.inf, [L], 1.0
    bar = as_progress(progress).start(max_iter, "optimise_diameters (separation)")
    while n_eval < max_iter + 1:
        bar.set(n_eval - 1, q=q, merit=float(L), grad_norm=float(np.linalg.norm(g)))
        if opt is None:
            # gradient step of largest component lr for the objective part, preconditioned by the Gauss-Newton
            # curvature rho J^T J of the active penalty terms (a Newton step across the constraint)
            alpha = max(float(np.max(np.abs(dq))) / q_scale, 1e-300) / lr
            x_t = project(x + jnp.asarray(_model_step(dq / q_scale, J, cv + _BACKOFF, mult, rho, alpha)))
        else:
            upd, state_t = opt.update(jnp.asarray(g), state, x)
            x_t = project(optax.apply_updates(x, jax.tree_util.tree_map(lambda u: u_scale * u, upd)))
        q_t, dq_t, w_t, dw_t, lam_t = evaluate(x_t, w, lam)
        n_eval += 1
        inner += 1
        L_t, g_t, cv_t, J_t = parts(q_t, dq_t, w_t, dw_t)
        # guard against losing a mode: a root that jumps (or fails) is taken for a switch to another mode
        tracked = bool(np.all(np.isfinite(w_t)) and np.isfinite(L_t) and np.all(np.abs(w_t - w) <= _MAX_JUMP * w))
        if tracked and (opt is not None or L_t <= L):
            u_scale = 1.0
            merits.append(L_t)
            done = len(merits) > 5 and abs(merits[-1] - merits[-6]) <= tol * max(1.0, abs(L_t))
            x, q, dq, w, dw, lam = x_t, q_t, dq_t, w_t, dw_t, lam_t
            L, g, cv, J = L_t, g_t, cv_t, J_t
            if opt is not None:
                state = state_t
            lr = min(1.25 * lr, learning_rate)
            hist.append(q)
            hist_w.append(w.copy())
            if feasible(cv) and (best is None or q >= best[0]):
                best = (q, x, w)
        else:
            lr *= 0.5
            u_scale *= 0.5
            done = lr < learning_rate / 1024
        if opt is not None:
            done = False
        if done or inner >= _INNER_MAX:
            cb = cv + _BACKOFF
            viol = float(max(np.max(cb), 0.0))
            mult_new = np.maximum(0.0, mult + rho * cb)
            if done and viol <= 1e-3 * _BACKOFF and np.allclose(mult_new, mult, rtol=1e-3, atol=1e-8):
                break
            if viol > 0.25 * prev_viol:
                rho = min(10.0 * rho, _MAX_PENALTY)
            prev_viol = viol
            mult, inner = mult_new, 0
            L, g, cv, J = parts(q, dq, w, dw)
            merits = [L]
    bar.close()
    if feasible(cv):
        q_out, x_out, w_out = q, x, w
    elif best is not None:
        q_out, x_out, w_out = best
    else:
        q_out, x_out, w_out = q, x, w
    c_out = _violation(w_out, lower, upper, below, np)
    d_final = np.asarray(x_out * d0j)
    r_final = rotor_of(jnp.asarray(d_final))
    return OptimisationResult(
        elements=elements, d_initial=d0, d_final=d_final, q_initial=q_first, q_final=q_out,
        mass_initial=m_init, mass_final=float(r_final.shaft_mass), mass_limit=m_max, history=np.asarray(hist),
        n_evaluations=n_eval, wall_time=time.perf_counter() - t0, rotor_initial=rotor0, rotor_final=r_final,
        separation=(float(lower), float(upper)), critical_initial=np.asarray(w_first), critical_final=np.asarray(w_out),
        critical_sides=tuple("below" if b else "above" for b in below),
        separation_satisfied=bool(np.all(c_out <= 0.0)), multipliers=np.asarray(mult),
        critical_history=np.asarray(hist_w))
