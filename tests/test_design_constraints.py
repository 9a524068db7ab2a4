"""Critical-speed separation constraint in ``optimise_diameters``, and jit/vmap/forward/reverse gradient checks of
the design quantities (critical speed, threshold speed, leakage threshold q*) w.r.t. a shaft diameter, a bearing
coefficient and a disk mass, plus the documented behaviour at repeated eigenvalues.

What tests/test_design.py already covers is not repeated here: critical speed w.r.t. all diameters (grad of a
jitted function, jacfwd), threshold speed w.r.t. bearing kxy (grad) and cxx (jacfwd, vmap of the value), q* w.r.t.
diameters (grad of a jitted function, jacfwd) and speed.
"""
import numpy as np
import jax
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax.design import (add_leakage, critical_speed, eigenvalues_at, leakage_threshold, optimise_diameters,
                             threshold_speed)
from rotorjax.design.separation import _BACKOFF, _al_parts, _design_values, separation_band, separation_objective
from rotorjax.design.sensitivity import _pick

from helpers import compressor

SPEED = 300.0                  # operating speed at which q* is maximised [rad/s]
BAND = (300.0, 340.0)          # operating range [rad/s]
MARGIN = 0.05                  # separation margin: criticals below 285 rad/s or above 357 rad/s
LOWER, UPPER = 285.0, 357.0


def central(f, x, i, rel_step=1e-4):
    """Central difference of ``f`` w.r.t. component ``i`` of the array ``x``."""
    h = rel_step * abs(float(x[i]))
    return (float(f(x.at[i].add(h))) - float(f(x.at[i].add(-h)))) / (2 * h)


@pytest.fixture(scope="module")
def leak():
    return add_leakage(compressor(6, cxx=300.0), [3])


@pytest.fixture(scope="module")
def sweep():
    """The Campbell sweep optimise_diameters runs for its default seeds (same grid, so one compilation)."""
    speeds = np.linspace(0.0, 2 * UPPER, 41)
    return lambda rotor: [c for c in rj.campbell(rotor, speeds, n_modes=12, harmonics=(1,)).critical
                          if c.whirl == rj.FORWARD]


@pytest.fixture(scope="module")
def seeds(leak, sweep):
    s = sweep(leak.rotor)
    assert [round(c.speed, 1) for c in s] == [86.7, 281.7]       # one far below the band, one just below it
    return s


# ------------------------------------------------------------------------------------- separation constraint
def test_separation_constraint_keeps_the_critical_speed_out_of_the_band(leak, seeds, sweep):
    unc = optimise_diameters(leak, SPEED, range(6), (0.03, 0.08), max_iter=40)
    # the unconstrained optimum stiffens midspan and pulls the 2nd forward critical (281.7 rad/s) into the band
    w_unc = float(critical_speed(unc.rotor_final, seeds[1]))
    assert LOWER < w_unc < UPPER

    con = optimise_diameters(leak, SPEED, range(6), (0.03, 0.08), max_iter=60, separation=BAND, margin=MARGIN)
    assert con.separation == pytest.approx((LOWER, UPPER), rel=1e-15)
    assert con.critical_sides == ("below", "below")
    np.testing.assert_allclose(con.critical_initial, [c.speed for c in seeds], rtol=1e-9)
    assert con.separation_satisfied
    # the constraint is active: the critical speed ends just below the lower edge (the margin holds)
    w1 = con.critical_final[1]
    assert LOWER * (1 - 2e-3) < w1 <= LOWER
    # ... the tracked value is the critical speed of the returned design, and a fresh sweep finds none in the band
    assert float(critical_speed(con.rotor_final, seeds[1])) == pytest.approx(w1, rel=1e-9)
    found = [c.speed for c in sweep(con.rotor_final)]
    assert not any(LOWER < s < UPPER for s in found), found
    # q*: better than the start, not better than without the constraint, and not much lower
    assert con.q_final > 2.0 * con.q_initial
    assert 0.95 * unc.q_final < con.q_final <= unc.q_final
    assert float(leakage_threshold(leak, SPEED, rotor=con.rotor_final)) == pytest.approx(con.q_final, rel=1e-9)
    # the mass constraint still holds (and is active)
    assert con.mass_final <= con.mass_limit * (1 + 1e-9)
    assert con.mass_final == pytest.approx(con.mass_initial, rel=1e-6)
    assert con.critical_history.shape == (len(con.history), 2)
    # without the constraint the result reports no separation data
    assert unc.separation is None and unc.separation_satisfied is None and unc.critical_final.size == 0


def test_constrained_objective_gradient_matches_central_differences(leak, seeds):
    # the optimiser's merit and gradient: numpy assembly (_al_parts) from one jitted reverse pass over q* and the
    # tracked critical speeds (_design_values), exactly as in optimise_diameters
    s0 = jnp.asarray([c.speed for c in seeds])
    l0 = jnp.asarray([complex(-c.damping_ratio * c.frequency, c.frequency) for c in seeds])

    def vals(d):
        q, w, _ = _design_values(leak, SPEED, leak.rotor.with_shaft(outer_diameter=d), s0, l0, (1.0, 1.0), None, 1e5)
        v = jnp.concatenate([q[None], w])
        return v, v

    vj = jax.jit(jax.jacrev(vals, has_aux=True))
    below, mult = np.array([True, True]), np.array([0.0, 20.0])    # the second penalty term is active at d0

    def merit(d, mult=mult):
        jv, v = (np.asarray(a) for a in vj(d))
        return _al_parts(v[0], jv[0], v[1:], jv[1:], LOWER, UPPER, below, _BACKOFF, mult, 1e3, 2e4)

    d0 = jnp.asarray(leak.rotor.shaft.outer_diameter)
    L, g, c, _ = merit(d0)
    assert np.all(c < 0)                                   # both constraints satisfied at d0 ...
    assert np.max(np.abs(g - merit(d0, np.zeros(2))[1])) > 0.1 * np.max(np.abs(g))     # ... the penalty still acts
    fd = np.array([central(lambda d: merit(d)[0], d0, i) for i in range(6)])
    np.testing.assert_allclose(g, fd, rtol=1e-5)


@pytest.mark.slow
def test_separation_objective_autodiff_gradient(leak, seeds):
    # the public merit (jax.numpy) under jax.grad, and the same value as the optimiser's numpy assembly
    kw = dict(separation=BAND, margin=MARGIN, multipliers=[0.0, 20.0], penalty=1e3, q_scale=2e4, backoff=_BACKOFF)
    vg = jax.jit(jax.value_and_grad(lambda d: separation_objective(leak, SPEED, range(6), d, seeds, **kw)))
    d0 = jnp.asarray(leak.rotor.shaft.outer_diameter)
    L, g = (np.asarray(a) for a in vg(d0))
    fd = np.array([central(lambda d: vg(d)[0], d0, i) for i in range(6)])
    np.testing.assert_allclose(g, fd, rtol=1e-5)
    q = float(leakage_threshold(leak, SPEED))
    w = np.array([float(critical_speed(leak.rotor, c)) for c in seeds])
    c = np.array([w[0] / LOWER - 1, w[1] / LOWER - 1]) + _BACKOFF
    expect = -q / 2e4 + (np.maximum(0, 20.0 + 1e3 * c[1]) ** 2 - 400.0) / 2e3
    assert float(L) == pytest.approx(expect, rel=1e-9)


def test_separation_bad_input_and_unstable_start(leak):
    with pytest.raises(ValueError, match=r"optimise_diameters\.separation: lower end 340\.0 above upper end 300\.0"):
        optimise_diameters(leak, SPEED, range(6), (0.03, 0.08), separation=(340.0, 300.0))
    with pytest.raises(ValueError, match=r"optimise_diameters\.separation: expected a pair"):
        optimise_diameters(leak, SPEED, range(6), (0.03, 0.08), separation=300.0)
    with pytest.raises(ValueError, match=r"optimise_diameters\.separation: lower end must be non-negative"):
        optimise_diameters(leak, SPEED, range(6), (0.03, 0.08), separation=(-1.0, 300.0))
    with pytest.raises(ValueError, match=r"optimise_diameters\.margin: fractions must be in \[0, 1\)"):
        optimise_diameters(leak, SPEED, range(6), (0.03, 0.08), separation=BAND, margin=(0.05, 1.5))
    with pytest.raises(ValueError, match=r"optimise_diameters\.critical: need at least 1"):
        optimise_diameters(leak, SPEED, range(6), (0.03, 0.08), separation=BAND, critical=0)
    with pytest.raises(ValueError, match=r"optimise_diameters\.critical: expected CriticalSpeed seeds"):
        optimise_diameters(leak, SPEED, range(6), (0.03, 0.08), separation=BAND, critical=[281.7])
    with pytest.raises(ValueError, match=r"optimise_diameters\.penalty: must be positive"):
        optimise_diameters(leak, SPEED, range(6), (0.03, 0.08), separation=BAND, penalty=0.0)
    # an initial design unstable without leakage is refused before any sweep, with a constraint too
    unstable = add_leakage(compressor(6, cxx=0.0, kxy=5e4, kyx=-5e4), [3])
    with pytest.raises(ValueError, match=r"already unstable .* without leakage .*q\* = 0"):
        optimise_diameters(unstable, SPEED, range(6), (0.03, 0.08), separation=BAND, margin=MARGIN)
    assert separation_band((300.0, 340.0), (0.1, 0.2)) == pytest.approx((270.0, 408.0), rel=1e-15)
    assert separation_band((300.0, 300.0)) == (300.0, 300.0)


# ------------------------------------------------------------------ jit / vmap / fwd / rev gradient checks
def _with_theta(rotor, th):
    """``th = (outer diameter of element 2 [m], kxx of bearing 0 [N/m], mass of disk 0 [kg])``."""
    od = rotor.shaft.outer_diameter.at[2].set(th[0])
    return rotor.with_shaft(outer_diameter=od).with_bearing(0, kxx=th[1]).with_disks(m=rotor.disks.m.at[0].set(th[2]))


@pytest.fixture(scope="module")
def critical_case(leak, seeds):
    """The second forward critical speed of the leakage rotor (its seed is shared with the tests above)."""
    return lambda p: critical_speed(_with_theta(leak.rotor, p), seeds[1])


@pytest.fixture(scope="module")
def threshold_case():
    rotor = compressor(6, cxx=100.0, kxy=2e4, kyx=-2e4)
    th = rj.stability_threshold(rotor, np.linspace(0.0, 3000.0, 31), n_modes=6)
    return lambda p: threshold_speed(_with_theta(rotor, p), th)


@pytest.fixture(scope="module")
def leakage_case(leak):
    return lambda p: leakage_threshold(leak, SPEED, rotor=_with_theta(leak.rotor, p))


@pytest.mark.parametrize("case", ["critical_case", pytest.param("threshold_case", marks=pytest.mark.slow),
                                  pytest.param("leakage_case", marks=pytest.mark.slow)])
def test_design_gradients_under_jit_and_vmap(request, case):
    f = request.getfixturevalue(case)
    th0 = jnp.asarray([0.05, 1e6, float(compressor(6).disks.m[0])])   # element-2 diameter, bearing-0 kxx, disk-0 mass
    fj = jax.jit(f)
    fd = np.array([central(fj, th0, i) for i in range(3)])
    assert np.all(np.abs(fd) * np.abs(np.asarray(th0)) > 1e-6 * abs(float(fj(th0))))   # each one matters
    grad = jax.jit(jax.grad(f))
    g_rev = np.asarray(grad(th0))
    g_fwd = np.asarray(jax.jit(jax.jacfwd(f))(th0))
    np.testing.assert_allclose(g_rev, fd, rtol=1e-5)
    np.testing.assert_allclose(g_fwd, fd, rtol=1e-5)
    np.testing.assert_allclose(g_fwd, g_rev, rtol=1e-9)
    # vmap of the gradient over a small batch of designs = a Python loop of the jitted gradient (batched LAPACK
    # calls round differently: 1e-8)
    batch = th0 * jnp.asarray([[0.99, 1.02, 0.98], [1.0, 1.0, 1.0], [1.01, 0.97, 1.03]])
    g_vmap = np.asarray(jax.jit(jax.vmap(jax.grad(f)))(batch))
    g_loop = np.array([np.asarray(grad(b)) for b in batch])
    np.testing.assert_allclose(g_vmap, g_loop, rtol=1e-8)
    np.testing.assert_allclose(g_vmap[1], g_rev, rtol=1e-8)


# ----------------------------------------------------------------------------------- repeated eigenvalues
@pytest.fixture(scope="module")
def iso():
    """Isotropic bearings, no damping: at zero speed forward and backward whirl coincide exactly."""
    return compressor(6, kxx=1e6, kyy=1e6)


def _pair(w, target):
    """Indices of the two eigenvalues nearest ``target`` in the upper half plane."""
    d = np.abs(np.asarray(w) - target) + np.where(np.imag(np.asarray(w)) < 0, np.inf, 0.0)
    return np.argsort(d)[:2]


def test_tracked_frequency_gradient_at_a_repeated_eigenvalue_is_finite(iso):
    def eig_fn(d, k, speed):
        return eigenvalues_at(iso.with_shaft(outer_diameter=d).with_bearing(0, kxx=k), speed)

    eigs = jax.jit(eig_fn)
    d0, k0 = jnp.asarray(iso.shaft.outer_diameter), jnp.asarray(1e6)
    w = np.asarray(eigs(d0, k0, 0.0))
    target = complex(0.0, np.sort(np.imag(w[np.imag(w) > 1.0]))[0])
    i, j = _pair(w, target)
    assert abs(w[i] - w[j]) < 1e-9 * abs(w[i])                   # a repeated pair (forward = backward)

    def freq(d, speed):                                          # the tracked (nearest-eigenvalue) frequency
        wd = eig_fn(d, k0, speed)
        return jnp.imag(wd[_pick(jax.lax.stop_gradient(wd), target)])

    # forward mode w.r.t. the diameters, one bearing stiffness and the speed at once
    jd, jk, js = (np.asarray(a) for a in jax.jit(jax.jacfwd(lambda d, k, s: jnp.imag(eig_fn(d, k, s)),
                                                              argnums=(0, 1, 2)))(d0, k0, 0.0))
    assert np.all(np.isfinite(jd)) and np.all(np.isfinite(jk)) and np.all(np.isfinite(js))

    # a diameter keeps the rotor isotropic and the pair repeated: the derivative exists and the rule gets it
    g_rev, g_rev_s = (np.asarray(a) for a in jax.jit(jax.grad(freq, argnums=(0, 1)))(d0, 0.0))
    assert np.all(np.isfinite(g_rev)) and np.isfinite(g_rev_s)
    pick = lambda wd: float(np.imag(wd[_pair(wd, target)[0]]))
    fd = np.array([central(lambda d: pick(np.asarray(eigs(d, k0, 0.0))), d0, k) for k in range(6)])
    np.testing.assert_allclose(g_rev, fd, rtol=1e-5)
    np.testing.assert_allclose(jd[i], g_rev, rtol=1e-9)         # either member of the pair: the same
    np.testing.assert_allclose(jd[j], g_rev, rtol=1e-9)

    # the speed splits the pair (gyroscopic): each member's derivative is basis-dependent but finite, and the
    # derivative of the pair's sum is exact (zero: forward rises as fast as backward falls)
    h = 1e-3
    wp = np.asarray(eigs(d0, k0, h))
    split = np.ptp(np.imag(wp[_pair(wp, target)])) / (2 * h)       # |d omega / d Omega| of each member
    assert split > 1e-3
    assert abs(js[i] + js[j]) < 1e-8 * split

    # one bearing stiffness also splits the pair: the sum of the pair's derivatives matches central differences
    def pair_sum(k):
        wk = np.asarray(eigs(d0, k, 0.0))
        return float(np.sum(np.imag(wk[_pair(wk, target)])))

    fd_k = (pair_sum(k0 * (1 + 1e-4)) - pair_sum(k0 * (1 - 1e-4))) / (2e-4 * float(k0))
    assert float(jk[i] + jk[j]) == pytest.approx(fd_k, rel=1e-5)


def test_critical_speed_gradient_with_coincident_forward_and_backward_whirl():
    # no gyroscopic moments (shaft and disks): forward and backward whirl coincide at every speed, and the 1X
    # critical speed of the pair is the natural frequency
    r = compressor(6, kxx=1e6, kyy=1e6, gyroscopic=False)
    r = r.with_disks(Ip=jnp.zeros_like(r.disks.Ip))
    w = np.asarray(eigenvalues_at(r, 0.0))
    wn = float(np.sort(np.imag(w[np.imag(w) > 1.0]))[0])
    i, j = _pair(w, 1j * wn)
    assert abs(w[i] - w[j]) < 1e-9 * wn
    seed = rj.CriticalSpeed(harmonic=1.0, mode=0, whirl=rj.FORWARD, speed=wn, frequency=wn, log_dec=0.0,
                            damping_ratio=0.0)
    f = jax.jit(lambda d: critical_speed(r.with_shaft(outer_diameter=d), seed))
    d0 = jnp.asarray(r.shaft.outer_diameter)
    assert float(f(d0)) == pytest.approx(wn, rel=1e-10)
    g = np.asarray(jax.jit(jax.grad(f))(d0))
    assert np.all(np.isfinite(g))
    fd = np.array([central(f, d0, k) for k in range(6)])
    np.testing.assert_allclose(g, fd, rtol=1e-5)
