"""Differentiable statistics for design under uncertainty, and reliability-based design.

With the samples held fixed (common random numbers), a Monte Carlo mean ``(1/n) sum_i f(d, x_i)`` is a
smooth function of the design ``d`` and ``jax.grad`` differentiates it exactly.  A failure probability
``P(g(d, X) < 0)`` is a mean of an indicator, whose derivative is zero almost everywhere; it is replaced
by a logistic smoothing ``sigma(-g / h)`` of width ``h`` (e.g. Wang, Wang & Zhang 2014, eq. 6, or the
sigmoid form of Taflanidis & Beck 2008), which tends to the indicator as ``h -> 0``.

:func:`rbdo` minimises a cost subject to ``P(g < 0) <= p_max`` with these exact gradients and scipy's
SLSQP (Kraft 1988; scipy is an optional dependency: ``pip install rotorjax[uq]``). The constraint is
imposed on ``log P`` (:func:`log_failure_probability`): far inside the safe region the smoothed ``P`` is
about ``exp(-g/h)`` and its slope vanishes in double precision, where ``log P ~ -g/h`` keeps a slope of
order ``1/h``. On ``P`` itself SLSQP stalled at the first step of the example of
``examples/rbdo_uncertain.py`` (P = 0 to 4 digits at the start, "positive directional derivative").
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from .._deprecate import renamed
from .._pytree import pytree_dataclass

__all__ = ["smooth_indicator", "expectation", "failure_probability", "log_failure_probability", "RBDOResult",
           "rbdo"]


def smooth_indicator(g, width):
    """Logistic approximation of the indicator of failure ``1[g < 0]``: ``1 / (1 + exp(g / width))``."""
    return jax.nn.sigmoid(-jnp.asarray(g) / width)


def _map(f, samples, batch_size):
    n = jax.tree_util.tree_leaves(samples)[0].shape[0]
    return jax.lax.map(f, samples, batch_size=min(batch_size, n))


def expectation(fn, design, samples, batch_size=64):
    """Sample mean of ``fn(design, params)`` over fixed ``samples`` (a pytree with a leading sample axis).

    Differentiable in ``design``; ``lax.map`` over batches bounds memory.
    """
    return jnp.mean(_map(lambda p: fn(design, p), samples, batch_size), axis=0)


def failure_probability(limit_state, design, samples, width, batch_size=64):
    """Smoothed ``P(limit_state(design, params) < 0)`` over fixed ``samples`` (differentiable in ``design``)."""
    return expectation(lambda d, p: smooth_indicator(limit_state(d, p), width), design, samples, batch_size)


def log_failure_probability(limit_state, design, samples, width, batch_size=64):
    """``log`` of :func:`failure_probability`, without underflow: ``logsumexp_i log sigma(-g_i / width) - log n``.

    Differentiable in ``design``, with a slope of order ``1 / width`` even where every sample is far from
    failure (there the plain probability and its gradient round to zero).
    """
    ls = _map(lambda p: jax.nn.log_sigmoid(-limit_state(design, p) / width), samples, batch_size)
    return jax.scipy.special.logsumexp(ls) - jnp.log(ls.shape[0])


@pytree_dataclass(static=("success", "message", "iterations"))
class RBDOResult:
    """Outcome of :func:`rbdo`: the design, its cost, smoothed and plain failure probabilities."""

    design: object
    cost: object
    probability: object
    probability_indicator: object
    success: bool
    message: str
    iterations: int


def rbdo(cost, limit_state, design0, samples, p_max, width, bounds=None, batch_size=64, max_iter=50, maxiter=None):
    """Minimise ``cost(design)`` subject to smoothed ``P(limit_state(design, X) < 0) <= p_max``.

    Parameters
    ----------
    cost : callable
        ``cost(design) -> scalar`` (e.g. the shaft mass), traceable.
    limit_state : callable
        ``limit_state(design, params) -> scalar``; failure where negative (e.g. a separation margin minus
        its requirement).
    design0 : (m,) array
    samples : pytree
        Fixed samples of the uncertain parameters (common random numbers for every design).
    p_max : float
        Bound on the failure probability.
    width : float
        Smoothing width of the indicator, in units of ``limit_state``.
    bounds : sequence of (low, high), optional
    batch_size : int
        Samples per batch of the failure probability.
    max_iter : int
        Iteration cap of SLSQP.
    maxiter : int, optional
        Deprecated name of ``max_iter``.

    Returns
    -------
    RBDOResult
    """
    max_iter = renamed("rbdo", "maxiter", maxiter, "max_iter", max_iter)
    try:
        from scipy.optimize import minimize
    except ImportError:       # pragma: no cover
        raise ImportError("rbdo needs scipy (pip install rotorjax[uq])") from None
    d0 = np.asarray(design0, dtype=float)
    if not 0.0 < p_max < 1.0:
        raise ValueError(f"rbdo: p_max must lie in (0, 1), got {p_max!r}")
    c_vg = jax.jit(jax.value_and_grad(lambda d: cost(d)))
    logp_vg = jax.jit(jax.value_and_grad(lambda d: log_failure_probability(limit_state, d, samples, width,
                                                                           batch_size)))
    # log P <= log p_max, in units of log p_max (numbers of order one for SLSQP)
    lp_max = float(np.log(p_max))
    cons = dict(type="ineq", fun=lambda d: float(logp_vg(jnp.asarray(d))[0] - lp_max) / lp_max,
                jac=lambda d: np.asarray(logp_vg(jnp.asarray(d))[1]) / lp_max)
    c0 = abs(float(c_vg(jnp.asarray(d0))[0])) or 1.0
    r = minimize(lambda d: float(c_vg(jnp.asarray(d))[0]) / c0, d0,
                 jac=lambda d: np.asarray(c_vg(jnp.asarray(d))[1]) / c0, method="SLSQP",
                 constraints=[cons], bounds=bounds, options=dict(maxiter=max_iter, ftol=1e-9))
    d = jnp.asarray(r.x)
    # smoothed and plain probabilities at the optimum in one program (one pass over the samples)
    def both(d, p):
        g = limit_state(d, p)
        return smooth_indicator(g, width), g < 0

    sm, ind = jax.jit(lambda d: _map(lambda p: both(d, p), samples, batch_size))(d)
    return RBDOResult(design=d, cost=c_vg(d)[0], probability=jnp.mean(sm), probability_indicator=jnp.mean(ind),
                      success=bool(r.success), message=str(r.message), iterations=int(r.nit))
