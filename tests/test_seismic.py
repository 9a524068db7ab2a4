"""Seismic outputs (rotorjax.analysis.base.seismic): bearing reactions against K u + C u' from the stored states,
reaction balance under slow base acceleration, the rigid model against closed forms and the stiff-beam
limit, clearance / film-thickness bookkeeping on a known signal, bad input, and the seismic notebook."""
import pathlib
import sys

import numpy as np
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax import Newmark
from rotorjax.analysis.base import seismic as S
from rotorjax.analysis.base.base_motion import BaseMotion

from test_notebooks import run_notebook

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "examples"))
from seismic_case import seismic_models, seismic_record  # noqa: E402  (example data, examples/)

W = 3000 * np.pi / 30                      # the paper's 3000 rpm [rad/s]
BEAM, RIGID, ORIGIN = seismic_models()


def _eig(M, C, G, K, speed):
    n = len(M)
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ (C + speed * G)]])
    lam = np.linalg.eigvals(A)
    return lam


def test_reactions_equal_K_u_plus_C_udot():
    """Beam model with cross-coupled bearing 0, spin and rocking base: the reactions equal -(K u + C u')
    written out from the raw coefficients and the stored full states (measured rel. error ~1e-16)."""
    rotor = BEAM.with_bearing(0, kxy=jnp.asarray(2e8), kyx=jnp.asarray(-1e8), cxy=jnp.asarray(3e5))
    _, mo = seismic_record(duration=1.0, dt=0.005, seed=1)
    r = S.seismic_response(rotor, np.asarray(mo.t), mo, speed=W, origin=ORIGIN, clearance=3e-4)
    q, v = np.asarray(r.transient.q), np.asarray(r.transient.v)
    coef = [(1e9, 2e8, -1e8, 1e9, 1e6, 3e5, 0.0, 1e6), (1e9, 0, 0, 1e9, 1e6, 0, 0, 1e6)]
    for j, (node, (kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy)) in enumerate(zip((2, 15), coef)):
        ix, iy = rotor.dof_index(node, "x"), rotor.dof_index(node, "y")
        fx = -(kxx * q[:, ix] + kxy * q[:, iy] + cxx * v[:, ix] + cxy * v[:, iy])
        fy = -(kyx * q[:, ix] + kyy * q[:, iy] + cyx * v[:, ix] + cyy * v[:, iy])
        F = np.stack([fx, fy], 1)
        assert np.max(np.abs(r.reaction[:, j] - F)) <= 1e-12 * np.max(np.abs(F))
        assert np.array_equal(r.displacement[:, j], q[:, [ix, iy]])
    assert r.transient.ok and np.all(np.isfinite(r.reaction)) and np.max(np.abs(r.reaction)) > 1e4


@pytest.mark.parametrize("which", ["rigid", "beam"])
def test_reactions_balance_slow_base_acceleration(which):
    """Slow base acceleration a(t) = A (1 - cos(w t)) / 2 (w = 2 rad/s, far below the ~150+ rad/s modes), at
    3000 rpm: the sum of the bearing reactions equals (paper's 24,000 + 5,000 kg) * a(t), both directions,
    within 1e-3 of m max|a| (inertia of the rotor's own motion ~ (w / w_n)^2; measured ~1e-4)."""
    t = np.linspace(0.0, 4.0, 401)
    A = np.array([3.0, -1.5, 0.0])
    acc = np.outer(0.5 * (1.0 - np.cos(2.0 * t)), A)
    r = S.seismic_response(RIGID if which == "rigid" else BEAM, t, BaseMotion(t=t, accel=acc), speed=W,
                           origin=ORIGIN, solver=Newmark(substeps=2))
    total = r.reaction.sum(axis=1)
    m = 24000.0 + 5000.0
    err = np.max(np.abs(total - m * acc[:, :2])) / (m * np.max(np.abs(A)))
    assert err < 1e-3, err


def test_rigid_model_closed_form():
    """Symmetric rigid rotor (G midway, bearings at +-a, k each, undamped): translation sqrt(2k/m), conical
    whirl roots of Id w^2 -+ Ip W w - 2 k a^2 = 0; and T^T M T = diag(m, m, Id, Id) (rel. 1e-12)."""
    m, Id, Ip, a, k, Om = 2000.0, 800.0, 300.0, 0.6, 4e7, 500.0
    rr = S.rigid_rotor(m, Id, Ip, 1.0, (1.0 - a, 1.0 + a), [rj.Bearing(0, kxx=k), rj.Bearing(0, kxx=k)])
    M, C, G, K = rr.system(Om)
    assert np.allclose(M, np.diag([m, m, Id, Id]), rtol=1e-12, atol=1e-12 * m)
    got = np.sort(np.abs(_eig(M, C, G, K, Om).imag))[::2]
    disc = np.sqrt((Ip * Om) ** 2 + 8 * Id * k * a**2)
    ref = np.sort([np.sqrt(2 * k / m)] * 2 + [(disc - Ip * Om) / (2 * Id), (disc + Ip * Om) / (2 * Id)])
    assert np.max(np.abs(got - ref) / ref) < 1e-10


def test_rigid_model_is_the_stiff_beam_limit():
    """Paper 003 beam model with soft bearings (1e7 N/m, undamped) at 3000 rpm, shaft E and G scaled by s:
    its 8 lowest eigenvalues tend to those of the rigid model with the same mass properties (rigid_rotor of
    mass_properties): measured rel. error 2.1e-6 at s = 1e3, 1.3e-7 at s = 1e4 (beyond ~1e5 round-off of the
    stiff state matrix dominates)."""
    beam, rigid, _ = seismic_models(k=1e7, c=0.0)
    lr = _eig(*rigid.system(W), W)
    lr = lr[np.argsort(lr.imag)]
    errs = []
    for s in (1e3, 1e4):
        sy = rj.assemble(beam.with_shaft(E=beam.shaft.E * s, G=beam.shaft.G * s), W)
        lam = _eig(*(np.asarray(x) for x in (sy.M, sy.C, sy.G, sy.K)), W)
        lam = lam[np.argsort(np.abs(lam))][:8]
        errs.append(np.max(np.abs(lam[np.argsort(lam.imag)] - lr) / np.abs(lr)))
    assert errs[0] < 1e-5 and errs[1] < 1e-6 and errs[1] < errs[0] / 5, errs


def test_clearance_and_film_bookkeeping_on_known_signal():
    """u0 = (A sin(pi t), 0) with A = 100 um, static offset (20 um, 0), c = 200 um: peak |u| 100 um at
    t = 0.5, clearance ratio 0.6, h_min 80 um at t = 0.5 and 180 um at t = 0; bearing 1 u = (0, -A/2 sin);
    reactions (3, 4) * s: peak 5 s at the peak of s."""
    t = np.linspace(0.0, 1.0, 1001)
    A, s = 1e-4, np.sin(np.pi * t)
    u = np.zeros((t.size, 2, 2))
    u[:, 0, 0], u[:, 1, 1] = A * s, -0.5 * A * s
    F = np.zeros_like(u)
    F[:, 0], F[:, 1] = np.outer(s, [3.0, 4.0]), np.outer(s, [-6e3, 8e3])
    r = S.SeismicResult(t=t, displacement=u, velocity=0 * u, reaction=F, clearance=[2e-4, 1e-4],
                        offset=[[2e-5, 0.0], [0.0, 0.0]])
    pk, tp = r.peak_displacement
    assert np.allclose(pk, [A, A / 2], rtol=1e-12) and np.allclose(tp, 0.5)
    ratio, tr = r.clearance_ratio
    assert np.allclose(ratio, [0.6, 0.5], rtol=1e-12) and np.allclose(tr, 0.5)
    h, th = r.min_film
    assert np.allclose(h, [8e-5, 5e-5], rtol=1e-12) and np.allclose(th, 0.5)
    assert np.isclose(r.film_thickness[0, 0], 1.8e-4, rtol=1e-12)
    fp, tf = r.peak_reaction
    assert np.allclose(fp, [5.0, 1e4], rtol=1e-12) and np.allclose(tf, 0.5)
    assert r.summary()[1]["clearance_ratio"] == pytest.approx(0.5)
    ax = r.plot()
    assert len(ax[0].get_lines()) == 2 and np.isclose(np.max(ax[1].get_lines()[0].get_ydata()), 0.6)


def test_rocking_from_translation():
    """w = (a_y, -a_x, 0) / c (plane wave along the rotor axis)."""
    tr, rk = seismic_record(duration=2.0, dt=0.01, wave_speed=400.0, seed=2)
    a = np.asarray(tr.accel)
    assert np.allclose(np.asarray(rk.omega), np.stack([a[:, 1], -a[:, 0], 0 * a[:, 0]], 1) / 400.0, rtol=1e-14)
    assert np.isclose(np.max(np.abs(a[:, 0])), 0.35 * 9.80665) and np.isclose(np.max(np.abs(a[:, 1])),
                                                                               0.35 * 9.80665 * 2 / 3)


def test_bad_input():
    t = np.linspace(0.0, 0.1, 11)
    mo = BaseMotion(t=t, accel=np.zeros((11, 3)))
    with pytest.raises(ValueError, match=r"clearance\[1\]: the radial clearance must be positive.*-0.001"):
        S.seismic_response(RIGID, t, mo, clearance=[3e-4, -1e-3])
    with pytest.raises(ValueError, match=r"clearance\[0\]: .*positive.*0.0"):
        S.SeismicResult(t=t, displacement=np.zeros((11, 1, 2)), velocity=None, reaction=None, clearance=0.0)
    with pytest.raises(ValueError, match="bearing index 5 does not exist.*2 bearings"):
        S.seismic_response(BEAM, t, mo, bearings=(0, 5))
    with pytest.raises(ValueError, match="expected one clearance per bearing"):
        S.seismic_response(BEAM, t, mo, clearance=[1e-4, 1e-4, 1e-4])
    res = rj.transient(BEAM, t)
    with pytest.raises(ValueError, match=r"saveat=SaveAt\(velocity=True\)"):
        S.bearing_response(BEAM, res)
    with pytest.raises(ValueError, match="needs the bearing clearances"):
        S.SeismicResult(t=t, displacement=np.zeros((11, 1, 2)), velocity=None, reaction=None).min_film
    with pytest.raises(ValueError, match="z_bearings"):
        S.rigid_rotor(1.0, 1.0, 1.0, 0.0, (0.0, 0.0), [rj.Bearing(0, kxx=1.0)] * 2)


def test_seismic_notebook():
    """notebooks/seismic.ipynb (seeded record): all peaks finite; the beam model's largest peak reaction exceeds
    the rigid model's in every case and its bearing-1 displacement by > 3 % (measured +4 .. +17 %); base
    rotation raises bearing 2's peak reaction by > 10 % (measured ~ +15 %); spin changes the rigid model's
    peaks by < 2 % (measured <= 1 %) and raises the beam's bearing-1 displacement (measured +3 .. +10 %)."""
    ns = run_notebook("seismic.ipynb")
    peaks = ns["peaks"]                  # {(model, spin, rotation): (peak |u| per bearing, peak |F| per bearing)}
    assert len(peaks) == 8
    for (model, spin, rot), (u, f) in peaks.items():
        assert np.all(np.isfinite(u)) and np.all(np.isfinite(f)) and np.all(f > 0) and np.all(u < 3e-4)
        if model == "beam":
            ur, fr = peaks[("rigid", spin, rot)]
            assert f.max() > fr.max() and u[0] > 1.03 * ur[0]
    for model in ("rigid", "beam"):
        for spin in (False, True):
            assert peaks[(model, spin, True)][1][1] > 1.10 * peaks[(model, spin, False)][1][1]
    for rot in (False, True):
        (u0, f0), (u1, f1) = peaks[("rigid", False, rot)], peaks[("rigid", True, rot)]
        assert np.all(np.abs(u1 / u0 - 1) < 0.02) and np.all(np.abs(f1 / f0 - 1) < 0.02)
        assert peaks[("beam", True, rot)][0][0] > peaks[("beam", False, rot)][0][0]
