"""FE against the closed-form 4-DOF Jeffcott and overhung rotors (thesis 002 sections 2.3-2.4, 4.1)."""
import numpy as np
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax.analysis.linear.modal import whirl_of

from helpers import rel

# thesis 002 Table 2 / Table 4 (disk radius 0.5 m: the table's 0.025 m is the shaft radius, see text:
# an unbalanced mass of 615 kg = rho pi t R^2 needs R = 0.5 m)
E, RHO, T_DISK, R_DISK, R_SHAFT, ELL = 206.94e9, 7829.0, 0.100, 0.5, 0.025, 3.00
MAT = rj.Material(E=E, rho=RHO, nu=0.3)
I = np.pi * R_SHAFT**4 / 4
m = RHO * np.pi * T_DISK * R_DISK**2                         # eq. 21
Jd = 0.25 * m * R_DISK**2 + m * T_DISK**2 / 12               # eq. 22
Jp = 0.5 * m * R_DISK**2                                     # eq. 23
SPEEDS = rj.rpm_to_rads(np.linspace(0.0, 1000.0, 21))


def closed_form(kxx, ktt, kxp, speed, flip=False):
    """Eigen-frequencies and whirl of eq. 11-14.

    For the Jeffcott rotor (eq. 15-17) the thesis's (theta, psi) are rotorjax's (alpha, beta): a disk
    nearer the left support (a < b) gives k_x,psi < 0, as beam theory gives for beta = +dx/dz. The
    overhung coefficients (eq. 27, k_x,psi = +6EI/l^2) use the opposite rotation sign (``flip``):
    with D = diag(1, 1, -1, -1), K -> D K D while G = D G D is unchanged, so the frequencies and
    whirl directions do not depend on that choice.
    """
    M = np.diag([m, m, Jd, Jd])
    G = np.array([[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, Jp], [0, 0, -Jp, 0.0]])
    K = np.array([[kxx, 0, 0, kxp], [0, kxx, -kxp, 0], [0, -kxp, ktt, 0], [kxp, 0, 0, ktt]])
    if flip:
        D = np.diag([1.0, 1.0, -1.0, -1.0])
        K = D @ K @ D
    A = np.block([[np.zeros((4, 4)), np.eye(4)], [-np.linalg.solve(M, K), -np.linalg.solve(M, speed * G)]])
    w, V = np.linalg.eig(A)
    keep = w.imag > 0
    w, V = w[keep], V[:4, keep]
    o = np.argsort(w.imag)
    whirl, _ = whirl_of(jnp.asarray(V[:, o]), jnp.array([0, 3]), jnp.array([1, 2]))
    return w.imag[o], np.asarray(whirl), K


def assert_whirl(got, expect, wd):
    """Whirl must agree for distinct frequencies; a repeated pair (zero speed, or the midspan
    translation modes, which gyroscopics never split) has no defined whirl."""
    distinct = np.array([np.all(np.abs(np.delete(wd, j) - wd[j]) > 1e-6 * wd[j]) for j in range(len(wd))])
    assert np.array_equal(got[distinct], expect[distinct])


def fe_jeffcott(a, b, n_a=1, n_b=1):
    els = [rj.ShaftElement(L=a / n_a, outer_diameter=2 * R_SHAFT, material=MAT, shear=False, inertia=False)
           for _ in range(n_a)]
    els += [rj.ShaftElement(L=b / n_b, outer_diameter=2 * R_SHAFT, material=MAT, shear=False, inertia=False)
            for _ in range(n_b)]
    n = n_a + n_b
    r = rj.Rotor(els, disks=[rj.Disk(n_a, m, Jd, Jp)], fixed=[(0, "x"), (0, "y"), (n, "x"), (n, "y")])
    T = rj.guyan(r, [(n_a, d) for d in ("x", "y", "alpha", "beta")])
    return r, T


def fe_overhung(n_el=1):
    els = [rj.ShaftElement(L=ELL / n_el, outer_diameter=2 * R_SHAFT, material=MAT, shear=False, inertia=False)
           for _ in range(n_el)]
    r = rj.Rotor(els, disks=[rj.Disk(n_el, m, Jd, Jp)], fixed=[(0, d) for d in ("x", "y", "alpha", "beta")])
    T = rj.guyan(r, [(n_el, d) for d in ("x", "y", "alpha", "beta")])
    return r, T


@pytest.mark.parametrize("a_frac", [0.5, 1.0 / 3.0])
def test_jeffcott_matches_closed_form(a_frac):
    a, b = a_frac * ELL, (1 - a_frac) * ELL
    kxx = 3 * E * I * (a**3 + b**3) / (a**3 * b**3)          # eq. 15
    ktt = 3 * E * I * (a + b) / (a * b)                      # eq. 16
    kxp = 3 * E * I * (a**2 - b**2) / (a**2 * b**2)          # eq. 17
    r, T = fe_jeffcott(a, b, 2, 3)
    Kr = np.asarray(T.T @ rj.assemble(r).K @ T)
    _, _, Kcf = closed_form(kxx, ktt, kxp, 0.0)
    np.testing.assert_allclose(Kr, Kcf, rtol=1e-9, atol=1e-9 * np.abs(Kcf).max())
    res = rj.campbell(r, SPEEDS, n_modes=4, basis=T)
    for i, s in enumerate(SPEEDS):
        wd, whirl, _ = closed_form(kxx, ktt, kxp, s)
        o = np.argsort(np.asarray(res.wd[i]))
        assert rel(np.asarray(res.wd[i])[o], wd) < 1e-6
        if i > 0:   # at zero speed forward/backward pairs coincide and the whirl is undefined
            assert_whirl(np.asarray(res.whirl[i])[o], whirl, wd)


def test_jeffcott_midspan_explicit_formulas_and_published_critical_speeds():
    """Midspan: translation sqrt(48EI/l^3/m); tilt Jd w^2 -+ Jp Omega w = 12EI/l (eq. 18-20).

    Thesis 002 Table 3 (lumped parameter): critical speeds 130 and 447 rev/min.
    """
    r, T = fe_jeffcott(ELL / 2, ELL / 2)
    k, kt = 48 * E * I / ELL**3, 12 * E * I / ELL
    res = rj.campbell(r, SPEEDS, n_modes=4, basis=T, harmonics=(1,))
    s = SPEEDS[-1]
    wf = (Jp * s + np.sqrt((Jp * s) ** 2 + 4 * Jd * kt)) / (2 * Jd)
    wb = (-Jp * s + np.sqrt((Jp * s) ** 2 + 4 * Jd * kt)) / (2 * Jd)
    expect = np.sort([np.sqrt(k / m), np.sqrt(k / m), wb, wf])
    assert rel(np.sort(np.asarray(res.wd[-1])), expect) < 1e-9
    crit = {(c.whirl_name, round(rj.rads_to_rpm(c.speed))) for c in res.critical}
    speeds = sorted(rj.rads_to_rpm(c.speed) for c in res.critical)
    # translation forward + backward at sqrt(k/m); tilt backward only: Omega^2 (Jd + Jp) = kt
    assert speeds[0] == pytest.approx(rj.rads_to_rpm(np.sqrt(k / m)), rel=1e-7)
    assert speeds[-1] == pytest.approx(rj.rads_to_rpm(np.sqrt(kt / (Jd + Jp))), rel=1e-7)
    assert speeds[0] == pytest.approx(130.0, rel=0.01) and speeds[-1] == pytest.approx(447.0, rel=0.01)
    assert ("backward", 447) in crit


def test_overhung_matches_closed_form():
    kxx, ktt, kxp = 12 * E * I / ELL**3, 4 * E * I / ELL, 6 * E * I / ELL**2     # eq. 25-27
    r, T = fe_overhung(3)
    res = rj.campbell(r, SPEEDS, n_modes=4, basis=T, harmonics=(1,))
    for i, s in enumerate(SPEEDS):
        wd, whirl, _ = closed_form(kxx, ktt, kxp, s, flip=True)
        o = np.argsort(np.asarray(res.wd[i]))
        assert rel(np.asarray(res.wd[i])[o], wd) < 1e-6
        assert_whirl(np.asarray(res.whirl[i])[o], whirl, wd)
    Kr = np.asarray(T.T @ rj.assemble(r).K @ T)
    np.testing.assert_allclose(Kr, closed_form(kxx, ktt, kxp, 0.0, flip=True)[2], rtol=1e-9, atol=1e-3)
    # synchronous crossings against the closed-form synchronous problem (K - Omega^2 (M - iG)) phi = 0
    cs = np.array(sorted(c.speed for c in res.critical))
    M = np.diag([m, m, Jd, Jd]).astype(complex)
    G = np.array([[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, Jp], [0, 0, -Jp, 0.0]])
    _, _, K = closed_form(kxx, ktt, kxp, 0.0, flip=True)
    mu = np.linalg.eigvals(np.linalg.solve(K, M - 1j * G)).real
    expect = np.sort(1.0 / np.sqrt(mu[mu > 0]))
    expect = expect[expect <= SPEEDS[-1]]
    assert len(cs) == len(expect) and rel(cs, expect) < 1e-7
    # thesis 002 Table 5 (106, 119, 501 rev/min) cannot be reproduced: its Table 4 input data are
    # garbled in the source (the overhung disk of 12,300 kg is inconsistent with t = 0.1 m, R = 0.5 m)
