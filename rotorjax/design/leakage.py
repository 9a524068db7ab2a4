"""Leakage (Alford / seal) excitation and the threshold cross-coupling q* a rotor sustains.

Fluid leakage in turbine stages and seals acts on the rotor as cross-coupled
stiffness ``kxy = q, kyx = -q`` at the stage (Alford 1965; Wang & Shih, ASME J. Vib.
Acoust. 112, 1990, cited in Hassan 2000 chapter 2 and its recommendation 3), with
Alford's estimate ``q = T beta / (D H)`` (stage torque T, efficiency factor beta,
pitch diameter D, blade height H).  With the force ``f = -K d`` this destabilises
forward whirl.

The threshold ``q*`` at a speed is the smallest ``q`` at which a mode's real part
reaches zero. It is found by bracketing and safeguarded Newton iteration inside
JAX and differentiated implicitly: with ``g(q, p) = Re(lambda_j(q, p))`` for the
critical mode ``j``, ``dq*/dp = -(dg/dp)/(dg/dq)``; one reverse pass costs about
one extra eigen-derivative, whatever the number of parameters.
"""
from __future__ import annotations

import dataclasses
import functools

import numpy as np
import jax
import jax.numpy as jnp

from .._config import require_x64
from .._deprecate import renamed
from .._results import RESULTS, ResultError, message
from .._validate import finite, positive
from ..model.edit import add_nodal
from ..model.nodal import NodalElement
from ..model.rotor import Rotor
from ..analysis.linear.crossing import crossing_root, line, newton
from ..analysis.linear.state_space import linear_model, state_matrix
from ..linalg import eigenvalue_slope
from .sensitivity import eigenvalues_at

__all__ = ["alford_coefficient", "LeakageModel", "add_leakage", "leakage_rotor", "leakage_threshold",
           "max_real_part"]


def alford_coefficient(torque, efficiency_factor, pitch_diameter, blade_height):
    """Alford's cross-coupled stiffness ``q = T beta / (D H)`` [N/m].

    Parameters
    ----------
    torque : float
        Stage torque T [N m].
    efficiency_factor : float
        beta [-] (change of efficiency per unit change of tip clearance ratio; 1-5 typical).
    pitch_diameter : float
        D [m].
    blade_height : float
        H [m].
    """
    positive("alford_coefficient.pitch_diameter", pitch_diameter)
    positive("alford_coefficient.blade_height", blade_height)
    finite("alford_coefficient.torque", torque)
    return torque * efficiency_factor / (pitch_diameter * blade_height)


_UNIT = np.array([[0.0, 1.0, 0, 0], [-1.0, 0.0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]])


@dataclasses.dataclass(frozen=True)
class LeakageModel:
    """A rotor with leakage cross-coupling slots (static) at chosen nodes.

    Attributes
    ----------
    rotor : Rotor
        The rotor with one zero nodal element appended per leakage node.
    slots : tuple of int
        Indices of those nodal elements.
    weights : tuple of float
        Relative cross-coupling at each node (``q_node = weight * q``).
    """

    rotor: Rotor
    slots: tuple
    weights: tuple

    def at(self, q, rotor=None):
        """The rotor (optionally a traced variant of :attr:`rotor`) with leakage ``q`` [N/m]."""
        return leakage_rotor(self if rotor is None else dataclasses.replace(self, rotor=rotor), q)


def add_leakage(rotor, nodes, weights=None):
    """Add leakage slots (kxy = q w, kyx = -q w) at ``nodes`` (build time, outside jit).

    Parameters
    ----------
    rotor : Rotor
        Built with the public constructor; its parts are re-used.
    nodes : sequence of int
    weights : sequence of float, optional
        Relative share at each node (default 1 each).

    Returns
    -------
    LeakageModel
    """
    nodes = tuple(int(n) for n in nodes)
    if not nodes:
        raise ValueError("add_leakage.nodes: give at least one node")
    for n in nodes:
        if not 0 <= n < rotor.n_nodes:
            raise ValueError(f"add_leakage.nodes: node {n} does not exist (nodes 0..{rotor.n_nodes - 1})")
    w = (1.0,) * len(nodes) if weights is None else tuple(float(x) for x in weights)
    if len(w) != len(nodes):
        raise ValueError(f"add_leakage.weights: expected {len(nodes)} values, got {len(w)}")
    r2, slots = add_nodal(rotor, [NodalElement(n) for n in nodes])
    return LeakageModel(rotor=r2, slots=slots, weights=w)


def leakage_rotor(model, q):
    """``model.rotor`` with leakage ``q`` in its slots (traceable in ``q`` and the rotor)."""
    K = model.rotor.nodal_K
    idx = np.asarray(model.slots)
    K = K.at[idx].set(q * jnp.asarray(model.weights)[:, None, None] * _UNIT[None])
    return model.rotor.replace(nodal_K=K)


def max_real_part(model, q, speed, basis=None, rotor=None):
    """Largest real part of the state-space eigenvalues [1/s] with leakage ``q`` at ``speed``."""
    require_x64()
    return jnp.max(jnp.real(eigenvalues_at(model.at(q, rotor), speed, basis)))


def _matrix(model, theta, q):
    """The state matrix of ``theta = (rotor, speed, basis)`` with leakage ``q``."""
    rotor, speed, basis = theta
    return state_matrix(linear_model(model.at(q, rotor), basis), speed)


def _solve(model, max_iter, theta, q0):
    """The primal ``q*`` and the least stable eigenvalue there: the bracket ``[0, q_hi]`` grown by doubling
    ``q0`` until the rotor is unstable, then :func:`rotorjax.analysis.linear.crossing.newton` in it on
    ``g(q) = max Re(lambda)``, the slope by first-order eigenvalue perturbation on the plain LAPACK
    decomposition (derivatives of ``q*`` come from :func:`rotorjax.analysis.linear.crossing.crossing_root`),
    so the eig derivative rule stays out of the loop's compiled program."""
    g = lambda q: jnp.max(jnp.real(jnp.linalg.eigvals(_matrix(model, theta, q))))
    g0 = g(0.0)

    def grow(c):
        q, gq, k = c
        return 2.0 * q, g(2.0 * q), k + 1

    q_hi, _, _ = jax.lax.while_loop(lambda c: (c[1] < 0) & (c[2] < 60), grow, (q0, g(q0), 0))

    def evaluate(q, aux):
        A, dA = jax.jvp(lambda qq: _matrix(model, theta, qq), (q,), (jnp.ones_like(q),))
        w, V = jnp.linalg.eig(A)
        j = jnp.argmax(jnp.real(w))
        g, dg = line(w[j], eigenvalue_slope(V, dA, j), q, 1.0, 0.0, 0.0)
        return g, dg, w[j]

    # g(0) < 0 <= g(q_hi): the lower end's residual only gives the sign. The eigenvalue returned is the one of
    # the last evaluated iterate (converged: the root's to 1e-13), which picks the mode in the implicit rule.
    q, lam = newton(evaluate, 0.5 * q_hi, jnp.zeros((), complex), max_iter,
                    bracket=(jnp.zeros_like(q_hi), q_hi, -1.0), tol=1e-13)
    return jnp.where(g0 >= 0, 0.0, q), lam


def _qstar(model, rotor, speed, basis, max_iter, q0):
    return crossing_root(functools.partial(_solve, model, max_iter), functools.partial(_matrix, model),
                         1.0, 0.0, 0.0, (rotor, speed, basis), q0)[0]


# one compiled program per leakage layout (the model without its rotor, hashable) and topology, reused by
# every later call (central differences, a loop over designs) and by the transformations of it
_qstar_jit = jax.jit(_qstar, static_argnums=(0, 4))


def leakage_threshold(model, speed, rotor=None, basis=None, q_guess=1e5, max_iter=40, throw=True, n_iter=None):
    """Threshold leakage cross-coupling ``q*`` [N/m] at ``speed``, differentiable.

    Parameters
    ----------
    model : LeakageModel
    speed : float
        Operating speed [rad/s] (traceable).
    rotor : Rotor, optional
        A traced variant of ``model.rotor`` (same topology), e.g.
        ``model.rotor.with_shaft(outer_diameter=d)`` inside ``jax.grad``.
    basis : array, optional
        Reduced basis (held fixed under differentiation when passed as a constant).
    q_guess : float
        Initial bracket end [N/m]; doubled until the rotor is unstable.
    max_iter : int
        Largest number of Newton/bisection iterations (it stops when q* has
        converged to 1e-13 relative).
    throw : bool
        Raise :class:`rotorjax.ResultError` (outside jit) when ``q*`` is not finite.

    Returns
    -------
    q_star : scalar; 0 when the rotor is already unstable without leakage (check
        with :func:`max_real_part` at ``q = 0``; :func:`rotorjax.design.optimise_diameters`
        refuses such a start).
    """
    require_x64()
    max_iter = renamed("leakage_threshold", "n_iter", n_iter, "max_iter", max_iter)
    r = model.rotor if rotor is None else rotor
    key = dataclasses.replace(model, rotor=None)        # slots and weights: static
    q = _qstar_jit(key, r, jnp.asarray(speed, dtype=float), basis, int(max_iter), jnp.asarray(q_guess, dtype=float))
    if throw and not isinstance(q, jax.core.Tracer) and not np.isfinite(float(q)):
        raise ResultError(f"leakage_threshold: {message(RESULTS.nonfinite)} [result code {RESULTS.nonfinite}: "
                          f"nonfinite]; q* = {float(q)!r} at speed {float(speed):.6g} rad/s (no stable bracket "
                          f"found from q_guess = {float(q_guess):.4g} N/m). Pass throw=False to get it anyway.",
                          RESULTS.nonfinite)
    return q
