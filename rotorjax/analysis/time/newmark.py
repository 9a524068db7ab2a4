"""Implicit Newmark-beta step with Newton iterations on the nonlinear port forces.

Newmark (1959); the predictor/corrector form used here is the standard one
(Geradin & Rixen, *Mechanical Vibrations*, 2015, section 7.3; Zheng et al. 2021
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
``jax.linearize`` (forward mode, two tangents: it is block diagonal) and is
wrapped in ``jax.lax.custom_root``,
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


def small_solve(J, r):
    """``J^-1 r`` (``r`` a vector or a matrix) for a small dense ``J``: Gauss-Jordan with partial pivoting, unrolled.

    Used for the port Newton systems (``p`` = 2 per element): unrolled
    elementwise code vectorises across a ``vmap`` batch, where LAPACK's getrf
    is called once per matrix (measured 20 % of a vmapped bifurcation step on
    CPU). Larger systems go to :func:`jax.numpy.linalg.solve`.
    """
    p = J.shape[0]
    if p > 8:
        return jnp.linalg.solve(J, r)
    vec = r.ndim == 1
    A = jnp.concatenate([J, r[:, None] if vec else r], axis=1)
    rows = jnp.arange(p)
    for i in range(p):
        piv = i + jnp.argmax(jnp.abs(A[i:, i]))
        swap = jnp.where(rows == i, piv, jnp.where(rows == piv, i, rows))
        A = A[swap]
        A = A.at[i].set(A[i] / A[i, i])
        A = A - jnp.where((rows != i)[:, None], A[:, i:i + 1] * A[i][None, :], 0.0)
    return A[:, p] if vec else A[:, p:]


def _block_jacobian(g, x):
    """``g(x)`` and its 2x2 diagonal blocks ``(n_e, 2, 2)`` from two forward-mode tangents.

    Each element's force depends on its own two port coordinates only, so the
    Jacobian of the stacked forces is block diagonal and the tangents
    ``(1, 0, 1, 0, ...)`` and ``(0, 1, 0, 1, ...)`` recover every block at once
    (column colouring), whatever the number of elements.
    """
    n = x.shape[0] // 2
    e = jnp.tile(jnp.eye(2), (1, n))                        # (2, p): the two colour tangents
    gx, lin = jax.linearize(g, x)
    cols = jax.vmap(lin)(e)                                 # (2, p): row j = column j of every block
    return gx, jnp.transpose(cols.reshape(2, n, 2), (1, 2, 0))


def newton_ports(g, base, S, guess, atol, rtol, maxiter, ratio=None):
    """Solve ``d = base + S g(d)`` by Newton's method, differentiable by implicit differentiation.

    ``g`` maps stacked port coordinates ``(2 n_e,)`` to stacked element
    forces; element ``i``'s force depends on its ports ``2i, 2i+1`` only (the
    plug-in contract of :class:`rotorjax.forces.ForceElement`), so the
    Jacobian ``I - S g'(d)`` is formed from two tangents (:func:`_block_jacobian`),
    once, at the guess (simplified Newton). Where that stops contracting,
    full Newton takes over; with ``ratio`` (port coordinates -> clearance
    ratios, ``>= 1`` outside the film) its updates are halved until every
    journal stays inside its clearance (at most 12 halvings).
    Returns ``(d, converged)``; ``converged`` is False when the estimated
    error (a length, from the last update and the observed contraction) did
    not fall below ``atol + rtol |d|`` within ``maxiter`` iterations or became
    non-finite.
    """
    p = guess.shape[0]
    eye = jnp.eye(p)
    Sb = S.reshape(p, p // 2, 2)

    def resid(d):
        return d - base - S @ g(d)

    def newton(f, x0):
        # simplified Newton (Hairer & Wanner, Solving ODEs II, 1996, section IV.8): the Jacobian is formed
        # once per step at the predictor and its inverse reused; stop when the error estimate
        # theta/(1 - theta) |dx|, theta = |dx_k| / |dx_k-1| the observed contraction (ibid. eq. 8.10), or |dx|
        # on the first iteration, is below atol + rtol |x|. Where the frozen Jacobian stops contracting (a
        # journal near its clearance), full Newton restarts from the guess. Both phases run in ONE while loop
        # that evaluates the forces with their Jacobian blocks once per iteration (phase 0: simplified, 1:
        # full, 2: done): the force code appears once in the compiled program instead of three times.
        def tol(x):
            return atol + rtol * jnp.max(jnp.abs(x))

        def jac(blocks):
            return eye - jnp.einsum("pej,ejk->pek", Sb, blocks).reshape(p, p)

        def cond_simplified(it, x, ndx, err):
            return (it < maxiter) & (err > tol(x)) & jnp.isfinite(ndx) & ~jnp.isposinf(err)

        def cond_full(it, x, ndx, err):
            return (it < maxiter) & (err > tol(x)) & jnp.isfinite(ndx)

        def line_search(x, x1):
            # halve the update until every journal stays inside its clearance (at most 12 halvings)
            def halve(_, lam):
                return jnp.where(jnp.max(ratio(x + lam * (x1 - x))) >= 1.0, 0.5 * lam, lam)
            return jax.lax.fori_loop(0, 12, halve, jnp.ones(()))

        def body(c):
            phase, it, x, ndx, _, Jinv = c
            full = phase == 1
            gx, blocks = _block_jacobian(g, x)
            Jx = small_solve(jac(blocks), eye)
            Jinv = jnp.where(full | (it == 0), Jx, Jinv)     # simplified: the inverse at the guess (it == 0)
            dx = Jinv @ (x - base - S @ gx)
            ndx1 = jnp.max(jnp.abs(dx))
            theta = ndx1 / jnp.where(ndx > 0, ndx, 1.0)
            err = jnp.where((it > 0) & (theta < 1.0), theta / (1.0 - theta) * ndx1, ndx1)
            err = jnp.where(~full & (it > 0) & (theta >= 1.0), jnp.inf, err)     # not contracting: give up
            x1 = x - dx
            if ratio is not None:
                lam = jnp.where(full, line_search(x, x1), 1.0)
                x1 = x + lam * (x1 - x)
                err = jnp.where(lam < 1.0, jnp.maximum(err, tol(x) * 2.0), err)  # a cut step is no convergence
            it1 = it + 1
            # the simplified phase ends: converged -> done; otherwise full Newton from the guess
            end0 = ~full & ~cond_simplified(it1, x1, ndx1, err)
            restart = end0 & ~(err <= tol(x1))
            phase1 = jnp.where(end0, jnp.where(restart, 1, 2), phase)
            return (phase1, jnp.where(restart, 0, it1), jnp.where(restart, x0, x1),
                    jnp.where(restart, 0.0, ndx1).astype(x0.dtype), jnp.where(restart, jnp.inf, err), Jinv)

        def cond(c):
            phase, it, x, ndx, err, _ = c
            return (phase == 0) | ((phase == 1) & cond_full(it, x, ndx, err))

        c = jax.lax.while_loop(cond, body, (jnp.zeros((), int), jnp.zeros((), int), x0, jnp.zeros((), x0.dtype),
                                            jnp.asarray(jnp.inf, x0.dtype), jnp.zeros((p, p), x0.dtype)))
        _, _, x, _, err, _ = c
        ok = (err <= tol(x)) & jnp.all(jnp.isfinite(x))
        return x, ok.astype(float)          # float aux: custom_root's JVP rule rejects bool aux tangents

    def tangent_solve(fl, y):
        # LAPACK solve here, not small_solve: custom_root transposes this map for reverse mode, and the
        # unrolled elimination mixes J and y in one array (not transposable)
        J = jax.jacfwd(fl)(y)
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


def newmark_step(state, t1, h, beta, gamma, lin_solve, nl_force, U, newton_opts, ratio=None):
    """One Newmark step from ``state = (q, v, a, F_prev, dF_prev)`` to time ``t1``.

    ``dF_prev`` is the change of the element forces over the previous step;
    the Newton guess extrapolates it linearly (``F_prev + dF_prev``), which
    cuts the predictor error from ``O(h)`` to ``O(h^2)``.

    Parameters
    ----------
    lin_solve : callable ``(q~, v~, t1) -> (q_lin, AiU, S)``
        Linear part: ``A^-1 b`` and the port products at ``t1``.
    nl_force : callable ``(d, vd, t1) -> F`` or None
        Stacked element forces (p,) from port displacements/velocities.
    U : (m, p) port matrix (``p = 0`` without elements).
    newton_opts : (atol, rtol, maxiter)
    ratio : callable ``d -> (n_e,)``, optional
        Clearance ratios of the elements at port coordinates (keeps Newton
        iterates inside the films, :func:`newton_ports`).

    Returns
    -------
    (q1, v1, a1, F1, converged)
    """
    q, v, a, F_prev, dF_prev = state   # dF_prev = (dF_n, dF_n-1)
    qt = q + h * v + h * h * (0.5 - beta) * a
    vt = v + h * (1.0 - gamma) * a
    q_lin, AiU, S = lin_solve(qt, vt, t1)
    if nl_force is None:
        q1, F1, ok = q_lin, F_prev, jnp.asarray(True)
    else:
        c1 = gamma / (beta * h)
        dl, qtp, vtp = U.T @ q_lin, U.T @ qt, U.T @ vt

        def g(dp):
            return nl_force(dp, vtp + c1 * (dp - qtp), t1)

        dp, ok = newton_ports(g, dl, S, dl + S @ (F_prev + 2.0 * dF_prev[0] - dF_prev[1]), *newton_opts, ratio=ratio)
        F1 = nl_force(dp, vtp + c1 * (dp - qtp), t1)
        q1 = q_lin + AiU @ F1
    a1 = (q1 - qt) / (beta * h * h)
    v1 = vt + gamma * h * a1
    return q1, v1, a1, F1, ok
