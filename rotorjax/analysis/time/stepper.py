"""The transient engine as a pure ``init``/``step`` pair, for users who write their own ``lax.scan``.

:func:`transient_stepper` validates and assembles exactly what :func:`rotorjax.transient` would (same
arguments, same configuration objects) and returns the initial state and the step function of its integrator
instead of running them: :func:`rotorjax.transient` is a nested ``lax.scan`` of the same ``step`` with
``observe`` at every output (module docstring of :mod:`rotorjax.analysis.time.transient`), so a user scan
of ``k`` steps per output reproduces it. Useful to stop on an event, change the excitation between steps,
or couple the rotor to another model.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

from ..._config import require_x64
from ._legacy import from_keywords
from .transient import _prepare, _system

__all__ = ["Stepper", "transient_stepper"]


class Stepper(NamedTuple):
    """Pure functions of one transient configuration (closures over its assembled matrices).

    Attributes
    ----------
    init : dict
        Initial state, a pytree: generalised displacement ``z``, velocity ``v``, acceleration ``a``, element
        forces ``F``, the elements' warm-start state ``S`` (e.g. a finite bearing's cavitation set), shaft
        angle ``th``, step count ``i``, Newton iterations so far ``nit``, and the failure record ``status``
        (0 ok, 1 diverged, 2 clearance_exceeded), ``fail_t``, ``fail_el``.
    step : callable ``state -> state``
        One integration step of ``dt`` (a failed step freezes the state and records the failure).
    observe : callable ``state -> dict``
        What :func:`rotorjax.transient` stores: ``t``, ``q`` (probes), ``v`` (with ``SaveAt(velocity=True)``),
        ``speed``, ``angle``, element forces ``F`` and displacements ``d``.
    finish : callable ``state -> dict``
        Physical final state ``q``, ``v`` and ``status``, ``fail_t``, ``fail_el``, ``nit``.
    dt : float
        Integration step [s] (output spacing / steps per output).
    substeps : int
        Steps per output interval of the grid ``t`` the stepper was built for.
    """

    init: dict
    step: Callable[[Any], Any]
    observe: Callable[[Any], Any]
    finish: Callable[[Any], Any]
    dt: Any
    substeps: int


def transient_stepper(rotor, t, *, speed=0.0, elements=(), forcing=None, solver=None, saveat=None, initial=None,
                      basis=None, max_displacement=None, check_dt=True):
    """The ``init``/``step`` pair of :func:`rotorjax.transient` for the same arguments (module docstring).

    ``t`` sets the start time and the step (output spacing / ``k`` as in :func:`rotorjax.transient`; at least
    two equally spaced times); the other arguments are those of :func:`rotorjax.transient`. Returns a
    :class:`Stepper`.

    Examples
    --------
    >>> st = transient_stepper(rotor, t, speed=300.0, solver=Newmark(substeps=4))    # doctest: +SKIP
    >>> def body(c, _):
    ...     c = jax.lax.fori_loop(0, st.substeps, lambda i, c: st.step(c), c)
    ...     return c, st.observe(c)["q"]
    >>> state, q = jax.lax.scan(body, st.init, None, length=len(t) - 1)               # doctest: +SKIP
    """
    require_x64()
    forcing, solver, saveat, initial = from_keywords("transient_stepper", {}, forcing, solver, saveat, initial)
    run = _prepare(rotor, t, speed, elements, forcing, solver, saveat, initial, basis, max_displacement, check_dt)
    static = {n: v for n, v in run["static"].items() if n not in ("n_out", "checkpoint")}
    carry, step, observe, finish = _system(*run["args"], **static)
    k = static["k"]
    return Stepper(init=carry, step=step, observe=observe, finish=finish, dt=run["args"][10] / k, substeps=k)
