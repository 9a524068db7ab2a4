"""Reading rotor models from files (TOML model format, see ``docs/model_format.md``; ROSS files)."""
from .toml import SPEED_UNITS, load_model, loads_model, model_from_dict
from .ross import is_ross_file, load_ross, ross_from_dict, save_ross

__all__ = ["SPEED_UNITS", "load_model", "loads_model", "model_from_dict",
           "is_ross_file", "load_ross", "ross_from_dict", "save_ross"]
