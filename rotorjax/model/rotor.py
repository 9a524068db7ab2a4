"""The rotor model: static topology beside traced parameters.

A :class:`Rotor` is a pytree.  Its static part (node count, which element joins
which nodes, where disks and bearings sit, which DOFs are fixed, the DOF map) is
hashable metadata; every number (lengths, diameters, material constants, disk
inertias, bearing coefficients, speed ratios) is a traced leaf, so ``jax.grad``,
``jax.vmap`` and ``jax.jit`` work through any of them.  Changing topology
recompiles; changing numbers does not.
"""
from __future__ import annotations

import numpy as np
import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .._validate import finite
from .bearing import Bearing
from .disk import Disk
from .nodal import NodalElement
from .shaft import ShaftElement, section_area_mean

__all__ = ["Rotor", "ShaftParams", "DiskParams", "Topology", "DOF_NAMES"]

DOF_NAMES = ("x", "y", "alpha", "beta")


@pytree_dataclass(static=())
class ShaftParams:
    """Shaft-element parameters stacked over elements (each field shape ``(n_elements,)``).

    ``outer_taper``/``inner_taper`` are right-node minus left-node diameters (zero for a
    uniform element), so that replacing ``outer_diameter`` moves both ends of an element.
    """

    L: object
    outer_diameter: object
    inner_diameter: object
    E: object
    G: object
    rho: object
    added_mass: object
    axial_force: object
    torque: object
    eta_v: object
    eta_h: object
    shear: object
    rotary_inertia: object
    gyroscopic: object
    inertia: object
    # --- ROSS interoperability (tapered elements, proportional damping, shear coefficient)
    outer_taper: object = None
    inner_taper: object = None
    rayleigh_alpha: object = None
    rayleigh_beta: object = None
    hutchinson: object = None


@pytree_dataclass(static=())
class DiskParams:
    """Disk parameters stacked over disks (shape ``(n_disks,)``)."""

    m: object
    Id: object
    Ip: object


@pytree_dataclass(static=())
class Topology:
    """Hashable static topology of a rotor (never traced)."""

    n_nodes: int
    element_nodes: tuple      # (n_el,) left node of each element
    element_shaft: tuple      # (n_el,) shaft index of each element
    node_shaft: tuple         # (n_nodes,) shaft index of each node
    node_position: tuple      # (n_nodes,) axial coordinate [m] at build time (for plots)
    disk_nodes: tuple
    bearing_nodes: tuple      # (node, node2 or -1, support index or -1)
    nodal_nodes: tuple
    n_supports: int
    fixed: tuple              # global DOF indices removed from the model
    n_dof_all: int            # 4 n_nodes + 2 n_supports
    free: tuple               # retained global DOF indices


@pytree_dataclass(static=("topology", "names"))
class Rotor:
    """A rotor-bearing model.

    Parameters
    ----------
    elements : sequence of ShaftElement
        Shaft elements. Nodes are numbered along each shaft; elements without an
        explicit ``n`` follow the previous element of their shaft.
    disks : sequence of Disk
    bearings : sequence of Bearing
    nodal : sequence of NodalElement
        Point masses, 4x4 springs, magnetic pull.
    fixed : sequence of (node, dof)
        DOFs removed from the model (rigid constraints), ``dof`` one of
        ``'x', 'y', 'alpha', 'beta'``.
    speed_ratios : sequence of float, optional
        Speed of each shaft divided by the reference speed (negative for
        counter-rotation, zero refused; default 1 for every shaft). Gyroscopic
        and internal damping terms of a shaft and its disks are scaled by its speed.

    Raises
    ------
    ValueError
        For invalid parts, among them a bearing with ``node2`` whose two nodes
        lie on the same shaft (an inter-shaft bearing must join two shafts).

    Notes
    -----
    Construct from the public constructors; inside transformed functions, change
    numbers with :meth:`with_shaft`, :meth:`with_disks`, :meth:`with_bearing`
    (these skip validation so they accept tracers).
    """

    shaft: ShaftParams
    disks: DiskParams
    bearings: tuple
    nodal_K: object
    nodal_C: object
    nodal_M: object
    speed_ratios: object
    topology: Topology
    names: tuple = ()

    # ------------------------------------------------------------------ build
    @classmethod
    def build(cls, elements, disks=(), bearings=(), nodal=(), fixed=(), speed_ratios=None):
        """Validate the parts and build the model (same as calling :class:`Rotor` with them)."""
        elements, disks, bearings, nodal = list(elements), list(disks), list(bearings), list(nodal)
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
                if len(lay) > 1 and (any(e.n is None for e in lay) or len({float(e.L) for e in lay}) > 1):
                    raise ValueError(f"Rotor.elements: two elements of shaft {sh} start at node {k}; layers on "
                                     f"one node pair need an explicit n and equal lengths")
            ln = sorted(set(ln))
            gaps = [b for a, b in zip(ln, ln[1:]) if b != a + 1]
            if gaps:
                raise ValueError(f"Rotor.elements: shaft {sh} is not one connected chain of elements "
                                 f"(no element ends at node {gaps[0]}); give it another shaft index")
        n_nodes = max(left) + 2
        node_shaft = [-1] * n_nodes
        pos = [None] * n_nodes
        for i, (e, n) in enumerate(zip(elements, left)):
            for k in (n, n + 1):
                if node_shaft[k] not in (-1, e.shaft):
                    raise ValueError(f"Rotor.elements[{i}]: node {k} already belongs to shaft {node_shaft[k]}")
                node_shaft[k] = e.shaft
            if pos[n] is None:
                pos[n] = 0.0
            pos[n + 1] = pos[n] + float(e.L)
        for k in range(n_nodes):
            if node_shaft[k] == -1:
                raise ValueError(f"Rotor.elements: node {k} is not connected to any element")
        # --- speed ratios
        if speed_ratios is None:
            speed_ratios = [1.0] * n_shafts
        speed_ratios = np.asarray(speed_ratios, dtype=float).reshape(-1)
        if speed_ratios.size != n_shafts:
            raise ValueError(f"Rotor.speed_ratios: expected {n_shafts} values (one per shaft), got {speed_ratios.size}")
        finite("Rotor.speed_ratios", speed_ratios)
        if np.any(speed_ratios == 0):
            bad = int(np.flatnonzero(speed_ratios == 0)[0])
            raise ValueError(f"Rotor.speed_ratios: a speed ratio of zero is not allowed (shaft {bad} would not "
                             f"turn), got {speed_ratios.tolist()}")

        def check_node(what, node):
            if node is None or not (0 <= node < n_nodes):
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
            check_node("Rotor.fixed", node)
            if dof not in DOF_NAMES:
                raise ValueError(f"Rotor.fixed: unknown DOF {dof!r}; use one of {DOF_NAMES}")
            fixed_idx.append(4 * node + DOF_NAMES.index(dof))
        n_all = 4 * n_nodes + 2 * len(supports)
        free = tuple(i for i in range(n_all) if i not in set(fixed_idx))

        topo = Topology(
            n_nodes=n_nodes, element_nodes=tuple(left), element_shaft=tuple(e.shaft for e in elements),
            node_shaft=tuple(node_shaft), node_position=tuple(pos), disk_nodes=tuple(d.node for d in disks),
            bearing_nodes=tuple(bnodes), nodal_nodes=tuple(n.node for n in nodal), n_supports=len(supports),
            fixed=tuple(sorted(set(fixed_idx))), n_dof_all=n_all, free=free)

        def stack(vals):
            return jnp.asarray(np.asarray([float(v) for v in vals]), dtype=float) if vals else jnp.zeros((0,))

        shaft = ShaftParams(
            L=stack([e.L for e in elements]), outer_diameter=stack([e.outer_diameter for e in elements]),
            inner_diameter=stack([e.inner_diameter for e in elements]),
            E=stack([e.material.E for e in elements]), G=stack([e.material.G for e in elements]),
            rho=stack([e.material.rho for e in elements]), added_mass=stack([e.added_mass for e in elements]),
            axial_force=stack([e.axial_force for e in elements]), torque=stack([e.torque for e in elements]),
            eta_v=stack([e.eta_v for e in elements]), eta_h=stack([e.eta_h for e in elements]),
            shear=stack([float(e.shear) for e in elements]),
            rotary_inertia=stack([float(e.rotary_inertia) for e in elements]),
            gyroscopic=stack([float(e.gyroscopic) for e in elements]),
            inertia=stack([float(e.inertia) for e in elements]),
            outer_taper=stack([e.outer_diameter_right - e.outer_diameter for e in elements]),
            inner_taper=stack([e.inner_diameter_right - e.inner_diameter for e in elements]),
            rayleigh_alpha=stack([e.rayleigh_alpha for e in elements]),
            rayleigh_beta=stack([e.rayleigh_beta for e in elements]),
            hutchinson=stack([float(e.shear_method == "hutchinson") for e in elements]))
        dp = DiskParams(m=stack([d.m for d in disks]), Id=stack([d.Id for d in disks]),
                        Ip=stack([d.Ip for d in disks]))
        brg = tuple(_bearing_leaves(b) for b in bearings)
        supp = tuple(supports)
        z4 = jnp.zeros((0, 4, 4))
        nK = jnp.stack([n.K for n in nodal]) if nodal else z4
        nC = jnp.stack([n.C for n in nodal]) if nodal else z4
        nM = jnp.stack([n.M for n in nodal]) if nodal else z4
        obj = object.__new__(cls)
        for k, v in dict(shaft=shaft, disks=dp, bearings=(brg, supp), nodal_K=nK, nodal_C=nC, nodal_M=nM,
                         speed_ratios=jnp.asarray(speed_ratios), topology=topo,
                         names=(tuple(d.name for d in disks), tuple(b.name for b in bearings))).items():
            object.__setattr__(obj, k, v)
        return obj

    def __new__(cls, elements=None, disks=(), bearings=(), nodal=(), fixed=(), speed_ratios=None, **kw):
        if kw or elements is None:
            raise TypeError("Rotor(elements, disks=(), bearings=(), nodal=(), fixed=(), speed_ratios=None)")
        return cls.build(elements, disks, bearings, nodal, fixed, speed_ratios)

    def __init__(self, *args, **kwargs):  # construction happens in __new__/build
        pass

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
    def nodes_pos(self):
        """Axial position [m] of each node (from the build-time lengths)."""
        return np.asarray(self.topology.node_position)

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
        return self.replace(shaft=self.shaft.replace(**changes))

    def with_disks(self, **changes):
        """Copy with disk parameter arrays (``m``, ``Id``, ``Ip``) replaced."""
        return self.replace(disks=self.disks.replace(**changes))

    def with_bearing(self, i, **changes):
        """Copy with coefficients of bearing ``i`` replaced (e.g. ``kxx=k``)."""
        brg, supp = self.bearings
        b = dict(brg[i])
        for k, v in changes.items():
            if k not in b:
                raise ValueError(f"with_bearing: unknown bearing field {k!r}")
            b[k] = v
        brg = brg[:i] + (b,) + brg[i + 1:]
        return self.replace(bearings=(brg, supp))

    def with_speed_ratios(self, ratios):
        """Copy with the shafts' speed ratios replaced."""
        return self.replace(speed_ratios=jnp.asarray(ratios, dtype=float))


def _mean_area(s):
    """Mean section area (volume / length) of each element, tapered ones included."""
    return section_area_mean(s.outer_diameter, s.inner_diameter, s.outer_diameter + s.outer_taper,
                             s.inner_diameter + s.inner_taper)


def _bearing_leaves(b):
    """A bearing's numbers as a dict of arrays (a pytree of traced leaves)."""
    d = {f: jnp.asarray(np.asarray(getattr(b, f), dtype=float)) for f in
         ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")}
    d["speeds"] = None if b.speeds is None else jnp.asarray(np.asarray(b.speeds, dtype=float))
    d.update({f: jnp.asarray(float(getattr(b, f))) for f in ("mxx", "mxy", "myx", "myy")})
    if b.interpolation == "pchip":
        d["pchip"] = ()     # a leafless marker: the interpolation is part of the static tree structure
    return d
