"""Statistics of Monte Carlo outputs with their Monte Carlo standard errors.

Every estimator takes the per-sample result codes and uses only the successful samples; it reports how
many were excluded, and refuses (``ValueError``) when none is left or a successful sample is not finite
(a statistic never includes a NaN silently).

Standard errors: the mean ``s / sqrt(n)``; the standard deviation by the delta method,
``sqrt((m4 - s^4) / n) / (2 s)`` (Rao 1973, sec. 6a.2); a probability ``sqrt(p (1 - p) / n)`` (binomial);
a percentile distribution-free from the order statistics ``n q -+ sqrt(n q (1 - q))`` bracketing it
(Conover 1999, sec. 3.2: half the width of the 68 % confidence interval).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["Estimate", "mean", "std", "percentile", "probability", "valid_values", "summary_table"]


class Estimate(NamedTuple):
    """A Monte Carlo estimate: ``value`` and ``stderr`` (arrays of the output's shape), ``n`` samples used,
    ``n_failed`` excluded."""

    value: object
    stderr: object
    n: int
    n_failed: int

    def __repr__(self):
        return f"Estimate(value={self.value!r}, stderr={self.stderr!r}, n={self.n}, n_failed={self.n_failed})"


def valid_values(x, result=None, name="x"):
    """``(values of the successful samples, number excluded)``; raises if none is left or one is not finite."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 0:
        raise ValueError(f"{name}: expected samples along axis 0, got a scalar")
    ok = np.ones(x.shape[0], bool) if result is None else (np.asarray(result).reshape(-1) == 0)
    if ok.shape[0] != x.shape[0]:
        raise ValueError(f"{name}: {x.shape[0]} samples but {ok.shape[0]} result codes")
    v = x[ok]
    if v.shape[0] == 0:
        raise ValueError(f"{name}: no successful sample (all {x.shape[0]} failed); nothing to estimate")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: {int(np.sum(~np.all(np.isfinite(v.reshape(v.shape[0], -1)), axis=1)))} "
                         f"successful samples hold NaN or inf; mark them failed (result codes) first")
    return v, int(np.sum(~ok))


def mean(x, result=None):
    """Sample mean of the successful samples and its standard error ``s / sqrt(n)``."""
    v, nf = valid_values(x, result)
    n = v.shape[0]
    s = np.std(v, axis=0, ddof=1) if n > 1 else np.full(v.shape[1:], np.inf)
    return Estimate(np.mean(v, axis=0), s / np.sqrt(n), n, nf)


def std(x, result=None):
    """Sample standard deviation (ddof=1) and its delta-method standard error."""
    v, nf = valid_values(x, result)
    n = v.shape[0]
    if n < 2:
        raise ValueError("std: needs at least two successful samples")
    s = np.std(v, axis=0, ddof=1)
    m4 = np.mean((v - np.mean(v, axis=0)) ** 4, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        se = np.where(s > 0, np.sqrt(np.maximum(m4 - s**4, 0.0) / n) / (2 * s), 0.0)
    return Estimate(s, se, n, nf)


def percentile(x, q, result=None):
    """The ``q``-th percentile (0..100) with a distribution-free standard error from order statistics."""
    q = float(q)
    if not 0 <= q <= 100:
        raise ValueError(f"percentile.q: must be in [0, 100], got {q}")
    v, nf = valid_values(x, result)
    n = v.shape[0]
    p = q / 100
    srt = np.sort(v, axis=0)
    h = np.sqrt(n * p * (1 - p))
    lo = int(np.clip(np.floor(n * p - h), 0, n - 1))
    hi = int(np.clip(np.ceil(n * p + h), 0, n - 1))
    return Estimate(np.percentile(v, q, axis=0), 0.5 * (srt[hi] - srt[lo]), n, nf)


def probability(x, threshold, result=None, below=True):
    """P(x < threshold) (``below``) or P(x > threshold), with the binomial standard error."""
    v, nf = valid_values(x, result)
    n = v.shape[0]
    hit = v < threshold if below else v > threshold
    p = np.mean(hit, axis=0)
    return Estimate(p, np.sqrt(p * (1 - p) / n), n, nf)


def summary_table(columns, result=None, percentiles=(5, 95), threshold=None, below=True):
    """Text table: one row per named scalar output sample array (``columns``: dict name -> (n,) array).

    Columns: mean +- stderr, std, the given percentiles and, with ``threshold``, P(x < threshold).
    """
    head = ["output", "mean", "+-se", "std"] + [f"p{q:g}" for q in percentiles]
    if threshold is not None:
        head += [f"P({'<' if below else '>'}{threshold:g})", "+-se"]
    rows = []
    nf = 0
    for name, x in columns.items():
        m = mean(x, result)
        s = std(x, result)
        r = [name, f"{float(m.value):.6g}", f"{float(m.stderr):.2g}", f"{float(s.value):.4g}"]
        r += [f"{float(percentile(x, q, result).value):.6g}" for q in percentiles]
        if threshold is not None:
            pr = probability(x, threshold, result, below)
            r += [f"{float(pr.value):.4g}", f"{float(pr.stderr):.2g}"]
        rows.append(r)
        nf = m.n_failed
    w = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
    lines = ["  ".join(h.rjust(w[i]) for i, h in enumerate(head)), "  ".join("-" * x for x in w)]
    lines += ["  ".join(c.rjust(w[i]) for i, c in enumerate(r)) for r in rows]
    lines.append(f"({nf} failed samples excluded)" if nf else "(no failed samples)")
    return "\n".join(lines)
