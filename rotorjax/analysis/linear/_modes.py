"""Eigen-solution kernel of the linear analyses: one speed's modes (selection, normalisation, whirl),
modal quantities, and the one stability tolerance. Shared by modal, Campbell and critical speeds."""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._whirl import BACKWARD, FORWARD, MIXED
from ...linalg import eig
from .state_space import state_matrix

__all__ = ["STABILITY_TOL", "unstable_mask", "normalise", "whirl_of", "modal_core", "modal_quantities"]


_RIGID_TOL = 1e-6     # |lambda| below this times sqrt(||A||) is a rigid-body mode


_NODE_TOL = 1e-3      # nodes with orbit below this fraction of the largest are ignored for whirl


STABILITY_TOL = 1e-9  # a mode is unstable when Re(lambda) > STABILITY_TOL |lambda| (damping ratio < -1e-9)


def unstable_mask(eigenvalues, wn):
    """Unstable modes under the one stability tolerance of rotorjax (numpy, concrete values).

    A mode is unstable when ``Re(lambda) > STABILITY_TOL * |lambda|``, i.e. its damping ratio is
    below ``-1e-9``: conservative systems show round-off ``|zeta| ~ 1e-13`` and must read as stable.
    Rigid-body modes (reported with ``wn == 0``, ``|lambda|`` below the rigid-body tolerance of
    :func:`modal_core`) are neutral, never unstable: their eigenvalues are round-off of zero.
    Used by :attr:`ModalResult.stable`, :attr:`~rotorjax.CampbellResult.unstable` and
    :func:`~rotorjax.stability_threshold`.
    """
    lam = np.asarray(eigenvalues)
    a = np.abs(lam)
    return (np.real(lam) > STABILITY_TOL * a) & (np.asarray(wn) > 0)


def _select(w, n_keep):
    """Indices of one eigenvalue per conjugate pair / real pair, sorted by |lambda|."""
    absw = jnp.abs(w)
    is_real = jnp.imag(w) == 0
    key_real = jnp.where(is_real, absw, jnp.inf)
    order = jnp.argsort(key_real)
    rank = jnp.zeros(w.shape[0], dtype=int).at[order].set(jnp.arange(w.shape[0]))
    keep = (jnp.imag(w) > 0) | (is_real & (rank % 2 == 0))
    key = jnp.where(keep, absw, jnp.inf)
    idx = jnp.argsort(key)[:n_keep]
    return idx, jnp.isfinite(key[idx])


def normalise(v):
    """Scale each column so that its largest-magnitude component is 1 (removes phase and scale)."""
    k = jnp.argmax(jnp.abs(jax.lax.stop_gradient(v)), axis=0)
    piv = jnp.take_along_axis(v, k[None, :], axis=0)
    return v / piv


def whirl_of(shapes, ix, iy):
    """Whirl direction and ratio of mode shapes ``(n, n_modes)``.

    ``ix, iy`` (length ``2 k``) index the orbit coordinates: the first ``k``
    pairs are node translations ``(x, y)``, the last ``k`` node rotations
    ``(beta, alpha)`` whose orbit is that of the slopes ``(beta, -alpha)``
    (see :func:`rotorjax.analysis.linear.state_space.node_xy_index`). Each kind of orbit
    Translations decide, as is usual (ROSS, API 684 orbit plots); the slopes
    decide only for pure tilt modes, whose translations are negligible
    (largest below ``1e-6`` of the normalised shape). Orbits below
    ``_NODE_TOL`` of the largest orbit of their kind are ignored.
    """
    k = ix.shape[0] // 2
    pad = jnp.concatenate([shapes, jnp.zeros((1, shapes.shape[1]), shapes.dtype)], axis=0)
    X = pad[jnp.where(ix >= 0, ix, -1)]
    sign = jnp.concatenate([jnp.ones(k), -jnp.ones(k)])[:, None]
    Y = sign * pad[jnp.where(iy >= 0, iy, -1)]
    rf = 0.5 * jnp.abs(X + 1j * Y)
    rb = 0.5 * jnp.abs(X - 1j * Y)
    size = rf + rb
    kind_max = jnp.stack([jnp.max(size[:k], axis=0), jnp.max(size[k:], axis=0)])       # (2, n_modes)
    kind_on = kind_max > 1e-6 * jnp.max(jnp.abs(shapes), axis=0, keepdims=True)
    kind_on = kind_on.at[1].set(kind_on[1] & ~kind_on[0])
    per = jnp.concatenate([jnp.repeat(kind_max[:1], k, 0), jnp.repeat(kind_max[1:], k, 0)])
    on = jnp.concatenate([jnp.repeat(kind_on[:1], k, 0), jnp.repeat(kind_on[1:], k, 0)])
    sig = on & (size > _NODE_TOL * per)
    fwd = jnp.all(jnp.where(sig, rf >= rb, True), axis=0)
    bwd = jnp.all(jnp.where(sig, rb > rf, True), axis=0)
    whirl = jnp.where(fwd, FORWARD, jnp.where(bwd, BACKWARD, MIXED))
    rel = jnp.where(sig, (rf - rb) / jnp.where(per > 0, per, 1.0), 0.0)
    ratio = jnp.sum(rel, axis=0) / jnp.maximum(jnp.sum(jnp.where(sig, size / jnp.where(per > 0, per, 1.0), 0.0),
                                                       axis=0), 1e-300)
    return whirl, ratio


def modal_core(lm, speed, n_modes, ix, iy):
    """Selected eigenvalues, physical mode shapes, reduced shapes and whirl at one speed (traceable).

    Returns a dict with ``eigenvalues, shapes, zshapes, valid, whirl, whirl_ratio``.
    """
    A = state_matrix(lm, speed)
    w, V = eig(A)
    m = lm.n
    idx, valid = _select(w, n_modes)
    lam = w[idx]
    z = V[:m, idx]
    q = z if lm.T is None else lm.T.astype(z.dtype) @ z
    q = normalise(q)
    whirl, ratio = whirl_of(q, jnp.asarray(ix), jnp.asarray(iy))
    scale = jnp.sqrt(jnp.max(jnp.abs(jax.lax.stop_gradient(A))))
    return dict(eigenvalues=lam, shapes=q, zshapes=z, valid=valid, whirl=whirl, whirl_ratio=ratio,
                rigid=jnp.abs(lam) < _RIGID_TOL * scale)


def modal_quantities(lam, rigid):
    """``wd, wn, zeta, log_dec`` from eigenvalues, NaN-free for rigid-body and overdamped modes."""
    wd = jnp.abs(jnp.imag(lam))
    wn = jnp.abs(lam)
    safe_wn = jnp.where(rigid, 1.0, wn)
    zeta = jnp.where(rigid, 0.0, -jnp.real(lam) / safe_wn)
    osc = wd > 0
    logdec = jnp.where(osc, -2.0 * jnp.pi * jnp.real(lam) / jnp.where(osc, wd, 1.0),
                       jnp.where(jnp.real(lam) < 0, jnp.inf, -jnp.inf))
    logdec = jnp.where(rigid, 0.0, logdec)
    wn = jnp.where(rigid, 0.0, wn)
    wd = jnp.where(rigid, 0.0, wd)
    return wd, wn, zeta, logdec
