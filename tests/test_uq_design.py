"""Gradients of Monte Carlo statistics w.r.t. a shaft diameter (central differences, common random numbers),
and a small reliability-based design (minimum shaft mass with P(first frequency below 1.25 x running speed)
bounded)."""
import numpy as np
import pytest
import jax
import jax.numpy as jnp

import rotorjax as rj
import rotorjax.uq as uq

STEEL = rj.Material(E=211e9, rho=7810.0, nu=0.3)
ROT = rj.Rotor([rj.ShaftElement(L=0.3, outer_diameter=0.04, inner_diameter=0.0, material=STEEL)] * 2,
               [rj.Disk(node=1, m=8.0, Id=0.03, Ip=0.06)],
               [rj.Bearing(node=0, kxx=2e6), rj.Bearing(node=2, kxx=2e6)])
SPEED = 300.0     # running speed [rad/s]


def first_wn(d, p):
    r = ROT.with_shaft(outer_diameter=jnp.full(2, d[0]))
    for i in (0, 1):
        r = r.with_bearing(i, kxx=p["k"], kyy=p["k"])
    return rj.modal(r.with_disks(m=ROT.disks.m * p["m"]), 0.0, 2).wn[0]


def margin(d, p):                       # >= 0: first natural frequency at least 25 % above running speed
    return first_wn(d, p) / SPEED - 1.25


@pytest.mark.slow           # ~3 min on the loaded 2-core machine (47 s CPU): grad of modal, SLSQP iterations
def test_gradients_of_mean_and_probability_and_rbdo():
    samples = uq.sample({"k": uq.LogNormal(2e6, 0.25), "m": uq.LogNormal(1.0, 0.05)}, 64, jax.random.key(0),
                        "lhs")
    d = jnp.array([0.04])
    h = 1e-6
    mean = lambda d: uq.expectation(first_wn, d, samples, batch_size=64)                 # noqa: E731
    prob = lambda d: uq.failure_probability(margin, d, samples, 0.05, batch_size=64)     # noqa: E731
    for f in (mean, prob):
        g = jax.grad(f)(d)[0]
        fd = (f(d + h) - f(d - h)) / (2 * h)            # the same samples on both sides
        np.testing.assert_allclose(g, fd, rtol=1e-5)
    assert jax.grad(mean)(d)[0] > 0 and jax.grad(prob)(d)[0] < 0
    # RBDO: the lightest diameter with smoothed P <= 0.1; the bound is active and the design feasible
    mass = lambda d: ROT.with_shaft(outer_diameter=jnp.full(2, d[0])).shaft_mass                # noqa: E731
    r = uq.rbdo(mass, margin, jnp.array([0.05]), samples, 0.1, 0.05, bounds=[(0.02, 0.06)], batch_size=64)
    assert r.success, r.message
    np.testing.assert_allclose(r.probability, 0.1, rtol=1e-3)
    assert r.design[0] < 0.05 and float(r.cost) < float(mass(jnp.array([0.05])))
    # a 2 % thinner shaft violates the bound: the optimum is where the constraint binds
    assert prob(r.design * 0.98) > 0.1
