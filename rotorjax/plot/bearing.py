"""Pressure field of a fluid-film bearing (from arrays: a :class:`~rotorjax.forces.reynolds.FilmSolution`'s).

:func:`plot_film_pressure` draws the unwrapped film ``(theta, z)`` over the whole length (the solver's half
bearing mirrored about the mid-plane) as filled contours in kPa or MPa, the cavitated cells hatched and the
circumferential mid-plane profile in a second panel. Artists carry gids: ``'pressure'`` (the contour set),
``'cavitated'`` (the hatch), ``'midplane'`` (the profile line).
"""
from __future__ import annotations


import numpy as np

from ._style import new_figure

__all__ = ["plot_film_pressure"]


def plot_film_pressure(theta, pressure, length, cavitated=None, unit="MPa", axes=None):
    """Filled contours of the film pressure and the mid-plane profile.

    Parameters
    ----------
    theta : (n_theta,) cell-centre angles [rad] (``FilmMesh.theta``)
    pressure : (n_theta, n_z) pressure on the half bearing ``z in [0, L/2]`` [Pa] (``FilmSolution.pressure``)
    length : float
        Bearing length ``L`` [m].
    cavitated : (n_theta, n_z) bool, optional
        Cavitated cells (``FilmSolution.cavitated``), hatched.
    unit : {'Pa', 'kPa', 'MPa'}
    axes : (Axes, Axes), optional
        Where to draw the field and the profile; default a new figure.

    Returns
    -------
    (Axes, Axes)
    """
    scale = {"Pa": 1.0, "kPa": 1e-3, "MPa": 1e-6}
    if unit not in scale:
        raise ValueError(f"plot_film_pressure.unit: use one of {sorted(scale)}, got {unit!r}")
    th = np.degrees(np.asarray(theta, float))
    p = np.asarray(pressure, float)
    if p.ndim != 2 or p.shape[0] != th.size:
        raise ValueError(f"plot_film_pressure.pressure: expected shape ({th.size}, n_z), got {p.shape}")
    nz = p.shape[1]
    zc = (np.arange(nz) + 0.5) / nz * 0.5 * float(length)
    z = np.concatenate([-zc[::-1], zc]) * 1e3
    pf = np.concatenate([p[:, ::-1], p], axis=1) * scale[unit]
    if axes is None:
        axes = new_figure(figsize=(8, 6)).subplots(2, 1, sharex=True, gridspec_kw=dict(height_ratios=[2, 1]))
    ax, ax2 = axes
    cs = ax.contourf(th, z, pf.T, levels=20, cmap="viridis")
    cs.set_gid("pressure")
    ax.figure.colorbar(cs, ax=ax, label=f"pressure [{unit}]")
    if cavitated is not None:
        cv = np.asarray(cavitated, bool)
        cf = np.concatenate([cv[:, ::-1], cv], axis=1).astype(float)
        h = ax.contourf(th, z, cf.T, levels=[0.5, 1.5], colors="none", hatches=["//"])
        h.set_gid("cavitated")
    ax.set_ylabel("axial position z [mm]")
    ax.set_title("film pressure (hatched: cavitated)" if cavitated is not None else "film pressure")
    ln, = ax2.plot(th, p[:, 0] * scale[unit], color="#1f5fa8", gid="midplane")
    ax2.set_xlabel("angle from x towards y, in the direction of rotation [deg]")
    ax2.set_ylabel(f"mid-plane p [{unit}]")
    ax2.set_xlim(0.0, 360.0)
    ax2.set_xticks(np.arange(0, 361, 45))
    ax2.grid(True, alpha=0.3)
    return ax, ax2


