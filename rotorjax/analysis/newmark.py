"""Implicit Newmark-beta step with Newton iterations on the nonlinear port forces.

Newmark (1959); the predictor/corrector form used here is the standard one
(Geradin & Rixen, *Mechanical Vibrations*, 2015, section 7.3; paper 004
section 3 uses Newmark-beta with Newton-Raphson):

    q1 = q~ + beta h^2 a1,        q~ = q + h v + h^2 (1/2 - beta) a
    v1 = v~ + gamma h a1,         v~ = v + h (1 - gamma) a
    M a1 + D(W1) v1 + K(W1) q1 = f_lin(t1) + U F(U^T q1, U^T v1, W1, t1)

Eliminating ``a1, v1``:

    A q1 = b + U F,   A = M/(beta h^2) + gamma D/(beta h) + K,
    b = f_lin + (M/(beta h^2) + gamma D/(beta h)) q~ - D v~.

The nonlinear forces act only on the element ports ``d = U^T q`` (two
coordinates per element), so the step is solved *exactly* on those few
coordinates: with ``q_lin = A^-1 b`` and ``S = U^T A^-1 U``,

    d = U^T q_lin + S F(d, U^T v~ + gamma/(beta h) (d - U^T q~)),
    q1 = q_lin + A^-1 U F.

Newton's method on that small system uses the Jacobian of ``F`` from
``jax.linearize`` (forward mode) and is wrapped in ``jax.lax.custom_root``,
so forward- and reverse-mode derivatives of a step are those of the exact
discrete solution (implicit function theorem), not of the iterations.
``beta = 1/4, gamma = 1/2`` (average acceleration) is unconditionally stable
and conserves the energy of undamped linear systems; ``gamma > 1/2`` adds
numerical damping.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp

__all__ = ["newton_ports", "newmark_matrices", "newmark_step"]


def newton_ports(resid, guess, atol, rtol, maxiter):
    """Solve ``resid(d) = 0`` by Newton's method, differentiable by implicit differentiation.

    Returns ``(d, converged)``; ``converged`` is False when the residual (a
    length here) did not fall below ``atol + rtol |d|`` within ``maxiter``
    iterations or became non-finite.
    """
    p = guess.shape[0]
    eye = jnp.eye(p)

    def newton(f, x0):
        # converged when |resid| <= atol + rtol |x| (the residual is a length, like the update); the
        # Jacobian (forward mode, p tangents) is formed only when another update is needed, so a step from a
        # good predictor costs one linearisation and one plain evaluation
        def tol(x):
            return atol + rtol * jnp.max(jnp.abs(x))

        def cond(c):
            it, x, r = c
            return (it < maxiter) & (jnp.max(jnp.abs(r)) > tol(x)) & jnp.all(jnp.isfinite(r))

        def body(c):
            it, x, _ = c
            r, lin = jax.linearize(f, x)
            J = jax.vmap(lin, out_axes=1)(eye)
            x = x - jnp.linalg.solve(J, r)
            return it + 1, x, f(x)

        it, x, r = jax.lax.while_loop(cond, body, (jnp.zeros((), int), x0, f(x0)))
        ok = (jnp.max(jnp.abs(r)) <= tol(x)) & jnp.all(jnp.isfinite(x))
        return x, ok.astype(float)          # float aux: custom_root's JVP rule rejects bool aux tangents

    def tangent_solve(g, y):
        J = jax.jacfwd(g)(y)
        return jnp.linalg.solve(J, y)

    x, ok = jax.lax.custom_root(resid, guess, newton, tangent_solve, has_aux=True)
    return x, jax.lax.stop_gradient(ok) > 0.5


def newmark_matrices(M, K, D, U, h, beta, gamma):
    """Effective-matrix products for a constant-speed run (precomputed once).

    Returns a dict with ``AE = A^-1 (M/(beta h^2) + gamma D/(beta h))``,
    ``AD = A^-1 D``, ``AiU = A^-1 U``, ``S = U^T A^-1 U`` and ``Ai = A^-1``.
    """
    c0 = 1.0 / (beta * h * h)
    c1 = gamma / (beta * h)
    E = c0 * M + c1 * D
    A = E + K
    Ai = jnp.linalg.solve(A, jnp.eye(A.shape[0]))
    AiU = Ai @ U
    return dict(Ai=Ai, AE=Ai @ E, AD=Ai @ D, AiU=AiU, S=U.T @ AiU)


def newmark_step(state, t1, h, beta, gamma, lin_solve, nl_force, U, newton_opts):
    """One Newmark step from ``state = (q, v, a, F_prev)`` to time ``t1``.

    Parameters
    ----------
    lin_solve : callable ``(q~, v~, t1) -> (q_lin, AiU, S)``
        Linear part: ``A^-1 b`` and the port products at ``t1``.
    nl_force : callable ``(d, vd, t1) -> F`` or None
        Stacked element forces (p,) from port displacements/velocities.
    U : (m, p) port matrix (``p = 0`` without elements).
    newton_opts : (atol, rtol, maxiter)

    Returns
    -------
    (q1, v1, a1, F1, converged)
    """
    q, v, a, F_prev = state
    qt = q + h * v + h * h * (0.5 - beta) * a
    vt = v + h * (1.0 - gamma) * a
    q_lin, AiU, S = lin_solve(qt, vt, t1)
    if nl_force is None:
        q1, F1, ok = q_lin, F_prev, jnp.asarray(True)
    else:
        c1 = gamma / (beta * h)
        dl, qtp, vtp = U.T @ q_lin, U.T @ qt, U.T @ vt

        def resid(dp):
            return dp - dl - S @ nl_force(dp, vtp + c1 * (dp - qtp), t1)

        dp, ok = newton_ports(resid, dl + S @ F_prev, *newton_opts)
        F1 = nl_force(dp, vtp + c1 * (dp - qtp), t1)
        q1 = q_lin + AiU @ F1
    a1 = (q1 - qt) / (beta * h * h)
    v1 = vt + gamma * h * a1
    return q1, v1, a1, F1, ok
