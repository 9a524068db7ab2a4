"""Forced-response plots: Bode, polar (Nyquist), orbits and FRFs.

The plots only read result arrays of :class:`~rotorjax.analysis.linear.forced.ForcedResponse`
and :class:`~rotorjax.analysis.linear.forced.FRFResult`; nothing is recomputed (except
:func:`rotorjax.peaks` when ``peaks=True``, which post-processes the same arrays).

Artists carry a ``gid``:

* Bode: ``'amplitude'`` (the curve), ``'phase'`` (phase-lag curve, one per
  component, ``'phase-x'``/``'phase-y'`` for orbit measures), ``'critical'``
  (vertical lines at critical speeds), ``'operating'`` (shaded range),
  ``'peak'`` (peak markers) and ``'peak-label'``, ``'singular'`` (ticks at
  singular points);
* polar: ``'polar'``, ``'polar-label'``; orbit: ``'orbit<node>'``,
  ``'keyphasor<node>'``; FRF: ``'frf<k>'`` and ``'frf-phase<k>'``.

Phase is drawn as the phase lag ``-angle(A)`` [deg], unwrapped along the sweep:
it rises through a resonance, as on API 684 Bode plots.
"""
from __future__ import annotations

import math

import numpy as np

from ..units import LENGTH_NAMES, LENGTH_SCALE, from_rads
from ._style import WHIRL_STYLE, annotate_points, fmt_value, new_axes, new_figure, unit_name

__all__ = ["plot_bode", "plot_polar", "plot_orbit", "plot_frf"]

_ORBIT_MEASURES = ("major", "minor", "forward", "backward")
AMP_COLOR = "#1f5fa8"
PHASE_COLORS = ("#1f5fa8", "#c0392b")


def _length(unit):
    if unit not in LENGTH_SCALE:
        raise ValueError(f"length_unit: use one of {sorted(LENGTH_SCALE)}, got {unit!r}")
    return LENGTH_SCALE[unit], LENGTH_NAMES[unit]


def _dof_label(dof):
    if isinstance(dof, str):
        return {"major": "major axis", "minor": "minor axis", "forward": "forward circle",
                "backward": "backward circle"}.get(dof, dof)
    return f"probe {math.degrees(float(dof)):.0f}\u00b0"


def _phase_lag_deg(z):
    """Unwrapped phase lag ``-angle(z)`` in degrees, shifted so that its first finite value is in [-180, 180]."""
    z = np.asarray(z, dtype=complex)
    out = np.full(z.shape, np.nan)
    ok = np.isfinite(z) & (np.abs(z) > 0)
    if not np.any(ok):
        return out
    lag = np.degrees(np.unwrap(-np.angle(z[ok])))
    lag -= 360.0 * round(lag[0] / 360.0)
    out[ok] = lag
    return out


def _critical_entries(critical):
    """(speed, whirl) pairs from a CampbellResult, a sequence of CriticalSpeed, or speeds [rad/s]."""
    if critical is None:
        return []
    crit = getattr(critical, "critical", critical)
    out = []
    for c in crit:
        if hasattr(c, "speed"):
            if float(getattr(c, "harmonic", 1.0)) != 1.0:
                continue
            out.append((float(c.speed), int(getattr(c, "whirl", 0))))
        else:
            out.append((float(c), 0))
    return out


def _amplitude_phase_axes(ax, phase, width, height):
    """``(amplitude_axes, phase_axes or None)``: new stacked axes when ``ax`` is None, else the given ones
    (one Axes, or an (amplitude, phase) pair)."""
    if ax is None:
        if phase:
            ax_a, ax_p = new_figure(figsize=(width, height), layout="constrained").subplots(
                2, 1, sharex=True, gridspec_kw=dict(height_ratios=(1.6, 1.0)))
            return ax_a, ax_p
        return new_figure(figsize=(width, 4.6), layout="constrained").subplots(), None
    if isinstance(ax, (tuple, list)):
        return tuple(ax)
    return ax, None


def plot_bode(result, node, dof="major", unit="rpm", ax=None, log=True, length_unit="um", critical=None,
              operating=None, peaks=False, label=None, phase=True):
    """Bode plot: amplitude and phase lag against speed (or frequency) at one node.

    Parameters
    ----------
    result : ForcedResponse
    node : int
    dof : str or float
        ``'x', 'y', 'alpha', 'beta'``, a probe angle [rad] or an orbit measure
        (``'major'``, ``'minor'``, ``'forward'``, ``'backward'``; the phase panel
        then shows the phase lag of ``x`` and ``y``).
    unit : {'rpm', 'rad/s', 'Hz'}
        Unit of the horizontal axis.
    ax : Axes or (Axes, Axes), optional
        Amplitude axes, or amplitude and phase axes (default: a new figure with both).
    log : bool
        Logarithmic amplitude axis.
    length_unit : {'um', 'mm', 'm'}
        Amplitude unit for translations (rotations are shown in rad x the same factor).
    critical : CampbellResult or sequence of CriticalSpeed or of speeds [rad/s], optional
        Critical speeds marked by vertical lines (1X entries of a CampbellResult; solid
        blue forward, dashed orange backward).
    operating : (lo, hi), optional
        Operating speed range [rad/s], shaded.
    peaks : bool
        Mark the response peaks with their amplification factor (and separation margin
        when ``operating`` is given), from :func:`rotorjax.peaks` (``result.peaks``).
    label : str, optional
        Legend label of the amplitude curve.
    phase : bool
        Draw the phase panel (ignored when a single Axes is given).

    Returns
    -------
    (Axes, Axes or None)
        Amplitude and phase axes.
    """
    un = unit_name(unit)
    f, ln = _length(length_unit)
    x = np.asarray(from_rads(np.asarray(result.x_axis, dtype=float), unit), dtype=float)
    amp = np.asarray(result.amplitude(node, dof), dtype=float) * f
    own = ax is None
    ax_a, ax_p = _amplitude_phase_axes(ax, phase, 10.0, 6.6)
    sing = np.asarray(result.singular, dtype=bool)
    shown = np.where(np.isfinite(amp) & (~log | (amp > 0)), amp, np.nan)
    name = label or f"node {node}, {_dof_label(dof)}"
    ax_a.plot(x, shown, color=AMP_COLOR, lw=1.8, gid="amplitude", label=name, zorder=3)
    if log:
        ax_a.set_yscale("log")
    fin = shown[np.isfinite(shown)]
    if fin.size:
        top = float(fin.max())
        if log:
            bottom = max(float(fin[fin > 0].min()) if np.any(fin > 0) else top * 1e-4, top * 1e-4)
            ax_a.set_ylim(bottom / 1.5, top * 4.0)
        else:
            ax_a.set_ylim(0.0, top * 1.15)
    if x.size > 1 and x.max() > x.min():
        ax_a.set_xlim(float(x.min()), float(x.max()))
    # operating range
    if operating is not None:
        lo, hi = (float(from_rads(v, unit)) for v in operating)
        for a_ in (ax_a, ax_p):
            if a_ is not None:
                a_.axvspan(lo, hi, color="#2ca02c", alpha=0.10, lw=0, zorder=0, gid="operating",
                           label="Operating range" if a_ is ax_a else "_nolegend_")
    # critical speeds
    crit = _critical_entries(critical)
    seen = set()
    for s, w in crit:
        st = WHIRL_STYLE.get(w, WHIRL_STYLE[0])
        xv = float(from_rads(s, unit))
        lab = f"Critical speed ({st['label'].split()[0].lower()})" if w not in seen else "_nolegend_"
        seen.add(w)
        for a_ in (ax_a, ax_p):
            if a_ is not None:
                a_.axvline(xv, color=st["color"], linestyle=st["linestyle"], lw=1.0, alpha=0.85, zorder=2,
                           gid="critical", label=lab if a_ is ax_a else "_nolegend_")
        ax_a.annotate(fmt_value(xv), (xv, 0.0), xycoords=("data", "axes fraction"), xytext=(2, 3),
                      textcoords="offset points", ha="left", va="bottom", fontsize=7.5, color=st["color"],
                      rotation=90, gid="critical-label")
    # singular points
    if np.any(sing):
        for a_ in (ax_a,):
            a_.plot(x[sing], np.full(int(sing.sum()), 1.0), transform=a_.get_xaxis_transform(), linestyle="none",
                    marker="v", ms=7, color="#d62728", gid="singular", label="Singular (undamped resonance)",
                    clip_on=False, zorder=6)
    # peaks
    if peaks:
        pk = result.peaks(node, dof, operating=operating)      # the result's own API 684 peak finder
        if pk:
            px = np.array([float(from_rads(p.speed, unit)) for p in pk])
            py = np.array([p.amplitude * f for p in pk])
            ax_a.plot(px, py, linestyle="none", marker="o", ms=6.5, mfc="white", mec="black", mew=1.3, zorder=5,
                      gid="peak", label="Peak")
            rows = []
            for k, (p, xv, yv) in enumerate(zip(pk, px, py), start=1):
                ax_a.annotate(str(k), (xv, yv), xytext=(0, 7), textcoords="offset points", fontsize=8,
                              ha="center", va="bottom", fontweight="bold", gid="peak-label")
                row = f"{k}: {fmt_value(xv)} {un}"
                if p.af is not None:
                    row += f", AF {p.af:.3g}"
                if p.margin is not None:
                    row += f", SM {p.margin:.1f}%"
                    if p.required is not None:
                        row += f" (API req. {p.required:.1f}%)"
                rows.append(row)
            ax_a.text(1.02, 0.0, "Peaks (half-power AF)\n" + "\n".join(rows), transform=ax_a.transAxes,
                      fontsize=7.8, va="bottom", ha="left", gid="peak-table", linespacing=1.45,
                      bbox=dict(boxstyle="round,pad=0.4", fc="white", ec="0.75", lw=0.7))
    what = "Rotor speed" if result.kind == "unbalance" else "Excitation frequency"
    unit_amp = "rad" if isinstance(dof, str) and dof in ("alpha", "beta") and f == 1.0 else \
        (f"{ln}rad" if isinstance(dof, str) and dof in ("alpha", "beta") else ln)
    ax_a.set_ylabel(f"Amplitude [{unit_amp}]")
    title = "Unbalance response" if result.kind == "unbalance" else "Harmonic response"
    ax_a.set_title(f"{title} \u2014 node {node}, {_dof_label(dof)}")
    for a_ in (ax_a, ax_p):
        if a_ is not None:
            a_.grid(True, which="major", color="0.85", lw=0.8)
            a_.grid(True, which="minor", color="0.94", lw=0.5)
            a_.set_axisbelow(True)
    if ax_p is not None:
        comps = [("x", "x"), ("y", "y")] if isinstance(dof, str) and dof in _ORBIT_MEASURES else [(dof, None)]
        for k, (d, tag) in enumerate(comps):
            lag = _phase_lag_deg(result.dof(node, d))
            lag[sing] = np.nan
            ax_p.plot(x, lag, color=PHASE_COLORS[k], lw=1.5, linestyle="-" if k == 0 else "--",
                      gid="phase" if tag is None else f"phase-{tag}", label=f"{d}" if tag else "_nolegend_", zorder=3)
        ax_p.set_ylabel("Phase lag [deg]")
        ax_p.set_xlabel(f"{what} [{un}]")
        from matplotlib.ticker import MultipleLocator
        lags = np.concatenate([_phase_lag_deg(result.dof(node, d)) for d, _ in comps])
        lags = lags[np.isfinite(lags)]
        if lags.size and lags.max() - lags.min() <= 1080:
            ax_p.yaxis.set_major_locator(MultipleLocator(90.0))
        if len(comps) > 1:
            ax_p.legend(loc="best", fontsize=8, framealpha=0.9, title="phase of", title_fontsize=8)
    else:
        ax_a.set_xlabel(f"{what} [{un}]")
    if own:
        ax_a.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5, frameon=False)
    else:
        ax_a.legend(loc="best", fontsize=8, framealpha=0.92)
    return ax_a, ax_p


def plot_polar(result, node, dof="x", unit="rpm", ax=None, length_unit="um", n_labels=6, speed_range=None):
    """Polar (Nyquist) plot: the complex amplitude traced over the sweep.

    Drawn as ``(Re A, -Im A)`` so that angles read as phase lag (counter-clockwise
    from the positive real axis), the way polar plots of API 684 are read. A
    resonance is a loop; it is drawn smoothly only where the grid has several
    points within the half-power band (use ``speed_range`` with a fine sweep).

    Parameters
    ----------
    result : ForcedResponse
    node : int
    dof : str or float
        ``'x', 'y', 'alpha', 'beta'`` or a probe angle [rad].
    unit : {'rpm', 'rad/s', 'Hz'}
        Unit of the speed labels.
    ax : Axes, optional
    length_unit : {'um', 'mm', 'm'}
    n_labels : int
        Number of points labelled with their speed (evenly spread over the sweep),
        besides the largest response.
    speed_range : (lo, hi), optional
        Only this part of the sweep [rad/s].

    Returns
    -------
    Axes
    """
    if isinstance(dof, str) and dof in _ORBIT_MEASURES:
        raise ValueError(f"plot_polar: dof must be a DOF name or a probe angle, not the orbit measure {dof!r}")
    un = unit_name(unit)
    f, ln = _length(length_unit)
    ax = new_axes(ax, figsize=(6.6, 6.2))
    z = np.asarray(result.dof(node, dof), dtype=complex) * f
    xr = np.asarray(result.x_axis, dtype=float)
    ok = np.isfinite(z)
    if speed_range is not None:
        ok &= (xr >= float(speed_range[0])) & (xr <= float(speed_range[1]))
    re, im = np.where(ok, z.real, np.nan), np.where(ok, -z.imag, np.nan)
    ax.plot(re, im, color=AMP_COLOR, lw=1.8, gid="polar", zorder=3)
    ax.plot([0], [0], marker="+", color="0.3", ms=9, zorder=2)
    x = np.asarray(from_rads(xr, unit), dtype=float)
    idx = np.nonzero(ok)[0]
    # square limits around the data (final, so labels can be placed in display space)
    if idx.size:
        xs_, ys_ = np.append(re[idx], 0.0), np.append(im[idx], 0.0)
        cx, cy = 0.5 * (xs_.max() + xs_.min()), 0.5 * (ys_.max() + ys_.min())
        half = 0.55 * max(xs_.max() - xs_.min(), ys_.max() - ys_.min(), 1e-300)
        ax.set_xlim(cx - half, cx + half)
        ax.set_ylim(cy - half, cy + half)
    ax.set_aspect("equal", adjustable="box")
    if idx.size > 1:
        targets = np.linspace(x[idx[0]], x[idx[-1]], max(int(n_labels), 2))
        marks = [int(idx[np.argmin(np.abs(x[idx] - v))]) for v in targets]
        k = int(idx[np.argmax(np.abs(z[idx]))])
        picks = sorted(set(marks + [k]))
        ax.plot(re[picks], im[picks], linestyle="none", marker="o", ms=4.5, color=AMP_COLOR, zorder=4)
        ax.figure.canvas.draw_idle()
        annotate_points(ax, re[picks], im[picks], [f"{fmt_value(x[i])} {un}" for i in picks], gid="polar-label",
                         fontsize=7.5)
        j = int(idx[max(0, np.searchsorted(idx, k) - 1)])
        if k > j:
            ax.annotate("", xy=(re[k], im[k]), xytext=(re[j], im[j]),
                        arrowprops=dict(arrowstyle="-|>", color=AMP_COLOR, lw=1.5), zorder=5)
    ax.axhline(0.0, color="0.6", lw=0.7, zorder=1)
    ax.axvline(0.0, color="0.6", lw=0.7, zorder=1)
    ax.set_xlabel(f"Re [{ln}]")
    ax.set_ylabel(f"\u2212Im [{ln}]  (phase lag counter-clockwise)")
    ax.set_title(f"Polar plot \u2014 node {node}, {_dof_label(dof)}")
    ax.grid(True, color="0.88", lw=0.8)
    ax.set_axisbelow(True)
    return ax


def plot_orbit(result, at, nodes=None, ax=None, length_unit="um", unit="rpm"):
    """Orbits of several nodes at one speed (the grid point nearest to ``at``).

    Each orbit ``(Re(X e^{iwt}), Re(Y e^{iwt}))`` is drawn over one period with a
    keyphasor dot at ``t = 0`` and an arrow in the direction of motion; the legend
    gives the whirl (forward/backward) and the semi-axes.

    Parameters
    ----------
    result : ForcedResponse
    at : float
        Speed (unbalance) or frequency [rad/s].
    nodes : sequence of int, optional
        Default: the disk and bearing nodes.
    ax : Axes, optional
    length_unit : {'um', 'mm', 'm'}
    unit : {'rpm', 'rad/s', 'Hz'}
        Unit of the speed in the title.

    Returns
    -------
    Axes
    """
    import matplotlib as mpl
    un = unit_name(unit)
    f, ln = _length(length_unit)
    topo = result.topology
    if nodes is None:
        nodes = sorted(set(topo.disk_nodes) | {b[0] for b in topo.bearing_nodes}) or list(range(topo.n_nodes))
    nodes = [int(n) for n in nodes]
    for n in nodes:
        result._check_node(n)
    i = result.index(at)
    ax = new_axes(ax, figsize=(6.8, 6.2))
    th = np.linspace(0.0, 2.0 * np.pi, 241)
    cmap = mpl.colormaps["tab10"]
    names = {1: "forward", -1: "backward", 0: "line"}
    whirl = np.asarray(result.whirl)
    for k, n in enumerate(nodes):
        X, Y = complex(result.x[i, n]) * f, complex(result.y[i, n]) * f
        if not (np.isfinite(X) and np.isfinite(Y)):
            continue
        xs, ys = np.real(X * np.exp(1j * th)), np.real(Y * np.exp(1j * th))
        col = cmap(k % 10)
        lab = (f"node {n}: {names[int(whirl[i, n])]}, a = {fmt_value(float(result.major[i, n]) * f)}, "
               f"b = {fmt_value(float(result.minor[i, n]) * f)} {ln}")
        ax.plot(xs, ys, color=col, lw=1.7, gid=f"orbit{n}", label=lab, zorder=3)
        ax.plot([xs[0]], [ys[0]], marker="o", ms=6, color=col, mec="black", mew=0.6, gid=f"keyphasor{n}", zorder=4)
        j = 30
        ax.annotate("", xy=(xs[j + 1], ys[j + 1]), xytext=(xs[j - 1], ys[j - 1]),
                    arrowprops=dict(arrowstyle="-|>", color=col, lw=1.4, mutation_scale=13), zorder=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.axhline(0.0, color="0.6", lw=0.7, zorder=1)
    ax.axvline(0.0, color="0.6", lw=0.7, zorder=1)
    ax.set_xlabel(f"x [{ln}]")
    ax.set_ylabel(f"y [{ln}]")
    what = "speed" if result.kind == "unbalance" else "frequency"
    ax.set_title(f"Orbits at {what} {fmt_value(float(from_rads(float(result.x_axis[i]), unit)))} {un} "
                 "(\u25cf keyphasor, t = 0)")
    ax.grid(True, color="0.9", lw=0.8)
    ax.set_axisbelow(True)
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.12), fontsize=8, frameon=False, ncol=1,
              title="node: whirl, semi-axes a and b", title_fontsize=8, alignment="left")
    return ax


def plot_frf(frf, pairs=None, unit="Hz", ax=None, log=True, phase=True):
    """FRF magnitude (receptance) and phase against excitation frequency.

    Parameters
    ----------
    frf : FRFResult
    pairs : sequence of ((node, dof) output, (node, dof) input), optional
        Default: every computed pair.
    unit : {'Hz', 'rad/s', 'rpm'}
    ax : Axes or (Axes, Axes), optional
    log : bool
        Logarithmic magnitude axis.
    phase : bool
        Draw the phase panel.

    Returns
    -------
    (Axes, Axes or None)
    """
    import matplotlib as mpl
    un = unit_name(unit)
    if pairs is None:
        pairs = [(o, i) for i in frf.inputs for o in frf.outputs]
    ax_m, ax_p = _amplitude_phase_axes(ax, phase, 8.0, 6.4)
    x = np.asarray(from_rads(np.asarray(frf.frequencies, dtype=float), unit), dtype=float)
    cmap = mpl.colormaps["tab10"]
    for k, (o, i) in enumerate(pairs):
        H = frf.get(o, i)
        mag = np.abs(H)
        mag = np.where(np.isfinite(mag) & (~log | (mag > 0)), mag, np.nan)
        lab = f"out {o[0]}{o[1]} / in {i[0]}{i[1]}"
        ax_m.plot(x, mag, color=cmap(k % 10), lw=1.7, gid=f"frf{k}", label=lab, zorder=3)
        if ax_p is not None:
            # wrapped to (-180, 180]; the line is broken at the wraps instead of drawing the jumps
            ph = np.degrees(np.angle(H))
            ph[~np.isfinite(H)] = np.nan
            xs, ys = x.astype(float), ph.astype(float)
            jump = np.nonzero(np.abs(np.diff(ys)) > 180.0)[0] + 1
            xs, ys = np.insert(xs, jump, np.nan), np.insert(ys, jump, np.nan)
            ax_p.plot(xs, ys, color=cmap(k % 10), lw=1.4, gid=f"frf-phase{k}", zorder=3)
    if log:
        ax_m.set_yscale("log")
    if x.size > 1:
        ax_m.set_xlim(float(x.min()), float(x.max()))
    ax_m.set_ylabel("Receptance |H| [m/N]")
    ax_m.set_title(f"Frequency response at rotor speed {fmt_value(float(from_rads(float(frf.speed), 'rpm')))} rpm")
    ax_m.legend(loc="best", fontsize=8.5, framealpha=0.92)
    for a_ in (ax_m, ax_p):
        if a_ is not None:
            a_.grid(True, which="major", color="0.85", lw=0.8)
            a_.grid(True, which="minor", color="0.94", lw=0.5)
            a_.set_axisbelow(True)
    if ax_p is not None:
        ax_p.set_ylabel("Phase [deg]")
        ax_p.set_xlabel(f"Frequency [{un}]")
        from matplotlib.ticker import MultipleLocator
        ax_p.set_ylim(-185.0, 185.0)
        ax_p.yaxis.set_major_locator(MultipleLocator(90.0))
    else:
        ax_m.set_xlabel(f"Frequency [{un}]")
    return ax_m, ax_p
