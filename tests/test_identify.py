"""Bearing identification from synthetic unbalance responses: exact recovery, uncertainty, file I/O."""
import numpy as np
import pytest

import rotorjax as rj
from rotorjax.analysis.linear.forced import unbalance_response
from rotorjax.analysis.linear.unbalance import Unbalance
from rotorjax.design.identify import (COEFFS, UnbalanceMeasurement, identify_bearings, read_unbalance_csv,
                                      write_unbalance_csv)

from helpers import STEEL

PROBES = ((0, "x"), (0, "y"), (3, "x"), (3, "y"), (6, "x"), (6, "y"))
SPEEDS = np.linspace(200.0, 900.0, 5)
CASES = ([Unbalance(node=2, amount=1e-4, phase=0.0)], [Unbalance(node=4, amount=1e-4, phase=1.5)])


def true_rotor():
    els = [rj.ShaftElement(L=0.25, outer_diameter=0.05, material=STEEL) for _ in range(6)]
    disks = [rj.Disk.from_geometry(2, STEEL, 0.07, 0.28, 0.05), rj.Disk.from_geometry(4, STEEL, 0.07, 0.35, 0.05)]
    brg = [rj.Bearing(0, kxx=1e6, kxy=2e5, kyx=-1e5, kyy=8e5, cxx=300.0, cxy=50.0, cyx=-30.0, cyy=250.0),
           rj.Bearing(6, kxx=1.2e6, kxy=1.5e5, kyx=-2e5, kyy=9e5, cxx=350.0, cxy=40.0, cyx=-20.0, cyy=280.0)]
    return rj.Rotor(els, disks=disks, bearings=brg)


def measure(rotor, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for ub in CASES:
        H = np.asarray(unbalance_response(rotor, SPEEDS, ub).response)[:, [rotor.dof_index(n, d) for n, d in PROBES]]
        sigma = None
        if noise:
            sigma = noise * np.sqrt(np.mean(np.abs(H) ** 2, axis=0))[None, :] * np.ones_like(H.real)
            H = H + sigma * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape))
        out.append(UnbalanceMeasurement(speeds=SPEEDS, unbalances=tuple(ub), probes=PROBES, values=H, sigma=sigma))
    return out


@pytest.fixture(scope="module")
def rotor():
    return true_rotor()


def start_50_percent_off(rotor):
    return {(b, c): 1.5 * float(rotor.bearings.row(b)[c]) for b in (0, 1) for c in COEFFS}


def test_noise_free_recovery_from_a_start_50_percent_off(rotor):
    res = identify_bearings(rotor, measure(rotor), bearings=(0, 1), start=start_50_percent_off(rotor))
    for (b, c), v in res.coefficients.items():
        truth = float(rotor.bearings.row(b)[c])
        tol = 1e-3 if c in ("kxx", "kyy", "cxx", "cyy") else 1e-2       # the 0.1 % / 1 %
        assert abs(v - truth) <= tol * abs(truth), (b, c, v, truth)
    assert res.residual_rms < 1e-12 * np.max(np.abs(measure(rotor)[0].values))


def test_two_percent_noise_errors_within_reported_uncertainty(rotor):
    res = identify_bearings(rotor, measure(rotor, noise=0.02, seed=1), bearings=(0, 1),
                            start=start_50_percent_off(rotor))
    z = np.array([(res.coefficients[k] - float(rotor.bearings.row(k[0])[k[1]])) / res.std[k] for k in res.names])
    # with the known noise level the normalised errors are N(0, 1): at most 2 of 16 beyond 2 sigma
    # (expected 0.7), none beyond 3.5 sigma, and their spread is consistent with unit variance
    assert np.sum(np.abs(z) > 2.0) <= 2 and np.all(np.abs(z) < 3.5)
    assert 0.4 < np.sqrt(np.mean(z**2)) < 1.6
    # the residual of a correct model is noise: weighted cost ~ N/2 for N real residuals
    n_res = 2 * 2 * len(SPEEDS) * len(PROBES)
    assert 0.6 * (n_res - 16) / 2 < res.cost < 1.5 * n_res / 2


def test_optax_solver_on_a_smaller_problem(rotor):
    res = identify_bearings(rotor, measure(rotor), bearings=(0,), coefficients=("kxx", "kyy"),
                            start={(0, "kxx"): 1.5e6, (0, "kyy"): 1.2e6}, method="optax", max_iter=400)
    assert res.coefficients[(0, "kxx")] == pytest.approx(1e6, rel=1e-3)
    assert res.coefficients[(0, "kyy")] == pytest.approx(8e5, rel=1e-3)


def test_csv_round_trip_and_errors(rotor, tmp_path):
    m = measure(rotor)[0]
    p = tmp_path / "run1.csv"
    write_unbalance_csv(p, m, unit="rpm")
    back = read_unbalance_csv(p, m.unbalances)
    np.testing.assert_allclose(back.speeds, m.speeds, rtol=1e-15)
    np.testing.assert_allclose(back.values, m.values, rtol=1e-15)
    assert back.probes == m.probes
    bad = tmp_path / "bad.csv"
    bad.write_text("speed[rpm],x@3.re\n1000,1e-6\n")
    with pytest.raises(ValueError, match=r"missing column 'x@3\.im'"):
        read_unbalance_csv(bad, m.unbalances)
    bad.write_text("speed,x@3.re,x@3.im\n1000,1e-6,0\n")
    with pytest.raises(ValueError, match=r"the unit must be stated"):
        read_unbalance_csv(bad, m.unbalances)
    bad.write_text("speed[rpm],x@9.re,x@9.im\n1000,1e-6,0\n")
    with pytest.raises(ValueError, match=r"probe at node 9 does not exist"):
        identify_bearings(rotor, [read_unbalance_csv(bad, m.unbalances)], bearings=(0,))
    with pytest.raises(ValueError, match=r"bearing 5 does not exist"):
        identify_bearings(rotor, [m], bearings=(5,))
