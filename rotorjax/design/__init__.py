"""Differentiable design: sensitivities, leakage threshold, diameter optimisation."""
from .identify import (IdentificationResult, UnbalanceMeasurement, identify_bearings, read_unbalance_csv,
                       write_unbalance_csv)
from .identify_orbit import (OrbitMeasurement, identify_bearings_orbit, orbit_residuals, read_orbit_csv,
                             write_orbit_csv)
from .leakage import LeakageModel, add_leakage, alford_coefficient, leakage_rotor, leakage_threshold, max_real_part
from .optimise import OptimisationResult, optimise_diameters, project_diameters, shaft_mass_of
from .separation import separation_band, separation_objective
from .sensitivity import critical_speed, eigenvalues_at, threshold_speed, track_critical_speed

__all__ = ["IdentificationResult", "UnbalanceMeasurement", "identify_bearings", "read_unbalance_csv",
           "write_unbalance_csv", "OrbitMeasurement", "identify_bearings_orbit", "orbit_residuals", "read_orbit_csv",
           "write_orbit_csv", "LeakageModel", "add_leakage", "alford_coefficient", "leakage_rotor", "leakage_threshold",
           "max_real_part", "OptimisationResult", "optimise_diameters", "project_diameters", "shaft_mass_of",
           "separation_band", "separation_objective", "critical_speed", "eigenvalues_at", "threshold_speed",
           "track_critical_speed"]
