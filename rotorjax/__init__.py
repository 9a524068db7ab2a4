"""rotorjax: a differentiable rotordynamics engine on JAX (float64 throughout).

The layers import downward only (README "Layout"): ground floor (``units``, ``linalg``, private helpers) ->
``model`` -> ``forces``, ``reduction`` -> ``analysis`` (``linear`` -> ``time`` -> ``base``) -> ``design``,
``uq``, ``signal`` -> ``io``, ``plot`` -> ``cli``.
"""
import importlib as _importlib

from . import _config  # noqa: F401  (enables float64 and the persistent compilation cache)
from . import forces, io
from .io import read_ground_motion_csv
from ._results import RESULTS, ResultError, ResultWarning
from .units import hz_to_rads, rads_to_hz, rads_to_rpm, rpm_to_rads
# model
from .model import (Bearing, Disk, Material, NodalElement, Rotor, ShaftElement, Support, System, assemble,
                    magnetic_pull, magnetic_stiffness, point_mass)
from .reduction import guyan, modal_basis
# linear analyses: modes, Campbell, critical speeds, stability, forced response
from .analysis.linear import (BACKWARD, FORWARD, MIXED, STABILITY_TOL, CampbellResult, CriticalSpeed,
                              CriticalSpeedMap, FRFResult, ForcedResponse, ModalResult, Peak, ThresholdResult,
                              Unbalance, campbell, critical_speed_map, critical_speeds, frequency_response,
                              harmonic_response, linear_model, modal, peaks, stability_threshold,
                              synchronous_critical_speeds, unbalance_response)
# time domain: static equilibrium, linearisation, transients
from .analysis.time import (Equilibrium, TransientResult, bearing_tables, coast_down, highest_frequency,
                            linearize_element, linearized_bearings, linearized_rotor, run_up, static_equilibrium,
                            transient, transient_basis)
# transient configuration: integrators, excitation, initial state, stored output
from .analysis.time import RK4, BaseTerms, Forcing, InitialState, Newmark, SaveAt, transient_stepper
# moving base: ground motion, manoeuvres, seismic outputs (recorded ground motion: rotorjax.io)
from .analysis.base import (BaseMotion, RigidRotor, SeismicResult, base_motion_force, base_motion_load,
                            base_motion_matrices, base_transient, bearing_response, kanai_tajimi, manoeuvre,
                            manoeuvre_campbell, manoeuvre_static, manoeuvre_system, mass_properties,
                            rigid_basis, rigid_rotor, rocking_from_translation,
                            seismic_response)

__version__ = "0.1.0"

__all__ = [
    # sub-packages
    "design", "forces", "io", "signal", "uq",
    # result codes, units
    "RESULTS", "ResultError", "ResultWarning", "hz_to_rads", "rads_to_hz", "rads_to_rpm", "rpm_to_rads",
    # model
    "Bearing", "Disk", "Material", "NodalElement", "Rotor", "ShaftElement", "Support", "System", "assemble",
    "magnetic_pull", "magnetic_stiffness", "point_mass", "guyan", "modal_basis",
    # linear analyses
    "BACKWARD", "FORWARD", "MIXED", "STABILITY_TOL", "CampbellResult", "CriticalSpeed", "CriticalSpeedMap",
    "FRFResult", "ForcedResponse", "ModalResult", "Peak", "ThresholdResult", "Unbalance", "campbell",
    "critical_speed_map", "critical_speeds", "frequency_response", "harmonic_response", "linear_model", "modal",
    "peaks", "stability_threshold", "synchronous_critical_speeds", "unbalance_response",
    # time domain
    "Equilibrium", "TransientResult", "bearing_tables", "coast_down", "highest_frequency", "linearize_element",
    "linearized_bearings", "linearized_rotor", "run_up", "static_equilibrium", "transient", "transient_basis",
    # transient configuration
    "RK4", "BaseTerms", "Forcing", "InitialState", "Newmark", "SaveAt", "transient_stepper",
    # moving base
    "BaseMotion", "RigidRotor", "SeismicResult", "base_motion_force", "base_motion_load", "base_motion_matrices",
    "base_transient", "bearing_response", "kanai_tajimi", "manoeuvre", "manoeuvre_campbell", "manoeuvre_static",
    "manoeuvre_system", "mass_properties", "read_ground_motion_csv", "rigid_basis", "rigid_rotor",
    "rocking_from_translation", "seismic_response"]

# ``rotorjax.design`` (optax, the optimisers and identification), ``rotorjax.signal`` and ``rotorjax.uq``
# (uncertainty quantification) are deliberately lazy sub-packages, loaded on first attribute access:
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
