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
plot_bode, plot_polar, plot_orbit, plot_frf
    Forced response (:class:`~rotorjax.ForcedResponse`, :class:`~rotorjax.FRFResult`):
    Bode, polar (Nyquist), orbits at one speed, receptance FRFs.
"""
# linear analyses: Campbell diagrams, mode shapes, the undamped critical speed map
from .campbell import plot_campbell, plot_campbell_log_dec
from .modes import node_amplitudes, plot_mode_shape
from .ucs import plot_critical_speed_map
# forced response: Bode, polar, orbits at one speed, receptance FRFs
from .forced import plot_bode, plot_frf, plot_orbit, plot_polar
# transient results (rotorjax.TransientResult, rotorjax.signal): time histories, orbits with clearance circles,
# amplitude spectra with order lines, run-up waterfalls, Poincare sections, bifurcation diagrams
from .transient import (plot_bifurcation, plot_poincare, plot_spectrum, plot_time, plot_waterfall,
                        plot_orbit as plot_transient_orbit)
# industry checks (the API 617 Level I chart); fluid-film bearings (the pressure field of a finite bearing)
from .api import plot_level1
from .bearing import plot_film_pressure
# uncertainty (rotorjax.uq): Campbell and Bode with percentile bands, histograms, Sobol' indices
from .uq import plot_bode_bands, plot_campbell_bands, plot_histogram, plot_sobol
# figures for files only: plain matplotlib Figures, pyplot never imported (scripts, the rotorjax command)
from ._style import pyplot_free

__all__ = ["plot_campbell", "plot_campbell_log_dec", "plot_mode_shape", "node_amplitudes", "plot_critical_speed_map",
           "plot_bode", "plot_polar", "plot_orbit", "plot_frf",
           "plot_time", "plot_transient_orbit", "plot_spectrum", "plot_waterfall", "plot_poincare", "plot_bifurcation",
           "plot_level1", "plot_film_pressure", "pyplot_free",
           "plot_campbell_bands", "plot_bode_bands", "plot_histogram", "plot_sobol"]
