"""Property-based tests (hypothesis): random valid rotors and random invalid inputs (issue 12, "keep it fixed").

Fixed topology families with random numbers, so that each analysis compiles once per family (every number is
a traced leaf): the default budget (``FAST`` examples, derandomised: the same examples on every run) keeps the
module to a few compiled programs; the same properties run with ``SLOW`` examples under ``-m slow``.

Properties
----------
* invalid constructor input raises ``ValueError`` naming the field;
* modal, Campbell, unbalance response and stability threshold outputs hold no NaN on valid rotors;
* modal eigenvalues equal numpy's ``eig`` of the assembled state matrix (relative 1e-8);
* ``jit`` and no-``jit`` agree bitwise; Campbell (``vmap`` over speeds) and a loop of ``modal`` agree to 1e-12
  relative (the batched program fuses the state-matrix arithmetic differently, so not bitwise);
* gradients lie within the one-sided finite-difference bounds;
* grids in any order are refused unless strictly increasing (never silently misread).
"""
import numpy as np
import pytest
import jax
from hypothesis import HealthCheck, Phase, given, settings, strategies as st

import rotorjax as rj

FAST, SLOW = 4, 40
_common = dict(derandomize=True, deadline=None, database=None, phases=(Phase.explicit, Phase.generate),  # no shrink:
               # each example runs compiled analyses, shrinking would take minutes
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
fast = settings(max_examples=FAST, **_common)
slow = settings(max_examples=SLOW, **_common)
STEEL = rj.Material(E=211e9, rho=7810, nu=0.3)
SPEEDS = np.array([0.0, 250.0, 500.0, 750.0, 1000.0])


def logu(lo, hi):
    return st.floats(np.log10(lo), np.log10(hi)).map(lambda e: 10.0 ** e)


@st.composite
def single_shaft(draw):
    """3 elements, one disk, two bearings with cross-coupling and damping, the second on a pedestal."""
    L = [draw(st.floats(0.1, 0.4)) for _ in range(3)]
    D = [draw(st.floats(0.03, 0.08)) for _ in range(3)]
    els = [rj.ShaftElement(L=l, outer_diameter=d, material=STEEL) for l, d in zip(L, D)]
    m = draw(st.floats(2.0, 40.0))
    disk = rj.Disk(1, m=m, Id=draw(st.floats(0.005, 0.1)) * m, Ip=draw(st.floats(0.01, 0.2)) * m)
    brg = []
    for node in (0, 3):
        k = draw(logu(1e5, 1e9))
        brg.append(dict(node=node, kxx=k, kyy=k * draw(st.floats(0.5, 2.0)), kxy=k * draw(st.floats(-0.2, 0.2)),
                        kyx=k * draw(st.floats(-0.2, 0.2)), cxx=draw(logu(10.0, 1e4)), cyy=draw(logu(10.0, 1e4))))
    sup = rj.Support(m=draw(st.floats(5.0, 50.0)), kxx=draw(logu(1e6, 1e9)), cxx=draw(logu(10.0, 1e4)))
    bearings = [rj.Bearing(**brg[0]), rj.Bearing(**brg[1], support=sup)]
    return rj.Rotor(els, disks=[disk], bearings=bearings)


@st.composite
def two_shafts(draw):
    """Outer shaft (2 elements) on a tabulated bearing and a plain one, inner shaft (3 elements) joined by an inter-shaft
    bearing, speed ratio 1.5."""
    outer = [rj.ShaftElement(L=draw(st.floats(0.15, 0.3)), outer_diameter=0.09, inner_diameter=0.06,
                             material=STEEL) for _ in range(2)]
    inner = [rj.ShaftElement(L=draw(st.floats(0.15, 0.3)), outer_diameter=0.05, material=STEEL, shaft=1)
             for _ in range(3)]
    k0 = draw(logu(1e6, 1e8))
    ktab = k0 * np.array([1.0, draw(st.floats(1.0, 3.0)), draw(st.floats(3.0, 6.0))])
    bearings = [rj.Bearing(0, kxx=ktab, cxx=np.full(3, draw(logu(100.0, 1e4))), speeds=[0.0, 500.0, 1000.0]),
                rj.Bearing(1, kxx=draw(logu(1e6, 1e8)), cxx=draw(logu(100.0, 1e4)), node2=4),
                rj.Bearing(2, kxx=draw(logu(1e6, 1e8)), cxx=draw(logu(100.0, 1e4))),
                rj.Bearing(6, kxx=draw(logu(1e6, 1e8)), cxx=draw(logu(100.0, 1e4)))]
    m = draw(st.floats(2.0, 20.0))
    disks = [rj.Disk(2, m=m, Id=0.02 * m, Ip=0.04 * m), rj.Disk(5, m=m, Id=0.02 * m, Ip=0.04 * m)]
    return rj.Rotor(outer + inner, disks=disks, bearings=bearings, speed_ratios=(1.0, 1.5))


FAMILIES = {"single": single_shaft(), "two_shafts": two_shafts()}


def _numpy_eigs(rotor, speed):
    s = rj.assemble(rotor, speed)
    M, K, D = (np.asarray(a) for a in (s.M, s.K, s.damping))
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    return np.linalg.eigvals(A)


# ------------------------------------------------------------------ properties
def _prop_modal(rotor, speed):
    res = rj.modal(rotor, speed)
    lam = np.asarray(res.eigenvalues)[np.asarray(res.valid)]
    for f in ("eigenvalues", "wd", "wn", "damping_ratio", "whirl_ratio", "modes"):
        assert not np.any(np.isnan(np.asarray(getattr(res, f)))), f
    ref = _numpy_eigs(rotor, speed)
    dist = np.min(np.abs(lam[:, None] - ref[None, :]), axis=1)
    # relative 1e-8; near-zero eigenvalues (rigid-like) carry the absolute round-off of the matrix scale
    floor = np.sqrt(np.max(np.abs(ref)))
    assert np.all(dist <= 1e-8 * np.maximum(np.abs(lam), floor)), dist.max()
    # jit and no-jit agree bitwise
    wd_jit = jax.jit(lambda r: rj.modal(r, speed).wd)(rotor)
    np.testing.assert_array_equal(np.asarray(wd_jit), np.asarray(res.wd))


def _prop_campbell_unbalance(rotor):
    n = 6
    c = rj.campbell(rotor, SPEEDS, n)
    for f in ("wd", "wn", "damping_ratio", "log_dec"):
        a = np.asarray(getattr(c, f))
        assert not np.any(np.isnan(a)), f
    for i, w in enumerate(SPEEDS):           # vmap over speeds against a loop of modal (every mode)
        ref = np.asarray(rj.modal(rotor, float(w)).wn)
        got = np.asarray(c.wn)[i]
        err = np.min(np.abs(got[:, None] - ref[None, :]), axis=1) / np.maximum(got, 1.0)
        assert np.all(err <= 1e-12), err.max()
    u = rj.unbalance_response(rotor, SPEEDS + 10.0, [rj.Unbalance(1, 1e-4)])
    for leaf in jax.tree_util.tree_leaves(u):
        a = np.asarray(leaf)
        if a.dtype.kind in "fc":
            assert not np.any(np.isnan(a))


def _prop_gradient(rotor):
    k0 = float(np.asarray(rotor.bearings.row(0)["kxx"]))

    def f(k):
        return rj.modal(rotor.with_bearing(0, kxx=k), 300.0, 4).wn[0]
    g = float(jax.grad(f)(k0))
    h = 1e-4 * k0
    f0, fp, fm = float(f(k0)), float(f(k0 + h)), float(f(k0 - h))
    right, left = (fp - f0) / h, (f0 - fm) / h
    lo, hi = min(right, left), max(right, left)
    # round-off of the differences: a natural frequency from the state-space eig carries a relative error of
    # up to ~1e-12 for a stiff model's lowest mode (backward error eps |A| against |lambda|); measured on a
    # drawn rotor: derivative 1.07e-10 with one-sided differences 9e-15 apart and the rule 4e-15 outside them
    slack = 1e-6 * max(abs(lo), abs(hi)) + 1e-12 * abs(f0) / h
    assert lo - slack <= g <= hi + slack, (g, lo, hi)


@pytest.mark.parametrize("family", list(FAMILIES))
@fast
@given(data=st.data())
def test_valid_rotors_modal_campbell_unbalance(family, data):
    rotor = data.draw(FAMILIES[family])
    _prop_modal(rotor, data.draw(st.sampled_from([0.0, 400.0])))
    _prop_campbell_unbalance(rotor)


@fast
@given(rotor=single_shaft())
def test_gradients_within_one_sided_bounds(rotor):
    _prop_gradient(rotor)


@settings(max_examples=2, **_common)
@given(rotor=single_shaft())
def test_stability_threshold_no_nan(rotor):
    r = rj.stability_threshold(rotor, SPEEDS * 4, 6)
    assert r.status in ("threshold", "stable", "unstable_at_start")
    assert not np.isnan(r.speed)
    if r.status != "stable":                 # whirl_frequency is NaN by definition when no mode goes unstable
        assert np.isfinite(r.whirl_frequency)


@pytest.mark.slow
@pytest.mark.parametrize("family", list(FAMILIES))
@slow
@given(data=st.data())
def test_valid_rotors_slow(family, data):
    rotor = data.draw(FAMILIES[family])
    _prop_modal(rotor, data.draw(st.floats(0.0, 1000.0)))
    _prop_campbell_unbalance(rotor)
    if family == "single":
        _prop_gradient(rotor)
        r = rj.stability_threshold(rotor, SPEEDS * 4, 6)
        assert not np.isnan(r.speed)


# ------------------------------------------------------------------ invalid inputs
BAD = st.sampled_from([np.nan, np.inf, -np.inf, -1.0, 0.0])
CASES = {
    "ShaftElement.L": lambda v: rj.ShaftElement(L=v, outer_diameter=0.05, material=STEEL),
    "ShaftElement.outer_diameter": lambda v: rj.ShaftElement(L=0.2, outer_diameter=v, material=STEEL),
    "Material.E": lambda v: rj.Material(E=v, rho=7810, nu=0.3),
    "Material.rho": lambda v: rj.Material(E=211e9, rho=v, nu=0.3),
    "Disk.m": lambda v: rj.Disk(1, m=v, Id=0.1, Ip=0.2),
    "Support.m": lambda v: rj.Support(m=v, kxx=1e7),
}
FINITE_ONLY = {   # may be zero or negative (cross-coupling), must be finite
    "Bearing.kxy": lambda v: rj.Bearing(0, kxx=1e6, kxy=v),
}


def _check_invalid(name, make, value):
    field = name.split(".")[1]
    with pytest.raises(ValueError, match=field):
        make(value)


@fast
@given(name=st.sampled_from(sorted(CASES)), value=BAD)
def test_invalid_positive_fields_name_the_field(name, value):
    _check_invalid(name, CASES[name], value)


@fast
@given(name=st.sampled_from(sorted(FINITE_ONLY)), value=st.sampled_from([np.nan, np.inf, -np.inf]))
def test_invalid_finite_fields_name_the_field(name, value):
    _check_invalid(name, FINITE_ONLY[name], value)


# ------------------------------------------------------------------ grids in any order
ROTOR = rj.Rotor([rj.ShaftElement(L=0.3, outer_diameter=0.05, material=STEEL) for _ in range(2)],
                 bearings=[rj.Bearing(0, kxx=1e7), rj.Bearing(2, kxx=1e7)])


@settings(max_examples=12, **_common)
@given(perm=st.permutations(list(range(5))), dup=st.booleans())
def test_grids_in_any_order_sorted_or_refused(perm, dup):
    grid = np.array([0.0, 100.0, 200.0, 300.0, 400.0])[list(perm)]
    if dup:
        grid = np.append(grid, grid[-1])
    increasing = bool(np.all(np.diff(grid) > 0))
    for name, call in (("campbell.speeds", lambda g: rj.campbell(ROTOR, g, 2)),
                       ("unbalance_response.speeds", lambda g: rj.unbalance_response(ROTOR, g, [rj.Unbalance(1, 1e-4)])),
                       ("harmonic_response.frequencies", lambda g: rj.harmonic_response(ROTOR, 0.0, g, [(1, "x", 1.0)]))):
        if increasing:
            call(grid)
        else:
            with pytest.raises(ValueError, match=name.replace(".", r"\.") + ".*strictly increasing"):
                call(grid)
