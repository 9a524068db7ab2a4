"""Banded LU with partial pivoting in JAX, and the bandwidth-reducing ordering that feeds it.

A finite-element rotor couples only neighbouring nodes: in node order its matrices are banded with a
half-bandwidth of 7 (an element joins 8 DOFs).  Pedestals, inter-shaft bearings and nodal elements add
couplings far from the diagonal; a reverse Cuthill-McKee ordering (Cuthill & McKee 1969; George 1971),
computed once per topology from the static sparsity pattern, brings them back into a narrow band.

Storage (LAPACK-like, by rows): ``ab[r, j] = A[r, r - kl + j]`` for ``j = 0 .. kl + ku`` (zero outside the
matrix).  :func:`lu_factor` is Gaussian elimination with partial pivoting restricted to the ``kl``
sub-diagonals, as LAPACK ``?gbtrf`` (Golub & Van Loan 2013, Alg. 4.3.5 with row interchanges): the upper
factor then has bandwidth ``kl + ku``.  It runs as one ``lax.scan`` over the columns carrying a dense
``(kl + 1) x (kl + ku + 1)`` window, so the cost is ``O(n kl (kl + ku))`` per matrix instead of ``O(n^3)``,
the program is small (it compiles in a fraction of a second) and it ``vmap``s over a batch of matrices
(each step then works on the whole batch).  Everything is differentiable (the pivot choice is piecewise
constant); an exactly singular matrix gives non-finite solutions, never an exception.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

__all__ = ["rcm_order", "bandwidth", "band_indices", "to_band", "lu_factor", "lu_solve", "band_matvec",
           "column_abs_sums"]


# --------------------------------------------------------------------------- ordering (static, numpy)
def rcm_order(n, rows, cols):
    """Reverse Cuthill-McKee permutation of a symmetric sparsity pattern.

    Parameters
    ----------
    n : int
        Matrix size.
    rows, cols : int arrays
        Coordinates of the structurally non-zero entries (either triangle or both).

    Returns
    -------
    perm : (n,) int array; ``A[perm][:, perm]`` has a small bandwidth.
    """
    rows, cols = np.asarray(rows, dtype=int).ravel(), np.asarray(cols, dtype=int).ravel()
    adj = [set() for _ in range(n)]
    for r, c in zip(rows, cols):
        if r != c:
            adj[r].add(c)
            adj[c].add(r)
    deg = np.array([len(a) for a in adj])
    seen = np.zeros(n, bool)
    order = []
    while len(order) < n:
        # start each connected component at a vertex of minimum degree (George & Liu 1981, sec. 4.3.1)
        rest = np.flatnonzero(~seen)
        start = int(rest[np.argmin(deg[rest])])
        seen[start] = True
        queue = [start]
        while queue:
            v = queue.pop(0)
            order.append(v)
            nbrs = sorted((u for u in adj[v] if not seen[u]), key=lambda u: (deg[u], u))
            for u in nbrs:
                seen[u] = True
            queue.extend(nbrs)
    return np.asarray(order[::-1], dtype=int)


def bandwidth(rows, cols, perm=None):
    """``(kl, ku)``: lower and upper bandwidth of the pattern (after ``perm`` if given)."""
    rows, cols = np.asarray(rows, dtype=int).ravel(), np.asarray(cols, dtype=int).ravel()
    if perm is not None:
        inv = np.empty_like(perm)
        inv[perm] = np.arange(perm.size)
        rows, cols = inv[rows], inv[cols]
    d = cols - rows
    return int(max(0, -d.min(initial=0))), int(max(0, d.max(initial=0)))


def band_indices(n, kl, ku, rows, cols):
    """Band positions ``(r, j)`` of matrix entries ``(rows, cols)`` (``j = col - row + kl``).

    Raises ``ValueError`` if an entry lies outside the band.
    """
    rows, cols = np.asarray(rows, dtype=int), np.asarray(cols, dtype=int)
    j = cols - rows + kl
    if np.any((j < 0) | (j > kl + ku)):
        raise ValueError("band_indices: entry outside the band")
    return rows, j


def to_band(A, kl, ku):
    """Band storage of a dense ``(n, n)`` matrix (a gather with static indices; traceable)."""
    n = A.shape[-1]
    r = np.arange(n)[:, None]
    c = r - kl + np.arange(kl + ku + 1)[None, :]
    ok = (c >= 0) & (c < n)
    vals = A[..., r, np.where(ok, c, 0)]
    return jnp.where(ok, vals, 0)


# --------------------------------------------------------------------------- factor and solve
def lu_factor(ab, kl, ku):
    """LU factors of a band matrix with partial pivoting.

    Parameters
    ----------
    ab : (n, kl + ku + 1) array (real or complex)
        Band storage ``ab[r, j] = A[r, r - kl + j]``.
    kl, ku : int
        Lower and upper bandwidth (static), ``kl >= 1``.

    Returns
    -------
    (piv, U, L)
        ``piv`` (n,) pivot row offsets within each step's window, ``U`` (n, kl + ku + 1) the rows of the
        upper factor (``U[k, c] = U_{k, k + c}``), ``L`` (n, kl) the multipliers of each step.
    """
    n, w = ab.shape
    if w != kl + ku + 1 or kl < 1:
        raise ValueError(f"lu_factor: band width {w} does not match kl={kl}, ku={ku} (kl >= 1)")
    # pad kl + 1 identity rows below (they never interact with the matrix: their entries lie in columns >= n)
    pad = jnp.zeros((kl + 1, w), ab.dtype).at[:, kl].set(1)
    abp = jnp.concatenate([ab, pad], axis=0)
    # initial window: rows 0..kl over columns 0..kl+ku; row i holds A[i, c] at band offset c - i + kl
    i = np.arange(kl + 1)[:, None]
    c = np.arange(w)[None, :]
    j = c - i + kl
    ok = (j >= 0) & (j < w)
    W0 = jnp.where(ok, abp[np.broadcast_to(i, ok.shape), np.where(ok, j, 0)], 0)

    def step(W, new_row):
        p = jnp.argmax(jnp.abs(W[:, 0]))
        top, prow = W[0], W[p]
        W = W.at[0].set(prow).at[p].set(top)
        l = W[1:, 0] / W[0, 0]
        rest = W[1:, 1:] - l[:, None] * W[0, 1:][None, :]
        Wn = jnp.concatenate([jnp.concatenate([rest, jnp.zeros((kl, 1), W.dtype)], axis=1), new_row[None]],
                             axis=0)
        return Wn, (p, W[0], l)

    _, (piv, U, L) = jax.lax.scan(step, W0, abp[kl + 1:kl + 1 + n])
    return piv, U, L


def lu_solve(factors, b, kl, ku):
    """Solve ``A x = b`` from :func:`lu_factor`'s factors; ``b`` is (n,) or (n, k)."""
    piv, U, L = factors
    n = U.shape[0]
    vec = b.ndim == 1
    B = b[:, None] if vec else b
    dtype = jnp.result_type(U.dtype, B.dtype)
    B = B.astype(dtype)
    k = B.shape[1]
    Bp = jnp.concatenate([B, jnp.zeros((kl + 1, k), dtype)], axis=0)

    def fwd(Wb, x):
        p, l, new = x
        top, prow = Wb[0], Wb[p]
        Wb = Wb.at[0].set(prow).at[p].set(top)
        y = Wb[0]
        rest = Wb[1:] - l[:, None].astype(dtype) * y[None, :]
        return jnp.concatenate([rest, new[None]], axis=0), y

    _, Y = jax.lax.scan(fwd, Bp[:kl + 1], (piv, L, Bp[kl + 1:kl + 1 + n]))
    m = kl + ku

    def bwd(Xn, x):
        u, y = x
        xk = (y - u[1:].astype(dtype) @ Xn) / u[0]
        return jnp.concatenate([xk[None], Xn[:-1]], axis=0), xk

    _, X = jax.lax.scan(bwd, jnp.zeros((m, k), dtype), (U, Y), reverse=True)
    return X[:, 0] if vec else X


def band_matvec(ab, x, kl, ku):
    """``A x`` for band storage ``ab`` and ``x`` (n,) or (n, k)."""
    n = ab.shape[0]
    vec = x.ndim == 1
    X = x[:, None] if vec else x
    c = np.arange(n)[:, None] - kl + np.arange(kl + ku + 1)[None, :]
    ok = (c >= 0) & (c < n)
    Xg = jnp.where(ok[:, :, None], X[np.where(ok, c, 0)], 0)          # (n, w, k)
    out = jnp.einsum("rj,rjk->rk", ab, Xg)
    return out[:, 0] if vec else out


def column_abs_sums(ab, kl, ku):
    """``sum_r |A[r, c]|`` for every column ``c`` (the 1-norm is their maximum)."""
    n = ab.shape[0]
    c = np.arange(n)[:, None] - kl + np.arange(kl + ku + 1)[None, :]
    ok = (c >= 0) & (c < n)
    return jax.ops.segment_sum(jnp.where(ok, jnp.abs(ab), 0).ravel(), np.where(ok, c, 0).ravel(),
                               num_segments=n)
