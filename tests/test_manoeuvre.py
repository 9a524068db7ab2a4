"""Paper 004 reproduction (issue 6): rotors under constant aircraft manoeuvres.

* The compiled moving-base transient is reused when only numbers change (no recompilation).
* Test rig (examples/paper004_rig.toml, Tables 1, 2, 4; ball bearings linearised at 2e7 N/m) under the
  manoeuvres of Table 3: static offset of disk 3 (node 3) against the overload (paper Fig. 11) and a
  speed-grid waterfall of disk 3 with and without a 20 g hovering manoeuvre (paper Figs. 7-10).
* Dual rotor (examples/dual_rotor.toml, nonlinear inter-shaft ball bearing as tests/test_dual_transient.py):
  straight flight against 20 g hovering, co- (lambda = 1.6) and counter-rotating (lambda = -1.6).

Assumed here (not in the paper): the rig's unbalance, 1e-5 kg m on disk 3; the ball-bearing contact stiffness
and gap of the dual rotor (as tests/test_dual_transient.py).
"""
import pathlib
import tomllib

import numpy as np
import jax
import jax.numpy as jnp
import pytest

from rotorjax.analysis.base import base_motion as bm
from rotorjax import BaseTerms, Forcing, InitialState, Newmark, SaveAt
from rotorjax.analysis.time import static_equilibrium
from rotorjax.analysis.time.transient import Unbalance, transient
from rotorjax.forces import intershaft_ball_bearing
from rotorjax.io import load_model, model_from_dict
from rotorjax.model.assembly import assemble
from rotorjax.signal import spectrum, waterfall_grid

ROOT = pathlib.Path(__file__).resolve().parents[1]
RIG = load_model(ROOT / "examples" / "paper004_rig.toml")
DUAL = ROOT / "examples" / "dual_rotor.toml"
DISK3 = 3                                     # rig: overhung disk 3 at node 3 (file header)
STRAIGHT = bm.BaseMotion(accel=np.zeros(3))   # straight level flight: no base motion
RIG_UNB = [Unbalance(DISK3, 1e-5)]            # assumed unbalance [kg m]


def _line(w, a, f):
    """Amplitude of the spectral line nearest ``f`` [rad/s]."""
    return float(a[np.argmin(np.abs(w - f))])


# ------------------------------------------------------------------------------------------------ item 1
def test_second_base_transient_call_reuses_the_compiled_program():
    """Two base_transient calls on the rig that differ only in numbers (hovering 10 g at 300 rad/s, then
    rolling 20 g at 400 rad/s, start at rest) leave the compiled-program cache of base_transient at the same
    size, and the second result equals rotorjax.transient with the constant manoeuvre load as loads= and the
    added matrices as BaseTerms (constant motion and speed: f_B is constant), to 1e-10 relative."""
    t = np.linspace(0.0, 0.01, 41)
    kw = dict(solver=Newmark(substeps=2), saveat=SaveAt(probes=[(DISK3, "x"), (DISK3, "y")]))
    bm.base_transient(RIG, t, bm.manoeuvre("Hovering", 10.0), speed=300.0, **kw)
    n_cache = bm._base_transient_jit._cache_size()
    motion = bm.manoeuvre("Rolling", 20.0)
    res = bm.base_transient(RIG, t, motion, speed=400.0, **kw)
    assert bm._base_transient_jit._cache_size() == n_cache
    C, K = bm.base_motion_matrices(RIG, motion.omega, speed=0.0)
    K1 = (bm.base_motion_matrices(RIG, motion.omega, speed=1.0)[1] - K)
    f = bm.base_motion_load(RIG, motion.accel, motion.omega, speed=400.0)
    ref = transient(RIG, t, speed=400.0, **kw, forcing=Forcing(loads=f, base=BaseTerms(C, K, K1)))
    q, qr = np.asarray(res.q), np.asarray(ref.q)
    assert np.max(np.abs(q - qr)) < 1e-10 * np.max(np.abs(qr))
    assert np.max(np.abs(qr)) > 1e-5                 # a real response (about 0.2 mm), not zeros


# ------------------------------------------------------------------------------------------------ item 2
def rig_offsets(speed=0.0):
    """Disk-3 x offset [m] for each manoeuvre type of Table 3 at 10, 20, 30 g (manoeuvre_static)."""
    ix = RIG.dof_index(DISK3, "x")
    return {name: np.array([float(bm.manoeuvre_static(RIG, bm.manoeuvre(name, n), speed=speed)[ix])
                            for n in (10, 20, 30)]) for name in ("Hovering", "Rolling", "Synthetic")}


def test_rig_static_offset_against_overload():
    """Paper 004 Fig. 11. (a) Pure inertial load (BaseMotion accel = (n g, 0, 0)): the disk-3 offset is linear
    in n to 1e-8 (20 g twice 10 g, 30 g three times) and equals numpy's K^-1 (-n g M r_x) (r_x: unit x
    translation of every node and support) to 1e-10. (b) The Table 3 presets at rest: |x| = 0.1088, 0.2176,
    0.3265 mm at 10/20/30 g for all three types (measured); they depart from (a) by under 3e-4 relative (the
    centrifugal softening -w^2 m of K_B, w^2 = n g / R), and |x| at 30 g lies in 0.05-2 mm: a 0.5 kg rig
    overhung disk on 2e7 N/m bearings and a 10 mm shaft deflects ~11 um per g, the 'few tenths of a
    millimetre at 30 g' of Fig. 11."""
    ix = RIG.dof_index(DISK3, "x")
    s = assemble(RIG, 0.0)
    K, M = np.asarray(s.K), np.asarray(s.M)
    rx = np.zeros(RIG.n_dof)
    for g, (node, dof) in enumerate(transient_labels()):
        rx[g] = float(dof == "x")
    pure = []
    for n in (10, 20, 30):
        q = np.asarray(bm.manoeuvre_static(RIG, bm.BaseMotion(accel=[n * bm.G0, 0.0, 0.0])))
        q_np = np.linalg.solve(K, -n * bm.G0 * (M @ rx))
        assert np.max(np.abs(q - q_np)) < 1e-10 * np.max(np.abs(q_np))
        pure.append(q[ix])
    pure = np.array(pure)
    assert pure[1] == pytest.approx(2 * pure[0], rel=1e-8)
    assert pure[2] == pytest.approx(3 * pure[0], rel=1e-8)
    for name, x in rig_offsets().items():
        assert np.all(np.abs(x / pure - 1.0) < 3e-4), name
        assert 0.05e-3 < abs(x[2]) < 2e-3, name
        assert abs(x[0]) == pytest.approx(0.1088e-3, rel=1e-3)


def transient_labels():
    """``(node, dof)`` of each free DOF (supports as ``(-1 - s, 'x'|'y')``), from a 2-step transient."""
    return transient(RIG, np.array([0.0, 1e-4])).dof_labels


def rig_waterfall(motion, speeds, n_rev=24, per_rev=16, substeps=4):
    """Disk-3 x response on a per-speed grid of ``n_rev`` revolutions (``per_rev`` outputs each), one vmap of
    base_transient over the speeds; starts at the manoeuvre's static offset. Returns ``(t, x)``, (n_s, n)."""
    k = jnp.arange(n_rev * per_rev + 1, dtype=float)

    def one(w):
        t = 2 * jnp.pi * k / (w * per_rev)
        res = bm.base_transient(RIG, t, motion, speed=w, forcing=Forcing(unbalances=RIG_UNB),
                                solver=Newmark(substeps=substeps), saveat=SaveAt(probes=[(DISK3, "x")]),
                                initial=InitialState(q="equilibrium"))
        return t, res.q[:, 0]

    t, x = jax.vmap(one)(jnp.asarray(speeds, float))
    return np.asarray(t), np.asarray(x)


def test_rig_waterfall_with_and_without_hovering():
    """Paper 004 Figs. 7-10 with linear bearings: speed-grid waterfall of disk 3 (x) at 20, 150, 300, 450, 600
    rad/s, last half of 24 revolutions, straight flight and 20 g hovering. Linear model: the 1X line is the
    largest line (at 600 rad/s the second largest: the lightly damped first mode near 450 rad/s, excited at the
    start, has not decayed; measured 3.0e-5 against 1X 2.2e-5 m), the 2X line is under 1e-3 of the largest (the
    paper's super-harmonics come from the ball bearings' varying compliance, absent here); hovering changes the
    1X amplitude by under 1 % (measured < 0.25 %; 1X = 2.6e-8, 1.6e-6, 1.0e-5, 6.3e-4, 2.2e-5 m) and shifts
    the late mean by manoeuvre_static's offset (-0.2176 mm) to 1e-3."""
    speeds = np.array([20.0, 150.0, 300.0, 450.0, 600.0])
    out = {}
    for name, motion in (("straight", STRAIGHT), ("hover", bm.manoeuvre("Hovering", 20.0))):
        t, x = rig_waterfall(motion, speeds)
        _, w, amp = waterfall_grid(speeds, t, x, start=0.5)
        out[name] = (x, w, amp)
    for name, (x, w, amp) in out.items():
        for i, W in enumerate(speeds):
            wi = w if w.ndim == 1 else w[i]
            a1, top2 = _line(wi, amp[i], W), np.sort(amp[i])[-2:]
            assert a1 >= (top2[1] if W < 500 else top2[0]), (name, W)
            assert _line(wi, amp[i], 2 * W) < 1e-3 * top2[1], (name, W)
    a_s, a_h = out["straight"][2], out["hover"][2]
    w = out["straight"][1]
    for i, W in enumerate(speeds):
        wi = w if w.ndim == 1 else w[i]
        assert _line(wi, a_h[i], W) == pytest.approx(_line(wi, a_s[i], W), rel=0.01)
    late = {nm: x[:, x.shape[1] // 2:].mean(axis=1) for nm, (x, _, _) in out.items()}
    x_s = float(bm.manoeuvre_static(RIG, bm.manoeuvre("Hovering", 20.0))[RIG.dof_index(DISK3, "x")])
    assert np.allclose(late["hover"] - late["straight"], x_s, rtol=1e-3)


# ------------------------------------------------------------------------------------------------ item 3
W1 = 300.0                                                      # inner-shaft speed [rad/s]
DUAL_UNB = [Unbalance(1, 2e-5), Unbalance(7, 2e-5), Unbalance(12, 1.5e-5), Unbalance(14, 3e-5)]   # Table 5 [kg m]
PERIOD = 2 * np.pi / 60.0                                       # common period of 300, 480, 180, 660 rad/s


def dual_rotor(ratio, ball=True):
    """The dual rotor with outer/inner speed ratio ``ratio``; bearing IV the nonlinear ball bearing of paper 004
    eq. 15 (Table 8 geometry; contact stiffness 1e9 N/m^1.5, 3 um gap assumed) or, ``ball=False``, the file's
    linear 1e6 N/m spring. Returns ``(rotor, elements)``."""
    data = tomllib.loads(DUAL.read_text())
    data["shaft"][1]["speed_ratio"] = ratio
    if not ball:
        return model_from_dict(data), ()
    data["bearings"] = [b for b in data["bearings"] if b["name"] != "IV"]
    el = intershaft_ball_bearing(6, 15, n_balls=9, contact_stiffness=1.0e9, clearance=3e-6,
                                 inner_radius=9.35e-3, outer_radius=14.15e-3, damping=20.0)
    return model_from_dict(data), (el,)


def dual_run(ratio, motion, ball=True, n_periods=8):
    """Disk-3 (node 14) x spectrum over the last half of ``n_periods`` periods of 2 pi / 60 s (every line of
    interest on a bin), inner speed W1, gravity 9.81 m/s^2 along -y, started at the static equilibrium under
    gravity and the manoeuvre load. Returns ``(w, amp, mean relative displacement (x, y) of bearing IV [m],
    status)``."""
    rotor, el = dual_rotor(ratio, ball)
    t = np.arange(n_periods * 256 + 1) * PERIOD / 256
    late = t >= 0.5 * n_periods * PERIOD
    q0 = static_equilibrium(rotor, el, W1, 9.81, bm.base_motion_load(rotor, motion.accel, motion.omega, speed=W1)).q
    res = bm.base_transient(rotor, t, motion, speed=W1, elements=el, forcing=Forcing(unbalances=DUAL_UNB, gravity=9.81),
                            solver=Newmark(substeps=8),
                            saveat=SaveAt(probes=[(14, "x"), (6, "x"), (6, "y"), (15, "x"), (15, "y")]),
                            initial=InitialState(q=q0))
    q = np.asarray(res.q)[late][:-1]
    w, a = spectrum(q[:, 0], t=t[late][:-1])
    return w, a, (q[:, 1:3] - q[:, 3:5]).mean(axis=0), res.status_name


def test_dual_rotor_straight_flight_and_hovering():
    """Dual rotor at W1 = 300 rad/s, straight flight and 20 g hovering, lambda = 1.6 and -1.6 (|w2| = 480 rad/s).
    (a) 20 g hovering loads the inter-shaft bearing: its mean relative x displacement is over 40 um (measured
    54.6 um co-, 53.9 um counter-rotating) against under 1 um in straight flight, and far below the 779 um of
    the linear 1e6 N/m spring (Hertz contact stiffens under load). (b) The combination tone 2|w2| - w1 = 660 rad/s
    of disk 3 is over 4x the linear model's residue in all four nonlinear cases (measured, ball / linear:
    straight 4.6e-8 / 5.6e-9 m co, 4.3e-8 / 5.9e-9 counter; hovering 2.1e-7 / 5.4e-9 co, 2.6e-8 / 5.9e-9
    counter). Not asserted here (the notebook test keeps it as a regression check of the measured finding): under hovering the co-rotating 660 line grows 4.5x and the counter-rotating
    one falls to 0.6x, so counter-rotation gives the lower combination amplitude under manoeuvre (paper 004's
    finding) in this simplified model at this one speed. All runs status ok."""
    hover = bm.manoeuvre("Hovering", 20.0)
    for ratio in (1.6, -1.6):
        w2 = abs(ratio) * W1
        for motion, loaded in ((STRAIGHT, False), (hover, True)):
            w, a, rel, st = dual_run(ratio, motion)
            wl, al, rel_l, st_l = dual_run(ratio, motion, ball=False)
            assert st == "ok" and st_l == "ok"
            if loaded:
                assert 40e-6 < abs(rel[0]) < 0.2 * abs(rel_l[0]), ratio
            else:
                assert abs(rel[0]) < 1e-6, ratio
            assert _line(w, a, 2 * w2 - W1) > 4 * _line(wl, al, 2 * w2 - W1), (ratio, loaded)
            assert _line(w, a, w2) > 10 * np.median(a)


# ------------------------------------------------------------------------------------------------ item 4
def test_manoeuvre_notebook():
    """notebooks/manoeuvre.ipynb runs and shows what it states: offsets of 0.1088/0.2176/0.3265 mm at 10/20/30 g
    (linear to 3e-4), the 1X line changed by under 1 % by hovering, and the 660 rad/s combination tone under
    hovering lower counter-rotating than co-rotating (measured 2.6e-8 against 2.1e-7 m; a regression check of
    this simplified model's finding at one speed, not a physical law)."""
    from test_notebooks import run_notebook
    ns = run_notebook("manoeuvre.ipynb")
    for x in ns["offsets"].values():
        assert x[0] == pytest.approx(0.1088e-3, rel=1e-3)
        assert x[1:] / x[0] == pytest.approx([2.0, 3.0], rel=3e-4)
    assert np.max(np.abs(ns["one_x"]["hovering 20 g"] / ns["one_x"]["straight flight"] - 1)) < 0.01
    combo = ns["combo"]
    assert combo[(-1.6, "hovering 20 g")] < combo[(1.6, "hovering 20 g")]
