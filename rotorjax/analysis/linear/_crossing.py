"""Where a tracked eigenvalue crosses a line: ``g = a Re(lambda) + b Im(lambda) - k Omega = 0``.

Brackets on a Campbell grid, refined by safeguarded Newton iteration (bisection when a step
leaves the bracket) with the exact ``d lambda / d Omega`` by first-order eigenvalue perturbation, the
mode followed by MAC. Critical speeds are ``a, b, k = 0, 1, order``,
the stability threshold ``1, 0, 0``.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import fast_compile_jit
from ..._pytree import StaticArray
from ...linalg import eigenvalue_slope
from ._eigen import RESIDUAL_TOL, full_model, refine_pairs
from ._modes import _RIGID_TOL as RIGID_TOL, _select as select, normalise, whirl_of
from ._tracking import fingerprint, mac, n_candidates
from .state_space import linear_model, node_xy_index, state_matrix

__all__ = ["refine", "refine_all", "refine_v", "refine_full", "refine_full_v", "brackets", "solve_brackets",
           "check_same_rotor", "NEWTON_ITERS"]


NEWTON_ITERS = 12


def _line(lam, dlam, s, a, b, k):
    """``g = a Re(lambda) + b Im(lambda) - k Omega`` and its slope from ``d lambda / d Omega``."""
    return a * jnp.real(lam) + b * jnp.imag(lam) - k * s, a * jnp.real(dlam) + b * jnp.imag(dlam) - k


def _safeguarded_step(s, lo, hi, g_lo, g, dg):
    """Shrink the bracket ``[lo, hi]`` by the sign of ``g`` at ``s``; Newton's step if it stays inside,
    else bisection. Returns ``(s_new, lo, hi, g_lo)``."""
    same = jnp.sign(g) == jnp.sign(g_lo)
    lo2, hi2, g_lo2 = jnp.where(same, s, lo), jnp.where(same, hi, s), jnp.where(same, g, g_lo)
    step = s - g / jnp.where(dg == 0, 1e-300, dg)
    inside = (step > lo2) & (step < hi2)
    return jnp.where(inside, step, 0.5 * (lo2 + hi2)), lo2, hi2, g_lo2


def refine(lm, lo, hi, s0, g_lo, ref, a, b, k, n_cand, ix, iy):
    """Safeguarded Newton on ``g = a Re(lambda) + b Im(lambda) - k Omega`` in [lo, hi] (``g_lo`` = g at lo).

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

    def body(_, c):
        s, lo, hi, g_lo, _, _, _, ref = c
        lam, dlam, shape, rigid = pick(s, ref)
        # the shape at s is also the reference of the next step's MAC
        return (*_safeguarded_step(s, lo, hi, g_lo, *_line(lam, dlam, s, a, b, k)), s, lam, rigid, shape)

    init = (s0, lo, hi, g_lo, s0, jnp.zeros((), complex), jnp.zeros((), bool), ref)
    *_, s, lam, rigid, shape = jax.lax.fori_loop(0, NEWTON_ITERS, body, init)
    whirl, _ = whirl_of(shape[:, None], jnp.asarray(ix), jnp.asarray(iy))
    return s, lam, rigid, whirl[0]


def refine_all(lm, lo, hi, s0, g_lo, ref, a, b, k, n_cand, ix, iy):
    """:func:`refine` vmapped over brackets, on a built linear model (its program is shared)."""
    ix, iy = np.asarray(ix), np.asarray(iy)
    f = jax.vmap(refine, in_axes=(None, 0, 0, 0, 0, 1, None, None, None, None, None, None))
    return f(lm, lo, hi, s0, g_lo, ref, a, b, k, n_cand, ix, iy)


refine_v = fast_compile_jit(refine_all, static_argnums=(9, 10, 11))


_FULL_STEPS = 3      # eigenpair Newton steps per crossing iterate on the full model (warm start: quadratic)


def refine_full(fm, lo, hi, s0, g_lo, lam0, x0, a, b, k, ix, iy):
    """The crossing on the full model of a large rotor, no dense eig: each iterate's eigenpair is refined by
    Newton's method on the banded quadratic eigenproblem (:func:`rotorjax.analysis.linear._eigen.refine_pairs`,
    warm-started from the previous iterate's pair), and ``d lambda / d Omega`` is that pair's implicit
    derivative (left eigenvector, Andrew, Chu & Lancaster 1993 eq. 2.4). Same safeguarded Newton as
    :func:`refine`; returns ``s, lam, rigid, whirl, residual``."""

    def pair(s, lam, x):
        f = lambda t: refine_pairs(fm, t, lam[None], x[:, None], steps=_FULL_STEPS)
        (l, v, r), (dl, _, _) = jax.jvp(f, (s,), (jnp.ones_like(s),))
        return l[0], v[:, 0], r[0], dl[0]

    def body(_, c):
        s, lo, hi, g_lo, lam, x = c
        lam, x, _, dlam = pair(s, lam, x)
        return (*_safeguarded_step(s, lo, hi, g_lo, *_line(lam, dlam, s, a, b, k)), lam, x)

    x0 = x0.astype(complex)
    s, _, _, _, lam, x = jax.lax.fori_loop(0, NEWTON_ITERS, body, (s0, lo, hi, g_lo, lam0.astype(complex), x0))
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
            rotor, *(jnp.asarray(pad(v)) for v in (lo, hi, s0, g0, lam0)), jnp.asarray(pad(ref.T).T),
            jnp.float64(a), jnp.float64(b), jnp.float64(k), StaticArray(ix), StaticArray(iy))
        ok = np.asarray(resid)[:nb] <= RESIDUAL_TOL
        if ok.all():
            return np.asarray(s)[:nb], np.asarray(lam)[:nb], np.asarray(rigid)[:nb], np.asarray(whirl)[:nb], j
    s, lam, rigid, whirl = refine_v(linear_model(rotor, basis), jnp.asarray(pad(lo)), jnp.asarray(pad(hi)),
                                    jnp.asarray(pad(s0)), jnp.asarray(pad(g0)), jnp.asarray(pad(ref.T).T),
                                    jnp.float64(a), jnp.float64(b), jnp.float64(k), n_cand, StaticArray(ix),
                                    StaticArray(iy))
    return np.asarray(s)[:nb], np.asarray(lam)[:nb], np.asarray(rigid)[:nb], np.asarray(whirl)[:nb], j


def check_same_rotor(where, rotor, basis, res):
    """Refuse a Campbell result computed for another rotor or basis (same topology, other numbers)."""
    fp = getattr(res, "fingerprint", None)
    if fp is None:
        return
    mine = fingerprint(rotor, basis)
    if mine is not None and mine != fp:
        raise ValueError(f"{where}: this Campbell result was computed for another rotor (or another basis) "
                         "than the one passed; recompute it with rotorjax.campbell(rotor, ...)")
