"""Bearing-force library: closed forms, linearisation, static equilibrium, and the physics each element must show.

Every test compares with an independent number: closed-form short-bearing (Ocvirk) load and coefficients
(Friswell et al., Dynamics of Rotating Machines, 2010, section 5.5), pi-film squeeze-film damper forces on a
circular centred orbit, ball-passage kinematics, the n-fold symmetry of an n-pad bearing.
"""
import math

import numpy as np
import jax
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax import Forcing, InitialState, Newmark, SaveAt
from rotorjax.analysis.time import (bearing_tables, linearized_rotor, static_equilibrium, with_bearings)
from rotorjax.analysis.time.transient import transient
from rotorjax.forces import (BallBearing, LinearBearingForce, ShortJournalBearing, SqueezeFilmDamper,
                             TiltingPadBearing, from_bearing, from_rotor_bearing, intershaft_ball_bearing)

from helpers import STEEL

R, L, C, MU = 0.05, 0.03, 1e-4, 0.01            # journal: radius, length, radial clearance, viscosity
EPS = np.array([0.1, 0.3, 0.5, 0.7, 0.85])


def stiff_rotor():
    """Short stiff rotor (0.5 m x 0.1 m, central disk, 46.8 kg); first bending mode ~ 10 kHz, rigid below."""
    els = [rj.ShaftElement(L=0.125, outer_diameter=0.1, material=STEEL) for _ in range(4)]
    return rj.Rotor(els, disks=[rj.Disk.from_geometry(2, STEEL, 0.05, 0.25, 0.1)])


ROTOR = stiff_rotor()
JOURNALS = [ShortJournalBearing(n, radius=R, length=L, clearance=C, viscosity=MU) for n in (0, 4)]


def ocvirk_load(eps, w):
    """Short-bearing load capacity and attitude angle (Friswell et al. 2010 eq. 5.70-5.71; Ocvirk 1952)."""
    W = MU * w * R * L**3 / (4 * C**2) * eps / (1 - eps**2) ** 2 * np.sqrt(np.pi**2 * (1 - eps**2) + 16 * eps**2)
    return W, np.arctan2(np.pi * np.sqrt(1 - eps**2), 4 * eps)


def friswell_coefficients(eps):
    """Dimensionless short-bearing stiffness a_ij and damping b_ij (Friswell et al. 2010 section 5.5.2):
    K = (W/c) a, C = (W/(c w)) b in axes u (horizontal), v (vertical, weight along -v), rotation u -> v."""
    e2 = eps**2
    h0 = 1 / (np.pi**2 * (1 - e2) + 16 * e2) ** 1.5
    s = np.sqrt(1 - e2)
    pi2 = np.pi**2
    a = h0 * np.array([[4 * (pi2 * (2 - e2) + 16 * e2), np.pi * (pi2 * (1 - e2) ** 2 - 16 * e2**2) / (eps * s)],
                       [-np.pi * (pi2 * (1 - e2) * (1 + 2 * e2) + 32 * e2 * (1 + e2)) / (eps * s),
                        4 * (pi2 * (1 + 2 * e2) + 32 * e2 * (1 + e2) / (1 - e2))]])
    b = h0 * np.array([[2 * np.pi * s * (pi2 * (1 + 2 * e2) - 16 * e2) / eps, -8 * (pi2 * (1 + 2 * e2) - 16 * e2)],
                       [-8 * (pi2 * (1 + 2 * e2) - 16 * e2), 2 * np.pi * (pi2 * (1 - e2) ** 2 + 48 * e2) / (eps * s)]])
    return a, b


# --------------------------------------------------------------------------------------------- journal
def test_short_bearing_load_and_attitude_match_ocvirk():
    """Journal at eccentricity eps along +x: film force magnitude = Ocvirk load, direction pi - phi (1e-12)."""
    b, w = JOURNALS[0], 700.0
    for eps in EPS:
        F = np.asarray(b.force(jnp.array([eps * C, 0.0]), jnp.zeros(2), w, 0.0))
        W, phi = ocvirk_load(eps, w)
        assert np.hypot(*F) == pytest.approx(W, rel=1e-12)
        # the external load -F lies at -phi: the journal sits phi ahead of the load, in the rotation direction
        assert math.atan2(-F[1], -F[0]) == pytest.approx(-phi, abs=1e-12)


def test_short_bearing_autodiff_coefficients_equal_closed_form():
    """K = -dF/dd, C = -dF/dv by jax.jacfwd at the equilibrium under a vertical load equal the closed-form
    short-bearing coefficients to 1e-8 (relative to the largest coefficient)."""
    b, w = JOURNALS[0], 700.0
    for eps in EPS:
        W, phi = ocvirk_load(eps, w)
        ang = -np.pi / 2 + phi                       # weight along -y; journal phi ahead of it
        d = jnp.array([eps * C * np.cos(ang), eps * C * np.sin(ang)])
        np.testing.assert_allclose(b.force(d, jnp.zeros(2), w, 0.0), [0.0, W], rtol=0, atol=1e-11 * W)
        K, Cm = b.linearize(d, (0.0, 0.0), w)
        a, bb = friswell_coefficients(eps)
        Ka, Ca = W / C * a, W / (C * w) * bb
        assert np.max(np.abs(np.asarray(K) - Ka)) < 1e-8 * np.max(np.abs(Ka))
        assert np.max(np.abs(np.asarray(Cm) - Ca)) < 1e-8 * np.max(np.abs(Ca))


def test_short_bearing_gradient_safe_at_zero_eccentricity():
    """At the centre the coefficients are finite and equal the limits of the closed forms:
    C = pi mu R L^3 / (2 c^3) I, K = [[0, w C/2], [-w C/2, 0]]; the gradient w.r.t. parameters is finite."""
    b, w = JOURNALS[0], 700.0
    K, Cm = b.linearize((0.0, 0.0), (0.0, 0.0), w)
    c0 = np.pi * MU * R * L**3 / (2 * C**3)
    np.testing.assert_allclose(Cm, c0 * np.eye(2), rtol=1e-12, atol=1e-12 * c0)
    np.testing.assert_allclose(K, [[0.0, w * c0 / 2], [-w * c0 / 2, 0.0]], rtol=1e-12, atol=1e-12 * w * c0)
    g = jax.grad(lambda c: b.replace(clearance=c).force(jnp.zeros(2), jnp.array([1e-3, 0.0]), w, 0.0)[0])(C)
    assert np.isfinite(float(g))
    assert float(g) == pytest.approx(3 * c0 * 1e-3 / C, rel=1e-10)        # F_x = -c0(c) x', c0 ~ c^-3


def test_static_equilibrium_matches_ocvirk_and_tables():
    """Symmetric rigid rotor under gravity: each bearing carries half the weight; the solver's eccentricity
    satisfies the Ocvirk load relation (1e-9) and the attitude angle; the speed-grid continuation gives the
    same equilibria."""
    w = 700.0
    eq = static_equilibrium(ROTOR, JOURNALS, speed=w, gravity=9.81)
    half = float(ROTOR.mass) * 9.81 / 2
    np.testing.assert_allclose(np.asarray(eq.forces)[:, 1], [half, half], rtol=1e-10)
    for d in np.asarray(eq.displacements):
        eps = np.hypot(*d) / C
        W, phi = ocvirk_load(eps, w)
        assert W == pytest.approx(half, rel=1e-9)
        assert math.atan2(d[1], d[0]) == pytest.approx(-np.pi / 2 + phi, abs=1e-9)
    tab = bearing_tables(ROTOR, JOURNALS, [300.0, 700.0, 1500.0], gravity=9.81)
    assert bool(np.all(tab["converged"]))
    np.testing.assert_allclose(tab["equilibrium"].q[1], eq.q, rtol=1e-8, atol=1e-14)
    assert np.all(np.diff(np.asarray(tab["equilibrium"].eccentricity)[:, 0]) < 0)    # eps falls with speed


def test_equilibrium_is_differentiable():
    """d(eccentricity)/d(viscosity) by implicit differentiation equals central differences (1e-6)."""
    def ecc(mu):
        jb = [b.replace(viscosity=mu) for b in JOURNALS]
        return static_equilibrium(ROTOR, jb, speed=700.0, gravity=9.81).eccentricity[0]
    g = jax.grad(ecc)(MU)
    h = 1e-6 * MU
    assert float(g) == pytest.approx(float((ecc(MU + h) - ecc(MU - h)) / (2 * h)), rel=1e-6)


@pytest.mark.slow
def test_journal_rotor_whirls_at_half_speed_above_threshold_and_decays_below():
    """Linearised tabulated bearings give the threshold (rj.stability_threshold, whirl ~ half speed); the
    nonlinear transient from a perturbed equilibrium decays at 0.8 x threshold and grows into a bounded
    sub-synchronous orbit near half speed at 1.3 x threshold. Slow: ~15 s, mostly compiling the Campbell
    and threshold machinery."""
    speeds = np.linspace(100.0, 3000.0, 59)
    lin = linearized_rotor(ROTOR, JOURNALS, speeds, gravity=9.81)
    th = rj.stability_threshold(lin, speeds, n_modes=6)
    assert th.status == "threshold" and th.whirl == rj.FORWARD
    assert 0.45 < th.whirl_frequency / th.speed < 0.55
    out = {}
    for fac in (0.8, 1.3):
        w = fac * th.speed
        eq = static_equilibrium(ROTOR, JOURNALS, speed=w, gravity=9.81)
        q0 = np.asarray(eq.q).copy()
        q0[ROTOR.dof_index(2, "x")] += 1e-5
        res = transient(ROTOR, np.linspace(0.0, 0.6, 4001), speed=w, elements=JOURNALS, forcing=Forcing(gravity=9.81),
                        solver=Newmark(substeps=6), saveat=SaveAt(probes=[(2, "x"), (2, "y")]),
                        initial=InitialState(q=q0))
        assert res.ok
        x = np.asarray(res.q[:, 0]) - float(eq.q[ROTOR.dof_index(2, "x")])
        out[fac] = (x, w, float(res.t[1] - res.t[0]), np.asarray(res.displacements))
    x, _, _, _ = out[0.8]
    assert np.abs(x[-400:]).max() < 1e-3 * np.abs(x[:400]).max()
    x, w, dt, d = out[1.3]
    assert np.abs(x[-400:]).max() > 5 * 1e-5                                     # grew from the 10 um kick
    assert np.max(np.hypot(d[:, 0, 0], d[:, 0, 1])) < C                          # bounded by the film
    seg = x[-2048:] - x[-2048:].mean()
    spec = np.abs(np.fft.rfft(seg * np.hanning(seg.size)))
    f = np.fft.rfftfreq(seg.size, dt) * 2 * np.pi
    assert 0.45 < f[np.argmax(spec)] / w < 0.55


# --------------------------------------------------------------------------------------------- SFD
def test_sfd_circular_centred_orbit_matches_pi_film_coefficients():
    """Circular centred orbit (radius eps c, whirl w): F_r = -C_rt e w, F_t = -C_tt e w with
    C_rt = 2 mu R L^3 eps / (c^3 (1-eps^2)^2), C_tt = pi mu R L^3 / (2 c^3 (1-eps^2)^1.5) (1e-11)."""
    Rs, Ls, cs, mus = 0.025, 0.013, 2.5e-4, 0.010752                    # SFD I of paper 004, Table 7
    k = 2.0e5
    sfd = SqueezeFilmDamper(3, radius=Rs, length=Ls, clearance=cs, viscosity=mus, centring_stiffness=k)
    w = 400.0
    for eps in (0.05, 0.3, 0.6, 0.9):
        e = eps * cs
        for phi in (0.0, 1.0, 4.0):
            er = np.array([np.cos(phi), np.sin(phi)])
            et = np.array([-np.sin(phi), np.cos(phi)])
            F = np.asarray(sfd.force(jnp.asarray(e * er), jnp.asarray(e * w * et), 123.0, 0.0)) + k * e * er
            crt = 2 * mus * Rs * Ls**3 * eps / (cs**3 * (1 - eps**2) ** 2)
            ctt = np.pi * mus * Rs * Ls**3 / (2 * cs**3 * (1 - eps**2) ** 1.5)
            assert F @ er == pytest.approx(-crt * e * w, rel=1e-11)
            assert F @ et == pytest.approx(-ctt * e * w, rel=1e-11)
    # pure squeeze at the centre: C_rr = C_tt(0); no stiffness but the centring spring
    K, Cm = sfd.linearize((0.0, 0.0), (0.0, 0.0), 500.0)
    c0 = np.pi * mus * Rs * Ls**3 / (2 * cs**3)
    np.testing.assert_allclose(Cm, c0 * np.eye(2), rtol=1e-12, atol=1e-12 * c0)
    np.testing.assert_allclose(K, k * np.eye(2), rtol=1e-12, atol=1e-9 * k)


# --------------------------------------------------------------------------------------------- ball bearing
def test_ball_bearing_force_cage_and_intershaft():
    """Eq. 13: smooth contact within k_n (s ln2)^1.5 per ball of the sharp Hertz sum; cage speed
    (w_in r_in + w_out r_out)/(r_in + r_out); inter-shaft form acts on the relative displacement (eq. 15)."""
    kw = dict(n_balls=9, contact_stiffness=1e10, clearance=6e-6, inner_radius=9.35e-3, outer_radius=14.15e-3)
    b = BallBearing(0, **kw)          # paper 004 Table 8 geometry
    d = np.array([9e-6, -4e-6])
    w, t = 500.0, 0.0123
    th = 2 * np.pi * np.arange(9) / 9 + w * 9.35 / (9.35 + 14.15) * t
    u = d[0] * np.cos(th) + d[1] * np.sin(th) - 6e-6
    up = np.maximum(u, 0) ** 1.5
    sharp = -1e10 * np.array([np.sum(up * np.cos(th)), np.sum(up * np.sin(th))])
    F = np.asarray(b.force(jnp.asarray(d), jnp.zeros(2), w, t))
    assert np.max(np.abs(F - sharp)) <= 9 * 1e10 * (1e-8 * np.log(2)) ** 1.5 + 1e-9 * np.abs(sharp).max()
    ib = intershaft_ball_bearing(0, 1, **kw).replace(speed_ratio=jnp.asarray(1.0), speed_ratio2=jnp.asarray(-1.6))
    assert float(ib.cage_speed(w)) == pytest.approx(w * (9.35 - 1.6 * 14.15) / (9.35 + 14.15), rel=1e-14)
    assert float(ib.varying_compliance_frequency(w)) == pytest.approx(9 * float(ib.cage_speed(w)), rel=1e-14)
    # inter-shaft: the force depends on d_inner - d_outer only and the outer ring gets the reaction
    r2 = rj.Rotor([rj.ShaftElement(L=0.1, outer_diameter=0.02, material=STEEL),
                   rj.ShaftElement(L=0.1, outer_diameter=0.04, inner_diameter=0.03, material=STEEL, shaft=1)],
                  speed_ratios=[1.0, -1.6])
    ibb = intershaft_ball_bearing(1, 2, **kw).bind(r2)
    assert float(ibb.speed_ratio2) == -1.6
    from rotorjax.analysis.time import port_matrix
    U = port_matrix(r2, [ibb])
    q = np.zeros(r2.n_dof)
    q[r2.dof_index(1, "x")], q[r2.dof_index(2, "x")] = 3e-6, -6e-6
    np.testing.assert_allclose(U.T @ q, [9e-6, 0.0])
    f = U @ np.asarray(ibb.force(jnp.asarray(U.T @ q), jnp.zeros(2), w, 0.0))
    assert f[r2.dof_index(1, "x")] == -f[r2.dof_index(2, "x")] != 0.0


def test_ball_bearing_varying_compliance_line():
    """Balanced rotor on two ball bearings under gravity only: the dominant spectral line of the vertical
    response is the ball-passage frequency N_b w_cage = 8 x 0.4 x 150 = 480 rad/s (within one FFT bin)."""
    bb = [BallBearing(n, n_balls=8, contact_stiffness=1.3e10, clearance=1e-6, inner_radius=0.02,
                      outer_radius=0.03, damping=3000.0) for n in (0, 4)]
    w = 150.0
    eq = static_equilibrium(ROTOR, bb, speed=w, gravity=9.81)
    np.testing.assert_allclose(np.asarray(eq.forces)[:, 1], float(ROTOR.mass) * 9.81 / 2, rtol=1e-9)
    res = transient(ROTOR, np.linspace(0.0, 0.6, 6001), speed=w, elements=bb, forcing=Forcing(gravity=9.81),
                    solver=Newmark(substeps=5), saveat=SaveAt(probes=[(2, "x"), (2, "y")]),
                    initial=InitialState(q=eq.q))
    assert res.ok
    t, y = np.asarray(res.t), np.asarray(res.q[:, 1])
    seg = y[t > 0.3] - y[t > 0.3].mean()
    spec = np.abs(np.fft.rfft(seg * np.hanning(seg.size)))
    f = np.fft.rfftfreq(seg.size, t[1] - t[0]) * 2 * np.pi
    wvc = float(bb[0].varying_compliance_frequency(w))
    assert wvc == pytest.approx(480.0, rel=1e-12)
    assert abs(f[np.argmax(spec)] - wvc) <= f[1]


# --------------------------------------------------------------------------------------------- tilting pad
def test_tilting_pad_interpolation_and_pad_symmetry():
    """Eq. 34-36: on a pad (alpha = 0) the local matrix is K^max on the diagonal, between pads (alpha = pi/n)
    K^min; for any coefficients, rotating the journal by one pad pitch rotates the force (n-fold symmetry)."""
    kmax = np.array([[3e8, 2e7], [1e7, 2e8]])
    kmin = np.array([[2e8, 5e6], [4e6, 1e8]])
    cmax, cmin = 0.01 * kmax, 0.015 * kmin
    poly = np.zeros((2, 2, 2, 2))
    poly[..., 0, 0], poly[..., 1, 1] = kmax, 0.3 * kmax                       # speed x eccentricity term
    tp = TiltingPadBearing(0, n_pads=4, clearance=1.3e-4, k_max=poly, k_min=kmin, c_max=cmax, c_min=cmin)
    # cos(n a) = 1 (w = eps = 0): K_xixi = K^max, K_etaeta = K^min (H_etaeta = -cos), off-diagonal the mean
    Kb, Cb = tp.local_coefficients(0.0, 0.0, 1.0, 0.0)
    np.testing.assert_allclose(Kb, [[kmax[0, 0], 0.5 * (kmax[0, 1] + kmin[0, 1])],
                                    [0.5 * (kmax[1, 0] + kmin[1, 0]), kmin[1, 1]]], rtol=1e-14)
    np.testing.assert_allclose(np.diag(Cb), [cmax[0, 0], cmin[1, 1]], rtol=1e-14)
    Kb, _ = tp.local_coefficients(0.0, 0.0, -1.0, 0.0)                       # cos(n a) = -1: the other way round
    np.testing.assert_allclose(np.diag(Kb), [kmin[0, 0], kmax[1, 1]], rtol=1e-14)
    Kb, _ = tp.local_coefficients(1.0, 0.5, 0.0, 1.0)                        # sin(n a) = 1, w = 1, eps = 0.5
    np.testing.assert_allclose(Kb[0, 1], kmin[0, 1], rtol=1e-14)            # H_xieta = -sin -> K^min
    np.testing.assert_allclose(Kb[0, 0], 0.5 * (kmax[0, 0] * 1.15 + kmin[0, 0]), rtol=1e-14)
    w = 200.0
    for n in (4, 5):
        tpn = tp.replace(n_pads=n)
        Rn = np.array([[np.cos(2 * np.pi / n), -np.sin(2 * np.pi / n)], [np.sin(2 * np.pi / n), np.cos(2 * np.pi / n)]])
        d, v = np.array([3e-5, 1.2e-5]), np.array([1e-3, -2e-3])
        F1 = np.asarray(tpn.force(jnp.asarray(Rn @ d), jnp.asarray(Rn @ v), w, 0.0))
        np.testing.assert_allclose(F1, Rn @ np.asarray(tpn.force(jnp.asarray(d), jnp.asarray(v), w, 0.0)), rtol=1e-12)
    # equal on-pad and between-pad coefficients, isotropic: the stationary matrix is k I at any position
    iso = TiltingPadBearing(0, n_pads=4, clearance=1e-4, k_max=5e7, k_min=5e7, c_max=1e3, c_min=1e3)
    K, Cm = iso.coefficients(jnp.array([2e-5, -3e-5]), 100.0)
    np.testing.assert_allclose(K, 5e7 * np.eye(2), atol=1e-6)
    assert np.all(np.isfinite(np.asarray(jax.jacfwd(lambda d: iso.force(d, jnp.zeros(2), 1.0, 0.0))(jnp.zeros(2)))))


# --------------------------------------------------------------------------------------------- linear, validation
def test_linear_wrappers_reproduce_the_model_bearing():
    """from_bearing / from_rotor_bearing give -K(W) d - C(W) v with the model's interpolated coefficients;
    LinearBearingForce with the same 8 numbers agrees."""
    b = rj.Bearing(0, kxx=[1e6, 3e6], kyy=[2e6, 2e6], kxy=[1e5, 0.0], cxx=[10.0, 30.0], speeds=[0.0, 100.0])
    r = rj.Rotor([rj.ShaftElement(L=0.2, outer_diameter=0.05, material=STEEL)], bearings=[b])
    d, v = jnp.array([1e-5, -2e-5]), jnp.array([1e-3, 2e-3])
    K, Cm = b.coefficients(25.0)
    ref = -(np.asarray(K) @ np.asarray(d) + np.asarray(Cm) @ np.asarray(v))
    for e in (from_bearing(b), from_rotor_bearing(r, 0), LinearBearingForce(0, K=np.asarray(K), C=np.asarray(Cm))):
        np.testing.assert_allclose(e.force(d, v, 25.0, 0.0), ref, rtol=1e-14)
    np.testing.assert_allclose(K, [[1.5e6, 7.5e4], [0.0, 2e6]], rtol=1e-14)


def test_with_bearings_matches_a_rotor_built_with_them():
    b = rj.Bearing(4, kxx=2e7, kyy=3e7, cxx=500.0)
    built = rj.Rotor([rj.ShaftElement(L=0.125, outer_diameter=0.1, material=STEEL) for _ in range(4)],
                     disks=[rj.Disk.from_geometry(2, STEEL, 0.05, 0.25, 0.1)], bearings=[rj.Bearing(0, kxx=1e7), b])
    added = with_bearings(with_bearings(ROTOR, [rj.Bearing(0, kxx=1e7)]), [b])
    assert added.topology == built.topology
    sa, sb = rj.assemble(added, 300.0), rj.assemble(built, 300.0)
    for f in ("M", "C", "G", "K"):
        np.testing.assert_array_equal(getattr(sa, f), getattr(sb, f))


@pytest.mark.parametrize("make, field", [
    (lambda: ShortJournalBearing(0, radius=0.05, length=0.03, clearance=0.0, viscosity=0.01), "clearance"),
    (lambda: ShortJournalBearing(0, radius=0.05, length=-0.03, clearance=1e-4, viscosity=0.01), "length"),
    (lambda: ShortJournalBearing(0, radius=0.05, length=0.03, clearance=1e-4, viscosity=0.0), "viscosity"),
    (lambda: ShortJournalBearing(0, radius=float("nan"), length=0.03, clearance=1e-4, viscosity=0.01), "radius"),
    (lambda: SqueezeFilmDamper(0, radius=0.05, length=0.03, clearance=-1e-4, viscosity=0.01), "clearance"),
    (lambda: SqueezeFilmDamper(0, radius=0.05, length=0.03, clearance=1e-4, viscosity=0.01,
                               centring_stiffness=-1.0), "centring_stiffness"),
    (lambda: BallBearing(0, n_balls=0, contact_stiffness=1e10, clearance=0.0, inner_radius=0.01,
                         outer_radius=0.02), "n_balls"),
    (lambda: BallBearing(0, n_balls=8, contact_stiffness=1e10, clearance=-1e-6, inner_radius=0.01,
                         outer_radius=0.02), "clearance"),
    (lambda: BallBearing(0, n_balls=8, contact_stiffness=0.0, clearance=1e-6, inner_radius=0.01,
                         outer_radius=0.02), "contact_stiffness"),
    (lambda: BallBearing(0, n_balls=8, contact_stiffness=1e10, clearance=1e-6, inner_radius=0.03,
                         outer_radius=0.02), "outer_radius"),
    (lambda: TiltingPadBearing(0, n_pads=4, clearance=0.0, k_max=1.0, k_min=1.0, c_max=1.0, c_min=1.0), "clearance"),
    (lambda: ShortJournalBearing(2, node2=2, radius=0.05, length=0.03, clearance=1e-4, viscosity=0.01), "node2"),
])
def test_bad_parameters_name_the_field(make, field):
    with pytest.raises(ValueError, match=rf"\.{field}:"):
        make()


def test_closed_form_film_force_equals_quadrature():
    """The closed-form pi-film force (Sommerfeld substitution, series below eps = 3e-6) equals 128-point
    Gauss-Legendre quadrature of the same integral: values to 1e-11 relative over 300 random states with
    eccentricity ratios up to 0.97 (and down to 1e-12), journal and squeeze-film speeds (measured 9e-13); its
    Jacobian w.r.t. (d, v), forward and reverse, to 1e-9 at eps = 0, 1e-9, 2.9e-6, 3.1e-6, 0.3, 0.9
    (measured 3e-11 at the series switch)."""
    from rotorjax.forces import short_film_force, short_film_force_quadrature
    c, R, L, mu = 2.5e-4, 0.05, 0.02, 0.01
    closed = jax.jit(lambda d, v, w: short_film_force(d, v, w, R, L, c, mu))
    quad = jax.jit(lambda d, v, w: short_film_force_quadrature(d, v, w, R, L, c, mu, 128))
    rng = np.random.default_rng(0)
    for i in range(300):
        eps = rng.uniform(0.0, 0.97) if i % 3 else 10.0 ** rng.uniform(-12, -3)
        ph = rng.uniform(0, 2 * np.pi)
        d = jnp.array([eps * c * np.cos(ph), eps * c * np.sin(ph)])
        v = jnp.asarray(rng.normal(size=2) * c * 300)
        w = float(rng.choice([0.0, 300.0]))
        f1, f2 = closed(d, v, w), quad(d, v, w)
        assert float(jnp.linalg.norm(f1 - f2)) <= 1e-11 * float(jnp.linalg.norm(f2)), (eps, w)
    for eps in (0.0, 1e-9, 2.9e-6, 3.1e-6, 0.3, 0.9):
        z = jnp.array([0.6 * eps * c, 0.8 * eps * c, 0.01, -0.02])
        f = lambda z: closed(z[:2], z[2:], 300.0)              # noqa: E731
        ref = jax.jacfwd(lambda z: quad(z[:2], z[2:], 300.0))(z)
        scale = float(jnp.max(jnp.abs(ref)))
        for J in (jax.jacfwd(f)(z), jax.jacrev(f)(z)):
            assert float(jnp.max(jnp.abs(J - ref))) <= 1e-9 * scale, eps
