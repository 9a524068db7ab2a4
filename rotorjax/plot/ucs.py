"""Undamped critical speed map of a :class:`~rotorjax.CriticalSpeedMap`.

Each mode is drawn against bearing stiffness on log-log axes, in pieces of
constant whirl (gid ``'mode<j>'``; solid blue forward, dashed orange backward).
"""
from __future__ import annotations

import numpy as np

from ..units import from_rads
from ._style import fmt_value, new_axes, plot_whirl_line, unit_name, whirl_handles

__all__ = ["plot_critical_speed_map"]


def plot_critical_speed_map(ucs, unit="rpm", ax=None, legend=True):
    """Log-log undamped critical speed map: critical speeds against bearing stiffness.

    Parameters
    ----------
    ucs : CriticalSpeedMap
        Output of :func:`rotorjax.critical_speed_map`.
    unit : {'rpm', 'rad/s', 'Hz'}
        Unit of the critical speeds.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    legend : bool
        Add the forward / backward legend.

    Returns
    -------
    matplotlib.axes.Axes
    """
    un = unit_name(unit)
    ax = new_axes(ax)
    k = np.asarray(ucs.stiffness, dtype=float).reshape(-1)
    sp = np.asarray(ucs.speeds, dtype=float)
    if sp.ndim == 1:
        sp = sp[:, None]
    y = np.asarray(from_rads(sp, unit), dtype=float)
    y = np.where(np.isfinite(y) & (y > 0), y, np.nan)
    whirl = np.asarray(ucs.whirl).astype(int).reshape(y.shape)
    order = np.argsort(k)
    for j in range(y.shape[1]):
        plot_whirl_line(ax, k[order], y[order, j], whirl[order, j], gid=f"mode{j}", lw=1.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    if k.max() > k.min():
        ax.set_xlim(float(k.min()), float(k.max()))
    fin = y[np.isfinite(y)]
    if fin.size:
        lo, hi = float(fin.min()) / 1.15, float(fin.max()) * 1.25
        ax.set_ylim(lo, hi)
        if np.log10(hi / lo) <= 2.5:
            # few decades: plain numbers at 1, 2, 5 x 10^n read better than 10^n labels
            from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
            ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: fmt_value(v)))
            ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("Bearing stiffness [N/m]")
    ax.set_ylabel(f"Critical speed [{un}]")
    ax.set_title("Undamped critical speed map")
    ax.grid(True, which="major", color="0.82", lw=0.8)
    ax.grid(True, which="minor", color="0.93", lw=0.5)
    ax.set_axisbelow(True)
    if legend:
        ax.legend(handles=whirl_handles(set(np.unique(whirl).tolist()) | {1, -1}), loc="upper left",
                  fontsize=9, framealpha=0.92)
    return ax
