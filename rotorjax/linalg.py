"""Differentiable non-symmetric eigendecomposition.

JAX's ``jnp.linalg.eig`` refuses derivatives.  :func:`eig` wraps it with a
``custom_jvp`` built from right and left eigenvectors (``W^H = V^{-1}``):

    d lambda_i = (V^{-1} dA V)_ii                             (simple eigenvalues)
    dV = V (F o (V^{-1} dA V)),  F_ij = 1 / (lambda_j - lambda_i)  (i != j)

(e.g. Magnus & Neudecker; Nelson, AIAA J. 14, 1976).

Repeated eigenvalues
--------------------
Eigenvalues closer than ``gap_tol * max(1, |lambda|)`` (``_GAP_TOL``) form a
*cluster*.  Inside a cluster ``c`` the eigenvalues are not differentiable; their
one-sided directional derivatives are the eigenvalues ``mu`` of the projected
derivative ``P_cc = (W_c^H dA V_c)`` (degenerate perturbation theory, e.g.
Kato, *Perturbation Theory for Linear Operators*, 1966, ch. II sec. 1.5;
Seyranian & Mailybaev 2003 eq. 2.12 for a semi-simple eigenvalue):

* **forward mode** (``jax.jvp``, ``jax.jacfwd``) returns exactly these
  one-sided derivatives (direction ``+dA``).  They are assigned to the cluster's
  outputs in a fixed order: the ``mu`` sorted by ``Re(conj(u) mu)`` (the
  derivative of ``|lambda|``, ``u = lambda/|lambda|``) go to the members sorted
  by ``(|lambda|, index)``.  So after sorting modes by ``|lambda|`` (as
  :func:`rotorjax.modal` does) the ``k``-th output of a cluster gets the
  ``k``-th smallest derivative of ``|lambda|``: the jvp is the right-hand
  derivative of the sorted eigenvalues.
* **reverse mode** (``jax.grad``, ``jax.vjp``, ``jax.jacrev``) cannot carry a
  direction-dependent value; every member of a cluster gets the *cluster mean*
  ``trace(P_cc) / |c|``, the derivative of the cluster's mean eigenvalue.  It
  lies between the smallest and the largest one-sided derivative (so within
  the one-sided finite-difference bounds), and equals the exact derivative for
  simple eigenvalues.  Second derivatives use the mean as well.

Eigenvector derivatives within a cluster, where they are undefined, are
dropped (``F_ij = 0``).  No NaN results.  The primal computation is a single
LAPACK ``geev``; the rule costs one LU solve (plus, in forward mode and only
when a cluster exists, one eigenvalue solve of the block-diagonal projected
derivative).
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
from jax.extend.core import Primitive
from jax.interpreters import ad, batching, mlir

__all__ = ["eig", "eigenvalue_slope"]

_GAP_TOL = 1e-9


@jax.custom_jvp
def _eig(A):
    """Eigenvalues and right eigenvectors of a real square matrix, differentiable.

    Parameters
    ----------
    A : (n, n) real array

    Returns
    -------
    w : (n,) complex eigenvalues
    V : (n, n) complex right eigenvectors (columns, unit 2-norm as LAPACK returns them)

    Notes
    -----
    Derivatives of repeated eigenvalues: see the module docstring (forward mode gives the one-sided
    directional derivatives, reverse mode the cluster mean).
    """
    w, V = jnp.linalg.eig(A)
    return w, V


def _clusters(w):
    """Same-cluster matrix (transitively closed) of eigenvalues closer than the gap tolerance."""
    diff = w[None, :] - w[:, None]
    scale = jnp.maximum(1.0, jnp.maximum(jnp.abs(w)[None, :], jnp.abs(w)[:, None]))
    S = jnp.abs(diff) <= _GAP_TOL * scale
    n = w.shape[0]
    for _ in range(max(1, (n - 1).bit_length())):            # transitive closure by squaring
        S = (S.astype(jnp.float32) @ S.astype(jnp.float32)) > 0
    return S


def _cluster_mean(P, S):
    """``trace(P_cc)/|c|`` for the cluster of each index (``P_ii`` for simple eigenvalues)."""
    Sf = S.astype(P.real.dtype)
    return (Sf @ jnp.diagonal(P)) / jnp.sum(Sf, axis=1)


def _split_impl(P, w):
    """One-sided derivatives minus the cluster mean (zero outside clusters); see the module docstring."""
    S = _clusters(w)
    n = w.shape[0]
    idx = jnp.arange(n)
    cnt = jnp.sum(S, axis=1)
    cid = jnp.argmax(S, axis=1)                               # smallest index of the cluster
    deg = cnt > 1
    mean = _cluster_mean(P, S)

    def split(_):
        isrep = (cid == idx) & deg
        rank = jnp.cumsum(isrep) - 1
        k = jnp.where(deg, rank[cid], -1)                     # degenerate-cluster number, -1 for simple
        blk = S & deg[:, None] & deg[None, :]
        Pb = jnp.where(blk, P, 0.0)
        R = 4.0 * jnp.max(jnp.sum(jnp.abs(Pb), axis=0))
        R = jnp.where(R > 0, R, 1.0)
        # the blocks shifted apart along the real axis, simple indices parked at -R
        B = Pb + jnp.diag(jnp.where(deg, k * R, -R).astype(P.dtype))
        e = jnp.linalg.eigvals(B)
        ke = jnp.round(jnp.real(e) / R).astype(int)
        mu = e - ke * R
        rep_of = jnp.zeros(n, dtype=int).at[jnp.where(isrep, rank, n)].set(idx, mode="drop")
        wr = w[rep_of[jnp.clip(ke, 0, n - 1)]]
        u = jnp.where(jnp.abs(wr) > 0, wr / jnp.where(jnp.abs(wr) > 0, jnp.abs(wr), 1.0), 1.0)
        key_e = jnp.real(jnp.conj(u) * mu)
        oe = jnp.lexsort((key_e, ke))
        om = jnp.lexsort((idx, jnp.abs(w), k))
        val = jnp.zeros(n, dtype=P.dtype).at[om].set(mu[oe])
        return jnp.where(deg, val - mean, 0.0)

    return jax.lax.cond(jnp.any(deg), split, lambda _: jnp.zeros(n, dtype=P.dtype), None)


# The correction from the cluster mean to the one-sided derivatives is direction dependent (not linear in
# dA), so it is a primitive whose transpose is zero: forward mode evaluates it, reverse mode sees the mean.
def _split_any(P, w):
    """:func:`_split_impl` over any leading batch axes of ``P`` (..., n, n) and ``w`` (..., n)."""
    f = _split_impl
    for _ in range(w.ndim - 1):
        f = jax.vmap(f)
    return f(P, w)


_split_p = Primitive("rotorjax_degenerate_eig_split")
_split_p.def_impl(jax.jit(_split_any))       # evaluated outside jit: one compiled program, not op by op
_split_p.def_abstract_eval(lambda P, w: jax.core.ShapedArray(w.shape, P.dtype))
mlir.register_lowering(_split_p, mlir.lower_fun(_split_any, multiple_results=False))


def _split_transpose(ct, P, w):
    return ad.Zero(P.aval) if ad.is_undefined_primal(P) else None, None


def _split_jvp(primals, tangents):
    out = _split_p.bind(*primals)
    return out, jnp.zeros_like(out)


def _split_batch(args, dims):
    P, w = args
    dP, dw = dims
    if dw is None:
        # only the tangents are batched (jacfwd): the clusters are shared, and the eigenvalue solve runs only
        # when a cluster exists (the predicate is not batched, so the cond stays a cond)
        P = jnp.moveaxis(P, dP, 0)
        if w.ndim == 1:
            deg = jnp.any(jnp.sum(_clusters(w), axis=1) > 1)
            return jax.lax.cond(deg, lambda p: jax.vmap(_split_impl, in_axes=(0, None))(p, w),
                                lambda p: jnp.zeros(p.shape[:2], dtype=p.dtype), P), 0
        return _split_p.bind(P, jnp.broadcast_to(w, P.shape[:1] + w.shape)), 0       # w batched already (vmap)
    # batched eigenvalues (vmap over speeds, say): the primitive itself on the batch, so that a reverse pass
    # still sees one primitive with a zero transpose, not the inlined scatters of its implementation
    size = w.shape[dw]
    P = jnp.moveaxis(P, dP, 0) if dP is not None else jnp.broadcast_to(P, (size,) + P.shape)
    w = jnp.moveaxis(w, dw, 0)
    return _split_p.bind(P, w), 0


ad.primitive_transposes[_split_p] = _split_transpose
ad.primitive_jvps[_split_p] = _split_jvp
batching.primitive_batchers[_split_p] = _split_batch


@_eig.defjvp
def _eig_jvp(primals, tangents):
    (A,), (dA,) = primals, tangents
    w, V = _eig(A)
    dA = dA.astype(V.dtype)
    P = jnp.linalg.solve(V, dA @ V)          # V^{-1} dA V
    S = _clusters(w)
    dw = _cluster_mean(P, S) + _split_p.bind(P, w)
    ok = ~S
    diff = w[None, :] - w[:, None]           # lambda_j - lambda_i
    F = jnp.where(ok, 1.0 / jnp.where(ok, diff, 1.0), 0.0)
    dV = V @ (F * P)
    # keep the unit-norm convention to first order: remove d(|v|) along v
    dV = dV - V * jnp.real(jnp.sum(jnp.conj(V) * dV, axis=0))[None, :]
    return (w, V), (dw, dV)


def eigenvalue_slope(V, dA, j):
    """First-order change of the simple eigenvalue ``j``: ``d lambda_j = (V^{-1} dA V)_jj``.

    ``V`` holds the right eigenvectors (columns) of ``A``, ``dA`` the change of ``A`` (Lancaster 1964;
    Wilkinson 1965, section 2.8; the diagonal of the rule of :func:`eig`). One LU solve; no derivative of the
    decomposition is traced, so Newton loops that need only the slope stay small.
    """
    return jnp.linalg.solve(V, dA.astype(V.dtype) @ V[:, j])[j]


# jitted, so that an eager call or an eager jax.jvp / jax.grad of one (a Python loop over designs, a test)
# compiles the decomposition and its derivative rule once per shape instead of dispatching them op by op
eig = jax.jit(_eig)
eig.__doc__ = _eig.__doc__
