"""Frozen dataclasses registered as JAX pytrees.

Fields listed in ``static`` become metadata (hashable, part of the treedef:
changing them recompiles); every other field is a traced leaf.

Unflattening bypasses ``__init__``/``__post_init__``: validation runs once, when a
user builds the object, never on the placeholders and tracers JAX passes around
inside transformations.
"""
from __future__ import annotations

import dataclasses

import jax

__all__ = ["pytree_dataclass"]


def pytree_dataclass(static=()):
    """Class decorator: a frozen dataclass that is also a pytree.

    Parameters
    ----------
    static : tuple of str
        Names of fields that are static metadata (topology, flags).
    """

    def wrap(cls):
        cls = dataclasses.dataclass(frozen=True)(cls)
        names = [f.name for f in dataclasses.fields(cls)]
        data = tuple(n for n in names if n not in static)
        meta = tuple(n for n in names if n in static)

        def flatten_with_keys(x):
            children = tuple((jax.tree_util.GetAttrKey(n), getattr(x, n)) for n in data)
            return children, tuple(getattr(x, n) for n in meta)

        def flatten(x):
            return tuple(getattr(x, n) for n in data), tuple(getattr(x, n) for n in meta)

        def unflatten(aux, children):
            obj = object.__new__(cls)
            for n, v in zip(meta, aux):
                object.__setattr__(obj, n, v)
            for n, v in zip(data, children):
                object.__setattr__(obj, n, v)
            return obj

        jax.tree_util.register_pytree_with_keys(cls, flatten_with_keys, unflatten, flatten)

        def replace(self, **changes):
            """Return a copy with some fields changed, bypassing validation (for use under jit/grad)."""
            obj = object.__new__(cls)
            for n in names:
                object.__setattr__(obj, n, changes.pop(n) if n in changes else getattr(self, n))
            if changes:
                raise TypeError(f"{cls.__name__}.replace: unknown fields {sorted(changes)}")
            return obj

        cls.replace = replace
        return cls

    return wrap
