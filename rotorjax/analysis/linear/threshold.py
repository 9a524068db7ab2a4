"""Stability threshold: the first speed at which a tracked mode's real part crosses zero
(Hassan 2000 section 5.2.1, Table 5.3), bracketed on a Campbell grid and refined by safeguarded Newton."""
from __future__ import annotations

import dataclasses

import numpy as np

from ..._config import require_x64
from ..._results import RESULTS, HasResult, check_result
from ..._validate import grid
from .crossing import check_same_rotor, solve_brackets
from ._modes import STABILITY_TOL
from .campbell import campbell

__all__ = ["ThresholdResult", "stability_threshold"]

_UNSTABLE_TOL = STABILITY_TOL     # one tolerance (rotorjax.analysis.linear._modes.unstable_mask)


_THRESHOLD_RESULT = {"threshold": RESULTS.successful, "stable": RESULTS.no_root_in_range,
                     "unstable_at_start": RESULTS.unstable_at_start}


@dataclasses.dataclass(frozen=True)
class ThresholdResult(HasResult):
    """Onset of instability.

    Attributes
    ----------
    speed : float
        Threshold speed [rad/s] (``inf`` if every tracked mode is stable over the range).
    whirl_frequency : float
        Damped frequency of the destabilised mode at the threshold [rad/s].
    mode : int
        Tracked-mode index (-1 if none).
    whirl : int
        +1 forward, -1 backward, 0 mixed.
    status : str
        'threshold' (found and refined), 'stable' (no crossing in range) or
        'unstable_at_start' (a mode is already unstable at the first speed).
    root_result : int
        :data:`rotorjax.RESULTS` code of the refined root (``successful`` unless the crossing Newton failed).
    result : int (property)
        The status as a :data:`rotorjax.RESULTS` code: ``successful``, ``no_root_in_range``
        (stable over the range) or ``unstable_at_start``; a threshold whose root did not converge gives
        the root's code (``max_iterations_reached`` or ``nonfinite``).
    """

    speed: float
    whirl_frequency: float
    mode: int
    whirl: int
    status: str
    root_result: int = 0

    @property
    def result(self):
        """The status as a :data:`rotorjax.RESULTS` code."""
        if self.status == "threshold" and self.root_result != RESULTS.successful:
            return np.int32(self.root_result)
        return np.int32(_THRESHOLD_RESULT[self.status])

    @property
    def whirl_ratio(self):
        """Whirl frequency divided by the threshold speed (about 0.5 for oil whip)."""
        return self.whirl_frequency / self.speed if np.isfinite(self.speed) and self.speed > 0 else np.nan


def stability_threshold(rotor, speeds, n_modes=12, basis=None, campbell_result=None, throw=False):
    """First speed at which a mode's real part crosses zero, root-found.

    Parameters
    ----------
    rotor : Rotor
    speeds : array or None
        Speed grid [rad/s] bracketing the search (increasing); with ``campbell_result`` it must
        equal that result's grid, or be None.
    n_modes : int
        Modes to track.
    basis : array, optional
        Reduced basis.
    campbell_result : CampbellResult, optional
        Reuse a Campbell sweep over ``speeds`` instead of computing one.

    throw : bool
        Raise :class:`rotorjax.ResultError` unless a threshold was found (``stable`` and
        ``unstable_at_start`` are outcomes, so the default ``False`` returns them).

    Returns
    -------
    ThresholdResult
    """
    require_x64()
    if campbell_result is None:
        grid("stability_threshold.speeds", speeds)
    else:
        check_same_rotor("stability_threshold.campbell_result", rotor, basis, campbell_result)
        if speeds is not None:
            given = np.atleast_1d(np.asarray(speeds, dtype=float))
            have = np.asarray(campbell_result.speeds)
            if given.shape != have.shape or not np.array_equal(given, have):
                raise ValueError("stability_threshold.speeds: differ from the speeds of campbell_result "
                                 f"({given.size} speeds {given[:1]}..{given[-1:]} vs {have.size} speeds "
                                 f"{have[:1]}..{have[-1:]}); pass speeds=None to use the result's grid")
    res = campbell_result if campbell_result is not None else campbell(rotor, speeds, n_modes, basis=basis)
    lam = np.asarray(res.eigenvalues)
    # a mode counts as unstable when its damping ratio is below -_UNSTABLE_TOL (round-off of
    # conservative systems gives |zeta| ~ 1e-13): re > 0 <=> Re(lambda)/|lambda| > _UNSTABLE_TOL
    # rigid-body modes (wn == 0) are neutral: their eigenvalues are round-off of zero (free-free rotor)
    a = np.abs(lam)
    re = np.where(a > 0, np.real(lam) / np.where(a > 0, a, 1.0), 0.0) - _UNSTABLE_TOL
    re = np.where(np.asarray(res.wn) > 0, re, -1.0)
    if np.any(re[0] > 0):
        j = int(np.argmax(re[0]))
        return _checked(ThresholdResult(float(res.speeds[0]), float(res.wd[0, j]), j, int(res.whirl[0, j]),
                                        "unstable_at_start"), throw)
    br = []
    for j in range(re.shape[1]):
        idx = np.nonzero(re[1:, j] > 0)[0]
        if idx.size:
            br.append((int(idx[0]), j))
    if not br:
        return _checked(ThresholdResult(float("inf"), float("nan"), -1, 0, "stable"), throw)
    first = min(i for i, _ in br)
    br = [p for p in br if p[0] == first]
    s, lam, rigid, whirl, j, code = solve_brackets(rotor, res, basis, br, 1.0, 0.0, 0.0)
    n = int(np.argmin(s))
    return _checked(ThresholdResult(float(s[n]), float(abs(np.imag(lam[n]))), int(j[n]), int(whirl[n]),
                                    "threshold", int(code[n])), throw)


def _checked(res, throw):
    check_result(res.result, "stability_threshold", when=f"status {res.status!r}", throw=throw)
    return res
