"""Identification of bearing coefficients from measured orbits (time samples at probes).

The time-domain counterpart of :mod:`rotorjax.design.identify`: given time
histories of probe displacements at constant speeds with known unbalances, find
the 8 coefficients of chosen bearings by weighted least squares

    min_theta  1/2 sum_m sum_{k >= t_skip} |(q_model(t_k; theta) - q_measured(t_k)) / sigma|^2,

the model response ``q_model`` being :func:`rotorjax.transient` (Newmark) of the
linear rotor with the bearing coefficients as traced parameters.  The scaled
parameters (``log(c / c_ref)`` for the direct coefficients, the bounds of the
problem; ``c / c_ref`` for the cross terms), the Levenberg-Marquardt solver
(Nocedal & Wright 2006 section 10.3), the optax alternative and the covariance
``s^2 (J^T J)^-1`` are those of :mod:`rotorjax.design.identify`; the Jacobian is
``jax.jacfwd`` through the integrator.  The residual and its Jacobian are
module-level compiled functions with the problem's structure (probes, sample
counts, fitted coefficients) as static arguments: one compilation per problem
layout, reused over LM iterations and over problems of the same layout.

Initial state of the model (``initial``): ``'rest'`` (zero displacement and
velocity at ``t[0]``) or ``'equilibrium'`` (the linear static deflection
``K^-1 (M r_g + f_c)`` under the measurement's ``gravity`` and ``loads``, at
rest).  A measurement that does not start from that state (a rig already in
steady state, say) is fitted after ``t_skip`` samples, once the model's own
start-up transient has decayed.  Measurements taken about a nonlinear static
equilibrium (journal bearings under gravity) are fitted as deviations from it:
subtract the equilibrium from the signals and fit from ``'rest'`` without
gravity; the identified coefficients are then those of the linearisation.

Measurements of equal layout (sample count, probes, ``t_skip``, unbalance
locations) are integrated together under ``jax.vmap``.

Time-domain files (:func:`read_orbit_csv`, :func:`write_orbit_csv`): a header
row, then one row per (equally spaced) time sample::

    t[s], x@3, y@3, x@6, y@6
    0.0, 1.2e-6, -3.4e-7, ...

The first column names its unit (``t[s]`` or ``t[ms]``); the others are
``<dof>@<node>`` displacements in metres, ``dof`` in ``x``, ``y``.  Speed,
unbalance and noise level are not in the file (arguments of the reader).
"""
from __future__ import annotations

import csv
import dataclasses
import re
import time

import numpy as np
import jax
import jax.numpy as jnp

from .._config import require_x64
from .._validate import show
from ..analysis.time.ports import gravity_load, gravity_vector, load_vector
from ..analysis.time.transient import ConstantSpeed, transient
from ..analysis.linear.unbalance import Unbalance
from ..model.assembly import assemble
from ._fit import (COEFFS, probe_index, check_bearings, parse_probe, make_result, physical, scaled_start,
                   solve_least_squares, with_coefficients)

__all__ = ["OrbitMeasurement", "identify_bearings_orbit", "orbit_residuals", "read_orbit_csv", "write_orbit_csv"]

INITIAL = ("rest", "equilibrium")
_TIME = re.compile(r"^t\[(s|ms)\]$")
_PROBE = re.compile(r"^(x|y)@(\d+)$")
_TIME_UNIT = {"s": 1.0, "ms": 1e-3}


def check_time(where, t):
    """``t`` as a float array, or a ValueError: 1-D, >= 2 finite samples, strictly increasing, equally spaced."""
    try:
        t = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: expected an array of time samples [s], got {t!r}") from None
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"{where}: expected a 1-D array of at least 2 time samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"{where}: time samples must be finite, got {show(t)}")
    dif = np.diff(t)
    if np.any(dif <= 0):
        i = int(np.nonzero(dif <= 0)[0][0])
        raise ValueError(f"{where}: time must be strictly increasing; t[{i + 1}] = {t[i + 1]!r} <= t[{i}] = {t[i]!r}")
    sp = (t[-1] - t[0]) / (t.size - 1)
    if np.max(np.abs(dif - sp)) > 1e-6 * sp:
        raise ValueError(f"{where}: time samples must be equally spaced (spacing from {dif.min():.6g} to "
                         f"{dif.max():.6g} s)")
    return t


def _check_probes(where, probes):
    out = []
    for p in probes:
        node, dof = parse_probe(where, p)
        if not isinstance(node, (int, np.integer)) or node < 0:
            raise ValueError(f"{where}: node must be a non-negative integer, got {node!r} (probe {p!r})")
        out.append((int(node), str(dof)))
    if not out:
        raise ValueError(f"{where}: give at least one probe")
    if len(set(out)) != len(out):
        raise ValueError(f"{where}: repeated probe in {out}")
    return tuple(out)


@dataclasses.dataclass(frozen=True)
class OrbitMeasurement:
    """Measured probe displacements of one run at constant speed (validated on construction).

    Attributes
    ----------
    t : (n_t,) equally spaced, strictly increasing time samples [s]; the model starts at ``t[0]``.
    speed : float, constant speed [rad/s].
    unbalances : sequence of Unbalance (or ``(node, me, phase)`` tuples), the known unbalance of the run.
    probes : tuple of (node, dof), ``dof`` in ``'x', 'y'``.
    values : (n_t, n_probes) displacements [m].
    sigma : float or array broadcastable to ``values``, optional
        Noise standard deviation [m]; None: estimated from the residual.
    gravity : float or (2,), optional
        ``g`` [m/s^2] along -y or ``(gx, gy)`` acting on the model (as for :func:`rotorjax.transient`).
    loads : list of (node, dof, value) or (n_dof,) array, optional
        Constant loads on the model [N, N m].
    t_skip : int
        Samples at the start excluded from the fit (the start-up transient).
    """

    t: np.ndarray
    speed: float
    unbalances: tuple
    probes: tuple
    values: np.ndarray
    sigma: object = None
    gravity: object = None
    loads: object = None
    t_skip: int = 0

    def __post_init__(self):
        def put(name, value):
            object.__setattr__(self, name, value)
        put("t", check_time("OrbitMeasurement.t", self.t))
        try:
            speed = float(self.speed)
        except (TypeError, ValueError):
            raise ValueError(f"OrbitMeasurement.speed: expected one constant speed [rad/s], got {self.speed!r}") \
                from None
        if not np.isfinite(speed):
            raise ValueError(f"OrbitMeasurement.speed: must be finite, got {self.speed!r}")
        put("speed", speed)
        put("unbalances", tuple(u if isinstance(u, Unbalance) else Unbalance(*u) for u in self.unbalances))
        put("probes", _check_probes("OrbitMeasurement.probes", self.probes))
        vals = np.asarray(self.values, dtype=float)
        if vals.shape != (self.t.size, len(self.probes)):
            raise ValueError(f"OrbitMeasurement.values: shape {vals.shape} does not match {self.t.size} time samples "
                             f"x {len(self.probes)} probes")
        if not np.all(np.isfinite(vals)):
            raise ValueError(f"OrbitMeasurement.values: must be finite, got {show(vals)}")
        put("values", vals)
        if self.sigma is not None:
            sig = np.asarray(self.sigma, dtype=float)
            try:
                np.broadcast_to(sig, vals.shape)
            except ValueError:
                raise ValueError(f"OrbitMeasurement.sigma: shape {sig.shape} does not broadcast to the values' "
                                 f"{vals.shape}") from None
            if not np.all(sig > 0) or not np.all(np.isfinite(sig)):
                raise ValueError(f"OrbitMeasurement.sigma: must be positive and finite, got {show(sig)}")
            put("sigma", sig)
        if self.gravity is not None:
            g = np.asarray(self.gravity, dtype=float)
            if g.shape not in ((), (2,)) or not np.all(np.isfinite(g)):
                raise ValueError(f"OrbitMeasurement.gravity: expected a finite g [m/s^2] (along -y) or (gx, gy), "
                                 f"got {show(self.gravity)}")
            put("gravity", np.array([0.0, -float(g)]) if g.ndim == 0 else g)
        if not (isinstance(self.t_skip, (int, np.integer)) and 0 <= self.t_skip < self.t.size):
            raise ValueError(f"OrbitMeasurement.t_skip: must be an integer in 0..{self.t.size - 1} (samples "
                             f"excluded at the start), got {self.t_skip!r}")
        put("t_skip", int(self.t_skip))

    @property
    def fitted(self):
        """(n_t - t_skip, n_probes) the samples that enter the fit [m]."""
        return self.values[self.t_skip:]

    @property
    def weights(self):
        """(n_t - t_skip, n_probes) ``sigma`` of every fitted sample; the RMS of the fitted signal when unknown."""
        v = self.fitted
        if self.sigma is None:
            return np.full(v.shape, np.sqrt(np.mean(v ** 2)) or 1.0)
        return np.broadcast_to(self.sigma, self.values.shape)[self.t_skip:]


# ------------------------------------------------------------------------------------------------ model
@dataclasses.dataclass(frozen=True)
class _Layout:
    """Static (compile-time) structure of an orbit problem."""

    groups: tuple          # per group: (probes, t_skip)
    substeps: int
    initial: str
    names: tuple = ()
    direct: tuple = ()


def _prepare(rotor, measurements, substeps, initial, where):
    """Validate the measurements against ``rotor``; stack those of equal layout (``vmap`` groups)."""
    if not measurements:
        raise ValueError(f"{where}.measurements: give at least one measurement")
    if initial not in INITIAL:
        raise ValueError(f"{where}.initial: use one of {INITIAL}, got {initial!r}")
    if not (isinstance(substeps, (int, np.integer)) and substeps >= 1):
        raise ValueError(f"{where}.substeps: must be a positive integer, got {substeps!r}")
    groups = {}
    for i, m in enumerate(measurements):
        if not isinstance(m, OrbitMeasurement):
            raise ValueError(f"{where}.measurements[{i}]: expected an OrbitMeasurement, got {type(m).__name__}")
        try:
            probe_index(rotor, m.probes)
            load_vector(rotor, m.loads)
            for u in m.unbalances:
                if u.node is not None:
                    rotor.dof_index(u.node, "x")
        except ValueError as e:
            raise ValueError(f"{where}.measurements[{i}]: {e}") from None
        tdef = jax.tree_util.tree_structure(m.unbalances)
        groups.setdefault((m.t.size, m.probes, m.t_skip, tdef), []).append(m)
    data, layout, weights = [], [], []
    for (_, probes, skip, _), ms in groups.items():
        data.append(dict(
            t=jnp.asarray(np.stack([m.t for m in ms])), speed=jnp.asarray([m.speed for m in ms]),
            unb=jax.tree_util.tree_map(lambda *xs: jnp.stack([jnp.asarray(x, float) for x in xs]),
                                       *[m.unbalances for m in ms]),
            g=jnp.stack([gravity_vector(m.gravity) for m in ms]),
            f=jnp.stack([load_vector(rotor, m.loads) for m in ms]),
            val=jnp.asarray(np.stack([m.fitted for m in ms])), sig=jnp.asarray(np.stack([m.weights for m in ms]))))
        layout.append((probes, skip))
        weights.append(np.stack([m.weights for m in ms]).ravel())
    known = all(m.sigma is not None for m in measurements)
    return tuple(data), _Layout(tuple(layout), int(substeps), initial), np.concatenate(weights), known


def _signals(rotor, d, probes, skip, substeps, initial):
    """(n_group, n_t - skip, n_probes) model probe signals of one group (traced)."""
    def one(t, w, unb, g, f):
        q0 = None
        if initial == "equilibrium":
            s = assemble(rotor, w)
            q0 = jnp.linalg.solve(s.K, gravity_load(rotor, s.M, g) + f)
        res = transient(rotor, t, speed=ConstantSpeed(w), unbalance=unb, gravity=g, loads=f, substeps=substeps,
                        q0=q0, probes=probes)
        return res.q[skip:]
    return jax.vmap(one)(d["t"], d["speed"], d["unb"], d["g"], d["f"])


def _residual(rotor, data, layout):
    """Weighted residuals of all groups, concatenated (traced)."""
    out = [((_signals(rotor, d, probes, skip, layout.substeps, layout.initial) - d["val"]) / d["sig"]).ravel()
           for d, (probes, skip) in zip(data, layout.groups)]
    return jnp.concatenate(out)


def _residual_x(x, ref, rotor, data, layout):
    """Residuals at scaled parameters ``x`` (identify's scaling)."""
    r = with_coefficients(rotor, layout.names, physical(x, np.asarray(layout.direct), ref))
    return _residual(r, data, layout)


_residual_jit = jax.jit(_residual, static_argnames=("layout",))
_residual_x_jit = jax.jit(_residual_x, static_argnames=("layout",))
_jacobian_x_jit = jax.jit(lambda x, ref, rotor, data, layout: jax.jacfwd(_residual_x)(x, ref, rotor, data, layout),
                          static_argnames=("layout",))
_loss_x_jit = jax.jit(lambda x, ref, rotor, data, layout: 0.5 * jnp.sum(_residual_x(x, ref, rotor, data, layout) ** 2),
                      static_argnames=("layout",))


def orbit_residuals(rotor, measurements, substeps=1, initial="rest"):
    """Weighted residuals ``(q_model - q_measured) / sigma`` of orbit measurements (differentiable in ``rotor``).

    Parameters
    ----------
    rotor : Rotor
        Linear model (its bearing coefficients may be traced: ``jax.grad`` of ``0.5 * sum(r**2)`` is the
        gradient of the identification loss).
    measurements : sequence of OrbitMeasurement
    substeps : int
        Newmark steps per sample interval.
    initial : {'rest', 'equilibrium'}
        Initial state of the model (module docstring).

    Returns
    -------
    (n_res,) array
        Over the measurements in order of their layout groups, samples after ``t_skip``, probes fastest;
        ``sigma`` as in :attr:`OrbitMeasurement.weights`.
    """
    data, layout, _, _ = _prepare(rotor, measurements, substeps, initial, "orbit_residuals")
    return _residual_jit(rotor, data, layout)


def identify_bearings_orbit(rotor, measurements, bearings=(0,), coefficients=COEFFS, start=None, method="lm",
                            max_iter=50, optimizer=None, tol=1e-12, substeps=1, initial="rest", progress=None,
                            throw=True):
    """Fit bearing coefficients to measured orbits (time-domain :func:`rotorjax.design.identify_bearings`).

    Parameters
    ----------
    rotor : Rotor
        The linear model; its current coefficients of the fitted bearings are the start unless ``start``.
    measurements : sequence of OrbitMeasurement
        Runs at one or more speeds (several speeds or unbalance cases make all 8 coefficients per bearing
        identifiable).
    bearings : sequence of int
        Bearings to identify (constant coefficients).
    coefficients : sequence of str
        Which of the 8 coefficients to fit (others stay as in ``rotor``).
    start : dict {(bearing, name): value}, optional
        Starting values (direct coefficients positive).
    method : {'lm', 'optax'}
        Levenberg-Marquardt (Jacobian by ``jax.jacfwd``), or an optax optimiser (``optimizer``, default Adam).
    max_iter : int
    optimizer : optax.GradientTransformation, optional
    tol : float
        Relative reduction of the cost below which LM stops.
    substeps : int
        Newmark steps per sample interval of the model (the integration step is the sample spacing /
        ``substeps``; the model's discretisation error is part of the fit, so resolve the highest
        frequency of interest).
    initial : {'rest', 'equilibrium'}
        Initial state of the model at ``t[0]`` (module docstring).
    progress : None, True, 'text', 'tqdm' or a :mod:`rotorjax.progress` meter
        Report the iterations (cost and gradient norm; default None: silent).

    Returns
    -------
    IdentificationResult
        As for the frequency-domain fit; ``residual_rms`` in metres.

    Raises
    ------
    ValueError
        Unknown bearings or coefficients, probes or unbalances at nodes that do not exist, a non-positive
        direct start value, an unknown method or initial state.
    """
    require_x64()
    t0 = time.perf_counter()
    where = "identify_bearings_orbit"
    names = check_bearings(rotor, bearings, coefficients, where)
    data, layout, weights, known = _prepare(rotor, measurements, substeps, initial, where)
    x0, ref, direct = scaled_start(rotor, names, start, where)
    layout = dataclasses.replace(layout, names=names, direct=tuple(bool(b) for b in direct))
    ref_j = jnp.asarray(ref)

    def res_f(x):
        return _residual_x_jit(x, ref_j, rotor, data, layout)

    def jac_f(x):
        return _jacobian_x_jit(x, ref_j, rotor, data, layout)

    def loss_f(x):
        return _loss_x_jit(x, ref_j, rotor, data, layout)

    x, r, cost, it, code = solve_least_squares(res_f, jac_f, loss_f, jnp.asarray(x0), method, max_iter, optimizer,
                                               tol, where, progress)
    return make_result(rotor, names, x, direct, ref, jac_f(x), r, weights, known, cost, it, t0, code, throw,
                       "identify_bearings_orbit")


# ------------------------------------------------------------------------------------------------ files
def read_orbit_csv(path, speed, unbalances, sigma=None, probes=None, t_skip=0, gravity=None, loads=None):
    """Read measured orbits (layout in the module docstring).

    Parameters
    ----------
    path : str or path
    speed : float
        Constant speed of the run [rad/s].
    unbalances : sequence of Unbalance
        The known unbalance of the run.
    sigma : float or array, optional
        Noise level [m].
    probes : sequence of (node, dof), optional
        Columns to read, in this order (default: every probe column of the file).
    t_skip, gravity, loads :
        As for :class:`OrbitMeasurement`.

    Returns
    -------
    OrbitMeasurement

    Raises
    ------
    ValueError
        A time column without its unit, malformed or repeated probe columns, a requested probe not in the
        file, rows of the wrong length, non-numeric values, non-monotonic or unequally spaced time.
    """
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    if not rows:
        raise ValueError(f"{path}: empty file")
    head = [h.strip() for h in rows[0]]
    m = _TIME.match(head[0])
    if not m:
        raise ValueError(f"{path}: first column must be 't[s]' or 't[ms]' (the unit must be stated), got {head[0]!r}")
    cols = {}
    for j, h in enumerate(head[1:], start=1):
        mm = _PROBE.match(h)
        if not mm:
            raise ValueError(f"{path}: column {j + 1} {h!r} is not of the form '<x|y>@<node>'")
        key = (int(mm.group(2)), mm.group(1))
        if key in cols:
            raise ValueError(f"{path}: column {h!r} appears twice")
        cols[key] = j
    if not cols:
        raise ValueError(f"{path}: no probe columns (expected 'x@<node>', 'y@<node>' after {head[0]!r})")
    probes = tuple(cols) if probes is None else _check_probes("read_orbit_csv.probes", probes)
    for node, dof in probes:
        if (node, dof) not in cols:
            raise ValueError(f"{path}: missing column '{dof}@{node}' (the file has {head[1:]})")
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(head):
            raise ValueError(f"{path}: line {i} has {len(r)} values, the header {len(head)} columns")
    try:
        data = np.asarray([[float(c) for c in r] for r in rows[1:]], dtype=float).reshape(-1, len(head))
    except ValueError as e:
        raise ValueError(f"{path}: non-numeric value ({e})") from None
    t = check_time(f"{path}: column {head[0]!r}", data[:, 0] * _TIME_UNIT[m.group(1)])
    return OrbitMeasurement(t=t, speed=speed, unbalances=tuple(unbalances), probes=probes,
                            values=data[:, [cols[p] for p in probes]], sigma=sigma, gravity=gravity, loads=loads,
                            t_skip=t_skip)


def write_orbit_csv(path, measurement, unit="s"):
    """Write an :class:`OrbitMeasurement` in the layout read by :func:`read_orbit_csv` (time in ``unit``: s, ms)."""
    if unit not in _TIME_UNIT:
        raise ValueError(f"write_orbit_csv.unit: use 's' or 'ms', got {unit!r}")
    head = [f"t[{unit}]"] + [f"{d}@{n}" for n, d in measurement.probes]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for tk, row in zip(np.asarray(measurement.t) / _TIME_UNIT[unit], np.asarray(measurement.values)):
            w.writerow([repr(float(tk))] + [repr(float(v)) for v in row])
