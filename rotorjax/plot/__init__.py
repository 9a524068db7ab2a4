"""Plots of rotorjax results (matplotlib).

Not imported by ``import rotorjax``: importing :mod:`rotorjax.plot` imports
matplotlib. The functions only read result arrays, never recompute; each
returns the Axes it drew into and accepts an existing one through ``ax``.

Functions
---------
plot_campbell
    Campbell diagram of a :class:`~rotorjax.CampbellResult`.
plot_campbell_log_dec
    Log decrement against speed of a :class:`~rotorjax.CampbellResult`.
plot_mode_shape
    3-D mode shape (orbits along the shaft) of a :class:`~rotorjax.ModalResult`.
plot_critical_speed_map
    Undamped critical speed map of a :class:`~rotorjax.CriticalSpeedMap`.
"""
from .campbell import plot_campbell, plot_campbell_log_dec
from .modes import node_amplitudes, plot_mode_shape
from .ucs import plot_critical_speed_map

__all__ = ["plot_campbell", "plot_campbell_log_dec", "plot_mode_shape", "node_amplitudes",
           "plot_critical_speed_map"]
