"""Static equilibrium with nonlinear bearings, and linearisation of force elements by autodiff.

Equilibrium (free DOFs, speed ``W``):

    R(q) = K(W) q - f_g - f_c - sum_e U_e F_e(U_e^T q, 0, W, t) = 0,

``f_g = M r_g`` the consistent gravity load, ``f_c`` constant loads, ``F_e`` the
force elements (:mod:`rotorjax.forces`) on their ports ``U_e``. Solved by
Newton's method with the exact Jacobian ``K - U (dF/dd) U^T`` (element
Jacobians by ``jax.jacfwd``) and step halving that keeps every element inside
its clearance and decreases ``|R|``. The solve is wrapped in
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
are shared with the transient engine.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from .._config import require_x64
from .._pytree import pytree_dataclass
from .._validate import speeds_array
from ..forces.linear import ForceElement
from ..model.assembly import assemble
from ..model.bearing import Bearing

__all__ = ["Equilibrium", "static_equilibrium", "linearize_element", "bearing_tables", "linearized_bearings",
           "linearized_rotor", "port_matrix", "gravity_load", "load_vector", "element_forces", "check_elements"]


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


def element_forces(elements, dp, vp, speed, t, angle=None):
    """Stacked forces (2 n_e,) of ``elements`` from stacked port displacements/velocities."""
    if not elements:
        return jnp.zeros(0)
    d, v = dp.reshape(-1, 2), vp.reshape(-1, 2)
    return jnp.stack([e.force(d[i], v[i], speed, t, angle) for i, e in enumerate(elements)]).reshape(-1)


def clearance_ratios(elements, dp):
    """(n_e,) clearance ratios of ``elements`` at stacked port displacements."""
    if not elements:
        return jnp.zeros(0)
    d = dp.reshape(-1, 2)
    return jnp.stack([jnp.asarray(e.clearance_ratio(d[i]), float) for i, e in enumerate(elements)])


def length_scale(elements):
    """Smallest element length scale (clearance) [m]; 1e-6 without elements."""
    if not elements:
        return jnp.asarray(1e-6)
    return jnp.min(jnp.stack([jnp.asarray(e.length_scale(), float) for e in elements]))


# ------------------------------------------------------------------------------------- equilibrium
@pytree_dataclass(static=())
class Equilibrium:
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
    """

    q: object
    displacements: object
    forces: object
    eccentricity: object
    converged: object
    iterations: object
    residual: object


def _newton_static(R_of, J_of, ratio_of, q0, tol, scale, maxiter):
    """Newton with step halving; converged when the full Newton step is below ``tol (scale + |q|)``."""
    def cond(c):
        it, q, conv = c
        return (it < maxiter) & ~conv

    def body(c):
        it, q, _ = c
        r = R_of(q)
        dq = jnp.linalg.solve(J_of(q), -r)
        small = jnp.max(jnp.abs(dq)) <= tol * (scale + jnp.max(jnp.abs(q)))
        n0 = jnp.sqrt(jnp.sum(r * r))

        def bad(alpha):
            qn = q + alpha * dq
            rn = R_of(qn)
            out = jnp.any(ratio_of(qn) >= 0.995) | ~jnp.all(jnp.isfinite(rn))
            return out | (jnp.sqrt(jnp.sum(rn * rn)) > (1.0 - 1e-4 * alpha) * n0)

        alpha = jax.lax.while_loop(lambda a: ~small & bad(a) & (a > 1e-6), lambda a: 0.5 * a, jnp.asarray(1.0))
        return it + 1, q + alpha * dq, small

    it, q, conv = jax.lax.while_loop(cond, body, (jnp.zeros((), int), q0, jnp.asarray(False)))
    return q, (conv & jnp.all(jnp.isfinite(q)), it)


def _equilibrium(rotor, elements, speed, f0, t, q0, tol, maxiter, U_np):
    elements = tuple(e.bind(rotor) for e in elements)
    K = assemble(rotor, speed).K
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

    def solve(f, x0):
        return _newton_static(f, J_of, ratio_of, x0, tol, scale, maxiter)

    def tangent_solve(g, y):
        return jnp.linalg.solve(jax.jacfwd(g)(y), y)

    if q0 is None:
        # start from the linearisation at the element centres (d = 0, v = 0)
        q0 = jnp.linalg.solve(J_of(jnp.zeros(K.shape[0])), f0 + (U @ F_of(zero) if ne else 0.0))
        r0 = ratio_of(q0)
        q0 = q0 * jnp.minimum(1.0, 0.5 / jnp.maximum(jnp.max(r0), 1e-300))
    q, (conv, it) = jax.lax.custom_root(R_of, q0, solve, tangent_solve, has_aux=True)
    dp = U.T @ q
    F = F_of(dp)
    return Equilibrium(q=q, displacements=dp.reshape(ne, 2), forces=F.reshape(ne, 2),
                       eccentricity=ratio_of(q)[:ne], converged=conv, iterations=it,
                       residual=jnp.max(jnp.abs(R_of(q))))


class _Key:
    """Hashable wrapper of a numpy array, for static (compile-time) arguments."""

    def __init__(self, a):
        self.a = np.asarray(a)
        self._h = hash((self.a.shape, self.a.tobytes()))

    def __hash__(self):
        return self._h

    def __eq__(self, other):
        return isinstance(other, _Key) and self.a.shape == other.a.shape and np.array_equal(self.a, other.a)


def _key(U):
    return _Key(U)


def _eq_impl(rotor, elements, speed, f0, t, q0, tol, maxiter, U_key):
    return _equilibrium(rotor, elements, speed, f0, t, q0, tol, maxiter, U_key.a)


_eq_jit = jax.jit(_eq_impl, static_argnames=("maxiter", "U_key"))


def static_equilibrium(rotor, elements=(), speed=0.0, gravity=None, loads=None, t=0.0, q0=None, tol=1e-10,
                       maxiter=60, raise_on_failure=True):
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
    eq = _eq_jit(rotor, elements, jnp.asarray(speed, float), f0, jnp.asarray(t, float),
                 None if q0 is None else jnp.asarray(q0, float), jnp.asarray(tol, float), int(maxiter), _key(U))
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
def _tables_impl(rotor, elements, speeds, f0, t, tol, maxiter, U_key):
    order = jnp.argsort(-speeds)
    U = jnp.asarray(U_key.a)

    def body(q_prev, w):
        eq = _equilibrium(rotor, elements, w, f0, t, q_prev, tol, maxiter, U_key.a)
        bound = tuple(e.bind(rotor) for e in elements)
        KC = [bound[i].linearize(eq.displacements[i], jnp.zeros(2), w, t) for i in range(len(elements))]
        K = jnp.stack([k for k, _ in KC])
        C = jnp.stack([c for _, c in KC])
        q_next = jnp.where(eq.converged, eq.q, q_prev)
        return q_next, (eq, K, C)

    eq0 = _equilibrium(rotor, elements, speeds[order[0]], f0, t, None, tol, maxiter, U_key.a)
    _, (eqs, K, C) = jax.lax.scan(body, eq0.q, speeds[order])
    inv = jnp.argsort(order)
    take = lambda a: a[inv]     # noqa: E731
    del U
    return jax.tree_util.tree_map(take, eqs), take(K), take(C)


_tables_jit = jax.jit(_tables_impl, static_argnames=("maxiter", "U_key"))


def bearing_tables(rotor, elements, speeds, gravity=None, loads=None, t=0.0, tol=1e-10, maxiter=60):
    """Equilibrium and linearised coefficients of every element at every speed of a grid.

    Continuation: the equilibrium is solved from the highest speed down, each
    from the previous solution.

    Returns
    -------
    dict
        ``speeds`` (n_s,), ``K``, ``C`` (n_s, n_e, 2, 2), ``equilibrium``
        (:class:`Equilibrium` with a leading speed axis), ``converged`` (n_s,).
    """
    require_x64()
    elements = check_elements(rotor, elements)
    speeds_array("bearing_tables.speeds", speeds)
    sp = jnp.atleast_1d(jnp.asarray(speeds, float))
    M = assemble(rotor, 0.0).M
    f0 = gravity_load(rotor, M, gravity) + load_vector(rotor, loads)
    U = port_matrix(rotor, elements)
    eqs, K, C = _tables_jit(rotor, elements, sp, f0, jnp.asarray(t, float), jnp.asarray(tol, float), int(maxiter),
                            _key(U))
    return dict(speeds=sp, K=K, C=C, equilibrium=eqs, converged=eqs.converged)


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
    sp = np.atleast_1d(np.asarray(speeds, float))
    if sp.size < 1 or np.any(np.diff(sp) <= 0):
        raise ValueError(f"linearized_bearings.speeds: must be strictly increasing, got {sp.tolist()[:8]}")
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
    """Copy of ``rotor`` with extra (ground or inter-shaft) bearings appended.

    The core :class:`~rotorjax.Rotor` has no public way to add bearings to a
    built model; this extends its static topology and bearing tuple the way
    ``Rotor.build`` lays them out (bearings without ``support``).
    """
    from ..model.rotor import _bearing_leaves
    topo = rotor.topology
    brg, supp = rotor.bearings
    nodes = list(topo.bearing_nodes)
    leaves = list(brg)
    for b in bearings:
        if b.support is not None:
            raise ValueError("with_bearings: bearings with a Support cannot be appended to a built rotor")
        for f in (b.node, b.node2):
            if f is not None and not 0 <= f < topo.n_nodes:
                raise ValueError(f"with_bearings: node {f} does not exist (nodes 0..{topo.n_nodes - 1})")
        nodes.append((b.node, -1 if b.node2 is None else b.node2, -1))
        leaves.append(_bearing_leaves(b))
    names = rotor.names if rotor.names else ((), ())
    new_topo = topo.replace(bearing_nodes=tuple(nodes))
    return rotor.replace(bearings=(tuple(leaves), supp), topology=new_topo,
                         names=(names[0], tuple(names[1]) + tuple(b.name for b in bearings)))


def linearized_rotor(rotor, elements, speeds, gravity=None, loads=None, t=0.0):
    """The rotor with nonlinear elements replaced by bearings linearised at their equilibria on a speed grid.

    For a rotor in short journal bearings this turns load and speed into
    speed-dependent 8-coefficient bearings, so ``rj.campbell``,
    ``rj.stability_threshold`` and ``rj.modal`` follow from the physics.

    Returns
    -------
    Rotor
    """
    return with_bearings(rotor, linearized_bearings(rotor, elements, speeds, gravity, loads, t))
