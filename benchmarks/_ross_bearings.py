"""ROSS side of benchmarks/bearings.py: PlainJournal coefficients over a speed grid (run under ROSS's Python).

Reads a JSON config on stdin, prints ``ROSS_JSON: {...}`` with the wall time and kxx..cyy per speed.
"""
import json
import sys
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore")
from ross.bearings.plain_journal import PlainJournal  # noqa: E402
from ross.units import Q_  # noqa: E402

cfg = json.load(sys.stdin)
mu = cfg["viscosity"]
lub = {"liquid_viscosity1": mu, "temperature1": 313.15, "liquid_viscosity2": mu, "temperature2": 373.15,
       "liquid_density": 860.0, "liquid_specific_heat": 1951.0, "liquid_thermal_conductivity": 0.13}
t0 = time.perf_counter()
b = PlainJournal(n=0, pad_axial_length=cfg["length"], journal_diameter=cfg["diameter"],
                 radial_clearance=cfg["clearance"], n_pads=cfg["n_pads"], pad_arc=Q_(cfg["pad_arc_deg"], "deg"),
                 preload=0.0, oil_supply_temperature=Q_(40.0, "degC"), speed=np.asarray(cfg["speeds"]),
                 fxs_load=0.0, fys_load=-cfg["load"], lubricant=lub, oil_flow_v=Q_(20.0, "l/min"),
                 thermal_type=None, total_ex_film=cfg["n_theta_pad"], total_ez_film=cfg["n_z"])
wall = time.perf_counter() - t0
out = {k: np.asarray(getattr(b, k), float).ravel().tolist() for k in ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")}
out["wall"] = wall
print("ROSS_JSON: " + json.dumps(out))
