"""Exact sensitivities of critical speeds and the stability threshold speed.

Eigenvalue derivatives come from the left/right-eigenvector rule of
:func:`rotorjax.linalg.eig` (so ``jax.grad`` of any ``modal`` quantity is exact).
Quantities defined by an equation are differentiated implicitly:

* a critical speed ``Omega*`` solves ``g = Im(lambda_j(Omega, p)) - k Omega = 0``,
* the threshold speed ``Omega_t`` solves ``g = Re(lambda_j(Omega, p)) = 0``,

so ``d Omega*/dp = -(dg/dp) / (dg/dOmega)`` (implicit function theorem), with the
mode ``j`` the one followed from the seed.  The primal is a fixed number of
Newton steps started from a seed found by :func:`rotorjax.campbell` /
:func:`rotorjax.stability_threshold`; the mode is followed by continuity of the
eigenvalue.  Both functions work under ``jit``, ``vmap``, ``grad`` and ``jvp``.
:func:`track_critical_speed` is the same root seeded by numbers, for continuation.
At repeated eigenvalues (forward/backward pairs of an isotropic rotor) the
derivatives stay finite; what is exact there is set out in :func:`eigenvalues_at`.
"""
from __future__ import annotations

import functools

import numpy as np
import jax
import jax.numpy as jnp

from .._config import require_x64
from .._results import RESULTS, ResultError, message
from ..analysis.linear.crossing import ROOT_TOL, crossing_root, line, newton, root_result
from ..analysis.linear.state_space import linear_model, state_matrix
from ..linalg import eig, eigenvalue_slope

__all__ = ["critical_speed", "threshold_speed", "eigenvalues_at", "track_critical_speed", "root_result", "ROOT_TOL"]

_ITERS = 10


def eigenvalues_at(rotor, speed, basis=None):
    """All state-space eigenvalues at ``speed`` (differentiable w.r.t. rotor and speed).

    Parameters
    ----------
    rotor : Rotor
    speed : float
        Reference speed [rad/s] (traceable).
    basis : array, optional
        Reduced basis.

    Returns
    -------
    w : (2 m,) complex array, in LAPACK's order (not sorted).

    Notes
    -----
    Derivatives follow :func:`rotorjax.linalg.eig`.  At a repeated eigenvalue, e.g. the
    forward/backward pair of an isotropic rotor at zero speed, the derivative of one
    member of the pair is not defined (a perturbation may split the pair), but the
    rule is still finite, never NaN: it returns the diagonal of ``V^{-1} dA V`` in the
    eigenbasis LAPACK happened to return.  Two things are exact there: the sum (hence
    the mean) of the derivatives over the repeated group, which is the trace of the
    group's block and so basis-independent, and each member's derivative for a
    perturbation that keeps the eigenvalue repeated (one that keeps the rotor
    isotropic, such as a shaft diameter or a disk mass; it acts as a multiple of the
    identity on the group).  A perturbation that splits the pair (one bearing
    stiffness, or the speed through the gyroscopic terms) gets basis-dependent values
    for the individual members.
    """
    require_x64()
    return eig(state_matrix(linear_model(rotor, basis), speed))[0]


def _pick(w, target):
    """Index of the eigenvalue nearest ``target`` (upper half plane)."""
    d = jnp.abs(w - target) + jnp.where(jnp.imag(w) < 0, jnp.inf, 0.0)
    return jnp.argmin(d)


def _matrix(theta, speed):
    """The state matrix of ``theta = (rotor, basis)`` at ``speed``."""
    rotor, basis = theta
    return state_matrix(linear_model(rotor, basis), speed)


def _newton(a, b, k, theta, guess):
    """The primal root: :func:`rotorjax.analysis.linear.crossing.newton` (no bracket: the seed is a root of a
    nearby design) on ``g(Omega) = a Re(lambda) + b Im(lambda) - k Omega``, the mode followed as the eigenvalue
    nearest the last, the slope by first-order perturbation on the plain LAPACK eigendecomposition. The
    linear model is formed once, outside the loop; derivatives come from
    :func:`rotorjax.analysis.linear.crossing.crossing_root`.
    """
    rotor, basis = theta
    s0, lam0 = guess
    lm = linear_model(rotor, basis)

    def evaluate(s, lam):
        A, dA = jax.jvp(lambda t: state_matrix(lm, t), (s,), (jnp.ones_like(s),))
        w, V = jnp.linalg.eig(A)
        j = _pick(w, lam)
        g, dg = line(w[j], eigenvalue_slope(V, dA, j), s, a, b, k)
        return g, dg, jnp.where(jnp.isfinite(w[j]), w[j], lam)

    s, lam = newton(evaluate, s0, lam0, _ITERS)
    w = jnp.linalg.eigvals(state_matrix(lm, s))
    return s, w[_pick(w, lam)]


def _root(rotor, basis, s0, lam0, a, b, k):
    return crossing_root(functools.partial(_newton, a, b, k), _matrix, a, b, k, (rotor, basis), (s0, lam0))


# one compiled program per topology and line (a, b, k), reused by every later call (a Python loop over designs,
# central differences) and by the transformations of it (the JVP and transpose of a jitted call are cached)
_root_jit = jax.jit(_root, static_argnums=(4, 5, 6))


def critical_speed(rotor, seed, basis=None, throw=True):
    """A critical speed as a differentiable function of the rotor's parameters.

    Parameters
    ----------
    rotor : Rotor
        Parameters may be traced (``jax.grad`` w.r.t. diameters, bearing coefficients, ...).
    seed : CriticalSpeed
        From ``campbell(..., harmonics=...).critical`` (or :func:`rotorjax.critical_speeds`)
        for a nearby design; fixes the mode and the excitation line (its slope ``seed.order``:
        ``k`` for a harmonic of the reference speed, ``k |r|`` for one of a shaft with speed ratio ``r``).
    basis : array, optional
        Reduced basis (held fixed under differentiation).

    throw : bool
        Raise :class:`rotorjax.ResultError` (outside jit) when Newton did not converge or gave a
        non-finite root; under a transformation the root is returned unchecked
        (:func:`root_result` gives its code).

    Returns
    -------
    speed : scalar [rad/s], the root of ``Im(lambda(Omega)) = k Omega`` near the seed,
        with ``d speed / d p = -(dg/dp) / (dg/dOmega)``.

    Notes
    -----
    If the followed eigenvalue is repeated at the critical speed (forward and backward
    whirl coincide, as for an isotropic rotor without gyroscopic or rotating-damping
    terms), the derivative stays finite and is exact for parameters that keep the pair
    repeated; see :func:`eigenvalues_at`.
    """
    require_x64()
    s0 = jnp.asarray(seed.speed, dtype=float)
    lam0 = jnp.asarray(-seed.damping_ratio * seed.frequency + 1j * seed.frequency)
    k = float(getattr(seed, "order", seed.harmonic))
    s, lam = _root_jit(rotor, basis, s0, lam0, 0.0, 1.0, k)
    return _checked_root(s, lam, 0.0, 1.0, k, "critical_speed", throw)[0]


def _checked_root(s, lam, a, b, k, where, throw):
    """Raise :class:`rotorjax.ResultError` for a failed concrete root when ``throw``; return ``(s, lam)``."""
    if throw and not any(isinstance(x, jax.core.Tracer) for x in (s, lam)):
        code = int(root_result(s, lam, a, b, k))
        if code:
            raise ResultError(f"{where}: {message(code)} [result code {code}: {RESULTS.name(code)}]; Newton from the "
                              f"seed ended at {float(np.asarray(s)):.6g} rad/s with eigenvalue "
                              f"{complex(np.asarray(lam)):.6g}. Seed closer to the root, or pass throw=False.", code)
    return s, lam


def track_critical_speed(rotor, speed0, eigenvalue0, harmonic=1.0, basis=None, throw=True):
    """A critical speed and its eigenvalue, followed from a previous root (for continuation).

    Same root and implicit derivative as :func:`critical_speed`, but seeded by numbers
    (traceable) instead of a :class:`rotorjax.CriticalSpeed`, and also returning the
    eigenvalue at the root, so that a loop over slowly changing designs (e.g.
    :func:`rotorjax.design.optimise_diameters`) can seed each step with the last root.

    Parameters
    ----------
    rotor : Rotor
    speed0 : float
        Starting speed [rad/s] of the Newton iteration (no derivative flows through it).
    eigenvalue0 : complex
        Eigenvalue of the followed mode near ``speed0`` (upper half plane); the mode at
        each Newton step is the eigenvalue nearest the previous one.
    harmonic : float
        Excitation order ``k`` (static), 1 for synchronous.
    basis : array, optional

    Returns
    -------
    speed : scalar [rad/s], root of ``Im(lambda(Omega)) = k Omega``
    eigenvalue : complex scalar, the followed eigenvalue at ``speed`` (differentiable)
    """
    require_x64()
    s0 = jnp.asarray(speed0, dtype=float)
    lam0 = jnp.asarray(eigenvalue0, dtype=complex)
    return _checked_root(*_root_jit(rotor, basis, s0, lam0, 0.0, 1.0, float(harmonic)), 0.0, 1.0, float(harmonic),
                         "track_critical_speed", throw)


def threshold_speed(rotor, seed, basis=None, throw=True):
    """The stability threshold speed as a differentiable function of the rotor's parameters.

    Parameters
    ----------
    rotor : Rotor
    seed : ThresholdResult
        From :func:`rotorjax.stability_threshold` for a nearby design (status 'threshold').
    basis : array, optional

    Returns
    -------
    speed : scalar [rad/s], root of ``Re(lambda(Omega)) = 0`` for the destabilised mode.
    """
    require_x64()
    if seed.status != "threshold":
        raise ValueError(f"threshold_speed.seed: needs a found threshold, got status {seed.status!r}")
    s0 = jnp.asarray(seed.speed, dtype=float)
    lam0 = jnp.asarray(1j * seed.whirl_frequency)
    return _checked_root(*_root_jit(rotor, basis, s0, lam0, 1.0, 0.0, 0.0), 1.0, 0.0, 0.0, "threshold_speed", throw)[0]
