"""Gradient-based shaft-diameter optimisation against leakage excitation.

Maximise the threshold cross-coupling ``q*`` (see :mod:`rotorjax.design.leakage`)
that the rotor sustains at its operating speed, over the outer diameters of chosen
shaft elements, within bounds and with the shaft mass not above a limit (default:
the initial design's).  Projected gradient ascent with optax (normalised gradient steps by default): each
step takes the exact gradient of ``q*`` (implicit differentiation, one extra
eigen-derivative) and projects onto ``{lo <= d <= hi, mass(d) <= m_max}``; the
projection is exact (KKT: ``d_i = clip(y_i / (1 + 2 mu a_i), lo_i, hi_i)`` with the
multiplier ``mu`` found by bisection; ``mass = m_0 + sum_i a_i d_i^2`` with
``a_i = rho_i pi L_i / 4``).

Optionally the design must also keep chosen synchronous critical speeds out of a
speed band (a critical-speed separation constraint, e.g. the operating range
widened by API 684 separation margins).  Each critical speed is followed from the
initial design by :func:`rotorjax.design.sensitivity.track_critical_speed`
(implicit derivatives) and must stay on the side of the band it started on; the
constraint enters an augmented Lagrangian (see :func:`separation_objective`) that
projected model steps minimise (a gradient step for ``q*`` plus a Gauss-Newton step
on the active penalty terms), with step halving when the merit does not decrease
and a multiplier update when a sub-problem has converged.
"""
from __future__ import annotations

import math
import time

import numpy as np
import jax
import jax.numpy as jnp
import optax

from .._config import require_x64
from .._deprecate import renamed
from ..progress import as_progress
from ._results import OptimisationResult
from .leakage import leakage_threshold, max_real_part
from .separation import auto_seeds, check_seeds, optimise_separated, separation_band, separation_objective

__all__ = ["OptimisationResult", "optimise_diameters", "project_diameters", "shaft_mass_of",
           "separation_objective", "separation_band"]     # the last two live in rotorjax.design.separation


def shaft_mass_of(rotor, d, elements):
    """Shaft mass [kg] with outer diameters ``d`` on ``elements`` (traceable)."""
    od = rotor.shaft.outer_diameter.at[np.asarray(elements)].set(d)
    return rotor.with_shaft(outer_diameter=od).shaft_mass


def project_diameters(y, lo, hi, a, c):
    """Euclidean projection of ``y`` onto ``{lo <= d <= hi, sum(a d^2) <= c}`` (exact, by bisection)."""
    clip = lambda mu: jnp.clip(y / (1.0 + 2.0 * mu * a), lo, hi)
    mass = lambda mu: jnp.sum(a * clip(mu) ** 2)

    def body(_, c_):
        lo_mu, hi_mu = c_
        mid = 0.5 * (lo_mu + hi_mu)
        over = mass(mid) > c
        return jnp.where(over, mid, lo_mu), jnp.where(over, hi_mu, mid)

    hi0 = jnp.max(jnp.abs(y)) / jnp.sqrt(c / jnp.sum(a)) / jnp.min(a) + 1.0
    _, mu = jax.lax.fori_loop(0, 200, body, (0.0, hi0))
    return jnp.where(mass(0.0) <= c, clip(0.0), clip(mu))


def optimise_diameters(model, speed, elements, bounds, mass_limit=None, max_iter=60, learning_rate=0.02,
                       optimizer=None, basis=None, q_guess=1e5, tol=1e-6, separation=None, margin=0.0,
                       critical=None, penalty=1e3, progress=None, steps=None):
    """Maximise the leakage threshold ``q*`` over element outer diameters.

    Parameters
    ----------
    model : LeakageModel
        From :func:`rotorjax.design.add_leakage`.
    speed : float
        Operating speed [rad/s].
    elements : sequence of int
        Shaft-element indices whose outer diameters are design variables.
    bounds : (lo, hi) pair of floats or arrays [m]
        Diameter bounds (``lo`` above each element's inner diameter).
    mass_limit : float, optional
        Largest shaft mass [kg]; default the initial shaft mass.
    max_iter : int
        Iteration cap of projected gradient ascent (each one evaluation of ``q*`` and its
        gradient; with ``separation``, rejected trial steps and re-evaluations after a
        multiplier update count too).
    learning_rate : float
        Largest change of ``d / d0`` per step of the default optimiser (gradient
        ascent on the max-normalised gradient, then projection).
    optimizer : optax.GradientTransformation, optional
        Replaces the default; it receives the gradient of ``-q*/q*_0`` (with ``separation``:
        of the merit of :func:`separation_objective`) w.r.t. ``d / d0``.
    basis : array, optional
        Reduced basis for the eigenproblems (fixed).
    q_guess : float
        Initial bracket for q* [N/m].
    tol : float
        Stop when the relative change of q* over 5 iterations is below this (with
        ``separation``: when an accepted step changes the merit by less than this,
        relative, the sub-problem has converged).
    separation : (w_lo, w_hi) pair of floats, optional
        Operating speed range [rad/s] that the tracked synchronous critical speeds must
        stay out of, widened by ``margin`` (see :func:`separation_band`).  ``speed``
        need not lie in it.  Default: no separation constraint.
    margin : float or (m_below, m_above) pair
        API 684-style separation margins (fractions): a critical speed below the range
        must stay at or below ``w_lo (1 - m_below)``, one above at or above
        ``w_hi (1 + m_above)``.
    critical : None, int or sequence of CriticalSpeed
        Which critical speeds the constraint tracks: the seeds themselves (from
        ``rotorjax.campbell(..., harmonics=(1,)).critical`` of the initial design; any
        harmonic works, 1 being the synchronous one), an int ``n`` for the ``n`` lowest
        forward synchronous critical speeds of the initial design, or ``None`` for all
        forward synchronous critical speeds of the initial design that a Campbell sweep
        over ``[0, 2 w_hi (1 + m_above)]`` (41 speeds, 12 modes) finds.  Critical speeds
        of the rotor without leakage are used.  Only tracked ones are constrained: a mode
        above the sweep that comes down into the band is not.
    penalty : float
        Initial augmented-Lagrangian penalty ``rho`` (on relative violations); multiplied
        by 10 when an outer iteration has not reduced the violation by a factor 4.
    progress : None, True, 'text', 'tqdm' or a :mod:`rotorjax.progress` meter
        Report the iterations (q*, gradient norm; default None: silent).
    steps : int, optional
        Deprecated name of ``max_iter``.

    Returns
    -------
    OptimisationResult
        With ``separation``, the returned design is the last accepted iterate if it
        satisfies the constraint, else the feasible accepted iterate with the largest
        ``q*`` (the initial design, if that is feasible), else the last iterate; check
        ``separation_satisfied``.

    Raises
    ------
    ValueError
        For an element index that does not exist, bounds with ``lo > hi`` or ``lo`` not above the
        inner diameter, a mass limit the bounds cannot meet, or an initial design that is already
        unstable without leakage (then ``q* = 0``); for a separation range with ``w_lo > w_hi``
        (or not a non-negative finite pair), a margin outside ``[0, 1)``, ``critical`` that is
        neither an int >= 1 nor CriticalSpeed seeds (positive speed and harmonic), or asks for
        more critical speeds than the sweep finds, or a non-positive penalty.

    Notes
    -----
    Separation constraint: each tracked critical speed ``w_i`` (followed by continuation,
    each step seeded with the last accepted root and eigenvalue) must stay on the side of
    the band it starts on, decided at the initial design: below if ``w_i <= lower``, above
    if ``w_i >= upper``; an initial ``w_i`` inside the band is assigned to the nearer edge
    (relative distance) and pushed out.  The merit of :func:`separation_objective` (``q*``
    scaled by its initial value, violations relative, with a back-off of 1e-4 so that the
    iterates converge just inside the allowed region) is minimised by projected steps (box
    and mass constraint stay exact projections).  The default step minimises a local
    model: the default gradient step (largest component ``lr``) plus the penalty terms
    linearised (Gauss-Newton, active set found iteratively), so a step stops near a
    constraint it would otherwise cross instead of zig-zagging across it.  A step that
    raises the merit is rejected and ``lr`` halved; an accepted one lets ``lr`` grow by
    1.25 up to ``learning_rate``.  When the sub-problem has converged (merit change below
    ``tol`` over 5 accepted steps, or ``lr < learning_rate / 1024``) or after 15
    iterations, the multipliers are updated, ``mu <- max(0, mu + rho c)``; the run stops
    when converged with no violation and steady multipliers, or after ``max_iter``.  A user
    ``optimizer`` takes every step it proposes (no merit test), with a multiplier update
    every 15 iterations.  Mode-switch guard: a trial step that moves a tracked critical
    speed by more than 2 % (or whose evaluation is not finite) is rejected and the step
    halved (a user optimizer's update is halved and retried), since continuation can
    jump to a neighbouring mode after a large change of the design.  ``history`` holds the
    accepted iterates.
    """
    require_x64()
    max_iter = renamed("optimise_diameters", "steps", steps, "max_iter", max_iter)
    t0 = time.perf_counter()
    rotor0 = model.rotor
    elements = tuple(int(e) for e in elements)
    ne = rotor0.n_elements
    for e in elements:
        if not 0 <= e < ne:
            raise ValueError(f"optimise_diameters.elements: element {e} does not exist (0..{ne - 1})")
    if len(set(elements)) != len(elements):
        raise ValueError(f"optimise_diameters.elements: repeated element in {elements}")
    idx = np.asarray(elements)
    d0 = np.asarray(rotor0.shaft.outer_diameter)[idx]
    lo = np.broadcast_to(np.asarray(bounds[0], dtype=float), d0.shape).copy()
    hi = np.broadcast_to(np.asarray(bounds[1], dtype=float), d0.shape).copy()
    if np.any(lo > hi):
        i = int(np.argmax(lo > hi))
        raise ValueError(f"optimise_diameters.bounds: lower bound {lo[i]} above upper bound {hi[i]} "
                         f"(element {elements[i]})")
    di = np.asarray(rotor0.shaft.inner_diameter)[idx]
    if np.any(lo <= di):
        i = int(np.argmax(lo <= di))
        raise ValueError(f"optimise_diameters.bounds: lower bound {lo[i]} not above the inner diameter {di[i]} "
                         f"of element {elements[i]}")
    if separation is not None:
        band = separation_band(separation, margin, "optimise_diameters")
        try:
            penalty = float(penalty)
        except (TypeError, ValueError):
            penalty = math.nan
        if not (math.isfinite(penalty) and penalty > 0):
            raise ValueError(f"optimise_diameters.penalty: must be positive, got {penalty!r}")
        seeds = check_seeds(critical)
    s = rotor0.shaft
    a = np.asarray(s.rho * s.inertia * math.pi / 4 * s.L)[idx]
    m_init = float(rotor0.shaft_mass)
    m_max = m_init if mass_limit is None else float(mass_limit)
    m_fixed = m_init - float(np.sum(a * (d0**2 - di**2)))
    c = m_max - m_fixed + float(np.sum(a * di**2))          # sum(a d^2) <= c
    if np.sum(a * lo**2) > c * (1 + 1e-12):
        raise ValueError(f"optimise_diameters.mass_limit: {m_max:.6g} kg cannot be met within the bounds "
                         f"(lower bounds alone give {m_fixed + np.sum(a * (lo**2 - di**2)):.6g} kg)")
    g0 = float(max_real_part(model, 0.0, speed, basis))
    if g0 >= 0:
        raise ValueError(f"optimise_diameters: the initial design is already unstable at speed {speed} rad/s "
                         f"without leakage (largest real part {g0:.4g} 1/s), so q* = 0; start from a stable design")

    def rotor_of(d):
        return rotor0.with_shaft(outer_diameter=rotor0.shaft.outer_diameter.at[idx].set(d))

    d0j = jnp.asarray(d0)
    project = jax.jit(lambda y: project_diameters(y * d0j, jnp.asarray(lo), jnp.asarray(hi), jnp.asarray(a), c) / d0j)
    x = project(jnp.ones_like(d0j))
    if separation is not None:
        if seeds is None:
            seeds = auto_seeds(rotor0, critical, band[1], basis)
        if not seeds:
            raise ValueError("optimise_diameters.critical: no critical speed to track (the sweep found none); "
                             "pass the seeds (CriticalSpeed)")
        return optimise_separated(model, speed, rotor_of, project, x, d0, elements, seeds, band, max_iter,
                                   learning_rate, optimizer, basis, q_guess, tol, float(penalty), rotor0, m_init,
                                   m_max, t0, progress)

    def neg_q(x):
        q = leakage_threshold(model, speed, rotor=rotor_of(x * d0), basis=basis, q_guess=q_guess)
        return -q

    value_and_grad = jax.jit(jax.value_and_grad(neg_q))
    # default: gradient steps scaled to a largest change of learning_rate in d/d0. (Adam's per-coordinate
    # normalisation makes every step the same in all diameters, which the mass projection undoes.)
    opt = optimizer or optax.sgd(learning_rate)
    state = opt.init(x)
    hist, n_eval = [], 0
    v, g = value_and_grad(x)
    n_eval += 1
    q_scale = max(abs(float(v)), 1.0)            # scales the gradient of a user-given optimizer
    q_first = -float(v)
    bar = as_progress(progress).start(max_iter, "optimise_diameters")
    for k in range(max_iter):
        hist.append(-float(v))
        bar.set(k, q=hist[-1], grad_norm=float(jnp.linalg.norm(g)))
        gn = g / jnp.maximum(jnp.max(jnp.abs(g)), 1e-300) if optimizer is None else g / q_scale
        upd, state = opt.update(gn, state, x)
        x = project(optax.apply_updates(x, upd))
        v, g = value_and_grad(x)
        n_eval += 1
        if len(hist) > 5 and abs(hist[-1] - hist[-6]) <= tol * abs(hist[-1]):
            break
    hist.append(-float(v))
    bar.set(min(k + 1, max_iter), q=hist[-1])
    bar.close()
    d_final = np.asarray(x * d0j)
    r_final = rotor_of(jnp.asarray(d_final))
    return OptimisationResult(
        elements=elements, d_initial=d0, d_final=d_final, q_initial=q_first, q_final=hist[-1],
        mass_initial=m_init, mass_final=float(r_final.shaft_mass), mass_limit=m_max, history=np.asarray(hist),
        n_evaluations=n_eval, wall_time=time.perf_counter() - t0, rotor_initial=rotor0, rotor_final=r_final)
