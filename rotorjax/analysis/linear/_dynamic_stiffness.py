"""The dynamic-stiffness solve behind every forced response: ``D(W, w) X = B`` at each point of a sweep.

``D = K(W) - w^2 M + i w (C(W) + W G)`` (hydropower thesis 2022 eq. 6-10 in second-order form).  Each point is
equilibrated (``D -> S D S``, ``S = diag(|K| + w^2 |M| + w |C|)^{-1/2}``), LU-factorised once and its
1-norm reciprocal condition number estimated from the same factors with one extra right-hand side
(Dixon 1983: ``||A^-1||_1 >= ||A^-1 r||_1 / ||r||_1`` for a fixed random unimodular ``r``). The solution
of the full model is refined once with the residual accumulated in double-double
(:mod:`rotorjax._extended`; Higham 2002, Theorem 12.1): it is then the solution of the equilibrated matrix
to round-off rather than to ``cond * eps``, so the banded and the dense factorisation agree to about 1e-16
even at a lightly damped resonance (1e-9 unrefined; measured on the 50- and 100-element benchmark rotors,
``benchmarks/forced.py``).

Two factorisations, chosen per topology:

* **banded** (the default for models of :data:`BANDED_MIN_DOF` free DOFs or more whose band is narrow):
  the free DOFs are put in reverse Cuthill-McKee order once per topology (pedestals, inter-shaft bearings
  and nodal elements included, so the band stays narrow), the matrices are stored by bands and
  :func:`rotorjax._banded.lu_factor` eliminates with partial pivoting in ``O(n b^2)`` instead of
  ``O(n^3)``: exactly the same system, solved to round-off;
* **dense**: LAPACK ``getrf`` on the full matrix, for small models (where it is as fast) and for reduced
  bases (whose projected matrices are full).
"""
from __future__ import annotations

import functools

import numpy as np
import jax
import jax.numpy as jnp

from ... import _banded, _extended
from ...model.assembly import port_bearing_blocks, index_maps, bearing_port_matrix
from .state_space import reduced_parts

__all__ = ["solver_parts", "sweep", "auto_batch", "band_structure", "BANDED_MIN_DOF"]

BANDED_MIN_DOF = 60          # below this a dense LU is as fast as the banded one (measured, benchmarks/forced.py)
_BATCH_BYTES = 10 * 2 ** 20   # ~10 MB of complex dynamic-stiffness matrices per vmap batch (cache-sized)


@functools.lru_cache(maxsize=64)
def band_structure(topo):
    """Static band layout of a topology's free-DOF matrices, or None when a band would not pay.

    Returns a dict with the RCM permutation ``perm`` (and its inverse ``inv``), the bandwidths ``kl, ku``
    of the structural pattern (shaft elements, disks, nodal elements, pedestals and bearing ports).
    """
    idx = index_maps(topo)
    free = idx["free"]
    n = free.size
    if n < BANDED_MIN_DOF:
        return None
    pos = -np.ones(idx["n_all"], dtype=int)
    pos[free] = np.arange(n)
    blocks = [idx["edofs"], idx["ddofs"], idx["ndofs"], idx["sdofs"],
              np.concatenate([idx["bj"], idx["bo"]], axis=1)]
    rows, cols = [np.arange(n)], [np.arange(n)]
    for dofs in blocks:
        if dofs.size == 0:
            continue
        d = np.where(dofs >= 0, pos[np.where(dofs >= 0, dofs, 0)], -1)
        r = np.broadcast_to(d[:, :, None], d.shape + (d.shape[1],))
        c = np.broadcast_to(d[:, None, :], r.shape)
        ok = (r >= 0) & (c >= 0)
        rows.append(r[ok])
        cols.append(c[ok])
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    perm = _banded.rcm_order(n, rows, cols)
    kl, ku = _banded.bandwidth(rows, cols, perm)
    kl = ku = max(kl, ku, 1)
    if 3 * (kl + ku + 1) > n:         # hardly a band: the dense LU is faster
        return None
    inv = np.argsort(perm)
    return dict(perm=perm, inv=inv, kl=kl, ku=ku, n=n)


def solver_parts(rotor, basis, method="auto"):
    """Free-DOF (or projected) ``M, K, C, G, Kc1`` and the bearing ports, laid out for the solve.

    ``method``: ``'auto'`` (banded where :func:`band_structure` finds a narrow band, else dense),
    ``'dense'`` or ``'banded'`` (refused when the model has no usable band). With a basis the solve is
    dense and ``P`` is the projected port matrix ``P T``.
    """
    d = reduced_parts(rotor)
    names = ("M", "K", "C", "G", "Kc1")
    ms = [d[k] for k in names]
    P_np = bearing_port_matrix(rotor)
    out = dict(zip(names, ms), P_full=jnp.asarray(P_np))
    if basis is not None:
        out.update(zip(names, [basis.T @ X @ basis for X in ms]))
        out["P"] = jnp.asarray(P_np) @ basis
        return out
    has = np.abs(P_np).sum(axis=1) > 0
    ports = np.where(has, np.argmax(P_np, axis=1), -1)
    out["ports"] = ports
    bs = None if method == "dense" else band_structure(rotor.topology)
    if method == "banded" and bs is None:
        raise ValueError(f"method='banded': this model ({rotor.n_dof} DOFs) has no narrow band; use 'dense'")
    if bs is not None:
        perm, kl, ku = bs["perm"], bs["kl"], bs["ku"]
        out["band"] = {k: _banded.to_band(X[np.ix_(perm, perm)], kl, ku) for k, X in zip(names, ms)}
        out["layout"] = bs
        # bearing port blocks: band positions (r, j) of each (bearing, i, k) entry, -1 where ground/fixed
        nb = ports.size // 4
        pp = np.where(ports >= 0, bs["inv"][np.where(ports >= 0, ports, 0)], -1).reshape(nb, 4)
        r = np.broadcast_to(pp[:, :, None], (nb, 4, 4))
        c = np.broadcast_to(pp[:, None, :], (nb, 4, 4))
        out["port_rc"] = (r, c)
    return out


def _probe(n):
    """Fixed pseudo-random unimodular complex vector for the condition estimate."""
    return np.exp(2j * np.pi * np.random.default_rng(20240611).random(n))


def _scale(dK, dM, dC, w):
    dg = jax.lax.stop_gradient(jnp.abs(dK) + w**2 * jnp.abs(dM) + w * jnp.abs(dC))
    return jnp.where(dg > 0, 1.0 / jnp.sqrt(jnp.where(dg > 0, dg, 1.0)), 1.0)


def _rcond(anorm, y_probe):
    inv_est = jnp.sum(jnp.abs(jax.lax.stop_gradient(y_probe))) / y_probe.shape[0]
    rc = 1.0 / (anorm * inv_est)
    return jnp.where(jnp.isfinite(rc), rc, 0.0)


def _point_dense(parts, Kb, Cb, Zb, W, w, B):
    M, K0, C0 = parts["M"], parts["K"] + W * parts["Kc1"], parts["C"] + W * parts["G"]
    n = M.shape[0]
    nb = Kb.shape[0]
    reduced = "P" in parts
    dK, dM, dC = jnp.diag(K0), jnp.diag(M), jnp.diag(C0)
    if nb and reduced:
        P = parts["P"]
        Zbd = jax.scipy.linalg.block_diag(*[Zb[i] for i in range(nb)])
        Kbd = jax.scipy.linalg.block_diag(*[Kb[i] for i in range(nb)])
        Cbd = jax.scipy.linalg.block_diag(*[Cb[i] for i in range(nb)])
        dK = dK + jnp.einsum("ri,rs,si->i", P, Kbd, P)
        dC = dC + jnp.einsum("ri,rs,si->i", P, Cbd, P)
    elif nb:
        ports = parts["ports"].reshape(nb, 4)
        for b in range(nb):
            for k in range(4):
                if ports[b, k] >= 0:
                    dK = dK.at[ports[b, k]].add(Kb[b, k, k])
                    dC = dC.at[ports[b, k]].add(Cb[b, k, k])
    s = _scale(dK, dM, dC, w)
    Ds = (s[:, None] * s[None, :]) * ((K0 - w**2 * M) + 1j * w * C0)
    if nb and reduced:
        Ps = P * s[None, :]
        Ds = Ds + Ps.T @ (Zbd @ Ps)
    elif nb:
        r = np.broadcast_to(ports[:, :, None], (nb, 4, 4))
        c = np.broadcast_to(ports[:, None, :], (nb, 4, 4))
        mask = (r >= 0) & (c >= 0)
        ss = jnp.concatenate([s, jnp.ones(1)])
        Zs = ss[np.where(r >= 0, r, n)] * ss[np.where(c >= 0, c, n)] * Zb
        Ds = Ds.at[r[mask], c[mask]].add(Zs[mask])
    lu = jax.scipy.linalg.lu_factor(Ds)
    solve = lambda R: jax.scipy.linalg.lu_solve(lu, R)
    rhs = s[:, None] * B
    Y = solve(jnp.concatenate([rhs, jnp.asarray(_probe(n))[:, None]], axis=1))
    anorm = jnp.max(jnp.sum(jnp.abs(jax.lax.stop_gradient(Ds)), axis=0))
    # a reduced basis: its projection error (about 1e-5) dwarfs the solve's, refinement would only cost time
    X = Y[:, :-1] if reduced else _refine(solve, Ds, lambda Z: Z, rhs, Y[:, :-1])
    return s[:, None] * X, _rcond(anorm, Y[:, -1])


def _refine(solve, A, gather, rhs, Y):
    """One step of iterative refinement with the residual in double-double (:mod:`rotorjax._extended`): the
    solution of the (equilibrated) matrix to about ``eps`` instead of ``cond eps``, so that the banded and the
    dense LU agree to round-off (Higham 2002, Theorem 12.1). ``gather(Y)``: ``(n, w, k)``, the entry of ``Y``
    each stored entry of ``A`` multiplies (dense ``A``: ``Y`` itself, see :func:`rotorjax._extended.residual`).
    The correction is not differentiated: it changes the solution by about ``cond eps``, the derivative of the
    LU solve stands."""
    A, Y0 = jax.lax.stop_gradient(A), jax.lax.stop_gradient(Y)
    return Y + jax.lax.stop_gradient(solve(_extended.residual(A, gather(Y0), jax.lax.stop_gradient(rhs))))


def _point_banded(parts, Kb, Cb, Zb, W, w, B):
    lay, band = parts["layout"], parts["band"]
    kl, ku, perm, inv, n = lay["kl"], lay["ku"], lay["perm"], lay["inv"], lay["n"]
    K0 = band["K"] + W * band["Kc1"]
    C0 = band["C"] + W * band["G"]
    dK, dM, dC = K0[:, kl], band["M"][:, kl], C0[:, kl]
    r, c = parts["port_rc"]
    if Kb.shape[0]:
        diag = (r == c) & (r >= 0)
        dK = dK.at[r[diag]].add(Kb[diag])
        dC = dC.at[r[diag]].add(Cb[diag])
    s = _scale(dK, dM, dC, w)
    col = np.arange(n)[:, None] - kl + np.arange(kl + ku + 1)[None, :]
    ok = (col >= 0) & (col < n)
    s_col = jnp.where(ok, s[np.where(ok, col, 0)], 0.0)
    Ds = (s[:, None] * s_col) * ((K0 - w**2 * band["M"]) + 1j * w * C0)
    if Kb.shape[0]:
        m = (r >= 0) & (c >= 0)
        rr, jj = _banded.band_indices(n, kl, ku, r[m], c[m])
        Ds = Ds.at[rr, jj].add(s[r[m]] * s[c[m]] * Zb[m])
    factors = _banded.lu_factor(Ds, kl, ku)
    rhs = jnp.concatenate([(s[:, None] * B[perm]), jnp.asarray(_probe(n))[:, None]], axis=1)
    solve = lambda R: _banded.lu_solve(factors, R, kl, ku)
    Y = solve(rhs)
    anorm = jnp.max(_banded.column_abs_sums(jax.lax.stop_gradient(Ds), kl, ku))
    cidx, okc = np.where(ok, col, 0), ok[:, :, None]
    Yr = _refine(solve, Ds, lambda Z: jnp.where(okc, Z[cidx], 0.0), rhs[:, :-1], Y[:, :-1])
    X = (s[:, None] * Yr)[inv]
    return X, _rcond(anorm, Y[:, -1])


def _point(parts, bearings, W, w, B):
    """Solve ``D(W, w) X = B`` at one point; returns X, rcond estimate, bearing K and C blocks."""
    Kb, Cb = port_bearing_blocks(bearings, W)             # (nb, 4, 4) on [journal x, y, other x, y]
    Zb = Kb + 1j * w * Cb
    solve = _point_banded if "band" in parts else _point_dense
    X, rc = solve(parts, Kb, Cb, Zb, W, w, B)
    return X, rc, Kb[:, :2, :2], Cb[:, :2, :2]


def sweep(parts, bearings, speeds, freqs, B, batch):
    """All points in one traced computation (vmap, or lax.map in batches).

    The grid is padded with copies of its last point to a whole number of batches
    (one program shape; ``lax.map``'s separate remainder pass hung in some of our runs with jax 0.10 on CPU, most
    likely the LAPACK pool deadlock that :func:`rotorjax._config.avoid_lapack_pool_deadlock` removes), and the batches
    are mapped explicitly (``lax.map(batch_size=...)`` fails on empty outputs, e.g. a rotor without bearings).
    """
    f = lambda a: _point(parts, bearings, a[0], a[1], B)
    n = speeds.shape[0]
    if batch >= n:
        return jax.vmap(f)((speeds, freqs))
    pad = (-n) % batch
    if pad:
        speeds = jnp.concatenate([speeds, jnp.repeat(speeds[-1:], pad)])
        freqs = jnp.concatenate([freqs, jnp.repeat(freqs[-1:], pad)])
    xs = (speeds.reshape(-1, batch), freqs.reshape(-1, batch))
    out = jax.lax.map(jax.vmap(f), xs)
    # explicit shapes: ``reshape(-1, ...)`` cannot infer the batch axis of an empty output (no bearings)
    return jax.tree_util.tree_map(lambda a: a.reshape((a.shape[0] * a.shape[1],) + a.shape[2:])[:n], out)


def auto_batch(rotor, basis, n_pts, batch, method="auto"):
    """Points per vmap batch: ~10 MB of matrices (dense: ``m^2``, banded: ``n (2 kl + ku + 2)`` entries)."""
    if batch is not None:
        b = int(batch)
        if b < 1 or b != batch:
            raise ValueError(f"batch: must be a positive integer, got {batch!r}")
        return b
    if basis is not None:
        per = 16 * basis.shape[1] ** 2
    else:
        bs = None if method == "dense" else band_structure(rotor.topology)
        per = 16 * rotor.n_dof ** 2 if bs is None else 16 * 4 * bs["n"] * (2 * bs["kl"] + bs["ku"] + 2)
    return int(max(1, min(n_pts, _BATCH_BYTES // per)))
