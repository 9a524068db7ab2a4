"""Pressure-dam (step) bearing: the finite-volume Reynolds solver against Rayleigh's step bearing.

A centred journal (no wedge, no squeeze) on a partial arc whose first part is deepened by a full-width dam is
a Rayleigh step bearing: film ``h1 = c (1 + depth)`` over ``B1``, ``h2 = c`` over ``B2``, surface speed
``U = omega R``. In the long-bearing limit (here ``L/D = 20``) the mid-plane pressure is the 1-D solution,
piecewise linear with its peak at the step (Rayleigh 1918; e.g. Hamrock, Schmid & Jacobson, *Fundamentals of
Fluid Film Lubrication*, 2004, section 9.2):

    q = (U / 2) (B1 / h1^2 + B2 / h2^2) / (B1 / h1^3 + B2 / h2^3),   p_max = 12 mu B1 (U h1 / 2 - q) / h1^3.
"""
import math

import numpy as np
import jax.numpy as jnp

from rotorjax.forces.film_geometry import Pad, film_mesh
from rotorjax.forces.reynolds import solve_reynolds

R, C, MU, W = 0.05, 1e-4, 0.02, 300.0
L = 40 * R
A0, A1, A2 = 0.0, math.radians(36.0), math.radians(90.0)     # pad A0..A2, dam A0..A1
DEPTH = 1.0


def _rayleigh(theta):
    U, h1, h2, B1, B2 = W * R, C * (1 + DEPTH), C, R * (A1 - A0), R * (A2 - A1)
    q = 0.5 * U * (B1 / h1 ** 2 + B2 / h2 ** 2) / (B1 / h1 ** 3 + B2 / h2 ** 3)
    pmax = 12 * MU * B1 * (0.5 * U * h1 - q) / h1 ** 3
    x = R * (theta - A0)
    return pmax, np.where(x < B1, pmax * x / B1, pmax * (R * (A2 - A0) - x) / B2)


def _midplane(n_theta, depth=DEPTH):
    pads = (Pad(A0, A2, dam_depth=depth, dam_start=A0, dam_end=A1, dam_axial_ratio=1.0),)
    mesh = film_mesh(pads, n_theta, 4)
    sol = solve_reynolds(mesh, jnp.zeros(2), jnp.zeros(2), 0.5 * W, R, L, C, MU)
    return np.asarray(mesh.theta), np.asarray(sol.pressure)[:, 0], sol


def test_pressure_dam_is_rayleighs_step_bearing():
    """Peak and profile converge to Rayleigh's at first order: the step face takes the mean film of its two
    sides, which places the discrete step within a cell of the true one (measured on 200 / 400 / 800 / 1600
    cells: peak 2.58e-3 / 1.32e-3 / 6.7e-4 / 3.4e-4, profile 2.66e-2 / 1.33e-2 / 6.65e-3 / 3.3e-3 of the
    peak; 4 or 8 axial cells give the same to three digits)."""
    peak, prof = [], []
    for n in (200, 400):
        theta, p, _ = _midplane(n)
        pmax, exact = _rayleigh(theta)
        pad = (theta > A0) & (theta < A2)
        peak.append(abs(p.max() / pmax - 1))
        prof.append(np.max(np.abs(p[pad] - exact[pad])) / pmax)     # the whole piecewise-linear profile
        assert np.all(np.abs(p[~pad]) <= 1e-9 * pmax)                # ambient outside the arc
    assert peak[0] < 3e-3 and peak[1] < 1.5e-3
    assert prof[0] < 3e-2 and prof[1] < 1.5e-2
    for e in (peak, prof):
        assert 1.6 < e[0] / e[1] < 2.4, e                           # observed order 1


def test_a_dam_of_zero_depth_is_the_plain_arc():
    _, p_dam, s_dam = _midplane(200, depth=0.0)
    pads = (Pad(A0, A2),)
    s = solve_reynolds(film_mesh(pads, 200, 4), jnp.zeros(2), jnp.zeros(2), 0.5 * W, R, L, C, MU)
    np.testing.assert_array_equal(np.asarray(s_dam.pressure), np.asarray(s.pressure))
    assert float(np.max(np.abs(p_dam))) < 1e-6            # centred journal, uniform film: no pressure
