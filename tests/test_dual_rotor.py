"""Coaxial dual rotors (issue 6, linear part): excitation lines of either shaft, whirl relative to
each shaft, critical speeds of the outer shaft's unbalance, limiting cases and bad input.

The model is ``examples/dual_rotor.toml`` (paper 004, Tables 5, 6 and 9, simplified: an inner shaft on
two ground supports with disks 1 and 4; a hollow outer shaft on support III and the intermediate
bearing IV to the inner shaft), run at ``lambda = +1.5`` and ``-1.5``. Independent numbers come from
``numpy.linalg.eig`` of the state matrix built from :func:`rotorjax.assemble` (not the Campbell /
Newton machinery under test) and from the outer shaft alone as a one-shaft rotor.
"""
import pathlib

import numpy as np
import pytest
import scipy.optimize

import matplotlib

matplotlib.use("Agg")

import jax  # noqa: E402

import rotorjax as rj  # noqa: E402
from rotorjax.io import load_model  # noqa: E402
from rotorjax.plot import plot_campbell  # noqa: E402
from helpers import lines  # noqa: E402

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "dual_rotor.toml"
MAT = rj.Material(E=196e9, G=75.5e9, rho=7810.0, name="steel")
LAM = 1.5
N_MODES = 10
SPEEDS = np.linspace(0.0, 1700.0, 35)          # reference (inner shaft) speed [rad/s], 50 rad/s steps
OUTER_DISK = 12                                  # disk 2, on the outer shaft

# (L, outer, inner diameter) of the elements; disks and bearings as (node on the shaft, ...)
INNER = ([(0.189, 0.018, 0.0), (0.156, 0.018, 0.0)]
         + [(L, 0.022, 0.0) for L in (0.155, 0.153, 0.167, 0.167, 0.103, 0.040)])
OUTER = [(0.069, 0.035, 0.03)] + [(L, 0.038, 0.03) for L in (0.069, 0.074, 0.073, 0.073)] + [(0.074, 0.060, 0.03)]
INNER_DISKS = [(1, 2.41, 0.0041, 0.0082, "disk 1"), (7, 2.38, 0.0041, 0.0082, "disk 4")]
OUTER_DISKS = [(3, 3.17, 0.0073, 0.0146, "disk 2"), (5, 1.57, 0.00295, 0.0059, "disk 3")]
III = dict(node=1, kxx=2.0e7, cxx=200.0, name="III")     # node counted along the outer shaft


def outer_parts(shaft, first):
    """Elements, disks and support III of the outer shaft as shaft ``shaft`` starting at node ``first``."""
    els = [rj.ShaftElement(L, d, di, MAT, shaft=shaft) for L, d, di in OUTER]
    disks = [rj.Disk(first + n, m, Id, Ip, name=nm) for n, m, Id, Ip, nm in OUTER_DISKS]
    brg = rj.Bearing(**dict(III, node=first + III["node"]))
    return els, disks, brg


def python_model():
    """The example file's model from the constructors (speed ratio 1.6, as in paper 004)."""
    els = [rj.ShaftElement(L, d, di, MAT) for L, d, di in INNER]
    oe, od, b3 = outer_parts(1, len(INNER) + 1)
    disks = [rj.Disk(n, m, Id, Ip, name=nm) for n, m, Id, Ip, nm in INNER_DISKS] + od
    brg = [rj.Bearing(4, kxx=2.9e7, cxx=200.0, name="I"), rj.Bearing(8, kxx=4.4e7, cxx=200.0, name="II"), b3,
           rj.Bearing(6, node2=15, kxx=1.0e6, cxx=20.0, name="IV")]
    return rj.Rotor(els + oe, disks, brg, speed_ratios=[1.0, 1.6])


def state_eig(rotor, speed):
    """Eigenvalues and displacement parts of the eigenvectors of the first-order system, by numpy."""
    s = rj.assemble(rotor, speed)
    M, D, K = (np.asarray(x) for x in (s.M, s.damping, s.K))
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    w, V = np.linalg.eig(A)
    keep = np.imag(w) > 1e-6
    return w[keep], V[:n, keep]


def orbit_whirl(rotor, shape, node):
    """+1 / -1: the orbit of ``node`` in ``shape`` turns forward / backward relative to +z."""
    X, Y = shape[rotor.dof_index(node, "x")], shape[rotor.dof_index(node, "y")]
    return 1 if abs(X + 1j * Y) > abs(X - 1j * Y) else -1


def outer_fraction(rotor, shapes):
    """Share of each mode's kinetic energy ``q^H M q`` carried by the outer shaft's DOFs (columns of shapes)."""
    M = np.asarray(rj.assemble(rotor).M)
    on_outer = np.array([rotor.topology.node_shaft[g // 4] == 1 for g in rotor.topology.free])
    qo = np.where(on_outer[:, None], shapes, 0.0)
    return np.real(np.sum(qo.conj() * (M @ qo), 0)) / np.real(np.sum(shapes.conj() * (M @ shapes), 0))


@pytest.fixture(scope="module")
def base():
    return load_model(EXAMPLE)


@pytest.fixture(scope="module", params=[LAM, -LAM], ids=["co", "counter"])
def case(request, base):
    """(lambda, rotor, Campbell result with both 1X lines' critical speeds)."""
    lam = request.param
    r = base.with_speed_ratios([1.0, lam])
    res = rj.campbell(r, SPEEDS, n_modes=N_MODES, harmonics=((1, 0), (1, 1)))
    return lam, r, res


def test_example_file_is_the_python_model(base):
    ref = python_model()
    assert base.topology == ref.topology and base.names == ref.names
    for a, b in zip(jax.tree_util.tree_leaves(base), jax.tree_util.tree_leaves(ref)):
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-12, atol=0)
    assert base.topology.node_shaft == (0,) * 9 + (1,) * 7


def test_outer_modes_swap_forward_and_backward_with_counter_rotation(case):
    """(a) The outer-shaft modes (pairs at 450 and 2186 rad/s at rest, 72-93 % of their kinetic energy on the
    outer shaft): the one that whirls forward relative to the outer shaft's own spin stiffens with speed. Co-rotating
    it is forward relative to the reference spin, counter-rotating backward; the inner-shaft modes keep
    forward = stiffening in both cases."""
    lam, r, res = case
    i1 = int(np.flatnonzero(SPEEDS == 200.0)[0])                 # low speed: no veering yet
    frac = outer_fraction(r, np.asarray(res.modes)[i1])
    wd = np.asarray(res.wd)
    stiffening = np.sign(wd[i1] - wd[0]).astype(int)
    ref_whirl = np.asarray(res.mode_whirl)
    outer = np.flatnonzero(frac > 0.5)
    inner = np.flatnonzero(frac < 0.1)
    assert len(outer) == 4 and len(inner) == 6
    np.testing.assert_allclose(wd[0, outer], [450.4, 450.4, 2185.6, 2185.6], rtol=1e-3)
    # whirl relative to the reference spin flips for the outer modes only
    np.testing.assert_array_equal(ref_whirl[outer], np.sign(lam) * stiffening[outer])
    np.testing.assert_array_equal(ref_whirl[inner], stiffening[inner])
    # ... and relative to each shaft's own spin, forward = stiffening on both shafts
    np.testing.assert_array_equal(res.mode_whirl_relative_to(1)[outer], stiffening[outer])
    np.testing.assert_array_equal(res.mode_whirl_relative_to(0), ref_whirl)
    np.testing.assert_array_equal(res.whirl_relative_to(1), np.sign(lam) * np.asarray(res.whirl))
    assert res.spin(1) == np.sign(lam)
    # in each outer pair the stiffening mode is forward co-rotating, backward counter-rotating (the swap)
    up = outer[stiffening[outer] > 0]
    assert len(up) == 2 and np.all(ref_whirl[up] == (1 if lam > 0 else -1))
    print(f"lambda={lam}: outer modes wd(0) -> wd(200) [rad/s] "
          + ", ".join(f"{wd[0, j]:.1f} -> {wd[i1, j]:.1f} ({'FB'[int(ref_whirl[j] < 0)]})" for j in outer))


def test_outer_shaft_critical_speeds_satisfy_the_excitation_line(case):
    """(b) Every crossing of the 1X outer line, ``wd(s) = |lambda| s``, checked by numpy's eigenvalues at s
    (to 1e-6 relative); with ``whirl='excitation'`` only modes whirling with the outer shaft remain, so
    counter-rotating, the outer-shaft critical speed is a backward mode relative to the reference spin
    (the whirl read independently from disk 2's orbit)."""
    lam, r, res = case
    outer_line = [c for c in res.critical if c.shaft == 1]
    assert len(outer_line) >= 6
    worst = 0.0
    for c in outer_line:
        assert c.harmonic == 1.0 and c.order == pytest.approx(abs(lam)) and c.direction == np.sign(lam)
        w, V = state_eig(r, c.speed)
        err = np.abs(np.imag(w) - abs(lam) * c.speed) / (abs(lam) * c.speed)
        worst = max(worst, float(err.min()))
        assert err.min() < 1e-6
        assert c.frequency == pytest.approx(abs(lam) * c.speed, rel=1e-6)
    excited = rj.critical_speeds(r, res, harmonics=((1, 1),), whirl="excitation")
    assert [c.speed for c in excited] == [c.speed for c in outer_line if c.shaft_whirl >= 0]
    assert 0 < len(excited) < len(outer_line)
    assert all(c.shaft_whirl == 1 and c.whirl == np.sign(lam) for c in excited)
    # the outer-shaft mode's critical speed (about 300 rad/s): whirl from disk 2's orbit at s
    (c,) = [c for c in excited if 250.0 < c.speed < 350.0]
    w, V = state_eig(r, c.speed)
    j = int(np.argmin(np.abs(np.imag(w) - abs(lam) * c.speed)))
    assert outer_fraction(r, V[:, j:j + 1])[0] > 0.8
    assert orbit_whirl(r, V[:, j], OUTER_DISK) == c.whirl == (1 if lam > 0 else -1)
    # the reference shaft's line: crossings with frequency = speed, tagged shaft 0, forward excitation
    ref_line = [c for c in res.critical if c.shaft == 0]
    assert ref_line and all(c.order == 1.0 and c.direction == 1 for c in ref_line)
    print(f"lambda={lam}: {len(outer_line)} crossings of the 1X outer line, worst relative residual {worst:.2e}; "
          f"outer-mode critical {c.speed:.4f} rad/s")


def test_decoupled_outer_shaft_matches_outer_shaft_alone(base):
    """(c) Intermediate bearing stiffness 1e-2 N/m: the outer shaft's critical speeds on the 1X outer line
    (modes with >80 % of their energy on it) times |lambda| equal those of the outer shaft alone on
    support III at its own speed, found by bisection on numpy eigenvalues (forward modes for
    whirl='excitation', forward and backward for 'any'), to 1e-4."""
    els, disks, b3 = outer_parts(0, 0)
    alone = rj.Rotor(els, disks, [b3])

    def alone_crossings(whirl):
        """Crossings wd = Omega of the outer shaft alone between 1000 rad/s and |lambda| times the top of
        SPEEDS with the given orbit whirl."""
        def g(om):
            w, V = state_eig(alone, om)
            ok = [k for k in range(len(w)) if np.imag(w[k]) > 1000.0 and orbit_whirl(alone, V[:, k], 3) == whirl]
            k = min(ok, key=lambda k: abs(np.imag(w[k]) - om))
            return np.imag(w[k]) - om
        grid = np.linspace(1000.0, LAM * SPEEDS[-1], 21)
        gs = [g(x) for x in grid]
        return [scipy.optimize.brentq(g, a, b, xtol=1e-10, rtol=1e-13)
                for a, b, ga, gb in zip(grid, grid[1:], gs, gs[1:]) if ga * gb < 0]

    expect = {1: alone_crossings(1), -1: alone_crossings(-1)}
    assert len(expect[1]) == 1 and len(expect[-1]) == 1              # about 2379 and 1901 rad/s
    z = np.zeros(())
    for lam in (LAM, -LAM):
        r = base.with_speed_ratios([1.0, lam]).with_bearing(3, kxx=z + 1e-2, kyy=z + 1e-2, cxx=z, cyy=z)
        sp = SPEEDS.copy()
        sp[0] = 20.0             # not at rest: there the outer shaft's pivot mode about III touches the line
        res = rj.campbell(r, sp, n_modes=N_MODES)
        for whirl, want in (("excitation", expect[1]), ("any", sorted(expect[1] + expect[-1]))):
            crit = rj.critical_speeds(r, res, harmonics=((1, 1),), whirl=whirl)
            i = [int(np.argmin(np.abs(sp - c.speed))) for c in crit]
            frac = [outer_fraction(r, np.asarray(res.modes)[k][:, [c.mode]])[0] for k, c in zip(i, crit)]
            got = sorted(abs(lam) * c.speed for c, f in zip(crit, frac) if f > 0.8)
            np.testing.assert_allclose(got, want, rtol=1e-4)
            print(f"lambda={lam} {whirl}: |lambda| s = {np.round(got, 4)}, alone {np.round(want, 4)}, "
                  f"max rel {np.max(np.abs(np.subtract(got, want)) / want):.1e}")


def test_campbell_plot_draws_both_excitation_lines(case):
    """(d) Both 1X lines are drawn with slopes 1 and |lambda| (Hz against rpm: /60), labelled with the shaft
    names, and the critical speeds of both are marked on their lines."""
    lam, r, res = case
    ax = plot_campbell(res, harmonics=((1, 0), (1, 1)), shaft_names=("inner", "outer"))
    for gid, slope, text in (("harmonic1-shaft0", 1.0, "1X inner"), ("harmonic1-shaft1", abs(lam), "1X outer")):
        (ln,) = lines(ax, gid)
        x, y = np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)
        np.testing.assert_allclose(y, slope * x / 60.0, rtol=1e-12)
        labels = [t.get_text() for t in ax.texts if t.get_gid() == f"{gid}-label"]
        assert labels == [text]
    (mk,) = lines(ax, "critical")
    cx, cy = np.asarray(mk.get_xdata(), float), np.asarray(mk.get_ydata(), float)
    assert len(cx) == len(res.critical)
    np.testing.assert_allclose(cy, [c.order for c in res.critical] * cx / 60.0, rtol=1e-6)
    # default names, and a plain harmonic (multiples of the reference speed) has no shaft-tagged markers
    ax = plot_campbell(res, harmonics=(1, (1, 1)), annotate=False)
    assert [t.get_text() for t in ax.texts if t.get_gid() in ("harmonic1-label", "harmonic1-shaft1-label")] \
        == ["1X", "1X shaft 1"]
    (mk,) = lines(ax, "critical")
    assert len(mk.get_xdata()) == sum(c.shaft == 1 for c in res.critical)
    assert "whirl/shaft" in res.table()


def test_bad_input(base, case):
    """(e) Clear ValueErrors naming the field and the value."""
    els = [rj.ShaftElement(L, d, di, MAT) for L, d, di in INNER]
    oe, od, b3 = outer_parts(1, len(INNER) + 1)
    with pytest.raises(ValueError, match=r"Rotor\.bearings\[1\] \('IV'\): an inter-shaft bearing must join two "
                                         r"shafts, but node 6 and node2 2 both belong to shaft 0"):
        rj.Rotor(els + oe, bearings=[b3, rj.Bearing(6, node2=2, kxx=1e6, name="IV")])
    with pytest.raises(ValueError, match=r"Rotor\.bearings\[0\]: .* node 10 and node2 15 both belong to shaft 1"):
        rj.Rotor(els + oe, bearings=[rj.Bearing(10, node2=15, kxx=1e6)])
    with pytest.raises(ValueError, match=r"Rotor\.speed_ratios: a speed ratio of zero is not allowed \(shaft 1 "
                                         r"would not turn\), got \[1\.0, 0\.0\]"):
        rj.Rotor(els + oe, bearings=[b3], speed_ratios=[1.0, 0.0])
    lam, r, res = case
    for h, match in [((1, 2), r"critical_speeds\.harmonics\[0\]: shaft 2 does not exist \(the rotor has shafts "
                              r"0\.\.1\)"),
                     ((0.0, 1), r"critical_speeds\.harmonics\[0\]: must be positive, got 0\.0"),
                     ((1, 1, 1), r"critical_speeds\.harmonics\[0\]: expected a number k or a pair \(k, shaft\)"),
                     ((1, 0.5), r"critical_speeds\.harmonics\[0\]: the shaft of \(k, shaft\) must be an integer")]:
        with pytest.raises(ValueError, match=match):
            rj.critical_speeds(r, res, harmonics=(h,))
    with pytest.raises(ValueError, match=r"critical_speeds\.whirl: must be 'any' or 'excitation', got 'forward'"):
        rj.critical_speeds(r, res, whirl="forward")
    with pytest.raises(ValueError, match=r"plot_campbell\.shaft_names: need a name for each of shafts 0\.\.1"):
        plot_campbell(res, harmonics=((1, 1),), shaft_names=("inner",))
    with pytest.raises(ValueError, match=r"CampbellResult\.spin: shaft 2 does not exist"):
        res.whirl_relative_to(2)
