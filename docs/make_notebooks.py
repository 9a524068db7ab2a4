"""Write the three tutorial notebooks (getting started, forced response, transients) from the cells below.

Run ``python docs/make_notebooks.py [NAME.ipynb ...]`` to regenerate them (unexecuted); ``docs/build.sh --execute`` runs
every notebook with nbclient and stores its outputs.
"""
import pathlib

import nbformat as nbf

NB = pathlib.Path(__file__).resolve().parents[1] / "notebooks"
FIND_ROOT = ('ROOT = next(p for p in (pathlib.Path.cwd(), *pathlib.Path.cwd().parents) '
             'if (p / "examples").is_dir())')


def md(s):
    return nbf.v4.new_markdown_cell(s.strip())


def code(s):
    return nbf.v4.new_code_cell(s.strip())


GETTING_STARTED = [
    md("""
# Getting started: Campbell diagram, modes and critical speeds

A rotor model is a TOML file (see the model format page) or Python constructors. This notebook loads the
compressor example (a 1.5 m, 50 mm steel shaft with two disks on two orthotropic bearings), sweeps its
modes over speed, finds the synchronous critical speeds and draws a mode shape. Everything is SI inside;
`rotorjax.units` converts at the edges.
"""),
    code(f"""
import pathlib
import numpy as np
import matplotlib.pyplot as plt
import rotorjax as rj
from rotorjax.io import load_model
from rotorjax.units import to_rads, from_rads

{FIND_ROOT}
rotor = load_model(ROOT / "examples" / "compressor.toml")
print(rotor.n_nodes, "nodes,", rotor.n_dof, "DOFs, mass", round(float(rotor.mass), 2), "kg")
"""),
    md("## Modes at one speed\n`rj.modal` returns damped and undamped frequencies, damping, log decrement and whirl."),
    code("""
m = rj.modal(rotor, float(to_rads(3000.0, "rpm")), n_modes=6)
print(m.table(freq_unit="Hz"))
"""),
    md("""
## Campbell diagram and critical speeds
`rj.campbell` solves all speeds in one traced computation and tracks the modes by shape (MAC), so crossing
and veering branches stay apart. With `harmonics=(1,)` the synchronous critical speeds are refined by
Newton iteration on the eigenproblem.
"""),
    code("""
speeds = to_rads(np.linspace(0.0, 10000.0, 101), "rpm")
camp = rj.campbell(rotor, speeds, n_modes=8, harmonics=(1,))
for c in camp.critical:
    print(f"{c.label:>10}: {float(from_rads(c.speed, 'rpm')):8.1f} rpm, log dec {float(c.log_dec):.3g}")
ax = camp.plot(harmonics=(1,), unit="rpm")
plt.show()
"""),
    md("## A mode shape\nThe orbits of every node of the first forward mode at 3000 rpm, with the whirl direction."),
    code("""
fwd = int(np.flatnonzero(np.asarray(m.whirl) == rj.FORWARD)[0])
ax = m.plot(mode=fwd, rotor=rotor)
plt.show()
crit_rpm = [float(from_rads(c.speed, "rpm")) for c in camp.critical]
"""),
]

FORCED = [
    md("""
# Forced response: Bode, polar, orbits and the API 684 table

Unbalance response of the compressor example over a speed range, its amplification factors and separation
margins in the API 684 manner, and the orbits at the operating speed.
"""),
    code(f"""
import pathlib
import numpy as np
import matplotlib.pyplot as plt
import rotorjax as rj
from rotorjax.io import load_model
from rotorjax.units import to_rads
from rotorjax.design.api684 import api684_report, standard_unbalances

{FIND_ROOT}
rotor = load_model(ROOT / "examples" / "compressor.toml")
lo, hi = (float(to_rads(v, "rpm")) for v in (3000.0, 8000.0))
unb = standard_unbalances(rotor, hi)          # API 684: U = 6350 W/N g mm at the largest deflection of mode 1
print([(u.node, round(1e6 * float(u.amount), 2)) for u in unb], "(node, g mm)")
speeds = to_rads(np.linspace(100.0, 12000.0, 239), "rpm")
res = rj.unbalance_response(rotor, speeds, unb)
"""),
    md("## Bode plot with peaks, amplification factors and separation margins"),
    code("""
node = unb[0].node
ax = res.plot(node, "major", unit="rpm", operating=(lo, hi), peaks=True)
plt.show()
"""),
    md("## Polar plot"),
    code("""
ax = res.plot_polar(node, "x", unit="rpm")
plt.show()
"""),
    md("## Orbits at the maximum continuous speed"),
    code("""
ax = res.plot_orbit(hi, nodes=[1, 2, 3, 4, 5])
plt.show()
"""),
    md("""
## API 684 table
Peaks with their half-power amplification factors, separation margins and the margins API 617 requires,
and the close-clearance check (response below 75 % of the diametral clearance) at a seal at node 3.
"""),
    code("""
rep = api684_report(res, node, (lo, hi), clearances={3: 3e-4})
print(rep.table(speed_unit="rpm"))
"""),
]

TRANSIENT = [
    md("""
# Transients: a run-up through a critical speed, oil whirl, a bifurcation diagram

`rotorjax.transient` integrates the equations of motion in a `lax.scan` (Newmark or RK4) with nonlinear
force elements; `progress=True` shows a bar while it runs.
"""),
    code(f"""
import pathlib
import numpy as np
import matplotlib.pyplot as plt
import rotorjax as rj
from rotorjax.io import load_model
from rotorjax.units import to_rads
from rotorjax.analysis.time.transient import transient, run_up
from rotorjax import Forcing, InitialState, Newmark, SaveAt
from rotorjax.analysis.time import linearized_rotor, static_equilibrium
from rotorjax.forces import ShortJournalBearing
from rotorjax.plot import plot_time, plot_waterfall, plot_transient_orbit, plot_spectrum, plot_bifurcation
from rotorjax.signal import waterfall, spectrum, bifurcation

{FIND_ROOT}
rotor = load_model(ROOT / "examples" / "compressor.toml")
"""),
    md("""
## Run-up through the first critical speeds
A linear run-up from 0 to 4000 rpm in 2 s with the API 684 unbalance. The 1X line passes the first
critical speeds near 800 rpm; the lightly damped first mode (50 N s/m bearings, log dec 0.007) keeps
ringing at its natural frequency (about 13 Hz) long after, the horizontal band of the waterfall.
"""),
    code("""
from rotorjax.design.api684 import standard_unbalances
unb = standard_unbalances(rotor, float(to_rads(4000.0, "rpm")))
t = np.linspace(0.0, 2.0, 4001)
ru = transient(rotor, t, speed=run_up(0.0, float(to_rads(4000.0, "rpm")), 2.0), forcing=Forcing(unbalances=unb),
               solver=Newmark(substeps=4), saveat=SaveAt(probes=[(3, "x"), (3, "y")]), progress=True)
fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4))
plot_time(ru, ax=a1)
sp, w, amp = waterfall(t, np.asarray(ru.displacement(3, "x")), np.asarray(ru.speed), 400, hop=100)
plot_waterfall(sp, w, amp, ax=a2, wmax=2 * np.pi * 150)
plt.show()
"""),
    md("""
## Oil whirl on short journal bearings
A short stiff rotor (46.8 kg) on two short (Ocvirk) journal bearings: the linearised bearings give the
threshold speed, where a forward mode at about half speed becomes unstable. The nonlinear transient from a
perturbed equilibrium decays below the threshold and grows into a bounded half-speed whirl above it.
"""),
    code("""
STEEL = rj.Material(E=211e9, rho=7810, nu=0.3)
stiff = rj.Rotor([rj.ShaftElement(L=0.125, outer_diameter=0.1, material=STEEL) for _ in range(4)],
                 disks=[rj.Disk.from_geometry(2, STEEL, 0.05, 0.25, 0.1)])
C = 1e-4
journals = [ShortJournalBearing(n, radius=0.05, length=0.03, clearance=C, viscosity=0.01) for n in (0, 4)]
speeds = np.linspace(100.0, 3000.0, 59)
th = rj.stability_threshold(linearized_rotor(stiff, journals, speeds, gravity=9.81), speeds, n_modes=6)
print(f"threshold {th.speed:.1f} rad/s, whirl ratio {th.whirl_frequency / th.speed:.3f}")
runs = {}
for fac in (0.8, 1.3):
    w = fac * th.speed
    eq = static_equilibrium(stiff, journals, speed=w, gravity=9.81)
    q0 = np.asarray(eq.q).copy()
    q0[stiff.dof_index(2, "x")] += 1e-5
    runs[fac] = transient(stiff, np.linspace(0.0, 0.6, 4001), speed=w, elements=journals,
                          forcing=Forcing(gravity=9.81), solver=Newmark(substeps=6),
                          saveat=SaveAt(probes=[(0, "x"), (0, "y"), (2, "x"), (2, "y")]),
                          initial=InitialState(q=q0))
fig, axs = plt.subplots(1, 3, figsize=(15, 4.5))
for a, fac in zip(axs[:2], (0.8, 1.3)):
    plot_transient_orbit(runs[fac], 0, ax=a, clearance=C)
    a.set_title(f"journal orbit at {fac} x threshold")
r = runs[1.3]
wk, ak = spectrum(np.asarray(r.displacement(2, "x"))[-2048:], t=np.asarray(r.t)[-2048:])
plot_spectrum(wk, ak, ax=axs[2], speed=1.3 * th.speed, wmax=2.5 * 1.3 * th.speed)
axs[2].set_title("disk x spectrum at 1.3 x threshold: whirl near 0.5X")
plt.show()
"""),
    md("""
## Bifurcation diagram
Once-per-revolution samples of the disk's x displacement against speed (one `vmap` over the speeds): a
single point per speed below the threshold (synchronous or at rest), a cloud above it (sub-synchronous whirl).
"""),
    code("""
ws = np.linspace(0.7, 1.5, 9) * th.speed
eq = static_equilibrium(stiff, journals, speed=float(ws[0]), gravity=9.81)
q0 = np.asarray(eq.q).copy()
q0[stiff.dof_index(2, "x")] += 1e-5
bif = bifurcation(stiff, ws, [(2, "x")], n_rev=150, n_keep=40, steps_per_rev=48, elements=journals,
                  forcing=Forcing(gravity=9.81), initial=InitialState(q=q0))
ax = plot_bifurcation(bif["speeds"], bif["samples"], unit="rad/s", status=bif["status"])
ax.axvline(th.speed, color="0.5", ls=":")
plt.show()
spread = np.ptp(np.asarray(bif["samples"])[:, :, 0], axis=1)
for w, sp_ in zip(ws, spread):
    print(f"{w:7.1f} rad/s ({w / th.speed:.1f} x threshold): spread of the samples {1e6 * sp_:8.3f} um")
"""),
]


def write(name, cells):
    nb = nbf.v4.new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                                   "language": "python"}})
    nbf.write(nb, NB / name)


NOTEBOOKS = {"getting_started.ipynb": GETTING_STARTED, "forced_response.ipynb": FORCED,
             "transients.ipynb": TRANSIENT}

if __name__ == "__main__":
    import sys
    for name in sys.argv[1:] or NOTEBOOKS:          # e.g. python docs/make_notebooks.py transients.ipynb
        write(name, NOTEBOOKS[name])
