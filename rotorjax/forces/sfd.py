"""Squeeze-film damper: short-bearing pi-film forces (Zheng et al. 2021 eq. 14), with or without a centring spring.

The damper journal (the outer race of a rolling bearing, kept from spinning
by pins) only squeezes the film, so Reynolds' short-bearing equation of
:mod:`rotorjax.forces.journal` applies with zero mean surface speed:

    F = mu R L^3 int_{G < 0} G(theta) (cos, sin)(theta) / h^3 d theta,
    G = -x' cos(theta) - y' sin(theta),  h = c - x cos(theta) - y sin(theta).

Zheng et al. 2021 eq. (14a-e) writes the same forces in terms of ``epsilon``,
``epsilon'``, ``psi'`` and the pi-film Sommerfeld integrals ``I1..I3`` (the
extracted text is garbled: the prefactor ``mu R L^3 / (c^2 sqrt(x^2+y^2))``
and the structure ``x (eps' I2 + eps psi' I1) + y (...)`` are readable); the
closed form of :func:`rotorjax.forces.journal.short_film_force` used here is
that expression without the ``1/e`` factor, so it is smooth at the centre. Closed forms for a circular centred orbit of radius
``e = eps c`` whirling at ``w`` (pi-film, San Andres, *Squeeze Film Dampers*,
notes; Vance, *Rotordynamics of Turbomachinery*, 1988, section 4.6):

    F_r = -C_rt e w,  C_rt = 2 mu R L^3 eps / (c^3 (1 - eps^2)^2)
    F_t = -C_tt e w,  C_tt = pi mu R L^3 / (2 c^3 (1 - eps^2)^(3/2))

(``F_r`` along the displacement, ``F_t`` along the whirl direction). The
optional centring spring (squirrel cage) adds ``-k d``, and ``cage_damping``
a linear ``-c v`` in parallel.
"""
from __future__ import annotations

import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .._validate import nonnegative, positive
from .journal import short_film_force
from .linear import ForceElement, check_node_fields

__all__ = ["SqueezeFilmDamper"]


@pytree_dataclass(static=("node", "node2", "name"))
class SqueezeFilmDamper(ForceElement):
    """Short-bearing pi-film squeeze-film damper (module docstring), optional centring spring.

    Parameters
    ----------
    node : int
        Node of the damper journal (bearing housing or, for a rigid rolling
        bearing, the shaft node).
    radius, length, clearance, viscosity : float
        ``R`` [m], ``L`` [m], radial clearance ``c`` [m], dynamic viscosity ``mu`` [Pa s].
    centring_stiffness : float
        Radial stiffness of the centring spring [N/m]; 0 (default) for an
        uncentred damper, which has no static stiffness at all.
    cage_damping : float
        Linear damping in parallel [N s/m] (default 0).
    node2 : int, optional
        Node of the housing when it is not ground.
    name : str, optional
    """

    node: int
    radius: object
    length: object
    clearance: object
    viscosity: object
    centring_stiffness: object = 0.0
    cage_damping: object = 0.0
    node2: int = None
    name: str = ""

    def __post_init__(self):
        check_node_fields("SqueezeFilmDamper", self.node, self.node2)
        for f in ("radius", "length", "clearance", "viscosity"):
            object.__setattr__(self, f, positive(f"SqueezeFilmDamper.{f}", getattr(self, f)))
        for f in ("centring_stiffness", "cage_damping"):
            object.__setattr__(self, f, nonnegative(f"SqueezeFilmDamper.{f}", getattr(self, f)))

    def force(self, d, v, speed, t, angle=None):
        """Film + centring-spring force on the damper journal [N]."""
        d = jnp.asarray(d)
        v = jnp.asarray(v)
        f = short_film_force(d, v, 0.0, self.radius, self.length, self.clearance, self.viscosity)
        return f - self.centring_stiffness * d - self.cage_damping * v

    def clearance_ratio(self, d):
        """Eccentricity ratio ``|d| / c``."""
        return jnp.sqrt(d[0] ** 2 + d[1] ** 2 + 1e-300) / self.clearance

    def length_scale(self):
        """The radial clearance [m]."""
        return self.clearance
