"""Unit helpers for the edges of the library (SI inside: rad/s, m, kg, N)."""
from __future__ import annotations

import math

__all__ = ["rpm_to_rads", "rads_to_rpm", "hz_to_rads", "rads_to_hz", "to_rads", "from_rads"]

_RPM = 2.0 * math.pi / 60.0
_HZ = 2.0 * math.pi


def rpm_to_rads(x):
    """Convert rev/min to rad/s."""
    return x * _RPM


def rads_to_rpm(x):
    """Convert rad/s to rev/min."""
    return x / _RPM


def hz_to_rads(x):
    """Convert Hz to rad/s."""
    return x * _HZ


def rads_to_hz(x):
    """Convert rad/s to Hz."""
    return x / _HZ


_FACTORS = {"rad/s": 1.0, "rpm": _RPM, "hz": _HZ}


def to_rads(x, unit):
    """Convert ``x`` given in ``unit`` ('rad/s', 'rpm' or 'Hz') to rad/s."""
    try:
        return x * _FACTORS[unit.lower()]
    except KeyError:
        raise ValueError(f"unit: unknown speed/frequency unit {unit!r}; use 'rad/s', 'rpm' or 'Hz'") from None


def from_rads(x, unit):
    """Convert ``x`` in rad/s to ``unit`` ('rad/s', 'rpm' or 'Hz')."""
    try:
        return x / _FACTORS[unit.lower()]
    except KeyError:
        raise ValueError(f"unit: unknown speed/frequency unit {unit!r}; use 'rad/s', 'rpm' or 'Hz'") from None
