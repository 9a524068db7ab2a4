"""Transient engine: linear validation against closed-form/numpy references, integrator orders, energy,
run-up against scipy, modal reduction, gradients, failure handling and bad input.

Compile time dominates: the tests share a few rotor topologies and static configurations (output count,
substeps, probes), so most runs reuse a compiled scan.
"""
import importlib
import numpy as np
import jax
import jax.numpy as jnp
import pytest
import scipy.integrate
import scipy.linalg

import rotorjax as rj
from rotorjax import Forcing, InitialState, Newmark, RK4, SaveAt
from rotorjax.analysis.time.transient import Unbalance, run_up, transient, transient_basis
from rotorjax.forces import SqueezeFilmDamper

from helpers import STEEL, compressor

W = 300.0                       # rad/s
R6 = compressor(6, cxx=2000.0)  # 28 DOFs, damped orthotropic bearings
UNB_NODE = 2


def harmonic(rotor, speed, F, w):
    """Steady harmonic response (K - w^2 M + i w (C + speed G)) Q = F, solved with numpy."""
    s = rj.assemble(rotor, speed)
    M, C, G, K = (np.asarray(x) for x in (s.M, s.C, s.G, s.K))
    return np.linalg.solve(K - w**2 * M + 1j * w * (C + speed * G), F)


def ext_force(t):
    """External force: 50 N cos(150 t) along x at node 4 (module level: one compiled function)."""
    return jnp.zeros(R6.n_dof).at[R6.dof_index(4, "x")].set(50.0 * jnp.cos(150.0 * t))


# ------------------------------------------------------------------------------------------ linear model
def test_steady_state_equals_harmonic_unbalance_response():
    """From rest, 6 s (decay e^-18 of the slowest mode) at 300 rad/s with an unbalance and an external
    harmonic force: the last three revolutions equal the sum of the two numpy harmonic solutions to 1e-4."""
    me = 1e-4
    n = R6.n_dof
    Fu = np.zeros(n, complex)
    Fu[R6.dof_index(UNB_NODE, "x")], Fu[R6.dof_index(UNB_NODE, "y")] = me * W**2, -1j * me * W**2
    Fe = np.zeros(n, complex)
    Fe[R6.dof_index(4, "x")] = 50.0
    Qu, Qe = harmonic(R6, W, Fu, W), harmonic(R6, W, Fe, 150.0)
    res = transient(R6, np.linspace(0.0, 6.0, 2001), speed=W,
                    forcing=Forcing(unbalances=[Unbalance(UNB_NODE, me)], force=ext_force), solver=Newmark(substeps=60))
    assert res.ok and float(res.dt) == pytest.approx(5e-5)
    t = np.asarray(res.t)
    qh = np.real(Qu[None] * np.exp(1j * W * t[:, None]) + Qe[None] * np.exp(1j * 150.0 * t[:, None]))
    last = t > 6.0 - 3 * 2 * np.pi / W
    assert np.max(np.abs(np.asarray(res.q)[last] - qh[last])) < 1e-4 * np.max(np.abs(qh[last]))


def test_energy_conserved_and_static_load_with_average_acceleration():
    """Undamped rotor, gyroscopic at 300 rad/s: average-acceleration Newmark keeps E = v'Mv/2 + q'Kq/2 to
    round-off (1e-8 relative after 120 000 steps; the drift is accumulated rounding, linear in the step
    count). Damped rotor under gravity and a constant load settles on K^-1 (M r_g + f_c), and the bearing
    forces carry the total weight."""
    und = R6.with_bearing(0, cxx=0.0, cyy=0.0).with_bearing(1, cxx=0.0, cyy=0.0)
    T = np.asarray(rj.modal_basis(und, 6))
    q0 = 1e-4 * (T[:, 0] + T[:, 3])
    kw = dict(speed=W, saveat=SaveAt(velocity=True))
    res = transient(und, np.linspace(0.0, 0.6, 2001), forcing=Forcing(unbalances=[Unbalance(UNB_NODE, 0.0)]),
                    solver=Newmark(substeps=60), initial=InitialState(q=q0), **kw)
    s = rj.assemble(und, W)
    M, K = np.asarray(s.M), np.asarray(s.K)
    q, v = np.asarray(res.q), np.asarray(res.v)
    E = 0.5 * np.einsum("ti,ij,tj->t", v, M, v) + 0.5 * np.einsum("ti,ij,tj->t", q, K, q)
    assert np.max(np.abs(E - E[0])) < 1e-8 * E[0]
    # gravity (y down) and 200 N along x at node 3
    # gamma = 0.6, beta = (gamma + 1/2)^2 / 4: unconditionally stable with numerical damping of the lightly
    # damped high modes, which would otherwise still ring at 6 s
    res = transient(R6, np.linspace(0.0, 6.0, 2001), **kw,
                    forcing=Forcing(unbalances=[Unbalance(UNB_NODE, 0.0)], gravity=9.81, loads=[(3, "x", 200.0)]),
                    solver=Newmark(beta=0.3025, gamma=0.6, substeps=60))
    s = rj.assemble(R6, W)
    rg = np.zeros(R6.n_dof)
    rg[[R6.dof_index(k, "y") for k in range(R6.n_nodes)]] = -9.81
    f = np.asarray(s.M) @ rg
    f[R6.dof_index(3, "x")] += 200.0
    qs = np.linalg.solve(np.asarray(s.K), f)
    np.testing.assert_allclose(res.q_final, qs, rtol=1e-7, atol=1e-9 * np.abs(qs).max())
    ky = 8e5      # helpers.compressor: kyy of both bearings
    reaction = ky * (res.q_final[R6.dof_index(0, "y")] + res.q_final[R6.dof_index(6, "y")])
    assert float(reaction) == pytest.approx(-9.81 * float(R6.mass), rel=1e-7)


@pytest.fixture(scope="module")
def reduced():
    """Reduced model (6 modes + 4 bearing attachment shapes) and its exact state-space propagator."""
    r = compressor(6, cxx=50.0)
    T = np.asarray(rj.modal_basis(r, 6))
    s = rj.assemble(r, 200.0)
    M, C, G, K = (T.T @ np.asarray(x) @ T for x in (s.M, s.C, s.G, s.K))
    m = M.shape[0]
    A = np.block([[np.zeros((m, m)), np.eye(m)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C + 200.0 * G)]])
    q0 = 1e-3 * (T[:, 0] + T[:, 3])
    z0 = np.linalg.solve(M, T.T @ np.asarray(s.M) @ q0)
    ref = T @ (scipy.linalg.expm(A * 0.02) @ np.concatenate([z0, np.zeros(m)]))[:m]
    return r, T, q0, ref


@pytest.mark.parametrize("method, slope", [("rk4", 4.0), ("newmark", 2.0)])
def test_convergence_order(reduced, method, slope):
    """Error at t = 0.02 s against the matrix exponential of the reduced model (w_max h = 0.18 .. 0.05):
    fitted log-log slope 4 for RK4 (thesis 000 3.11.c), 2 for average-acceleration Newmark (+- 0.25)."""
    r, T, q0, ref = reduced
    hs, errs = [], []
    for k in (20, 40, 80):
        solver = RK4(substeps=k) if method == "rk4" else Newmark(substeps=k)
        res = transient(r, np.linspace(0.0, 0.02, 11), speed=200.0, basis=T, solver=solver, initial=InitialState(q=q0))
        hs.append(float(res.dt))
        errs.append(np.max(np.abs(np.asarray(res.q_final) - ref)) / np.max(np.abs(ref)))
    fit = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert abs(fit - slope) < 0.25, (hs, errs)
    assert errs[-1] < (1e-8 if method == "rk4" else 1e-4)


def test_run_up_matches_scipy_with_angular_acceleration():
    """Linear run-up 0 -> 400 rad/s in 0.5 s, unbalance at node 2, reduced model q = T z: RK4 equals scipy
    DOP853 (rtol 1e-11) on T'MT z'' + T'(C + W(t) G)T z' + T'KT z = T' m e (W^2 cos th + W' sin th,
    W^2 sin th - W' cos th) to 1e-6 of the peak; dropping the W' terms changes the answer by far more."""
    r = compressor(6, cxx=500.0)
    T = np.asarray(rj.modal_basis(r, 6))
    me, ph, a = 1e-4, 0.3, 800.0
    probes = [(UNB_NODE, "x"), (UNB_NODE, "y")]
    res = transient(r, np.linspace(0.0, 0.5, 501), speed=run_up(0.0, 400.0, 0.5),
                    basis=T, forcing=Forcing(unbalances=[Unbalance(UNB_NODE, me, ph)]), solver=RK4(substeps=20),
                    saveat=SaveAt(probes=probes))
    assert res.ok
    s = rj.assemble(r, 0.0)
    M, C, G, K = (T.T @ np.asarray(x) @ T for x in (s.M, s.C, s.G, s.K))
    n = M.shape[0]
    Mi = np.linalg.inv(M)
    ix, iy = r.dof_index(UNB_NODE, "x"), r.dof_index(UNB_NODE, "y")

    def rhs(t, y, acc=True):
        q, v = y[:n], y[n:]
        w, th = a * t, 0.5 * a * t**2 + ph
        wd = a if acc else 0.0
        f = T[ix] * me * (w**2 * np.cos(th) + wd * np.sin(th)) + T[iy] * me * (w**2 * np.sin(th) - wd * np.cos(th))
        return np.concatenate([v, Mi @ (f - (C + w * G) @ v - K @ q)])

    t = np.asarray(res.t)
    sol = lambda f, tol: scipy.integrate.solve_ivp(f, (0.0, 0.5), np.zeros(2 * n), method="DOP853", t_eval=t,  # noqa
                                                   rtol=tol, atol=1e-16).y[:n].T @ T[[ix, iy]].T
    ref = sol(rhs, 1e-11)
    peak = np.abs(ref).max()
    assert np.max(np.abs(np.asarray(res.q) - ref)) < 1e-6 * peak
    assert np.max(np.abs(sol(lambda t_, y: rhs(t_, y, False), 1e-8) - ref)) > 1e-3 * peak
    np.testing.assert_allclose(res.speed, 800.0 * t, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(res.angle, 400.0 * t**2, rtol=1e-12, atol=1e-12)


# ------------------------------------------------------------------------------------------ nonlinear
def sfd_rotor():
    """compressor(6) shaft and disks without linear bearings; two centred SFDs at the ends."""
    r = compressor(6)
    bare = rj.Rotor([rj.ShaftElement(L=0.25, outer_diameter=0.05, material=STEEL) for _ in range(6)],
                    disks=[rj.Disk.from_geometry(2, STEEL, 0.07, 0.28, 0.05),
                           rj.Disk.from_geometry(4, STEEL, 0.07, 0.35, 0.05)])
    assert bare.n_dof == r.n_dof
    sfds = [SqueezeFilmDamper(n, radius=0.04, length=0.02, clearance=2e-4, viscosity=0.01, centring_stiffness=1e6)
            for n in (0, 6)]
    return bare, sfds


SFD_ROTOR, SFDS = sfd_rotor()
SFD_T = np.linspace(0.0, 0.5, 501)
SFD_SAVE = SaveAt(probes=[(UNB_NODE, "x"), (UNB_NODE, "y")])
SFD_KW = dict(speed=W, solver=Newmark(substeps=20), saveat=SFD_SAVE)
SFD_BASIS = transient_basis(SFD_ROTOR, 12, elements=SFDS)


def test_modal_reduction_accuracy_with_nonlinear_sfds():
    """Reduced model (transient_basis: 12 modes + static shapes at the SFD nodes, 16 coordinates) against the
    full 28-DOF model, nonlinear SFD forces kept physical: orbits agree to 1e-3 of the orbit size (8e-5 seen;
    with 8 modes, 12 coordinates, the difference is 4e-3)."""
    unb = [Unbalance(UNB_NODE, 2e-3)]
    full = transient(SFD_ROTOR, SFD_T, elements=SFDS, **SFD_KW, forcing=Forcing(unbalances=unb))
    T = SFD_BASIS
    assert T.shape == (SFD_ROTOR.n_dof, 16)
    np.testing.assert_allclose(T.T @ np.asarray(rj.assemble(SFD_ROTOR).M) @ T, np.eye(16), atol=1e-10)
    red = transient(SFD_ROTOR, SFD_T, elements=SFDS, basis=T, **SFD_KW, forcing=Forcing(unbalances=unb))
    assert full.ok and red.ok
    qf, qr = np.asarray(full.q), np.asarray(red.q)
    assert 0.05 < np.max(np.asarray(full.displacements[:, 0]) / 2e-4) < 0.9          # nonlinear range of the film
    assert np.max(np.abs(qr - qf)) < 1e-3 * np.max(np.abs(qf))
    # film forces depend on velocity: compare after the start-up (the first 0.05 s carry high-frequency content
    # that the reduced basis does not hold)
    late = np.asarray(full.t) > 0.05
    Ff, Fr = np.asarray(full.forces)[late], np.asarray(red.forces)[late]
    assert np.max(np.abs(Fr - Ff)) < 1e-3 * np.abs(Ff).max()


def test_new_numbers_reuse_the_compiled_run():
    """Only numbers change (speed, unbalance amount and phase, SFD viscosity, start angle): the reduced SFD run
    of the test above is reused, nothing is compiled again, and the response does change."""
    tr = importlib.import_module("rotorjax.analysis.time.transient")   # the module (the package attribute is the function)
    first = transient(SFD_ROTOR, SFD_T, elements=SFDS, basis=SFD_BASIS,
                      **SFD_KW, forcing=Forcing(unbalances=[Unbalance(UNB_NODE, 2e-3)]))
    n_plant, n_run = tr._plant_jit._cache_size(), tr._impl_jit._cache_size()
    el = [e.replace(viscosity=0.02) for e in SFDS]
    kw = dict(SFD_KW, speed=350.0)
    again = transient(SFD_ROTOR, SFD_T, elements=el, basis=SFD_BASIS,
                      **kw, forcing=Forcing(unbalances=[Unbalance(UNB_NODE, 3e-3, 0.5)]),
                      initial=InitialState(angle=0.1))
    assert (tr._plant_jit._cache_size(), tr._impl_jit._cache_size()) == (n_plant, n_run)
    assert first.ok and again.ok
    assert np.max(np.abs(np.asarray(again.q) - np.asarray(first.q))) > 0.1 * np.max(np.abs(np.asarray(first.q)))


@pytest.mark.slow
def test_gradient_through_transient_matches_central_differences():
    """d(mean orbit radius^2 at the disk)/d(SFD viscosity) through 10 000 Newmark steps with Newton
    iterations (reduced model): reverse mode (checkpointed nested scan, implicit differentiation of each
    Newton solve) and forward mode equal central differences (1e-6). Slow: ~15 s of compilation."""
    unb = [Unbalance(UNB_NODE, 2e-3)]

    def loss(mu):
        el = [e.replace(viscosity=mu) for e in SFDS]
        q = transient(SFD_ROTOR, SFD_T, elements=el, basis=SFD_BASIS, **SFD_KW, forcing=Forcing(unbalances=unb)).q[250:]
        return jnp.mean(jnp.sum(q**2, axis=1))

    mu = 0.01
    g_rev = jax.grad(loss)(mu)
    g_fwd = jax.jacfwd(loss)(mu)
    h = 1e-5 * mu
    fd = (loss(mu + h) - loss(mu - h)) / (2 * h)
    assert abs(float(fd)) > 0
    assert float(g_rev) == pytest.approx(float(fd), rel=1e-6)
    assert float(g_fwd) == pytest.approx(float(g_rev), rel=1e-9)


@pytest.mark.slow
def test_vmap_over_speeds_equals_sequential_runs():
    """A speed sweep as one vmap (bifurcation-diagram style) equals the runs one after another (1e-12)."""
    T = SFD_BASIS
    unb = [Unbalance(UNB_NODE, 2e-3)]
    kw = dict(SFD_KW, elements=SFDS, forcing=Forcing(unbalances=unb), basis=T)
    kw.pop("speed")
    speeds = jnp.array([200.0, 300.0, 450.0])
    batched = jax.vmap(lambda w: transient(SFD_ROTOR, SFD_T, speed=w, **kw).q)(speeds)
    for i, w in enumerate(np.asarray(speeds)):
        np.testing.assert_allclose(batched[i], transient(SFD_ROTOR, SFD_T, speed=float(w), **kw).q, rtol=1e-12,
                                   atol=1e-12 * float(np.abs(batched[i]).max()))


def test_failure_is_recorded_and_the_state_frozen():
    """Newmark with a large unbalance: the pi-film force grows without bound at contact, so the exact step keeps
    the SFD journals inside their clearance (eccentricity above 0.95, status ok). Explicit RK4 on the same case
    steps the journal to its clearance: status 'clearance_exceeded' with time and element, no NaN, outputs frozen
    after the failure. An RK4 step 20x beyond the limit (check disabled) gives 'diverged' with finite outputs."""
    unb = [Unbalance(UNB_NODE, 0.2)]
    ok = transient(SFD_ROTOR, SFD_T, elements=SFDS, **SFD_KW, forcing=Forcing(unbalances=unb))
    ecc = np.max(np.hypot(*np.moveaxis(np.asarray(ok.displacements), -1, 0)), axis=0) / SFDS[0].clearance
    assert ok.status_name == "ok" and 0.95 < np.max(ecc) < 1.0
    res = transient(SFD_ROTOR, SFD_T, speed=W, elements=SFDS, forcing=Forcing(unbalances=unb), solver=RK4(substeps=20),
                    saveat=SFD_SAVE)
    assert res.status_name == "clearance_exceeded"
    assert int(res.fail_element) in (0, 1) and 0.0 < float(res.fail_time) < 0.5
    q = np.asarray(res.q)
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(np.asarray(res.forces)))
    after = np.asarray(res.t) >= float(res.fail_time)
    assert after.sum() > 1 and np.all(q[after] == q[after][0])
    d = np.asarray(res.displacements)[:, int(res.fail_element)]
    assert np.max(np.hypot(d[:, 0], d[:, 1])) < 2e-4            # the stored (frozen) state is inside the film
    assert res.valid.sum() == (~after).sum()
    r = compressor(6, cxx=50.0)
    T = np.asarray(rj.modal_basis(r, 6))
    bad = transient(r, np.linspace(0.0, 4.0, 11), speed=200.0, basis=T, check_dt=False, solver=RK4(substeps=10),
                    initial=InitialState(q=1e-3 * T[:, 0]))
    assert bad.status_name == "diverged" and np.all(np.isfinite(np.asarray(bad.q)))
    # the shared result codes (rotorjax._results) and throw=True
    from rotorjax._results import RESULTS, ResultError
    assert int(ok.result) == RESULTS.successful and ok.successful
    assert int(res.result) == RESULTS.clearance_exceeded and int(bad.result) == RESULTS.diverged
    with pytest.raises(ResultError, match=r"transient: a nonlinear element reached its clearance .*clearance_exceeded"
                                          r".*; t = .* s, element [01]"):
        transient(SFD_ROTOR, SFD_T, speed=W, elements=SFDS, throw=True, forcing=Forcing(unbalances=unb),
                  solver=RK4(substeps=20), saveat=SFD_SAVE)


# ------------------------------------------------------------------------------------------ bad input
def test_bad_input_is_refused_with_clear_errors():
    t = np.linspace(0.0, 0.01, 11)
    with pytest.raises(ValueError, match=r"transient\.dt: dt = 0\.0001 s exceeds the rk4 stability limit "
                                         r"dt \* w_max <= 2\.8 \(highest natural frequency w_max = 51948 rad/s"):
        transient(R6, t, speed=W, solver=RK4(dt=1e-4))
    transient(R6, t, speed=W, solver=RK4(dt=5e-5))          # 5e-5 * 51948 = 2.6 < 2.8: accepted
    with pytest.raises(ValueError, match=r"transient\.t: times must be strictly increasing; t\[3\]"):
        transient(R6, np.array([0.0, 1e-3, 2e-3, 2e-3]), speed=W)
    with pytest.raises(ValueError, match=r"transient\.t: times must be equally spaced"):
        transient(R6, np.array([0.0, 1e-3, 3e-3]), speed=W)
    with pytest.raises(ValueError, match=r"Newmark\.gamma"):
        transient(R6, t, speed=W, solver=Newmark(gamma=0.4))
    with pytest.raises(ValueError, match=r"transient\.solver: expected a Newmark or RK4, got str"):
        transient(R6, t, speed=W, solver="euler")
    with pytest.raises(ValueError, match=r"elements\[0\] \(SqueezeFilmDamper\)\.node: dof_index: node 9"):
        transient(R6, t, elements=[SqueezeFilmDamper(9, radius=0.04, length=0.02, clearance=2e-4, viscosity=0.01)])
    with pytest.raises(ValueError, match=r"transient\.q0: expected shape \(28,\)"):
        transient(R6, t, initial=InitialState(q=np.zeros(3)))
    with pytest.raises(ValueError, match=r"dof_index: DOF 'x' of node 0 is fixed"):
        fixed = rj.Rotor([rj.ShaftElement(L=0.25, outer_diameter=0.05, material=STEEL)] * 2, fixed=[(0, "x")])
        transient(fixed, t, saveat=SaveAt(probes=[(0, "x")]))


# ------------------------------------------------------------------------------------------ signal, plots
def _synthetic_result(w=100.0, n=4001, T=2.0):
    """A TransientResult built by hand: node 0 whirls forward (radius 30 um at w) plus 10 um backward at 2.5 w."""
    from rotorjax.analysis.time.transient import TransientResult
    t = np.linspace(0.0, T, n)
    x = 30e-6 * np.cos(w * t) + 10e-6 * np.cos(2.5 * w * t)
    y = 30e-6 * np.sin(w * t) - 10e-6 * np.sin(2.5 * w * t)
    vx = -30e-6 * w * np.sin(w * t) - 25e-6 * w * np.sin(2.5 * w * t)
    vy = 30e-6 * w * np.cos(w * t) - 25e-6 * w * np.cos(2.5 * w * t)
    z = np.zeros((n, 1, 2))
    return TransientResult(t=t, q=np.stack([x, y], 1), v=np.stack([vx, vy], 1), forces=z, displacements=z,
                           speed=np.full(n, w), angle=w * t, status=0, fail_time=np.nan, fail_element=-1,
                           q_final=None, v_final=None, dt=t[1] - t[0], probes=((0, "x"), (0, "y")),
                           dof_labels=((0, "x"), (0, "y")))


def test_spectrum_poincare_and_waterfall_on_known_signals():
    """Amplitude spectra recover sinusoid amplitudes (flat-top window, 1e-3) and frequencies (interpolated
    peak, within 2 % of a bin); the full spectrum puts the forward circle at +w and the backward one at -2.5w; Poincare
    samples of a w-periodic component are constant; a run-up waterfall follows the 1X line."""
    from rotorjax import signal as S
    res = _synthetic_result()
    x, y = S.orbit(res, 0)
    w, a = S.spectrum(x, t=res.t, kind="flattop")
    for f0, amp in ((100.0, 30e-6), (250.0, 10e-6)):
        assert a[np.argmin(np.abs(w - f0))] == pytest.approx(amp, rel=1e-3)
    assert abs(S.dominant_frequency(x, t=res.t) - 100.0) < 0.02 * (w[1] - w[0])
    wf, af = S.full_spectrum(x, y, t=res.t, kind="flattop")
    assert wf[np.argmax(af)] == pytest.approx(100.0, abs=wf[1] - wf[0])
    back = wf < 0
    assert wf[back][np.argmax(af[back])] == pytest.approx(-250.0, abs=wf[1] - wf[0])
    assert np.max(af[back]) == pytest.approx(10e-6, rel=1e-3)
    tk, qk, vk = S.poincare(res)
    assert tk.size == int(200 / (2 * np.pi)) + 1
    # once per revolution of w: the 1X circle sits at (30 um, 0); the 2.5X part alternates +-10 um in x
    np.testing.assert_allclose(np.abs(qk[:, 0] - 30e-6), 10e-6, atol=1e-9)
    # run-up waterfall: the line follows the speed
    t = np.linspace(0.0, 4.0, 40001)
    sp = 50.0 + 100.0 * t
    sig = 1e-5 * np.cos(50.0 * t + 50.0 * t**2)
    speeds, ww, A = S.waterfall(t, sig, sp, n_window=4000, hop=2000)
    peaks = ww[np.argmax(A, axis=1)]
    assert np.max(np.abs(peaks - speeds)) <= 2 * (ww[1] - ww[0])
    with pytest.raises(ValueError, match="window: unknown kind"):
        S.spectrum(x, t=res.t, kind="parzen2")


def test_transient_plots_draw_the_data():
    """Each plot returns its Axes and draws the arrays it was given (checked through the artists' gids)."""
    import matplotlib
    matplotlib.use("Agg")
    from rotorjax import signal as S
    from rotorjax.plot import (plot_bifurcation, plot_poincare, plot_spectrum, plot_time, plot_transient_orbit,
                               plot_waterfall)
    res = _synthetic_result()
    ax = plot_transient_orbit(res, 0, clearance=5e-5)
    (ln,) = [a for a in ax.lines if a.get_gid() == "orbit"]
    np.testing.assert_allclose(ln.get_xdata(), 1e6 * np.asarray(res.q[:, 0]))
    assert any(a.get_gid() == "clearance" for a in ax.lines)
    w, a = S.spectrum(res.q[:, 0], t=res.t)
    ax = plot_spectrum(w, a, speed=100.0, orders=(1, 2), unit="rad/s")
    assert {"harmonic1", "harmonic2"} <= {ln.get_gid() for ln in ax.lines}
    assert [ln for ln in ax.lines if ln.get_gid() == "harmonic1"][0].get_xdata()[0] == pytest.approx(100.0)
    ax = plot_time(res)
    assert sum(ln.get_gid() == "time" for ln in ax.lines) == 2
    sp = np.linspace(10, 20, 5)
    ax = plot_waterfall(sp, w, np.tile(a, (5, 1)), unit="rad/s", speed_unit="rad/s", orders=(1,))
    assert any(c.get_gid() == "waterfall" for c in ax.collections)
    tk, qk, _ = S.poincare(res)
    ax = plot_poincare(qk)
    assert len([ln for ln in ax.lines if ln.get_gid() == "poincare"][0].get_xdata()) == tk.size
    samples = np.random.default_rng(0).normal(size=(5, 7, 2)) * 1e-5
    ax = plot_bifurcation(sp, samples, unit="rad/s", status=np.array([0, 0, 1, 0, 0]))
    assert len([ln for ln in ax.lines if ln.get_gid() == "bifurcation"][0].get_xdata()) == 4 * 7
    import matplotlib.pyplot as plt
    plt.close("all")


def test_reverse_mode_memory_is_bounded_by_checkpointing():
    """Compiled temporary memory of jax.grad through a Newmark run with nonlinear SFDs (XLA's own
    memory_analysis): with the nested checkpointed scan it hardly grows with the number of substeps (4x the
    steps: below 1.5x the bytes; measured 161 kB -> 215 kB for 1000 -> 4000 steps); without checkpointing the
    same 4000-step run needs over 20x more (measured 13 MB), so the check can fail."""
    def temp_bytes(n_out, k, checkpoint=True):
        t = np.linspace(0.0, 1e-4 * (n_out - 1), n_out)

        def loss(mu):
            el = [e.replace(viscosity=mu) for e in SFDS]
            r = transient(SFD_ROTOR, t, elements=el, basis=SFD_BASIS,
                          speed=W, forcing=Forcing(unbalances=[Unbalance(UNB_NODE, 2e-3)]), solver=Newmark(substeps=k),
                          saveat=SaveAt(probes=[(UNB_NODE, "x")], checkpoint=checkpoint))
            return jnp.sum(r.q**2)
        return jax.jit(jax.grad(loss)).lower(0.01).compile().memory_analysis().temp_size_in_bytes

    base, more_steps = temp_bytes(101, 10), temp_bytes(101, 40)
    assert more_steps < 1.5 * base
    assert temp_bytes(101, 40, checkpoint=False) > 20 * more_steps
