"""Regression tests for the reliability audit (issue 12): each test failed on the code before its fix."""
import numpy as np
import pytest
import jax
import jax.numpy as jnp

import rotorjax as rj
from rotorjax import RK4, Forcing, InitialState, Newmark
from rotorjax._results import RESULTS, ResultWarning
from helpers import compressor


# ------------------------------------------------------------------ item 1: degenerate eigenvalue derivatives
@pytest.fixture(scope="module")
def iso():
    return compressor(kxx=1e6, kyy=1e6)


def _wd(rotor, k):
    return rj.modal(rotor.with_bearing(0, kxx=k), 0.0, 6).wd


def test_degenerate_pair_gradients_within_one_sided_bounds(iso):
    k0, h = 1e6, 1e3
    w0, wp, wm = (np.asarray(_wd(iso, k)) for k in (k0, k0 + h, k0 - h))
    right, left = (wp - w0) / h, (w0 - wm) / h
    assert right[0] < 1e-9 < 1e-6 < right[1]           # the pair really splits: 0 and 7.45e-6 to the right
    for i in (0, 1):
        g = float(jax.grad(lambda k: _wd(iso, k)[i])(k0))
        lo, hi = min(right[0], right[1], left[0], left[1]), max(right[0], right[1], left[0], left[1])
        assert lo - 1e-9 <= g <= hi + 1e-9, (i, g, lo, hi)   # was -1.88e-6 and 9.34e-6
        # reverse mode: the documented cluster mean (derivative of the mean of the pair)
        np.testing.assert_allclose(g, 0.5 * (right[0] + right[1]), rtol=2e-3)
    # forward mode: the right-hand derivative of the sorted eigenvalues, member by member
    t = np.asarray(jax.jvp(lambda k: _wd(iso, k), (k0,), (1.0,))[1])
    np.testing.assert_allclose(t[[1, 3, 5]], right[[1, 3, 5]], rtol=2e-3)
    np.testing.assert_allclose(t[[0, 2, 4]], 0.0, atol=1e-10 * np.abs(t).max())
    # and under jit, unchanged
    tj = np.asarray(jax.jit(lambda k: jax.jvp(lambda q: _wd(iso, q), (k,), (1.0,))[1])(k0))
    np.testing.assert_allclose(tj, t, rtol=1e-9, atol=1e-12 * np.abs(t).max())


def test_degenerate_jvp_matrix_level():
    # diag(1, 1, 3) perturbed by a symmetric dA: the pair's one-sided derivatives are eig of the 2x2 block
    A = jnp.diag(jnp.array([1.0, 1.0, 3.0]))
    dA = jnp.array([[0.0, 2.0, 0.5], [2.0, 1.0, 0.0], [0.5, 0.0, 7.0]])
    w, dw = jax.jvp(lambda a: rj.linalg.eig(a)[0], (A,), (dA,))
    mu = np.sort(np.linalg.eigvalsh(np.asarray(dA[:2, :2])))
    order = np.argsort(np.abs(np.asarray(w)), kind="stable")
    np.testing.assert_allclose(np.real(np.asarray(dw)[order]), [mu[0], mu[1], 7.0], atol=1e-12)
    g = jax.grad(lambda a: jnp.real(rj.linalg.eig(a)[0][0]))(A)
    np.testing.assert_allclose(jnp.sum(g * dA), 0.5, atol=1e-12)      # mean of the pair: trace/2
    # vmap of the forward rule agrees with the loop
    As = jnp.stack([A, A + 0.1 * jnp.diag(jnp.array([0.0, 1.0, 0.0]))])
    dv = jax.vmap(lambda a: jax.jvp(lambda b: rj.linalg.eig(b)[0], (a,), (dA,))[1])(As)
    for i in range(2):
        np.testing.assert_allclose(dv[i], jax.jvp(lambda b: rj.linalg.eig(b)[0], (As[i],), (dA,))[1], atol=1e-12)


# ------------------------------------------------------------------ item 2: one grid check for every analysis
@pytest.mark.parametrize("bad, word", [([], "empty"), ([0.0, 100.0, 50.0], "increasing"),
                                       ([0.0, 100.0, 100.0], "increasing"), ([0.0, np.nan], "finite"),
                                       ([-5.0, 10.0], "non-negative")])
def test_grids_refused_with_named_error(bad, word):
    r = compressor(n_el=4)
    calls = {
        "campbell.speeds": lambda: rj.campbell(r, bad, 4),
        "stability_threshold.speeds": lambda: rj.stability_threshold(r, bad, 4),
        "unbalance_response.speeds": lambda: rj.unbalance_response(r, bad, [rj.Unbalance(2, 1e-4)]),
        "harmonic_response.frequencies": lambda: rj.harmonic_response(r, 0.0, bad, [(2, "x", 1.0)]),
        "frequency_response.frequencies": lambda: rj.frequency_response(r, 0.0, bad, (2, "x"), (2, "x")),
    }
    for name, call in calls.items():
        with pytest.raises(ValueError, match=name.replace(".", r"\.") + ".*" + word):
            call()


def test_stiffness_grid_refused():
    r = compressor(n_el=4)
    with pytest.raises(ValueError, match=r"critical_speed_map\.stiffness.*empty"):
        rj.critical_speed_map(r, [])
    with pytest.raises(ValueError, match=r"critical_speed_map\.stiffness.*increasing"):
        rj.critical_speed_map(r, [1e7, 1e6])


def test_reversed_threshold_grid_no_longer_misread():
    r = compressor(n_el=4, kxy=3e5, kyx=-3e5, cxx=100.0)
    sp = np.linspace(0.0, 2000.0, 21)
    ok = rj.stability_threshold(r, sp, 4)
    with pytest.raises(ValueError, match="strictly increasing"):
        rj.stability_threshold(r, sp[::-1], 4)
    assert ok.status in ("threshold", "stable", "unstable_at_start")


# ------------------------------------------------------------------ item 7: RK4 step check includes film damping
def _journal_case():
    from rotorjax.forces.journal import ShortJournalBearing
    steel = rj.Material(E=211e9, rho=7810, nu=0.3)
    els = [rj.ShaftElement(L=0.25, outer_diameter=0.05, material=steel) for _ in range(6)]
    disks = [rj.Disk.from_geometry(2, steel, 0.07, 0.28, 0.05), rj.Disk.from_geometry(4, steel, 0.07, 0.35, 0.05)]
    jb = [ShortJournalBearing(n, radius=0.025, length=0.02, clearance=1e-4, viscosity=0.02) for n in (0, 6)]
    return rj.Rotor(els, disks=disks), jb


def test_rk4_flags_step_outside_damped_stability_region():
    """Two short journal bearings, gravity, unbalance: dt * w_max = 2.44 passes the undamped check, but the
    film damping gives lambda = -4.6e5 1/s (dt |lambda| = 21.5): RK4 returned 'ok' with eccentricity 0.49
    instead of 0.65 (Newmark at dt = 1e-5 s: 0.6522; RK4 at dt = 2.2e-6 s: 0.6523). Now: inaccurate_step."""
    from rotorjax.analysis.time.rk4 import highest_frequency, linearised_eigenvalues, rk4_step_in_doubt
    r, jb = _journal_case()
    W = 300.0
    q0 = np.asarray(rj.static_equilibrium(r, jb, speed=W, gravity=9.81).q)
    dt = 2.44 / highest_frequency(r, jb, W, None, q0)
    lam = linearised_eigenvalues(r, jb, W, None, q0)
    doubt, worst, dt_ok = rk4_step_in_doubt(lam, dt)
    assert doubt and abs(worst) > 4e5 and 2e-6 < dt_ok < 7e-6
    assert not rk4_step_in_doubt(lam, 0.9 * dt_ok)[0]
    t = np.linspace(0.0, 2 * np.pi / W, 5)
    with pytest.warns(ResultWarning, match="inaccurate_step"):
        res = rj.transient(r, t, speed=W, elements=jb,
                           forcing=Forcing(unbalances=[rj.Unbalance(3, 1e-3)], gravity=9.81), solver=RK4(dt=dt),
                           initial=InitialState(q=q0))
    assert res.ok and not res.successful and res.status_name == "inaccurate_step"
    assert int(res.result) == RESULTS.inaccurate_step


# ------------------------------------------------------------------ item 11: transient inputs and NaN outputs
def test_transient_inputs_checked_and_no_nan_after_clearance_at_start():
    r, jb = _journal_case()
    t = np.linspace(0.0, 1e-3, 3)
    for kw, name in ((dict(speed=-10.0), "transient.speed"),
                     (dict(forcing=Forcing(gravity=np.nan)), "transient.gravity"),
                     (dict(initial=InitialState(q=np.full(r.n_dof, np.nan))), "transient.q0"),
                     (dict(forcing=Forcing(loads=[(3, "x", np.inf)])), "transient.loads")):
        with pytest.raises(ValueError, match=name.replace(".", r"\.")):
            rj.transient(r, t, elements=jb, **{"speed": 100.0, **kw})
    q0 = np.zeros(r.n_dof)
    q0[r.dof_index(0, "x")] = 2e-4                     # journal outside its 1e-4 m clearance at t = 0
    for solver in (Newmark(), RK4()):
        res = rj.transient(r, t, speed=100.0, elements=jb, initial=InitialState(q=q0), solver=solver, check_dt=False)
        assert res.status_name == "clearance_exceeded" and float(res.fail_time) == 0.0
        assert np.all(np.isfinite(np.asarray(res.forces))) and np.all(np.isfinite(np.asarray(res.q)))


# ------------------------------------------------------------------ item 5: free-free synchronous critical speeds
def test_free_free_synchronous_critical_speeds():
    """No bearings: K is singular. Before: Cholesky of the singular K gave 4e-6 rad/s or inf. Now the rigid-body
    null space is deflated; the values are the Campbell 1X crossings (measured on a 400-speed grid: brackets
    [397.0, 401.9] backward, [597.4, 602.3] forward, [861.3, 866.2], [905.3, 910.2]) and singular points of
    K - W^2 (M - iG)."""
    steel = rj.Material(E=211e9, rho=7810, nu=0.3)
    els = [rj.ShaftElement(L=0.25, outer_diameter=0.05, material=steel) for _ in range(6)]
    disks = [rj.Disk.from_geometry(2, steel, 0.07, 0.28, 0.05), rj.Disk.from_geometry(4, steel, 0.07, 0.35, 0.05)]
    ff = rj.Rotor(els, disks=disks)
    sp, wh = (np.asarray(a) for a in rj.synchronous_critical_speeds(ff, 4))
    for w, (lo, hi) in zip(sp, [(397.0, 401.9), (597.4, 602.3), (861.3, 866.2), (905.3, 910.2)]):
        assert lo < w < hi
    np.testing.assert_array_equal(wh[:2], [-1, 1])
    s = rj.assemble(ff, 0.0)
    K, B = np.asarray(s.K), np.asarray(s.M) - 1j * np.asarray(s.G)
    for w in sp:
        sv = np.linalg.svd(K - w ** 2 * B, compute_uv=False)
        assert sv[-1] < 1e-9 * sv[0]
