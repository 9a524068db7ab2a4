"""Short (Ocvirk) plain journal bearing with pi-film (half-Sommerfeld) cavitation.

Derivation (Cartesian form; Ocvirk 1952; Friswell et al., *Dynamics of Rotating
Machines*, 2010, section 5.5; Childs, *Turbomachinery Rotordynamics*, 1993,
ch. 2). The journal centre sits at ``(x, y)`` inside a bush of radial
clearance ``c``; with ``theta`` measured from the x axis towards y (the
direction of positive spin), the film thickness is

    h(theta) = c - x cos(theta) - y sin(theta).

Reynolds' equation without the circumferential pressure-flow term (short
bearing, ``L/D`` small) for surfaces spinning at ``omega_j`` (journal) and
``omega_b`` (bush),

    d/dz (h^3 dp/dz) = 12 mu G(theta),
    G(theta) = omega_bar dh/dtheta + dh/dt,   omega_bar = (omega_j + omega_b) / 2,
    dh/dtheta = x sin(theta) - y cos(theta),  dh/dt = -x' cos(theta) - y' sin(theta),

with ``p(z = +-L/2) = 0`` gives ``p = 6 mu G (z^2 - L^2/4) / h^3`` and
``int p dz = -mu L^3 G / h^3``. The pi-film (half-Sommerfeld) condition keeps
only ``p > 0``, i.e. ``G < 0``. The force on the journal (pressure acts along
``-(cos, sin)``) is

    F = mu R L^3  int_{G < 0}  G(theta) (cos(theta), sin(theta)) / h(theta)^3  d theta.

``G = A sin(theta) + B cos(theta)`` with ``A = omega_bar x - y'`` and
``B = -omega_bar y - x'``, so the pressurised region is always the half
circle centred at ``theta_c`` with ``(cos, sin)(theta_c) = -(B, A)/rho``,
``rho = |(A, B)|``, where ``G = -rho cos(theta - theta_c)``. The integral is
evaluated by Gauss-Legendre quadrature over exactly that half circle (the
integrand vanishes at its ends, so the moving limits need no Leibniz terms
and the force is smooth in ``(x, y, x', y')`` wherever ``rho > 0``). At the
bearing centre the force is linear, ``F = pi mu R L^3/(2 c^3) (B, A)``; the
factors ``rho cos(theta_c)``, ``rho sin(theta_c)`` are written as ``-B``,
``-A`` so that derivatives at and near zero eccentricity are finite (no
``1/e``, unlike the polar closed forms). Squeeze-film dampers use the same
kernel with ``omega_bar = 0`` (:mod:`rotorjax.forces.sfd`).

Quadrature accuracy: the integrand has poles where ``h = 0``; with the
default 64 nodes the relative error is below 1e-12 for eccentricity ratios
up to about 0.95 (Bernstein-ellipse bound), 1e-8 up to 0.98.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .._validate import positive
from .linear import ForceElement, check_node_fields, shaft_ratio

__all__ = ["ShortJournalBearing", "short_film_force"]


@functools.lru_cache(maxsize=16)
def _gauss(n):
    s, w = np.polynomial.legendre.leggauss(int(n))
    return s, w


def short_film_force(d, v, omega_bar, radius, length, clearance, viscosity, n_quad=64):
    """Short-bearing pi-film force on a journal [N] (see module docstring for the derivation).

    Parameters
    ----------
    d, v : (2,) arrays
        Journal displacement [m] and velocity [m/s] relative to the bush.
    omega_bar : float
        Mean surface speed ``(omega_journal + omega_bush) / 2`` [rad/s]
        (``omega / 2`` for a stationary bush, 0 for a squeeze-film damper).
    radius, length, clearance, viscosity : float
        ``R`` [m], ``L`` [m], radial clearance ``c`` [m], dynamic viscosity ``mu`` [Pa s].
    n_quad : int
        Gauss-Legendre nodes over the pressurised half circle.

    Returns
    -------
    (2,) array
        Force on the journal ``(Fx, Fy)``; zero when ``G`` vanishes identically.
    """
    x, y = d[0], d[1]
    xd, yd = v[0], v[1]
    A = omega_bar * x - yd                      # coefficient of sin(theta) in G
    B = -omega_bar * y - xd                     # coefficient of cos(theta) in G
    rho2 = A * A + B * B
    nz = rho2 > 0
    rho = jnp.sqrt(jnp.where(nz, rho2, 1.0))    # double-where: finite derivatives at rho = 0
    cc = jnp.where(nz, -B, 1.0) / rho           # cos(theta_c)
    sc = jnp.where(nz, -A, 0.0) / rho           # sin(theta_c)
    s, w = _gauss(n_quad)
    ck = jnp.asarray(np.cos(0.5 * math.pi * s))
    sk = jnp.asarray(np.sin(0.5 * math.pi * s))
    ux = cc * ck - sc * sk                      # cos(theta_k), theta_k = theta_c + pi s_k / 2
    uy = sc * ck + cc * sk
    h = clearance - x * ux - y * uy
    rux = -B * ck + A * sk                      # rho cos(theta_k), smooth in (A, B)
    ruy = -A * ck - B * sk                      # rho sin(theta_k)
    g = jnp.asarray(0.5 * math.pi * w) * ck / h**3
    k = viscosity * radius * length**3
    return -k * jnp.stack([jnp.sum(g * rux), jnp.sum(g * ruy)])


@pytree_dataclass(static=("node", "node2", "n_quad", "name"))
class ShortJournalBearing(ForceElement):
    """Nonlinear short (Ocvirk) plain journal bearing, pi-film cavitation (module docstring).

    Parameters
    ----------
    node : int
        Journal node.
    radius : float
        Journal radius ``R`` [m].
    length : float
        Bearing length ``L`` [m] (short-bearing theory: ``L / 2R`` up to about 0.5).
    clearance : float
        Radial clearance ``c`` [m].
    viscosity : float
        Dynamic viscosity ``mu`` [Pa s].
    node2 : int, optional
        Node of the bush (e.g. an outer shaft); omitted: the bush is fixed.
    speed_ratio, speed_ratio2 : float, optional
        Spin of the journal / bush per unit reference speed; ``None`` takes the
        shaft speed ratios of ``node`` / ``node2`` from the rotor (0 for a
        fixed bush) when the engine binds the element.
    n_quad : int
        Quadrature nodes (default 64).
    name : str, optional

    Notes
    -----
    The force is valid for eccentricity ratio ``|d|/c < 1``; the transient
    engine stops with ``clearance_exceeded`` when the journal reaches the bush.
    """

    node: int
    radius: object
    length: object
    clearance: object
    viscosity: object
    node2: int = None
    speed_ratio: object = None
    speed_ratio2: object = None
    n_quad: int = 64
    name: str = ""

    def __post_init__(self):
        check_node_fields("ShortJournalBearing", self.node, self.node2)
        for f in ("radius", "length", "clearance", "viscosity"):
            positive(f"ShortJournalBearing.{f}", getattr(self, f))
        if int(self.n_quad) < 8:
            raise ValueError(f"ShortJournalBearing.n_quad: at least 8 quadrature nodes, got {self.n_quad!r}")

    def omega_bar(self, speed):
        """Mean surface speed ``(omega_journal + omega_bush) / 2`` [rad/s] at reference speed ``speed``."""
        r1 = shaft_ratio(self.speed_ratio, 1.0)
        r2 = shaft_ratio(self.speed_ratio2, 0.0)
        return 0.5 * (r1 + r2) * speed

    def force(self, d, v, speed, t, angle=None):
        """Film force on the journal [N] (relative displacement/velocity ``d``, ``v``)."""
        return short_film_force(jnp.asarray(d), jnp.asarray(v), self.omega_bar(speed), self.radius, self.length,
                                self.clearance, self.viscosity, self.n_quad)

    def clearance_ratio(self, d):
        """Eccentricity ratio ``|d| / c``."""
        return jnp.sqrt(d[0] ** 2 + d[1] ** 2 + 1e-300) / self.clearance

    def length_scale(self):
        """The radial clearance [m]."""
        return self.clearance

    def eccentricity_ratio(self, d):
        """Eccentricity ratio ``|d| / c`` (same as :meth:`clearance_ratio`)."""
        return self.clearance_ratio(d)

    def sommerfeld_load(self, speed):
        """Load scale ``mu omega R L^3 / c^2`` [N] of the Ocvirk number at reference speed ``speed``."""
        return self.viscosity * 2.0 * self.omega_bar(speed) * self.radius * self.length**3 / self.clearance**2
