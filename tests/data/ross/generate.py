"""Generate the ROSS 3.1 reference data used by tests/test_ross_io.py.

Run with a Python that has ROSS installed (pin ``ross-rotordynamics==3.1.0``; 3.2 changes
``compressor_example``)::

    /tmp/rossvenv/bin/python tests/data/ross/generate.py

It writes, next to this script, the TOML files saved by ROSS's ``Rotor.save`` and
``reference.json``: ROSS's lateral damped eigenvalues at several speeds, its unbalance
responses, and the lateral 8x8 element matrices of a few (tapered) shaft elements.
The tests read these files; they never need ROSS.

ROSS models have 6 DOFs per node; its axial and torsional modes are uncoupled from the
lateral ones in these models, and are told apart by the share of each eigenvector on the
axial/torsional DOFs (below 1e-8: lateral).
"""
import json
from pathlib import Path

import numpy as np
import ross as rs

HERE = Path(__file__).parent
N_KEEP = 16                       # lowest lateral modes stored per speed


def own_model():
    """A model of ours: tapered (solid and hollow) elements, a sleeve layer, Hutchinson shear,
    element proportional damping, a bearing linked to a point-mass
    support (n_link), a speed table with linear interpolation and bearing mass coefficients."""
    steel = rs.Material(name="steel_rj", rho=7810.0, E=211e9, G_s=81.2e9)
    alu = rs.Material(name="alu_rj", rho=2700.0, E=70e9, G_s=26e9)
    spec = [  # L, idl, odl, idr, odr, material, method, alpha, beta
        (0.10, 0.0, 0.05, 0.0, 0.05, steel, "cowper", 0.0, 0.0),
        (0.10, 0.0, 0.05, 0.0, 0.05, steel, "cowper", 0.0, 0.0),
        (0.12, 0.0, 0.05, 0.0, 0.08, steel, "cowper", 2.0, 1e-5),
        (0.12, 0.0, 0.08, 0.0, 0.05, steel, "cowper", 2.0, 1e-5),
        (0.10, 0.0, 0.05, 0.0, 0.05, steel, "hutchinson", 0.0, 0.0),
        (0.15, 0.01, 0.06, 0.02, 0.07, steel, "cowper", 0.0, 2e-5),
        (0.15, 0.02, 0.07, 0.01, 0.055, steel, "hutchinson", 0.0, 0.0),
        (0.10, 0.0, 0.055, 0.0, 0.055, steel, "cowper", 0.0, 0.0),
        (0.10, 0.0, 0.055, 0.0, 0.05, steel, "cowper", 0.0, 0.0),
        (0.10, 0.0, 0.05, 0.0, 0.05, steel, "cowper", 0.0, 0.0),
    ]
    sh = [rs.ShaftElement(L, idl, odl, idr, odr, material=m, n=i, shear_method_calc=meth, alpha=a, beta=b,
                          tag=f"el{i}")
          for i, (L, idl, odl, idr, odr, m, meth, a, b) in enumerate(spec)]
    # sleeve layers on the node pairs (1, 2) and (7, 8): their matrices add to the shaft's. ROSS takes
    # the last shaft element of the list as the last node (link nodes are numbered after it), so the
    # sleeves go in node order.
    sh.insert(8, rs.ShaftElement(0.10, 0.055, 0.075, 0.05, 0.07, material=alu, n=7, tag="sleeve7"))
    sh.insert(2, rs.ShaftElement(0.10, 0.05, 0.07, material=alu, n=1, tag="sleeve1"))
    disks = [rs.DiskElement(n=5, m=12.0, Id=0.08, Ip=0.15, tag="disk5"),
             rs.DiskElement(n=9, m=4.0, Id=0.01, Ip=0.018, tag="disk9")]
    speeds = np.array([0.0, 250.0, 500.0, 750.0, 1000.0])
    brg = [
        rs.BearingElement(n=0, n_link=11, kxx=2e7, kyy=3e7, kxy=1e6, kyx=-1e6, cxx=800.0, cyy=900.0,
                          tag="brg0"),
        rs.BearingElement(n=11, kxx=5e7, kyy=7e7, cxx=500.0, cyy=600.0, tag="support11"),
        rs.BearingElement(n=10, kxx=1e7 + 2e4 * speeds, kyy=1.2e7 + 1e4 * speeds, kxy=5e3 * speeds,
                          kyx=-5e3 * speeds, cxx=600.0 + 0.5 * speeds, cyy=700.0 + 0.2 * speeds,
                          mxx=0.8, myy=1.1, mxy=0.1, myx=0.1, speed=speeds, interpolation="linear",
                          tag="brg10"),
    ]
    # (a PointMass on a shaft node is not usable in ROSS 3.1: Rotor counts 3 extra DOFs per point mass,
    # which stay massless and make M singular; the link node is numbered right after the last shaft node)
    pms = [rs.PointMass(n=11, mx=15.0, my=15.0, mz=15.0, tag="pm11")]
    return rs.Rotor(sh, disks, brg, pms)


def dof_map(rotor):
    """ROSS's global DOF index of each named DOF ('x_3', 'theta_0', ...), from its elements."""
    out = {}
    for el in rotor.elements:
        out.update({k: int(v) for k, v in el.dof_global_index.items()})
    return out


def lateral_eigenvalues(rotor, speed):
    """ROSS's eigenvalues of the lateral modes with wd > 0, lowest N_KEEP.

    ``Rotor._eigen(speed, sparse=False)`` is the dense eigensolution ``run_modal(speed,
    sparse=False)`` uses (called directly: run_modal's mode-shape post-processing of all
    modes is slow on the compressor).
    """
    ev, vec = rotor._eigen(speed, sparse=False)
    ev, vec = np.asarray(ev), np.asarray(vec)
    nd = rotor.ndof
    q = vec[:nd]
    nonlat = np.zeros(nd, bool)
    for name, i in dof_map(rotor).items():
        nonlat[i] = name.startswith(("z_", "theta_"))
    share = np.linalg.norm(q[nonlat], axis=0) / np.linalg.norm(q, axis=0)
    keep = (share < 1e-8) & (ev.imag > 0)
    out = ev[keep]
    out = out[np.argsort(out.imag)][:N_KEEP]
    return out


def unbalance(rotor, node, amount, phase, speeds, probes):
    res = rotor.run_unbalance_response(node, amount, phase, speeds)
    fr = np.asarray(res.forced_resp)
    out = {}
    dm = dof_map(rotor)
    for p in probes:
        for d in ("x", "y"):
            i = dm[f"{d}_{p}"]
            out[f"{p}{d}"] = [fr[i].real.tolist(), fr[i].imag.tolist()]
    return dict(node=node, amount=amount, phase=phase, speeds=list(map(float, speeds)), response=out)


def main(names=()):
    """Generate all models, or only ``names`` (merged into an existing reference.json)."""
    cases = {
        "rotor_example": (rs.rotor_example, [0.0, 100.0, 300.0, 600.0, 1000.0],
                          (2, 1e-4, 0.3, np.linspace(20.0, 1000.0, 50), [2, 4, 6])),
        "rotor_example_with_damping": (rs.rotor_example_with_damping, [0.0, 200.0, 500.0, 1000.0],
                                       (12, 1e-4, 0.0, np.linspace(20.0, 1500.0, 75), [12, 24])),
        "compressor_example": (rs.compressor_example,
                               np.linspace(418.88, 1151.9, 25).tolist(),
                               (29, 1e-4, 0.5, np.linspace(420.0, 1150.0, 74), [7, 29, 48])),
        "own_tapered_supports": (own_model, [0.0, 300.0, 600.0, 900.0],
                                 (5, 1e-4, 0.2, np.linspace(20.0, 1000.0, 50), [0, 5, 10])),
    }
    ref = {"ross_version": rs.__version__, "n_keep": N_KEEP, "models": {}}
    if names and (HERE / "reference.json").exists():
        ref = json.loads((HERE / "reference.json").read_text())
    # lateral 8x8 element matrices (DOFs x, y, alpha, beta at both ends) of some tapered elements
    lat = [0, 1, 3, 4, 6, 7, 9, 10]
    steel = rs.Material(name="steel_rj", rho=7810.0, E=211e9, G_s=81.2e9)
    els = []
    for (L, idl, odl, idr, odr, meth) in [(0.2, 0.0, 0.05, 0.0, 0.08, "cowper"),
                                          (0.1, 0.01, 0.06, 0.025, 0.07, "hutchinson"),
                                          (0.05, 0.03, 0.1, 0.01, 0.06, "cowper"),
                                          (0.3, 0.0, 0.04, 0.0, 0.04, "cowper")]:
        e = rs.ShaftElement(L, idl, odl, idr, odr, material=steel, shear_method_calc=meth)
        els.append(dict(L=L, idl=idl, odl=odl, idr=idr, odr=odr, method=meth, E=steel.E, G_s=steel.G_s,
                        rho=steel.rho, M=e.M()[np.ix_(lat, lat)].tolist(), K=e.K()[np.ix_(lat, lat)].tolist(),
                        G=e.G()[np.ix_(lat, lat)].tolist()))
    ref["elements"] = els
    for name, (make, speeds, (un, amt, ph, usp, probes)) in cases.items():
        if names and name not in names:
            continue
        rotor = make()
        path = HERE / f"{name}.toml"
        if path.exists():
            path.unlink()
        rotor.save(path)
        ev = [lateral_eigenvalues(rotor, w) for w in speeds]
        ref["models"][name] = dict(
            file=path.name, speeds=list(map(float, speeds)),
            eigenvalues=[[e.real.tolist(), e.imag.tolist()] for e in ev],
            unbalance=unbalance(rotor, un, amt, ph, usp, probes))
        print(name, len(rotor.shaft_elements), "elements;", [len(e) for e in ev], "lateral modes", flush=True)
        (HERE / "reference.json").write_text(json.dumps(ref))
    (HERE / "reference.json").write_text(json.dumps(ref))


if __name__ == "__main__":
    import sys
    main(sys.argv[1:])
