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

from .._pytree import Leaf, PyTree, pytree_dataclass, static_field
from .._validate import show, check, finite, integer, nonnegative, positive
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


# Placement of one plane's 4 shape functions into the 8 element DOFs (x0, y0, a0, b0, x1, y1, a1, b1):
# plane x-z uses (x0, beta0, x1, beta1) with signs (+, +, +, +); plane y-z uses (y0, -alpha0, y1, -alpha1).
_SX = np.zeros((4, 8))
_SX[[0, 1, 2, 3], [0, 3, 4, 7]] = 1.0
_SY = np.zeros((4, 8))
_SY[[0, 1, 2, 3], [1, 2, 5, 6]] = [1.0, -1.0, 1.0, -1.0]
_J = np.array([[0.0, -1.0], [1.0, 0.0]])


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

    # shape functions at all Gauss points at once: each (4, n_gauss) -> interpolation rows (n_gauss, 8)
    Nt, dNt, Nr, dNr = _shape(jnp.asarray(_XI), L, phi)
    X, Y = Nt.T @ _SX, Nt.T @ _SY                  # x(s), y(s)
    dX, dY = dNt.T @ _SX, dNt.T @ _SY
    B, dB = Nr.T @ _SX, dNr.T @ _SX               # beta(s) and its derivative
    A_, dA = -(Nr.T @ _SY), -(dNr.T @ _SY)        # alpha(s) = minus the y-plane rotation
    w = jnp.asarray(_W) * L                        # quadrature weights on [0, L]

    def integ(c, P, Q):
        """sum_g w_g c P_g^T Q_g for rows P, Q (n_gauss, 8)."""
        return c * jnp.einsum("g,gi,gj->ij", w, P, Q)

    # kinetic energy, thesis 000 eq. 3.31-3.33
    M = (integ(rho * A + added_mass, X, X) + integ(rho * A + added_mass, Y, Y)
         + integ(rotary_inertia * rho * I, A_, A_) + integ(rotary_inertia * rho * I, B, B))
    # gyroscopic: G = R - R^T with R = Ip int Nr_alpha^T Nr_beta (eq. 3.33, 3.48); Ip = 2 rho I per length
    R = integ(gyroscopic * 2.0 * rho * I, A_, B)
    Gy = R - R.T
    # bending: curvature vector (x'', y'') = (beta', -alpha');  shear strain (x' - beta, y' + alpha)  (eq. 3.38-3.42)
    Kb = integ(E * I, dB, dB) + integ(E * I, dA, dA)
    Sx, Sy = dX - B, dY + A_
    Ks = integ(kappa * G * A, Sx, Sx) + integ(kappa * G * A, Sy, Sy)
    # internal damping in the rotating frame: stress rate ~ (k' - Omega J k), J = [[0, -1], [1, 0]]
    # (eq. 3.36-3.48): -int D^T J D = int (D1^T D2 - D2^T D1) for D = (D1, D2)
    Kskew = (integ(E * I, dB, -dA) - integ(E * I, -dA, dB)
             + integ(kappa * G * A, Sx, Sy) - integ(kappa * G * A, Sy, Sx))
    # axial load P (tension positive): 1/2 P int (x'^2 + y'^2)  (eq. 3.49-3.51)
    Kp = integ(axial_force, dX, dX) + integ(axial_force, dY, dY)
    # axial torque: 1/2 T int (x' y'' - y' x'') with x'' ~ beta', y'' ~ -alpha'  (eq. 3.52-3.53)
    c = integ(torque, dX, -dA) - integ(torque, dY, dB)
    Kt = 0.5 * (c + c.T)
    Kbs = Kb + Ks
    M, Gy = inertia * M, inertia * Gy
    return {"M": M, "G": Gy, "K": Kbs + Kp + Kt, "Kbs": Kbs, "Kskew": Kskew}


@pytree_dataclass
class ShaftElement(PyTree):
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
        set_("n", integer("ShaftElement.n", self.n, optional=True))
        set_("shaft", integer("ShaftElement.shaft", self.shaft))
        for f in ("shear", "rotary_inertia", "gyroscopic", "inertia"):
            v = getattr(self, f)
            if not isinstance(v, (bool, np.bool_)) and v not in (0, 1):
                raise ValueError(f"ShaftElement.{f}: must be True or False (a static flag), got {v!r}")
            set_(f, bool(v))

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
