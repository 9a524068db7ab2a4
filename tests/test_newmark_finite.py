"""Newmark's Newton on finite bearings: full Newton from the last ports, warm cavitation sets, exact derivatives.

The default (full Newton, the cavitation set carried from iterate to iterate and step to step, the step's forces
from the last iterate) must give the orbit of a tight-tolerance reference run to the Newton tolerance, forces
equal to cold film solves at the stored states, few iterations per step, and derivatives (forward, reverse,
vmap) through the warm state that match central differences and loops.
"""
import numpy as np
import jax
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax.analysis.time import static_equilibrium
from rotorjax.analysis.time.transient import Forcing, InitialState, Newmark, SaveAt, transient
from rotorjax.forces import FiniteJournalBearing

from helpers import STEEL

C = 1e-4          # clearance [m]


def _rotor():
    els = [rj.ShaftElement(L=0.125, outer_diameter=0.1, material=STEEL) for _ in range(4)]
    return rj.Rotor(els, disks=[rj.Disk.from_geometry(2, STEEL, 0.05, 0.25, 0.1)])


def _bearings(mu=0.01):
    return [FiniteJournalBearing(n, radius=0.05, length=0.05, clearance=C, viscosity=mu, n_theta=16, n_z=2)
            for n in (0, 4)]


ROTOR = _rotor()
W = 700.0
T = np.linspace(0.0, 0.004, 41)          # 40 steps of 0.1 ms


def _q0():
    eq = static_equilibrium(ROTOR, _bearings(), speed=W, gravity=9.81)
    q0 = np.asarray(eq.q).copy()
    q0[ROTOR.dof_index(2, "x")] += 5e-6
    q0[ROTOR.dof_index(0, "y")] += 3e-6
    return q0


Q0 = _q0()


def test_default_newton_gives_the_tight_tolerance_orbit_and_cold_solve_forces():
    """Default newton_tol = 1e-10 against newton_tol = 1e-14 (same program, new numbers): every DOF within
    1e-9 c over 40 steps; fewer than 3.5 force evaluations per step; the stored forces (from the warm-started
    last iterate) equal cold film solves at the stored port states to 1e-9 of the largest force."""
    kw = dict(speed=W, elements=_bearings(), forcing=Forcing(gravity=9.81), initial=InitialState(q=Q0),
              saveat=SaveAt(velocity=True))
    ref = transient(ROTOR, T, solver=Newmark(newton_tol=1e-14), **kw)
    res = transient(ROTOR, T, **kw)
    assert ref.ok and res.ok
    assert np.abs(np.asarray(res.q) - np.asarray(ref.q)).max() < 1e-9 * C
    assert np.ptp(np.asarray(ref.q)[:, ROTOR.dof_index(2, "x")]) > 1e-6          # the orbit moved
    nit = int(res.newton_iterations) / (len(T) - 1)
    assert 1.0 <= nit < 3.5
    assert int(ref.newton_iterations) > int(res.newton_iterations)
    b = _bearings()
    F = np.asarray(res.forces)
    for e, node in enumerate((0, 4)):
        ix, iy = ROTOR.dof_index(node, "x"), ROTOR.dof_index(node, "y")
        d = np.stack([np.asarray(res.q)[:, ix], np.asarray(res.q)[:, iy]], 1)
        v = np.stack([np.asarray(res.v)[:, ix], np.asarray(res.v)[:, iy]], 1)
        Fc = np.asarray(jax.vmap(lambda di, vi: b[e].bind(ROTOR).force(di, vi, W, 0.0))(d, v))
        assert np.abs(F[1:, e] - Fc[1:]).max() < 1e-9 * np.abs(Fc).max()


@pytest.mark.slow
def test_gradient_and_vmap_through_the_warm_state():
    """d(orbit energy)/d(viscosity) by jax.grad (reverse, through custom_root, the warm cavitation sets and the
    known-value forces) and jax.jvp against central differences (rel. 1e-5), and a vmap over two viscosities
    equal to the two runs (1e-12 c). Slow: compiles the reverse-mode program of a finite-bearing transient."""
    t = T[:21]

    def energy(mu):
        r = transient(ROTOR, t, speed=W, elements=_bearings(mu), forcing=Forcing(gravity=9.81),
                      initial=InitialState(q=Q0), saveat=SaveAt(probes=[(2, "x"), (2, "y")]))
        x = r.q - r.q[0]
        return jnp.sum(x ** 2) / C ** 2

    mu = 0.01
    g_rev = float(jax.grad(energy)(mu))
    _, g_fwd = jax.jvp(energy, (mu,), (1.0,))
    eps = 1e-5 * mu
    g_cd = (float(energy(mu + eps)) - float(energy(mu - eps))) / (2 * eps)
    assert abs(g_cd) > 0
    np.testing.assert_allclose([g_rev, float(g_fwd)], [g_cd, g_cd], rtol=1e-5)

    def orbit(mu):
        return transient(ROTOR, t, speed=W, elements=_bearings(mu), forcing=Forcing(gravity=9.81),
                         initial=InitialState(q=Q0), saveat=SaveAt(probes=[(2, "x")])).q

    mus = jnp.array([0.01, 0.012])
    batched = np.asarray(jax.vmap(orbit)(mus))
    for i, m in enumerate(np.asarray(mus)):
        assert np.abs(batched[i] - np.asarray(orbit(float(m)))).max() < 1e-12 * C
