"""Integrator choices of :func:`rotorjax.transient`: :class:`Newmark` and :class:`RK4` configuration pytrees.

Small frozen pytrees in the spirit of diffrax's solver objects: the numbers that may be traced (Newmark's
``beta``, ``gamma`` and Newton tolerance) are leaves, so ``jit``/``vmap``/``grad`` see them as arguments and
a new value reuses the compiled program; the step choice (``dt`` or ``substeps``, which set the number of
integration steps per output) and the Newton iteration cap are static fields (a new value recompiles).

The schemes themselves are in :mod:`rotorjax.analysis.time.newmark` (Newmark 1959, predictor/corrector form
of Geradin & Rixen 2015 section 7.3) and :mod:`rotorjax.analysis.time.rk4` (classical Runge-Kutta-Nystrom).
"""
from __future__ import annotations

import numpy as np
import jax
from jax.core import Tracer  # type: ignore[attr-defined]

from ..._pytree import Leaf, PyTree, pytree_dataclass, static_field

__all__ = ["Newmark", "RK4", "Solver"]


def _concrete(x):
    return not any(isinstance(v, Tracer) for v in jax.tree_util.tree_leaves(x))


def _check_step(where, dt, substeps):
    """Validate the static step choice of a solver (``dt`` [s] or ``substeps`` per output, not both)."""
    if dt is not None and substeps is not None:
        raise ValueError(f"{where}: give dt= or substeps=, not both")
    if dt is not None:
        if not _concrete(dt):
            raise ValueError(f"{where}.dt: the step sets the number of steps (static); give a Python number, or "
                             "substeps= with traced output times")
        if not (np.ndim(dt) == 0 and np.isfinite(float(dt)) and float(dt) > 0):
            raise ValueError(f"{where}.dt: must be a positive finite step [s], got {dt!r}")
    if substeps is not None and (isinstance(substeps, bool) or int(substeps) != substeps or int(substeps) < 1):
        raise ValueError(f"{where}.substeps: must be a positive integer, got {substeps!r}")


@pytree_dataclass
class Newmark(PyTree):
    """Implicit Newmark-beta integrator with Newton iterations on the force-element ports.

    Parameters
    ----------
    beta, gamma : float (traced leaves)
        Newmark parameters; the default average-acceleration rule ``1/4, 1/2`` is unconditionally stable
        and conserves the energy of undamped linear systems; ``gamma > 1/2`` adds numerical damping.
        ``beta > 0`` and ``gamma >= 1/2`` (checked when given as numbers).
    newton_tol : float (traced leaf)
        Newton stops when the update is below ``newton_tol * (clearance + |d|)``.
    max_iter : int (static)
        Newton iterations per step at most.
    dt : float, optional (static)
        Largest integration step [s]: the step is the output spacing divided by ``k = ceil(spacing / dt)``.
    substeps : int, optional (static)
        Integration steps per output interval (instead of ``dt``). Default: one step per output.
    """

    beta: Leaf = 0.25
    gamma: Leaf = 0.5
    newton_tol: Leaf = 1e-10
    max_iter: int = static_field(default=30)
    dt: float | None = static_field(default=None)
    substeps: int | None = static_field(default=None)

    #: name of the scheme in :attr:`rotorjax.TransientResult.method`
    method = "newmark"

    def __post_init__(self):
        # numbers or stacks of numbers (a batch of solvers for vmap): every entry is checked
        if _concrete((self.beta, self.gamma)):
            if not np.all(np.asarray(self.beta, dtype=float) > 0):
                raise ValueError(f"Newmark.beta: must be positive (this Newmark form divides by beta), got "
                                 f"{self.beta!r}")
            if not np.all(np.asarray(self.gamma, dtype=float) >= 0.5):
                raise ValueError(f"Newmark.gamma: must be >= 0.5 (smaller values are unstable), got {self.gamma!r}")
        if _concrete(self.newton_tol) and not np.all(np.asarray(self.newton_tol, dtype=float) > 0):
            raise ValueError(f"Newmark.newton_tol: must be positive, got {self.newton_tol!r}")
        if isinstance(self.max_iter, bool) or int(self.max_iter) != self.max_iter or int(self.max_iter) < 1:
            raise ValueError(f"Newmark.max_iter: must be a positive integer, got {self.max_iter!r}")
        _check_step("Newmark", self.dt, self.substeps)
        object.__setattr__(self, "max_iter", int(self.max_iter))
        if self.substeps is not None:
            object.__setattr__(self, "substeps", int(self.substeps))
        if self.dt is not None:
            object.__setattr__(self, "dt", float(self.dt))

    @property
    def explicit(self):
        """True when the rule is only conditionally stable (``2 beta < gamma``; False when traced)."""
        return _concrete((self.beta, self.gamma)) and bool(np.any(2 * np.asarray(self.beta, dtype=float)
                                                                  < np.asarray(self.gamma, dtype=float)))


@pytree_dataclass
class RK4(PyTree):
    """Explicit classical Runge-Kutta (RK4, Runge-Kutta-Nystrom form) integrator.

    Parameters
    ----------
    dt : float, optional (static)
        Largest integration step [s] (as :class:`Newmark`); ``transient`` refuses steps beyond the
        stability limit ``dt * w_max <= 2.8`` unless ``check_dt=False``.
    substeps : int, optional (static)
        Integration steps per output interval (instead of ``dt``).
    """

    dt: float | None = static_field(default=None)
    substeps: int | None = static_field(default=None)

    method = "rk4"
    explicit = True

    def __post_init__(self):
        _check_step("RK4", self.dt, self.substeps)
        if self.substeps is not None:
            object.__setattr__(self, "substeps", int(self.substeps))
        if self.dt is not None:
            object.__setattr__(self, "dt", float(self.dt))


#: either integrator
Solver = Newmark | RK4
