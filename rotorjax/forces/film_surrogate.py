"""A smooth tabulated surrogate of a plain finite bearing's film force, for long transients.

Reduction (exact for the Reynolds equation of :mod:`rotorjax.forces.reynolds`
with a cylindrical bore, ambient gaps and ``p_cav = 0``): the film sees the
journal's motion only through ``G(theta) = omega_bar dh/dtheta + dh/dt =
A sin(theta) + B cos(theta)``, ``A = omega_bar x - y'``, ``B = -omega_bar y - x'``
(as in :mod:`rotorjax.forces.journal`), and the cavitation problem is
positively homogeneous in its right-hand side (the LCP ``min(p, L p - f) = 0``
scales with ``f``). With ``n = -(B, A)``, ``rho = |n|`` and ``u = n / rho``,

    F(d, v) = mu R L (R/c)^2 (rho / c) Q(u) f(Q(u)^T d / c),   Q(u) = [u, u rotated 90 deg],

a function ``f`` of the journal position in the frame of ``n`` only (a
cylindrical bore is invariant under rotation). ``f`` is tabulated on a
square ``(n_grid x n_grid)`` grid of ``Q^T d / c`` over ``[-eps_max, eps_max]^2``
by direct solves (the pure-squeeze state ``omega_bar = 0, v = n``; the discrete
Couette and squeeze terms differ at second order in the mesh), corners
outside the circle at the clamped radius, and interpolated by tensor
Catmull-Rom cubics (C1, so Newton's Jacobians are continuous). Accuracy
(tests/test_finite_bearing.py): within 0.86 % of the direct solves' largest force up to ``eps = 0.8`` on a 33 x 33
table. Beyond ``eps_max`` the table's edge cubics extrapolate; stay inside.
"""
from __future__ import annotations

import math

import numpy as np
import jax
import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .linear import ForceElement, check_node_fields, shaft_ratio

__all__ = ["FilmSurrogateBearing", "film_surrogate"]


def _catmull_rom(t):
    """Weights of the 4 neighbours ``k-1 .. k+2`` at fraction ``t`` in ``[0, 1)`` (Catmull & Rom 1974)."""
    t2, t3 = t * t, t * t * t
    return jnp.stack([-0.5 * t3 + t2 - 0.5 * t, 1.5 * t3 - 2.5 * t2 + 1.0, -1.5 * t3 + 2.0 * t2 + 0.5 * t,
                      0.5 * t3 - 0.5 * t2])


def _interp2(table, lo, step, x, y):
    """Tensor Catmull-Rom interpolation of ``table`` (n, n, k) at ``(x, y)`` (grid ``lo + i step``)."""
    n = table.shape[0]
    sx, sy = (x - lo) / step, (y - lo) / step
    ix = jnp.clip(jnp.floor(sx), 1, n - 3).astype(int)
    iy = jnp.clip(jnp.floor(sy), 1, n - 3).astype(int)
    wx, wy = _catmull_rom(sx - ix), _catmull_rom(sy - iy)
    blk = jax.lax.dynamic_slice(table, (ix - 1, iy - 1, 0), (4, 4, table.shape[2]))
    return jnp.einsum("i,j,ijk->k", wx, wy, blk)


@pytree_dataclass(static=("node", "node2", "name"))
class FilmSurrogateBearing(ForceElement):
    """Tabulated film force of a plain finite bearing (module docstring); build with :func:`film_surrogate`."""

    node: int
    radius: object
    length: object
    clearance: object
    viscosity: object
    table: object
    eps_max: object
    node2: int = None
    speed_ratio: object = None
    speed_ratio2: object = None
    name: str = ""

    def __post_init__(self):
        check_node_fields("FilmSurrogateBearing", self.node, self.node2)

    def force(self, d, v, speed, t, angle=None):
        """Film force on the journal [N]."""
        d, v = jnp.asarray(d), jnp.asarray(v)
        wb = 0.5 * (shaft_ratio(self.speed_ratio, 1.0) + shaft_ratio(self.speed_ratio2, 0.0)) * speed
        A = wb * d[0] - v[1]
        B = -wb * d[1] - v[0]
        n = jnp.stack([-B, -A])
        r2 = n[0] ** 2 + n[1] ** 2
        nz = r2 > 0
        rho = jnp.sqrt(jnp.where(nz, r2, 1.0))
        u = jnp.where(nz, n / rho, jnp.array([1.0, 0.0]))
        Q = jnp.stack([u, jnp.stack([-u[1], u[0]])], axis=1)
        dl = Q.T @ d / self.clearance
        n_grid = self.table.shape[0]
        f = _interp2(self.table, -self.eps_max, 2.0 * self.eps_max / (n_grid - 1), dl[0], dl[1])
        c = self.clearance
        scale = self.viscosity * self.radius * self.length * (self.radius / c) ** 2 / c
        # F = scale Q f rho, written with n = rho u so that it vanishes smoothly with n
        return scale * jnp.stack([n[0] * f[0] - n[1] * f[1], n[1] * f[0] + n[0] * f[1]])

    def clearance_ratio(self, d):
        """``|d| / c``."""
        return jnp.sqrt(d[0] ** 2 + d[1] ** 2 + 1e-300) / self.clearance

    def length_scale(self):
        """The radial clearance [m]."""
        return self.clearance


def film_surrogate(bearing, n_grid=33, eps_max=0.9):
    """Tabulate a plain :class:`~rotorjax.forces.FiniteJournalBearing` (module docstring).

    Parameters
    ----------
    bearing : FiniteJournalBearing
        Plain 360-degree bore, no supply pressure, ``cavitation_pressure = 0`` (the reduction needs them).
    n_grid : int
        Grid points per direction (odd keeps the centre on the grid).
    eps_max : float
        Half-width of the grid in eccentricity ratio.

    Returns
    -------
    FilmSurrogateBearing
    """
    pads = bearing.pads
    plain = (len(pads) == 1 and abs(pads[0].end - pads[0].start - 2 * math.pi) < 1e-12
             and not isinstance(pads[0].preload, jax.core.Tracer) and float(pads[0].preload) == 0.0
             and pads[0].dam_end <= pads[0].dam_start)
    if not plain:
        raise ValueError("film_surrogate.bearing: the surrogate needs a plain cylindrical 360-degree bore")
    for f in ("supply_pressure", "cavitation_pressure"):
        v = getattr(bearing, f)
        if not isinstance(v, jax.core.Tracer) and float(v) != 0.0:
            raise ValueError(f"film_surrogate.bearing.{f}: must be 0 for the homogeneity reduction, got {float(v)!r}")
    if not (isinstance(n_grid, (int, np.integer)) and n_grid >= 5):
        raise ValueError(f"film_surrogate.n_grid: need an integer >= 5, got {n_grid!r}")
    if not 0.0 < float(eps_max) < 1.0:
        raise ValueError(f"film_surrogate.eps_max: must lie in (0, 1), got {eps_max!r}")
    g = np.linspace(-eps_max, eps_max, n_grid)
    X, Y = np.meshgrid(g, g, indexing="ij")
    r = np.hypot(X, Y)
    k = np.where(r > 0.999 * eps_max, 0.999 * eps_max / np.maximum(r, 1e-300), 1.0)
    P = np.stack([X * k, Y * k], -1).reshape(-1, 2)
    c = bearing.clearance
    b0 = bearing.replace(speed_ratio=jnp.asarray(0.0), speed_ratio2=jnp.asarray(0.0))
    scale = bearing.viscosity * bearing.radius * bearing.length * (bearing.radius / c) ** 2 / c
    vn = 1e-3                                                # |n| [m/s] of the tabulation state (any: homogeneous)

    @jax.jit
    def tab(P):
        return jax.vmap(lambda p: b0.force(p * c, jnp.array([vn, 0.0]), 0.0, 0.0))(P) / (scale * vn)

    table = tab(jnp.asarray(P)).reshape(n_grid, n_grid, 2)
    return FilmSurrogateBearing(node=bearing.node, radius=bearing.radius, length=bearing.length, clearance=c,
                                viscosity=bearing.viscosity, table=table, eps_max=jnp.asarray(float(eps_max)),
                                node2=bearing.node2, speed_ratio=bearing.speed_ratio,
                                speed_ratio2=bearing.speed_ratio2, name=bearing.name)
