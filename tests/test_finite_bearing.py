"""FiniteJournalBearing as a bearing: published coefficient tables, and a rotor on two finite bearings.

Lund & Thomsen (1978) two-axial-groove tables (the L/D = 1 rows quoted in issue 15, the L/D = 0.5 rows as
transcribed in ROSS 3.1's tests/test_fluid_film_literature.py), the equilibrium of a rigid rotor under gravity
(each bearing carries half the weight), transient orbits that settle towards that equilibrium, small orbits
(lone bearing and rotor) against the linearised coefficients, the onset of oil whirl against the linearised
threshold, and a tabulated surrogate against direct solves.
"""
import math

import numpy as np
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax import Forcing, InitialState, Newmark, SaveAt
from rotorjax.analysis.time import static_equilibrium
from rotorjax.analysis.time.transient import transient
from rotorjax.forces import FiniteJournalBearing, axial_groove_pads, bearing_coefficients

from helpers import STEEL

# Lund & Thomsen (1978): (S, eps, phi deg, Kxx, Kxy, Kyx, Kyy, Bxx, Bxy, Byy); x along the load. The L/D = 0.5
# rows as transcribed in ROSS 3.1's tests/test_fluid_film_literature.py (LT_TWO_AXIAL_GROOVE[0.5]).
LT = {
    0.5: [(1.656, 0.244, 65.85, 1.69, 5.06, -2.20, 1.95, 9.93, 2.15, 4.80),
          (0.917, 0.372, 57.45, 2.12, 4.01, -1.30, 1.85, 7.70, 2.06, 3.23),
          (0.580, 0.477, 51.01, 2.67, 3.70, -0.78, 1.75, 6.96, 1.94, 2.40),
          (0.379, 0.570, 45.43, 3.33, 3.64, -0.43, 1.68, 6.76, 1.87, 1.89),
          (0.244, 0.655, 40.25, 4.21, 3.74, -0.13, 1.64, 6.87, 1.82, 1.54)],
    1.0: [(0.991, 0.150, 70.58, 1.56, 7.29, -2.16, 1.52, 14.66, 1.58, 4.49),
          (0.235, 0.460, 49.27, 2.19, 3.57, -0.80, 1.55, 7.36, 1.89, 2.19),
          (0.108, 0.650, 39.72, 3.45, 3.34, -0.23, 1.44, 6.89, 1.72, 1.43)],
}


@pytest.mark.slow
@pytest.mark.parametrize("ld", [0.5, 1.0])
def test_lund_thomsen_two_axial_groove_tables(ld):
    """Two 20-degree axial grooves at the horizontal split, vertical load, Swift-Stieber, mesh 144 x 10 (half
    length): eccentricity within 0.01, attitude within 0.5 degrees, each coefficient within 6 % (measured at
    L/D = 1: at most 3.5 %, Kyx of the middle row; at L/D = 0.5: at most 3.7 %, eps 0.0015, attitude 0.17 deg,
    except the smallest entry, Kyx = -0.13 at S = 0.244, off by 0.027: hence an absolute floor of 0.03 there,
    ROSS's own test of these rows allows 0.06). The rows are solved in one vmapped call (the same load at
    the speeds that give the tabulated Sommerfeld numbers). Slow: one 30 s compile per L/D."""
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
    np.testing.assert_allclose(got, rows[:, 3:], rtol=0.06, atol={0.5: 0.03, 1.0: 0.0}[ld])


# Lund & Thomsen (1978) elliptical (two-lobe) bearing, preload 0.5, L/D = 1, load through the lower lobe, as
# transcribed in ROSS 3.1's tests/test_fluid_film_literature.py (LT_ELLIPTICAL); S, eps, K, B on the PAD clearance.
LT_ELLIPTICAL = [(0.211, 0.260, 87.79, 6.65, 4.36, -3.21, 0.86, 13.09, -2.23, 3.70),
                 (0.161, 0.304, 83.29, 5.63, 3.84, -2.32, 1.01, 10.75, -1.02, 3.07),
                 (0.120, 0.350, 81.80, 4.99, 3.54, -1.52, 1.14, 9.04, -0.01, 2.49),
                 (0.097, 0.381, 78.65, 4.82, 3.46, -1.01, 1.21, 8.26, 0.56, 2.10)]


@pytest.mark.slow
def test_lund_thomsen_elliptical_table():
    """Elliptical bore (lobed_pads: two 160-degree lobes, preload 0.5, grooves of 20 degrees at the horizontal
    split), pad clearance 200 um (assembled 100 um), L/D = 1, vertical load, mesh 144 x 10: Lund & Thomsen's
    groups use the pad clearance ``C_p = c / (1 - m)`` (``eps = e / C_p``, ``K = k C_p / W``, ``B = b C_p w / W``).
    Eccentricity within 0.005 (measured 0.0012), attitude within 0.2 degrees (measured 0.05) but 2.5 degrees on
    the S = 0.161 row (measured 2.0: its printed angle breaks the table's trend, as ROSS's test notes),
    coefficients within 2 % + 0.04 (measured: at most 1.2 % on every entry above 1, 0.031 absolute on the
    small Bxy; ROSS's test allows 6 % + 0.06). Slow: about 70 s on a loaded machine, one compile."""
    from rotorjax.forces import lobed_pads
    D, mu, cp, m = 0.1, 0.02, 200e-6, 0.5
    c = cp * (1 - m)
    b = FiniteJournalBearing(0, radius=D / 2, length=D, clearance=c, viscosity=mu,
                             pads=lobed_pads(2, m, 0.5, math.radians(20.0)), n_theta=144, n_z=10)
    W = 2000.0
    rows = np.array(LT_ELLIPTICAL)
    speeds = rows[:, 0] * W / (mu * D * D * (D / 2 / cp) ** 2) * 2 * np.pi
    out = bearing_coefficients(b, jnp.array([0.0, -W]), jnp.asarray(speeds))
    assert np.all(np.asarray(out["result"]) == 0)
    K, B = np.asarray(out["K_bar"]) * cp / c, np.asarray(out["C_bar"]) * cp / c
    got = np.stack([K[:, 0, 0], K[:, 0, 1], K[:, 1, 0], K[:, 1, 1], B[:, 0, 0], B[:, 0, 1], B[:, 1, 1]], 1)
    eps = np.asarray(out["eccentricity"]) * c / cp
    phi = np.degrees(np.asarray(out["attitude"]))
    np.testing.assert_allclose(eps, rows[:, 1], atol=0.005)
    assert np.all(np.abs(phi - rows[:, 2]) < np.array([0.2, 2.5, 0.2, 0.2]))
    np.testing.assert_allclose(got, rows[:, 3:], rtol=0.02, atol=0.04)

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
    res = transient(rotor, t, speed=w, elements=brg, forcing=Forcing(gravity=9.81), solver=Newmark(substeps=2),
                    saveat=SaveAt(probes=[(2, "x"), (2, "y")]), initial=InitialState(q=q0))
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


# ------------------------------------------------------------------ small orbits and oil whirl on two finite bearings
def _plain_pair(rotor, n_theta=24, n_z=3):
    """Two plain L/D = 0.5 bearings (R 50 mm, c 100 um, mu 0.01 Pa s) at the rotor's end nodes."""
    return [FiniteJournalBearing(n, radius=0.05, length=0.05, clearance=1e-4, viscosity=0.01, n_theta=n_theta,
                                 n_z=n_z) for n in (0, rotor.n_nodes - 1)]


def _unbalance_orbit_error(rotor, brg, w, me):
    """Transient started on the linear steady unbalance orbit (rotor linearised with the elements' K, C at the
    static equilibrium) and run for 3 revolutions (64 steps each): returns the largest deviation of the
    nonlinear orbit from the linear one and the last revolution's half peak-to-peak, each relative to the linear
    amplitude, at every translation DOF of nodes 0, 2, 4 (rows)."""
    eq = static_equilibrium(rotor, brg, speed=w, gravity=9.81)
    assert bool(eq.converged)
    lin = rj.linearized_rotor(rotor, brg, [w], gravity=9.81)
    unb = [rj.Unbalance(2, me)]
    Q = np.asarray(rj.unbalance_response(lin, [w], unb).response)[0]
    t = np.linspace(0.0, 3 * 2 * np.pi / w, 3 * 64 + 1)
    res = transient(rotor, t, speed=w, elements=brg, forcing=Forcing(unbalances=unb, gravity=9.81),
                    initial=InitialState(q=np.asarray(eq.q) + Q.real, v=np.real(1j * w * Q)))
    assert res.ok
    ql = np.asarray(eq.q)[None] + np.real(Q[None] * np.exp(1j * w * np.asarray(res.t)[:, None]))
    qn = np.asarray(res.q)
    out = []
    for node in (0, 2, 4):
        for dof in "xy":
            i = rotor.dof_index(node, dof)
            amp = abs(Q[i])
            last = qn[-65:, i]
            out.append((np.abs(qn[:, i] - ql[:, i]).max() / amp, 0.5 * (last.max() - last.min()) / amp))
    return np.array(out), Q


@pytest.mark.slow
def test_small_unbalance_orbit_matches_linearised_finite_bearings():
    """Rigid rotor on two plain finite bearings (24 x 3, direct solves) at 500 rad/s with a small unbalance
    (2e-5 kg m at the disk: orbit ~ 0.11 um = 0.001 c): the nonlinear transient, started on the linear steady
    orbit of the rotor linearised with the bearings' exact K, C at the static equilibrium, stays on it: over
    3 revolutions the largest deviation is within 1 % of the linear amplitude at every journal and disk DOF
    and the last revolution's amplitude within 1 % (measured 0.33 % and 0.22 %; at 5x the unbalance the
    deviation is 2.9 %, the film's nonlinearity). Slow: about 50 s on a loaded machine, mostly compiling the
    direct-solve transient and equilibrium."""
    rotor = stiff_rotor()
    err, Q = _unbalance_orbit_error(rotor, _plain_pair(rotor), 500.0, 2e-5)
    assert abs(Q[rotor.dof_index(2, "x")]) < 0.002 * 1e-4                    # small orbit
    assert err[:, 0].max() < 0.01
    np.testing.assert_allclose(err[:, 1], 1.0, atol=0.01)


def test_small_orbit_film_force_matches_coefficients():
    """Fast companion of the test above on the lone bearing (24 x 3 mesh, L/D = 0.5, eps ~ 0.5 under 2 kN): on a
    small elliptic orbit about the equilibrium (0.005 c, whirl at 0.5 and 1 x speed) the nonlinear film force
    follows the linear law ``F - F0 = -(K d + C v)`` of bearing_coefficients' K, C to within 2 % of the
    largest force change (measured 1.2 % at 0.005 c, 0.6 % at 0.0025 c: the second-order remainder, halving
    with the orbit). About 15 s on a loaded machine, mostly compiling bearing_coefficients."""
    import jax
    b = FiniteJournalBearing(0, radius=0.05, length=0.05, clearance=1e-4, viscosity=0.01, n_theta=24, n_z=3)
    W, w = 2000.0, 500.0
    out = bearing_coefficients(b, jnp.array([0.0, -W]), jnp.array([w]))
    assert int(out["result"][0]) == 0 and 0.3 < float(out["eccentricity"][0]) < 0.8
    d0, K, C = np.asarray(out["d"][0]), np.asarray(out["K"][0]), np.asarray(out["C"][0])
    tt = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    force = jax.jit(jax.vmap(lambda d, v: b.force(d, v, w, 0.0)))
    F0 = np.asarray(force(d0[None], np.zeros((1, 2))))[0]
    np.testing.assert_allclose(F0, [0.0, W], atol=1e-6 * W)
    errs = []
    for amp in (5e-7, 2.5e-7):
        for ratio in (0.5, 1.0):
            Om = ratio * w
            dd = amp * np.stack([np.cos(tt), 0.6 * np.sin(tt)], 1)
            vv = amp * Om * np.stack([-np.sin(tt), 0.6 * np.cos(tt)], 1)
            dF = np.asarray(force(d0 + dd, vv)) - F0
            lin = -(dd @ K.T + vv @ C.T)
            errs.append(np.abs(dF - lin).max() / np.abs(lin).max())
    assert max(errs) < 0.02
    assert errs[2] < 0.6 * errs[0] and errs[3] < 0.6 * errs[1]          # second-order remainder


@pytest.mark.slow
def test_oil_whirl_onset_follows_linearised_threshold():
    """Threshold of the rotor linearised with the direct-solve finite bearings (24 x 3) over 300..1500 rad/s
    (rj.stability_threshold: measured 841 rad/s, forward whirl at 0.499 x speed); its tabulated surrogate
    (33 x 33, validated against direct solves in test_surrogate_matches_direct_solves) gives the same threshold
    within 1 % (measured 839). Nonlinear transients with the surrogates from the equilibrium, disk kicked by
    1 um (0.01 c): at 0.9 x threshold the kick decays (by more than 3x in 0.2 s); at 1.2 x it grows
    (more than 10x in 0.2 s, measured 23x) as a sub-synchronous whirl at 0.45..0.55 x speed. (It goes on
    growing to eccentricity ~0.85 by 0.4 s, past the table's validated range, where the run stops.) Slow:
    about 60 s on a loaded machine, mostly compiling the equilibrium and threshold machinery."""
    from rotorjax.forces import film_surrogate
    rotor = stiff_rotor()
    brg = _plain_pair(rotor)
    speeds = np.linspace(300.0, 1500.0, 13)
    th = rj.stability_threshold(rj.linearized_rotor(rotor, brg, speeds, gravity=9.81), speeds, n_modes=6)
    assert th.status == "threshold" and th.whirl == rj.FORWARD
    assert 0.45 < th.whirl_frequency / th.speed < 0.55
    s = film_surrogate(brg[0], 33, 0.9)
    sb = [s, s.replace(node=4)]
    th_s = rj.stability_threshold(rj.linearized_rotor(rotor, sb, speeds, gravity=9.81), speeds, n_modes=6)
    assert float(th_s.speed) == pytest.approx(float(th.speed), rel=0.01)
    ix, iy = rotor.dof_index(2, "x"), rotor.dof_index(2, "y")
    for fac in (0.9, 1.2):
        w = fac * float(th.speed)
        eq = static_equilibrium(rotor, sb, speed=w, gravity=9.81)
        q0 = np.asarray(eq.q).copy()
        q0[ix] += 1e-6
        res = transient(rotor, np.linspace(0.0, 0.2, 801), speed=w, elements=sb, forcing=Forcing(gravity=9.81),
                        solver=Newmark(substeps=2), saveat=SaveAt(probes=[(2, "x"), (2, "y")]),
                        initial=InitialState(q=q0))
        assert res.ok
        x = np.asarray(res.q[:, 0]) - float(eq.q[ix])
        r = np.hypot(x, np.asarray(res.q[:, 1]) - float(eq.q[iy]))
        early, late = r[:80].max(), r[-80:].max()
        if fac < 1:
            assert late < early / 3
        else:
            assert late > 10 * early
            seg = x[-400:] - x[-400:].mean()
            spec = np.abs(np.fft.rfft(seg * np.hanning(seg.size)))
            f = np.fft.rfftfreq(seg.size, float(res.t[1] - res.t[0])) * 2 * np.pi
            assert 0.45 < f[np.argmax(spec)] / w < 0.55


def test_old_iteration_cap_names_still_work():
    """``maxiter=`` (FiniteJournalBearing, solve_reynolds, bearing_equilibrium) is the deprecated name of
    ``max_iter=``: a DeprecationWarning, the same value, and the object equal to one built with the new name."""
    import warnings
    from rotorjax.forces import FiniteJournalBearing
    kw = dict(radius=0.05, length=0.05, clearance=1e-4, viscosity=0.02)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        old = FiniteJournalBearing(0, maxiter=12, **kw)
    assert any(issubclass(x.category, DeprecationWarning) and "max_iter" in str(x.message) for x in w)
    new = FiniteJournalBearing(0, max_iter=12, **kw)
    assert old.max_iter == 12 and old.maxiter is None and old == new
