"""Linear analyses in the frequency domain: state space, modes, Campbell, critical speeds, threshold, UCS, forced response."""
# state-space model
from .state_space import LinearModel, linear_model, node_xy_index, state_matrix
# modes at one speed and over a speed grid (Campbell), critical speeds, stability threshold, undamped critical speeds
from .modal import BACKWARD, FORWARD, MIXED, STABILITY_TOL, ModalResult, modal
from .critical import CriticalSpeed, critical_speeds, excitation_label, excitations
from .campbell import CampbellResult, campbell, mac, track_modes
from .threshold import ThresholdResult, stability_threshold
from .ucs import CriticalSpeedMap, critical_speed_map, synchronous_critical_speeds
# forced response: unbalance, harmonic forces, FRFs, API 684 peaks
from .unbalance import Peak, Unbalance, peaks
from .forced import FRFResult, ForcedResponse, frequency_response, harmonic_response, unbalance_response

__all__ = ["LinearModel", "linear_model", "node_xy_index", "state_matrix",
           "BACKWARD", "FORWARD", "MIXED", "STABILITY_TOL", "ModalResult", "modal",
           "CriticalSpeed", "critical_speeds", "excitation_label", "excitations",
           "CampbellResult", "campbell", "mac", "track_modes",
           "ThresholdResult", "stability_threshold",
           "CriticalSpeedMap", "critical_speed_map", "synchronous_critical_speeds",
           "Peak", "Unbalance", "peaks",
           "FRFResult", "ForcedResponse", "frequency_response", "harmonic_response", "unbalance_response"]
