"""Static equilibrium with nonlinear force elements, and its continuation over a speed grid.

Equilibrium (free DOFs, speed ``W``):

    R(q) = K(W) q - f_g - f_c - sum_e U_e F_e(U_e^T q, 0, W, t) = 0,

``f_g = M r_g`` the consistent gravity load, ``f_c`` constant loads, ``F_e`` the
force elements (:mod:`rotorjax.forces`) on their ports ``U_e``. Solved by
Newton's method with the exact Jacobian ``K - U (dF/dd) U^T`` (element
Jacobians by ``jax.jacfwd``) in a trust region on the element displacements
that keeps every element inside its clearance and does not increase ``|R|``. The solve is wrapped in
``jax.lax.custom_root``: the equilibrium is differentiable with respect to any
model or element parameter (implicit function theorem), in forward and
reverse mode.

For journal bearings the equilibrium depends on speed: :func:`bearing_tables`
solves it at every speed of a grid (continuation from the highest speed down)
and tabulates the linearised coefficients of every element there
(:mod:`rotorjax.analysis.time.linearise` turns them into bearings).
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import require_x64
from ..._deprecate import renamed
from ..._pytree import StaticArray, pytree_dataclass
from ..._results import RESULTS, HasResult
from ..._validate import grid
from ...model.assembly import assemble
from .ports import check_elements, clearance_ratios, element_forces, gravity_load, length_scale, load_vector, \
    port_matrix

__all__ = ["Equilibrium", "static_equilibrium", "bearing_tables"]


@pytree_dataclass(static=())
class Equilibrium(HasResult):
    """Static equilibrium.

    Attributes
    ----------
    q : (n_dof,) displacements on the free DOFs [m, rad]
    displacements : (n_e, 2) element (relative) displacements [m]
    forces : (n_e, 2) element forces on their nodes [N]
    eccentricity : (n_e,) clearance ratios (eccentricity ratio for fluid-film elements)
    converged : bool
    iterations : int
    residual : float, ``max |R|`` [N]
    result : int (property), ``RESULTS.successful``, ``nonfinite`` (NaN/inf in ``q``) or
        ``max_iterations_reached``
    """

    q: object
    displacements: object
    forces: object
    eccentricity: object
    converged: object
    iterations: object
    residual: object

    @property
    def result(self):
        """The outcome as a :data:`rotorjax.RESULTS` code (traceable; batched with ``converged``)."""
        finite = jnp.all(jnp.isfinite(self.q), axis=-1)
        code = jnp.where(self.converged, RESULTS.successful, RESULTS.max_iterations_reached)
        return jnp.where(~finite, RESULTS.nonfinite, code).astype(jnp.int32)


def _newton_static(R_of, J_of, ratio_of, M, U, q0, tol, scale, maxiter, lam):
    """Newton steps ``(J + lam M) dq = -R`` in a trust region on the element ports.

    ``lam`` is tiny (1e-9 of the stiffest ``K/M`` ratio): it only keeps the step
    finite where ``J`` is singular (rigid-body directions, elements without
    stiffness inside a clearance). The port part of the step ``U^T dq`` is
    limited to a radius that starts at half the smallest clearance, doubles
    after every accepted step and shrinks fourfold after a rejected one
    (residual increased, non-finite, or an element beyond 99.5 % of its
    clearance). Converged when a full, accepted step is below
    ``tol (scale + |q|)``.
    """
    def cond(c):
        it, q, rad, conv = c
        return (it < maxiter) & ~conv

    def body(c):
        it, q, rad, _ = c
        r = R_of(q)
        dq = jnp.linalg.solve(J_of(q) + lam * M, -r)
        port = jnp.max(jnp.abs(U.T @ dq)) if U.shape[1] else jnp.asarray(0.0)
        alpha = jnp.minimum(1.0, rad / jnp.maximum(port, 1e-300))
        qn = q + alpha * dq
        rn = R_of(qn)
        small = (alpha == 1.0) & (jnp.max(jnp.abs(dq)) <= tol * (scale + jnp.max(jnp.abs(q))))
        ok = jnp.all(jnp.isfinite(rn)) & jnp.all(jnp.isfinite(qn)) & jnp.all(ratio_of(qn) < 0.995)
        # not increased (to round-off): rigid drift inside a clearance, where R does not change, is progress
        ok = ok & ((jnp.sum(rn * rn) <= (1.0 + 1e-8) * jnp.sum(r * r)) | small)
        return it + 1, jnp.where(ok, qn, q), jnp.where(ok, 2.0 * rad, 0.25 * rad), ok & small

    it, q, _, conv = jax.lax.while_loop(cond, body, (jnp.zeros((), int), q0, 0.5 * scale, jnp.asarray(False)))
    # float aux: custom_root's JVP rule rejects bool/int aux tangents
    return q, ((conv & jnp.all(jnp.isfinite(q))).astype(float), it.astype(float))


def _equilibrium(rotor, elements, speed, K, f0, t, q0, use_q0, tol, maxiter, U_np, Mass=None):
    elements = tuple(e.bind(rotor) for e in elements)
    U = jnp.asarray(U_np)
    ne = len(elements)
    p = 2 * ne
    zero = jnp.zeros(p)
    scale = length_scale(elements)

    def F_of(dp):
        return element_forces(elements, dp, zero, speed, t)

    def R_of(q):
        return K @ q - f0 - (U @ F_of(U.T @ q) if ne else 0.0)

    def J_of(q):
        if not ne:
            return K
        Je = jax.jacfwd(F_of)(U.T @ q)
        return K - U @ Je @ U.T

    def ratio_of(q):
        return clearance_ratios(elements, U.T @ q) if ne else jnp.zeros(1)

    M = assemble(rotor, 0.0).M if Mass is None else Mass
    # regularisation: a small fraction of the stiffest DOF's K/M ratio (steps are nearly pure Newton)
    lam = 1e-9 * jnp.max(jnp.abs(jnp.diag(K)) / jnp.diag(M))

    def solve(f, x0):
        return _newton_static(f, J_of, ratio_of, M, U, x0, tol, scale, maxiter, lam)

    def tangent_solve(g, y):
        return jnp.linalg.solve(jax.jacfwd(g)(y), y)

    # initial guess: q0 where use_q0, else the linearisation at the element centres (d = 0, v = 0) scaled inside
    # the clearances, or zero when that is worse (elements without stiffness at the centre)
    qz = jnp.zeros(K.shape[0])
    ql = jnp.linalg.solve(J_of(qz) + lam * M, f0 + (U @ F_of(zero) if ne else 0.0))
    ql = ql * jnp.minimum(1.0, 0.5 / jnp.maximum(jnp.max(ratio_of(ql)), 1e-300))
    res = lambda q: jnp.sum(R_of(q) ** 2)     # noqa: E731
    ql = jnp.where(jnp.all(jnp.isfinite(ql)) & (res(ql) < res(qz)), ql, qz)
    q0 = jnp.where(use_q0, q0, ql)
    q, (conv, it) = jax.lax.custom_root(R_of, q0, solve, tangent_solve, has_aux=True)
    conv, it = jax.lax.stop_gradient(conv) > 0.5, jax.lax.stop_gradient(it).astype(int)
    dp = U.T @ q
    F = F_of(dp)
    return Equilibrium(q=q, displacements=dp.reshape(ne, 2), forces=F.reshape(ne, 2),
                       eccentricity=ratio_of(q)[:ne], converged=conv, iterations=it,
                       residual=jnp.max(jnp.abs(R_of(q))))


def _key(U):
    return StaticArray(U)


def _eq_impl(rotor, elements, speed, K, M, f0, t, q0, use_q0, tol, maxiter, U_key):
    return _equilibrium(rotor, elements, speed, K, f0, t, q0, use_q0, tol, maxiter, U_key.a, M)


_eq_jit = jax.jit(_eq_impl, static_argnames=("maxiter", "U_key"))


def static_equilibrium(rotor, elements=(), speed=0.0, gravity=None, loads=None, t=0.0, q0=None, tol=1e-10,
                       max_iter=100, raise_on_failure=True, maxiter=None):
    """Static equilibrium of a rotor with nonlinear force elements (module docstring).

    Parameters
    ----------
    rotor : Rotor
        The linear model (its own bearings stay linear).
    elements : sequence of force elements
    speed : float
        Reference speed [rad/s] (bearing coefficients, journal-bearing load capacity).
    gravity : float or (2,), optional
        ``g`` [m/s^2] acting along -y, or ``(gx, gy)``.
    loads : list of (node, dof, value) or (n_dof,) array, optional
    t : float
        Time passed to the elements (ball-bearing cage position).
    q0 : (n_dof,) array, optional
        Initial guess (default: the linearisation at the element centres, scaled into the clearances).
    tol : float
        Convergence on the Newton step relative to ``clearance + |q|``.
    max_iter : int
        Iteration cap of the Newton solver.
    raise_on_failure : bool
        Raise ``ValueError`` when Newton does not converge (outside transformations).
    maxiter : int, optional
        Deprecated name of ``max_iter``.

    Returns
    -------
    Equilibrium

    Notes
    -----
    A rotor held only by uncentred squeeze-film dampers, or journal bearings at
    zero speed, has no static stiffness: there is no equilibrium and the
    solver reports ``converged=False``.
    """
    require_x64()
    max_iter = renamed("static_equilibrium", "maxiter", maxiter, "max_iter", max_iter)
    elements = check_elements(rotor, elements)
    M = assemble(rotor, 0.0).M
    f0 = gravity_load(rotor, M, gravity) + load_vector(rotor, loads)
    U = port_matrix(rotor, elements)
    eq = _eq_jit(rotor, elements, jnp.asarray(speed, float), assemble(rotor, speed).K, M, f0, jnp.asarray(t, float),
                 jnp.zeros(rotor.n_dof) if q0 is None else jnp.asarray(q0, float), jnp.asarray(q0 is not None),
                 jnp.asarray(tol, float), int(max_iter), _key(U))
    if raise_on_failure and not isinstance(eq.converged, jax.core.Tracer) and not bool(eq.converged):
        raise ValueError(f"static_equilibrium: Newton did not converge in {int(eq.iterations)} iterations at "
                         f"speed {float(speed):.6g} rad/s (residual {float(eq.residual):.3g} N, eccentricity ratios "
                         f"{np.round(np.asarray(eq.eccentricity), 4).tolist()}); fluid-film bearings carry no load at "
                         "zero speed and uncentred squeeze-film dampers none at rest")
    return eq


# ------------------------------------------------------------------------------------- speed grids
@jax.jit
def _linearize_all(elements, dps, speed, t):
    """(n_e, 2, 2) stiffness and damping of every element at its displacement, zero velocity."""
    KC = [e.linearize(dps[i], jnp.zeros(2), speed, t) for i, e in enumerate(elements)]
    return jnp.stack([k for k, _ in KC]), jnp.stack([c for _, c in KC])


def bearing_tables(rotor, elements, speeds, gravity=None, loads=None, t=0.0, tol=1e-10, max_iter=100, maxiter=None):
    """Equilibrium and linearised coefficients of every element at every speed of a grid.

    Continuation: the equilibrium is solved from the highest speed down, each
    from the previous converged solution (one compiled equilibrium solver,
    called once per speed; not itself traceable; differentiate
    :func:`static_equilibrium` instead). ``max_iter`` is the Newton iteration cap at each speed (``maxiter``:
    its deprecated name).

    Returns
    -------
    dict
        ``speeds`` (n_s,), ``K``, ``C`` (n_s, n_e, 2, 2), ``equilibrium``
        (:class:`Equilibrium` with a leading speed axis), ``converged`` (n_s,).
    """
    require_x64()
    max_iter = renamed("bearing_tables", "maxiter", maxiter, "max_iter", max_iter)
    elements = check_elements(rotor, elements)
    grid("bearing_tables.speeds", speeds)
    sp = np.atleast_1d(np.asarray(speeds, float))
    M = assemble(rotor, 0.0).M
    f0 = gravity_load(rotor, M, gravity) + load_vector(rotor, loads)
    key = _key(port_matrix(rotor, elements))
    bound = tuple(e.bind(rotor) for e in elements)
    q, use = jnp.zeros(rotor.n_dof), jnp.asarray(False)
    eqs, Ks, Cs = [None] * sp.size, [None] * sp.size, [None] * sp.size
    for i in np.argsort(-sp, kind="stable"):                 # continuation from the highest speed down
        w = jnp.asarray(sp[i])
        eq = _eq_jit(rotor, elements, w, assemble(rotor, w).K, M, f0, jnp.asarray(t, float), q, use,
                     jnp.asarray(tol, float), int(max_iter), key)
        if bool(eq.converged):
            q, use = eq.q, jnp.asarray(True)
        Ks[i], Cs[i] = _linearize_all(bound, eq.displacements, w, jnp.asarray(t, float))
        eqs[i] = eq
    eqs = jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *eqs)
    return dict(speeds=jnp.asarray(sp), K=jnp.stack(Ks), C=jnp.stack(Cs), equilibrium=eqs, converged=eqs.converged)
