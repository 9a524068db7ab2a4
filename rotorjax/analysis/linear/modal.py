"""Complex modal analysis at one speed (thesis 002 eq. 1-5; thesis 000 eq. 3.61-3.63).

The eigenvalues ``lambda = -zeta wn + i wd`` of the state matrix come in
conjugate pairs; each oscillatory mode is reported once (``wd > 0``).  Real
eigenvalues (overdamped motion, rigid-body modes of a free-free rotor) are
reported once per pair with ``wd = 0``; rigid-body modes (``|lambda|`` below a
tolerance) get ``wn = zeta = log_dec = 0`` instead of 0/0.  Modes are sorted by
``wn``.

Whirl direction is read from the node orbits: at a node with complex
amplitudes ``(X, Y)`` (motion ``Re(X e^{i wd t})``, ...), the orbit is the sum
of a forward circle of radius ``|X + iY|/2`` and a backward one of radius
``|X - iY|/2``.  A mode is forward (+1) when every node with significant motion
whirls forward, backward (-1) when every one whirls backward, mixed (0)
otherwise.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import require_x64
from ..._pytree import pytree_dataclass
from ..._validate import finite
from ...linalg import eig
from .state_space import linear_model, node_xy_index, require_mass, state_matrix

__all__ = ["ModalResult", "modal", "modal_core", "FORWARD", "BACKWARD", "MIXED", "STABILITY_TOL", "unstable_mask"]

FORWARD, BACKWARD, MIXED = 1, -1, 0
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


@pytree_dataclass(static=("topology", "method"))
class ModalResult:
    """Modes at one speed.

    Attributes
    ----------
    speed : float
        Reference speed [rad/s].
    eigenvalues : (n_modes,) complex
    wd : (n_modes,) damped natural frequency [rad/s]
    wn : (n_modes,) undamped natural frequency ``|lambda|`` [rad/s]
    damping_ratio : (n_modes,) ``-Re(lambda)/|lambda|``
    log_dec : (n_modes,) logarithmic decrement ``-2 pi Re(lambda)/Im(lambda)``
        (``inf`` for overdamped modes, 0 for rigid-body modes)
    whirl : (n_modes,) int, +1 forward, -1 backward, 0 mixed
    whirl_ratio : (n_modes,) ``sum(rf - rb) / sum(rf + rb)`` over nodes, in [-1, 1]
    modes : (n_dof, n_modes) complex mode shapes on the free DOFs, largest
        component 1
    valid : (n_modes,) bool, False for padding when fewer modes exist
    residual : (n_modes,) or None
        Backward error of each eigenpair on the full model (``method='refine'``; see
        :class:`~rotorjax.CampbellResult`); None for the dense and the reduced solve.
    method : str
        'dense', 'refine' or 'basis' (see :func:`modal`).
    """

    speed: object
    eigenvalues: object
    wd: object
    wn: object
    damping_ratio: object
    log_dec: object
    whirl: object
    whirl_ratio: object
    modes: object
    valid: object
    topology: object = None
    residual: object = None
    method: str = "dense"

    @property
    def stable(self):
        """True when no valid mode is unstable beyond round-off (:func:`unstable_mask`:
        ``Re(lambda) <= 1e-9 |lambda|``; rigid-body modes are neutral)."""
        return not bool(np.any(unstable_mask(self.eigenvalues, self.wn)[np.asarray(self.valid)]))

    def table(self, unit="rad/s"):
        """A text table of the modes (frequencies in ``unit``)."""
        from ...units import from_rads
        names = {1: "forward", -1: "backward", 0: "mixed"}
        lines = [f"speed {float(from_rads(self.speed, unit)):.6g} {unit}",
                 f"{'mode':>4} {'wd [' + unit + ']':>14} {'wn [' + unit + ']':>14} {'zeta':>10} {'log dec':>10} whirl"]
        for i in range(len(np.asarray(self.wd))):
            if not bool(np.asarray(self.valid)[i]):
                continue
            lines.append(f"{i:4d} {float(from_rads(self.wd[i], unit)):14.6g} {float(from_rads(self.wn[i], unit)):14.6g} "
                         f"{float(self.damping_ratio[i]):10.4g} {float(self.log_dec[i]):10.4g} "
                         f"{names[int(self.whirl[i])]}")
        return "\n".join(lines)

    def plot(self, mode=0, rotor=None, ax=None):
        """3-D mode shape (orbits along the shaft); see :func:`rotorjax.plot.plot_mode_shape`."""
        from ...plot import plot_mode_shape
        return plot_mode_shape(self, mode, rotor=rotor, ax=ax)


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


def _normalise(v):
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
    q = _normalise(q)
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


def modal(rotor, speed=0.0, n_modes=None, basis=None, method="auto"):
    """Complex modes of a rotor at one speed.

    Parameters
    ----------
    rotor : Rotor
    speed : float
        Reference speed [rad/s] (non-negative).
    n_modes : int, optional
        Number of modes to return (default: all, i.e. the number of DOFs).
    basis : (n_dof, m) array, optional
        Reduced basis (see :func:`rotorjax.reduction.modal_basis`).
    method : {'auto', 'dense', 'refine'}
        As in :func:`rotorjax.campbell`: 'auto' (default) refines Ritz pairs on the
        full model above 64 DOFs when ``n_modes`` is given (exact; backward error in
        ``result.residual``), else the dense eig; 'dense' always the dense eig.

    Returns
    -------
    ModalResult
    """
    require_x64()
    if not isinstance(speed, jax.core.Tracer):
        finite("modal.speed", speed)
        if float(speed) < 0:
            raise ValueError(f"modal.speed: must be non-negative, got {speed!r}")
    from .campbell import check_basis
    check_basis("modal.basis", rotor, basis)
    m = rotor.n_dof if basis is None else basis.shape[1]
    n_modes = m if n_modes is None else int(n_modes)
    if not 1 <= n_modes <= m:
        raise ValueError(f"modal.n_modes: must be between 1 and {m}, got {n_modes}")
    require_mass(rotor, basis)
    from .campbell import _Key, _campbell_refined, resolve_method
    how = resolve_method("modal.method", method, rotor, basis)
    if how == "refine" and n_modes == m and method == "auto":
        how = "dense"                       # all modes: the dense eig is the way
    ix, iy = node_xy_index(rotor)
    if how == "refine":
        sp = jnp.asarray(speed, dtype=float)
        out = _campbell_refined(rotor, sp[None], n_modes, _Key(ix), _Key(iy), None)
        one = {k: v[0] for k, v in out.items() if k not in ("speeds", "mac_min")}
        return ModalResult(topology=rotor.topology, speed=sp, valid=jnp.ones(n_modes, bool), method=how, **one)
    out = _modal_jit(rotor, jnp.asarray(speed, dtype=float), n_modes, basis, _Key(ix), _Key(iy))
    return ModalResult(topology=rotor.topology, method="basis" if basis is not None else "dense", **out)


def _modal_impl(rotor, speed, n_modes, basis, ix, iy):
    ix, iy = np.asarray(ix), np.asarray(iy)
    lm = linear_model(rotor, basis)
    r = modal_core(lm, speed, n_modes, ix, iy)
    wd, wn, zeta, ld = modal_quantities(r["eigenvalues"], r["rigid"])
    return dict(speed=speed, eigenvalues=r["eigenvalues"], wd=wd, wn=wn, damping_ratio=zeta, log_dec=ld,
                whirl=r["whirl"], whirl_ratio=r["whirl_ratio"], modes=r["shapes"], valid=r["valid"])


_modal_jit = jax.jit(_modal_impl, static_argnums=(2, 4, 5))
