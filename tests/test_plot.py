"""rotorjax.plot: the plotted data are the result arrays (read back from the Axes)."""
import subprocess
import sys

import numpy as np
import pytest

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import jax.numpy as jnp  # noqa: E402

import rotorjax as rj  # noqa: E402
from rotorjax.units import from_rads  # noqa: E402
from rotorjax.plot import (node_amplitudes, plot_campbell, plot_campbell_log_dec,  # noqa: E402
                           plot_critical_speed_map, plot_mode_shape)
from rotorjax.plot._style import WHIRL_STYLE, whirl_runs as _whirl_runs  # noqa: E402
from helpers import lines  # noqa: E402

STEEL = rj.Material(E=211e9, rho=7810, nu=0.3)


def _rotor():
    els = [rj.ShaftElement(L=0.25, outer_diameter=0.05, material=STEEL) for _ in range(6)]
    return rj.Rotor(els, disks=[rj.Disk.from_geometry(2, STEEL, 0.07, 0.28), rj.Disk.from_geometry(4, STEEL, 0.07, 0.35)],
                    bearings=[rj.Bearing(0, kxx=1e6, kyy=8e5, cxx=50.0), rj.Bearing(6, kxx=1e6, kyy=8e5, cxx=50.0)],
)


@pytest.fixture(scope="module")
def rotor():
    return _rotor()


def _grid_crossings(res, harmonics):
    """CriticalSpeed entries at the grid crossings of wd with k * speed (linear interpolation).

    The plots only read ``result.critical``; interpolated crossings keep this test free of the
    (slow to compile) Newton refinement of :func:`rotorjax.critical_speeds`.
    """
    sp, wd = np.asarray(res.speeds), np.asarray(res.wd)
    out = []
    for k in harmonics:
        g = wd - k * sp[:, None]
        for j in range(wd.shape[1]):
            for i in np.flatnonzero(np.sign(g[:-1, j]) != np.sign(g[1:, j])):
                t = g[i, j] / (g[i, j] - g[i + 1, j])
                s = sp[i] + t * (sp[i + 1] - sp[i])
                out.append(rj.CriticalSpeed(harmonic=float(k), mode=j, whirl=int(res.whirl[i + 1, j]), speed=float(s),
                                            frequency=float(k * s), log_dec=float(res.log_dec[i, j]),
                                            damping_ratio=float(res.damping_ratio[i, j])))
    return tuple(sorted(out, key=lambda c: c.speed))


@pytest.fixture(scope="module")
def camp(rotor):
    res = rj.campbell(rotor, jnp.linspace(0.0, 1000.0, 41), n_modes=4)
    return res.replace(critical=_grid_crossings(res, (1, 2)))


@pytest.fixture(scope="module")
def modal(camp):
    """The modes at 500 rad/s, taken from the Campbell sweep (saves compiling :func:`rotorjax.modal`)."""
    i = int(np.flatnonzero(np.asarray(camp.speeds) == 500.0)[0])
    row = {f: np.asarray(getattr(camp, f))[i] for f in ("eigenvalues", "wd", "wn", "damping_ratio", "log_dec",
                                                        "whirl", "whirl_ratio")}
    return rj.ModalResult(speed=np.asarray(camp.speeds)[i], modes=np.asarray(camp.modes)[i],
                          valid=np.ones(row["wd"].shape, bool), topology=camp.topology, **row)


@pytest.fixture(scope="module")
def ucs(rotor):
    return rj.critical_speed_map(rotor, jnp.logspace(5, 9, 12), n_modes=4)


def curve(ax, gid):
    """Concatenate the pieces of a curve drawn in runs (consecutive pieces share one point)."""
    pieces = lines(ax, gid)
    assert pieces, gid
    xs = [np.asarray(pieces[0].get_xdata(), float)] + [np.asarray(p.get_xdata(), float)[1:] for p in pieces[1:]]
    ys = [np.asarray(pieces[0].get_ydata(), float)] + [np.asarray(p.get_ydata(), float)[1:] for p in pieces[1:]]
    return np.concatenate(xs), np.concatenate(ys), pieces


def texts(ax, gid):
    return [c for c in ax.get_children() if isinstance(c, matplotlib.text.Text) and c.get_gid() == gid]


# ------------------------------------------------------------------ import
def test_import_rotorjax_does_not_import_matplotlib():
    code = "import sys, rotorjax; assert 'matplotlib' not in sys.modules, 'matplotlib imported'"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_whirl_runs_join():
    assert _whirl_runs([1, 1, -1, -1, -1, 0]) == [(0, 2, 1), (2, 5, -1), (5, 5, 0)]
    assert _whirl_runs([-1, -1]) == [(0, 1, -1)]


# --------------------------------------------------------------- Campbell
def test_campbell_mode_curves_are_wd(camp):
    ax = plot_campbell(camp)
    x_ref = from_rads(np.asarray(camp.speeds), "rpm")
    wd, whirl = np.asarray(camp.wd), np.asarray(camp.whirl)
    for j in range(wd.shape[1]):
        x, y, pieces = curve(ax, f"mode{j}")
        np.testing.assert_allclose(x, x_ref, rtol=1e-13)
        np.testing.assert_allclose(y, from_rads(wd[:, j], "Hz"), rtol=1e-13)
        # each piece is styled by the whirl of its first point
        start = 0
        for p in pieces:
            w = int(whirl[start, j])
            assert matplotlib.colors.same_color(p.get_color(), WHIRL_STYLE[w]["color"])
            start += len(p.get_xdata()) - 1
    assert not lines(ax, "mode4")
    assert ax.get_xlabel() == "Rotor speed [rpm]"
    assert ax.get_ylabel() == "Damped natural frequency [Hz]"
    # y from 0 to a bit above the largest plotted frequency
    top = from_rads(wd.max(), "Hz")
    lo, hi = ax.get_ylim()
    assert lo == 0.0 and top < hi <= 1.1 * top
    np.testing.assert_allclose(ax.get_xlim(), [x_ref[0], x_ref[-1]])
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "Forward whirl" in labels and "Backward whirl" in labels and "Critical speed" in labels


def test_campbell_excitation_lines(camp):
    ax = plot_campbell(camp, harmonics=(1, 2, 0.5))
    for k in (1, 2, 0.5):
        (ln,) = lines(ax, f"harmonic{k:g}")
        x, y = np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)
        np.testing.assert_allclose(y, k * x / 60.0, rtol=1e-13)     # rpm -> Hz
        (lab,) = texts(ax, f"harmonic{k:g}-label")
        assert lab.get_text() == f"{k:g}X"
    assert [t.get_text() for t in (texts(ax, "harmonic1-label") + texts(ax, "harmonic0.5-label"))] == ["1X", "0.5X"]
    # the 1X line passes through (s, s/60) for any speed s in rpm
    (ln,) = lines(ax, "harmonic1")
    s = 1234.5
    np.testing.assert_allclose(np.interp(s, ln.get_xdata(), ln.get_ydata()), s / 60.0, rtol=1e-12)
    # same units on both axes: the 1X line is the diagonal
    ax2 = plot_campbell(camp, harmonics=(1,), unit="rad/s", freq_unit="rad/s")
    (ln,) = lines(ax2, "harmonic1")
    np.testing.assert_allclose(ln.get_ydata(), ln.get_xdata(), rtol=1e-13)
    assert ax2.get_xlabel() == "Rotor speed [rad/s]"


def test_campbell_critical_markers(camp):
    assert {c.harmonic for c in camp.critical} == {1.0, 2.0}
    ax = plot_campbell(camp, harmonics=(1,))
    (mk,) = lines(ax, "critical")
    crit = [c for c in camp.critical if c.harmonic == 1.0]
    np.testing.assert_allclose(mk.get_xdata(), [from_rads(c.speed, "rpm") for c in crit], rtol=1e-13)
    np.testing.assert_allclose(mk.get_ydata(), [from_rads(c.frequency, "Hz") for c in crit], rtol=1e-13)
    # 1X criticals lie on the 1X line: frequency [Hz] = speed [rpm] / 60
    np.testing.assert_allclose(mk.get_ydata(), np.asarray(mk.get_xdata()) / 60.0, rtol=1e-8)
    # annotated with their speed (coinciding markers share one label)
    shown = " / ".join(t.get_text() for t in texts(ax, "critical-label")).replace(",", "")
    for c in crit:
        v = from_rads(c.speed, "rpm")
        assert (f"{v:.0f}" if v >= 1000 else f"{v:.3g}") in shown
    # both harmonics
    ax = plot_campbell(camp, harmonics=(1, 2), annotate=False)
    (mk,) = lines(ax, "critical")
    assert len(mk.get_xdata()) == len(camp.critical)
    assert not texts(ax, "critical-label")
    # no harmonics: no excitation lines, no markers
    ax = plot_campbell(camp, harmonics=())
    assert not lines(ax, "critical") and not lines(ax, "harmonic1")


def test_campbell_unstable_points_and_n_modes(camp):
    lam = np.array(camp.eigenvalues)
    sp = np.asarray(camp.speeds)
    # make mode 1 unstable above 600 rad/s (plotting reads only the arrays)
    lam[:, 1] = np.where(sp > 600.0, 3.0 + 1j * lam[:, 1].imag, lam[:, 1])
    res = camp.replace(eigenvalues=jnp.asarray(lam))
    ax = plot_campbell(res, n_modes=2)
    assert lines(ax, "mode1") and not lines(ax, "mode2")
    (band,) = lines(ax, "unstable")
    np.testing.assert_allclose(band.get_xdata(), from_rads(sp[sp > 600.0], "rpm"), rtol=1e-13)
    np.testing.assert_allclose(band.get_ydata(), from_rads(np.asarray(camp.wd)[sp > 600.0, 1], "Hz"), rtol=1e-13)
    assert "Unstable (Re λ > 0)" in [t.get_text() for t in ax.get_legend().get_texts()]
    assert not lines(plot_campbell(camp), "unstable")
    # round-off positive real parts of a conservative rotor are not flagged
    lam0 = np.array(camp.eigenvalues)
    noisy = camp.replace(eigenvalues=jnp.asarray(1e-12 * np.abs(lam0) + 1j * lam0.imag))
    assert not noisy.unstable.any() and not lines(plot_campbell(noisy), "unstable")


def test_campbell_log_dec(camp):
    ax = plot_campbell_log_dec(camp, unit="Hz")
    ld = np.asarray(camp.log_dec)
    for j in range(ld.shape[1]):
        (ln,) = lines(ax, f"mode{j}")
        np.testing.assert_allclose(ln.get_xdata(), from_rads(np.asarray(camp.speeds), "Hz"), rtol=1e-13)
        np.testing.assert_allclose(ln.get_ydata(), ld[:, j], rtol=1e-13)
    (zero,) = lines(ax, "zero")
    assert np.all(np.asarray(zero.get_ydata()) == 0.0)
    (region,) = [p for p in ax.patches if p.get_gid() == "unstable-region"]
    y0, y1 = sorted([region.get_y(), region.get_y() + region.get_height()])   # axhspan: a Rectangle
    lo, hi = ax.get_ylim()
    assert lo < 0.0 < hi and y1 == 0.0 and y0 <= lo
    assert ax.get_xlabel() == "Rotor speed [Hz]"


def test_result_plot_methods_use_given_axes(camp, modal, ucs):
    fig, ax = plt.subplots()
    assert camp.plot(harmonics=(1,), ax=ax) is ax
    assert len(lines(ax, "critical")[0].get_xdata()) == sum(c.harmonic == 1.0 for c in camp.critical)
    fig, ax = plt.subplots()
    assert ucs.plot(unit="Hz", ax=ax) is ax
    assert ax.get_ylabel() == "Critical speed [Hz]"
    fig = plt.figure()
    ax3 = fig.add_subplot(projection="3d")
    assert modal.plot(1, ax=ax3) is ax3
    with pytest.raises(ValueError, match="3-D"):
        plot_mode_shape(modal, 0, ax=plt.subplots()[1])
    with pytest.raises(ValueError, match="unit"):
        plot_campbell(camp, unit="furlongs")


# ------------------------------------------------------------- mode shape
def test_mode_shape_orbits_match_shape(rotor, modal):
    n_pts = 721
    j = 3
    ax = plot_mode_shape(modal, j, n_points=n_pts, normalize=False)
    v = np.asarray(modal.modes)[:, j]
    z = np.asarray(rotor.nodes_pos)
    for k in range(rotor.n_nodes):
        X, Y = v[rotor.dof_index(k, "x")], v[rotor.dof_index(k, "y")]
        (orb,) = lines(ax, f"orbit{k}")
        za, xa, ya = (np.asarray(a, float) for a in orb.get_data_3d())
        assert len(xa) == n_pts
        np.testing.assert_allclose(za, z[k])
        tau = np.linspace(0, 2 * np.pi, n_pts)
        np.testing.assert_allclose(xa, np.real(X * np.exp(1j * tau)), atol=1e-14)
        # extents |X|, |Y|; semi-axes rf + rb and |rf - rb| of the forward/backward circles
        np.testing.assert_allclose([np.abs(xa).max(), np.abs(ya).max()], [abs(X), abs(Y)], rtol=1e-5)
        rf, rb = abs(X + 1j * Y) / 2, abs(X - 1j * Y) / 2
        rad = np.hypot(xa, ya)
        np.testing.assert_allclose(rad.max(), rf + rb, rtol=1e-5)
        np.testing.assert_allclose(rad.min(), abs(rf - rb), rtol=1e-4, atol=1e-6 * (rf + rb))
        # node orbit coloured by its own whirl
        if rf + rb > 1e-3 * 1.0:
            w = 1 if rf >= rb else -1
            assert matplotlib.colors.same_color(orb.get_color(), WHIRL_STYLE[w]["color"])
    # the shaft at t = 0 goes through Re(X), Re(Y) at the nodes
    (nodes,) = lines(ax, "shaft-nodes")
    za, xa, ya = nodes.get_data_3d()
    ix = [rotor.dof_index(k, "x") for k in range(rotor.n_nodes)]
    np.testing.assert_allclose(xa, np.real(v[ix]), atol=1e-14)
    (shaft,) = lines(ax, "shaft0")
    zs, xs, _ = shaft.get_data_3d()
    np.testing.assert_allclose(np.interp(z, zs, xs), np.real(v[ix]), atol=1e-12)
    (dk,) = lines(ax, "disks")
    np.testing.assert_allclose(dk.get_data_3d()[0], z[[2, 4]])
    (bg,) = lines(ax, "bearings")
    np.testing.assert_allclose(bg.get_data_3d()[0], z[[0, 6]])
    # title: frequency, damping, whirl
    title = ax.get_title()
    f = from_rads(float(modal.wd[j]), "Hz")
    assert f"{f:.3g} Hz" in title
    assert {1: "forward", -1: "backward", 0: "mixed"}[int(modal.whirl[j])] + " whirl" in title
    assert f"log dec = {float(modal.log_dec[j]):.3g}" in title
    assert f"ζ = {float(modal.damping_ratio[j]):.3g}" in title


def test_mode_shape_normalised(modal):
    ax = plot_mode_shape(modal, 0)
    X, Y, _, _ = node_amplitudes(modal, 0)
    a = np.abs(X + 1j * Y) / 2 + np.abs(X - 1j * Y) / 2
    assert np.isclose(a.max(), 1.0)
    k = int(np.argmax(a))
    # that node sits at the end of its major axis at t = 0
    np.testing.assert_allclose(np.hypot(np.real(X[k]), np.real(Y[k])), 1.0, rtol=1e-12)
    # normalisation is one complex factor: ratios between nodes are unchanged
    v = np.asarray(modal.modes)[:, 0]
    np.testing.assert_allclose(X[3] / X[k], v[4 * 3] / v[4 * k], rtol=1e-10)
    (orb,) = lines(ax, f"orbit{k}")
    assert np.isclose(np.hypot(*[np.asarray(a) for a in orb.get_data_3d()[1:]]).max(), 1.0, rtol=1e-3)


def test_mode_shape_fixed_dofs_are_zero(modal):
    # the same shapes on a topology where node 0's x and y are fixed (rows removed)
    topo = modal.topology
    free = tuple(g for g in topo.free if g not in (0, 1))
    rows = [topo.free.index(g) for g in free]
    m = modal.replace(modes=np.asarray(modal.modes)[rows], topology=topo.replace(fixed=(0, 1), free=free))
    X, Y, _, _ = node_amplitudes(m, 0, normalize=False)
    assert X[0] == 0 and Y[0] == 0
    np.testing.assert_allclose(X[1], np.asarray(modal.modes)[topo.free.index(4), 0])
    ax = plot_mode_shape(m, 0)
    (orb,) = lines(ax, "orbit0")
    assert np.all(np.asarray(orb.get_data_3d()[1]) == 0)


# ------------------------------------------------------------------- UCS
def test_critical_speed_map(ucs):
    ax = plot_critical_speed_map(ucs)
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert ax.get_xlabel() == "Bearing stiffness [N/m]"
    assert ax.get_ylabel() == "Critical speed [rpm]"
    k = np.asarray(ucs.stiffness)
    sp, wh = np.asarray(ucs.speeds), np.asarray(ucs.whirl)
    for j in range(sp.shape[1]):
        x, y, pieces = curve(ax, f"mode{j}")
        np.testing.assert_allclose(x, k, rtol=1e-13)
        np.testing.assert_allclose(y, from_rads(sp[:, j], "rpm"), rtol=1e-13)
        assert matplotlib.colors.same_color(pieces[0].get_color(), WHIRL_STYLE[int(wh[0, j])]["color"])
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:2] == ["Forward whirl", "Backward whirl"]


# ------------------------------------------------------------------ crowded labels
def _circle_hits_box(cx, cy, r, bb):
    """True when the disc (cx, cy, r) intersects the box ``bb`` (display coordinates)."""
    nx, ny = min(max(cx, bb.x0), bb.x1), min(max(cy, bb.y0), bb.y1)
    return (nx - cx) ** 2 + (ny - cy) ** 2 < r * r


def _check_labels_clear_of_markers(ax):
    fig = ax.figure
    fig.canvas.draw()
    (mk,) = lines(ax, "critical")
    pts = ax.transData.transform(np.column_stack([mk.get_xdata(), mk.get_ydata()]))
    r = (0.5 * mk.get_markersize() + 0.5 * mk.get_markeredgewidth()) * fig.dpi / 72.0
    boxes = [t.get_bbox_patch().get_window_extent() for t in texts(ax, "critical-label")]
    for bb in boxes:
        for x, y in pts:
            assert not _circle_hits_box(x, y, r, bb), (bb, (x, y))
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b)
    return boxes


def test_campbell_labels_never_cover_a_marker_on_the_dual_rotor_example():
    """examples/dual_rotor.toml: the 4,073 rpm label covered the 4,551 rpm forward critical marker (issue 16)."""
    import pathlib
    from rotorjax.io import load_model
    rotor = load_model(pathlib.Path(__file__).resolve().parents[1] / "examples" / "dual_rotor.toml")
    res = rj.campbell(rotor, jnp.linspace(0.0, 8000.0, 41) * np.pi / 30,
                      n_modes=8)
    res = res.replace(critical=_grid_crossings(res, (1,)))
    speeds = sorted(round(float(from_rads(c.speed, "rpm"))) for c in res.critical)
    assert any(abs(s - 4073) < 60 for s in speeds) and any(abs(s - 4551) < 60 for s in speeds), speeds
    ax = plot_campbell(res, harmonics=(1,))
    boxes = _check_labels_clear_of_markers(ax)
    shown = " / ".join(t.get_text() for t in texts(ax, "critical-label"))
    assert len(boxes) >= 4 and not texts(ax, "critical-label-table")      # room for every label here
    for c in res.critical:
        v = float(from_rads(c.speed, "rpm"))
        assert f"{v:,.0f}" in shown
    plt.close(ax.figure)


def test_campbell_crowded_labels_go_to_a_side_table(camp):
    """Thirty critical speeds packed on a short stretch of the 1X line: every label is either placed clear of all
    markers or listed in the side table, and each value appears exactly once."""
    res = camp
    sp = np.linspace(400.0, 460.0, 30)
    crit = tuple(rj.CriticalSpeed(harmonic=1.0, mode=0, whirl=1, speed=float(s), frequency=float(s), log_dec=0.1,
                                  damping_ratio=0.01) for s in sp)
    ax = plot_campbell(res.replace(critical=crit), harmonics=(1,))
    _check_labels_clear_of_markers(ax)
    placed = " / ".join(t.get_text() for t in texts(ax, "critical-label")).split(" / ")
    table = texts(ax, "critical-label-table")
    listed = table[0].get_text().splitlines()[1:] if table else []
    items = [p for p in placed if p] + [v for line in listed for v in line.split(" / ")]
    assert table and sorted(items) == sorted(f"{from_rads(s, 'rpm'):,.0f}" for s in sp)
    plt.close(ax.figure)
