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
Cost ``O(N m^3)`` against ``O((N m)^3)`` dense; two ``lax.scan`` s, so the
program size does not grow with ``N``; differentiable (forward and reverse).
"""
from __future__ import annotations

import jax
import jax.numpy as jnp

__all__ = ["cyclic_block_solve"]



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
    N, m = r.shape
    eye = jnp.eye(m)
    S0 = D[0]
    rhs0 = jnp.concatenate([r[0][:, None], c[0][:, None] * eye, a[0][:, None] * eye], axis=1)
    sol0 = jnp.linalg.solve(S0, rhs0)
    G0, H0, E0 = sol0[:, 0], sol0[:, 1:m + 1], sol0[:, m + 1:]

    def fwd(carry, k):
        G, H, E = carry
        ai, Di, ci, ri = k
        S = Di - ai[:, None] * H
        rhs = jnp.concatenate([(ri - ai * G)[:, None], ci[:, None] * eye, -ai[:, None] * E], axis=1)
        sol = jnp.linalg.solve(S, rhs)
        out = (sol[:, 0], sol[:, 1:m + 1], sol[:, m + 1:])
        return out, out

    _, (Gs, Hs, Es) = jax.lax.scan(fwd, (G0, H0, E0), (a[1:N - 1], D[1:N - 1], c[1:N - 1], r[1:N - 1]))
    Gs = jnp.concatenate([G0[None], Gs])            # rows 0 .. N-2
    Hs = jnp.concatenate([H0[None], Hs])
    Es = jnp.concatenate([E0[None], Es])
    gN2, qN2 = Gs[-1], -(Hs[-1] + Es[-1])

    def bwd(carry, k):
        g1, q1 = carry
        G, H, E = k
        g = G - H @ g1
        q = -H @ q1 - E
        return (g, q), (g, q)

    _, (gs, qs) = jax.lax.scan(bwd, (gN2, qN2), (Gs[:-1], Hs[:-1], Es[:-1]), reverse=True)
    gs = jnp.concatenate([gs, gN2[None]])           # rows 0 .. N-2
    qs = jnp.concatenate([qs, qN2[None]])
    aN, cN = a[N - 1], c[N - 1]
    S = D[N - 1] + aN[:, None] * qs[-1] + cN[:, None] * qs[0]
    xN = jnp.linalg.solve(S, r[N - 1] - aN * gs[-1] - cN * gs[0])
    x = gs + qs @ xN
    return jnp.concatenate([x, xN[None]])
