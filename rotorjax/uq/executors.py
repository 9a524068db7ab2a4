"""Chunks of a Monte Carlo run as tasks of a ``concurrent.futures.Executor`` (Dask for clusters).

Any executor works (``ThreadPoolExecutor``; ``ProcessPoolExecutor`` when ``fn`` pickles; Dask's
``client.get_executor()`` or a ``dask.distributed.Client`` itself).  With Dask the function and the
distributions (the nominal model they close over) are scattered to every worker once
(pickled once, ``client.scatter(..., broadcast=True)``); each task then carries only its chunk of germs (``chunk_size x
d`` numbers) and returns its outputs.  Dask reschedules the task of a worker that dies, so a run completes
with every chunk.  Workers compile the chunk program once per process and share a persistent XLA
compilation cache on disk (``ROTORJAX_CACHE_DIR`` or the driver's ``jax_compilation_cache_dir``), so
only the first worker on a machine pays the compile time; a worker that ran a payload with the same pickled
bytes before (a second run of the same function) reuses its compiled program.

Install the cluster engine with ``pip install rotorjax[dask]``; see ``docs/uq.md`` for Slurm
(``dask-jobqueue``) and multi-GPU nodes.
"""
from __future__ import annotations

import concurrent.futures as cf
import hashlib
import os

import numpy as np

from ._batch import evaluate

__all__ = ["run_chunks", "dask_client_of", "enable_compilation_cache"]


def dask_client_of(executor):
    """``(client, executor)``: the Dask client behind ``executor`` (None for other executors)."""
    try:
        import distributed
        from distributed.cfexecutor import ClientExecutor
    except ImportError:
        return None, executor
    if isinstance(executor, distributed.Client):
        return executor, executor.get_executor()
    if isinstance(executor, ClientExecutor):
        return executor._client, executor
    return None, executor


def enable_compilation_cache(path):
    """Point JAX's persistent compilation cache at ``path`` (a worker's own folder, e.g. the one ``import
    rotorjax`` chose, is replaced: the run's ``cache_dir`` is what all its workers share)."""
    import jax
    current = jax.config.jax_compilation_cache_dir
    if not path or current == path:
        return
    os.makedirs(path, exist_ok=True)
    jax.config.update("jax_compilation_cache_dir", path)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    if current:
        # JAX opened the previous folder on its first compilation: start the cache again on the new one
        from jax.experimental.compilation_cache import compilation_cache
        compilation_cache.reset_cache()


class _Payload:
    """What every task needs besides its chunk: shipped once per worker."""

    def __init__(self, fn, joint, batch_size, has_result, devices, pad_to, cache_dir):
        self.fn, self.joint, self.batch_size, self.has_result = fn, joint, batch_size, has_result
        self.devices, self.pad_to, self.cache_dir = devices, pad_to, cache_dir


#: the payloads a worker has run, by digest of their pickled bytes (the last few): a later run with the same
#: function and distributions gets back the same objects, so the chunk program compiled for the first run
#: (cached per function object) is reused instead of traced and compiled again (8 s on the benchmark model)
_KEPT: dict = {}


def _task(payload, xi):
    """One chunk on a worker: ``(params, outputs, codes)`` as numpy arrays."""
    enable_compilation_cache(payload.cache_dir)
    import jax.numpy as jnp
    return evaluate(payload.fn, payload.joint, jnp.asarray(xi), payload.batch_size, payload.has_result,
                    payload.devices, pad_to=payload.pad_to)


def _task_pickled(blob, digest, xi):
    """:func:`_task` of a payload shipped as pickled bytes (Dask): unpickled once per worker and digest."""
    payload = _KEPT.get(digest)
    if payload is None:
        import cloudpickle
        payload = cloudpickle.loads(blob)
        if len(_KEPT) >= 4:
            _KEPT.pop(next(iter(_KEPT)))
        _KEPT[digest] = payload
    return _task(payload, xi)


def _cache_dir():
    import jax
    return jax.config.jax_compilation_cache_dir or os.environ.get("ROTORJAX_CACHE_DIR") or None


def run_chunks(executor, fn, joint, chunks, batch_size=64, has_result=False, devices="auto", pad_to=None,
               on_done=None, cache_dir=None):
    """Evaluate the chunks of germs ``chunks`` as tasks of ``executor``; results in chunk order.

    Parameters
    ----------
    executor : concurrent.futures.Executor or dask.distributed.Client
    fn, joint, batch_size, has_result
        As for :func:`rotorjax.uq.monte_carlo`.
    devices : 'auto' or int
        Devices of each worker to shard its chunk over (explicit Device objects do not travel: 'auto').
    on_done : callable, optional
        Called with the number of rows of each finished chunk (progress).
    cache_dir : str, optional
        Persistent compilation cache of the workers (default the driver's, or ``ROTORJAX_CACHE_DIR``).
    """
    if not isinstance(devices, (str, int, np.integer)):
        devices = "auto"
    client, ex = dask_client_of(executor)
    if not hasattr(ex, "submit"):
        raise ValueError(f"executor: expected a concurrent.futures.Executor or a dask Client, "
                         f"got {type(executor).__name__}")
    payload = _Payload(fn, joint, batch_size, has_result, devices, pad_to, cache_dir or _cache_dir())
    if client is not None:
        # pickled once here: the bytes are scattered to every worker, and their digest lets a worker that
        # ran the same payload before keep its objects (and so its compiled program)
        import cloudpickle
        blob = cloudpickle.dumps(payload)
        digest = hashlib.sha256(blob).hexdigest()
        [blob] = client.scatter([blob], broadcast=True, hash=False)
        futures = {ex.submit(_task_pickled, blob, digest, np.asarray(xi)): i for i, xi in enumerate(chunks)}
    else:
        futures = {ex.submit(_task, payload, np.asarray(xi)): i for i, xi in enumerate(chunks)}
    parts = [None] * len(chunks)
    for f in cf.as_completed(futures):
        i = futures[f]
        parts[i] = f.result()
        if on_done is not None:
            on_done(int(np.asarray(chunks[i]).shape[0]))
    return parts
