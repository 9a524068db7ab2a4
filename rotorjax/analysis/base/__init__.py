"""Moving base: base-motion loads and matrices, ground-motion models, seismic outputs."""
from .base_motion import (BaseMotion, base_motion_force, base_motion_load, base_motion_matrices, base_transient,
                          manoeuvre, manoeuvre_campbell, manoeuvre_static, manoeuvre_system)
from .ground_motion import kanai_tajimi
from .seismic import (RigidRotor, SeismicResult, bearing_response, mass_properties, rigid_basis, rigid_rotor,
                      rocking_from_translation, seismic_response)

__all__ = ["BaseMotion", "base_motion_force", "base_motion_load", "base_motion_matrices", "base_transient",
           "manoeuvre", "manoeuvre_campbell", "manoeuvre_static", "manoeuvre_system",
           "kanai_tajimi",
           "RigidRotor", "SeismicResult", "bearing_response", "mass_properties", "rigid_basis", "rigid_rotor",
           "rocking_from_translation", "seismic_response"]
