"""Pinned-pinned uniform beams against analytic frequencies and the expected convergence rate."""
import numpy as np
import pytest

import rotorjax as rj

from helpers import rel

E, RHO, NU = 2.0e11, 7800.0, 0.3
MAT = rj.Material(E=E, rho=RHO, nu=NU)


def pinned_beam(n, L, d, **kw):
    els = [rj.ShaftElement(L=L / n, outer_diameter=d, material=MAT, gyroscopic=False, **kw) for _ in range(n)]
    fixed = [(0, "x"), (0, "y"), (n, "x"), (n, "y")]
    return rj.Rotor(els, fixed=fixed)


def planar_frequencies(rotor, k):
    """Distinct natural frequencies (each bending frequency appears twice: x and y planes)."""
    wn = np.sort(np.asarray(rj.modal(rotor, 0.0, n_modes=2 * k).wn))
    return wn[0::2]


def element_frequencies(rotor, k):
    """The same from the assembled ``M``, ``K`` alone (``K phi = w^2 M phi``, scipy's symmetric solver).

    The convergence studies test the shaft element, not the eigensolver (``rj.modal`` on these beams is
    used by the axial-load and torque tests below, and checked against the dense eig in
    test_default_exact.py): one assembly per mesh, no modal program per mesh.
    """
    from scipy.linalg import eigh
    s = rj.assemble(rotor, 0.0)
    M, K = np.asarray(s.M), np.asarray(s.K)
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max())
    w2 = eigh(0.5 * (K + K.T), 0.5 * (M + M.T), eigvals_only=True, subset_by_index=[0, 2 * k - 1])
    return np.sqrt(w2)[0::2]


def euler_bernoulli(L, d, k, P=0.0):
    A, I = np.pi * d**2 / 4, np.pi * d**4 / 64
    b = np.arange(1, k + 1) * np.pi / L
    return np.sqrt((E * I * b**4 + P * b**2) / (RHO * A))


def timoshenko(L, d, k):
    """Smaller root of the simply supported Timoshenko frequency equation (rotary inertia + shear)."""
    G = E / (2 * (1 + NU))
    kappa = 6 * (1 + NU) / (7 + 6 * NU)
    A, I = np.pi * d**2 / 4, np.pi * d**4 / 64
    out = []
    for n in range(1, k + 1):
        b = n * np.pi / L
        # det [[kGA b^2 - rhoA w2, -kGA b], [-kGA b, EI b^2 + kGA - rhoI w2]] = 0, quadratic in w2
        kGA = kappa * G * A
        a2 = RHO * A * RHO * I
        a1 = -(RHO * A * (E * I * b**2 + kGA) + RHO * I * kGA * b**2)
        a0 = kGA * b**2 * (E * I * b**2 + kGA) - (kGA * b) ** 2
        out.append(np.sqrt((-a1 - np.sqrt(a1**2 - 4 * a2 * a0)) / (2 * a2)))
    return np.array(out)


def test_euler_bernoulli_fourth_order_convergence():
    L, d = 1.0, 0.02
    exact = euler_bernoulli(L, d, 3)
    ns = [4, 8, 16]
    errs = np.array([np.abs(element_frequencies(pinned_beam(n, L, d, shear=False, rotary_inertia=False), 3) - exact)
                     / exact for n in ns])
    # cubic Hermite elements: frequency error O(h^4)
    slope = np.polyfit(np.log(ns), np.log(errs[:, 0]), 1)[0]
    assert -4.3 < slope < -3.7
    assert errs[-1, 0] < 2e-6 and errs[-1].max() < 1e-4


def test_timoshenko_frequency_equation_thick_beam():
    L, d = 0.5, 0.1                                     # L/d = 5: shear and rotary inertia matter
    exact = timoshenko(L, d, 3)
    eb = euler_bernoulli(L, d, 3)
    assert np.min(np.abs(eb - exact) / exact) > 0.03    # the check can tell the theories apart
    ns = [20, 40, 80]
    fe = np.array([element_frequencies(pinned_beam(n, L, d), 3) for n in ns])
    errs = np.abs(fe - exact) / exact
    # with constant shear strain per element (Nelson's interpolation) the frequency error is O(h^2)
    # once shear matters; measured slope and the Richardson extrapolation both check the limit
    slope = np.polyfit(np.log(ns), np.log(errs[:, 0]), 1)[0]
    assert -2.2 < slope < -1.8
    assert errs[-1, 0] < 5e-6
    richardson = (4 * fe[2] - fe[1]) / 3
    assert rel(richardson, exact) < 2e-6


def test_axial_tension_and_compression():
    L, d = 1.0, 0.02
    I = np.pi * d**4 / 64
    Pcr = np.pi**2 * E * I / L**2
    for P in (0.5 * Pcr, -0.5 * Pcr):
        fe = planar_frequencies(pinned_beam(16, L, d, shear=False, rotary_inertia=False, axial_force=P), 2)
        assert rel(fe, euler_bernoulli(L, d, 2, P)) < 1e-4


def test_axial_torque_lowers_frequency_symmetrically():
    """Torque softens bending symmetrically in its sign; small-torque effect is quadratic."""
    L, d = 1.0, 0.02
    I = np.pi * d**4 / 64
    f = lambda T: planar_frequencies(pinned_beam(16, L, d, shear=False, rotary_inertia=False, torque=T), 1)[0]
    T0 = 0.2 * E * I / L
    f0, fp, fm, fp2 = f(0.0), f(T0), f(-T0), f(2 * T0)
    assert fp < f0 and fp == pytest.approx(fm, rel=1e-10)
    # quadratic dependence: (f0 - f(2T)) / (f0 - f(T)) = 4 for small T
    assert (f0 - fp2) / (f0 - fp) == pytest.approx(4.0, rel=0.02)
