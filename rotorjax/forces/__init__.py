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
    Short-bearing pi-film squeeze-film damper with optional centring spring (Zheng et al. 2021 eq. 14).
BallBearing, intershaft_ball_bearing
    Ball bearing with clearance, Hertz contact and cage rotation; inter-shaft form (Zheng et al. 2021 eq. 13, 15).
FiniteJournalBearing, bearing_equilibrium, bearing_coefficients
    Finite-length fluid-film bearing: Reynolds equation by finite volumes, Swift-Stieber or JFO cavitation
    (:mod:`rotorjax.forces.reynolds`), bores as data (:mod:`rotorjax.forces.film_geometry`).
TiltingPadBearing
    n-pad tilting-pad bearing with position-dependent coefficients (hydropower thesis 2022 eq. 28-39).
LinearBearingForce, TabulatedBearingForce, from_bearing, from_rotor_bearing
    Linear 8-coefficient bearings (constant or tabulated over speed), and wrappers of :class:`rotorjax.Bearing`.
FilmSurrogateBearing, film_surrogate
    A finite-length bearing's force tabulated once and interpolated (:mod:`rotorjax.forces.film_surrogate`).
"""
# the protocol and the linear elements
from .linear import ForceElement, LinearBearingForce, TabulatedBearingForce, from_bearing, from_rotor_bearing
# short-bearing and rolling-element models
from .journal import ShortJournalBearing, short_film_force, short_film_force_quadrature
from .sfd import SqueezeFilmDamper
from .ball import BallBearing, intershaft_ball_bearing
from .tilting_pad import TiltingPadBearing
# finite-length fluid-film bearings (Reynolds equation) and their surrogate
from .film_geometry import Pad, axial_groove_pads, film_mesh, lobed_pads, partial_arc_pads, plain_pads
from .reynolds import film_outputs, solve_reynolds
from .finite_journal import FiniteJournalBearing, bearing_coefficients, bearing_equilibrium
from .film_surrogate import FilmSurrogateBearing, film_surrogate

__all__ = [
    # the protocol and the linear elements
    "ForceElement", "LinearBearingForce", "TabulatedBearingForce", "from_bearing", "from_rotor_bearing",
    # short-bearing and rolling-element models
    "ShortJournalBearing", "short_film_force", "short_film_force_quadrature", "SqueezeFilmDamper", "BallBearing",
    "intershaft_ball_bearing", "TiltingPadBearing",
    # finite-length fluid-film bearings and their surrogate
    "Pad", "film_mesh", "plain_pads", "axial_groove_pads", "lobed_pads", "partial_arc_pads", "solve_reynolds",
    "film_outputs", "FiniteJournalBearing", "bearing_equilibrium", "bearing_coefficients", "FilmSurrogateBearing",
    "film_surrogate",
]
