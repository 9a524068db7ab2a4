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

import dataclasses
import time

import numpy as np
import jax
import jax.numpy as jnp

from .._config import require_x64
from ..analysis.time.ports import gravity_load, gravity_vector, load_vector
from ..analysis.time.transient import ConstantSpeed, Forcing, InitialState, Newmark, SaveAt, transient
from ..model.assembly import assemble
from ..io.csv import read_orbit_csv, write_orbit_csv
from ..io.measurements import OrbitMeasurement
from ._fit import (COEFFS, probe_index, check_bearings, make_result, physical, scaled_start,
                   solve_least_squares, with_coefficients)

__all__ = ["OrbitMeasurement", "identify_bearings_orbit", "orbit_residuals", "read_orbit_csv", "write_orbit_csv"]

INITIAL = ("rest", "equilibrium")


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
        res = transient(rotor, t, speed=ConstantSpeed(w), forcing=Forcing(unbalances=unb, gravity=g, loads=f),
                        solver=Newmark(substeps=substeps), saveat=SaveAt(probes=probes), initial=InitialState(q=q0))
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


