"""Mode tracking over a speed grid by the modal assurance criterion, and the checks that a
result belongs to a rotor (basis shape, fingerprint). Shared by Campbell, modal and critical speeds."""
from __future__ import annotations

import hashlib

import numpy as np
import jax
import jax.numpy as jnp

__all__ = ["mac", "greedy_assign", "track_modes", "MAC_TRACK_MIN", "check_basis", "fingerprint", "n_candidates"]


def mac(U, V):
    """MAC matrix between the columns of ``U`` (n, a) and ``V`` (n, b)."""
    num = jnp.abs(jnp.conj(U).T @ V) ** 2
    den = jnp.real(jnp.sum(jnp.conj(U) * U, axis=0))[:, None] * jnp.real(jnp.sum(jnp.conj(V) * V, axis=0))[None, :]
    return num / jnp.where(den > 0, den, 1.0)


def greedy_assign(S, n_track):
    """One-to-one assignment of ``n_track`` rows to columns maximising ``S`` greedily."""
    n_r, n_c = S.shape

    def body(k, carry):
        S_, assign = carry
        flat = jnp.argmax(S_)
        r, c = flat // n_c, flat % n_c
        assign = assign.at[r].set(c)
        S_ = S_.at[r, :].set(-jnp.inf).at[:, c].set(-jnp.inf)
        return S_, assign

    _, assign = jax.lax.fori_loop(0, n_track, body, (S, jnp.zeros(n_r, dtype=int)))
    return assign


def track_modes(shapes, n_track, rigid=None):
    """Order of candidates at each speed that follows modes by MAC.

    Parameters
    ----------
    shapes : (n_speeds, n, n_cand) complex
        Candidate mode shapes at each speed (sorted by frequency).
    n_track : int
        Number of modes to follow (the first ``n_track`` candidates at the first speed).
    rigid : (n_speeds, n_cand) bool, optional
        Rigid-body candidates (``lambda`` round-off of zero, a free-free rotor). Their shapes are an
        arbitrary basis of the rigid-body space at each speed, so MAC says nothing: a rigid-body mode
        follows a rigid-body candidate (MAC taken as 1) where one is left.

    Returns
    -------
    order : (n_speeds, n_track) int
        ``order[s, j]``: candidate index at speed ``s`` of tracked mode ``j``.
    mac_min : (n_speeds,) worst MAC of the assignment at each step (1 = clean).
    """
    if rigid is None:
        rigid = jnp.zeros(shapes.shape[::2], dtype=bool)

    def step(carry, inp):
        prev, rprev = carry
        cur, rcur = inp
        S = mac(prev, cur)
        # a rigid-body mode may turn elastic (the nutation of a free gyroscopic rotor): compare a candidate
        # with the whole rigid-body space of the previous step, |proj|^2 / |v|^2 (regularised Gram solve:
        # the rigid-body eigenvectors of a defective zero eigenvalue can be nearly parallel)
        Pm = prev * rprev[None, :].astype(prev.dtype)
        Gm = jnp.conj(Pm).T @ Pm
        Gm = Gm + jnp.diag(jnp.where(rprev, 1e-10 * jnp.maximum(jnp.real(jnp.trace(Gm)), 1e-300), 1.0))
        bm = jnp.conj(Pm).T @ cur
        sub = jnp.real(jnp.sum(jnp.conj(bm) * jnp.linalg.solve(Gm, bm), axis=0))
        sub = sub / jnp.maximum(jnp.real(jnp.sum(jnp.conj(cur) * cur, axis=0)), 1e-300)
        S = jnp.where(rprev[:, None], jnp.where(rcur[None, :], 1.0, jnp.minimum(sub, 1.0)[None, :]), S)
        a = greedy_assign(S, n_track)
        return (cur[:, a], rcur[a]), (a, jnp.min(S[jnp.arange(n_track), a]))

    first = shapes[0][:, :n_track]
    _, (order, mmin) = jax.lax.scan(step, (first, rigid[0, :n_track]), (shapes[1:], rigid[1:]))
    order = jnp.concatenate([jnp.arange(n_track)[None, :], order], axis=0)
    mmin = jnp.concatenate([jnp.ones(1), mmin])
    return order, mmin


MAC_TRACK_MIN = 0.5     # a tracking step with a worse MAC is flagged RESULTS.tracking_uncertain


def check_basis(where, rotor, basis):
    """Raise a ``ValueError`` naming ``where`` unless ``basis`` is None or an ``(n_dof, m)`` array, 1 <= m <= n_dof."""
    if basis is None:
        return
    shape = np.shape(basis)
    n = rotor.n_dof
    if len(shape) != 2 or shape[0] != n or not 1 <= shape[1] <= n:
        raise ValueError(f"{where}: expected an (n_dof, m) array with n_dof = {n} rows (the rotor's free DOFs) "
                         f"and 1 <= m <= {n} columns, got shape {tuple(shape)}")


def fingerprint(rotor, basis=None):
    """A digest of the rotor's (and basis') numbers, or None when any is traced.

    Stored in :class:`CampbellResult` so that :func:`~rotorjax.critical_speeds` can refuse a Campbell
    result computed for another rotor of the same topology.
    """
    leaves = jax.tree_util.tree_leaves((rotor, basis))
    if any(isinstance(x, jax.core.Tracer) for x in leaves):
        return None
    h = hashlib.sha1(repr(rotor.topology).encode())
    for x in leaves:
        a = np.asarray(x)
        h.update(str(a.shape).encode())
        h.update(np.ascontiguousarray(a, dtype=np.float64 if a.dtype.kind in "biuf" else a.dtype).tobytes())
    return h.hexdigest()


def n_candidates(m, n_modes):
    return min(m, n_modes + max(4, n_modes // 2))
