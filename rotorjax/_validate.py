"""Validation of user values: a clear ``ValueError`` naming the field and the value.

The rule for traced values (one rule, implemented once, by :func:`check`)
-------------------------------------------------------------------------
Constructors run under ``jit``, ``grad``, ``jacfwd``, ``vmap`` and ``lax.scan``, where numbers are
tracers.  Every check therefore splits into what is *static* and what is a *value*:

* **Types, shapes, dtypes and structure are always checked at build time**, traced or not: a bool,
  string, complex or ``None`` where a real number is expected, a table of the wrong length, a node that
  is not a non-negative integer.  These are properties of the trace, never of the numbers.
* **Value conditions** (finite, positive, ordered, within a range) are written once as an array
  predicate and given to :func:`check`.  With concrete values it raises ``ValueError`` at once, naming
  the field and the value.  With traced values it inserts a run-time check (:func:`error_if`, a
  ``jax.debug.callback``) that raises the same ``ValueError`` text when the compiled program runs on a
  bad value: under ``jit`` JAX re-raises it as a ``JaxRuntimeError`` whose message contains the
  ``ValueError`` line.  Nothing is skipped, and no check inspects tracers by hand.
* Derived values (e.g. ``Material.G`` from ``E`` and ``nu``) are computed with ``jax.numpy`` so they
  stay differentiable.

All numbers are stored as float64 (``real``); with JAX's x64 mode off, building a model is refused
(``rotorjax._config.require_x64``) rather than keeping float32 leaves.
"""
from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np
import jax
import jax.numpy as jnp
from jax.core import Tracer  # type: ignore[attr-defined]

__all__ = ["is_traced", "host_f64", "real", "check", "error_if", "finite", "positive", "nonnegative",
           "check_array", "integer", "show", "grid", "time_grid"]


def is_traced(x):
    """True if any leaf of ``x`` is a JAX tracer (inside jit/grad/vmap/scan)."""
    return any(isinstance(v, Tracer) for v in jax.tree_util.tree_leaves(x))


_is_tracer = is_traced  # old private name, still used by a few modules


def host_f64(x):
    """``x`` as a float64 JAX array, converted on the host when it is concrete.

    ``jnp.asarray`` of host data without a dtype, ``jnp.stack`` and ``jnp.zeros`` each compile a small XLA
    program per shape (jax 0.10: ~10-20 ms apiece, ~25 of them in a model load and one Campbell); a numpy
    conversion followed by ``jnp.asarray(..., dtype=float64)`` is a plain copy. Traced values and JAX
    arrays go through ``jnp.asarray``.
    """
    if isinstance(x, jax.Array):        # tracers included
        return jnp.asarray(x, dtype=jnp.float64)
    if isinstance(x, (list, tuple)) and any(isinstance(v, Tracer) for v in x):
        return jnp.stack([jnp.asarray(v, dtype=jnp.float64) for v in x])
    if isinstance(x, (list, tuple)):    # concrete jax arrays among them are copied to the host
        x = [np.asarray(v, dtype=np.float64) for v in x]
    return jnp.asarray(np.asarray(x, dtype=np.float64), dtype=jnp.float64)


def show(value):
    """A short, plain rendering of a user value for error messages (``nan``, ``[1.0, 2.0]``)."""
    if is_traced(value):
        return "a traced value"
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return repr(value)
    if arr.ndim == 0:
        return repr(float(arr))
    if arr.size > 8:
        return f"array of shape {arr.shape}"
    return repr(arr.tolist())


def real(name, value, ndim=None):
    """``value`` as float64 (numpy for concrete values, jax for tracers); refuses non-real types.

    Parameters
    ----------
    name : str
        Field name for the message, e.g. ``'Bearing.kxx'``.
    value : number, array or tracer
    ndim : int or tuple of int, optional
        Allowed numbers of dimensions (static check).

    Raises
    ------
    ValueError
        For bools, strings, complex numbers, ``None`` and other non-numeric values, and wrong ``ndim``.
    """
    if is_traced(value):
        dt = jnp.result_type(value)
        if dt == jnp.bool_:
            raise ValueError(f"{name}: must be a real number, got a traced bool")
        if jnp.issubdtype(dt, jnp.complexfloating):
            raise ValueError(f"{name}: must be real, got a traced complex value")
        out = jnp.asarray(value, dtype=jnp.float64)
    else:
        if value is None or isinstance(value, (str, bytes, bool, np.bool_)):
            raise ValueError(f"{name}: must be a real number, got {value!r}")
        if isinstance(value, numbers.Complex) and not isinstance(value, numbers.Real):
            raise ValueError(f"{name}: must be real, got the complex value {value!r}")
        try:
            arr = np.asarray(value)
        except Exception:  # ragged sequences and foreign objects  # noqa: BLE001
            raise ValueError(f"{name}: must be a real number or array, got {value!r}") from None
        if arr.dtype == np.bool_:
            raise ValueError(f"{name}: must be real numbers, got booleans {value!r}")
        if np.issubdtype(arr.dtype, np.complexfloating):
            raise ValueError(f"{name}: must be real, got complex values {show(np.real(arr))} + i {show(np.imag(arr))}")
        if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
            raise ValueError(f"{name}: must be a real number or array, got {value!r}")
        out = arr.astype(np.float64)
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, int) else tuple(ndim)
        if np.ndim(out) not in allowed:
            raise ValueError(f"{name}: expected {' or '.join(f'{d}-D' for d in allowed)} values, "
                             f"got shape {np.shape(out)}")
    return out


def error_if(bad, text, value=None):
    """Run-time check for traced values: raise ``ValueError(text)`` when any of ``bad`` is True.

    ``bad`` is a traced boolean array; the check is a ``jax.debug.callback`` so it runs inside the
    compiled program (and once per element under ``vmap``).
    """
    def cb(b, v):
        b = np.asarray(b)
        if np.any(b):
            raise ValueError(f"{text}, got {show(v)}")

    jax.debug.callback(cb, bad, bad if value is None else value)


def check(name, value, ok, requirement):
    """The one value check: ``ok(xp, v)`` must hold for every entry of ``v``, else ``ValueError``.

    Parameters
    ----------
    name : str
        Field name, e.g. ``'Bearing.cxx'``.
    value : array or tuple of arrays
        Given to ``ok`` (a tuple is unpacked into ``ok(xp, *value)``).
    ok : callable
        ``ok(xp, *values) -> bool array``, written with ``xp`` (``numpy`` for concrete values,
        ``jax.numpy`` for tracers).
    requirement : str
        The message, e.g. ``'must be positive'``.

    Concrete values raise ``ValueError(f"{name}: {requirement}, got {value}")`` now; traced values get
    the same check at run time (:func:`error_if`).
    """
    vals = value if isinstance(value, tuple) else (value,)
    shown = vals[0]
    if is_traced(vals):
        good = ok(jnp, *[jnp.asarray(v) for v in vals])
        error_if(jnp.logical_not(jnp.all(good)), f"{name}: {requirement}", shown)
        return value
    with np.errstate(invalid="ignore"):
        good = ok(np, *[np.asarray(v) for v in vals])
    if not np.all(good):
        raise ValueError(f"{name}: {requirement}, got {show(shown)}")
    return value


def finite(name, value):
    """Check that ``value`` (scalar or array) is real and finite; return it as float64."""
    v = real(name, value)
    check(name, v, lambda xp, x: xp.isfinite(x), "must be finite")
    return v


def positive(name, value):
    """Check ``value > 0`` and finite; return it as float64."""
    v = finite(name, value)
    check(name, v, lambda xp, x: x > 0, "must be positive")
    return v


def nonnegative(name, value):
    """Check ``value >= 0`` and finite; return it as float64."""
    v = finite(name, value)
    check(name, v, lambda xp, x: x >= 0, "must be non-negative")
    return v


def check_array(name, value, shape=None):
    """Check an array is real, finite and (optionally) of a given shape; return it as float64."""
    v = finite(name, value)
    if shape is not None and np.shape(v) != tuple(shape):
        raise ValueError(f"{name}: expected shape {tuple(shape)}, got {np.shape(v)}")
    return v


def integer(name: str, value: Any, minimum: int = 0, optional: bool = False) -> Any:
    """A static (Python) integer ``>= minimum``: node numbers, counts, indices (structure is static).

    Refuses bools, non-integral numbers (``0.5``), strings and tracers with a ``ValueError``.
    """
    if value is None and optional:
        return None
    if is_traced(value):
        raise ValueError(f"{name}: must be a static Python integer (structure is never traced), got a tracer")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, numbers.Real)):
        raise ValueError(f"{name}: must be a non-negative integer, got {value!r}")
    if isinstance(value, numbers.Real) and not isinstance(value, numbers.Integral):
        if not (math.isfinite(float(value)) and float(value).is_integer()):
            raise ValueError(f"{name}: must be a non-negative integer, got {value!r}")
    v = int(float(value)) if not isinstance(value, numbers.Integral) else int(value)  # type: ignore[arg-type]
    if v < minimum:
        what = "a non-negative integer" if minimum == 0 else f"an integer >= {minimum}"
        raise ValueError(f"{name}: must be {what}, got {value!r}")
    return v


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

    Tracers pass unchecked (a grid is an analysis input, validated where it is concrete).
    """
    if is_traced(values):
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


def time_grid(where, t, hint=""):
    """``t`` as a float array, or a ValueError naming ``where``: 1-D, >= 2 finite samples, strictly increasing,
    equally spaced (``hint`` is appended to the spacing error)."""
    try:
        t = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: expected an array of time samples [s], got {t!r}") from None
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"{where}: expected a 1-D array of at least 2 time samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"{where}: time samples must be finite, got {show(t)}")
    dif = np.diff(t)
    if np.any(dif <= 0):
        i = int(np.nonzero(dif <= 0)[0][0])
        raise ValueError(f"{where}: times must be strictly increasing; t[{i + 1}] = {t[i + 1]!r} <= t[{i}] = {t[i]!r}")
    sp = (t[-1] - t[0]) / (t.size - 1)
    if np.max(np.abs(dif - sp)) > 1e-6 * sp:
        raise ValueError(f"{where}: times must be equally spaced (spacing from {dif.min():.6g} to "
                         f"{dif.max():.6g} s){hint}")
    return t
