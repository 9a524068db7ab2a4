"""Forced-response benchmark: rotorjax (full and reduced) vs a plain numpy loop vs ROSS.

The rotor of ``benchmarks/campbell.py`` with damped bearings: a 1.5 m x 50 mm steel
shaft (E = 211 GPa, rho = 7810 kg/m^3, nu = 0.3) in ``n`` equal Timoshenko
elements, two disks from geometry (width 0.07 m, outer diameters 0.28 and 0.35 m,
bore 0.05 m) at the nodes nearest 0.5 m and 1.0 m, two bearings at the ends
(kxx = 1e6, kyy = 8e5 N/m, cxx = cyy = 100 N s/m). For each size it times

(a) the unbalance response over ``--points`` speeds 0..``--max-speed`` rad/s
    (1e-4 kg m at each disk, phases 0 and pi/2):
    ``rj.unbalance_response(rotor, speeds, unbalances)``;
(b) receptance FRFs over ``--points`` frequencies 1..``--max-speed`` rad/s at
    the rotor speed ``--frf-speed`` (input: disk 1 x; outputs: disk 1 x, disk 2 x):
    ``rj.frequency_response(rotor, speed, freqs, inp, outs)``;

each as full (the default call: one banded LU with partial pivoting per point of the whole dynamic
stiffness, reverse Cuthill-McKee order), dense (``method='dense'``: LAPACK's dense LU of the same
system) and reduced (``basis=rj.modal_basis(rotor, n_basis)``, built once and timed apart), against

* the numpy floor: a Python loop of ``np.linalg.solve`` on
  ``D = K - w^2 M + i w (C + W G)`` built from ``rj.assemble`` (building D included);
* ROSS ``run_unbalance_response`` / ``run_freq_response(speed_range, speed=...)``
  on the same rotor, run by the ROSS interpreter through
  ``benchmarks/_ross_forced.py`` when available (``$ROSS_PYTHON`` or
  ``/tmp/rossvenv/bin/python``; see ``benchmarks/README.md``). ROSS computes the
  full inverse of D at each point (``transfer_matrix``), on 6 DOFs per node.

Compile time (JAX trace + lowering + XLA compile of the first call, from
``jax.monitoring`` events) is reported apart from the steady run time (median of
interleaved rounds). Run from the repository root::

    OPENBLAS_NUM_THREADS=1 python benchmarks/forced.py                 # sizes 50,100, 500 points
    OPENBLAS_NUM_THREADS=1 python benchmarks/forced.py --quick         # size 50, 100 points
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")      # before numpy / jax load LAPACK

import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for _p in (_ROOT, os.path.dirname(os.path.abspath(__file__))):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import numpy as np  # noqa: E402
import jax  # noqa: E402
import jax.monitoring  # noqa: E402

import rotorjax as rj  # noqa: E402
from rotorjax.analysis.linear.forced import frequency_response, unbalance_response  # noqa: E402
from rotorjax.analysis.linear.unbalance import Unbalance  # noqa: E402
from _common import (COMPILE, SHAFT, build_rotor as _build, disk_nodes, fmt, ratio,  # noqa: E402
                     ross_disks, ross_python, run_ross_script, subset, wall)

BEARING = dict(kxx=1e6, kyy=8e5, cxx=100.0, cyy=100.0)
UNBALANCE = [(0, 1e-4, 0.0), (1, 1e-4, math.pi / 2)]       # (disk, m e [kg m], phase [rad])
ROSS_SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "_ross_forced.py")


def build_rotor(n_el):
    """The benchmark rotor with ``n_el`` equal shaft elements (damped bearings)."""
    return _build(n_el, BEARING)


def numpy_unbalance(rotor, speeds, f0):
    """The floor: D(W) from the assembled matrices and np.linalg.solve per speed."""
    s = rj.assemble(rotor, 0.0)                      # constant bearings: the same matrices at every speed
    M, C, G, K = (np.asarray(x) for x in (s.M, s.C, s.G, s.K))
    t0 = time.perf_counter()
    out = np.empty((speeds.size, M.shape[0]), complex)
    for i, W in enumerate(speeds):
        out[i] = np.linalg.solve(K - W * W * M + 1j * W * (C + W * G), W * W * f0)
    return time.perf_counter() - t0, out


def numpy_frf(rotor, speed, freqs, inp):
    s = rj.assemble(rotor, speed)
    M, C, G, K = (np.asarray(x) for x in (s.M, s.C, s.G, s.K))
    Cw = C + speed * G
    E = np.zeros((M.shape[0], len(inp)), complex)
    E[inp, np.arange(len(inp))] = 1.0
    t0 = time.perf_counter()
    out = np.empty((freqs.size, M.shape[0], len(inp)), complex)
    for i, w in enumerate(freqs):
        out[i] = np.linalg.solve(K - w * w * M + 1j * w * Cw, E)
    return time.perf_counter() - t0, out


def run_ross(exe, n_el, speeds, freqs, frf_speed, timeout):
    dn = disk_nodes(n_el)
    cfg = dict(n_elements=n_el, shaft=SHAFT, bearing=BEARING, speeds=[float(x) for x in speeds],
               frequencies=[float(x) for x in freqs], frf_speed=float(frf_speed), frf_input=dn[0], probes=dn,
               unbalance=[[dn[d], m, p] for d, m, p in UNBALANCE],
               disks=ross_disks(dn))
    return run_ross_script(exe, ROSS_SCRIPT, cfg, timeout)


def backward_error(rotor, speeds, X, f0):
    """Largest normwise backward error ``|D x - b| / (|D| |x| + |b|)`` (infinity norms) of the unbalance
    solutions ``X``: a backward-stable solve gives a few ``eps`` whatever the conditioning (Higham 2002, eq. 7.23)."""
    s = rj.assemble(rotor, 0.0)
    M, C, G, K = (np.asarray(x) for x in (s.M, s.C, s.G, s.K))
    worst = 0.0
    for W, x in zip(speeds, np.asarray(X)):
        D, b = K - W * W * M + 1j * W * (C + W * G), W * W * f0
        r = np.linalg.norm(D @ x - b, np.inf)
        scale = np.linalg.norm(D, np.inf) * np.linalg.norm(x, np.inf) + np.linalg.norm(b, np.inf)
        if scale == 0.0:          # at rest: no unbalance force, no response (r = 0 exactly)
            if r != 0.0:
                return float("inf")
            continue
        worst = max(worst, r / scale)
    return float(worst)


def rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def timed_rounds(fns, budget, repeats):
    """Median steady time of each callable, interleaved rounds (the first round estimates the cost)."""
    first = [wall(f)[1] for f in fns]
    n = max(1, min(repeats, int(budget // max(sum(first), 1e-9))))
    times = [[t] for t in first]
    for _ in range(n - 1):
        for k, f in enumerate(fns):
            times[k].append(wall(f)[1])
    return [statistics.median(t) for t in times]


def bench_size(n_el, args, ross_exe):
    rotor = build_rotor(n_el)
    dn = disk_nodes(n_el)
    n = rotor.n_dof
    speeds = np.linspace(0.0, args.max_speed, args.points)
    freqs = np.linspace(1.0, args.max_speed, args.points)
    ub = [Unbalance(node=dn[d], amount=m, phase=p) for d, m, p in UNBALANCE]
    inp, outs = [(dn[0], "x")], [(dn[0], "x"), (dn[1], "x")]
    print(f"\n== {n_el} elements, {n} DOFs, {args.points} points", flush=True)
    T, t_T = wall(lambda: rj.modal_basis(rotor, args.n_basis))
    m = int(T.shape[1])
    sp_j, fr_j = jax.numpy.asarray(speeds), jax.numpy.asarray(freqs)
    runs = dict(
        ub_full=lambda: unbalance_response(rotor, sp_j, ub).response,
        ub_red=lambda: unbalance_response(rotor, sp_j, ub, basis=T).response,
        ub_dense=lambda: unbalance_response(rotor, sp_j, ub, method="dense").response,
        frf_full=lambda: frequency_response(rotor, args.frf_speed, fr_j, inp, outs).H,
        frf_red=lambda: frequency_response(rotor, args.frf_speed, fr_j, inp, outs, basis=T).H,
        frf_dense=lambda: frequency_response(rotor, args.frf_speed, fr_j, inp, outs, method="dense").H)
    comp, first, res = {}, {}, {}
    for k, f in runs.items():
        with COMPILE:
            res[k], first[k] = wall(f)
        comp[k] = COMPILE.total
    # the conditioning floor: two backward-stable solvers of the same system may differ by about cond * eps
    # (Higham 2002, eq. 7.2); cond from the default call's 1-norm estimate of the equilibrated matrix
    eps = float(np.finfo(float).eps)
    floor = dict(unbalance=eps / float(np.min(unbalance_response(rotor, sp_j, ub).rcond)),
                 FRF=eps / float(np.min(frequency_response(rotor, args.frf_speed, fr_j, inp, outs).rcond)))
    f0 = np.zeros(n, complex)
    for u in ub:
        f0[rotor.dof_index(u.node, "x")] += float(u.amount) * np.exp(1j * float(u.phase))
        f0[rotor.dof_index(u.node, "y")] += -1j * float(u.amount) * np.exp(1j * float(u.phase))
    ii = [rotor.dof_index(*p) for p in inp]
    oi = [rotor.dof_index(*p) for p in outs]
    t_np_ub, q_np = numpy_unbalance(rotor, speeds, f0)
    t_np_fr, h_np = numpy_frf(rotor, args.frf_speed, freqs, ii)
    berr = dict(full=backward_error(rotor, speeds, res["ub_full"], f0),
                dense=backward_error(rotor, speeds, res["ub_dense"], f0))
    print(f"  unbalance backward error |D x - b| / (|D| |x| + |b|): full {berr['full']:.1e}, dense {berr['dense']:.1e}; "
          f"conditioning floor cond * eps: unbalance {floor['unbalance']:.1e}, FRF {floor['FRF']:.1e}", flush=True)
    fns = [runs["ub_full"], runs["ub_red"], lambda: numpy_unbalance(rotor, speeds, f0)[1],
           runs["frf_full"], runs["frf_red"], lambda: numpy_frf(rotor, args.frf_speed, freqs, ii)[1],
           runs["ub_dense"], runs["frf_dense"]]
    med = timed_rounds(fns, args.budget, args.repeats)
    P = args.points
    rows = []
    for case, kf, kr, kd, t_np, err_np, err_red in (
            ("unbalance", "ub_full", "ub_red", "ub_dense", med[2], rel(res["ub_full"], q_np),
             rel(res["ub_red"], res["ub_full"])),
            ("FRF", "frf_full", "frf_red", "frf_dense", med[5], rel(res["frf_full"], h_np[:, oi, :]),
             rel(res["frf_red"], res["frf_full"]))):
        i0 = 0 if case == "unbalance" else 3
        rows.append(dict(n_el=n_el, n_dof=n, m=m, case=case, points=P, full_ms=1e3 * med[i0] / P,
                         red_ms=1e3 * med[i0 + 1] / P, np_ms=1e3 * t_np / P, full_compile=comp[kf],
                         dense_ms=1e3 * med[6 if case == "unbalance" else 7] / P, dense_compile=comp[kd],
                         err_dense=rel(res[kf], res[kd]), floor=floor[case],
                         red_compile=comp[kr], err_np=err_np, err_red=err_red, ross_ms=None, err_ross=None))
    print(f"  basis: modal_basis(n_basis={args.n_basis}) -> m = {m} coordinates, built in {t_T:.2f} s (first call)")
    for r in rows:
        print(f"  {r['case']:9s}: full {r['full_ms']:.3f} ms/pt (compile {r['full_compile']:.2f} s), dense "
              f"{r['dense_ms']:.3f} ms/pt (compile {r['dense_compile']:.2f} s, full vs dense {r['err_dense']:.1e}), reduced "
              f"{r['red_ms']:.3f} ms/pt (compile {r['red_compile']:.2f} s), numpy {r['np_ms']:.3f} ms/pt; "
              f"full vs numpy {r['err_np']:.1e}, reduced vs full {r['err_red']:.1e}", flush=True)
    if ross_exe is not None and not args.no_ross:
        idx = subset(P, args.ross_points)
        t0 = time.perf_counter()
        out, err = run_ross(ross_exe, n_el, speeds[idx], freqs[idx], args.frf_speed, args.ross_timeout)
        if out is None:
            print(f"  ROSS: {err}", flush=True)
        else:
            xj = np.asarray(res["ub_full"])[idx][:, [rotor.dof_index(p, "x") for p in dn]]
            xr = np.stack([np.asarray(out["x"][str(p)][0]) + 1j * np.asarray(out["x"][str(p)][1]) for p in dn], 1)
            hj = np.asarray(res["frf_full"])[idx][:, :, 0]
            hr = np.stack([np.asarray(out["H"][str(p)][0]) + 1j * np.asarray(out["H"][str(p)][1]) for p in dn], 1)
            rows[0].update(ross_ms=out["ub_ms"], err_ross=rel(xj, xr))
            rows[1].update(ross_ms=out["frf_ms"], err_ross=rel(hj, hr))
            print(f"  ROSS {out['version']}: {out['ndof']} DOFs ({out['dof_per_node']}/node), {idx.size} points: "
                  f"run_unbalance_response {out['ub_ms']:.2f} ms/pt, run_freq_response {out['frf_ms']:.2f} ms/pt "
                  f"(subprocess {time.perf_counter() - t0:.1f} s); rotorjax vs ROSS: unbalance x at the disks "
                  f"{rows[0]['err_ross']:.1e}, receptances {rows[1]['err_ross']:.1e}", flush=True)
    return rows


def table(rows, args, ross_note):
    head = ["elements", "DOFs", "red m", "case", "full ms/pt", "dense ms/pt", "red ms/pt", "numpy ms/pt",
            "ROSS ms/pt", "numpy/full", "ROSS/full", "ROSS/red", "compile full s", "compile red s",
            "full-vs-dense", "full-vs-numpy", "red-vs-full", "rj-vs-ROSS"]
    lines = [[str(r["n_el"]), str(r["n_dof"]), str(r["m"]), r["case"], fmt(r["full_ms"], ".3f"),
              fmt(r["dense_ms"], ".3f"), fmt(r["red_ms"], ".4f"), fmt(r["np_ms"], ".3f"), fmt(r["ross_ms"], ".2f"),
              fmt(ratio(r["np_ms"], r["full_ms"]), ".1f"), fmt(ratio(r["ross_ms"], r["full_ms"]), ".1f"),
              fmt(ratio(r["ross_ms"], r["red_ms"]), ".0f"), fmt(r["full_compile"], ".2f"),
              fmt(r["red_compile"], ".2f"), fmt(r["err_dense"], ".1e"), fmt(r["err_np"], ".1e"),
              fmt(r["err_red"], ".1e"),
              fmt(r["err_ross"], ".1e")] for r in rows]
    w = [max(len(h), *(len(l[i]) for l in lines)) for i, h in enumerate(head)]
    out = ["", f"Forced response, {args.points} points (speeds 0..{args.max_speed:g} rad/s for unbalance; "
               f"frequencies 1..{args.max_speed:g} rad/s at {args.frf_speed:g} rad/s for the FRF, 1 input x 2 outputs)",
           "  ".join(h.rjust(w[i]) for i, h in enumerate(head)), "  ".join("-" * x for x in w)]
    out += ["  ".join(c.rjust(w[i]) for i, c in enumerate(l)) for l in lines]
    notes = ["ms/pt: steady wall time per point (median of interleaved rounds after the compiling call); "
             "full: the default call (banded LU); dense: method='dense' (LAPACK dense LU); "
             "numpy: Python loop of np.linalg.solve on D built from rj.assemble (building D included).",
             "compile: JAX trace + lowering + XLA compile time of the first call (jax.monitoring events).",
             "errors: max |difference| / max |reference| of the complex responses (all DOFs for full-vs-numpy and "
             "red-vs-full; disk x for ROSS).",
             ross_note]
    if args.ross_points:
        notes.append(f"ROSS timed on {args.ross_points} of the {args.points} points (per-point ms).")
    tg = []
    for r in rows:
        rf = ratio(r["ross_ms"], r["full_ms"])
        need = 20 if r["n_el"] <= 50 else 40
        ok = ("ok" if r["err_dense"] <= 1e-10 else
              f"MISS, within the conditioning floor {r['floor']:.1e}" if r["err_dense"] <= r["floor"] else "MISS")
        tg.append(f"{r['n_el']} el {r['case']}: full vs dense {r['err_dense']:.1e} {ok}"
                  + (f", ROSS/full {fmt(rf, '.0f')} {'ok' if rf >= need else 'MISS'} (>= {need})"
                     if rf is not None else ""))
    notes.append("targets (default exact to 1e-10 of the dense solve; ROSS/full >= 20 at 50 elements, >= 40 at "
                 "100): " + "; ".join(tg))
    return "\n".join(out + [""] + ["  " + n for n in notes])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="50,100", help="comma-separated element counts (default 50,100)")
    ap.add_argument("--points", type=int, default=500, help="speeds / frequencies per sweep (default 500)")
    ap.add_argument("--max-speed", type=float, default=1000.0, help="top speed and frequency [rad/s]")
    ap.add_argument("--frf-speed", type=float, default=500.0, help="rotor speed of the FRF [rad/s]")
    ap.add_argument("--n-basis", type=int, default=30, help="undamped modes in the reduced basis (default 30)")
    ap.add_argument("--ross-points", type=int, default=100, help="run ROSS on N of the points (default 100)")
    ap.add_argument("--repeats", type=int, default=5, help="max timed rounds (default 5)")
    ap.add_argument("--budget", type=float, default=60.0, help="seconds for the timed rounds of one size")
    ap.add_argument("--no-ross", action="store_true", help="skip ROSS")
    ap.add_argument("--ross-timeout", type=float, default=3000.0, help="ROSS subprocess timeout [s]")
    ap.add_argument("--quick", action="store_true", help="size 50, 100 points, ROSS on 20")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes, args.points, args.ross_points = "50", 100, 20
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    print(f"rotorjax {rj.__version__}, jax {jax.__version__} ({jax.default_backend()}), numpy {np.__version__}; "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}", flush=True)
    exe = None if args.no_ross else ross_python()
    if args.no_ross:
        note = "ROSS: skipped (--no-ross)."
    elif exe is None:
        note = ("ROSS: not available (create a venv with ross-rotordynamics and set $ROSS_PYTHON, "
                "see benchmarks/README.md).")
    else:
        note = (f"ROSS: {exe} (run_unbalance_response / run_freq_response: LU and full inverse of D per point, "
                "6 DOFs per node).")
    rows = [r for n in sizes for r in bench_size(n, args, exe)]
    print(table(rows, args, note), flush=True)
    return rows


if __name__ == "__main__":
    main()
