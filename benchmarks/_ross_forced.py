"""ROSS side of ``benchmarks/forced.py`` (run by the ROSS interpreter, not by rotorjax's).

Reads one JSON object on stdin (or as the first argument)::

    {"n_elements": 50, "shaft": {...}, "disks": [...], "bearing": {...},
     "speeds": [...], "unbalance": [[node, m e, phase], ...],
     "frf_speed": 500.0, "frequencies": [...], "frf_input": node, "probes": [node, ...]}

builds the same rotor as ``forced.py`` in ROSS (6 DOFs per node: x, y, z, alpha,
beta, theta), times ``rotor.run_unbalance_response(nodes, magnitudes, phases,
speed_range=speeds)`` and ``rotor.run_freq_response(speed_range=frequencies,
speed=frf_speed)`` (both: an LU and the full inverse of the dynamic stiffness per
point) and prints one line ``ROSS_JSON: {...}`` with the timings, the complex x/y
response at the probe nodes and the x-x receptances from the input node to the probes.
"""
import json
import os
import sys
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
warnings.filterwarnings("ignore")

import numpy as np  # noqa: E402

from _ross_campbell import build  # noqa: E402,F401  (the same ROSS rotor as the Campbell benchmark)


def cplx(a):
    a = np.asarray(a)
    return [a.real.tolist(), a.imag.tolist()]


def main():
    raw = sys.argv[1] if len(sys.argv) > 1 else sys.stdin.read()
    cfg = json.loads(raw)
    speeds = np.asarray(cfg["speeds"], dtype=float)
    freqs = np.asarray(cfg["frequencies"], dtype=float)
    nodes = [int(u[0]) for u in cfg["unbalance"]]
    mags = [float(u[1]) for u in cfg["unbalance"]]
    phs = [float(u[2]) for u in cfg["unbalance"]]
    t0 = time.perf_counter()
    rotor = build(cfg)
    t_build = time.perf_counter() - t0
    nd = rotor.number_dof
    # warm-up (first-call overheads inside ROSS/scipy), not timed
    rotor.run_unbalance_response(nodes, mags, phs, speed_range=speeds[:2] + 0.123)
    t0 = time.perf_counter()
    ub = rotor.run_unbalance_response(nodes, mags, phs, speed_range=speeds)
    t_ub = time.perf_counter() - t0
    t0 = time.perf_counter()
    fr = rotor.run_freq_response(speed_range=freqs, speed=float(cfg["frf_speed"]))
    t_fr = time.perf_counter() - t0
    probes = [int(p) for p in cfg["probes"]]
    resp = np.asarray(ub.forced_resp)
    H = np.asarray(fr.freq_resp)
    i_in = nd * int(cfg["frf_input"])
    import ross
    out = dict(version=getattr(ross, "__version__", "?"), ndof=int(rotor.ndof), dof_per_node=int(nd),
               build_s=t_build, unbalance_s=t_ub, frf_s=t_fr, n_speeds=int(speeds.size), n_freqs=int(freqs.size),
               ub_ms=1e3 * t_ub / speeds.size, frf_ms=1e3 * t_fr / freqs.size,
               x={str(p): cplx(resp[nd * p]) for p in probes}, y={str(p): cplx(resp[nd * p + 1]) for p in probes},
               H={str(p): cplx(H[nd * p, i_in]) for p in probes})
    print("ROSS_JSON: " + json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
