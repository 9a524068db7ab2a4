"""Reading rotor models from files (TOML model format, see ``docs/model_format.md``)."""
from .toml import SPEED_UNITS, load_model, loads_model, model_from_dict

__all__ = ["SPEED_UNITS", "load_model", "loads_model", "model_from_dict"]
