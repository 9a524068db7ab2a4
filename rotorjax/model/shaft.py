"""Timoshenko shaft element (Nelson 1980; thesis 000 eq. 3.28-3.55, Appendix A).

Each node has four DOFs ``(x, y, alpha, beta)``: translations and rotations about
the x and y axes.  In the x-z plane ``beta = +dx/dz`` and in the y-z plane
``alpha = -dy/dz`` (Euler-Bernoulli limit), the convention of Nelson (1980),
Friswell et al. (2010) and thesis 002 eq. 12-14.

The element matrices are built from Nelson's Timoshenko shape functions
(thesis 000 eq. 3.6-3.7; Nelson, J. Mech. Des. 102, 1980) by exact Gauss-Legendre
quadrature of the energy integrals of thesis 000 eq. 3.33 (kinetic energy),
3.38-3.42 (bending, shear and internal damping) and 3.49-3.53 (axial load and
torque).  Integrating the shape functions, rather than typing the closed-form
tables of Appendix A, keeps every matrix consistent with one definition; the
tests check the result against the closed-form Timoshenko stiffness and
against analytic beam frequencies.
"""
from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

from .._pytree import pytree_dataclass
from .._validate import positive, nonnegative, finite
from .material import Material

__all__ = ["ShaftElement", "shaft_element_matrices", "shear_coefficient"]

# 5-point Gauss-Legendre on [0, 1]: exact for polynomials up to degree 9; the
# products of the cubic shape functions are of degree 6 at most.
_GX, _GW = np.polynomial.legendre.leggauss(5)
_XI = 0.5 * (_GX + 1.0)
_W = 0.5 * _GW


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


def _shape(xi, L, phi):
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


def _expand(vec4, plane):
    """Place a plane's 4 shape-function values into the 8 element DOFs.

    plane 'x': (x0, beta0, x1, beta1) -> DOFs (0, 3, 4, 7), signs (+, +, +, +)
    plane 'y': (y0, -alpha0, y1, -alpha1) -> DOFs (1, 2, 5, 6), signs (+, -, +, -)
    """
    z = jnp.zeros_like(vec4[0])
    a, b, c, d = vec4
    if plane == "x":
        return jnp.stack([a, z, z, b, c, z, z, d])
    return jnp.stack([z, a, -b, z, z, c, -d, z])


def shaft_element_matrices(L, do, di, E, G, rho, added_mass=0.0, axial_force=0.0, torque=0.0,
                           shear=1.0, rotary_inertia=1.0, gyroscopic=1.0, inertia=1.0):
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
        Axial force P [N], tension positive (geometric stiffness, thesis 000 eq. 3.49-3.51).
    torque : float
        Axial torque T [N m] (thesis 000 eq. 3.52-3.53, Zorzi & Nelson 1980).
    shear, rotary_inertia, gyroscopic : float
        Multipliers (1 on, 0 off): ``shear=0`` gives Rayleigh/Euler-Bernoulli
        bending, ``rotary_inertia=0`` drops the rotary inertia matrix,
        ``gyroscopic=0`` the gyroscopic matrix, ``inertia=0`` all of the
        element's inertia (a massless elastic element, as in the lumped models of
        thesis 002 sections 2.3-2.4).

    Returns
    -------
    dict of (8, 8) arrays
        ``M`` mass; ``G`` gyroscopic (multiplied by the shaft's spin speed in the
        equations of motion ``M q'' + (C + Omega G) q' + K q = f``; skew);
        ``K`` stiffness (bending + shear + axial + torque); ``Kbs`` bending +
        shear stiffness alone; ``Kskew`` the skew bending + shear matrix such
        that internal damping adds ``eta_v Kbs`` to C and
        ``(eta_v Omega + eta_h') Kskew`` to K (thesis 000 eq. 3.48, 3.55).
    """
    nu = E / (2.0 * G) - 1.0
    A = math.pi / 4.0 * (do**2 - di**2)
    I = math.pi / 64.0 * (do**4 - di**4)
    kappa = shear_coefficient(nu, di / do)
    phi = shear * 12.0 * E * I / (kappa * G * A * L**2)

    def at(xi):
        Nt, dNt, Nr, dNr = _shape(xi, L, phi)
        X, Y = _expand(Nt, "x"), _expand(Nt, "y")
        dX, dY = _expand(dNt, "x"), _expand(dNt, "y")
        B = _expand(Nr, "x")            # beta(s)
        A_ = -_expand(Nr, "y")          # alpha(s) = -(slope-like rotation of the y plane)
        dB = _expand(dNr, "x")
        dA = -_expand(dNr, "y")
        return X, Y, dX, dY, B, A_, dB, dA

    M = jnp.zeros((8, 8))
    Gy = jnp.zeros((8, 8))
    Kb = jnp.zeros((8, 8))
    Ks = jnp.zeros((8, 8))
    Kskew = jnp.zeros((8, 8))
    Kp = jnp.zeros((8, 8))
    Kt = jnp.zeros((8, 8))
    J = jnp.array([[0.0, -1.0], [1.0, 0.0]])
    for xi, w in zip(_XI, _W):
        X, Y, dX, dY, B, A_, dB, dA = at(xi)
        wL = w * L
        # kinetic energy, thesis 000 eq. 3.31-3.33
        M = M + wL * ((rho * A + added_mass) * (jnp.outer(X, X) + jnp.outer(Y, Y))
                      + rotary_inertia * rho * I * (jnp.outer(A_, A_) + jnp.outer(B, B)))
        # gyroscopic: G = R - R^T with R = Ip int Nr_alpha^T Nr_beta (eq. 3.33, 3.48); Ip = 2 rho I
        Gy = Gy + wL * gyroscopic * 2.0 * rho * I * (jnp.outer(A_, B) - jnp.outer(B, A_))
        # bending: curvature vector (x'', y'') = (beta', -alpha')  (eq. 3.38-3.42)
        Dk = jnp.stack([dB, -dA])
        # shear strain (x' - beta, y' + alpha)
        Ds = jnp.stack([dX - B, dY + A_])
        Kb = Kb + wL * E * I * Dk.T @ Dk
        Ks = Ks + wL * kappa * G * A * Ds.T @ Ds
        # internal damping in the rotating frame: stress rate ~ (k' - Omega J k) (eq. 3.36-3.48)
        Kskew = Kskew - wL * (E * I * Dk.T @ J @ Dk + kappa * G * A * Ds.T @ J @ Ds)
        # axial load P (tension positive): 1/2 P int (x'^2 + y'^2)  (eq. 3.49-3.51)
        Kp = Kp + wL * axial_force * (jnp.outer(dX, dX) + jnp.outer(dY, dY))
        # axial torque: 1/2 T int (x' y'' - y' x'') with x'' ~ beta', y'' ~ -alpha'  (eq. 3.52-3.53)
        c = jnp.outer(dX, -dA) - jnp.outer(dY, dB)
        Kt = Kt + wL * torque * 0.5 * (c + c.T)
    Kbs = Kb + Ks
    M, Gy = inertia * M, inertia * Gy
    return {"M": M, "G": Gy, "K": Kbs + Kp + Kt, "Kbs": Kbs, "Kskew": Kskew}


@pytree_dataclass(static=("n", "shaft", "shear", "rotary_inertia", "gyroscopic", "inertia"))
class ShaftElement:
    """A 2-node Timoshenko shaft element of uniform (possibly hollow) section.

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
    """

    L: object
    outer_diameter: object
    inner_diameter: object = 0.0
    material: Material = None
    n: int = None
    shaft: int = 0
    shear: bool = True
    rotary_inertia: bool = True
    gyroscopic: bool = True
    inertia: bool = True
    added_mass: object = 0.0
    axial_force: object = 0.0
    torque: object = 0.0
    eta_v: object = 0.0
    eta_h: object = 0.0

    def __post_init__(self):
        positive("ShaftElement.L", self.L)
        positive("ShaftElement.outer_diameter", self.outer_diameter)
        nonnegative("ShaftElement.inner_diameter", self.inner_diameter)
        if float(self.inner_diameter) >= float(self.outer_diameter):
            raise ValueError(
                f"ShaftElement.inner_diameter: must be below outer_diameter "
                f"({self.outer_diameter!r}), got {self.inner_diameter!r}")
        if not isinstance(self.material, Material):
            raise ValueError(f"ShaftElement.material: expected a Material, got {self.material!r}")
        nonnegative("ShaftElement.added_mass", self.added_mass)
        finite("ShaftElement.axial_force", self.axial_force)
        finite("ShaftElement.torque", self.torque)
        nonnegative("ShaftElement.eta_v", self.eta_v)
        nonnegative("ShaftElement.eta_h", self.eta_h)
        if self.n is not None and (int(self.n) != self.n or self.n < 0):
            raise ValueError(f"ShaftElement.n: must be a non-negative integer, got {self.n!r}")
        if int(self.shaft) != self.shaft or self.shaft < 0:
            raise ValueError(f"ShaftElement.shaft: must be a non-negative integer, got {self.shaft!r}")

    def matrices(self):
        """Element matrices of :func:`shaft_element_matrices` for this element."""
        m = self.material
        return shaft_element_matrices(
            self.L, self.outer_diameter, self.inner_diameter, m.E, m.G, m.rho, self.added_mass,
            self.axial_force, self.torque, float(self.shear), float(self.rotary_inertia),
            float(self.gyroscopic), float(self.inertia))

    @property
    def mass(self):
        """Structural plus added mass [kg]."""
        A = math.pi / 4.0 * (self.outer_diameter**2 - self.inner_diameter**2)
        return float(self.inertia) * (self.material.rho * A + self.added_mass) * self.L
