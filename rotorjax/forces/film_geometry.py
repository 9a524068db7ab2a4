"""Fluid-film geometry as data: pads (arcs with clearance functions), grooves, lobes, a pressure dam.

The bore is described on the unwrapped film ``theta in [0, 2 pi)`` (``theta``
from the x axis towards y, the direction of positive spin, as in
:mod:`rotorjax.forces.journal`). Each *pad* (land) covers an arc
``[start, end)`` and carries a clearance function; every part of the circle
not covered by a pad is a *gap* held at a fixed pressure (an axial supply
groove at ``supply_pressure``, or ambient 0 around a partial arc).

Pad clearance (Allaire & Flack, *Design of journal bearings for rotating
machinery*, 1981; Lund & Thomsen 1978; ROSS ``FixedGeometryBearing``): a pad
of preload ``m`` whose centre of curvature is displaced towards the pad's
preload angle ``theta_p = start + offset (end - start)`` has, with ``c`` the
assembled (minimum) clearance and ``c_p = c / (1 - m)`` the pad clearance,

    h0(theta) / c = (1 - m cos(theta - theta_p)) / (1 - m).

``m = 0`` is a cylindrical land; two lobes of preload ``m`` centred top and
bottom form the elliptical (lemon) bore. A pressure dam (step, Nicholas,
Barrett & Leader 1980) deepens a pad by ``depth`` over an arc and a central
axial band of width ``axial_ratio * L``.

On a mesh of ``n_theta`` equal cells (``theta_i = (i + 1/2) 2 pi / n_theta``)
and ``n_z`` equal axial cells over the half bearing ``z in [0, L/2]`` (the film
is symmetric about the mid-plane for an aligned journal), a cell belongs to
the pad whose arc holds its centre. Face values are those of the pad
function at the face (a pad's own function at a pad/gap face, the land edge);
across a dam step (snapped to cell faces) the mean of the two sides.

:func:`film_mesh` turns a list of :class:`Pad` s into the arrays the solver
(:mod:`rotorjax.forces.reynolds`) needs. The arcs, the mesh and the gap
layout are static (they fix which cells are unknowns); preloads, dam depths
and supply pressures are traced numbers, so gradients reach them.
"""
from __future__ import annotations

import math

import numpy as np
import jax.numpy as jnp

from .._pytree import pytree_dataclass

__all__ = ["Pad", "FilmMesh", "film_mesh", "plain_pads", "axial_groove_pads", "lobed_pads", "partial_arc_pads"]

TWO_PI = 2.0 * math.pi


@pytree_dataclass(static=("start", "end", "offset", "dam_start", "dam_end", "dam_axial_ratio"))
class Pad:
    """One land of the bore (module docstring).

    Parameters
    ----------
    start, end : float
        Arc [rad], ``end > start``; taken modulo ``2 pi`` (static).
    preload : float
        Preload factor ``m`` in ``[0, 1)`` (traced).
    offset : float
        Position of the preload angle as a fraction of the arc (static; 0.5 centred).
    dam_depth : float
        Dam (step) depth as a fraction of the clearance ``c`` (traced); 0 for none.
    dam_start, dam_end : float
        Dam arc [rad] (static; inside the pad).
    dam_axial_ratio : float
        Axial width of the dam as a fraction of the bearing length (static; 1 is a full-width step).
    """

    start: float
    end: float
    preload: object = 0.0
    offset: float = 0.5
    dam_depth: object = 0.0
    dam_start: float = 0.0
    dam_end: float = 0.0
    dam_axial_ratio: float = 1.0

    def __post_init__(self):
        for f in ("start", "end", "offset", "dam_start", "dam_end", "dam_axial_ratio"):
            v = getattr(self, f)
            if not isinstance(v, (int, float, np.floating, np.integer)) or not np.isfinite(v):
                raise ValueError(f"Pad.{f}: must be a finite number (static geometry), got {v!r}")
        if not self.end > self.start or self.end - self.start > TWO_PI + 1e-12:
            raise ValueError(f"Pad.end: must exceed start by at most 2 pi, got start={self.start!r}, end={self.end!r}")
        if not 0.0 <= self.offset <= 1.0:
            raise ValueError(f"Pad.offset: must lie in [0, 1], got {self.offset!r}")
        if not 0.0 < self.dam_axial_ratio <= 1.0:
            raise ValueError(f"Pad.dam_axial_ratio: must lie in (0, 1], got {self.dam_axial_ratio!r}")

    def clearance_ratio(self, theta, z_frac):
        """``h0 / c`` at angles ``theta`` (unwrapped from ``start``) and axial fractions ``|z| / (L/2)``."""
        th_p = self.start + self.offset * (self.end - self.start)
        m = self.preload
        h = (1.0 - m * jnp.cos(theta - th_p)) / (1.0 - m)
        if self.dam_end > self.dam_start:
            in_arc = (theta >= self.dam_start) & (theta < self.dam_end)
            in_band = z_frac < self.dam_axial_ratio
            h = h + jnp.where(in_arc & in_band, self.dam_depth, 0.0)
        return h


def plain_pads():
    """A plain cylindrical bore: one 360-degree land."""
    return (Pad(0.0, TWO_PI),)


def axial_groove_pads(n_grooves=2, groove_width=math.radians(20.0), first_groove=0.0, preload=0.0):
    """Lands between ``n_grooves`` equally spaced axial grooves of angular width ``groove_width``.

    ``first_groove`` is the angle of the first groove's centre (0: on the +x axis; two grooves at 0 and
    pi are the horizontal split of Lund & Thomsen 1978 with a vertical load).
    """
    pitch = TWO_PI / n_grooves
    return tuple(Pad(first_groove + k * pitch + groove_width / 2, first_groove + (k + 1) * pitch - groove_width / 2,
                     preload=preload) for k in range(n_grooves))


def lobed_pads(n_lobes=2, preload=0.5, offset=0.5, groove_width=math.radians(20.0), first_groove=0.0):
    """Multi-lobe bore: ``n_lobes`` preloaded lands between grooves (2 lobes, grooves at 0 and pi: elliptical)."""
    return tuple(p.replace(preload=preload, offset=offset)
                 for p in axial_groove_pads(n_lobes, groove_width, first_groove))


def partial_arc_pads(start, end):
    """One partial arc ``[start, end)``; the rest of the circle is at ambient pressure."""
    return (Pad(start, end),)


@pytree_dataclass(static=("n_theta", "n_z"))
class FilmMesh:
    """Mesh arrays for the Reynolds solver (build with :func:`film_mesh`).

    Attributes
    ----------
    n_theta, n_z : int (static)
    theta : (n_theta,) cell-centre angles [rad]
    h0 : (n_theta, n_z) ``h0 / c`` at cell centres
    h0_face : (n_theta, n_z) ``h0 / c`` at circumferential faces ``i + 1/2``
    h0_zface : (n_theta, n_z) ``h0 / c`` at axial faces ``j + 1/2`` (the last one the bearing end)
    fixed : (n_theta,) 1.0 for gap cells (pressure held), 0.0 for film cells
    p_fixed : (n_theta,) pressure held in gap cells [Pa]
    """

    n_theta: int
    n_z: int
    theta: object
    h0: object
    h0_face: object
    h0_zface: object
    fixed: object
    p_fixed: object


def _owner(pads, theta):
    """Index of the pad whose arc holds each angle (-1: gap); numpy, static."""
    own = -np.ones(theta.shape, int)
    for k, p in enumerate(pads):
        rel = np.mod(theta - p.start, TWO_PI)
        inside = rel < (p.end - p.start) - 1e-12
        own = np.where((own < 0) & inside, k, own)
    return own


def film_mesh(pads, n_theta, n_z, supply_pressure=0.0):
    """Mesh a bore of pads (module docstring).

    Parameters
    ----------
    pads : sequence of Pad
    n_theta : int
        Circumferential cells over 360 degrees.
    n_z : int
        Axial cells over the half length.
    supply_pressure : float
        Pressure held in the gaps between pads [Pa] (traced).

    Returns
    -------
    FilmMesh
    """
    pads = tuple(pads)
    n_theta, n_z = int(n_theta), int(n_z)
    if n_theta < 4 or n_z < 1:
        raise ValueError(f"film_mesh: need n_theta >= 4 and n_z >= 1, got n_theta={n_theta}, n_z={n_z}")
    dth = TWO_PI / n_theta
    th = (np.arange(n_theta) + 0.5) * dth
    thf = (np.arange(n_theta) + 1.0) * dth
    zc = (np.arange(n_z) + 0.5) / n_z
    zf = (np.arange(n_z) + 1.0) / n_z
    own = _owner(pads, th)
    if np.all(own < 0):
        raise ValueError("film_mesh: no cell centre lies on a pad; refine n_theta or widen the pads")
    nxt = np.roll(own, -1)

    def unwrap(p, t):
        return p.start + np.mod(t - p.start, TWO_PI)

    h0 = jnp.ones((n_theta, n_z))
    hf = jnp.ones((n_theta, n_z))
    hz = jnp.ones((n_theta, n_z))
    for k, p in enumerate(pads):
        sel = own == k
        if not sel.any():
            continue
        Tc = jnp.asarray(unwrap(p, th)[:, None] + 0 * zc[None, :])
        h0 = jnp.where(sel[:, None], p.clearance_ratio(Tc, jnp.asarray(zc)[None, :]), h0)
        hz = jnp.where(sel[:, None], p.clearance_ratio(Tc, jnp.asarray(zf)[None, :]), hz)
    for k, p in enumerate(pads):
        # face i+1/2 between cells i and i+1: owned by the pad of cell i, else of cell i+1 (land edge)
        sel = (own == k) | ((own < 0) & (nxt == k))
        if not sel.any():
            continue
        Tf = jnp.asarray(unwrap(p, thf - 1e-9)[:, None] + 0 * zc[None, :])
        hf = jnp.where(sel[:, None], p.clearance_ratio(Tf, jnp.asarray(zc)[None, :]), hf)
    # a dam step on a face: the mean of the two sides (both cells on the same pad)
    same = (own >= 0) & (own == nxt)
    h_mean = 0.5 * (h0 + jnp.roll(h0, -1, axis=0))
    dam = np.array([p.dam_end > p.dam_start for p in pads] + [False])[own]
    dam = dam | np.roll(dam, -1)
    hf = jnp.where((same & dam)[:, None], h_mean, hf)
    fixed = (own < 0).astype(float)
    return FilmMesh(n_theta=n_theta, n_z=n_z, theta=jnp.asarray(th), h0=h0, h0_face=hf, h0_zface=hz,
                    fixed=jnp.asarray(fixed), p_fixed=jnp.asarray(fixed) * supply_pressure)
