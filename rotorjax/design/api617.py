"""API 617 Level I stability screening (log decrement against applied cross-coupled stiffness).

The procedure (API 617 8th ed. 2014, 2.6.5 "Stability analysis", Level I; API RP 684 2nd ed.
2005, section 1.8.5, whose tutorial explains it; Wachel & von Nimitz 1981 for the anticipated
cross-coupling):

1. **Anticipated cross-coupling** of each stage by Wachel's formula

       q_A,i = B C P_i (rho_d / rho_s)_i / (D_i H_i N)

   with ``B = 3`` for centrifugal compressors (``1.5`` for turbines and axial machines, without
   the density ratio), ``C = 9.55`` (SI: ``P`` in W, ``D, H`` in m, ``N`` in rpm, ``q`` in N/m;
   ``C = 63`` in US units: hp, in, klbf/in), ``P`` the rated power of the stage, ``D`` the
   impeller diameter (blade pitch diameter), ``H`` the smaller of the diffuser and the impeller
   discharge width (effective blade height), ``N`` the operating speed. ``Q_A = sum_i q_A,i``.
   ``C P / N = 9.55 P / N`` is the stage torque, so this is Alford's ``q = B T / (D H)``
   (:func:`rotorjax.design.alford_coefficient`) with Wachel's factor ``B``.
2. **Log decrement against Q**: the cross-coupled stiffness ``kxy = q, kyx = -q`` is applied at
   the impeller locations, distributed in proportion to the ``q_A,i``, from 0 to ``10 Q_A``;
   the log decrement of the first forward mode at the maximum continuous speed is computed
   for each value.
3. ``Q_0`` is the applied cross-coupling at which the log decrement reaches zero
   (:func:`rotorjax.design.leakage_threshold`, exact and differentiable), ``delta_A`` the log
   decrement at ``Q_A``.
4. **Criteria** (API 617 2.6.5.8, as implemented by ROSS 3.1 ``Report.stability_level_1``
   for compressors): a Level II analysis is required when ``Q_0 / Q_A < 2``, or when
   ``delta_A < 0.1``, or when ``2 <= Q_0 / Q_A < 10`` and the critical speed ratio
   ``CSR = MCS / N_c1,rigid`` lies in region B of the CSR chart against mean gas density
   (boundary ``2.5`` up to 16.53 kg/m^3, ``2.69 - 0.0115 rho`` up to 60 kg/m^3; above that the
   whole chart is region B). For turbines only ``delta_A < 0.1`` applies.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import jax.numpy as jnp

from ..analysis.linear.modal import modal
from .leakage import add_leakage, leakage_threshold

__all__ = ["wachel_cross_coupling", "csr_boundary", "level1_criteria", "Level1Result", "level1_screening"]

_C_SI = 9.55            # API 617 / API 684 constant for SI units (W, m, rpm -> N/m)


def wachel_cross_coupling(power, speed_rpm, diameter, width, density_ratio=1.0, machine="compressor"):
    """Anticipated cross-coupled stiffness of each stage [N/m] (Wachel; API 617 2.6.5.5).

    Parameters
    ----------
    power : float or sequence
        Rated power of each stage [W].
    speed_rpm : float
        Operating speed ``N`` [rpm] (the formula's own unit).
    diameter, width : float or sequence
        Impeller diameter ``D_c`` and minimum diffuser / impeller discharge width ``H_c`` [m]
        (turbines: blade pitch diameter and effective blade height).
    density_ratio : float or sequence
        Discharge over suction gas density of each stage (compressors; ignored for turbines).
    machine : {'compressor', 'turbine'}
        ``B = 3`` (compressor) or ``1.5`` (turbine, axial machine).

    Returns
    -------
    numpy.ndarray
        ``q_A,i`` [N/m]; ``Q_A`` is their sum.
    """
    if machine not in ("compressor", "turbine"):
        raise ValueError(f"wachel_cross_coupling.machine: 'compressor' or 'turbine', got {machine!r}")
    P, D, H = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (power, diameter, width))
    rho = np.atleast_1d(np.asarray(density_ratio, dtype=float)) if machine == "compressor" else np.ones(1)
    N = float(speed_rpm)
    for name, v in (("power", P), ("diameter", D), ("width", H), ("density_ratio", rho)):
        if not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise ValueError(f"wachel_cross_coupling.{name}: values must be positive and finite, got {v.tolist()}")
    if not (math.isfinite(N) and N > 0):
        raise ValueError(f"wachel_cross_coupling.speed_rpm: must be positive, got {speed_rpm!r}")
    B = 3.0 if machine == "compressor" else 1.5
    P, D, H, rho = np.broadcast_arrays(P, D, H, rho)
    return B * _C_SI * P * rho / (D * H * N)


def csr_boundary(density):
    """Region A/B boundary of the API 617 CSR chart at mean gas density ``density`` [kg/m^3].

    ``2.5`` up to 16.53 kg/m^3, ``2.69 - 0.0115 rho`` up to 60 kg/m^3 (2.0 there), 0 beyond
    (region B only; ROSS 3.1 reads the chart the same way).
    """
    r = float(density)
    if not (math.isfinite(r) and r >= 0):
        raise ValueError(f"csr_boundary.density: must be non-negative [kg/m^3], got {density!r}")
    if r <= 16.53:
        return 2.5
    if r <= 60.0:
        return 2.69 - 0.0115 * r
    return 0.0


def level1_criteria(q0, qa, log_dec_a, csr=None, density=None, machine="compressor"):
    """Decide whether API 617 Level II is required; returns ``(required, reasons)``.

    Parameters
    ----------
    q0, qa : float
        ``Q_0`` and ``Q_A`` [N/m].
    log_dec_a : float
        Log decrement of the first forward mode at ``Q_A``.
    csr, density : float, optional
        Critical speed ratio and mean gas density [kg/m^3] (the region-B check is skipped
        without them).
    machine : {'compressor', 'turbine'}
    """
    reasons = []
    if log_dec_a < 0.1:
        reasons.append(f"log dec at Q_A {log_dec_a:.3g} < 0.1")
    if machine == "compressor":
        ratio = q0 / qa
        if ratio < 2.0:
            reasons.append(f"Q_0/Q_A = {ratio:.3g} < 2")
        elif ratio < 10.0 and csr is not None and density is not None and csr > csr_boundary(density):
            reasons.append(f"2 <= Q_0/Q_A = {ratio:.3g} < 10 and CSR {csr:.3g} in region B "
                           f"(boundary {csr_boundary(density):.3g} at {density:.3g} kg/m^3)")
    return bool(reasons), reasons


@dataclasses.dataclass(frozen=True)
class Level1Result:
    """API 617 Level I screening of one rotor.

    Attributes
    ----------
    q : (n,) applied cross-coupled stiffness [N/m] (0 .. 10 Q_A)
    log_dec : (n,) log decrement of the first forward mode at each ``q``
    q_a, q_0 : float
        Anticipated cross-coupling ``Q_A`` and the value ``Q_0`` of zero log decrement [N/m].
    log_dec_a : float
        Log decrement at ``Q_A``.
    stage_q : (n_stages,) ``q_A,i`` [N/m]
    nodes : tuple of int
        Impeller nodes the cross-coupling is applied at.
    speed : float
        Analysis speed [rad/s].
    csr, density : float or None
    level2_required : bool
    reasons : tuple of str
    """

    q: np.ndarray
    log_dec: np.ndarray
    q_a: float
    q_0: float
    log_dec_a: float
    stage_q: np.ndarray
    nodes: tuple
    speed: float
    csr: float
    density: float
    level2_required: bool
    reasons: tuple

    @property
    def ratio(self):
        """``Q_0 / Q_A``."""
        return self.q_0 / self.q_a

    def table(self):
        lines = [f"API 617 Level I stability screening at {self.speed * 30 / math.pi:.6g} rpm",
                 f"  Q_A (Wachel) = {self.q_a:.6g} N/m  (stages: {', '.join(f'{v:.4g}' for v in self.stage_q)})",
                 f"  Q_0 (log dec = 0) = {self.q_0:.6g} N/m,  Q_0/Q_A = {self.ratio:.4g}",
                 f"  log dec at Q = 0: {self.log_dec[0]:.4g},  at Q_A: {self.log_dec_a:.4g}"]
        if self.csr is not None:
            lines.append(f"  CSR = {self.csr:.4g}" + (f", mean gas density {self.density:.4g} kg/m^3"
                                                     if self.density is not None else ""))
        lines.append("  Level II analysis required: " + ("yes (" + "; ".join(self.reasons) + ")"
                                                         if self.level2_required else "no"))
        return "\n".join(lines)

    def plot(self, ax=None):
        """Log decrement against applied cross-coupling with ``Q_A`` and ``Q_0`` marked."""
        from ..plot.api import plot_level1  # deferred: rotorjax.plot loads matplotlib
        return plot_level1(self.q, self.log_dec, self.q_a, self.q_0, self.log_dec_a, ax=ax)


def _first_forward_log_dec(rotor, speed, n_modes):
    m = modal(rotor, speed, n_modes)
    wd, wr, ok, ld = (np.asarray(a) for a in (m.wd, m.whirl_ratio, m.valid, m.log_dec))
    idx = [j for j in range(wd.size) if ok[j] and wd[j] > 0 and wr[j] > 0]
    if not idx:
        raise ValueError("level1_screening: no forward-whirling mode among the modes computed; raise n_modes")
    return float(ld[idx[0]])


def level1_screening(rotor, speed, nodes, stage_q, n_points=11, csr=None, density=None, machine="compressor",
                     n_modes=None):
    """API 617 Level I screening (module docstring).

    Parameters
    ----------
    rotor : Rotor
        Rotor with its bearings (and, as Level I asks, without seal or impeller coefficients).
    speed : float
        Maximum continuous speed [rad/s].
    nodes : sequence of int
        Impeller (stage) nodes.
    stage_q : sequence of float
        ``q_A,i`` of each stage [N/m], e.g. from :func:`wachel_cross_coupling`.
    n_points : int
        Points of the log-decrement curve from 0 to ``10 Q_A``.
    csr, density : float, optional
        Critical speed ratio (MCS over the first undamped critical speed on rigid supports) and
        mean gas density [kg/m^3] for the region-B criterion.
    machine : {'compressor', 'turbine'}
    n_modes : int, optional
        Modes computed per point (default ``min(12, n_dof)``).

    Returns
    -------
    Level1Result
    """
    nodes = tuple(int(n) for n in nodes)
    sq = np.atleast_1d(np.asarray(stage_q, dtype=float))
    if sq.shape != (len(nodes),):
        raise ValueError(f"level1_screening.stage_q: one value per node ({len(nodes)}), got {sq.shape}")
    if np.any(~np.isfinite(sq)) or np.any(sq <= 0):
        raise ValueError(f"level1_screening.stage_q: values must be positive [N/m], got {sq.tolist()}")
    if int(n_points) < 2:
        raise ValueError(f"level1_screening.n_points: at least 2, got {n_points!r}")
    qa = float(sq.sum())
    model = add_leakage(rotor, nodes, weights=sq / qa)       # q at node i = (q_A,i / Q_A) Q
    nm = min(12, rotor.n_dof) if n_modes is None else int(n_modes)
    q = np.linspace(0.0, 10.0 * qa, int(n_points))
    ld = np.array([_first_forward_log_dec(model.at(jnp.asarray(v)), float(speed), nm) for v in q])
    ld_a = _first_forward_log_dec(model.at(jnp.asarray(qa)), float(speed), nm)
    q0 = float(leakage_threshold(model, float(speed), q_guess=qa))
    req, why = level1_criteria(q0, qa, ld_a, csr, density, machine)
    return Level1Result(q=q, log_dec=ld, q_a=qa, q_0=q0, log_dec_a=ld_a, stage_q=sq, nodes=nodes,
                        speed=float(speed), csr=None if csr is None else float(csr),
                        density=None if density is None else float(density), level2_required=req,
                        reasons=tuple(why))
