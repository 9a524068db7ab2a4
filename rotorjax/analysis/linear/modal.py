"""Complex modal analysis at one speed (hydropower thesis 2022 eq. 1-5; Hassan 2000 eq. 3.61-3.63).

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

from ..._config import fast_compile_jit, require_x64
from ..._deprecate import renamed
from ..._pytree import StaticArray, pytree_dataclass
from ..._validate import finite
from ..._whirl import BACKWARD, FORWARD, MIXED, WHIRL_NAMES
from ...units import from_rads
from ._modes import STABILITY_TOL, modal_core, modal_quantities, unstable_mask, whirl_of
from ._sweep import campbell_refined, resolve_method
from ._tracking import check_basis
from .state_space import linear_model, node_xy_index, require_mass

__all__ = ["ModalResult", "modal", "modal_core", "FORWARD", "BACKWARD", "MIXED", "STABILITY_TOL", "unstable_mask", "whirl_of",
           "modal_quantities"]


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

    def table(self, freq_unit="rad/s", *, unit=None):
        """A text table of the modes (frequencies in ``freq_unit``)."""
        freq_unit = renamed("ModalResult.table", "unit", unit, "freq_unit", freq_unit)
        lines = [f"speed {float(from_rads(self.speed, freq_unit)):.6g} {freq_unit}",
                 f"{'mode':>4} {'wd [' + freq_unit + ']':>14} {'wn [' + freq_unit + ']':>14} {'zeta':>10} {'log dec':>10} whirl"]
        for i in range(len(np.asarray(self.wd))):
            if not bool(np.asarray(self.valid)[i]):
                continue
            lines.append(f"{i:4d} {float(from_rads(self.wd[i], freq_unit)):14.6g} {float(from_rads(self.wn[i], freq_unit)):14.6g} "
                         f"{float(self.damping_ratio[i]):10.4g} {float(self.log_dec[i]):10.4g} "
                         f"{WHIRL_NAMES[int(self.whirl[i])]}")
        return "\n".join(lines)

    def plot(self, mode=0, rotor=None, ax=None):
        """3-D mode shape (orbits along the shaft); see :func:`rotorjax.plot.plot_mode_shape`."""
        from ...plot import plot_mode_shape  # deferred: rotorjax.plot loads matplotlib
        return plot_mode_shape(self, mode, rotor=rotor, ax=ax)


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
    check_basis("modal.basis", rotor, basis)
    m = rotor.n_dof if basis is None else basis.shape[1]
    n_modes = m if n_modes is None else int(n_modes)
    if not 1 <= n_modes <= m:
        raise ValueError(f"modal.n_modes: must be between 1 and {m}, got {n_modes}")
    how = resolve_method("modal.method", method, rotor, basis)
    if how == "refine" and n_modes == m and method == "auto":
        how = "dense"                       # all modes: the dense eig is the way
    require_mass(rotor, basis, mass=how == "refine")     # the dense and basis paths: linear_model checks it
    ix, iy = node_xy_index(rotor)
    if how == "refine":
        sp = jnp.asarray(speed, dtype=float)
        out = campbell_refined(rotor, sp[None], n_modes, StaticArray(ix), StaticArray(iy), None)
        one = {k: v[0] for k, v in out.items() if k not in ("speeds", "mac_min")}
        return ModalResult(topology=rotor.topology, speed=sp, valid=jnp.ones(n_modes, bool), method=how, **one)
    out = _modal_jit(linear_model(rotor, basis), jnp.asarray(speed, dtype=float), n_modes, StaticArray(ix),
                     StaticArray(iy))
    return ModalResult(topology=rotor.topology, method="basis" if basis is not None else "dense", **out)


def _modal_impl(lm, speed, n_modes, ix, iy):
    ix, iy = np.asarray(ix), np.asarray(iy)
    r = modal_core(lm, speed, n_modes, ix, iy)
    wd, wn, zeta, ld = modal_quantities(r["eigenvalues"], r["rigid"])
    return dict(speed=speed, eigenvalues=r["eigenvalues"], wd=wd, wn=wn, damping_ratio=zeta, log_dec=ld,
                whirl=r["whirl"], whirl_ratio=r["whirl_ratio"], modes=r["shapes"], valid=r["valid"])


_modal_jit = fast_compile_jit(_modal_impl, static_argnums=(2, 3, 4))
