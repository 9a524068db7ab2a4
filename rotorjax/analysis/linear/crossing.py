"""Where a tracked eigenvalue crosses a line: the one eigenvalue-crossing root module of rotorjax.

A crossing is a root ``s*`` of ``g(s) = a Re(lambda_j(s)) + b Im(lambda_j(s)) - k s`` where ``lambda_j`` is a
tracked eigenvalue of a state matrix ``A(s, theta)`` and ``s`` the crossing parameter: critical speeds are
``a, b, k = 0, 1, order`` in the speed, the stability threshold ``1, 0, 0`` in the speed, the threshold leakage
``q*`` (:mod:`rotorjax.design.leakage`) ``1, 0, 0`` in the cross-coupling. This module holds, once:

* :func:`line`: ``g`` and its slope from ``d lambda / d s``, the slope by first-order eigenvalue perturbation
  (:func:`rotorjax.linalg.eigenvalue_slope`);
* :func:`newton`: the Newton loop, safeguarded by a bracket (bisection when a step leaves it) when one is
  known, else guarded (a zero or non-finite slope keeps the iterate), a fixed number of steps or a tolerance;
* :func:`crossing_root`: the implicit derivative of a root (one custom JVP, ``d s* = -(dg/dtheta) / (dg/ds)``
  with ``d lambda_j = u_j^T dA v_j``), so Newton loops stay primal-only programs;
* :func:`root_result`: the :data:`rotorjax.RESULTS` code of a root;
* the grid side for the analyses: :func:`brackets` on a Campbell grid and :func:`solve_brackets`, which
  refines them with the mode followed by MAC (:func:`refine`, :func:`refine_full` on large rotors).

A documented internal module: :mod:`rotorjax.design` builds its differentiable roots on it.
"""
from __future__ import annotations

import functools

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import fast_compile_jit
from ..._pytree import StaticArray
from ..._results import RESULTS
from ...linalg import eigenvalue_slope
from ._eigen import RESIDUAL_TOL, full_model, refine_pairs
from ._modes import _RIGID_TOL as RIGID_TOL, _select as select, normalise, whirl_of
from ._tracking import fingerprint, mac, n_candidates
from .state_space import linear_model, node_xy_index, state_matrix

__all__ = ["line", "bracketed_step", "guarded_step", "newton", "crossing_root", "root_result", "ROOT_TOL",
           "refine", "refine_all", "refine_v", "refine_full", "refine_full_v", "brackets", "solve_brackets",
           "check_same_rotor", "NEWTON_ITERS"]


NEWTON_ITERS = 12     # Newton steps of a crossing refined from a Campbell bracket


# ----------------------------------------------------------------------------------------------- the root
def line(lam, dlam, s, a, b, k):
    """``g = a Re(lambda) + b Im(lambda) - k s`` and its slope ``dg/ds`` from ``d lambda / d s``."""
    return a * jnp.real(lam) + b * jnp.imag(lam) - k * s, a * jnp.real(dlam) + b * jnp.imag(dlam) - k


def bracketed_step(s, lo, hi, g_lo, g, dg):
    """Shrink the bracket ``[lo, hi]`` by the sign of ``g`` at ``s``; Newton's step if it stays inside,
    else bisection. Returns ``(s_new, lo, hi, g_lo)``."""
    same = jnp.sign(g) == jnp.sign(g_lo)
    lo2, hi2, g_lo2 = jnp.where(same, s, lo), jnp.where(same, hi, s), jnp.where(same, g, g_lo)
    step = s - g / jnp.where(dg == 0, 1e-300, dg)
    inside = (step > lo2) & (step < hi2)
    return jnp.where(inside, step, 0.5 * (lo2 + hi2)), lo2, hi2, g_lo2


def guarded_step(s, g, dg):
    """Newton's step without a bracket; a zero or non-finite slope (or residual) keeps the iterate instead of
    producing NaN (the root is then judged by :func:`root_result`)."""
    ok = jnp.isfinite(g) & jnp.isfinite(dg) & (dg != 0)
    return s - jnp.where(ok, g / jnp.where(ok, dg, 1.0), 0.0)


def newton(evaluate, s0, aux0, max_iter, bracket=None, tol=None):
    """Newton's method on ``g(s) = 0``, safeguarded by a bracket when one is known.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(s, aux) -> (g, dg, aux)``: the residual at ``s``, its slope and the tracking state (the
        followed eigenvalue or mode shape, whatever the caller needs to pick the mode at the next step).
    s0 : scalar
        First iterate.
    aux0 : pytree
        Tracking state before the first evaluation.
    max_iter : int
        Iteration cap (static).
    bracket : (lo, hi, g_lo), optional
        An interval holding a sign change and ``g(lo)``: steps that leave it are replaced by bisection
        (:func:`bracketed_step`). None: :func:`guarded_step`.
    tol : float, optional
        Stop when a step is below ``tol`` relative to the iterate, or the bracket narrower than ``tol / 10``
        relative. None: exactly ``max_iter`` steps (a ``fori_loop``).

    Returns
    -------
    s : the iterate after the last step
    aux : the tracking state of the last evaluation (at the iterate before ``s``)
    """
    if bracket is None:
        lo, hi, g_lo = jnp.zeros_like(s0), jnp.zeros_like(s0), jnp.zeros_like(s0)
    else:
        lo, hi, g_lo = bracket

    def body(c):
        s, lo, hi, g_lo, _, n, aux = c
        g, dg, aux = evaluate(s, aux)
        if bracket is None:
            s_new = guarded_step(s, g, dg)
        else:
            s_new, lo, hi, g_lo = bracketed_step(s, lo, hi, g_lo, g, dg)
        return s_new, lo, hi, g_lo, jnp.abs(s_new - s), n + 1, aux

    init = (s0, lo, hi, g_lo, jnp.full_like(s0, jnp.inf), 0, aux0)
    if tol is None:
        out = jax.lax.fori_loop(0, max_iter, lambda _, c: body(c), init)
    else:
        def more(c):
            s, lo, hi, _, ds, n, _ = c
            go = (n < max_iter) & (ds > tol * jnp.abs(s))
            return go if bracket is None else go & (hi - lo > tol / 10 * hi)
        out = jax.lax.while_loop(more, body, init)
    return out[0], out[-1]


def nearest(w, lam):
    """Index of the eigenvalue in ``w`` nearest ``lam``."""
    return jnp.argmin(jnp.abs(w - lam))


@functools.partial(jax.custom_jvp, nondiff_argnums=(0, 1, 2, 3, 4))
def crossing_root(solve, matrix, a, b, k, theta, guess):
    """A crossing ``(s*, lambda_j(s*))`` with its implicit derivative w.r.t. ``theta``.

    Parameters
    ----------
    solve : callable
        ``solve(theta, guess) -> (s, lam)``: the primal root (a :func:`newton` loop); ``theta`` and ``guess``
        reach it without derivatives.
    matrix : callable
        ``matrix(theta, s) -> A``, the state matrix whose eigenvalue crosses the line.
    a, b, k : float
        The line (static).
    theta : pytree
        Parameters (traced, differentiable).
    guess : pytree
        Seed of ``solve`` (no derivative flows through it).

    Notes
    -----
    ``d s* = -(dg/dtheta . dtheta) / (dg/ds)`` (implicit function theorem) and
    ``d lambda_j = dlambda_j/dtheta + dlambda_j/ds d s*``, where ``d lambda_j = u_j^T dA v_j`` with ``u_j^T``
    row ``j`` of ``V^{-1}`` (Lancaster 1964; the rule of :func:`rotorjax.linalg.eig` for a simple eigenvalue):
    only the state matrix is differentiated, not the eigendecomposition. ``j`` is the eigenvalue at ``s*``
    nearest the root's ``lam``. For a repeated eigenvalue it is the diagonal of ``V^{-1} dA V`` in LAPACK's
    basis: exact for perturbations that keep the eigenvalue repeated
    (see :func:`rotorjax.design.eigenvalues_at`).
    """
    sg = jax.lax.stop_gradient
    return solve(sg(theta), sg(guess))


@crossing_root.defjvp
def _crossing_root_jvp(solve, matrix, a, b, k, primals, tangents):
    theta, guess = primals
    dtheta, _ = tangents
    s, lam = crossing_root(solve, matrix, a, b, k, theta, guess)
    w, V = jnp.linalg.eig(matrix(theta, s))
    j = nearest(w, lam)
    v = V[:, j]
    u = jnp.linalg.solve(V.T, jnp.zeros(w.shape, V.dtype).at[j].set(1.0))    # row j of V^{-1}

    def g_of(th, t):
        # u^T A v equals lambda_j at the root (u^T v = 1) and is linear in A: its tangent is u^T dA v
        lam_lin = u @ (matrix(th, t).astype(V.dtype) @ v)
        return a * jnp.real(lam_lin) + b * jnp.imag(lam_lin) - k * t, lam_lin

    (_, _), (dg_p, dlam_p) = jax.jvp(lambda th: g_of(th, s), (theta,), (dtheta,))
    (_, _), (dg_s, dlam_s) = jax.jvp(lambda t: g_of(theta, t), (s,), (jnp.ones_like(s),))
    ds = -dg_p / dg_s
    return (s, lam), (ds, dlam_p + dlam_s * ds)


#: a root counts as converged when its residual is below this fraction of the eigenvalue's size
ROOT_TOL = 1e-8


def root_result(s, lam, a, b, k, xp=jnp):
    """:data:`rotorjax.RESULTS` code of a root: ``nonfinite`` or ``max_iterations_reached``
    (residual above :data:`ROOT_TOL` relative), else ``successful`` (traceable; ``xp=np`` for host arrays)."""
    g = a * xp.real(lam) + b * xp.imag(lam) - k * s
    fin = xp.isfinite(s) & xp.isfinite(lam)
    small = xp.abs(g) <= ROOT_TOL * xp.maximum(xp.abs(lam) + xp.abs(k * s), 1.0)
    return xp.where(~fin, int(RESULTS.nonfinite),
                    xp.where(small, int(RESULTS.successful), int(RESULTS.max_iterations_reached))).astype(xp.int32)


# ----------------------------------------------------------------------------- crossings on a Campbell grid
def refine(lm, lo, hi, s0, g_lo, ref, a, b, k, n_cand, ix, iy):
    """Safeguarded Newton on ``g = a Re(lambda) + b Im(lambda) - k Omega`` in [lo, hi] (``g_lo`` = g at lo):
    :func:`newton` with the bracket, the mode followed by MAC against the last evaluated shape.

    The slope comes from first-order eigenvalue perturbation, ``d lambda_j / d Omega = (V^{-1} A'(Omega) V)_jj``
    (Lancaster 1964; Wilkinson 1965, section 2.8) with one LU solve per step, instead of differentiating the
    eigendecomposition: the refined roots are returned as numbers (never differentiated; the differentiable
    roots are :mod:`rotorjax.design.sensitivity`), and a Newton loop without the eig derivative rule compiles
    in a fraction of the time. ``a, b, k`` are traced, so critical speeds of every order and the threshold
    speed share one compiled program, which holds one eigendecomposition (in the loop): the root returned is
    the last point evaluated, with its eigenvalue and shape.
    """

    def pick(s, ref):
        A, dA = jax.jvp(lambda t: state_matrix(lm, t), (s,), (jnp.ones_like(s),))
        w, V = jnp.linalg.eig(A)
        idx, _ = select(w, n_cand)
        q = V[:lm.n, idx]
        q = normalise(q if lm.T is None else lm.T.astype(q.dtype) @ q)
        j = jnp.argmax(mac(ref[:, None], q)[0])
        col = idx[j]
        dlam = eigenvalue_slope(V, dA, col)
        rigid = jnp.abs(w[col]) < RIGID_TOL * jnp.sqrt(jnp.max(jnp.abs(A)))
        return w[col], dlam, q[:, j], rigid

    def evaluate(s, aux):
        lam, dlam, shape, rigid = pick(s, aux[3])
        # the shape at s is also the reference of the next step's MAC
        return (*line(lam, dlam, s, a, b, k), (s, lam, rigid, shape))

    aux0 = (s0, jnp.zeros((), complex), jnp.zeros((), bool), ref)
    _, (s, lam, rigid, shape) = newton(evaluate, s0, aux0, NEWTON_ITERS, bracket=(lo, hi, g_lo))
    whirl, _ = whirl_of(shape[:, None], jnp.asarray(ix), jnp.asarray(iy))
    return s, lam, rigid, whirl[0]


def refine_all(lm, lo, hi, s0, g_lo, ref, a, b, k, n_cand, ix, iy):
    """:func:`refine` vmapped over brackets, on a built linear model (its program is shared)."""
    ix, iy = np.asarray(ix), np.asarray(iy)
    f = jax.vmap(refine, in_axes=(None, 0, 0, 0, 0, 1, None, None, None, None, None, None))
    return f(lm, lo, hi, s0, g_lo, ref, a, b, k, n_cand, ix, iy)


refine_v = fast_compile_jit(refine_all, static_argnums=(9, 10, 11))


_FULL_STEPS = 3      # eigenpair Newton steps per crossing iterate on the full model (warm start: quadratic)


@jax.jit
def _full_pair(fm, s, lam, x):
    """One pair refined at speed ``s`` from ``(lam, x)`` and its speed derivative ``d lambda / d Omega``. A jit
    of its own: the Newton loop and the final evaluation of :func:`refine_full` share one traced program
    (tracing it twice cost 0.8 s of the first 50-element ``critical_speeds``)."""
    f = lambda t: refine_pairs(fm, t, lam[None], x[:, None], steps=_FULL_STEPS)
    (l, v, r), (dl, _, _) = jax.jvp(f, (s,), (jnp.ones_like(s),))
    return l[0], v[:, 0], r[0], dl[0]


def refine_full(fm, lo, hi, s0, g_lo, lam0, x0, a, b, k, ix, iy):
    """The crossing on the full model of a large rotor, no dense eig: each iterate's eigenpair is refined by
    Newton's method on the banded quadratic eigenproblem (:func:`rotorjax.analysis.linear._eigen.refine_pairs`,
    warm-started from the previous iterate's pair), and ``d lambda / d Omega`` is that pair's implicit
    derivative (left eigenvector, Andrew, Chu & Lancaster 1993 eq. 2.4). Same safeguarded Newton as
    :func:`refine`; returns ``s, lam, rigid, whirl, residual``."""
    pair = functools.partial(_full_pair, fm)

    def evaluate(s, aux):
        lam, x, _, dlam = pair(s, *aux)
        return (*line(lam, dlam, s, a, b, k), (lam, x))

    s, (lam, x) = newton(evaluate, s0, (lam0.astype(complex), x0.astype(complex)), NEWTON_ITERS,
                         bracket=(lo, hi, g_lo))
    lam, x, resid, _ = pair(s, lam, x)
    whirl, _ = whirl_of(normalise(x[:, None]), jnp.asarray(ix), jnp.asarray(iy))
    return s, lam, jnp.abs(lam) < 1e-6 * jnp.abs(lam0), whirl[0], resid


def refine_full_all(rotor, lo, hi, s0, g_lo, lam0, x0, a, b, k, ix, iy):
    """:func:`refine_full` vmapped over brackets (``x0`` is ``(n, n_brackets)``)."""
    fm = full_model(rotor)
    f = jax.vmap(refine_full, in_axes=(None, 0, 0, 0, 0, 0, 1, None, None, None, None, None))
    return f(fm, lo, hi, s0, g_lo, lam0, x0, a, b, k, np.asarray(ix), np.asarray(iy))


refine_full_v = fast_compile_jit(refine_full_all, static_argnums=(10, 11))


PAD = 8      # brackets are padded to a multiple of this to limit recompilation


def brackets(speeds, g):
    """Grid intervals (i, j) where ``g[:, j]`` changes sign (zero at a node counts once)."""
    out = []
    for j in range(g.shape[1]):
        gj = g[:, j]
        for i in range(len(speeds) - 1):
            if gj[i] == 0 or (gj[i] < 0) != (gj[i + 1] < 0) and gj[i + 1] != 0:
                out.append((i, j))
    return out


def solve_brackets(rotor, res, basis, brackets, a, b, k):
    """Refine the crossings of ``brackets`` (grid interval, tracked mode) of a Campbell result ``res``:
    ``(speed, eigenvalue, rigid, whirl, mode, result code)`` arrays, or None without brackets."""
    if not brackets:
        return None
    ix, iy = node_xy_index(rotor)
    m = rotor.n_dof if basis is None else basis.shape[1]
    n_cand = n_candidates(m, res.wd.shape[1])
    sp = np.asarray(res.speeds)
    g = a * np.real(np.asarray(res.eigenvalues)) + b * np.imag(np.asarray(res.eigenvalues)) - k * sp[:, None]
    i = np.array([p[0] for p in brackets])
    j = np.array([p[1] for p in brackets])
    lo, hi = sp[i], sp[i + 1]
    g0, g1 = g[i, j], g[i + 1, j]
    s0 = np.where(g1 != g0, lo - g0 * (hi - lo) / np.where(g1 != g0, g1 - g0, 1.0), 0.5 * (lo + hi))
    s0 = np.clip(s0, lo, hi)
    ref = np.asarray(res.modes)[i, :, j].T
    nb = len(brackets)
    npad = -nb % PAD
    pad = lambda x: np.concatenate([x, np.repeat(x[-1:], npad, axis=0)], axis=0)
    if basis is None and getattr(res, "method", None) == "refine":
        # a large model (the sweep was refined on the full model): no dense eig in the crossing either
        lam0 = np.asarray(res.eigenvalues)[i, j]
        s, lam, rigid, whirl, resid = refine_full_v(
            rotor, *(pad(v) for v in (lo, hi, s0, g0, lam0)), pad(ref.T).T,
            np.float64(a), np.float64(b), np.float64(k), StaticArray(ix), StaticArray(iy))
        ok = np.asarray(resid)[:nb] <= RESIDUAL_TOL
        if ok.all():
            return _roots(s, lam, rigid, whirl, j, nb, a, b, k)
    # host (numpy) arguments: a jit takes them as they are (jnp.asarray would compile a copy per shape)
    s, lam, rigid, whirl = refine_v(linear_model(rotor, basis), *(pad(v) for v in (lo, hi, s0, g0)), pad(ref.T).T,
                                    np.float64(a), np.float64(b), np.float64(k), n_cand, StaticArray(ix),
                                    StaticArray(iy))
    return _roots(s, lam, rigid, whirl, j, nb, a, b, k)


def _roots(s, lam, rigid, whirl, j, nb, a, b, k):
    """The first ``nb`` refined roots as numpy arrays, with each root's :func:`root_result` code."""
    s, lam = np.asarray(s)[:nb], np.asarray(lam)[:nb]
    code = root_result(s, lam, a, b, k, xp=np)      # numpy twin: host arrays, no XLA program
    return s, lam, np.asarray(rigid)[:nb], np.asarray(whirl)[:nb], j, code


def check_same_rotor(where, rotor, basis, res):
    """Refuse a Campbell result computed for another rotor or basis (same topology, other numbers)."""
    fp = getattr(res, "fingerprint", None)
    if fp is None:
        return
    mine = fingerprint(rotor, basis)
    if mine is not None and mine != fp:
        raise ValueError(f"{where}: this Campbell result was computed for another rotor (or another basis) "
                         "than the one passed; recompute it with rotorjax.campbell(rotor, ...)")
