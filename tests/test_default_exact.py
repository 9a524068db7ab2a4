"""The default eigen path above 64 DOFs (Ritz start + Newton refinement on the banded full model) is exact.

Small models are run with ``method='refine'`` (the path the default takes on large ones) so the tests stay
short; the 50-element benchmark rotor is checked once behind the ``slow`` marker.
"""
import importlib

import numpy as np
import jax
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax._results import RESULTS

from helpers import STEEL, compressor

cm = importlib.import_module("rotorjax.analysis.linear._sweep")


def _state_eigs(rotor, speed):
    """All eigenvalues of the state matrix by numpy."""
    s = rj.assemble(rotor, speed)
    M, D, K = (np.asarray(x) for x in (s.M, s.damping, s.K))
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    return np.linalg.eigvals(A)


def _check_exact(rotor, speeds, k, tol=1e-8):
    """Every tracked eigenvalue is an eigenvalue of the full state matrix (numpy) to ``tol``, each a
    different one, and the lowest ``k`` at the first speed."""
    c = rj.campbell(rotor, speeds, k, method="refine")
    # a coarse grid may flag the tracking (a warning), never the residual
    assert c.method == "refine" and int(c.result) in (RESULTS.successful, RESULTS.tracking_uncertain)
    assert np.max(np.asarray(c.residual)) < 1e-13
    lam = np.asarray(c.eigenvalues)
    for i, s in enumerate(speeds):
        w = _state_eigs(rotor, s)
        d = np.abs(lam[i][:, None] - w[None, :]) / np.abs(w)[None, :]
        near = np.argmin(d, axis=1)
        assert np.max(d[np.arange(k), near]) < tol, (s, lam[i], w[near])
        assert np.unique(near).size == k
        if i == 0:
            up = np.sort(np.abs(w[np.imag(w) > 0]))[:k]
            np.testing.assert_allclose(np.sort(np.abs(lam[i])), up, rtol=tol)
    return c


def _pedestal_dual():
    """Two shafts (inter-shaft bearing), a pedestal under one bearing, cross-coupled damped bearings."""
    inner = [rj.ShaftElement(0.1, 0.03, 0.0, STEEL) for _ in range(8)]
    outer = [rj.ShaftElement(0.08, 0.06, 0.04, STEEL, shaft=1) for _ in range(4)]
    disks = [rj.Disk.from_geometry(3, STEEL, 0.03, 0.2, 0.03), rj.Disk.from_geometry(11, STEEL, 0.03, 0.25, 0.06)]
    brg = [rj.Bearing(0, kxx=2e7, kyy=1.5e7, kxy=3e6, kyx=-3e6, cxx=300.0, cyy=250.0,
                      support=rj.Support(m=20.0, kxx=5e7, cxx=1e3)),
           rj.Bearing(8, kxx=3e7, cxx=200.0), rj.Bearing(10, kxx=2e7, cxx=150.0),
           rj.Bearing(6, node2=13, kxx=1e6, cxx=20.0)]
    return rj.Rotor(inner + outer, disks, brg, speed_ratios=[1.0, 1.4])


def test_refined_sweep_equals_dense_eig_cross_coupled():
    r = compressor(10, cxx=80.0, kxy=3e5, kyx=-3e5)
    c = _check_exact(r, np.linspace(0.0, 1500.0, 4), 8)
    d = rj.campbell(r, np.linspace(0.0, 1500.0, 4), 8, method="dense")
    np.testing.assert_allclose(np.asarray(c.eigenvalues), np.asarray(d.eigenvalues), rtol=1e-8)
    assert d.residual is None and d.method == "dense"


def test_crossings_of_a_refined_sweep_are_refined_on_the_full_model():
    """Critical speeds and the threshold speed from a refined sweep come from Newton on the full model's
    eigenpairs (no dense eig): the same crossings as from the dense sweep, to 1e-9 in speed."""
    r = compressor(6, cxx=100.0, kxy=2e4, kyx=-2e4)
    speeds = np.linspace(0.0, 3000.0, 31)
    c = rj.campbell(r, speeds, 6, method="refine")
    d = rj.campbell(r, speeds, 6, method="dense")
    cc, cd = rj.critical_speeds(r, c), rj.critical_speeds(r, d)
    assert len(cc) == len(cd) >= 4
    np.testing.assert_allclose([x.speed for x in cc], [x.speed for x in cd], rtol=1e-9)
    np.testing.assert_allclose([x.frequency for x in cc], [x.frequency for x in cd], rtol=1e-9)
    assert [x.whirl for x in cc] == [x.whirl for x in cd]
    tc = rj.stability_threshold(r, None, 6, campbell_result=c)
    td = rj.stability_threshold(r, None, 6, campbell_result=d)
    assert tc.status == td.status == "threshold"
    assert tc.speed == pytest.approx(td.speed, rel=1e-9)
    # the root is a crossing of the full model: Re(lambda) = 0 there (numpy's eig of the state matrix)
    w = _state_eigs(r, tc.speed)
    assert np.min(np.abs(np.real(w)) / np.abs(w)) < 1e-9


def test_refined_sweep_pedestal_two_shafts():
    r = _pedestal_dual()
    _check_exact(r, np.array([0.0, 700.0, 1400.0]), 8)


def test_modal_refine_and_method_option():
    r = compressor(10, cxx=80.0)
    m = rj.modal(r, 500.0, 6, method="refine")
    d = rj.modal(r, 500.0, 6, method="dense")
    assert m.method == "refine" and d.method == "dense" and m.residual.shape == (6,)
    np.testing.assert_allclose(np.asarray(m.eigenvalues), np.asarray(d.eigenvalues), rtol=1e-9)
    with pytest.raises(ValueError, match="modal.method"):
        rj.modal(r, 500.0, 6, method="fast")
    with pytest.raises(ValueError, match="campbell.method"):
        rj.campbell(r, np.array([0.0, 1.0]), 6, basis=rj.modal_basis(r, 12), method="refine")


def test_fallback_and_result_code(monkeypatch):
    r = compressor(10, cxx=80.0)
    sp = np.array([0.0, 900.0])
    ref = rj.campbell(r, sp, 6, method="dense")
    # every refined pair counted as having left its start: the dense fallback must give the same answer
    monkeypatch.setattr(cm, "_START_TOL", 0.0)
    c = rj.campbell(r, sp, 6, method="refine")
    np.testing.assert_allclose(np.asarray(c.eigenvalues), np.asarray(ref.eigenvalues), rtol=1e-9)
    assert int(c.result) == RESULTS.residual_too_large     # still "far" from the (dense) start by construction
    monkeypatch.setattr(cm, "_START_TOL", 1e-2)
    monkeypatch.setattr(cm._eigen, "RESIDUAL_TOL", 0.0)    # a tolerance nothing meets: the code says so
    c = rj.campbell(r, sp, 6, method="refine")
    assert int(c.result) == RESULTS.residual_too_large


def test_free_free_rotor_refines_its_rigid_body_modes_without_the_dense_fallback(monkeypatch):
    """A free-free rotor (no bearings) above the dense size: the rigid-body pairs (lambda ~ 0, defective)
    keep a round-off backward error and are not counted as having jumped modes, so no speed falls back to
    the dense eig (it did at every speed: a 50-element sweep 30x slower); elastic modes equal dense eig."""
    els = [rj.ShaftElement(L=0.1, outer_diameter=0.05, material=STEEL) for _ in range(16)]
    r = rj.Rotor(els, disks=[rj.Disk.from_geometry(5, STEEL, 0.07, 0.28, 0.05)])
    assert r.n_dof > cm.DENSE_MAX
    sp = np.array([0.0, 500.0, 1000.0])
    ref = rj.campbell(r, sp, 8, method="dense")

    def no_dense(*args, **kwargs):
        raise AssertionError("dense fallback used")
    monkeypatch.setattr(cm, "_dense_start_jit", no_dense)
    c = rj.campbell(r, sp, 8)
    assert c.method == "refine"
    res = np.asarray(c.residual)
    assert np.all(np.isfinite(res)) and res.max() < 1e-13
    rigid = np.asarray(ref.wd) == 0.0
    assert rigid.sum(axis=1).min() >= 2 and np.array_equal(np.asarray(c.wd) == 0.0, rigid)
    lam, lam_d = np.asarray(c.eigenvalues), np.asarray(ref.eigenvalues)
    by_size = lambda z: np.take_along_axis(z, np.argsort(np.abs(z), axis=1), axis=1)     # noqa: E731
    np.testing.assert_allclose(by_size(np.where(rigid, 0, lam)), by_size(np.where(rigid, 0, lam_d)), rtol=1e-8)


def test_refined_gradients_match_dense_and_central_differences():
    r0 = compressor(10, cxx=80.0, kxy=2e5, kyx=-2e5)
    sp = jnp.array([300.0, 800.0])

    def f(k, method):
        c = rj.campbell(r0.with_bearing(0, kxx=k), sp, 6, method=method)
        return c.wd[1, 2] + 0.1 * c.log_dec[0, 0]

    g = jax.grad(lambda k: f(k, "refine"))(1e6)
    gd = jax.grad(lambda k: f(k, "dense"))(1e6)
    h = 1e2
    fd = (f(1e6 + h, "refine") - f(1e6 - h, "refine")) / (2 * h)
    assert abs(g - gd) <= 1e-6 * abs(gd)
    assert abs(g - fd) <= 1e-5 * abs(fd)
    jf = jax.jacfwd(lambda k: f(k, "refine"))(1e6)
    assert abs(jf - gd) <= 1e-6 * abs(gd)


def test_no_recompilation_when_numbers_change():
    r = compressor(10, cxx=80.0)
    sp = np.linspace(0.0, 600.0, 3)
    rj.campbell(r, sp, 6, method="refine")
    n = cm.refined_jit._cache_size()
    rj.campbell(r.with_bearing(0, kxx=3e6), sp + 10.0, 6, method="refine")
    assert cm.refined_jit._cache_size() == n


@pytest.mark.slow
def test_default_is_refined_and_exact_on_50_elements():
    r = compressor(50, cxx=50.0, kxy=2e5, kyx=-2e5)
    assert r.n_dof > cm.DENSE_MAX
    sp = np.linspace(0.0, 1000.0, 5)
    c = rj.campbell(r, sp, 12)
    assert c.method == "refine"
    d = rj.campbell(r, sp, 12, method="dense")
    np.testing.assert_allclose(np.asarray(c.eigenvalues), np.asarray(d.eigenvalues), rtol=1e-8)
    _check_exact(r, sp[[0, -1]], 12)
