"""Modal analysis and Campbell sweeps: published whirl speeds, transformations, tracking, gradients."""
import numpy as np
import jax
import jax.numpy as jnp
import pytest

import rotorjax as rj

from helpers import STEEL, compressor, rel

OZ = rj.Material(E=2.068e11, rho=7833, G=7.9538e10)


def ozguven_ozkan(n_el=8):
    """Thesis 000 Appendix B case 1 (Ozguven & Ozkan 1984): 1.27 m x 10.16 cm shaft on end bearings."""
    els = [rj.ShaftElement(L=1.27 / n_el, outer_diameter=0.1016, material=OZ, eta_v=0.0002) for _ in range(n_el)]
    brg = [rj.Bearing(0, kxx=1.7513e7, cxx=1.7513e3), rj.Bearing(n_el, kxx=1.7513e7, cxx=1.7513e3)]
    return rj.Rotor(els, bearings=brg)


def test_ozguven_ozkan_whirl_speeds_table_5_1():
    """Thesis 000 Table 5.1, Ref. [24] column, at 4000 rpm: 520.1, 521.8, 1096.0, 1095.3, 2222.7 rad/s."""
    res = rj.modal(ozguven_ozkan(8), rj.rpm_to_rads(4000.0), n_modes=5)
    wd = np.asarray(res.wd)
    ref = np.array([520.1, 521.8, 1096.0, 1095.3, 2222.7])
    # compare each forward/backward pair as a pair (the table's F/B labels within a pair differ by <0.2%)
    np.testing.assert_allclose(np.sort(wd[:2]), np.sort(ref[:2]), rtol=0.01)
    np.testing.assert_allclose(np.sort(wd[2:4]), np.sort(ref[2:4]), rtol=0.01)
    assert wd[4] == pytest.approx(ref[4], rel=0.01)
    assert set(np.asarray(res.whirl[:2]).tolist()) == {1, -1}


def test_ozguven_ozkan_internal_damping_destabilises_above_first_critical():
    """Internal viscous damping: forward whirl loses damping above the first critical (about 4970 rpm,
    thesis 000 section 5.2.4: 'whirl speed ... 4973.3 rpm')."""
    r = ozguven_ozkan(8)
    th = rj.stability_threshold(r, rj.rpm_to_rads(np.linspace(1000.0, 12000.0, 23)), n_modes=4)
    assert th.status == "threshold" and th.whirl == rj.FORWARD
    m = rj.modal(r, th.speed, n_modes=4)
    j = int(np.argmin(np.abs(np.real(np.asarray(m.eigenvalues)))))
    assert abs(float(np.real(m.eigenvalues[j]))) < 1e-6 * float(m.wn[j])       # root-found, not gridded
    assert rj.rads_to_rpm(th.speed) > 4970.0


def test_campbell_vmap_equals_python_loop_and_jit_and_no_recompile():
    r = compressor(6, cxx=30.0)
    speeds = np.linspace(0.0, 900.0, 7)
    res = rj.campbell(r, speeds, n_modes=6)
    for i, s in enumerate(speeds):
        m = rj.modal(r, s, n_modes=6)
        # tracked columns are a permutation of the per-speed sorted modes
        np.testing.assert_allclose(np.sort(np.asarray(res.wd[i])), np.sort(np.asarray(m.wd)), rtol=1e-10)
    # modal under an outer jit/vmap equals the eager call
    f = jax.jit(jax.vmap(lambda s: rj.modal(r, s, n_modes=6).wn))
    np.testing.assert_allclose(f(jnp.asarray(speeds)), np.stack([rj.modal(r, s, 6).wn for s in speeds]), rtol=1e-10)
    # second call with new numbers (same topology) does not recompile
    from rotorjax.analysis.linear._sweep import campbell_jit
    n0 = campbell_jit._cache_size()
    rj.campbell(r.with_shaft(outer_diameter=r.shaft.outer_diameter * 1.01), speeds + 1.0, n_modes=6)
    assert campbell_jit._cache_size() == n0


def test_tracking_follows_crossing_modes_not_sorted_order():
    """Backward mode of one pair falls through the forward mode of a lower pair: MAC tracking keeps
    each curve continuous while sorting would swap them."""
    r = compressor(6, kyy=1e6)        # isotropic: forward and backward modes are MAC-orthogonal
    speeds = np.linspace(0.0, 3000.0, 151)
    res = rj.campbell(r, speeds, n_modes=6)
    wd = np.asarray(res.wd)
    # each tracked curve is smooth: no jumps larger than the local slope allows
    jumps = np.abs(np.diff(wd, axis=0))
    assert jumps.max() < 0.02 * wd.max()
    # whirl is constant along each tracked curve (above zero speed)
    w = np.asarray(res.whirl)[1:]
    assert np.all(w == w[0][None, :])
    # at least one pair of curves crosses (sorted order changes), so the test exercises tracking
    order = np.argsort(wd, axis=1)
    assert np.any(order[-1] != order[1])
    # the first step leaves zero speed, where each pair is degenerate (MAC 1/2 is expected there)
    assert float(np.min(res.mac_min[2:])) > 0.9


def test_free_free_rigid_body_modes_are_zero_not_nan():
    r = rj.Rotor([rj.ShaftElement(L=0.125, outer_diameter=0.05, material=STEEL, shear=False, rotary_inertia=False)
                  for _ in range(12)])
    m = rj.modal(r, 0.0, n_modes=8)
    for f in (m.wd, m.wn, m.damping_ratio, m.log_dec):
        assert np.all(np.isfinite(np.asarray(f)))
    assert np.allclose(np.asarray(m.wn[:4]), 0.0)
    # first flexible mode: free-free Euler-Bernoulli beam, (4.7300 / L)^2 sqrt(EI / rho A)
    L, d = 1.5, 0.05
    w1 = (4.730040745 / L) ** 2 * np.sqrt(211e9 * np.pi * d**4 / 64 / (7810 * np.pi * d**2 / 4))
    assert float(m.wn[4]) == pytest.approx(w1, rel=1e-4)


def test_gradients_of_natural_frequency_match_central_differences():
    r = compressor(6, cxx=50.0)
    speed = 400.0

    def f_d(d):
        return rj.modal(r.with_shaft(outer_diameter=d), speed, n_modes=4).wd[1]

    def f_k(k):
        return rj.modal(r.with_bearing(0, kxx=k), speed, n_modes=4).wd[1]

    d0 = r.shaft.outer_diameter
    g = jax.grad(f_d)(d0)
    # step 1e-4 relative: eigenvalue round-off (~1e-13 of ||A||) swamps smaller steps
    for i in (0, 2, 5):
        h = 1e-4 * float(d0[i])
        fd = (f_d(d0.at[i].add(h)) - f_d(d0.at[i].add(-h))) / (2 * h)
        assert float(g[i]) == pytest.approx(float(fd), rel=1e-5)
    k0 = jnp.asarray(1e6)
    gk = jax.grad(f_k)(k0)
    h = 1e-4 * float(k0)
    fd = (f_k(k0 + h) - f_k(k0 - h)) / (2 * h)
    assert float(gk) == pytest.approx(float(fd), rel=1e-5)
    # forward mode agrees with reverse mode
    assert float(jax.jacfwd(f_k)(k0)) == pytest.approx(float(gk), rel=1e-10)


def test_critical_speeds_match_synchronous_eigenproblem():
    """Campbell crossings with the 1X line (Newton-refined) equal the roots of
    det(K - Omega^2 (M - iG)) = 0 for an undamped rotor with symmetric stiffness."""
    r = compressor(6)
    res = rj.campbell(r, np.linspace(0.0, 1000.0, 41), n_modes=10, harmonics=(1,))
    cs = np.array([c.speed for c in res.critical])
    sync, whirl = rj.synchronous_critical_speeds(r, n_modes=10)
    sync = np.asarray(sync)
    expect = sync[sync <= 1000.0]
    assert len(cs) == len(expect)
    np.testing.assert_allclose(np.sort(cs), expect, rtol=1e-8)
    # 2X crossings are at the same frequencies / 2 ... found by the same machinery
    crit2 = rj.critical_speeds(r, res, harmonics=(2,))
    assert len(crit2) >= 3
    for c in crit2:
        assert c.frequency == pytest.approx(2.0 * c.speed, rel=1e-8)


def test_critical_speed_map_limits():
    """Soft bearings: rigid-body bounce sqrt(2k/m_total); stiff bearings: pinned-pinned limit."""
    r = compressor(12)
    ks = np.logspace(1, 11, 11)
    ucs = rj.critical_speed_map(r, ks, n_modes=4)
    sp = np.asarray(ucs.speeds)
    assert np.all(np.diff(sp[:, 0]) > 0)                       # critical speeds rise with stiffness
    # rigid rotor on two soft springs: Rayleigh-Ritz on the 4 rigid-body shapes, synchronous problem
    s = rj.assemble(r.with_bearing(0, kxx=ks[0], kyy=ks[0]).with_bearing(1, kxx=ks[0], kyy=ks[0]))
    z = np.asarray(r.nodes_pos)
    R = np.zeros((r.n_dof, 4))
    R[0::4, 0] = 1.0
    R[1::4, 1] = 1.0
    R[0::4, 2], R[3::4, 2] = z, 1.0          # x = z beta
    R[1::4, 3], R[2::4, 3] = -z, 1.0         # y = -z alpha
    Kr = R.T @ np.asarray(s.K) @ R
    Br = R.T @ (np.asarray(s.M) - 1j * np.asarray(s.G)) @ R
    mu = np.linalg.eigvals(np.linalg.solve(Kr, Br)).real
    rigid = np.sort(1 / np.sqrt(mu[mu > 0]))
    assert sp[0, 0] == pytest.approx(rigid[0], rel=1e-5)
    pinned = rj.Rotor([rj.ShaftElement(L=1.5 / 12, outer_diameter=0.05, material=STEEL) for _ in range(12)],
                      disks=[rj.Disk.from_geometry(4, STEEL, 0.07, 0.28, 0.05),
                             rj.Disk.from_geometry(8, STEEL, 0.07, 0.35, 0.05)],
                      fixed=[(0, "x"), (0, "y"), (12, "x"), (12, "y")])
    s_pin = np.asarray(rj.synchronous_critical_speeds(pinned, 2)[0])
    assert sp[-1, 0] == pytest.approx(s_pin[0], rel=1e-3)


def test_reduced_campbell_accuracy_on_50_elements():
    r = compressor(50, cxx=100.0, kxy=1e5, kyx=-1e5)
    speeds = np.linspace(0.0, 1000.0, 11)
    full = rj.campbell(r, speeds, n_modes=12)
    T = rj.modal_basis(r, 30)
    red = rj.campbell(r, speeds, n_modes=12, basis=T)
    # the lowest 12 frequencies at every speed
    assert rel(np.sort(red.wd, axis=1), np.sort(full.wd, axis=1)) < 1e-3
    assert rel(np.sort(red.wn, axis=1), np.sort(full.wn, axis=1)) < 1e-3


def test_tabulated_bearings_enter_campbell():
    sp_tab = rj.rpm_to_rads(np.array([0.0, 5000.0, 10000.0]))
    els = [rj.ShaftElement(L=0.25, outer_diameter=0.05, material=STEEL) for _ in range(6)]
    disks = [rj.Disk.from_geometry(2, STEEL, 0.07, 0.28)]
    brg = [rj.Bearing(n, kxx=[1e6, 2e6, 4e6], cxx=[10.0, 10.0, 10.0], speeds=sp_tab) for n in (0, 6)]
    r = rj.Rotor(els, disks=disks, bearings=brg)
    speeds = rj.rpm_to_rads(np.array([0.0, 2500.0, 7500.0]))
    res = rj.campbell(r, speeds, n_modes=4)
    for s, k in zip(speeds, [1e6, 1.5e6, 3e6]):
        rk = rj.Rotor(els, disks=disks, bearings=[rj.Bearing(n, kxx=k, cxx=10.0) for n in (0, 6)])
        m = rj.modal(rk, s, n_modes=4)
        i = int(np.argmin(np.abs(speeds - s)))
        np.testing.assert_allclose(np.sort(np.asarray(res.wd[i])), np.sort(np.asarray(m.wd)), rtol=1e-10)


def test_cross_coupled_stability_threshold_root_found():
    """Destabilising cross-coupled stiffness (kxy = -kyx = q) with bearing damping: the threshold found on
    a coarse grid is refined to a root of Re(lambda), and moves up when the damping increases."""
    def thr(c):
        r = compressor(6, cxx=c, kxy=2e4, kyx=-2e4)
        return r, rj.stability_threshold(r, np.linspace(0.0, 3000.0, 31), n_modes=6)

    r, t = thr(100.0)
    assert t.status == "threshold" and t.whirl == rj.FORWARD
    m = rj.modal(r, t.speed, n_modes=6)
    assert np.min(np.abs(np.real(np.asarray(m.eigenvalues)))) < 1e-7 * float(np.max(m.wn))
    assert rj.modal(r, t.speed * 0.99, n_modes=6).stable
    assert not rj.modal(r, t.speed * 1.01, n_modes=6).stable
    _, t2 = thr(200.0)
    assert t2.speed > 2 * t.speed


def test_modal_basis_spanning_the_whole_space_is_exact():
    """n_basis = n_dof: the attachment shapes are round-off and are dropped (no NaN); the reduced
    model is then a change of coordinates and reproduces the full frequencies."""
    r = compressor(6, cxx=20.0)
    T = rj.modal_basis(r, r.n_dof)
    assert T.shape == (r.n_dof, r.n_dof) and np.all(np.isfinite(np.asarray(T)))
    np.testing.assert_allclose(np.asarray(T.T @ rj.assemble(r).M @ T), np.eye(r.n_dof), atol=1e-12)
    a = rj.modal(r, 500.0, n_modes=8)
    b = rj.modal(r, 500.0, n_modes=8, basis=T)
    assert rel(b.wd, a.wd) < 1e-10


@pytest.mark.parametrize("what", ["L", "E", "rho", "disk_Id", "disk_m", "bearing_cyy", "speed_ratio"])
def test_gradient_through_every_kind_of_parameter(what):
    """jax.grad of a damped frequency w.r.t. lengths, material, disk and bearing numbers vs central differences."""
    r = compressor(6, cxx=80.0)
    speed = 600.0

    def set_(x):
        if what in ("L", "E", "rho"):
            return r.with_shaft(**{what: getattr(r.shaft, what).at[2].set(x)})
        if what == "disk_Id":
            return r.with_disks(Id=r.disks.Id.at[1].set(x))
        if what == "disk_m":
            return r.with_disks(m=r.disks.m.at[0].set(x))
        if what == "bearing_cyy":
            return r.with_bearing(1, cyy=x)
        return r.with_speed_ratios(jnp.stack([x]))

    x0 = {"L": r.shaft.L[2], "E": r.shaft.E[2], "rho": r.shaft.rho[2], "disk_Id": r.disks.Id[1],
          "disk_m": r.disks.m[0], "bearing_cyy": jnp.asarray(80.0), "speed_ratio": jnp.asarray(1.0)}[what]
    # damping mainly moves the damping ratio (wd only to second order): differentiate that for the bearing
    qty = "damping_ratio" if what == "bearing_cyy" else "wd"
    f = lambda x: getattr(rj.modal(set_(x), speed, n_modes=6), qty)[3]
    h = 1e-4 * float(x0)
    fd = (f(x0 + h) - f(x0 - h)) / (2 * h)
    g = jax.grad(f)(x0)
    assert float(g) == pytest.approx(float(fd), rel=1e-5, abs=1e-12 * abs(float(f(x0)) / float(x0)))
    assert abs(float(fd)) > 0
