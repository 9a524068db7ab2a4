"""Vertical rotor on two four-pad tilting-pad journal bearings, run at 2000 rpm with an unbalance.

After the Vattenfall rig at Alvkarleby simulated in section 4.3 of the MSc thesis "Rotor dynamic modeling
of hydropower rotors by 3D-finite element analysis" (2022): a vertical rotor with a central disk on two
four-pad tilting-pad journal bearings of 0.13 mm radial clearance, 2000 rpm, an unbalance of 80 g at
70 mm (0.0056 kg m) on the mid-node, 0.5 s simulated (the thesis: 0.5 ms steps). The bearings are the
thesis's position-dependent model (eq. 28-39, rotorjax.forces.TiltingPadBearing): stiffness and damping
given in a frame that follows the journal, interpolated between "load on pad" (max) and "load between
pads" (min) with cos(n alpha), sin(n alpha).

Supplied by the user, not by the thesis (its rig geometry and its fitted pad polynomials, Appendix A, are
not in the extracted text):
* the rotor: a 0.8 m steel shaft of 50 mm diameter in 8 elements, a 0.4 m x 0.05 m steel disk at the
  mid-node (node 4), bearings at nodes 1 and 7 (0.6 m apart); vertical, so no gravity load;
* the pad coefficients (PAD below): on-pad stiffness 12 / 9 MN/m (radial / tangential), between-pad
  10 / 10 MN/m, each stiffening with the eccentricity ratio eps as (1 + 1.5 eps); damping 20 / 16 and
  18 / 18 kN s/m. These give bearing forces of about 200 N, the size of the thesis's Figure 21-22 forces.

Run:  python examples/tilting_pad_rig.py   (prints the orbit and the bearing forces; --plot shows them)
"""
import sys

import numpy as np

import rotorjax as rj
from rotorjax.forces import TiltingPadBearing

SPEED = rj.rpm_to_rads(2000.0)
UNBALANCE = 0.080 * 0.070            # [kg m]
CLEARANCE = 0.13e-3                  # [m]
DISK_NODE, BEARING_NODES = 4, (1, 7)


def pad_table(radial, tangential, stiffening=0.0):
    """(2, 2, 1, 2) table in (speed, eps): value = diag(radial, tangential) * (1 + stiffening * eps)."""
    P = np.zeros((2, 2, 1, 2))
    P[..., 0, 0] = np.diag([radial, tangential])
    P[..., 0, 1] = stiffening * np.diag([radial, tangential])
    return P


PAD = dict(k_max=pad_table(12e6, 9e6, 1.5), k_min=pad_table(10e6, 10e6, 1.5),
           c_max=pad_table(20e3, 16e3), c_min=pad_table(18e3, 18e3))


def rotor():
    """The linear part: shaft and disk (the bearings are the nonlinear force elements of :func:`bearings`)."""
    steel = rj.Material(E=2.1e11, rho=7850.0, nu=0.3)
    els = [rj.ShaftElement(L=0.1, outer_diameter=0.05, material=steel) for _ in range(8)]
    return rj.Rotor(els, disks=[rj.Disk.from_geometry(DISK_NODE, steel, 0.05, 0.4, 0.05, name="disk")])


def bearings(pad=PAD, n_pads=4):
    return [TiltingPadBearing(n, n_pads=n_pads, clearance=CLEARANCE, name=f"bearing {i + 1}", **pad)
            for i, n in enumerate(BEARING_NODES)]


def run(pad=PAD, duration=0.5, per_rev=48, substeps=2):
    """Transient from rest at constant speed; outputs ``per_rev`` times per revolution."""
    n_out = int(round(duration * SPEED / (2 * np.pi) * per_rev)) + 1
    t = np.linspace(0.0, (n_out - 1) * 2 * np.pi / SPEED / per_rev, n_out)
    probes = [(n, d) for n in (*BEARING_NODES, DISK_NODE) for d in ("x", "y")]
    return rj.transient(rotor(), t, speed=SPEED, elements=bearings(pad),
                        forcing=rj.Forcing(unbalances=[rj.Unbalance(node=DISK_NODE, amount=UNBALANCE)]),
                        solver=rj.Newmark(substeps=substeps), saveat=rj.SaveAt(probes=probes))


def main(argv=()):
    res = run()
    print(f"status: {res.status_name}")
    last = slice(-48, None)                                   # the last revolution
    for n in (*BEARING_NODES, DISK_NODE):
        x, y = (np.asarray(a)[last] for a in res.orbit(n))
        print(f"node {n}: orbit radius {1e6 * np.hypot(x, y).min():.1f} - {1e6 * np.hypot(x, y).max():.1f} um")
    F = np.asarray(res.forces)[last]                          # (n_t, n_elements, 2)
    for i in range(F.shape[1]):
        print(f"bearing {i + 1}: force magnitude up to {np.hypot(F[:, i, 0], F[:, i, 1]).max():.0f} N")
    if "--plot" in argv:
        import matplotlib.pyplot as plt
        x, y = res.orbit(BEARING_NODES[0])
        plt.plot(1e6 * np.asarray(x), 1e6 * np.asarray(y))
        plt.xlabel("x [um]"), plt.ylabel("y [um]"), plt.axis("equal"), plt.title("bearing 1 orbit")
        plt.show()


if __name__ == "__main__":
    main(sys.argv[1:])
