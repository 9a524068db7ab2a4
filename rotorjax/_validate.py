"""Build-time validation helpers: clear ``ValueError`` naming field and value."""
from __future__ import annotations

import math

import numpy as np

__all__ = ["finite", "positive", "nonnegative", "check_array"]


def _is_tracer(x):
    import jax
    return isinstance(x, jax.core.Tracer)


def finite(name, value):
    """Check that ``value`` (scalar or array) is finite; return it unchanged."""
    if _is_tracer(value):
        return value
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return value


def positive(name, value):
    """Check ``value > 0`` and finite."""
    finite(name, value)
    if not _is_tracer(value) and not np.all(np.asarray(value, dtype=float) > 0):
        raise ValueError(f"{name}: must be positive, got {value!r}")
    return value


def nonnegative(name, value):
    """Check ``value >= 0`` and finite."""
    finite(name, value)
    if not _is_tracer(value) and not np.all(np.asarray(value, dtype=float) >= 0):
        raise ValueError(f"{name}: must be non-negative, got {value!r}")
    return value


def check_array(name, value, shape=None):
    """Check an array is finite and (optionally) of a given shape."""
    finite(name, value)
    if shape is not None and not _is_tracer(value):
        s = np.shape(value)
        if s != tuple(shape):
            raise ValueError(f"{name}: expected shape {tuple(shape)}, got {s}")
    return value


def speeds_array(name, speeds):
    """Validate a speed grid: finite, non-negative, 1-D."""
    if _is_tracer(speeds):
        return speeds
    arr = np.atleast_1d(np.asarray(speeds, dtype=float))
    if arr.ndim != 1:
        raise ValueError(f"{name}: must be a 1-D array of speeds, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: speeds must be finite, got {speeds!r}")
    if np.any(arr < 0):
        raise ValueError(f"{name}: speeds must be non-negative, got min {arr.min()!r}")
    return speeds
