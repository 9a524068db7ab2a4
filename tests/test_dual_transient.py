"""Transient response of the coaxial dual rotor (issue 6): combination tones through the inter-shaft bearing.

The model is ``examples/dual_rotor.toml`` (paper 004 Tables 5-9, simplified) with its linear inter-shaft
bearing IV replaced by the nonlinear ball bearing of paper 004 eq. (15) with Table 8's geometry (9 rollers,
inner/outer ring radii 9.35/14.15 mm; contact stiffness 1e9 N/m^1.5 and a 3 um ball gap are assumed: the
paper does not give them). Unbalances are Table 5's (disks 1, 4 on the inner shaft, 2, 3 on the outer).
Under gravity the bearing is loaded on one side and the unbalance forces of both shafts modulate its
Hertzian contact, so the response contains combination tones ``m w2 - n w1`` (paper 004 Fig. 16 shows
``2 w2 - w1`` and ``3 w2 - 2 w1``). A linear model responds only at ``w1`` and ``w2`` (superposition), so
the same run with the linear bearing IV is the independent reference: its lines at the combination
frequencies are start-up residue only.
"""
import tomllib
import pathlib

import numpy as np

from rotorjax.analysis.time.transient import Unbalance, transient
from rotorjax import Forcing, InitialState, Newmark, SaveAt
from rotorjax.forces import intershaft_ball_bearing
from rotorjax.io import model_from_dict
from rotorjax.signal import spectrum

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "dual_rotor.toml"
W1 = 300.0                                   # inner-shaft speed [rad/s]; outer 1.6 W1 = 480 rad/s
UNB = [Unbalance(1, 2e-5), Unbalance(7, 2e-5), Unbalance(12, 1.5e-5), Unbalance(14, 3e-5)]   # Table 5 [kg m]


def _line(w, a, f):
    return a[np.argmin(np.abs(w - f))]


def test_nonlinear_intershaft_bearing_produces_combination_tones():
    """Spectrum of disk 3 (outer shaft) over the last 4 of 12 periods of 2 pi/60 s (every line on a bin):
    both 1X lines are present; with the ball bearing the lines at 2 w2 - w1 = 660 rad/s and
    w2 - w1 = 180 rad/s are over 5x those of the linear model (measured 16x and 32x), and the 2 w2 - w1
    line is above 1e-3 of the outer shaft's 1X line (measured 4e-3). No failure status."""
    data = tomllib.loads(EXAMPLE.read_text())
    linear = model_from_dict(data)
    w2 = float(linear.speed_ratios[1]) * W1
    data["bearings"] = [b for b in data["bearings"] if b["name"] != "IV"]
    rotor = model_from_dict(data)
    ball = intershaft_ball_bearing(6, 15, n_balls=9, contact_stiffness=1.0e9, clearance=3e-6,
                                   inner_radius=9.35e-3, outer_radius=14.15e-3, damping=20.0)
    period = 2 * np.pi / 60.0                # common period of 300, 480, 660 and 180 rad/s
    t = np.arange(12 * 256 + 1) * period / 256
    late = t >= 8 * period
    spectra = {}
    for name, r, el in (("linear", linear, ()), ("ball", rotor, (ball,))):
        res = transient(r, t, speed=W1, elements=el, forcing=Forcing(unbalances=UNB, gravity=9.81),
                        solver=Newmark(substeps=8), saveat=SaveAt(probes=[(14, "x")]),
                        initial=InitialState(q="equilibrium"))
        assert res.status_name == "ok"
        spectra[name] = spectrum(np.asarray(res.q)[late][:-1, 0], t=t[late][:-1])
    (w, a_lin), (_, a_nl) = spectra["linear"], spectra["ball"]
    for f in (W1, w2):
        assert _line(w, a_nl, f) > 10 * np.median(a_nl)
    for f in (2 * w2 - W1, w2 - W1):
        assert _line(w, a_nl, f) > 5 * _line(w, a_lin, f), f
    assert _line(w, a_nl, 2 * w2 - W1) > 1e-3 * _line(w, a_nl, w2)


def test_dual_rotor_on_squeeze_film_dampers_speed_sweep_by_vmap():
    """The dual rotor on the paper's elastic supports with squeeze-film dampers (Tables 6-7: SFD I-III as
    centred pi-film dampers with the support stiffness as centring spring; SFD II and III take SFD I's
    viscosity, not printed) and the nonlinear inter-shaft ball bearing, reduced to 16 modes + port shapes:
    inner speeds 300-550 rad/s as one vmap of the transient engine. Every run ends ok with the damper
    journals well inside their clearances; at every speed the largest line of disk 3 is one of the two 1X
    lines (inner w1, outer 1.6 w1); the vmapped run at 300 rad/s equals the plain run (1e-10)."""
    from rotorjax.analysis.time import static_equilibrium, transient_basis
    from rotorjax.forces import SqueezeFilmDamper
    import jax
    import jax.numpy as jnp
    data = tomllib.loads(EXAMPLE.read_text())
    lam = float(model_from_dict(data).speed_ratios[1])
    data["bearings"] = []
    rotor = model_from_dict(data)
    mu = 1.0752e-2                                                   # Table 7 [Pa s]
    sfds = [SqueezeFilmDamper(n, radius=R, length=L, clearance=c, viscosity=mu, centring_stiffness=k)
            for n, R, L, c, k in ((4, 25e-3, 13e-3, 0.25e-3, 2.9e7), (8, 18e-3, 13e-3, 0.18e-3, 4.4e7),
                                  (10, 35e-3, 14e-3, 0.35e-3, 2.0e7))]
    ball = intershaft_ball_bearing(6, 15, n_balls=9, contact_stiffness=1.0e9, clearance=3e-6,
                                   inner_radius=9.35e-3, outer_radius=14.15e-3, damping=20.0)
    el = sfds + [ball]
    T = transient_basis(rotor, 16, elements=el)
    q0 = static_equilibrium(rotor, el, speed=300.0, gravity=9.81).q
    n_rev, per_rev = 40, 64

    def run(w):
        t = 2 * jnp.pi / w * jnp.arange(n_rev * per_rev + 1) / per_rev
        r = transient(rotor, t, speed=w, elements=el, basis=T, check_dt=False,
                      forcing=Forcing(unbalances=UNB, gravity=9.81), solver=Newmark(substeps=4),
                      saveat=SaveAt(probes=[(14, "x")]), initial=InitialState(q=q0))
        return r.q[:, 0], r.status, jnp.max(jnp.hypot(r.displacements[..., 0], r.displacements[..., 1]), axis=0)

    speeds = jnp.array([300.0, 375.0, 450.0, 550.0])
    q, status, dmax = jax.vmap(run)(speeds)
    assert np.all(np.asarray(status) == 0)
    clear = np.array([s.clearance for s in sfds])
    assert np.all(np.asarray(dmax)[:, :3] < 0.5 * clear)
    q1, _, _ = run(speeds[0])
    np.testing.assert_allclose(np.asarray(q[0]), np.asarray(q1), rtol=0, atol=1e-10 * float(jnp.max(jnp.abs(q1))))
    late = slice(20 * per_rev, n_rev * per_rev)                      # the last 20 inner revolutions
    for w, x in zip(np.asarray(speeds), np.asarray(q)):
        ws, amp = spectrum(x[late], dt=2 * np.pi / w / per_rev)
        top = ws[np.argmax(amp)]
        assert min(abs(top - w), abs(top - lam * w)) < 2 * (ws[1] - ws[0]), (w, top)
