"""Speed profiles for transients: constant speed, linear run-up/coast-down, a user function of time.

Each profile gives the reference speed ``W(t)`` [rad/s], its rate ``W'(t)`` and
the reference rotation angle ``theta(t) = int W dt`` (exact for constant and
linear profiles, 3-point Gauss-Legendre per step for a user function), used by
:mod:`rotorjax.analysis.time.transient` for the unbalance phase and the
speed-dependent gyroscopic and bearing terms.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._pytree import pytree_dataclass
from ..._validate import finite

__all__ = ["ConstantSpeed", "LinearRamp", "SpeedFunction", "angle_increment", "run_up", "coast_down", "as_profile"]

_GL3 = (np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)]), np.array([5.0, 8.0, 5.0]) / 9.0)


@pytree_dataclass(static=())
class ConstantSpeed:
    """Constant reference speed ``value`` [rad/s]."""

    value: object
    closed_form = True
    constant = True

    def speed(self, t):
        """``W(t)`` [rad/s]."""
        return self.value + 0.0 * t

    def accel(self, t):
        """``W'(t)`` [rad/s^2]."""
        return 0.0 * t

    def angle(self, t):
        """``int_0^t W`` [rad]."""
        return self.value * t


@pytree_dataclass(static=())
class LinearRamp:
    """Speed changing linearly from ``w0`` at ``t0`` to ``w1`` at ``t1``, constant outside (run-up, coast-down)."""

    w0: object
    w1: object
    t0: object
    t1: object
    closed_form = True
    constant = False

    def _rate(self):
        return (self.w1 - self.w0) / (self.t1 - self.t0)

    def speed(self, t):
        """``W(t)`` [rad/s]."""
        return self.w0 + self._rate() * (jnp.clip(t, self.t0, self.t1) - self.t0)

    def accel(self, t):
        """``W'(t)`` [rad/s^2] (zero outside the ramp)."""
        return jnp.where((t >= self.t0) & (t < self.t1), self._rate(), 0.0)

    def angle(self, t):
        """``int_0^t W`` [rad], exact (piecewise quadratic)."""
        tc = jnp.clip(t, self.t0, self.t1) - self.t0
        return (self.w0 * jnp.minimum(t, self.t0) + self.w0 * tc + 0.5 * self._rate() * tc**2
                + self.w1 * jnp.maximum(t - self.t1, 0.0))


@pytree_dataclass(static=("fun", "angle_fun"))
class SpeedFunction:
    """User profile ``fun(t) -> W`` (JAX-traceable); ``W'`` by ``jax.jacfwd``; optional antiderivative ``angle_fun``.

    Without ``angle_fun`` the angle is integrated step by step with 3-point
    Gauss-Legendre quadrature (exact for polynomial profiles up to degree 5
    within a step).
    """

    fun: object
    angle_fun: object = None
    constant = False

    @property
    def closed_form(self):
        """True when an antiderivative was given."""
        return self.angle_fun is not None

    def speed(self, t):
        """``W(t)`` [rad/s]."""
        return jnp.asarray(self.fun(t), dtype=float)

    def accel(self, t):
        """``W'(t)`` [rad/s^2] by forward-mode autodiff."""
        return jax.jacfwd(self.speed)(jnp.asarray(t, dtype=float))

    def angle(self, t):
        """The user antiderivative ``angle_fun(t)``."""
        return jnp.asarray(self.angle_fun(t), dtype=float)

    def increment(self, t, tau):
        """``int_t^{t+tau} W`` (3-point Gauss-Legendre)."""
        s, w = _GL3
        pts = t + 0.5 * tau * (1.0 + jnp.asarray(s))
        return 0.5 * tau * jnp.sum(jnp.asarray(w) * jax.vmap(self.speed)(pts))


def angle_increment(profile, t, tau):
    """``int_t^{t+tau} W`` for any profile."""
    if profile.closed_form:
        return profile.angle(t + tau) - profile.angle(t)
    return profile.increment(t, tau)


def run_up(w0, w1, t1, t0=0.0):
    """Linear run-up from ``w0`` [rad/s] at ``t0`` to ``w1`` at ``t1`` [s], constant afterwards.

    Returns
    -------
    LinearRamp
    """
    for n, v in (("w0", w0), ("w1", w1), ("t0", t0), ("t1", t1)):
        finite(f"run_up.{n}", v)
    if not any(isinstance(x, jax.core.Tracer) for x in (t0, t1)) and float(t1) <= float(t0):
        raise ValueError(f"run_up.t1: must be after t0 = {t0!r}, got {t1!r}")
    return LinearRamp(*(jnp.asarray(x, dtype=float) for x in (w0, w1, t0, t1)))


def coast_down(w0, w1, t1, t0=0.0):
    """Linear coast-down from ``w0`` at ``t0`` to ``w1 < w0`` at ``t1`` (a :func:`run_up` going down)."""
    return run_up(w0, w1, t1, t0)


def as_profile(speed):
    """A number (constant speed), a callable (:class:`SpeedFunction`) or a profile, as a profile."""
    if isinstance(speed, (ConstantSpeed, LinearRamp, SpeedFunction)):
        return speed
    if callable(speed):
        return SpeedFunction(speed)
    finite("transient.speed", speed)
    return ConstantSpeed(jnp.asarray(speed, dtype=float))
