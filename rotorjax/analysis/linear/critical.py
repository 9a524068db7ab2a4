"""Critical speeds, stability threshold and the undamped critical speed map.

* Critical speeds: crossings of a tracked mode's damped frequency with the
  excitation line ``k * Omega`` (hydropower thesis 2022 section 3.1; Hassan 2000 section 5.2.1),
  bracketed on the Campbell grid and refined by safeguarded Newton iteration
  using the exact ``d lambda / d Omega`` from the eigenvalue derivative rule.
  On a multi-shaft rotor an excitation may follow any shaft: ``(k, s)`` is
  ``k`` times shaft ``s``'s speed, the line ``k |r_s| Omega`` (``r_s`` its speed
  ratio), turning with that shaft, i.e. backward relative to the reference
  spin for a counter-rotating shaft (Zheng et al. 2021 section 4, ``lambda = -1.6``).
* Stability threshold: the first speed where a mode's real part crosses zero
  (Hassan 2000 section 5.2.1, Table 5.3), refined the same way.
* Undamped critical speed map: synchronous whirl ``omega = Omega`` of the
  undamped rotor satisfies ``(K - Omega^2 (M - i G)) phi = 0`` with ``M - iG``
  Hermitian, one Hermitian eigenproblem per stiffness, vectorised over the
  stiffness grid.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import require_x64
from ..._excitation import excitation_label, excitations
from ..._whirl import WHIRL_NAMES
from .crossing import brackets, check_same_rotor, solve_brackets
from ._modes import modal_quantities

__all__ = ["CriticalSpeed", "critical_speeds", "excitations", "excitation_label"]

# one compiled program, not a dozen eager element-wise ops each compiled on first use (about 0.5 s)
_quantities = jax.jit(modal_quantities)


@dataclasses.dataclass(frozen=True)
class CriticalSpeed:
    """One crossing of a tracked mode with an excitation line.

    Attributes
    ----------
    harmonic : float
        Excitation order ``k``: ``k`` times the reference speed (``shaft`` None)
        or ``k`` times shaft ``shaft``'s speed.
    mode : int
        Tracked-mode index in the Campbell result.
    whirl : int
        Whirl of the mode at the crossing relative to the positive reference
        spin (the sense of a shaft with a positive speed ratio): +1 forward,
        -1 backward, 0 mixed.
    speed : float
        Reference speed [rad/s] of the crossing.
    frequency : float
        Damped natural frequency [rad/s] there (``order * speed``).
    log_dec, damping_ratio : float
    shaft : int or None
        Shaft whose speed the excitation follows; None: the reference speed itself.
    direction : int
        +1 if the excitation turns with the positive reference spin, -1 against
        it (a harmonic of a counter-rotating shaft).
    order : float, optional
        Slope of the excitation line, ``frequency / speed`` (``k |r_shaft|``;
        default ``harmonic``).
    result : int
        :data:`rotorjax.RESULTS` code of the refined root: ``successful``, ``max_iterations_reached`` (the
        crossing residual stayed above ``ROOT_TOL`` relative) or ``nonfinite``.
    """

    harmonic: float
    mode: int
    whirl: int
    speed: float
    frequency: float
    log_dec: float
    damping_ratio: float
    shaft: int = None
    direction: int = 1
    order: float = None
    result: int = 0

    def __post_init__(self):
        if self.order is None:
            object.__setattr__(self, "order", float(self.harmonic))

    @property
    def whirl_name(self):
        """'forward', 'backward' or 'mixed' (relative to the positive reference spin)."""
        return WHIRL_NAMES[int(self.whirl)]

    @property
    def shaft_whirl(self):
        """Whirl relative to the spin of the exciting shaft (``whirl * direction``): +1 means
        the mode whirls with the excitation (the crossing an unbalance of that shaft excites)."""
        return int(self.whirl) * int(self.direction)

    @property
    def shaft_whirl_name(self):
        """'forward', 'backward' or 'mixed' relative to the exciting shaft's spin."""
        return WHIRL_NAMES[self.shaft_whirl]

    @property
    def label(self):
        """'1X' for the reference speed, '1X shaft 1' for a harmonic of shaft 1."""
        return excitation_label(self.harmonic, self.shaft)


def critical_speeds(rotor, campbell_result, harmonics=(1,), basis=None, whirl="any"):
    """Crossings of the tracked modes with the excitation lines ``frequency = order * speed``.

    Parameters
    ----------
    rotor : Rotor
        The rotor the Campbell result was computed for.
    campbell_result : CampbellResult
    harmonics : sequence
        Excitations. A number ``k > 0`` is ``k`` times the reference speed (1
        synchronous, 2, 0.5, ...). A pair ``(k, shaft)`` is ``k`` times the speed
        of shaft ``shaft``: the line ``frequency = k |r| speed`` with ``r`` that
        shaft's speed ratio, turning with the shaft (backward relative to the
        reference spin when ``r < 0``). ``(1, 1)`` is the unbalance of shaft 1.
    basis : array, optional
        The reduced basis used for the Campbell result, if any.
    whirl : {'any', 'excitation'}
        'any' (default): crossings with every tracked mode, forward and backward.
        'excitation': only modes whose whirl at the crossing follows the
        excitation's sense (forward relative to the exciting shaft's spin;
        mixed modes are kept), the crossings an unbalance of that shaft excites
        in an axisymmetric rotor. For a counter-rotating shaft these are the
        modes that whirl backward relative to the reference spin.

    Returns
    -------
    list of CriticalSpeed, sorted by speed.
        ``whirl`` is relative to the positive reference spin; ``shaft_whirl``
        relative to the exciting shaft's spin.
    """
    require_x64()
    if whirl not in ("any", "excitation"):
        raise ValueError(f"critical_speeds.whirl: must be 'any' or 'excitation', got {whirl!r}")
    check_same_rotor("critical_speeds.campbell_result", rotor, basis, campbell_result)
    out = []
    wd = np.asarray(campbell_result.wd)
    sp = np.asarray(campbell_result.speeds)
    for k, shaft, order, direction in excitations(harmonics, rotor.speed_ratios):
        br = [p for p in brackets(sp, wd - order * sp[:, None]) if wd[p[0], p[1]] > 0]
        r = solve_brackets(rotor, campbell_result, basis, br, 0.0, 1.0, order)
        if r is None:
            continue
        s, lam, rigid, wh, j, code = r
        wdv, _, zeta, ld = (np.asarray(x) for x in _quantities(lam, rigid))
        for n in range(len(s)):
            if whirl == "excitation" and int(wh[n]) * direction < 0:
                continue
            out.append(CriticalSpeed(harmonic=k, mode=int(j[n]), whirl=int(wh[n]), speed=float(s[n]),
                                     frequency=float(wdv[n]), log_dec=float(ld[n]), damping_ratio=float(zeta[n]),
                                     shaft=shaft, direction=direction, order=order, result=int(code[n])))
    return sorted(out, key=lambda c: (c.speed, c.harmonic, -1 if c.shaft is None else c.shaft))


