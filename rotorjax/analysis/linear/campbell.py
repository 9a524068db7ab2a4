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
import jax.numpy as jnp

from ..._config import require_x64
from ..._deprecate import renamed
from ..._pytree import StaticArray, pytree_dataclass
from ..._validate import grid, host_f64, is_traced
from ...units import from_rads
from ._modes import unstable_mask
from ._sweep import auto_batch, campbell_jit, campbell_refined, n_ritz, resolve_method, result_code, ritz_basis
from ._tracking import MAC_TRACK_MIN, check_basis, fingerprint, mac, track_modes
from .critical import critical_speeds
from .state_space import linear_model, node_xy_index, require_mass

__all__ = ["CampbellResult", "campbell", "track_modes", "mac", "check_basis", "fingerprint", "ritz_basis"]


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
        i = np.nonzero(m[1:] < MAC_TRACK_MIN)[0]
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

    def table(self, speed_unit="rpm", freq_unit="Hz", every=None, *, unit=None):
        """Text table of tracked damped frequencies (rows: speeds) and the critical speeds."""
        speed_unit = renamed("CampbellResult.table", "unit", unit, "speed_unit", speed_unit)
        sp = np.asarray(self.speeds)
        wd = np.asarray(self.wd)
        step = every or max(1, len(sp) // 20)
        names = {1: "F", -1: "B", 0: "M"}
        mw = self.mode_whirl
        head = f"{'speed [' + speed_unit + ']':>14} " + " ".join(f"{'mode ' + str(j) + names[int(mw[j])]:>11}" for j in range(wd.shape[1]))
        lines = [f"damped natural frequencies [{freq_unit}]", head]
        for i in list(range(0, len(sp), step)) + ([len(sp) - 1] if (len(sp) - 1) % step else []):
            lines.append(f"{float(from_rads(sp[i], speed_unit)):14.6g} " + " ".join(
                f"{float(from_rads(x, freq_unit)):11.5g}" for x in wd[i]))
        if self.critical:
            lines.append("")
            lines.append("critical speeds")
            shafts = any(getattr(c, "shaft", None) is not None for c in self.critical)
            lines.append(f"{'harmonic':>8} {'mode':>5} {'whirl':>8} {'speed [' + speed_unit + ']':>14} "
                         f"{'freq [' + freq_unit + ']':>12} {'log dec':>9}"
                         + (f" {'shaft':>5} {'whirl/shaft':>11}" if shafts else ""))
            for c in self.critical:
                extra = ""
                if shafts:
                    sh = "-" if c.shaft is None else str(c.shaft)
                    extra = f" {sh:>5} {c.shaft_whirl_name:>11}"
                lines.append(f"{c.harmonic:8.3g} {c.mode:5d} {c.whirl_name:>8} {float(from_rads(c.speed, speed_unit)):14.6g} "
                             f"{float(from_rads(c.frequency, freq_unit)):12.6g} {c.log_dec:9.4g}" + extra)
        return "\n".join(lines)

    def plot(self, harmonics=(1,), unit="rpm", freq_unit="Hz", ax=None, shaft_names=None):
        """Campbell diagram; see :func:`rotorjax.plot.plot_campbell`."""
        from ...plot import plot_campbell  # deferred: rotorjax.plot loads matplotlib
        return plot_campbell(self, harmonics=harmonics, unit=unit, freq_unit=freq_unit, ax=ax,
                             shaft_names=shaft_names)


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
    grid("campbell.speeds", speeds)
    speeds = jnp.atleast_1d(speeds) if is_traced(speeds) else host_f64(np.atleast_1d(speeds))  # host: no XLA copy
    check_basis("campbell.basis", rotor, basis)
    m = rotor.n_dof if basis is None else basis.shape[1]
    if not 1 <= int(n_modes) <= m:
        raise ValueError(f"campbell.n_modes: must be between 1 and {m}, got {n_modes}")
    how = resolve_method("campbell.method", method, rotor, basis)
    require_mass(rotor, basis, mass=how == "refine")     # the dense and basis paths: linear_model checks it
    ix, iy = node_xy_index(rotor)
    if how == "refine":
        if batch is None:
            batch = auto_batch(n_ritz(rotor.n_dof, int(n_modes)) + 8, speeds.shape[0])
        out = campbell_refined(rotor, speeds, int(n_modes), StaticArray(ix), StaticArray(iy), batch)
    else:
        if batch is None:
            batch = auto_batch(m, speeds.shape[0])
        out = campbell_jit(linear_model(rotor, basis), speeds, int(n_modes), StaticArray(ix), StaticArray(iy), batch)
    res = CampbellResult(topology=rotor.topology, speed_ratios=rotor.speed_ratios, method=how,
                         fingerprint=fingerprint(rotor, basis), **out)
    res = res.replace(result=result_code(res))
    if harmonics:
        crit = critical_speeds(rotor, res, harmonics=harmonics, basis=basis)
        res = res.replace(critical=tuple(crit))
    return res
