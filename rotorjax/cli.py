"""Command-line interface: analyses of a TOML model file.

Usage::

    rotorjax campbell MODEL.toml --speeds 0:10000:101 --unit rpm [--modes 8] [--harmonics 1,2] [-o campbell.png]
    rotorjax modal MODEL.toml --speed 3000 --unit rpm [--modes 8]
    rotorjax threshold MODEL.toml --speeds 0:30000:61 --unit rpm [--modes 8]
    rotorjax ucs MODEL.toml --stiffness 1e5:1e9:40 [--modes 4] [-o ucs.png]

``--speeds a:b:n`` is ``numpy.linspace(a, b, n)`` in ``--unit``; a comma list
``0,1000,2000`` gives the speeds themselves.  ``--stiffness a:b:n`` is
logarithmically spaced (``numpy.geomspace``), in N/m.  Bad input (a missing
file, an invalid model, a malformed range) prints one ``rotorjax: error: ...``
line to standard error and exits with status 2.

The same entry point runs as ``python -m rotorjax.cli ...``.
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

__all__ = ["main", "parse_range", "build_parser"]

_UNITS = ("rpm", "rad/s", "Hz")


def parse_range(text, name="--speeds", log=False):
    """Parse a range ``'start:stop:count'`` or a comma-separated list of numbers.

    Parameters
    ----------
    text : str
        ``'a:b:n'`` for ``n`` values from ``a`` to ``b`` (both included), or
        ``'v1,v2,...'`` (a single number is a list of one).
    name : str
        Option name used in error messages.
    log : bool
        Space a range logarithmically (``numpy.geomspace``; needs ``a, b > 0``)
        instead of linearly (``numpy.linspace``).

    Returns
    -------
    numpy.ndarray
        The values, 1-D, float.

    Raises
    ------
    ValueError
        Naming the option, for a malformed range or non-finite values.
    """
    form = "'start:stop:count' (e.g. 0:10000:101) or a comma-separated list of numbers"
    text = str(text).strip()
    bad = ValueError(f"{name}: expected {form}, got {text!r}")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise bad
        try:
            a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise bad from None
        if n < 1:
            raise ValueError(f"{name}: the count must be at least 1, got {n} in {text!r}")
        if not (np.isfinite(a) and np.isfinite(b)):
            raise ValueError(f"{name}: values must be finite, got {text!r}")
        if log and not (a > 0 and b > 0):
            raise ValueError(f"{name}: a logarithmic range needs positive ends, got {text!r}")
        vals = np.geomspace(a, b, n) if log else np.linspace(a, b, n)
    else:
        try:
            vals = np.asarray([float(p) for p in text.split(",")], dtype=float)
        except ValueError:
            raise bad from None
    if not np.all(np.isfinite(vals)):
        raise ValueError(f"{name}: values must be finite, got {text!r}")
    return vals


def _parse_list(text, name):
    try:
        vals = [float(p) for p in str(text).split(",")]
    except ValueError:
        raise ValueError(f"{name}: expected a comma-separated list of numbers (e.g. 1,2), got {text!r}") from None
    return vals


def _nonnegative_speeds(speeds, name):
    if np.any(speeds < 0):
        raise ValueError(f"{name}: speeds must be non-negative, got minimum {speeds.min():g}")
    if speeds.size > 1 and np.any(np.diff(speeds) <= 0):
        raise ValueError(f"{name}: speeds must be strictly increasing")
    return speeds


def _figure_of(obj):
    """The matplotlib Figure behind what a plot function returned (Figure, Axes or a tuple)."""
    if isinstance(obj, (tuple, list)):
        for o in obj:
            f = _figure_of(o)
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


def _save_plot(make_plot, path):
    """Call ``make_plot()`` under the Agg backend and write the figure to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = make_plot()
    fig = _figure_of(out)
    if fig is None:
        fig = plt.gcf()
    fig.savefig(path, dpi=150, bbox_inches="tight")
    plt.close(fig)
    print(f"wrote {path}")


def _load(path):
    from .io import load_model
    rotor = load_model(path)
    print(f"model {path}: {rotor.n_nodes} nodes, {rotor.n_elements} elements, {rotor.n_dof} DOFs")
    return rotor


def _cmd_campbell(args):
    from .analysis import campbell
    from .units import to_rads
    speeds = _nonnegative_speeds(parse_range(args.speeds, "--speeds"), "--speeds")
    harmonics = _parse_list(args.harmonics, "--harmonics")
    for h in harmonics:
        if not h > 0:
            raise ValueError(f"--harmonics: orders must be positive, got {h:g}")
    rotor = _load(args.model)
    res = campbell(rotor, to_rads(speeds, args.unit), n_modes=_modes(args.modes, rotor), harmonics=harmonics)
    print(res.table(unit=args.unit, freq_unit=args.freq_unit))
    if args.output:
        _save_plot(lambda: res.plot(harmonics=harmonics, unit=args.unit, freq_unit=args.freq_unit), args.output)
    return 0


def _cmd_modal(args):
    from .analysis import modal
    from .units import to_rads
    try:
        speed = float(args.speed)
    except ValueError:
        raise ValueError(f"--speed: expected a number, got {args.speed!r}") from None
    if not (np.isfinite(speed) and speed >= 0):
        raise ValueError(f"--speed: must be a finite non-negative number, got {args.speed!r}")
    rotor = _load(args.model)
    res = modal(rotor, float(to_rads(speed, args.unit)), n_modes=_modes(args.modes, rotor))
    freq_unit = args.freq_unit or args.unit
    if freq_unit != args.unit:
        print(f"speed {speed:g} {args.unit}; frequencies in {freq_unit}")
    print(res.table(unit=freq_unit))
    return 0


def _cmd_threshold(args):
    from .analysis import stability_threshold
    from .units import from_rads, to_rads
    speeds = _nonnegative_speeds(parse_range(args.speeds, "--speeds"), "--speeds")
    rotor = _load(args.model)
    r = stability_threshold(rotor, to_rads(speeds, args.unit), n_modes=_modes(args.modes, rotor))
    names = {1: "forward", -1: "backward", 0: "mixed"}
    fu = args.freq_unit
    if r.status == "stable":
        print(f"stable: no tracked mode becomes unstable between {speeds[0]:g} and {speeds[-1]:g} {args.unit}")
    else:
        what = "stability threshold" if r.status == "threshold" else "unstable already at the first speed"
        ratio = r.whirl_ratio
        ratio = f", whirl/speed ratio {ratio:.4g}" if np.isfinite(ratio) else ""
        print(f"{what}: {float(from_rads(r.speed, args.unit)):.6g} {args.unit} "
              f"(mode {r.mode}, {names.get(int(r.whirl), 'mixed')} whirl, whirl frequency "
              f"{float(from_rads(r.whirl_frequency, fu)):.6g} {fu}{ratio})")
    return 0


def _cmd_ucs(args):
    from .analysis import critical_speed_map
    from .units import from_rads
    ks = parse_range(args.stiffness, "--stiffness", log=True)
    if np.any(ks <= 0):
        raise ValueError("--stiffness: values must be positive")
    bearings = None
    if args.bearings is not None:
        try:
            bearings = [int(b) for b in args.bearings.split(",")]
        except ValueError:
            raise ValueError(f"--bearings: expected comma-separated bearing indices (e.g. 0,1), "
                             f"got {args.bearings!r}") from None
    rotor = _load(args.model)
    if not rotor.bearings[0]:
        raise ValueError(f"{args.model}: the model has no bearings; a critical speed map varies bearing stiffness")
    res = critical_speed_map(rotor, ks, n_modes=args.modes, bearings=bearings)
    sp = np.asarray(from_rads(np.asarray(res.speeds), args.unit))
    wh = np.asarray(res.whirl)
    tag = {1: "F", -1: "B", 0: "M"}
    print(f"undamped critical speeds [{args.unit}] against bearing stiffness (F forward, B backward)")
    print(f"{'stiffness [N/m]':>16} " + " ".join(f"{'mode ' + str(j):>13}" for j in range(sp.shape[1])))
    for i, k in enumerate(np.asarray(res.stiffness)):
        print(f"{k:16.6g} " + " ".join(f"{sp[i, j]:12.6g}{tag.get(int(wh[i, j]), '?')}" for j in range(sp.shape[1])))
    if args.output:
        _save_plot(lambda: res.plot(unit=args.unit), args.output)
    return 0


def _modes(n, rotor):
    if n is None:
        return min(8, rotor.n_dof)
    return n


def _positive_int(text):
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v


def build_parser():
    """The ``argparse`` parser of the ``rotorjax`` command.

    Returns
    -------
    argparse.ArgumentParser
    """
    from . import __version__
    p = argparse.ArgumentParser(
        prog="rotorjax", description="Rotordynamic analyses of a TOML rotor model (see docs/model_format.md).")
    p.add_argument("--version", action="version", version=f"rotorjax {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def common(sp, modes_help="number of modes to track (default: 8, or all DOFs if fewer)"):
        sp.add_argument("model", metavar="MODEL.toml", help="model file")
        sp.add_argument("--unit", choices=_UNITS, default="rpm", help="speed unit (default: rpm)")
        sp.add_argument("--modes", type=_positive_int, default=None, help=modes_help)

    c = sub.add_parser("campbell", help="Campbell diagram and critical speeds",
                       description="Track modes over a speed range; print the damped frequencies and the "
                                   "critical speeds (crossings with the harmonic lines).")
    common(c)
    c.add_argument("--speeds", required=True, help="speed range a:b:n (linspace) or a comma list, in --unit")
    c.add_argument("--harmonics", default="1", help="excitation orders, comma separated (default: 1)")
    c.add_argument("--freq-unit", choices=_UNITS, default="Hz", help="frequency unit of the table (default: Hz)")
    c.add_argument("-o", "--output", metavar="FILE.png", help="write the Campbell diagram to this file")
    c.set_defaults(func=_cmd_campbell)

    m = sub.add_parser("modal", help="complex modes at one speed",
                       description="Print the damped and undamped natural frequencies, damping and whirl.")
    common(m, "number of modes to print (default: 8, or all DOFs if fewer)")
    m.add_argument("--speed", default="0", help="rotor speed in --unit (default: 0)")
    m.add_argument("--freq-unit", choices=_UNITS, default=None,
                   help="frequency unit of the table (default: the same as --unit)")
    m.set_defaults(func=_cmd_modal)

    t = sub.add_parser("threshold", help="onset speed of instability",
                       description="First speed in the range at which a tracked mode becomes unstable.")
    common(t)
    t.add_argument("--speeds", required=True, help="speed range a:b:n (linspace) or a comma list, in --unit")
    t.add_argument("--freq-unit", choices=_UNITS, default="Hz", help="unit of the whirl frequency (default: Hz)")
    t.set_defaults(func=_cmd_threshold)

    u = sub.add_parser("ucs", help="undamped critical speed map",
                       description="Undamped synchronous critical speeds against bearing stiffness "
                                   "(kxx = kyy = k, cross terms and damping zero).")
    u.add_argument("model", metavar="MODEL.toml", help="model file")
    u.add_argument("--stiffness", required=True,
                   help="bearing stiffness range a:b:n in N/m, logarithmically spaced, or a comma list")
    u.add_argument("--unit", choices=_UNITS, default="rpm", help="speed unit of the output (default: rpm)")
    u.add_argument("--modes", type=_positive_int, default=4, help="critical speeds per stiffness (default: 4)")
    u.add_argument("--bearings", default=None, help="indices of the bearings to vary, comma separated (default: all)")
    u.add_argument("-o", "--output", metavar="FILE.png", help="write the map to this file")
    u.set_defaults(func=_cmd_ucs)
    _add_montecarlo(sub)
    return p


def _enable_compilation_cache():
    """Keep compiled XLA programs on disk between runs of the command (most of a run's time is
    compilation). ``ROTORJAX_CACHE_DIR`` sets the folder, ``ROTORJAX_CACHE_DIR=`` (empty) turns it off;
    default ``~/.cache/rotorjax/xla``."""
    import jax
    path = os.environ.get("ROTORJAX_CACHE_DIR", os.path.join(os.path.expanduser("~"), ".cache", "rotorjax", "xla"))
    if not path or jax.config.jax_compilation_cache_dir:
        return
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        return
    jax.config.update("jax_compilation_cache_dir", path)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.2)


def main(argv=None):
    """Run the ``rotorjax`` command line.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 on success, 2 for bad input (unknown option, missing
        file, invalid model or range), with a one-line message on standard
        error.
    """
    parser = build_parser()
    _enable_compilation_cache()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:          # argparse: --help, --version, usage errors
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
    try:
        return args.func(args)
    except (ValueError, OSError) as e:
        msg = " ".join(str(e).split()) or type(e).__name__
        print(f"rotorjax: error: {msg}", file=sys.stderr)
        return 2



# ---------------------------------------------------------------------------------------------- montecarlo
# `rotorjax montecarlo MODEL --spec uncertain.toml -n N [--workers W]`: Monte Carlo of the Campbell diagram
# over the uncertain parameters of a TOML spec (rotorjax.uq.spec; docs/uq.md), with a progress bar and a
# summary table.  Self-contained: build_parser calls _add_montecarlo(sub).

def _cmd_montecarlo(args):
    import jax
    from .units import from_rads, to_rads
    from . import uq
    from .uq.spec import load_spec
    if args.samples < 1:
        raise ValueError(f"-n: expected a positive number of samples, got {args.samples}")
    if args.workers < 1:
        raise ValueError(f"--workers: expected a positive number, got {args.workers}")
    rotor = _load(args.model)
    spec = load_spec(args.spec, rotor)
    a = spec.analysis
    unit = a.get("unit", "rpm")
    if unit not in _UNITS:
        raise ValueError(f"{args.spec} [analysis] unit: one of {_UNITS}, got {unit!r}")
    sp = a.get("speeds", "0:10000:20")
    speeds = _nonnegative_speeds(parse_range(sp if isinstance(sp, str) else ",".join(map(str, sp)),
                                             f"{args.spec} [analysis] speeds"), "speeds")
    n_modes = int(a.get("modes", min(8, rotor.n_dof)))
    basis = None
    if a.get("basis"):
        from .reduction import modal_basis
        basis = modal_basis(rotor, int(a["basis"]))
    fn = spec.function(rotor, jax.numpy.asarray(to_rads(speeds, unit)), n_modes, basis)
    key = jax.random.key(int(a.get("seed", 0)))
    method = a.get("method", "lhs")
    kw = dict(method=method, batch_size=int(a.get("batch_size", 32)), chunk_size=int(a.get("chunk_size", 512)),
              progress=not args.no_progress)
    print(f"{args.samples} samples ({method}) of {len(spec.parameters)} uncertain parameters: "
          + ", ".join(spec.distributions))
    if args.workers > 1:
        from distributed import Client, LocalCluster
        with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            res = uq.monte_carlo(fn, spec.distributions, args.samples, key, executor=client, **kw)
    else:
        res = uq.monte_carlo(fn, spec.distributions, args.samples, key, **kw)
    wd = np.asarray(from_rads(np.asarray(res.outputs["wd"])[:, -1, :], "Hz"))
    ld_min = np.min(np.asarray(res.outputs["log_dec"]), axis=1)
    thr = float(a.get("log_dec_min", 0.1))
    print(uq.summary_table({f"mode {j} wd at {speeds[-1]:g} {unit} [Hz]": wd[:, j] for j in range(n_modes)},
                           res.result))
    print(uq.summary_table({f"mode {j} min log dec": ld_min[:, j] for j in range(n_modes)}, res.result,
                           threshold=thr))
    if args.output:
        np.savez(args.output, wd=np.asarray(res.outputs["wd"]), log_dec=np.asarray(res.outputs["log_dec"]),
                 result=res.result, speeds=to_rads(speeds, unit),
                 **{f"param_{k}": np.asarray(v) for k, v in res.samples.items()})
        print(f"wrote {args.output}")
    return 0


def _add_montecarlo(sub):
    mc = sub.add_parser("montecarlo", help="Monte Carlo of the Campbell diagram over uncertain parameters",
                        description="Sample the uncertain parameters of a TOML spec (docs/uq.md), run the "
                                    "Campbell diagram of every sample in one compiled batched program, print "
                                    "statistics of the top-speed frequencies and minimum log decs.")
    mc.add_argument("model", metavar="MODEL.toml", help="model file")
    mc.add_argument("--spec", required=True, metavar="UNCERTAIN.toml", help="uncertain parameters (docs/uq.md)")
    mc.add_argument("-n", "--samples", type=int, default=1000, help="number of samples (default: 1000)")
    mc.add_argument("--workers", type=int, default=1,
                    help="Dask worker processes on this machine (default 1: in-process; needs rotorjax[dask])")
    mc.add_argument("--no-progress", action="store_true", help="no progress bar")
    mc.add_argument("-o", "--output", metavar="FILE.npz", help="write samples and outputs to this file")
    mc.set_defaults(func=_cmd_montecarlo)


if __name__ == "__main__":
    raise SystemExit(main())
