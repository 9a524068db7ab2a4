"""Seismic analysis of a rotor-bearing system (the seismic-analysis paper).

What a seismic analyst reads off a transient of a rotor on linear bearings shaken by its base
(:func:`rotorjax.analysis.base.base_motion.base_transient`): the bearing reaction forces, the peak journal
displacement against the bearing clearance and the minimum film thickness (the seismic-analysis paper, introduction: "examine
the required minimum fluid film thickness, withstand the bearing reaction forces").

Rigid-body model (the seismic-analysis paper eq. 1-5)
------------------------------------
:func:`rigid_rotor` builds the rigid rotor of the seismic-analysis paper (mass ``m``, diametral and polar moments ``Id, Ip``
about the centre of mass at ``z_G``, bearings at ``z_i``) as an ordinary :class:`rotorjax.Rotor` -- a disk at
``G`` carrying ``m, Id, Ip`` on massless (``inertia=False``) shaft elements reaching the bearings -- together
with a *rigid-body basis* ``T`` (:func:`rigid_basis`): ``x_k = x_G + (z_k - z_G) beta``, ``y_k = y_G - (z_k -
z_G) alpha``, ``alpha_k = alpha``, ``beta_k = beta`` (rotorjax's ``beta = x'``, ``alpha = -y'``). The transient
runs in the 4 coordinates ``(x_G, y_G, alpha, beta)`` through ``transient(basis=T)``. Nelson's shape functions
reproduce rigid motion exactly, so the massless elements store no energy (``T^T K_shaft T = 0`` up to
round-off, independent of their stiffness: no conditioning issue) and the projection is exact: ``T^T M T =
diag(m, m, Id, Id)``, ``T^T G T`` the ``Ip`` gyroscopic block and ``T^T K_b T`` the seismic-analysis paper eq. 2-3 (bearing
forces and their moments ``(z_i - z_G) F_i`` about ``G``). The moving-base terms (Coriolis, base-rotation
loads and stiffness of :mod:`rotorjax.analysis.base.base_motion`) are projected by the same ``T``: by virtual
work the constrained equations of a rigid body are the Galerkin projection of those of its parts, so
base_motion applies unchanged and the rigid model is the stiff-beam limit of the beam model (tests).

The case of *Seismic analysis of rotating mechanical systems* (its beam and rigid models and a synthetic
stand-in for its El Centro record) is example data: ``examples/seismic_case.py``.
"""
from __future__ import annotations

import dataclasses
import numpy as np
import jax
import jax.numpy as jnp

from ..._config import require_x64
from ..._validate import finite, positive, show
from ...model.assembly import assemble
from ...model.bearing import bearing_coefficients
from ...model.disk import Disk
from ...model.material import Material
from ...model.rotor import Rotor
from ...model.shaft import ShaftElement
from ..time.state import SaveAt
from .base_motion import BaseMotion, base_transient

__all__ = ["SeismicResult", "RigidRotor", "rigid_basis", "mass_properties", "rigid_rotor", "bearing_response",
           "seismic_response", "rocking_from_translation"]


# ------------------------------------------------------------------------------------------------ result
def _clearance(name, c, n):
    """(n,) positive clearances, or None."""
    if c is None:
        return None
    c = np.broadcast_to(np.asarray(c, dtype=float), (n,)) if np.ndim(c) == 0 else np.asarray(c, dtype=float)
    if c.shape != (n,):
        raise ValueError(f"{name}: expected one clearance per bearing ({n}), got shape {c.shape}")
    for i, ci in enumerate(c):
        if not (np.isfinite(ci) and ci > 0):
            raise ValueError(f"{name}[{i}]: the radial clearance must be positive [m], got {show(ci)}")
    return c


@dataclasses.dataclass(frozen=True)
class SeismicResult:
    """Bearing quantities over time (numpy arrays; frozen).

    Attributes
    ----------
    t : (n_t,) times [s]
    displacement : (n_t, n_b, 2) journal displacement (x, y) relative to the bearing [m] (base frame)
    velocity : (n_t, n_b, 2) its rate [m/s]
    reaction : (n_t, n_b, 2) dynamic force of each bearing on the journal ``-(K u + C u')`` [N]
    clearance : (n_b,) radial clearances [m], or None
    offset : (n_b, 2) static journal eccentricity (e.g. under gravity) added for the film thickness [m]
    bearings : tuple of bearing indices in the rotor
    names : tuple of bearing names
    transient : the :class:`rotorjax.TransientResult` it was computed from (None if built from arrays)
    """

    t: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    reaction: np.ndarray
    clearance: np.ndarray = None
    offset: np.ndarray = None
    bearings: tuple = ()
    names: tuple = ()
    transient: object = None

    def __post_init__(self):
        u = np.asarray(self.displacement, dtype=float)
        if u.ndim != 3 or u.shape[2] != 2 or u.shape[0] != np.shape(self.t)[0]:
            raise ValueError(f"SeismicResult.displacement: expected shape (n_t, n_bearings, 2) with n_t = "
                             f"{np.shape(self.t)[0]}, got {u.shape}")
        n = u.shape[1]
        object.__setattr__(self, "clearance", _clearance("SeismicResult.clearance", self.clearance, n))
        off = np.zeros((n, 2)) if self.offset is None else np.asarray(self.offset, dtype=float)
        if off.shape != (n, 2):
            raise ValueError(f"SeismicResult.offset: expected shape ({n}, 2), got {off.shape}")
        object.__setattr__(self, "offset", off)
        if not self.bearings:
            object.__setattr__(self, "bearings", tuple(range(n)))
        if not self.names:
            object.__setattr__(self, "names", tuple(f"bearing {i}" for i in self.bearings))

    # ---- peaks
    @staticmethod
    def _peak(t, r):
        i = np.argmax(r, axis=0)
        return r[i, np.arange(r.shape[1])], np.asarray(t)[i]

    @property
    def radial(self):
        """(n_t, n_b) radial displacement ``|u|`` [m]."""
        return np.hypot(self.displacement[..., 0], self.displacement[..., 1])

    @property
    def peak_displacement(self):
        """``(peak |u|, time of the peak)`` per bearing, each (n_b,) [m], [s]."""
        return self._peak(self.t, self.radial)

    @property
    def peak_reaction(self):
        """``(peak |F|, time of the peak)`` per bearing, each (n_b,) [N], [s]."""
        return self._peak(self.t, np.hypot(self.reaction[..., 0], self.reaction[..., 1]))

    @property
    def eccentricity(self):
        """(n_t, n_b) journal eccentricity ``|e0 + u|`` [m] (``e0`` the static :attr:`offset`)."""
        e = self.displacement + self.offset[None]
        return np.hypot(e[..., 0], e[..., 1])

    def _need_clearance(self, what):
        if self.clearance is None:
            raise ValueError(f"SeismicResult.{what}: needs the bearing clearances (clearance=)")
        return self.clearance

    @property
    def clearance_ratio(self):
        """``(max |e| / c, time of the peak)`` per bearing, each (n_b,); 1 means contact."""
        c = self._need_clearance("clearance_ratio")
        r, tp = self._peak(self.t, self.eccentricity)
        return r / c, tp

    @property
    def film_thickness(self):
        """(n_t, n_b) minimum film thickness of a journal bearing ``h_min = c - |e|`` [m] (rigid bearing
        and journal; the film is thinnest opposite the journal centre's offset)."""
        return self._need_clearance("film_thickness")[None] - self.eccentricity

    @property
    def min_film(self):
        """``(min_t h_min, time)`` per bearing, each (n_b,) [m], [s]."""
        h = self.film_thickness
        i = np.argmin(h, axis=0)
        return h[i, np.arange(h.shape[1])], np.asarray(self.t)[i]

    def summary(self):
        """One dict per bearing: peak displacement, peak reaction (values, times) and, with clearances, the
        clearance ratio and minimum film thickness."""
        (u, tu), (f, tf) = self.peak_displacement, self.peak_reaction
        rows = []
        for j, name in enumerate(self.names):
            r = dict(bearing=name, peak_displacement=float(u[j]), t_displacement=float(tu[j]),
                     peak_reaction=float(f[j]), t_reaction=float(tf[j]))
            if self.clearance is not None:
                r.update(clearance_ratio=float(self.clearance_ratio[0][j]), min_film=float(self.min_film[0][j]))
            rows.append(r)
        return rows

    def plot(self, axes=None, label=""):
        """Reaction force magnitudes (top) and displacement, divided by the clearance when known (bottom),
        against time; returns the two axes."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
        F = np.hypot(self.reaction[..., 0], self.reaction[..., 1])
        u = self.eccentricity / self.clearance[None] if self.clearance is not None else self.radial * 1e6
        for j, name in enumerate(self.names):
            axes[0].plot(self.t, F[:, j] / 1e3, label=f"{label} {name}".strip())
            axes[1].plot(self.t, u[:, j], label=f"{label} {name}".strip())
        axes[0].set_ylabel("|F| [kN]")
        axes[1].set_ylabel("|e| / c" if self.clearance is not None else "|u| [um]")
        axes[1].set_xlabel("t [s]")
        axes[0].legend(fontsize=7)
        return axes


# ------------------------------------------------------------------------------------------------ reactions
def _bearing_indices(rotor, bearings):
    nb = len(rotor.topology.bearing_nodes)
    idx = tuple(range(nb)) if bearings is None else tuple(bearings)
    for i in idx:
        if not (isinstance(i, (int, np.integer)) and 0 <= i < nb):
            raise ValueError(f"bearings: bearing index {i!r} does not exist (the rotor has {nb} bearings, "
                             f"indices 0..{nb - 1})")
        if rotor.topology.bearing_nodes[i][1] >= 0:
            raise ValueError(f"bearings: bearing {i} is an inter-shaft bearing (node2); only bearings to ground "
                             "or to a support are handled")
    return idx


def _columns(rotor, result, i):
    """Columns of ``result.q`` of the journal (x, y) of bearing ``i`` and of its support (or None)."""
    node, _, s = rotor.topology.bearing_nodes[i]
    labels = list(result.dof_labels)
    try:
        cj = [labels.index((node, d)) for d in "xy"]
        cs = None if s < 0 else [labels.index((-1 - s, d)) for d in "xy"]
    except ValueError:
        raise ValueError(f"bearing_response: the transient did not store the x, y DOFs of bearing {i} (node "
                         f"{node}{'' if s < 0 else f', support {s}'}); run it with probes=None") from None
    return cj, cs


def bearing_response(rotor, result, bearings=None, clearance=None, offset=None):
    """Bearing reactions, displacements and film thickness from a transient of a rotor on linear bearings.

    Parameters
    ----------
    rotor : Rotor
        The model the transient ran on (linear bearings to ground or through supports).
    result : TransientResult
        From :func:`rotorjax.transient` / :func:`base_transient` with ``saveat=SaveAt(velocity=True)`` and the
        bearings' x, y DOFs stored (``probes=None`` or probes including them; with a reduction basis ``q`` is
        physical).
    bearings : sequence of int, optional
        Bearing indices (default all).
    clearance : float or (n_b,), optional
        Radial clearances [m] for :attr:`SeismicResult.clearance_ratio` and the film thickness.
    offset : (n_b, 2), optional
        Static journal eccentricities [m] (e.g. the gravity equilibrium) added for the film thickness.

    Returns
    -------
    SeismicResult
        ``reaction = -(K(W) u + C(W) u')`` (the seismic-analysis paper eq. 4, 7), ``u`` the journal displacement relative to
        ground or to its support, coefficients at the stored speed ``W(t)``.
    """
    require_x64()
    idx = _bearing_indices(rotor, bearings)
    clearance = _clearance("bearing_response.clearance", clearance, len(idx))
    if result.v is None:
        raise ValueError("bearing_response.result: no velocities stored; run the transient with saveat=SaveAt(velocity=True)")
    q, v = np.asarray(result.q), np.asarray(result.v)
    U, V, F = [], [], []
    for i in idx:
        cj, cs = _columns(rotor, result, i)
        u, ud = q[:, cj], v[:, cj]
        if cs is not None:
            u, ud = u - q[:, cs], ud - v[:, cs]
        K, C = jax.vmap(lambda W, b=rotor.bearing(i): bearing_coefficients(b, W))(jnp.asarray(result.speed))
        F.append(-(np.einsum("tij,tj->ti", np.asarray(K), u) + np.einsum("tij,tj->ti", np.asarray(C), ud)))
        U.append(u)
        V.append(ud)
    names = tuple(rotor.names.bearings[i] or f"bearing {i}" for i in idx)
    return SeismicResult(t=np.asarray(result.t), displacement=np.stack(U, 1), velocity=np.stack(V, 1),
                         reaction=np.stack(F, 1), clearance=clearance, offset=offset, bearings=idx, names=names,
                         transient=result)


# ------------------------------------------------------------------------------------------------ rigid model
def rigid_basis(rotor, z_ref=0.0):
    """Rigid-body basis ``T`` (n_dof, 4) of a single-shaft rotor without supports or fixed DOFs: columns the
    fields of ``(x_ref, y_ref, alpha, beta)`` of a rigid body about the axial point ``z_ref`` [m] (module
    docstring; the rotor's ``nodes_pos`` coordinates)."""
    topo = rotor.topology
    if rotor.n_shafts != 1 or topo.n_supports or topo.fixed:
        raise ValueError("rigid_basis: needs one shaft without supports or fixed DOFs, got "
                         f"{rotor.n_shafts} shafts, {topo.n_supports} supports, {len(topo.fixed)} fixed DOFs")
    T = np.zeros((4 * rotor.n_nodes, 4))
    for k, z in enumerate(rotor.nodes_pos - float(z_ref)):
        T[4 * k:4 * k + 4] = [[1, 0, 0, z], [0, 1, -z, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    return T


def mass_properties(rotor):
    """Rigid-body inertia of a rotor: ``dict(m, z_G, Id, Ip)`` (total mass [kg], centre-of-mass position [m],
    diametral moment about ``G`` and polar moment [kg m^2]), from ``T^T M T`` and ``T^T G T`` (speed ratio 1)."""
    s = assemble(rotor, 0.0)
    T = rigid_basis(rotor)
    M, G = T.T @ np.asarray(s.M) @ T, T.T @ np.asarray(s.G) @ T
    m = M[0, 0]
    zG = M[0, 3] / m                       # sum m z = m z_G (x-beta coupling of the rigid field)
    return dict(m=m, z_G=zG, Id=M[3, 3] - m * zG**2, Ip=G[2, 3])   # parallel-axis theorem


@dataclasses.dataclass(frozen=True)
class RigidRotor:
    """Rigid rotor of the seismic-analysis paper (module docstring): ``rotor`` (disk at ``G`` on massless elements; its own
    mass matrix is singular, always use it with ``basis``) and the rigid-body ``basis`` (n_dof, 4) about ``G``
    (coordinates ``x_G, y_G, alpha, beta``). Positions are absolute; the rotor's node 0 sits at ``z0`` (the
    first bearing or ``G``), which :func:`seismic_response` subtracts from its ``origin``."""

    rotor: Rotor
    basis: np.ndarray
    m: float
    Id: float
    Ip: float
    z_G: float
    z0: float = 0.0

    def system(self, speed=0.0):
        """The 4-DOF matrices ``(M, C, G, K)`` at ``speed`` [rad/s] (``G`` per unit speed)."""
        s, T = assemble(self.rotor, speed), self.basis
        return tuple(T.T @ np.asarray(A) @ T for A in (s.M, s.C, s.G, s.K))


def rigid_rotor(m, Id, Ip, z_G, z_bearings, bearings, stiff=None):
    """Build a :class:`RigidRotor`.

    Parameters
    ----------
    m, Id, Ip : float
        Mass [kg], diametral moment about ``G`` and polar moment [kg m^2].
    z_G : float
        Axial position of the centre of mass [m].
    z_bearings : sequence of float
        Axial positions of the bearings [m] (at least two, distinct).
    bearings : sequence of Bearing
        Their linear coefficients (the ``node`` fields are replaced by the built nodes).
    stiff : Material, optional
        Material of the massless connecting elements (1 m diameter); irrelevant to the result (module
        docstring), default steel.
    """
    require_x64()
    positive("rigid_rotor.m", m)
    positive("rigid_rotor.Id", Id)
    finite("rigid_rotor.Ip", Ip)
    zb = [float(finite("rigid_rotor.z_bearings", z)) for z in z_bearings]
    if len(zb) < 2 or len(set(zb)) != len(zb) or len(bearings) != len(zb):
        raise ValueError(f"rigid_rotor.z_bearings: need at least two distinct positions, one per bearing; got "
                         f"{zb} for {len(bearings)} bearings")
    pos = sorted(set(zb) | {float(z_G)})
    mat = stiff or Material(E=2.1e11, rho=7850.0, nu=0.3)
    els = [ShaftElement(L=b - a, outer_diameter=1.0, material=mat, inertia=False) for a, b in zip(pos, pos[1:])]
    brg = [dataclasses.replace(b, node=pos.index(z)) for b, z in zip(bearings, zb)]
    rotor = Rotor(els, disks=[Disk(pos.index(float(z_G)), m, Id, Ip, name="G")], bearings=brg)
    T = rigid_basis(rotor, z_G - pos[0])
    return RigidRotor(rotor=rotor, basis=T, m=float(m), Id=float(Id), Ip=float(Ip), z_G=float(z_G),
                      z0=pos[0])


def _model(model):
    if isinstance(model, RigidRotor):
        return model.rotor, jnp.asarray(model.basis), model.z0
    if isinstance(model, Rotor):
        return model, None, 0.0
    raise ValueError(f"seismic_response.model: expected a Rotor or a RigidRotor, got {type(model).__name__}")


def seismic_response(model, t, motion, speed=0.0, origin=0.0, bearings=None, clearance=None, offset=None,
                     **kwargs):
    """Transient on a moving base (:func:`base_transient`, velocities stored) and its bearing quantities.

    ``model`` a :class:`Rotor` (beam model) or :class:`RigidRotor` (run in its 4 rigid coordinates; ``origin``
    in the same absolute coordinates as its positions);
    ``t, motion, speed, origin, **kwargs`` as for :func:`base_transient`; ``bearings, clearance, offset`` as for
    :func:`bearing_response`. Returns a :class:`SeismicResult` (``.transient`` the raw result).
    """
    require_x64()
    rotor, T, z0 = _model(model)
    _clearance("seismic_response.clearance", clearance, len(_bearing_indices(rotor, bearings)))
    saveat = kwargs.pop("saveat", None) or SaveAt()
    res = base_transient(rotor, t, motion, speed=speed, origin=origin - z0, basis=T,
                         saveat=saveat.replace(velocity=True), **kwargs)
    return bearing_response(rotor, res, bearings, clearance, offset)


# ------------------------------------------------------------------------------------------------ records
def rocking_from_translation(motion, wave_speed):
    """Add the base rotation of a plane wave travelling along the rotor axis to a translational record.

    For ``u(z, t) = f(t - z / c)`` the base tilts by ``du/dz = -u'/c`` (Newmark 1969, "Torsional and rocking
    response of buildings"; Trifunac 1982, BSSA 72): about x by ``theta_x = -dy/dz`` (a rotation about x moves
    the point at ``z`` by ``-theta_x z`` in y) and about y by ``theta_y = dx/dz``, so the base angular velocity is
    ``w = (a_y, -a_x, 0) / c`` and ``wd`` its derivative (BaseMotion's default). ``wave_speed`` ``c`` [m/s].
    """
    positive("rocking_from_translation.wave_speed", wave_speed)
    if not isinstance(motion, BaseMotion) or motion.constant:
        raise ValueError("rocking_from_translation.motion: expected a sampled BaseMotion (with t)")
    a = motion.accel
    w = jnp.stack([a[:, 1], -a[:, 0], jnp.zeros_like(a[:, 0])], axis=1) / wave_speed
    return BaseMotion(accel=a, omega=w, t=motion.t)
