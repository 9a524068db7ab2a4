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
from .._results import RESULTS, HasResult, check_result
from ..analysis.linear.forced import unbalance_response
from ..progress import as_progress
from ..units import to_rads

__all__ = ["UnbalanceMeasurement", "IdentificationResult", "identify_bearings", "read_unbalance_csv",
           "write_unbalance_csv"]

COEFFS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")
_DIRECT = ("kxx", "kyy", "cxx", "cyy")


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


@dataclasses.dataclass(frozen=True)
class IdentificationResult(HasResult):
    """Identified bearing coefficients.

    Attributes
    ----------
    coefficients : dict {(bearing, name): value}
    std : dict {(bearing, name): standard deviation} from the covariance
    covariance : (p, p) array, physical units, in the order of ``names``
    names : tuple of (bearing, name)
    rotor : Rotor with the identified coefficients
    cost : final 1/2 sum of squared weighted residuals
    iterations, wall_time : solver iterations and seconds
    residual_rms : RMS of the unweighted residuals [m]
    result : :data:`rotorjax.RESULTS` code: ``successful``, ``max_iterations_reached`` (Levenberg-Marquardt
        stopped on its iteration budget) or ``nonfinite`` (NaN/inf cost or coefficients)
    """

    coefficients: dict
    std: dict
    covariance: np.ndarray
    names: tuple
    rotor: object
    cost: float
    iterations: int
    wall_time: float
    residual_rms: float
    result: int = 0

    def table(self):
        """A text table of the estimates and their standard deviations."""
        lines = [f"{'bearing':>7} {'coef':>5} {'estimate':>14} {'std':>12}"]
        for k in self.names:
            lines.append(f"{k[0]:7d} {k[1]:>5} {self.coefficients[k]:14.6g} {self.std[k]:12.3g}")
        return "\n".join(lines)


def parse_probe(where, p):
    """``(node, dof)`` of one probe entry, ``dof`` in 'x', 'y'; ValueError naming ``where`` otherwise."""
    try:
        node, dof = p
    except (TypeError, ValueError):
        raise ValueError(f"{where}: entries must be (node, dof) pairs, got {p!r}") from None
    if dof not in ("x", "y"):
        raise ValueError(f"{where}: dof must be 'x' or 'y', got {dof!r} (probe {p!r})")
    return node, dof


def _probe_index(rotor, probes):
    out = []
    for p in probes:
        node, dof = parse_probe("probes", p)
        if not (isinstance(node, (int, np.integer)) and 0 <= node < rotor.n_nodes):
            raise ValueError(f"probes: probe at node {node!r} does not exist (nodes 0..{rotor.n_nodes - 1})")
        out.append(rotor.dof_index(int(node), dof))
    return np.asarray(out)


def check_bearings(rotor, bearings, coefficients, where):
    """Validate the bearings and coefficient names to fit; returns the ``(bearing, name)`` tuple."""
    nb = rotor.n_bearings
    for b in bearings:
        if not 0 <= b < nb:
            raise ValueError(f"{where}.bearings: bearing {b} does not exist (rotor has {nb})")
    for c in coefficients:
        if c not in COEFFS:
            raise ValueError(f"{where}.coefficients: unknown coefficient {c!r}; use {COEFFS}")
    return tuple((int(b), c) for b in bearings for c in coefficients)


def scaled_start(rotor, names, start, where):
    """Scaled starting parameters ``x0``, reference values ``ref`` and the direct-coefficient mask.

    Direct coefficients are ``x = log(c / ref)`` (positive: the bounds of the problem), cross coefficients
    ``x = c / ref``; ``ref`` is the start value, or for a zero cross term the bearing's direct term of the
    same kind (module docstring).
    """
    start = dict(start or {})
    x0, ref = [], []
    for b, c in names:
        brg = rotor.bearing(b)
        v = float(start.get((b, c), np.asarray(getattr(brg, c))))
        if brg.speeds is not None or np.ndim(getattr(brg, c)):
            raise ValueError(f"{where}: bearing {b} is tabulated; identify constant coefficients")
        if c in _DIRECT and v <= 0:
            raise ValueError(f"{where}.start: direct coefficient {c} of bearing {b} must start "
                             f"positive, got {v}")
        # scale of the coefficient: its own size, or that of the bearing's direct terms for a zero cross term
        kind = c[0]
        scale = abs(v) if v != 0 else max(abs(float(start.get((b, kind + 'xx'), getattr(brg, kind + 'xx')))), 1.0)
        ref.append(scale)
        x0.append(np.log(v / scale) if c in _DIRECT else v / scale)
    direct = np.asarray([c in _DIRECT for _, c in names])
    return np.asarray(x0, dtype=float), np.asarray(ref), direct


def physical(x, direct, ref):
    """Physical coefficients from the scaled parameters ``x`` (traceable)."""
    return jnp.where(jnp.asarray(direct), jnp.exp(x), x) * ref


def with_coefficients(rotor, names, values):
    """``rotor`` with the coefficients ``names`` set to ``values`` (traceable)."""
    r = rotor
    for (b, c), v in zip(names, values):
        r = r.with_bearing(b, **{c: v})
    return r


def solve_least_squares(res_f, jac_f, loss_f, x, method, max_iter, optimizer, tol, where, progress=None):
    """Minimise ``1/2 |r(x)|^2``; returns ``(x, r, cost, iterations, result code)``.

    ``res_f``, ``jac_f`` (for ``'lm'``) and ``loss_f`` (for ``'optax'``) are compiled once by the caller.
    Levenberg-Marquardt: Gauss-Newton steps ``(J^T J + lam diag(J^T J)) dx = -J^T r`` with Marquardt's
    scaling, ``lam`` divided by 10 after an accepted step and multiplied by 10 after a rejected one
    (Nocedal & Wright 2006 section 10.3; Marquardt 1963).
    """
    it, code = 0, RESULTS.successful
    bar = as_progress(progress).start(max_iter, where)
    if method == "lm":
        code = RESULTS.max_iterations_reached
        lam = 1e-3
        r0 = res_f(x)
        cost = 0.5 * float(r0 @ r0)
        for it in range(1, max_iter + 1):
            J = jac_f(x)
            JtJ, g = J.T @ J, J.T @ r0
            bar.set(it - 1, loss=cost, grad_norm=float(jnp.linalg.norm(g)))
            D = jnp.diag(jnp.diag(JtJ))
            improved = False
            for _ in range(20):
                step = -jnp.linalg.solve(JtJ + lam * D, g)
                x_new = x + step
                r_new = res_f(x_new)
                c_new = 0.5 * float(r_new @ r_new)
                if np.isfinite(c_new) and c_new < cost:
                    improved = True
                    break
                lam *= 10.0
            if not improved:
                code = RESULTS.successful     # no descent left: a (local) minimum
                break
            rel = (cost - c_new) / max(cost, 1e-300)
            x, r0, cost = x_new, r_new, c_new
            lam = max(lam / 10.0, 1e-12)
            if rel < tol or float(jnp.max(jnp.abs(step))) < 1e-12:
                code = RESULTS.successful
                break
    elif method == "optax":
        import optax
        opt = optimizer or optax.adam(1e-2)
        vg = jax.jit(jax.value_and_grad(loss_f))
        state = opt.init(x)
        for it in range(1, max_iter + 1):
            v, g = vg(x)
            bar.set(it - 1, loss=float(v), grad_norm=float(jnp.linalg.norm(g)))
            upd, state = opt.update(g, state, x)
            x = optax.apply_updates(x, upd)
        r0 = res_f(x)
        cost = float(loss_f(x))
    else:
        bar.close()
        raise ValueError(f"{where}.method: use 'lm' or 'optax', got {method!r}")
    bar.set(it, loss=cost)
    bar.close()
    if not (np.isfinite(cost) and np.all(np.isfinite(np.asarray(x)))):
        code = RESULTS.nonfinite
    return x, r0, cost, it, code


def covariance(J, r, known_sigma, x, direct, ref):
    """Covariance of the physical coefficients: ``s^2 (J^T J)^-1`` mapped by the chain rule.

    ``s^2 = 1`` when the residuals are weighted by the known noise level, else the residual variance
    ``|r|^2 / (n - p)`` (Gauss-Newton approximation of the Hessian; Nocedal & Wright 2006 section 10.3).
    """
    J, r = np.asarray(J), np.asarray(r)
    n, p = J.shape
    s2 = 1.0 if known_sigma else float(r @ r) / max(n - p, 1)
    cov_x = s2 * np.linalg.pinv(J.T @ J)
    dpdx = np.where(direct, np.exp(np.asarray(x)), 1.0) * ref          # d physical / d x (diagonal)
    return cov_x * dpdx[:, None] * dpdx[None, :]


def make_result(rotor, names, x, direct, ref, J, r, weights, known_sigma, cost, it, t0, code=0, throw=True,
                where="identify_bearings"):
    """The :class:`IdentificationResult` at the optimum ``x`` (``weights``: the ``sigma`` of each residual).

    ``throw=True`` raises :class:`rotorjax.ResultError` unless ``code`` is successful.
    """
    check_result(code, where, when=f"after {it} iterations, cost {float(cost):.6g}", throw=throw)
    cov = covariance(J, r, known_sigma, x, direct, ref)
    pv = np.asarray(physical(x, direct, ref))
    rms = float(np.sqrt(np.mean((np.asarray(r) * weights) ** 2)))          # unweighted residual rms
    return IdentificationResult(
        coefficients={k: float(v) for k, v in zip(names, pv)}, std={k: float(np.sqrt(cov[i, i])) for i, k in
                                                                    enumerate(names)},
        covariance=cov, names=names, rotor=with_coefficients(rotor, names, physical(x, direct, ref)),
        cost=float(cost), iterations=it, wall_time=time.perf_counter() - t0, residual_rms=rms, result=int(code))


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
    from .identify_orbit import OrbitMeasurement, identify_bearings_orbit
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
        idx = _probe_index(rotor, m.probes)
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
    from ..units import from_rads
    head = [f"speed[{unit}]"] + [f"{d}@{n}.{p}" for n, d in measurement.probes for p in ("re", "im")]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for s, row in zip(np.asarray(measurement.speeds), np.asarray(measurement.values)):
            w.writerow([repr(float(from_rads(s, unit)))] + [repr(float(v)) for z in row for v in (z.real, z.imag)])
