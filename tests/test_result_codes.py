"""One failure model: every result code the analyses use is reachable, and ``throw=True`` raises with it.

Transient codes (successful, clearance_exceeded, diverged) are exercised in
``tests/test_transient.py::test_failure_is_recorded_and_the_state_frozen``.
"""
from __future__ import annotations

import numpy as np
import pytest
import jax.numpy as jnp

import rotorjax as rj
from rotorjax._results import RESULTS, ResultError
from rotorjax.design import critical_speed, threshold_speed
from rotorjax.design.sensitivity import root_result

from helpers import compressor


def bare_rotor(n=4):
    mat = rj.Material(E=211e9, rho=7810)
    return rj.Rotor([rj.ShaftElement(L=0.2, outer_diameter=0.05, material=mat) for _ in range(n)])


def test_threshold_codes_and_throw():
    speeds = np.linspace(10.0, 600.0, 12)
    stable = rj.stability_threshold(compressor(6, cxx=300.0), speeds, n_modes=4)
    assert stable.status == "stable" and int(stable.result) == RESULTS.no_root_in_range
    with pytest.raises(ResultError, match=r"stability_threshold: no root .*result code 5: no_root_in_range"):
        rj.stability_threshold(compressor(6, cxx=300.0), speeds, n_modes=4, throw=True)
    start = rj.stability_threshold(compressor(6, cxx=0.0, kxy=5e4, kyx=-5e4), speeds, n_modes=4)
    assert start.status == "unstable_at_start" and int(start.result) == RESULTS.unstable_at_start
    onset = rj.stability_threshold(compressor(6, cxx=20.0, kxy=2e4, kyx=-2e4), speeds, n_modes=4)
    assert onset.status == "threshold" and onset.successful and int(onset.result) == RESULTS.successful


def test_forced_singular_code():
    r = compressor(6, cxx=0.0)                       # undamped: a resonance on a grid point is singular
    wn = float(rj.modal(r, 0.0, 2).wn[0])
    res = rj.harmonic_response(r, 0.0, jnp.array([0.5 * wn, wn]), jnp.zeros(r.n_dof).at[r.dof_index(3, "x")].set(1.0))
    assert np.asarray(res.singular).tolist() == [False, True]
    assert np.asarray(res.result).tolist() == [RESULTS.successful, RESULTS.singular]
    with pytest.raises(ResultError, match=r"ForcedResponse: a linear system was singular .*batch element 1"):
        res.check()


def test_unsupported_rotor_is_refused_by_synchronous_critical_speeds_and_manoeuvre_static():
    free = bare_rotor()
    # a free-free rotor is handled by deflating its rigid-body modes (tests/test_audit.py); a negative
    # stiffness stronger than the supports (indefinite K) has no critical speeds of this form: refused
    mat = rj.Material(E=211e9, rho=7810)
    pulled = rj.Rotor([rj.ShaftElement(L=0.2, outer_diameter=0.05, material=mat) for _ in range(4)],
                      bearings=[rj.Bearing(0, kxx=1e6), rj.Bearing(4, kxx=1e6)],
                      nodal=[rj.NodalElement(2, K=np.diag([-5e7, -5e7, 0.0, 0.0]))])
    with pytest.raises(ResultError, match=r"synchronous_critical_speeds: the stiffness matrix .* indefinite"):
        rj.synchronous_critical_speeds(pulled)
    sp, _ = rj.synchronous_critical_speeds(pulled, throw=False)          # the raw numbers, on request
    assert sp.shape == (8,)
    motion = rj.BaseMotion(accel=(0.0, 9.81, 0.0))
    with pytest.raises(ResultError, match=r"manoeuvre_static: a linear system was singular .*result code 4"):
        rj.manoeuvre_static(free, motion)
    q = rj.manoeuvre_static(compressor(6), motion)
    assert np.all(np.isfinite(np.asarray(q)))


def test_newton_roots_are_guarded_and_checked():
    r = compressor(6, cxx=20.0)
    camp = rj.campbell(r, np.linspace(0.0, 900.0, 16), 4, harmonics=(1,))
    seed = camp.critical[0]
    s = critical_speed(r, seed)
    assert np.isfinite(float(s)) and int(root_result(s, jnp.asarray(1j * float(s)), 0.0, 1.0, 1.0)) == 0
    # a seed on a mode that never crosses: Newton ends off a root -> max_iterations_reached; NaN seed -> nonfinite
    import dataclasses
    far = dataclasses.replace(seed, speed=float("nan"))
    with pytest.raises(ResultError, match=r"critical_speed: a non-finite value .*result code 7: nonfinite"):
        critical_speed(r, far)
    assert not np.isfinite(float(critical_speed(r, far, throw=False)))
    th = rj.stability_threshold(compressor(6, cxx=20.0, kxy=2e4, kyx=-2e4), np.linspace(10.0, 600.0, 12), n_modes=4)
    assert np.isfinite(float(threshold_speed(compressor(6, cxx=20.0, kxy=2e4, kyx=-2e4), th)))
    assert int(root_result(jnp.asarray(100.0), jnp.asarray(5.0 + 50j), 0.0, 1.0, 1.0)) == RESULTS.max_iterations_reached


def test_equilibrium_result_codes():
    eq = rj.static_equilibrium(compressor(6), gravity=(0.0, -9.81))
    assert int(eq.result) == RESULTS.successful
    j = rj.forces.ShortJournalBearing(0, radius=0.025, length=0.02, clearance=1e-4, viscosity=0.02)
    r = bare_rotor()
    els = [j, rj.forces.ShortJournalBearing(4, radius=0.025, length=0.02, clearance=1e-4, viscosity=0.02)]
    no_load = rj.static_equilibrium(r, els, speed=0.0, gravity=(0.0, -9.81), max_iter=5, raise_on_failure=False)
    assert int(no_load.result) in (RESULTS.max_iterations_reached, RESULTS.nonfinite)
    # the old spelling of the iteration cap still works (same compiled program), with a DeprecationWarning
    with pytest.warns(DeprecationWarning, match="'maxiter=' is deprecated"):
        old = rj.static_equilibrium(r, els, speed=0.0, gravity=(0.0, -9.81), maxiter=5, raise_on_failure=False)
    assert int(old.result) == int(no_load.result) and int(old.iterations) == int(no_load.iterations)


def test_identification_result_code_and_throw():
    from rotorjax.design import identify_bearings
    from rotorjax.design.identify import UnbalanceMeasurement
    r = compressor(6, cxx=200.0)
    unb = [rj.Unbalance(node=3, amount=1e-4)]
    sp = np.linspace(100.0, 500.0, 6)
    resp = rj.unbalance_response(r, sp, unb)
    meas = [UnbalanceMeasurement(speeds=sp, unbalances=tuple(unb), probes=((3, "x"),),
                                 values=np.asarray(resp.x[:, 3])[:, None])]
    with pytest.raises(ResultError, match=r"identify_bearings: an iteration did not converge .*after 1 iterations"):
        identify_bearings(r, meas, bearings=(0,), coefficients=("kxx", "cxx"),
                          start={(0, "kxx"): 2e6, (0, "cxx"): 400.0}, max_iter=1)
    res = identify_bearings(r, meas, bearings=(0,), coefficients=("kxx", "cxx"),
                            start={(0, "kxx"): 2e6, (0, "cxx"): 400.0}, max_iter=1, throw=False)
    assert int(res.result) == RESULTS.max_iterations_reached and not res.successful
