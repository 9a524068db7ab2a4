"""Command-line interface: analyses of a TOML model file (rotorjax format, or saved by ROSS Rotor.save).

Usage::

    rotorjax campbell MODEL.toml --speeds 0:10000:101 --unit rpm [--modes 8] [--harmonics 1,2] [-o campbell.png]
    rotorjax modal MODEL.toml --speed 3000 --unit rpm [--modes 8]
    rotorjax threshold MODEL.toml --speeds 0:30000:61 --unit rpm [--modes 8]
    rotorjax ucs MODEL.toml --stiffness 1e5:1e9:40 [--modes 4] [-o ucs.png]
    rotorjax unbalance MODEL.toml --speeds 0:12000:241 [--operating 4000:9000] [--unbalance 2:1e-4] [-o bode.png]
    rotorjax transient MODEL.toml --run-up 0:6000 --duration 2 [-o orbit.png] [--waterfall wf.png]
    rotorjax report MODEL.toml --speeds 0:12000:121 [--operating 4000:9000] -o report.pdf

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

from . import __version__
from ._cli_figures import output_path as _output_path, save_plot as _save_plot
from ._config import use_fast_cpu_compile
from ._whirl import WHIRL_NAMES
from . import analysis      # analyses are looked up on the package at call time (tests stub them there)
from .analysis.time.speed import run_up
from .analysis.time.transient import Forcing, Newmark, SaveAt, transient
from .io import is_ross_file, load_model, load_ross
from .reduction import modal_basis
from .units import from_rads, to_rads

__all__ = ["main", "parse_range", "build_parser"]

_UNITS = ("rpm", "rad/s", "Hz")      # rotorjax.units.SPEED_UNITS, in the order of the help text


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


def _load(path):
    rotor = load_ross(path) if is_ross_file(path) else load_model(path)   # a file saved by ROSS's Rotor.save
    print(f"model {path}: {rotor.n_nodes} nodes, {rotor.n_elements} elements, {rotor.n_dof} DOFs")
    return rotor


def _cmd_campbell(args):
    speeds = _nonnegative_speeds(parse_range(args.speeds, "--speeds"), "--speeds")
    harmonics = _parse_list(args.harmonics, "--harmonics")
    for h in harmonics:
        if not (np.isfinite(h) and h > 0):
            raise ValueError(f"--harmonics: orders must be positive and finite, got {h:g}")
    output = _output_path(args.output) if args.output else None
    rotor = _load(args.model)
    res = analysis.campbell(rotor, to_rads(speeds, args.unit), n_modes=_modes(args.modes, rotor), harmonics=harmonics)
    print(res.table(speed_unit=args.unit, freq_unit=args.freq_unit))
    if output:
        _save_plot(lambda: res.plot(harmonics=harmonics, unit=args.unit, freq_unit=args.freq_unit), output)
    return 0


def _cmd_modal(args):
    try:
        speed = float(args.speed)
    except ValueError:
        raise ValueError(f"--speed: expected a number, got {args.speed!r}") from None
    if not (np.isfinite(speed) and speed >= 0):
        raise ValueError(f"--speed: must be a finite non-negative number, got {args.speed!r}")
    rotor = _load(args.model)
    res = analysis.modal(rotor, float(to_rads(speed, args.unit)), n_modes=_modes(args.modes, rotor))
    freq_unit = args.freq_unit or args.unit
    if freq_unit != args.unit:
        print(f"speed {speed:g} {args.unit}; frequencies in {freq_unit}")
    print(res.table(freq_unit=freq_unit))
    return 0


def _cmd_threshold(args):
    speeds = _nonnegative_speeds(parse_range(args.speeds, "--speeds"), "--speeds")
    rotor = _load(args.model)
    r = analysis.stability_threshold(rotor, to_rads(speeds, args.unit), n_modes=_modes(args.modes, rotor))
    fu = args.freq_unit
    if r.status == "stable":
        print(f"stable: no tracked mode becomes unstable between {speeds[0]:g} and {speeds[-1]:g} {args.unit}")
    else:
        what = "stability threshold" if r.status == "threshold" else "unstable already at the first speed"
        ratio = r.whirl_ratio
        ratio = f", whirl/speed ratio {ratio:.4g}" if np.isfinite(ratio) else ""
        print(f"{what}: {float(from_rads(r.speed, args.unit)):.6g} {args.unit} "
              f"(mode {r.mode}, {WHIRL_NAMES.get(int(r.whirl), 'mixed')} whirl, whirl frequency "
              f"{float(from_rads(r.whirl_frequency, fu)):.6g} {fu}{ratio})")
    return 0


def _cmd_ucs(args):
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
    output = _output_path(args.output) if args.output else None
    rotor = _load(args.model)
    if not rotor.n_bearings:
        raise ValueError(f"{args.model}: the model has no bearings; a critical speed map varies bearing stiffness")
    res = analysis.critical_speed_map(rotor, ks, n_modes=args.modes, bearings=bearings)
    sp = np.asarray(from_rads(np.asarray(res.speeds), args.unit))
    wh = np.asarray(res.whirl)
    tag = {1: "F", -1: "B", 0: "M"}
    print(f"undamped critical speeds [{args.unit}] against bearing stiffness (F forward, B backward)")
    print(f"{'stiffness [N/m]':>16} " + " ".join(f"{'mode ' + str(j):>13}" for j in range(sp.shape[1])))
    for i, k in enumerate(np.asarray(res.stiffness)):
        print(f"{k:16.6g} " + " ".join(f"{sp[i, j]:12.6g}{tag.get(int(wh[i, j]), '?')}" for j in range(sp.shape[1])))
    if output:
        _save_plot(lambda: res.plot(unit=args.unit), output)
    return 0


# ------------------------------------------------------------------ unbalance, transient, report
def _parse_pair(text, name):
    vals = _parse_list(str(text).replace(":", ","), name)
    if len(vals) != 2 or not vals[0] <= vals[1]:
        raise ValueError(f"{name}: expected 'lo:hi' with lo <= hi, got {text!r}")
    return vals


def _parse_unbalances(items, rotor):
    """``NODE:ME[:PHASE_DEG]`` strings (me in kg m) -> Unbalance list."""
    out = []
    for text in items or ():
        parts = str(text).split(":")
        try:
            node, me = int(parts[0]), float(parts[1])
            ph = float(parts[2]) if len(parts) > 2 else 0.0
        except (ValueError, IndexError):
            raise ValueError(f"--unbalance: expected NODE:ME[:PHASE_DEG] (me in kg m), got {text!r}") from None
        if len(parts) > 3 or not 0 <= node < rotor.n_nodes:
            raise ValueError(f"--unbalance: node {node} does not exist (0..{rotor.n_nodes - 1}) in {text!r}")
        out.append(analysis.Unbalance(node=node, amount=me, phase=float(np.deg2rad(ph))))
    return out


def _cmd_unbalance(args):
    from .design.api684 import api684_report, standard_unbalances  # deferred: rotorjax.design is a lazy sub-package (optax)
    speeds = _nonnegative_speeds(parse_range(args.speeds, "--speeds"), "--speeds")
    rotor = _load(args.model)
    w = np.asarray(to_rads(speeds, args.unit), dtype=float)
    lo, hi = (float(to_rads(v, args.unit)) for v in (_parse_pair(args.operating, "--operating") if args.operating
                                                      else (speeds[-1] / 1.25,) * 2))
    clear = {}
    for item in args.clearance or ():
        try:
            n, c = item.split(":")
            clear[int(n)] = float(c)
        except ValueError:
            raise ValueError(f"--clearance: expected NODE:DIAMETRAL_CLEARANCE (m), got {item!r}") from None
    unb = _parse_unbalances(args.unbalance, rotor)
    if not unb:
        unb = standard_unbalances(rotor, hi)
        print("API 684 standard unbalance U = 6350 W/N g mm (W = rotor mass): " + ", ".join(
            f"{1e6 * float(u.amount):.4g} g mm at node {u.node}" for u in unb))
    res = analysis.unbalance_response(rotor, w, unb)
    node = args.node if args.node is not None else unb[0].node
    if not 0 <= node < rotor.n_nodes:
        raise ValueError(f"--node: node {node} does not exist (0..{rotor.n_nodes - 1})")
    rep = api684_report(res, node, (lo, hi), clear)
    print(rep.table(speed_unit=args.unit))
    if args.output:
        _save_plot(lambda: res.plot(node, "major", unit=args.unit, operating=(lo, hi), peaks=True), args.output)
    if args.polar:
        _save_plot(lambda: res.plot_polar(node, "x", unit=args.unit), args.polar)
    return 0 if rep.ok or not args.strict else 1


def _cmd_transient(args):
    from .design.api684 import standard_unbalances  # deferred: rotorjax.design is a lazy sub-package (optax)
    rotor = _load(args.model)
    if args.run_up:
        a, b = _parse_pair(args.run_up, "--run-up")
        speed = run_up(float(to_rads(a, args.unit)), float(to_rads(b, args.unit)), float(args.duration))
        w_max = float(to_rads(b, args.unit))
    else:
        w_max = float(to_rads(float(args.speed), args.unit))
        if not (np.isfinite(w_max) and w_max >= 0):
            raise ValueError(f"--speed: must be a finite non-negative number, got {args.speed!r}")
        speed = w_max
    if not float(args.duration) > 0:
        raise ValueError(f"--duration: must be positive, got {args.duration!r}")
    unb = _parse_unbalances(args.unbalance, rotor)
    if not unb and w_max > 0:
        unb = standard_unbalances(rotor, w_max)
    t = np.linspace(0.0, float(args.duration), int(args.outputs))
    node = args.node if args.node is not None else (unb[0].node if unb else rotor.n_nodes // 2)
    res = transient(rotor, t, speed=speed, forcing=Forcing(unbalances=unb, gravity=args.gravity),
                    solver=Newmark(substeps=args.substeps), saveat=SaveAt(probes=[(node, "x"), (node, "y")]),
                    progress=not args.quiet)
    if not res.ok:
        print(f"run stopped: {res.status_name} at t = {float(res.fail_time):.6g} s")
    x, y = (np.asarray(v) for v in res.orbit(node))
    half = t >= 0.5 * t[-1]
    print(f"node {node}: max |x| {1e6 * np.max(np.abs(x)):.4g} um, max |y| {1e6 * np.max(np.abs(y)):.4g} um; "
          f"last half: x pk-pk {1e6 * np.ptp(x[half]):.4g} um, y pk-pk {1e6 * np.ptp(y[half]):.4g} um "
          f"(speed at end {float(from_rads(float(res.speed[-1]), args.unit)):.6g} {args.unit})")
    if args.output:
        from .plot import plot_transient_orbit  # deferred: rotorjax.plot loads matplotlib
        _save_plot(lambda: plot_transient_orbit(res, node, start=0.5 * t[-1] if not args.run_up else None),
                   args.output)
    if args.waterfall and not args.run_up:          # constant speed: the amplitude spectrum of the last half
        from .plot import plot_spectrum  # deferred: rotorjax.plot loads matplotlib
        from .signal import spectrum  # deferred: rotorjax.signal is a lazy sub-package
        wk, ak = spectrum(x[half], t=t[half])
        _save_plot(lambda: plot_spectrum(wk, ak, speed=w_max), args.waterfall)
    elif args.waterfall:
        from .plot import plot_waterfall  # deferred: rotorjax.plot loads matplotlib
        from .signal import waterfall  # deferred: rotorjax.signal is a lazy sub-package
        n_win = max(16, min(len(t) // 8, 1024))
        sp, wf, amp = waterfall(t, x, np.asarray(res.speed), n_win, hop=max(1, n_win // 4))
        _save_plot(lambda: plot_waterfall(sp, wf, amp, speed_unit=args.unit), args.waterfall)
    return 0


def _cmd_report(args):
    from ._report import write_report  # deferred: the report loads rotorjax.design and matplotlib
    speeds = _nonnegative_speeds(parse_range(args.speeds, "--speeds"), "--speeds")
    rotor = _load(args.model)
    operating = _parse_pair(args.operating, "--operating") if args.operating else None
    write_report(rotor, args.output, speeds, unit=args.unit, n_modes=_modes(args.modes, rotor),
                 operating=operating, title=os.path.basename(args.model))
    print(f"wrote {args.output}")
    return 0


def _add_report_commands(sub, common):
    u = sub.add_parser("unbalance", help="unbalance response: Bode/polar plots and the API 684 table",
                       description="Unbalance response over a speed range with the API 684 peaks table "
                                   "(amplification factors, separation margins and their required values) and "
                                   "close-clearance checks. Without --unbalance, the API 684 standard unbalance "
                                   "(6350 W/N g mm) is placed at the largest deflection of the first forward mode.")
    common(u)
    u.add_argument("--speeds", required=True, help="speed range a:b:n (linspace) or a comma list, in --unit")
    u.add_argument("--unbalance", action="append", metavar="NODE:ME[:PHASE_DEG]",
                   help="an unbalance m e [kg m] at a node (repeat for several)")
    u.add_argument("--node", type=int, default=None, help="response node (default: the first unbalance's)")
    u.add_argument("--operating", default=None, metavar="LO:HI",
                   help="operating speed range in --unit (default: the last speed / 1.25, i.e. a sweep to 125 %%)")
    u.add_argument("--clearance", action="append", metavar="NODE:CLEARANCE",
                   help="close-clearance location and its diametral clearance [m] (repeat for several)")
    u.add_argument("--strict", action="store_true", help="exit with status 1 when a check fails")
    u.add_argument("-o", "--output", metavar="FILE.png", help="write the Bode plot to this file")
    u.add_argument("--polar", metavar="FILE.png", help="write the polar plot to this file")
    u.set_defaults(func=_cmd_unbalance)

    t = sub.add_parser("transient", help="transient run at constant speed or a run-up: orbit and waterfall",
                       description="Time integration (Newmark) with unbalance; prints the response summary, "
                                   "shows progress on standard error.")
    common(t)
    g = t.add_mutually_exclusive_group(required=True)
    g.add_argument("--speed", default=None, help="constant speed in --unit")
    g.add_argument("--run-up", default=None, metavar="A:B", help="linear run-up from A to B (in --unit)")
    t.add_argument("--duration", type=float, default=1.0, help="simulated time [s] (default: 1)")
    t.add_argument("--outputs", type=_positive_int, default=2001, help="stored time points (default: 2001)")
    t.add_argument("--substeps", type=_positive_int, default=4, help="integration steps per output (default: 4)")
    t.add_argument("--unbalance", action="append", metavar="NODE:ME[:PHASE_DEG]",
                   help="an unbalance m e [kg m] (default: the API 684 standard unbalance)")
    t.add_argument("--node", type=int, default=None, help="probe node (default: the first unbalance's)")
    t.add_argument("--gravity", type=float, default=None, help="gravity along -y [m/s^2] (default: none)")
    t.add_argument("--quiet", action="store_true", help="no progress bar")
    t.add_argument("-o", "--output", metavar="FILE.png", help="write the orbit plot to this file")
    t.add_argument("--waterfall", metavar="FILE.png",
                   help="write the waterfall plot (run-up) or the spectrum of the last half (constant speed)")
    t.set_defaults(func=_cmd_transient)

    r = sub.add_parser("report", help="multi-page PDF (or HTML) report of a model",
                       description="Modal table, Campbell diagram, critical speeds with separation margins, "
                                   "unbalance response (API 684) and stability, in one PDF or HTML file.")
    common(r)
    r.add_argument("--speeds", required=True, help="speed range a:b:n of the sweeps, in --unit")
    r.add_argument("--operating", default=None, metavar="LO:HI", help="operating speed range in --unit")
    r.add_argument("-o", "--output", required=True, metavar="FILE.pdf|FILE.html", help="report file")
    r.set_defaults(func=_cmd_report)


def _modes(n, rotor):
    if n is None:
        return min(12, rotor.n_dof)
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
    p = argparse.ArgumentParser(
        prog="rotorjax", description="Rotordynamic analyses of a TOML rotor model (see docs/model_format.md).")
    p.add_argument("--version", action="version", version=f"rotorjax {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def common(sp, modes_help="number of modes to track (default: 12, or all DOFs if fewer)"):
        sp.add_argument("model", metavar="MODEL.toml", help="model file (rotorjax TOML, or a file saved by ROSS)")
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
    common(m, "number of modes to print (default: 12, or all DOFs if fewer)")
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
    u.add_argument("--modes", type=_positive_int, default=8, help="critical speeds per stiffness (default: 8)")
    u.add_argument("--bearings", default=None, help="indices of the bearings to vary, comma separated (default: all)")
    u.add_argument("-o", "--output", metavar="FILE.png", help="write the map to this file")
    u.set_defaults(func=_cmd_ucs)
    _add_report_commands(sub, common)
    _add_montecarlo(sub)
    return p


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
    use_fast_cpu_compile()          # XLA:CPU classic emitters for the whole process (this command owns it)
    parser = build_parser()         # the compilation cache is on from `import rotorjax` (rotorjax._config)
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
    except Exception as e:    # noqa: BLE001 -- the command's contract: one error line, status 2, no traceback
        msg = " ".join(str(e).split())[:500] or "no message"
        print(f"rotorjax: error: {type(e).__name__}: {msg}", file=sys.stderr)
        return 2



# ---------------------------------------------------------------------------------------------- montecarlo
# `rotorjax montecarlo MODEL --spec uncertain.toml -n N [--workers W]`: Monte Carlo of the Campbell diagram
# over the uncertain parameters of a TOML spec (rotorjax.uq.spec; docs/uq.md), with a progress bar and a
# summary table.  Self-contained: build_parser calls _add_montecarlo(sub).

def _cmd_montecarlo(args):
    import jax
    from . import uq  # deferred: rotorjax.uq is a lazy sub-package
    from .uq.spec import load_spec  # deferred: rotorjax.uq is a lazy sub-package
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
    n_modes = int(a.get("modes", min(12, rotor.n_dof)))
    basis = None
    if a.get("basis"):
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
