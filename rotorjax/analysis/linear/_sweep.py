"""The eigen-sweep over a speed grid behind Campbell diagrams and modal analysis: the dense
vectorised sweep, and the default refined path (Ritz starts and tracking, Newton refinement on
the full model, dense fallback), with its method choice and result code."""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import fast_compile_jit
from ..._results import RESULTS
from ...model.assembly import bearing_port_matrix
from ...reduction import basis_stage1, basis_stage2, modal_basis
from . import _eigen
from ._modes import modal_core, modal_quantities, normalise, whirl_of
from ._tracking import MAC_TRACK_MIN, greedy_assign, mac, n_candidates, track_modes
from .state_space import linear_model

__all__ = ["campbell_arrays", "campbell_jit", "refined_jit", "campbell_refined", "ritz_basis", "auto_batch", "n_ritz",
           "result_code", "resolve_method", "DENSE_MAX"]


def campbell_arrays(lm, speeds, n_modes, ix, iy, batch):
    """The sweep on a built :class:`~rotorjax.analysis.linear.LinearModel` (its program is shared): every speed
    by :func:`~rotorjax.analysis.linear._modes.modal_core` (``vmap``, or ``lax.map`` in batches of ``batch``),
    modes tracked by MAC; the arrays of a :class:`~rotorjax.analysis.linear.campbell.CampbellResult`.
    Also the sweep of an augmented model (:func:`rotorjax.analysis.base.base_motion.manoeuvre_campbell`)."""
    ix, iy = np.asarray(ix), np.asarray(iy)
    n_cand = n_candidates(lm.n, n_modes)
    f = lambda s: modal_core(lm, s, n_cand, ix, iy)
    if batch is None or batch >= speeds.shape[0]:
        r = jax.vmap(f)(speeds)
    else:
        r = jax.lax.map(f, speeds, batch_size=batch)
    # track in generalised coordinates: the reduced shapes are much shorter than the physical ones
    order, mmin = track_modes(r["shapes"] if lm.T is None else r["zshapes"], n_modes, r["rigid"])
    take = lambda a: jnp.take_along_axis(a, order, axis=1)
    lam = take(r["eigenvalues"])
    rigid = take(r["rigid"])
    wd, wn, zeta, ld = modal_quantities(lam, rigid)
    shapes = jnp.take_along_axis(r["shapes"], order[:, None, :], axis=2)
    return dict(speeds=speeds, eigenvalues=lam, wd=wd, wn=wn, damping_ratio=zeta, log_dec=ld,
                whirl=take(r["whirl"]), whirl_ratio=take(r["whirl_ratio"]), modes=shapes, mac_min=mmin)


campbell_jit = fast_compile_jit(campbell_arrays, static_argnums=(2, 3, 4, 5))


DENSE_MAX = 64          # models with at most this many DOFs keep the dense eig (measured, benchmarks/campbell.py)


_RETRY_TOL = 1e-13       # backward error above this after the first Newton step: one more step (quadratic)
_START_TOL = 1e-2        # a refined eigenvalue farther than this (relative) from its Ritz start jumped modes


def n_ritz(n, n_modes):
    """Undamped modes in the Ritz basis of the default path: the tracking candidates and a third more (at
    least 6 more, at most n - 8).

    Measured on the 50- and 100-element benchmark rotors (12 modes, 18 candidates): 24 modes start the
    tracked pairs within 1e-5 (relative), one Newton step then leaves a backward error below 1e-13; the
    eigendecomposition of the projected state matrix costs 0.95 ms per speed against 2.5 ms with 36.
    """
    nc = n_candidates(n, n_modes)
    return int(max(1, min(n - 8, nc + max(6, nc // 3))))


def ritz_basis(rotor, n_modes):
    """The Ritz basis of the default (refined) path: :func:`~rotorjax.reduction.modal_basis` with
    bearing attachment shapes; traceable (all attachment shapes kept) when the rotor is traced."""
    nb = n_ritz(rotor.n_dof, n_modes)
    if not any(isinstance(x, jax.core.Tracer) for x in jax.tree_util.tree_leaves(rotor)):
        return modal_basis(rotor, nb)
    P = bearing_port_matrix(rotor)
    P = jnp.asarray(P[np.abs(P).sum(axis=1) > 0])
    sp = jnp.zeros(())
    Phi, S, g, U, _ = basis_stage1(rotor, sp, nb, P, None)
    keep = jnp.arange(min(P.shape[0], rotor.n_dof - nb))
    return basis_stage2(rotor, sp, Phi, S, g, U, keep[::-1] + (P.shape[0] - keep.shape[0]))


def _refined_impl(rotor, speeds, lam0, x0, ix, iy, steps):
    """Refine tracked Ritz pairs ``(n_speeds, k)``, ``(n_speeds, n, k)`` on the full model by ``steps``
    Newton steps; quantities."""
    ix, iy = np.asarray(ix), np.asarray(iy)
    fm = _eigen.full_model(rotor)
    lam, x, res = jax.vmap(lambda s, l, v: _eigen.refine_pairs(fm, s, l, v, steps))(speeds, lam0, x0)
    q = jax.vmap(normalise)(x)
    whirl, ratio = jax.vmap(lambda v: whirl_of(v, jnp.asarray(ix), jnp.asarray(iy)))(q)
    # rigid-body modes: |lambda| below the tolerance of modal_core, relative to sqrt(max |M^-1 K|) ~ w_max
    scale = jnp.sqrt(jnp.max(jnp.abs(jax.lax.stop_gradient(lam0)), axis=1, keepdims=True)
                     * jnp.max(jnp.abs(jax.lax.stop_gradient(lam0))))
    rigid_tol = 1e-6 * scale
    rigid = jnp.abs(lam) < rigid_tol
    wd, wn, zeta, ld = modal_quantities(lam, rigid)
    # a pair that left its start (converged to another mode) counts as not converged
    # (a rigid-body start that stayed rigid has not: lambda ~ 0 of a free-free rotor is defective, and its
    # refined value wanders within the rigid tolerance with a backward error at round-off)
    far = jnp.abs(lam - lam0) > _START_TOL * jnp.maximum(jnp.abs(lam0), 1e-300)
    far &= ~(rigid & (jnp.abs(lam0) < rigid_tol))
    res = jnp.where(far | ~jnp.isfinite(res), jnp.inf, res)
    return dict(eigenvalues=lam, wd=wd, wn=wn, damping_ratio=zeta, log_dec=ld, whirl=whirl, whirl_ratio=ratio,
                modes=q, residual=res)


refined_jit = fast_compile_jit(_refined_impl, static_argnums=(4, 5, 6))


def _dense_start_impl(lm, speeds, n_cand, ix, iy):
    r = jax.vmap(lambda s: modal_core(lm, s, n_cand, np.asarray(ix), np.asarray(iy)))(speeds)
    return r["eigenvalues"], r["shapes"]


_dense_start_jit = fast_compile_jit(_dense_start_impl, static_argnums=(2, 3, 4))


def _bad_speeds(out, tol=None, finite=False):
    """Indices of the speeds with a pair above ``tol`` (default :data:`_eigen.RESIDUAL_TOL`; ``finite``: only
    those whose pairs all stayed near their starts), and the same padded to a multiple of 8 (few shapes)."""
    res = np.asarray(out["residual"])
    bad = ~(res <= (_eigen.RESIDUAL_TOL if tol is None else tol)).all(axis=1)
    if finite:
        bad &= np.isfinite(res).all(axis=1)
    bad = np.nonzero(bad)[0]
    return bad, np.concatenate([bad, np.repeat(bad[-1:], -bad.size % 8)])


def _merge(out, new, bad):
    """``out`` with the rows ``bad`` replaced by the leading rows of ``new``."""
    out = {key: np.array(v) for key, v in out.items()}
    for key in new:
        out[key][bad] = np.asarray(new[key])[:bad.size]
    return {key: jnp.asarray(v) for key, v in out.items()}


def _retry(rotor, speeds, out, ix, iy):
    """One more Newton step, from the refined pairs, where a pair's backward error is above
    :data:`_RETRY_TOL` (a pair that jumped to another mode is left to the dense fallback: refining it
    further would confirm the wrong mode). The step runs on the whole grid, so it reuses the sweep's
    compiled program instead of compiling one for the few speeds it keeps."""
    bad, _ = _bad_speeds(out, _RETRY_TOL, finite=True)
    if bad.size == 0:
        return out
    new = refined_jit(rotor, speeds, out["eigenvalues"], out["modes"], ix, iy, 1)
    return _merge(out, {key: np.asarray(v)[bad] for key, v in new.items()}, bad)


def _fallback(rotor, speeds, out, x0, ix, iy):
    """Dense eig at the speeds with a pair above tolerance, matched to the Ritz shapes by MAC, refined again."""
    bad, pad = _bad_speeds(out)
    if bad.size == 0:
        return out
    k = out["residual"].shape[1]
    n_cand = n_candidates(rotor.n_dof, k)
    lam_d, x_d = _dense_start_jit(linear_model(rotor), speeds[pad], n_cand, ix, iy)
    S = np.asarray(jax.vmap(mac)(jnp.asarray(x0)[pad], x_d))                        # (nb, k, n_cand)
    pick = np.asarray(jax.vmap(lambda Si: greedy_assign(Si, k))(jnp.asarray(S)))[:, :k]
    lam_s = np.take_along_axis(np.asarray(lam_d), pick, axis=1)
    x_s = np.take_along_axis(np.asarray(x_d), pick[:, None, :], axis=2)
    return _merge(out, refined_jit(rotor, speeds[pad], jnp.asarray(lam_s), jnp.asarray(x_s), ix, iy, 1), bad)


def campbell_refined(rotor, speeds, n_modes, ix, iy, batch):
    """Default path above ``DENSE_MAX`` DOFs: reduced sweep (Ritz basis) for starts and tracking,
    Newton refinement of the tracked pairs on the full banded model, dense fallback where needed."""
    T = ritz_basis(rotor, n_modes)
    start = campbell_jit(linear_model(rotor, T), speeds, n_modes, ix, iy, batch)
    traced = any(isinstance(x, jax.core.Tracer) for x in jax.tree_util.tree_leaves((rotor, speeds)))
    # one Newton step from the Ritz start reaches round-off on the benchmark rotors (quadratic convergence
    # from 1e-5); a concrete sweep checks every pair and retries where it did not, a traced one (no
    # retry possible) takes two steps
    out = refined_jit(rotor, speeds, start["eigenvalues"], start["modes"], ix, iy, 2 if traced else 1)
    if not traced:
        out = _retry(rotor, speeds, out, ix, iy)
        out = _fallback(rotor, speeds, out, start["modes"], ix, iy)
    out["speeds"] = speeds
    out["mac_min"] = start["mac_min"]
    return out


_MEMORY_BUDGET = 512 * 2**20      # bytes of eigen-workspace held at once by a sweep


def auto_batch(m, n_speeds):
    """Speeds per batch so that the state matrices and eigenvectors of one batch stay within
    ``_MEMORY_BUDGET`` (about 48 bytes per entry of a 2m x 2m state matrix); None: all at once."""
    per_speed = 48 * (2 * m) ** 2
    b = max(1, _MEMORY_BUDGET // per_speed)
    return None if b >= n_speeds else int(b)


def result_code(res):
    """Result code of a sweep (concrete: worst of residual and tracking; traced: residual only)."""
    if isinstance(res.eigenvalues, jax.core.Tracer) or isinstance(res.mac_min, jax.core.Tracer):
        if res.residual is None:
            return RESULTS.successful
        return jnp.where(jnp.all(res.residual <= _eigen.RESIDUAL_TOL), RESULTS.successful,
                         RESULTS.residual_too_large)
    if res.residual is not None and not np.all(np.asarray(res.residual) <= _eigen.RESIDUAL_TOL):
        return RESULTS.residual_too_large
    if np.any(np.asarray(res.mac_min) < MAC_TRACK_MIN):
        return RESULTS.tracking_uncertain
    return RESULTS.successful


def resolve_method(where, method, rotor, basis):
    """'dense', 'refine' or 'basis' for a ``method`` argument ('auto', 'dense', 'refine')."""
    if method not in ("auto", "dense", "refine"):
        raise ValueError(f"{where}: must be 'auto', 'dense' or 'refine', got {method!r}")
    if basis is not None:
        if method == "refine":
            raise ValueError(f"{where}: 'refine' uses its own Ritz basis; pass basis=None (or method='auto' "
                             "to solve on the given basis)")
        return "basis"
    if method == "auto":
        return "dense" if rotor.n_dof <= DENSE_MAX else "refine"
    return method
