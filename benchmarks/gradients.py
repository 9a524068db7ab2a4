"""Cost of the exact gradient of the leakage threshold q* against one evaluation and finite differences.

The rotor: the 1.5 m x 50 mm steel shaft of benchmarks/campbell.py in N elements (default 50) with two
disks and damped bearings, leakage cross-coupling at midspan, operating speed 300 rad/s. Timed after
compilation (compile times printed apart): one evaluation of q*, one reverse-mode gradient of q* with
respect to all N element diameters (implicit differentiation), and the N + 1 evaluations that one-sided
finite differences would need (2 N for central differences).

    OPENBLAS_NUM_THREADS=1 python benchmarks/gradients.py [--elements 50] [--repeat 3]
"""
from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import jax  # noqa: E402

import numpy as np  # noqa: E402

import rotorjax as rj  # noqa: E402
from rotorjax.design import add_leakage, leakage_threshold  # noqa: E402


def build(n):
    steel = rj.Material(E=211e9, rho=7810, nu=0.3)
    L = 1.5 / n
    # a little material (internal viscous) damping, eta_v = 2e-5 s: without it the higher shaft modes are
    # undamped and any cross-coupling destabilises them (q* -> 0), which is not the question asked here
    els = [rj.ShaftElement(L=L, outer_diameter=0.05, material=steel, eta_v=2e-5) for _ in range(n)]
    n1, n2 = int(round(0.5 / L)), int(round(1.0 / L))
    disks = [rj.Disk.from_geometry(n1, steel, 0.07, 0.28, 0.05), rj.Disk.from_geometry(n2, steel, 0.07, 0.35, 0.05)]
    brg = [rj.Bearing(0, kxx=1e6, kyy=8e5, cxx=300.0), rj.Bearing(n, kxx=1e6, kyy=8e5, cxx=300.0)]
    return rj.Rotor(els, disks=disks, bearings=brg), n // 2


def timed(f, *a, repeat=3):
    t0 = time.perf_counter()
    jax.block_until_ready(f(*a))
    first = time.perf_counter() - t0
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        jax.block_until_ready(f(*a))
        ts.append(time.perf_counter() - t0)
    return first, float(np.median(ts))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--elements", type=int, default=50)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--speed", type=float, default=300.0)
    a = p.parse_args(argv)
    rotor, mid = build(a.elements)
    model = add_leakage(rotor, [mid])
    d0 = model.rotor.shaft.outer_diameter

    q_of = jax.jit(lambda d: leakage_threshold(model, a.speed, rotor=model.rotor.with_shaft(outer_diameter=d)))
    grad_of = jax.jit(jax.grad(lambda d: leakage_threshold(model, a.speed, rotor=model.rotor.with_shaft(outer_diameter=d))))
    first_q, t_q = timed(q_of, d0, repeat=a.repeat)
    first_g, t_g = timed(grad_of, d0, repeat=a.repeat)
    q = float(q_of(d0))
    g = np.asarray(grad_of(d0))
    # spot-check the gradient against central differences on three elements
    checks = []
    for i in (0, mid, a.elements - 1):
        h = 1e-3 * float(d0[i])       # q* carries root-finding and eigenvalue round-off: smaller steps are noisy
        fd = (float(q_of(d0.at[i].add(h))) - float(q_of(d0.at[i].add(-h)))) / (2 * h)
        checks.append(abs(g[i] - fd) / abs(fd))
    n = a.elements
    print(f"rotor: {n} elements, {rotor.n_dof} DOFs; leakage at node {mid}; speed {a.speed} rad/s; q* = {q:.6g} N/m")
    print(f"{'quantity':44s} {'time [s]':>10s} {'x one q*':>9s}")
    print(f"{'one evaluation of q*':44s} {t_q:10.4f} {1.0:9.2f}")
    print(f"{'reverse-mode gradient w.r.t. ' + str(n) + ' diameters':44s} {t_g:10.4f} {t_g / t_q:9.2f}")
    print(f"{'finite differences, one-sided (' + str(n + 1) + ' evals)':44s} {(n + 1) * t_q:10.4f} {n + 1:9.2f}")
    print(f"{'finite differences, central (' + str(2 * n) + ' evals)':44s} {2 * n * t_q:10.4f} {2 * n:9.2f}")
    print(f"compile: q* {first_q - t_q:.2f} s, gradient {first_g - t_g:.2f} s")
    print(f"gradient vs central differences (3 elements): max relative difference {max(checks):.2e}")
    print(f"target: gradient <= 5 x one evaluation -> {'ok' if t_g <= 5 * t_q else 'MISSED'} ({t_g / t_q:.2f})")


if __name__ == "__main__":
    main()
