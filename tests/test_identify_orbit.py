"""Bearing identification from orbits (time samples): exact recovery, uncertainty, a nonlinear journal bearing
against its autodiff linearisation, file I/O and bad input, and the gradient of the loss.

Compile time dominates: the exact and the noisy fit share one problem layout (3 speeds x 400 samples x 6 probes,
16 coefficients), so the second reuses the compiled residual and Jacobian.
"""
import numpy as np
import jax
import pytest

import rotorjax as rj
from rotorjax import Forcing, InitialState, Newmark, SaveAt
from rotorjax.analysis.time import linearize_element, static_equilibrium
from rotorjax.analysis.time.transient import transient
from rotorjax.analysis.linear.unbalance import Unbalance
from rotorjax.design import (OrbitMeasurement, identify_bearings, identify_bearings_orbit, orbit_residuals,
                             read_orbit_csv, write_orbit_csv)
from rotorjax.design.identify import COEFFS
from rotorjax.forces import ShortJournalBearing

from helpers import STEEL

PROBES = ((0, "x"), (0, "y"), (3, "x"), (3, "y"), (6, "x"), (6, "y"))
SPEEDS = (150.0, 250.0, 400.0)            # rad/s: below, between and above the rigid-body modes (115-330 rad/s)
T = np.arange(400) * 1e-3                 # 0.4 s at 1 kHz; the slowest mode decays at 18 /s
SUB = 2                                   # Newmark steps per sample
SKIP = 100                                # the first 0.1 s are not fitted
UNB = (Unbalance(node=2, amount=1e-4, phase=0.0), Unbalance(node=4, amount=8e-5, phase=1.5))
DIRECT = ("kxx", "kyy", "cxx", "cyy")


def true_rotor():
    """0.9 m x 60 mm shaft in 6 elements, two disks, two bearings with cross-coupled stiffness and damping.

    Stable at every test speed (slowest decay rate 18 /s); the bearings take part in the rigid-body modes.
    """
    k, c = 5e5, 1500.0
    els = [rj.ShaftElement(L=0.15, outer_diameter=0.06, material=STEEL) for _ in range(6)]
    disks = [rj.Disk.from_geometry(2, STEEL, 0.05, 0.25, 0.06), rj.Disk.from_geometry(4, STEEL, 0.05, 0.3, 0.06)]
    brg = [rj.Bearing(0, kxx=k, kxy=0.15 * k, kyx=-0.1 * k, kyy=0.8 * k,
                      cxx=c, cxy=0.13 * c, cyx=-0.1 * c, cyy=0.8 * c),
           rj.Bearing(6, kxx=1.2 * k, kxy=0.1 * k, kyx=-0.12 * k, kyy=0.9 * k,
                      cxx=1.2 * c, cxy=0.1 * c, cyx=-0.07 * c, cyy=0.9 * c)]
    return rj.Rotor(els, disks=disks, bearings=brg)


@pytest.fixture(scope="module")
def rotor():
    return true_rotor()


@pytest.fixture(scope="module")
def clean(rotor):
    """Noise-free orbits from rest at the three speeds."""
    return [np.asarray(transient(rotor, T, speed=w, forcing=Forcing(unbalances=UNB), solver=Newmark(substeps=SUB),
                                 saveat=SaveAt(probes=PROBES)).q) for w in SPEEDS]


def measurements(q_list, sigma=None):
    return [OrbitMeasurement(t=T, speed=w, unbalances=UNB, probes=PROBES, values=q, sigma=s, t_skip=SKIP)
            for w, q, s in zip(SPEEDS, q_list, sigma or [None] * len(q_list))]


def start_50_percent_off(rotor):
    return {(b, c): 1.5 * float(rotor.bearings.row(b)[c]) for b in (0, 1) for c in COEFFS}


def truth(rotor, key):
    return float(rotor.bearings.row(key[0])[key[1]])


def test_noise_free_recovery_from_a_start_50_percent_off(rotor, clean):
    """All 16 coefficients from 50 % off: direct to 0.1 %, cross to 1 % (the issue's numbers; measured
    errors about 1e-11, 16 LM iterations)."""
    res = identify_bearings_orbit(rotor, measurements(clean), bearings=(0, 1), start=start_50_percent_off(rotor),
                                  substeps=SUB)
    for k, v in res.coefficients.items():
        tol = 1e-3 if k[1] in DIRECT else 1e-2
        assert abs(v - truth(rotor, k)) <= tol * abs(truth(rotor, k)), (k, v, truth(rotor, k))
    assert res.residual_rms < 1e-9 * np.max(np.abs(clean[0]))


def test_two_percent_noise_errors_within_reported_uncertainty(rotor, clean):
    """2 % white noise (of each probe's RMS) with its level given: every error (estimate - truth) is within
    3.5 reported standard deviations, the joint error is consistent with the covariance (Mahalanobis
    e^T Cov^-1 e below the 99.9 % point 39.25 of chi^2 with 16 degrees of freedom; measured 28.1 for this
    seed, 8.9-28.1 over seeds 0-7 with mean 16.1), the direct terms are resolved (std < 20 % of the value;
    measured 0.15-0.6 %) and the weighted cost is that of pure noise (N/2 for N residuals).

    The count of errors beyond 2 sigma is not asserted: the estimates are strongly correlated (stiffness with
    damping of the same bearing), so that count scatters widely (0 to 8 of 16 over seeds 0-7, 8 for this one)
    while the chi^2 above behaves as it should."""
    rng = np.random.default_rng(3)
    sig = [0.02 * np.sqrt(np.mean(q ** 2, axis=0)) for q in clean]
    noisy = [q + s * rng.standard_normal(q.shape) for q, s in zip(clean, sig)]
    res = identify_bearings_orbit(rotor, measurements(noisy, sig), bearings=(0, 1), start=start_50_percent_off(rotor),
                                  substeps=SUB)
    e = np.array([res.coefficients[k] - truth(rotor, k) for k in res.names])
    z = e / np.array([res.std[k] for k in res.names])
    assert np.all(np.abs(z) < 3.5), z
    assert float(e @ np.linalg.solve(res.covariance, e)) < 39.25
    for k in res.names:
        if k[1] in DIRECT:
            assert res.std[k] < 0.2 * truth(rotor, k), (k, res.std[k])
    n_res = len(SPEEDS) * (T.size - SKIP) * len(PROBES)
    assert 0.9 * (n_res - 16) / 2 < res.cost < 1.1 * n_res / 2


def test_journal_bearing_orbits_give_its_linearised_coefficients(rotor):
    """Bearing 1 replaced by a nonlinear short journal bearing under gravity at 300 rad/s: transients from
    the static equilibrium for two unbalance cases (same structure, one compiled run), fitted as deviations
    from the equilibrium by the linear model from rest. The 8 fitted coefficients equal the autodiff
    linearisation K = -dF/dd, C = -dF/dv at the equilibrium within the variation of the film coefficients
    over the orbit: the film force scales as h^-3 with minimum film h_min = c (1 - eps), so over an orbit of
    amplitude a they change by about 3 a / h_min relative (here a = 0.21 % of c, eps = 0.48: 1.2 %). Start
    40-50 % off the linearisation; measured errors: kxx 2e-7, kyy 0.13 %, cxx 0.10 %, cyy 0.18 %, cross terms
    0.09-0.35 % (cyx worst); they scale linearly with the unbalance (0.17 % at half, 0.70 % at twice)."""
    w, c = 300.0, 1e-4
    meas_rotor = rotor.with_bearing(1, **{k: 0.0 for k in COEFFS})
    jb = ShortJournalBearing(6, radius=0.03, length=0.03, clearance=c, viscosity=0.02)
    eq = static_equilibrium(meas_rotor, [jb], speed=w, gravity=9.81)
    d0 = np.asarray(eq.displacements[0])
    tangent = jax.jit(lambda d: linearize_element(jb.bind(meas_rotor), d, (0.0, 0.0), w))
    K, C = (np.asarray(a) for a in tangent(d0))
    lin = {f"{m}{a}{b}": X[i, j] for m, X in (("k", K), ("c", C))
           for i, a in enumerate("xy") for j, b in enumerate("xy")}
    idx = [meas_rotor.dof_index(n, d) for n, d in PROBES]
    me = 2e-5
    cases = ((Unbalance(2, me, 0.0), Unbalance(4, 0.0, 0.0)), (Unbalance(2, 0.0, 0.0), Unbalance(4, me, 1.5)))
    meas, amp = [], 0.0
    for ub in cases:
        res = transient(meas_rotor, T, speed=w, elements=[jb], forcing=Forcing(unbalances=ub, gravity=9.81),
                        solver=Newmark(substeps=SUB), saveat=SaveAt(probes=PROBES), initial=InitialState(q=eq.q))
        assert res.ok
        dd = np.asarray(res.displacements)[:, 0] - d0
        amp = max(amp, float(np.max(np.hypot(dd[:, 0], dd[:, 1]))))
        meas.append(OrbitMeasurement(t=T, speed=w, unbalances=ub, probes=PROBES,
                                     values=np.asarray(res.q) - np.asarray(eq.q)[idx]))
    eps = float(eq.eccentricity[0])
    assert 0.3 < eps < 0.7 and amp < 0.005 * c                 # a loaded bearing, a small orbit
    tol = 3.0 * amp / (c * (1.0 - eps))
    start = {(1, k): (1.5 if i % 2 else 0.6) * lin[k] for i, k in enumerate(COEFFS)}
    fit = identify_bearings_orbit(rotor.with_bearing(1, **{k: v for (_, k), v in start.items()}), meas,
                                  bearings=(1,), substeps=SUB)
    err = {k: abs(fit.coefficients[(1, k)] - lin[k]) / abs(lin[k]) for k in COEFFS}
    assert max(err.values()) < tol, (err, tol)


def test_csv_round_trip_and_bad_input(rotor, clean, tmp_path):
    m = measurements(clean)[0]
    for unit in ("s", "ms"):
        p = tmp_path / f"orbit_{unit}.csv"
        write_orbit_csv(p, m, unit=unit)
        back = read_orbit_csv(p, m.speed, m.unbalances, t_skip=SKIP)
        np.testing.assert_allclose(back.t, m.t, rtol=1e-15, atol=1e-18)
        np.testing.assert_array_equal(back.values, m.values)
        assert back.probes == m.probes and back.t_skip == SKIP
    assert read_orbit_csv(p, m.speed, m.unbalances, probes=[(6, "y"), (0, "x")]).probes == ((6, "y"), (0, "x"))
    bad = tmp_path / "bad.csv"
    for text, msg in (("t,x@3\n0,1e-6\n0.001,2e-6\n", r"the unit must be stated"),
                      ("t[s],x3\n0,1e-6\n0.001,2e-6\n", r"column 2 'x3' is not of the form"),
                      ("t[s],x@3,x@3\n0,1,1\n0.001,2,2\n", r"'x@3' appears twice"),
                      ("t[s],x@3\n0,1e-6\n0.001\n", r"line 3 has 1 values"),
                      ("t[s],x@3\n0,1e-6\n0.002,2e-6\n0.001,1e-6\n", r"strictly increasing; t\[2\]"),
                      ("t[ms],x@3\n0,1e-6\n1,abc\n", r"non-numeric")):
        bad.write_text(text)
        with pytest.raises(ValueError, match=msg):
            read_orbit_csv(bad, 100.0, ())
    bad.write_text("t[s],x@3\n0,1e-6\n0.001,2e-6\n")
    with pytest.raises(ValueError, match=r"missing column 'y@3'"):
        read_orbit_csv(bad, 100.0, (), probes=[(3, "x"), (3, "y")])
    ok = dict(t=T[:4], speed=100.0, unbalances=(), probes=((3, "x"),), values=np.zeros((4, 1)))
    for change, msg in ((dict(t=None), r"OrbitMeasurement\.t: expected a 1-D array"),
                        (dict(t=T[[0, 2, 1, 3]]), r"OrbitMeasurement\.t: times must be strictly increasing"),
                        (dict(t=np.array([0.0, 1.0, 3.0, 4.0])), r"OrbitMeasurement\.t: .*equally spaced"),
                        (dict(values=np.zeros((3, 1))), r"OrbitMeasurement\.values: shape \(3, 1\) does not match"),
                        (dict(probes=((3, "z"),)), r"OrbitMeasurement\.probes: dof must be 'x' or 'y', got 'z'"),
                        (dict(speed=[1.0, 2.0]), r"OrbitMeasurement\.speed: expected one constant speed"),
                        (dict(sigma=-1.0), r"OrbitMeasurement\.sigma: must be positive"),
                        (dict(t_skip=4), r"OrbitMeasurement\.t_skip: must be an integer in 0\.\.3")):
        with pytest.raises(ValueError, match=msg):
            OrbitMeasurement(**{**ok, **change})
    far = OrbitMeasurement(**{**ok, "probes": ((9, "x"),)})
    with pytest.raises(ValueError, match=r"measurements\[0\]: probes: probe at node 9 does not exist"):
        identify_bearings_orbit(rotor, [far])
    with pytest.raises(ValueError, match=r"identify_bearings_orbit\.bearings: bearing 5 does not exist"):
        identify_bearings(rotor, [m], bearings=(5,))          # identify_bearings dispatches orbit data
    with pytest.raises(ValueError, match=r"initial: use one of"):
        identify_bearings_orbit(rotor, [m], initial="steady")


def loss_kxy(k, model, meas):
    """The identification loss 1/2 |r|^2 as a function of kxy of bearing 0, the model from its equilibrium."""
    r = orbit_residuals(model.with_bearing(0, kxy=k), meas, substeps=SUB, initial="equilibrium")
    return 0.5 * jax.numpy.sum(r ** 2)


@pytest.fixture(scope="module")
def from_static_deflection(rotor):
    """A run at 250 rad/s under gravity from the static deflection K^-1 M r_g (numpy; 0.75 mm sag, 8 um orbit),
    and the compiled loss and gradient ``(k, model) -> (loss, d loss / d kxy)`` for it (shared by two tests)."""
    s = rj.assemble(rotor, 250.0)
    rg = np.zeros(rotor.n_dof)
    rg[[rotor.dof_index(n, "y") for n in range(rotor.n_nodes)]] = -9.81
    qs = np.linalg.solve(np.asarray(s.K), np.asarray(s.M) @ rg)
    q = transient(rotor, T, speed=250.0, forcing=Forcing(unbalances=UNB, gravity=9.81), solver=Newmark(substeps=SUB),
                  saveat=SaveAt(probes=PROBES), initial=InitialState(q=qs)).q
    m = OrbitMeasurement(t=T, speed=250.0, unbalances=UNB, probes=PROBES, values=np.asarray(q), sigma=1e-6,
                         gravity=9.81, t_skip=SKIP)
    return m, jax.jit(jax.value_and_grad(lambda k, model: loss_kxy(k, model, [m])))


def test_equilibrium_start_matches_a_run_from_the_static_deflection(rotor, from_static_deflection):
    """initial='equilibrium' starts the model at its static deflection under the measurement's gravity: the
    true model reproduces the run to 1e-12 m (measured about 1e-16 m) with sigma = 1 um."""
    m, loss_and_grad = from_static_deflection
    assert np.max(np.abs(m.values[:, 1])) > 5e-4                      # the sag is in the signal
    f, _ = loss_and_grad(truth(rotor, (0, "kxy")), rotor)
    assert np.sqrt(2.0 * float(f) / m.fitted.size) < 1e-6              # residual RMS [sigma] < 1e-12 m / 1 um


def test_loss_gradient_matches_central_differences(rotor, from_static_deflection):
    """d/d kxy of bearing 0 of 1/2 |r|^2 (reverse mode through the checkpointed Newmark scan and the static
    solve of the initial state) equals central differences (step 1e-4 of the value) to 1e-5, at a model
    10 % off in kxx (measured agreement 1e-9)."""
    _, loss_and_grad = from_static_deflection
    # a jax scalar like the rotor's own leaves: the same signature as in the test above, so no recompilation
    model = rotor.with_bearing(0, kxx=jax.numpy.asarray(np.float64(1.1 * truth(rotor, (0, "kxx")))))
    k0 = truth(rotor, (0, "kxy"))
    f0, g = loss_and_grad(k0, model)
    h = 1e-4 * abs(k0)
    fd = (float(loss_and_grad(k0 + h, model)[0]) - float(loss_and_grad(k0 - h, model)[0])) / (2 * h)
    assert float(g) == pytest.approx(fd, rel=1e-5)
    assert abs(float(g)) > 1e-3 * float(f0) / abs(k0)            # not a stationary point
