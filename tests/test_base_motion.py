"""Moving-base formulation (rotorjax.analysis.base.base_motion): element kernel against direct quadrature and
paper 004 eq. 7, rigid-body loads, transient under ground translation, static offsets under overload,
Jeffcott rotors on rotating bases against closed forms, manoeuvre presets, Campbell of the augmented
system, gradients, ground-motion input and bad input."""
import math

import numpy as np
import jax
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax import Forcing, InitialState, Newmark
from rotorjax.analysis.base import base_motion as bm
from rotorjax.analysis.time import gravity_load, static_equilibrium
from rotorjax.analysis.time.transient import transient
from rotorjax.model.shaft import _SX, _SY, shape_functions, shear_coefficient

from helpers import STEEL, compressor

R6 = compressor(6, cxx=2000.0)        # 28 DOFs, damped orthotropic bearings
W = np.array([0.3, -0.7, 1.1])        # a general base rotation [rad/s], [rad/s^2], [m/s^2]
WD = np.array([2.0, -1.5, 0.8])
ACC = np.array([1.0, -2.0, 3.0])
# Zheng et al. 2021 Table 3 as printed: manoeuvre, overload [g], Zd_B [m/s], w_By [rad/s], Yd_B [m/s], w_Bz [rad/s].
TABLE3 = {1: ("Hovering", 10, 12.12, 8.08, 0.0, 0.0), 2: ("Hovering", 20, 17.15, 11.43, 0.0, 0.0),
          3: ("Hovering", 30, 21.0, 14.0, 0.0, 0.0), 4: ("Rolling", 10, 0.0, 0.0, 12.12, 8.08),
          5: ("Rolling", 20, 0.0, 0.0, 17.15, 11.43), 6: ("Rolling", 30, 0.0, 0.0, 21.0, 14.0),
          7: ("Synthetic", 10, 10.5, 7.0, 6.06, 4.03), 8: ("Synthetic", 20, 14.85, 9.90, 8.57, 5.72),
          9: ("Synthetic", 30, 18.19, 12.12, 10.5, 7.0)}


def direct_kernel(rotor, w, wd, a, speed, origin):
    """C_B, K_B, f_B on all DOFs by Gauss quadrature of the point equations (module docstring of base_motion,
    written out per material point as in paper 004 eq. 7-10, without the field-rotation identities)."""
    n_all = 4 * rotor.n_nodes
    C, K, f = np.zeros((n_all, n_all)), np.zeros((n_all, n_all)), np.zeros(n_all)
    wx, wy, wz = w
    dx, dy, dz = wd
    o = np.outer

    def add(dofs, X, Y, A, B, m, Id, Ip, z):
        for g in range(len(m)):
            x, y, al, be, D = X[g], Y[g], A[g], B[g], Ip[g] - Id[g]
            h = Ip[g] * speed + D * wz
            ix = np.ix_(dofs, dofs)
            C[ix] += 2 * m[g] * wz * (o(y, x) - o(x, y)) + (Ip[g] - 2 * Id[g]) * wz * (o(al, be) - o(be, al))
            K[ix] += (-m[g] * (wy**2 + wz**2) * o(x, x) - m[g] * (wx**2 + wz**2) * o(y, y)
                      + m[g] * (wx * wy - dz) * o(x, y) + m[g] * (wx * wy + dz) * o(y, x)
                      + wz * h * (o(al, al) + o(be, be))
                      - D * (wy**2 * o(al, al) - wx * wy * (o(al, be) + o(be, al)) + wx**2 * o(be, be))
                      + dz * Id[g] * (o(be, al) - o(al, be)))
            f[dofs] += (-m[g] * x * (a[0] + z[g] * (dy + wx * wz)) - m[g] * y * (a[1] + z[g] * (wy * wz - dx))
                        + al * (-Id[g] * dx - h * wy) + be * (-Id[g] * dy + h * wx))

    xi, gw = np.polynomial.legendre.leggauss(6)
    xi, gw = 0.5 * (xi + 1), 0.5 * gw
    pos = rotor.nodes_pos - origin
    s = rotor.shaft
    for e, n0 in enumerate(rotor.topology.element_nodes):
        L, do, di, E, G, rho = (float(v[e]) for v in (s.L, s.outer_diameter, s.inner_diameter, s.E, s.G, s.rho))
        Ar, I = math.pi / 4 * (do**2 - di**2), math.pi / 64 * (do**4 - di**4)
        phi = 12 * E * I / (shear_coefficient(E / (2 * G) - 1, di / do) * G * Ar * L**2)
        Nt, _, Nr, _ = (np.asarray(v) for v in shape_functions(jnp.asarray(xi), L, phi))
        wl = gw * L
        add(4 * n0 + np.arange(8), Nt.T @ _SX, Nt.T @ _SY, -(Nr.T @ _SY), Nr.T @ _SX, wl * rho * Ar, wl * rho * I,
            wl * 2 * rho * I, pos[n0] + xi * L)
    e4 = np.eye(4)
    for i, node in enumerate(rotor.topology.disk_nodes):
        d = rotor.disks
        add(4 * node + np.arange(4), e4[[0]], e4[[1]], e4[[2]], e4[[3]], [float(d.m[i])], [float(d.Id[i])],
            [float(d.Ip[i])], [pos[node]])
    return C, K, f


def test_kernel_equals_direct_quadrature_of_the_point_equations():
    """The assembled-matrix form (2 wz M_t J, ...) equals a direct Gauss quadrature (6 points, Nelson's
    Timoshenko shape functions) of the per-point translational and rotational equations, to 1e-14, for a
    general (w, wd, a), spin 300 rad/s and origin 0.2 m."""
    C, K = bm.base_motion_matrices(R6, W, WD, speed=300.0, origin=0.2)
    f = bm.base_motion_load(R6, ACC, W, WD, speed=300.0, origin=0.2)
    Cd, Kd, fd = direct_kernel(R6, W, WD, ACC, 300.0, 0.2)
    for got, ref in ((C, Cd), (K, Kd), (f, fd)):
        assert np.max(np.abs(np.asarray(got) - ref)) < 1e-14 * np.max(np.abs(ref))


def test_added_terms_are_covariant_under_rotation_about_the_axis():
    """The added terms come from vectors (a, w, wd) acting on an axisymmetric rotor, so turning those vectors
    by phi about z turns C_B, K_B, f_B with the nodal rotation T (x, y and alpha, beta turned by phi):
    C(Rw) = T C(w) T^T, K(Rw, Rwd) = T K(w, wd) T^T, f(Ra, Rw, Rwd) = T f(a, w, wd), to 1e-13. This ties the
    cross terms (wx wy, wdz, wx wz, ...) to the single-axis ones checked against closed forms below."""
    c, s = math.cos(0.7), math.sin(0.7)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    T = np.kron(np.eye(R6.n_nodes), np.kron(np.eye(2), Rz[:2, :2]))
    C, K = (np.asarray(x) for x in bm.base_motion_matrices(R6, W, WD, speed=300.0, origin=0.2))
    f = np.asarray(bm.base_motion_load(R6, ACC, W, WD, speed=300.0, origin=0.2))
    C2, K2 = (np.asarray(x) for x in bm.base_motion_matrices(R6, Rz @ W, Rz @ WD, speed=300.0, origin=0.2))
    f2 = np.asarray(bm.base_motion_load(R6, Rz @ ACC, Rz @ W, Rz @ WD, speed=300.0, origin=0.2))
    for got, ref in ((C2, T @ C @ T.T), (K2, T @ K @ T.T), (f2, T @ f)):
        assert np.max(np.abs(got - ref)) < 1e-13 * np.max(np.abs(ref))


def jeffcott(m=10.0, Id=0.05, Ip=0.1, l=0.25, d=0.02):
    """Disk at mid-span of a massless clamped-clamped Euler-Bernoulli shaft (2 elements of length l): only the
    disk DOFs are free and K = diag(k, k, kr, kr), k = 24 EI / l^3, kr = 8 EI / l (the x-beta couplings of the
    two elements cancel)."""
    els = [rj.ShaftElement(L=l, outer_diameter=d, material=STEEL, inertia=False, shear=False, rotary_inertia=False)
           for _ in range(2)]
    fixed = [(n, dof) for n in (0, 2) for dof in ("x", "y", "alpha", "beta")]
    rotor = rj.Rotor(els, disks=[rj.Disk(1, m, Id, Ip)], fixed=fixed)
    EI = STEEL.E * math.pi / 64 * d**4
    return rotor, 24 * EI / l**3, 8 * EI / l


def test_disk_terms_equal_paper_004_eq_7():
    """For a disk (massless shaft) the translational C_db, K_db, F_db of paper 004 eq. 7, typed from the paper
    (K_db[0, 0] read as -m (wy^2 + wz^2)), and its rotational load for wz = 0 (-Ip Omega wy - Id wdx,
    Ip Omega wx - Id wdy). Beyond the paper (its eq. 5 drops wz): the tilt stiffness -(Ip - Id) w^2 terms."""
    rotor, _, _ = jeffcott()
    m, Id, Ip, Om = 10.0, 0.05, 0.1, 300.0
    wx, wy, wz = W
    dx, dy, dz = WD
    C, K = (np.asarray(x) for x in bm.base_motion_matrices(rotor, W, WD, speed=Om, origin=0.25))
    f = np.asarray(bm.base_motion_load(rotor, ACC, W, WD, speed=Om, origin=0.25))
    assert np.allclose(C[:2, :2], [[0, -2 * m * wz], [2 * m * wz, 0]], rtol=1e-14, atol=0)
    assert np.allclose(K[:2, :2], [[-m * (wy**2 + wz**2), m * (wx * wy - dz)],
                                   [m * (wx * wy + dz), -m * (wx**2 + wz**2)]], rtol=1e-14, atol=0)
    assert np.allclose(f[:2], [-m * ACC[0], -m * ACC[1]], rtol=1e-14)       # z = 0 at the disk (origin there)
    w0 = np.array([wx, wy, 0.0])
    K0 = np.asarray(bm.base_motion_matrices(rotor, w0, WD * [1, 1, 0], speed=Om, origin=0.25)[1])
    f0 = np.asarray(bm.base_motion_load(rotor, ACC, w0, WD, speed=Om, origin=0.25))
    assert np.allclose(f0[2:], [-Ip * Om * wy - Id * dx, Ip * Om * wx - Id * dy], rtol=1e-14)
    D = Ip - Id
    assert np.allclose(K0[2:, 2:], -D * np.array([[wy**2, -wx * wy], [-wx * wy, wx**2]]), rtol=1e-14)


def test_rigid_body_loads_equal_mass_matrix_times_rigid_fields():
    """Ground translation a and base angular acceleration wd give the consistent inertial load -M r of the
    rigid-body acceleration field r (a on every translation; wd x z on the translations, wd on the
    rotations), built here from the assembled mass matrix: to 1e-13."""
    M = np.asarray(rj.assemble(R6).M)
    z = R6.nodes_pos - 0.3
    r = np.zeros(R6.n_dof)
    for k in range(R6.n_nodes):       # field of a + wd x (0, 0, z): (ax + wdy z, ay - wdx z); tilt (wdx, wdy)
        for dof, v in (("x", ACC[0] + WD[1] * z[k]), ("y", ACC[1] - WD[0] * z[k]), ("alpha", WD[0]), ("beta", WD[1])):
            r[R6.dof_index(k, dof)] = v
    f = bm.base_motion_load(R6, ACC, np.zeros(3), WD, speed=300.0, origin=0.3)
    assert np.max(np.abs(np.asarray(f) + M @ r)) < 1e-13 * np.max(np.abs(M @ r))


def test_translating_base_equals_equivalent_inertial_load_transient():
    """(a) Non-rotating rotor on a base translating with a Kanai-Tajimi acceleration (x, y, z components):
    base_transient equals transient under -M r a(t) built with static.gravity_load (rigid translation field
    of the assembled mass matrix): 1e-10 relative. The axial component changes nothing."""
    t = np.linspace(0.0, 0.4, 401)
    motion = rj.kanai_tajimi(0.4, 1e-3, pga=3.0, axes=(1.0, 0.7, 0.5), seed=3)
    res = bm.base_transient(R6, t, motion, speed=0.0)
    M = rj.assemble(R6).M
    ts, acc = jnp.asarray(motion.t), jnp.asarray(motion.accel)

    def ref_force(tt):
        a = jnp.stack([jnp.interp(tt, ts, acc[:, 0]), jnp.interp(tt, ts, acc[:, 1])])
        return gravity_load(R6, M, -a)

    ref = transient(R6, t, speed=0.0, forcing=Forcing(force=ref_force))
    q, qr = np.asarray(res.q), np.asarray(ref.q)
    assert res.ok and np.max(np.abs(qr)) > 1e-7
    assert np.max(np.abs(q - qr)) < 1e-10 * np.max(np.abs(qr))


def test_overload_static_offset_equals_inertial_deflection():
    """(b) Constant overload n g (n = 10, along -y and +x): the static offset equals K^-1 f with f the
    inertial load -n g M r (numpy solve of the assembled matrices) and static_equilibrium with gravity
    (-ax, -ay), to 1e-8; the bearing reactions carry n g times the total mass (1e-10)."""
    n = 10.0
    a = np.array([0.5 * n * bm.G0, -n * bm.G0, 0.0])
    q = np.asarray(bm.manoeuvre_static(R6, bm.BaseMotion(accel=a)))
    s = rj.assemble(R6)
    M, K = np.asarray(s.M), np.asarray(s.K)
    r = np.zeros(R6.n_dof)
    for k in range(R6.n_nodes):
        r[R6.dof_index(k, "x")], r[R6.dof_index(k, "y")] = a[0], a[1]
    q_ref = np.linalg.solve(K, -M @ r)
    assert np.max(np.abs(q - q_ref)) < 1e-8 * np.max(np.abs(q_ref))
    q_eq = np.asarray(static_equilibrium(R6, gravity=(-a[0], -a[1])).q)
    assert np.max(np.abs(q - q_eq)) < 1e-8 * np.max(np.abs(q_ref))
    reaction = np.zeros(2)
    for b, node in zip([R6.bearings.row(i) for i in range(R6.n_bearings)], (0, 6)):
        ix, iy = R6.dof_index(node, "x"), R6.dof_index(node, "y")
        reaction -= np.array([[b["kxx"], b["kxy"]], [b["kyx"], b["kyy"]]]) @ q[[ix, iy]]
    assert np.allclose(reaction, float(R6.mass) * a[:2], rtol=1e-10)


def sorted_eigs(lam):
    lam = np.asarray(lam)
    return lam[np.lexsort((np.real(lam), np.round(np.imag(lam), 6)))]


def test_jeffcott_on_base_rotating_about_spin_axis():
    """(c1) Base turning uniformly at wz about the spin axis, relative spin Omega. The isotropic Jeffcott
    rotor is invariant under rotation about z, so with u = x + i y, u_t = alpha + i beta and inertial
    u_in = u e^{i wz t}: m u'' + 2 i m wz u' + (k - m wz^2) u = 0 and
    Id u_t'' - i (Ip (Omega + wz) - 2 Id wz) u_t' + (kr - Id wz^2 + Ip (Omega + wz) wz) u_t = 0:
    the eigenvalues are the inertial ones (absolute spin Omega + wz) shifted by -i wz:
    lambda = i (+-sqrt(k/m) - wz) and lambda = i (g +- sqrt(g^2 + 4 Id kr)) / (2 Id) - i wz, g = Ip (Omega + wz),
    with their conjugates. Matches the assembled augmented system to 1e-8 relative."""
    m, Id, Ip, Om, wz = 10.0, 0.05, 0.1, 300.0, 40.0
    rotor, k, kr = jeffcott(m, Id, Ip)
    s = rj.assemble(rotor, Om)
    assert np.allclose(np.asarray(s.K), np.diag([k, k, kr, kr]), rtol=1e-12, atol=1e-6)
    sysm, _ = bm.manoeuvre_system(rotor, bm.BaseMotion(accel=np.zeros(3), omega=[0.0, 0.0, wz]), speed=Om)
    Mi = np.linalg.inv(np.asarray(sysm.M))
    A = np.block([[np.zeros((4, 4)), np.eye(4)], [-Mi @ np.asarray(sysm.K), -Mi @ np.asarray(sysm.damping)]])
    g = Ip * (Om + wz)
    roots = [1j * (math.sqrt(k / m) - wz), 1j * (-math.sqrt(k / m) - wz),
             1j * (g + math.sqrt(g**2 + 4 * Id * kr)) / (2 * Id) - 1j * wz,
             1j * (g - math.sqrt(g**2 + 4 * Id * kr)) / (2 * Id) - 1j * wz]
    ref = sorted_eigs(roots + [np.conj(x) for x in roots])
    got = sorted_eigs(np.linalg.eigvals(A))
    assert np.max(np.abs(got - ref) / np.abs(ref)) < 1e-8


def test_jeffcott_on_base_accelerating_about_spin_axis():
    """(c1') Base spinning up about the spin axis, wz(t) = w0 + e t, relative spin Omega constant: the
    isotropic rotor seen from the base is the inertial one (absolute spin s = Omega + wz(t), the drive torque
    along the axis as in rotorjax's run-up) turned by -theta(t), theta = w0 t + e t^2 / 2. Inertial equations:
    m u'' + k u = 0, Id u_t'' - i Ip s(t) u_t' + kr u_t = 0. The base-frame equations
    M q'' + (Omega G + C_B(t)) q' + (K + K_B(t)) q = 0 with the module's matrices re-evaluated at every time
    (scipy, rtol 1e-11) match the rotated inertial solution to 1e-9 over 0.02 s (measured 2e-11; without the
    wdz terms 9e-3, with the Euler-angle Lagrangian's +D wdz entry 4e-3)."""
    import scipy.integrate
    m, Id, Ip, Om, w0, e = 10.0, 0.05, 0.1, 300.0, 20.0, 500.0
    rotor, k, kr = jeffcott(m, Id, Ip)
    s0 = rj.assemble(rotor, Om)
    M, D0, K0 = np.asarray(s0.M), np.asarray(s0.damping), np.asarray(s0.K)
    def mats(w, wd):
        return [np.asarray(x) for x in bm.base_motion_matrices(rotor, [0, 0, w], [0, 0, wd], speed=Om)]
    (C1, K1), (_, K2), (_, Kd) = mats(1.0, 0.0), mats(2.0, 0.0), mats(0.0, 1.0)
    A2, A1 = (K2 - 2 * K1) / 2, K1 - (K2 - 2 * K1) / 2           # K_B(wz, 0) = wz^2 A2 + wz A1
    Mi = np.linalg.inv(M)

    def base_rhs(t, y):
        w = w0 + e * t
        return np.concatenate([y[4:], -Mi @ ((K0 + w**2 * A2 + w * A1 + e * Kd) @ y[:4] + (D0 + w * C1) @ y[4:])])

    t = np.linspace(0.0, 0.02, 201)
    kw = dict(t_eval=t, rtol=1e-11, atol=1e-18, method="DOP853")
    qb = scipy.integrate.solve_ivp(base_rhs, (0, 0.02), np.concatenate([SPIN_Q0, SPIN_V0]), **kw).y[:4]
    u, ut = spin_up_reference(t, m, Id, Ip, k, kr, Om, w0, e)
    for got, ref in ((qb[0] + 1j * qb[1], u), (qb[2] + 1j * qb[3], ut)):
        assert np.max(np.abs(got - ref)) < 1e-9 * np.max(np.abs(ref))


SPIN_Q0, SPIN_V0 = np.array([1e-5, -2e-5, 3e-5, 1e-5]), np.array([0.01, 0.02, -0.05, 0.03])


def spin_up_reference(t, m, Id, Ip, k, kr, Om, w0, e, q0=SPIN_Q0, v0=SPIN_V0):
    """Jeffcott free vibration seen from a base turning at wz = w0 + e t about the spin axis: the inertial
    solution (absolute spin Omega + wz(t); scipy DOP853, rtol 1e-11) rotated by -theta(t); returns the base-frame
    complex displacement u = x + i y and tilt u_t."""
    import scipy.integrate

    def inertial_rhs(tt, y):                                     # y = (u, u_t, u', u_t') as real pairs
        u, ut, du, dut = (y[2 * j] + 1j * y[2 * j + 1] for j in range(4))
        dd = [du, dut, -k / m * u, (1j * Ip * (Om + w0 + e * tt) * dut - kr * ut) / Id]
        return np.array([v for z in dd for v in (z.real, z.imag)])

    u0, ut0 = q0[0] + 1j * q0[1], q0[2] + 1j * q0[3]
    du0, dut0 = v0[0] + 1j * v0[1] + 1j * w0 * u0, v0[2] + 1j * v0[3] + 1j * w0 * ut0
    yi = scipy.integrate.solve_ivp(inertial_rhs, (t[0], t[-1]), np.array([v for z in (u0, ut0, du0, dut0)
                                                                          for v in (z.real, z.imag)]),
                                   t_eval=t, rtol=1e-11, atol=1e-18, method="DOP853").y
    rot = np.exp(-1j * (w0 * t + 0.5 * e * t**2))
    return (yi[0] + 1j * yi[1]) * rot, (yi[2] + 1j * yi[3]) * rot


def test_base_transient_follows_a_time_varying_base_rotation():
    """A sampled base rotation gets time-varying added matrices in base_transient: the Jeffcott rotor on a base
    spinning up about its axis from 20 to 70 rad/s in 0.1 s (wz = w0 + e t) converges to the rotated inertial
    solution at Newmark's second order (error ratio 4 +- 0.5 when dt halves; measured 6.3e-3, 1.6e-3 of the
    peak at dt = 2e-5, 1e-5 s, the phase error of ~100 radians of whirl). With the added matrices frozen at
    the mean rates (omega_ref) the error is 0.63: the check can fail."""
    m, Id, Ip, Om, w0, e = 10.0, 0.05, 0.1, 300.0, 20.0, 500.0
    rotor, k, kr = jeffcott(m, Id, Ip)
    t = np.linspace(0.0, 0.1, 501)
    motion = bm.BaseMotion(t=t, accel=np.zeros((t.size, 3)),
                           omega=np.stack([0 * t, 0 * t, w0 + e * t], axis=1))
    u, ut = spin_up_reference(t, m, Id, Ip, k, kr, Om, w0, e)

    def error(dt, **kw):
        q = np.asarray(bm.base_transient(rotor, t, motion, speed=Om, **kw, solver=Newmark(dt=dt),
                                         initial=InitialState(q=SPIN_Q0, v=SPIN_V0)).q)
        return max(np.max(np.abs(q[:, 0] + 1j * q[:, 1] - u)) / np.max(np.abs(u)),
                   np.max(np.abs(q[:, 2] + 1j * q[:, 3] - ut)) / np.max(np.abs(ut)))

    e1, e2 = error(2e-5), error(1e-5)
    assert e2 < 2.5e-3 and 3.5 < e1 / e2 < 4.5
    assert error(1e-5, omega_ref=np.array([[0.0, 0.0, w0 + e * 0.05], [0.0, 0.0, e]])) > 0.1


def test_jeffcott_on_base_rotating_about_lateral_axis_and_hovering():
    """(c2) Base turning at wy about the lateral y axis (hovering of paper 004) with relative spin Omega.
    Euler's equations in the base frame (H = Id w_perp + Ip s n, n = (beta, -alpha, 1), dH/dt|_B + w x H = M):
      x: m x'' + (k - m wy^2) x = -m ax,      y: m y'' + k y = 0   (Coriolis 2 m w x r' is axial)
      alpha: Id alpha'' + Ip Omega beta' + (kr - (Ip - Id) wy^2) alpha = -Ip Omega wy,
      beta:  Id beta''  - Ip Omega alpha' + kr beta = 0,
    so lambda^2 = -(k - m wy^2)/m, -k/m and, with ka = kr - (Ip - Id) wy^2, s = lambda^2:
    Id^2 s^2 + (Id (ka + kr) + (Ip Omega)^2) s + ka kr = 0. Eigenvalues (manoeuvre_campbell at two speeds,
    against this quartic) to 1e-8; static offsets x = -m ax / (k - m wy^2), alpha = -Ip Omega wy / ka (1e-10)."""
    m, Id, Ip = 10.0, 0.05, 0.1
    rotor, k, kr = jeffcott(m, Id, Ip)
    motion = bm.manoeuvre("Hovering", 10.0)
    wy, ax = float(motion.omega[1]), float(motion.accel[0])
    assert np.allclose(np.asarray(motion.omega), [0, wy, 0]) and ax == pytest.approx(10 * bm.G0, rel=1e-12)
    speeds = np.array([0.0, 300.0])
    cb = bm.manoeuvre_campbell(rotor, motion, speeds, n_modes=4)
    ka = kr - (Ip - Id) * wy**2
    for i, Om in enumerate(speeds):
        s2 = np.roots([Id**2, Id * (ka + kr) + (Ip * Om) ** 2, ka * kr])
        ref = np.sort(np.concatenate([np.sqrt([(k - m * wy**2) / m, k / m]), np.sqrt(-s2.real)]))
        got = np.sort(np.asarray(cb.wd[i]))
        assert np.max(np.abs(got - ref) / ref) < 1e-8
        q = np.asarray(bm.manoeuvre_static(rotor, motion, speed=Om))
        assert q[0] == pytest.approx(-m * ax / (k - m * wy**2), rel=1e-10)
        assert q[2] == pytest.approx(-Ip * Om * wy / ka, rel=1e-10, abs=1e-300)
        assert abs(q[1]) < 1e-300 + 1e-12 * abs(q[0]) and abs(q[3]) < 1e-12 * abs(q[0])


def test_seismic_base_rotation_transient_against_scipy():
    """Time-varying base rotation (sampled, omega_dot from the samples): Jeffcott rotor spinning at 300 rad/s
    on a base rocking about x, wx = eps sin(nu t), origin at the left support (disk at z = 0.25 m). Hand-derived
    equations (module docstring with w = (wx(t), 0, 0), exact time-varying terms):
      m x'' + k x = 0,  m y'' + (k - m wx^2) y = m z wx',
      Id alpha'' + Ip W beta' + kr alpha = -Id wx',  Id beta'' - Ip W alpha' + (kr - (Ip - Id) wx^2) beta = Ip W wx,
    integrated by scipy (rtol 1e-10). base_transient (average-acceleration Newmark, dt = 1e-5 s, added matrices
    following wx(t)) agrees to 5e-4 of the peak (measured 1.5e-4, falling 4x when dt halves: Newmark's
    second-order error)."""
    import scipy.integrate
    m, Id, Ip, Om, z, eps, nu = 10.0, 0.05, 0.1, 300.0, 0.25, 0.01, 40.0
    rotor, k, kr = jeffcott(m, Id, Ip)
    t = np.linspace(0.0, 0.05, 501)
    ts = np.linspace(0.0, 0.05, 2001)
    motion = bm.BaseMotion(t=ts, accel=np.zeros((ts.size, 3)),
                           omega=np.stack([eps * np.sin(nu * ts), 0 * ts, 0 * ts], axis=1))
    res = bm.base_transient(rotor, t, motion, speed=Om, solver=Newmark(dt=1e-5))

    def rhs(tt, u):
        q, v = u[:4], u[4:]
        wx, dwx = eps * np.sin(nu * tt), eps * nu * np.cos(nu * tt)
        a = [-k * q[0] / m, (m * z * dwx - (k - m * wx**2) * q[1]) / m,
             (-Id * dwx - Ip * Om * v[3] - kr * q[2]) / Id,
             (Ip * Om * wx + Ip * Om * v[2] - (kr - (Ip - Id) * wx**2) * q[3]) / Id]
        return np.concatenate([v, a])

    ref = scipy.integrate.solve_ivp(rhs, (0.0, 0.05), np.zeros(8), t_eval=t, rtol=1e-10, atol=1e-16,
                                    method="DOP853").y[:4].T
    q = np.asarray(res.q)
    for j in (1, 2, 3):
        assert np.max(np.abs(q[:, j] - ref[:, j])) < 5e-4 * np.max(np.abs(ref[:, j])), j
    # x is not excited (its equation is homogeneous with zero initial conditions): it stays at round-off of
    # the other coordinates (1.6e-22 m here, where y is ~1e-5 m), never grows
    assert np.max(np.abs(q[:, 0])) < 1e-14 * np.max(np.abs(q[:, 1:]))


def test_table3_presets():
    """Paper 004 Table 3 (magnitudes as printed) from the rig kinematics with R = 1.5 m: velocities and
    rates to 0.6 %; every preset has |a| = n g along x (w x v_B)."""
    for row, (name, n, zd, wy, yd, wz) in TABLE3.items():
        mo = bm.manoeuvre(name, n)
        v = np.cross(np.asarray(mo.omega), np.asarray(mo.accel)) / float(np.sum(np.asarray(mo.omega) ** 2))
        got = np.abs([-v[2], mo.omega[1], v[1], mo.omega[2]])        # v_B = a x w / |w|^2 for v_B perpendicular to w
        ref = np.array([zd, wy, yd, wz])
        assert np.all(np.abs(got - ref) <= 6e-3 * np.maximum(ref, 1.0)), row
        assert np.allclose(np.asarray(mo.accel), [n * bm.G0, 0, 0], rtol=1e-12, atol=1e-9)
    with pytest.raises(ValueError, match="Hovering"):
        bm.manoeuvre("loop", 5.0)


def test_manoeuvre_campbell_equals_numpy_state_matrix():
    """Campbell of the augmented system (vmap over speeds inside manoeuvre_campbell) against numpy eig of the
    state matrix assembled from manoeuvre_system at each speed (synthetic manoeuvre 20 g): 1e-8."""
    motion = bm.manoeuvre("Synthetic", 20.0)
    speeds = np.array([0.0, 400.0, 800.0])
    cb = bm.manoeuvre_campbell(R6, motion, speeds, n_modes=6)
    n = R6.n_dof
    for i, sp in enumerate(speeds):
        s, _ = bm.manoeuvre_system(R6, motion, speed=sp)
        Mi = np.linalg.inv(np.asarray(s.M))
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ np.asarray(s.K), -Mi @ np.asarray(s.damping)]])
        lam = np.linalg.eigvals(A)
        for x in np.asarray(cb.eigenvalues[i]):
            assert np.min(np.abs(lam - x)) < 1e-8 * abs(x)


def test_gradients_of_static_offset_match_central_differences():
    """(d) d(disk x offset)/d(shaft diameter) and d/d(overload n) under hovering at 300 rad/s (gyroscopic
    moment, centrifugal softening) by jax.grad against central differences (relative 1e-6)."""
    ix = R6.dof_index(2, "x")
    d0 = float(R6.shaft.outer_diameter[0])

    @jax.jit
    def offset(dia, n):
        r = R6.with_shaft(outer_diameter=dia * jnp.ones(R6.n_elements))
        return bm.manoeuvre_static(r, bm.manoeuvre("Hovering", n), speed=300.0)[ix]

    gd, gn = jax.grad(offset, argnums=(0, 1))(d0, 10.0)
    h = 1e-6 * d0
    fd_d = (offset(d0 + h, 10.0) - offset(d0 - h, 10.0)) / (2 * h)
    fd_n = (offset(d0, 10.0 + 1e-4) - offset(d0, 10.0 - 1e-4)) / 2e-4
    assert float(gd) == pytest.approx(float(fd_d), rel=1e-6)
    assert float(gn) == pytest.approx(float(fd_n), rel=1e-6)


def test_gradient_of_transient_response_matches_central_differences():
    """(d) d/d(disk mass) of the response energy sum(x^2) of a Jeffcott rotor spinning at 300 rad/s on a
    base shaken along x (sampled sine): reverse mode through base_transient against central differences
    (relative 1e-6)."""
    rotor, _, _ = jeffcott()
    ts = np.linspace(0.0, 0.02, 201)
    motion = bm.BaseMotion(t=ts, accel=np.stack([np.sin(200 * ts), 0 * ts, 0 * ts], axis=1))

    @jax.jit
    def energy(m):
        res = bm.base_transient(rotor.with_disks(m=jnp.stack([m])), ts, motion, speed=300.0)
        return jnp.sum(res.q[:, 0] ** 2)

    g = jax.grad(energy)(10.0)
    fd = (energy(10.0 + 1e-5) - energy(10.0 - 1e-5)) / 2e-5
    assert float(g) == pytest.approx(float(fd), rel=1e-6)


def test_constant_manoeuvre_transient_stays_at_static_offset():
    """The transient hook (base=) carries C_B, K_B: a damped rotor in the synthetic 10 g manoeuvre at
    300 rad/s started at q0='equilibrium' stays at manoeuvre_static to 1e-9; the same run with the load
    alone (no added matrices) moves off it by more than 1e-3 (centrifugal softening, Coriolis)."""
    motion = bm.manoeuvre("Synthetic", 10.0)
    q_s = np.asarray(bm.manoeuvre_static(R6, motion, speed=300.0))
    t = np.linspace(0.0, 0.05, 51)
    res = bm.base_transient(R6, t, motion, speed=300.0, solver=Newmark(substeps=4),
                            initial=InitialState(q="equilibrium"))
    assert np.max(np.abs(np.asarray(res.q) - q_s[None])) < 1e-9 * np.max(np.abs(q_s))
    bare = transient(R6, t, speed=300.0, forcing=Forcing(force=bm.base_motion_force(R6, motion, 300.0)),
                     solver=Newmark(substeps=4), initial=InitialState(q=q_s))
    assert np.max(np.abs(np.asarray(bare.q) - q_s[None])) > 1e-3 * np.max(np.abs(q_s))


# ------------------------------------------------------------------------------------------------ input
def test_csv_roundtrip_units_and_derivatives(tmp_path):
    """A CSV in g and deg/s is converted to SI; omega_dot is the derivative of omega (exact for a linear
    ramp); interpolation at mid-samples is linear."""
    t = np.linspace(0.0, 1.0, 11)
    p = tmp_path / "quake.csv"
    lines = ["# test record", "t[s], ax[g], ay[m/s2], wy[deg/s]"]
    lines += [f"{a}, {0.1 * a}, {2 * a}, {30 * a}" for a in t]
    p.write_text("\n".join(lines) + "\n")
    mo = rj.read_ground_motion_csv(p)
    assert np.allclose(np.asarray(mo.accel[:, 0]), 0.1 * t * bm.G0) and np.allclose(np.asarray(mo.accel[:, 1]), 2 * t)
    assert np.allclose(np.asarray(mo.omega_dot[:, 1]), math.radians(30.0))
    a, w, wd = mo.at(0.55)
    assert float(w[1]) == pytest.approx(math.radians(30 * 0.55)) and float(a[2]) == 0.0


@pytest.mark.parametrize("text, match", [
    ("ax[m/s2]\n1\n2\n", "no time column"),
    ("t, ax[m/s2]\n0, 1\n1, 2\n", "states no unit"),
    ("t[s], ax[furlong]\n0, 1\n1, 2\n", "unknown unit"),
    ("t[s], bx[m/s2]\n0, 1\n1, 2\n", "unknown column"),
    ("t[s], ax[m/s2]\n0, 1\n0, 2\n", "strictly increasing"),
    ("t[s], ax[m/s2]\n0, 1\n1, x\n", "not 2 numbers"),
    ("t[s], ax[m/s2]\n0, 1\n1, 2, 3\n", "not 2 numbers"),
    ("t[s], ax[m/s2]\n0, 1\n1, nan\n", "non-finite"),
    ("t[s], ax[m/s2]\n0, 1\n", "at least 2"),
    ("t[s], ax[m/s2], ax[g]\n0, 1, 1\n1, 2, 2\n", "twice"),
])
def test_csv_errors(tmp_path, text, match):
    """(e) Missing time column, units not stated or unknown, unknown or duplicate column, non-monotonic time,
    non-numeric or non-finite data, too few rows: ValueError naming the problem."""
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(ValueError, match=match):
        rj.read_ground_motion_csv(p)


def test_bad_motion_inputs():
    """(e) Wrong shapes, non-finite values, mismatched histories, non-constant motion for a manoeuvre,
    non-axisymmetric nodal inertia."""
    with pytest.raises(ValueError, match="shape"):
        bm.BaseMotion(accel=[1.0, 2.0])
    with pytest.raises(ValueError, match="finite"):
        bm.BaseMotion(accel=[1.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="shape"):
        bm.BaseMotion(t=[0.0, 1.0, 2.0], accel=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="increasing"):
        bm.BaseMotion(t=[0.0, 1.0, 1.0], accel=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="required"):
        bm.BaseMotion(accel=None)
    with pytest.raises(ValueError, match="3-vector"):
        bm.base_motion_matrices(R6, [0.0, 1.0])
    with pytest.raises(ValueError, match="finite"):
        bm.base_motion_load(R6, [0.0, np.inf, 0.0])
    with pytest.raises(ValueError, match="constant manoeuvre"):
        bm.manoeuvre_static(R6, bm.BaseMotion(t=[0.0, 1.0], accel=np.zeros((2, 3))))
    with pytest.raises(ValueError, match="BaseMotion"):
        bm.manoeuvre_static(R6, np.zeros(3))
    with pytest.raises(ValueError, match="exactly one"):
        rj.kanai_tajimi(1.0, 0.01)
    bad = rj.NodalElement(1, M=np.array([[1.0, 0.2, 0, 0], [0.2, 1.0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]))
    rotor = rj.Rotor([rj.ShaftElement(L=0.2, outer_diameter=0.05, material=STEEL)] * 2, nodal=[bad],
                     bearings=[rj.Bearing(0, kxx=1e6), rj.Bearing(2, kxx=1e6)])
    with pytest.raises(ValueError, match="axisymmetric"):
        bm.base_motion_matrices(rotor, np.zeros(3))


def test_kanai_tajimi_statistics_and_seed():
    """Stationary record (no envelope effect: t1 tiny, t2 = duration) with intensity S0: the sample variance
    equals the variance of the two-sided Kanai-Tajimi density integrated up to Nyquist (numerical quadrature)
    within 5 %; same seed, same record; pga scaling gives max |a| = pga."""
    import scipy.integrate
    S0, wg, zg, T, dt = 1e-3, 15.6, 0.6, 200.0, 0.02
    mo = rj.kanai_tajimi(T, dt, S0=S0, envelope=(1e-9, T, 1.0), seed=7)
    a = np.asarray(mo.accel[:, 0])
    S = lambda w: S0 * (wg**4 + 4 * zg**2 * wg**2 * w**2) / ((wg**2 - w**2) ** 2 + 4 * zg**2 * wg**2 * w**2)  # noqa
    var = 2 * scipy.integrate.quad(S, 0.0, math.pi / dt, limit=200)[0]
    assert np.var(a) == pytest.approx(var, rel=0.05)
    assert np.all(np.asarray(mo.accel[:, 1:]) == 0.0)
    m1 = rj.kanai_tajimi(5.0, 0.01, pga=2.5, axes=(1.0, 0.0, 0.5), seed=1)
    m2 = rj.kanai_tajimi(5.0, 0.01, pga=2.5, axes=(1.0, 0.0, 0.5), seed=1)
    assert np.array_equal(np.asarray(m1.accel), np.asarray(m2.accel))
    assert np.max(np.abs(np.asarray(m1.accel[:, 0]))) == pytest.approx(2.5)
    assert np.max(np.abs(np.asarray(m1.accel[:, 2]))) == pytest.approx(1.25)
