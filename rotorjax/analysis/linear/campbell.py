"""Campbell diagram: modes over a speed grid, ``jit`` + ``vmap``, tracked by MAC.

All speeds are solved in one vectorised call (``vmap`` of the state-space
eigenproblem; ``lax.map`` in batches when memory would be too large), then
modes are followed from speed to speed by the modal assurance criterion
``MAC(u, v) = |u^H v|^2 / (|u|^2 |v|^2)`` with a greedy one-to-one assignment
inside a ``lax.scan`` - not by sorting frequencies, so crossing and veering
curves keep their identity.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import require_x64
from ..._pytree import StaticArray, pytree_dataclass
from ..._results import RESULTS
from ..._validate import speeds_array
from .state_space import linear_model, node_xy_index, require_mass
from . import _eigen
from .modal import _normalise, modal_core, modal_quantities, unstable_mask, whirl_of

__all__ = ["CampbellResult", "campbell", "track_modes", "mac", "check_basis", "fingerprint"]


def mac(U, V):
    """MAC matrix between the columns of ``U`` (n, a) and ``V`` (n, b)."""
    num = jnp.abs(jnp.conj(U).T @ V) ** 2
    den = jnp.real(jnp.sum(jnp.conj(U) * U, axis=0))[:, None] * jnp.real(jnp.sum(jnp.conj(V) * V, axis=0))[None, :]
    return num / jnp.where(den > 0, den, 1.0)


def _greedy_assign(S, n_track):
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
        a = _greedy_assign(S, n_track)
        return (cur[:, a], rcur[a]), (a, jnp.min(S[jnp.arange(n_track), a]))

    first = shapes[0][:, :n_track]
    _, (order, mmin) = jax.lax.scan(step, (first, rigid[0, :n_track]), (shapes[1:], rigid[1:]))
    order = jnp.concatenate([jnp.arange(n_track)[None, :], order], axis=0)
    mmin = jnp.concatenate([jnp.ones(1), mmin])
    return order, mmin


_MAC_TRACK_MIN = 0.5     # a tracking step with a worse MAC is flagged RESULTS.tracking_uncertain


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
    import hashlib
    leaves = jax.tree_util.tree_leaves((rotor, basis))
    if any(isinstance(x, jax.core.Tracer) for x in leaves):
        return None
    h = hashlib.sha1(repr(rotor.topology).encode())
    for x in leaves:
        a = np.asarray(x)
        h.update(str(a.shape).encode())
        h.update(np.ascontiguousarray(a, dtype=np.float64 if a.dtype.kind in "biuf" else a.dtype).tobytes())
    return h.hexdigest()


@pytree_dataclass(static=("topology", "critical", "fingerprint", "method"))
class CampbellResult:
    """Tracked modes over a speed grid.

    Attributes
    ----------
    speeds : (n_speeds,) [rad/s]
    eigenvalues, wd, wn, damping_ratio, log_dec : (n_speeds, n_modes)
        As in :class:`~rotorjax.ModalResult`, column ``j`` following one mode.
    whirl : (n_speeds, n_modes) int (+1 forward, -1 backward, 0 mixed)
        Relative to the positive reference spin (the sense of every shaft with
        a positive speed ratio); see :meth:`whirl_relative_to` for another shaft.
    whirl_ratio : (n_speeds, n_modes)
    modes : (n_speeds, n_dof, n_modes) complex mode shapes
    mac_min : (n_speeds,) worst MAC of the tracking step into each speed
    critical : tuple of CriticalSpeed, filled when ``harmonics`` were asked for
    speed_ratios : (n_shafts,) the rotor's shaft speed ratios (for excitation
        lines of other shafts and whirl relative to them)
    residual : (n_speeds, n_modes) or None
        Backward error of each eigenpair on the full model, ``|T x| / ((|l|^2 |M| + |l| |D| + |K|) |x|)``
        (``method='refine'``; about 1e-16 when exact); None for the dense and the reduced solve.
    method : str
        'dense' (eig of the state matrix), 'refine' (Ritz start refined on the full model) or
        'basis' (the user's projection).
    result : int
        ``RESULTS.successful``; ``RESULTS.residual_too_large`` when a refined pair stayed above its
        tolerance after the dense fallback; else ``RESULTS.tracking_uncertain`` when a tracking step
        has ``mac_min < 0.5`` (a mode may have jumped between branches; refine the grid at
        :attr:`uncertain_speeds`).
    fingerprint : str or None
        Digest of the rotor's numbers (see :func:`fingerprint`), checked by ``critical_speeds``.
    """

    speeds: object
    eigenvalues: object
    wd: object
    wn: object
    damping_ratio: object
    log_dec: object
    whirl: object
    whirl_ratio: object
    modes: object
    mac_min: object
    topology: object = None
    critical: tuple = ()
    speed_ratios: object = None
    result: object = 0
    fingerprint: object = None
    residual: object = None
    method: str = "dense"

    @property
    def uncertain_speeds(self):
        """(k, 2) speed intervals [rad/s] of the tracking steps with ``mac_min < 0.5``."""
        m = np.asarray(self.mac_min)
        sp = np.asarray(self.speeds)
        i = np.nonzero(m[1:] < _MAC_TRACK_MIN)[0]
        return np.stack([sp[i], sp[i + 1]], axis=1) if i.size else np.zeros((0, 2))

    @property
    def mode_whirl(self):
        """Whirl of each tracked mode (majority over speeds above the first)."""
        w = np.asarray(self.whirl)[1:] if np.shape(self.whirl)[0] > 1 else np.asarray(self.whirl)
        s = np.sign(np.sum(w, axis=0))
        return s.astype(int)

    def spin(self, shaft):
        """+1 if shaft ``shaft`` turns with the positive reference spin, -1 if it counter-rotates.

        Raises
        ------
        ValueError
            If the shaft does not exist or the speed ratios are unknown.
        """
        if self.speed_ratios is None:
            raise ValueError("CampbellResult.speed_ratios: unknown (result not made by rotorjax.campbell)")
        r = np.asarray(self.speed_ratios, dtype=float).reshape(-1)
        if isinstance(shaft, bool) or not isinstance(shaft, (int, np.integer)) or not 0 <= shaft < r.size:
            raise ValueError(f"CampbellResult.spin: shaft {shaft!r} does not exist (shafts 0..{r.size - 1})")
        return 1 if r[shaft] > 0 else -1

    def whirl_relative_to(self, shaft):
        """(n_speeds, n_modes) whirl relative to shaft ``shaft``'s spin (+1 forward, -1 backward, 0 mixed).

        ``whirl`` is relative to the positive reference spin; for a
        counter-rotating shaft forward and backward swap.
        """
        return np.asarray(self.whirl).astype(int) * self.spin(shaft)

    def mode_whirl_relative_to(self, shaft):
        """:attr:`mode_whirl` relative to shaft ``shaft``'s spin."""
        return self.mode_whirl * self.spin(shaft)

    @property
    def unstable(self):
        """(n_speeds, n_modes) bool: damping ratio below ``-1e-9``, rigid-body modes excepted (the one
        tolerance of :func:`rotorjax.analysis.linear.modal.unstable_mask`, shared with
        :attr:`ModalResult.stable` and :func:`~rotorjax.stability_threshold`)."""
        return unstable_mask(self.eigenvalues, self.wn)

    def table(self, unit="rpm", freq_unit="Hz", every=None):
        """Text table of tracked damped frequencies (rows: speeds) and the critical speeds."""
        from ...units import from_rads
        sp = np.asarray(self.speeds)
        wd = np.asarray(self.wd)
        step = every or max(1, len(sp) // 20)
        names = {1: "F", -1: "B", 0: "M"}
        mw = self.mode_whirl
        head = f"{'speed [' + unit + ']':>14} " + " ".join(f"{'mode ' + str(j) + names[int(mw[j])]:>11}" for j in range(wd.shape[1]))
        lines = [f"damped natural frequencies [{freq_unit}]", head]
        for i in list(range(0, len(sp), step)) + ([len(sp) - 1] if (len(sp) - 1) % step else []):
            lines.append(f"{float(from_rads(sp[i], unit)):14.6g} " + " ".join(
                f"{float(from_rads(x, freq_unit)):11.5g}" for x in wd[i]))
        if self.critical:
            lines.append("")
            lines.append("critical speeds")
            shafts = any(getattr(c, "shaft", None) is not None for c in self.critical)
            lines.append(f"{'harmonic':>8} {'mode':>5} {'whirl':>8} {'speed [' + unit + ']':>14} "
                         f"{'freq [' + freq_unit + ']':>12} {'log dec':>9}"
                         + (f" {'shaft':>5} {'whirl/shaft':>11}" if shafts else ""))
            for c in self.critical:
                extra = ""
                if shafts:
                    sh = "-" if c.shaft is None else str(c.shaft)
                    extra = f" {sh:>5} {c.shaft_whirl_name:>11}"
                lines.append(f"{c.harmonic:8.3g} {c.mode:5d} {c.whirl_name:>8} {float(from_rads(c.speed, unit)):14.6g} "
                             f"{float(from_rads(c.frequency, freq_unit)):12.6g} {c.log_dec:9.4g}" + extra)
        return "\n".join(lines)

    def plot(self, harmonics=(1,), unit="rpm", freq_unit="Hz", ax=None, shaft_names=None):
        """Campbell diagram; see :func:`rotorjax.plot.plot_campbell`."""
        from ...plot import plot_campbell
        return plot_campbell(self, harmonics=harmonics, unit=unit, freq_unit=freq_unit, ax=ax,
                             shaft_names=shaft_names)


def _n_candidates(m, n_modes):
    return min(m, n_modes + max(4, n_modes // 2))


def _campbell_arrays(rotor, speeds, n_modes, basis, ix, iy, batch):
    ix, iy = np.asarray(ix), np.asarray(iy)
    lm = linear_model(rotor, basis)
    n_cand = _n_candidates(lm.n, n_modes)
    f = lambda s: modal_core(lm, s, n_cand, ix, iy)
    if batch is None or batch >= speeds.shape[0]:
        r = jax.vmap(f)(speeds)
    else:
        r = jax.lax.map(f, speeds, batch_size=batch)
    # track in generalised coordinates: the reduced shapes are much shorter than the physical ones
    order, mmin = track_modes(r["shapes"] if basis is None else r["zshapes"], n_modes, r["rigid"])
    take = lambda a: jnp.take_along_axis(a, order, axis=1)
    lam = take(r["eigenvalues"])
    rigid = take(r["rigid"])
    wd, wn, zeta, ld = modal_quantities(lam, rigid)
    shapes = jnp.take_along_axis(r["shapes"], order[:, None, :], axis=2)
    return dict(speeds=speeds, eigenvalues=lam, wd=wd, wn=wn, damping_ratio=zeta, log_dec=ld,
                whirl=take(r["whirl"]), whirl_ratio=take(r["whirl_ratio"]), modes=shapes, mac_min=mmin)


_campbell_jit = jax.jit(_campbell_arrays, static_argnums=(2, 4, 5, 6))


_DENSE_MAX = 64          # models with at most this many DOFs keep the dense eig (measured, benchmarks/campbell.py)
_START_TOL = 1e-2        # a refined eigenvalue farther than this (relative) from its Ritz start jumped modes


def _n_ritz(n, n_modes):
    """Undamped modes in the Ritz basis of the default path: twice the tracking candidates (at most n - 8)."""
    return int(max(1, min(n - 8, 2 * _n_candidates(n, n_modes))))


def ritz_basis(rotor, n_modes):
    """The Ritz basis of the default (refined) path: :func:`~rotorjax.reduction.modal_basis` with
    bearing attachment shapes; traceable (all attachment shapes kept) when the rotor is traced."""
    from ...reduction import _basis_stage1, _basis_stage2, modal_basis
    nb = _n_ritz(rotor.n_dof, n_modes)
    if not any(isinstance(x, jax.core.Tracer) for x in jax.tree_util.tree_leaves(rotor)):
        return modal_basis(rotor, nb)
    from .state_space import _port_matrix
    P = _port_matrix(rotor)
    P = jnp.asarray(P[np.abs(P).sum(axis=1) > 0])
    sp = jnp.zeros(())
    Phi, S, g, U, _ = _basis_stage1(rotor, sp, nb, P, None)
    keep = jnp.arange(min(P.shape[0], rotor.n_dof - nb))
    return _basis_stage2(rotor, sp, Phi, S, g, U, keep[::-1] + (P.shape[0] - keep.shape[0]))


def _refined_impl(rotor, speeds, lam0, x0, ix, iy):
    """Refine tracked Ritz pairs ``(n_speeds, k)``, ``(n_speeds, n, k)`` on the full model; quantities."""
    ix, iy = np.asarray(ix), np.asarray(iy)
    fm = _eigen.full_model(rotor)
    lam, x, res = jax.vmap(lambda s, l, v: _eigen.refine_pairs(fm, s, l, v))(speeds, lam0, x0)
    q = jax.vmap(_normalise)(x)
    whirl, ratio = jax.vmap(lambda v: whirl_of(v, jnp.asarray(ix), jnp.asarray(iy)))(q)
    # rigid-body modes: |lambda| below the tolerance of modal_core, relative to sqrt(max |M^-1 K|) ~ w_max
    scale = jnp.sqrt(jnp.max(jnp.abs(jax.lax.stop_gradient(lam0)), axis=1, keepdims=True)
                     * jnp.max(jnp.abs(jax.lax.stop_gradient(lam0))))
    rigid = jnp.abs(lam) < 1e-6 * scale
    wd, wn, zeta, ld = modal_quantities(lam, rigid)
    # a pair that left its start (converged to another mode) counts as not converged
    far = jnp.abs(lam - lam0) > _START_TOL * jnp.maximum(jnp.abs(lam0), 1e-300)
    res = jnp.where(far | ~jnp.isfinite(res), jnp.inf, res)
    return dict(eigenvalues=lam, wd=wd, wn=wn, damping_ratio=zeta, log_dec=ld, whirl=whirl, whirl_ratio=ratio,
                modes=q, residual=res)


_refined_jit = jax.jit(_refined_impl, static_argnums=(4, 5))


def _dense_start_impl(rotor, speeds, n_cand, ix, iy):
    lm = linear_model(rotor)
    r = jax.vmap(lambda s: modal_core(lm, s, n_cand, np.asarray(ix), np.asarray(iy)))(speeds)
    return r["eigenvalues"], r["shapes"]


_dense_start_jit = jax.jit(_dense_start_impl, static_argnums=(2, 3, 4))


def _fallback(rotor, speeds, out, x0, ix, iy):
    """Dense eig at the speeds with a pair above tolerance, matched to the Ritz shapes by MAC, refined again."""
    res = np.asarray(out["residual"])
    bad = np.nonzero(~(res <= _eigen.RESIDUAL_TOL).all(axis=1))[0]
    if bad.size == 0:
        return out
    k = res.shape[1]
    pad = np.concatenate([bad, np.repeat(bad[-1:], -bad.size % 8)])
    n_cand = _n_candidates(rotor.n_dof, k)
    lam_d, x_d = _dense_start_jit(rotor, speeds[pad], n_cand, ix, iy)
    S = np.asarray(jax.vmap(mac)(jnp.asarray(x0)[pad], x_d))                        # (nb, k, n_cand)
    pick = np.asarray(jax.vmap(lambda Si: _greedy_assign(Si, k))(jnp.asarray(S)))[:, :k]
    lam_s = np.take_along_axis(np.asarray(lam_d), pick, axis=1)
    x_s = np.take_along_axis(np.asarray(x_d), pick[:, None, :], axis=2)
    new = _refined_jit(rotor, speeds[pad], jnp.asarray(lam_s), jnp.asarray(x_s), ix, iy)
    out = {key: np.array(v) for key, v in out.items()}
    for key in new:
        out[key][bad] = np.asarray(new[key])[:bad.size]
    return {key: jnp.asarray(v) for key, v in out.items()}


def _campbell_refined(rotor, speeds, n_modes, ix, iy, batch):
    """Default path above ``_DENSE_MAX`` DOFs: reduced sweep (Ritz basis) for starts and tracking,
    Newton refinement of the tracked pairs on the full banded model, dense fallback where needed."""
    T = ritz_basis(rotor, n_modes)
    start = _campbell_jit(rotor, speeds, n_modes, T, ix, iy, batch)
    out = _refined_jit(rotor, speeds, start["eigenvalues"], start["modes"], ix, iy)
    traced = any(isinstance(x, jax.core.Tracer) for x in jax.tree_util.tree_leaves((rotor, speeds)))
    if not traced:
        out = _fallback(rotor, speeds, out, start["modes"], ix, iy)
    out["speeds"] = speeds
    out["mac_min"] = start["mac_min"]
    return out


_Key = StaticArray      # hashable static array (rotorjax._pytree.StaticArray)


_MEMORY_BUDGET = 512 * 2**20      # bytes of eigen-workspace held at once by a sweep


def _auto_batch(m, n_speeds):
    """Speeds per batch so that the state matrices and eigenvectors of one batch stay within
    ``_MEMORY_BUDGET`` (about 48 bytes per entry of a 2m x 2m state matrix); None: all at once."""
    per_speed = 48 * (2 * m) ** 2
    b = max(1, _MEMORY_BUDGET // per_speed)
    return None if b >= n_speeds else int(b)


def _result_code(res):
    """Result code of a sweep (concrete: worst of residual and tracking; traced: residual only)."""
    if isinstance(res.eigenvalues, jax.core.Tracer) or isinstance(res.mac_min, jax.core.Tracer):
        if res.residual is None:
            return RESULTS.successful
        return jnp.where(jnp.all(res.residual <= _eigen.RESIDUAL_TOL), RESULTS.successful,
                         RESULTS.residual_too_large)
    if res.residual is not None and not np.all(np.asarray(res.residual) <= _eigen.RESIDUAL_TOL):
        return RESULTS.residual_too_large
    if np.any(np.asarray(res.mac_min) < _MAC_TRACK_MIN):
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
        return "dense" if rotor.n_dof <= _DENSE_MAX else "refine"
    return method


def campbell(rotor, speeds, n_modes=12, basis=None, harmonics=None, batch=None, method="auto"):
    """Campbell diagram over a speed grid (one compiled, vectorised call).

    Parameters
    ----------
    rotor : Rotor
    speeds : (n_speeds,) array
        Reference speeds [rad/s], non-negative, increasing (tracking runs in this order).
    n_modes : int
        Modes to track (the lowest ``n_modes`` by natural frequency at the first speed).
    basis : array, optional
        Reduced basis from :func:`rotorjax.reduction.modal_basis` for large models.
    harmonics : sequence, optional
        Excitation orders ``k`` (``frequency = k * speed``; 1 = synchronous,
        0.5, 2, ...) or pairs ``(k, shaft)`` (``k`` times that shaft's speed)
        whose crossings with every tracked mode are returned as
        ``result.critical`` (refined by Newton iteration on the eigenproblem;
        see :func:`rotorjax.critical_speeds`).
    batch : int, optional
        Solve the speeds in batches of this size (``lax.map``) to bound memory;
        default: chosen so that a batch holds about 512 MB of eigen-workspace
        (all speeds at once for small models).
    method : {'auto', 'dense', 'refine'}
        'dense': eig of the full state matrix at every speed. 'refine': a Ritz
        basis (:func:`ritz_basis`) gives starting pairs and the tracking, each
        tracked pair is refined by Newton iteration on the full model with a
        block-tridiagonal LU (exact: backward error in ``result.residual``), with
        the dense solve as fallback where a pair does not converge. 'auto'
        (default): 'dense' up to 64 DOFs, 'refine' above. With ``basis`` the
        analysis is the reduced model's (no refinement).

    Returns
    -------
    CampbellResult
    """
    require_x64()
    speeds_array("campbell.speeds", speeds)
    speeds = jnp.atleast_1d(jnp.asarray(speeds, dtype=float))
    check_basis("campbell.basis", rotor, basis)
    m = rotor.n_dof if basis is None else basis.shape[1]
    if not 1 <= int(n_modes) <= m:
        raise ValueError(f"campbell.n_modes: must be between 1 and {m}, got {n_modes}")
    require_mass(rotor, basis)
    how = resolve_method("campbell.method", method, rotor, basis)
    ix, iy = node_xy_index(rotor)
    if how == "refine":
        if batch is None:
            batch = _auto_batch(_n_ritz(rotor.n_dof, int(n_modes)) + 8, speeds.shape[0])
        out = _campbell_refined(rotor, speeds, int(n_modes), _Key(ix), _Key(iy), batch)
    else:
        if batch is None:
            batch = _auto_batch(m, speeds.shape[0])
        out = _campbell_jit(rotor, speeds, int(n_modes), basis, _Key(ix), _Key(iy), batch)
    res = CampbellResult(topology=rotor.topology, speed_ratios=rotor.speed_ratios, method=how,
                         fingerprint=fingerprint(rotor, basis), **out)
    res = res.replace(result=_result_code(res))
    if harmonics:
        from .critical import critical_speeds
        crit = critical_speeds(rotor, res, harmonics=harmonics, basis=basis)
        res = res.replace(critical=tuple(crit))
    return res
