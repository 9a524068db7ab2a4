"""Differentiable non-symmetric eigendecomposition.

JAX's ``jnp.linalg.eig`` refuses derivatives.  :func:`eig` wraps it with a
``custom_jvp`` built from right and left eigenvectors (``W^H = V^{-1}``):

    d lambda_i = (V^{-1} dA V)_ii                             (simple eigenvalues)
    dV = V (F o (V^{-1} dA V)),  F_ij = 1 / (lambda_j - lambda_i)  (i != j)

(e.g. Magnus & Neudecker; Nelson, AIAA J. 14, 1976).  The eigenvalue rule is
exact for simple eigenvalues and, for a semi-simple repeated eigenvalue, gives
the derivatives of the eigenvalues of the diagonal block of the current
eigenbasis.  Eigenvector derivatives within a (nearly) repeated group, where
they are undefined, are dropped: ``F_ij = 0`` when
``|lambda_i - lambda_j| <= gap_tol * max(1, |lambda|)``.  No NaN results.
The primal computation is a single LAPACK ``geev``; the rule costs one LU
solve only when a derivative is taken.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp

__all__ = ["eig"]

_GAP_TOL = 1e-9


@jax.custom_jvp
def eig(A):
    """Eigenvalues and right eigenvectors of a real square matrix, differentiable.

    Parameters
    ----------
    A : (n, n) real array

    Returns
    -------
    w : (n,) complex eigenvalues
    V : (n, n) complex right eigenvectors (columns, unit 2-norm as LAPACK returns them)
    """
    w, V = jnp.linalg.eig(A)
    return w, V


@eig.defjvp
def _eig_jvp(primals, tangents):
    (A,), (dA,) = primals, tangents
    w, V = eig(A)
    dA = dA.astype(V.dtype)
    P = jnp.linalg.solve(V, dA @ V)          # V^{-1} dA V
    dw = jnp.diagonal(P)
    diff = w[None, :] - w[:, None]           # lambda_j - lambda_i
    scale = jnp.maximum(1.0, jnp.maximum(jnp.abs(w)[None, :], jnp.abs(w)[:, None]))
    ok = jnp.abs(diff) > _GAP_TOL * scale
    F = jnp.where(ok, 1.0 / jnp.where(ok, diff, 1.0), 0.0)
    dV = V @ (F * P)
    # keep the unit-norm convention to first order: remove d(|v|) along v
    dV = dV - V * jnp.real(jnp.sum(jnp.conj(V) * dV, axis=0))[None, :]
    return (w, V), (dw, dV)
