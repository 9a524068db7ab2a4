"""Result of a transient run: :class:`TransientResult` (stored outputs, final state, status and result code)."""
from __future__ import annotations

import numpy as np

from ..._pytree import pytree_dataclass
from ..._results import RESULTS, HasResult

__all__ = ["TransientResult", "STATUS"]

STATUS = {0: "ok", 1: "diverged", 2: "clearance_exceeded"}


# ------------------------------------------------------------------------------------------------ result
@pytree_dataclass(static=("probes", "method", "dof_labels"))
class TransientResult(HasResult):
    """Result of :func:`transient` (arrays at the stored times).

    Attributes
    ----------
    t : (n_out,) times [s]
    q : (n_out, n_probe) displacements at the probes (all free DOFs when no probes were given)
    v : (n_out, n_probe) velocities, or None (``SaveAt(velocity=False)``)
    forces : (n_out, n_elements, 2) force of each element on its node [N]
    displacements : (n_out, n_elements, 2) element (relative) displacements [m]
    speed, angle : (n_out,) reference speed [rad/s] and rotation angle [rad]
    status : int, 0 ok, 1 diverged, 2 clearance_exceeded (:attr:`status_name`); :attr:`result` is the
        same outcome as a shared result code (``RESULTS.successful``, ``diverged``, ``clearance_exceeded``)
    fail_time : float, time of the first failed step (nan when ok)
    fail_element : int, element index for ``clearance_exceeded`` (-1 otherwise)
    q_final, v_final : (n_dof,) physical state at the end (continue a run from it)
    dt : float, integration step [s]
    probes : tuple of (node, dof) or None (static)
    result : int, :data:`rotorjax.RESULTS` code: ``successful``, ``diverged``, ``clearance_exceeded``, or
        ``inaccurate_step`` (finished, but the RK4 step is outside the stability region of a damped mode of
        the linearised model: the numbers may be wrong; ``ok`` stays True, ``successful`` is False)
    newton_iterations : int, Newmark's Newton iterations (element-force evaluations) summed over all steps
        (0 for RK4 and without elements)
    """

    t: object
    q: object
    v: object
    forces: object
    displacements: object
    speed: object
    angle: object
    status: object
    fail_time: object
    fail_element: object
    q_final: object
    v_final: object
    dt: object
    probes: object = None
    method: str = "newmark"
    dof_labels: object = None
    result: object = None
    newton_iterations: object = None

    @property
    def status_name(self):
        """'ok', 'diverged', 'clearance_exceeded', or 'inaccurate_step' (finished, step in doubt)."""
        if int(self.status) == 0 and self.result is not None and int(self.result) == RESULTS.inaccurate_step:
            return "inaccurate_step"
        return STATUS[int(self.status)]

    @property
    def successful(self):
        """True when the run finished without failure and without an accuracy warning (``result == 0``)."""
        return self.ok and (self.result is None or int(self.result) == RESULTS.successful)

    @property
    def ok(self):
        """True when the run finished without failure."""
        return int(self.status) == 0

    @property
    def valid(self):
        """(n_out,) bool: stored points before the first failure."""
        t = np.asarray(self.t)
        return np.ones(t.shape, bool) if self.ok else t < float(self.fail_time)

    def column(self, node, dof):
        """Column of ``q`` holding ``(node, dof)``."""
        key = (int(node), str(dof))
        if key not in self.dof_labels:
            raise ValueError(f"TransientResult: ({node}, {dof!r}) was not stored; stored probes: "
                             f"{list(self.dof_labels)[:8]}{' ...' if len(self.dof_labels) > 8 else ''}")
        return self.dof_labels.index(key)

    def displacement(self, node, dof):
        """(n_out,) displacement history of ``(node, dof)``."""
        return self.q[:, self.column(node, dof)]

    def velocity(self, node, dof):
        """(n_out,) velocity history of ``(node, dof)`` (needs ``SaveAt(velocity=True)``)."""
        if self.v is None:
            raise ValueError("TransientResult.velocity: run transient(..., saveat=SaveAt(velocity=True))")
        return self.v[:, self.column(node, dof)]

    def orbit(self, node):
        """``(x, y)`` histories of ``node``."""
        return self.displacement(node, "x"), self.displacement(node, "y")
