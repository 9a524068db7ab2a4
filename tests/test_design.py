"""Differentiable design: implicit derivatives of critical speed, threshold speed and leakage threshold q*,
checked against central finite differences in reverse and forward mode, under jit and vmap."""
import numpy as np
import jax
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax.design import (add_leakage, alford_coefficient, critical_speed, leakage_threshold, max_real_part,
                             optimise_diameters, project_diameters, threshold_speed)

from helpers import compressor


@pytest.fixture(scope="module")
def rotor():
    return compressor(6, cxx=100.0, kxy=2e4, kyx=-2e4)


def central(f, x, i, rel_step=1e-4):
    h = rel_step * float(x[i]) if np.ndim(x) else rel_step * float(x)
    if np.ndim(x):
        return (f(x.at[i].add(h)) - f(x.at[i].add(-h))) / (2 * h)
    return (f(x + h) - f(x - h)) / (2 * h)


def test_critical_speed_gradient_matches_central_differences(rotor):
    res = rj.campbell(rotor, np.linspace(0.0, 1000.0, 21), n_modes=6, harmonics=(1,))
    seed = [c for c in res.critical if c.whirl == rj.FORWARD][0]
    f = jax.jit(lambda d: critical_speed(rotor.with_shaft(outer_diameter=d), seed))
    d0 = rotor.shaft.outer_diameter
    assert float(f(d0)) == pytest.approx(seed.speed, rel=1e-10)
    g_rev = jax.grad(f)(d0)
    g_fwd = jax.jacfwd(f)(d0)
    for i in range(6):
        fd = float(central(f, d0, i))
        assert float(g_rev[i]) == pytest.approx(fd, rel=1e-5)
        assert float(g_fwd[i]) == pytest.approx(float(g_rev[i]), rel=1e-10)
    # the critical speed satisfies Im(lambda) = Omega at the perturbed design too
    d1 = d0 * 1.02
    s1 = float(f(d1))
    m = rj.modal(rotor.with_shaft(outer_diameter=d1), s1, n_modes=6)
    assert np.min(np.abs(np.asarray(m.wd) - s1)) < 1e-8 * s1


def test_threshold_speed_gradient_and_vmap(rotor):
    th = rj.stability_threshold(rotor, np.linspace(0.0, 3000.0, 31), n_modes=6)
    f = lambda k: threshold_speed(rotor.with_bearing(0, kxy=k), th)
    k0 = jnp.asarray(2e4)
    assert float(f(k0)) == pytest.approx(th.speed, rel=1e-9)       # both are Newton roots
    assert float(jax.grad(f)(k0)) == pytest.approx(float(central(f, k0, None)), rel=1e-5)
    # w.r.t. bearing damping, forward mode, and vmapped over designs
    fc = lambda c: threshold_speed(rotor.with_bearing(0, cxx=c).with_bearing(1, cxx=c), th)
    c0 = jnp.asarray(100.0)
    assert float(jax.jacfwd(fc)(c0)) == pytest.approx(float(central(fc, c0, None)), rel=1e-5)
    cs = jnp.asarray([99.0, 100.0, 101.0])
    np.testing.assert_allclose(jax.vmap(fc)(cs), [float(fc(c)) for c in cs], rtol=1e-12)


@pytest.fixture(scope="module")
def leak():
    return add_leakage(compressor(6, cxx=300.0), [3])


def test_leakage_threshold_is_a_root_and_its_gradient_is_exact(leak):
    speed = 300.0
    f = jax.jit(lambda d: leakage_threshold(leak, speed, rotor=leak.rotor.with_shaft(outer_diameter=d)))
    d0 = leak.rotor.shaft.outer_diameter
    q = float(f(d0))
    assert q > 0
    # q* is where the least stable mode crosses Re = 0: stable just below, unstable just above
    assert abs(float(max_real_part(leak, q, speed))) < 1e-8
    assert float(max_real_part(leak, 0.999 * q, speed)) < 0 < float(max_real_part(leak, 1.001 * q, speed))
    g = jax.grad(f)(d0)
    for i in (0, 2, 3, 5):
        assert float(g[i]) == pytest.approx(float(central(f, d0, i)), rel=1e-5)
    gf = jax.jacfwd(f)(d0)
    np.testing.assert_allclose(gf, g, rtol=1e-9)
    # w.r.t. the operating speed
    fs = lambda s: leakage_threshold(leak, s)
    s0 = jnp.asarray(speed)
    assert float(jax.grad(fs)(s0)) == pytest.approx(float(central(fs, s0, None)), rel=1e-5)


def test_alford_coefficient():
    # q = T beta / (D H): 10 kN m, beta 2, D 0.5 m, H 0.05 m -> 800 kN/m
    assert alford_coefficient(1.0e4, 2.0, 0.5, 0.05) == pytest.approx(8.0e5, rel=1e-14)


def test_projection_is_the_kkt_point():
    y = jnp.asarray([0.06, 0.04, 0.07])
    a = jnp.asarray([1.0, 2.0, 1.5])
    lo, hi = jnp.full(3, 0.03), jnp.full(3, 0.065)
    c = 0.006
    d = np.asarray(project_diameters(y, lo, hi, a, c))
    assert float(np.sum(np.asarray(a) * d**2)) == pytest.approx(c, rel=1e-10)
    # KKT: interior components satisfy d = y / (1 + 2 mu a) with one common mu
    inner = (d > 0.03 + 1e-12) & (d < 0.065 - 1e-12)
    mu = (np.asarray(y)[inner] / d[inner] - 1) / (2 * np.asarray(a)[inner])
    assert np.ptp(mu) < 1e-8 * np.max(mu)


def test_optimise_diameters_improves_q_at_equal_mass(leak):
    res = optimise_diameters(leak, 300.0, range(6), (0.03, 0.08), max_iter=40)
    assert res.mass_final <= res.mass_limit * (1 + 1e-9)
    assert res.mass_final == pytest.approx(res.mass_initial, rel=1e-6)     # the constraint is active
    assert res.q_final > 2.0 * res.q_initial
    # the final q* is the threshold of the final design
    assert float(leakage_threshold(leak, 300.0, rotor=res.rotor_final)) == pytest.approx(res.q_final, rel=1e-9)
    # material moves towards midspan, where the bending strain energy of the first mode is largest
    assert res.d_final[2] > res.d_initial[2] and res.d_final[0] < res.d_initial[0]
    # the old name of the iteration cap still works, with a DeprecationWarning (same compiled programs)
    with pytest.warns(DeprecationWarning, match="'steps=' is deprecated"):
        one = optimise_diameters(leak, 300.0, range(6), (0.03, 0.08), steps=1)
    assert one.n_evaluations == 2 and one.q_final == pytest.approx(res.history[1], rel=1e-12)


def test_optimise_bad_input(leak):
    with pytest.raises(ValueError, match=r"optimise_diameters\.elements: element 9 does not exist"):
        optimise_diameters(leak, 300.0, [9], (0.03, 0.08))
    with pytest.raises(ValueError, match=r"optimise_diameters\.bounds: lower bound 0\.09 above upper bound 0\.08"):
        optimise_diameters(leak, 300.0, [1], (0.09, 0.08))
    with pytest.raises(ValueError, match=r"mass_limit: 1 kg cannot be met"):
        optimise_diameters(leak, 300.0, range(6), (0.03, 0.08), mass_limit=1.0)
    unstable = add_leakage(compressor(6, cxx=0.0, kxy=5e4, kyx=-5e4), [3])
    with pytest.raises(ValueError, match=r"already unstable .* without leakage .*q\* = 0"):
        optimise_diameters(unstable, 300.0, range(6), (0.03, 0.08))
    with pytest.raises(ValueError, match=r"add_leakage\.nodes: node 12 does not exist"):
        add_leakage(compressor(6), [12])
