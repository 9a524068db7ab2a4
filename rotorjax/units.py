"""Unit helpers for the edges of the library (SI inside: rad/s, m, kg, N)."""
from __future__ import annotations

import math

__all__ = ["rpm_to_rads", "rads_to_rpm", "hz_to_rads", "rads_to_hz", "to_rads", "from_rads", "SPEED_UNITS", "UNIT_NAMES",
           "PER_RADS", "LENGTH_SCALE", "LENGTH_NAMES", "G0", "TIME_UNITS", "ACCELERATION_UNITS",
           "ANGULAR_VELOCITY_UNITS", "ANGULAR_ACCELERATION_UNITS"]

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


# --------------------------------------------------------------------------- the unit tables of rotorjax
# speeds and frequencies: rad/s per unit (keys lower case; the user's spelling is matched case-insensitively)
_FACTORS = {"rad/s": 1.0, "rpm": _RPM, "hz": _HZ}
SPEED_UNITS = ("rad/s", "rpm", "Hz")                            # the spellings offered to users
UNIT_NAMES = {"rad/s": "rad/s", "rpm": "rpm", "hz": "Hz"}       # display spelling of each unit
PER_RADS = {"rad/s": 1.0, "rpm": 60.0 / (2.0 * math.pi), "hz": 1.0 / (2.0 * math.pi)}   # unit per rad/s
# lengths: unit per metre (displacements are SI metres inside), and their display spelling
LENGTH_SCALE = {"m": 1.0, "mm": 1e3, "um": 1e6}
LENGTH_NAMES = {"m": "m", "mm": "mm", "um": "\u00b5m"}
# measurement files (rotorjax.io.csv): SI per unit
G0 = 9.80665   # standard gravity [m/s^2]
TIME_UNITS = {"s": 1.0, "ms": 1e-3}
ACCELERATION_UNITS = {"m/s2": 1.0, "m/s^2": 1.0, "g": G0, "cm/s2": 0.01, "cm/s^2": 0.01, "gal": 0.01}
ANGULAR_VELOCITY_UNITS = {"rad/s": 1.0, "deg/s": math.pi / 180.0}
ANGULAR_ACCELERATION_UNITS = {"rad/s2": 1.0, "rad/s^2": 1.0, "deg/s2": math.pi / 180.0, "deg/s^2": math.pi / 180.0}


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
