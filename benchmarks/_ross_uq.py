"""ROSS side of ``benchmarks/uq.py`` (run by the ROSS interpreter): ``ST_Rotor.run_campbell`` on given samples.

Reads a JSON object on stdin: the benchmark rotor (as ``_ross_campbell.py``), the speeds, the number of modes
and the samples (``kxx``, ``kyy``, ``cxx``, ``cyy`` of each bearing, the disk masses); prints
``ROSS_JSON: {...}`` with the build and run times and the lowest damped frequencies of every sample.
"""
import json
import os
import sys
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
warnings.filterwarnings("ignore")

import numpy as np  # noqa: E402


def main():
    cfg = json.loads(sys.stdin.read() if len(sys.argv) < 2 else sys.argv[1])
    import ross as rs
    import ross.stochastic as st
    sh = cfg["shaft"]
    steel = rs.Material(name="steel", rho=sh["rho"], E=sh["E"], Poisson=sh["nu"])
    ne = int(cfg["n_elements"])
    L = sh["length"] / ne
    t0 = time.perf_counter()
    shaft = [rs.ShaftElement(L=L, idl=sh["inner_diameter"], odl=sh["outer_diameter"], material=steel,
                             shear_effects=True, rotary_inertia=True, gyroscopic=True, shear_method_calc="cowper")
             for _ in range(ne)]
    s = cfg["samples"]
    disks = []
    for j, d in enumerate(cfg["disks"]):
        nom = rs.DiskElement.from_geometry(n=d["node"], material=steel, width=d["width"],
                                           i_d=d["inner_diameter"], o_d=d["outer_diameter"])
        disks.append(st.ST_DiskElement(n=d["node"], m=list(s["m"][j]), Id=float(nom.Id), Ip=float(nom.Ip),
                                       is_random=["m"]))
    bearings = [st.ST_BearingElement(n=n, kxx=list(s["kxx"][i]), kyy=list(s["kyy"][i]), cxx=list(s["cxx"][i]),
                                     cyy=list(s["cyy"][i]), is_random=["kxx", "kyy", "cxx", "cyy"])
                for i, n in enumerate((0, ne))]
    rotors = st.ST_Rotor(shaft, disks, bearings)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = rotors.run_campbell(np.asarray(cfg["speeds"]), frequencies=int(cfg["n_modes"]))
    t_run = time.perf_counter() - t0
    n = len(s["kxx"][0])
    print("ROSS_JSON: " + json.dumps(dict(version=rs.__version__, n_samples=n, build_s=t_build, run_s=t_run,
                                          s_per_sample=t_run / n, wd=np.asarray(res.wd).tolist())))


if __name__ == "__main__":
    main()
