"""Monte Carlo benchmark: a 50-element rotor's Campbell diagram (20 speeds, 8 modes) under uncertain bearing
coefficients and disk masses; rotorjax in-process, with 1 and 2 Dask workers, and ROSS ``ST_Rotor``.

The rotor of ``benchmarks/_common.py`` (1.5 m x 50 mm steel shaft, two disks) on two bearings with nominal
kxx = 1e6, kyy = 8e5 N/m, cxx = cyy = 100 N s/m; uncertain: the four coefficients of each bearing (lognormal
factors, CoV 15 % for stiffness, 25 % for damping) and the two disk masses (normal, CoV 3 %): 10 parameters.
rotorjax evaluates ``rj.campbell(rotor_i, speeds, 8, basis=T)`` per sample with ``T`` the nominal rotor's
``--n-basis``-mode reduced basis with bearing attachment shapes (``rj.modal_basis(rotor, n_basis)``, 30 by
default); the error of the
reduced basis against the full model is reported on a few samples.  ROSS runs ``ST_Rotor.run_campbell``
(a Python loop building and solving one full rotor per sample) on the first few of the same samples.

Run from the repository root::

    OPENBLAS_NUM_THREADS=1 python benchmarks/uq.py --quick        # 512 samples, 3 ROSS samples
    OPENBLAS_NUM_THREADS=1 python benchmarks/uq.py                # 10,000 samples, 24 ROSS samples
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import resource  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for _p in (_ROOT, os.path.dirname(os.path.abspath(__file__))):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import numpy as np  # noqa: E402
import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402

import rotorjax as rj  # noqa: E402
import rotorjax.uq as uq  # noqa: E402
from _common import (COMPILE, SHAFT, build_rotor, disk_nodes, ross_disks, ross_python,  # noqa: E402
                     run_ross_script)

BEARING = dict(kxx=1e6, kyy=8e5, cxx=100.0, cyy=100.0)
N_EL, N_SPEEDS, N_MODES, MAX_SPEED = 50, 20, 8, 1000.0
ROSS_SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "_ross_uq.py")
DISTRIBUTIONS = {"k": uq.LogNormal(jnp.ones((2, 2)), 0.15), "c": uq.LogNormal(jnp.ones((2, 2)), 0.25),
                 "m": uq.Normal(jnp.ones(2), 0.03)}


def rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def model(n_basis=30):
    rotor = build_rotor(N_EL, BEARING)
    speeds = jnp.linspace(0.0, MAX_SPEED, N_SPEEDS)
    T = rj.modal_basis(rotor, n_basis)

    def apply(p):
        r = rotor
        for i in (0, 1):
            r = r.with_bearing(i, kxx=BEARING["kxx"] * p["k"][i, 0], kyy=BEARING["kyy"] * p["k"][i, 1],
                               cxx=BEARING["cxx"] * p["c"][i, 0], cyy=BEARING["cyy"] * p["c"][i, 1])
        return r.with_disks(m=rotor.disks.m * p["m"])

    def fn(p):
        res = rj.campbell(apply(p), speeds, N_MODES, basis=T)
        return {"wd": res.wd, "log_dec": res.log_dec}

    def fn_full(p):
        return rj.campbell(apply(p), speeds, N_MODES).wd

    return rotor, speeds, fn, fn_full


def timed(fn, n, key, **kw):
    with COMPILE:
        t0 = time.perf_counter()
        r = uq.monte_carlo(fn, DISTRIBUTIONS, n, key, **kw)
        t = time.perf_counter() - t0
    return r, t, COMPILE.total


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=10000, help="samples (default 10,000)")
    ap.add_argument("--ross", type=int, default=24, help="ROSS samples (default 24)")
    ap.add_argument("--chunk", type=int, default=512, help="chunk size (default 512)")
    ap.add_argument("--batch", type=int, default=32, help="vmap batch (default 32)")
    ap.add_argument("--n-basis", type=int, default=30, help="undamped modes in the reduced basis (default 30)")
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--dask-rounds", type=int, default=2, help="interleaved 1-/2-worker rounds (default 2)")
    ap.add_argument("--quick", action="store_true", help="512 samples, 3 ROSS samples, chunks of 128")
    a = ap.parse_args(argv)
    if a.quick:
        a.n, a.ross, a.chunk = 512, min(a.ross, 3), 128
    print(f"rotorjax {rj.__version__}, jax {jax.__version__}; OPENBLAS_NUM_THREADS="
          f"{os.environ.get('OPENBLAS_NUM_THREADS')}; {os.cpu_count()} CPUs, load average "
          f"{os.getloadavg()[0]:.1f} (a machine shared with other sessions: timings are indicative)", flush=True)
    rotor, speeds, fn, fn_full = model(a.n_basis)
    key = jax.random.key(0)
    kw = dict(method="lhs", chunk_size=a.chunk, batch_size=a.batch)
    print(f"model: {N_EL} elements, {rotor.n_dof} DOFs, reduced basis {a.n_basis} modes + attachments; {N_SPEEDS} speeds "
          f"0..{MAX_SPEED:g} rad/s, {N_MODES} modes; 10 uncertain parameters; chunks of {a.chunk}, "
          f"vmap batch {a.batch}", flush=True)

    # in-process: a first run compiles (one program: every chunk has one shape); then the timed run
    _, t_first, comp = timed(fn, a.chunk, key, **kw)
    rss = []
    for n in sorted({max(a.chunk, a.n // 4), max(a.chunk, a.n // 2), a.n}):
        r, t, _ = timed(fn, n, key, **kw)
        rss.append((n, rss_mb()))
    rate = a.n / t
    print(f"rotorjax in-process: first call (compile) {t_first:.1f} s (compile events {comp:.1f} s); "
          f"{a.n} samples in {t:.1f} s = {rate:.1f} samples/s = {1e3 / rate:.2f} ms/sample; failed {r.n_failed}",
          flush=True)
    print("peak RSS vs samples: " + ", ".join(f"{n}: {m:.0f} MB" for n, m in rss), flush=True)
    # reduced basis vs full model on a few samples
    few = jax.tree_util.tree_map(lambda x: x[:4], r.samples)
    wd_full = np.stack([np.asarray(fn_full(jax.tree_util.tree_map(lambda x: x[i], few))) for i in range(4)])
    err = np.max(np.abs(np.sort(r.outputs["wd"][:4], -1) - np.sort(wd_full, -1)) / np.sort(wd_full, -1))
    print(f"reduced vs full model, 4 samples: max relative difference of wd {err:.1e}", flush=True)
    print(f"statistics: mode 0 wd at top speed {r.mean(lambda o: o['wd'][:, -1, 0]).value:.3f} rad/s "
          f"(+- {r.mean(lambda o: o['wd'][:, -1, 0]).stderr:.3f}), P(min log dec < 0.1) over modes 0-1 = "
          f"{r.probability(0.1, lambda o: o['log_dec'][:, :, :2].min(axis=(1, 2))).value:.3f}", flush=True)

    rates = {}
    if not a.no_dask:
        from distributed import Client, LocalCluster
        # one cluster of 2 worker processes (one thread each); "1 worker" restricts the tasks to the first
        # (client.get_executor(workers=...)), so both rates come from the same processes, interleaved over
        # rounds (the machine's speed drifts), after a warm-up run that compiles the program on both
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
                Client(cl) as client:
            first = list(client.scheduler_info()["workers"])[0]
            executors = {1: client.get_executor(workers=[first], allow_other_workers=False), 2: client}
            t0 = time.perf_counter()
            uq.monte_carlo(fn, DISTRIBUTIONS, 2 * a.chunk, key, executor=client, **kw)
            uq.monte_carlo(fn, DISTRIBUTIONS, a.chunk, key, executor=executors[1], **kw)
            print(f"dask warm-up (compile on both workers): {time.perf_counter() - t0:.1f} s", flush=True)
            times = {1: [], 2: []}
            for _ in range(a.dask_rounds):
                for w in (1, 2):
                    t0 = time.perf_counter()
                    rd = uq.monte_carlo(fn, DISTRIBUTIONS, a.n, key, executor=executors[w], **kw)
                    times[w].append(time.perf_counter() - t0)
                    same = np.array_equal(rd.outputs["wd"], r.outputs["wd"])
                    print(f"dask {w} worker(s): {a.n} samples in {times[w][-1]:.1f} s = {a.n / times[w][-1]:.1f} "
                          f"samples/s; bit-identical to in-process: {same}", flush=True)
            rates = {w: a.n / min(t) for w, t in times.items()}
        print(f"2 workers / 1 worker (best of {a.dask_rounds} interleaved rounds): {rates[2] / rates[1]:.2f}x "
              f"(target >= 1.7x)", flush=True)

    exe = ross_python()
    if exe is None or a.ross <= 0:
        print("ROSS: not available or skipped")
        return
    s = r.samples
    k = np.asarray(s["k"][:a.ross])
    c = np.asarray(s["c"][:a.ross])
    m = np.asarray(s["m"][:a.ross]) * np.asarray(rotor.disks.m)[None, :]
    samples = dict(kxx=(BEARING["kxx"] * k[:, :, 0]).T.tolist(), kyy=(BEARING["kyy"] * k[:, :, 1]).T.tolist(),
                   cxx=(BEARING["cxx"] * c[:, :, 0]).T.tolist(), cyy=(BEARING["cyy"] * c[:, :, 1]).T.tolist(),
                   m=m.T.tolist())
    cfg = dict(n_elements=N_EL, speeds=np.asarray(speeds).tolist(), n_modes=N_MODES, shaft=SHAFT,
               disks=ross_disks(disk_nodes(N_EL)), samples=samples)
    res, err = run_ross_script(exe, ROSS_SCRIPT, cfg, timeout=3000)
    if res is None:
        print(f"ROSS: {err}")
        return
    ross_rate = 1.0 / res["s_per_sample"]
    print(f"ROSS {res['version']} ST_Rotor.run_campbell: {res['n_samples']} samples in {res['run_s']:.1f} s = "
          f"{res['s_per_sample']:.2f} s/sample (build {res['build_s']:.1f} s)", flush=True)
    print(f"rotorjax in-process / ROSS per sample: {rate / ross_rate:.0f}x (target >= 100x on one core)"
          + (f"; 2 dask workers / ROSS: {rates[2] / ross_rate:.0f}x" if rates else ""), flush=True)


if __name__ == "__main__":
    main()
