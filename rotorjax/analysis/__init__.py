"""Analyses of the linear model: modal, Campbell, critical speeds, stability."""
from .linear.campbell import CampbellResult, campbell, mac, track_modes
from .linear.critical import (CriticalSpeed, CriticalSpeedMap, ThresholdResult, critical_speed_map, critical_speeds,
                       stability_threshold, synchronous_critical_speeds)
from .linear.state_space import LinearModel, linear_model, state_matrix
from .linear.modal import BACKWARD, FORWARD, MIXED, ModalResult, modal

__all__ = ["CampbellResult", "campbell", "mac", "track_modes", "CriticalSpeed", "CriticalSpeedMap",
           "ThresholdResult", "critical_speed_map", "critical_speeds", "stability_threshold",
           "synchronous_critical_speeds", "LinearModel", "linear_model", "state_matrix", "BACKWARD", "FORWARD",
           "MIXED", "ModalResult", "modal"]

# forced response (unbalance, harmonic forces, FRFs) and API 684 peaks
from .linear.forced import FRFResult, ForcedResponse, frequency_response, harmonic_response, unbalance_response  # noqa: E402
from .linear.unbalance import Peak, Unbalance, peaks  # noqa: E402

__all__ += ["FRFResult", "ForcedResponse", "frequency_response", "harmonic_response", "unbalance_response", "Peak",
            "Unbalance", "peaks"]

# moving base: ground motion and aircraft manoeuvres (issue 6)
from .base.base_motion import (BaseMotion, base_motion_force, base_motion_load, base_motion_matrices,  # noqa: E402
                          base_transient, kanai_tajimi, manoeuvre, manoeuvre_campbell, manoeuvre_static,
                          manoeuvre_system, read_ground_motion_csv)

__all__ += ["BaseMotion", "base_motion_force", "base_motion_load", "base_motion_matrices", "base_transient",
            "kanai_tajimi", "manoeuvre", "manoeuvre_campbell", "manoeuvre_static", "manoeuvre_system",
            "read_ground_motion_csv"]

# seismic outputs and the rigid-body rotor of paper 003 (issue 6)
from .base.seismic import (RigidRotor, SeismicResult, bearing_response, mass_properties, rigid_basis,  # noqa: E402
                      rigid_rotor, rocking_from_translation, seismic_response)

__all__ += ["RigidRotor", "SeismicResult", "bearing_response", "mass_properties", "rigid_basis", "rigid_rotor",
            "rocking_from_translation", "seismic_response"]
