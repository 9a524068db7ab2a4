"""Build-time validation helpers: clear ``ValueError`` naming field and value."""
from __future__ import annotations

import numpy as np

__all__ = ["finite", "positive", "nonnegative", "check_array"]


def _is_tracer(x):
    import jax
    return isinstance(x, jax.core.Tracer)


def show(value):
    """A short, plain rendering of a user value for error messages (``nan``, ``[1.0, 2.0]``)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return repr(value)
    if arr.ndim == 0:
        return repr(float(arr))
    if arr.size > 8:
        return f"array of shape {arr.shape}"
    return repr(arr.tolist())


def finite(name, value):
    """Check that ``value`` (scalar or array) is finite; return it unchanged."""
    if _is_tracer(value):
        return value
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite, got {show(value)}")
    return value


def positive(name, value):
    """Check ``value > 0`` and finite."""
    finite(name, value)
    if not _is_tracer(value) and not np.all(np.asarray(value, dtype=float) > 0):
        raise ValueError(f"{name}: must be positive, got {show(value)}")
    return value


def nonnegative(name, value):
    """Check ``value >= 0`` and finite."""
    finite(name, value)
    if not _is_tracer(value) and not np.all(np.asarray(value, dtype=float) >= 0):
        raise ValueError(f"{name}: must be non-negative, got {show(value)}")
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
        raise ValueError(f"{name}: speeds must be finite, got {show(speeds)}")
    if np.any(arr < 0):
        raise ValueError(f"{name}: speeds must be non-negative, got min {float(arr.min())!r}")
    return speeds
