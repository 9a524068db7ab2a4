"""The compiled chunk program of a Monte Carlo run and its evaluation over the local devices (private)."""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from .._results import RESULTS

__all__ = ["evaluate"]


def _with_code(fn, has_result):
    def f(params):
        out = fn(params)
        code = jnp.int32(0)
        if has_result:
            out, code = out
        finite = jnp.bool_(True)
        for x in jax.tree_util.tree_leaves(out):
            finite = finite & jnp.all(jnp.isfinite(jnp.asarray(x)))
        code = jnp.asarray(code, jnp.int32).reshape(())
        # fn's own code first; otherwise nonfinite where an output is NaN or inf
        return out, jnp.where(code != 0, code, jnp.where(finite, jnp.int32(0), jnp.int32(RESULTS.nonfinite)))
    return f


_PROGRAMS = {}


def _program(fn, has_result, batch_size, devices):
    """The jitted chunk program ``(joint, germs) -> (params, outputs, codes)`` (cached per fn)."""
    key = (fn, has_result, batch_size)
    prog = _PROGRAMS.get(key)
    if prog is not None:
        return prog
    f = _with_code(fn, has_result)

    def local(joint, xi):
        params = joint.transform(xi)
        out, code = jax.lax.map(f, params, batch_size=min(batch_size, xi.shape[0]))
        return params, out, code

    prog = (jax.jit(local), None)
    if len(_PROGRAMS) >= 16:            # keep the programs of the last few functions only
        _PROGRAMS.pop(next(iter(_PROGRAMS)))
    _PROGRAMS[key] = prog
    return prog


def _devices(devices):
    if devices is None or devices == "auto":
        return tuple(jax.local_devices())
    if isinstance(devices, (int, np.integer)):
        return tuple(jax.local_devices()[:int(devices)])
    return tuple(devices)


def evaluate(fn, joint, xi, batch_size=64, has_result=False, devices="auto", pad_to=None):
    """Run ``fn`` on the samples of germs ``xi`` (one chunk): ``(params, outputs, codes)`` as numpy arrays.

    The rows are padded (with copies of the first row) to at least ``pad_to`` rows and to a multiple of
    ``batch_size`` times the device count (so every chunk of a run has one shape: one compiled program),
    sharded over ``devices`` (all local devices by default) and cut back afterwards.
    """
    devs = _devices(devices)
    rows = xi.shape[0]
    target = max(rows, pad_to or 0)
    per = min(batch_size, -(-target // len(devs)))
    mult = per * len(devs)
    padded = -(-target // mult) * mult
    if padded > rows:
        xi = jnp.concatenate([xi, jnp.broadcast_to(xi[:1], (padded - rows, xi.shape[1]))], axis=0)
    prog, _ = _program(fn, has_result, per, devs)
    if len(devs) == 1:
        out = prog(joint, xi)
        return jax.tree_util.tree_map(lambda a: np.asarray(a)[:rows], out)
    # the sample axis over a 1-D mesh of the devices (NamedSharding): each device runs the one-device
    # program on its contiguous share, dispatched asynchronously so the devices work at once, and the
    # shares are assembled into arrays sharded like the input.  (One SPMD program, jit of shard_map,
    # deadlocked on forced host devices in jax 0.10.2 on a loaded 2-core machine, most likely jaxlib 0.10's
    # LAPACK kernels waiting on the shared intra-op pool, see rotorjax._config; the per-device
    # dispatch did not.)
    from jax.sharding import Mesh, NamedSharding, PartitionSpec as P
    mesh = Mesh(np.asarray(devs), ("samples",))
    spec = NamedSharding(mesh, P("samples"))
    xs = jax.device_put(xi, spec)
    shards = sorted(xs.addressable_shards, key=lambda sh: sh.index[0].start or 0)
    outs = [prog(jax.device_put(joint, sh.device), sh.data) for sh in shards]
    flat = [jax.tree_util.tree_flatten(o) for o in outs]
    leaves = [jax.make_array_from_single_device_arrays((padded,) + l0.shape[1:], spec, [f[0][j] for f in flat])
              for j, l0 in enumerate(flat[0][0])]
    out = jax.tree_util.tree_unflatten(flat[0][1], leaves)
    return jax.tree_util.tree_map(lambda a: np.asarray(a)[:rows], out)
