"""Linearisation of force elements by autodiff, and rotors with linearised bearings.

``K_e = -dF/dd``, ``C_e = -dF/dv`` at the equilibrium, the 8 coefficients of a
linear bearing (:func:`linearize_element`). :func:`linearized_rotor` returns the
rotor with the elements replaced by tabulated :class:`rotorjax.Bearing` s
(coefficients from :func:`rotorjax.analysis.time.equilibrium.bearing_tables` on
a speed grid), ready for :func:`rotorjax.campbell`, :func:`rotorjax.modal` and
:func:`rotorjax.stability_threshold`.
"""
from __future__ import annotations

import numpy as np

from ..._config import require_x64
from ..._validate import grid
from ...model.bearing import Bearing
from ...model.edit import add_bearings
from .equilibrium import bearing_tables

__all__ = ["linearize_element", "linearized_bearings", "linearized_rotor", "with_bearings"]


def linearize_element(element, d=(0.0, 0.0), v=(0.0, 0.0), speed=0.0, t=0.0, angle=None):
    """8 coefficients of a force element at a state: ``K = -dF/dd``, ``C = -dF/dv`` (forward-mode autodiff).

    Returns
    -------
    (K, C) : (2, 2) arrays [N/m], [N s/m]
    """
    return element.linearize(d, v, speed, t, angle)


def linearized_bearings(rotor, elements, speeds, gravity=None, loads=None, t=0.0, names=None):
    """Tabulated :class:`rotorjax.Bearing` s linearised from nonlinear elements at their equilibria.

    Parameters
    ----------
    rotor, elements, gravity, loads, t
        As for :func:`static_equilibrium`; ``rotor`` is the model *without* the elements.
    speeds : (n_s,) array
        Strictly increasing speed grid [rad/s]; every speed must have an equilibrium.

    Returns
    -------
    list of Bearing
        One per element, coefficients tabulated at ``speeds`` (linear
        interpolation in between, held beyond the ends).

    Raises
    ------
    ValueError
        Naming the first speed without equilibrium.
    """
    require_x64()
    sp = np.atleast_1d(np.asarray(speeds, float))
    grid("linearized_bearings.speeds", speeds)
    tab = bearing_tables(rotor, elements, sp, gravity, loads, t)
    conv = np.asarray(tab["converged"])
    if not conv.all():
        bad = sp[~conv]
        raise ValueError(f"linearized_bearings: no static equilibrium at speed {bad[0]:.6g} rad/s "
                         f"({(~conv).sum()} of {sp.size} speeds); fluid-film bearings need speed > 0 to carry load")
    K, C = np.asarray(tab["K"]), np.asarray(tab["C"])
    out = []
    for i, e in enumerate(elements):
        kw = {f"k{a}{b}": K[:, i, r, s] for r, a in enumerate("xy") for s, b in enumerate("xy")}
        kw.update({f"c{a}{b}": C[:, i, r, s] for r, a in enumerate("xy") for s, b in enumerate("xy")})
        name = (names[i] if names else getattr(e, "name", "")) or f"linearized {type(e).__name__}"
        out.append(Bearing(int(e.node), speeds=sp, node2=getattr(e, "node2", None), name=name, **kw))
    return out


def with_bearings(rotor, bearings):
    """Copy of ``rotor`` with extra bearings appended (:func:`rotorjax.model.add_bearings`)."""
    return add_bearings(rotor, bearings)


def linearized_rotor(rotor, elements, speeds, gravity=None, loads=None, t=0.0):
    """The rotor with nonlinear elements replaced by bearings linearised at their equilibria on a speed grid.

    For a rotor in short journal bearings this turns load and speed into
    speed-dependent 8-coefficient bearings, so ``rj.campbell``,
    ``rj.stability_threshold`` and ``rj.modal`` follow from the physics.

    Returns
    -------
    Rotor
    """
    require_x64()
    return with_bearings(rotor, linearized_bearings(rotor, elements, speeds, gravity, loads, t))
