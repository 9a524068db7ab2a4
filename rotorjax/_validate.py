"""Build-time validation helpers: clear ``ValueError`` naming field and value."""
from __future__ import annotations

import numpy as np

__all__ = ["finite", "positive", "nonnegative", "check_array", "grid", "speeds_array"]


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


def grid(name, values, *, order="increasing", strictly_positive=False, unit="rad/s"):
    """Validate a 1-D grid of speeds, frequencies or stiffnesses; return it unchanged.

    Every speed and frequency grid of every analysis goes through this one check:

    * empty -> ``ValueError`` (``"<name>: must not be empty"``);
    * not 1-D, NaN or inf, negative (or, with ``strictly_positive``, zero) -> ``ValueError``;
    * ``order="increasing"`` (the default): the values must be strictly increasing (no repeats).  Used
      wherever the result depends on the order: mode tracking and crossings (``campbell``,
      ``stability_threshold``), peaks and plots of responses, interpolation tables.  The grid is refused,
      never sorted silently: sorting would reorder the user's outputs.
    * ``order="any"``: point-wise analyses whose values do not depend on the order.

    Tracers pass unchecked (validation needs concrete values).
    """
    if _is_tracer(values):
        return values
    try:
        arr = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a 1-D array of numbers [{unit}], got {values!r}") from None
    if arr.ndim != 1:
        raise ValueError(f"{name}: must be a 1-D array [{unit}], got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name}: must not be empty (give at least one value [{unit}])")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite, got {show(values)}")
    if strictly_positive and np.any(arr <= 0):
        raise ValueError(f"{name}: must be positive, got min {float(arr.min())!r}")
    if np.any(arr < 0):
        raise ValueError(f"{name}: must be non-negative, got min {float(arr.min())!r}")
    if order == "increasing":
        bad = np.flatnonzero(np.diff(arr) <= 0)
        if bad.size:
            i = int(bad[0])
            what = "repeated" if arr[i + 1] == arr[i] else "decreasing"
            raise ValueError(f"{name}: must be strictly increasing (the result depends on the order), got "
                             f"{arr[i]!r} then {arr[i + 1]!r} at index {i + 1} ({what}); pass np.unique(grid)")
    elif order != "any":
        raise ValueError(f"grid: order must be 'increasing' or 'any', got {order!r}")
    return values


def speeds_array(name, speeds):
    """Validate a speed grid: non-empty, finite, non-negative, strictly increasing (see :func:`grid`)."""
    return grid(name, speeds)
