"""Block-tridiagonal LU for complex (or real) matrices with a static sparsity pattern; vmappable.

A finite-element matrix of a rotor couples only neighbouring nodes; after a
reverse Cuthill-McKee ordering (Cuthill & McKee 1969; George 1971) of its DOFs
and a partition into equal blocks of ``b`` rows it is block tridiagonal

    A = tridiag(L_k, D_k, U_k),   D_k, L_k, U_k : (b, b).

The factorisation is the block Thomas algorithm (e.g. Golub & Van Loan 2013,
section 4.5.1): ``S_0 = D_0``, ``S_k = D_k - L_{k-1} S_{k-1}^{-1} U_{k-1}``, with
each ``S_k`` inverted by Gauss-Jordan elimination with partial pivoting (no
pivoting across blocks).  Cost ``O(n b^2)`` instead of ``O(n^3)``.

API (all functions are pure and ``vmap``-able; the layout is static, hashable):

* :func:`layout` (numpy, once per pattern): ordering and block size;
* :func:`to_blocks` dense ``(n, n)`` -> ``(D, L, U)`` blocks; :func:`from_blocks` back;
* :func:`matvec` ``A x`` on blocks; :func:`conj_transpose` blocks of ``A^H``;
* :func:`factor` ``(D, L, U)`` -> factors; :func:`solve` factors, ``b`` -> ``A^-1 b``;
* :func:`solve_once` blocks, ``b`` -> ``A^-1 b`` in one sweep (one right-hand side).

Vectors passed to :func:`matvec` / :func:`solve` are in the ORIGINAL ordering (length ``n``).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import jax
import jax.numpy as jnp

__all__ = ["Layout", "layout", "to_blocks", "from_blocks", "matvec", "conj_transpose", "factor", "solve",
           "solve_once"]


@dataclasses.dataclass(frozen=True)
class Layout:
    """Static block layout: ``perm`` (new position -> original index), block size ``b``, ``nb`` blocks."""

    perm: tuple
    b: int
    nb: int

    @property
    def n(self):
        return len(self.perm)

    @property
    def n_pad(self):
        return self.b * self.nb


def _block_cost(pattern_rows, pattern_cols, n, b):
    """Cost ``nb * b^3`` if the ordered pattern is block tridiagonal with blocks of ``b``, else inf."""
    if np.any(np.abs(pattern_rows // b - pattern_cols // b) > 1):
        return np.inf
    return -(-n // b) * float(b) ** 3


def layout(pattern):
    """Choose an ordering and block size for a square sparsity pattern.

    Parameters
    ----------
    pattern : (n, n) bool array (numpy)
        Structural non-zeros (made symmetric here).

    Returns
    -------
    Layout
        The cheaper of the natural order and the reverse Cuthill-McKee order, with the block size
        that minimises ``nb * b^3`` among those that make the matrix block tridiagonal.
    """
    import scipy.sparse
    import scipy.sparse.csgraph
    P = np.asarray(pattern, bool)
    n = P.shape[0]
    P = P | P.T | np.eye(n, dtype=bool)
    rcm = scipy.sparse.csgraph.reverse_cuthill_mckee(scipy.sparse.csr_matrix(P), symmetric_mode=True)
    best = None
    for perm in (np.arange(n), np.asarray(rcm)):
        inv = np.empty(n, int)
        inv[perm] = np.arange(n)
        r, c = np.nonzero(P)
        r, c = inv[r], inv[c]
        bw = int(np.max(np.abs(r - c))) if r.size else 0
        for b in range(1, max(bw, 1) + 1):
            cost = _block_cost(r, c, n, b)
            if best is None or cost < best[0]:
                best = (cost, tuple(int(i) for i in perm), b)
    _, perm, b = best
    return Layout(perm=perm, b=b, nb=-(-n // b))


def _gather_index(lay):
    """Static (row, col) indices into the padded permuted matrix for D, L, U blocks."""
    b, nb = lay.b, lay.nb
    k = np.arange(nb)[:, None, None]
    i = np.arange(b)[None, :, None]
    j = np.arange(b)[None, None, :]
    rows = k * b + i + 0 * j
    cols = k * b + j + 0 * i
    return rows, cols


def _padded(A, lay):
    """``A`` permuted and padded with the identity to ``(n_pad, n_pad)``."""
    p = np.asarray(lay.perm)
    Ap = A[..., p[:, None], p[None, :]]
    extra = lay.n_pad - lay.n
    if extra:
        Ap = jnp.pad(Ap, [(0, 0)] * (Ap.ndim - 2) + [(0, extra), (0, extra)])
        Ap = Ap.at[..., lay.n:, lay.n:].set(jnp.eye(extra, dtype=Ap.dtype))
    return Ap


def to_blocks(A, lay):
    """Dense ``(n, n)`` matrix (leading batch axes allowed) to block-tridiagonal ``(D, L, U)``.

    ``D``: (nb, b, b) diagonal blocks; ``L``: (nb - 1, b, b) sub-diagonal (``L[k]`` couples block
    ``k + 1`` to ``k``); ``U``: (nb - 1, b, b) super-diagonal. Entries outside the band are dropped
    (the caller guarantees they are zero by the pattern given to :func:`layout`).
    """
    Ap = _padded(A, lay)
    rows, cols = _gather_index(lay)
    b = lay.b
    D = Ap[..., rows, cols]
    L = Ap[..., rows[1:], cols[:-1]] if lay.nb > 1 else Ap[..., rows[:0], cols[:0]]
    U = Ap[..., rows[:-1], cols[1:]] if lay.nb > 1 else Ap[..., rows[:0], cols[:0]]
    del b
    return D, L, U


def from_blocks(D, L, U, lay):
    """Dense ``(n, n)`` matrix in the original ordering from blocks (inverse of :func:`to_blocks`)."""
    rows, cols = _gather_index(lay)
    A = jnp.zeros((lay.n_pad, lay.n_pad), D.dtype).at[rows, cols].set(D)
    if lay.nb > 1:
        A = A.at[rows[1:], cols[:-1]].set(L).at[rows[:-1], cols[1:]].set(U)
    inv = np.empty(lay.n, int)
    inv[np.asarray(lay.perm)] = np.arange(lay.n)
    return A[:lay.n, :lay.n][inv[:, None], inv[None, :]]


def _to_bvec(x, lay):
    xp = x[np.asarray(lay.perm)]
    xp = jnp.pad(xp, (0, lay.n_pad - lay.n))
    return xp.reshape(lay.nb, lay.b)


def _from_bvec(y, lay):
    inv = np.empty(lay.n, int)
    inv[np.asarray(lay.perm)] = np.arange(lay.n)
    return y.reshape(-1)[:lay.n][inv]


def matvec(blocks, x, lay):
    """``A x`` for blocks ``(D, L, U)`` and ``x`` of length ``n`` (original ordering)."""
    D, L, U = blocks
    xb = _to_bvec(x, lay)
    y = jnp.einsum("kij,kj->ki", D, xb)
    if lay.nb > 1:
        y = y.at[1:].add(jnp.einsum("kij,kj->ki", L, xb[:-1]))
        y = y.at[:-1].add(jnp.einsum("kij,kj->ki", U, xb[1:]))
    return _from_bvec(y, lay)


def conj_transpose(blocks):
    """Blocks of ``A^H`` from blocks of ``A``."""
    D, L, U = blocks
    h = lambda X: jnp.conj(jnp.swapaxes(X, -1, -2))
    return h(D), h(U), h(L)


def _mm(A, B):
    """Small matrix product as broadcast-multiply-sum (faster than batched ``dot`` for tiny blocks on CPU)."""
    if B.ndim == A.ndim - 1:
        return jnp.sum(A * B[..., None, :], axis=-1)
    return jnp.sum(A[..., :, :, None] * B[..., None, :, :], axis=-2)


def _inv_small(S):
    """Inverse of a small ``(b, b)`` matrix by Gauss-Jordan elimination with partial pivoting, unrolled
    over the (static) ``b`` columns (no LAPACK call and no gather: batched tiny inverses stay fast and
    cheap to compile under ``vmap``)."""
    b = S.shape[-1]
    A = jnp.concatenate([S, jnp.eye(b, dtype=S.dtype)], axis=-1)
    ar = np.arange(b)
    for c in range(b):
        col = jnp.where(ar >= c, jnp.abs(A[:, c]), -1.0)
        p = jnp.argmax(col)
        # swap rows c and p with a permutation product (one-hot rows)
        src = jnp.where(ar == c, p, jnp.where(ar == p, c, ar))
        Pm = (src[:, None] == ar[None, :]).astype(A.dtype)
        A = _mm(Pm, A)
        piv = A[c, c]
        rowc = A[c] / jnp.where(piv == 0, 1.0, piv)
        f = jnp.where(ar == c, 0.0, A[:, c])
        A = jnp.where((ar == c)[:, None], rowc[None, :], A - f[:, None] * rowc[None, :])
    return A[:, b:]


def _inv_nopivot(S):
    """Inverse of a small matrix by Gauss-Jordan elimination WITHOUT pivoting (4x cheaper than
    :func:`_inv_small`); for the Schur complements of block-diagonally dominant matrices such as
    ``lambda^2 M + lambda D + K`` of a beam model (callers check their residuals)."""
    b = S.shape[-1]
    A = jnp.concatenate([S, jnp.eye(b, dtype=S.dtype)], axis=-1)
    ar = np.arange(b)
    for c in range(b):
        rowc = A[c] / A[c, c]
        f = jnp.where(ar == c, 0.0, A[:, c])
        A = jnp.where((ar == c)[:, None], rowc[None, :], A - f[:, None] * rowc[None, :])
    return A[:, b:]


def solve_once(blocks, rhs, lay, pivot=False):
    """``A^-1 rhs`` in one forward elimination and one back substitution (no stored factors): the
    cheapest solve for a single right-hand side (the Newton steps of an eigenvalue refinement).

    ``pivot=False`` skips the partial pivoting inside the diagonal blocks (see :func:`_inv_nopivot`).
    """
    D, L, U = blocks
    inv = _inv_small if pivot else _inv_nopivot
    r = _to_bvec(rhs.astype(jnp.result_type(D.dtype, rhs.dtype)), lay)
    if lay.nb == 1:
        return _from_bvec(_mm(inv(D[0]), r[0])[None], lay)

    def fwd(carry, inp):
        Wp, zp = carry
        Dk, Lk, Uk, rk = inp
        Si = inv(Dk - _mm(Lk, Wp))
        z = _mm(Si, rk - _mm(Lk, zp))
        W = _mm(Si, Uk)
        return (W, z), (W, z)

    # every block in the one scan (L_{-1} = 0, U_{N-1} = 0): the unrolled inverse is traced once, not twice
    Lpad, Upad = _shifted(L, U)
    dt = jnp.result_type(D, L, U, r)
    _, (Ws, z) = jax.lax.scan(fwd, (jnp.zeros(D.shape[1:], dt), jnp.zeros(r.shape[1:], dt)), (D, Lpad, Upad, r))
    return _back_substitute(Ws[:-1], z, lay)


def _shifted(L, U):
    """``(L_{k-1}, U_k)`` for every block row ``k``: a zero block before ``L`` and after ``U``."""
    return jnp.concatenate([jnp.zeros_like(L[:1]), L]), jnp.concatenate([U, jnp.zeros_like(U[:1])])


def factor(blocks):
    """Block LU (block Thomas) of ``tridiag(L, D, U)``.

    Returns ``(Sinv, W, L)``: inverses of the Schur complements ``S_k``, ``W_k = S_k^-1 U_k`` and the
    sub-diagonal blocks. A singular ``S_k`` gives non-finite entries (check the solution).
    """
    D, L, U = blocks
    if D.shape[0] == 1:
        return _inv_small(D[0])[None], U, L

    def step(Wprev, inp):
        Dk, Lk, Uk = inp                         # D_k, L_{k-1}, U_k (L_{-1}, U_{N-1}: zeros)
        Si = _inv_small(Dk - _mm(Lk, Wprev))
        W = _mm(Si, Uk)
        return W, (Si, W)

    Lpad, Upad = _shifted(L, U)
    _, (Sis, Ws) = jax.lax.scan(step, jnp.zeros(D.shape[1:], jnp.result_type(D, L, U)), (D, Lpad, Upad))
    return Sis, Ws[:-1], L


def _back_substitute(W, z, lay):
    """Backward sweep of the block Thomas algorithm: ``x_{N-1} = z_{N-1}``, ``x_k = z_k - W_k x_{k+1}``."""
    def bwd(nxt, inp):
        Wk, zk = inp
        xk = zk - _mm(Wk, nxt)
        return xk, xk

    _, xs = jax.lax.scan(bwd, z[-1], (W, z[:-1]), reverse=True)
    return _from_bvec(jnp.concatenate([xs, z[-1:]]), lay)


def solve(fac, rhs, lay):
    """``A^-1 rhs`` for the factors of :func:`factor`; ``rhs`` of length ``n`` (original ordering)."""
    Sinv, W, L = fac
    r = _to_bvec(rhs.astype(jnp.result_type(Sinv.dtype, rhs.dtype)), lay)
    if lay.nb == 1:
        return _from_bvec((_mm(Sinv[0], r[0]))[None], lay)

    # forward: z_0 = S_0^-1 r_0, z_k = S_k^-1 (r_k - L_{k-1} z_{k-1})
    def fwd(prev, inp):
        Sik, Lk, rk = inp
        zk = _mm(Sik, rk - _mm(Lk, prev))
        return zk, zk

    Lpad = jnp.concatenate([jnp.zeros_like(L[:1]), L])
    _, z = jax.lax.scan(fwd, jnp.zeros(r.shape[1:], jnp.result_type(r, L)), (Sinv, Lpad, r))
    return _back_substitute(W, z, lay)
