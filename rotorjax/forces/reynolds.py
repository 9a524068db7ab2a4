"""Finite-length Reynolds equation: finite volumes, cavitation as a complementarity problem, implicit derivatives.

Equation (incompressible, isoviscous; Reynolds 1886; Hamrock, *Fundamentals of
Fluid Film Lubrication*, 1994, eq. 7.48; Szeri, *Fluid Film Lubrication*, 2011,
eq. 2.49) on the unwrapped film ``(theta, z)``, ``x = R theta``, for a journal
at ``d = (x_j, y_j)`` moving at ``v`` relative to the bush, surfaces spinning
at ``omega_j`` (journal) and ``omega_b`` (bush), ``omega_bar = (omega_j + omega_b)/2``:

    (1/R^2) d/dtheta (h^3 dp/dtheta) + d/dz (h^3 dp/dz) = 12 mu (omega_bar d(phi h)/dtheta + d(phi h)/dt),
    h = c h0(theta, z) - x_j cos(theta) - y_j sin(theta),  dh/dt = -v_x cos(theta) - v_y sin(theta),

``phi`` the film fraction (1 in the full film). It is the mass balance of
the fluxes ``q_theta = -h^3/(12 mu R) dp/dtheta + R omega_bar phi h`` and
``q_z = -h^3/(12 mu) dp/dz``; integrated over a cell ``R dtheta x dz`` (times
``12 mu``) it reads

    sum_faces g_f (p_P - p_nb) + 12 mu R omega_bar dz [(phi h)_e - (phi h)_w] + 12 mu R dtheta dz phi_P h'_P = 0,

``g = dz h_f^3 / (R dtheta)`` on circumferential faces (``h`` exact at the face),
``R dtheta h^3 / dz`` on axial ones, the half-cell ``R dtheta h^3 / (dz / 2)`` to the
ambient end ``z = L/2`` (``p = 0``), no flux through the mid-plane (the mesh
covers the half bearing; :mod:`rotorjax.forces.film_geometry`). Written
``L p + B phi = 0``; ``(phi h)`` at a face is the upwind cell's (with
``phi = 1`` it is the exact ``h_f``, so the full film is second order).

Cavitation
----------
Swift-Stieber (Reynolds) condition as a linear complementarity problem
(the obstacle problem of Cryer 1971; Kinderlehrer & Stampacchia 1980): with
``lambda = L p + B 1``,

    p - p_cav >= 0,  lambda >= 0,  (p - p_cav) lambda = 0  <=>  min(p - p_cav, lambda / L_PP) = 0.

Mass-conserving Jakobsson-Floberg-Olsson model in Elrod-Adams' ``(p, phi)``
form (Elrod 1981; Giacopini et al., J. Tribol. 2010, LCP form):

    L p + B phi = 0,  p - p_cav >= 0,  1 - phi >= 0,  (p - p_cav)(1 - phi) = 0
    <=>  min(p - p_cav, p_s (1 - phi)) = 0

(``p_s`` a pressure scale). The squeeze term uses ``d(phi h)/dt ~ phi h'``
(quasi-static film fraction: the force is a function of ``(d, v)`` as the
force-element protocol needs; the transport of ``phi`` in time is left out).

Both are solved by the semismooth Newton method of the min-function, which
for these piecewise-linear problems is the primal-dual active-set method
(Hintermueller, Ito & Kunisch, SIAM J. Optim. 2002): given the cavitated set
``A`` the problem is linear (``p = p_cav`` on ``A``; unknowns ``p`` off ``A`` and,
for JFO, ``phi`` on ``A``); solve, update ``A`` from the min-function, stop when
``A`` repeats (finite termination for M-matrices). The loop has a fixed
budget (``max_iter``) for ``jit``; a warm start passes the previous active set.
Failure is reported as ``RESULTS.max_iterations_reached``.

Derivatives: the loop runs on ``stop_gradient`` values and returns the solution
of its last linear solve together with the active set it was solved with. The
derivatives are those of that linear problem *with the set fixed*, which is the
implicit-function-theorem derivative of the complementarity solution at a
non-degenerate point (strict complementarity): a custom JVP (``_fixed_set``)
differentiates the film equations ``G(u, args) = 0`` at the fixed unknowns and
applies the factorised matrix once for all tangents, ``du = -G_u^-1 G_args dargs``
(no second primal solve, no differentiation through the elimination; the rule
is itself differentiable, so second derivatives such as ``dK/dc`` hold). Force
Jacobians (stiffness, damping) and parameter gradients therefore are exact
derivatives of the discrete solution, not of the iterations.

Linear algebra: the unknowns are ordered axial-fastest, so the matrix is
block-tridiagonal-periodic with diagonal coupling blocks. Up to 200 unknowns
it is assembled densely (one scatter) and factorised by LAPACK's LU, which is
faster there than any sweep; larger meshes use the cyclic block Thomas algorithm
of :mod:`rotorjax.forces._blocksolve` (O(n_theta n_z^3)).
"""
from __future__ import annotations

import functools
import math

import jax
import jax.numpy as jnp

from .._autodiff import known_value
from .._deprecate import renamed
from .._pytree import pytree_dataclass
from .._results import RESULTS
from ._blocksolve import film_apply, film_factor

__all__ = ["FilmSolution", "solve_reynolds", "film_outputs", "cold_start", "SWIFT_STIEBER", "JFO", "FULL_FILM"]

SWIFT_STIEBER = "swift_stieber"
JFO = "jfo"
FULL_FILM = "full_film"      # no cavitation (full-Sommerfeld boundary condition), for limits and tests


@pytree_dataclass(static=())
class FilmSolution:
    """Solution of the Reynolds equation on a :class:`~rotorjax.forces.film_geometry.FilmMesh`.

    Attributes
    ----------
    pressure : (n_theta, n_z) [Pa], half bearing ``z in [0, L/2]``
    fraction : (n_theta, n_z) film fraction (1: full film)
    h : (n_theta, n_z) film thickness at cell centres [m]
    force : (2,) film force on the journal [N]
    cavitated : (n_theta, n_z) bool, the active set (warm start for the next call)
    result : int32, ``RESULTS.successful`` or ``RESULTS.max_iterations_reached``
    iterations : int, active-set iterations
    """

    pressure: object
    fraction: object
    h: object
    force: object
    cavitated: object
    result: object
    iterations: object


def _operators(mesh, d, v, omega_bar, radius, length, clearance, viscosity):
    """Stencil coefficients of ``L`` and ``B`` (each (n_theta, n_z)) and the cell thickness.

    ``L``: ``Ld`` (diagonal), ``Le``/``Lw`` (to the cells ``i +- 1``), ``Ln``/``Ls`` (to ``j +- 1``);
    ``B``: ``Bd``, ``Be``, ``Bw`` (upwind film-fraction fluxes and squeeze).
    """
    nt, nz = mesh.n_theta, mesh.n_z
    dth = 2.0 * math.pi / nt
    dz = 0.5 * length / nz
    th = mesh.theta
    thf = th + 0.5 * dth
    ct, st = jnp.cos(th), jnp.sin(th)
    h = clearance * mesh.h0 - (d[0] * ct + d[1] * st)[:, None]
    hf = clearance * mesh.h0_face - (d[0] * jnp.cos(thf) + d[1] * jnp.sin(thf))[:, None]
    hz = clearance * mesh.h0_zface - (d[0] * ct + d[1] * st)[:, None]
    hdot = (-(v[0] * ct + v[1] * st))[:, None]
    # face i+1/2; a face between a film cell and a gap cell (pressure held at the land edge) is half a cell
    # from the film cell's centre: twice the conductance (as at the bearing end)
    edge = jnp.abs(mesh.fixed - jnp.roll(mesh.fixed, -1))
    gt = (dz / (radius * dth)) * hf ** 3 * (1.0 + edge)[:, None]
    gz = (radius * dth / dz) * hz ** 3                          # face j+1/2
    inner = jnp.arange(nz) < nz - 1
    gz_in = jnp.where(inner, gz, 0.0)
    gz_end = jnp.where(inner, 0.0, 2.0 * gz)                    # half cell to the ambient end
    gz_s = jnp.pad(gz_in[:, :-1], ((0, 0), (1, 0)))             # face j-1/2
    gt_w = jnp.roll(gt, 1, axis=0)
    a = 12.0 * viscosity * radius * omega_bar * dz
    up = jnp.where(jnp.asarray(omega_bar) >= 0, 1.0, 0.0)
    he, hw = hf, jnp.roll(hf, 1, axis=0)
    co = dict(Ld=gt + gt_w + gz_in + gz_s + gz_end, Le=-gt, Lw=-gt_w, Ln=-gz_in, Ls=-gz_s,
              Bd=a * he * up - a * hw * (1.0 - up) + 12.0 * viscosity * radius * dth * dz * hdot,
              Be=a * he * (1.0 - up) + 0.0 * h, Bw=-a * hw * up + 0.0 * h)
    return co, h


def _shift_z(x, k):
    """``x[:, j + k]`` with zeros beyond the ends (k = +-1)."""
    if k > 0:
        return jnp.pad(x[:, 1:], ((0, 0), (0, 1)))
    return jnp.pad(x[:, :-1], ((0, 0), (1, 0)))


def _apply(co, p, phi):
    """``L p + B phi`` on the mesh."""
    return (co["Ld"] * p + co["Le"] * jnp.roll(p, -1, 0) + co["Lw"] * jnp.roll(p, 1, 0)
            + co["Ln"] * _shift_z(p, 1) + co["Ls"] * _shift_z(p, -1)
            + co["Bd"] * phi + co["Be"] * jnp.roll(phi, -1, 0) + co["Bw"] * jnp.roll(phi, 1, 0))


def _pressure_scale(omega_bar, v, radius, clearance, viscosity):
    # only scales the film-fraction unknowns and the switching test: the solution does not depend on it
    v = jax.lax.stop_gradient(v)
    return jax.lax.stop_gradient(viscosity * (jnp.abs(omega_bar) + jnp.sqrt(v[0] ** 2 + v[1] ** 2) / clearance
                                              + 1e-12) * (radius / clearance) ** 2)


def _system(co, film, cav, p_known, ps, model):
    """The film equations with the cavitated set ``cav`` fixed, as a periodic block-tridiagonal system.

    Unknowns ``u``: ``p`` on film cells off ``cav``; for JFO ``w = phi / ps`` on ``cav``; other rows are
    identities. Rows are scaled by ``L_PP``. Returns ``((a, D, c), rhs, pvar, tvar, eq)`` for
    :mod:`rotorjax.forces._blocksolve`.
    """
    nz = film.shape[1]
    pvar = film & ~cav
    tvar = (film & cav) if model == JFO else jnp.zeros_like(cav)
    pf, tf = pvar.astype(float), tvar.astype(float)
    rhs = -_apply(co, p_known, 1.0 - tf)
    eq = pvar | tvar
    sc = jnp.where(eq, 1.0 / co["Ld"], 0.0)
    diag = jnp.where(eq, (co["Ld"] * pf + co["Bd"] * ps * tf) * sc, 1.0)
    up_ = co["Ln"] * _shift_z(pf, 1) * sc                       # coupling to j+1 (pressure unknowns only)
    lo_ = co["Ls"] * _shift_z(pf, -1) * sc
    D = (diag[..., None] * jnp.eye(nz) + up_[..., None] * jnp.eye(nz, k=1)
         + lo_[..., None] * jnp.eye(nz, k=-1))
    c = (co["Le"] * jnp.roll(pf, -1, 0) + co["Be"] * ps * jnp.roll(tf, -1, 0)) * sc
    a = (co["Lw"] * jnp.roll(pf, 1, 0) + co["Bw"] * ps * jnp.roll(tf, 1, 0)) * sc
    return (a, D, c), rhs * sc, pvar, tvar, eq


def _linear_solve(co, film, cav, p_known, ps, model):
    """Solve the film with the cavitated set ``cav`` fixed (:func:`_system`); returns ``(p, phi, factorisation)``."""
    (a, D, c), rhs, pvar, tvar, _ = _system(co, film, cav, p_known, ps, model)
    fac = film_factor(a, D, c)
    u = film_apply(fac, rhs)
    return jnp.where(pvar, u, p_known), jnp.where(tvar, u * ps, 1.0), fac



def _known(mesh, cav, p_cav):
    """Pressure where it is not an unknown: ``p_cav`` on the cavitated set, the held pressure in gap cells."""
    nt, nz = mesh.n_theta, mesh.n_z
    film = jnp.broadcast_to((mesh.fixed < 0.5)[:, None], (nt, nz))
    p_fix = jnp.broadcast_to(mesh.p_fixed[:, None], (nt, nz))
    return jnp.where(film, jnp.where(cav, p_cav, 0.0), p_fix)


@functools.partial(jax.custom_jvp, nondiff_argnums=(5, 6))
def _fixed_set(args, cavf, p, phi, fac, kind, model):
    """``(p, phi)`` of the film with the set ``cavf > 0.5`` fixed, given its solution; derivatives implicit.

    ``args = (mesh, d, v, omega_bar, radius, length, clearance, viscosity, p_cav)``. The value is the given
    solution (no solve); the JVP differentiates the equations ``G(u, args) = 0`` at fixed unknowns ``u``
    and applies the factorised matrix once: ``du = -G_u^-1 G_args dargs`` for all tangents together.
    ``(kind, fac)`` is the factorisation the solution came from (:func:`film_factor` of the same matrix):
    the JVP reuses it instead of factorising again, and differentiates the factorisation only when it is
    itself differentiated (:func:`rotorjax._autodiff.known_value`).
    """
    return p, phi


@_fixed_set.defjvp
def _fixed_set_jvp(kind, model, primals, tangents):
    args, cavf, p_in, phi_in, fac_in = primals
    dargs = tangents[0]
    p, phi = _fixed_set(args, cavf, p_in, phi_in, fac_in, kind, model)   # differentiable again (higher orders)
    mesh = args[0]
    nt, nz = mesh.n_theta, mesh.n_z
    cav = cavf > 0.5
    film = jnp.broadcast_to((mesh.fixed < 0.5)[:, None], (nt, nz))
    ps = _pressure_scale(args[3], args[2], args[4], args[6], args[7])
    co, _ = _operators(*args[:8])
    (a, D, c), _, pvar, tvar, eq = _system(co, film, cav, _known(mesh, cav, args[8]), ps, model)

    def residual(ar):                   # scaled film equations at the fixed unknowns
        co_, _ = _operators(*ar[:8])
        pk = _known(ar[0], cav, ar[8])
        return jnp.where(eq, _apply(co_, jnp.where(pvar, p, pk), phi) / co["Ld"], 0.0), pk

    _, (dres, dpk) = jax.jvp(residual, (args,), (dargs,))
    fac = known_value(lambda a_, D_, c_: film_factor(a_, D_, c_)[1], jax.lax.stop_gradient(fac_in), a, D, c)
    du = film_apply((kind, fac), -dres)
    return (p, phi), (jnp.where(pvar, du, dpk), jnp.where(tvar, du * ps, 0.0))

def _factor_shapes(co, film, cav, p_known, ps, model):
    """``(kind, shapes)`` of the factorisation :func:`_linear_solve` returns (nothing is computed)."""
    kinds = []

    def fac(co_):
        k, f = _linear_solve(co_, film, cav, p_known, ps, model)[2]
        kinds.append(k)
        return f
    shapes = jax.eval_shape(fac, co)
    return kinds[0], shapes


def _new_set(p, phi, lam, film, p_cav, ps, model):
    if model == JFO:
        return film & (p - p_cav < ps * (1.0 - phi))
    return film & (p - p_cav < lam)


def cold_start(mesh, d, v, omega_bar, radius, length, clearance, viscosity):
    """The default first cavitated set: the diverging film (where the wedge and squeeze terms draw fluid out)."""
    nt, nz = mesh.n_theta, mesh.n_z
    film = jnp.broadcast_to((mesh.fixed < 0.5)[:, None], (nt, nz))
    sg = jax.lax.stop_gradient
    co, _ = _operators(mesh, *sg((jnp.asarray(d, float), jnp.asarray(v, float), jnp.asarray(omega_bar, float),
                                  jnp.asarray(radius, float), jnp.asarray(length, float),
                                  jnp.asarray(clearance, float), jnp.asarray(viscosity, float))))
    return film & (_apply(co, jnp.zeros((nt, nz)), jnp.ones((nt, nz))) > 0)


def solve_reynolds(mesh, d, v, omega_bar, radius, length, clearance, viscosity, p_cav=0.0,
                   cavitation=SWIFT_STIEBER, max_iter=40, cavitated0=None, maxiter=None, model=None):
    """Pressure field and film force (module docstring).

    Parameters
    ----------
    mesh : FilmMesh
        Bore geometry and mesh (:func:`rotorjax.forces.film_geometry.film_mesh`), ``h0`` relative to ``clearance``.
    d, v : (2,) arrays
        Journal displacement [m] and velocity [m/s] relative to the bush.
    omega_bar : float
        ``(omega_journal + omega_bush) / 2`` [rad/s].
    radius, length, clearance, viscosity : float
        ``R``, ``L`` [m], clearance ``c`` [m] (the scale of ``h0``), ``mu`` [Pa s].
    p_cav : float
        Cavitation pressure (gauge, ambient 0) [Pa].
    cavitation : {'swift_stieber', 'jfo', 'full_film'}
        Cavitation model (static; as ``FiniteJournalBearing.cavitation``; ``model=`` is its deprecated name);
        ``'full_film'`` ignores cavitation (full-Sommerfeld condition).
    max_iter : int
        Active-set iteration budget (static; ``maxiter=`` is its deprecated name).
    cavitated0 : (n_theta, n_z) bool, optional
        Warm start (the ``cavitated`` of a previous solution); default: the diverging part of the film.

    Returns
    -------
    FilmSolution
    """
    model = renamed("solve_reynolds", "model", model, "cavitation", cavitation)
    if model not in (SWIFT_STIEBER, JFO, FULL_FILM):
        raise ValueError(f"solve_reynolds.cavitation: use 'swift_stieber', 'jfo' or 'full_film', got {model!r}")
    max_iter = renamed("solve_reynolds", "maxiter", maxiter, "max_iter", max_iter)
    if model == FULL_FILM:
        max_iter = 0
    nt, nz = mesh.n_theta, mesh.n_z
    d = jnp.asarray(d, float)
    v = jnp.asarray(v, float)
    film = jnp.broadcast_to((mesh.fixed < 0.5)[:, None], (nt, nz))

    def known(cav, pc):
        return _known(mesh, cav, pc)

    sg = jax.lax.stop_gradient
    args = (mesh, d, v, jnp.asarray(omega_bar, float), jnp.asarray(radius, float), jnp.asarray(length, float),
            jnp.asarray(clearance, float), jnp.asarray(viscosity, float), jnp.asarray(p_cav, float))
    sa = sg(args)
    co0, _ = _operators(*sa[:8])
    ps0 = _pressure_scale(sa[3], sa[2], sa[4], sa[6], sa[7])
    pc0 = sa[8]
    if cavitated0 is None:      # cold start: the diverging film (where the wedge and squeeze terms draw fluid out)
        cav = cold_start(mesh, *sa[1:8]) & (max_iter > 0)
    else:
        cav = jnp.asarray(cavitated0, bool) & film

    def body(c):
        it, cav, _, _, _, _, _ = c
        p, phi, fac = _linear_solve(co0, film, cav, known(cav, pc0), ps0, model)
        lam = jnp.where(film, _apply(co0, p, phi) / co0["Ld"], 0.0)
        new = _new_set(p, phi, lam, film, pc0, ps0, model)
        return it + 1, new, jnp.any(new != cav), p, phi, cav, fac[1]

    def cond(c):
        return (c[0] < max_iter) & c[2]

    if max_iter > 0:
        z = jnp.zeros((nt, nz))
        kind, shapes = _factor_shapes(co0, film, cav, known(cav, pc0), ps0, model)
        fac0 = jax.tree_util.tree_map(lambda s_: jnp.zeros(s_.shape, s_.dtype), shapes)
        it, _, changed, p_, phi_, cav, fac = jax.lax.while_loop(
            cond, body, (jnp.zeros((), jnp.int32), cav, jnp.asarray(True), z, z + 1.0, cav, fac0))
    else:                       # full film: one solve
        it, changed = jnp.zeros((), jnp.int32), jnp.asarray(False)
        p_, phi_, (kind, fac) = _linear_solve(co0, film, cav, known(cav, pc0), ps0, model)
    # (p_, phi_) solve the film with the set ``cav`` they were computed with; their derivatives are those of that
    # linear problem (the implicit function theorem at a non-degenerate active set), from one more application
    # of the factorised matrix per tangent (:func:`_fixed_set`)
    p, phi = _fixed_set(args, cav.astype(float), p_, phi_, fac, kind, model)
    h = clearance * mesh.h0 - (d[0] * jnp.cos(mesh.theta) + d[1] * jnp.sin(mesh.theta))[:, None]
    result = jnp.where(changed, RESULTS.max_iterations_reached, RESULTS.successful).astype(jnp.int32)
    dth = 2.0 * math.pi / nt
    dz = 0.5 * length / nz
    pr = p
    w = 2.0 * radius * dth * dz                                   # both halves of the bearing
    ps_ = jnp.sum(pr, axis=1)
    force = -w * jnp.stack([jnp.sum(ps_ * jnp.cos(mesh.theta)), jnp.sum(ps_ * jnp.sin(mesh.theta))])
    return FilmSolution(pressure=pr, fraction=phi, h=h, force=force, cavitated=cav.astype(bool),
                        result=result, iterations=it)


def film_outputs(sol, mesh, omega_journal, omega_bush, radius, length, viscosity):
    """Engineering outputs of a :class:`FilmSolution`.

    Returns a dict: ``min_film`` [m] (over film cells), ``peak_pressure`` [Pa], ``side_leakage``
    [m^3/s] (axial flow out of both ends, ``q_z = -h^3/(12 mu) dp/dz`` at ``z = +-L/2``),
    ``friction_torque`` [N m] and ``friction_power`` [W] on the journal (Couette shear
    ``mu R (omega_j - omega_b) phi / h`` over the film plus the Poiseuille part ``(h/2R) dp/dtheta``;
    Hamrock 1994 eq. 10.52).
    """
    nt, nz = mesh.n_theta, mesh.n_z
    dth = 2.0 * math.pi / nt
    dz = 0.5 * length / nz
    film = mesh.fixed < 0.5
    p, h, phi = sol.pressure, sol.h, sol.fraction
    hz = h[:, -1]                                                  # thickness at the last cell (end face ~ same)
    q_end = jnp.sum(jnp.where(film, hz ** 3 / (12.0 * viscosity) * p[:, -1] / (0.5 * dz) * radius * dth, 0.0))
    dpdth = (jnp.roll(p, -1, axis=0) - jnp.roll(p, 1, axis=0)) / (2.0 * dth)
    tau = viscosity * radius * (omega_journal - omega_bush) * phi / h + h / (2.0 * radius) * dpdth
    torque = 2.0 * jnp.sum(jnp.where(film[:, None], tau, 0.0)) * radius * radius * dth * dz
    return dict(min_film=jnp.min(jnp.where(film[:, None], h, jnp.inf)), peak_pressure=jnp.max(p),
                side_leakage=2.0 * q_end, friction_torque=torque,
                friction_power=torque * (omega_journal - omega_bush))
