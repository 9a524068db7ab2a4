"""Analyses, in three families that import downward only (``linear`` -> ``time`` -> ``base``).

- :mod:`rotorjax.analysis.linear`: frequency domain (state space, modes, Campbell, critical speeds,
  stability threshold, UCS map, forced response);
- :mod:`rotorjax.analysis.time`: the time-domain engine (force-element ports and loads, static
  equilibrium, linearisation, Newmark, RK4, speed profiles, transients);
- :mod:`rotorjax.analysis.base`: moving base (base-motion loads and matrices, ground motion, seismic outputs).
"""
from .linear import (BACKWARD, FORWARD, MIXED, CampbellResult, CriticalSpeed, CriticalSpeedMap, FRFResult,
                     ForcedResponse, LinearModel, ModalResult, Peak, ThresholdResult, Unbalance, campbell,
                     critical_speed_map, critical_speeds, frequency_response, harmonic_response, linear_model, mac,
                     modal, peaks, stability_threshold, state_matrix, synchronous_critical_speeds, track_modes,
                     unbalance_response)
from .base import (BaseMotion, RigidRotor, SeismicResult, base_motion_force, base_motion_load, base_motion_matrices,
                   base_transient, bearing_response, kanai_tajimi, manoeuvre, manoeuvre_campbell, manoeuvre_static,
                   manoeuvre_system, mass_properties, rigid_basis, rigid_rotor,
                   rocking_from_translation, seismic_response)

__all__ = [
    # linear
    "BACKWARD", "FORWARD", "MIXED", "CampbellResult", "CriticalSpeed", "CriticalSpeedMap", "FRFResult",
    "ForcedResponse", "LinearModel", "ModalResult", "Peak", "ThresholdResult", "Unbalance", "campbell",
    "critical_speed_map", "critical_speeds", "frequency_response", "harmonic_response", "linear_model", "mac",
    "modal", "peaks", "stability_threshold", "state_matrix", "synchronous_critical_speeds", "track_modes",
    "unbalance_response",
    # moving base
    "BaseMotion", "RigidRotor", "SeismicResult", "base_motion_force", "base_motion_load", "base_motion_matrices",
    "base_transient", "bearing_response", "kanai_tajimi", "manoeuvre", "manoeuvre_campbell", "manoeuvre_static",
    "manoeuvre_system", "mass_properties", "rigid_basis", "rigid_rotor",
    "rocking_from_translation", "seismic_response"]
