"""Force-element ports and loads shared by the time-domain engine.

A force element (:mod:`rotorjax.forces`) acts on the relative x, y displacements of its node(s):
the port matrix ``U`` maps the free DOFs to them (``U^T q``), and ``U F`` maps the element forces
back. Here: validation and port matrices of element sequences, the consistent gravity load
``f_g = M r_g``, constant load vectors, and the evaluation of element forces and clearance ratios
(elements of identical structure by one ``vmap``). Used by the equilibrium, the linearisation
and the transient integrators alike.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ...forces.linear import ForceElement

__all__ = ["port_matrix", "gravity_vector", "gravity_load", "load_vector", "element_forces", "check_elements",
           "clearance_ratios", "length_scale", "translation_masks", "element_states", "element_forces_stateful"]


def check_elements(rotor, elements, where="elements"):
    """Validate a sequence of force elements against a rotor (outside jit); returns a tuple."""
    elements = tuple(elements)
    for i, e in enumerate(elements):
        if not isinstance(e, ForceElement) or not callable(getattr(e, "force", None)):
            raise ValueError(f"{where}[{i}]: expected a force element (rotorjax.forces), got {type(e).__name__}")
    port_matrix(rotor, elements, where)
    return elements


def port_matrix(rotor, elements, where="elements"):
    """(n_dof, 2 n_elements) numpy matrix ``U`` with ``U^T q`` = element (relative) displacements.

    Columns ``2e, 2e+1`` hold +1 at the x, y DOFs of ``node`` and -1 at those of ``node2``.
    """
    U = np.zeros((rotor.n_dof, 2 * len(elements)))
    for e, el in enumerate(elements):
        for j, dof in enumerate(("x", "y")):
            for node, sgn, what in ((el.node, 1.0, "node"), (getattr(el, "node2", None), -1.0, "node2")):
                if node is None:
                    continue
                try:
                    U[rotor.dof_index(node, dof), 2 * e + j] += sgn
                except ValueError as exc:
                    raise ValueError(f"{where}[{e}] ({type(el).__name__}).{what}: {exc}") from None
    return U


def translation_masks(rotor):
    """Float masks of the free DOFs that are x and y translations (nodes and supports)."""
    n = rotor.n_nodes
    g = np.asarray(rotor.topology.free)
    node = g < 4 * n
    mx = np.where(node, g % 4 == 0, (g - 4 * n) % 2 == 0)
    my = np.where(node, g % 4 == 1, (g - 4 * n) % 2 == 1)
    return mx.astype(float), my.astype(float)


def gravity_vector(gravity):
    """``(gx, gy)`` [m/s^2]: None -> 0; a scalar ``g`` -> ``(0, -g)`` (y up); a 2-vector as given."""
    if gravity is None:
        return jnp.zeros(2)
    g = jnp.asarray(gravity, dtype=float)
    if g.ndim == 0:
        return jnp.stack([0.0 * g, -g])
    if g.shape != (2,):
        raise ValueError(f"gravity: expected a scalar g (acting along -y) or (gx, gy), got shape {g.shape}")
    return g


def gravity_load(rotor, M, gravity):
    """Consistent gravity load ``M r_g`` on the free DOFs (``M`` the assembled mass matrix)."""
    g = gravity_vector(gravity)
    mx, my = translation_masks(rotor)
    return M @ (g[0] * jnp.asarray(mx) + g[1] * jnp.asarray(my))


def load_vector(rotor, loads):
    """Constant loads: None, a list of ``(node, dof, value)``, or a vector on the free DOFs."""
    if loads is None:
        return jnp.zeros(rotor.n_dof)
    if isinstance(loads, (list, tuple)) and (len(loads) == 0 or isinstance(loads[0], (list, tuple))):
        f = np.zeros(rotor.n_dof)
        for i, item in enumerate(loads):
            try:
                node, dof, val = item
            except (TypeError, ValueError):
                raise ValueError(f"loads[{i}]: expected (node, dof, value), got {item!r}") from None
            f[rotor.dof_index(node, dof)] += float(val)
        return jnp.asarray(f)
    f = jnp.asarray(loads, dtype=float)
    if f.shape != (rotor.n_dof,):
        raise ValueError(f"loads: expected a list of (node, dof, value) or a vector of {rotor.n_dof} values, "
                         f"got shape {f.shape}")
    return f


def _groups(elements):
    """Indices of elements grouped by pytree structure and leaf shapes (each group is evaluated by one vmap)."""
    groups = {}
    for i, e in enumerate(elements):
        leaves, tdef = jax.tree_util.tree_flatten(_anonymous(e))
        key = (tdef, tuple(jnp.shape(x) for x in leaves))
        groups.setdefault(key, []).append(i)
    return list(groups.values())


def _anonymous(e):
    """``e`` with its node indices (static, unused by ``force``) normalised, so equal elements share a structure."""
    if not hasattr(e, "replace"):
        return e
    ch = {"node": 0}
    if getattr(e, "node2", None) is not None:
        ch["node2"] = 1
    if hasattr(e, "name"):
        ch["name"] = ""
    try:
        return e.replace(**ch)
    except TypeError:
        return e


def _map_elements_tree(elements, fn, *per_element):
    """``fn(element, *args_i)`` for every element (pytree results), vmapped within groups of identical structure.

    ``per_element``: sequences indexed by element (an array's rows, or a tuple of pytrees). Returns the list
    of results in element order.
    """
    out = [None] * len(elements)
    for idx in _groups(elements):
        if len(idx) == 1:
            i = idx[0]
            out[i] = fn(elements[i], *(a[i] for a in per_element))
            continue
        stacked = jax.tree_util.tree_map(lambda *xs: jnp.stack([jnp.asarray(x, float) for x in xs]),
                                         *[_anonymous(elements[i]) for i in idx])
        args = [jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *[a[i] for i in idx]) for a in per_element]
        res = jax.vmap(fn)(stacked, *args)
        for j, i in enumerate(idx):
            out[i] = jax.tree_util.tree_map(lambda r: r[j], res)
    return out


def _map_elements(elements, fn, *per_element):
    """``fn(element, *args_i)`` for every element, vmapped within groups of identical structure; stacked in order."""
    return jnp.stack(_map_elements_tree(elements, fn, *per_element))


def element_forces(elements, dp, vp, speed, t, angle=None):
    """Stacked forces (2 n_e,) of ``elements`` from stacked port displacements/velocities.

    Elements of identical structure are evaluated by one ``vmap`` (one compiled kernel).
    """
    if not elements:
        return jnp.zeros(0)
    d, v = dp.reshape(-1, 2), vp.reshape(-1, 2)
    return _map_elements(elements, lambda e, di, vi: e.force(di, vi, speed, t, angle), d, v).reshape(-1)


def element_states(elements, dp, vp, speed, t, angle=None):
    """Tuple of the elements' warm starts (:meth:`ForceElement.initial_state`) at stacked port states."""
    if not elements:
        return ()
    d, v = dp.reshape(-1, 2), vp.reshape(-1, 2)
    return tuple(_map_elements_tree(elements, lambda e, di, vi: e.initial_state(di, vi, speed, t, angle), d, v))


def element_forces_stateful(elements, dp, vp, speed, t, angle, states):
    """``(F, states1)``: stacked forces (2 n_e,) from warm starts ``states`` (:func:`element_states`), new starts."""
    if not elements:
        return jnp.zeros(0), ()
    d, v = dp.reshape(-1, 2), vp.reshape(-1, 2)
    res = _map_elements_tree(elements, lambda e, di, vi, si: e.stateful_force(di, vi, speed, t, angle, si),
                             d, v, tuple(states))
    return jnp.stack([f for f, _ in res]).reshape(-1), tuple(s for _, s in res)


def clearance_ratios(elements, dp):
    """(n_e,) clearance ratios of ``elements`` at stacked port displacements."""
    if not elements:
        return jnp.zeros(0)
    return _map_elements(elements, lambda e, di: jnp.asarray(e.clearance_ratio(di), float), dp.reshape(-1, 2))


def length_scale(elements):
    """Smallest element length scale (clearance) [m]; 1e-6 without elements."""
    if not elements:
        return jnp.asarray(1e-6)
    return jnp.min(jnp.stack([jnp.asarray(e.length_scale(), float) for e in elements]))
