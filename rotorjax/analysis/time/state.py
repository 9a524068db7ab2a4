"""Where a transient starts and what it stores: :class:`InitialState` and :class:`SaveAt`.

Configuration pytrees of :func:`rotorjax.transient` (diffrax's ``y0`` and ``SaveAt``): the initial
displacement, velocity and shaft angle are traced leaves; the stored DOFs, whether velocities are stored and
the reverse-mode checkpointing are static (they set the shape of the outputs and the program).
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import jax
from jax.core import Tracer  # type: ignore[attr-defined]

from ..._pytree import Leaf, PyTree, pytree_dataclass, static_field

__all__ = ["InitialState", "SaveAt"]


@pytree_dataclass
class InitialState(PyTree):
    """Initial state at the first output time.

    Parameters
    ----------
    q : (n_dof,) array, 'equilibrium' or None (traced)
        Displacement on the free DOFs (zero by default); ``'equilibrium'`` starts from
        :func:`rotorjax.static_equilibrium` (stored as :attr:`equilibrium`, ``q = None``).
    v : (n_dof,) array or None (traced)
        Velocity on the free DOFs (zero by default).
    angle : float (traced)
        Rotation angle of the shaft at ``t[0]`` [rad].
    equilibrium : bool (static)
        Start from the static equilibrium (what ``q='equilibrium'`` sets).
    """

    q: Leaf = None
    v: Leaf = None
    angle: Leaf = 0.0
    equilibrium: bool = static_field(default=False)

    def __post_init__(self):
        if isinstance(self.q, str):
            if self.q != "equilibrium":
                raise ValueError(f"InitialState.q: an array or 'equilibrium', got {self.q!r}")
            object.__setattr__(self, "q", None)
            object.__setattr__(self, "equilibrium", True)
        if self.equilibrium and self.q is not None:
            raise ValueError("InitialState: give q= or equilibrium=True, not both")
        object.__setattr__(self, "equilibrium", bool(self.equilibrium))

    @classmethod
    def from_result(cls, result):
        """Continue a run: the final state (``q_final``, ``v_final``, last angle) of a :class:`TransientResult`."""
        return cls(q=result.q_final, v=result.v_final, angle=result.angle[-1])


@pytree_dataclass
class SaveAt(PyTree):
    """What a transient stores at its output times (all fields static).

    Parameters
    ----------
    probes : sequence of (node, dof), optional
        DOFs to store (default: all free DOFs).
    velocity : bool
        Store the velocities too (``TransientResult.v``).
    checkpoint : bool
        ``jax.checkpoint`` each output interval: reverse-mode memory of one state per output plus one
        interval of recomputed steps.
    """

    probes: Sequence[Any] | None = static_field(default=None)
    velocity: bool = static_field(default=False)
    checkpoint: bool = static_field(default=True)

    def __post_init__(self):
        if self.probes is not None:
            if any(isinstance(p, Tracer) for p in jax.tree_util.tree_leaves(self.probes)):
                raise ValueError("SaveAt.probes: (node, dof) pairs are static; give Python numbers and names")
            try:
                probes = tuple((int(n), str(d)) for n, d in self.probes)
            except (TypeError, ValueError):
                raise ValueError(f"SaveAt.probes: expected a sequence of (node, dof) pairs, got "
                                 f"{self.probes!r}") from None
            object.__setattr__(self, "probes", probes)
        object.__setattr__(self, "velocity", bool(self.velocity))
        object.__setattr__(self, "checkpoint", bool(self.checkpoint))
