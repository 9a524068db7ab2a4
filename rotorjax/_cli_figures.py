"""Figures written by the command line: the output path checked before any computation, matplotlib
warmed up in the background while XLA compiles, and the figure written with its errors reported.

The ``rotorjax`` command spends its first seconds importing JAX and compiling XLA programs; matplotlib's
import (0.6 s) and its first drawing (fonts, ~0.4 s) would follow in series. :func:`output_path` starts
them in a daemon thread as soon as the path is known to be good: XLA's compiler releases the GIL, so on a
machine with two cores the warm-up runs beside the compilation, and :func:`save_plot` waits for it.
"""
from __future__ import annotations

import os
import sys
import threading

__all__ = ["output_path", "save_plot", "figure_of", "AGG_FORMATS"]

#: image formats matplotlib's Agg canvas has written since matplotlib 3.6 (the check needs no import);
#: another extension is checked against the installed matplotlib's own list
AGG_FORMATS = frozenset({"eps", "jpeg", "jpg", "pdf", "pgf", "png", "ps", "raw", "rgba", "svg", "svgz", "tif",
                         "tiff", "webp"})

_WARM: list = []       # the warm-up thread, once started


def _warm_up():
    """Import matplotlib's Agg backend and draw a small figure with text (loads the font)."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        fig = Figure(figsize=(1.0, 1.0), layout="constrained")
        ax = fig.add_subplot()
        ax.plot([0.0, 1.0], [0.0, 1.0], label="1X")
        ax.set_xlabel("speed")
        ax.legend()
        FigureCanvasAgg(fig).draw()
    except Exception:  # noqa: BLE001  (only a warm-up: save_plot's own import reports any failure)
        pass


def warm_matplotlib():
    """Start :func:`_warm_up` in a daemon thread (once per process)."""
    if not _WARM and "matplotlib.backends.backend_agg" not in sys.modules:
        t = threading.Thread(target=_warm_up, name="rotorjax-matplotlib-warmup", daemon=True)
        t.start()
        _WARM.append(t)


def _supported_formats():
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    return FigureCanvasAgg(Figure()).get_supported_filetypes()


def output_path(path, opt="-o"):
    """Check an output path before any computation; return the path that will be written.

    The folder must exist and be writable; the extension must be a format matplotlib writes (a path
    without an extension gets ``.png``, and that is the name reported). Starts :func:`warm_matplotlib`.
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"{opt} {path}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise ValueError(f"{opt} {path}: the folder {folder} is not writable")
    if os.path.isdir(path):
        raise ValueError(f"{opt} {path}: is a folder; give a file name such as {os.path.join(path, 'plot.png')}")
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if ext and ext not in AGG_FORMATS:
        formats = _supported_formats()
        if ext not in formats:
            raise ValueError(f"{opt} {path}: unknown image format '.{ext}'; use one of "
                             + ", ".join("." + f for f in sorted(formats)))
    warm_matplotlib()
    return path if ext else path + ".png"


def figure_of(obj):
    """The matplotlib Figure behind what a plot function returned (Figure, Axes or a tuple)."""
    if isinstance(obj, (tuple, list)):
        for o in obj:
            f = figure_of(o)
            if f is not None:
                return f
        return None
    if hasattr(obj, "savefig"):
        return obj
    fig = getattr(obj, "figure", None)
    if fig is not None and hasattr(fig, "savefig"):
        return fig
    get = getattr(obj, "get_figure", None)
    return get() if callable(get) else None


def save_plot(make_plot, path):
    """Call ``make_plot()`` under the Agg backend and write the figure to ``path`` (checked by
    :func:`output_path`); a failed or empty write is an error, not "wrote"."""
    for t in _WARM:
        t.join()
    import matplotlib
    matplotlib.use("Agg")
    from .plot import pyplot_free       # deferred: rotorjax.plot imports matplotlib, needed only to write a figure
    with pyplot_free():                 # plain Figures: pyplot is not imported (~0.7 s)
        out = make_plot()
    fig = figure_of(out)
    if fig is None:                     # a plot function that drew on pyplot's current figure
        import matplotlib.pyplot as plt
        fig = plt.gcf()
    try:
        fig.savefig(path, dpi=150, bbox_inches="tight")
    except OSError as e:
        raise OSError(f"-o {path}: could not write the figure ({e.strerror or e})") from None
    finally:
        if "matplotlib.pyplot" in sys.modules:
            sys.modules["matplotlib.pyplot"].close(fig)
    if not os.path.isfile(path) or os.path.getsize(path) == 0:
        raise OSError(f"-o {path}: the figure was not written (file missing or empty)")
    print(f"wrote {path}")
