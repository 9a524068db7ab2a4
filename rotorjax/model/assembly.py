"""Global matrices by one precomputed-index scatter per element kind.

``assemble(rotor, speed)`` lifts the pure element kernels (shaft, disk, bearing,
nodal) to the whole system: kernels are ``vmap``-ed over the elements of one
kind and their entries scattered with index arrays computed once from the static
topology.  The equations of motion are

    M q'' + (C(Omega) + Omega G) q' + K(Omega) q = f

with ``G`` already scaled by each shaft's speed ratio and ``K(Omega)`` holding
the speed-dependent bearings and the circulatory internal-damping terms.
"""
from __future__ import annotations

import functools

import numpy as np
import jax
import jax.numpy as jnp

from .._config import fast_compile_jit, require_x64
from .._pytree import Leaf, PyTree, pytree_dataclass
from .bearing import bearing_blocks
from .disk import disk_matrices
from .shaft import element_matrices

from .rotor import Rotor

__all__ = ["System", "assemble", "assemble_parts", "bearing_port_matrix",
           # internal building blocks of the analyses (not re-exported by rotorjax.model)
           "index_maps", "port_bearing_blocks"]


@pytree_dataclass
class System(PyTree):
    """Assembled system matrices on the free DOFs at one speed.

    Attributes
    ----------
    M : (n, n) mass
    C : (n, n) damping at this speed (bearings, supports, internal viscous damping); without gyroscopics
    G : (n, n) gyroscopic matrix per unit reference speed (speed ratios included)
    K : (n, n) stiffness at this speed (shaft, bearings, nodal, circulatory terms)
    speed : float, reference speed [rad/s]
    """

    M: Leaf
    C: Leaf
    G: Leaf
    K: Leaf
    speed: Leaf

    @property
    def damping(self):
        """Total velocity matrix ``C + Omega G``."""
        return self.C + self.speed * self.G


@functools.lru_cache(maxsize=64)
def index_maps(topo):
    """Static scatter indices (numpy) for a topology; cached per hashable topology.

    Internal (used by the analyses' own assemblies): a dict of ``edofs`` (n_el, 8) element DOFs, ``ddofs`` and
    ``ndofs`` (4 DOFs of each disk and nodal element), ``bj``/``bo`` (journal and other-side x, y DOFs of each
    bearing, -1 for ground), ``sdofs`` (support DOFs), ``free`` (kept DOFs) and ``n_all``.
    """
    el = np.asarray(topo.element_nodes, dtype=int)
    edofs = (4 * el[:, None] + np.arange(8)[None, :])                     # (n_el, 8)
    dn = np.asarray(topo.disk_nodes, dtype=int)
    ddofs = 4 * dn[:, None] + np.arange(4)[None, :]
    nn = np.asarray(topo.nodal_nodes, dtype=int)
    ndofs = 4 * nn[:, None] + np.arange(4)[None, :]
    base_s = 4 * topo.n_nodes
    # bearing: 4 "ports": journal (x, y) and the other side (node2, support, or ground=-1)
    bj, bo = [], []
    for node, node2, s in topo.bearing_nodes:
        bj.append([4 * node, 4 * node + 1])
        if node2 >= 0:
            bo.append([4 * node2, 4 * node2 + 1])
        elif s >= 0:
            bo.append([base_s + 2 * s, base_s + 2 * s + 1])
        else:
            bo.append([-1, -1])
    sdofs = base_s + 2 * np.arange(topo.n_supports)[:, None] + np.arange(2)[None, :]
    return dict(edofs=edofs, ddofs=ddofs, ndofs=ndofs, bj=np.asarray(bj, dtype=int).reshape(-1, 2),
                bo=np.asarray(bo, dtype=int).reshape(-1, 2), sdofs=sdofs.reshape(-1, 2),
                free=np.asarray(topo.free, dtype=int), n_all=topo.n_dof_all)


def _scatter(n, dofs, blocks):
    """Sum ``blocks[e]`` (d x d) into an (n, n) matrix at ``dofs[e]``; DOF -1 is ground (dropped)."""
    if dofs.shape[0] == 0:
        return jnp.zeros((n, n))
    dofs = np.asarray(dofs)
    keep = dofs >= 0
    r = np.broadcast_to(dofs[:, :, None], blocks.shape)
    c = np.broadcast_to(dofs[:, None, :], blocks.shape)
    mask = keep[:, :, None] & keep[:, None, :]
    return jnp.zeros((n, n)).at[r[mask], c[mask]].add(blocks[mask])


_PORTS = np.array([[1.0, -1.0], [-1.0, 1.0]])   # journal minus other side (ground, node2 or support)


def _port_blocks(A):
    """(n_b, 2, 2) bearing matrices to (n_b, 4, 4) blocks on [journal x, y, other x, y]."""
    return jnp.kron(jnp.asarray(_PORTS), A)


def port_bearing_blocks(bearings, speed):
    """(n_b, 4, 4) stiffness and damping blocks on [journal x, y, other x, y] (one vmapped kernel).

    Internal: the bearing coefficients of :func:`rotorjax.model.bearing.bearing_blocks` placed on the bearing
    ports ``index_maps(topology)["bj"], ["bo"]``."""
    if not len(bearings):
        z = jnp.zeros((0, 4, 4))
        return z, z
    K, C, _ = bearing_blocks(bearings, speed)
    return _port_blocks(K), _port_blocks(C)




def _bearing_mass_blocks(bearings, speed):
    """(n_b, 4, 4) bearing mass (fluid-inertia) blocks on the bearing ports."""
    if not len(bearings):
        return jnp.zeros((0, 4, 4))
    return _port_blocks(bearing_blocks(bearings, speed)[2])


def _bearing_ports(idx):
    return np.concatenate([idx["bj"], idx["bo"]], axis=1)


def _element_matrices(s):
    """Element matrices of all shaft elements: one vmapped kernel, uniform and tapered alike
    (:func:`rotorjax.model.shaft.element_matrices`, exact Gauss quadrature of the varying section)."""
    return jax.vmap(element_matrices)(
        s.L, s.outer_diameter, s.inner_diameter, s.outer_diameter + s.outer_taper, s.inner_diameter + s.inner_taper,
        s.E, s.G, s.rho, s.added_mass, s.axial_force, s.torque,
        s.shear, s.rotary_inertia, s.gyroscopic, s.inertia, s.hutchinson)


def assemble_parts(rotor: "Rotor", speed: float | jax.Array | None = None) -> dict[str, jax.Array]:
    """Speed-independent parts of the model on all DOFs (before removing fixed ones).

    Parameters
    ----------
    rotor : Rotor
    speed : float, optional
        Speed [rad/s] at which tabulated bearing mass coefficients are evaluated. Without it, a rotor
        with tabulated (speed-dependent) bearing masses is refused: its mass matrix has no
        speed-independent part.

    Returns
    -------
    dict
        ``M``, ``K0`` (shaft + nodal + supports stiffness), ``C0`` (internal
        viscous + nodal + supports damping), ``G`` (speed ratios applied),
        ``Kc1`` (circulatory stiffness per unit reference speed, internal viscous
        damping), ``Kh`` (speed-independent hysteretic circulatory stiffness; its
        sign follows each shaft's spin direction).
    """
    topo = rotor.topology
    idx = index_maps(topo)
    n = idx["n_all"]
    s = rotor.shaft
    mats = _element_matrices(s)
    ratio_el = rotor.speed_ratios[np.asarray(topo.element_shaft, dtype=int)]
    ed = idx["edofs"]
    M = _scatter(n, ed, mats["M"])
    K = _scatter(n, ed, mats["K"])
    G = _scatter(n, ed, ratio_el[:, None, None] * mats["G"])
    C = _scatter(n, ed, s.eta_v[:, None, None] * mats["Kbs"]
                 + s.rayleigh_alpha[:, None, None] * mats["M"] + s.rayleigh_beta[:, None, None] * mats["K"])
    Kc1 = _scatter(n, ed, (ratio_el * s.eta_v)[:, None, None] * mats["Kskew"])
    # hysteretic: equivalent circulatory coefficient eta_h / sqrt(1 + eta_h^2)  (Hassan 2000 eq. 3.55)
    h = jnp.sign(ratio_el) * s.eta_h / jnp.sqrt(1.0 + s.eta_h**2)
    Kh = _scatter(n, ed, h[:, None, None] * mats["Kskew"])
    if len(topo.disk_nodes):
        Md, Gd = jax.vmap(disk_matrices)(rotor.disks.m, rotor.disks.Id, rotor.disks.Ip)
        ratio_d = rotor.speed_ratios[np.asarray([topo.node_shaft[k] for k in topo.disk_nodes], dtype=int)]
        M = M + _scatter(n, idx["ddofs"], Md)
        G = G + _scatter(n, idx["ddofs"], ratio_d[:, None, None] * Gd)
    if len(topo.nodal_nodes):
        M = M + _scatter(n, idx["ndofs"], rotor.nodal_M)
        K = K + _scatter(n, idx["ndofs"], rotor.nodal_K)
        C = C + _scatter(n, idx["ndofs"], rotor.nodal_C)
    sp = rotor.supports
    if topo.n_supports:
        diag = jax.vmap(lambda a, b: jnp.diag(jnp.stack([a, b])))
        M = M + _scatter(n, idx["sdofs"], diag(sp.m, sp.m))
        K = K + _scatter(n, idx["sdofs"], diag(sp.kxx, sp.kyy))
        C = C + _scatter(n, idx["sdofs"], diag(sp.cxx, sp.cyy))
    if len(rotor.bearings):
        if speed is None and rotor.bearings.mass_varies:
            raise ValueError("assemble_parts: the rotor has tabulated (speed-dependent) bearing mass coefficients "
                             "(Bearing.mxx ... myy); this analysis needs a speed-independent mass matrix. Use "
                             "constant mass coefficients, or an analysis built on assemble(rotor, speed).")
        M = M + _scatter(n, _bearing_ports(idx), _bearing_mass_blocks(rotor.bearings, 0.0 if speed is None else speed))
    return dict(M=M, K0=K, C0=C, G=G, Kc1=Kc1, Kh=Kh)


def bearing_matrices(rotor, speed):
    """Bearing stiffness and damping on all DOFs at ``speed`` (n_all x n_all each)."""
    idx = index_maps(rotor.topology)
    Kb, Cb = port_bearing_blocks(rotor.bearings, speed)
    ports = _bearing_ports(idx)
    n = idx["n_all"]
    return _scatter(n, ports, Kb), _scatter(n, ports, Cb)


def _free(A, free):
    return A[np.ix_(free, free)]


def _assemble(rotor, speed):
    p = assemble_parts(rotor, speed)
    Kb, Cb = bearing_matrices(rotor, speed)
    free = index_maps(rotor.topology)["free"]
    K = p["K0"] + Kb + speed * p["Kc1"] + p["Kh"]
    C = p["C0"] + Cb
    return System(M=_free(p["M"], free), C=_free(C, free), G=_free(p["G"], free), K=_free(K, free),
                  speed=speed)


_assemble_jit = fast_compile_jit(_assemble, run_once=True)


def assemble(rotor: "Rotor", speed: float | jax.Array = 0.0) -> System:
    """Assemble ``System(M, C, G, K)`` on the free DOFs at reference speed ``speed`` [rad/s].

    Parameters
    ----------
    rotor : Rotor
    speed : float
        Reference (shaft 0) speed [rad/s]; traced.

    Returns
    -------
    System

    Notes
    -----
    Compiled with ``jax.jit`` (one compilation per topology); traceable inside
    other transformations. Bearing mass coefficients (tabulated ones too) enter ``M`` at ``speed``.

    Raises
    ------
    RuntimeError
        If JAX's float64 mode is off.
    """
    require_x64()
    return _assemble_jit(rotor, jnp.asarray(speed, dtype=jnp.float64))


def bearing_port_matrix(rotor):
    """(4 nb, n_free) selection of bearing port displacements (ground/fixed rows zero)."""
    idx = index_maps(rotor.topology)
    free = {g: i for i, g in enumerate(idx["free"])}
    ports = np.concatenate([idx["bj"], idx["bo"]], axis=1).reshape(-1)
    P = np.zeros((ports.size, len(idx["free"])))
    for r, g in enumerate(ports):
        if g >= 0 and g in free:
            P[r, free[g]] = 1.0
    return P
