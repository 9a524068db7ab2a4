"""Finite-length fluid-film journal bearing as a force element, with equilibrium, coefficients and outputs.

:class:`FiniteJournalBearing` solves the Reynolds equation of
:mod:`rotorjax.forces.reynolds` on the bore of :mod:`rotorjax.forces.film_geometry`
at every call of ``force(d, v, speed, t)``: the transient engine, the static
solver and ``bearing_tables`` / ``linearized_rotor`` use it as they use the
short bearing, and its stiffness and damping (``-dF/dd``, ``-dF/dv`` by
autodiff) are the exact Jacobians of the discrete film force (implicit
through the converged cavitation set).

For a lone bearing under a given static load, :func:`bearing_equilibrium`
finds the journal position by Newton's method on ``F(d) + W = 0`` and
:func:`bearing_coefficients` returns, vmapped over a speed grid in one
compiled call, the eccentricity, attitude angle, Sommerfeld number and the
8 coefficients, dimensional and normalised (``k c / W``, ``b c omega / W``) in
the frame of Lund & Thomsen (1978): ``x`` along the load, ``y`` 90 degrees
ahead in the direction of rotation, ``S = mu N L D (R/c)^2 / W`` with ``N``
the journal speed in rev/s (``omega_bar / pi`` for a fixed bush).
"""
from __future__ import annotations

import math

import numpy as np
import jax
import jax.numpy as jnp

from .._deprecate import renamed
from .._pytree import pytree_dataclass
from .._results import RESULTS
from .._validate import nonnegative, positive
from .film_geometry import Pad, film_mesh, plain_pads
from .linear import ForceElement, check_node_fields, shaft_ratio
from .reynolds import JFO, SWIFT_STIEBER, cold_start, film_outputs, solve_reynolds

__all__ = ["FiniteJournalBearing", "bearing_equilibrium", "bearing_coefficients"]


@pytree_dataclass(static=("node", "node2", "n_theta", "n_z", "cavitation", "max_iter", "name", "maxiter"))
class FiniteJournalBearing(ForceElement):
    """Finite-length fluid-film journal bearing (module docstring).

    Parameters
    ----------
    node : int
        Journal node.
    radius, length, clearance, viscosity : float
        ``R`` [m], ``L`` [m], radial (assembled, minimum) clearance ``c`` [m], ``mu`` [Pa s].
    pads : tuple of Pad, optional
        Bore geometry (:mod:`rotorjax.forces.film_geometry`); default a plain 360-degree bore.
    supply_pressure : float
        Pressure in the gaps between pads [Pa] (grooves; 0 ambient).
    cavitation_pressure : float
        Gauge cavitation pressure [Pa] (default 0).
    n_theta, n_z : int
        Cells over 360 degrees and over the half length (static; default 36 x 4).
    cavitation : {'swift_stieber', 'jfo'}
        Swift-Stieber (Reynolds) or mass-conserving JFO (Elrod-Adams) cavitation (static).
    max_iter : int
        Active-set iteration budget per solve (static; ``maxiter=`` is its deprecated name).
    node2 : int, optional
        Node of the bush; omitted: fixed bush.
    speed_ratio, speed_ratio2 : float, optional
        Journal / bush spin per unit reference speed (``None``: from the rotor).
    name : str, optional

    Notes
    -----
    Bush spin enters as a surface speed only (``omega_bar``), which is exact
    for a cylindrical bush; a spinning non-circular bush is not modelled.
    """

    node: int
    radius: object
    length: object
    clearance: object
    viscosity: object
    pads: object = None
    supply_pressure: object = 0.0
    cavitation_pressure: object = 0.0
    n_theta: int = 36
    n_z: int = 4
    cavitation: str = SWIFT_STIEBER
    max_iter: int = 40
    node2: int = None
    speed_ratio: object = None
    speed_ratio2: object = None
    name: str = ""
    maxiter: object = None          # deprecated name of max_iter (folded into it, then None)

    def __post_init__(self):
        if self.maxiter is not None:
            object.__setattr__(self, "max_iter", renamed("FiniteJournalBearing", "maxiter", self.maxiter, "max_iter",
                                                         self.max_iter))
            object.__setattr__(self, "maxiter", None)
        check_node_fields("FiniteJournalBearing", self.node, self.node2)
        for f in ("radius", "length", "clearance", "viscosity"):
            positive(f"FiniteJournalBearing.{f}", getattr(self, f))
        nonnegative("FiniteJournalBearing.supply_pressure", self.supply_pressure)
        if self.pads is None:
            object.__setattr__(self, "pads", plain_pads())
        pads = tuple(self.pads)
        if not pads or not all(isinstance(p, Pad) for p in pads):
            raise ValueError(f"FiniteJournalBearing.pads: expected a non-empty sequence of Pad, got {self.pads!r}")
        object.__setattr__(self, "pads", pads)
        for f in ("n_theta", "n_z", "max_iter"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"FiniteJournalBearing.{f}: must be a positive integer, got {v!r}")
        if self.n_theta < 8:
            raise ValueError(f"FiniteJournalBearing.n_theta: need at least 8 cells, got {self.n_theta!r}")
        if self.cavitation not in (SWIFT_STIEBER, JFO):
            raise ValueError(f"FiniteJournalBearing.cavitation: use 'swift_stieber' or 'jfo', got {self.cavitation!r}")

    def mesh(self):
        """The :class:`~rotorjax.forces.film_geometry.FilmMesh` of the bore."""
        return film_mesh(self.pads, self.n_theta, self.n_z, self.supply_pressure)

    def spins(self, speed):
        """``(omega_journal, omega_bush)`` [rad/s] at reference speed ``speed``."""
        return shaft_ratio(self.speed_ratio, 1.0) * speed, shaft_ratio(self.speed_ratio2, 0.0) * speed

    def omega_bar(self, speed):
        """Mean surface speed ``(omega_journal + omega_bush) / 2`` [rad/s]."""
        wj, wb = self.spins(speed)
        return 0.5 * (wj + wb)

    def solve(self, d, v, speed, cavitated0=None):
        """Full :class:`~rotorjax.forces.reynolds.FilmSolution` at state ``(d, v)`` and reference speed."""
        return solve_reynolds(self.mesh(), d, v, self.omega_bar(speed), self.radius, self.length, self.clearance,
                              self.viscosity, self.cavitation_pressure, self.cavitation, self.max_iter, cavitated0)

    def force(self, d, v, speed, t, angle=None):
        """Film force on the journal [N]."""
        return self.solve(jnp.asarray(d), jnp.asarray(v), speed).force

    def initial_state(self, d, v, speed, t, angle=None):
        """The first warm start of :meth:`stateful_force`: the cold-start set at ``(d, v)`` (no solve)."""
        return cold_start(self.mesh(), d, v, self.omega_bar(speed), self.radius, self.length, self.clearance,
                          self.viscosity)

    def stateful_force(self, d, v, speed, t, angle, state):
        """``(force, cavitated set)``, the active-set iteration started from ``state`` (a previous set).

        A good warm start (the set of the previous Newton iterate or time step) ends the active-set loop
        after its first solve; the converged force does not depend on the start (the complementarity
        problem of an M-matrix has one solution).
        """
        sol = self.solve(jnp.asarray(d), jnp.asarray(v), speed, cavitated0=state)
        return sol.force, sol.cavitated

    def outputs(self, d, v, speed):
        """Film solution plus engineering outputs (:func:`rotorjax.forces.reynolds.film_outputs`) as a dict."""
        sol = self.solve(jnp.asarray(d, float), jnp.asarray(v, float), speed)
        wj, wb = self.spins(speed)
        out = film_outputs(sol, self.mesh(), wj, wb, self.radius, self.length, self.viscosity)
        out.update(solution=sol, force=sol.force, result=sol.result)
        return out

    def clearance_ratio(self, d):
        """``|d| / c`` (1 touches a cylindrical bore of clearance ``c``)."""
        return jnp.sqrt(d[0] ** 2 + d[1] ** 2 + 1e-300) / self.clearance

    def length_scale(self):
        """The radial clearance [m]."""
        return self.clearance

    def sommerfeld_number(self, load, speed):
        """``S = mu N L D (R/c)^2 / W`` with ``N = omega_bar / pi`` [rev/s] and ``W = |load|`` [N]."""
        W = jnp.sqrt(jnp.sum(jnp.asarray(load, float) ** 2))
        N = self.omega_bar(speed) / math.pi
        return self.viscosity * N * self.length * 2.0 * self.radius * (self.radius / self.clearance) ** 2 / W


def bearing_equilibrium(bearing, load, speed, d0=None, tol=1e-10, max_iter=50, maxiter=None):
    """Journal position of a lone bearing under a static external load: ``F(d, 0) + load = 0``.

    Newton's method with the exact Jacobian (the stiffness), the step limited
    so that ``|d| <= 0.98 c``, on ``stop_gradient`` values (the position is not
    differentiable here; :func:`bearing_coefficients` adds the implicit step).

    Parameters
    ----------
    bearing : FiniteJournalBearing
    load : (2,) external static load on the journal [N] (e.g. ``(0, -W)``: weight along -y)
    speed : float
        Reference speed [rad/s].
    d0 : (2,), optional
        Initial guess (default ``0.4 c``, 45 degrees ahead of the load).
    tol : float
        Newton step size, relative to the clearance, at which the iteration stops.
    max_iter : int
        Newton iteration cap (``maxiter=`` is its deprecated name).

    Returns
    -------
    d : (2,) [m]
    result : int32 (``RESULTS.max_iterations_reached`` if not converged)
    K : (2, 2) stiffness ``-dF/dd`` at the last Newton iterate [N/m]
    """
    max_iter = renamed("bearing_equilibrium", "maxiter", maxiter, "max_iter", max_iter)
    load = jnp.asarray(load, float)
    c = bearing.clearance
    sg = jax.lax.stop_gradient
    u = load / jnp.sqrt(jnp.sum(load ** 2))
    if d0 is None:
        ca, sa = math.cos(math.pi / 4), math.sin(math.pi / 4)
        d0 = 0.4 * c * jnp.stack([ca * u[0] - sa * u[1], sa * u[0] + ca * u[1]])
    zero = jnp.zeros(2)
    bsg = jax.tree_util.tree_map(sg, bearing)
    jac = jax.jacfwd(lambda x: (bsg.force(x, zero, speed, 0.0),) * 2, has_aux=True)   # (dF/dd, F)

    def body(st):
        it, d, _, _ = st
        J, F = jac(d)
        dd = -jnp.linalg.solve(J, F + sg(load))
        dn = d + dd
        nr = jnp.sqrt(jnp.sum(dn ** 2))
        lim = 0.98 * sg(c)
        dn = jnp.where(nr > lim, dn * lim / nr, dn)
        small = jnp.sqrt(jnp.sum(dd ** 2)) < tol * sg(c)
        return it + 1, dn, small, J

    def cond(st):
        it, _, done, _ = st
        return (it < max_iter) & ~done

    it, d, done, J = jax.lax.while_loop(cond, body, (jnp.zeros((), jnp.int32), sg(jnp.asarray(d0, float)),
                                                      jnp.asarray(False), jnp.eye(2)))
    return sg(d), jnp.where(done, RESULTS.successful, RESULTS.max_iterations_reached).astype(jnp.int32), -sg(J)


def _implicit_step(bearing, d, load, speed, K):
    """``d - K^-1 (F(d) + load)``: the value stays ``d`` (residual ~ 0), the derivative is the implicit one."""
    F = bearing.force(d, jnp.zeros(2), speed, 0.0)
    return d + jax.lax.stop_gradient(jnp.linalg.solve(K, jnp.eye(2))) @ (F + load)


def _lt_frame(load):
    """Columns: unit load direction and the direction 90 degrees ahead in rotation (Lund & Thomsen's x, y)."""
    u = load / jnp.sqrt(jnp.sum(load ** 2))
    return jnp.stack([u, jnp.stack([-u[1], u[0]])], axis=1)


def _coefficients_one(bearing, load, speed):
    d, res, K0 = bearing_equilibrium(bearing, load, speed)
    d = _implicit_step(bearing, d, load, speed, K0)          # carries d(d)/d(parameters)

    def fv(x):
        sol = bearing.solve(x[:2], x[2:], speed)
        return sol.force, sol

    J, sol = jax.jacfwd(fv, has_aux=True)(jnp.concatenate([d, jnp.zeros(2)]))
    K, C = -J[:, :2], -J[:, 2:]
    res = jnp.maximum(res, sol.result)
    W = jnp.sqrt(jnp.sum(load ** 2))
    Q = _lt_frame(load)
    c = bearing.clearance
    wj, _ = bearing.spins(speed)
    out = film_outputs(sol, bearing.mesh(), *bearing.spins(speed), bearing.radius, bearing.length, bearing.viscosity)
    dl = Q.T @ d
    return dict(d=d, eccentricity=jnp.sqrt(jnp.sum(d ** 2)) / c, attitude=jnp.arctan2(dl[1], dl[0]), K=K, C=C,
                K_bar=Q.T @ K @ Q * c / W, C_bar=Q.T @ C @ Q * c * wj / W,
                sommerfeld=bearing.sommerfeld_number(load, speed), result=res, **out)


_coef_vmapped = jax.jit(jax.vmap(_coefficients_one, in_axes=(None, None, 0)))


def bearing_coefficients(bearing, load, speeds):
    """Equilibrium and dynamic coefficients of a lone bearing under a static load, over a speed grid.

    One compiled, ``vmap``ped call (each speed solved independently, so no
    continuation is needed).

    Parameters
    ----------
    bearing : FiniteJournalBearing
    load : (2,) external static load on the journal [N]
    speeds : (n,) reference speeds [rad/s], positive

    Returns
    -------
    dict of arrays with a leading speed axis
        ``d`` (n, 2), ``eccentricity``, ``attitude`` [rad] (from the load line, in the direction of
        rotation), ``K``, ``C`` (n, 2, 2) [N/m], [N s/m] in the model frame, ``K_bar``, ``C_bar``
        normalised in Lund & Thomsen's frame (module docstring), ``sommerfeld``, ``min_film``,
        ``peak_pressure``, ``side_leakage``, ``friction_torque``, ``friction_power``, ``result``.
    """
    sp = jnp.atleast_1d(jnp.asarray(speeds, float))
    return _coef_vmapped(bearing, jnp.asarray(load, float), sp)
