"""Run by tests/test_uq_scale.py in a subprocess with 4 host devices: sharded vs one device, bit for bit."""
import os
import sys

os.environ["XLA_FLAGS"] = os.environ.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=4"

import numpy as np  # noqa: E402
import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402

import rotorjax as rj  # noqa: E402
import rotorjax.uq as uq  # noqa: E402

assert len(jax.local_devices()) == 4, jax.local_devices()
steel = rj.Material(E=211e9, rho=7810.0, nu=0.3)
rot = rj.Rotor([rj.ShaftElement(L=0.25, outer_diameter=0.05, inner_diameter=0.0, material=steel)] * 2,
               [rj.Disk(node=1, m=5.0, Id=0.02, Ip=0.04)],
               [rj.Bearing(node=0, kxx=1e6, cxx=50.0), rj.Bearing(node=2, kxx=1e6, cxx=50.0)])


def fn(p):
    r = rot.with_bearing(0, kxx=p["k"][0], kyy=p["k"][0]).with_bearing(1, kxx=p["k"][1], kyy=p["k"][1])
    r = r.with_disks(m=rot.disks.m * p["m"])
    res = rj.modal(r, 300.0, 4)
    return {"wd": res.wd, "ld": res.log_dec}


if sys.argv[1:] == ["closed-form"]:
    def fn(p):                                   # noqa: F811
        w = jnp.sqrt(jnp.sum(p["k"]) / (5.0 * p["m"]))
        return {"wd": w * jnp.arange(1.0, 5.0), "ld": jnp.log(w) * jnp.ones(4)}


d = {"k": uq.LogNormal(jnp.array([1e6, 1.2e6]), 0.15), "m": uq.Normal(1.0, 0.05)}
key = jax.random.key(0)
n = 203                                         # not a multiple of the device count: padded
a = uq.monte_carlo(fn, d, n, key, chunk_size=128, batch_size=16, devices=4)
b = uq.monte_carlo(fn, d, n, key, chunk_size=128, batch_size=16, devices=1)
for k in ("wd", "ld"):
    assert a.outputs[k].shape == (n, 4)
    assert np.array_equal(a.outputs[k], b.outputs[k]), (k, np.max(np.abs(a.outputs[k] - b.outputs[k])))
assert np.array_equal(a.result, b.result) and a.n_failed == 0
print("SHARD_OK", len(jax.local_devices()), float(np.mean(a.outputs["wd"][:, 0])))
sys.exit(0)
