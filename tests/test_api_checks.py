"""Industry checks: API 684 / API 617 unbalance-response rules and API 617 Level I stability screening,
each formula against hand-computed numbers."""
import math

import numpy as np
import pytest

import rotorjax as rj
from rotorjax.design.api617 import csr_boundary, level1_criteria, level1_screening, wachel_cross_coupling
from rotorjax.design.api684 import (CLEARANCE_FRACTION, api684_report, required_margin, standard_unbalance,
                                    unbalance_placement)

from helpers import compressor

RPM = math.pi / 30


# ------------------------------------------------------------------ API 684 / 617 unbalance rules
def test_standard_unbalance_4w_over_n_in_both_unit_systems():
    # SI form: U = 6350 W / N g mm; 1000 kg at 10,000 rpm -> 635 g mm = 6.35e-4 kg m
    assert standard_unbalance(1000.0, 10000 * RPM) == pytest.approx(6.35e-4, rel=1e-12)
    # US form: U = 4 W / N oz-in with W in lb; the same rotor: 2204.62 lb -> 0.881849 oz-in -> 635.0 g mm
    w_lb = 1000.0 / 0.45359237
    u_ozin = 4.0 * w_lb / 10000.0
    assert u_ozin * 28.349523125 * 25.4 * 1e-6 == pytest.approx(standard_unbalance(1000.0, 10000 * RPM), rel=2e-4)
    with pytest.raises(ValueError, match="weight"):
        standard_unbalance(0.0, 100.0)
    with pytest.raises(ValueError, match="speed"):
        standard_unbalance(10.0, -1.0)


@pytest.mark.parametrize("af, below, above", [
    (2.0, 0.0, 0.0),                      # AF < 2.5: critically damped, no margin required
    (2.5, 0.0, 10.0),                     # 17 (1 - 1/1) = 0
    (3.5, 8.5, 18.5),                     # 17 (1 - 1/2) = 8.5; 10 + 8.5
    (6.5, 13.6, 23.6),                    # 17 (1 - 1/5) = 13.6
    (20.0, 16.0, 26.0),                   # 17 (1 - 1/18.5) = 16.08 -> capped at 16 / 26
])
def test_required_separation_margins(af, below, above):
    assert required_margin(af, "below") == pytest.approx(below, abs=1e-12)
    assert required_margin(af, "above") == pytest.approx(above, abs=1e-12)
    assert required_margin(None) is None
    with pytest.raises(ValueError, match="side"):
        required_margin(3.0, "inside")


@pytest.fixture(scope="module")
def rotor():
    return compressor(6, cxx=300.0)


@pytest.fixture(scope="module")
def sweep(rotor):
    w = np.linspace(50.0, 1200.0, 241)
    return rj.unbalance_response(rotor, w, [rj.Unbalance(node=3, amount=1e-4)])


def test_placement_at_the_largest_deflection_of_each_mode(rotor):
    m = rj.modal(rotor, 800.0, 8)
    u = unbalance_placement(rotor, m, 800.0, modes=(0, 4))
    shape = np.asarray(m.modes)
    for un, j in zip(u, (0, 4)):
        amp = [sum(abs(shape[rotor.dof_index(n, d), j]) for d in "xy") for n in range(rotor.n_nodes)]
        assert un.node == int(np.argmax(amp))
        assert float(un.amount) == pytest.approx(6350e-6 * float(rotor.mass) / (800.0 / RPM))


def test_api684_report_margins_and_close_clearance(sweep):
    lo, hi = 400.0, 600.0
    rep = api684_report(sweep, 3, (lo, hi), clearances={3: 1e-4, 1: 1.0})
    assert rep.peaks
    for p, side, req in rep.peaks:
        if side == "below":
            assert p.margin == pytest.approx(100 * (lo - p.speed) / lo)
        elif side == "above":
            assert p.margin == pytest.approx(100 * (p.speed - hi) / hi)
        assert req == (None if side == "inside" else required_margin(p.af, side))
    c3, c1 = rep.clearances
    pp = 2 * np.asarray(sweep.amplitude(3, "major"))
    top = max([pp.max()] + [2 * p.amplitude for p in rj.peaks(sweep, 3)])     # refined peaks count too
    assert c3.response == pytest.approx(top) and c3.response >= pp.max()
    assert c3.limit == pytest.approx(CLEARANCE_FRACTION * 1e-4)
    assert c3.ok == (top <= 0.75e-4) and c1.ok
    text = rep.table()
    assert "API 684" in text and "75%" in text


# ------------------------------------------------------------------ API 617 Level I
def test_wachel_formula_against_hand_numbers_and_ross_example():
    # ROSS 3.1 Report.stability_level_1 docstring example: 2 stages, 10 kW each, D 0.35 m, H 0.08 m, 1000 rpm,
    # density ratios 1.11 and 1.14 -> Q_A = 23022.32142857143 N/m
    q = wachel_cross_coupling([10e3, 10e3], 1000.0, [0.35, 0.35], [0.08, 0.08], [1.11, 1.14])
    assert q.sum() == pytest.approx(23022.32142857143, rel=1e-13)
    # hand: 3 * 9.55 * 10000 * 1.11 / (0.35 * 0.08 * 1000) = 11357.68 N/m
    assert q[0] == pytest.approx(3 * 9.55 * 10000 * 1.11 / 28.0, rel=1e-14)
    # the torque form: B T / (D H) with T = 9.55 P / N (Alford with Wachel's B = 3)
    T = 9.55 * 10e3 / 1000.0
    assert q[0] / 1.11 == pytest.approx(3 * T / (0.35 * 0.08), rel=1e-14)
    # turbine: B = 1.5, no density ratio
    qt = wachel_cross_coupling(10e3, 1000.0, 0.35, 0.08, 5.0, machine="turbine")
    assert qt[0] == pytest.approx(q[0] / 1.11 / 2, rel=1e-14)
    with pytest.raises(ValueError, match="width"):
        wachel_cross_coupling(10e3, 1000.0, 0.35, -0.08)


def test_level1_criteria_and_csr_chart():
    assert csr_boundary(10.0) == 2.5 and csr_boundary(40.0) == pytest.approx(2.69 - 0.46)
    assert csr_boundary(60.0) == pytest.approx(2.0) and csr_boundary(80.0) == 0.0
    assert level1_criteria(5e5, 1e5, 0.3) == (False, [])
    req, why = level1_criteria(1.5e5, 1e5, 0.3)
    assert req and "Q_0/Q_A = 1.5 < 2" in why[0]
    assert level1_criteria(5e5, 1e5, 0.05)[0]                       # log dec at Q_A below 0.1
    assert level1_criteria(5e5, 1e5, 0.3, csr=2.6, density=10.0)[0]   # region B
    assert not level1_criteria(5e5, 1e5, 0.3, csr=2.4, density=10.0)[0]
    assert not level1_criteria(12e5, 1e5, 0.3, csr=2.6, density=10.0)[0]   # ratio >= 10: chart not used
    assert not level1_criteria(1.5e5, 1e5, 0.3, machine="turbine")[0]      # turbines: log dec only


@pytest.mark.slow
def test_level1_screening_log_dec_curve_q0_and_plot(rotor):
    import matplotlib
    matplotlib.use("Agg")
    speed = 600.0
    q_stage = wachel_cross_coupling([40e3, 60e3], speed / RPM, [0.28, 0.35], [0.02, 0.02], [1.1, 1.2])
    res = level1_screening(rotor, speed, nodes=(2, 4), stage_q=q_stage, n_points=6)
    assert res.q_a == pytest.approx(q_stage.sum()) and res.q[-1] == pytest.approx(10 * res.q_a)
    # the log dec falls with applied cross-coupling and is zero at Q_0
    assert np.all(np.diff(res.log_dec) < 0)
    model = rj.design.add_leakage(rotor, (2, 4), weights=q_stage / q_stage.sum())
    ld0 = rj.modal(model.at(res.q_0), speed, 12)
    fwd = [j for j in range(12) if float(ld0.whirl_ratio[j]) > 0 and float(ld0.wd[j]) > 0][0]
    assert abs(float(ld0.log_dec[fwd])) < 1e-6
    # log dec at Q_A between the curve's neighbours; the criteria as level1_criteria says
    assert res.log_dec[0] > res.log_dec_a > res.log_dec[1]
    assert res.level2_required == level1_criteria(res.q_0, res.q_a, res.log_dec_a)[0]
    assert "Q_0/Q_A" in res.table()
    ax = res.plot()
    (qa,) = [ln for ln in ax.get_lines() if ln.get_gid() == "level1-qa"]
    (q0,) = [ln for ln in ax.get_lines() if ln.get_gid() == "level1-q0"]
    assert qa.get_xdata()[0] == pytest.approx(1e-3 * res.q_a) and q0.get_xdata()[0] == pytest.approx(1e-3 * res.q_0)
    with pytest.raises(ValueError, match="stage_q"):
        level1_screening(rotor, speed, nodes=(2, 4), stage_q=[1.0])
