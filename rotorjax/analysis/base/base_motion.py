"""Rotor on a moving base: seismic excitation and aircraft manoeuvres.

Formulation (derived here; compared with the seismic-analysis paper eq. 6 and Zheng et al. 2021 eq. 3-11)
--------------------------------------------------------------------------------
The base frame B carries the bearings; its reference point O is on the rotor axis at axial coordinate
``origin``. ``a`` is the absolute acceleration of O, ``w`` and ``wd`` the angular velocity and acceleration
of B, all in B axes [m/s^2, rad/s, rad/s^2]; base rotation *angles* are small (B and gravity keep their
undisturbed directions). A centre-line point at ``z`` (from O) is at ``r = (x, y, z)`` in B, its section
tilted by ``(alpha, beta)`` (rotorjax's DOFs, ``beta = x'``, ``alpha = -y'``) and spinning at ``Omega``
relative to B. Everything is linear in ``(x, y, alpha, beta)``.

Translation (Zheng et al. 2021 eq. 3, 8): ``T = 1/2 mu |v_O + w x r + r'|^2`` gives ``mu (r'' + 2 w x r' + wd x r
+ w x (w x r)) = -mu a + elastic``; its lateral components (``z' = 0``; the axial ones go to the thrust
bearing)::

    x: mu (x'' - 2 wz y' - (wy^2 + wz^2) x + (wx wy - wdz) y) = -mu (ax + z (wdy + wx wz))
    y: mu (y'' + 2 wz x' + (wx wy + wdz) x - (wx^2 + wz^2) y) = -mu (ay + z (wy wz - wdx))

Rotation (derived here, Newton-Euler in B): a rigid section or disk with axis ``n = (beta, -alpha, 1)``,
absolute angular velocity ``w_a = w + (alpha', beta', 0) + Omega n`` and momentum ``H = Id w_a + (Ip - Id)
(n.w_a) n`` obeys ``dH/dt|_B + w x H = M``, where ``M`` holds the drive torque ``Ip wdz n`` that keeps the
relative spin constant (its lateral part cancels that of ``Ip (n.w_a)' n``, as the base model does for
``dOmega/dt``)::

    alpha: Id alpha'' + g beta' + (kz - D wy^2) alpha + (D wx wy - Id wdz) beta = -Id wdx - h wy
    beta:  Id beta''  - g alpha' + (kz - D wx^2) beta + (D wx wy + Id wdz) alpha = -Id wdy + h wx

``D = Ip - Id``, ``h = Ip Omega + D wz``, ``g = Ip Omega + (Ip - 2 Id) wz``, ``kz = wz h``. For ``wz = 0`` the
loads are the seismic-analysis paper eq. 6 (``I_T`` times the base angular acceleration, ``I_P omega`` times the base rate)
and the rotational rows of Zheng et al. 2021 F_db (eq. 7) and F_eb (eq. 10, ``rho I (2 Omega wx - wdy)``: ``Ip = 2 rho
I``). Zheng et al. 2021 drops ``wz`` from the rotational energy (eq. 5), so it has neither the ``wz`` terms nor the
tilt stiffness ``-D w^2`` (order ``Id w^2``, small beside bending stiffness); both are kept here. For a
constant ``wz`` these are the inertial disk equations with absolute spin ``Omega + wz`` seen from a frame
turning at ``wz`` (tests). A Lagrangian in the Euler angles (alpha, beta) gives the same equations but
``+D wdz`` for ``-Id wdz`` in the alpha row, which is not invariant under rotations about z (this form is).

Finite elements: with ``x = X q, y = Y q, alpha = A q, beta = B q`` (Nelson's shape functions,
:mod:`rotorjax.model.shaft`) the 90-degree field rotation ``J`` about z (``(x, y, alpha, beta) -> (-y, x,
-beta, alpha)`` at nodes, ``(x, y) -> (-y, x)`` at supports) gives ``Y = -X J`` and ``A = B J`` exactly, so
every Galerkin integral above is a product of assembled inertia matrices with ``J``, the projections
``Px, Py`` on the x-z-plane DOFs (x, beta) and y-z-plane DOFs (y, alpha), and rigid-body fields the shape
functions reproduce exactly: ``r_x, r_y`` (unit translations), ``r_zx`` (``x = z, beta = 1``), ``r_zy`` (``y = z,
alpha = -1``). With ``M`` the mass matrix, ``Mt`` its translational part, ``Md = M - Mt``, ``Mp = G1 J`` the
polar inertia (``G1``: gyroscopic matrix with unit speed ratios), ``Ms = G J`` (speed ratios applied),
``Dm = Mp - Md``, ``P(A) = Px A Px``, ``Q(A) = Py A Py``::

    C_B = wz (2 M - Mp) J
    K_B = -wz^2 Mt - wy^2 P(Mt) - wx^2 Q(Mt) + wx wy (J P(Mt) - P(Mt) J) + wdz M J
          + wz^2 Dm + Omega wz Ms - wy^2 Q(Dm) - wx^2 P(Dm) + wx wy (P(Dm) J - J P(Dm))
    f_B = -Mt (ax r_x + ay r_y + (wdy + wx wz) r_zx + (wy wz - wdx) r_zy) - Md (wdy r_zx - wdx r_zy)
          + (Omega Ms + wz Dm) (wx r_zx + wy r_zy)

and ``M q'' + (C + Omega G + C_B) q' + (K + K_B) q = f + f_B``. Zheng et al. 2021: for a disk these are eq. 7
(C_db, K_db with its first entry read as ``-m (wy^2 + wz^2)``, F_db with ``Xdd_B - wz Yd_B + wy Zd_B = ax``,
the acceleration of O for a body-frame velocity ``v_B``); for shaft elements eq. 9-10 with ``2 wz Mt J = 2
rho A wz H1`` once the minus signs lost in the extracted H1 are restored (H1 is skew), H2..H5 the
``P(Mt), Q(Mt)``, ``J`` products and the ``A_i`` load rows ``Mt r``. ``-Mt a`` is the consistent inertial load
(as :func:`rotorjax.analysis.time.ports.gravity_load`). Not modelled: the axial inertial force and its
geometric stiffness (needs the thrust-bearing position), the tilt of gravity with the base angles, axial
and torsional DOFs. Nodal point masses must be ``diag(m, m, Id, Id)``.

Transient (:func:`base_transient`): ``f_B(t)`` (histories interpolated linearly, current ``w(t), wd(t)``
and speed) and the added matrices go to :func:`rotorjax.transient` as the :class:`rotorjax.BaseTerms` of its
``Forcing``. For a
constant motion or a purely translational record they are constant (the Newmark operator is factorised
once). For a sampled base *rotation* they follow ``w(t), wd(t)``: ``C_B, K_B`` are written as fixed terms
(``wz Cs``, ``wz^2, wy^2, wx^2, wx wy, wdz, Omega wz`` times ``Ks``; :func:`_terms`) whose coefficients the
engine evaluates at every step (the operator is then refactorised per step); ``omega_ref`` freezes them
at given rates instead.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import require_x64
from ..._pytree import StaticArray, pytree_dataclass
from ..._results import RESULTS, ResultError, check_result, message
from ..._validate import check_array, finite, grid, positive, show
from ...model.assembly import index_maps, assemble, assemble_parts
from ...model.rotor import Rotor
from ...units import G0
from ..linear.campbell import CampbellResult
from ..linear.state_space import linear_model, node_xy_index
from ..linear._sweep import campbell_arrays
from ..time.ports import gravity_load, load_vector
from ..time.rk4 import RK4_LIMIT, highest_frequency
from ..time.transient import output_grid, as_profile, transient
from ..time.forcing import BaseTerms, Forcing
from ..time._legacy import from_keywords

__all__ = ["BaseMotion", "base_motion_matrices", "base_motion_load", "base_motion_force", "base_transient",
           "manoeuvre_system", "manoeuvre_static", "manoeuvre_campbell", "manoeuvre", "G0"]

_Z3 = (0.0, 0.0, 0.0)


def _tracing(*xs):
    return any(isinstance(x, jax.core.Tracer) for x in jax.tree_util.tree_leaves(xs))


# ------------------------------------------------------------------------------------------------ input
@pytree_dataclass(static=())
class BaseMotion:
    """Motion of the base frame, constant or sampled in time (linear interpolation, end values held outside).

    Parameters
    ----------
    accel : (3,) or (n_t, 3) array
        Absolute acceleration of the base reference point in base axes [m/s^2] (``az``, along the rotor
        axis, has no lateral effect).
    omega : (3,) or (n_t, 3) array, default zero
        Base angular velocity [rad/s].
    omega_dot : (3,) or (n_t, 3) array, optional
        Base angular acceleration [rad/s^2]; default zero, or for a sampled ``omega`` its derivative
        (``jnp.gradient``, second-order differences).
    t : (n_t,) array, optional
        Strictly increasing sample times [s]; None for a constant motion.
    """

    accel: object
    omega: object = None
    omega_dot: object = None
    t: object = None

    def __post_init__(self):
        n = None if self.t is None else int(np.shape(self.t)[0]) if np.ndim(self.t) == 1 else -1
        if self.t is not None and not _tracing(self.t):
            tt = np.asarray(self.t, dtype=float)
            if tt.ndim != 1 or tt.size < 2:
                raise ValueError(f"BaseMotion.t: expected a 1-D array of at least 2 times, got shape {tt.shape}")
            finite("BaseMotion.t", tt)
            bad = np.nonzero(np.diff(tt) <= 0)[0]
            if bad.size:
                i = int(bad[0])
                raise ValueError(f"BaseMotion.t: times must be strictly increasing; t[{i + 1}] = {tt[i + 1]!r} "
                                 f"<= t[{i}] = {tt[i]!r}")
        if self.accel is None:
            raise ValueError("BaseMotion.accel: the base acceleration is required (zeros for none)")
        shape = (3,) if n is None else (n, 3)
        vals = {}
        for name in ("accel", "omega", "omega_dot"):
            v = getattr(self, name)
            if v is not None:
                if not _tracing(v) and np.shape(v) != shape:
                    what = "a constant (x, y, z)" if n is None else "one (x, y, z) row per time"
                    raise ValueError(f"BaseMotion.{name}: expected shape {shape} ({what}), got {np.shape(v)}")
                vals[name] = jnp.asarray(check_array(f"BaseMotion.{name}", v), dtype=float)
        om = vals.get("omega", jnp.zeros(shape))
        if "omega_dot" not in vals:
            vals["omega_dot"] = (jnp.zeros(shape) if n is None or "omega" not in vals
                                 else jnp.gradient(om, jnp.asarray(self.t, dtype=float), axis=0))
        for name, v in (("accel", vals["accel"]), ("omega", om), ("omega_dot", vals["omega_dot"])):
            object.__setattr__(self, name, v)
        if n is not None:
            object.__setattr__(self, "t", jnp.asarray(self.t, dtype=float))

    @property
    def constant(self):
        """True for a motion without time history."""
        return self.t is None

    def at(self, t):
        """``(accel, omega, omega_dot)`` at time ``t``, each (3,) (traceable)."""
        if self.t is None:
            return self.accel, self.omega, self.omega_dot
        tab = jnp.concatenate([self.accel, self.omega, self.omega_dot], axis=1)          # (n_t, 9)
        v = jax.vmap(lambda col: jnp.interp(t, self.t, col), in_axes=1)(tab)
        return v[0:3], v[3:6], v[6:9]

    def mean(self):
        """Time averages ``(accel, omega, omega_dot)`` (trapezoidal rule)."""
        if self.t is None:
            return self.accel, self.omega, self.omega_dot
        avg = lambda a: jnp.trapezoid(a, self.t, axis=0) / (self.t[-1] - self.t[0])   # noqa: E731
        return avg(self.accel), avg(self.omega), avg(self.omega_dot)


def vec3(name, v):
    """A finite (3,) vector (checked outside tracing)."""
    if not _tracing(v) and np.shape(v) != (3,):
        raise ValueError(f"{name}: expected a 3-vector (x, y, z components), got shape {np.shape(v)}")
    return jnp.asarray(check_array(name, v), dtype=float)


def _check(rotor, motion, where, constant=False):
    """Validate the rotor (axisymmetric nodal inertias) and, if given, the motion."""
    if not isinstance(rotor, Rotor):
        raise ValueError(f"{where}: expected a Rotor, got {type(rotor).__name__}")
    if not _tracing(rotor.nodal_M):
        for i, Mn in enumerate(np.asarray(rotor.nodal_M)):
            ref = np.diag([Mn[0, 0], Mn[0, 0], Mn[2, 2], Mn[2, 2]])
            if not np.allclose(Mn, ref, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(Mn).max())):
                raise ValueError(f"{where}: nodal element {i} has mass matrix {show(Mn)}; base motion needs "
                                 "axisymmetric point inertias diag(m, m, Id, Id)")
    if motion is not None and not isinstance(motion, BaseMotion):
        raise ValueError(f"{where}.motion: expected a BaseMotion, got {type(motion).__name__}")
    if constant and not motion.constant:
        raise ValueError(f"{where}.motion: a constant manoeuvre is needed (BaseMotion without time history)")


# ------------------------------------------------------------------------------------------------ kernel
@functools.lru_cache(maxsize=64)
def _static_maps(topo):
    """Static numpy operators on all DOFs: field rotation J, x-z-plane mask, rigid fields, node-position map."""
    n, n_all = topo.n_nodes, topo.n_dof_all
    J, px = np.zeros((n_all, n_all)), np.zeros(n_all)
    ex, ey, ezx, ezy = (np.zeros(n_all) for _ in range(4))   # r_x, r_y and the constant parts of r_zx, r_zy
    Zx, Zy = np.zeros((n_all, n)), np.zeros((n_all, n))      # r_zx = ezx + Zx z, r_zy = ezy + Zy z
    for k in range(n):
        x, y, a, b = 4 * k + np.arange(4)
        J[x, y], J[y, x], J[a, b], J[b, a] = -1.0, 1.0, -1.0, 1.0
        px[[x, b]] = 1.0
        ex[x], ey[y], ezx[b], ezy[a], Zx[x, k], Zy[y, k] = 1.0, 1.0, 1.0, -1.0, 1.0, 1.0
    for node, _, s in topo.bearing_nodes:
        if s >= 0:                                           # support (pedestal) DOFs at the bearing's position
            x, y = 4 * n + 2 * s, 4 * n + 2 * s + 1
            J[x, y], J[y, x] = -1.0, 1.0
            px[x], ex[x], ey[y], Zx[x, node], Zy[y, node] = 1.0, 1.0, 1.0, 1.0, 1.0
    # node axial positions from the (traced) lengths: z_k = sum of L_e over the elements of k's shaft left of k
    S = np.array([[float(topo.element_shaft[e] == topo.node_shaft[k] and topo.element_nodes[e] < k)
                   for e in range(len(topo.element_nodes))] for k in range(n)])
    shaft = np.zeros(n_all, dtype=int)                       # shaft of each DOF (supports: 0, no gyroscopics)
    shaft[:4 * n] = np.repeat(np.asarray(topo.node_shaft, dtype=int), 4)
    return dict(J=J, px=px, py=1.0 - px, rx=ex, ry=ey, ezx=ezx, ezy=ezy, Zx=Zx, Zy=Zy, S=S, shaft=shaft)


def _parts(rotor, origin):
    """Inertia matrices and rigid fields on all DOFs (traced)."""
    sm = {k: jnp.asarray(v) for k, v in _static_maps(rotor.topology).items()}
    p = assemble_parts(rotor)
    s, d, keep = rotor.shaft, rotor.disks, jnp.diag(jnp.array([1.0, 1.0, 0.0, 0.0]))
    Mt = assemble_parts(rotor.replace(shaft=s.replace(rotary_inertia=0.0 * s.rotary_inertia),
                                      disks=d.replace(Id=0.0 * d.Id), nodal_M=keep @ rotor.nodal_M @ keep))["M"]
    G1 = p["G"] / rotor.speed_ratios[sm["shaft"]][:, None]        # G couples DOFs of one shaft only
    z = sm["S"] @ s.L - origin
    return dict(M=p["M"], Mt=Mt, Mp=G1 @ sm["J"], Ms=p["G"] @ sm["J"], J=sm["J"], px=sm["px"], py=sm["py"],
                rx=sm["rx"], ry=sm["ry"], rzx=sm["ezx"] + sm["Zx"] @ z, rzy=sm["ezy"] + sm["Zy"] @ z)


def _terms(P):
    """The added matrices as fixed terms: ``C_B = wz Cs[0]``, ``K_B = sum_j k_j Ks[j]`` with the coefficients
    of :func:`_coefficients` (module docstring)."""
    M, Mt, Mp, Ms, J = P["M"], P["Mt"], P["Mp"], P["Ms"], P["J"]
    Md = M - Mt
    Dm = Mp - Md
    Px = lambda A: P["px"][:, None] * A * P["px"][None, :]          # noqa: E731
    Py = lambda A: P["py"][:, None] * A * P["py"][None, :]          # noqa: E731
    Mxx, Dx = Px(Mt), Px(Dm)
    Ks = jnp.stack([Dm - Mt,                                        # wz^2 (translation and rotation)
                    -(Mxx + Py(Dm)),                                # wy^2
                    -(Py(Mt) + Dx),                                 # wx^2
                    J @ Mxx - Mxx @ J + Dx @ J - J @ Dx,            # wx wy
                    M @ J,                                          # wdz
                    Ms])                                            # speed * wz
    return ((2.0 * M - Mp) @ J)[None], Ks


def _coefficients(w, wd, speed):
    """Coefficients ``(c, k)`` of the terms of :func:`_terms` at base rates ``w, wd`` and spin ``speed``."""
    wx, wy, wz = w[0], w[1], w[2]
    return jnp.stack([wz]), jnp.stack([wz**2, wy**2, wx**2, wx * wy, wd[2], speed * wz])


def _matrices(P, w, wd):
    """``(C_B, K_B0, K_B1)`` on all DOFs, ``K_B = K_B0 + speed K_B1`` (module docstring)."""
    Cs, Ks = _terms(P)
    cc, ck = _coefficients(w, wd, 0.0)
    return cc[0] * Cs[0], jnp.tensordot(ck[:5], Ks[:5], 1), w[2] * Ks[5]


def _load(P, a, w, wd, speed):
    """``f_B`` on all DOFs (module docstring)."""
    wx, wy, wz = w[0], w[1], w[2]
    Md = P["M"] - P["Mt"]
    trans = a[0] * P["rx"] + a[1] * P["ry"] + (wd[1] + wx * wz) * P["rzx"] + (wy * wz - wd[0]) * P["rzy"]
    return (-P["Mt"] @ trans - Md @ (wd[1] * P["rzx"] - wd[0] * P["rzy"])
            + (speed * P["Ms"] + wz * (P["Mp"] - Md)) @ (wx * P["rzx"] + wy * P["rzy"]))


def _mats_impl(rotor, w, wd, origin, P=None):
    fr = index_maps(rotor.topology)["free"]
    return tuple(A[np.ix_(fr, fr)] for A in _matrices(_parts(rotor, origin) if P is None else P, w, wd))


def _added_impl(rotor, a, w, wd, speed, origin):
    """``(C_B, K_B, f_B)`` on the free DOFs from one set of parts."""
    P = _parts(rotor, origin)
    C, K0, K1 = _mats_impl(rotor, w, wd, origin, P)
    return C, K0 + speed * K1, _load(P, a, w, wd, speed)[index_maps(rotor.topology)["free"]]


_mats_jit = jax.jit(_mats_impl)
_added_jit = jax.jit(_added_impl)
_parts_jit = jax.jit(_parts)


def base_motion_matrices(rotor, omega, omega_dot=_Z3, speed=0.0, origin=0.0):
    """Added damping and stiffness ``(C_B, K_B)``, (n_dof, n_dof) each, of a rotating base on the free DOFs
    (module docstring), to be added to ``C + speed G`` and ``K``: base angular velocity ``omega`` [rad/s]
    and acceleration ``omega_dot`` [rad/s^2] (3-vectors in base axes), spin ``speed`` relative to the base
    [rad/s] (``K_B`` holds ``Ip Omega wz``), ``origin`` the axial coordinate [m] of the base reference point
    (as ``rotor.nodes_pos``, per shaft)."""
    require_x64()
    _check(rotor, None, "base_motion_matrices")
    C, K0, K1 = _mats_jit(rotor, vec3("base_motion_matrices.omega", omega),
                          vec3("base_motion_matrices.omega_dot", omega_dot), jnp.asarray(origin, float))
    return C, K0 + jnp.asarray(speed, float) * K1


def base_motion_load(rotor, accel, omega=_Z3, omega_dot=_Z3, speed=0.0, origin=0.0):
    """Load ``f_B`` [N, N m] of a moving base on the free DOFs: inertia ``-Mt a``, centrifugal and
    angular-acceleration loads of the axial positions, gyroscopic moments ``Ip Omega w`` (module docstring).
    Arguments as :func:`base_motion_matrices`, plus ``accel`` (3,) [m/s^2] of the base reference point."""
    require_x64()
    _check(rotor, None, "base_motion_load")
    return _added_jit(rotor, vec3("base_motion_load.accel", accel), vec3("base_motion_load.omega", omega),
                      vec3("base_motion_load.omega_dot", omega_dot), jnp.asarray(speed, float),
                      jnp.asarray(origin, float))[2]


# ------------------------------------------------------------------------------------------------ transient
def base_motion_force(rotor, motion, speed=0.0, origin=0.0):
    """``force(t) -> f_B(t)`` on the free DOFs for ``rotorjax.Forcing(force=)``: the interpolated
    ``a(t), w(t), wd(t)`` of ``motion`` and the speed of the profile ``speed`` (number, callable or profile).
    The added matrices are not included (:func:`base_transient` adds them)."""
    _check(rotor, motion, "base_motion_force")
    prof, P, fr = as_profile(speed), _parts_jit(rotor, jnp.asarray(origin, float)), index_maps(rotor.topology)["free"]

    def force(t):
        a, w, wd = motion.at(t)
        return _load(P, a, w, wd, prof.speed(t))[fr]

    return force


def _base_transient_impl(rotor, t, motion, prof, origin, omega_ref, elements, forcing, solver, saveat, initial,
                         basis, max_disp, *, equilibrium, varying):
    """Traced body of :func:`base_transient`: the base-motion data and the configuration objects are arguments,
    so one compiled program serves every call of the same structure (the base load closure is rebuilt only
    when this traces)."""
    P, fr = _parts(rotor, origin), index_maps(rotor.topology)["free"]

    def load(tt):
        a, wt, wdt = motion.at(tt)
        return _load(P, a, wt, wdt, prof.speed(tt))[fr]

    if varying:               # matrices follow w(t), wd(t): every term with its coefficient at each step
        Cs, Ks = (X[:, fr][:, :, fr] for X in _terms(P))
        n = fr.size
        zero = jnp.zeros((n, n))

        def coef(tt):
            _, wt, wdt = motion.at(tt)
            return _coefficients(wt, wdt, prof.speed(tt))

        terms = BaseTerms(zero, zero, zero, Cs=Cs, Ks=Ks, coef=coef, force=load)
        C, K0, K1 = _mats_impl(rotor, *motion.at(t[0])[1:], origin, P)     # for the initial equilibrium
    else:
        w, wd = motion.mean()[1:] if omega_ref is None else (omega_ref[0], omega_ref[1])
        C, K0, K1 = _mats_impl(rotor, w, wd, origin, P)
        terms = BaseTerms(C, K0, K1, force=load)
    forcing = forcing.replace(base=terms)
    if equilibrium:
        t0 = t[0]
        W0 = prof.speed(t0)
        s = assemble(rotor, W0)
        f = forcing.total_force()(t0) + gravity_load(rotor, s.M, forcing.gravity) + forcing.loads
        initial = initial.replace(q=jnp.linalg.solve(s.K + K0 + W0 * K1, f), equilibrium=False)
    return transient(rotor, t, speed=prof, elements=elements, forcing=forcing, solver=solver, saveat=saveat,
                     initial=initial, basis=basis, max_displacement=max_disp, check_dt=False)


def _check_dt(rotor, t, k, prof, solver, elements, basis, q0):
    """The explicit-step stability check of :func:`rotorjax.transient` (skipped there under tracing): ``h w_max``
    against ``RK4_LIMIT`` or ``1 / sqrt(gamma / 2 - beta)``, ``w_max`` by :func:`highest_frequency`."""
    ta = np.asarray(t, float)
    h = (ta[-1] - ta[0]) / (ta.size - 1) / k
    wmax = highest_frequency(rotor, elements, float(prof.speed(ta[0])), basis, q0, float(ta[0]))
    method = solver.method
    limit = RK4_LIMIT if method == "rk4" else 1.0 / np.sqrt(0.5 * float(solver.gamma) - float(solver.beta))
    if h * wmax > limit:
        raise ValueError(f"base_transient.dt: dt = {h:.4g} s exceeds the {method} stability limit dt * w_max <= "
                         f"{limit:.3g} (w_max = {wmax:.5g} rad/s, so dt <= {limit / wmax:.4g} s); use a smaller dt "
                         "or Newmark()")


_base_transient_jit = jax.jit(_base_transient_impl, static_argnames=("equilibrium", "varying"))


def base_transient(rotor, t, motion, *, speed=0.0, origin=0.0, omega_ref=None, elements=(), forcing=None,
                   solver=None, saveat=None, initial=None, basis=None, max_displacement=None, check_dt=True,
                   throw=False, **deprecated):
    """Transient response on a moving base: :func:`rotorjax.transient` with the added matrices and load of the
    base motion as :class:`rotorjax.BaseTerms` in its :class:`rotorjax.Forcing`.

    ``rotor, t, speed, elements, forcing, solver, saveat, initial, basis, max_displacement, check_dt, throw`` as
    for :func:`rotorjax.transient` (``forcing.base`` is set here; ``InitialState(q='equilibrium')``: the linear
    solve ``(K + K_B) q0 = f_B(t0) + f_ext(t0) + f_g + f_c``, linear rotors only); ``motion`` a
    :class:`BaseMotion`; ``origin`` the axial coordinate [m] of the base reference point. The added
    matrices follow a sampled base rotation in time (module docstring); ``omega_ref = (omega, omega_dot)``,
    shape (2, 3), freezes them at those rates instead (cheaper: one factorisation). The keywords of the
    previous release (``unbalance=``, ``dt=``, ``q0=``, ...) are accepted with a DeprecationWarning.

    Compilation: rotor, times, motion, speed profile, origin, ``omega_ref`` and the traced leaves of the
    configuration objects (unbalance, gravity, loads, ``beta``, ``gamma``, tolerances, initial state) are
    arguments of one jitted program, so a second call that changes only numbers (another manoeuvre,
    overload, speed, mass, ...) reuses it; new shapes, another number of steps per output, another solver
    type, ``max_iter``, ``SaveAt`` or ``force`` function, or a motion with/without history compile anew. The
    explicit-step ``check_dt`` is made here, outside the trace.
    """
    require_x64()
    _check(rotor, motion, "base_transient")
    forcing, solver, saveat, initial = from_keywords("base_transient", deprecated, forcing, solver, saveat,
                                                     initial, skip=("base",))
    if not isinstance(forcing, Forcing):
        raise ValueError(f"base_transient.forcing: expected a Forcing, got {type(forcing).__name__}")
    if forcing.base is not None:
        raise ValueError("base_transient.forcing: base= is built here from the motion; give a Forcing without it")
    if omega_ref is not None:
        if not _tracing(omega_ref) and np.shape(omega_ref) != (2, 3):
            raise ValueError(f"base_transient.omega_ref: expected (omega, omega_dot), shape (2, 3), got "
                             f"{np.shape(omega_ref)}")
        omega_ref = jnp.asarray(check_array("base_transient.omega_ref", omega_ref), float)
    _, _, _, k = output_grid(t, solver.dt, solver.substeps)
    equilibrium = initial.equilibrium
    elements = tuple(elements)
    if equilibrium and elements:
        raise ValueError("base_transient.initial: 'equilibrium' is for linear rotors; with force elements pass q")
    prof = as_profile(speed)
    forcing = forcing.resolve(rotor)          # loads as a vector (a traced argument of the compiled program)
    if check_dt and solver.explicit and not _tracing(rotor, t, speed, elements, basis, initial):
        _check_dt(rotor, t, k, prof, solver, elements, basis, initial.q)
    # a sampled base rotation gets time-varying added matrices (unless omega_ref freezes them); a constant or
    # purely translational motion keeps them constant (the Newmark operator is then factorised once)
    varying = (omega_ref is None and not motion.constant
               and (_tracing(motion.omega, motion.omega_dot)
                    or bool(np.any(np.asarray(motion.omega) != 0) or np.any(np.asarray(motion.omega_dot) != 0))))
    res = _base_transient_jit(rotor, jnp.asarray(t, float), motion, prof, jnp.asarray(origin, float), omega_ref,
                              elements, forcing, solver.replace(dt=None, substeps=int(k)), saveat, initial, basis,
                              None if max_displacement is None else jnp.asarray(max_displacement, float),
                              equilibrium=equilibrium, varying=varying)
    if throw and not _tracing(res.status) and int(res.status) != 0:
        check_result(res.result, "base_transient", when=f"t = {float(res.fail_time):.6g} s, element "
                     f"{int(res.fail_element)}")
    return res


# ------------------------------------------------------------------------------------------------ manoeuvres
def manoeuvre_system(rotor, motion, speed=0.0, origin=0.0):
    """Linear system of a constant manoeuvre: ``(System(M, C + C_B, G, K + K_B, speed), f_B)``."""
    require_x64()
    _check(rotor, motion, "manoeuvre_system", constant=True)
    s = assemble(rotor, speed)
    C, K, f = _added_jit(rotor, motion.accel, motion.omega, motion.omega_dot, jnp.asarray(speed, float),
                         jnp.asarray(origin, float))
    return s.replace(C=s.C + C, K=s.K + K), f


def manoeuvre_static(rotor, motion, speed=0.0, gravity=None, loads=None, origin=0.0, throw=True):
    """Static offset [m, rad] of a linear rotor in a constant manoeuvre, ``(K + K_B) q = f_B + f_g + f_c``
    (``gravity`` in base axes and ``loads`` as for :func:`rotorjax.transient`). Differentiable.

    With ``throw=True`` (outside jit) a singular ``K + K_B`` (an unsupported rotor: no static
    stiffness in some direction) raises :class:`rotorjax.ResultError` (code ``singular``) instead of
    returning NaN or round-off."""
    require_x64()
    s, f = manoeuvre_system(rotor, motion, speed, origin)
    q = jnp.linalg.solve(s.K, f + gravity_load(rotor, s.M, gravity) + load_vector(rotor, loads))
    if throw and not _tracing(s.K, q):
        K = np.asarray(s.K)
        rc = 1.0 / np.linalg.cond(K, 1) if np.all(np.isfinite(K)) else 0.0
        if not (np.all(np.isfinite(np.asarray(q))) and rc > 1e-14):
            raise ResultError(f"manoeuvre_static: {message(RESULTS.singular)} [result code {RESULTS.singular}: "
                              f"singular]; reciprocal condition number of K + K_B is {rc:.3g}: the rotor has no "
                              "static stiffness in some direction (add bearings or fix DOFs). Pass throw=False to "
                              "get the raw solve.", RESULTS.singular)
    return q


def _campbell_impl(rotor, w, wd, origin, speeds, n_modes, ix, iy):
    lm, fr = linear_model(rotor), index_maps(rotor.topology)["free"]
    M = assemble_parts(rotor)["M"][np.ix_(fr, fr)]
    MiC, MiK0, MiK1 = jnp.split(jnp.linalg.solve(M, jnp.concatenate(_mats_impl(rotor, w, wd, origin), 1)), 3, 1)
    lm = lm.replace(MiC=lm.MiC + MiC, MiK=lm.MiK + MiK0, MiKc1=lm.MiKc1 + MiK1)
    return campbell_arrays(lm, speeds, n_modes, ix, iy, None)      # the sweep of rotorjax.campbell


_campbell_jit = jax.jit(_campbell_impl, static_argnums=(5, 6, 7))


def manoeuvre_campbell(rotor, motion, speeds, n_modes=12, origin=0.0):
    """Campbell diagram (:class:`CampbellResult`) of the augmented system of a constant manoeuvre.

    :func:`rotorjax.campbell` builds its linear model from the rotor alone, so here ``M^-1 C_B``,
    ``M^-1 K_B0`` and ``M^-1 K_B1`` (per unit speed) are added to the :class:`LinearModel` and all speeds
    are solved by the sweep of :func:`rotorjax.campbell` (``vmap`` of the one-speed eigen-solution), modes
    tracked by MAC. Full model only (no reduction basis).
    """
    require_x64()
    _check(rotor, motion, "manoeuvre_campbell", constant=True)
    grid("manoeuvre_campbell.speeds", speeds)
    if not 1 <= int(n_modes) <= rotor.n_dof:
        raise ValueError(f"manoeuvre_campbell.n_modes: must be between 1 and {rotor.n_dof}, got {n_modes}")
    ix, iy = node_xy_index(rotor)
    out = _campbell_jit(rotor, motion.omega, motion.omega_dot, jnp.asarray(origin, float),
                        jnp.atleast_1d(jnp.asarray(speeds, float)), int(n_modes), StaticArray(ix), StaticArray(iy))
    return CampbellResult(topology=rotor.topology, **out)


_PITCH = {"hovering": 0.0, "rolling": 90.0, "synthetic": 30.0}


def manoeuvre(name, overload, radius=1.5, pitch=None, g=G0):
    """A steady manoeuvre of Zheng et al. 2021 (Table 3, section 3.1) as a constant :class:`BaseMotion`.

    The rig turns the rotor on an arm of radius ``R`` about a spindle at ``wa = sqrt(n g / R)``, the rotor
    axis pitched by ``p`` from the flight direction towards the spindle axis: ``Hovering`` ``p = 0``,
    ``Rolling`` 90 deg, ``Synthetic`` (hovering and rolling) 30 deg. In base axes ``w = wa (0, cos p, sin p)``,
    ``v_B = wa R (0, -sin p, cos p)``, ``a = w x v_B = (n g, 0, 0)``. Table 3 lists the magnitudes of
    ``Zd_B, w_By, Yd_B, w_Bz`` (reproduced with ``R = 1.5 m``; its all-positive signs would give ``n g / 2``
    for the synthetic rows). ``name`` is 'Hovering', 'Rolling' or 'Synthetic' (any case), ``overload`` the
    factor ``n`` (10, 20, 30 in Table 3), ``radius`` the arm radius ``R`` [m]; ``pitch`` [deg] replaces the
    named angle; ``g`` [m/s^2].
    """
    key = str(name).lower()
    if key not in _PITCH:
        raise ValueError(f"manoeuvre.name: use one of {sorted(v.capitalize() for v in _PITCH)}, got {name!r}")
    positive("manoeuvre.overload", overload)
    positive("manoeuvre.radius", radius)
    p = math.radians(_PITCH[key] if pitch is None else float(finite("manoeuvre.pitch", pitch)))
    wa = jnp.sqrt(overload * g / radius)
    omega = wa * jnp.array([0.0, math.cos(p), math.sin(p)])
    return BaseMotion(accel=jnp.cross(omega, wa * radius * jnp.array([0.0, -math.sin(p), math.cos(p)])), omega=omega)

