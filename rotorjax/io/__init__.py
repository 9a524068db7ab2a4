"""File formats: rotor models (TOML model format, see ``docs/model_format.md``; ROSS 3.1 files) and CSV
measurement files with ``name[unit]`` headers (ground motion, unbalance responses, orbits)."""
from .toml import SPEED_UNITS, load_model, loads_model, model_from_dict
from .ross import is_ross_file, load_ross, ross_from_dict, save_ross
from .measurements import OrbitMeasurement, UnbalanceMeasurement
from .csv import read_ground_motion_csv, read_orbit_csv, read_unbalance_csv, write_orbit_csv, write_unbalance_csv

__all__ = ["SPEED_UNITS", "load_model", "loads_model", "model_from_dict",
           "is_ross_file", "load_ross", "ross_from_dict", "save_ross",
           "OrbitMeasurement", "UnbalanceMeasurement",
           "read_ground_motion_csv", "read_orbit_csv", "read_unbalance_csv", "write_orbit_csv", "write_unbalance_csv"]
