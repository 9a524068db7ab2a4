"""ROSS interoperability: models saved by ROSS 3.1 ``Rotor.save`` against ROSS's own results.

Reference data: ``tests/data/ross/`` (written by ``generate.py`` there with ross-rotordynamics
3.1.0; ROSS is not needed to run these tests).  ROSS's lateral damped eigenvalues at several
speeds must be reproduced to 1e-6 (relative to ``|lambda|``; asserted: 1e-8), its unbalance
responses to 1e-5 of the peak (asserted: 1e-8), and its tapered element matrices to rounding.
"""
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import rotorjax as rj
from rotorjax.io import is_ross_file, load_ross, ross_from_dict, save_ross
from rotorjax.model.bearing import pchip_interp
from rotorjax.model.shaft import shaft_element_matrices, tapered_element_matrices

DATA = Path(__file__).parent / "data" / "ross"
REF = json.loads((DATA / "reference.json").read_text())
MODELS = REF["models"]
# targets of the issue: 1e-6 (frequencies), 1e-5 of the peak (responses); measured: <= 1.1e-11 and
# <= 9.6e-11 on every stored speed (the same element formulas; rounding only), so the checks are tighter
FREQ_TOL = 1e-8
RESP_TOL = 1e-8


def _load(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return load_ross(DATA / MODELS[name]["file"])


def _underdamped(lam):
    """Eigenvalues with wd > 0 (an overdamped pair's rounding-level imaginary part excluded), by wd."""
    lam = lam[lam.imag > 1e-6 * np.abs(lam)]
    return lam[np.argsort(lam.imag)]


def _lateral(rotor, speed, n, modal=False):
    """rotorjax's lowest n underdamped eigenvalues: from ``rj.modal``, or (cheaper to compile, one
    ``rj.assemble`` program per model) from the assembled matrices' state matrix by LAPACK."""
    if modal:
        return _underdamped(np.asarray(rj.modal(rotor, speed).eigenvalues))[:n]
    s = rj.assemble(rotor, speed)
    M, K, D = (np.asarray(x) for x in (s.M, s.K, s.damping))
    m = M.shape[0]
    A = np.block([[np.zeros((m, m)), np.eye(m)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    return _underdamped(scipy.linalg.eigvals(A))[:n]


def _check_frequencies(name, speed_idx, modal=False):
    m = MODELS[name]
    rotor = _load(name)
    worst = 0.0
    for i in speed_idx:
        ref = _underdamped(np.asarray(m["eigenvalues"][i][0]) + 1j * np.asarray(m["eigenvalues"][i][1]))
        got = _lateral(rotor, m["speeds"][i], ref.size, modal)
        assert got.size == ref.size
        err = np.abs(got - ref) / np.abs(ref)
        worst = max(worst, float(err.max()))
        assert err.max() < FREQ_TOL, (name, m["speeds"][i], err.max())
    return worst


@pytest.mark.parametrize("name", ["rotor_example", "rotor_example_with_damping", "own_tapered_supports"])
def test_eigenvalues_match_ross(name):
    _check_frequencies(name, range(len(MODELS[name]["speeds"])))


@pytest.mark.slow
def test_modal_analysis_of_a_ross_model_matches_ross():
    _check_frequencies("rotor_example", range(len(MODELS["rotor_example"]["speeds"])), modal=True)


def test_compressor_eigenvalues_match_ross_at_three_speeds():
    n = len(MODELS["compressor_example"]["speeds"])
    _check_frequencies("compressor_example", [0, n // 2, n - 1])


@pytest.mark.slow
def test_compressor_whole_campbell_matches_ross():
    _check_frequencies("compressor_example", range(len(MODELS["compressor_example"]["speeds"])))


@pytest.mark.parametrize("name", ["rotor_example"] + [
    pytest.param(n, marks=pytest.mark.slow)            # one compiled response program each: slow suite
    for n in ("rotor_example_with_damping", "own_tapered_supports", "compressor_example")])
def test_unbalance_response_matches_ross(name):
    u = MODELS[name]["unbalance"]
    rotor = _load(name)
    res = rj.unbalance_response(rotor, np.asarray(u["speeds"]),
                                rj.Unbalance(node=u["node"], amount=u["amount"], phase=u["phase"]))
    for key, (re, im) in u["response"].items():
        node, d = int(key[:-1]), key[-1]
        ref = np.asarray(re) + 1j * np.asarray(im)
        got = np.asarray(res.x if d == "x" else res.y)[:, node]
        assert np.abs(got - ref).max() < RESP_TOL * np.abs(ref).max(), (name, key)


@pytest.mark.parametrize("k", range(len(REF["elements"])))
def test_tapered_element_matrices_match_ross(k):
    e = REF["elements"][k]
    h = float(e["method"] == "hutchinson")
    t = tapered_element_matrices(e["L"], e["odl"], e["idl"], e["odr"], e["idr"], e["E"], e["G_s"], e["rho"],
                                 hutchinson=h)
    got = {"M": t["M"], "G": t["G"], "K": t["Kbs"]}
    if e["odl"] == e["odr"] and e["idl"] == e["idr"]:     # uniform: the quadrature kernel gives the same
        u = shaft_element_matrices(e["L"], e["odl"], e["idl"], e["E"], e["G_s"], e["rho"], hutchinson=h)
        for a, b in (("M", "M"), ("G", "G"), ("K", "K")):
            np.testing.assert_allclose(u[b], got[a], rtol=0, atol=1e-13 * np.abs(got[a]).max())
    for f in ("M", "G", "K"):
        ref = np.asarray(e[f])
        np.testing.assert_allclose(np.asarray(got[f]), ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_tapered_element_is_symmetric_and_converges_to_uniform():
    t = tapered_element_matrices(0.2, 0.05, 0.01, 0.08, 0.02, 2.1e11, 8.1e10, 7800.0)
    for f in ("M", "Kbs"):
        A = np.asarray(t[f])
        np.testing.assert_allclose(A, A.T, atol=1e-12 * np.abs(A).max())
    G = np.asarray(t["G"])
    np.testing.assert_allclose(G, -G.T, atol=1e-14 * np.abs(G).max())
    # total translational mass = rho * frustum volume
    V = np.pi * 0.2 / 12 * (0.05**2 + 0.05 * 0.08 + 0.08**2 - 0.01**2 - 0.01 * 0.02 - 0.02**2)
    ux = np.array([1.0, 0, 0, 0, 1.0, 0, 0, 0])
    assert abs(ux @ np.asarray(t["M"]) @ ux - 7800.0 * V) < 1e-12 * 7800.0 * V


def test_pchip_matches_scipy():
    from scipy.interpolate import PchipInterpolator
    rng = np.random.default_rng(1)
    for n in (2, 3, 4, 9):
        x = np.sort(rng.uniform(0.0, 10.0, n))
        y = rng.normal(size=n)
        if n > 3:
            y[2] = y[1]                                   # a flat segment: zero slopes there
        xq = np.linspace(x[0], x[-1], 97)
        np.testing.assert_allclose(np.asarray(pchip_interp(xq, x, y)), PchipInterpolator(x, y)(xq),
                                   rtol=0, atol=1e-13)
        # held beyond the ends, like jnp.interp
        np.testing.assert_allclose(np.asarray(pchip_interp(np.array([x[0] - 1, x[-1] + 1]), x, y)),
                                   [y[0], y[-1]], atol=0)


def test_loaded_structure():
    c = _load("compressor_example")
    assert c.n_nodes == 56 and c.n_elements == 91 and c.n_bearings == 14
    assert sum(1 for m in c.bearings.interpolation if m == "pchip") == 14          # all tables PCHIP
    assert len(set(c.topology.element_nodes)) < c.n_elements            # layered elements share node pairs
    o = _load("own_tapered_supports")
    assert np.count_nonzero(np.asarray(o.shaft.outer_taper)) == 6
    assert o.supports.m.shape == (1,) and float(o.supports.m[0]) == 15.0       # point-mass support
    assert float(np.asarray(o.bearings.mxx)[1, 0]) == 0.8
    assert is_ross_file(DATA / "rotor_example.toml")
    assert not is_ross_file(Path(__file__).parents[1] / "examples" / "compressor.toml")


@pytest.mark.parametrize("name", ["rotor_example_with_damping", "own_tapered_supports", "compressor_example"])
def test_save_ross_round_trip_gives_the_same_matrices(name, tmp_path):
    r = _load(name)
    save_ross(r, tmp_path / "m.toml")
    assert is_ross_file(tmp_path / "m.toml")
    r2 = load_ross(tmp_path / "m.toml")
    speed = float(np.mean(MODELS[name]["speeds"]))
    a, b = rj.assemble(r, speed), rj.assemble(r2, speed)
    for f in ("M", "C", "G", "K"):
        A, B = np.asarray(getattr(a, f)), np.asarray(getattr(b, f))
        np.testing.assert_allclose(B, A, rtol=0, atol=1e-13 * max(np.abs(A).max(), 1e-300))


def _base(**par):
    d = {"ross_version": "3.1.0", "parameters": {"alpha": 0.0, "beta": 0.0, **par},
         "ShaftElement_s0": dict(L=0.5, idl=0.0, odl=0.05, idr=0.0, odr=0.05, n=0, tag="s0",
                                 material=dict(name="steel", rho=7810.0, E=2.11e11, G_s=8.12e10)),
         "BearingElement_b0": dict(n=0, kxx=[1e7], kyy=[1e7], cxx=[0.0], cyy=[0.0], tag="b0")}
    return d


@pytest.mark.parametrize("edit, match", [
    (lambda d: d["parameters"].update(modal_damping_ratio=[0.01]), "modal damping"),
    (lambda d: d.update({"BallBearingElement_bb": dict(n=1, n_balls=8)}), "'BallBearingElement_bb'"),
    (lambda d: d["BearingElement_b0"].update(frequency=[1.0, 2.0], kxx=[1e7, 2e7]), "'BearingElement_b0'.*whirl"),
    (lambda d: d["ShaftElement_s0"].update(torque=10.0), "'ShaftElement_s0'.*torque"),
    (lambda d: d["BearingElement_b0"].update(speed=[0.0, 10.0], kxx=[1e7, 2e7], mxx=[1.0, 2.0]), "mass coeff"),
    (lambda d: d["BearingElement_b0"].update(n_link=5), "'BearingElement_b0'.*n_link"),
    (lambda d: d.update({"PointMass_p": dict(n=7, m=2.0, mx=2.0, my=2.0, tag="p")}), "'PointMass_p'.*not linked"),
    (lambda d: d["ShaftElement_s0"].update(shear_method_calc="timoshenko"), "'ShaftElement_s0'.*shear_method"),
])
def test_refusals_name_the_element(edit, match):
    d = _base()
    edit(d)
    with pytest.raises(ValueError, match=match):
        ross_from_dict(d)


def test_axial_data_dropped_with_a_warning():
    d = _base()
    d["BearingElement_b0"]["kzz"] = [1e6]
    with pytest.warns(UserWarning, match="b0.kzz"):
        ross_from_dict(d)


def test_cli_campbell_reads_a_ross_file(capsys, tmp_path):
    from rotorjax.cli import main
    assert main(["campbell", str(DATA / "rotor_example.toml"), "--speeds", "0:1000:3", "--unit", "rad/s",
                 "--modes", "4", "-o", str(tmp_path / "c.png")]) == 0
    out = capsys.readouterr().out
    assert "7 nodes" in out and (tmp_path / "c.png").exists()
