"""Plots of the industry checks: the API 617 Level I chart (log decrement against applied
cross-coupled stiffness with ``Q_A`` and ``Q_0`` marked). Takes data only, like the other plots.
Gids: ``'level1'`` (curve), ``'level1-qa'``, ``'level1-q0'`` (markers), ``'level1-limit'`` (0.1 line).
"""
from __future__ import annotations

import numpy as np

from ._style import new_axes

__all__ = ["plot_level1"]


def plot_level1(q, log_dec, q_a, q_0, log_dec_a, ax=None):
    """Log decrement of the first forward mode against applied cross-coupling (API 617 Level I).

    Parameters
    ----------
    q, log_dec : (n,) arrays
        Applied cross-coupled stiffness [N/m] and log decrement.
    q_a, q_0 : float
        Anticipated cross-coupling and the value of zero log decrement [N/m].
    log_dec_a : float
        Log decrement at ``q_a``.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax, figsize=(7.5, 5.0))
    q, ld = np.asarray(q, float), np.asarray(log_dec, float)
    s = 1e-3                                      # plot in kN/m
    ax.plot(s * q, ld, color="#1f5fa8", lw=1.8, marker="o", ms=3.5, gid="level1", label="first forward mode")
    ax.axhline(0.0, color="0.3", lw=0.8)
    ax.axhline(0.1, color="#c0392b", lw=0.9, ls="--", gid="level1-limit", label="log dec 0.1 (API 617)")
    ax.plot([s * q_a], [log_dec_a], linestyle="none", marker="s", ms=8, mfc="white", mec="black", mew=1.4,
            gid="level1-qa", label=f"Q_A = {s * q_a:.4g} kN/m (log dec {log_dec_a:.3g})")
    ax.plot([s * q_0], [0.0], linestyle="none", marker="o", ms=8, mfc="#c0392b", mec="black", mew=1.0,
            gid="level1-q0", label=f"Q_0 = {s * q_0:.4g} kN/m (Q_0/Q_A = {q_0 / q_a:.3g})")
    ax.set_xlabel("Applied cross-coupled stiffness Q [kN/m]")
    ax.set_ylabel("Log decrement")
    ax.set_title("API 617 Level I stability screening")
    ax.grid(True, color="0.88", lw=0.8)
    ax.set_axisbelow(True)
    ax.legend(fontsize=8.5, loc="best")
    return ax
