"""Result of the diameter optimisation, shared by :mod:`~rotorjax.design.optimise` and
:mod:`~rotorjax.design.separation` (private)."""
from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["OptimisationResult"]


@dataclasses.dataclass(frozen=True)
class OptimisationResult:
    """Outcome of :func:`optimise_diameters`.

    Attributes
    ----------
    elements : tuple of int
    d_initial, d_final : arrays of outer diameters [m]
    q_initial, q_final : threshold cross-coupling [N/m]
    mass_initial, mass_final, mass_limit : shaft mass [kg]
    history : array of q* per iteration [N/m] (with a separation constraint: per accepted iterate)
    n_evaluations : number of q* evaluations (each with its gradient)
    wall_time : seconds, compilation included
    rotor_initial, rotor_final : Rotor
    separation : (lower, upper) pair of floats or None
        With a separation constraint: the band edges [rad/s] (margins applied) that the
        tracked critical speeds must stay outside; ``None`` without one.
    critical_initial, critical_final : arrays [rad/s]
        The tracked critical speeds of the initial and the returned design (empty
        without a separation constraint).
    critical_sides : tuple of str
        ``'below'`` or ``'above'`` the band, for each tracked critical speed.
    separation_satisfied : bool or None
        Whether every tracked critical speed of the returned design lies outside the
        band, on its side (``None`` without a separation constraint).
    multipliers : array
        Final augmented-Lagrangian multipliers of the separation constraints
        (dimensionless; zero for an inactive constraint).
    critical_history : (n_history, n_critical) array [rad/s]
        Tracked critical speeds along ``history``.
    """

    elements: tuple
    d_initial: np.ndarray
    d_final: np.ndarray
    q_initial: float
    q_final: float
    mass_initial: float
    mass_final: float
    mass_limit: float
    history: np.ndarray
    n_evaluations: int
    wall_time: float
    rotor_initial: object
    rotor_final: object
    separation: object = None
    critical_initial: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    critical_final: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    critical_sides: tuple = ()
    separation_satisfied: object = None
    multipliers: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    critical_history: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def improvement(self):
        """``q_final / q_initial``."""
        return self.q_final / self.q_initial

    def plot(self, ax=None):
        """Convergence history of q* (and the diameters) as a figure."""
        import matplotlib.pyplot as plt
        if ax is None:
            fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
        else:
            ax2 = None
        ax.plot(np.arange(len(self.history)), np.asarray(self.history) / 1e3, "o-", ms=3, color="#1f5fa8")
        ax.set_xlabel("iteration")
        ax.set_ylabel("threshold cross-coupling q* [kN/m]")
        ax.grid(alpha=0.3)
        if ax2 is not None:
            e = np.arange(len(self.d_initial))
            ax2.bar(e - 0.2, 1e3 * np.asarray(self.d_initial), 0.4, label="initial", color="#bbbbbb")
            ax2.bar(e + 0.2, 1e3 * np.asarray(self.d_final), 0.4, label="optimised", color="#e07020")
            ax2.set_xticks(e, [str(i) for i in self.elements])
            ax2.set_xlabel("shaft element")
            ax2.set_ylabel("outer diameter [mm]")
            ax2.legend()
        return ax
