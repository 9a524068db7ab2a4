"""Plots of transient results: time histories, orbits, spectra, waterfalls, Poincare sections, bifurcation diagrams.

Like the other plots they only read arrays (a :class:`~rotorjax.TransientResult`
or the outputs of :mod:`rotorjax.signal`), draw into ``ax`` when given and
return the Axes. Displacements are shown in micrometres, frequencies and
speeds in the unit asked for (``'Hz'``, ``'rad/s'``, ``'rpm'``). Artists carry
gids: ``'orbit'``, ``'orbit-start'``, ``'clearance'``, ``'spectrum'``,
``'harmonic<k>'`` (excitation-order lines), ``'waterfall'``, ``'poincare'``,
``'bifurcation'``.
"""
from __future__ import annotations

import numpy as np

from ..units import from_rads
from ._style import new_axes, unit_name

__all__ = ["plot_time", "plot_orbit", "plot_spectrum", "plot_waterfall", "plot_poincare", "plot_bifurcation"]

_UM = 1e6
_COLORS = ("#1f5fa8", "#e0701a", "#2a9d5c", "#8e44ad", "#c0392b", "#7f8c8d")


def _style(ax, title, xlabel, ylabel):
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, which="major", color="0.85", lw=0.8)
    ax.set_axisbelow(True)


def plot_time(result, probes=None, ax=None, start=None):
    """Displacement histories of ``probes`` (default: every stored column, at most six) in micrometres."""
    ax = new_axes(ax, figsize=(8.0, 4.0))
    t = np.asarray(result.t)
    keep = np.ones(t.size, bool) if start is None else t >= start
    labels = list(result.dof_labels) if probes is None else [(int(n), str(d)) for n, d in probes]
    for i, (n, d) in enumerate(labels[:6]):
        ax.plot(t[keep], _UM * np.asarray(result.displacement(n, d))[keep], lw=0.8, color=_COLORS[i % 6],
                alpha=0.85, label=f"node {n}, {d}", gid="time", zorder=3 - 0.1 * i)
    if not result.ok:
        ax.axvline(float(result.fail_time), color="#d62728", lw=1.2, ls="--", label=f"{result.status_name}")
    _style(ax, "Transient response", "Time [s]", "Displacement [µm]")
    ax.legend(fontsize=8.5, loc="best", framealpha=0.9)
    return ax


def plot_orbit(result, node=None, ax=None, start=None, clearance=None, x=None, y=None, label=None):
    """Orbit ``(x, y)`` of ``node`` (or of given ``x``, ``y`` arrays) in micrometres, equal axes.

    Parameters
    ----------
    result : TransientResult or None
    node : int
    start : float, optional
        Plot from this time on (skip the start-up).
    clearance : float, optional
        Draw the clearance circle of radius ``clearance`` [m] (centred at the origin).
    x, y : arrays, optional
        Plot these instead of a result's node.
    """
    ax = new_axes(ax, figsize=(5.8, 5.6))
    if x is None:
        x, y = (np.asarray(a) for a in result.orbit(node))
        if start is not None:
            keep = np.asarray(result.t) >= start
            x, y = x[keep], y[keep]
    x, y = _UM * np.asarray(x), _UM * np.asarray(y)
    lab = label or (f"node {node}" if node is not None else "orbit")
    ax.plot(x, y, lw=1.0, color=_COLORS[0], gid="orbit", label=lab)
    ax.plot(x[:1], y[:1], "o", ms=5, mfc="white", mec=_COLORS[0], gid="orbit-start", label="start")
    ax.plot(x[-1:], y[-1:], "o", ms=5, color=_COLORS[0], gid="orbit-end", label="end")
    if clearance is not None:
        th = np.linspace(0, 2 * np.pi, 361)
        c = _UM * float(clearance)
        ax.plot(c * np.cos(th), c * np.sin(th), color="0.35", lw=1.2, ls="--", gid="clearance", label="clearance")
    ax.axhline(0.0, color="0.75", lw=0.6)
    ax.axvline(0.0, color="0.75", lw=0.6)
    ax.set_aspect("equal", adjustable="datalim")
    _style(ax, "Orbit", "x [µm]", "y [µm]")
    ax.legend(fontsize=8.5, loc="upper right", framealpha=0.9)
    return ax


def _order_lines(ax, speed, unit, orders, ymax):
    for k in orders:
        f = float(from_rads(k * speed, unit))
        ax.axvline(f, color="0.45", lw=0.9, ls=(0, (5, 3)), zorder=1, gid=f"harmonic{k:g}")
        ax.annotate(f"{k:g}X", (f, ymax), xytext=(2, -2), textcoords="offset points", ha="left", va="top",
                    fontsize=8.5, color="0.25")


def plot_spectrum(w, amp, ax=None, unit="Hz", speed=None, orders=(0.5, 1, 2), wmax=None, label=None, log=False):
    """Amplitude spectrum (from :func:`rotorjax.signal.spectrum`) in micrometres against frequency.

    Parameters
    ----------
    w, amp : arrays
        Frequencies [rad/s] and amplitudes [m].
    unit : {'Hz', 'rad/s', 'rpm'}
    speed : float, optional
        Rotor speed [rad/s]: marks the excitation orders ``orders`` (0.5X, 1X, 2X ...).
    wmax : float, optional
        Upper frequency limit [rad/s].
    log : bool
        Logarithmic amplitude axis.
    """
    un = unit_name(unit)
    ax = new_axes(ax, figsize=(8.0, 4.2))
    w, a = np.asarray(w), _UM * np.asarray(amp)
    keep = np.ones(w.size, bool) if wmax is None else w <= wmax
    f = np.asarray(from_rads(w[keep], unit))
    ax.plot(f, a[keep], lw=1.2, color=_COLORS[0], gid="spectrum", label=label)
    ax.fill_between(f, a[keep], color=_COLORS[0], alpha=0.12, lw=0)
    if log:
        ax.set_yscale("log")
    ymax = float(np.nanmax(a[keep])) if keep.any() else 1.0
    ax.set_xlim(0.0, float(f.max()) if f.size else 1.0)
    if not log:
        ax.set_ylim(0.0, 1.12 * ymax)
    if speed is not None:
        _order_lines(ax, float(speed), unit, orders, ax.get_ylim()[1])
    _style(ax, "Amplitude spectrum", f"Frequency [{un}]", "Amplitude [µm]")
    if label:
        ax.legend(fontsize=8.5)
    return ax


def plot_waterfall(speeds, w, amp, ax=None, unit="Hz", speed_unit="rpm", orders=(0.5, 1, 2), wmax=None,
                   floor=1e-3, cmap="viridis"):
    """Waterfall as an intensity map: speed on the x axis, frequency on the y axis, amplitude in colour (log).

    ``speeds``, ``w``, ``amp`` as returned by :func:`rotorjax.signal.waterfall` or
    :func:`~rotorjax.signal.waterfall_grid`. Excitation-order lines ``k x speed``
    are overlaid. ``floor`` sets the lowest colour level relative to the largest line.
    """
    import matplotlib.colors as mcolors
    un, sn = unit_name(unit), unit_name(speed_unit)
    ax = new_axes(ax, figsize=(8.0, 5.5))
    sp = np.asarray(speeds, dtype=float)
    w = np.asarray(w, dtype=float)
    a = _UM * np.asarray(amp, dtype=float)
    if w.ndim == 2:
        w = w[0]
    keep = np.ones(w.size, bool) if wmax is None else w <= wmax
    a = a[:, keep]
    x = np.asarray(from_rads(sp, speed_unit))
    y = np.asarray(from_rads(w[keep], unit))
    top = float(np.nanmax(a))
    norm = mcolors.LogNorm(vmin=max(top * floor, 1e-30), vmax=top)
    order = np.argsort(x)
    mesh = ax.pcolormesh(x[order], y, np.clip(a[order].T, top * floor, None), shading="nearest", norm=norm,
                         cmap=cmap, gid="waterfall", rasterized=True)
    cb = ax.figure.colorbar(mesh, ax=ax, pad=0.02)
    cb.set_label("Amplitude [µm]")
    for k in orders:
        ys = np.asarray(from_rads(k * sp[order], unit))
        ax.plot(x[order], ys, color="white", lw=1.0, ls=(0, (5, 3)), alpha=0.85, gid=f"harmonic{k:g}")
        # label just inside the point where the line leaves the plot (top or right edge)
        inside = np.flatnonzero(ys <= 0.96 * y.max())
        if inside.size == 0:
            continue
        j = int(inside[-1])
        ax.annotate(f"{k:g}X", (x[order][j], ys[j]), xytext=(-4, 2), textcoords="offset points", color="white",
                    fontsize=9, fontweight="bold", ha="right", va="bottom", gid=f"harmonic{k:g}-label")
    ax.set_xlim(x.min(), x.max())
    ax.set_ylim(0.0, y.max())
    _style(ax, "Waterfall", f"Rotor speed [{sn}]", f"Frequency [{un}]")
    ax.grid(False)
    return ax


def plot_poincare(q, v=None, ax=None, x=None, label=None, ref=None):
    """Poincare section: once-per-revolution samples, ``(x, y)`` (two displacement columns) or ``(x, x')``.

    Parameters
    ----------
    q : (n, 2) or (n,) samples [m]
        Two displacement columns give the section in the orbit plane; one column with ``v`` gives the phase plane.
    v : (n,) velocities [m/s], optional
    ref : (m, 2) array, optional
        A reference trajectory drawn faintly behind (e.g. the orbit).
    """
    ax = new_axes(ax, figsize=(5.8, 5.4))
    q = np.asarray(q)
    if ref is not None:
        r = _UM * np.asarray(ref)
        ax.plot(r[:, 0], r[:, 1], color="0.8", lw=0.8, zorder=1, label="orbit")
    if v is None:
        xs, ys = _UM * q[:, 0], _UM * q[:, 1]
        xl, yl = "x [µm]", "y [µm]"
    else:
        xs, ys = _UM * q.reshape(-1), 1e3 * np.asarray(v).reshape(-1)
        xl, yl = "x [µm]", "dx/dt [mm/s]"
    ax.plot(xs, ys, "o", ms=4, color=_COLORS[1], mec="black", mew=0.4, zorder=3, gid="poincare",
            label=label or "once per revolution")
    _style(ax, "Poincaré section", xl, yl)
    ax.legend(fontsize=8.5, framealpha=0.9)
    return ax


def plot_bifurcation(speeds, samples, ax=None, unit="rpm", column=0, label="x", status=None):
    """Bifurcation diagram: once-per-revolution samples of one column against speed (Zheng et al. 2021 Fig. 16).

    ``speeds`` (n_s,) [rad/s], ``samples`` (n_s, n_keep, n_probe) from
    :func:`rotorjax.signal.bifurcation`. One point per revolution: a single
    point per speed is a synchronous (period-1) response, ``k`` points
    period-``k``, a cloud quasi-periodic or chaotic motion. Speeds whose run
    failed (``status != 0``) are marked along the bottom.
    """
    sn = unit_name(unit)
    ax = new_axes(ax, figsize=(8.0, 4.8))
    sp = np.asarray(from_rads(np.asarray(speeds, dtype=float), unit))
    s = _UM * np.asarray(samples)[:, :, column]
    xs = np.repeat(sp[:, None], s.shape[1], axis=1)
    ok = np.ones(sp.size, bool) if status is None else np.asarray(status) == 0
    ax.plot(xs[ok].ravel(), s[ok].ravel(), ",", color="black", alpha=0.9, gid="bifurcation")
    ax.plot(xs[ok].ravel(), s[ok].ravel(), "o", ms=1.6, color=_COLORS[0], alpha=0.55, mew=0)
    if (~ok).any():
        lo = float(np.nanmin(s[ok])) if ok.any() else 0.0
        ax.plot(sp[~ok], np.full((~ok).sum(), lo), "x", color="#d62728", ms=5, label="run failed")
        ax.legend(fontsize=8.5)
    _style(ax, "Bifurcation diagram (once per revolution)", f"Rotor speed [{sn}]", f"{label} [µm]")
    return ax
