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
