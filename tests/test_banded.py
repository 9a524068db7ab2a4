"""Banded dynamic-stiffness solve (rotorjax._banded, analysis._dynamic_stiffness) against the dense LU.

Each check compares with an independent solve of the same system: numpy's dense ``solve`` of the banded
LU's input, and the dense-LAPACK path of the forced-response functions (``method='dense'``) on rotors
whose band needs the reverse Cuthill-McKee ordering (pedestals, two shafts with inter-shaft bearings,
nodal elements, fixed DOFs).
"""
import numpy as np
import jax
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax import _banded
from rotorjax.analysis.linear._dynamic_stiffness import band_structure, solver_parts
from rotorjax.analysis.linear.forced import frequency_response, harmonic_response, unbalance_response
from rotorjax.analysis.linear.unbalance import Unbalance

from helpers import STEEL


def _random_band(rng, n, kl, ku):
    A = np.zeros((n, n), complex)
    for r in range(n):
        for c in range(max(0, r - kl), min(n, r + ku + 1)):
            A[r, c] = rng.normal() + 1j * rng.normal()
    return A


def test_band_lu_matches_dense_solve_with_pivoting():
    rng = np.random.default_rng(1)
    n, kl, ku = 40, 3, 5
    A = _random_band(rng, n, kl, ku)
    A[0, 0] = 1e-15            # forces a row interchange at the first step
    A[7, 7] = 0.0
    b = rng.normal(size=(n, 3)) + 1j * rng.normal(size=(n, 3))
    ab = _banded.to_band(jnp.asarray(A), kl, ku)
    x = _banded.lu_solve(_banded.lu_factor(ab, kl, ku), jnp.asarray(b), kl, ku)
    ref = np.linalg.solve(A, b)
    assert np.max(np.abs(x - ref)) <= 1e-12 * np.max(np.abs(ref))
    np.testing.assert_allclose(_banded.band_matvec(ab, x, kl, ku), A @ np.asarray(x), atol=1e-11)
    np.testing.assert_allclose(_banded.column_abs_sums(ab, kl, ku), np.abs(A).sum(axis=0), rtol=1e-14)
    # vmapped over a batch and differentiated: the same as the dense solve
    f = lambda s, solve: jnp.sum(jnp.abs(solve(jnp.asarray(A) + s * jnp.eye(n))) ** 2)
    band_solve = lambda M: _banded.lu_solve(_banded.lu_factor(_banded.to_band(M, kl, ku), kl, ku),
                                            jnp.asarray(b[:, 0]), kl, ku)
    dense_solve = lambda M: jnp.linalg.solve(M, jnp.asarray(b[:, 0]))
    ss = jnp.linspace(0.1, 0.5, 4)
    np.testing.assert_allclose(jax.vmap(lambda s: f(s, band_solve))(ss), jax.vmap(lambda s: f(s, dense_solve))(ss),
                               rtol=1e-12)
    np.testing.assert_allclose(jax.grad(f)(0.3, band_solve), jax.grad(f)(0.3, dense_solve), rtol=1e-10)


def test_rcm_recovers_a_scrambled_band():
    rng = np.random.default_rng(2)
    n = 60
    A = _random_band(rng, n, 2, 2)
    p = rng.permutation(n)
    r, c = np.nonzero(A[np.ix_(p, p)])
    assert _banded.bandwidth(r, c)[0] > 20
    kl, ku = _banded.bandwidth(r, c, _banded.rcm_order(n, r, c))
    assert max(kl, ku) <= 4


def _rotors():
    """Rotors whose natural DOF order is not banded: pedestals, two shafts and inter-shaft bearings."""
    out = {}
    els = [rj.ShaftElement(L=0.05, outer_diameter=0.05, material=STEEL) for _ in range(24)]
    disks = [rj.Disk.from_geometry(8, STEEL, 0.07, 0.28, 0.05), rj.Disk.from_geometry(16, STEEL, 0.07, 0.35, 0.05)]
    sup = rj.Support(m=40.0, kxx=5e7, kyy=4e7, cxx=2e3)
    brg = [rj.Bearing(0, kxx=1e7, kyy=8e6, kxy=2e6, kyx=-2e6, cxx=500.0, cyy=400.0, support=sup),
           rj.Bearing(24, kxx=[1e7, 2e7], kyy=[8e6, 1e7], cxx=300.0, speeds=[0.0, 800.0])]
    out["pedestal"] = rj.Rotor(els, disks=disks, bearings=brg,
                               nodal=[rj.NodalElement(12, K=np.diag([1e5, 1e5, 0.0, 0.0]))],
                               fixed=[(24, "alpha")])
    inner = [rj.ShaftElement(L=0.06, outer_diameter=0.04, material=STEEL, shaft=0) for _ in range(20)]
    outer = [rj.ShaftElement(L=0.05, outer_diameter=0.08, inner_diameter=0.05, material=STEEL, shaft=1)
             for _ in range(8)]
    n0 = 21
    brg2 = [rj.Bearing(0, kxx=2e7, cxx=400.0), rj.Bearing(20, kxx=2e7, cxx=400.0),
            rj.Bearing(n0, kxx=5e7, cxx=800.0), rj.Bearing(n0 + 8, node2=16, kxx=3e7, cxx=200.0),
            rj.Bearing(n0 + 4, node2=10, kxx=1e7, cxx=100.0)]
    out["dual"] = rj.Rotor(inner + outer, disks=[rj.Disk(8, m=5.0, Id=0.02, Ip=0.04),
                                                 rj.Disk(n0 + 2, m=8.0, Id=0.05, Ip=0.09)],
                           bearings=brg2, speed_ratios=[1.0, -1.4])
    return out


ROTORS = _rotors()


@pytest.mark.parametrize("name", sorted(ROTORS))
def test_banded_forced_response_equals_dense(name):
    rotor = ROTORS[name]
    bs = band_structure(rotor.topology)
    assert bs is not None and bs["kl"] <= bs["n"] // 5, (bs["kl"], bs["n"])
    # the band holds every entry of the assembled matrices
    parts = solver_parts(rotor, None, "auto")
    perm = bs["perm"]
    for k in ("M", "K", "C", "G", "Kc1"):
        dense = np.asarray(parts[k])[np.ix_(perm, perm)]
        band = np.asarray(parts["band"][k])
        n, kl = dense.shape[0], bs["kl"]
        back = np.zeros_like(dense)
        r, j = np.nonzero(np.ones_like(band, dtype=bool))
        c = r - kl + j
        ok = (c >= 0) & (c < n)
        back[r[ok], c[ok]] = band[r[ok], j[ok]]
        np.testing.assert_array_equal(back, dense)
    speeds = np.linspace(10.0, 1500.0, 37)
    unb = [Unbalance(node=8, amount=1e-4, phase=0.3)]
    a = unbalance_response(rotor, speeds, unb)
    b = unbalance_response(rotor, speeds, unb, method="dense")
    ref = np.asarray(b.response)
    err = np.max(np.abs(np.asarray(a.response) - ref), axis=1) / np.max(np.abs(ref), axis=1)
    assert np.max(err) <= 1e-10, np.max(err)
    np.testing.assert_allclose(np.asarray(a.bearing_forces), np.asarray(b.bearing_forces),
                               atol=1e-10 * float(np.max(np.abs(np.asarray(b.bearing_forces)))))
    np.testing.assert_allclose(np.log10(np.asarray(a.rcond)), np.log10(np.asarray(b.rcond)), atol=1.0)
    h = frequency_response(rotor, 600.0, np.linspace(5.0, 2000.0, 17), [(8, "x"), (4, "y")], [(8, "x"), (20, "beta")])
    hd = frequency_response(rotor, 600.0, np.linspace(5.0, 2000.0, 17), [(8, "x"), (4, "y")],
                            [(8, "x"), (20, "beta")], method="dense")
    assert np.max(np.abs(np.asarray(h.H) - np.asarray(hd.H))) <= 1e-10 * np.max(np.abs(np.asarray(hd.H)))


def test_banded_flags_singular_point_and_gradient_equals_dense():
    """Undamped rotor driven at a natural frequency: flagged singular like the dense path; gradients agree."""
    els = [rj.ShaftElement(L=0.05, outer_diameter=0.05, material=STEEL) for _ in range(20)]
    rotor = rj.Rotor(els, disks=[rj.Disk(10, m=10.0, Id=0.05, Ip=0.1)],
                     bearings=[rj.Bearing(0, kxx=1e7), rj.Bearing(20, kxx=1e7)])
    w = rj.modal(rotor, 0.0, 2).wd[0]
    fr = harmonic_response(rotor, 0.0, jnp.asarray([0.5 * w, w, 1.5 * w]), [(10, "x", 1.0)])
    assert list(np.asarray(fr.singular)) == [False, True, False]

    def amp(k, method):
        r = rotor.with_bearing(0, kxx=k)
        return harmonic_response(r, 300.0, 0.7 * w, [(10, "x", 1.0)], method=method).response[0, 0].real
    g_band = jax.grad(amp)(1e7, "auto")
    g_dense = jax.grad(amp)(1e7, "dense")
    assert abs(g_band - g_dense) <= 1e-8 * abs(g_dense)


@pytest.mark.parametrize("level", [0, 1, 3])
def test_extended_residual_is_correctly_rounded(level):
    """rotorjax._extended.residual against exact rational arithmetic, at LLVM levels 0, 1 (the library's) and 3
    (a contracted FMA broke Dekker's product at levels >= 1 before the split-product form)."""
    from fractions import Fraction as F
    from rotorjax import _extended
    rng = np.random.default_rng(7)
    n, k = 6, 2
    A = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
    y = rng.normal(size=(n, k)) + 1j * rng.normal(size=(n, k))
    b = (A @ y) * (1 + 1e-13)                         # the residual cancels 13 digits
    Y = np.broadcast_to(y[None], (n, n, k))
    r = np.asarray(jax.jit(_extended.residual, compiler_options={"xla_backend_optimization_level": level})(A, Y, b))

    def exact(i, c):
        re, im = F(b[i, c].real), F(b[i, c].imag)
        for j in range(n):
            a, x = A[i, j], y[j, c]
            re -= F(a.real) * F(x.real) - F(a.imag) * F(x.imag)
            im -= F(a.real) * F(x.imag) + F(a.imag) * F(x.real)
        return complex(float(re), float(im))

    ref = np.array([[exact(i, c) for c in range(k)] for i in range(n)])
    assert np.max(np.abs(r - ref)) <= 4e-16 * np.max(np.abs(ref))
    # the dense form: term j of every row multiplies y[j]
    r2 = np.asarray(jax.jit(_extended.residual, compiler_options={"xla_backend_optimization_level": level})(A, y, b))
    np.testing.assert_array_equal(r2, r)
    plain = b - A @ y                                 # working precision: wrong in the leading digits
    assert np.max(np.abs(plain - ref)) > 1e-3 * np.max(np.abs(ref))


def test_banded_and_dense_agree_to_round_off_through_a_lightly_damped_resonance():
    """Refinement with double-double residuals: both LUs return the solution of the same equilibrated matrix
    to round-off, where unrefined they differ by about cond * eps (here above 1e-10)."""
    steel = STEEL
    els = [rj.ShaftElement(L=0.05, outer_diameter=0.05, material=steel) for _ in range(20)]
    rotor = rj.Rotor(els, disks=[rj.Disk(node=10, m=20.0, Ip=0.2, Id=0.1)],
                     bearings=[rj.Bearing(node=0, kxx=2e6, kyy=2e6, cxx=5.0, cyy=5.0),
                               rj.Bearing(node=20, kxx=2e6, kyy=2e6, cxx=5.0, cyy=5.0)])
    assert band_structure(rotor.topology) is not None
    crit = rj.critical_speeds(rotor, rj.campbell(rotor, np.linspace(0.0, 1000.0, 41), n_modes=4))[0].speed
    speeds = crit * (1 + np.linspace(-2e-3, 2e-3, 41))
    unb = [Unbalance(node=10, amount=1e-4, phase=0.0)]
    a = unbalance_response(rotor, speeds, unb)
    b = unbalance_response(rotor, speeds, unb, method="dense")
    assert np.finfo(float).eps / float(np.min(np.asarray(a.rcond))) > 1e-10        # ill-conditioned enough
    ref = np.asarray(b.response)
    assert np.max(np.abs(np.asarray(a.response) - ref)) <= 1e-13 * np.max(np.abs(ref))
