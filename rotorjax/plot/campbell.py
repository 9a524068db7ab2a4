"""Campbell diagram and log-decrement plots of a :class:`~rotorjax.CampbellResult`.

The plots only read the result arrays (``speeds``, ``wd``, ``log_dec``,
``whirl``, ``eigenvalues``, ``critical``); nothing is recomputed.

Artists carry a ``gid`` so that scripts and tests can find them again:

* ``'mode<j>'``: the pieces (one :class:`~matplotlib.lines.Line2D` per run of
  constant whirl) of tracked mode ``j``; consecutive pieces share their end
  point, so the curve is continuous;
* ``'harmonic<k>'``: the excitation line ``frequency = k * speed`` (``k`` as
  written by ``'{:g}'``), its label has gid ``'harmonic<k>-label'``;
  ``'harmonic<k>-shaft<s>'`` (label ``'harmonic<k>-shaft<s>-label'``): the line
  of ``k`` times shaft ``s``'s speed, ``frequency = k |r_s| speed``;
* ``'critical'``: the critical-speed markers (one Line2D, in the order of
  ``result.critical`` after filtering), their annotations ``'critical-label'``;
* ``'unstable'``: markers on the points with a positive real part.
"""
from __future__ import annotations

import math

import numpy as np

from .._excitation import excitation_label, excitations
from ..units import from_rads, to_rads
from ._style import (UNSTABLE_COLOR, WHIRL_STYLE, annotate_points, fmt_value, new_axes, plot_whirl_line, unit_name,
                     whirl_handles)

__all__ = ["plot_campbell", "plot_campbell_log_dec"]

# ----------------------------------------------------------------- shared style


def _n_modes(result, n_modes):
    total = np.shape(result.wd)[1]
    if n_modes is None:
        return total
    n = int(n_modes)
    if not 1 <= n <= total:
        raise ValueError(f"n_modes: must be between 1 and {total}, got {n_modes!r}")
    return n


def _same_harmonic(a, b):
    return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)


# --------------------------------------------------------------------- Campbell
def plot_campbell(result, harmonics=(1,), unit="rpm", freq_unit="Hz", ax=None, n_modes=None, annotate=True,
                  legend=True, shaft_names=None, speed_ratios=None):
    """Campbell diagram: damped natural frequencies of the tracked modes against speed.

    Each tracked mode is one curve, drawn solid blue where it whirls forward,
    dashed orange where it whirls backward and dotted grey where the whirl is
    mixed (``result.whirl``, point by point). Points with a positive real part
    (``result.unstable``, beyond round-off: ``Re(lambda) > 1e-9 |lambda|``, the
    tolerance of :func:`rotorjax.stability_threshold`) are highlighted by a translucent red band with a
    marker at each point. The excitation lines
    ``frequency = k * speed`` of ``harmonics`` are drawn and labelled ``'1X'``,
    ``'2X'``, ``'0.5X'``...; a pair ``(k, shaft)`` draws ``k`` times that
    shaft's speed, ``frequency = k |r| speed`` (``r`` its speed ratio), labelled
    ``'1X shaft 1'`` or with ``shaft_names`` (``'1X outer'``). The critical
    speeds of ``result.critical`` whose excitation (harmonic and shaft) is
    among ``harmonics`` are marked (and annotated with their speed).

    Parameters
    ----------
    result : CampbellResult
        Output of :func:`rotorjax.campbell` (with ``harmonics=...`` there for the
        critical speeds to be available).
    harmonics : sequence
        Excitation orders ``k`` (multiples of the reference speed) or pairs
        ``(k, shaft)`` (multiples of that shaft's speed) to draw; an empty
        sequence draws none.
    unit : {'rpm', 'rad/s', 'Hz'}
        Unit of the speed axis.
    freq_unit : {'Hz', 'rad/s', 'rpm'}
        Unit of the frequency axis.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    n_modes : int, optional
        Plot only the first ``n_modes`` tracked modes (default all).
    annotate : bool
        Write the speed next to each critical-speed marker.
    legend : bool
        Add the legend (forward / backward / mixed, unstable, critical speed).
    shaft_names : sequence of str, optional
        A name per shaft for the labels of ``(k, shaft)`` lines (default
        ``'shaft 0'``, ``'shaft 1'``, ...), e.g. ``('inner', 'outer')``.
    speed_ratios : sequence of float, optional
        The shafts' speed ratios (default ``result.speed_ratios``); needed only
        for ``(k, shaft)`` lines.

    Returns
    -------
    matplotlib.axes.Axes

    Notes
    -----
    Nothing is recomputed: critical speeds come from ``result.critical`` only
    (a harmonic without entries there gets its line but no markers). The
    artists carry gids (see the module docstring) for scripts and tests. On a
    new figure the legend goes below the axes; on a given ``ax`` inside it.

    Examples
    --------
    >>> res = rj.campbell(rotor, jnp.linspace(0, 1000, 101), harmonics=(1, 2))  # doctest: +SKIP
    >>> ax = plot_campbell(res, harmonics=(1, 2))                               # doctest: +SKIP
    >>> ax.figure.savefig("campbell.png")                                       # doctest: +SKIP

    Both 1X lines of a dual rotor, critical speeds of the outer shaft's unbalance:

    >>> res = rj.campbell(dual, speeds, harmonics=((1, 0), (1, 1)))                       # doctest: +SKIP
    >>> ax = plot_campbell(res, harmonics=((1, 0), (1, 1)), shaft_names=("inner", "outer"))  # doctest: +SKIP
    """
    from matplotlib.lines import Line2D

    un, fn = unit_name(unit), unit_name(freq_unit)
    ratios = result.speed_ratios if speed_ratios is None else speed_ratios
    excit = excitations(tuple(harmonics or ()), None if ratios is None else np.asarray(ratios, dtype=float),
                         where="plot_campbell.harmonics")
    if shaft_names is not None:
        shaft_names = tuple(str(nm) for nm in shaft_names)
        need = 1 + max((sh for _, sh, _, _ in excit if sh is not None), default=-1)
        if len(shaft_names) < need:
            raise ValueError(f"plot_campbell.shaft_names: need a name for each of shafts 0..{need - 1}, "
                             f"got {list(shaft_names)}")
    n = _n_modes(result, n_modes)
    own = ax is None
    ax = new_axes(ax)
    sp = np.asarray(result.speeds, dtype=float).reshape(-1)
    x = np.asarray(from_rads(sp, unit), dtype=float)
    y = np.asarray(from_rads(np.asarray(result.wd, dtype=float)[:, :n], freq_unit), dtype=float)
    whirl = np.asarray(result.whirl).astype(int)[:, :n]
    # unstable beyond round-off: CampbellResult.unstable applies the tolerance of stability_threshold
    unstable = np.asarray(result.unstable)[:, :n]

    for j in range(n):
        plot_whirl_line(ax, x, y[:, j], whirl[:, j], gid=f"mode{j}")

    # axis limits from the data (the excitation lines are clipped to them)
    xmin, xmax = float(x.min()), float(x.max())
    if xmax <= xmin:
        xmin, xmax = xmin - 0.5 * max(abs(xmin), 1.0), xmax + 0.5 * max(abs(xmax), 1.0)
        xmin = max(xmin, 0.0) if float(x.min()) >= 0 else xmin
    finite_y = y[np.isfinite(y)]
    ytop = float(finite_y.max()) if finite_y.size else 1.0
    ytop = 1.08 * ytop if ytop > 0 else 1.0
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(0.0, ytop)

    # excitation lines (other shafts' lines in other dash patterns)
    dashes = [(0, (6, 2, 1.5, 2)), (0, (2.5, 2)), (0, (8, 2, 1.5, 2, 1.5, 2)), (0, (1, 1.5))]
    for k, shaft, order, _ in excit:
        gid = f"harmonic{k:g}" if shaft is None else f"harmonic{k:g}-shaft{shaft}"
        xs = np.array([xmin, xmax])
        ys = np.asarray(from_rads(order * to_rads(xs, unit), freq_unit), dtype=float)
        ax.plot(xs, ys, color="0.3", lw=1.0, linestyle=dashes[(shaft or 0) % len(dashes)], zorder=2, gid=gid,
                label="_nolegend_")
        # label where the line leaves the plot box (right edge or top edge)
        slope = (ys[1] - ys[0]) / (xs[1] - xs[0])
        if ys[1] <= ytop:
            lx, ly, ha, va = xmax, ys[1], "right", "bottom"
            off = (-3, 3)
        else:
            lx = xs[0] + (ytop - ys[0]) / slope if slope > 0 else xmax
            ly, ha, va = ytop, "right", "top"
            off = (-4, -3)
        ax.annotate(excitation_label(k, shaft, shaft_names), (lx, ly), xytext=off, textcoords="offset points",
                    ha=ha, va=va, fontsize=9, fontweight="bold", color="0.2", gid=f"{gid}-label", zorder=6,
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))

    # instability: a translucent red band under the unstable stretches of each curve
    handles = whirl_handles(set(np.unique(whirl).tolist()) | {1, -1})
    if unstable.any():
        for j in range(n):
            u = unstable[:, j]
            edges = np.flatnonzero(np.diff(np.concatenate([[0], u.astype(int), [0]])))
            for a, b in zip(edges[::2], edges[1::2]):
                ax.plot(x[a:b], y[a:b, j], color=UNSTABLE_COLOR, lw=7, alpha=0.3, marker="o", ms=5,
                        mew=0, solid_capstyle="round", zorder=2.5, gid="unstable", label="_nolegend_")
        handles.append(Line2D([], [], color=UNSTABLE_COLOR, lw=7, alpha=0.3, solid_capstyle="round",
                              label="Unstable (Re λ > 0)"))

    # critical speeds
    crit = [c for c in (result.critical or ())
            if c.mode < n and any(_same_harmonic(c.harmonic, k) and getattr(c, "shaft", None) == shaft
                                  for k, shaft, _, _ in excit)]
    if crit:
        cx = np.array([float(from_rads(c.speed, unit)) for c in crit])
        cy = np.array([float(from_rads(c.frequency, freq_unit)) for c in crit])
        ax.plot(cx, cy, linestyle="none", marker="o", ms=7.5, mfc="white", mec="black", mew=1.4, zorder=5,
                gid="critical", label="_nolegend_")
        handles.append(Line2D([], [], linestyle="none", marker="o", ms=7.5, mfc="white", mec="black", mew=1.4,
                              label="Critical speed"))
        if annotate:
            annotate_points(ax, cx, cy, [fmt_value(v) for v in cx], gid="critical-label")

    ax.set_xlabel(f"Rotor speed [{un}]")
    ax.set_ylabel(f"Damped natural frequency [{fn}]")
    ax.set_title("Campbell diagram")
    ax.grid(True, which="major", color="0.85", lw=0.8)
    ax.minorticks_on()
    ax.grid(True, which="minor", color="0.94", lw=0.5)
    ax.set_axisbelow(True)
    if legend:
        if own:
            ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), borderaxespad=3.2,
                      ncol=len(handles), fontsize=9, frameon=False, handlelength=2.6)
        else:
            ax.legend(handles=handles, loc="best", fontsize=8.5, framealpha=0.92)
    return ax


# ---------------------------------------------------------------------- log dec
def plot_campbell_log_dec(result, unit="rpm", ax=None, n_modes=None, legend=True):
    """Logarithmic decrement of each tracked mode against speed.

    One curve per tracked mode (``result.log_dec[:, j]``, gid ``'mode<j>'``),
    coloured per mode and drawn solid for modes that mostly whirl forward,
    dashed for backward and dotted for mixed (``result.mode_whirl``). A zero
    line is drawn and the unstable region (negative log dec) is shaded red.
    Infinite values (overdamped modes) are left out.

    Parameters
    ----------
    result : CampbellResult
    unit : {'rpm', 'rad/s', 'Hz'}
        Unit of the speed axis.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (default: a new figure).
    n_modes : int, optional
        Plot only the first ``n_modes`` tracked modes (default all).
    legend : bool
        Add a legend naming the modes.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib as mpl

    un = unit_name(unit)
    n = _n_modes(result, n_modes)
    own = ax is None
    ax = new_axes(ax)
    x = np.asarray(from_rads(np.asarray(result.speeds, dtype=float).reshape(-1), unit), dtype=float)
    ld = np.array(np.asarray(result.log_dec, dtype=float)[:, :n])
    ld[~np.isfinite(ld)] = np.nan
    mw = np.asarray(result.mode_whirl).astype(int)[:n]
    cmap = mpl.colormaps["tab10"]
    names = {1: "F", -1: "B", 0: "M"}
    for j in range(n):
        st = WHIRL_STYLE.get(int(mw[j]), WHIRL_STYLE[0])
        ax.plot(x, ld[:, j], color=cmap(j % 10), linestyle=st["linestyle"], lw=1.8, gid=f"mode{j}",
                label=f"mode {j} ({names.get(int(mw[j]), 'M')})", zorder=3)
    fin = ld[np.isfinite(ld)]
    lo = min(float(fin.min()), 0.0) if fin.size else 0.0
    hi = max(float(fin.max()), 0.0) if fin.size else 1.0
    span = hi - lo if hi > lo else 1.0
    ymin, ymax = lo - 0.08 * span, hi + 0.08 * span
    xmin, xmax = float(x.min()), float(x.max())
    if xmax > xmin:
        ax.set_xlim(xmin, xmax)
    ax.axhspan(ymin - span, 0.0, color=UNSTABLE_COLOR, alpha=0.10, lw=0, zorder=0, gid="unstable-region",
               label="Unstable (log dec < 0)")
    ax.axhline(0.0, color="black", lw=1.0, zorder=2, gid="zero")
    ax.set_ylim(ymin, ymax)
    ax.set_xlabel(f"Rotor speed [{un}]")
    ax.set_ylabel("Logarithmic decrement [-]")
    ax.set_title("Modal damping")
    ax.grid(True, color="0.88", lw=0.8)
    ax.set_axisbelow(True)
    if legend:
        if own:
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5, frameon=False,
                      ncol=2 if n > 14 else 1)
        else:
            ax.legend(loc="best", fontsize=8, framealpha=0.92, ncol=2 if n > 6 else 1)
    return ax
