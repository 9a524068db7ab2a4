"""CSV measurement files: a header row of ``name[unit]`` columns (one parser, :func:`column`), then one
row of numbers per sample. Three formats:

* ground-motion records (:func:`read_ground_motion_csv`): ``t[s], ax[m/s2], ...`` -> :class:`~rotorjax.BaseMotion`;
* unbalance responses (:func:`read_unbalance_csv`, :func:`write_unbalance_csv`): ``speed[rpm], x@3.re, x@3.im, ...``
  (complex amplitudes in metres) -> :class:`~rotorjax.io.measurements.UnbalanceMeasurement`;
* orbits (:func:`read_orbit_csv`, :func:`write_orbit_csv`): ``t[s], x@3, y@3, ...`` (displacements in metres,
  equally spaced times) -> :class:`~rotorjax.io.measurements.OrbitMeasurement`.

Unit tables: :mod:`rotorjax.units`.
"""
from __future__ import annotations

import csv
import re

import numpy as np

from .._validate import time_grid
from ..analysis.base.base_motion import BaseMotion
from ..units import (ACCELERATION_UNITS, ANGULAR_ACCELERATION_UNITS, ANGULAR_VELOCITY_UNITS, TIME_UNITS, UNIT_NAMES,
                     from_rads, to_rads)
from .measurements import OrbitMeasurement, UnbalanceMeasurement, check_probes

__all__ = ["column", "read_ground_motion_csv", "read_unbalance_csv", "write_unbalance_csv", "read_orbit_csv",
           "write_orbit_csv"]

_HEADER = re.compile(r"^\s*([^\[\]]*?)\s*(?:\[\s*([^\[\]]*?)\s*\])?\s*$")


def column(cell):
    """``(name, unit)`` of a header cell ``name[unit]``; ``unit`` is None for a bare ``name`` (or a malformed cell,
    returned whole as the name)."""
    m = _HEADER.match(cell)
    return (m.group(1), m.group(2)) if m else (cell.strip(), None)


def _rows(path):
    """The non-blank rows of a CSV file; ValueError for an empty one."""
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    if not rows:
        raise ValueError(f"{path}: empty file")
    return rows


_UNITS = {"t": TIME_UNITS, "a": ACCELERATION_UNITS, "w": ANGULAR_VELOCITY_UNITS, "dw": ANGULAR_ACCELERATION_UNITS}


_COLUMNS = dict(t="t", ax="a", ay="a", az="a", wx="w", wy="w", wz="w", dwx="dw", dwy="dw", dwz="dw")


def read_ground_motion_csv(path):
    """Read a base-motion record (:class:`BaseMotion`) from a CSV file with units in the header.

    The first line that is not a ``#`` comment names the columns as ``name[unit]``, e.g. ``t[s], ax[m/s2],
    ay[m/s2], az[m/s2]``: ``t`` [s | ms] (required); ``ax, ay, az`` [m/s2 | g | cm/s2 | gal]; optional base
    angular velocities ``wx, wy, wz`` [rad/s | deg/s] and accelerations ``dwx, dwy, dwz`` [rad/s2 | deg/s2].
    Absent columns are zero (angular accelerations default to the derivative of the velocities).

    Raises
    ------
    ValueError
        Unreadable file; no ``t`` column; a column without unit, with an unknown name or unit, or twice;
        non-numeric or non-finite values; fewer than two rows; non-increasing times.
    """
    try:
        with open(path, newline="") as fh:
            rows = [r for r in csv.reader(fh) if "".join(r).strip() and not r[0].lstrip().startswith("#")]
    except OSError as exc:
        raise ValueError(f"read_ground_motion_csv: cannot read {path!r}: {exc}") from None
    if not rows:
        raise ValueError(f"read_ground_motion_csv: {path!r} has no header line")
    names, scale = [], []
    for c in (c.strip() for c in rows[0]):
        nm, unit = column(c)
        if unit is None:
            raise ValueError(f"read_ground_motion_csv: column {c!r} states no unit; write name[unit], e.g. 't[s]'")
        nm, unit = nm.lower(), unit.lower()
        if nm not in _COLUMNS:
            raise ValueError(f"read_ground_motion_csv: unknown column {nm!r}; use {sorted(_COLUMNS)}")
        if unit not in _UNITS[_COLUMNS[nm]]:
            raise ValueError(f"read_ground_motion_csv: column {nm!r} has unknown unit {unit!r}; use one of "
                             f"{sorted(_UNITS[_COLUMNS[nm]])}")
        if nm in names:
            raise ValueError(f"read_ground_motion_csv: column {nm!r} appears twice")
        names.append(nm)
        scale.append(_UNITS[_COLUMNS[nm]][unit])
    if "t" not in names:
        raise ValueError(f"read_ground_motion_csv: no time column 't[s]' in header {rows[0]}")
    data = []
    for i, r in enumerate(rows[1:], start=2):
        try:
            if len(r) != len(names):
                raise ValueError
            data.append([float(v) for v in r])
        except ValueError:
            raise ValueError(f"read_ground_motion_csv: data row {i} is not {len(names)} numbers: {r}") from None
    if len(data) < 2:
        raise ValueError(f"read_ground_motion_csv: need at least 2 data rows, got {len(data)}")
    arr = np.asarray(data) * np.asarray(scale)[None, :]
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"read_ground_motion_csv: non-finite values in {path!r}")
    col = {nm: arr[:, i] for i, nm in enumerate(names)}
    vec = lambda pre: (np.stack([col.get(pre + x, 0.0 * arr[:, 0]) for x in "xyz"], 1)  # noqa: E731
                       if pre == "a" or any(pre + x in col for x in "xyz") else None)
    try:
        return BaseMotion(t=col["t"], accel=vec("a"), omega=vec("w"), omega_dot=vec("dw"))
    except ValueError as exc:
        raise ValueError(f"read_ground_motion_csv: {path!r}: {exc}") from None


_COL = re.compile(r"^(x|y)@(\d+)\.(re|im)$")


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
    rows = _rows(path)
    head = [h.strip() for h in rows[0]]
    name, unit = column(head[0])
    if name.lower() != "speed" or unit is None or unit.lower() not in UNIT_NAMES:
        raise ValueError(f"{path}: first column must be 'speed[rad/s]', 'speed[rpm]' or 'speed[Hz]' "
                         f"(the unit must be stated), got {head[0]!r}")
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
    head = [f"speed[{unit}]"] + [f"{d}@{n}.{p}" for n, d in measurement.probes for p in ("re", "im")]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for s, row in zip(np.asarray(measurement.speeds), np.asarray(measurement.values)):
            w.writerow([repr(float(from_rads(s, unit)))] + [repr(float(v)) for z in row for v in (z.real, z.imag)])


_PROBE = re.compile(r"^(x|y)@(\d+)$")


def read_orbit_csv(path, speed, unbalances, sigma=None, probes=None, t_skip=0, gravity=None, loads=None):
    """Read measured orbits (layout in the module docstring).

    Parameters
    ----------
    path : str or path
    speed : float
        Constant speed of the run [rad/s].
    unbalances : sequence of Unbalance
        The known unbalance of the run.
    sigma : float or array, optional
        Noise level [m].
    probes : sequence of (node, dof), optional
        Columns to read, in this order (default: every probe column of the file).
    t_skip, gravity, loads :
        As for :class:`OrbitMeasurement`.

    Returns
    -------
    OrbitMeasurement

    Raises
    ------
    ValueError
        A time column without its unit, malformed or repeated probe columns, a requested probe not in the
        file, rows of the wrong length, non-numeric values, non-monotonic or unequally spaced time.
    """
    rows = _rows(path)
    head = [h.strip() for h in rows[0]]
    name, unit = column(head[0])
    if name != "t" or unit not in TIME_UNITS:
        raise ValueError(f"{path}: first column must be 't[s]' or 't[ms]' (the unit must be stated), got {head[0]!r}")
    cols = {}
    for j, h in enumerate(head[1:], start=1):
        mm = _PROBE.match(h)
        if not mm:
            raise ValueError(f"{path}: column {j + 1} {h!r} is not of the form '<x|y>@<node>'")
        key = (int(mm.group(2)), mm.group(1))
        if key in cols:
            raise ValueError(f"{path}: column {h!r} appears twice")
        cols[key] = j
    if not cols:
        raise ValueError(f"{path}: no probe columns (expected 'x@<node>', 'y@<node>' after {head[0]!r})")
    probes = tuple(cols) if probes is None else check_probes("read_orbit_csv.probes", probes)
    for node, dof in probes:
        if (node, dof) not in cols:
            raise ValueError(f"{path}: missing column '{dof}@{node}' (the file has {head[1:]})")
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(head):
            raise ValueError(f"{path}: line {i} has {len(r)} values, the header {len(head)} columns")
    try:
        data = np.asarray([[float(c) for c in r] for r in rows[1:]], dtype=float).reshape(-1, len(head))
    except ValueError as e:
        raise ValueError(f"{path}: non-numeric value ({e})") from None
    t = time_grid(f"{path}: column {head[0]!r}", data[:, 0] * TIME_UNITS[unit])
    return OrbitMeasurement(t=t, speed=speed, unbalances=tuple(unbalances), probes=probes,
                            values=data[:, [cols[p] for p in probes]], sigma=sigma, gravity=gravity, loads=loads,
                            t_skip=t_skip)


def write_orbit_csv(path, measurement, unit="s"):
    """Write an :class:`OrbitMeasurement` in the layout read by :func:`read_orbit_csv` (time in ``unit``: s, ms)."""
    if unit not in TIME_UNITS:
        raise ValueError(f"write_orbit_csv.unit: use 's' or 'ms', got {unit!r}")
    head = [f"t[{unit}]"] + [f"{d}@{n}" for n, d in measurement.probes]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for tk, row in zip(np.asarray(measurement.t) / TIME_UNITS[unit], np.asarray(measurement.values)):
            w.writerow([repr(float(tk))] + [repr(float(v)) for v in row])
