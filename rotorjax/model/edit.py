"""Topology edits of a built rotor: new bearings and nodal elements appended to its layout.

These change the static topology (so they recompile what follows) and are meant for build time,
outside ``jit``; the numbers they add may be traced.  Higher layers (static linearisation of
nonlinear elements, leakage slots of the design layer) use them instead of editing a rotor's
fields themselves.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import jax.numpy as jnp

from .bearing import Bearing, SupportParams, concat_bearings, stack_bearings, stack_supports
from .nodal import NodalElement
from .rotor import Names, Rotor

__all__ = ["add_bearings", "add_nodal"]


def _check_node(where, topo, node):
    if not (isinstance(node, (int, np.integer)) and 0 <= node < topo.n_nodes):
        raise ValueError(f"{where}: node {node!r} does not exist (nodes 0..{topo.n_nodes - 1})")


def add_bearings(rotor: Rotor, bearings) -> Rotor:
    """Copy of ``rotor`` with ``bearings`` appended (same layout as if the rotor had been built with them).

    Parameters
    ----------
    rotor : Rotor
    bearings : sequence of Bearing
        To ground, to another shaft (``node2``) or on a new :class:`Support` (its two DOFs are
        appended after the existing ones).

    Returns
    -------
    Rotor
        With ``n_bearings + len(bearings)`` bearings; existing DOF indices are unchanged.
    """
    bearings = list(bearings)
    topo = rotor.topology
    nodes, supports = list(topo.bearing_nodes), []
    for i, b in enumerate(bearings):
        if not isinstance(b, Bearing):
            raise ValueError(f"add_bearings.bearings[{i}]: expected a Bearing, got {type(b).__name__}")
        _check_node(f"add_bearings.bearings[{i}]", topo, b.node)
        if b.node2 is not None:
            _check_node(f"add_bearings.bearings[{i}].node2", topo, b.node2)
            if topo.node_shaft[b.node] == topo.node_shaft[b.node2]:
                raise ValueError(f"add_bearings.bearings[{i}]: an inter-shaft bearing must join two shafts, but "
                                 f"nodes {b.node} and {b.node2} both belong to shaft {topo.node_shaft[b.node]}")
        s = -1
        if b.support is not None:
            s = topo.n_supports + len(supports)
            supports.append(b.support)
        nodes.append((b.node, -1 if b.node2 is None else b.node2, s))
    n_all = topo.n_dof_all + 2 * len(supports)
    new_topo = dataclasses.replace(topo, bearing_nodes=tuple(nodes), n_supports=topo.n_supports + len(supports),
                                   n_dof_all=n_all, free=topo.free + tuple(range(topo.n_dof_all, n_all)))
    sp = rotor.supports
    if supports:
        add = stack_supports(supports)
        sp = SupportParams(**{f: jnp.concatenate([getattr(sp, f), getattr(add, f)])
                              for f in ("m", "kxx", "kyy", "cxx", "cyy")})
    bp = concat_bearings(rotor.bearings, stack_bearings(bearings))
    names = Names(rotor.names.disks, tuple(rotor.names.bearings) + tuple(b.name for b in bearings))
    return rotor.replace(bearings=bp, supports=sp, topology=new_topo, names=names)


def add_nodal(rotor: Rotor, elements) -> tuple[Rotor, tuple[int, ...]]:
    """Copy of ``rotor`` with nodal elements appended; returns ``(rotor, slots)``.

    ``slots`` are the indices of the new elements in ``rotor.nodal_K`` (``nodal_C``, ``nodal_M``), for
    traced edits such as ``rotor.replace(nodal_K=rotor.nodal_K.at[slots].set(K))``.
    """
    elements = list(elements)
    topo = rotor.topology
    for i, e in enumerate(elements):
        if not isinstance(e, NodalElement):
            raise ValueError(f"add_nodal.elements[{i}]: expected a NodalElement, got {type(e).__name__}")
        _check_node(f"add_nodal.elements[{i}]", topo, e.node)
    n0 = len(topo.nodal_nodes)
    if not elements:
        return rotor, ()
    new_topo = dataclasses.replace(topo, nodal_nodes=topo.nodal_nodes + tuple(e.node for e in elements))
    cat = lambda old, f: jnp.concatenate([old, jnp.stack([jnp.asarray(getattr(e, f)) for e in elements])])  # noqa: E731
    r = rotor.replace(topology=new_topo, nodal_K=cat(rotor.nodal_K, "K"), nodal_C=cat(rotor.nodal_C, "C"),
                      nodal_M=cat(rotor.nodal_M, "M"))
    return r, tuple(range(n0, n0 + len(elements)))
