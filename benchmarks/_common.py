"""Pieces shared by the benchmark scripts: the benchmark rotor, compile/wall timers, ROSS lookup, formatting.

The rotor is the one of issue 2's benchmark: a 1.5 m x 50 mm steel shaft (E = 211 GPa, rho = 7810 kg/m^3,
nu = 0.3) in ``n`` equal Timoshenko elements, two disks from their geometry (width 0.07 m, outer diameters
0.28 and 0.35 m, bore 0.05 m) at the nodes nearest 0.5 m and 1.0 m, two bearings at the shaft ends.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import time

import numpy as np
import jax
import jax.monitoring

import rotorjax as rj

SHAFT = dict(length=1.5, outer_diameter=0.05, inner_diameter=0.0, E=211e9, rho=7810.0, nu=0.3)
DISKS = [dict(position=0.5, width=0.07, outer_diameter=0.28, inner_diameter=0.05),
         dict(position=1.0, width=0.07, outer_diameter=0.35, inner_diameter=0.05)]
ROSS_DEFAULT = "/tmp/rossvenv/bin/python"
ROSS_HOWTO = ("create a Python >= 3.10 venv with ROSS, e.g. `python3.13 -m venv /tmp/rossvenv && "
              "/tmp/rossvenv/bin/pip install ross-rotordynamics`, or point $ROSS_PYTHON at an interpreter "
              "that can `import ross` (see benchmarks/README.md)")


def disk_nodes(n_el):
    """Nodes nearest the two disk positions for ``n_el`` equal elements."""
    pos = np.linspace(0.0, SHAFT["length"], n_el + 1)
    return [int(np.argmin(np.abs(pos - d["position"]))) for d in DISKS]


def build_rotor(n_el, bearing=None, **element_kw):
    """The benchmark rotor with ``n_el`` equal shaft elements and bearings ``Bearing(node, **bearing)`` at the
    ends (none when ``bearing`` is None)."""
    steel = rj.Material(E=SHAFT["E"], rho=SHAFT["rho"], nu=SHAFT["nu"], name="steel")
    L = SHAFT["length"] / n_el
    elements = [rj.ShaftElement(L=L, outer_diameter=SHAFT["outer_diameter"], inner_diameter=SHAFT["inner_diameter"],
                                material=steel, **element_kw) for _ in range(n_el)]
    disks = [rj.Disk.from_geometry(n, steel, d["width"], d["outer_diameter"], d["inner_diameter"])
             for n, d in zip(disk_nodes(n_el), DISKS)]
    bearings = [] if bearing is None else [rj.Bearing(node=n, **bearing) for n in (0, n_el)]
    return rj.Rotor(elements, disks, bearings)


class CompileTimer:
    """Sums JAX's trace / lowering / XLA-compile durations (jax.monitoring events) while active."""

    EVENTS = ("/jax/core/compile/jaxpr_trace_duration", "/jax/core/compile/jaxpr_to_mlir_module_duration",
              "/jax/core/compile/backend_compile_duration")

    def __init__(self):
        self.total, self.by_event, self._on = 0.0, {}, False
        jax.monitoring.register_event_duration_secs_listener(self._cb)

    def _cb(self, event, duration, *args, **kwargs):
        if self._on and event in self.EVENTS:
            self.total += duration
            self.by_event[event] = self.by_event.get(event, 0.0) + duration

    def __enter__(self):
        self.total, self.by_event, self._on = 0.0, {}, True
        return self

    def __exit__(self, *exc):
        self._on = False


COMPILE = CompileTimer()


def wall(fn):
    """``(result, seconds)`` of ``fn()``, blocking on JAX results."""
    t0 = time.perf_counter()
    out = jax.block_until_ready(fn())
    return out, time.perf_counter() - t0


def subset(n, k):
    """Indices of ``k`` points spread evenly over a grid of ``n`` (all when ``k`` is None or >= n)."""
    if k is None or k >= n:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, max(k, 2))).astype(int))


def ross_python():
    """The interpreter that can import ROSS ($ROSS_PYTHON or the default venv), or None."""
    exe = os.environ.get("ROSS_PYTHON") or ROSS_DEFAULT
    return exe if exe and os.path.exists(exe) else None


def ross_disks(nodes):
    """The benchmark disks as the JSON config of the ROSS scripts (node and geometry)."""
    return [dict(node=n, width=d["width"], outer_diameter=d["outer_diameter"], inner_diameter=d["inner_diameter"])
            for n, d in zip(nodes, DISKS)]


def run_ross_script(exe, script, cfg, timeout):
    """Run a ``_ross_*.py`` script under the ROSS interpreter with ``cfg`` as JSON on stdin.

    Returns ``(result, None)`` with the dict it printed on its ``ROSS_JSON: `` line, or ``(None, reason)``.
    LAPACK on one thread and no PYTHONPATH (the ROSS venv must not see this checkout).
    """
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    env.pop("PYTHONPATH", None)
    try:
        p = subprocess.run([exe, script], input=json.dumps(cfg), capture_output=True, text=True, env=env,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, f"timed out after {timeout} s"
    for line in p.stdout.splitlines():
        if line.startswith("ROSS_JSON: "):
            return json.loads(line[len("ROSS_JSON: "):]), None
    tail = (p.stderr or p.stdout).strip().splitlines()[-5:]
    return None, f"failed (rc {p.returncode}): " + " | ".join(tail)


def fmt(x, spec):
    """``format(x, spec)``, or '-' for a missing / non-finite value."""
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def ratio(a, b):
    """``a / b``, or None when either is missing."""
    return None if a is None or b is None or b == 0 else a / b
