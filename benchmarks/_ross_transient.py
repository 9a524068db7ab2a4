"""ROSS side of ``benchmarks/transient.py`` (run by the ROSS interpreter, not by rotorjax's).

Reads one JSON object on stdin::

    {"n_elements": 40, "shaft": {...}, "disks": [...], "sfd": {...}, "speed": 400.0, "dt": 2e-5,
     "t_end": 0.5, "unbalance": [[node, me, phase], ...], "probes": [node, ...], "every": 25,
     "newmark_type": "simple" | "robust", "tol": 1e-6}

builds the benchmark rotor in ROSS (6 DOFs per node), the squeeze-film dampers'
centring springs as linear ``BearingElement`` s and their pi-film forces through
``run_time_response(..., add_to_RHS=...)`` (numpy version of the same
short-bearing quadrature as ``rotorjax.forces.sfd``), runs ROSS's Newmark
(average acceleration; ROSS evaluates ``add_to_RHS`` once per step at the
previous state), and prints ``ROSS_JSON: {...}`` with timings and the x, y
histories of the probe nodes every ``every`` steps.

``sfd_force_np`` is plain numpy so that ``transient.py`` can import it for
its scipy right-hand side.
"""
import json
import math
import os
import sys
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
warnings.filterwarnings("ignore")

import numpy as np  # noqa: E402

_S, _W = np.polynomial.legendre.leggauss(64)
_CK, _SK = np.cos(0.5 * math.pi * _S), np.sin(0.5 * math.pi * _S)


def sfd_force_np(d, v, R, L, c, mu):
    """Short-bearing pi-film squeeze-film force on the journal (same formula as rotorjax.forces.journal).

    ``F = mu R L^3 int_{G<0} G (cos, sin) / h^3``, ``G = -x' cos - y' sin``, ``h = c - x cos - y sin``,
    evaluated by 64-point Gauss-Legendre quadrature over the pressurised half circle.
    """
    x, y = d
    A, B = -v[1], -v[0]
    rho = math.hypot(A, B)
    if rho == 0.0:
        return np.zeros(2)
    cc, sc = -B / rho, -A / rho
    ux, uy = cc * _CK - sc * _SK, sc * _CK + cc * _SK
    h = c - x * ux - y * uy
    g = 0.5 * math.pi * _W * _CK / h**3
    k = mu * R * L**3
    return -k * rho * np.array([np.sum(g * ux), np.sum(g * uy)])


def build(cfg):
    import ross as rs
    sh, sfd = cfg["shaft"], cfg["sfd"]
    steel = rs.Material(name="steel", rho=sh["rho"], E=sh["E"], Poisson=sh["nu"])
    ne = int(cfg["n_elements"])
    L = sh["length"] / ne
    shaft = [rs.ShaftElement(L=L, idl=sh["inner_diameter"], odl=sh["outer_diameter"], material=steel,
                             shear_effects=True, rotary_inertia=True, gyroscopic=True, shear_method_calc="cowper")
             for _ in range(ne)]
    disks = [rs.DiskElement.from_geometry(n=d["node"], material=steel, width=d["width"], i_d=d["inner_diameter"],
                                          o_d=d["outer_diameter"]) for d in cfg["disks"]]
    k = sfd["centring_stiffness"]
    bearings = [rs.BearingElement(n=n, kxx=k, kyy=k, cxx=0.0, cyy=0.0) for n in sfd["nodes"]]
    return rs.Rotor(shaft, disks, bearings)


def main():
    cfg = json.loads(sys.stdin.read())
    rotor = build(cfg)
    nd = rotor.number_dof
    W, dt, t_end = float(cfg["speed"]), float(cfg["dt"]), float(cfg["t_end"])
    n_steps = int(round(t_end / dt)) + 1
    t = np.arange(n_steps) * dt
    sfd = cfg["sfd"]
    geo = (sfd["radius"], sfd["length"], sfd["clearance"], sfd["viscosity"])

    def forces(n):
        F = np.zeros((n, rotor.ndof))
        tt = t[:n]
        for node, me, ph in cfg["unbalance"]:
            F[:, nd * node] += me * W**2 * np.cos(W * tt + ph)
            F[:, nd * node + 1] += me * W**2 * np.sin(W * tt + ph)
        return F

    def add_to_RHS(step, disp_resp=None, velc_resp=None, **kw):
        f = np.zeros(rotor.ndof)
        for node in sfd["nodes"]:
            i = nd * node
            f[i:i + 2] = sfd_force_np(disp_resp[i:i + 2], velc_resp[i:i + 2], *geo)
        return f

    # warm-up: numba compiles ROSS's Newmark kernels on the first call (not timed)
    kw = dict(method="newmark", add_to_RHS=add_to_RHS, newmark_type=cfg.get("newmark_type", "simple"))
    if "tol" in cfg:
        kw["tol"] = float(cfg["tol"])
    nw = 50
    rotor.run_time_response(W, forces(nw), t[:nw], **kw)
    t0 = time.perf_counter()
    res = rotor.run_time_response(W, forces(n_steps), t, **kw)
    wall = time.perf_counter() - t0
    y = np.asarray(res.yout)
    every = int(cfg.get("every", 25))
    out = {}
    for node in cfg["probes"]:
        out[str(node)] = [y[::every, nd * node].tolist(), y[::every, nd * node + 1].tolist()]
    import ross
    print("ROSS_JSON: " + json.dumps(dict(version=getattr(ross, "__version__", "?"), ndof=int(rotor.ndof),
                                          steps=n_steps - 1, wall_s=wall, steps_per_s=(n_steps - 1) / wall,
                                          t=t[::every].tolist(), probes=out)), flush=True)


if __name__ == "__main__":
    main()
