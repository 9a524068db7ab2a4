"""The force-element protocol, and linear bearings as force elements.

The plug-in signature
---------------------
A *force element* is a small pytree (a frozen dataclass registered with
:func:`rotorjax._pytree.pytree_dataclass`): its numbers are traced leaves (so
``jax.grad`` reaches them), its node indices are static metadata. Every
element provides

``force(d, v, speed, t, angle=None) -> f``
    ``d``, ``v``: displacement and velocity 2-vectors ``(x, y)`` of the
    element's node, *relative to* ``node2`` when the element joins two nodes
    (inter-shaft element), in m and m/s; ``speed``: reference (shaft 0) speed
    [rad/s]; ``t``: time [s]; ``angle``: reference rotation angle
    ``integral(speed dt)`` [rad] (the transient engine passes it so that
    elements that depend on a rotating angle, e.g. the ball-bearing cage, stay
    exact during run-ups; ``None`` means ``speed * t``). Returns the force
    ``f`` (2,) [N] exerted *on* ``node``; ``node2`` receives ``-f``.

``clearance_ratio(d) -> r``
    A non-negative scalar; ``r >= 1`` means the element's model is no longer
    valid (journal touching the bush, ...). The transient engine stops with
    status ``clearance_exceeded`` when it reaches 1. Elements without a
    clearance limit return 0.

``initial_state(d, v, speed, t, angle=None) -> s`` and ``stateful_force(d, v, speed, t, angle, s) -> (f, s1)``
    Optional (the mixin's defaults: an empty state, ``stateful_force`` calls
    ``force``). An element whose force is the solution of an iterative
    problem (the finite bearing's cavitation set) returns a warm start ``s``
    (a pytree of arrays of fixed shapes, no derivatives) that the transient
    engine carries from one evaluation to the next; ``f`` must not depend on
    ``s`` beyond the solver's tolerance.

``bind(rotor) -> element``
    A copy whose shaft speed ratios (``speed_ratio`` of ``node``'s shaft,
    ``speed_ratio2`` of ``node2``'s shaft, 0 for ground) left as ``None`` are
    filled from ``rotor.speed_ratios``; the engine and the static solver call it.

The transient engine (:func:`rotorjax.analysis.time.transient.transient`), the
static equilibrium solver and the linearisation
(:mod:`rotorjax.analysis.time.ports`) all call the same ``force`` function, so
linearised coefficients (``K = -df/dd``, ``C = -df/dv`` by ``jax.jacfwd``) and
transient forces never disagree.

This module also holds the linear elements: :class:`LinearBearingForce` (8
coefficients) and :func:`from_bearing` / :func:`from_rotor_bearing`, which wrap
a :class:`rotorjax.Bearing` (constant or tabulated against speed) as a force
element.
"""
from __future__ import annotations

import numpy as np
import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .._validate import finite
from ..model.bearing import Bearing, bearing_coefficients, stack_bearings

__all__ = ["ForceElement", "LinearBearingForce", "from_bearing", "from_rotor_bearing", "check_node_fields",
           "shaft_ratio"]


def check_node_fields(cls_name, node, node2):
    """Validate ``node`` (non-negative int) and ``node2`` (None or another non-negative int)."""
    for f, v in (("node", node), ("node2", node2)):
        if v is None and f == "node2":
            continue
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise ValueError(f"{cls_name}.{f}: must be a non-negative integer, got {v!r}")
    if node2 is not None and node2 == node:
        raise ValueError(f"{cls_name}.node2: must differ from node ({node}), got {node2!r}")


def shaft_ratio(value, default):
    """A speed ratio field, ``default`` when it was left ``None``."""
    return default if value is None else value


class ForceElement:
    """Mixin with the shared parts of the force-element protocol (see module docstring).

    Subclasses are ``pytree_dataclass`` es with fields ``node`` (static),
    ``node2`` (static, ``None`` for ground), and optionally ``speed_ratio`` /
    ``speed_ratio2`` (traced, ``None`` until :meth:`bind`).
    """

    #: a length that sets the Newton tolerance of the engines [m] (clearance where there is one)
    def length_scale(self):
        """Characteristic length [m] of the element (its clearance), for solver tolerances."""
        return 1e-6

    def clearance_ratio(self, d):
        """Validity ratio of the model at displacement ``d`` (``>= 1``: out of range); 0 by default."""
        return jnp.zeros(())

    def initial_state(self, d, v, speed, t, angle=None):
        """Warm start of :meth:`stateful_force` at state ``(d, v)`` (module docstring); empty by default."""
        return jnp.zeros(0)

    def stateful_force(self, d, v, speed, t, angle, state):
        """``(force, state)``: the force from a warm start and the warm start for the next call (module docstring).

        The default ignores ``state``: ``(self.force(d, v, speed, t, angle), state)``.
        """
        return self.force(d, v, speed, t, angle), state

    def bind(self, rotor):
        """Copy with ``speed_ratio`` / ``speed_ratio2`` taken from ``rotor`` where they are ``None``."""
        ch = {}
        topo = rotor.topology
        for f, node in (("speed_ratio", self.node), ("speed_ratio2", getattr(self, "node2", None))):
            if not hasattr(self, f) or getattr(self, f) is not None:
                continue
            if node is None:
                ch[f] = jnp.asarray(0.0)
            else:
                if not 0 <= node < topo.n_nodes:
                    raise ValueError(f"{type(self).__name__}.{'node' if f == 'speed_ratio' else 'node2'}: node "
                                     f"{node} does not exist (the model has nodes 0..{topo.n_nodes - 1})")
                ch[f] = rotor.speed_ratios[topo.node_shaft[node]]
        return self.replace(**ch) if ch else self

    def linearize(self, d=(0.0, 0.0), v=(0.0, 0.0), speed=0.0, t=0.0, angle=None):
        """Linearised ``(K, C)`` (2x2 each) at state ``(d, v)``: ``K = -df/dd``, ``C = -df/dv`` (autodiff)."""
        import jax
        d = jnp.asarray(d, dtype=float)
        v = jnp.asarray(v, dtype=float)
        K = -jax.jacfwd(lambda dd: self.force(dd, v, speed, t, angle))(d)
        C = -jax.jacfwd(lambda vv: self.force(d, vv, speed, t, angle))(v)
        return K, C


def _mat2(name, value):
    a = finite(name, value)
    if a.ndim == 0:
        a = a * jnp.eye(2)
    if a.shape != (2, 2):
        raise ValueError(f"{name}: expected a scalar or a 2x2 matrix, got shape {a.shape}")
    return jnp.asarray(a)


@pytree_dataclass(static=("node", "node2", "name"))
class LinearBearingForce(ForceElement):
    """A linear bearing as a force element: ``f = -K d - C v`` (8 coefficients).

    Parameters
    ----------
    node : int
    K : (2, 2) array or float
        Stiffness ``[[kxx, kxy], [kyx, kyy]]`` [N/m] (a scalar means ``k I``).
    C : (2, 2) array or float
        Damping [N s/m].
    node2 : int, optional
        Second node (the element then acts on the relative displacement).
    name : str, optional
    """

    node: int
    K: object
    C: object = 0.0
    node2: int = None
    name: str = ""

    def __post_init__(self):
        check_node_fields("LinearBearingForce", self.node, self.node2)
        object.__setattr__(self, "K", _mat2("LinearBearingForce.K", self.K))
        object.__setattr__(self, "C", _mat2("LinearBearingForce.C", self.C))

    def force(self, d, v, speed, t, angle=None):
        """Force ``-K d - C v`` on ``node`` [N]."""
        return -(self.K @ jnp.asarray(d) + self.C @ jnp.asarray(v))


@pytree_dataclass(static=("node", "node2", "name"))
class TabulatedBearingForce(ForceElement):
    """A :class:`rotorjax.Bearing`'s coefficients (constant or tabulated against speed) as a force element.

    Build it with :func:`from_bearing` or :func:`from_rotor_bearing`.
    Coefficients are interpolated at ``speed`` exactly as the linear model does
    (:func:`rotorjax.model.bearing.bearing_coefficients`).
    """

    node: int
    coefficients: object      # a one-bearing BearingParams (the layout a Rotor holds)
    node2: int = None
    name: str = ""

    def force(self, d, v, speed, t, angle=None):
        """Force ``-K(speed) d - C(speed) v`` on ``node`` [N]."""
        K, C = bearing_coefficients(self.coefficients, speed)
        return -(K @ jnp.asarray(d) + C @ jnp.asarray(v))


__all__.append("TabulatedBearingForce")


def from_bearing(bearing):
    """Wrap a :class:`rotorjax.Bearing` as a force element (same coefficients, same interpolation).

    Parameters
    ----------
    bearing : rotorjax.Bearing
        A bearing to ground or to ``node2``; bearings on a pedestal
        (``support=``) act on support DOFs and are refused.

    Returns
    -------
    TabulatedBearingForce
    """
    if not isinstance(bearing, Bearing):
        raise ValueError(f"from_bearing: expected a rotorjax.Bearing, got {type(bearing).__name__}")
    if bearing.support is not None:
        raise ValueError("from_bearing: bearings on a Support act on the support's DOFs; keep them in the Rotor")
    return TabulatedBearingForce(node=int(bearing.node), coefficients=stack_bearings([bearing]),
                                 node2=None if bearing.node2 is None else int(bearing.node2), name=bearing.name)


def from_rotor_bearing(rotor, i):
    """Bearing ``i`` of a :class:`rotorjax.Rotor` (its traced coefficients) as a force element.

    Use it to move a linear bearing out of the linear model and into the list
    of force elements (remove it from the rotor to avoid counting it twice).
    """
    nb = rotor.n_bearings
    if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= i < nb:
        raise ValueError(f"from_rotor_bearing: bearing index {i!r} out of range (the rotor has {nb})")
    node, node2, s = rotor.topology.bearing_nodes[i]
    if s >= 0:
        raise ValueError("from_rotor_bearing: bearings on a Support act on the support's DOFs; keep them in the Rotor")
    return TabulatedBearingForce(node=int(node), coefficients=stack_bearings([rotor.bearings.row(i)]),
                                 node2=None if node2 < 0 else int(node2),
                                 name=rotor.names.bearings[i] if rotor.names.bearings else "")
