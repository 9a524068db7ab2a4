"""Differentiable design: sensitivities, leakage threshold, diameter optimisation, bearing identification and
the industry checks (API 617 Level I, API 684). Measurement files are read by :mod:`rotorjax.io` (re-exported)."""
# sensitivities of critical speeds and the threshold speed; leakage cross-coupling q*
from .sensitivity import critical_speed, eigenvalues_at, threshold_speed, track_critical_speed
from .leakage import LeakageModel, add_leakage, alford_coefficient, leakage_rotor, leakage_threshold, max_real_part
# diameter optimisation with separation constraints
from .optimise import OptimisationResult, optimise_diameters, project_diameters, shaft_mass_of
from .separation import separation_band, separation_objective
# bearing identification from unbalance responses and orbits (and their measurement files)
from .identify import (IdentificationResult, UnbalanceMeasurement, identify_bearings, read_unbalance_csv,
                       write_unbalance_csv)
from .identify_orbit import (OrbitMeasurement, identify_bearings_orbit, orbit_residuals, read_orbit_csv,
                             write_orbit_csv)
# industry checks: API 617 Level I stability screening, API 684 unbalance-response rules
from .api617 import Level1Result, csr_boundary, level1_criteria, level1_screening, wachel_cross_coupling
from .api684 import (API684Report, ClearanceCheck, api684_report, required_margin, standard_unbalance,
                     standard_unbalances, unbalance_placement)

__all__ = ["critical_speed", "eigenvalues_at", "threshold_speed", "track_critical_speed",
           "LeakageModel", "add_leakage", "alford_coefficient", "leakage_rotor", "leakage_threshold", "max_real_part",
           "OptimisationResult", "optimise_diameters", "project_diameters", "shaft_mass_of",
           "separation_band", "separation_objective",
           "IdentificationResult", "UnbalanceMeasurement", "identify_bearings", "read_unbalance_csv",
           "write_unbalance_csv", "OrbitMeasurement", "identify_bearings_orbit", "orbit_residuals", "read_orbit_csv",
           "write_orbit_csv",
           "Level1Result", "csr_boundary", "level1_criteria", "level1_screening", "wachel_cross_coupling",
           "API684Report", "ClearanceCheck", "api684_report", "required_margin", "standard_unbalance",
           "standard_unbalances", "unbalance_placement"]
