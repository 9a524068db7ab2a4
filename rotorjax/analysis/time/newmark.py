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

Full Newton on that small system (from the last step's port displacements)
uses the Jacobian of ``F`` from ``jax.linearize`` at every iterate (forward
mode, two tangents: it is block diagonal) and is wrapped in
``jax.lax.custom_root``, so forward- and reverse-mode derivatives of a step
are those of the exact discrete solution (implicit function theorem), not of
the iterations. Elements with a warm start (the finite bearing's cavitation
set, :meth:`rotorjax.forces.ForceElement.stateful_force`) get it from the
previous iterate and step; the step's forces are those of the last iterate
(no extra evaluation).
``beta = 1/4, gamma = 1/2`` (average acceleration) is unconditionally stable
and conserves the energy of undamped linear systems; ``gamma > 1/2`` adds
numerical damping.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp

from ..._autodiff import known_value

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


def _block_jacobian(g, x, state):
    """``g(x, state) = (F, state1)``: ``F``, its 2x2 diagonal blocks ``(n_e, 2, 2)`` and ``state1``, from two tangents.

    Each element's force depends on its own two port coordinates only, so the
    Jacobian of the stacked forces is block diagonal and the tangents
    ``(1, 0, 1, 0, ...)`` and ``(0, 1, 0, 1, ...)`` recover every block at once
    (column colouring), whatever the number of elements. ``state`` is the
    elements' warm start (no derivatives).
    """
    n = x.shape[0] // 2
    e = jnp.tile(jnp.eye(2), (1, n))                        # (2, p): the two colour tangents
    gx, lin, state1 = jax.linearize(lambda y: g(y, state), x, has_aux=True)
    cols = jax.vmap(lin)(e)                                 # (2, p): row j = column j of every block
    return gx, jnp.transpose(cols.reshape(2, n, 2), (1, 2, 0)), state1


def _floats(tree, dtype):
    """Every leaf of ``tree`` as ``dtype`` (bool and int warm starts through custom_root and closure_convert)."""
    return jax.tree_util.tree_map(lambda a: jnp.asarray(a).astype(dtype), tree)


def _restore(tree, kinds):
    """Undo :func:`_floats`: leaves back to the dtypes ``kinds`` (a tree of dtypes; bool by ``> 0.5``)."""
    return jax.tree_util.tree_map(lambda a, k: (a > 0.5) if k == jnp.bool_ else a.astype(k), tree, kinds)


def newton_ports(g, base, S, guess, state, atol, rtol, max_iter, ratio=None):
    """Solve ``d = base + S g(d)`` by Newton's method, differentiable by implicit differentiation.

    ``g(d, state) -> (F, state1)`` maps stacked port coordinates ``(2 n_e,)``
    to stacked element forces, from the elements' warm start ``state``
    (:meth:`rotorjax.forces.ForceElement.stateful_force`; each iterate starts
    from the previous one's, the first from ``state``); element ``i``'s force
    depends on its ports ``2i, 2i+1`` only (the plug-in contract of
    :class:`rotorjax.forces.ForceElement`), so the
    Jacobian ``I - S g'(d)`` is formed from two tangents at every iterate
    (:func:`_block_jacobian`: the forces and their Jacobian blocks in one
    forward-mode pass, so full Newton costs what simplified Newton costs per
    iteration, with quadratic instead of linear convergence). With ``ratio``
    (port coordinates -> clearance ratios, ``>= 1`` outside the film) updates
    are halved until every journal stays inside its clearance (at most 12
    halvings).

    Returns ``(d, converged, F, state1, iterations)``: ``converged`` is False
    when the estimated error (a length, from the last update and the observed
    contraction) did not fall below ``atol + rtol |d|`` within ``max_iter``
    iterations or became non-finite; ``F`` is ``g(d)`` to first order in the
    last update (the forces of the last iterate carried to ``d`` by its
    Jacobian blocks; a value only, no derivatives: see
    :func:`rotorjax._autodiff.known_value`); ``state1`` the warm start of the
    last evaluation; ``iterations`` the number of force evaluations.
    """
    p = guess.shape[0]
    eye = jnp.eye(p)
    Sb = S.reshape(p, p // 2, 2)

    sg = jax.lax.stop_gradient
    state = jax.tree_util.tree_map(sg, state)
    # float leaves for custom_root's aux (bool / int tangents are rejected); converted back on return
    kinds = jax.tree_util.tree_map(lambda a: a.dtype, state)

    def resid(d):     # only differentiated (custom_root): any warm start gives the same converged forces
        return d - base - S @ g(d, state)[0]

    def newton(f, x0):
        # Newton's method; stop when the error estimate theta/(1 - theta) |dx|, theta = |dx_k| / |dx_k-1| the
        # observed contraction (Hairer & Wanner, Solving ODEs II, 1996, eq. IV.8.10), or |dx| on the first
        # iteration, is below atol + rtol |x|
        def tol(x):
            return atol + rtol * jnp.max(jnp.abs(x))

        def line_search(x, x1):
            # halve the update until every journal stays inside its clearance (at most 12 halvings)
            def cond(c):
                k, lam = c
                return (k < 12) & (jnp.max(ratio(x + lam * (x1 - x))) >= 1.0)
            return jax.lax.while_loop(cond, lambda c: (c[0] + 1, 0.5 * c[1]), (0, jnp.ones((), x.dtype)))[1]

        def body(c):
            it, x, ndx, _, _, st = c
            gx, blocks, st1 = _block_jacobian(g, x, _restore(st, kinds))
            J = eye - jnp.einsum("pej,ejk->pek", Sb, blocks).reshape(p, p)
            dx = small_solve(J, x - base - S @ gx)
            ndx1 = jnp.max(jnp.abs(dx))
            theta = ndx1 / jnp.where(ndx > 0, ndx, 1.0)
            err = jnp.where((it > 0) & (theta < 1.0), theta / (1.0 - theta) * ndx1, ndx1)
            lam = jnp.ones((), x.dtype)
            if ratio is not None:
                lam = line_search(x, x - dx)
                err = jnp.where(lam < 1.0, jnp.maximum(err, tol(x) * 2.0), err)  # a cut step is no convergence
            step = -lam * dx
            F1 = gx + jnp.einsum("ejk,ek->ej", blocks, step.reshape(-1, 2)).reshape(p)   # g(x1), first order
            return it + 1, x + step, ndx1, err, F1, _floats(st1, x.dtype)

        def cond(c):
            it, x, ndx, err, _, _ = c
            return (it < max_iter) & (err > tol(x)) & jnp.isfinite(ndx)

        it, x, _, err, F, st = jax.lax.while_loop(cond, body, (jnp.zeros((), int), x0, jnp.zeros((), x0.dtype),
                                                                jnp.asarray(jnp.inf, x0.dtype), jnp.zeros_like(x0),
                                                                _floats(state, x0.dtype)))
        ok = (err <= tol(x)) & jnp.all(jnp.isfinite(x))
        # float aux: custom_root's JVP rule rejects bool and int aux tangents
        return x, (ok.astype(x0.dtype), F, st, it.astype(x0.dtype))

    def tangent_solve(fl, y):
        # LAPACK solve here, not small_solve: custom_root transposes this map for reverse mode, and the
        # unrolled elimination mixes J and y in one array (not transposable)
        J = jax.jacfwd(fl)(y)
        return jnp.linalg.solve(J, y)

    x, (ok, F, st, it) = jax.lax.custom_root(resid, guess, newton, tangent_solve, has_aux=True)
    st = _restore(sg(st), kinds)
    return x, sg(ok) > 0.5, sg(F), st, sg(it).astype(int)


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
    """One Newmark step from ``state = (q, v, a, F_prev, S_prev)`` to time ``t1`` (``S_prev``: elements' warm start).

    The Newton guess for the port displacements is their value at the start
    of the step, ``U^T q``. Extrapolations do worse with stiff films: the
    average-acceleration method leaves the stiff film modes undamped, so the
    port velocity and acceleration ring from step to step, and predicting the
    forces (``d = U^T q_lin + S F~``, ``F~`` extrapolated; the film damping
    makes the force follow the ringing velocity) is worst. Measured on the
    40-element rotor of benchmarks/bearings.py on two finite bearings, Newton
    iterations per step: ``U^T q`` 2.5 (2.7 with the surrogate bearings),
    ``U^T (q + h v)`` 2.9, the Taylor predictor ``U^T (q + h v + h^2/2 a)`` 3.2
    (3.9), the quadratically extrapolated forces 21 (23) with simplified Newton.

    Parameters
    ----------
    lin_solve : callable ``(q~, v~, t1) -> (q_lin, AiU, S)``
        Linear part: ``A^-1 b`` and the port products at ``t1``.
    nl_force : callable ``(d, vd, t1, s) -> (F, s1)`` or None
        Stacked element forces (p,) from port displacements/velocities and the elements' warm start ``s``
        (:func:`rotorjax.analysis.time.ports.element_forces_stateful`).
    U : (m, p) port matrix (``p = 0`` without elements).
    newton_opts : (atol, rtol, max_iter)
    ratio : callable ``d -> (n_e,)``, optional
        Clearance ratios of the elements at port coordinates (keeps Newton
        iterates inside the films, :func:`newton_ports`).

    Returns
    -------
    (q1, v1, a1, F1, S1, converged, iterations)
        ``S1``: the warm start for the next step; ``iterations``: Newton iterations (force evaluations).
    """
    q, v, a, F_prev, S_prev = state
    qt = q + h * v + h * h * (0.5 - beta) * a
    vt = v + h * (1.0 - gamma) * a
    q_lin, AiU, S = lin_solve(qt, vt, t1)
    if nl_force is None:
        q1, F1, S1, ok, nit = q_lin, F_prev, S_prev, jnp.asarray(True), jnp.zeros((), int)
    else:
        c1 = gamma / (beta * h)
        dl, qtp, vtp = U.T @ q_lin, U.T @ qt, U.T @ vt

        def g(dp, s):
            return nl_force(dp, vtp + c1 * (dp - qtp), t1, s)

        guess = U.T @ q                                     # the last step's port displacements (docstring)
        dp, ok, Fk, S1, nit = newton_ports(g, dl, S, guess, S_prev, *newton_opts, ratio=ratio)
        # no film solve more: the last iterate's forces, with g's derivatives. The warm start goes in as a
        # float argument: closure_convert hoists only float tracers, a closed-over bool set would leak
        kinds = jax.tree_util.tree_map(lambda x: x.dtype, S1)
        S1f = _floats(S1, dp.dtype)
        gc, consts = jax.closure_convert(lambda x, sf: g(x, _restore(sf, kinds))[0], dp, S1f)
        F1 = known_value(gc, Fk, dp, S1f, *consts)
        q1 = q_lin + AiU @ F1
    a1 = (q1 - qt) / (beta * h * h)
    v1 = vt + gamma * h * a1
    return q1, v1, a1, F1, S1, ok, nit
