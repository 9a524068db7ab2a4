"""rotorjax.uq scale-out: sample axis over 4 host devices (bit-identical), Dask LocalCluster executor."""
import os
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def _shard_check(*args):
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""),
               OPENBLAS_NUM_THREADS="1")
    p = subprocess.run([sys.executable, os.path.join(HERE, "_uq_shard_check.py"), *args], capture_output=True,
                       text=True, env=env, timeout=900)
    assert p.returncode == 0 and "SHARD_OK 4" in p.stdout, p.stdout + p.stderr


def test_sharded_over_four_host_devices_bit_identical():
    _shard_check("closed-form")


@pytest.mark.slow
def test_sharded_rotor_modal_bit_identical():
    _shard_check()


@pytest.mark.slow          # ~70 s on the loaded 2-core machine: cluster start, worker imports, a restart
def test_dask_local_cluster(tmp_path):
    """Two worker processes (one thread each): the same samples and outputs as in-process, bit for bit; a
    worker killed during its first task is replaced and the task retried; the model is serialised once;
    the workers fill the persistent compilation cache; a second run reuses each worker's compiled program."""
    distributed = pytest.importorskip("distributed")
    import jax
    import jax.numpy as jnp
    import rotorjax.uq as uq

    shipped = []

    class Model:                     # the "nominal model": counts how often it is serialised
        def __init__(self, scale):
            self.scale = scale

        def __reduce__(self):
            shipped.append(1)
            return (Model, (self.scale,))

    model = Model(5.0)
    marker = str(tmp_path / "killed-once")

    traces = tmp_path / "traces"

    def fn(p):
        with open(traces, "a") as f:      # one line per trace, with the worker's pid
            f.write(f"{os.getpid()}\n")
        if not os.path.exists(marker):    # runs at trace time on a worker: kill that worker once
            open(marker, "w").close()
            os._exit(1)
        return jnp.sqrt(p["k"] / (model.scale * p["m"]))

    d = {"k": uq.LogNormal(1e6, 0.2), "m": uq.Normal(1.0, 0.05)}
    key = jax.random.key(7)
    cache = tmp_path / "xla"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        res = uq.monte_carlo(fn, d, 1000, key, chunk_size=128, batch_size=32, executor=client,
                             cache_dir=str(cache))
        n_shipped = len(shipped)
        assert os.path.exists(marker)
        # one worker: the same result (the samples do not depend on the worker count)
        client.retire_workers([list(client.scheduler_info()["workers"])[0]])
        res1 = uq.monte_carlo(fn, d, 1000, key, chunk_size=128, batch_size=32, executor=client.get_executor())
    local = uq.monte_carlo(fn, d, 1000, key, chunk_size=128, batch_size=32)
    assert res.n == 1000 and res.n_failed == 0
    np.testing.assert_array_equal(res.outputs, local.outputs)
    np.testing.assert_array_equal(res1.outputs, local.outputs)
    assert n_shipped == 1, n_shipped          # 8 chunks, one serialisation of the model (scatter)
    assert cache.is_dir() and any(cache.iterdir())
    # the second run (same function and distributions) reused each worker's compiled program: no worker
    # traced fn twice
    pids = traces.read_text().split()
    assert len(pids) == len(set(pids)), pids


def test_rotor_pickles_for_worker_processes():
    """Executors ship fn with the nominal model inside: a Rotor must survive (cloud)pickle (the model layer's
    own ``__reduce__``, with no import of rotorjax.uq)."""
    import pickle
    import rotorjax as rj
    steel = rj.Material(E=211e9, rho=7810.0, nu=0.3)
    rot = rj.Rotor([rj.ShaftElement(L=0.25, outer_diameter=0.05, inner_diameter=0.0, material=steel)] * 2,
                   [rj.Disk(node=1, m=5.0, Id=0.02, Ip=0.04)], [rj.Bearing(node=0, kxx=1e6), rj.Bearing(node=2, kxx=1e6)])
    back = pickle.loads(pickle.dumps(rot))
    assert back.topology == rot.topology and back.names == rot.names
    np.testing.assert_array_equal(back.shaft.outer_diameter, rot.shaft.outer_diameter)
    np.testing.assert_array_equal(back.disks.m, rot.disks.m)
