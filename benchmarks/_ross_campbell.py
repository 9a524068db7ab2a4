"""ROSS side of ``benchmarks/campbell.py`` (run by the ROSS interpreter, not by rotorjax's).

Reads one JSON object on stdin (or as the first argument)::

    {"n_elements": 50, "speeds": [...], "n_modes": 12, "modal_speeds": [0.0, 1000.0],
     "shaft": {...}, "disks": [...], "bearing": {...}}

builds the same rotor as ``campbell.py`` in ROSS (6 DOFs per node: x, y, z, alpha,
beta, theta), times ``rotor.run_campbell(speeds, frequencies=n_modes)`` (ARPACK
shift-invert per speed) and ``rotor.run_modal`` at ``modal_speeds``, and prints
one line ``ROSS_JSON: {...}`` with the timings and the lateral damped natural
frequencies (axial and torsional modes, which rotorjax does not model, are
identified from their mode shapes and listed separately).
"""
import json
import os
import sys
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
warnings.filterwarnings("ignore")

import numpy as np  # noqa: E402


def build(cfg):
    import ross as rs
    sh, bc = cfg["shaft"], cfg["bearing"]
    steel = rs.Material(name="steel", rho=sh["rho"], E=sh["E"], Poisson=sh["nu"])
    ne = int(cfg["n_elements"])
    L = sh["length"] / ne
    # ROSS's defaults (shear_effects, rotary_inertia, gyroscopic on, Cowper's
    # shear coefficient) match rotorjax's; they are spelled out here.
    shaft = [rs.ShaftElement(L=L, idl=sh["inner_diameter"], odl=sh["outer_diameter"], material=steel,
                             shear_effects=True, rotary_inertia=True, gyroscopic=True,
                             shear_method_calc="cowper") for _ in range(ne)]
    disks = [rs.DiskElement.from_geometry(n=d["node"], material=steel, width=d["width"],
                                          i_d=d["inner_diameter"], o_d=d["outer_diameter"])
             for d in cfg["disks"]]
    bearings = [rs.BearingElement(n=n, kxx=bc["kxx"], kyy=bc["kyy"], cxx=bc["cxx"], cyy=bc["cyy"])
                for n in (0, ne)]
    return rs.Rotor(shaft, disks, bearings)


def lateral_modes(rotor, speed, n_modes):
    """Damped frequencies at ``speed`` split into lateral and axial/torsional modes by shape."""
    k = 2 * (n_modes + 8)
    modal = rotor.run_modal(speed, num_modes=k)
    ndof = rotor.ndof
    nd = rotor.number_dof                       # 6: x, y, z, alpha, beta, theta
    n_nodes = ndof // nd
    lat = np.zeros(ndof, dtype=bool)
    for j in (0, 1, 3, 4):
        lat[j:n_nodes * nd:nd] = True
    lam = np.asarray(modal.evalues)
    V = np.asarray(modal.evectors)[:ndof]
    keep = np.imag(lam) > 0
    lam, V = lam[keep], V[:, keep]
    frac = np.sum(np.abs(V[lat]) ** 2, axis=0) / np.maximum(np.sum(np.abs(V) ** 2, axis=0), 1e-300)
    wd = np.imag(lam)
    order = np.argsort(wd)
    wd, frac, wn = wd[order], frac[order], np.abs(lam[order])
    keep = n_modes + 8
    return dict(speed=float(speed), wd_lateral=wd[frac > 0.5][:keep].tolist(),
                wn_lateral=wn[frac > 0.5][:keep].tolist(),
                wd_other=wd[(frac <= 0.5) & (wd < wd[frac > 0.5][:keep].max())].tolist())


def main():
    raw = sys.argv[1] if len(sys.argv) > 1 else sys.stdin.read()
    cfg = json.loads(raw)
    speeds = np.asarray(cfg["speeds"], dtype=float)
    n_modes = int(cfg.get("n_modes", 12))
    t0 = time.perf_counter()
    rotor = build(cfg)
    t_build = time.perf_counter() - t0
    # warm-up (first-call overheads inside ROSS/scipy), not timed
    rotor.run_modal(float(speeds[0]), num_modes=2 * (n_modes + 2))
    t0 = time.perf_counter()
    camp = rotor.run_campbell(speeds, frequencies=n_modes)
    t_camp = time.perf_counter() - t0
    camp_wd = np.asarray(camp.wd)
    modal = [lateral_modes(rotor, s, n_modes) for s in cfg.get("modal_speeds", [float(speeds[0]), float(speeds[-1])])]
    import ross
    out = dict(version=getattr(ross, "__version__", "?"), ndof=int(rotor.ndof), dof_per_node=int(rotor.number_dof),
               n_speeds=int(speeds.size), build_s=t_build, campbell_s=t_camp,
               ms_per_speed=1e3 * t_camp / speeds.size,
               campbell_wd_first=camp_wd[0].tolist(), campbell_wd_last=camp_wd[-1].tolist(), modal=modal)
    print("ROSS_JSON: " + json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
