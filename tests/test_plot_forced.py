"""rotorjax.plot.forced: the plotted data are the result arrays (read back from the Axes)."""
import math

import numpy as np
import pytest
import scipy.linalg

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import rotorjax as rj  # noqa: E402
from rotorjax.analysis.linear.critical import CriticalSpeed  # noqa: E402
from rotorjax.analysis.linear.forced import frequency_response, unbalance_response  # noqa: E402
from helpers import lines  # noqa: E402
from rotorjax.analysis.linear.unbalance import Unbalance, peaks  # noqa: E402
from rotorjax.plot.forced import plot_bode, plot_frf, plot_orbit, plot_polar  # noqa: E402

from helpers import compressor  # noqa: E402

RPM = 60.0 / (2.0 * math.pi)


@pytest.fixture(scope="module")
def rotor():
    return compressor(6, cxx=150.0, kxy=5e4, kyx=-5e4)


@pytest.fixture(scope="module")
def res(rotor):
    speeds = np.linspace(0.0, 1100.0, 221)
    ub = [Unbalance(node=2, amount=1e-4), Unbalance(node=4, amount=1e-4, phase=2.0)]
    return unbalance_response(rotor, speeds, ub)


@pytest.fixture(scope="module")
def frf(rotor):
    return frequency_response(rotor, 300.0, np.linspace(5.0, 1500.0, 300), [(2, "x"), (4, "y")], [(2, "x"), (4, "x")])



def test_bode_amplitude_phase_critical_operating_and_peaks(res, tmp_path):
    crit = [CriticalSpeed(1.0, 0, 1, 420.0, 420.0, 0.1, 0.01), CriticalSpeed(1.0, 1, -1, 380.0, 380.0, 0.1, 0.01),
            CriticalSpeed(2.0, 1, 1, 200.0, 400.0, 0.1, 0.01)]          # the 2X entry is not drawn
    op = (600.0, 800.0)
    ax_a, ax_p = plot_bode(res, 4, "major", critical=crit, operating=op, peaks=True)
    (amp,) = lines(ax_a, "amplitude")
    np.testing.assert_allclose(amp.get_xdata(), np.asarray(res.speeds) * RPM, rtol=1e-12)
    a = np.asarray(res.major[:, 4]) * 1e6
    np.testing.assert_allclose(np.asarray(amp.get_ydata())[1:], a[1:], rtol=1e-12)   # W = 0 is masked (log axis)
    assert ax_a.get_yscale() == "log"
    # phase panel: lag of x and y, unwrapped, in degrees
    (px,) = lines(ax_p, "phase-x")
    lag = np.asarray(px.get_ydata())[1:]
    ref = -np.unwrap(np.angle(np.asarray(res.x[1:, 4])))
    np.testing.assert_allclose(np.radians(lag) - ref, np.round((np.radians(lag) - ref)[0] / (2 * np.pi)) * 2 * np.pi,
                               atol=1e-9)
    assert len(lines(ax_p, "phase-y")) == 1
    # critical speeds: 1X entries only, at their speed in rpm
    xs = sorted({round(float(ln.get_xdata()[0]), 6) for ln in lines(ax_a, "critical")})
    assert xs == pytest.approx(sorted([420.0 * RPM, 380.0 * RPM]))
    spans = [p for p in ax_a.patches if p.get_gid() == "operating"]
    assert len(spans) == 1
    # peak markers at the peaks of rj.peaks, with the table listing AF and margins
    pk = peaks(res, 4, "major", operating=op)
    (mk,) = lines(ax_a, "peak")
    np.testing.assert_allclose(mk.get_xdata(), [p.speed * RPM for p in pk], rtol=1e-12)
    table = [t for t in ax_a.texts if t.get_gid() == "peak-table"][0].get_text()
    assert f"AF {pk[0].af:.3g}" in table and "SM" in table
    f = tmp_path / "bode.png"
    ax_a.figure.savefig(f, dpi=60)
    assert f.stat().st_size > 5000


def test_bode_single_axes_linear_probe_and_singular_marks(rotor):
    fig, ax = plt.subplots()
    r0 = compressor(6)                                          # undamped
    sy = rj.assemble(r0)                                        # synchronous: (K - W^2 (M - iG)) phi = 0
    M, G, K = (np.asarray(a) for a in (sy.M, sy.G, sy.K))
    nu = scipy.linalg.eigh(M - 1j * G, K, eigvals_only=True)       # nu = 1 / W^2 (K positive definite)
    s = np.sort(1.0 / np.sqrt(nu[nu > 0]))
    res0 = unbalance_response(r0, np.array([0.5 * float(s[0]), float(s[0]), 500.0]), Unbalance(node=2, amount=1e-4))
    assert bool(res0.singular[1])
    out = plot_bode(res0, 2, math.pi / 4, ax=ax, log=False, length_unit="mm")
    assert out == (ax, None)
    (amp,) = lines(ax, "amplitude")
    ref = np.abs((np.asarray(res0.x[:, 2]) + np.asarray(res0.y[:, 2])) / math.sqrt(2)) * 1e3
    y = np.asarray(amp.get_ydata())
    np.testing.assert_allclose(y[[0, 2]], ref[[0, 2]], rtol=1e-12)
    assert np.isnan(y[1])                                       # singular point not drawn as a number ...
    (sg,) = lines(ax, "singular")                               # ... but marked
    assert sg.get_xdata()[0] == pytest.approx(float(s[0]) * RPM)


def test_polar_plot_is_the_complex_amplitude(res):
    ax = plot_polar(res, 2, "y", unit="rad/s")
    (ln,) = lines(ax, "polar")
    z = np.asarray(res.y[:, 2]) * 1e6
    np.testing.assert_allclose(ln.get_xdata(), z.real, rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(ln.get_ydata(), -z.imag, rtol=1e-12, atol=1e-300)
    assert any(t.get_gid() == "polar-label" for t in ax.texts)
    with pytest.raises(ValueError, match="orbit measure"):
        plot_polar(res, 2, "major")


def test_orbit_plot_ellipses_and_keyphasor(res):
    W = 520.0
    ax = plot_orbit(res, W, nodes=[0, 2, 4])
    i = res.index(W)
    for n in (0, 2, 4):
        (ln,) = lines(ax, f"orbit{n}")
        r = np.hypot(ln.get_xdata(), ln.get_ydata())
        assert r.max() == pytest.approx(float(res.major[i, n]) * 1e6, rel=1e-3)
        (kp,) = lines(ax, f"keyphasor{n}")
        assert kp.get_xdata()[0] == pytest.approx(float(np.real(res.x[i, n])) * 1e6, rel=1e-12)
        assert kp.get_ydata()[0] == pytest.approx(float(np.real(res.y[i, n])) * 1e6, rel=1e-12)
        assert ("forward" if int(res.whirl[i, n]) == 1 else "backward") in ln.get_label()
    with pytest.raises(ValueError, match="does not exist"):
        plot_orbit(res, W, nodes=[99])


def test_frf_plot_magnitude_and_wrapped_phase(frf):
    ax_m, ax_p = plot_frf(frf, unit="rad/s")
    pairs = [(o, i) for i in frf.inputs for o in frf.outputs]
    for k, (o, i) in enumerate(pairs):
        (ln,) = lines(ax_m, f"frf{k}")
        np.testing.assert_allclose(ln.get_ydata(), np.abs(frf.get(o, i)), rtol=1e-12)
        (ph,) = lines(ax_p, f"frf-phase{k}")
        y = np.asarray(ph.get_ydata())
        fin = y[np.isfinite(y)]
        assert fin.min() >= -180.0 and fin.max() <= 180.0
        np.testing.assert_allclose(np.sort(fin), np.sort(np.degrees(np.angle(frf.get(o, i)))), rtol=1e-12)
    assert ax_m.get_yscale() == "log"


def test_result_plot_methods(res, frf):
    fig, (a1, a2) = plt.subplots(2, 1)
    assert res.plot(2, "x", ax=(a1, a2)) == (a1, a2)
    fig, ax = plt.subplots()
    assert res.plot_polar(2, "x", ax=ax) is ax
    fig, ax = plt.subplots()
    assert res.plot_orbit(400.0, ax=ax) is ax
    # default orbit nodes: disks and bearings
    assert {ln.get_gid() for ln in ax.get_lines() if str(ln.get_gid()).startswith("orbit")} == \
        {"orbit0", "orbit2", "orbit4", "orbit6"}
    fig, ax = plt.subplots()
    assert frf.plot(ax=ax, phase=False) == (ax, None)
