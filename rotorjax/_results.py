"""One failure model: result codes for every iterative or possibly-failing computation.

Modelled on diffrax's ``RESULTS``: a computation that can fail returns, next to its numbers, an integer
*result code* (a traced ``int32`` array, so it works under ``jit`` and ``vmap``, one code per batch
element).  :data:`RESULTS` names the codes; :func:`message` turns a code into a sentence; a result object
that carries a code (:class:`HasResult`) offers ``.successful``, ``.message`` and ``.check()``; and the
``throw=`` option of the public entry points calls :func:`check_result`, which raises
:class:`ResultError` (or, for codes that are only accuracy warnings, issues a :class:`ResultWarning`) when
the code is concrete and not successful.  Inside ``jit`` the code cannot be inspected in Python: the
numbers and the code are returned and ``throw`` has no effect there (read ``result`` afterwards).

The default of ``throw=`` (one rule): ``throw=True`` where a failure used to be silent (a Newton root,
an identification fit, a Cholesky or solve of an unsupported rotor: ``critical_speed``,
``threshold_speed``, ``track_critical_speed``, ``leakage_threshold``, ``identify_bearings``,
``synchronous_critical_speeds``, ``manoeuvre_static``); ``throw=False`` where the result already carried
its outcome and callers inspect it (``transient``, ``stability_threshold``; ``ForcedResponse`` and
``Equilibrium`` expose ``result`` and ``.check()``).  ``static_equilibrium`` keeps its
``raise_on_failure=True``.

Adding a code: append it to ``_TABLE`` below (never renumber one: codes are stored in results and files).
"""
from __future__ import annotations

import warnings

import numpy as np
import jax
import jax.numpy as jnp

__all__ = ["RESULTS", "ResultError", "ResultWarning", "message", "check_result", "HasResult", "is_warning",
           "worst"]

# code, name, message, is_warning
_TABLE = (
    (0, "successful", "successful", False),
    (1, "max_iterations_reached", "an iteration did not converge within its iteration budget", False),
    (2, "diverged", "the solution diverged (non-finite or unbounded state)", False),
    (3, "clearance_exceeded", "a nonlinear element reached its clearance (the film or gap closed)", False),
    (4, "singular", "a linear system was singular (e.g. a resonance on a grid point or an unsupported rotor)",
     False),
    (5, "no_root_in_range", "no root (crossing) was found in the given range", False),
    (6, "unstable_at_start", "a mode is already unstable at the first speed of the range", False),
    (7, "nonfinite", "a non-finite value (NaN or inf) appeared in the computation", False),
    (8, "inaccurate_step", "the time step may be too large for the stiffest or most damped mode "
                           "(accuracy not guaranteed)", True),
    (9, "residual_too_large", "the eigenpair residual stayed above its tolerance after every fallback", False),
    (10, "non_differentiable", "the result is not differentiable here (e.g. a degenerate eigenvalue); "
                               "derivatives are a documented one-sided or averaged value", True),
    (11, "tracking_uncertain", "mode tracking between neighbouring speeds was ambiguous (low MAC); refine "
                               "the speed grid there", True),
)


class _Results:
    """Namespace of result codes (``RESULTS.successful == 0``, ...); see the module docstring."""

    def __init__(self):
        for code, name, _, _ in _TABLE:
            setattr(self, name, code)
        self._names = {code: name for code, name, _, _ in _TABLE}
        self._messages = {code: msg for code, _, msg, _ in _TABLE}
        self._warnings = frozenset(code for code, _, _, w in _TABLE if w)

    def name(self, code):
        """The name of a (concrete) code, e.g. ``'diverged'``."""
        return self._names.get(int(code), f"unknown_{int(code)}")

    def __iter__(self):
        return iter(self._names.items())

    def __repr__(self):
        return "RESULTS(" + ", ".join(f"{n}={c}" for c, n in self._names.items()) + ")"


RESULTS = _Results()


class ResultError(RuntimeError):
    """A computation returned a non-successful result code (raised by ``throw=True``)."""

    def __init__(self, msg, code):
        super().__init__(msg)
        self.code = int(code)


class ResultWarning(UserWarning):
    """A computation returned a result code that is an accuracy warning (``throw=True``)."""


def message(code):
    """The sentence for a concrete result code."""
    return RESULTS._messages.get(int(code), f"unknown result code {int(code)}")


def is_warning(code):
    """True for codes that only warn about accuracy (the numbers are still returned and usable)."""
    return int(code) in RESULTS._warnings


def worst(codes):
    """One code for a batch of codes: the first error in order of severity, else the first warning, else 0.

    Traceable: errors rank above warnings, and among each kind the lower code wins.
    """
    codes = jnp.asarray(codes, dtype=jnp.int32).reshape(-1)
    if codes.size == 0:
        return jnp.int32(0)
    warn = jnp.asarray(sorted(RESULTS._warnings), dtype=jnp.int32)
    is_w = jnp.any(codes[:, None] == warn[None, :], axis=1)
    big = jnp.int32(1 << 20)
    rank = jnp.where(codes == 0, 2 * big, jnp.where(is_w, big + codes, codes))
    return codes[jnp.argmin(rank)]


def _concrete(x):
    return not isinstance(x, jax.core.Tracer)  # type: ignore[attr-defined]


def check_result(code, where, when=None, throw=True):
    """Raise :class:`ResultError` (or warn, for warning codes) if a concrete ``code`` is not successful.

    Parameters
    ----------
    code : int or int array
        Result code(s); for an array the :func:`worst` entry is reported, with its index.
    where : str
        The computation, e.g. ``'transient'``, ``'critical_speeds'``.
    when : str, optional
        Where or when it happened (e.g. ``'t = 0.0123 s, element 1'``), appended to the message.
    throw : bool
        Do nothing when False.

    Returns
    -------
    code, unchanged (so it can be used inline).

    Notes
    -----
    Under ``jit`` the code is a tracer and nothing is checked: ``throw`` only acts on concrete values.
    """
    if not throw or not _concrete(code):
        return code
    arr = np.asarray(code).reshape(-1)
    if arr.size == 0 or np.all(arr == 0):
        return code
    bad = int(np.asarray(worst(arr)))
    at = ""
    if arr.size > 1:
        idx = int(np.flatnonzero(arr == bad)[0])
        at = f" (batch element {idx}, {int(np.sum(arr != 0))} of {arr.size} not successful)"
    text = f"{where}: {message(bad)} [result code {bad}: {RESULTS.name(bad)}]" + at
    if when:
        text += f"; {when}"
    if is_warning(bad):
        warnings.warn(text, ResultWarning, stacklevel=3)
        return code
    raise ResultError(text + ". Pass throw=False to get the result anyway and inspect its `result` field.", bad)


class HasResult:
    """Mixin for result objects with a ``result`` field (an int32 code, or an array of codes)."""

    result: object

    @property
    def successful(self):
        """True when every code is ``RESULTS.successful`` (concrete results only)."""
        return bool(np.all(np.asarray(self.result) == 0))

    @property
    def result_name(self):
        """Name of the (worst) code, e.g. ``'successful'``, ``'clearance_exceeded'``."""
        return RESULTS.name(np.asarray(worst(self.result)))

    @property
    def message(self):
        """Sentence for the (worst) code."""
        return message(np.asarray(worst(self.result)))

    def check(self, where=None, when=None):
        """Raise :class:`ResultError` unless successful (warn for warning codes); return ``self``."""
        check_result(self.result, where or type(self).__name__, when=when, throw=True)
        return self
