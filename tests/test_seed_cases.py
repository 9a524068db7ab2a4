"""The source documents' own case studies, each a model in examples/ (docs/seed_cases.md).

Hassan (2000), "Bearing dynamics analysis using finite element method" (MSc thesis, Basrah), Appendix B
cases 2-6 (case 1, Ozguven & Ozkan, is tests/test_modal.py), and the hydropower unit and tilting-pad rig
of the MSc thesis "Rotor dynamic modeling of hydropower rotors by 3D-finite element analysis" (Simcenter
Nastran, 2022; sections 4.3-4.4). The extracted thesis text is garbled in places (exponents, geometry);
each test says what it follows, what it could not read and what was chosen instead (the example files
say the same next to the numbers).

Speed: the models share shapes where they can, and the variants of one case are made with
``Rotor.with_bearing`` / ``with_shaft`` (numbers only, so the compiled programs are reused).
"""
from pathlib import Path

import numpy as np
import pytest

import rotorjax as rj
from rotorjax import Forcing, Newmark, SaveAt
from rotorjax.io import load_model
from rotorjax.model import add_bearings

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
CROSS = ("kxy", "kyx", "cxy", "cyx")
DAMPING = ("cxx", "cyy", "cxy", "cyx")


def variant(rotor, cross=1.0, damping=1.0):
    """The rotor with every bearing's cross-coupled terms scaled by ``cross`` and damping by ``damping``."""
    for i in range(rotor.n_bearings):
        b = rotor.bearing(i)
        ch = {f: getattr(b, f) * (cross if f in CROSS else 1.0) * (damping if f in DAMPING else 1.0)
              for f in set(CROSS) | set(DAMPING)}
        rotor = rotor.with_bearing(i, **ch)
    return rotor


# ------------------------------------------------------------------------------------ Hassan (2000) case 2
@pytest.fixture(scope="module")
def case2():
    return load_model(EXAMPLES / "hassan2000_case2_internal_damping.toml")


CASE2_SPEEDS = np.linspace(50.0, 3000.0, 60)


def test_case2_internal_damping_threshold(case2):
    """Hassan (2000) section 5.2.1, Fig. 5.1 and Table 5.3 (case 2 without the cross-coupling).

    * A-I (internal viscous damping, no bearing damping): the thesis finds the first forward mode unstable
      from 520.6 rad/s. With no other damping the threshold is exactly where the forward whirl speed meets
      the speed, i.e. the forward critical speed (Zorzi & Nelson 1977): the root-found threshold's whirl
      frequency equals the speed to 1e-6 (nothing in the root finding imposes it), and the thesis's value to 1 %
      (measured 0.8 %: the thesis's 8-element model gives 512.9 rad/s for case 1's 520.1).
    * A-II (with bearing damping 1.75e3 N s/m): Table 5.3 lists 942.47 rad/s (Rouch & Kao 1980),
      1045.0 (Mushtaq) and 1279.8 (the thesis); they differ by 36 %. rotorjax gives 929.97 rad/s, 1.3 %
      from Rouch & Kao (tolerance 2 %) and outside the thesis's own value, which is not reproduced.
    * The hysteretic loss factor 0.0002 moves the threshold by 0.1 % (thesis, Figs. 5.30-5.33: "no effect").
    Not readable: Fig. 5.1-5.2's curves (only the numbers quoted in the text are used).
    """
    hyst = variant(case2, cross=0.0)                           # A-II with the hysteretic damping as printed
    nocross = hyst.with_shaft(eta_h=0.0 * hyst.shaft.eta_h)   # A-II: internal viscous damping only
    a1 = variant(nocross, damping=0.0)
    th1 = rj.stability_threshold(a1, CASE2_SPEEDS, n_modes=6)
    assert th1.status == "threshold" and th1.whirl == rj.FORWARD
    assert float(th1.whirl_ratio) == pytest.approx(1.0, rel=1e-6)
    assert float(th1.speed) == pytest.approx(520.6, rel=0.01)

    th2 = rj.stability_threshold(nocross, CASE2_SPEEDS, n_modes=6)
    assert th2.status == "threshold" and th2.whirl == rj.FORWARD
    assert float(th2.speed) == pytest.approx(942.47, rel=0.02)
    assert float(th2.speed) > 1.7 * float(th1.speed)          # bearing damping raises the threshold
    th3 = rj.stability_threshold(hyst, CASE2_SPEEDS, n_modes=6)
    assert abs(float(th3.speed) / float(th2.speed) - 1.0) < 2e-3


def test_case2_cross_coupling(case2):
    """Hassan (2000) section 5.2.1 and Fig. 5.2: "the cross-coupled coefficients improve the critical and
    threshold speed", with a second instability "because the cross stiffness is negative".

    With the thesis's signs (Kyz = -Kzy < 0, i.e. kxy < kyx in rotorjax's axes) the cross-coupling does work
    against forward whirl and for backward whirl (work per cycle of a circular orbit ``pi r^2 (kxy - kyx)``):
    * a small amount raises the forward threshold monotonically (checked at 0, 1e5, 1e6 N/m);
    * at the printed magnitude (1.7e7 N/m, as large as the direct stiffness) the backward mode is unstable
      from the lowest speed; with the signs mirrored the forward mode is. The thesis's thresholds with
      cross-coupling (531.7 and 1504.9 rad/s, Fig. 5.1) are not reproduced: its model cannot be stable there
      with 1.75e3 N s/m of bearing damping (log decrement of the backward mode at 50 rad/s: -1.04).
    """
    nocross = variant(case2, cross=0.0)
    speeds = []
    for kc in (1e5, 1e6):
        r = nocross
        for i in (0, 1):
            r = r.with_bearing(i, kxy=-kc, kyx=kc)
        th = rj.stability_threshold(r, CASE2_SPEEDS, n_modes=6)
        assert th.status == "threshold" and th.whirl == rj.FORWARD
        speeds.append(float(th.speed))
    th0 = rj.stability_threshold(nocross, CASE2_SPEEDS, n_modes=6)
    assert float(th0.speed) < speeds[0] < speeds[1]
    full = rj.stability_threshold(case2, CASE2_SPEEDS, n_modes=6)
    assert full.status == "unstable_at_start" and full.whirl == rj.BACKWARD
    mirrored = variant(case2, cross=-1.0)
    th = rj.stability_threshold(mirrored, CASE2_SPEEDS, n_modes=6)
    assert th.status == "unstable_at_start" and th.whirl == rj.FORWARD


# ------------------------------------------------------------------------------------ Hassan (2000) case 3
@pytest.fixture(scope="module")
def case3():
    return load_model(EXAMPLES / "hassan2000_case3_heavy_rotor.toml")


def test_case3_unbalance_response_fig_5_3(case3):
    """Hassan (2000) section 5.2.2, Fig. 5.3: unbalance response at the bearing of the Soni & Srinivasan
    rotor, e = 0.1 mm on the 24,000 kg disk, 390-1290 rpm.

    Thesis: "the critical speed in the damped case shifts towards the right" and "the cross-coupled peak
    response is higher than the direct damping peak response". Checked:
    * direct stiffness only (undamped): at each response peak (refined on a 5 rpm grid) the modal analysis
      at that speed has a mode whirling at the running speed to 0.1 %, backward at the lower peak and
      forward at the upper (independent eigenproblem; measured 729.6 and 817.0 rpm, the synchronous
      critical speeds);
    * with the direct damping the single peak lies above the undamped forward critical speed (measured
      826 vs 817 rpm);
    * with cross-coupled stiffness and damping added the damped peak is higher (measured 1.44e-4 vs
      1.02e-4 m at bearing 1);
    (The slow test below checks the response against a reduced-basis solve.)
    Not readable: the shaft diameter and most powers of ten of the bearing coefficients (choices in the
    example file), Fig. 5.3's curves; so no amplitude of the thesis is compared.
    """
    speeds = rj.rpm_to_rads(np.linspace(390.0, 1290.0, 181))
    unb = [rj.Unbalance(node=4, amount=24000.0 * 1e-4)]
    direct = variant(case3, cross=0.0, damping=0.0)
    res = rj.unbalance_response(direct, speeds, unb)
    pk = sorted(float(p.speed) for p in rj.peaks(res, 0))
    assert len(pk) == 2
    whirls = []
    for s in pk:                      # a mode whirls at the running speed there (modal shared with case 5)
        m = rj.modal(direct, s, n_modes=4)
        j = int(np.argmin(np.abs(np.asarray(m.wd) - s)))
        assert float(m.wd[j]) == pytest.approx(s, rel=1e-3)
        whirls.append(int(m.whirl[j]))
    assert whirls == [rj.BACKWARD, rj.FORWARD]
    w_fwd = pk[1]

    damped = variant(case3, cross=0.0)
    pd = rj.peaks(rj.unbalance_response(damped, speeds, unb), 0)
    assert len(pd) == 1 and float(pd[0].speed) > 1.005 * w_fwd
    full = rj.unbalance_response(case3, speeds, unb)
    pf = rj.peaks(full, 0)
    assert len(pf) == 1 and float(pf[0].amplitude) > 1.2 * float(pd[0].amplitude)



@pytest.mark.slow
def test_case3_reduced_basis_matches_direct(case3):
    """Second method for case 3's response (Fig. 5.3): a 12-mode reduced basis (``modal_basis``) reproduces
    the direct solve at bearing 1 to 1e-4 of the peak (measured 2e-6)."""
    speeds = rj.rpm_to_rads(np.linspace(390.0, 1290.0, 181))
    unb = [rj.Unbalance(node=4, amount=24000.0 * 1e-4)]
    full = rj.unbalance_response(case3, speeds, unb)
    red = rj.unbalance_response(case3, speeds, unb, basis=rj.modal_basis(case3, 12, speed=float(speeds[90])))
    a, b = np.asarray(full.amplitude(0)), np.asarray(red.amplitude(0))
    assert np.max(np.abs(a - b)) < 1e-4 * a.max()


# ------------------------------------------------------------------------------------ Hassan (2000) case 4
def test_case4_bearing_terms_fig_5_4():
    """Hassan (2000) section 5.2.2, Fig. 5.4: unbalance response at the bearing of Rao's (1985) 2.54 cm
    shaft with the bearing terms added one after the other (direct stiffness K, cross stiffness Kc, direct
    damping C, cross damping Cc).

    * Independent check: with K only, the response peaks (refined on a 1.7 rpm grid) sit at the
      synchronous critical speeds to 1e-4, and those lie within 1.5 % of the pinned-pinned Euler-Bernoulli
      value ``(pi / L)^2 sqrt(E I / (rho A))`` = 3075 rpm (bearings 50 times stiffer than the shaft; measured
      -0.9 % and -0.3 %, from shear, rotary inertia and bearing flexibility).
    * Thesis: "direct bearing damping reduces the unbalance response in the region of the critical speeds
      and the peaks are shifted to the right": reproduced - the peaks fall more than 1000-fold and both move
      up (measured +0.09 and +1.15 rpm).
    * Thesis: "the cross-coupled damping increase[s] the response": reproduced for the upper peak (measured
      +3 %), not for the lower one (-10 %); both directions are asserted as measured.
    Not readable (choices in the example file): the moduli (printed G > E), the length, Kzz's power of ten,
    the unbalance; so Fig. 5.4's amplitudes are not compared.
    """
    rotor = load_model(EXAMPLES / "hassan2000_case4_rao_shaft.toml")
    speeds = rj.rpm_to_rads(np.linspace(2900.0, 3200.0, 181))
    unb = [rj.Unbalance(node=4, amount=1e-4)]

    def bearing_peaks(r):
        res = rj.unbalance_response(r, speeds, unb)
        return sorted((float(p.speed), float(p.amplitude)) for p in rj.peaks(res, 0))

    k_only = variant(rotor, cross=0.0, damping=0.0)
    pk = bearing_peaks(k_only)
    cs, _ = rj.synchronous_critical_speeds(k_only, n_modes=2)
    np.testing.assert_allclose([s for s, _ in pk], np.sort(np.asarray(cs)), rtol=1e-4)
    E, rho, d, L = 2.068e11, 7833.0, 0.0254, 1.0
    w_eb = (np.pi / L) ** 2 * np.sqrt(E * (np.pi * d**4 / 64) / (rho * np.pi * d**2 / 4))
    np.testing.assert_allclose(np.asarray(cs), w_eb, rtol=0.015)

    c = rotor
    for i in (0, 1):
        c = c.with_bearing(i, kxy=0.0, kyx=0.0, cxy=0.0, cyx=0.0)
    pc = bearing_peaks(c)
    cc = rotor.with_bearing(0, kxy=0.0, kyx=0.0).with_bearing(1, kxy=0.0, kyx=0.0)      # K, C and Cc
    pcc = bearing_peaks(cc)
    assert len(pc) == len(pcc) == 2
    for (s0, a0), (s1, a1) in zip(pk, pc):
        assert a1 < 1e-3 * a0 and s1 > s0
    assert pcc[1][1] > 1.02 * pc[1][1] and pcc[0][1] < 0.95 * pc[0][1]


# ------------------------------------------------------------------------------------ Hassan (2000) case 5
CASE5_SPEED = rj.rpm_to_rads(1000.0)
CASE5_FORCE = [(4, "x", 1e4, -np.pi / 2)]          # F = 10 sin(100 t) kN at the disk (thesis y = rotorjax x)


@pytest.fixture(scope="module")
def case5():
    return load_model(EXAMPLES / "hassan2000_case5_forced.toml")


def test_case5_forced_response_and_stability(case5):
    """Hassan (2000) section 5.2.3, Figs. 5.9-5.14: F = 10 sin(100 t) kN at 1000 rpm.

    * Thesis: without the cross-coupled coefficients the rotor is stable (Figs. 5.9-5.11), with them unstable
      (Figs. 5.12-5.14). Reproduced from the eigenvalues at 1000 rpm: all log decrements > 0.05 without
      (measured min 0.096), the backward modes unstable with (measured log dec -1.35 and -2.14; the
      cross-coupling is as large as the direct stiffness and does work on backward whirl, kxy < kyx).
    * Independent check of the steady amplitude: 100 rad/s is far below the first mode (1195 rad/s), the
      force sits at mid-span, so each bearing carries about F / 2: the bearing amplitude is
      ``F / (2 k) / (1 - (w / w_1)^2)`` = 1.150e-4 m to 0.5 % (measured 0.07 %).
    Not reproduced: the thesis's plotted amplitudes (about 4e-4 m at the bearing, 5.5e-4 m at the disk
    including the start-up transient) are 2.4-3.3 times the measured 1.22e-4 / 2.28e-4 m peaks of the
    transient; the shaft geometry and the disk inertias are not legible (choices in the example file).
    """
    nocross = variant(case5, cross=0.0)
    m0 = rj.modal(nocross, CASE5_SPEED, n_modes=4)
    assert np.all(np.asarray(m0.log_dec) > 0.05)
    m1 = rj.modal(case5, CASE5_SPEED, n_modes=4)
    ld = np.asarray(m1.log_dec)
    assert np.all(ld[np.asarray(m1.whirl) == rj.BACKWARD] < -1.0) and not m1.stable

    h = rj.harmonic_response(nocross, CASE5_SPEED, 100.0, CASE5_FORCE)
    w1 = float(np.min(np.asarray(m0.wd)))
    ref = 1e4 / (2 * 4.378e7) / (1.0 - (100.0 / w1) ** 2)
    for node in (0, 8):
        assert abs(complex(np.asarray(h.dof(node, "x"))[0])) == pytest.approx(ref, rel=5e-3)


@pytest.mark.slow
def test_case5_transient_settles_to_harmonic_response(case5):
    """Second method for case 5 without cross-coupling: the Newmark transient from rest (0.4 s, as Fig. 5.9)
    ends on the harmonic solution ``Re(X e^{i w t})`` to 1.5e-3 of its amplitude at bearing and disk (the
    free vibration decays as exp(-0.015 * 1195 t); Newmark's phase error over 6 periods at 800 steps per
    period is about 5e-4; measured 3.9e-4)."""
    import jax.numpy as jnp
    nocross = variant(case5, cross=0.0)
    h = rj.harmonic_response(nocross, CASE5_SPEED, 100.0, CASE5_FORCE)
    i = nocross.dof_index(4, "x")
    t = np.linspace(0.0, 0.4, 801)
    tr = rj.transient(nocross, t, speed=CASE5_SPEED,
                      forcing=Forcing(force=lambda s: jnp.zeros(nocross.n_dof).at[i].set(1e4 * jnp.sin(100.0 * s))),
                      solver=Newmark(substeps=4), saveat=SaveAt(probes=[(0, "x"), (4, "x")]))
    assert tr.ok
    q = np.asarray(tr.q)
    for j, node in enumerate((0, 4)):
        X = complex(np.asarray(h.dof(node, "x"))[0])
        err = np.max(np.abs(q[-200:, j] - np.real(X * np.exp(100j * t[-200:]))))
        assert err < 1.5e-3 * abs(X)


# ------------------------------------------------------------------------------------ Hassan (2000) case 6
def test_case6_grinding_spindle_speed_dependent_bearings():
    """Hassan (2000) section 5.2.3, Figs. 5.15-5.20: the grinding spindle of Hashish & Sankar (1984) on
    bearings tabulated at 2400, 6000 and 9600 rpm, with and without the cross-coupled coefficients.

    * Thesis: "the rotor is stable in the two states": reproduced - every log decrement is positive at the
      three tabulated speeds, both ways (measured min 0.20 with, 0.27 without the cross terms).
    * Thesis: "there are peaks in the second state which disappear in the first": with the cross terms a
      lightly damped mode pair appears that whirls at 0.47-0.50 of the running speed (the oil-whirl
      signature of a fluid-film bearing; measured log dec 0.8-5.1), while without them these modes are
      overdamped (no whirl frequency) - asserted as 0.45 < w_d / Omega < 0.52.
    * Thesis: the response without the cross terms is smaller: the wheel's unbalance response over
      0-12000 rpm peaks 1.61 times higher with them (asserted > 1.3).
    * The tables are read in rpm (``[units] speed``) and stored in rad/s (checked on bearing 1); rotorjax
      interpolates them linearly between the table speeds (tests/test_elements.py checks that).
    Not readable (choices in the example file): what the figure's dimensions measure, the force of the
    figures (an unbalance of the wheel is used; the response is linear in it), so no amplitude is compared.
    """
    rotor = load_model(EXAMPLES / "hassan2000_case6_grinding_spindle.toml")
    nocross = variant(rotor, cross=0.0)
    b1 = rotor.bearing(0)
    np.testing.assert_allclose(np.asarray(b1.speeds), rj.rpm_to_rads(np.array([2400.0, 6000.0, 9600.0])), rtol=1e-14)
    np.testing.assert_array_equal(np.asarray(b1.kxy), [33300e3, 47085e3, 67715e3])
    for rpm in (2400.0, 6000.0, 9600.0):
        W = rj.rpm_to_rads(rpm)
        m0, m1 = rj.modal(nocross, W, n_modes=6), rj.modal(rotor, W, n_modes=6)
        assert m0.stable and m1.stable
        assert np.all(np.asarray(m0.log_dec) > 0.0) and np.all(np.asarray(m1.log_dec) > 0.0)
        ratio = np.asarray(m1.wd) / W
        assert np.sum((ratio > 0.45) & (ratio < 0.52)) == 2
        assert not np.any((np.asarray(m0.wd) / W > 0.3) & (np.asarray(m0.wd) / W < 0.7))
    speeds = rj.rpm_to_rads(np.linspace(0.0, 12000.0, 121))
    unb = [rj.Unbalance(node=6, amount=1e-5)]
    a0 = np.asarray(rj.unbalance_response(nocross, speeds, unb).amplitude(6))
    a1 = np.asarray(rj.unbalance_response(rotor, speeds, unb).amplitude(6))
    assert a1.max() > 1.3 * a0.max()


# ----------------------------------------------------------------------- hydropower unit (2022, section 4.4)
@pytest.fixture(scope="module")
def hydro():
    return load_model(EXAMPLES / "hydropower_unit.toml")


def test_hydropower_unit_model_tables_7_8(hydro):
    """The model holds the thesis's numbers: K_MAG at the generator's centre-of-mass node equals Table 8
    to its printed two decimals (eq. 40 with k_m = -0.2 GN/m, l = 1.1 m, h = 2.77 m; tolerance half a unit
    of the last digit); the auxiliary element is massless, so the unit's mass is Table 7's 417.8 t plus
    the shaft without that element (1e-12), 496 t (thesis: "about 500 tonnes")."""
    table8 = 1e9 * np.array([[-0.20, 0.0, 0.0, -0.22], [0.0, -0.20, 0.22, 0.0],
                             [0.0, 0.22, -0.37, 0.0], [-0.22, 0.0, 0.0, -0.37]])
    assert hydro.topology.nodal_nodes == (6,)
    np.testing.assert_allclose(np.asarray(hydro.nodal_K[0]), table8, atol=0.005e9)
    shaft = 7850.0 * np.pi * 0.97**2 / 4 * (14.5 - 1.1)
    assert float(hydro.mass) == pytest.approx(417.8e3 + shaft, rel=1e-12)
    assert float(hydro.mass) == pytest.approx(500e3, rel=0.02)


def test_hydropower_magnetic_pull_lowers_first_pair(hydro):
    """Thesis section 4.4.1 (Figs. 25-26): "the magnetic force lowers the system's total stiffness, resulting
    in a significant decrease of the first natural frequency pair from 3.7 Hz to 1.0 Hz, thereby reducing
    the first backward whirling critical speed from 190 to 35 [rpm] and the first forward whirling speed
    from 360 to 120 [rpm]. Notably, the higher residing natural frequencies are less affected."

    The shaft geometry (Figure 24) is not in the text; the example's shaft diameter was chosen to give the
    3.7 Hz without pull (measured 3.694 Hz), so that number is a fit, not a check. Then, at standstill:
    * with the pull the first pair falls by more than half (measured 3.694 -> 1.230 Hz, -67 %; thesis
      -73 %) and lies within 30 % of the thesis's 1.0 Hz (the geometry is a guess);
    * the next three pairs move by less than 3 % (measured -1.7, -0.8, -0.2 %);
    * the first backward and forward synchronous critical speeds fall to less than half (measured
      169 -> 60 and 290 -> 102 rpm; thesis 190 -> 35 and 360 -> 120 rpm).
    The slow test checks those critical speeds against the crossings of the Campbell diagram.
    """
    no_pull = hydro.replace(nodal_K=0.0 * hydro.nodal_K)
    f0 = np.asarray(rj.modal(no_pull, 0.0, n_modes=8).wd)[::2] / (2 * np.pi)
    f1 = np.asarray(rj.modal(hydro, 0.0, n_modes=8).wd)[::2] / (2 * np.pi)
    assert f0[0] == pytest.approx(3.7, rel=0.01)
    assert f1[0] < 0.5 * f0[0] and f1[0] == pytest.approx(1.0, rel=0.3)
    assert np.all(np.abs(f1[1:] / f0[1:] - 1.0) < 0.03)

    def first_critical(r):
        s, w = rj.synchronous_critical_speeds(r, n_modes=4)
        s, w = np.asarray(s), np.asarray(w)
        return s[w == rj.BACKWARD][0], s[w == rj.FORWARD][0]

    (b0, fw0), (b1, fw1) = first_critical(no_pull), first_critical(hydro)
    assert b1 < 0.5 * b0 and fw1 < 0.5 * fw0
    assert rj.rads_to_rpm(b0) == pytest.approx(190.0, rel=0.15)


@pytest.mark.slow
def test_hydropower_critical_speeds_campbell_vs_synchronous(hydro):
    """Second method: the 1X crossings of the Campbell diagram (0-600 rpm, refined by root finding) equal
    the synchronous critical speeds of the direct eigenproblem to 1e-6, with and without the pull."""
    speeds = rj.rpm_to_rads(np.linspace(0.0, 600.0, 61))
    for r in (hydro.replace(nodal_K=0.0 * hydro.nodal_K), hydro):
        crossings = sorted(float(c.speed) for c in rj.critical_speeds(r, rj.campbell(r, speeds, n_modes=8)))
        s, _ = rj.synchronous_critical_speeds(r, n_modes=6)
        s = np.sort(np.asarray(s))
        np.testing.assert_allclose(crossings, s[s < speeds[-1]], rtol=1e-6)


# ------------------------------------------------------------------- tilting-pad rig (2022, section 4.3)
def _tilting_pad_example():
    import importlib.util
    spec = importlib.util.spec_from_file_location("tilting_pad_rig", EXAMPLES / "tilting_pad_rig.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_tilting_pad_rig_transient():
    """Thesis section 4.3 (Figs. 21-22): vertical rig on two four-pad tilting-pad bearings (eq. 28-39),
    2000 rpm, 0.0056 kg m unbalance on the mid-node, transient from rest (examples/tilting_pad_rig.py; the
    rig geometry and the pad polynomials of Appendix A are not in the extracted text, so the example
    supplies them and the thesis's measured forces are not compared).

    * Second method: with equal on-pad and between-pad coefficients (no eccentricity dependence) the pad
      model is a linear isotropic bearing, and the transient's last revolution equals the linear unbalance
      response ``Re(X e^{i W t})`` of the rotor on ``Bearing(kxx=1e7, cxx=1.8e4)`` to 1e-3 of its amplitude
      (Newmark's phase error at 96 steps per revolution over 0.3 s is about 4e-4; measured 2.9e-4 of the
      16.0 um amplitude).
    * With the example's pad coefficients the orbit settles within 0.3 s (the last two revolutions agree to
      1e-4 of the radius; measured 5e-5), is not circular (radius varies by more than 3 %; measured 7.5 %,
      12.3-13.2 um) and has the bearing's four-fold symmetry: ``z(t + T/4) = i z(t)`` with ``z = x + i y``
      to 1e-3 (a four-pad bearing looks the same after a quarter turn, the rotor and the rotating
      unbalance are axisymmetric; measured 3e-5).
    """
    ex = _tilting_pad_example()
    iso = dict(k_max=ex.pad_table(1e7, 1e7), k_min=ex.pad_table(1e7, 1e7),
               c_max=ex.pad_table(1.8e4, 1.8e4), c_min=ex.pad_table(1.8e4, 1.8e4))
    per_rev, n = 48, ex.BEARING_NODES[0]
    res = ex.run(iso, duration=0.3, per_rev=per_rev)
    assert res.ok
    linear = add_bearings(ex.rotor(), [rj.Bearing(b, kxx=1e7, cxx=1.8e4) for b in ex.BEARING_NODES])
    u = rj.unbalance_response(linear, np.array([ex.SPEED]), [rj.Unbalance(node=ex.DISK_NODE, amount=ex.UNBALANCE)])
    X, Y = complex(np.asarray(u.dof(n, "x"))[0]), complex(np.asarray(u.dof(n, "y"))[0])
    t = np.asarray(res.t)[-per_rev:]
    x, y = (np.asarray(a)[-per_rev:] for a in res.orbit(n))
    amp = max(abs(X), abs(Y))
    assert np.max(np.abs(x - np.real(X * np.exp(1j * ex.SPEED * t)))) < 1e-3 * amp
    assert np.max(np.abs(y - np.real(Y * np.exp(1j * ex.SPEED * t)))) < 1e-3 * amp

    res = ex.run(ex.PAD, duration=0.3, per_rev=per_rev)       # same shapes: no recompilation
    assert res.ok
    x, y = (np.asarray(a) for a in res.orbit(n))
    z = x + 1j * y
    last, prev = z[-per_rev:], z[-2 * per_rev:-per_rev]
    r = np.abs(last)
    assert np.max(np.abs(last - prev)) < 1e-4 * r.max()
    assert r.max() / r.min() - 1.0 > 0.03
    q = per_rev // 4
    assert np.max(np.abs(z[-per_rev + q:] - 1j * z[-per_rev:-q])) < 1e-3 * r.max()
