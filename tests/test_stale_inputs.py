"""Issue 12 items 6, 8, 9 (the eigenvalue analyses): one stability tolerance, free-free rotors, coarse-grid
tracking flagged, stale Campbell results and malformed bases refused."""
import importlib

import numpy as np
import pytest

import rotorjax as rj
from rotorjax._results import RESULTS

from helpers import STEEL, compressor


def _free():
    els = [rj.ShaftElement(L=0.25, outer_diameter=0.05, material=STEEL) for _ in range(6)]
    return rj.Rotor(els, disks=[rj.Disk.from_geometry(2, STEEL, 0.07, 0.28, 0.05)])


def test_free_free_rotor_reads_stable_everywhere():
    free = _free()
    m = rj.modal(free, 0.0, 8)
    assert np.sum(np.asarray(m.wn) == 0) == 4          # four rigid-body modes, eigenvalues ~1e-4 round-off
    assert np.max(np.real(np.asarray(m.eigenvalues))) > 0   # round-off of zero is positive for some
    assert m.stable
    sp = np.linspace(0.0, 1000.0, 11)
    c = rj.campbell(free, sp, 8)
    assert not np.asarray(c.unstable).any()
    thr = rj.stability_threshold(free, sp, 8, campbell_result=c)
    assert thr.status == "stable"
    # rigid-body modes follow rigid-body candidates: no jump on the rigid space after the first step
    assert np.min(np.asarray(c.mac_min)[2:]) > 0.99


def test_stability_tolerance_shared():
    r = compressor(6)                                  # undamped: conservative, Re(lambda) round-off only
    m = rj.modal(r, 300.0, 8)
    assert m.stable
    c = rj.campbell(r, np.array([0.0, 300.0]), 8)
    assert not np.asarray(c.unstable).any()
    lam = np.array([1e-3 + 100j, 2e-8 + 100j, -1.0 + 100j, 1e-4 + 0j])
    wn = np.array([100.0, 100.0, 100.0, 0.0])
    np.testing.assert_array_equal(importlib.import_module("rotorjax.analysis.linear.modal").unstable_mask(lam, wn), [True, False, False, False])


def test_coarse_grid_tracking_is_flagged():
    r = compressor(6, cxx=50.0)
    coarse = rj.campbell(r, np.linspace(0.0, 3000.0, 3), 12)
    assert int(coarse.result) == RESULTS.tracking_uncertain
    assert coarse.uncertain_speeds.shape[1] == 2 and coarse.uncertain_speeds.shape[0] >= 1
    fine = rj.campbell(r, np.linspace(0.0, 1047.0, 101), 12)
    assert int(fine.result) == RESULTS.successful and fine.uncertain_speeds.shape == (0, 2)


def test_stale_campbell_result_refused():
    a, b = compressor(6), compressor(6, kxx=2e6)
    sp = np.linspace(0.0, 3000.0, 31)
    ca = rj.campbell(a, sp, 6)
    assert rj.critical_speeds(a, ca)                   # the right rotor works
    with pytest.raises(ValueError, match="another rotor"):
        rj.critical_speeds(b, ca)
    with pytest.raises(ValueError, match="another rotor"):
        rj.stability_threshold(b, sp, 6, campbell_result=ca)
    with pytest.raises(ValueError, match="stability_threshold.speeds"):
        rj.stability_threshold(a, sp[:10], 6, campbell_result=ca)
    assert rj.stability_threshold(a, None, 6, campbell_result=ca).status == "stable"


@pytest.mark.parametrize("shape", [(10, 4), (28,), (28, 0), (28, 4, 1)])
def test_wrong_shape_basis_refused(shape):
    r = compressor(6)
    T = np.ones(shape)
    with pytest.raises(ValueError, match="modal.basis"):
        rj.modal(r, 0.0, 2, basis=T)
    with pytest.raises(ValueError, match="campbell.basis"):
        rj.campbell(r, np.array([0.0, 10.0]), 2, basis=T)
