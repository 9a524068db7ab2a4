"""The time-domain engine: ports and loads, equilibrium, linearisation, Newmark, RK4, speed profiles, transients."""
# force-element ports and loads
from .ports import check_elements, element_forces, gravity_load, gravity_vector, load_vector, port_matrix
# static equilibrium and linearisation of force elements
from .equilibrium import Equilibrium, bearing_tables, static_equilibrium
from .linearise import linearize_element, linearized_bearings, linearized_rotor, with_bearings
# speed profiles, reduction basis, integrators
from .speed import ConstantSpeed, LinearRamp, SpeedFunction, as_profile, coast_down, run_up
from .basis import transient_basis
from .rk4 import RK4_LIMIT, highest_frequency
from .transient import STATUS, TransientResult, transient
# configuration of a transient: integrators, excitation, initial state, stored output
from .solvers import RK4, Newmark
from .forcing import BaseTerms, Forcing
from .state import InitialState, SaveAt
# the engine as a pure init/step pair for a user's own lax.scan
from .stepper import Stepper, transient_stepper

__all__ = ["check_elements", "element_forces", "gravity_load", "gravity_vector", "load_vector", "port_matrix",
           "Equilibrium", "bearing_tables", "static_equilibrium",
           "linearize_element", "linearized_bearings", "linearized_rotor", "with_bearings",
           "ConstantSpeed", "LinearRamp", "SpeedFunction", "as_profile", "coast_down", "run_up",
           "transient_basis", "RK4_LIMIT", "highest_frequency", "STATUS", "TransientResult", "transient",
           "RK4", "Newmark", "BaseTerms", "Forcing", "InitialState", "SaveAt", "Stepper", "transient_stepper"]
