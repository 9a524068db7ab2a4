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
"""
from __future__ import annotations

import functools

import jax
import jax.numpy as jnp

from ..analysis.linear import linear_model, state_matrix
from ..linalg import eig

__all__ = ["critical_speed", "threshold_speed", "eigenvalues_at"]

_ITERS = 10


def eigenvalues_at(rotor, speed, basis=None):
    """All state-space eigenvalues at ``speed`` (differentiable w.r.t. rotor and speed)."""
    return eig(state_matrix(linear_model(rotor, basis), speed))[0]


def _pick(w, target):
    """Index of the eigenvalue nearest ``target`` (upper half plane)."""
    d = jnp.abs(w - target) + jnp.where(jnp.imag(w) < 0, jnp.inf, 0.0)
    return jnp.argmin(d)


def _g(rotor, speed, basis, target, a, b, k):
    w = eigenvalues_at(rotor, speed, basis)
    j = _pick(jax.lax.stop_gradient(w), target)
    lam = w[j]
    return a * jnp.real(lam) + b * jnp.imag(lam) - k * speed, lam


def _newton(rotor, s0, lam0, basis, a, b, k):
    def body(_, c):
        s, lam = c
        (g, lam_new), (dg, _) = jax.jvp(lambda t: _g(rotor, t, basis, lam, a, b, k), (s,), (jnp.ones_like(s),))
        return s - g / dg, lam_new

    s, lam = jax.lax.fori_loop(0, _ITERS, body, (s0, lam0))
    return s, _g(rotor, s, basis, lam, a, b, k)[1]


@functools.partial(jax.custom_jvp, nondiff_argnums=(4, 5, 6))
def _root(rotor, basis, s0, lam0, a, b, k):
    s, lam = _newton(jax.lax.stop_gradient(rotor), s0, lam0, jax.lax.stop_gradient(basis), a, b, k)
    return s, lam


@_root.defjvp
def _root_jvp(a, b, k, primals, tangents):
    rotor, basis, s0, lam0 = primals
    drotor, dbasis, _, _ = tangents
    s, lam = _root(rotor, basis, s0, lam0, a, b, k)

    def g_of(r, bs, t):
        return _g(r, t, bs, lam, a, b, k)

    (_, _), (dg_p, dlam_p) = jax.jvp(lambda r, bs: g_of(r, bs, s), (rotor, basis), (drotor, dbasis))
    (_, _), (dg_s, dlam_s) = jax.jvp(lambda t: g_of(rotor, basis, t), (s,), (jnp.ones_like(s),))
    ds = -dg_p / dg_s
    return (s, lam), (ds, dlam_p + dlam_s * ds)


def critical_speed(rotor, seed, basis=None):
    """A critical speed as a differentiable function of the rotor's parameters.

    Parameters
    ----------
    rotor : Rotor
        Parameters may be traced (``jax.grad`` w.r.t. diameters, bearing coefficients, ...).
    seed : CriticalSpeed
        From ``campbell(..., harmonics=...).critical`` (or :func:`rotorjax.critical_speeds`)
        for a nearby design; fixes the mode and the harmonic ``k``.
    basis : array, optional
        Reduced basis (held fixed under differentiation).

    Returns
    -------
    speed : scalar [rad/s], the root of ``Im(lambda(Omega)) = k Omega`` near the seed,
        with ``d speed / d p = -(dg/dp) / (dg/dOmega)``.
    """
    s0 = jnp.asarray(seed.speed, dtype=float)
    lam0 = jnp.asarray(-seed.damping_ratio * seed.frequency + 1j * seed.frequency)
    return _root(rotor, basis, s0, lam0, 0.0, 1.0, float(seed.harmonic))[0]


def threshold_speed(rotor, seed, basis=None):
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
    if seed.status != "threshold":
        raise ValueError(f"threshold_speed.seed: needs a found threshold, got status {seed.status!r}")
    s0 = jnp.asarray(seed.speed, dtype=float)
    lam0 = jnp.asarray(1j * seed.whirl_frequency)
    return _root(rotor, basis, s0, lam0, 1.0, 0.0, 0.0)[0]
