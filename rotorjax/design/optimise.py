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
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import jax
import jax.numpy as jnp
import optax

from .leakage import leakage_threshold, max_real_part

__all__ = ["OptimisationResult", "optimise_diameters", "project_diameters", "shaft_mass_of"]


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


@dataclasses.dataclass(frozen=True)
class OptimisationResult:
    """Outcome of :func:`optimise_diameters`.

    Attributes
    ----------
    elements : tuple of int
    d_initial, d_final : arrays of outer diameters [m]
    q_initial, q_final : threshold cross-coupling [N/m]
    mass_initial, mass_final, mass_limit : shaft mass [kg]
    history : array of q* per iteration [N/m]
    n_evaluations : number of q* evaluations (each with its gradient)
    wall_time : seconds, compilation included
    rotor_initial, rotor_final : Rotor
    """

    elements: tuple
    d_initial: np.ndarray
    d_final: np.ndarray
    q_initial: float
    q_final: float
    mass_initial: float
    mass_final: float
    mass_limit: float
    history: np.ndarray
    n_evaluations: int
    wall_time: float
    rotor_initial: object
    rotor_final: object

    @property
    def improvement(self):
        """``q_final / q_initial``."""
        return self.q_final / self.q_initial

    def plot(self, ax=None):
        """Convergence history of q* (and the diameters) as a figure."""
        import matplotlib.pyplot as plt
        if ax is None:
            fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
        else:
            ax2 = None
        ax.plot(np.arange(len(self.history)), np.asarray(self.history) / 1e3, "o-", ms=3, color="#1f5fa8")
        ax.set_xlabel("iteration")
        ax.set_ylabel("threshold cross-coupling q* [kN/m]")
        ax.grid(alpha=0.3)
        if ax2 is not None:
            e = np.arange(len(self.d_initial))
            ax2.bar(e - 0.2, 1e3 * np.asarray(self.d_initial), 0.4, label="initial", color="#bbbbbb")
            ax2.bar(e + 0.2, 1e3 * np.asarray(self.d_final), 0.4, label="optimised", color="#e07020")
            ax2.set_xticks(e, [str(i) for i in self.elements])
            ax2.set_xlabel("shaft element")
            ax2.set_ylabel("outer diameter [mm]")
            ax2.legend()
        return ax


def optimise_diameters(model, speed, elements, bounds, mass_limit=None, steps=60, learning_rate=0.02,
                       optimizer=None, basis=None, q_guess=1e5, tol=1e-6):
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
    steps : int
        Iterations of projected gradient ascent.
    learning_rate : float
        Largest change of ``d / d0`` per step of the default optimiser (gradient
        ascent on the max-normalised gradient, then projection).
    optimizer : optax.GradientTransformation, optional
        Replaces the default; it receives the gradient of ``-q*/q*_0`` w.r.t. ``d / d0``.
    basis : array, optional
        Reduced basis for the eigenproblems (fixed).
    q_guess : float
        Initial bracket for q* [N/m].
    tol : float
        Stop when the relative change of q* over 5 iterations is below this.

    Returns
    -------
    OptimisationResult

    Raises
    ------
    ValueError
        For an element index that does not exist, bounds with ``lo > hi`` or ``lo`` not above the
        inner diameter, a mass limit the bounds cannot meet, or an initial design that is already
        unstable without leakage (then ``q* = 0``).
    """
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

    def neg_q(x):
        q = leakage_threshold(model, speed, rotor=rotor_of(x * d0), basis=basis, q_guess=q_guess)
        return -q

    value_and_grad = jax.jit(jax.value_and_grad(neg_q))
    d0j = jnp.asarray(d0)
    project = jax.jit(lambda y: project_diameters(y * d0j, jnp.asarray(lo), jnp.asarray(hi), jnp.asarray(a), c) / d0j)
    x = project(jnp.ones_like(d0j))
    # default: gradient steps scaled to a largest change of learning_rate in d/d0. (Adam's per-coordinate
    # normalisation makes every step the same in all diameters, which the mass projection undoes.)
    opt = optimizer or optax.sgd(learning_rate)
    state = opt.init(x)
    hist, n_eval = [], 0
    v, g = value_and_grad(x)
    n_eval += 1
    q_scale = max(abs(float(v)), 1.0)            # scales the gradient of a user-given optimizer
    q_first = -float(v)
    for k in range(steps):
        hist.append(-float(v))
        gn = g / jnp.maximum(jnp.max(jnp.abs(g)), 1e-300) if optimizer is None else g / q_scale
        upd, state = opt.update(gn, state, x)
        x = project(optax.apply_updates(x, upd))
        v, g = value_and_grad(x)
        n_eval += 1
        if len(hist) > 5 and abs(hist[-1] - hist[-6]) <= tol * abs(hist[-1]):
            break
    hist.append(-float(v))
    d_final = np.asarray(x * d0j)
    r_final = rotor_of(jnp.asarray(d_final))
    return OptimisationResult(
        elements=elements, d_initial=d0, d_final=d_final, q_initial=q_first, q_final=hist[-1],
        mass_initial=m_init, mass_final=float(r_final.shaft_mass), mass_limit=m_max, history=np.asarray(hist),
        n_evaluations=n_eval, wall_time=time.perf_counter() - t0, rotor_initial=rotor0, rotor_final=r_final)
