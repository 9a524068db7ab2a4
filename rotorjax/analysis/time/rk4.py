"""Explicit fixed-step classical Runge-Kutta (RK4) step for second-order systems.

Hassan 2000 section 3.11.c (eq. 3.66-3.71) integrates ``M x'' + C x' + K x = F(t)``
with ``g_i = dt x''_i`` (the accelerations at four stages) and

    x1 = x0 + dt (x0' + (g1 + g2 + g3) / 6),     x1' = x0' + (g1 + 2 g2 + 2 g3 + g4) / 6,

which is the classical RK4 applied to the first-order system ``(x, x')``
(the extracted equations are partly garbled; this is the standard scheme,
e.g. Kreyszig, *Advanced Engineering Mathematics*, section 21.3, Runge-Kutta-
Nystrom form). Stages sit at ``t``, ``t + dt/2`` (twice) and ``t + dt``.

Stability: on the imaginary axis RK4 is stable for ``|lambda dt| <= 2 sqrt(2)
~ 2.83``; the engine refuses ``dt * w_max > 2.8`` with ``w_max`` the highest
undamped natural frequency of the model (see :func:`rotorjax.transient`).

That check ignores damping: a film bearing's damping (``C / m ~ 1e5-1e6 1/s``) gives fast real
eigenvalues ``lambda`` far outside RK4's stability region while ``dt * w_max`` looks safe, and RK4 then
returns a bounded but wrong orbit.  :func:`rk4_step_in_doubt` therefore also checks the full damped
spectrum of the model linearised at the initial state (bearings, gyroscopics and the autodiff ``K, C`` of
every nonlinear element): the step is in doubt when a non-growing mode (``Re lambda <= 0``) has RK4
amplification ``|R(dt lambda)| > 1``, ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24`` (Butcher 2016, *Numerical
Methods for ODEs*, sec. 32), i.e. the integrator would grow a mode that decays; the transient then
reports ``RESULTS.inaccurate_step``.
"""
from __future__ import annotations

import numpy as np

from ...model.assembly import assemble
from .ports import port_matrix

__all__ = ["rk4_step", "RK4_LIMIT", "highest_frequency", "linearised_eigenvalues", "rk4_amplification",
           "rk4_step_in_doubt"]

#: largest ``dt * w_max`` accepted (RK4 is stable up to 2 sqrt(2) ~ 2.83 for undamped modes)
RK4_LIMIT = 2.8


def rk4_step(state, t, h, accel, angle_at):
    """One RK4 step of ``q'' = accel(t, q, v, theta)`` from ``state = (q, v, theta)``.

    Parameters
    ----------
    accel : callable ``(t, q, v, theta) -> q''``
    angle_at : callable ``(t, tau, theta_t) -> theta(t + tau)``

    Returns
    -------
    (q1, v1, theta1, a0)
        ``a0`` is the acceleration at the start of the step (first stage).
    """
    q, v, th = state
    hh = 0.5 * h
    th_h = angle_at(t, hh, th)
    th_1 = angle_at(t, h, th)
    k1 = accel(t, q, v, th)
    v2 = v + hh * k1
    k2 = accel(t + hh, q + hh * v, v2, th_h)
    v3 = v + hh * k2
    k3 = accel(t + hh, q + hh * v2, v3, th_h)
    v4 = v + h * k3
    k4 = accel(t + h, q + h * v3, v4, th_1)
    q1 = q + h * v + (h * h / 6.0) * (k1 + k2 + k3)
    v1 = v + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return q1, v1, th_1, k1


def highest_frequency(rotor, elements=(), speed=0.0, basis=None, q0=None, t=0.0):
    """Highest undamped natural frequency [rad/s] of the (reduced) model, elements linearised at ``q0``.

    The symmetric part of ``K(speed) + U K_e U^T`` against ``M`` (generalised
    eigenproblem, negative eigenvalues ignored); ``K_e = -dF/dd`` of each
    element at its displacement in ``q0`` (zero velocity). Used for the
    explicit-step stability check.
    """
    import scipy.linalg
    s = assemble(rotor, speed)
    M, K = np.asarray(s.M), np.asarray(s.K)
    elements = tuple(e.bind(rotor) for e in elements)
    if elements:
        U = port_matrix(rotor, elements)
        d = U.T @ (np.zeros(rotor.n_dof) if q0 is None else np.asarray(q0))
        Ke = [np.asarray(e.linearize(d[2 * i:2 * i + 2], (0.0, 0.0), speed, t)[0]) for i, e in enumerate(elements)]
        K = K + U @ scipy.linalg.block_diag(*Ke) @ U.T
    if basis is not None:
        T = np.asarray(basis)
        M, K = T.T @ M @ T, T.T @ K @ T
    lam = scipy.linalg.eigh(0.5 * (K + K.T), 0.5 * (M + M.T), eigvals_only=True)
    return float(np.sqrt(max(float(np.max(lam)), 0.0)))


def linearised_eigenvalues(rotor, elements=(), speed=0.0, basis=None, q0=None, v0=None, t=0.0):
    """Eigenvalues of the state matrix of the model linearised at ``(q0, v0)`` (numpy, concrete inputs).

    ``[[0, I], [-M^-1 K, -M^-1 D]]`` with ``K = K(speed) + U K_e U^T`` and ``D = C + speed G + U C_e U^T``,
    ``K_e, C_e`` the autodiff linearisation of each nonlinear element at its state (``linearize``).
    """
    import scipy.linalg
    s = assemble(rotor, speed)
    M, K = np.asarray(s.M), np.asarray(s.K)
    D = np.asarray(s.C) + float(speed) * np.asarray(s.G)
    elements = tuple(e.bind(rotor) for e in elements)
    if elements:
        U = port_matrix(rotor, elements)
        d = U.T @ (np.zeros(rotor.n_dof) if q0 is None else np.asarray(q0))
        v = U.T @ (np.zeros(rotor.n_dof) if v0 is None else np.asarray(v0))
        KC = [e.linearize(d[2 * i:2 * i + 2], v[2 * i:2 * i + 2], speed, t) for i, e in enumerate(elements)]
        K = K + U @ scipy.linalg.block_diag(*[np.asarray(k) for k, _ in KC]) @ U.T
        D = D + U @ scipy.linalg.block_diag(*[np.asarray(c) for _, c in KC]) @ U.T
    if basis is not None:
        T = np.asarray(basis)
        M, K, D = T.T @ M @ T, T.T @ K @ T, T.T @ D @ T
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    return np.linalg.eigvals(A)


def rk4_amplification(z):
    """RK4 amplification factor ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24`` of ``y' = lambda y``, ``z = dt lambda``."""
    z = np.asarray(z)
    return 1 + z * (1 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)))


def rk4_step_in_doubt(lam, dt):
    """``(in_doubt, lam_worst, dt_max)`` for RK4 at step ``dt`` on the linearised eigenvalues ``lam``.

    In doubt when a non-growing mode (``Re lambda <= 0``) has ``|R(dt lambda)| > 1``.  ``dt_max`` is the
    largest step keeping every such mode inside the stability region (bisection on the worst mode).
    """
    lam = np.asarray(lam)
    lam = lam[np.real(lam) <= 0]
    if lam.size == 0:
        return False, 0.0, np.inf
    amp = np.abs(rk4_amplification(dt * lam))
    worst = lam[int(np.argmax(amp))]
    lo, hi = 0.0, 4.0 / max(float(np.max(np.abs(lam))), 1e-300)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if np.all(np.abs(rk4_amplification(mid * lam)) <= 1 + 1e-12) else (lo, mid)
    return bool(np.max(amp) > 1 + 1e-12), complex(worst), lo
