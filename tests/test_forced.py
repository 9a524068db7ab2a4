"""Forced response (unbalance, harmonic forces, FRFs): each test checks numbers from an independent source.

Two topologies are compiled and reused (compile time dominates):

* ``JEFF``: a massless Euler-Bernoulli shaft on pinned ends with a rigid disk at midspan and viscous
  damping at the disk (a NodalElement); its translation is the closed-form 1-DOF Jeffcott rotor
  ``m x'' + c x' + k x = f`` with ``k = 48 EI / L^3`` (midspan load on a pinned-pinned beam; the
  cubic shape functions are exact for it), the tilt decoupled at midspan.
* ``ROTOR``: a 6-element Timoshenko rotor with two disks and two speed-dependent (tabulated),
  anisotropic, cross-coupled and damped bearings.
"""
import math

import numpy as np
import jax
import jax.numpy as jnp
import pytest
from scipy.optimize import brentq

import rotorjax as rj
from rotorjax.analysis.linear.forced import frequency_response, harmonic_response, unbalance_response
from rotorjax.analysis.linear.unbalance import Unbalance, api684_required_margin, peaks, unbalance_load

from helpers import STEEL

# ------------------------------------------------------------------ Jeffcott rotor
L_J, D_J, M_J, C_J = 1.2, 0.03, 20.0, 150.0
K_J = 48.0 * 211e9 * (math.pi * D_J**4 / 64) / L_J**3
WN_J = math.sqrt(K_J / M_J)
MID = 1
DISK_DOFS = [(MID, d) for d in ("x", "y", "alpha", "beta")]


def jeffcott(c=C_J):
    els = [rj.ShaftElement(L=L_J / 2, outer_diameter=D_J, material=STEEL, inertia=False, shear=False)
           for _ in range(2)]
    return rj.Rotor(els, disks=[rj.Disk(MID, m=M_J, Id=0.1, Ip=0.2)],
                    nodal=[rj.NodalElement(MID, C=np.diag([c, c, 0.0, 0.0]))],
                    fixed=[(0, "x"), (0, "y"), (2, "x"), (2, "y")])


JEFF = jeffcott()
W_J = np.linspace(0.0, 3.0 * WN_J, 301)          # grid used by every Jeffcott sweep


def jeffcott_x(W, me, phase, w=None):
    """Closed form ``X = m e W^2 e^{i phase} / (k - m w^2 + i c w)`` (w = W for unbalance)."""
    w = W if w is None else w
    return me * W**2 * np.exp(1j * phase) / (K_J - M_J * w**2 + 1j * C_J * w)


# ------------------------------------------------------------------ general rotor
SP_TAB = np.array([0.0, 500.0, 1000.0])
N_EL, DISKS = 6, (2, 4)


def general(kxx=(1.0e6, 1.4e6, 2.0e6), kyy=(8e5, 1.0e6, 1.5e6), kxy=(1e5, 2e5, 3e5), kyx=(-1e5, -2e5, -3e5),
            cxx=(300.0, 250.0, 200.0), cyy=(400.0, 300.0, 250.0), cxy=(20.0, 20.0, 20.0), cyx=(10.0, 10.0, 10.0)):
    els = [rj.ShaftElement(L=0.25, outer_diameter=0.05, material=STEEL) for _ in range(N_EL)]
    disks = [rj.Disk.from_geometry(DISKS[0], STEEL, 0.07, 0.28, 0.05),
             rj.Disk.from_geometry(DISKS[1], STEEL, 0.07, 0.35, 0.05)]
    brg = [rj.Bearing(n, kxx=list(kxx), kyy=list(kyy), kxy=list(kxy), kyx=list(kyx), cxx=list(cxx),
                      cyy=list(cyy), cxy=list(cxy), cyx=list(cyx), speeds=SP_TAB) for n in (0, N_EL)]
    return rj.Rotor(els, disks=disks, bearings=brg)


ROTOR = general()
UNB = (Unbalance(node=DISKS[0], amount=2e-4, phase=0.4), Unbalance(node=DISKS[1], amount=1e-4, phase=-1.1))


def system_at(rotor, W):
    s = rj.assemble(rotor, W)
    return tuple(np.asarray(a) for a in (s.M, s.C, s.G, s.K))


def f_unbalance_time(rotor, unbalances, W, t):
    """Rotating unbalance forces from their definition F = m e W^2 (cos(W t + phi), sin(W t + phi))."""
    f = np.zeros(rotor.n_dof)
    for u in unbalances:
        a = float(u.amount) * W**2
        f[rotor.dof_index(u.node, "x")] += a * np.cos(W * t + float(u.phase))
        f[rotor.dof_index(u.node, "y")] += a * np.sin(W * t + float(u.phase))
    return f


# ====================================================================== tests
def test_jeffcott_closed_form_amplitude_and_phase():
    """Damped Jeffcott unbalance response: |X| = m e W^2 / sqrt((k - m W^2)^2 + (c W)^2) and its phase,
    full model (massless DOFs need no condensation in the direct solve) and Guyan-condensed, to 1e-8."""
    me, ph = 1e-4, 0.3
    ub = [Unbalance(node=MID, amount=me, phase=ph)]
    X = jeffcott_x(W_J, me, ph)
    T = rj.guyan(JEFF, DISK_DOFS)
    for basis in (None, T):
        res = unbalance_response(JEFF, W_J, ub, basis=basis)
        x, y = np.asarray(res.x[:, MID]), np.asarray(res.y[:, MID])
        amp = me * W_J**2 / np.sqrt((K_J - M_J * W_J**2) ** 2 + (C_J * W_J) ** 2)
        np.testing.assert_allclose(np.abs(x), amp, rtol=1e-8, atol=1e-8 * amp.max())
        k = W_J > 0
        phase = ph - np.arctan2(C_J * W_J, K_J - M_J * W_J**2)
        np.testing.assert_allclose(np.angle(x[k] * np.exp(-1j * phase[k])), 0.0, atol=1e-8)
        np.testing.assert_allclose(y, -1j * X, rtol=0, atol=1e-8 * np.abs(X).max())
        # circular forward orbit: major = minor = forward = |X|, backward 0
        np.testing.assert_allclose(np.asarray(res.major[:, MID]), amp, rtol=1e-8, atol=1e-8 * amp.max())
        np.testing.assert_allclose(np.asarray(res.backward[:, MID]), 0.0, atol=1e-8 * amp.max())
        assert not np.any(np.asarray(res.singular))
    # counter-rotating shaft (speed ratio -1): the force turns the other way, X = m e W^2 e^{-i phi} / (...)
    rc = JEFF.with_speed_ratios([-1.0])
    res = unbalance_response(rc, W_J, ub)
    Xc = jeffcott_x(W_J, me, -ph)
    np.testing.assert_allclose(np.asarray(res.x[:, MID]), Xc, rtol=0, atol=1e-8 * np.abs(Xc).max())
    np.testing.assert_allclose(np.asarray(res.y[:, MID]), 1j * Xc, rtol=0, atol=1e-8 * np.abs(Xc).max())
    assert np.all(np.asarray(res.whirl)[1:, MID] == -1)


def test_api684_peak_amplification_factor_and_margin():
    """Half-power AF of the Jeffcott peak vs the exact half-power speeds of the closed form (brentq);
    peak speed vs the exact maximum of |X(W)|; margin and API 684 SM_req by hand."""
    me = 1e-4
    res = unbalance_response(JEFF, W_J, [Unbalance(node=MID, amount=me, phase=0.3)])
    op = (0.2 * WN_J, 0.6 * WN_J)
    (p,) = peaks(res, MID, "major", operating=op)
    amp = lambda W: me * W**2 / math.sqrt((K_J - M_J * W**2) ** 2 + (C_J * W) ** 2)
    # exact peak of m e W^2 / |k - m W^2 + i c W|: d/dW = 0 at W^2 = k / (m - c^2 / (2 k))
    Wp = math.sqrt(K_J / (M_J - C_J**2 / (2 * K_J)))
    assert p.speed == pytest.approx(Wp, rel=1e-6)                     # grid step is 1 % of WN
    assert p.amplitude == pytest.approx(amp(Wp), rel=1e-6)
    half = amp(Wp) / math.sqrt(2)
    n1 = brentq(lambda W: amp(W) - half, 0.5 * Wp, Wp)
    n2 = brentq(lambda W: amp(W) - half, Wp, 2.0 * Wp)
    assert p.n1 == pytest.approx(n1, rel=1e-5) and p.n2 == pytest.approx(n2, rel=1e-5)
    af = Wp / (n2 - n1)
    assert p.af == pytest.approx(af, rel=1e-4)
    assert p.af == pytest.approx(1.0 / (2 * C_J / (2 * math.sqrt(K_J * M_J))), rel=0.01)    # ~ 1 / (2 zeta)
    assert p.margin == pytest.approx(100.0 * (Wp - op[1]) / op[1], rel=1e-5)
    # above the operating range API 617 2.6.2.10 requires min(26, 10 + 17 (1 - 1/(AF - 1.5))) (was the below-range rule)
    assert p.required == pytest.approx(min(26.0, 10.0 + 17.0 * (1.0 - 1.0 / (p.af - 1.5))), rel=1e-12)
    assert p.ok is True
    assert api684_required_margin(2.4) == 0.0 and api684_required_margin(11.5) == pytest.approx(15.3)
    # inside the operating range: negative margin, requirement not met
    (q,) = peaks(res, MID, "x", operating=(0.9 * WN_J, 1.2 * WN_J))
    assert q.margin < 0 and q.ok is False


def test_state_space_eq10_equals_second_order_solution():
    """Thesis 002 eq. 6-10 (real state-space sine/cosine amplitudes) vs the complex second-order solve."""
    W = 640.0
    res = unbalance_response(ROTOR, np.array([W]), UNB)
    M, C, G, K = system_at(ROTOR, W)
    n = M.shape[0]
    # eq. 2-3 with r = [q, q']: S r' + R r = f; S = diag(I, M) (the sign printed in eq. 3 makes row 1 read
    # -2 q' = 0; with S = diag(I, M) eq. 7-10 keep their form with S -> -S)
    S = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    R = np.block([[np.zeros((n, n)), -np.eye(n)], [K, C + W * G]])
    f_c, f_s = np.zeros(2 * n), np.zeros(2 * n)                # f(t) = f_s sin(W t) + f_c cos(W t)
    for u in UNB:
        a = float(u.amount) * W**2
        f_c[n + ROTOR.dof_index(u.node, "x")] += a * np.cos(float(u.phase))
        f_s[n + ROTOR.dof_index(u.node, "x")] -= a * np.sin(float(u.phase))
        f_c[n + ROTOR.dof_index(u.node, "y")] += a * np.sin(float(u.phase))
        f_s[n + ROTOR.dof_index(u.node, "y")] += a * np.cos(float(u.phase))
    A10 = np.block([[R, -W * S], [W * S, R]])                   # eq. 10 with S -> -S
    ab = np.linalg.solve(A10, np.concatenate([f_s, f_c]))
    a, b = ab[:n], ab[2 * n:3 * n]                             # q = a sin + b cos = Re((b - i a) e^{iWt})
    Q = np.asarray(res.response[0])
    np.testing.assert_allclose(Q, b - 1j * a, rtol=0, atol=1e-10 * np.abs(Q).max())
    # the velocity half of the state is q' = Re(i W Q e^{iWt}): sine part -Im(i W Q), cosine part Re(i W Q)
    V = 1j * W * Q
    np.testing.assert_allclose(ab[n:2 * n], -V.imag, rtol=0, atol=1e-10 * np.abs(V).max())
    np.testing.assert_allclose(ab[3 * n:], V.real, rtol=0, atol=1e-10 * np.abs(V).max())


def test_orbit_time_domain_residual_ellipse_and_bearing_forces():
    """At one speed, q(t) = Re(Q e^{iWt}) satisfies M q'' + (C + W G) q' + K q = f(t) with the rotating
    forces from their definition (relative residual ~1e-12); the ellipse, whirl direction and bearing
    forces agree with the sampled orbit and with Newton's law for the whole rotor."""
    W = 520.0
    res = unbalance_response(ROTOR, np.array([W]), UNB)
    M, C, G, K = system_at(ROTOR, W)
    Q = np.asarray(res.response[0])
    for t in np.linspace(0.0, 2 * np.pi / W, 7):
        e = np.exp(1j * W * t)
        q, qd, qdd = np.real(Q * e), np.real(1j * W * Q * e), np.real(-W**2 * Q * e)
        f = f_unbalance_time(ROTOR, UNB, W, t)
        r = M @ qdd + (C + W * G) @ qd + K @ q - f
        scale = np.abs(K @ q).max() + np.abs(f).max()
        assert np.abs(r).max() < 1e-9 * scale
    # ellipse vs the sampled orbit at every node
    th = np.linspace(0.0, 2 * np.pi, 20001)
    for node in range(ROTOR.n_nodes):
        X, Y = complex(res.x[0, node]), complex(res.y[0, node])
        xs, ys = np.real(X * np.exp(1j * th)), np.real(Y * np.exp(1j * th))
        rad = np.hypot(xs, ys)
        assert float(res.major[0, node]) == pytest.approx(rad.max(), rel=1e-7)
        assert float(res.minor[0, node]) == pytest.approx(rad.min(), rel=1e-6, abs=1e-7 * rad.max())
        k = np.argmax(rad)
        ang = np.arctan2(ys[k], xs[k])
        d = np.angle(np.exp(2j * (ang - float(res.inclination[0, node])))) / 2   # axis is a line: mod pi
        assert abs(d) < 1e-3
        turn = np.sign(np.mean(xs * np.gradient(ys) - ys * np.gradient(xs)))     # +1 counter-clockwise
        assert int(res.whirl[0, node]) == int(turn)
    # bearing force on the journal: -(K_b + i W C_b) d with the tabulated coefficients interpolated by hand
    fb = np.asarray(res.bearing_forces[0])
    interp = lambda v: np.interp(W, SP_TAB, v)
    Kb = np.array([[interp([1.0e6, 1.4e6, 2.0e6]), interp([1e5, 2e5, 3e5])],
                   [interp([-1e5, -2e5, -3e5]), interp([8e5, 1.0e6, 1.5e6])]])
    Cb = np.array([[interp([300.0, 250.0, 200.0]), 20.0], [10.0, interp([400.0, 300.0, 250.0])]])
    for j, node in enumerate((0, N_EL)):
        d = np.array([complex(res.x[0, node]), complex(res.y[0, node])])
        np.testing.assert_allclose(fb[j], -(Kb + 1j * W * Cb) @ d, rtol=1e-12)
    # Newton for the whole rotor (x and y): -W^2 sum(translational inertia) = unbalance + bearing forces
    for dof, col in (("x", 0), ("y", 1)):
        rig = np.zeros(ROTOR.n_dof)
        rig[[ROTOR.dof_index(k, dof) for k in range(ROTOR.n_nodes)]] = 1.0
        F = sum(float(u.amount) * W**2 * np.exp(1j * float(u.phase)) * (1 if dof == "x" else -1j) for u in UNB)
        lhs = -W**2 * rig @ M @ Q
        assert abs(lhs - (F + fb[:, col].sum())) < 1e-10 * abs(F)


def test_vmap_sweep_equals_loop_and_numpy_solve_with_tabulated_bearings():
    """One vectorised sweep equals single-speed calls and numpy.linalg.solve on rj.assemble at each speed
    (speed-dependent bearings evaluated at every speed)."""
    speeds = np.array([0.0, 123.0, 480.0, 777.0, 1200.0])
    res = unbalance_response(ROTOR, speeds, UNB)
    for i, W in enumerate(speeds):
        one = unbalance_response(ROTOR, np.array([W]), UNB)
        np.testing.assert_allclose(np.asarray(one.response[0]), np.asarray(res.response[i]), rtol=0,
                                   atol=1e-12 * max(np.abs(np.asarray(res.response[i])).max(), 1e-300))
        M, C, G, K = system_at(ROTOR, W)
        F = np.zeros(ROTOR.n_dof, complex)
        for u in UNB:
            c = float(u.amount) * W**2 * np.exp(1j * float(u.phase))
            F[ROTOR.dof_index(u.node, "x")] += c
            F[ROTOR.dof_index(u.node, "y")] += -1j * c
        Q = np.linalg.solve(K - W**2 * M + 1j * W * (C + W * G), F)
        np.testing.assert_allclose(np.asarray(res.response[i]), Q, rtol=0, atol=1e-10 * max(np.abs(Q).max(), 1e-300))
    # batched (lax.map, 5 points in batches of 2: padded to 6) equals the single vmap
    bat = unbalance_response(ROTOR, speeds, UNB, batch=2)
    np.testing.assert_allclose(np.asarray(bat.response), np.asarray(res.response), rtol=0,
                               atol=1e-13 * np.abs(np.asarray(res.response)).max())
    from rotorjax.analysis.linear.forced import _unbalance_jit
    n0 = _unbalance_jit._cache_size()
    unbalance_response(ROTOR.with_bearing(0, cxx=jnp.asarray([1.0, 2.0, 3.0])), speeds + 1.0, UNB)
    assert _unbalance_jit._cache_size() == n0                   # new numbers, same topology: no recompile


def test_response_peaks_at_forward_critical_speeds():
    """Lightly damped isotropic rotor: the peaks of the unbalance response (major axis at a disk) are at
    the forward 1X critical speeds of rj.campbell(..., harmonics=(1,)): within 2 % of the 5 rad/s grid step
    after the one-pole refinement, although the first resonance is 300 times narrower than the step
    (its half-power band, 0.015 rad/s, checked against 2 zeta W of the critical speed)."""
    r = general(kxx=(1e6,) * 3, kyy=(1e6,) * 3, kxy=(0.0,) * 3, kyx=(0.0,) * 3, cxx=(5.0,) * 3, cyy=(5.0,) * 3,
                cxy=(0.0,) * 3, cyx=(0.0,) * 3)
    speeds = np.linspace(0.0, 1200.0, 241)
    camp = rj.campbell(r, np.linspace(0.0, 1200.0, 25), n_modes=10, harmonics=(1,))
    crit = sorted(c.speed for c in camp.critical if c.whirl == rj.FORWARD)
    res = unbalance_response(r, speeds, UNB)
    found = peaks(res, DISKS[1], "major", min_relative=1e-4)
    pk = [p.speed for p in found]
    assert len(crit) == 4 and len(pk) == len(crit)
    np.testing.assert_allclose(pk, crit, rtol=1e-4, atol=0.0)
    np.testing.assert_allclose(pk, crit, rtol=0.0, atol=0.1)     # 2 % of the grid step
    # the sharpest peak's half-power band from the pole model vs 2 zeta W of the forward mode
    zeta = min((c for c in camp.critical if c.whirl == rj.FORWARD), key=lambda c: c.speed).damping_ratio
    assert found[0].n2 - found[0].n1 == pytest.approx(2 * zeta * crit[0], rel=0.25)


def test_gradients_match_central_differences():
    """jax.grad of a response amplitude w.r.t. bearing damping, a shaft diameter and the unbalance amount
    (one reverse pass for all three) agrees with central differences (relative step 1e-4) to 1e-5."""
    W, probe = 610.0, DISKS[1]

    def amp(c, d, a):
        rotor = ROTOR.with_bearing(0, cxx=c).with_shaft(outer_diameter=d)
        return unbalance_response(rotor, jnp.asarray([W]), (UNB[0].replace(amount=a), UNB[1])).major[0, probe]

    c0, d0, a0 = ROTOR.bearings.row(0)["cxx"], ROTOR.shaft.outer_diameter, UNB[0].amount
    gc, gd, ga = jax.grad(amp, argnums=(0, 1, 2))(c0, d0, a0)
    for i in range(3):
        h = 1e-4 * float(c0[i])
        fd = (amp(c0.at[i].add(h), d0, a0) - amp(c0.at[i].add(-h), d0, a0)) / (2 * h)
        assert float(gc[i]) == pytest.approx(float(fd), rel=1e-5)
    for i in (1, 4):
        h = 1e-4 * float(d0[i])
        fd = (amp(c0, d0.at[i].add(h), a0) - amp(c0, d0.at[i].add(-h), a0)) / (2 * h)
        assert float(gd[i]) == pytest.approx(float(fd), rel=1e-5)
    h = 1e-4 * float(a0)
    fd = (amp(c0, d0, a0 + h) - amp(c0, d0, a0 - h)) / (2 * h)
    assert float(ga) == pytest.approx(float(fd), rel=1e-5)


def test_distributed_unbalance_consistent_load():
    """Distributed element unbalance: the consistent load of a uniform eccentricity sums to
    rho A L e W^2 with end moments +-q L^2 / 12, equals the element mass matrix times the rigid
    translation, and a linear distribution reproduces thesis 000 Appendix A.2 (hand-integrated
    Timoshenko shape functions, with the shear parameter Phi)."""
    d, Le = 0.08, 0.1                                   # thick element: Phi ~ 0.3
    els = [rj.ShaftElement(L=Le, outer_diameter=d, material=STEEL) for _ in range(3)]
    r = rj.Rotor(els)
    A = math.pi * d**2 / 4
    mu = STEEL.rho * A
    e = 3e-5
    f0, ratio = unbalance_load(r, [Unbalance.distributed(1, e, 0.0)])
    f0 = np.asarray(f0)
    assert float(ratio) == 1.0
    ix = [r.dof_index(k, "x") for k in range(4)]
    iy = [r.dof_index(k, "y") for k in range(4)]
    assert f0[ix].sum() == pytest.approx(mu * Le * e, rel=1e-13)
    np.testing.assert_allclose(f0[iy], -1j * f0[ix], rtol=0, atol=1e-20)
    q = mu * e
    assert f0[r.dof_index(1, "beta")].real == pytest.approx(q * Le**2 / 12, rel=1e-12)
    assert f0[r.dof_index(2, "beta")].real == pytest.approx(-q * Le**2 / 12, rel=1e-12)
    assert f0[r.dof_index(1, "alpha")] == pytest.approx(1j * q * Le**2 / 12, rel=1e-12)     # y plane: -alpha
    # the consistent load of a uniform eccentricity is the element mass matrix times the rigid translation
    Me = np.asarray(els[1].matrices()["M"])
    u = np.zeros(8)
    u[[0, 4]] = e
    np.testing.assert_allclose(f0[[r.dof_index(k, dd) for k in (1, 2) for dd in ("x", "y", "alpha", "beta")]].real,
                               Me @ u, rtol=1e-12, atol=1e-12 * np.abs(Me @ u).max())
    # linear distribution with phases: thesis 000 Appendix A.2 (x plane; y = -i x, alpha = i beta)
    eL, eR, pL, pR = 2e-5, 5e-5, 0.3, 1.2
    f1 = np.asarray(unbalance_load(r, [Unbalance.distributed(2, (eL, eR), (pL, pR))])[0])
    E_, G_ = STEEL.E, STEEL.G
    nu = E_ / (2 * G_) - 1
    kappa = 6 * (1 + nu) / (7 + 6 * nu)
    Phi = 12 * E_ * (math.pi * d**4 / 64) / (kappa * G_ * A * Le**2)
    cL, cR = eL * np.exp(1j * pL), eR * np.exp(1j * pR)
    ref = mu / (1 + Phi) * np.array([
        Le * (7 / 20 * cL + 3 / 20 * cR + Phi * (cL / 3 + cR / 6)),
        Le**2 * (cL / 20 + cR / 30 + Phi * (cL + cR) / 24),
        Le * (3 / 20 * cL + 7 / 20 * cR + Phi * (cL / 6 + cR / 3)),
        -Le**2 * (cL / 30 + cR / 20 + Phi * (cL + cR) / 24)])
    got = f1[[r.dof_index(2, "x"), r.dof_index(2, "beta"), r.dof_index(3, "x"), r.dof_index(3, "beta")]]
    np.testing.assert_allclose(got, ref, rtol=1e-12)
    got_y = f1[[r.dof_index(2, "y"), r.dof_index(2, "alpha"), r.dof_index(3, "y"), r.dof_index(3, "alpha")]]
    np.testing.assert_allclose(got_y, -1j * ref * np.array([1, -1, 1, -1]), rtol=1e-12)
    # total force: the integral of the linear distribution, and the response sees it (massless node 0 side)
    assert f1[ix].sum() == pytest.approx(mu * Le * (cL + cR) / 2, rel=1e-12)


def test_harmonic_force_case5_style_frf_and_reciprocity():
    """Thesis 000 case 5 style: F = 10 sin(100 t) kN at 1000 rpm on the Jeffcott disk: Y = F / (k - m w^2
    + i c w) (the hand-built 1-DOF dynamic stiffness, gyroscopics only on the decoupled tilt); the
    drive-point receptance is its inverse; FRFs of a non-rotating symmetric undamped model are reciprocal."""
    speed = rj.rpm_to_rads(1000.0)
    w = np.linspace(10.0, 300.0, 30)                            # includes 100 rad/s (index 9)
    res = harmonic_response(JEFF, speed, w, [(MID, "y", 1e4, -math.pi / 2)])
    Fc = -1j * 1e4                                              # 1e4 sin(w t) = Re(-i 1e4 e^{iwt})
    dyn = K_J - M_J * w**2 + 1j * C_J * w
    assert w[9] == 100.0 and complex(res.y[9, MID]) == pytest.approx(Fc / dyn[9], rel=1e-10)
    np.testing.assert_allclose(np.asarray(res.y[:, MID]), Fc / dyn, rtol=1e-10)
    assert np.abs(np.asarray(res.x[:, MID])).max() < 1e-12 * np.abs(Fc / dyn).max()
    frf = frequency_response(JEFF, speed, w, (MID, "y"), [(MID, "y"), (MID, "x")])
    np.testing.assert_allclose(np.asarray(frf.H[:, 0, 0]), 1.0 / dyn, rtol=1e-10)
    np.testing.assert_allclose(frf.get((MID, "y"), (MID, "y")), np.asarray(frf.H[:, 0, 0]))
    np.testing.assert_allclose(np.asarray(res.y[:, MID]), np.asarray(frf.H[:, 0, 0]) * Fc, rtol=1e-10)
    # reciprocity H_ij = H_ji: non-rotating, undamped, symmetric bearings (kxy = kyx)
    r = general(kxy=(1e5,) * 3, kyx=(1e5,) * 3, cxx=(0.0,) * 3, cyy=(0.0,) * 3, cxy=(0.0,) * 3, cyx=(0.0,) * 3)
    pairs = [(2, "x"), (4, "y"), (3, "beta"), (1, "alpha")]
    wr = np.array([37.0, 211.0, 555.0, 901.0])
    H = np.asarray(frequency_response(r, 0.0, wr, pairs, pairs).H)
    np.testing.assert_allclose(H, np.transpose(H, (0, 2, 1)), rtol=1e-10, atol=1e-10 * np.abs(H).max())
    # with gyroscopics (rotating) reciprocity is lost: H(W) = H(-W)^T, not H(W)^T
    Hs = np.asarray(frequency_response(r, 800.0, wr, pairs, pairs).H)
    assert np.abs(Hs - np.transpose(Hs, (0, 2, 1))).max() > 1e-3 * np.abs(Hs).max()


def test_reduced_order_matches_full_solve():
    """Modal basis (30 undamped modes + 4 bearing attachment shapes = 34 coordinates) of a 24-element
    rotor (100 DOFs), damped and cross-coupled: orbit major axes within 2e-6 of the full solve relative
    to the peak (1e-4 pointwise at W > 0), bearing forces within 2e-5."""
    from helpers import compressor
    r = compressor(24, cxx=200.0, kxy=1e5, kyx=-1e5)
    nodes = (8, 16)
    ub = [Unbalance(node=nodes[0], amount=1e-4), Unbalance(node=nodes[1], amount=2e-4, phase=1.0)]
    sp = np.linspace(0.0, 1500.0, 151)
    full = unbalance_response(r, sp, ub)
    T = rj.modal_basis(r, 30)
    assert T.shape == (100, 34)
    red = unbalance_response(r, sp, ub, basis=T)
    a, b = np.asarray(full.major)[:, nodes], np.asarray(red.major)[:, nodes]
    assert np.abs(a - b).max() < 2e-6 * a.max()
    assert np.max(np.abs(a - b)[1:] / a[1:]) < 1e-4
    fa, fb = np.asarray(full.bearing_forces), np.asarray(red.bearing_forces)
    assert np.abs(fa - fb).max() < 2e-5 * np.abs(fa).max()


def test_singular_points_are_flagged_not_wrong():
    """Undamped Jeffcott driven exactly at its natural frequency: flagged singular, amplitude inf and
    complex amplitude NaN (a plain solve returns a huge finite number); neighbours stay exact; no
    exception under an outer jit."""
    r0 = JEFF.replace(nodal_C=JEFF.nodal_C * 0.0)
    T = rj.guyan(r0, DISK_DOFS)
    Kr = np.asarray(T.T @ rj.assemble(r0).K @ T)[0, 0]
    wn = math.sqrt(Kr / M_J)
    sp = np.array([0.5 * wn, wn, 1.5 * wn])
    res = unbalance_response(r0, sp, Unbalance(node=MID, amount=1e-4), basis=T)
    assert np.asarray(res.singular).tolist() == [False, True, False]
    assert np.isinf(float(res.major[1, MID])) and np.isnan(complex(res.x[1, MID])).all()
    assert np.isinf(res.amplitude(MID, "x")[1])
    for i in (0, 2):
        W = sp[i]
        assert complex(res.x[i, MID]) == pytest.approx(1e-4 * W**2 / (Kr - M_J * W**2), rel=1e-10)
    out = jax.jit(lambda s: unbalance_response(r0, s, Unbalance(node=MID, amount=1e-4), basis=T).singular)(
        jnp.asarray(sp))
    assert np.asarray(out).tolist() == [False, True, False]
    # FRF at the exact natural frequency too
    frf = frequency_response(r0, 0.0, np.array([0.5 * wn, wn]), (MID, "x"), (MID, "x"), basis=T)
    assert np.asarray(frf.singular).tolist() == [False, True] and np.isinf(frf.magnitude[1, 0, 0])
    # damped: never singular, the rcond estimate is of the order of the true one
    res_d = unbalance_response(JEFF, sp, Unbalance(node=MID, amount=1e-4), basis=T)
    assert not np.any(np.asarray(res_d.singular)) and np.all(np.asarray(res_d.rcond) > 1e-6)


def test_bad_input_raises_clear_value_errors():
    with pytest.raises(ValueError, match="node 9 does not exist"):
        unbalance_response(ROTOR, [100.0], [Unbalance(node=9, amount=1e-4)])
    with pytest.raises(ValueError, match="element 6 does not exist"):
        unbalance_response(ROTOR, [100.0], [Unbalance.distributed(6, 1e-5)])
    with pytest.raises(ValueError, match="must be non-negative"):
        unbalance_response(ROTOR, [-1.0, 100.0], UNB)
    with pytest.raises(ValueError, match="finite"):
        unbalance_response(ROTOR, [np.nan], UNB)
    with pytest.raises(ValueError, match="finite"):
        frequency_response(ROTOR, 0.0, [1.0, np.nan], (2, "x"), (2, "x"))
    with pytest.raises(ValueError, match="non-negative"):
        harmonic_response(ROTOR, 0.0, [-5.0], [(2, "x", 1.0)])
    with pytest.raises(ValueError, match="non-negative scalar"):
        harmonic_response(ROTOR, np.nan, [5.0], [(2, "x", 1.0)])
    with pytest.raises(ValueError, match="unknown DOF 'z'"):
        frequency_response(ROTOR, 0.0, [1.0], (2, "z"), (2, "x"))
    with pytest.raises(ValueError, match="output_dof: node 12 does not exist"):
        frequency_response(ROTOR, 0.0, [1.0], (2, "x"), [(2, "x"), (12, "y")])
    with pytest.raises(ValueError, match="is fixed"):
        frequency_response(JEFF, 0.0, [1.0], (0, "x"), (1, "x"))
    with pytest.raises(ValueError, match="exactly one of node"):
        Unbalance(amount=1e-4)
    with pytest.raises(ValueError, match="non-negative"):
        Unbalance(node=1, amount=-1e-4)
    two = rj.Rotor([rj.ShaftElement(L=0.3, outer_diameter=0.05, material=STEEL, shaft=k) for k in (0, 0, 1, 1)],
                   speed_ratios=[1.0, 1.5])
    with pytest.raises(ValueError, match="same \\|speed ratio\\|"):
        unbalance_response(two, [100.0], [Unbalance(node=1, amount=1e-4), Unbalance(node=4, amount=1e-4)])
    with pytest.raises(ValueError, match="disk 3 does not exist"):
        Unbalance.at_disk(ROTOR, 3, 1e-4)
    assert Unbalance.at_disk(ROTOR, 1, 1e-4).node == DISKS[1]
    u = Unbalance(2, 1e-4, 0.3)                                  # positional (node, m e, phase)
    assert (u.node, float(u.me), float(u.phase), u.kind) == (2, 1e-4, 0.3, "point")
    # the public names
    assert rj.unbalance_response is unbalance_response and rj.Unbalance is Unbalance and rj.peaks is peaks
    assert rj.harmonic_response is harmonic_response and rj.frequency_response is frequency_response
