"""What drives a transient: :class:`Forcing` (unbalance, gravity, loads, a user force) and :class:`BaseTerms`.

Configuration pytrees of :func:`rotorjax.transient` in the spirit of diffrax's ``ODETerm``: the numbers
(unbalance amounts and phases, gravity, load vector, added base matrices) are traced leaves, so
``jax.grad`` differentiates with respect to them and a second call with new values reuses the compiled
program; the node of a point unbalance and the user's force *function* are static (a new function object
recompiles).

The right-hand side they build is that of the module docstring of
:mod:`rotorjax.analysis.time.transient`: ``f_g = M r_g`` (consistent gravity load), constant loads ``f_c``,
unbalance with its angular-acceleration term (Friswell et al. 2010 eq. 3.118), ``f_ext(t)`` and, on a
moving base, the added damping and stiffness of :mod:`rotorjax.analysis.base.base_motion`.
"""
from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import jax
from jax.core import Tracer  # type: ignore[attr-defined]
import jax.numpy as jnp

from ..._pytree import Leaf, PyTree, pytree_dataclass, static_field
from ..linear.unbalance import Unbalance
from .ports import load_vector

__all__ = ["Forcing", "BaseTerms", "sum_forces"]


def _concrete(x):
    return not any(isinstance(v, Tracer) for v in jax.tree_util.tree_leaves(x))


@pytree_dataclass
class BaseTerms(PyTree):
    """Added terms of a moving base on the free DOFs (built by :func:`rotorjax.base_transient`).

    ``M q'' + (C + W G + C_B(t)) q' + (K + K_B(t)) q = f + f_B(t)`` with

        C_B = C + sum_i c_i(t) Cs[i],     K_B = K0 + W K1 + sum_j k_j(t) Ks[j],     (c, k) = coef(t)

    (:mod:`rotorjax.analysis.base.base_motion`, module docstring and ``_terms``).

    Parameters
    ----------
    C, K0, K1 : (n_dof, n_dof) arrays (traced)
        Constant added damping, stiffness and stiffness per unit spin speed ``W`` [N s/m, N/m, N s/m].
    Cs, Ks : (n_c, n_dof, n_dof), (n_k, n_dof, n_dof) arrays, optional (traced)
        Time-varying terms, weighted by ``coef(t)``; the Newmark operator is then refactored every step.
    coef : callable ``coef(t) -> (c, k)``, optional (static)
        Coefficients of ``Cs`` and ``Ks`` at time ``t`` (JAX-traceable).
    force : callable ``force(t) -> (n_dof,)``, optional (static)
        Base-motion load ``f_B(t)`` on the free DOFs, added to :attr:`Forcing.force`.
    """

    C: Leaf
    K0: Leaf
    K1: Leaf
    Cs: Leaf = None
    Ks: Leaf = None
    coef: Callable[[Any], Any] | None = static_field(default=None)
    force: Callable[[Any], Any] | None = static_field(default=None)

    def __post_init__(self):
        if (self.coef is None) != (self.Cs is None and self.Ks is None):
            raise ValueError("BaseTerms: give Cs, Ks and coef together (time-varying terms), or none of them")
        if self.coef is not None and (self.Cs is None or self.Ks is None):
            raise ValueError("BaseTerms: time-varying terms need both Cs and Ks (zero-length stacks for none)")
        shapes = {n: np.shape(getattr(self, n)) for n in ("C", "K0", "K1")}
        n = shapes["C"][0] if len(shapes["C"]) == 2 else None
        for name, s in shapes.items():
            if len(s) != 2 or s != (n, n):
                raise ValueError(f"BaseTerms.{name}: expected a square (n_dof, n_dof) matrix like C {shapes['C']}, "
                                 f"got shape {s}")
        for name in ("Cs", "Ks"):
            s = np.shape(getattr(self, name)) if getattr(self, name) is not None else None
            if s is not None and (len(s) != 3 or s[1:] != (n, n)):
                raise ValueError(f"BaseTerms.{name}: expected a stack (n_terms, {n}, {n}), got shape {s}")

    @property
    def varying(self):
        """True when the added matrices change in time (``coef`` given)."""
        return self.coef is not None


@pytree_dataclass
class Forcing(PyTree):
    """External excitation of a transient (every term optional).

    Parameters
    ----------
    unbalances : sequence of :class:`rotorjax.Unbalance` or ``(node, me, phase)`` tuples
        Point or distributed unbalances (amounts and phases traced, nodes static).
    gravity : float or (2,), optional (traced)
        ``g`` [m/s^2] along -y, or ``(gx, gy)``.
    loads : (n_dof,) array or list of (node, dof, value), optional
        Constant loads [N, N m] on the free DOFs. The vector form is a traced leaf; the list form is turned
        into it by :meth:`resolve` (give the vector to pass a ``Forcing`` through ``jax.jit``).
    force : callable ``force(t) -> (n_dof,)``, optional (static)
        External force on the free DOFs (JAX-traceable; a new function object recompiles).
    base : :class:`BaseTerms`, optional
        Added matrices and load of a moving base (:func:`rotorjax.base_transient` builds them).
    """

    unbalances: Sequence[Any] = ()
    gravity: Leaf = None
    loads: Leaf = None
    force: Callable[[Any], Any] | None = static_field(default=None)
    base: BaseTerms | None = None

    def __post_init__(self):
        unb = tuple(u if isinstance(u, Unbalance) else Unbalance(*u) for u in (self.unbalances or ()))
        object.__setattr__(self, "unbalances", unb)
        if self.force is not None and not callable(self.force):
            raise ValueError(f"Forcing.force: expected a function force(t) -> (n_dof,), got "
                             f"{type(self.force).__name__}")
        if self.base is not None and not isinstance(self.base, BaseTerms):
            raise ValueError(f"Forcing.base: expected a BaseTerms (rotorjax.base_transient builds it), got "
                             f"{type(self.base).__name__}")
        if self.gravity is not None and _concrete(self.gravity) and np.ndim(self.gravity) not in (0, 1):
            raise ValueError(f"Forcing.gravity: expected a scalar g (along -y) or (gx, gy), got shape "
                             f"{np.shape(self.gravity)}")

    def resolve(self, rotor):
        """This forcing with the loads as a vector on the free DOFs of ``rotor`` (zeros for none)."""
        return self.replace(loads=load_vector(rotor, self.loads))

    def total_force(self):
        """``f_ext(t) + f_B(t)`` as one static function (the same object for the same pair), or None."""
        return sum_forces(self.force, None if self.base is None else self.base.force)


@functools.lru_cache(maxsize=64)
def _sum(f, g):
    def total(t):
        return jnp.asarray(f(t), float) + jnp.asarray(g(t), float)
    return total


def sum_forces(f, g):
    """``t -> f(t) + g(t)`` (either may be None); cached, so the same pair gives the same function object and
    a compiled transient that takes it as a static argument is reused."""
    if f is None or g is None:
        return f if g is None else g
    return _sum(f, g)
