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
circle centred at ``theta_c`` with ``n = rho (cos, sin)(theta_c) = -(B, A)``,
where ``G = -n . u(theta)``, ``u = (cos, sin)``. Hence

    F = -mu R L^3 M n,   M = int_{half circle about theta_c} u u^T / h^3 d theta.

Closed form (:func:`short_film_force`). In the frame of the displacement
``d = e (cos phi, sin phi)``, ``psi = theta - phi``, ``h = c (1 - eps cos psi)``
and the arc is ``psi in [beta - pi/2, beta + pi/2]``, ``beta = theta_c - phi``.
Sommerfeld's substitution ``cos gamma = (cos psi - eps)/(1 - eps cos psi)``,
``sin gamma = sqrt(1 - eps^2) sin psi/(1 - eps cos psi)`` (Hamrock, *Fundamentals of
Fluid Film Lubrication*, 1994, section 11.3; Booker, J. Lubr. Technol. 1965) turns
the three entries of ``c^3 M`` into trigonometric polynomials in ``gamma``
(``s = sqrt(1 - eps^2)``):

    J_cc = s^-5 int (cos gamma + eps)^2,  J_cs = s^-4 int sin gamma (cos gamma + eps),
    J_ss = s^-3 int sin^2 gamma,

integrated between the arc ends' ``gamma`` (``atan2`` of the substitution, the
span taken modulo ``2 pi``). No ``1/eps`` appears, so the form is smooth down to
the centre; only the frame direction ``d/e`` is undefined at ``e = 0``, so below
``eps = 3e-6`` the second-order expansion ``M = c^-3 [pi/2 I + (3/c) T1(d) +
(6/c^2) T2(d, d)]`` of the half-circle moments is used instead (value error
``O(eps^3)``, Jacobian below 5e-11 relative at the switch). At the centre the
force is ``F = pi mu R L^3/(2 c^3) (B, A)``. The closed form agrees with the
Gauss-Legendre quadrature of the same integral (:func:`short_film_force_quadrature`,
128 nodes) to 1e-11 relative (measured 9e-13) for eccentricity ratios up to
0.97, its Jacobian to 1e-9 (tests/test_forces.py). Squeeze-film dampers use the same kernel with
``omega_bar = 0`` (:mod:`rotorjax.forces.sfd`).
"""
from __future__ import annotations

import functools
import math

import numpy as np
import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .._validate import positive
from .linear import ForceElement, check_node_fields, shaft_ratio

__all__ = ["ShortJournalBearing", "short_film_force", "short_film_force_quadrature"]


@functools.lru_cache(maxsize=16)
def _gauss(n):
    s, w = np.polynomial.legendre.leggauss(int(n))
    return s, w


def _safe_norm(v):
    """``|v|`` of a 2-vector with a finite derivative at 0 (double where); returns ``(norm or 1, v != 0)``."""
    r2 = v[0] ** 2 + v[1] ** 2
    nz = r2 > 0
    return jnp.sqrt(jnp.where(nz, r2, 1.0)), nz


_EPS_SERIES = 3e-6      # below this eccentricity ratio the centre expansion replaces the closed form


def short_film_force(d, v, omega_bar, radius, length, clearance, viscosity):
    """Short-bearing pi-film force on a journal, closed form [N] (module docstring for the derivation).

    Parameters
    ----------
    d, v : (2,) arrays
        Journal displacement [m] and velocity [m/s] relative to the bush.
    omega_bar : float
        Mean surface speed ``(omega_journal + omega_bush) / 2`` [rad/s]
        (``omega / 2`` for a stationary bush, 0 for a squeeze-film damper).
    radius, length, clearance, viscosity : float
        ``R`` [m], ``L`` [m], radial clearance ``c`` [m], dynamic viscosity ``mu`` [Pa s].

    Returns
    -------
    (2,) array
        Force on the journal ``(Fx, Fy)``; zero when ``G`` vanishes
        identically. Smooth in ``(d, v)`` wherever ``G`` does not vanish, with
        finite derivatives at the centre; valid for ``|d| < c``.
    """
    d = jnp.asarray(d)
    v = jnp.asarray(v)
    c = clearance
    A = omega_bar * d[0] - v[1]                   # G = A sin(theta) + B cos(theta)
    B = -omega_bar * d[1] - v[0]
    n = jnp.stack([-B, -A])                       # rho (cos, sin)(theta_c), theta_c: centre of the pressurised arc
    rho, nnz = _safe_norm(n)
    a = jnp.where(nnz, n / rho, jnp.array([1.0, 0.0]))
    es, enz = _safe_norm(d)
    eps = jnp.where(enz, es, 0.0) / c
    small = eps < _EPS_SERIES
    k = viscosity * radius * length**3 / c**3
    # closed form in the displacement frame (Sommerfeld substitution, module docstring)
    dh = jnp.where(enz & ~small, d / es, a)       # any unit vector where the frame is undefined
    ec = jnp.where(small, 0.0, eps)
    P = n[0] * dh[0] + n[1] * dh[1]               # rho cos(beta)
    Q = dh[0] * n[1] - dh[1] * n[0]               # rho sin(beta)
    cb, sb = P / rho, Q / rho
    s = jnp.sqrt(1.0 - ec**2)

    def gamma(cp, sp):                            # (cos, sin) of the Sommerfeld angle at an arc end
        D = 1.0 - ec * cp
        return (cp - ec) / D, s * sp / D

    c1, s1 = gamma(sb, -cb)                       # psi_1 = beta - pi/2
    c2, s2 = gamma(-sb, cb)                       # psi_2 = beta + pi/2
    dg = jnp.mod(jnp.arctan2(s2, c2) - jnp.arctan2(s1, c1), 2.0 * math.pi)
    d_sin2 = 2.0 * (s2 * c2 - s1 * c1)
    Jcc = ((0.5 + ec**2) * dg + 0.25 * d_sin2 + 2.0 * ec * (s2 - s1)) / s**5
    Jcs = (0.5 * (s2**2 - s1**2) - ec * (c2 - c1)) / s**4
    Jss = (0.5 * dg - 0.25 * d_sin2) / s**3
    Fr = -k * (P * Jcc + Q * Jcs)                 # along d
    Ft = -k * (P * Jcs + Q * Jss)                 # 90 degrees ahead of d
    f_closed = Fr * dh + Ft * jnp.stack([-dh[1], dh[0]])
    # centre expansion, F = -k c^3 M n with rho a = n written out so that F and its derivatives vanish with n:
    # M a = c^-3 [pi/2 a + (3/c) int u (a.u)(d.u) + (6/c^2) int u (a.u)(d.u)^2] over the arc (b = a rotated 90 deg)
    b = jnp.stack([-a[1], a[0]])
    nb = jnp.stack([-n[1], n[0]])                 # rho b
    da = d[0] * a[0] + d[1] * a[1]
    db = d[0] * b[0] + d[1] * b[1]
    f_series = -k * (0.5 * math.pi * n + (4.0 * da * n + 2.0 * db * nb) / c
                     + (6.0 / c**2) * ((3.0 * math.pi / 8.0 * da**2 + math.pi / 8.0 * db**2) * n
                                       + 0.25 * math.pi * da * db * nb))
    return jnp.where(small, f_series, f_closed)


def short_film_force_quadrature(d, v, omega_bar, radius, length, clearance, viscosity, n_quad=64):
    """The pi-film force of :func:`short_film_force` by Gauss-Legendre quadrature over the pressurised arc [N].

    A reference for the closed form (and a template for user-written film
    forces with other pressure boundary conditions). The integrand has poles
    where ``h = 0``: with 64 nodes the relative error is below 1e-12 up to an
    eccentricity ratio of about 0.95 (Bernstein-ellipse bound), 1e-8 up to 0.98.

    Parameters
    ----------
    d, v, omega_bar, radius, length, clearance, viscosity
        As for :func:`short_film_force`.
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


@pytree_dataclass(static=("node", "node2", "name"))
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
    name: str = ""

    def __post_init__(self):
        check_node_fields("ShortJournalBearing", self.node, self.node2)
        for f in ("radius", "length", "clearance", "viscosity"):
            object.__setattr__(self, f, positive(f"ShortJournalBearing.{f}", getattr(self, f)))

    def omega_bar(self, speed):
        """Mean surface speed ``(omega_journal + omega_bush) / 2`` [rad/s] at reference speed ``speed``."""
        r1 = shaft_ratio(self.speed_ratio, 1.0)
        r2 = shaft_ratio(self.speed_ratio2, 0.0)
        return 0.5 * (r1 + r2) * speed

    def force(self, d, v, speed, t, angle=None):
        """Film force on the journal [N] (relative displacement/velocity ``d``, ``v``)."""
        return short_film_force(jnp.asarray(d), jnp.asarray(v), self.omega_bar(speed), self.radius, self.length,
                                self.clearance, self.viscosity)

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
