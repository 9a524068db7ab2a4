"""Campbell-sweep benchmark: rotorjax (full and reduced) vs a plain scipy loop vs ROSS.

A 1.5 m x 50 mm steel shaft (E = 211 GPa, rho = 7810 kg/m^3, nu = 0.3) meshed in
``n`` equal Timoshenko elements, two disks from geometry (width 0.07 m, outer
diameters 0.28 and 0.35 m, bore 0.05 m) at the nodes nearest 0.5 m and 1.0 m,
and two undamped orthotropic bearings at the ends (kxx = 1e6, kyy = 8e5 N/m).
For each size it times a Campbell sweep of ``--speeds`` speeds over
0..``--max-speed`` rad/s tracking 12 modes:

(a) rotorjax full dense: ``rj.campbell(rotor, speeds, 12, method="dense")``; compile (first
    call) and steady run (median of repeated calls) reported separately;
(a') rotorjax default: ``rj.campbell(rotor, speeds, 12)`` (dense eig up to 64 DOFs, above that a Ritz
    start refined on the full banded model), with its accuracy against the dense eig;
(b) rotorjax reduced: ``rj.campbell(rotor, speeds, 12, basis=rj.modal_basis(rotor, n_basis))``;
(c) the LAPACK floor: a numpy/scipy loop of ``scipy.linalg.eig`` (with right
    eigenvectors) on the state matrix built from ``rj.assemble`` with M^-1 precomputed;
(d) ROSS ``rotor.run_campbell`` on the same rotor (ARPACK per speed), run by the
    ROSS interpreter through ``benchmarks/_ross_campbell.py`` when available
    (``$ROSS_PYTHON`` or ``/tmp/rossvenv/bin/python``; see ``benchmarks/README.md``).

Run from the repository root::

    OPENBLAS_NUM_THREADS=1 python benchmarks/campbell.py --quick
    OPENBLAS_NUM_THREADS=1 python benchmarks/campbell.py                       # sizes 6,50,100, 200 speeds
    OPENBLAS_NUM_THREADS=1 python benchmarks/campbell.py --full-speeds 40      # full/scipy on 40 of the speeds

Set ``OPENBLAS_NUM_THREADS`` (the script defaults it to 1) so every contender
runs LAPACK on one thread.
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")      # before numpy / jax load LAPACK

import argparse  # noqa: E402

import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for _p in (_ROOT, os.path.dirname(os.path.abspath(__file__))):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
import jax  # noqa: E402
import jax.monitoring  # noqa: E402

import rotorjax as rj  # noqa: E402
from _common import (COMPILE, ROSS_HOWTO, SHAFT, build_rotor as _build, disk_nodes, fmt, ratio,  # noqa: E402
                     ross_disks, ross_python, run_ross_script, subset, wall)

# ----------------------------------------------------------------------------- model
BEARING = dict(kxx=1e6, kyy=8e5, cxx=0.0, cyy=0.0)
ROSS_SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "_ross_campbell.py")


def build_rotor(n_el):
    """The benchmark rotor with ``n_el`` equal shaft elements (undamped bearings)."""
    return _build(n_el, BEARING)


def rel_diff(a, b):
    """Max relative difference between rows of frequencies, each row sorted (robust to mode labels)."""
    a, b = np.sort(np.asarray(a), axis=-1), np.sort(np.asarray(b), axis=-1)
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))


# ----------------------------------------------------------------------------- contenders
def scipy_loop(rotor, speeds, n_modes):
    """State matrix from the assembled M, C, G, K (M^-1 once) and scipy.linalg.eig per speed."""
    s = rj.assemble(rotor, 0.0)
    M, C, G, K = (np.asarray(x) for x in (s.M, s.C, s.G, s.K))
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    MiK, MiC, MiG = Minv @ K, Minv @ C, Minv @ G
    t0 = time.perf_counter()
    wd_rows = []
    for w in speeds:
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -MiK
        A[n:, n:] = -(MiC + w * MiG)
        lam, V = scipy.linalg.eig(A)
        wd_rows.append(lam)
    t = time.perf_counter() - t0
    # lowest n_modes damped frequencies (one per conjugate pair), for a sanity check
    wd = np.array([np.sort(np.imag(l[np.imag(l) > 0]))[:n_modes] for l in wd_rows])
    return t, wd


def run_ross(exe, n_el, speeds, n_modes, timeout):
    cfg = dict(n_elements=n_el, speeds=[float(x) for x in speeds], n_modes=n_modes,
               modal_speeds=[float(speeds[0]), float(speeds[-1])], shaft=SHAFT, bearing=BEARING,
               disks=ross_disks(disk_nodes(n_el)))
    return run_ross_script(exe, ROSS_SCRIPT, cfg, timeout)


# ----------------------------------------------------------------------------- one size
def bench_size(n_el, args, ross_exe):
    rotor = build_rotor(n_el)
    n_dof = rotor.n_dof
    speeds = np.linspace(0.0, args.max_speed, args.speeds)
    idx = subset(speeds.size, args.full_speeds)
    sp_full = speeds[idx]
    nm = args.n_modes
    row = dict(n_el=n_el, n_dof=n_dof, n_speeds=speeds.size, n_full=sp_full.size)
    print(f"\n== {n_el} elements, {n_dof} DOFs (state {2 * n_dof}), {speeds.size} speeds "
          f"0..{args.max_speed:g} rad/s, {nm} modes", flush=True)

    # (b) reduced basis (one-off)
    n_basis = min(args.n_basis, max(nm + 6, 2 * n_dof // 3))
    T, t_T = wall(lambda: rj.modal_basis(rotor, n_basis))
    _, t_T2 = wall(lambda: rj.modal_basis(rotor, n_basis))
    m = int(T.shape[1])
    run_red = lambda: rj.campbell(rotor, speeds, nm, basis=T)          # noqa: E731
    run_full = lambda: rj.campbell(rotor, sp_full, nm, method="dense")  # noqa: E731
    run_def = lambda: rj.campbell(rotor, speeds, nm)                    # noqa: E731
    run_sp = lambda: scipy_loop(rotor, sp_full, nm)                     # noqa: E731

    # first calls: compile (rotorjax) and a first scipy run
    with COMPILE:
        red, red_first = wall(run_red)
    red_comp = COMPILE.total
    with COMPILE:
        full, full_first = wall(run_full)
    full_comp = COMPILE.total
    with COMPILE:
        dflt, def_first = wall(run_def)
    def_comp = COMPILE.total
    (t_sp0, wd_sp), _ = wall(run_sp)

    # steady state: interleaved rounds (red, full, scipy) so all see the same machine load
    est = max(red_first - red_comp, 0.0) + max(full_first - full_comp, 0.0) + t_sp0
    n_rounds = max(1, min(args.repeats, int(args.budget // max(est, 1e-9))))
    t_red, t_full, t_sp, t_def = [], [], [t_sp0], []
    for _ in range(n_rounds):
        t_def.append(wall(run_def)[1])
        t_red.append(wall(run_red)[1])
        t_full.append(wall(run_full)[1])
        t_sp.append(wall(run_sp)[0][0])
    med = statistics.median
    lam_def, lam_full = np.asarray(dflt.eigenvalues)[idx], np.asarray(full.eigenvalues)
    order = lambda L: np.take_along_axis(L, np.argsort(np.abs(L), axis=1), axis=1)       # noqa: E731
    row.update(def_ms=1e3 * med(t_def) / speeds.size, def_compile_s=def_comp, def_method=dflt.method,
               def_err=float(np.max(np.abs(order(lam_def) - order(lam_full)) / np.abs(order(lam_full)))),
               def_res=None if dflt.residual is None else float(np.max(np.asarray(dflt.residual))))
    print(f"  default   : method {dflt.method!r}, {speeds.size} speeds; first call {def_first:.3f} s (compile "
          f"{def_comp:.3f} s), steady {row['def_ms']:.3f} ms/speed; eigenvalues vs dense eig max rel. diff "
          f"{row['def_err']:.2e}; max backward error {row['def_res']}", flush=True)
    row.update(n_basis=n_basis, m=m, T_s=t_T, T2_s=t_T2,
               red_ms=1e3 * med(t_red) / speeds.size, red_first_s=red_first, red_compile_s=red_comp,
               full_ms=1e3 * med(t_full) / sp_full.size, full_first_s=full_first, full_compile_s=full_comp,
               scipy_ms=1e3 * med(t_sp) / sp_full.size)
    print(f"  reduced   : basis n_basis={n_basis} -> m={m} coordinates (state {2 * m}); "
          f"build T {t_T:.3f} s first call ({t_T2:.3f} s warm)", flush=True)
    print(f"              {speeds.size} speeds; first call {red_first:.3f} s (jax compile events {red_comp:.3f} s), "
          f"steady median {med(t_red):.4f} s / min {min(t_red):.4f} s over {len(t_red)} = "
          f"{row['red_ms']:.3f} ms/speed", flush=True)
    print(f"  full      : {sp_full.size} speeds; first call {full_first:.3f} s (jax compile events {full_comp:.3f} s), "
          f"steady median {med(t_full):.4f} s / min {min(t_full):.4f} s over {len(t_full)} = "
          f"{row['full_ms']:.3f} ms/speed", flush=True)
    wd_full = np.asarray(full.wd)
    wd_red = np.asarray(red.wd)[idx]
    row["red_err"] = rel_diff(wd_red, wd_full)
    print(f"              reduced vs full: max rel. diff of the {nm} tracked wd over {idx.size} speeds "
          f"= {row['red_err']:.2e} (per-speed sorted); worst tracking MAC full "
          f"{float(np.min(np.asarray(full.mac_min))):.3f}, reduced {float(np.min(np.asarray(red.mac_min))):.3f}",
          flush=True)
    print(f"  scipy loop: {sp_full.size} speeds; median {med(t_sp):.4f} s / min {min(t_sp):.4f} s over {len(t_sp)} = "
          f"{row['scipy_ms']:.3f} ms/speed; lowest {nm} wd vs rotorjax full {rel_diff(wd_sp, wd_full):.1e}",
          flush=True)

    # (d) ROSS
    row["ross_ms"] = row["ross_err"] = None
    if ross_exe is not None and not args.no_ross:
        ridx = subset(speeds.size, args.ross_speeds)
        sp_ross = speeds[ridx]
        t0 = time.perf_counter()
        res, err = run_ross(ross_exe, n_el, sp_ross, nm, args.ross_timeout)
        if res is None:
            print(f"  ROSS      : {err}", flush=True)
        else:
            row["ross_ms"] = res["ms_per_speed"]
            errs = []
            for mo in res["modal"]:
                wr = np.sort(np.asarray(mo["wd_lateral"]))[:nm]
                wj = np.sort(np.asarray(rj.modal(rotor, mo["speed"], n_modes=nm).wd))
                k = min(wr.size, wj.size)
                errs.append(rel_diff(wj[:k], wr[:k]))
            row["ross_err"] = max(errs)
            other = sorted({round(x, 1) for mo in res["modal"] for x in mo["wd_other"]})
            print(f"  ROSS {res['version']} : {res['ndof']} DOFs ({res['dof_per_node']}/node), {res['n_speeds']} speeds "
                  f"run_campbell {res['campbell_s']:.3f} s = {res['ms_per_speed']:.3f} ms/speed "
                  f"(rotor build {res['build_s']:.2f} s, subprocess {time.perf_counter() - t0:.1f} s)", flush=True)
            print(f"              rotorjax vs ROSS lateral wd (lowest {nm}) at speeds "
                  f"{[mo['speed'] for mo in res['modal']]}: max rel. diff {row['ross_err']:.2e}; "
                  f"ROSS axial/torsional modes in range (not in rotorjax) [rad/s]: {other}", flush=True)
    return row


# ----------------------------------------------------------------------------- report
def table(rows, args, ross_note):
    head = ["elements", "DOFs", "default", "def ms/spd", "dense ms/spd", "red ms/spd", "scipy ms/spd",
            "ROSS ms/spd", "ROSS/def", "dense/scipy", "ROSS/red", "compile def s", "compile dense s",
            "def-vs-dense", "red-vs-dense", "rj-vs-ROSS"]
    lines = []
    for r in rows:
        lines.append([str(r["n_el"]), str(r["n_dof"]), r["def_method"], fmt(r["def_ms"], ".3f"),
                      fmt(r["full_ms"], ".3f"), fmt(r["red_ms"], ".3f"),
                      fmt(r["scipy_ms"], ".3f"), fmt(r["ross_ms"], ".3f"), fmt(ratio(r["ross_ms"], r["def_ms"]), ".1f"),
                      fmt(ratio(r["full_ms"], r["scipy_ms"]), ".2f"), fmt(ratio(r["ross_ms"], r["red_ms"]), ".1f"),
                      fmt(r["def_compile_s"], ".2f"), fmt(r["full_compile_s"], ".2f"),
                      fmt(r["def_err"], ".1e"), fmt(r["red_err"], ".1e"), fmt(r["ross_err"], ".1e")])
    w = [max(len(h), *(len(l[i]) for l in lines)) for i, h in enumerate(head)]
    out = ["", "Campbell sweep, %d speeds 0..%g rad/s, %d modes tracked" % (args.speeds, args.max_speed, args.n_modes),
           "  ".join(h.rjust(w[i]) for i, h in enumerate(head)),
           "  ".join("-" * x for x in w)]
    out += ["  ".join(c.rjust(w[i]) for i, c in enumerate(l)) for l in lines]
    notes = [
        "DOFs: rotorjax free DOFs (4 per node); default: the method rj.campbell picks without options "
        "('dense' eig, or 'refine': Ritz start + Newton on the full banded model); red: basis= with "
        "n_basis modes + bearing attachment shapes.",
        "def-vs-dense: max relative difference of the tracked eigenvalues, default vs dense eig, per speed.",
        "ms/spd: steady wall time per speed, median of interleaved rounds after the first (compiling) call; "
        "rotorjax blocks on the results; the scipy loop includes building A(speed).",
        "compile: JAX trace + lowering + XLA compile time during the first call (jax.monitoring events).",
        "red-vs-full: max relative difference of the tracked damped frequencies wd, reduced vs full, per speed.",
        "rj-vs-ROSS: max relative difference of the lowest lateral wd, rotorjax full (rj.modal) vs ROSS run_modal, "
        "at the first and last speed.",
    ]
    part = [r for r in rows if r["n_full"] < r["n_speeds"]]
    if part:
        notes.append("full and scipy timed on a subset of the speeds (per-speed ms): "
                     + ", ".join(f"{r['n_el']} el: {r['n_full']} of {r['n_speeds']}" for r in part)
                     + "; red-vs-full compared on that subset.")
    if args.ross_speeds:
        notes.append(f"ROSS timed on {args.ross_speeds} of the speeds (per-speed ms).")
    notes.append(ross_note)
    tgt = []
    for r in rows:
        fs = ratio(r["full_ms"], r["scipy_ms"])
        rr = ratio(r["ross_ms"], r["def_ms"])
        need = 50 if r["n_el"] >= 100 else 30
        tgt.append(f"{r['n_el']} el: dense/scipy {fmt(fs, '.2f')} {'ok' if fs is not None and fs <= 1.3 else 'MISS'}"
                   + (f", ROSS/def {fmt(rr, '.0f')} {'ok' if rr >= need else 'MISS'} (>= {need})"
                      if rr is not None and r["n_el"] >= 50 else "")
                   + f", def-vs-dense {fmt(r['def_err'], '.1e')} {'ok' if r['def_err'] <= 1e-8 else 'MISS'}"
                   + f", red-vs-full {fmt(r['red_err'], '.1e')} {'ok' if r['red_err'] <= 1e-3 else 'MISS'}")
    notes.append("targets (dense/scipy <= 1.3, ROSS/def >= 30 on 50 el and >= 50 on 100 el, def-vs-dense <= 1e-8, "
                 "red-vs-dense <= 1e-3): " + "; ".join(tgt))
    out += [""] + ["  " + n for n in notes]
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="6,50,100", help="comma-separated element counts (default 6,50,100)")
    ap.add_argument("--speeds", type=int, default=200, help="number of speeds in the sweep (default 200)")
    ap.add_argument("--max-speed", type=float, default=1000.0, help="top speed [rad/s] (default 1000)")
    ap.add_argument("--n-modes", type=int, default=12, help="modes tracked (default 12)")
    ap.add_argument("--n-basis", type=int, default=30,
                    help="undamped modes in the reduced basis (default 30, capped at n_dof/2)")
    ap.add_argument("--full-speeds", type=int, default=None,
                    help="time the full rotorjax solve and the scipy loop on N of the speeds (default: all)")
    ap.add_argument("--ross-speeds", type=int, default=None, help="run ROSS on N of the speeds (default: all)")
    ap.add_argument("--repeats", type=int, default=5,
                    help="max timed rounds (reduced, full, scipy interleaved) after the first calls (default 5)")
    ap.add_argument("--budget", type=float, default=60.0,
                    help="seconds for the timed rounds of one size; fewer rounds when a round is slow (default 60)")
    ap.add_argument("--no-ross", action="store_true", help="skip ROSS")
    ap.add_argument("--ross-timeout", type=float, default=3000.0, help="ROSS subprocess timeout [s]")
    ap.add_argument("--quick", action="store_true", help="sizes 6,50 and 50 speeds")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes, args.speeds = "6,50", 50
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    print(f"rotorjax {rj.__version__}, jax {jax.__version__} ({jax.default_backend()}), numpy {np.__version__}, "
          f"scipy {scipy.__version__}; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}", flush=True)
    exe = None if args.no_ross else ross_python()
    if args.no_ross:
        ross_note = "ROSS: skipped (--no-ross)."
    elif exe is None:
        ross_note = f"ROSS: not available (how to enable: {ROSS_HOWTO})."
        print(ross_note, flush=True)
    else:
        ross_note = (f"ROSS: {exe} (run_campbell, ARPACK shift-invert per speed, 6 DOFs per node incl. axial and "
                     f"torsion; its 12 tracked curves include a torsional mode).")
    rows = [bench_size(n, args, exe) for n in sizes]
    print(table(rows, args, ross_note), flush=True)
    return rows


if __name__ == "__main__":
    main()
