"""rotorjax: a differentiable rotordynamics engine on JAX (float64 throughout)."""
import importlib as _importlib

from . import _config  # noqa: F401  (enables float64 and the persistent compilation cache)
from . import io
from .analysis import (BACKWARD, FORWARD, MIXED, CampbellResult, CriticalSpeed, CriticalSpeedMap, ModalResult,
                       ThresholdResult, campbell, critical_speed_map, critical_speeds, linear_model, modal,
                       stability_threshold, synchronous_critical_speeds)
from .model import (Bearing, Disk, Material, NodalElement, Rotor, ShaftElement, Support, System, assemble,
                    magnetic_pull, magnetic_stiffness, point_mass)
from .reduction import guyan, modal_basis
from .units import hz_to_rads, rads_to_hz, rads_to_rpm, rpm_to_rads

from ._results import RESULTS, ResultError, ResultWarning
from .analysis.linear.modal import STABILITY_TOL

__version__ = "0.1.0"

__all__ = ["design", "io", "BACKWARD", "FORWARD", "MIXED", "CampbellResult", "CriticalSpeed", "CriticalSpeedMap", "ModalResult",
           "ThresholdResult", "campbell", "critical_speed_map", "critical_speeds", "linear_model", "modal",
           "stability_threshold", "synchronous_critical_speeds", "Bearing", "Disk", "Material", "NodalElement",
           "Rotor", "ShaftElement", "Support", "System", "assemble", "magnetic_pull", "magnetic_stiffness",
           "point_mass", "guyan", "modal_basis", "hz_to_rads", "rads_to_hz", "rads_to_rpm", "rpm_to_rads",
           "RESULTS", "ResultError", "ResultWarning", "STABILITY_TOL"]

# forced response (unbalance, harmonic forces, FRFs) and API 684 peaks
from .analysis import (FRFResult, ForcedResponse, Peak, Unbalance, frequency_response, harmonic_response,  # noqa: E402
                       peaks, unbalance_response)

__all__ += ["FRFResult", "ForcedResponse", "Peak", "Unbalance", "frequency_response", "harmonic_response", "peaks",
            "unbalance_response"]

# transient response, nonlinear bearing forces, static equilibrium and linearisation, signal processing
from . import forces  # noqa: E402
from .analysis.time.ports import (Equilibrium, bearing_tables, linearize_element, linearized_bearings,  # noqa: E402
                              linearized_rotor, static_equilibrium)
from .analysis.time.transient import (TransientResult, coast_down, highest_frequency, run_up, transient,  # noqa: E402
                                 transient_basis)

__all__ += ["forces", "signal", "Equilibrium", "bearing_tables", "linearize_element", "linearized_bearings",
            "linearized_rotor", "static_equilibrium", "TransientResult", "coast_down", "highest_frequency", "run_up",
            "transient", "transient_basis"]

# moving base: ground motion and aircraft manoeuvres
from .analysis.base.base_motion import (BaseMotion, base_motion_force, base_motion_load, base_motion_matrices,  # noqa: E402
                                   base_transient, kanai_tajimi, manoeuvre, manoeuvre_campbell, manoeuvre_static,
                                   manoeuvre_system, read_ground_motion_csv)

__all__ += ["BaseMotion", "base_motion_force", "base_motion_load", "base_motion_matrices", "base_transient",
            "kanai_tajimi", "manoeuvre", "manoeuvre_campbell", "manoeuvre_static", "manoeuvre_system",
            "read_ground_motion_csv"]

# seismic outputs and the rigid-body rotor of paper 003
from .analysis.base.seismic import (RigidRotor, SeismicResult, bearing_response, mass_properties, rigid_basis,  # noqa: E402
                               rigid_rotor, rocking_from_translation, seismic_response)

__all__ += ["RigidRotor", "SeismicResult", "bearing_response", "mass_properties", "rigid_basis", "rigid_rotor",
            "rocking_from_translation", "seismic_response"]


# ``rotorjax.design`` (optax, the optimisers and identification), ``rotorjax.signal`` and ``rotorjax.uq``
# (uncertainty quantification) load on first use:
# most programs never need them, and ``design`` alone is about a tenth of ``import rotorjax``.
_LAZY = ("design", "signal", "uq")


def __getattr__(name):
    if name in _LAZY:
        mod = _importlib.import_module(f".{name}", __name__)
        globals()[name] = mod
        return mod
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))

__all__ += ["uq"]
