"""Transient benchmark: rotorjax Newmark/RK4 (full and reduced) vs scipy solve_ivp vs ROSS; vmapped bifurcation sweep.

The rotor: a 1.5 m x 50 mm steel shaft (E = 211 GPa, rho = 7810 kg/m^3, nu = 0.3)
in 40 Timoshenko elements, two disks from geometry (width 0.07 m, outer
diameters 0.28 / 0.35 m, bore 0.05 m) at the nodes nearest 0.5 m and 1.0 m, and
two squeeze-film dampers at the shaft ends (short-bearing pi-film, R = 50 mm,
L = 25 mm, c = 0.25 mm, mu = 0.01 Pa s, centring spring 5e6 N/m). Unbalances
2e-3 kg m at both disks (phases 0, pi/2), speed 400 rad/s, no gravity, 0.5 s
from rest.

Contenders (all on the same equations):

(a) rotorjax full model (164 DOFs), average-acceleration Newmark, dt = 2e-5 s,
    Newton on the SFD port forces every step;
(b) rotorjax reduced model (``transient_basis``: 20 modes + 4 SFD attachment
    shapes = 24 coordinates), same integrator and step; also RK4;
(c) scipy ``solve_ivp`` on the same right-hand side (numpy: M^-1 from the
    assembled matrices, the same pi-film quadrature): Radau (stiff) on the full
    model, DOP853 on the reduced one; tight tolerances, used as the accuracy
    reference;
(d) ROSS 3.1 ``run_time_response(method='newmark', newmark_type='robust')`` with
    the film forces from ``add_to_RHS`` (``benchmarks/_ross_transient.py``, run by
    ``$ROSS_PYTHON`` or ``/tmp/rossvenv/bin/python``); ROSS's default "simple"
    Newmark lags ``add_to_RHS`` by one step and diverges on this problem;
(e) a bifurcation diagram over ``--sweep`` speeds (reduced model, once-per-revolution
    sampling): one ``vmap`` against the same runs one after another.

Compile time (JAX trace + lowering + XLA compile, from ``jax.monitoring``) is
reported apart from the steady run time (best of ``--repeats`` calls).

Run from the repository root::

    OPENBLAS_NUM_THREADS=1 python benchmarks/transient.py            # everything (several minutes)
    OPENBLAS_NUM_THREADS=1 python benchmarks/transient.py --quick    # 0.1 s run, 20-speed sweep, no ROSS
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

_HERE = os.path.dirname(os.path.abspath(__file__))
_ROOT = os.path.dirname(_HERE)
for p in (_ROOT, _HERE):
    if p not in sys.path:
        sys.path.insert(0, p)

import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.integrate  # noqa: E402
import jax  # noqa: E402
import jax.monitoring  # noqa: E402
import jax.numpy as jnp  # noqa: E402

import rotorjax as rj  # noqa: E402
from rotorjax import RK4, Forcing, Newmark, SaveAt  # noqa: E402
from rotorjax.analysis.time import port_matrix  # noqa: E402
from rotorjax.analysis.time.transient import Unbalance, transient, transient_basis  # noqa: E402
from rotorjax.forces import SqueezeFilmDamper  # noqa: E402
from rotorjax.signal import bifurcation  # noqa: E402
from _ross_transient import sfd_force_np  # noqa: E402
from _common import COMPILE, SHAFT, build_rotor, disk_nodes, ross_disks, ross_python, run_ross_script, wall  # noqa: E402

SFD = dict(radius=0.05, length=0.025, clearance=2.5e-4, viscosity=0.01, centring_stiffness=5e6)
ROSS_SCRIPT = os.path.join(_HERE, "_ross_transient.py")


def build(n_el=40):
    """The benchmark rotor without linear bearings, and a squeeze-film damper at each end."""
    rotor, dn = build_rotor(n_el), disk_nodes(n_el)
    sfds = [SqueezeFilmDamper(n, **SFD) for n in (0, n_el)]
    return rotor, sfds, dn


def scipy_rhs(rotor, sfds, unb, W, basis=None):
    """The same equations in numpy: q'' = M^-1 (f_u(t) - K q - (C + W G) q' + U F_sfd(U^T q, U^T q'))."""
    s = rj.assemble(rotor, W)
    M, D, K = np.asarray(s.M), np.asarray(s.C) + W * np.asarray(s.G), np.asarray(s.K)
    U = port_matrix(rotor, sfds)
    Bu = np.zeros((rotor.n_dof, 2 * len(unb)))
    for i, u in enumerate(unb):
        Bu[rotor.dof_index(u.node, "x"), 2 * i], Bu[rotor.dof_index(u.node, "y"), 2 * i + 1] = 1.0, 1.0
    T = np.eye(rotor.n_dof) if basis is None else np.asarray(basis)
    Mg, Dg, Kg, Ug, Bg = T.T @ M @ T, T.T @ D @ T, T.T @ K @ T, T.T @ U, T.T @ Bu
    Mi = np.linalg.inv(Mg)
    MiK, MiD, MiU, MiB = Mi @ Kg, Mi @ Dg, Mi @ Ug, Mi @ Bg
    ks = SFD["centring_stiffness"]
    geo = (SFD["radius"], SFD["length"], SFD["clearance"], SFD["viscosity"])
    me = np.array([float(u.me) for u in unb])
    ph = np.array([float(u.phase) for u in unb])
    m = Mg.shape[0]
    count = [0]

    def rhs(t, y):
        count[0] += 1
        z, v = y[:m], y[m:]
        a = W * t + ph
        fu = np.stack([me * W**2 * np.cos(a), me * W**2 * np.sin(a)], 1).reshape(-1)
        dp, vp = Ug.T @ z, Ug.T @ v
        F = np.concatenate([sfd_force_np(dp[2 * e:2 * e + 2], vp[2 * e:2 * e + 2], *geo) - ks * dp[2 * e:2 * e + 2]
                            for e in range(len(sfds))])
        return np.concatenate([v, MiB @ fu - MiK @ z - MiD @ v + MiU @ F])

    def jac(t, y):
        # linear part exact; SFD part by central differences on the 4 port coordinates
        z, v = y[:m], y[m:]
        dp, vp = Ug.T @ z, Ug.T @ v
        J = np.zeros((2 * m, 2 * m))
        J[:m, m:] = np.eye(m)
        J[m:, :m], J[m:, m:] = -MiK, -MiD
        for e in range(len(sfds)):
            sl = slice(2 * e, 2 * e + 2)
            for j in range(2):
                for which, base in ((0, dp), (1, vp)):
                    h = 1e-9 if which == 0 else 1e-6
                    bp, bm = base.copy(), base.copy()
                    bp[2 * e + j] += h
                    bm[2 * e + j] -= h
                    args_p = (bp[sl], vp[sl]) if which == 0 else (dp[sl], bp[sl])
                    args_m = (bm[sl], vp[sl]) if which == 0 else (dp[sl], bm[sl])
                    dF = (sfd_force_np(*args_p, *geo) - sfd_force_np(*args_m, *geo)) / (2 * h)
                    if which == 0:
                        dF = dF - ks * np.eye(2)[:, j]
                    col = Ug[:, 2 * e + j]
                    J[m:, (0 if which == 0 else m):(m if which == 0 else 2 * m)] += np.outer(MiU[:, sl] @ dF, col)
        return J

    return rhs, jac, m, count, T


def run_scipy(rotor, sfds, unb, W, t_out, method, basis=None, rtol=1e-9, atol=1e-13):
    rhs, jac, m, count, T = scipy_rhs(rotor, sfds, unb, W, basis)
    t0 = time.perf_counter()
    sol = scipy.integrate.solve_ivp(rhs, (t_out[0], t_out[-1]), np.zeros(2 * m), method=method, t_eval=t_out,
                                    rtol=rtol, atol=atol, jac=jac if method in ("Radau", "BDF") else None)
    dt_wall = time.perf_counter() - t0
    return dict(wall=dt_wall, nfev=sol.nfev, nsteps=len(sol.t) and sol.nfev, status=sol.status,
                q=(T @ sol.y[:m]).T, ok=sol.success)


def run_ross(exe, dn, W, dt, t_end, unb, every, timeout=3000):
    cfg = dict(n_elements=40, shaft=SHAFT, speed=W, dt=dt, t_end=t_end, every=every, probes=[0, dn[0], dn[1], 40],
               disks=ross_disks(dn),
               sfd=dict(SFD, nodes=[0, 40]), unbalance=[[u.node, float(u.me), float(u.phase)] for u in unb],
               tol=1e-3, newmark_type="robust")
    # ROSS's default "simple" Newmark evaluates add_to_RHS once per step at the previous state; with the film
    # forces that lagged scheme drifts (6 % on the peak SFD displacement at 0.1 s) and blows up (x > 20 m) before
    # 0.25 s, at dt = 2e-5 and 1e-5 alike. "robust" re-evaluates it inside the Newton loop. tol: ROSS's Newton
    # tolerance is an absolute residual norm [N].
    return run_ross_script(exe, ROSS_SCRIPT, cfg, timeout)


def rel_err(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--t-end", type=float, default=0.5)
    ap.add_argument("--dt", type=float, default=2e-5)
    ap.add_argument("--speed", type=float, default=400.0)
    ap.add_argument("--every", type=int, default=25, help="store every k-th step (default 25)")
    ap.add_argument("--n-basis", type=int, default=20)
    ap.add_argument("--sweep", type=int, default=100, help="speeds in the bifurcation sweep (default 100)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-ross", action="store_true")
    ap.add_argument("--no-scipy-full", action="store_true", help="skip scipy Radau on the full model (slowest part)")
    ap.add_argument("--scipy-window", type=float, default=0.005,
                    help="simulated time [s] for scipy Radau on the full model (default 0.005; its time is "
                         "extrapolated to the whole run)")
    ap.add_argument("--linear-sweep", action="store_true",
                    help="also time the sweep with the SFDs replaced by their centring springs (linear model)")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    if args.quick:
        args.t_end, args.sweep, args.no_ross, args.repeats = 0.1, 20, True, 2
    print(f"rotorjax {rj.__version__}, jax {jax.__version__} ({jax.default_backend()}), numpy {np.__version__}, "
          f"scipy {scipy.__version__}; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}", flush=True)
    rotor, sfds, dn = build(40)
    W, dt = args.speed, args.dt
    unb = [Unbalance(dn[0], 2e-3, 0.0), Unbalance(dn[1], 2e-3, np.pi / 2)]
    n_out = int(round(args.t_end / (dt * args.every))) + 1
    t_out = np.linspace(0.0, args.t_end, n_out)
    steps = (n_out - 1) * args.every
    probes = [(0, "x"), (0, "y"), (dn[0], "x"), (dn[0], "y"), (dn[1], "x"), (dn[1], "y"), (40, "x"), (40, "y")]
    T = transient_basis(rotor, args.n_basis, elements=sfds)
    print(f"rotor: {rotor.n_dof} DOFs; reduced: {T.shape[1]} coordinates; {steps} steps of {dt:g} s; "
          f"{n_out} stored outputs", flush=True)
    rows, res = [], {}
    for name, kw in (("rotorjax full, Newmark", dict(solver=Newmark(substeps=args.every))),
                     ("rotorjax reduced, Newmark", dict(solver=Newmark(substeps=args.every), basis=T)),
                     ("rotorjax reduced, RK4", dict(solver=RK4(substeps=args.every), basis=T))):
        run = lambda: transient(rotor, t_out, speed=W, elements=sfds, # noqa
                                **kw, forcing=Forcing(unbalances=unb), saveat=SaveAt(probes=probes))
        with COMPILE:
            r, first = wall(run)
        comp = COMPILE.total
        best = min(wall(run)[1] for _ in range(args.repeats))
        res[name] = r
        rows.append(dict(name=name, n=(T.shape[1] if "basis" in kw else rotor.n_dof), wall=best, compile=comp,
                         steps_s=steps / best, status=r.status_name))
        print(f"  {name:28s} {best:8.3f} s  ({steps / best:,.0f} steps/s), compile {comp:.2f} s, {r.status_name}",
              flush=True)
    q_full = np.asarray(res["rotorjax full, Newmark"].q)
    # accuracy reference: the full model at a quarter of the step (Newmark is 2nd order: error / 16)
    fine = transient(rotor, t_out, speed=W, elements=sfds, forcing=Forcing(unbalances=unb),
                     solver=Newmark(substeps=4 * args.every), saveat=SaveAt(probes=probes))
    ref = np.asarray(fine.q)
    scr = run_scipy(rotor, sfds, unb, W, t_out, "DOP853", basis=T, rtol=1e-10, atol=1e-14)
    qsr = scr["q"][:, [rotor.dof_index(n, d) for n, d in probes]]
    rows.append(dict(name="scipy DOP853, reduced", n=T.shape[1], wall=scr["wall"], compile=0.0,
                     steps_s=steps / scr["wall"], status="ok" if scr["ok"] else "failed", nfev=scr["nfev"],
                     err=rel_err(qsr, ref)))
    print(f"  scipy DOP853 reduced        {scr['wall']:8.3f} s  nfev {scr['nfev']}", flush=True)
    for r in rows:
        if r["name"] in res:
            r["err"] = rel_err(np.asarray(res[r["name"]].q), ref)
    red_vs_scipy = rel_err(np.asarray(res["rotorjax reduced, Newmark"].q), qsr)
    win = None
    if not args.no_scipy_full and args.scipy_window > 0:
        # Radau (stiff) on the full model over a short window only: the undamped high shaft modes excited at the
        # start force steps of ~1e-7 s, ~25 s of wall time per simulated 5 ms on this machine
        nw = int(round(args.scipy_window / (dt * args.every))) + 1
        sc = run_scipy(rotor, sfds, unb, W, t_out[:nw], "Radau", rtol=1e-8, atol=1e-12)
        qs = sc["q"][:, [rotor.dof_index(n, d) for n, d in probes]]
        est = sc["wall"] * args.t_end / args.scipy_window
        win = dict(t=args.scipy_window, wall=sc["wall"], est=est, nfev=sc["nfev"],
                   err=rel_err(q_full[:nw], qs), err_fine=rel_err(ref[:nw], qs))
        rows.append(dict(name=f"scipy Radau, full (est. from {args.scipy_window:g} s)", n=rotor.n_dof, wall=est,
                         compile=0.0, steps_s=steps / est, status="ok" if sc["ok"] else "failed", nfev=sc["nfev"],
                         err=float("nan")))
        print(f"  scipy Radau full, {args.scipy_window:g} s window: {sc['wall']:.1f} s", flush=True)
    ross = None
    if not args.no_ross and ross_python():
        ross, err = run_ross(ross_python(), dn, W, dt, args.t_end, unb, args.every)
        if ross is None:
            print("ROSS:", err)
        else:
            qr = np.stack([np.asarray(ross["probes"][str(n)][0 if d == "x" else 1]) for n, d in probes], 1)
            m_ = min(qr.shape[0], ref.shape[0])
            rows.append(dict(name=f"ROSS {ross['version']} Newmark robust", n=ross["ndof"], wall=ross["wall_s"], compile=0.0,
                             steps_s=ross["steps_per_s"], status="ok", err=rel_err(qr[:m_], ref[:m_])))
            print(f"  ROSS                        {ross['wall_s']:8.3f} s  ({ross['steps_per_s']:,.0f} steps/s)",
                  flush=True)
    # bifurcation sweep: vmap vs sequential
    speeds = np.linspace(200.0, 800.0, args.sweep)
    kw = dict(n_rev=60, n_keep=20, steps_per_rev=64, elements=sfds, forcing=Forcing(unbalances=unb), basis=T)
    pr = [(dn[1], "x"), (dn[1], "y")]
    with COMPILE:
        _, first = wall(lambda: bifurcation(rotor, speeds, pr, **kw)["samples"])
    comp_v = COMPILE.total
    t_v = min(wall(lambda: bifurcation(rotor, speeds, pr, **kw)["samples"])[1] for _ in range(args.repeats))

    def sequential():
        out = []
        for w in speeds:
            k = np.arange(61, dtype=float)
            r = transient(rotor, 2 * np.pi * k / w, speed=float(w), elements=sfds, basis=T,
                          check_dt=False, forcing=Forcing(unbalances=unb), solver=Newmark(substeps=64),
                          saveat=SaveAt(probes=pr))
            out.append(r.q[-20:])
        return jnp.stack(out)
    with COMPILE:
        seq0, _ = wall(sequential)
    comp_s = COMPILE.total
    t_s = min(wall(sequential)[1] for _ in range(max(1, args.repeats - 1)))
    vm = np.asarray(bifurcation(rotor, speeds, pr, **kw)["samples"])
    sweep_err = rel_err(vm, np.asarray(seq0))
    sw = dict(n=args.sweep, t_v=t_v, comp_v=comp_v, t_s=t_s, comp_s=comp_s, err=sweep_err, steps=args.sweep * 60 * 64)
    if args.linear_sweep:
        # the same sweep with the SFDs replaced by linear centring springs: no Newton, no film quadrature
        from rotorjax.analysis.time import with_bearings
        lin = with_bearings(rotor, [rj.Bearing(n, kxx=SFD["centring_stiffness"], cxx=400.0) for n in (0, 40)])
        Tl = np.asarray(rj.modal_basis(lin, args.n_basis))
        kwl = dict(kw, elements=(), basis=Tl)
        fl = lambda: bifurcation(lin, speeds, pr, **kwl)["samples"]        # noqa: E731
        with COMPILE:
            wall(fl)
        tlv = min(wall(fl)[1] for _ in range(args.repeats))

        def seq_lin():
            return jnp.stack([transient(lin, 2 * np.pi * np.arange(61.0) / w, speed=float(w), basis=Tl,
                                        check_dt=False, forcing=Forcing(unbalances=unb), solver=Newmark(substeps=64),
                                        saveat=SaveAt(probes=pr)).q[-20:] for w in speeds])
        wall(seq_lin)
        tls = min(wall(seq_lin)[1] for _ in range(max(1, args.repeats - 1)))
        sw["linear"] = (tlv, tls)
    table(rows, steps, args, sw, win, red_vs_scipy)
    return rows


def table(rows, steps, args, sw, win=None, red_vs_scipy=None):
    print(f"\nTransient benchmark: 40-element rotor, 2 SFDs, {args.t_end:g} s at dt = {args.dt:g} s ({steps} steps), "
          f"outputs every {args.every} steps")
    print(f"{'contender':32s} {'coords':>6s} {'run [s]':>9s} {'steps/s':>11s} {'compile [s]':>11s} "
          f"{'max rel. diff':>13s}  status")
    for r in rows:
        extra = f" (nfev {r['nfev']})" if "nfev" in r else ""
        print(f"{r['name']:32s} {r['n']:6d} {r['wall']:9.3f} {r['steps_s']:11,.0f} {r['compile']:11.2f} "
              f"{r.get('err', float('nan')):13.2e}  {r['status']}{extra}")
    by = {r["name"]: r for r in rows}
    ross = [r for r in rows if r["name"].startswith("ROSS")]
    if ross:
        rr = ross[0]["steps_s"]
        print(f"ratios: reduced Newmark / ROSS = {by['rotorjax reduced, Newmark']['steps_s'] / rr:.1f}x "
              f"(target >= 50), full Newmark / ROSS = {by['rotorjax full, Newmark']['steps_s'] / rr:.1f}x")
    print("  max rel. diff: largest probe difference over the run / largest probe amplitude, against rotorjax full "
          f"Newmark at dt/4; scipy 'steps/s' = the {steps} rotorjax steps / scipy wall time")
    if red_vs_scipy is not None:
        print(f"  rotorjax reduced Newmark vs scipy DOP853 on the same reduced equations: {red_vs_scipy:.2e}")
    if win:
        print(f"  scipy Radau on the full model over the first {win['t']:g} s: {win['wall']:.1f} s wall "
              f"(nfev {win['nfev']}), so ~{win['est']:.0f} s for the run; rotorjax full vs Radau there "
              f"{win['err']:.2e} (dt/4: {win['err_fine']:.2e})")
    print(f"\nBifurcation sweep: {sw['n']} speeds x 60 revolutions x 64 steps ({sw['steps']:,} steps), reduced model")
    print(f"  vmap      : {sw['t_v']:.3f} s  ({sw['steps'] / sw['t_v']:,.0f} steps/s), compile {sw['comp_v']:.2f} s")
    print(f"  sequential: {sw['t_s']:.3f} s  ({sw['steps'] / sw['t_s']:,.0f} steps/s), compile {sw['comp_s']:.2f} s")
    print(f"  speed-up vmap / sequential = {sw['t_s'] / sw['t_v']:.1f}x (target >= 5); max rel. diff {sw['err']:.1e}")
    if "linear" in sw:
        tlv, tls = sw["linear"]
        print(f"  same sweep, SFDs replaced by linear springs: vmap {tlv:.3f} s, sequential {tls:.3f} s, "
              f"speed-up {tls / tlv:.1f}x")


if __name__ == "__main__":
    main()
