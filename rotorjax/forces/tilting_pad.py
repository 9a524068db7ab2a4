"""Tilting-pad journal bearing with position-dependent coefficients (hydropower thesis 2022 section 2.5, eq. 28-39, App. A).

The hydropower thesis 2022 models an ``n``-pad tilting-pad bearing by stiffness and damping
matrices given in a frame ``(xi, eta)`` that follows the journal's angular
position ``alpha`` (eq. 28-29):

    K_ij = (K_ij^max + K_ij^min)/2 + H_ij(alpha) (K_ij^max - K_ij^min)/2         (34)
    C_ij = (C_ij^max + C_ij^min)/2 + H_ij(alpha) (C_ij^max - C_ij^min)/2         (35)
    H_xixi = cos(n alpha),  H_etaeta = -cos(n alpha),  H_xieta = H_etaxi = -sin(n alpha)   (36)

where ``K^max(Omega, eps)``, ``K^min(Omega, eps)`` are the coefficients with
the load on a pad and between two pads, functions of speed and eccentricity
ratio (fitted polynomials in normalised variables in App. A; the fitted
numbers themselves are not in the extracted text, so here they are inputs).
The position is

    alpha = atan2(y, x),   eps = sqrt(x^2 + y^2) / c                              (37-38)

(eq. 37 is printed ``atan2(x, y)``; App. A computes ``ATAN2(U(2), U(1))``,
i.e. ``atan2(y, x)``, used here). The matrices are brought to the stationary
frame by ``K_B = T^T K_beta T`` (eq. 30-31). Eq. (32) prints
``T = [[cos, -sin], [sin, cos]]`` but App. A builds ``T(1,2) = sin``,
``T(2,1) = -sin``, i.e. ``T = [[cos, sin], [-sin, cos]]``, the matrix that
takes stationary components to the ``(xi, eta)`` frame rotated by ``alpha``;
that is the one for which ``T^T K_beta T`` is the stationary-frame matrix,
and it is used here. The force on the journal is ``f = -(K_B u + C_B u')``
(eq. 33 gives the bearing load ``K_B u + C_B u'``; its reaction acts on the
journal).

Coefficient model: each of ``K^max, K^min, C^max, C^min`` is a (2, 2) array of
polynomials in ``w_hat = (Omega_unit - speed_mean) / speed_std`` and
``e_hat = (eps_unit - eps_mean) / eps_std``, given as arrays of shape
``(2, 2, p, q)`` with ``value_ij = sum_ab P[i, j, a, b] w_hat^a e_hat^b``
(App. A uses ``Omega`` in rev/min, ``eps`` in per cent, means 1292 rpm /
40.11 % and standard deviations 803.5 rpm / 25.89 %). A (2, 2) array is a
constant coefficient.

Symmetry check: for any coefficients, rotating the journal position by
``2 pi / n`` rotates the force by the same angle (an ``n``-pad bearing looks
the same after one pad pitch); the tests verify it.
"""
from __future__ import annotations

import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .._validate import check, finite, positive
from ..units import PER_RADS
from .linear import ForceElement, check_node_fields

__all__ = ["TiltingPadBearing"]



def _poly_table(name, value):
    a = finite(name, value)
    if a.ndim == 0:
        a = a * jnp.eye(2)
    if a.ndim == 2:
        a = a[:, :, None, None]
    if a.ndim != 4 or a.shape[:2] != (2, 2):
        raise ValueError(f"{name}: expected a 2x2 matrix or a (2, 2, p, q) polynomial table, got shape {a.shape}")
    return jnp.asarray(a)


def _poly_eval(P, w, e):
    p, q = P.shape[2], P.shape[3]
    wp = w ** jnp.arange(p)
    ep = e ** jnp.arange(q)
    return jnp.einsum("ijab,a,b->ij", P, wp, ep)


@pytree_dataclass(static=("node", "node2", "n_pads", "speed_unit", "eps_percent", "name"))
class TiltingPadBearing(ForceElement):
    """Tilting-pad journal bearing with position-dependent coefficients (module docstring).

    Parameters
    ----------
    node : int
    n_pads : int
        Number of pads ``n``.
    clearance : float
        Radial bearing clearance ``Delta r`` [m].
    k_max, k_min, c_max, c_min : array
        On-pad / between-pad stiffness [N/m] and damping [N s/m] in the
        rotating frame: (2, 2) constants or (2, 2, p, q) polynomial tables
        in the normalised speed and eccentricity.
    speed_norm, eps_norm : (mean, std)
        Normalisations of speed and eccentricity for the polynomials (default
        ``(0, 1)``: raw values).
    speed_unit : {'rad/s', 'rpm', 'hz'}
        Unit of the speed in the polynomials (App. A: 'rpm').
    eps_percent : bool
        Eccentricity in per cent in the polynomials (App. A: True).
    node2 : int, optional
    speed_ratio : float, optional
        Journal spin per unit reference speed (``None``: from the rotor).
    name : str, optional
    """

    node: int
    n_pads: int
    clearance: object
    k_max: object
    k_min: object
    c_max: object
    c_min: object
    speed_norm: object = (0.0, 1.0)
    eps_norm: object = (0.0, 1.0)
    speed_unit: str = "rad/s"
    eps_percent: bool = False
    node2: int = None
    speed_ratio: object = None
    name: str = ""

    def __post_init__(self):
        check_node_fields("TiltingPadBearing", self.node, self.node2)
        if isinstance(self.n_pads, bool) or int(self.n_pads) != self.n_pads or self.n_pads < 1:
            raise ValueError(f"TiltingPadBearing.n_pads: must be a positive integer, got {self.n_pads!r}")
        object.__setattr__(self, "n_pads", int(self.n_pads))
        positive("TiltingPadBearing.clearance", self.clearance)
        for f in ("k_max", "k_min", "c_max", "c_min"):
            object.__setattr__(self, f, _poly_table(f"TiltingPadBearing.{f}", getattr(self, f)))
        for f in ("speed_norm", "eps_norm"):
            v = finite(f"TiltingPadBearing.{f}", getattr(self, f))
            if v.shape != (2,):
                raise ValueError(f"TiltingPadBearing.{f}: expected (mean, std) with std > 0, got {getattr(self, f)!r}")
            check(f"TiltingPadBearing.{f}", v, lambda xp, x: x[1] > 0, "expected (mean, std) with std > 0")
            object.__setattr__(self, f, jnp.asarray(v))
        if self.speed_unit.lower() not in PER_RADS:
            raise ValueError(f"TiltingPadBearing.speed_unit: use one of {sorted(PER_RADS)}, got {self.speed_unit!r}")

    def _position(self, d):
        x, y = d[0], d[1]
        r2 = x * x + y * y
        nz = r2 > 0
        r = jnp.sqrt(jnp.where(nz, r2, 1.0))
        ca = jnp.where(nz, x, 1.0) / r          # cos(alpha), alpha = atan2(y, x)  (eq. 37, App. A)
        sa = jnp.where(nz, y, 0.0) / r
        eps = jnp.where(nz, r, 0.0) / self.clearance   # eq. 38
        return ca, sa, eps

    def local_coefficients(self, speed, eps, cos_na, sin_na):
        """``K_beta, C_beta`` (2x2) in the rotating frame (eq. 34-36) from ``cos(n alpha)``, ``sin(n alpha)``."""
        r1 = 1.0 if self.speed_ratio is None else self.speed_ratio
        w = r1 * speed * PER_RADS[self.speed_unit.lower()]
        e = eps * (100.0 if self.eps_percent else 1.0)
        wh = (w - self.speed_norm[0]) / self.speed_norm[1]
        eh = (e - self.eps_norm[0]) / self.eps_norm[1]
        H = jnp.stack([jnp.stack([cos_na, -sin_na]), jnp.stack([-sin_na, -cos_na])])     # eq. 36
        out = []
        for Pmax, Pmin in ((self.k_max, self.k_min), (self.c_max, self.c_min)):
            vmax, vmin = _poly_eval(Pmax, wh, eh), _poly_eval(Pmin, wh, eh)
            out.append(0.5 * (vmax + vmin) + H * 0.5 * (vmax - vmin))                      # eq. 34-35
        return out[0], out[1]

    def coefficients(self, d, speed):
        """Stationary-frame ``K_B, C_B`` (2x2) at journal position ``d`` (eq. 30-32, App. A transform)."""
        d = jnp.asarray(d)
        ca, sa, eps = self._position(d)
        # cos(n alpha), sin(n alpha) from (cos alpha, sin alpha) without atan2 (Chebyshev via complex power)
        za = (ca + 1j * sa) ** self.n_pads
        Kb, Cb = self.local_coefficients(speed, eps, jnp.real(za), jnp.imag(za))
        T = jnp.stack([jnp.stack([ca, sa]), jnp.stack([-sa, ca])])
        return T.T @ Kb @ T, T.T @ Cb @ T

    def force(self, d, v, speed, t, angle=None):
        """Force ``-(K_B d + C_B v)`` on the journal [N]."""
        K, C = self.coefficients(d, speed)
        return -(K @ jnp.asarray(d) + C @ jnp.asarray(v))

    def clearance_ratio(self, d):
        """Eccentricity ratio ``|d| / c``."""
        return jnp.sqrt(d[0] ** 2 + d[1] ** 2 + 1e-300) / self.clearance

    def length_scale(self):
        """The radial clearance [m]."""
        return self.clearance
