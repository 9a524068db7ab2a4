"""Identification of bearing coefficients from measured unbalance responses.

Given a rotor model whose bearings are unknown and measured synchronous responses
(complex amplitudes at probes, at several speeds, for one or more unbalance load
cases), find the 8 coefficients of chosen bearings that make the model reproduce
the measurements, by weighted least squares

    min_theta  1/2 sum |(H_model(theta) - H_measured) / sigma|^2

with theta the scaled parameters: direct coefficients (kxx, kyy, cxx, cyy) as
``log(c / c_ref)`` so that they stay positive (the bounds of the problem), cross
coefficients as ``c / c_ref``.  The model response is
:func:`rotorjax.unbalance_response` (Hassan 2000 eq. 3.64-3.65), differentiated by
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

import time

import numpy as np
import jax
import jax.numpy as jnp

from .._config import require_x64
from ..analysis.linear.forced import unbalance_response
from ..io.csv import read_unbalance_csv, write_unbalance_csv
from ..io.measurements import UnbalanceMeasurement
from ._fit import (COEFFS, IdentificationResult, check_bearings, make_result, physical, probe_index, scaled_start,
                   solve_least_squares, with_coefficients)
from .identify_orbit import OrbitMeasurement, identify_bearings_orbit

__all__ = ["UnbalanceMeasurement", "IdentificationResult", "identify_bearings", "read_unbalance_csv",
           "write_unbalance_csv"]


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


