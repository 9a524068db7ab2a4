"""Frozen dataclasses registered as JAX pytrees, with static fields marked on the field.

A field declared with :func:`static_field` (``node: int = static_field()``) is static metadata
(hashable, part of the treedef: changing it recompiles); every other field is a traced leaf.
Marking the field itself (as ``equinox.field(static=True)`` and ``jax_md.dataclasses.static_field()``
do) means a misspelt name cannot silently turn a static field into a traced leaf.  The older
``pytree_dataclass(static=("node",))`` spelling is still accepted, but every name in it must be a
field of the class (a misspelling raises ``TypeError`` at import).

Unflattening bypasses ``__init__``/``__post_init__``: validation runs once, when a user builds the
object, never on the placeholders JAX passes around inside transformations.
"""
from __future__ import annotations

import dataclasses
from typing import Any, dataclass_transform

import numpy as np
import jax

__all__ = ["StaticArray", "pytree_dataclass", "static_field", "Leaf", "PyTree"]

#: annotation of a traced numeric field: a float, a numpy array or a ``jax.Array`` (its shape is
#: documented on the field); converted to float64 at build time
Leaf = Any

_STATIC = "rotorjax_static"


class PyTree:
    """Optional base of :func:`pytree_dataclass` classes: declares :meth:`replace` for type checkers."""

    def replace(self, **changes: Any) -> Any:
        """Return a copy with some fields changed, bypassing validation (set by the decorator)."""
        raise NotImplementedError


def static_field(default: Any = dataclasses.MISSING, **kwargs: Any) -> Any:
    """A dataclass field that is static pytree metadata (topology, flags, names)."""
    metadata = dict(kwargs.pop("metadata", None) or {})
    metadata[_STATIC] = True
    if default is not dataclasses.MISSING:
        kwargs["default"] = default
    return dataclasses.field(metadata=metadata, **kwargs)


@dataclass_transform(frozen_default=True, field_specifiers=(dataclasses.field, static_field))
def pytree_dataclass(cls: Any = None, *, static: tuple = ()) -> Any:
    """Class decorator: a frozen dataclass that is also a pytree.

    Use bare (``@pytree_dataclass``) or called (``@pytree_dataclass()``); mark static fields with
    :func:`static_field`.

    Parameters
    ----------
    static : tuple of str, optional
        Further names of static fields (legacy spelling); each must be a field of the class.
    """

    def wrap(cls):
        cls = dataclasses.dataclass(frozen=True)(cls)
        fields = dataclasses.fields(cls)
        names = [f.name for f in fields]
        unknown = sorted(set(static) - set(names))
        if unknown:
            raise TypeError(f"pytree_dataclass({cls.__name__}): static names {unknown} are not fields")
        is_static = {f.name: bool(f.metadata.get(_STATIC)) or f.name in static for f in fields}
        data = tuple(n for n in names if not is_static[n])
        meta = tuple(n for n in names if is_static[n])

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

        def __reduce__(self):
            """Pickle field by field: constructors that validate or take build arguments (``Rotor``) cannot
            be re-run by the default protocol, so a model could not be sent to a worker process."""
            return _rebuild, (cls, {n: getattr(self, n) for n in names})

        cls.replace = replace
        if "__reduce__" not in cls.__dict__:
            cls.__reduce__ = __reduce__
        cls._static_fields = meta
        cls._data_fields = data
        return cls

    if cls is not None:
        return wrap(cls)
    return wrap


def _rebuild(cls, state):
    """Unpickle a :func:`pytree_dataclass` (see its ``__reduce__``)."""
    obj = object.__new__(cls)
    for k, v in state.items():
        object.__setattr__(obj, k, v)
    return obj


class StaticArray:
    """Hashable wrapper of a numpy array, for static (compile-time) arguments of ``jax.jit``.

    Two wrappers are equal when their arrays have the same shape and values; ``np.asarray(key)`` gives the
    array back.
    """

    def __init__(self, a):
        self.a = np.asarray(a)
        self._h = hash((self.a.shape, self.a.tobytes()))

    def __hash__(self):
        return self._h

    def __eq__(self, other):
        return isinstance(other, StaticArray) and self.a.shape == other.a.shape and np.array_equal(self.a, other.a)

    def __array__(self, dtype=None, copy=None):
        return self.a if dtype is None else self.a.astype(dtype)
