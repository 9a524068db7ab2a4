"""Exact eigenpairs of the full model at reduced cost: Ritz start, Newton refinement on the banded model.

The state-space eigenvalues of ``A(Omega)`` are the roots of the quadratic eigenproblem

    T(lambda) x = (lambda^2 M + lambda D(Omega) + K(Omega)) x = 0,

``D = C + Cb(Omega) + Omega G``, ``K = K0 + Kh + Omega Kc1 + Kb(Omega)`` (Hassan 2000 eq. 3.61-3.62).
A Ritz basis (:func:`rotorjax.reduction.modal_basis`) gives a starting pair ``(lambda0, x0)``; each
pair is refined on the FULL matrices by Newton's method for nonlinear eigenproblems with the
normalisation ``c^H x = 1`` (Ruhe 1973, SIAM J. Numer. Anal. 10, eq. 3.3; "nonlinear inverse
iteration"):

    u = T(lambda)^-1 T'(lambda) x,   lambda <- lambda - 1 / (c^H u),   x <- u / (c^H u),

quadratically convergent, each step one block-tridiagonal LU of ``T(lambda)`` (:mod:`rotorjax._blocktri`;
FE bandwidth, reverse Cuthill-McKee ordering for pedestals and inter-shaft bearings).  The reported
``residual`` is the backward error ``|T x| / ((|lambda|^2 |M| + |lambda| |D| + |K|) |x|)`` (Tisseur 2000,
Linear Algebra Appl. 309, Theorem 1; Frobenius norms).

Derivatives do not go through the iterations: ``d lambda = -(y^H dT x) / (y^H T' x)`` with the left
eigenvector ``y^H T(lambda) = 0`` (one solve with ``T^H``), and ``dx`` from
``T dx = -(dT + d lambda T') x`` with ``c^H dx = 0`` (Andrew, Chu & Lancaster 1993, SIAM J. Matrix
Anal. Appl. 14, eq. 2.4); the component of the near-singular solve along ``x`` is removed by the
normalisation.
"""
from __future__ import annotations

import functools

import numpy as np
import jax
import jax.numpy as jnp

from ... import _blocktri
from ..._pytree import StaticArray, pytree_dataclass
from ...model.assembly import port_bearing_blocks, index_maps
from .state_space import reduced_parts

__all__ = ["FullModel", "full_model", "refine_pairs", "NEWTON_STEPS", "RESIDUAL_TOL"]

NEWTON_STEPS = 2          # from a Ritz start (relative error 1e-8 .. 1e-5): quadratic -> round-off
RESIDUAL_TOL = 1e-11      # backward error above this marks the pair for the fallback


@functools.lru_cache(maxsize=64)
def _layout_of(topology):
    """Block layout and the bearing scatter positions (static per topology)."""
    idx = index_maps(topology)
    free = np.asarray(idx["free"])
    n = free.size
    g2f = -np.ones(idx["n_all"], int)
    g2f[free] = np.arange(n)
    pat = np.zeros((n, n), bool)

    def couple(dofs):
        for row in np.asarray(dofs).reshape(-1, np.shape(dofs)[-1]):
            f = g2f[row[row >= 0]]
            f = f[f >= 0]
            pat[np.ix_(f, f)] = True

    for key in ("edofs", "ddofs", "ndofs", "sdofs"):
        if np.size(idx[key]):
            couple(idx[key])
    ports = np.concatenate([idx["bj"], idx["bo"]], axis=1) if np.size(idx["bj"]) else np.zeros((0, 4), int)
    if ports.size:
        couple(ports)
    lay = _blocktri.layout(pat)
    b, nb = lay.b, lay.nb
    inv = np.empty(n, int)
    inv[np.asarray(lay.perm)] = np.arange(n)
    # flat layout: D (nb b b), then L (nb-1 b b), then U (nb-1 b b)
    off_L, off_U = nb * b * b, nb * b * b + (nb - 1) * b * b

    def flat(r, c):
        pr, pc = inv[r], inv[c]
        br, bc, ir, ic = pr // b, pc // b, pr % b, pc % b
        if br == bc:
            return (br * b + ir) * b + ic
        if br == bc + 1:
            return off_L + (bc * b + ir) * b + ic
        return off_U + (br * b + ir) * b + ic

    bpos = -np.ones((ports.shape[0], 4, 4), int)
    for k, row in enumerate(ports):
        f = np.where(row >= 0, g2f[np.maximum(row, 0)], -1)
        for i in range(4):
            for j in range(4):
                if f[i] >= 0 and f[j] >= 0:
                    bpos[k, i, j] = flat(f[i], f[j])
    return lay, bpos


@pytree_dataclass(static=("lay", "bpos"))
class FullModel:
    """Speed-independent full matrices as flat block-tridiagonal arrays (see :mod:`rotorjax._blocktri`)."""

    M: object
    K: object       # K0 + Kh
    C: object
    G: object
    Kc1: object
    bearings: object
    lay: object
    bpos: object


_Static = StaticArray      # hashable static array (rotorjax._pytree.StaticArray)


def _flat(X, lay):
    D, L, U = _blocktri.to_blocks(X, lay)
    return jnp.concatenate([D.reshape(-1), L.reshape(-1), U.reshape(-1)])


def _unflat(f, lay):
    b, nb = lay.b, lay.nb
    nD, nO = nb * b * b, (nb - 1) * b * b
    return (f[:nD].reshape(nb, b, b), f[nD:nD + nO].reshape(nb - 1, b, b), f[nD + nO:].reshape(nb - 1, b, b))


def full_model(rotor):
    """:class:`FullModel` of a rotor (traceable)."""
    lay, bpos = _layout_of(rotor.topology)
    d = reduced_parts(rotor)
    fl = lambda X: _flat(X, lay)
    return FullModel(M=fl(d["M"]), K=fl(d["K"]), C=fl(d["C"]), G=fl(d["G"]), Kc1=fl(d["Kc1"]),
                     bearings=rotor.bearings, lay=lay, bpos=_Static(bpos))


def speed_parts(fm, speed):
    """Flat blocks ``(M, D(Omega), K(Omega))``."""
    K = fm.K + speed * fm.Kc1
    D = fm.C + speed * fm.G
    bpos = fm.bpos.a
    if bpos.shape[0]:
        Kb, Cb = port_bearing_blocks(fm.bearings, speed)
        keep = bpos >= 0
        K = K.at[bpos[keep]].add(Kb[keep])
        D = D.at[bpos[keep]].add(Cb[keep])
    return fm.M, D, K


def _mv(f, x, lay):
    return _blocktri.matvec(_unflat(f, lay), x, lay)


def _newton(M, D, K, lam, x, lay, steps):
    c = x / jnp.real(jnp.vdot(x, x))

    def body(_, carry):
        lam, x = carry
        T = lam**2 * M + lam * D + K
        Tp = 2.0 * lam * M + D
        u = _blocktri.solve_once(_unflat(T, lay), _mv(Tp.astype(complex), x, lay), lay)
        s = jnp.vdot(c, u)
        return lam - 1.0 / s, u / s

    lam, x = jax.lax.fori_loop(0, steps, body, (lam, x))
    return lam, x, c


def _backward_error(M, D, K, lam, x, lay):
    r = _mv((lam**2 * M + lam * D + K).astype(complex), x, lay)
    nrm = lambda f: jnp.sqrt(jnp.sum(jnp.abs(f) ** 2))
    scale = (jnp.abs(lam) ** 2 * nrm(M) + jnp.abs(lam) * nrm(D) + nrm(K)) * jnp.linalg.norm(x)
    return jnp.linalg.norm(r) / jnp.where(scale > 0, scale, 1.0)


@functools.partial(jax.custom_jvp, nondiff_argnums=(5, 6))
def _pair(M, D, K, lam0, x0, lay, steps):
    lam, x, _ = _newton(M, D, K, lam0, x0, lay, steps)
    return lam, x, _backward_error(M, D, K, lam, x, lay)


@_pair.defjvp
def _pair_jvp(lay, steps, primals, tangents):
    M, D, K, lam0, x0 = primals
    dM, dD, dK = tangents[:3]
    lam, x, c = _newton(M, D, K, lam0, x0, lay, steps)
    eta = _backward_error(M, D, K, lam, x, lay)
    T = _unflat((lam**2 * M + lam * D + K).astype(complex), lay)
    Tpx = _mv((2.0 * lam * M + D).astype(complex), x, lay)
    y = _blocktri.solve(_blocktri.factor(_blocktri.conj_transpose(T)), Tpx, lay)
    dTx = lam**2 * _mv(dM.astype(complex), x, lay) + lam * _mv(dD.astype(complex), x, lay) + _mv(
        dK.astype(complex), x, lay)
    dlam = -jnp.vdot(y, dTx) / jnp.vdot(y, Tpx)
    z = _blocktri.solve(_blocktri.factor(T), -(dTx + dlam * Tpx), lay)
    dx = z - x * jnp.vdot(c, z)
    return (lam, x, eta), (dlam, dx, jnp.zeros_like(eta))


def refine_pairs(fm, speed, lam0, x0, steps=NEWTON_STEPS):
    """Refine eigenpairs ``(lam0 (k,), x0 (n, k))`` at one speed on the full model (traceable, vmappable).

    Returns ``lam (k,), x (n, k), residual (k,)``; the starting pairs are not differentiated.
    """
    M, D, K = speed_parts(fm, speed)
    lam0 = jax.lax.stop_gradient(lam0).astype(complex)
    x0 = jax.lax.stop_gradient(x0).astype(complex)
    f = jax.vmap(lambda l, v: _pair(M, D, K, l, v, fm.lay, steps), in_axes=(0, 1), out_axes=(0, 1, 0))
    return f(lam0, x0)
