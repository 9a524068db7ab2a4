"""Element kernels against closed forms; global matrix properties."""
import numpy as np
import pytest

import rotorjax as rj
from rotorjax.model.shaft import element_matrices, shaft_element_matrices, shear_coefficient, tapered_element_matrices

from helpers import STEEL, compressor


def nelson_stiffness(L, EI, phi):
    """Closed-form Timoshenko element stiffness (Nelson 1980; Friswell et al. 2010 eq. 5.117)."""
    a, b = (4 + phi) * L**2, (2 - phi) * L**2
    return EI / ((1 + phi) * L**3) * np.array([
        [12, 0, 0, 6 * L, -12, 0, 0, 6 * L],
        [0, 12, -6 * L, 0, 0, -12, -6 * L, 0],
        [0, -6 * L, a, 0, 0, 6 * L, b, 0],
        [6 * L, 0, 0, a, -6 * L, 0, 0, b],
        [-12, 0, 0, -6 * L, 12, 0, 0, -6 * L],
        [0, -12, 6 * L, 0, 0, 12, 6 * L, 0],
        [0, -6 * L, b, 0, 0, 6 * L, a, 0],
        [6 * L, 0, 0, b, -6 * L, 0, 0, a]])


@pytest.mark.parametrize("di", [0.0, 0.03])
def test_stiffness_matches_nelson_closed_form(di):
    L, do, E, G, rho = 0.2, 0.05, 2.1e11, 8.1e10, 7800.0
    m = shaft_element_matrices(L, do, di, E, G, rho)
    A, I = np.pi / 4 * (do**2 - di**2), np.pi / 64 * (do**4 - di**4)
    kappa = shear_coefficient(E / (2 * G) - 1, di / do)
    phi = 12 * E * I / (kappa * G * A * L**2)
    K = nelson_stiffness(L, E * I, phi)
    np.testing.assert_allclose(m["K"], K, rtol=1e-12, atol=1e-12 * np.abs(K).max())


@pytest.mark.parametrize("flags", [(1.0, 1.0, 1.0, 1.0, 0.0), (0.0, 1.0, 1.0, 1.0, 1.0), (1.0, 0.0, 0.0, 1.0, 1.0)])
def test_quadrature_kernel_is_genta_gugliotta_conical_element(flags):
    """The assembled kernel (5-point Gauss quadrature of the varying section) against Genta & Gugliotta's
    (1988) closed-form conical element, for a hollow cone, a solid cone, and a uniform section (to rounding)."""
    E, G, rho, added = 2.1e11, 8.1e10, 7800.0, 1.5
    for L, dol, dil, dor, dir_ in [(0.3, 0.08, 0.02, 0.05, 0.01), (0.2, 0.05, 0.0, 0.09, 0.0),
                                   (0.4, 0.06, 0.03, 0.06, 0.03)]:
        q = element_matrices(L, dol, dil, dor, dir_, E, G, rho, added, 0.0, 0.0, *flags)
        t = tapered_element_matrices(L, dol, dil, dor, dir_, E, G, rho, added, *flags)
        for key in ("M", "G", "Kbs"):
            ref = np.asarray(t[key])
            np.testing.assert_allclose(q[key], ref, rtol=0, atol=1e-13 * np.abs(ref).max(), err_msg=key)


def test_mass_matrix_closed_form_entries():
    """Translational + rotary inertia entries of Nelson's consistent mass (Friswell eq. 5.113-5.114)."""
    L, do, E, G, rho = 0.2, 0.05, 2.1e11, 8.1e10, 7800.0
    m = np.asarray(shaft_element_matrices(L, do, 0.0, E, G, rho)["M"])
    A, I = np.pi / 4 * do**2, np.pi / 64 * do**4
    phi = 12 * E * I / (shear_coefficient(E / (2 * G) - 1, 0.0) * G * A * L**2)
    t = rho * A * L / (840 * (1 + phi) ** 2)
    r = rho * I / (30 * (1 + phi) ** 2 * L)
    assert m[0, 0] == pytest.approx(t * (312 + 588 * phi + 280 * phi**2) + r * 36, rel=1e-12)
    assert m[0, 3] == pytest.approx(t * (44 + 77 * phi + 35 * phi**2) * L + r * (3 - 15 * phi) * L, rel=1e-12)
    assert m[3, 3] == pytest.approx(t * (8 + 14 * phi + 7 * phi**2) * L**2 + r * (4 + 5 * phi + 10 * phi**2) * L**2,
                                    rel=1e-12)
    assert m[0, 4] == pytest.approx(t * (108 + 252 * phi + 140 * phi**2) - r * 36, rel=1e-12)


def test_cowper_solid_and_hollow():
    assert shear_coefficient(0.3, 0.0) == pytest.approx(6 * 1.3 / (7 + 1.8), rel=1e-14)
    # thin-walled tube limit m -> 1: 2(1+nu)/(4+3nu)  (Cowper 1966, Table 1)
    assert shear_coefficient(0.3, 0.999999) == pytest.approx(2 * 1.3 / (4 + 0.9), rel=1e-5)


def test_element_rigid_body_modes_and_mass():
    m = shaft_element_matrices(0.3, 0.05, 0.01, 2.1e11, 8.1e10, 7800.0)
    w = np.linalg.eigvalsh(np.asarray(m["K"]))
    assert np.sum(np.abs(w) < 1e-9 * w.max()) == 4          # 2 translations + 2 rotations
    ux = np.array([1.0, 0, 0, 0, 1.0, 0, 0, 0])
    assert ux @ np.asarray(m["M"]) @ ux == pytest.approx(7800 * np.pi / 4 * (0.05**2 - 0.01**2) * 0.3, rel=1e-12)


def test_global_matrix_properties():
    r = compressor(12, cxx=100.0)
    s = rj.assemble(r, 300.0)
    M, G, K, C = (np.asarray(x) for x in (s.M, s.G, s.K, s.C))
    np.testing.assert_allclose(M, M.T, atol=1e-14 * np.abs(M).max())
    np.testing.assert_allclose(G, -G.T, atol=1e-14 * np.abs(G).max())
    np.testing.assert_allclose(K, K.T, atol=1e-12 * np.abs(K).max())
    assert np.linalg.eigvalsh(M).min() > 0
    assert np.linalg.eigvalsh(K).min() > 0                    # supported by bearings
    assert np.linalg.eigvalsh(C).min() > -1e-9
    # free-free shaft: K positive semi-definite with 4 rigid-body modes
    free = rj.Rotor([rj.ShaftElement(L=0.25, outer_diameter=0.05, material=STEEL) for _ in range(6)])
    w = np.linalg.eigvalsh(np.asarray(rj.assemble(free).K))
    assert np.sum(np.abs(w) < 1e-8 * w.max()) == 4 and w.min() > -1e-8 * w.max()
    # total translational mass = shaft + disks
    u = np.zeros(r.n_dof)
    u[0::4] = 1.0
    assert u @ M @ u == pytest.approx(float(r.mass), rel=1e-12)


def test_disk_from_geometry_eq21_23():
    d = rj.Disk.from_geometry(0, STEEL, 0.07, 0.35, 0.05)
    R, r = 0.175, 0.025
    m = 7810 * np.pi * 0.07 * (R**2 - r**2)
    assert d.m == pytest.approx(m, rel=1e-14)
    assert d.Ip == pytest.approx(0.5 * m * (R**2 + r**2), rel=1e-14)
    assert d.Id == pytest.approx(0.25 * m * (R**2 + r**2) + m * 0.07**2 / 12, rel=1e-14)


def test_magnetic_pull_eq40_41():
    ne = rj.magnetic_pull(0, -0.2e9, 0.5, 2.0)
    gam = ((1.0 + 0.5) ** 3 + (1.0 - 0.5) ** 3) / 6.0
    K = -0.2e9 * np.array([[1, 0, 0, 0.5], [0, 1, -0.5, 0], [0, -0.5, gam, 0], [0.5, 0, 0, gam]])
    np.testing.assert_allclose(ne.K, K, rtol=1e-14)


def test_tabulated_bearing_interpolation():
    sp = rj.rpm_to_rads(np.array([2400.0, 6000.0, 9600.0]))
    b = rj.Bearing(0, kxx=[1.0e7, 2.0e7, 4.0e7], cxx=[100.0, 200.0, 300.0], speeds=sp)
    K, C = b.coefficients(rj.rpm_to_rads(4200.0))
    assert float(K[0, 0]) == pytest.approx(1.5e7, rel=1e-12)
    assert float(K[1, 1]) == pytest.approx(1.5e7, rel=1e-12)   # kyy defaults to kxx
    assert float(C[0, 0]) == pytest.approx(150.0, rel=1e-12)
    K, _ = b.coefficients(0.0)                                   # held at the end values
    assert float(K[0, 0]) == pytest.approx(1.0e7, rel=1e-12)


def test_support_adds_two_dofs_and_series_stiffness():
    """A bearing through a massless-limit pedestal acts as springs in series (static check)."""
    shaft = [rj.ShaftElement(L=0.5, outer_diameter=0.05, material=STEEL)]
    kb, ks = 2e6, 3e6
    sup = rj.Support(m=1.0, kxx=ks)
    r = rj.Rotor(shaft, bearings=[rj.Bearing(0, kxx=kb, support=sup), rj.Bearing(1, kxx=kb, support=sup)])
    assert r.n_dof == 8 + 4
    K = np.asarray(rj.assemble(r).K)
    # unit force at both journals in x: static deflection = 1/kb + 1/ks per bearing (rigid shaft motion)
    f = np.zeros(r.n_dof)
    f[r.dof_index(0, "x")] = f[r.dof_index(1, "x")] = 1.0
    q = np.linalg.solve(K, f)
    assert q[r.dof_index(0, "x")] == pytest.approx(1 / kb + 1 / ks, rel=1e-9)


def test_inter_shaft_bearing_couples_two_shafts():
    inner = [rj.ShaftElement(L=0.4, outer_diameter=0.03, material=STEEL, shaft=0) for _ in range(2)]
    outer = [rj.ShaftElement(L=0.4, outer_diameter=0.08, inner_diameter=0.05, material=STEEL, shaft=1)]
    r = rj.Rotor(inner + outer, bearings=[rj.Bearing(0, kxx=1e7), rj.Bearing(2, kxx=1e7),
                                          rj.Bearing(3, kxx=1e7), rj.Bearing(4, kxx=5e6, node2=1)],
                 speed_ratios=[1.0, -1.5])
    assert r.n_nodes == 5 and r.topology.node_shaft == (0, 0, 0, 1, 1)
    K = np.asarray(rj.assemble(r).K)
    assert K[r.dof_index(4, "x"), r.dof_index(1, "x")] == pytest.approx(-5e6)
    # gyroscopic terms of shaft 1 scale with its speed ratio
    G = np.asarray(rj.assemble(r).G)
    G1 = np.asarray(rj.assemble(r.with_speed_ratios([1.0, 1.0])).G)
    i, j = r.dof_index(3, "alpha"), r.dof_index(3, "beta")
    assert G[i, j] == pytest.approx(-1.5 * G1[i, j], rel=1e-14)


def test_internal_damping_circulatory_matrix_of_a_jeffcott_limit():
    """Rotating viscous damping in the stationary frame (thesis 000 eq. 3.36-3.48): for a Jeffcott
    rotor f = -c_i q' - Omega c_i (y, -x), i.e. K_circ = Omega c_i [[0, 1], [-1, 0]]. The element
    analogue: Kskew applied to an x-plane shape equals minus Kbs applied to the same shape in the
    y plane (so an x deflection produces a restoring-like force in -y, as in the Jeffcott limit)."""
    m = shaft_element_matrices(0.3, 0.05, 0.0, 2.1e11, 8.1e10, 7800.0)
    Kbs, Ksk = np.asarray(m["Kbs"]), np.asarray(m["Kskew"])
    qx, qy = np.zeros(8), np.zeros(8)
    qx[4], qy[5] = 1.0, 1.0                 # unit x1 / unit y1 (same shape in the two planes)
    np.testing.assert_allclose(Ksk @ qx, -(Kbs @ qy), rtol=1e-12, atol=1e-9 * np.abs(Kbs).max())
    assert (Ksk @ qx)[5] < 0               # Jeffcott sign: K_circ[y, x] = -Omega c_i
    np.testing.assert_allclose(Ksk, -Ksk.T, atol=1e-9 * np.abs(Kbs).max())
