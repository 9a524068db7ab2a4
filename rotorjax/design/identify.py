"""Identification of bearing coefficients from measured unbalance responses.

Given a rotor model whose bearings are unknown and measured synchronous responses
(complex amplitudes at probes, at several speeds, for one or more unbalance load
cases), find the 8 coefficients of chosen bearings that make the model reproduce
the measurements, by weighted least squares

    min_theta  1/2 sum |(H_model(theta) - H_measured) / sigma|^2

with theta the scaled parameters: direct coefficients (kxx, kyy, cxx, cyy) as
``log(c / c_ref)`` so that they stay positive (the bounds of the problem), cross
coefficients as ``c / c_ref``.  The model response is
:func:`rotorjax.unbalance_response` (thesis 000 eq. 3.64-3.65), differentiated by
``jax.jacfwd``.  Solvers: Levenberg-Marquardt (default; Gauss-Newton with a
Marquardt-scaled damping, Nocedal & Wright 2006 section 10.3) or any optax
optimiser on the same loss.  The covariance of the estimate is
``s^2 (J^T J)^-1`` at the optimum (``s^2`` the residual variance, or 1 when
``sigma`` is the known noise level), mapped to physical units by the chain rule.
The scaling, solvers and covariance (:func:`scaled_start`, :func:`solve_least_squares`,
:func:`covariance`) are shared with the time-domain fit of measured orbits,
:mod:`rotorjax.design.identify_orbit`, to which :func:`identify_bearings` hands
:class:`~rotorjax.design.identify_orbit.OrbitMeasurement` data.

Measurement files (:func:`read_unbalance_csv`): a header row, then one row per
speed::

    speed[rpm], x@3.re, x@3.im, y@3.re, y@3.im, ...

The first column names its unit (``speed[rad/s]``, ``speed[rpm]`` or
``speed[Hz]``); the others are ``<dof>@<node>.re`` / ``.im`` pairs, in metres.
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
from ..analysis.linear.forced import unbalance_response
from ..units import from_rads, to_rads
from ._fit import (COEFFS, IdentificationResult, check_bearings, make_result, physical, probe_index, scaled_start,
                   solve_least_squares, with_coefficients)
from .identify_orbit import OrbitMeasurement, identify_bearings_orbit

__all__ = ["UnbalanceMeasurement", "IdentificationResult", "identify_bearings", "read_unbalance_csv",
           "write_unbalance_csv"]


@dataclasses.dataclass(frozen=True)
class UnbalanceMeasurement:
    """Measured synchronous responses of one unbalance load case.

    Attributes
    ----------
    speeds : (n_speeds,) [rad/s]
    unbalances : sequence of Unbalance
        The known unbalance of this run.
    probes : tuple of (node, dof)
        Probe locations, ``dof`` in ``'x', 'y'``.
    values : (n_speeds, n_probes) complex amplitudes [m] (motion ``Re(A e^{i W t})``).
    sigma : float or array, optional
        Standard deviation of the noise on each real and imaginary part [m];
        None: estimated from the residual.
    """

    speeds: np.ndarray
    unbalances: tuple
    probes: tuple
    values: np.ndarray
    sigma: object = None


def identify_bearings(rotor, measurements, bearings=(0,), coefficients=COEFFS, start=None, method="lm",
                      max_iter=50, optimizer=None, tol=1e-12, progress=None, throw=True, **orbit_options):
    """Fit bearing coefficients to measured unbalance responses.

    Parameters
    ----------
    rotor : Rotor
        The model; its current coefficients of the fitted bearings are the start unless ``start``.
    measurements : sequence of UnbalanceMeasurement
        One per load case (two or more independent load cases make all 8 coefficients per bearing
        identifiable). A sequence of :class:`rotorjax.design.identify_orbit.OrbitMeasurement` (time
        samples) is passed on to :func:`rotorjax.design.identify_orbit.identify_bearings_orbit`, with
        ``orbit_options`` (``substeps``, ``initial``).
    bearings : sequence of int
        Bearings to identify (constant coefficients).
    coefficients : sequence of str
        Which of the 8 coefficients to fit (others stay as in ``rotor``).
    start : dict {(bearing, name): value}, optional
        Starting values.
    method : {'lm', 'optax'}
        Levenberg-Marquardt, or an optax optimiser (``optimizer``, default Adam) on the loss.
    max_iter : int
    optimizer : optax.GradientTransformation, optional
    tol : float
        Relative reduction of the cost below which LM stops.
    progress : None, True, 'text', 'tqdm' or a :mod:`rotorjax.progress` meter
        Report the iterations (cost and gradient norm; default None: silent).
    throw : bool
        Raise :class:`rotorjax.ResultError` when the fit did not converge (``result`` not successful);
        ``False`` returns the result with its ``result`` code.

    Returns
    -------
    IdentificationResult
    """
    require_x64()
    kinds = {isinstance(m, OrbitMeasurement) for m in measurements or ()}
    if kinds == {True}:
        return identify_bearings_orbit(rotor, measurements, bearings, coefficients, start, method, max_iter,
                                       optimizer, tol, progress=progress, throw=throw, **orbit_options)
    if True in kinds:
        raise ValueError("identify_bearings.measurements: fit either UnbalanceMeasurement or OrbitMeasurement "
                         "data, not a mix")
    if orbit_options:
        raise TypeError(f"identify_bearings: unexpected arguments {sorted(orbit_options)} (only for "
                        "OrbitMeasurement data)")
    t0 = time.perf_counter()
    names = check_bearings(rotor, bearings, coefficients, "identify_bearings")
    if not measurements:
        raise ValueError("identify_bearings.measurements: give at least one measurement")
    x0, ref, direct = scaled_start(rotor, names, start, "identify_bearings")
    cases = []
    for m in measurements:
        idx = probe_index(rotor, m.probes)
        vals = np.asarray(m.values)
        sp = np.asarray(m.speeds, dtype=float)
        if vals.shape != (sp.size, len(m.probes)):
            raise ValueError(f"identify_bearings.measurements: values of shape {vals.shape} do not match "
                             f"{sp.size} speeds x {len(m.probes)} probes")
        # without a noise level, weight by the RMS amplitude of the case: dimensionless residuals (the
        # covariance then uses the residual variance, so this choice does not change it)
        sig = (np.sqrt(np.mean(np.abs(vals) ** 2)) * np.ones(vals.shape) if m.sigma is None
               else np.broadcast_to(np.asarray(m.sigma, float), vals.shape))
        cases.append((jnp.asarray(sp), tuple(m.unbalances), idx, jnp.asarray(vals), jnp.asarray(sig)))
    known_sigma = all(m.sigma is not None for m in measurements)

    def residual(x):
        r = with_coefficients(rotor, names, physical(x, direct, ref))
        out = []
        for sp, ub, idx, vals, sig in cases:
            H = unbalance_response(r, sp, list(ub)).response[:, idx]
            d = (H - vals) / sig
            out += [jnp.real(d).ravel(), jnp.imag(d).ravel()]
        return jnp.concatenate(out)

    res_f = jax.jit(residual)
    jac_f = jax.jit(jax.jacfwd(residual))
    loss_f = jax.jit(lambda x: 0.5 * jnp.sum(residual(x) ** 2))
    x, r0, cost, it, code = solve_least_squares(res_f, jac_f, loss_f, jnp.asarray(x0, dtype=float), method,
                                                max_iter, optimizer, tol, "identify_bearings", progress)
    sig_all = np.concatenate([np.concatenate([np.broadcast_to(np.asarray(c[4]), c[3].shape).ravel()] * 2)
                              for c in cases])
    return make_result(rotor, names, x, direct, ref, jac_f(x), r0, sig_all, known_sigma, cost, it, t0, code, throw)


_COL = re.compile(r"^(x|y)@(\d+)\.(re|im)$")
_SPEED = re.compile(r"^speed\[(rad/s|rpm|hz)\]$", re.IGNORECASE)


def read_unbalance_csv(path, unbalances, sigma=None):
    """Read a measured unbalance response (layout in the module docstring).

    Parameters
    ----------
    path : str or path
    unbalances : sequence of Unbalance
        The unbalance of the run.
    sigma : float, optional
        Noise level [m].

    Returns
    -------
    UnbalanceMeasurement

    Raises
    ------
    ValueError
        Missing or malformed columns (naming them), a probe with only one of .re / .im, a speed column
        without a unit, non-numeric values.
    """
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    if not rows:
        raise ValueError(f"{path}: empty file")
    head = [h.strip() for h in rows[0]]
    m = _SPEED.match(head[0])
    if not m:
        raise ValueError(f"{path}: first column must be 'speed[rad/s]', 'speed[rpm]' or 'speed[Hz]' "
                         f"(the unit must be stated), got {head[0]!r}")
    unit = m.group(1)
    probes, cols = [], {}
    for j, h in enumerate(head[1:], start=1):
        mm = _COL.match(h)
        if not mm:
            raise ValueError(f"{path}: column {j + 1} {h!r} is not of the form '<x|y>@<node>.<re|im>'")
        key = (int(mm.group(2)), mm.group(1))
        cols.setdefault(key, {})[mm.group(3)] = j
        if key not in probes:
            probes.append(key)
    for key in probes:
        for part in ("re", "im"):
            if part not in cols[key]:
                raise ValueError(f"{path}: missing column '{key[1]}@{key[0]}.{part}'")
    if not probes:
        raise ValueError(f"{path}: no probe columns")
    try:
        data = np.asarray([[float(c) for c in r] for r in rows[1:]], dtype=float)
    except ValueError as e:
        raise ValueError(f"{path}: non-numeric value ({e})") from None
    if data.ndim != 2 or data.shape[1] != len(head):
        raise ValueError(f"{path}: every row needs {len(head)} values")
    speeds = to_rads(data[:, 0], unit)
    vals = np.stack([data[:, cols[k]["re"]] + 1j * data[:, cols[k]["im"]] for k in probes], axis=1)
    return UnbalanceMeasurement(speeds=speeds, unbalances=tuple(unbalances), probes=tuple(probes), values=vals,
                                sigma=sigma)


def write_unbalance_csv(path, measurement, unit="rpm"):
    """Write an :class:`UnbalanceMeasurement` in the layout read by :func:`read_unbalance_csv`."""
    head = [f"speed[{unit}]"] + [f"{d}@{n}.{p}" for n, d in measurement.probes for p in ("re", "im")]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for s, row in zip(np.asarray(measurement.speeds), np.asarray(measurement.values)):
            w.writerow([repr(float(from_rads(s, unit)))] + [repr(float(v)) for z in row for v in (z.real, z.imag)])
