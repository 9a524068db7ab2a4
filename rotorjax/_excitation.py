"""Excitation lines ``frequency = k * speed`` of the Campbell diagram: parsing and labels.

Shared by the analyses (critical speeds) and the plots (Campbell diagrams), which take the same
``harmonics`` entries: a number ``k`` (``k`` times the reference speed) or a pair ``(k, shaft)``.
"""
from __future__ import annotations

import numpy as np

from ._validate import positive

__all__ = ["excitation_label", "excitations"]


def excitation_label(k, shaft=None, shaft_names=None):
    """Label of an excitation line: ``'2X'``, ``'1X shaft 1'`` or ``'1X outer'`` (with ``shaft_names``)."""
    base = f"{float(k):g}X"
    if shaft is None:
        return base
    name = shaft_names[shaft] if shaft_names is not None else f"shaft {shaft}"
    return f"{base} {name}"


def excitations(harmonics, speed_ratios, where="critical_speeds.harmonics"):
    """Normalise excitation entries to ``(k, shaft, order, direction)``.

    Parameters
    ----------
    harmonics : sequence
        Each entry a number ``k > 0`` (``k`` times the reference speed, turning
        forward) or a pair ``(k, shaft)`` (``k`` times shaft ``shaft``'s speed).
    speed_ratios : sequence of float
        The rotor's speed ratios (one per shaft).
    where : str
        Field name for error messages.

    Returns
    -------
    list of (float, int or None, float, int)
        ``(k, shaft, order, direction)``: the line is ``frequency = order * speed``
        with ``order = k |r_shaft|`` (``k`` for the reference speed) and
        ``direction = sign(r_shaft)`` (+1 for the reference speed).

    Raises
    ------
    ValueError
        For a non-positive order, a malformed entry or a shaft that does not exist.
    """
    ratios = None if speed_ratios is None else np.asarray(speed_ratios, dtype=float).reshape(-1)
    out = []
    for i, h in enumerate(harmonics):
        if isinstance(h, (tuple, list)):
            if len(h) != 2:
                raise ValueError(f"{where}[{i}]: expected a number k or a pair (k, shaft), got {h!r}")
            k, sh = h
            if isinstance(sh, bool) or not isinstance(sh, (int, np.integer)):
                raise ValueError(f"{where}[{i}]: the shaft of (k, shaft) must be an integer, got {sh!r}")
            if ratios is None:
                raise ValueError(f"{where}[{i}]: ({k!r}, {sh}) names a shaft but the speed ratios are unknown")
            if not 0 <= sh < ratios.size:
                raise ValueError(f"{where}[{i}]: shaft {sh} does not exist (the rotor has shafts "
                                 f"0..{ratios.size - 1})")
            positive(f"{where}[{i}]", k)
            r = float(ratios[sh])
            out.append((float(k), int(sh), float(k) * abs(r), 1 if r > 0 else -1))
        else:
            positive(f"{where}[{i}]", h)
            out.append((float(h), None, float(h), 1))
    return out
