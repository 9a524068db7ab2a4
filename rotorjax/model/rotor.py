"""The rotor model: static topology beside traced parameters.

A :class:`Rotor` is a pytree.  Its static part (node count, which element joins
which nodes, where disks and bearings sit, which DOFs are fixed, the DOF map) is
hashable metadata; every number (lengths, diameters, material constants, disk
inertias, bearing coefficients, speed ratios) is a traced leaf, so ``jax.grad``,
``jax.vmap`` and ``jax.jit`` work through any of them.  Changing topology
recompiles; changing numbers does not.
"""
from __future__ import annotations

import dataclasses
from typing import NamedTuple, Sequence

import numpy as np
import jax
import jax.numpy as jnp

from .._config import require_x64
from .._pytree import Leaf, PyTree, pytree_dataclass, static_field
from .._validate import check, finite, host_f64, integer, is_traced, real
from .bearing import (COEFFICIENTS, Bearing, BearingParams, SupportParams, _pad_table, stack_bearings,
                      stack_supports, warn_duplicates)
from .disk import Disk
from .nodal import NodalElement
from .shaft import ShaftElement, section_area_mean

__all__ = ["Rotor", "ShaftParams", "DiskParams", "Topology", "Names", "DOF_NAMES", "node_positions"]

DOF_NAMES = ("x", "y", "alpha", "beta")


@pytree_dataclass
class ShaftParams(PyTree):
    """Shaft-element parameters stacked over elements (each field shape ``(n_elements,)``)."""

    L: Leaf
    outer_diameter: Leaf
    inner_diameter: Leaf
    E: Leaf
    G: Leaf
    rho: Leaf
    added_mass: Leaf
    axial_force: Leaf
    torque: Leaf
    eta_v: Leaf
    eta_h: Leaf
    shear: Leaf
    rotary_inertia: Leaf
    gyroscopic: Leaf
    inertia: Leaf
    # tapered elements (Genta & Gugliotta 1988): right-node minus left-node diameters, zero for a uniform element,
    # so that replacing ``outer_diameter`` moves both ends; element proportional damping; Hutchinson's shear flag
    outer_taper: Leaf = None  # type: ignore[assignment]
    inner_taper: Leaf = None  # type: ignore[assignment]
    rayleigh_alpha: Leaf = None  # type: ignore[assignment]
    rayleigh_beta: Leaf = None  # type: ignore[assignment]
    hutchinson: Leaf = None  # type: ignore[assignment]


@pytree_dataclass
class DiskParams(PyTree):
    """Disk parameters stacked over disks (shape ``(n_disks,)``)."""

    m: Leaf
    Id: Leaf
    Ip: Leaf


@pytree_dataclass
class Topology(PyTree):
    """Hashable static topology of a rotor (never traced).

    ``node_position`` is the build-time axial layout, kept only for drawing: it takes no part in
    equality or hashing (rotors that differ only in lengths share every compiled program) and is
    ``None`` for rotors built under a transformation; :attr:`Rotor.nodes_pos` follows the traced
    element lengths.
    """

    n_nodes: int
    element_nodes: tuple      # (n_el,) left node of each element
    element_shaft: tuple      # (n_el,) shaft index of each element
    node_shaft: tuple         # (n_nodes,) shaft index of each node
    disk_nodes: tuple
    bearing_nodes: tuple      # (node, node2 or -1, support index or -1)
    nodal_nodes: tuple
    n_supports: int
    fixed: tuple              # global DOF indices removed from the model
    n_dof_all: int            # 4 n_nodes + 2 n_supports
    free: tuple               # retained global DOF indices
    node_position: tuple | None = dataclasses.field(default=None, compare=False)


class Names(NamedTuple):
    """Labels of a rotor's disks and bearings (static)."""

    disks: tuple = ()
    bearings: tuple = ()


def node_positions(topology: Topology, L: jax.Array) -> jax.Array:
    """Axial node positions [m] from the element lengths ``L`` (traceable): a cumulative sum per shaft.

    Each shaft starts at 0. Returns an ``(n_nodes,)`` array.
    """
    left = np.asarray(topology.element_nodes, dtype=int)
    esh = np.asarray(topology.element_shaft, dtype=int)
    nsh = np.asarray(topology.node_shaft, dtype=int)
    k = np.arange(topology.n_nodes)
    # layered elements (several on one node pair) count once
    first = np.array([not any((esh[j], left[j]) == (esh[i], left[i]) for j in range(i)) for i in range(left.size)],
                     dtype=bool)
    A = (nsh[:, None] == esh[None, :]) & (left[None, :] < k[:, None]) & first[None, :]      # (n_nodes, n_el)
    if is_traced(L):
        return jnp.asarray(A, dtype=jnp.float64) @ jnp.asarray(L, dtype=jnp.float64)
    return host_f64(A.astype(np.float64) @ np.asarray(L, dtype=np.float64))


def _mean_area(s):
    """Mean section area (volume / length) of each element, tapered ones included."""
    return section_area_mean(s.outer_diameter, s.inner_diameter, s.outer_diameter + s.outer_taper,
                             s.inner_diameter + s.inner_taper)


def _stack(vals):
    """Stack scalars (concrete or traced) into a float64 array (n,)."""
    return host_f64(list(vals))


@pytree_dataclass
class Rotor(PyTree):
    """A rotor-bearing model.

    Parameters
    ----------
    elements : sequence of ShaftElement
        Shaft elements. Nodes are numbered along each shaft; elements without an
        explicit ``n`` follow the previous element of their shaft.
    disks : sequence of Disk
    bearings : sequence of Bearing
        Two bearings on one journal (same node and other side) are allowed, and add, with a warning.
    nodal : sequence of NodalElement
        Point masses, 4x4 springs, magnetic pull.
    fixed : sequence of (node, dof)
        DOFs removed from the model (rigid constraints), ``node`` an integer, ``dof`` one of
        ``'x', 'y', 'alpha', 'beta'``.
    speed_ratios : sequence of float, optional
        Speed of each shaft divided by the reference speed (negative for
        counter-rotation, zero refused; default 1 for every shaft). Gyroscopic
        and internal damping terms of a shaft and its disks are scaled by its speed.

    Attributes
    ----------
    shaft : ShaftParams
        Element parameters stacked over elements, each ``(n_elements,)``.
    disks : DiskParams
        Disk parameters, each ``(n_disks,)``.
    bearings : BearingParams
        The 12 coefficients of every bearing, each ``(n_bearings, n_table)``, with their speeds.
    supports : SupportParams
        Pedestal parameters, each ``(n_supports,)``.
    nodal_K, nodal_C, nodal_M : (n_nodal, 4, 4) arrays
    speed_ratios : (n_shafts,) array
    topology : Topology (static)
    names : Names (static)
        ``names.disks`` and ``names.bearings``.

    Raises
    ------
    ValueError
        For invalid parts, among them a bearing with ``node2`` whose two nodes
        lie on the same shaft (an inter-shaft bearing must join two shafts).
    RuntimeError
        If JAX's float64 mode is off (``rotorjax._config.require_x64``).

    Notes
    -----
    The constructor is traceable: every number may be a tracer (build the rotor inside
    ``jit``/``grad``/``vmap``); structure (node numbers, counts, flags, table lengths) is static
    and changing it recompiles. Value checks on traced numbers run at run time
    (:mod:`rotorjax._validate`). :meth:`with_shaft`, :meth:`with_disks` and :meth:`with_bearing`
    change numbers of a built rotor.
    """

    shaft: ShaftParams
    disks: DiskParams
    bearings: BearingParams
    supports: SupportParams
    nodal_K: Leaf
    nodal_C: Leaf
    nodal_M: Leaf
    speed_ratios: Leaf
    topology: Topology = static_field()
    names: Names = static_field(default=Names())

    def __init__(self, elements: Sequence[ShaftElement], disks: Sequence[Disk] = (), bearings: Sequence[Bearing] = (),
                 nodal: Sequence[NodalElement] = (), fixed: Sequence[tuple[int, str]] = (),
                 speed_ratios: Sequence[float] | jax.Array | None = None):
        require_x64()
        fields = _build(list(elements), list(disks), list(bearings), list(nodal), list(fixed), speed_ratios)
        for k, v in fields.items():
            object.__setattr__(self, k, v)

    @classmethod
    def build(cls, elements, disks=(), bearings=(), nodal=(), fixed=(), speed_ratios=None):
        """Same as ``Rotor(elements, disks, bearings, nodal, fixed, speed_ratios)``."""
        return cls(elements, disks, bearings, nodal, fixed, speed_ratios)

    # ------------------------------------------------------------- properties
    @property
    def n_nodes(self):
        """Number of nodes."""
        return self.topology.n_nodes

    @property
    def n_elements(self):
        """Number of shaft elements."""
        return len(self.topology.element_nodes)

    @property
    def n_dof(self):
        """Number of retained (free) DOFs of the assembled model."""
        return len(self.topology.free)

    @property
    def n_shafts(self):
        """Number of shafts."""
        return int(max(self.topology.element_shaft)) + 1

    @property
    def n_bearings(self):
        """Number of bearings."""
        return len(self.topology.bearing_nodes)

    @property
    def nodes_pos(self):
        """Axial position [m] of each node, ``(n_nodes,)``, from the (traced) element lengths (each shaft from 0)."""
        return node_positions(self.topology, self.shaft.L)

    def dof_index(self, node, dof):
        """Index of ``(node, dof)`` in the assembled (free-DOF) vectors.

        Parameters
        ----------
        node : int
        dof : {'x', 'y', 'alpha', 'beta'}

        Raises
        ------
        ValueError
            If the node does not exist, the DOF name is unknown, or the DOF is fixed.
        """
        if not (isinstance(node, (int, np.integer)) and 0 <= node < self.n_nodes):
            raise ValueError(f"dof_index: node {node!r} does not exist (nodes 0..{self.n_nodes - 1})")
        if dof not in DOF_NAMES:
            raise ValueError(f"dof_index: unknown DOF {dof!r}; use one of {DOF_NAMES}")
        g = 4 * node + DOF_NAMES.index(dof)
        try:
            return self.topology.free.index(g)
        except ValueError:
            raise ValueError(f"dof_index: DOF {dof!r} of node {node} is fixed") from None

    @property
    def mass(self):
        """Total mass [kg]: shaft (with added mass), disks and nodal point masses."""
        s = self.shaft
        A = _mean_area(s)
        return (jnp.sum(s.inertia * (s.rho * A + s.added_mass) * s.L) + jnp.sum(self.disks.m)
                + jnp.sum(self.nodal_M[:, 0, 0]))

    @property
    def shaft_mass(self):
        """Mass of the shaft elements [kg] (structural and added)."""
        s = self.shaft
        A = _mean_area(s)
        return jnp.sum(s.inertia * (s.rho * A + s.added_mass) * s.L)

    # ---------------------------------------------------- traced replacements
    def with_shaft(self, **changes):
        """Copy with shaft-element parameter arrays replaced (e.g. ``outer_diameter=d``)."""
        r = self.replace(shaft=self.shaft.replace(**changes))
        if "L" in changes:
            pos = None if is_traced(changes["L"]) else tuple(np.asarray(r.nodes_pos).tolist())
            r = r.replace(topology=dataclasses.replace(self.topology, node_position=pos))
        return r

    def with_disks(self, **changes):
        """Copy with disk parameter arrays (``m``, ``Id``, ``Ip``) replaced."""
        return self.replace(disks=self.disks.replace(**changes))

    def bearing(self, i):
        """Bearing ``i`` as a :class:`Bearing` (its current, possibly traced, numbers; no support)."""
        i = self._bearing_index("bearing", i)
        node, node2, _ = self.topology.bearing_nodes[i]
        row = self.bearings.row(i)
        b = object.__new__(Bearing)
        vals = dict(row, node=node, node2=None if node2 < 0 else node2, support=None,
                    name=self.names.bearings[i] if self.names.bearings else "")
        for f in dataclasses.fields(Bearing):
            object.__setattr__(b, f.name, vals[f.name])
        return b

    def _bearing_index(self, where, i):
        nb = self.n_bearings
        i = integer(f"{where}.i", i)
        if not i < nb:
            raise ValueError(f"{where}: bearing {i} does not exist (the rotor has {nb} bearing(s), 0..{nb - 1})")
        return i

    def with_bearing(self, i, **changes):
        """Copy with numbers of bearing ``i`` replaced (e.g. ``kxx=k``), validated like :class:`Bearing`.

        Any of the 12 coefficients, ``speeds`` (a new table, or ``None`` for constant coefficients) and
        ``interpolation`` may change; the nodes, support and name are topology.
        """
        i = self._bearing_index("with_bearing", i)
        allowed = set(COEFFICIENTS) | {"speeds", "interpolation"}
        for k in changes:
            if k not in allowed:
                raise ValueError(f"with_bearing: unknown or structural bearing field {k!r}; "
                                 f"change one of {sorted(allowed)}")
        if set(changes) <= set(COEFFICIENTS):
            fast = self._with_bearing_values(i, changes)
            if fast is not None:
                return fast
        b = self.bearing(i)
        vals = {f.name: getattr(b, f.name) for f in dataclasses.fields(Bearing)}
        if "speeds" in changes and changes["speeds"] is None:
            vals.update({f: v[0] for f, v in vals.items() if f in COEFFICIENTS and np.ndim(v) == 1})
        for f in [f for f in COEFFICIENTS if f not in changes and np.ndim(vals[f]) == 1]:
            if "speeds" in changes and changes["speeds"] is not None and \
                    np.shape(changes["speeds"]) != np.shape(vals[f]):
                raise ValueError(f"with_bearing: new speeds have {np.shape(changes['speeds'])[0]} values but "
                                 f"the table of {f} has {np.shape(vals[f])[0]}; give {f} as well")
        vals.update(changes)
        nb = Bearing(**vals)        # validates (concrete now, traced at run time)
        rows = [self.bearings.row(j) for j in range(self.n_bearings)]
        rows[i] = {**{f: getattr(nb, f) for f in COEFFICIENTS}, "speeds": nb.speeds,
                   "interpolation": nb.interpolation}
        return self.replace(bearings=stack_bearings(rows))

    def _with_bearing_values(self, i, changes):
        """Coefficient values of bearing ``i`` set in place (same layout), validated as :class:`Bearing` does.

        Returns None when a change alters the layout (a new table), for the general path.
        """
        bp = self.bearings
        n, T = bp.count[i], bp.n_table
        ch = {}
        for f, v in changes.items():
            v = finite(f"Bearing.{f}", real(f"Bearing.{f}", v, ndim=(0, 1)))
            if v.ndim == 1:
                if n == 1:
                    raise ValueError(f"Bearing.{f}: a table of {v.shape[0]} values needs Bearing.speeds")
                if v.shape[0] != n:
                    raise ValueError(f"Bearing.{f}: table has {v.shape[0]} values but speeds has {n}")
                if f[0] == "m" and not bp.mass_table[i]:
                    return None
            if f in ("cxx", "cyy"):
                check(f"Bearing.{f}", v, lambda xp, c: c >= 0, "direct damping must be non-negative")
            ch[f] = getattr(bp, f).at[i].set(_pad_table(v, n, T))
        return self.replace(bearings=bp.replace(**ch))

    def with_speed_ratios(self, ratios):
        """Copy with the shafts' speed ratios replaced."""
        return self.replace(speed_ratios=jnp.asarray(ratios, dtype=float))


def _build(elements, disks, bearings, nodal, fixed, speed_ratios):
    """Validate the parts and lay out the model (the body of ``Rotor.__init__``)."""
    if not elements:
        raise ValueError("Rotor.elements: a rotor needs at least one shaft element")
    for i, e in enumerate(elements):
        if not isinstance(e, ShaftElement):
            raise ValueError(f"Rotor.elements[{i}]: expected a ShaftElement, got {type(e).__name__}")
    # --- node numbering, shaft by shaft
    n_shafts = max(e.shaft for e in elements) + 1
    used = set(e.shaft for e in elements)
    if used != set(range(n_shafts)):
        raise ValueError(f"Rotor.elements: shaft indices must be 0..{n_shafts - 1} without gaps, got {sorted(used)}")
    left, nxt, next_free = [], {}, 0
    for i, e in enumerate(elements):
        if e.n is not None:
            n = int(e.n)
        elif e.shaft in nxt:
            n = nxt[e.shaft]
        else:
            n = next_free if e.shaft == 0 or not left else max(max(left) + 2, next_free)
        left.append(n)
        nxt[e.shaft] = n + 1
        next_free = max(next_free, n + 2)
    for sh in range(n_shafts):
        ln = sorted(n for n, e in zip(left, elements) if e.shaft == sh)
        # several elements on one node pair (explicit n, equal lengths) are layers whose matrices add
        for k in set(ln):
            lay = [e for n, e in zip(left, elements) if e.shaft == sh and n == k]
            if len(lay) > 1 and (any(e.n is None for e in lay)
                                 or (not is_traced([e.L for e in lay]) and len({float(e.L) for e in lay}) > 1)):
                raise ValueError(f"Rotor.elements: two elements of shaft {sh} start at node {k}; layers on "
                                 f"one node pair need an explicit n and equal lengths")
        ln = sorted(set(ln))
        gaps = [b for a, b in zip(ln, ln[1:]) if b != a + 1]
        if gaps:
            raise ValueError(f"Rotor.elements: shaft {sh} is not one connected chain of elements "
                             f"(no element ends at node {gaps[0]}); give it another shaft index")
    n_nodes = max(left) + 2
    node_shaft = [-1] * n_nodes
    for i, (e, n) in enumerate(zip(elements, left)):
        for k in (n, n + 1):
            if node_shaft[k] not in (-1, e.shaft):
                raise ValueError(f"Rotor.elements[{i}]: node {k} already belongs to shaft {node_shaft[k]}")
            node_shaft[k] = e.shaft
    for k in range(n_nodes):
        if node_shaft[k] == -1:
            raise ValueError(f"Rotor.elements: node {k} is not connected to any element")
    # --- speed ratios
    if speed_ratios is None:
        speed_ratios = np.ones(n_shafts)
    speed_ratios = finite("Rotor.speed_ratios", real("Rotor.speed_ratios", speed_ratios, ndim=(0, 1)))
    speed_ratios = speed_ratios.reshape(-1)
    if speed_ratios.shape[0] != n_shafts:
        raise ValueError(f"Rotor.speed_ratios: expected {n_shafts} values (one per shaft), got {speed_ratios.shape[0]}")
    zero = "" if is_traced(speed_ratios) else \
        f" (shaft {int(np.flatnonzero(np.asarray(speed_ratios) == 0)[0]) if np.any(speed_ratios == 0) else 0}"
    check("Rotor.speed_ratios", speed_ratios, lambda xp, r: r != 0,
          f"a speed ratio of zero is not allowed{zero or ' (that shaft'} would not turn)")

    def check_node(what, node):
        if node is None or isinstance(node, (bool, np.bool_)) or not isinstance(node, (int, np.integer)) \
                or not (0 <= node < n_nodes):
            raise ValueError(f"{what}: node {node!r} does not exist (the model has nodes 0..{n_nodes - 1})")

    for i, d in enumerate(disks):
        if not isinstance(d, Disk):
            raise ValueError(f"Rotor.disks[{i}]: expected a Disk, got {type(d).__name__}")
        check_node(f"Rotor.disks[{i}]", d.node)
    supports, bnodes = [], []
    for i, b in enumerate(bearings):
        if not isinstance(b, Bearing):
            raise ValueError(f"Rotor.bearings[{i}]: expected a Bearing, got {type(b).__name__}")
        check_node(f"Rotor.bearings[{i}]", b.node)
        if b.node2 is not None:
            check_node(f"Rotor.bearings[{i}].node2", b.node2)
            if node_shaft[b.node] == node_shaft[b.node2]:
                label = f" ({b.name!r})" if b.name else ""
                raise ValueError(
                    f"Rotor.bearings[{i}]{label}: an inter-shaft bearing must join two shafts, but node "
                    f"{b.node} and node2 {b.node2} both belong to shaft {node_shaft[b.node]}")
        s = -1
        if b.support is not None:
            s = len(supports)
            supports.append(b.support)
        bnodes.append((b.node, -1 if b.node2 is None else b.node2, s))
    warn_duplicates(bearings)
    for i, ne in enumerate(nodal):
        if not isinstance(ne, NodalElement):
            raise ValueError(f"Rotor.nodal[{i}]: expected a NodalElement, got {type(ne).__name__}")
        check_node(f"Rotor.nodal[{i}]", ne.node)
    fixed_idx = []
    for f in fixed:
        try:
            node, dof = f
        except (TypeError, ValueError):
            raise ValueError(f"Rotor.fixed: entries must be (node, dof) pairs, got {f!r}") from None
        node = integer("Rotor.fixed node", node)
        check_node("Rotor.fixed", node)
        if dof not in DOF_NAMES:
            raise ValueError(f"Rotor.fixed: unknown DOF {dof!r}; use one of {DOF_NAMES}")
        fixed_idx.append(4 * node + DOF_NAMES.index(dof))
    n_all = 4 * n_nodes + 2 * len(supports)
    free = tuple(i for i in range(n_all) if i not in set(fixed_idx))

    topo = Topology(
        n_nodes=n_nodes, element_nodes=tuple(left), element_shaft=tuple(e.shaft for e in elements),
        node_shaft=tuple(node_shaft), disk_nodes=tuple(d.node for d in disks),
        bearing_nodes=tuple(bnodes), nodal_nodes=tuple(n.node for n in nodal), n_supports=len(supports),
        fixed=tuple(sorted(set(fixed_idx))), n_dof_all=n_all, free=free)
    shaft = ShaftParams(
        L=_stack([e.L for e in elements]), outer_diameter=_stack([e.outer_diameter for e in elements]),
        inner_diameter=_stack([e.inner_diameter for e in elements]),
        E=_stack([e.material.E for e in elements]), G=_stack([e.material.G for e in elements]),
        rho=_stack([e.material.rho for e in elements]), added_mass=_stack([e.added_mass for e in elements]),
        axial_force=_stack([e.axial_force for e in elements]), torque=_stack([e.torque for e in elements]),
        eta_v=_stack([e.eta_v for e in elements]), eta_h=_stack([e.eta_h for e in elements]),
        shear=_stack([float(e.shear) for e in elements]),
        rotary_inertia=_stack([float(e.rotary_inertia) for e in elements]),
        gyroscopic=_stack([float(e.gyroscopic) for e in elements]),
        inertia=_stack([float(e.inertia) for e in elements]),
        outer_taper=_stack([e.outer_diameter_right - e.outer_diameter for e in elements]),
        inner_taper=_stack([e.inner_diameter_right - e.inner_diameter for e in elements]),
        rayleigh_alpha=_stack([e.rayleigh_alpha for e in elements]),
        rayleigh_beta=_stack([e.rayleigh_beta for e in elements]),
        hutchinson=_stack([float(e.shear_method == "hutchinson") for e in elements]))
    if not is_traced(shaft.L):
        topo = dataclasses.replace(topo, node_position=tuple(np.asarray(node_positions(topo, shaft.L)).tolist()))
    dp = DiskParams(m=_stack([d.m for d in disks]), Id=_stack([d.Id for d in disks]),
                    Ip=_stack([d.Ip for d in disks]))
    z4 = host_f64(np.zeros((0, 4, 4)))
    nK = host_f64([n.K for n in nodal]) if nodal else z4
    nC = host_f64([n.C for n in nodal]) if nodal else z4
    nM = host_f64([n.M for n in nodal]) if nodal else z4
    return dict(shaft=shaft, disks=dp, bearings=stack_bearings(bearings), supports=stack_supports(supports),
                nodal_K=nK, nodal_C=nC, nodal_M=nM, speed_ratios=host_f64(speed_ratios),
                topology=topo, names=Names(tuple(d.name for d in disks), tuple(b.name for b in bearings)))
