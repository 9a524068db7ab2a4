"""FiniteJournalBearing as a bearing: published coefficient tables, and a rotor on two finite bearings.

Lund & Thomsen (1978) two-axial-groove table (the L/D = 1 rows quoted in issue 15; ROSS 3.1's
tests/test_fluid_film_literature.py also transcribes L/D = 0.5 rows, not run here yet), the equilibrium of a rigid rotor under gravity (each bearing
carries half the weight), transient orbits that settle towards that equilibrium, and a tabulated surrogate
against direct solves.
"""
import math

import numpy as np
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax.analysis.time import static_equilibrium
from rotorjax.analysis.time.transient import transient
from rotorjax.forces import FiniteJournalBearing, axial_groove_pads, bearing_coefficients

from helpers import STEEL

# Lund & Thomsen (1978): (S, eps, phi deg, Kxx, Kxy, Kyx, Kyy, Bxx, Bxy, Byy); x along the load
LT = {
    1.0: [(0.991, 0.150, 70.58, 1.56, 7.29, -2.16, 1.52, 14.66, 1.58, 4.49),
          (0.235, 0.460, 49.27, 2.19, 3.57, -0.80, 1.55, 7.36, 1.89, 2.19),
          (0.108, 0.650, 39.72, 3.45, 3.34, -0.23, 1.44, 6.89, 1.72, 1.43)],
}


@pytest.mark.slow
@pytest.mark.parametrize("ld", [1.0])
def test_lund_thomsen_two_axial_groove_tables(ld):
    """Two 20-degree axial grooves at the horizontal split, vertical load, Swift-Stieber, mesh 144 x 10 (half
    length): eccentricity within 0.01, attitude within 0.5 degrees, each coefficient within 6 % (measured at
    L/D = 1: at most 3.5 %, Kyx of the middle row). The rows are solved in one vmapped call (the same load at
    the speeds that give the tabulated Sommerfeld numbers). Slow: one 30 s compile."""
    D, mu, c = 0.1, 0.02, 100e-6
    L = ld * D
    b = FiniteJournalBearing(0, radius=D / 2, length=L, clearance=c, viscosity=mu,
                             pads=axial_groove_pads(2, math.radians(20.0)), n_theta=144, n_z=10)
    W = 2000.0
    rows = np.array(LT[ld])
    speeds = rows[:, 0] * W / (mu * L * D * (D / 2 / c) ** 2) * 2 * np.pi      # S = mu N L D (R/c)^2 / W
    out = bearing_coefficients(b, jnp.array([0.0, -W]), jnp.asarray(speeds))
    assert np.all(np.asarray(out["result"]) == 0)
    np.testing.assert_allclose(out["sommerfeld"], rows[:, 0], rtol=1e-12)
    np.testing.assert_allclose(out["eccentricity"], rows[:, 1], atol=0.01)
    np.testing.assert_allclose(np.degrees(np.asarray(out["attitude"])), rows[:, 2], atol=0.5)
    K, B = np.asarray(out["K_bar"]), np.asarray(out["C_bar"])
    got = np.stack([K[:, 0, 0], K[:, 0, 1], K[:, 1, 0], K[:, 1, 1], B[:, 0, 0], B[:, 0, 1], B[:, 1, 1]], 1)
    np.testing.assert_allclose(got, rows[:, 3:], rtol=0.06)


def stiff_rotor():
    """Short stiff rotor (0.5 m x 0.1 m, central disk, 46.8 kg), as in test_forces."""
    els = [rj.ShaftElement(L=0.125, outer_diameter=0.1, material=STEEL) for _ in range(4)]
    return rj.Rotor(els, disks=[rj.Disk.from_geometry(2, STEEL, 0.05, 0.25, 0.1)])


@pytest.mark.slow
def test_rotor_on_two_finite_bearings_equilibrium_and_transient():
    """Rigid rotor on two plain finite bearings (L/D = 0.5, mesh 24 x 3) at 700 rad/s: static_equilibrium carries
    half the weight on each bearing (1e-9); a transient from 2 um off the equilibrium stays in the film and
    settles towards it (last 10 ms of 0.15 s below 15 % of the kick; measured 9 %). Slow: about 80 s of CPU,
    mostly compiling the transient."""
    rotor = stiff_rotor()
    w = 700.0
    brg = [FiniteJournalBearing(n, radius=0.05, length=0.05, clearance=1e-4, viscosity=0.01, n_theta=24, n_z=3)
           for n in (0, 4)]
    eq = static_equilibrium(rotor, brg, speed=w, gravity=9.81)
    half = float(rotor.mass) * 9.81 / 2
    np.testing.assert_allclose(np.asarray(eq.forces)[:, 1], [half, half], rtol=1e-9)
    assert 0.05 < float(eq.eccentricity[0]) < 0.9
    ix = rotor.dof_index(2, "x")
    q0 = np.asarray(eq.q).copy()
    q0[ix] += 2e-6
    t = np.linspace(0.0, 0.15, 301)
    res = transient(rotor, t, speed=w, elements=brg, gravity=9.81, q0=q0, substeps=2, probes=[(2, "x"), (2, "y")])
    assert res.ok
    x = np.asarray(res.q[:, 0]) - float(eq.q[ix])
    assert np.abs(x[-20:]).max() < 0.15 * 2e-6


def test_constructor_checks_and_traced_fields():
    """Bad values name the field; the constructor and the force run under jit with traced numbers."""
    import jax
    with pytest.raises(ValueError, match="FiniteJournalBearing.clearance"):
        FiniteJournalBearing(0, radius=0.05, length=0.05, clearance=-1e-4, viscosity=0.01)
    with pytest.raises(ValueError, match="FiniteJournalBearing.cavitation"):
        FiniteJournalBearing(0, radius=0.05, length=0.05, clearance=1e-4, viscosity=0.01, cavitation="half")
    with pytest.raises(ValueError, match="Pad.end"):
        rj.forces.Pad(1.0, 0.5)

    @jax.jit
    def f(c):
        b = FiniteJournalBearing(0, radius=0.05, length=0.05, clearance=c, viscosity=0.01, n_theta=16, n_z=2)
        return b.force(jnp.array([0.3 * c, 0.0]), jnp.zeros(2), 500.0, 0.0)

    assert np.all(np.isfinite(np.asarray(f(1e-4))))


@pytest.mark.slow
def test_surrogate_matches_direct_solves():
    """33 x 33 tabulated surrogate of a plain L/D = 0.5 bearing (mesh 24 x 3): at 50 random states (eps up to
    0.8, whirl and squeeze velocities up to 0.3 c omega) the force is within 1.5 % of the largest direct-solve
    force (measured 0.86 %; pointwise 3.2 % where the force is small). Slow: builds the table (1089 solves)."""
    import jax
    from rotorjax.forces import film_surrogate
    b = FiniteJournalBearing(0, radius=0.05, length=0.05, clearance=1e-4, viscosity=0.01, n_theta=24, n_z=3)
    s = film_surrogate(b, 33, 0.9)
    rng = np.random.default_rng(1)
    e, a = rng.uniform(0, 0.8, 50), rng.uniform(0, 2 * np.pi, 50)
    d = np.stack([e * 1e-4 * np.cos(a), e * 1e-4 * np.sin(a)], 1)
    v = rng.normal(size=(50, 2)) * 1e-4 * 600 * 0.3
    Fd = np.asarray(jax.jit(jax.vmap(lambda d, v: b.force(d, v, 600.0, 0.0)))(d, v))
    Fs = np.asarray(jax.jit(jax.vmap(lambda d, v: s.force(d, v, 600.0, 0.0)))(d, v))
    assert np.linalg.norm(Fd - Fs, axis=1).max() < 0.015 * np.linalg.norm(Fd, axis=1).max()
    with pytest.raises(ValueError, match="plain cylindrical"):
        film_surrogate(b.replace(pads=axial_groove_pads(2)))
