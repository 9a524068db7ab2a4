"""Batched Monte Carlo: one compiled program over chunks of samples.

``monte_carlo(fn, distributions, n, key)`` draws ``n`` samples of the parameters, splits them into
chunks of ``chunk_size`` (the last one padded), and runs each chunk through one jitted program that
maps ``jax.vmap(fn)`` over batches of ``batch_size`` samples with ``lax.map`` (memory bounded by one
batch).  The chunk's sample axis is laid out over the local devices (a 1-D mesh, ``NamedSharding``; each
device runs the one-device program on its share, see :mod:`rotorjax.uq._batch`), and chunks can be handed to any ``concurrent.futures.Executor`` (Dask:
``client.get_executor()``; see :mod:`rotorjax.uq.executors`).

The samples depend only on ``key``, ``method`` and ``chunk_size`` (plain Monte Carlo draws chunk ``c``
from ``jax.random.fold_in(key, c)``), never on the number of devices or workers, so a run is
reproducible bit for bit across machines of one kind.

Each sample gets a result code (:data:`rotorjax.RESULTS`): the code ``fn`` returns (``has_result=True``)
or ``nonfinite`` when an output is NaN or infinite.  Statistics exclude failed samples and report how
many were excluded.
"""
from __future__ import annotations


import numpy as np
import jax

from .._pytree import pytree_dataclass
from ..progress import as_progress
from .._results import RESULTS, HasResult
from . import statistics as _stats
from .distributions import as_joint
from ._batch import evaluate
from .executors import run_chunks
from .sampling import METHODS, check_n, germ_samples

__all__ = ["MonteCarloResult", "monte_carlo", "evaluate", "chunk_germs"]


@pytree_dataclass(static=("method", "chunk_size"))
class MonteCarloResult(HasResult):
    """Samples, outputs and per-sample result codes of :func:`monte_carlo`.

    Attributes
    ----------
    samples : pytree
        The parameters, each leaf with a leading axis ``n``.
    germs : (n, d) array
        The independent germs the samples were mapped from (for polynomial chaos).
    outputs : pytree
        What ``fn`` returned, stacked along a leading axis ``n``.
    result : (n,) int32
        Result code per sample (0 successful).
    """

    samples: object
    germs: object
    outputs: object
    result: object
    method: str = "mc"
    chunk_size: int = 0

    @property
    def n(self):
        return int(np.asarray(self.result).shape[0])

    @property
    def valid(self):
        """(n,) bool: samples whose result code is successful."""
        return np.asarray(self.result) == RESULTS.successful

    @property
    def n_failed(self):
        return int(np.sum(~self.valid))

    def _values(self, output):
        if output is None:
            v = self.outputs
        elif callable(output):
            v = output(self.outputs)
        else:
            v = self.outputs[output]
        if not hasattr(v, "shape"):
            raise ValueError("MonteCarloResult: the outputs are a pytree; name one with output=KEY or a callable")
        return v

    def mean(self, output=None):
        """:func:`rotorjax.uq.mean` of one output (``output``: a key of the outputs or a callable)."""
        return _stats.mean(self._values(output), self.result)

    def std(self, output=None):
        return _stats.std(self._values(output), self.result)

    def percentile(self, q, output=None):
        return _stats.percentile(self._values(output), q, self.result)

    def probability(self, threshold, output=None, below=True):
        """P(output < threshold) (``below``) or P(output > threshold), with its standard error."""
        return _stats.probability(self._values(output), threshold, self.result, below=below)


def chunk_germs(joint, n, key, method, chunk_size):
    """The germs of every chunk: a list of ``(rows, d)`` arrays (plain MC: ``fold_in(key, c)`` per chunk)."""
    n_chunks = -(-n // chunk_size)
    if method == "mc":
        out = []
        for c in range(n_chunks):
            rows = min(chunk_size, n - c * chunk_size)
            xi = germ_samples(joint, chunk_size, jax.random.fold_in(key, c), "mc")
            out.append(xi[:rows])
        return out
    xi = germ_samples(joint, n, key, method)
    return [xi[c * chunk_size:(c + 1) * chunk_size] for c in range(n_chunks)]


def monte_carlo(fn, distributions, n, key, *, method="mc", batch_size=64, chunk_size=1024, has_result=False,
                devices="auto", executor=None, cache_dir=None, progress=False):
    """Monte Carlo propagation of parameter uncertainty through ``fn``.

    Parameters
    ----------
    fn : callable
        ``fn(params) -> outputs`` for one sample; ``params`` has the structure of ``distributions``.
        Any traceable rotorjax program, e.g. ``lambda p: rj.campbell(rotor.with_bearing(0, kxx=p["k"]),
        speeds, 8).wd``.  With ``has_result=True`` it returns ``(outputs, code)`` with a
        :data:`rotorjax.RESULTS` code.
    distributions : pytree of Distribution, or Joint
    n : int
        Number of samples.
    key : jax.random key
    method : {'mc', 'lhs', 'sobol'}
        Sampling design (:func:`rotorjax.uq.unit_samples`).
    batch_size : int
        Samples evaluated at once by ``vmap`` (per device); bounds the memory of one step.
    chunk_size : int
        Samples per chunk: per call of the compiled program, per task of an executor, per key of plain
        Monte Carlo (``fold_in(key, chunk)``).  Results depend on it (for ``method='mc'``), not on the
        device or worker count.
    has_result : bool
        ``fn`` returns ``(outputs, code)``.
    devices : 'auto', int or sequence of Device
        Devices to shard the sample axis over (default all local devices).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Run chunks as tasks on it (see :func:`rotorjax.uq.executors.run_chunks`); ``fn`` and the
        distributions are shipped once (scattered, for Dask).
    cache_dir : str, optional
        Persistent compilation cache of the executor's workers (default: this process's
        ``jax_compilation_cache_dir``, else ``$ROTORJAX_CACHE_DIR``).
    progress : bool, str or rotorjax.progress meter
        Progress over samples (:func:`rotorjax.progress.as_progress`: ``True``/``'text'`` a text bar,
        ``'tqdm'`` a tqdm bar, or a meter); silent by default.

    Returns
    -------
    MonteCarloResult
    """
    n = check_n(n)
    chunk_size = check_n(chunk_size, "chunk_size")
    check_n(batch_size, "batch_size")
    if method not in METHODS:
        raise ValueError(f"method: expected one of {METHODS}, got {method!r}")
    if not callable(fn):
        raise ValueError(f"fn: expected a callable fn(params) -> outputs, got {type(fn).__name__}")
    joint = as_joint(distributions)
    chunks = chunk_germs(joint, n, key, method, chunk_size)
    done = [0]
    with as_progress(progress).start(n, "monte carlo") as bar:
        def advance(rows):
            done[0] += int(rows)
            bar.set(done[0])

        if executor is None:
            parts = []
            for xi in chunks:
                parts.append(evaluate(fn, joint, xi, batch_size, has_result, devices, pad_to=min(n, chunk_size)))
                advance(xi.shape[0])
        else:
            parts = run_chunks(executor, fn, joint, chunks, batch_size=batch_size, has_result=has_result,
                               devices=devices, pad_to=min(n, chunk_size), on_done=advance,
                               cache_dir=cache_dir)
    cat = lambda *a: np.concatenate(a, axis=0)   # noqa: E731
    params = jax.tree_util.tree_map(cat, *[p[0] for p in parts])
    outputs = jax.tree_util.tree_map(cat, *[p[1] for p in parts])
    codes = np.concatenate([p[2] for p in parts])
    germs = np.concatenate([np.asarray(c) for c in chunks], axis=0)
    return MonteCarloResult(samples=params, germs=germs, outputs=outputs, result=codes, method=method,
                            chunk_size=chunk_size)
