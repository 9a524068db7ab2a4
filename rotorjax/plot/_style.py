"""Shared plot styling: whirl colours and line styles, unit labels, axes creation, value formatting,
and label placement that never covers a marker. Private to :mod:`rotorjax.plot`."""
from __future__ import annotations

import math

import numpy as np

from ..units import UNIT_NAMES, from_rads

__all__ = ["WHIRL_STYLE", "UNSTABLE_COLOR", "unit_name", "new_figure", "new_axes", "pyplot_free", "whirl_runs",
           "plot_whirl_line", "whirl_handles", "fmt_value", "annotate_points"]


WHIRL_STYLE = {
    1: dict(color="#1f5fa8", linestyle="-", label="Forward whirl"),
    -1: dict(color="#e0701a", linestyle="--", label="Backward whirl"),
    0: dict(color="#8c8c8c", linestyle=":", label="Mixed whirl"),
}


UNSTABLE_COLOR = "#d62728"




def unit_name(unit):
    """Display spelling of a speed/frequency unit (validated through :func:`from_rads`)."""
    from_rads(1.0, unit)  # raises a clear ValueError for unknown units
    return UNIT_NAMES[unit.lower()]


_PYPLOT_FREE = [False]


class pyplot_free:
    """Context in which :func:`new_figure` makes plain :class:`matplotlib.figure.Figure` objects instead of
    pyplot figures: for programs that only write files (the ``rotorjax`` command), where importing pyplot
    costs about 0.7 s of a 6 s job (measured: ``import matplotlib.pyplot`` 1.35 s against 0.61 s for
    ``Figure`` and the Agg canvas). Figures made inside are not registered with pyplot (nothing to close)."""

    def __enter__(self):
        self._saved = _PYPLOT_FREE[0]
        _PYPLOT_FREE[0] = True
        return self

    def __exit__(self, *exc):
        _PYPLOT_FREE[0] = self._saved
        return False


def new_figure(**kwargs):
    """A new figure (``matplotlib.pyplot.figure(**kwargs)``, or a plain ``Figure`` under :class:`pyplot_free`)."""
    if _PYPLOT_FREE[0]:
        from matplotlib.figure import Figure
        return Figure(**kwargs)
    import matplotlib.pyplot as plt
    return plt.figure(**kwargs)


def new_axes(ax, figsize=(8.0, 5.5), projection=None):
    """``ax`` if given, else the axes of a new figure."""
    if ax is not None:
        return ax
    return new_figure(figsize=figsize, layout="constrained").add_subplot(projection=projection)


def whirl_runs(whirl):
    """Runs of constant whirl along a curve.

    Parameters
    ----------
    whirl : (n,) int

    Returns
    -------
    list of (start, stop, value)
        Run ``r`` covers points ``start..stop`` inclusive; ``stop`` is the first
        point of the next run (the segment into it keeps the colour of the run),
        so consecutive pieces join.
    """
    w = np.asarray(whirl).astype(int).reshape(-1)
    n = w.size
    if n == 0:
        return []
    starts = [0] + [i for i in range(1, n) if w[i] != w[i - 1]]
    out = []
    for r, s in enumerate(starts):
        stop = starts[r + 1] if r + 1 < len(starts) else n - 1
        out.append((s, stop, int(w[s])))
    return out


def plot_whirl_line(ax, x, y, whirl, gid, lw=1.8, zorder=3, **kw):
    """Draw ``y(x)`` in pieces coloured and dashed by whirl; returns the Line2D list."""
    lines = []
    for a, b, w in whirl_runs(whirl):
        st = WHIRL_STYLE.get(w, WHIRL_STYLE[0])
        ln, = ax.plot(x[a:b + 1], y[a:b + 1], color=st["color"], linestyle=st["linestyle"], lw=lw,
                      solid_capstyle="round", dash_capstyle="round", zorder=zorder, gid=gid, label="_nolegend_",
                      **kw)
        lines.append(ln)
    return lines


def whirl_handles(present):
    """Legend proxy lines for the whirl values in ``present`` (forward, backward, mixed order)."""
    from matplotlib.lines import Line2D
    out = []
    for w in (1, -1, 0):
        if w in present:
            st = WHIRL_STYLE[w]
            out.append(Line2D([], [], color=st["color"], linestyle=st["linestyle"], lw=1.8, label=st["label"]))
    return out


def fmt_value(v):
    """Compact number: thousands separators above 1000, 3 significant digits below."""
    if not math.isfinite(v):
        return str(v)
    if abs(v) >= 1000:
        return f"{v:,.0f}"
    return f"{v:.3g}"


def _text_size(fig, text, fontsize):
    """Width and height [display px] of ``text`` at ``fontsize`` (measured by the figure's renderer)."""
    from matplotlib.font_manager import FontProperties
    try:
        r = fig.canvas.get_renderer()
        w, h, _ = r.get_text_width_height_descent(text, FontProperties(size=fontsize), ismath=False)
        return float(w), float(h)
    except (AttributeError, TypeError):           # a canvas without a renderer: estimate
        k = fig.dpi / 72.0
        return 0.6 * fontsize * len(text) * k, 1.2 * fontsize * k


def _overlaps(a, b):
    return not (a[2] <= b[0] or a[0] >= b[2] or a[3] <= b[1] or a[1] >= b[3])


# directions tried for a label, nearest first (unit offsets; NE preferred, as a reader expects)
_DIRECTIONS = ((1, 1), (-1, 1), (1, -1), (-1, -1), (0, 1), (0, -1), (1, 0), (-1, 0))


_DISTANCES = (6.0, 14.0, 24.0, 36.0, 52.0)         # [pt] from the point to the nearest label corner


def annotate_points(ax, px, py, texts, gid, fontsize=8, marker_radius=5.0):
    """Label data points without covering any of them (collision avoidance in display space).

    Coinciding points (closer than 6 pt) share one label. Each label box is placed at the
    first of several offsets (8 directions, growing distances) where it overlaps neither
    a marker (a square of ``marker_radius`` pt around every point), nor a label already
    placed, nor leaves the axes; a label away from its point keeps a thin leader line.
    Labels that find no free place are listed in a side table right of the axes instead
    (gid ``gid + '-table'``). The limits of ``ax`` must be final.

    Returns
    -------
    list of matplotlib.text.Annotation
        The labels placed in the axes (the side table is not included).
    """
    if len(px) == 0:
        return []
    fig = ax.figure
    k = fig.dpi / 72.0
    pts = ax.transData.transform(np.column_stack([px, py]))
    order = np.argsort(pts[:, 0], kind="stable")
    groups = []  # merge points closer than 6 pt
    for i in order:
        for g in groups:
            if np.hypot(*(pts[g[0]] - pts[i])) < 6 * k:
                g.append(i)
                break
        else:
            groups.append([i])
    rm = marker_radius * k
    markers = [(x - rm, y - rm, x + rm, y + rm) for x, y in pts]
    pad = 0.15 * fontsize * k + 1.0                   # the round box's padding around the text
    box_ax = ax.get_window_extent()
    placed, out, crowded = [], [], []
    for g in groups:
        text = " / ".join(dict.fromkeys(texts[i] for i in g))
        X, Y = pts[g].mean(axis=0)
        tw, th = _text_size(fig, text, fontsize)
        w, h = tw + 2 * pad, th + 2 * pad
        choice = None
        for dist in _DISTANCES:
            for ux, uy in _DIRECTIONS:
                d = dist * k
                # box corner nearest to the point at distance d along (ux, uy); centred on the axis for 0
                x0 = X + (d if ux > 0 else (-d - w if ux < 0 else -0.5 * w))
                y0 = Y + (d if uy > 0 else (-d - h if uy < 0 else -0.5 * h))
                box = (x0, y0, x0 + w, y0 + h)
                inside = (box[0] >= box_ax.x0 and box[2] <= box_ax.x1 and box[1] >= box_ax.y0
                          and box[3] <= box_ax.y1)
                if inside and not any(_overlaps(box, m) for m in markers) \
                        and not any(_overlaps(box, b) for b in placed):
                    choice = (dist, box)
                    break
            if choice is not None:
                break
        if choice is None:
            crowded.append(text)
            continue
        dist, box = choice
        placed.append(box)
        xd, yd = ax.transData.inverted().transform((X, Y))
        cx, cy = (box[0] + pad - X) / k, (box[1] + pad - Y) / k     # lower-left of the text [pt from point]
        out.append(ax.annotate(
            text, (xd, yd), xytext=(cx, cy), textcoords="offset points", ha="left", va="bottom",
            fontsize=fontsize, color="0.1", zorder=7, gid=gid,
            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="0.75", lw=0.5, alpha=0.88),
            arrowprops=dict(arrowstyle="-", color="0.45", lw=0.6, shrinkA=0, shrinkB=marker_radius)
            if dist > 10 else None))
    if crowded:
        ax.text(1.01, 1.0, "crowded labels\n" + "\n".join(crowded), transform=ax.transAxes, ha="left", va="top",
                fontsize=fontsize, color="0.1", gid=gid + "-table",
                bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="0.75", lw=0.5))
    return out
