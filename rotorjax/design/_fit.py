"""Least-squares bearing identification machinery shared by the unbalance and the orbit fits
(private): coefficient names and scaling, probes, Levenberg-Marquardt/optax solve, covariance and
the :class:`IdentificationResult`."""
from __future__ import annotations

import dataclasses
import time

import numpy as np
import jax
import jax.numpy as jnp

from .._results import RESULTS, HasResult, check_result
from ..io.measurements import parse_probe
from ..progress import as_progress

__all__ = ["COEFFS", "DIRECT", "IdentificationResult", "parse_probe", "probe_index", "check_bearings", "scaled_start",
           "physical", "with_coefficients", "solve_least_squares", "covariance", "make_result"]


COEFFS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


DIRECT = ("kxx", "kyy", "cxx", "cyy")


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


def probe_index(rotor, probes):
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
        if c in DIRECT and v <= 0:
            raise ValueError(f"{where}.start: direct coefficient {c} of bearing {b} must start "
                             f"positive, got {v}")
        # scale of the coefficient: its own size, or that of the bearing's direct terms for a zero cross term
        kind = c[0]
        scale = abs(v) if v != 0 else max(abs(float(start.get((b, kind + 'xx'), getattr(brg, kind + 'xx')))), 1.0)
        ref.append(scale)
        x0.append(np.log(v / scale) if c in DIRECT else v / scale)
    direct = np.asarray([c in DIRECT for _, c in names])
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
