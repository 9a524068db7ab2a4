"""Timoshenko shaft element (Nelson 1980; Hassan 2000 eq. 3.28-3.55, Appendix A).

Each node has four DOFs ``(x, y, alpha, beta)``: translations and rotations about
the x and y axes.  In the x-z plane ``beta = +dx/dz`` and in the y-z plane
``alpha = -dy/dz`` (Euler-Bernoulli limit), the convention of Nelson (1980),
Friswell et al. (2010) and hydropower thesis 2022 eq. 12-14.

The element matrices are built from Nelson's Timoshenko shape functions
(Hassan 2000 eq. 3.6-3.7; Nelson, J. Mech. Des. 102, 1980) by exact Gauss-Legendre
quadrature of the energy integrals of Hassan 2000 eq. 3.33 (kinetic energy),
3.38-3.42 (bending, shear and internal damping) and 3.49-3.53 (axial load and
torque).  Integrating the shape functions, rather than typing the closed-form
tables of Appendix A, keeps every matrix consistent with one definition; the
tests check the result against the closed-form Timoshenko stiffness and
against analytic beam frequencies.  A linearly tapered element is the same quadrature over
the varying section (:func:`element_matrices`, one kernel for both kinds); it reproduces
Genta & Gugliotta's (1988) closed-form conical element (:func:`tapered_element_matrices`)
to rounding.
"""
from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

from .._pytree import Leaf, PyTree, pytree_dataclass, static_field
from .._validate import check, finite, integer, is_traced, nonnegative, positive, show
from .material import Material

__all__ = ["ShaftElement", "element_matrices", "shaft_element_matrices", "shear_coefficient",
           "tapered_element_matrices",
           # internal building blocks, also used by the distributed unbalance load (not re-exported)
           "GAUSS_POINTS", "GAUSS_WEIGHTS", "shape_functions"]

# 5-point Gauss-Legendre on [0, 1]: exact for polynomials up to degree 9; the
# products of the cubic shape functions are of degree 6 at most.
_GX, _GW = np.polynomial.legendre.leggauss(5)
GAUSS_POINTS = 0.5 * (_GX + 1.0)
GAUSS_WEIGHTS = 0.5 * _GW


def shear_coefficient(nu, ratio):
    """Cowper's (1966) shear coefficient of a hollow circular section.

    Parameters
    ----------
    nu : float
        Poisson's ratio.
    ratio : float
        Inner to outer diameter ratio ``m = d_i / d_o`` (0 for a solid section).

    Returns
    -------
    kappa : float
        ``6 (1+nu)(1+m^2)^2 / ((7+6 nu)(1+m^2)^2 + (20+12 nu) m^2)``; for a solid
        section this is ``6 (1+nu) / (7+6 nu)``.
    """
    m2 = ratio ** 2
    a = (1.0 + m2) ** 2
    return 6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2)


def shear_coefficient_hutchinson(nu, ratio):
    """Hutchinson's (2001) shear coefficient of a hollow circular section (as ROSS uses it).

    ``6 (1+nu)(1+m^2)^2 / ((1+m^2)^2 (7 + 12 nu + 4 nu^2) + 4 m^2 (5 + 6 nu + 2 nu^2))``.
    """
    m2 = ratio ** 2
    a = (1.0 + m2) ** 2
    return 6.0 * (1.0 + nu) * a / (a * (7.0 + 12.0 * nu + 4.0 * nu**2) + 4.0 * m2 * (5.0 + 6.0 * nu + 2.0 * nu**2))


def _kappa(nu, ratio, hutchinson):
    """Cowper (``hutchinson=0``) or Hutchinson (``hutchinson=1``) shear coefficient."""
    return (1.0 - hutchinson) * shear_coefficient(nu, ratio) + hutchinson * shear_coefficient_hutchinson(nu, ratio)


def shape_functions(xi, L, phi):
    """Nelson's shape functions at ``xi = s/L`` for one bending plane.

    Returns ``(Nt, dNt, Nr, dNr)``: translation, its s-derivative, rotation and
    its s-derivative, each for the DOFs (w0, theta0, w1, theta1) with
    ``theta = +dw/ds`` in the Euler-Bernoulli limit.
    """
    d = 1.0 + phi
    one = jnp.ones_like(phi)
    Nt = jnp.stack([
        (1 - 3 * xi**2 + 2 * xi**3 + (1 - xi) * phi) / d,
        L * (xi - 2 * xi**2 + xi**3 + (xi - xi**2) * phi / 2) / d,
        (3 * xi**2 - 2 * xi**3 + xi * phi) / d,
        L * (-xi**2 + xi**3 - (xi - xi**2) * phi / 2) / d,
    ])
    dNt = jnp.stack([
        (-6 * xi + 6 * xi**2 - phi) / d / L,
        (1 - 4 * xi + 3 * xi**2 + (1 - 2 * xi) * phi / 2) / d,
        (6 * xi - 6 * xi**2 + phi) / d / L,
        (-2 * xi + 3 * xi**2 - (1 - 2 * xi) * phi / 2) / d,
    ])
    Nr = jnp.stack([
        6 * (-xi + xi**2) / (L * d),
        (1 - 4 * xi + 3 * xi**2 + (1 - xi) * phi) / d,
        6 * (xi - xi**2) / (L * d),
        (-2 * xi + 3 * xi**2 + xi * phi) / d,
    ])
    dNr = jnp.stack([
        6 * (-1 + 2 * xi) / (L**2 * d),
        (-4 + 6 * xi - phi) / d / L,
        6 * (1 - 2 * xi) / (L**2 * d),
        (-2 + 6 * xi + phi) / d / L,
    ]) * one
    return Nt, dNt, Nr, dNr


# Placement of one plane's 4 shape functions into the 8 element DOFs (x0, y0, a0, b0, x1, y1, a1, b1):
# plane x-z uses (x0, beta0, x1, beta1) with signs (+, +, +, +); plane y-z uses (y0, -alpha0, y1, -alpha1).
_SX = np.zeros((4, 8))
_SX[[0, 1, 2, 3], [0, 3, 4, 7]] = 1.0
_SY = np.zeros((4, 8))
_SY[[0, 1, 2, 3], [1, 2, 5, 6]] = [1.0, -1.0, 1.0, -1.0]


def shaft_element_matrices(L, do, di, E, G, rho, added_mass=0.0, axial_force=0.0, torque=0.0,
                           shear=1.0, rotary_inertia=1.0, gyroscopic=1.0, inertia=1.0, hutchinson=0.0):
    """Matrices of one Timoshenko shaft element (pure function, traceable).

    Parameters
    ----------
    L, do, di : float
        Length, outer and inner diameter [m].
    E, G, rho : float
        Young's modulus, shear modulus [Pa], density [kg/m^3].
    added_mass : float
        Extra translational mass per unit length [kg/m] (no rotary inertia).
    axial_force : float
        Axial force P [N], tension positive (geometric stiffness, Hassan 2000 eq. 3.49-3.51).
    torque : float
        Axial torque T [N m] (Hassan 2000 eq. 3.52-3.53, Zorzi & Nelson 1980).
    shear, rotary_inertia, gyroscopic : float
        Multipliers (1 on, 0 off): ``shear=0`` gives Rayleigh/Euler-Bernoulli
        bending, ``rotary_inertia=0`` drops the rotary inertia matrix,
        ``gyroscopic=0`` the gyroscopic matrix, ``inertia=0`` all of the
        element's inertia (a massless elastic element, as in the lumped models of
        hydropower thesis 2022 sections 2.3-2.4).
    hutchinson : float
        0: Cowper's (1966) shear coefficient; 1: Hutchinson's (2001).

    Returns
    -------
    dict of (8, 8) arrays
        ``M`` mass; ``G`` gyroscopic (multiplied by the shaft's spin speed in the
        equations of motion ``M q'' + (C + Omega G) q' + K q = f``; skew);
        ``K`` stiffness (bending + shear + axial + torque); ``Kbs`` bending +
        shear stiffness alone; ``Kskew`` the skew bending + shear matrix such
        that internal damping adds ``eta_v Kbs`` to C and
        ``(eta_v Omega + eta_h') Kskew`` to K (Hassan 2000 eq. 3.48, 3.55).
    """
    return element_matrices(L, do, di, do, di, E, G, rho, added_mass, axial_force, torque, shear, rotary_inertia,
                            gyroscopic, inertia, hutchinson)


def element_matrices(L, dol, dil, dor, dir_, E, G, rho, added_mass=0.0, axial_force=0.0, torque=0.0,
                     shear=1.0, rotary_inertia=1.0, gyroscopic=1.0, inertia=1.0, hutchinson=0.0):
    """Matrices of one uniform or linearly tapered Timoshenko element, by 5-point Gauss quadrature.

    The section varies linearly in diameter from ``(dol, dil)`` to ``(dor, dir_)``, so ``A(s)`` is quadratic
    and ``I(s)`` quartic in ``s``, and every integrand below (section property times two Nelson shape
    functions, cubic at most) is a polynomial of degree 9 or less: 5-point Gauss-Legendre integrates the
    matrices exactly. With the shear parameter ``phi`` of the mid-length section in the shape functions this
    is Genta & Gugliotta's (1988) conical element (:func:`tapered_element_matrices`, their closed forms; the
    tests check one against the other to rounding), and for ``dol == dor, dil == dir_`` Nelson's (1980)
    uniform element. One kernel for both keeps the assembled program small (it compiles in about half the
    time of a uniform and a tapered kernel side by side). Arguments and returns as in
    :func:`shaft_element_matrices`; internal damping (``Kskew``) integrates the varying section too.
    """
    nu = E / (2.0 * G) - 1.0
    do, di = 0.5 * (dol + dor), 0.5 * (dil + dir_)                 # mid-length section: phi and kappa
    A = math.pi / 4.0 * (do**2 - di**2)
    I = math.pi / 64.0 * (do**4 - di**4)
    kappa = _kappa(nu, di / do, hutchinson)
    phi = shear * 12.0 * E * I / (kappa * G * A * L**2)
    xi = jnp.asarray(GAUSS_POINTS)
    dog, dig = dol + xi * (dor - dol), dil + xi * (dir_ - dil)       # diameters at the Gauss points
    Ag = math.pi / 4.0 * (dog**2 - dig**2)
    Ig = math.pi / 64.0 * (dog**4 - dig**4)

    # shape functions at all Gauss points at once: each (4, n_gauss) -> interpolation rows (n_gauss, 8)
    Nt, dNt, Nr, dNr = shape_functions(xi, L, phi)
    X, Y = Nt.T @ _SX, Nt.T @ _SY                  # x(s), y(s)
    dX, dY = dNt.T @ _SX, dNt.T @ _SY
    B, dB = Nr.T @ _SX, dNr.T @ _SX               # beta(s) and its derivative
    A_, dA = -(Nr.T @ _SY), -(dNr.T @ _SY)        # alpha(s) = minus the y-plane rotation
    w = jnp.asarray(GAUSS_WEIGHTS) * L                        # quadrature weights on [0, L]

    def integ(c, P, Q):
        """sum_g w_g c_g P_g^T Q_g for rows P, Q (n_gauss, 8) and a coefficient (scalar or per point)."""
        return jnp.einsum("g,gi,gj->ij", w * c, P, Q)

    # kinetic energy, Hassan 2000 eq. 3.31-3.33
    mt, mr = rho * Ag + added_mass, rotary_inertia * rho * Ig
    M = integ(mt, X, X) + integ(mt, Y, Y) + integ(mr, A_, A_) + integ(mr, B, B)
    # gyroscopic: G = R - R^T with R = Ip int Nr_alpha^T Nr_beta (eq. 3.33, 3.48); Ip = 2 rho I per length
    R = integ(gyroscopic * 2.0 * rho * Ig, A_, B)
    Gy = R - R.T
    # bending: curvature vector (x'', y'') = (beta', -alpha');  shear strain (x' - beta, y' + alpha)  (eq. 3.38-3.42)
    EI, kGA = E * Ig, kappa * G * Ag
    Kb = integ(EI, dB, dB) + integ(EI, dA, dA)
    Sx, Sy = dX - B, dY + A_
    Ks = integ(kGA, Sx, Sx) + integ(kGA, Sy, Sy)
    # internal damping in the rotating frame: stress rate ~ (k' - Omega J k), J = [[0, -1], [1, 0]]
    # (eq. 3.36-3.48): -int D^T J D = int (D1^T D2 - D2^T D1) for D = (D1, D2)
    Kskew = integ(EI, dB, -dA) - integ(EI, -dA, dB) + integ(kGA, Sx, Sy) - integ(kGA, Sy, Sx)
    # axial load P (tension positive): 1/2 P int (x'^2 + y'^2)  (eq. 3.49-3.51)
    Kp = integ(axial_force, dX, dX) + integ(axial_force, dY, dY)
    # axial torque: 1/2 T int (x' y'' - y' x'') with x'' ~ beta', y'' ~ -alpha'  (eq. 3.52-3.53)
    c = integ(torque, dX, -dA) - integ(torque, dY, dB)
    Kt = 0.5 * (c + c.T)
    Kbs = Kb + Ks
    M, Gy = inertia * M, inertia * Gy
    return {"M": M, "G": Gy, "K": Kbs + Kp + Kt, "Kbs": Kbs, "Kskew": Kskew}


def _plane(c, rows):
    """(8, 8) from one bending plane's 4x4 pattern on (w0, theta0, w1, theta1) (same for both planes)."""
    P = jnp.asarray(rows, dtype=float)
    return c * (_SX.T @ P @ _SX + _SY.T @ P @ _SY)


def tapered_element_matrices(L, dol, dil, dor, dir_, E, G, rho, added_mass=0.0, shear=1.0, rotary_inertia=1.0,
                             gyroscopic=1.0, inertia=1.0, hutchinson=0.0):
    """Matrices of a linearly tapered Timoshenko element (Genta & Gugliotta 1988), traceable.

    The outer and inner radii vary linearly from ``(dol, dil)`` at the left node to
    ``(dor, dir_)`` at the right node, so the area and second moment of area are
    polynomials in ``xi = s / L``:
    ``A(xi) = A_l (1 + a1 xi + b1 xi^2)`` and
    ``I(xi) = I_l (1 + a2 xi + b2 xi^2 + gamma xi^3 + delta xi^4)``
    (Genta & Gugliotta, "A conical element for finite element rotor dynamics",
    J. Sound Vib. 120(1), 1988, eq. 3-4).  The mass, gyroscopic and stiffness
    matrices are their closed-form integrals against the Timoshenko shape functions,
    with the shear parameter ``phi = 12 E I / (kappa G A L^2)`` of the mid-length
    section (eq. 13-21 of that paper, in the form ROSS 3.1 ``ShaftElement`` uses; the
    tests check them against ROSS's matrices to rounding).  For ``dol == dor`` and
    ``dil == dir_`` they are the uniform element's matrices.

    Parameters
    ----------
    L : float
        Length [m].
    dol, dil, dor, dir_ : float
        Outer and inner diameters at the left and right node [m].
    E, G, rho : float
        Material [Pa, Pa, kg/m^3].
    added_mass : float
        Non-structural mass per unit length [kg/m] (translational, uniform).
    shear, rotary_inertia, gyroscopic, inertia, hutchinson : float
        Multipliers as in :func:`shaft_element_matrices`.

    Returns
    -------
    dict of (8, 8) arrays
        ``M``, ``G`` and ``Kbs`` (bending + shear stiffness) on DOFs
        ``(x0, y0, alpha0, beta0, x1, y1, alpha1, beta1)``.
    """
    nu = E / (2.0 * G) - 1.0
    roj, rij, rok, rik = dol / 2, dil / 2, dor / 2, dir_ / 2
    A_l = math.pi * (dol**2 - dil**2) / 4
    I_l = math.pi * (dol**4 - dil**4) / 64
    dro, dri = rok - roj, rik - rij
    # Genta & Gugliotta (1988) eq. 3-4: polynomial coefficients of A(xi)/A_l and I(xi)/I_l
    a1 = 2 * math.pi * (roj * dro - rij * dri) / A_l
    a2 = math.pi * (roj**3 * dro - rij**3 * dri) / I_l
    b1 = math.pi * (dro**2 - dri**2) / A_l
    b2 = 3 * math.pi * (roj**2 * dro**2 - rij**2 * dri**2) / (2 * I_l)
    ga = math.pi * (roj * dro**3 - rij * dri**3) / I_l
    de = math.pi * (dro**4 - dri**4) / (4 * I_l)
    A = A_l * (1 + a1 / 2 + b1 / 4)                                   # mid-length section
    I = I_l * (1 + a2 / 2 + b2 / 4 + ga / 8 + de / 16)
    kappa = _kappa(nu, (dil + dir_) / (dol + dor), hutchinson)
    phi = shear * 12 * E * I / (G * kappa * A * L**2)
    p2, d2 = phi**2, (1 + phi) ** 2

    def tmass(a1, b1):
        """Translational mass pattern (eq. 13), factor rho A_l L / (1260 (1+phi)^2) applied by the caller."""
        m1 = (468 + 882 * phi + 420 * p2) + a1 * (108 + 210 * phi + 105 * p2) + b1 * (38 + 78 * phi + 42 * p2)
        m2 = ((66 + 115.5 * phi + 52.5 * p2) + a1 * (21 + 40.5 * phi + 21 * p2) + b1 * (8.5 + 18 * phi + 10.5 * p2)) * L
        m3 = (162 + 378 * phi + 210 * p2) + a1 * (81 + 189 * phi + 105 * p2) + b1 * (46 + 111 * phi + 63 * p2)
        m4 = ((39 + 94.5 * phi + 52.5 * p2) + a1 * (18 + 40.5 * phi + 21 * p2) + b1 * (9.5 + 21 * phi + 10.5 * p2)) * L
        m5 = ((12 + 21 * phi + 10.5 * p2) + a1 * (4.5 + 9 * phi + 5.25 * p2) + b1 * (2 + 4.5 * phi + 3 * p2)) * L**2
        m6 = ((39 + 94.5 * phi + 52.5 * p2) + a1 * (21 + 54 * phi + 31.5 * p2) + b1 * (12.5 + 34.5 * phi + 21 * p2)) * L
        m7 = ((9 + 21 * phi + 10.5 * p2) + a1 * (4.5 + 10.5 * phi + 5.25 * p2) + b1 * (2.5 + 6 * phi + 3 * p2)) * L**2
        m8 = (468 + 882 * phi + 420 * p2) + a1 * (360 + 672 * phi + 315 * p2) + b1 * (290 + 540 * phi + 252 * p2)
        m9 = ((66 + 115.5 * phi + 52.5 * p2) + a1 * (45 + 75 * phi + 31.5 * p2) + b1 * (32.5 + 52.5 * phi + 21 * p2)) * L
        m10 = ((12 + 21 * phi + 10.5 * p2) + a1 * (7.5 + 12 * phi + 5.25 * p2) + b1 * (5 + 7.5 * phi + 3 * p2)) * L**2
        return jnp.stack([jnp.stack([m1, m2, m3, -m4]), jnp.stack([m2, m5, m6, -m7]),
                          jnp.stack([m3, m6, m8, -m9]), jnp.stack([-m4, -m7, -m9, m10])])

    # rotary inertia and gyroscopic coefficients (eq. 14, 16); the same g1..g6 serve both
    g1 = 252 + 126 * a2 + 72 * b2 + 45 * ga + 30 * de + 0 * phi
    g2 = (21 - 105 * phi + a2 * (21 - 42 * phi) + b2 * (15 - 21 * phi) + ga * (10.5 - 12 * phi)
          + de * (7.5 - 7.5 * phi)) * L
    g3 = (21 - 105 * phi - 63 * a2 * phi - b2 * (6 + 42 * phi) - ga * (7.5 + 30 * phi) - de * (7.5 + 22.5 * phi)) * L
    g4 = (28 + 35 * phi + 70 * p2 + a2 * (7 - 7 * phi + 17.5 * p2) + b2 * (4 - 7 * phi + 7 * p2)
          + ga * (2.75 - 5 * phi + 3.5 * p2) + de * (2 - 3.5 * phi + 2 * p2)) * L**2
    g5 = (7 + 35 * phi - 35 * p2 + a2 * (3.5 + 17.5 * phi - 17.5 * p2) + b2 * (3 + 10.5 * phi - 10.5 * p2)
          + ga * (2.75 + 7 * phi - 7 * p2) + de * (2.5 + 5 * phi - 5 * p2)) * L**2
    g6 = (28 + 35 * phi + 70 * p2 + a2 * (21 + 42 * phi + 52.5 * p2) + b2 * (18 + 42 * phi + 42 * p2)
          + ga * (16.25 + 40 * phi + 35 * p2) + de * (15 + 37.5 * phi + 30 * p2)) * L**2
    Mr = jnp.stack([jnp.stack([g1, g2, -g1, g3]), jnp.stack([g2, g4, -g2, -g5]),
                    jnp.stack([-g1, -g2, g1, -g3]), jnp.stack([g3, -g5, -g3, g6])])
    M = (_plane(rho * A_l * L / (1260 * d2), tmass(a1, b1))
         + _plane(added_mass * L / (1260 * d2), tmass(0.0 * a1, 0.0 * b1))
         + _plane(rotary_inertia * rho * I_l / (210 * L * d2), Mr))
    z = 0.0 * g1
    Gy = jnp.stack([
        jnp.stack([z, g1, -g2, z, z, -g1, -g3, z]),
        jnp.stack([-g1, z, z, -g2, g1, z, z, -g3]),
        jnp.stack([g2, z, z, g4, -g2, z, z, -g5]),
        jnp.stack([z, g2, -g4, z, z, -g2, g5, z]),
        jnp.stack([z, -g1, g2, z, z, g1, g3, z]),
        jnp.stack([g1, z, z, g2, -g1, z, z, g3]),
        jnp.stack([g3, z, z, -g5, -g3, z, z, g6]),
        jnp.stack([z, g3, g5, z, z, -g3, -g6, z]),
    ]) * (gyroscopic * 2 * rho * I_l / (210 * L * d2))
    # bending (eq. 18) and shear (eq. 19) stiffness
    k1 = 1260 + 630 * a2 + 504 * b2 + 441 * ga + 396 * de + 0 * phi
    sh = phi * (105 * a2 + 105 * b2 + 94.5 * ga + 84 * de)
    k2 = (630 + 210 * a2 + 147 * b2 + 126 * ga + 114 * de - sh) * L
    k3 = (630 + 420 * a2 + 357 * b2 + 315 * ga + 282 * de + sh) * L
    k4 = (420 + 210 * phi + 105 * p2 + a2 * (105 + 52.5 * p2) + b2 * (56 - 35 * phi + 35 * p2)
          + ga * (42 - 42 * phi + 26.25 * p2) + de * (36 - 42 * phi + 21 * p2)) * L**2
    k5 = (210 - 210 * phi - 105 * p2 + a2 * (105 - 105 * phi - 52.5 * p2) + b2 * (91 - 70 * phi - 35 * p2)
          + ga * (84 - 52.5 * phi - 26.25 * p2) + de * (78 - 42 * phi - 21 * p2)) * L**2
    k6 = (420 + 210 * phi + 105 * p2 + a2 * (315 + 210 * phi + 52.5 * p2) + b2 * (266 + 175 * phi + 35 * p2)
          + ga * (231 + 147 * phi + 26.25 * p2) + de * (204 + 126 * phi + 21 * p2)) * L**2
    k7 = 12 + 6 * a1 + 4 * b1 + 0 * phi
    k8 = (6 + 3 * a1 + 2 * b1 + 0 * phi) * L
    k9 = (3 + 1.5 * a1 + b1 + 0 * phi) * L**2
    K1 = jnp.stack([jnp.stack([k1, k2, -k1, k3]), jnp.stack([k2, k4, -k2, k5]),
                    jnp.stack([-k1, -k2, k1, -k3]), jnp.stack([k3, k5, -k3, k6])])
    K2 = jnp.stack([jnp.stack([k7, k8, -k7, k8]), jnp.stack([k8, k9, -k8, k9]),
                    jnp.stack([-k7, -k8, k7, -k8]), jnp.stack([k8, k9, -k8, k9])])
    c = E / (L**3 * d2)
    Kbs = _plane(c * I_l / 105, K1) + _plane(c * I * phi * A_l / A, K2)
    return {"M": inertia * M, "G": inertia * Gy, "Kbs": Kbs}


@pytree_dataclass
class ShaftElement(PyTree):
    """A 2-node Timoshenko shaft element of uniform or linearly tapered (possibly hollow) section.

    Parameters
    ----------
    L : float
        Length [m].
    outer_diameter : float
        Outer diameter [m].
    inner_diameter : float, default 0
        Inner diameter [m]; must be below the outer diameter.
    material : Material
    n : int, optional
        Left node number. Omitted: the element follows the previous element of
        the same shaft (the first element of a shaft starts at the next free node).
    shaft : int, default 0
        Shaft index (several shafts in one model, each with its speed ratio).
    shear, rotary_inertia, gyroscopic : bool, default True
        Switch shear deformation, rotary inertia and gyroscopic moments
        (``shear=False, rotary_inertia=False`` is Euler-Bernoulli).
    inertia : bool, default True
        False makes the element massless (stiffness only): for lumped-parameter
        comparisons; the massless DOFs must then be condensed (``guyan``).
    added_mass : float, default 0
        Non-structural mass per unit length [kg/m].
    axial_force : float, default 0
        Axial force [N], tension positive.
    torque : float, default 0
        Axial torque [N m].
    eta_v : float, default 0
        Internal (rotating) viscous damping time constant [s]: stress = E (strain + eta_v strain rate).
    eta_h : float, default 0
        Internal hysteretic loss factor [-].
    outer_diameter_right, inner_diameter_right : float, optional
        Diameters at the right node [m] of a linearly tapered element (Genta &
        Gugliotta 1988, :func:`tapered_element_matrices`); omitted: equal to the
        left ones (uniform). ``outer_diameter``/``inner_diameter`` are then the
        left-node diameters.
    rayleigh_alpha, rayleigh_beta : float, default 0
        Element proportional damping ``C_e = alpha M_e + beta K_e`` [1/s, s].
    shear_method : {'cowper', 'hutchinson'}, default 'cowper'
        Shear coefficient of Cowper (1966) or Hutchinson (2001).
    """

    L: Leaf
    outer_diameter: Leaf
    inner_diameter: Leaf = 0.0
    material: Material = None  # type: ignore[assignment]  (required; checked in __post_init__)
    n: int = static_field(default=None)
    shaft: int = static_field(default=0)
    shear: bool = static_field(default=True)
    rotary_inertia: bool = static_field(default=True)
    gyroscopic: bool = static_field(default=True)
    inertia: bool = static_field(default=True)
    added_mass: Leaf = 0.0
    axial_force: Leaf = 0.0
    torque: Leaf = 0.0
    eta_v: Leaf = 0.0
    eta_h: Leaf = 0.0
    outer_diameter_right: Leaf = None  # type: ignore[assignment]  (None: uniform)
    inner_diameter_right: Leaf = None  # type: ignore[assignment]
    rayleigh_alpha: Leaf = 0.0
    rayleigh_beta: Leaf = 0.0
    shear_method: str = static_field(default="cowper")

    def __post_init__(self):
        set_ = lambda f, v: object.__setattr__(self, f, v)  # noqa: E731
        set_("L", positive("ShaftElement.L", self.L))
        set_("outer_diameter", positive("ShaftElement.outer_diameter", self.outer_diameter))
        set_("inner_diameter", nonnegative("ShaftElement.inner_diameter", self.inner_diameter))
        check("ShaftElement.inner_diameter", (self.inner_diameter, self.outer_diameter),
              lambda xp, di, do: di < do, f"must be below outer_diameter ({show(self.outer_diameter)})")
        if not isinstance(self.material, Material):
            raise ValueError(f"ShaftElement.material: expected a Material, got {self.material!r}")
        set_("added_mass", nonnegative("ShaftElement.added_mass", self.added_mass))
        set_("axial_force", finite("ShaftElement.axial_force", self.axial_force))
        set_("torque", finite("ShaftElement.torque", self.torque))
        set_("eta_v", nonnegative("ShaftElement.eta_v", self.eta_v))
        set_("eta_h", nonnegative("ShaftElement.eta_h", self.eta_h))
        for f, left in (("outer_diameter_right", "outer_diameter"), ("inner_diameter_right", "inner_diameter")):
            if getattr(self, f) is None:
                set_(f, getattr(self, left))
        set_("outer_diameter_right", positive("ShaftElement.outer_diameter_right", self.outer_diameter_right))
        set_("inner_diameter_right", nonnegative("ShaftElement.inner_diameter_right", self.inner_diameter_right))
        check("ShaftElement.inner_diameter_right", (self.inner_diameter_right, self.outer_diameter_right),
              lambda xp, di, do: di < do,
              f"must be below outer_diameter_right ({show(self.outer_diameter_right)})")
        check("ShaftElement.eta_v", (self.eta_v, self.eta_h, self.outer_diameter, self.outer_diameter_right,
                                     self.inner_diameter, self.inner_diameter_right),
              lambda xp, ev, eh, dol, dor, dil, dir_: ((ev == 0) & (eh == 0)) | ((dol == dor) & (dil == dir_)),
              "internal damping (eta_v, eta_h) is not implemented for tapered elements (outer/inner_diameter_right "
              "differ from the left diameters)")
        set_("rayleigh_alpha", nonnegative("ShaftElement.rayleigh_alpha", self.rayleigh_alpha))
        set_("rayleigh_beta", nonnegative("ShaftElement.rayleigh_beta", self.rayleigh_beta))
        if self.shear_method not in ("cowper", "hutchinson"):
            raise ValueError(f"ShaftElement.shear_method: must be 'cowper' or 'hutchinson', "
                             f"got {self.shear_method!r}")
        set_("n", integer("ShaftElement.n", self.n, optional=True))
        set_("shaft", integer("ShaftElement.shaft", self.shaft))
        for f in ("shear", "rotary_inertia", "gyroscopic", "inertia"):
            v = getattr(self, f)
            if not isinstance(v, (bool, np.bool_)) and v not in (0, 1):
                raise ValueError(f"ShaftElement.{f}: must be True or False (a static flag), got {v!r}")
            set_(f, bool(v))

    @property
    def tapered(self):
        """True if the right-node diameters differ from the left ones (None when the diameters are traced)."""
        d = (self.outer_diameter_right, self.outer_diameter, self.inner_diameter_right, self.inner_diameter)
        if is_traced(d):
            return None
        return bool(float(d[0]) != float(d[1]) or float(d[2]) != float(d[3]))

    def matrices(self):
        """Element matrices of this element (:func:`element_matrices`: uniform or tapered)."""
        m = self.material
        h = float(self.shear_method == "hutchinson")
        flags = (float(self.shear), float(self.rotary_inertia), float(self.gyroscopic), float(self.inertia))
        return element_matrices(self.L, self.outer_diameter, self.inner_diameter, self.outer_diameter_right,
                                self.inner_diameter_right, m.E, m.G, m.rho, self.added_mass, self.axial_force,
                                self.torque, *flags, hutchinson=h)

    @property
    def mass(self):
        """Structural plus added mass [kg] (a tapered element: the frustum's volume)."""
        A = section_area_mean(self.outer_diameter, self.inner_diameter, self.outer_diameter_right,
                              self.inner_diameter_right)
        return float(self.inertia) * (self.material.rho * A + self.added_mass) * self.L


def section_area_mean(dol, dil, dor, dir_):
    """Mean cross-section area of a linearly tapered element, volume / length [m^2]."""
    return math.pi / 12.0 * (dol**2 + dol * dor + dor**2 - dil**2 - dil * dir_ - dir_**2)
