"""First-call latency: import, model build and the first call of each analysis in a fresh process, no cache.

For each rotor size (the benchmark rotor of ``_common.build_rotor``: 1.5 m x 50 mm steel shaft in ``n`` equal
Timoshenko elements, two disks, orthotropic bearings kxx = 1e6, kyy = 8e5 N/m at the shaft ends) one fresh
Python process (``subprocess``, the persistent compilation cache off: ``ROTORJAX_CACHE_DIR=`` and no
``JAX_COMPILATION_CACHE_DIR``) measures, in order:

| row | what is timed |
| --- | --- |
| import | ``import rotorjax`` (JAX included) |
| load | building the ``Rotor`` (elements, disks, bearings) and its first ``rj.assemble`` |
| campbell | ``rj.campbell(rotor, speeds, n_modes=12)``, ``--speeds`` speeds over 0..1000 rad/s |
| critical_speeds | ``rj.critical_speeds(rotor, campbell_result)`` |
| unbalance_response | ``rj.unbalance_response(rotor, speeds, [Unbalance(disk, 1e-4)])`` |
| transient | ``rj.transient(rotor, t, speed=400, unbalance=..., substeps=10)``, Newmark, 0.02 s in 41 outputs |

and splits each first call into JAX tracing, lowering to StableHLO and XLA compilation (the
``jax.monitoring`` duration events) and the rest ("run": Python, dispatch and the computation). Then the same
rotor is re-meshed with one more element and the four calls are repeated ("re-mesh"): the extra wall time a
user pays for a new element count in the same process (new shapes -> new programs).

Run from the repository root (one process per size; a few minutes in all on a loaded 2-core machine)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/latency.py            # 6, 50, 100 elements
    OPENBLAS_NUM_THREADS=1 python benchmarks/latency.py --quick    # 6 elements only, no re-mesh
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

_T_START = time.perf_counter()
_HERE = os.path.dirname(os.path.abspath(__file__))
_ROOT = os.path.dirname(_HERE)

CALLS = ("campbell", "critical_speeds", "unbalance_response", "transient")
EVENTS = {"/jax/core/compile/jaxpr_trace_duration": "trace",
          "/jax/core/compile/jaxpr_to_mlir_module_duration": "lower",
          "/jax/core/compile/backend_compile_duration": "compile"}


# ------------------------------------------------------------------------------------------- worker
def _worker(n_el, n_speeds, remesh):
    """Runs in the fresh process; prints one ``LATENCY_JSON: {...}`` line."""
    t0 = time.perf_counter()
    import rotorjax as rj
    import jax
    import jax.monitoring
    import numpy as np
    out = {"import": {"wall": time.perf_counter() - t0}, "startup": t0 - _T_START}
    for p in (_ROOT, _HERE):
        if p not in sys.path:
            sys.path.insert(0, p)
    from _common import build_rotor, disk_nodes

    acc = {}

    def on_event(event, duration, **kw):
        key = EVENTS.get(event)
        if key is not None:
            acc[key] = acc.get(key, 0.0) + duration

    jax.monitoring.register_event_duration_secs_listener(on_event)

    def timed(fn):
        acc.clear()
        t = time.perf_counter()
        res = jax.block_until_ready(fn())
        w = time.perf_counter() - t
        row = {"wall": w, **{k: acc.get(k, 0.0) for k in ("trace", "lower", "compile")}}
        row["run"] = w - row["trace"] - row["lower"] - row["compile"]
        return res, row

    speeds = np.linspace(0.0, 1000.0, n_speeds)
    t_out = np.linspace(0.0, 0.02, 41)

    def one_size(n):
        rows = {}
        bearing = dict(kxx=1e6, kyy=8e5)
        rotor, rows["load"] = timed(lambda: (lambda r: (r, rj.assemble(r, 0.0).M))(build_rotor(n, bearing))[0])
        unb = [rj.Unbalance(disk_nodes(n)[0], 1e-4)]
        camp, rows["campbell"] = timed(lambda: rj.campbell(rotor, speeds, n_modes=min(12, rotor.n_dof)))
        _, rows["critical_speeds"] = timed(lambda: rj.critical_speeds(rotor, camp))
        _, rows["unbalance_response"] = timed(lambda: rj.unbalance_response(rotor, speeds, unb).response)
        _, rows["transient"] = timed(lambda: rj.transient(rotor, t_out, speed=400.0,
                                                          forcing=rj.Forcing(unbalances=unb),
                                                          solver=rj.Newmark(substeps=10)).q)
        return rotor, rows

    rotor, rows = one_size(n_el)
    out.update(rows)
    out["n_dof"] = rotor.n_dof
    if remesh:
        _, rows = one_size(n_el + 1)
        out["remesh"] = {k: rows[k] for k in ("load",) + CALLS}
    print("LATENCY_JSON: " + json.dumps(out), flush=True)


# ------------------------------------------------------------------------------------------- driver
def _spawn(n_el, n_speeds, remesh, timeout):
    env = dict(os.environ, ROTORJAX_CACHE_DIR="", OPENBLAS_NUM_THREADS=os.environ.get("OPENBLAS_NUM_THREADS", "1"))
    env.pop("JAX_COMPILATION_CACHE_DIR", None)
    env["PYTHONPATH"] = _ROOT + os.pathsep + env.get("PYTHONPATH", "")
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", str(n_el), "--speeds", str(n_speeds)]
    if not remesh:
        cmd.append("--no-remesh")
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
    wall = time.perf_counter() - t
    for line in p.stdout.splitlines():
        if line.startswith("LATENCY_JSON: "):
            res = json.loads(line[len("LATENCY_JSON: "):])
            res["process"] = wall
            return res
    raise RuntimeError(f"worker for {n_el} elements failed (rc {p.returncode}): {p.stderr.strip()[-2000:]}")


def _table(results):
    sizes = list(results)
    head = ["", *[f"{n} el. ({results[n]['n_dof']} DOF)" for n in sizes]]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def fmt(row):
        return (f"{row['wall']:.2f} s (trace {row['trace']:.2f}, lower {row['lower']:.2f}, "
                f"compile {row['compile']:.2f}, run {row['run']:.2f})")

    lines.append("| import | " + " | ".join(f"{results[n]['import']['wall']:.2f} s" for n in sizes) + " |")
    lines.append("| load | " + " | ".join(fmt(results[n]["load"]) for n in sizes) + " |")
    for c in CALLS:
        lines.append(f"| {c} | " + " | ".join(fmt(results[n][c]) for n in sizes) + " |")
    first = {n: sum(results[n][c]["wall"] for c in CALLS) for n in sizes}
    lines.append("| all four first calls | " + " | ".join(f"{first[n]:.2f} s" for n in sizes) + " |")
    if all("remesh" in results[n] for n in sizes):
        for c in ("load",) + CALLS:
            lines.append(f"| re-mesh (+1 element): {c} | "
                         + " | ".join(fmt(results[n]["remesh"][c]) for n in sizes) + " |")
        lines.append("| re-mesh (+1 element): extra wall | "
                     + " | ".join(f"{sum(r['wall'] for r in results[n]['remesh'].values()):.2f} s"
                                  for n in sizes) + " |")
    lines.append("| whole process | " + " | ".join(f"{results[n]['process']:.2f} s" for n in sizes) + " |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="6,50,100", help="element counts (default 6,50,100)")
    ap.add_argument("--speeds", type=int, default=200, help="speeds of the campbell / unbalance grid (default 200)")
    ap.add_argument("--no-remesh", action="store_true", help="skip the re-meshed (+1 element) calls")
    ap.add_argument("--timeout", type=float, default=1200.0, help="seconds allowed per process")
    ap.add_argument("--json", help="also write the results to this file")
    ap.add_argument("--quick", action="store_true", help="6 elements only, 50 speeds, no re-mesh")
    ap.add_argument("--worker", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker is not None:
        _worker(args.worker, args.speeds, not args.no_remesh)
        return 0
    if args.quick:
        args.sizes, args.speeds, args.no_remesh = "6", 50, True
    sizes = [int(s) for s in args.sizes.split(",")]
    print(f"python {sys.version.split()[0]}; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}; "
          f"{os.cpu_count()} CPUs; fresh process per size, persistent compilation cache off", flush=True)
    results = {}
    for n in sizes:
        results[n] = _spawn(n, args.speeds, not args.no_remesh, args.timeout)
        print(f"  {n} elements: {results[n]['process']:.1f} s", flush=True)
    print(_table(results))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
