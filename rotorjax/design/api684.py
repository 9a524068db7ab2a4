"""API 684 / API 617 unbalance response checks: standard unbalance, separation margins, close clearances.

The rules (API 617 8th ed. 2014, section 2.6.2, "Unbalance response analysis"; API RP 684 2nd ed.
2005, section 2.8, whose tutorial material explains them):

* **Standard unbalance** ``U = 4 W / N`` with ``U`` in oz-in, ``W`` in lb, ``N`` the maximum
  continuous speed in rpm (API 617 eq. 2-1; the SI form is ``U = 6350 W / N`` with ``U`` in
  g mm and ``W`` in kg). It is placed at the location of maximum deflection of the mode being
  excited (API 617 2.6.2.7 / API 684 Table 2-6), with ``W`` the journal static weight load
  (the sum of both journals, i.e. the rotor weight for a rotor on two bearings, for a
  between-bearings first mode).
* **Amplification factor** ``AF = N_c1 / (N_2 - N_1)`` (half-power method, API 684 Fig. 2-40);
  computed by :func:`rotorjax.peaks`.
* **Required separation margin** (API 617 2.6.2.10): none for ``AF < 2.5``; otherwise
  ``SM = min(16, 17 (1 - 1 / (AF - 1.5)))`` [%] for a critical speed below the operating range
  and ``SM = min(26, 10 + 17 (1 - 1 / (AF - 1.5)))`` [%] for one above it.
* **Close clearances** (API 617 2.6.2.11): the peak-to-peak response at each close-clearance
  location over the speed range shall not exceed 75 % of the minimum design diametral running
  clearance.

SI inside: speeds in rad/s, masses in kg, unbalance in kg m, lengths in m; the report tables
print rpm and micrometres.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .._deprecate import renamed
from ..analysis.linear.modal import modal
from ..analysis.linear.unbalance import Unbalance, api684_required_margin, peaks
from ..units import from_rads

__all__ = ["standard_unbalance", "required_margin", "unbalance_placement", "standard_unbalances", "ClearanceCheck", "API684Report",
           "api684_report", "CLEARANCE_FRACTION"]

CLEARANCE_FRACTION = 0.75          # API 617 2.6.2.11: response <= 75 % of the diametral clearance


def standard_unbalance(weight, speed):
    """API 617 standard unbalance ``U = 6350 W / N`` [g mm] (``4 W / N`` oz-in), returned in kg m.

    Parameters
    ----------
    weight : float
        Journal static weight load ``W`` [kg] (mass, as the SI form of the rule uses).
    speed : float
        Maximum continuous speed ``N`` [rad/s].

    Returns
    -------
    float
        ``m e`` [kg m] (``6350 W / N_rpm`` g mm = ``6.35e-3 W / N_rpm`` kg m).
    """
    w, n = float(weight), float(from_rads(float(speed), "rpm"))
    if not (math.isfinite(w) and w > 0):
        raise ValueError(f"standard_unbalance.weight: must be a positive mass in kg, got {weight!r}")
    if not (math.isfinite(n) and n > 0):
        raise ValueError(f"standard_unbalance.speed: must be a positive speed in rad/s, got {speed!r}")
    return 6350.0 * w / n * 1e-6


def required_margin(af, side="below"):
    """Separation margin [%] that API 617 2.6.2.10 requires for a mode of amplification factor ``af``.

    Parameters
    ----------
    af : float or None
    side : {'below', 'above'}
        Whether the critical speed lies below the minimum operating speed or above the maximum
        continuous speed.

    Returns
    -------
    float or None
        0 for ``af < 2.5`` (critically damped); ``min(16, 17 (1 - 1/(AF - 1.5)))`` below,
        ``min(26, 10 + 17 (1 - 1/(AF - 1.5)))`` above; None when ``af`` is unknown.
    """
    if af is not None and not math.isfinite(af):
        return None
    return api684_required_margin(af, side)


def _node_translation(modal_result, rotor, j):
    """|x| + |y| amplitude of mode ``j`` at every node (zeros at fixed DOFs)."""
    shape = np.asarray(modal_result.modes)[:, j]
    amp = np.zeros(rotor.n_nodes)
    for n in range(rotor.n_nodes):
        for d in ("x", "y"):
            try:
                amp[n] += abs(shape[rotor.dof_index(n, d)])
            except ValueError:                    # a fixed DOF
                pass
    return amp


def unbalance_placement(rotor, modal_result, max_speed, modes=(0,), weight=None):
    """API 684 standard unbalances, one per mode, at the node of its maximum deflection.

    Parameters
    ----------
    rotor : Rotor
    modal_result : ModalResult
        Modes (e.g. :func:`rotorjax.modal` at ``max_speed``) whose shapes locate the unbalances.
    max_speed : float
        Maximum continuous speed [rad/s] (the ``N`` of the rule).
    modes : sequence of int
        Mode indices of ``modal_result`` to excite.
    weight : float, optional
        Journal static weight load [kg]; default the rotor mass (both journals of a
        rotor on two bearings).

    Returns
    -------
    list of Unbalance
        Phase 0, amount :func:`standard_unbalance`. (API 684 places two unbalances 180 degrees
        apart at the two antinodes for a second bending mode; here one at the largest antinode.)
    """
    w = float(rotor.mass) if weight is None else float(weight)
    u = standard_unbalance(w, max_speed)
    out = []
    for j in modes:
        amp = _node_translation(modal_result, rotor, int(j))
        out.append(Unbalance(node=int(np.argmax(amp)), amount=u, phase=0.0))
    return out


def standard_unbalances(rotor, max_speed, n_modes=1, weight=None):
    """API 684 standard unbalances for the ``n_modes`` lowest forward modes at ``max_speed`` [rad/s].

    :func:`rotorjax.modal` at ``max_speed``, then :func:`unbalance_placement` on its lowest
    forward-whirling modes with a non-zero frequency.

    Returns
    -------
    list of Unbalance
    """
    m = modal(rotor, float(max_speed), min(4 * int(n_modes) + 4, rotor.n_dof))
    wd, wh, ok = np.asarray(m.wd), np.asarray(m.whirl), np.asarray(m.valid)
    fwd = [j for j in range(wd.size) if wh[j] >= 0 and ok[j] and wd[j] > 0][:int(n_modes)]
    return unbalance_placement(rotor, m, max_speed, modes=fwd or [0], weight=weight)


@dataclasses.dataclass(frozen=True)
class ClearanceCheck:
    """Close-clearance check at one location (API 617 2.6.2.11).

    Attributes
    ----------
    node : int
    clearance : float
        Minimum design diametral running clearance [m].
    response : float
        Largest peak-to-peak response over the speed range (``2 x`` major semi-axis, the larger of the
        grid maximum and the refined peaks of :func:`rotorjax.peaks`) [m].
    speed : float
        Speed of that largest response [rad/s].
    limit : float
        ``0.75 x clearance`` [m].
    """

    node: int
    clearance: float
    response: float
    speed: float
    limit: float

    @property
    def ok(self):
        return self.response <= self.limit


@dataclasses.dataclass(frozen=True)
class API684Report:
    """Peaks with separation margins and the close-clearance checks of one unbalance run.

    Attributes
    ----------
    node : int
        Node whose response the peaks were read at.
    operating : (lo, hi)
        Operating speed range [rad/s].
    peaks : list of (Peak, side, required)
        Each response peak, ``'below'`` / ``'above'`` / ``'inside'`` the range and the required
        margin [%] (:func:`required_margin`).
    clearances : list of ClearanceCheck
    """

    node: int
    operating: tuple
    peaks: list
    clearances: list

    @property
    def ok(self):
        """True when every margin and clearance check passes (peaks without AF count as failing)."""
        for p, side, req in self.peaks:
            if side == "inside" or req is None or p.margin is None or p.margin < req:
                return False
        return all(c.ok for c in self.clearances)

    def table(self, speed_unit="rpm", *, unit=None):
        """A text table: peaks (speed, amplitude pk-pk, AF, SM, required SM, pass) and clearances."""
        speed_unit = renamed("API684Report.table", "unit", unit, "speed_unit", speed_unit)
        lo, hi = (float(from_rads(v, speed_unit)) for v in self.operating)
        rows = [f"API 684 unbalance response at node {self.node}, operating range {lo:.6g} - {hi:.6g} {speed_unit}",
                f"{'peak [' + speed_unit + ']':>14} {'amp [um pp]':>12} {'AF':>8} {'side':>7} {'SM [%]':>8} "
                f"{'req. SM [%]':>11} {'pass':>5}"]
        for p, side, req in self.peaks:
            af = "-" if p.af is None else f"{p.af:.3g}"
            sm = "-" if p.margin is None else f"{p.margin:.3g}"
            rq = "-" if req is None else f"{req:.3g}"
            ok = "-" if side == "inside" or req is None else ("yes" if p.margin >= req else "NO")
            if side == "inside":
                ok = "NO"
            rows.append(f"{float(from_rads(p.speed, speed_unit)):14.6g} {2e6 * p.amplitude:12.4g} {af:>8} {side:>7} "
                        f"{sm:>8} {rq:>11} {ok:>5}")
        if not self.peaks:
            rows.append("  (no response peak in the speed range)")
        if self.clearances:
            rows.append(f"{'clearance node':>14} {'clear. [um]':>12} {'75% [um]':>9} {'max pp [um]':>12} "
                        f"{'at [' + speed_unit + ']':>12} {'pass':>5}")
            for c in self.clearances:
                rows.append(f"{c.node:14d} {1e6 * c.clearance:12.4g} {1e6 * c.limit:9.4g} {1e6 * c.response:12.4g} "
                            f"{float(from_rads(c.speed, speed_unit)):12.6g} {'yes' if c.ok else 'NO':>5}")
        return "\n".join(rows)


def api684_report(result, node, operating, clearances=None, dof="major"):
    """API 684 checks of an unbalance response.

    Parameters
    ----------
    result : ForcedResponse
        From :func:`rotorjax.unbalance_response` (the speed range of the analysis, API 617
        asks for 0 to 125 % of the trip speed).
    node : int
        Node whose Bode curve gives the peaks (e.g. a probe location).
    operating : (lo, hi)
        Minimum operating and maximum continuous speed [rad/s].
    clearances : dict {node: diametral clearance [m]}, optional
        Close-clearance locations (seals, probes) and their minimum diametral running clearance.
    dof : str
        Amplitude measure of the peaks (see :func:`rotorjax.peaks`; ``'major'`` by default).

    Returns
    -------
    API684Report
        Amplitudes are zero-to-peak semi-axes in :class:`~rotorjax.Peak`; the tables print
        peak-to-peak (twice).
    """
    lo, hi = (float(v) for v in operating)
    found = peaks(result, node, dof, operating=(lo, hi))
    rows = []
    for p in found:
        side = "below" if p.speed < lo else ("above" if p.speed > hi else "inside")
        rows.append((p, side, None if side == "inside" else required_margin(p.af, side)))
    checks = []
    x = np.asarray(result.x_axis, dtype=float)
    for n, c in (clearances or {}).items():
        c = float(c)
        if not (math.isfinite(c) and c > 0):
            raise ValueError(f"api684_report.clearances: node {n}: clearance must be positive [m], got {c!r}")
        pp = 2.0 * np.asarray(result.amplitude(int(n), "major"), dtype=float)
        i = int(np.nanargmax(pp))
        top, at = float(pp[i]), float(x[i])
        for p in peaks(result, int(n), "major"):       # a sharp resonance peaks between grid points
            if 2.0 * p.amplitude > top:
                top, at = 2.0 * p.amplitude, p.speed
        checks.append(ClearanceCheck(node=int(n), clearance=c, response=top, speed=at,
                                     limit=CLEARANCE_FRACTION * c))
    return API684Report(node=int(node), operating=(lo, hi), peaks=rows, clearances=checks)
