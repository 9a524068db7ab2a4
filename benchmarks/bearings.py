"""Finite-length bearings: coefficients over a speed grid vs ROSS 3.1 PlainJournal, and Newmark steps per second.

Part 1: a two-axial-groove bearing (D = 0.1 m, L = 0.05 m, c = 100 um, mu = 0.02 Pa s, two 20-degree grooves
at the horizontal split, 160-degree lands, load 2000 N along -y), Swift-Stieber cavitation. rotorjax:
``bearing_coefficients`` (one jitted, vmapped call over all speeds; compile timed apart) on a 90 x 5 mesh
(4-degree cells, 5 axial cells per half length); ROSS: ``PlainJournal(n_pads=2, pad_arc=160 deg,
total_ex_film=40, total_ez_film=10, thermal_type=None)`` with a constant-viscosity lubricant (the same
cells per land and per length). ROSS's time per speed is measured on ``--ross-speeds`` of the grid (it is
minutes per speed on a loaded machine) and scaled to the grid.

Part 2: the 40-element benchmark rotor (benchmarks/_common.py) on two plain finite bearings (24 x 3 mesh),
gravity, constant speed: Newmark steps per second after compilation (``rj.transient`` with the film solved
at every Newton iteration), then the same with the bearings replaced by their tabulated surrogates
(:func:`rotorjax.forces.film_surrogate`, 33 x 33), and the surrogate run on a modal basis
(:func:`rotorjax.transient_basis`, 12 modes plus the port shapes).

Floor, measured in the same run (the machine is shared, so only ratios mean something): one film solve of
the same 24 x 3 matrix by ``scipy.sparse.linalg.splu`` (factor + solve), and a linear Newmark step of the
40-element rotor written in numpy (one precomputed matrix-vector product per step, a Python loop; 16 x 48 for
the modal basis). Each transient line prints its Newton iterations per step and the floor beside it (for direct
solves also the linear step plus two scipy film solves per Newton iteration). rotorjax's film-force call (both
bearings, forward-mode Jacobian included, as Newmark's Newton uses it) is timed beside them.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bearings.py [--quick]
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np
import jax
import jax.numpy as jnp

sys.path.insert(0, os.path.dirname(__file__))
jax.config.update("jax_enable_x64", True)

import rotorjax as rj  # noqa: E402
from rotorjax import Forcing, InitialState, SaveAt
from rotorjax.analysis.time import static_equilibrium  # noqa: E402
from rotorjax.analysis.time.transient import transient  # noqa: E402
from rotorjax.forces import FiniteJournalBearing, axial_groove_pads, bearing_coefficients, film_surrogate  # noqa: E402
from _common import COMPILE, build_rotor, ross_python, run_ross_script  # noqa: E402

D, L, C, MU, LOAD = 0.1, 0.05, 100e-6, 0.02, 2000.0


def coefficients(n_speeds, ross_speeds):
    speeds = np.linspace(100.0, 1000.0, n_speeds)
    b = FiniteJournalBearing(0, radius=D / 2, length=L, clearance=C, viscosity=MU,
                             pads=axial_groove_pads(2, math.radians(20.0)), n_theta=90, n_z=5)
    load = jnp.array([0.0, -LOAD])
    with COMPILE as ct:
        out = bearing_coefficients(b, load, speeds)
        jax.block_until_ready(out["K"])
    reps = []
    for _ in range(3):
        t0 = time.perf_counter()
        jax.block_until_ready(bearing_coefficients(b, load, speeds)["K"])
        reps.append(time.perf_counter() - t0)
    t_rj = float(np.median(reps))
    print(f"rotorjax: {n_speeds} speeds in {t_rj:.3f} s ({t_rj / n_speeds * 1e3:.1f} ms/speed), compile {ct.total:.1f} s, "
          f"all converged: {bool(np.all(np.asarray(out['result']) == 0))}")
    exe = ross_python()
    if exe is None:
        print("ROSS: not available")
        return
    sel = np.unique(np.round(np.linspace(0, n_speeds - 1, ross_speeds)).astype(int))
    cfg = dict(viscosity=MU, length=L, diameter=D, clearance=C, n_pads=2, pad_arc_deg=160.0,
               speeds=speeds[sel].tolist(), load=LOAD, n_theta_pad=40, n_z=10)
    res, why = run_ross_script(exe, os.path.join(os.path.dirname(__file__), "_ross_bearings.py"), cfg, 3600)
    if res is None:
        print("ROSS:", why)
        return
    t_ross = res["wall"] / len(sel)
    print(f"ROSS PlainJournal: {len(sel)} speeds in {res['wall']:.1f} s ({t_ross:.1f} s/speed); per-speed ratio "
          f"ROSS/rotorjax = {t_ross / (t_rj / n_speeds):.0f}x")
    K, Cm = np.asarray(out["K"])[sel], np.asarray(out["C"])[sel]
    for k, s in enumerate(sel):
        kr = np.array([[res["kxx"][k], res["kxy"][k]], [res["kyx"][k], res["kyy"][k]]])
        cr = np.array([[res["cxx"][k], res["cxy"][k]], [res["cyx"][k], res["cyy"][k]]])
        print(f"  speed {speeds[s]:7.1f} rad/s: max |K - K_ross| / max|K_ross| = {np.abs(K[k] - kr).max() / np.abs(kr).max():.3%}, "
              f"C: {np.abs(Cm[k] - cr).max() / np.abs(cr).max():.3%}")
        print("    rotorjax K", np.array2string(K[k], precision=4), "ROSS K", np.array2string(kr, precision=4))
        print("    rotorjax C", np.array2string(Cm[k], precision=4), "ROSS C", np.array2string(cr, precision=4))


def _median_time(f, reps=5, inner=20):
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        for _ in range(inner):
            f()
        ts.append((time.perf_counter() - t0) / inner)
    return float(np.median(ts))


def floor():
    """scipy film solve, numpy linear Newmark step, and rotorjax's film force + Jacobian call (module docstring)."""
    import scipy.sparse as sps
    import scipy.sparse.linalg as spla
    from rotorjax.forces._blocksolve import _dense
    from rotorjax.forces.reynolds import _known, _operators, _system
    b = FiniteJournalBearing(0, radius=0.025, length=0.025, clearance=50e-6, viscosity=0.02, n_theta=24, n_z=3)
    mesh = b.mesh()
    d, v = jnp.array([0.2e-4, -0.35e-4]), jnp.array([1e-4, -2e-4])
    sol = b.solve(d, v, 300.0)
    co, _ = _operators(mesh, d, v, 150.0, b.radius, b.length, b.clearance, b.viscosity)
    film = jnp.broadcast_to((mesh.fixed < 0.5)[:, None], (24, 3))
    (a, Dm, c), rhs, _, _, _ = _system(co, film, sol.cavitated, _known(mesh, sol.cavitated, 0.0), 1.0, "swift_stieber")
    A = sps.csc_matrix(np.asarray(_dense(a, Dm, c)))
    r = np.asarray(rhs).ravel()
    t_sp = _median_time(lambda: spla.splu(A).solve(r), inner=200)
    rotor = build_rotor(40)
    s = rj.assemble(rotor, 300.0)
    M, K, Dd = (np.asarray(x) for x in (s.M, s.K, s.C + 300.0 * s.G))
    h = 1e-4
    A_ = M / (0.25 * h * h) + Dd / (0.5 * h) + K
    W = np.linalg.solve(A_, np.concatenate([M / (0.25 * h * h) + Dd / (0.5 * h), -Dd, np.eye(M.shape[0])], 1))
    x = np.zeros(W.shape[1])
    t_np = _median_time(lambda: W @ x, inner=2000)
    n_red = 16                                    # the modal basis of transient_rate(reduced=True): 12 modes + 4 ports
    Wr, xr = W[:n_red, :3 * n_red].copy(), np.zeros(3 * n_red)
    t_np_red = _median_time(lambda: Wr @ xr, inner=2000)

    @jax.jit
    def fj(dp, vp):
        g = lambda x: jax.vmap(lambda di, vi: b.force(di, vi, 300.0, 0.0))(x.reshape(2, 2), vp)  # noqa: E731
        F, lin = jax.linearize(g, dp)
        return F, jax.vmap(lin)(jnp.tile(jnp.eye(2), (1, 2)))
    dp, vp = jnp.concatenate([d, d * 0.9]), jnp.stack([v, v])
    jax.block_until_ready(fj(dp, vp))
    t_rj = _median_time(lambda: jax.block_until_ready(fj(dp, vp)), inner=200)
    print(f"floor: scipy splu film solve (72 unknowns, factor + solve) {t_sp * 1e6:.0f} us; numpy linear Newmark step "
          f"(40 elements, {M.shape[0]} DOFs) {t_np * 1e6:.0f} us")
    print(f"rotorjax film force + Jacobian, two bearings, {int(sol.iterations)} active-set iterations each (cold "
          f"start): {t_rj * 1e6:.0f} us per call (= {t_rj / (2 * t_sp):.1f} scipy solves per bearing)")
    return dict(step=t_np, step_reduced=t_np_red, film=t_sp)


def transient_rate(n_steps, surrogate=False, reduced=False, fl=None):
    rotor = build_rotor(40)
    brg = [FiniteJournalBearing(n, radius=0.025, length=0.025, clearance=50e-6, viscosity=0.02, n_theta=24, n_z=3)
           for n in (0, 40)]
    if surrogate:
        t0 = time.perf_counter()
        s0 = film_surrogate(brg[0], 33, 0.9)
        brg = [s0, s0.replace(node=40)]
        print(f"surrogate table (33 x 33 direct solves, compile included): {time.perf_counter() - t0:.1f} s")
    w = 300.0
    eq = static_equilibrium(rotor, brg, speed=w, gravity=9.81)
    q0 = np.asarray(eq.q).copy()
    q0[rotor.dof_index(20, "x")] += 1e-6
    dt = 1e-4

    basis = rj.transient_basis(rotor, 12, brg, speed=w) if reduced else None

    def run(n):
        r = transient(rotor, np.arange(n + 1) * dt, speed=w, elements=brg, basis=basis, forcing=Forcing(gravity=9.81),
                      saveat=SaveAt(probes=[(20, "x")]), initial=InitialState(q=q0))
        jax.block_until_ready(r.q)
        return r
    with COMPILE as ct:
        r = run(n_steps)
    t0 = time.perf_counter()
    r = run(n_steps)
    t = time.perf_counter() - t0
    what = "surrogates of two finite bearings" if surrogate else "two finite bearings (24 x 3, direct solves)"
    if reduced:
        what += f", modal basis ({basis.shape[1]} coordinates)"
    nit = int(r.newton_iterations) / n_steps
    print(f"transient: 40-element rotor on {what}: {n_steps / t:.0f} Newmark steps/s "
          f"({n_steps} steps in {t:.2f} s, compile {ct.total:.1f} s, status {r.status_name}), "
          f"{nit:.2f} Newton iterations (force + Jacobian evaluations) per step")
    if fl is not None:
        t_lin = fl["step_reduced" if reduced else "step"]
        line = f"    numpy floor: linear Newmark step {1.0 / t_lin:.0f} steps/s (one matrix-vector product)"
        if not surrogate:
            line += (f"; linear step + {nit:.2f} x 2 scipy film solves {1.0 / (t_lin + 2 * nit * fl['film']):.0f} "
                     f"steps/s")
        print(line + f"; rotorjax / linear floor = {(n_steps / t) * t_lin:.3f}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="2 ROSS speeds, 200 transient steps")
    ap.add_argument("--speeds", type=int, default=20)
    ap.add_argument("--ross-speeds", type=int, default=None)
    ap.add_argument("--only", choices=("coefficients", "transient"), default=None)
    a = ap.parse_args()
    print("(measured on a shared machine; other sessions load it)")
    if a.only != "transient":
        coefficients(a.speeds, a.ross_speeds or (2 if a.quick else 5))
    if a.only != "coefficients":
        fl = floor()
        transient_rate(400 if a.quick else 4000, fl=fl)
        transient_rate(4000 if a.quick else 20000, surrogate=True, fl=fl)
        transient_rate(4000 if a.quick else 20000, surrogate=True, reduced=True, fl=fl)
