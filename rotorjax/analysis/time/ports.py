"""Static equilibrium with nonlinear bearings, and linearisation of force elements by autodiff.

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

Linearisation: ``K_e = -dF/dd``, ``C_e = -dF/dv`` at the equilibrium, the 8
coefficients of a linear bearing (:func:`linearize_element`). For journal
bearings the coefficients depend on speed through the equilibrium;
:func:`bearing_tables` solves the equilibrium at every speed of a grid
(continuation from the highest speed down) and :func:`linearized_rotor`
returns the rotor with the elements replaced by tabulated
:class:`rotorjax.Bearing` s, ready for :func:`rotorjax.campbell`,
:func:`rotorjax.modal` and :func:`rotorjax.stability_threshold`.

The helpers :func:`port_matrix`, :func:`gravity_load`, :func:`load_vector`
are shared with the transient engine, and :func:`transient_basis` builds its
reduction basis: undamped modes plus the static (residual-flexibility) shapes
of unit loads at the element ports.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import require_x64
from ..._pytree import StaticArray, pytree_dataclass
from ..._results import RESULTS, HasResult
from ..._validate import speeds_array
from ...forces.linear import ForceElement
from ...model.assembly import assemble
from ...model.bearing import Bearing

__all__ = ["Equilibrium", "static_equilibrium", "linearize_element", "bearing_tables", "linearized_bearings",
           "linearized_rotor", "port_matrix", "gravity_load", "load_vector", "element_forces", "check_elements",
           "transient_basis", "with_bearings"]


# ------------------------------------------------------------------------------------- shared helpers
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


def _map_elements(elements, fn, *per_element):
    """``fn(element, *args_i)`` for every element, vmapped within groups of identical structure; stacked in order."""
    out = [None] * len(elements)
    for idx in _groups(elements):
        if len(idx) == 1:
            i = idx[0]
            out[i] = fn(elements[i], *(a[i] for a in per_element))
            continue
        stacked = jax.tree_util.tree_map(lambda *xs: jnp.stack([jnp.asarray(x, float) for x in xs]),
                                         *[_anonymous(elements[i]) for i in idx])
        sel = np.asarray(idx)
        res = jax.vmap(fn)(stacked, *(a[sel] for a in per_element))
        for j, i in enumerate(idx):
            out[i] = res[j]
    return jnp.stack(out)


def element_forces(elements, dp, vp, speed, t, angle=None):
    """Stacked forces (2 n_e,) of ``elements`` from stacked port displacements/velocities.

    Elements of identical structure are evaluated by one ``vmap`` (one compiled kernel).
    """
    if not elements:
        return jnp.zeros(0)
    d, v = dp.reshape(-1, 2), vp.reshape(-1, 2)
    return _map_elements(elements, lambda e, di, vi: e.force(di, vi, speed, t, angle), d, v).reshape(-1)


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


# ------------------------------------------------------------------------------------- equilibrium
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


_Key = StaticArray      # hashable static array (rotorjax._pytree.StaticArray)


def _key(U):
    return _Key(U)


def _eq_impl(rotor, elements, speed, K, M, f0, t, q0, use_q0, tol, maxiter, U_key):
    return _equilibrium(rotor, elements, speed, K, f0, t, q0, use_q0, tol, maxiter, U_key.a, M)


_eq_jit = jax.jit(_eq_impl, static_argnames=("maxiter", "U_key"))


def static_equilibrium(rotor, elements=(), speed=0.0, gravity=None, loads=None, t=0.0, q0=None, tol=1e-10,
                       maxiter=100, raise_on_failure=True):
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
    maxiter : int
    raise_on_failure : bool
        Raise ``ValueError`` when Newton does not converge (outside transformations).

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
    elements = check_elements(rotor, elements)
    M = assemble(rotor, 0.0).M
    f0 = gravity_load(rotor, M, gravity) + load_vector(rotor, loads)
    U = port_matrix(rotor, elements)
    eq = _eq_jit(rotor, elements, jnp.asarray(speed, float), assemble(rotor, speed).K, M, f0, jnp.asarray(t, float),
                 jnp.zeros(rotor.n_dof) if q0 is None else jnp.asarray(q0, float), jnp.asarray(q0 is not None),
                 jnp.asarray(tol, float), int(maxiter), _key(U))
    if raise_on_failure and not isinstance(eq.converged, jax.core.Tracer) and not bool(eq.converged):
        raise ValueError(f"static_equilibrium: Newton did not converge in {int(eq.iterations)} iterations at "
                         f"speed {float(speed):.6g} rad/s (residual {float(eq.residual):.3g} N, eccentricity ratios "
                         f"{np.round(np.asarray(eq.eccentricity), 4).tolist()}); fluid-film bearings carry no load at "
                         "zero speed and uncentred squeeze-film dampers none at rest")
    return eq


def linearize_element(element, d=(0.0, 0.0), v=(0.0, 0.0), speed=0.0, t=0.0, angle=None):
    """8 coefficients of a force element at a state: ``K = -dF/dd``, ``C = -dF/dv`` (forward-mode autodiff).

    Returns
    -------
    (K, C) : (2, 2) arrays [N/m], [N s/m]
    """
    return element.linearize(d, v, speed, t, angle)


# ------------------------------------------------------------------------------------- speed grids
@jax.jit
def _linearize_all(elements, dps, speed, t):
    """(n_e, 2, 2) stiffness and damping of every element at its displacement, zero velocity."""
    KC = [e.linearize(dps[i], jnp.zeros(2), speed, t) for i, e in enumerate(elements)]
    return jnp.stack([k for k, _ in KC]), jnp.stack([c for _, c in KC])


def bearing_tables(rotor, elements, speeds, gravity=None, loads=None, t=0.0, tol=1e-10, maxiter=100):
    """Equilibrium and linearised coefficients of every element at every speed of a grid.

    Continuation: the equilibrium is solved from the highest speed down, each
    from the previous converged solution (one compiled equilibrium solver,
    called once per speed; not itself traceable; differentiate
    :func:`static_equilibrium` instead).

    Returns
    -------
    dict
        ``speeds`` (n_s,), ``K``, ``C`` (n_s, n_e, 2, 2), ``equilibrium``
        (:class:`Equilibrium` with a leading speed axis), ``converged`` (n_s,).
    """
    require_x64()
    elements = check_elements(rotor, elements)
    speeds_array("bearing_tables.speeds", speeds)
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
                     jnp.asarray(tol, float), int(maxiter), key)
        if bool(eq.converged):
            q, use = eq.q, jnp.asarray(True)
        Ks[i], Cs[i] = _linearize_all(bound, eq.displacements, w, jnp.asarray(t, float))
        eqs[i] = eq
    eqs = jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *eqs)
    return dict(speeds=jnp.asarray(sp), K=jnp.stack(Ks), C=jnp.stack(Cs), equilibrium=eqs, converged=eqs.converged)


def linearized_bearings(rotor, elements, speeds, gravity=None, loads=None, t=0.0, names=None):
    """Tabulated :class:`rotorjax.Bearing` s linearised from nonlinear elements at their equilibria.

    Parameters
    ----------
    rotor, elements, gravity, loads, t
        As for :func:`static_equilibrium`; ``rotor`` is the model *without* the elements.
    speeds : (n_s,) array
        Strictly increasing speed grid [rad/s]; every speed must have an equilibrium.

    Returns
    -------
    list of Bearing
        One per element, coefficients tabulated at ``speeds`` (linear
        interpolation in between, held beyond the ends).

    Raises
    ------
    ValueError
        Naming the first speed without equilibrium.
    """
    require_x64()
    sp = np.atleast_1d(np.asarray(speeds, float))
    speeds_array("linearized_bearings.speeds", speeds)
    tab = bearing_tables(rotor, elements, sp, gravity, loads, t)
    conv = np.asarray(tab["converged"])
    if not conv.all():
        bad = sp[~conv]
        raise ValueError(f"linearized_bearings: no static equilibrium at speed {bad[0]:.6g} rad/s "
                         f"({(~conv).sum()} of {sp.size} speeds); fluid-film bearings need speed > 0 to carry load")
    K, C = np.asarray(tab["K"]), np.asarray(tab["C"])
    out = []
    for i, e in enumerate(elements):
        kw = {f"k{a}{b}": K[:, i, r, s] for r, a in enumerate("xy") for s, b in enumerate("xy")}
        kw.update({f"c{a}{b}": C[:, i, r, s] for r, a in enumerate("xy") for s, b in enumerate("xy")})
        name = (names[i] if names else getattr(e, "name", "")) or f"linearized {type(e).__name__}"
        out.append(Bearing(int(e.node), speeds=sp, node2=getattr(e, "node2", None), name=name, **kw))
    return out


def with_bearings(rotor, bearings):
    """Copy of ``rotor`` with extra bearings appended (:func:`rotorjax.model.add_bearings`)."""
    from ...model.edit import add_bearings
    return add_bearings(rotor, bearings)


def linearized_rotor(rotor, elements, speeds, gravity=None, loads=None, t=0.0):
    """The rotor with nonlinear elements replaced by bearings linearised at their equilibria on a speed grid.

    For a rotor in short journal bearings this turns load and speed into
    speed-dependent 8-coefficient bearings, so ``rj.campbell``,
    ``rj.stability_threshold`` and ``rj.modal`` follow from the physics.

    Returns
    -------
    Rotor
    """
    require_x64()
    return with_bearings(rotor, linearized_bearings(rotor, elements, speeds, gravity, loads, t))


# ------------------------------------------------------------------------------------- reduction
def transient_basis(rotor, n_basis, elements=(), speed=0.0, shift=None):
    """Reduction basis for transients: :func:`rotorjax.modal_basis` plus attachment shapes at the element ports.

    ``modal_basis`` adds static shapes only at the rotor's own bearings; nonlinear
    elements act elsewhere, so their ports get static (residual-flexibility)
    shapes ``(K_ref + s M)^-1 U`` as well, with ``K_ref`` the symmetric
    stiffness plus each element linearised at zero displacement (positive part).
    The result is re-orthonormalised (``T^T M T = I``) by a Rayleigh-Ritz step.

    Parameters
    ----------
    rotor : Rotor
    n_basis : int
        Undamped modes kept (as for ``modal_basis``).
    elements : sequence of force elements
    speed : float
        Speed for the stiffness.
    shift : float, optional
        Mass shift ``s`` (free-free rotors); default ``1e-6 * max(diag K / diag M)``.

    Returns
    -------
    T : (n_dof, m) numpy array
    """
    require_x64()
    import scipy.linalg
    from ...reduction import modal_basis
    elements = check_elements(rotor, elements)
    T0 = np.asarray(modal_basis(rotor, n_basis, speed))
    if not elements:
        return T0
    s = assemble(rotor, speed)
    M, K = np.asarray(s.M), np.asarray(s.K)
    K = 0.5 * (K + K.T)
    U = port_matrix(rotor, elements)
    for i, e in enumerate(tuple(e.bind(rotor) for e in elements)):
        Ke = np.asarray(e.linearize((0.0, 0.0), (0.0, 0.0), speed, 0.0)[0])
        w, V = np.linalg.eigh(0.5 * (Ke + Ke.T))
        K = K + U[:, 2 * i:2 * i + 2] @ (V * np.maximum(w, 0.0)) @ V.T @ U[:, 2 * i:2 * i + 2].T
    sh = 1e-6 * np.max(np.diag(K) / np.diag(M)) if shift is None else float(shift)
    S = np.linalg.solve(K + sh * M, U)
    S = S - T0 @ (T0.T @ (M @ S))
    g, V = np.linalg.eigh(S.T @ M @ S)
    keep = g > 1e-12 * g.max()
    Phi = np.concatenate([T0, (S @ V[:, keep]) / np.sqrt(g[keep])], axis=1)
    Mr, Kr = Phi.T @ M @ Phi, Phi.T @ K @ Phi
    _, Q = scipy.linalg.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
    return Phi @ Q
