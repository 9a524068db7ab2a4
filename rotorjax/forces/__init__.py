"""Library of bearing-force elements for the transient engine and the static solver.

Every element follows one plug-in protocol (details in
:mod:`rotorjax.forces.linear`): a small pytree with traced parameters and
static node indices, and a method

    force(d, v, speed, t, angle=None) -> f

returning the force (2,) on its node from the displacement and velocity
2-vectors of that node (relative to ``node2`` for inter-shaft elements), the
reference speed, the time and the reference rotation angle.
:func:`rotorjax.transient`, :func:`rotorjax.static_equilibrium` and
:func:`rotorjax.linearize_element` all call that one function.

Elements
--------
ShortJournalBearing
    Short (Ocvirk) plain journal bearing, pi-film cavitation.
SqueezeFilmDamper
    Short-bearing pi-film squeeze-film damper with optional centring spring (paper 004 eq. 14).
BallBearing, intershaft_ball_bearing
    Ball bearing with clearance, Hertz contact and cage rotation; inter-shaft form (paper 004 eq. 13, 15).
TiltingPadBearing
    n-pad tilting-pad bearing with position-dependent coefficients (thesis 002 eq. 28-39).
LinearBearingForce, from_bearing, from_rotor_bearing
    Linear 8-coefficient bearings, and wrappers of :class:`rotorjax.Bearing`.
"""
from .linear import (ForceElement, LinearBearingForce, TabulatedBearingForce, from_bearing,  # noqa: F401
                     from_rotor_bearing)
from .journal import ShortJournalBearing, short_film_force, short_film_force_quadrature  # noqa: F401
from .sfd import SqueezeFilmDamper  # noqa: F401
from .ball import BallBearing, intershaft_ball_bearing  # noqa: F401
from .tilting_pad import TiltingPadBearing  # noqa: F401

__all__ = ["ForceElement", "LinearBearingForce", "TabulatedBearingForce", "from_bearing", "from_rotor_bearing",
           "ShortJournalBearing", "short_film_force", "short_film_force_quadrature", "SqueezeFilmDamper", "BallBearing", "intershaft_ball_bearing",
           "TiltingPadBearing"]
