"""A value computed elsewhere, with the derivative of the function that defines it (a custom JVP).

Used where a solver already holds ``f(x)`` (the forces of a converged Newton
iterate, a factorisation from an active-set loop): the primal returns the held
value without calling ``f``, and only a differentiated program evaluates ``f``'s
JVP at ``x``. Second and higher derivatives hold, since the rule calls
``jax.jvp`` of ``f`` itself.
"""
from __future__ import annotations

import functools

import jax

__all__ = ["known_value"]


@functools.partial(jax.custom_jvp, nondiff_argnums=(0,))
def known_value(f, value, *args):
    """``value`` (which must equal ``f(*args)``), differentiated as ``f(*args)``.

    ``f`` must not close over traced values that carry derivatives (pass them in ``args``, e.g. by
    ``jax.closure_convert``); ``value``'s own tangent is ignored.
    """
    return value


@known_value.defjvp
def _known_value_jvp(f, primals, tangents):
    value, *args = primals
    _, *dargs = tangents
    _, dy = jax.jvp(f, tuple(args), tuple(dargs))
    return value, dy
