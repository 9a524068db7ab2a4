"""Periodic block-tridiagonal solve with diagonal off-diagonal blocks (the finite-volume film matrix).

Solves, for block rows ``i = 0 .. N-1`` (indices modulo ``N``, blocks of size ``m``),

    a_i * x_{i-1} + D_i x_i + c_i * x_{i+1} = r_i,

``a_i``, ``c_i`` (m,) vectors (diagonal coupling blocks: the circumferential
fluxes of one axial row), ``D_i`` (m, m). Block Gaussian elimination without
pivoting between blocks (the film matrices are block diagonally dominant
M-matrices or close to them), with the wrap-around unknown ``x_{N-1}`` kept as a
border (the cyclic Thomas algorithm, e.g. Navon, *Comput. Phys. Commun.* 1987,
in block form): forward sweep ``x_i = G_i - H_i x_{i+1} - E_i x_{N-1}``, back
substitution ``x_i = g_i + q_i x_{N-1}``, then one ``m x m`` solve for ``x_{N-1}``.

The elimination is split into a factorisation (:func:`cyclic_block_factor`:
the inverse Schur blocks ``S_i^-1``, ``H_i``, ``E_i``, ``q_i`` and the border
inverse, which do not depend on ``r``) and its application to right-hand sides
(:func:`cyclic_block_apply`: two scans of ``m x m`` matrix-vector products, any
number of right-hand sides at once). The small inverses are unrolled
Gauss-Jordan eliminations with partial pivoting (elementwise code: a LAPACK
call per block row costs more than the arithmetic at these sizes).
Cost ``O(N m^3)`` against ``O((N m)^3)`` dense; the scans keep the program size
independent of ``N``; differentiable (forward and reverse).
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

__all__ = ["cyclic_block_solve", "cyclic_block_factor", "cyclic_block_apply", "film_factor", "film_apply"]

# up to this many unknowns a dense LU (one LAPACK call) is as fast as the block sweeps. Measured on CPU inside a
# compiled loop (factor + solve; one film / a vmapped pair as in the transient engine): 24 unknowns 7 / 16 us
# dense vs 7 / 14 us block, 48: 41 / 44 vs 22 / 70 us, 72: 126 / 195 vs 32 / 85 us, 144: - / 470 vs - / 155 us
# (an earlier threshold of 200 came from timings of single eager calls, dominated by dispatch). Cost: the sweeps
# compile longer: benchmarks/bearings.py's direct-solve transient (72 unknowns) 1086 -> 3497 steps/s, compile
# 7.0 -> 9.6 s
DENSE_MAX = 48


def _inv(S):
    """``S^-1`` of a small (m, m) matrix: Gauss-Jordan with partial pivoting, unrolled (LAPACK above m = 8)."""
    m = S.shape[0]
    if m > 8:
        return jnp.linalg.inv(S)
    A = jnp.concatenate([S, jnp.eye(m, dtype=S.dtype)], axis=1)
    rows = jnp.arange(m)
    for i in range(m):
        if i < m - 1:                                   # partial pivoting among rows i .. m-1
            piv = i + jnp.argmax(jnp.abs(A[i:, i]))
            A = A[jnp.where(rows == i, piv, jnp.where(rows == piv, i, rows))]
        A = A.at[i].set(A[i] / A[i, i])
        A = A - jnp.where((rows != i)[:, None], A[:, i:i + 1] * A[i][None, :], 0.0)
    return A[:, m:]


def cyclic_block_factor(a, D, c):
    """Factorisation of the periodic block-tridiagonal matrix (module docstring); a tuple of arrays."""
    N, m = a.shape
    Si0 = _inv(D[0])
    H0, E0 = Si0 * c[0][None, :], Si0 * a[0][None, :]

    def fwd(carry, k):
        H, E = carry
        ai, Di, ci = k
        Si = _inv(Di - ai[:, None] * H)
        Hn, En = Si * ci[None, :], -(Si * ai[None, :]) @ E
        return (Hn, En), (Si, Hn, En)

    _, (Sis, Hs, Es) = jax.lax.scan(fwd, (H0, E0), (a[1:N - 1], D[1:N - 1], c[1:N - 1]))
    Sis = jnp.concatenate([Si0[None], Sis])        # rows 0 .. N-2
    Hs = jnp.concatenate([H0[None], Hs])
    Es = jnp.concatenate([E0[None], Es])
    qN2 = -(Hs[-1] + Es[-1])

    def bwd(q1, k):
        H, E = k
        q = -H @ q1 - E
        return q, q

    _, qs = jax.lax.scan(bwd, qN2, (Hs[:-1], Es[:-1]), reverse=True)
    qs = jnp.concatenate([qs, qN2[None]])           # rows 0 .. N-2
    SNi = _inv(D[N - 1] + a[N - 1][:, None] * qs[-1] + c[N - 1][:, None] * qs[0])
    return Sis, Hs, qs, SNi, a, c


def cyclic_block_apply(fac, r):
    """``x = A^-1 r`` from :func:`cyclic_block_factor`; ``r`` (N, m) or (N, m, k) (k right-hand sides)."""
    Sis, Hs, qs, SNi, a, c = fac
    vec = r.ndim == 2
    R = r[..., None] if vec else r
    N = R.shape[0]
    A_, C_ = a[:, :, None], c[:, :, None]
    G0 = Sis[0] @ R[0]

    def fwd(G, k):
        Si, ai, ri = k
        Gn = Si @ (ri - ai * G)
        return Gn, Gn

    _, Gs = jax.lax.scan(fwd, G0, (Sis[1:], A_[1:N - 1], R[1:N - 1]))
    Gs = jnp.concatenate([G0[None], Gs])            # rows 0 .. N-2

    def bwd(g1, k):
        G, H = k
        g = G - H @ g1
        return g, g

    _, gs = jax.lax.scan(bwd, Gs[-1], (Gs[:-1], Hs[:-1]), reverse=True)
    gs = jnp.concatenate([gs, Gs[-1][None]])
    xN = SNi @ (R[N - 1] - A_[N - 1] * gs[-1] - C_[N - 1] * gs[0])
    x = jnp.concatenate([gs + jnp.einsum("nij,jk->nik", qs, xN), xN[None]])
    return x[..., 0] if vec else x


def cyclic_block_solve(a, D, c, r):
    """Solve the periodic block-tridiagonal system (module docstring).

    Parameters
    ----------
    a, c : (N, m) couplings to the previous / next block row
    D : (N, m, m) diagonal blocks
    r : (N, m) right-hand side

    Returns
    -------
    x : (N, m)
    """
    return cyclic_block_apply(cyclic_block_factor(a, D, c), r)


def _dense(a, D, c):
    """The periodic block-tridiagonal matrix as a dense (N m, N m) array (one scatter at precomputed indices)."""
    N, m = a.shape
    n = N * m
    i = np.arange(N)[:, None] * m + np.arange(m)[None, :]                  # (N, m) row of each unknown
    rows = np.concatenate([np.repeat(i.reshape(-1), m), i.reshape(-1), i.reshape(-1)])
    cols = np.concatenate([np.repeat(i[:, None, :], m, axis=1).reshape(-1),      # D_k[r, s] at (k m + r, k m + s)
                           np.roll(i, -1, axis=0).reshape(-1), np.roll(i, 1, axis=0).reshape(-1)])
    vals = jnp.concatenate([D.reshape(-1), c.reshape(-1), a.reshape(-1)])
    return jnp.zeros(n * n, vals.dtype).at[rows * n + cols].add(vals).reshape(n, n)


def film_factor(a, D, c):
    """Factorisation of the film matrix: dense LU up to ``DENSE_MAX`` unknowns, else :func:`cyclic_block_factor`."""
    N, m = a.shape
    if N * m <= DENSE_MAX:
        return ("dense", jax.scipy.linalg.lu_factor(_dense(a, D, c)))
    return ("block", cyclic_block_factor(a, D, c))


def film_apply(fac, r):
    """``A^-1 r`` from :func:`film_factor`; ``r`` (N, m) or (N, m, k)."""
    kind, f = fac
    if kind == "block":
        return cyclic_block_apply(f, r)
    N, m = r.shape[:2]
    return jax.scipy.linalg.lu_solve(f, r.reshape(N * m, -1)).reshape(r.shape)
