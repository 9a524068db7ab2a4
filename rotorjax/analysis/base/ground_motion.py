"""Base-motion records: ground-motion CSV files with units, and a synthetic Kanai-Tajimi earthquake.

Both return a sampled :class:`rotorjax.analysis.base.base_motion.BaseMotion` for
:func:`rotorjax.analysis.base.base_motion.base_transient`.
"""
from __future__ import annotations

import csv
import math

import numpy as np

from ..._validate import positive
from .base_motion import G0, BaseMotion, _vec3

__all__ = ["read_ground_motion_csv", "kanai_tajimi"]

_UNITS = {"t": {"s": 1.0, "ms": 1e-3},
          "a": {"m/s2": 1.0, "m/s^2": 1.0, "g": G0, "cm/s2": 0.01, "cm/s^2": 0.01, "gal": 0.01},
          "w": {"rad/s": 1.0, "deg/s": math.pi / 180.0},
          "dw": {"rad/s2": 1.0, "rad/s^2": 1.0, "deg/s2": math.pi / 180.0, "deg/s^2": math.pi / 180.0}}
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
        if "[" not in c or not c.endswith("]"):
            raise ValueError(f"read_ground_motion_csv: column {c!r} states no unit; write name[unit], e.g. 't[s]'")
        nm, unit = (x.strip().lower() for x in c[:-1].split("[", 1))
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


def kanai_tajimi(duration, dt, pga=None, S0=None, omega_g=15.6, zeta_g=0.6, envelope=(2.0, 8.0, 0.5),
                 axes=(1.0, 0.0, 0.0), seed=0, n_freq=None):
    """Synthetic earthquake (:class:`BaseMotion`, translation only): Kanai-Tajimi noise times an envelope.

    Stationary part by spectral representation (Shinozuka & Deodatis 1991): ``a(t) = sum_k sqrt(4 S(w_k) dw)
    cos(w_k t + phi_k)``, uniform random phases, two-sided Kanai-Tajimi density (Kanai 1957, Tajimi 1960)
    ``S(w) = S0 (wg^4 + 4 zg^2 wg^2 w^2) / ((wg^2 - w^2)^2 + 4 zg^2 wg^2 w^2)``, ``w_k = (k - 1/2) dw`` up to
    the Nyquist frequency ``pi / dt`` (``dw = pi / duration`` by default: no repetition in the record).
    Envelope (Jennings, Housner & Tsai 1968): ``(t / t1)^2`` before ``t1``, 1 up to ``t2``, then
    ``exp(-c (t - t2))``. numpy (outside jit), seeded ``numpy.random.default_rng(seed)``.

    Parameters
    ----------
    duration, dt : float
        Record length and sampling step [s].
    pga, S0 : float
        Exactly one: peak ground acceleration of each component [m/s^2] (before ``axes``), or the two-sided
        white-noise intensity [m^2/s^3].
    omega_g, zeta_g : float
        Ground frequency [rad/s] and damping ratio (firm-soil defaults 15.6 rad/s, 0.6).
    envelope : (t1, t2, c)
        Rise end, strong-motion end [s] and decay rate [1/s].
    axes : (3,) floats
        Factors of the independent components along base x, y, z.
    seed : int
    n_freq : int, optional
        Number of harmonics (default ``ceil(duration / dt)``).
    """
    for nm, v in (("duration", duration), ("dt", dt), ("omega_g", omega_g), ("zeta_g", zeta_g)):
        positive(f"kanai_tajimi.{nm}", v)
    if (pga is None) == (S0 is None):
        raise ValueError("kanai_tajimi: give exactly one of pga= (peak acceleration) or S0= (noise intensity)")
    positive("kanai_tajimi.pga" if S0 is None else "kanai_tajimi.S0", S0 if pga is None else pga)
    t1, t2, c = (float(v) for v in envelope)
    if not (0.0 < t1 <= t2 and c > 0.0):
        raise ValueError(f"kanai_tajimi.envelope: need 0 < t1 <= t2 and c > 0, got {envelope!r}")
    axes = np.asarray(_vec3("kanai_tajimi.axes", axes))
    t = np.arange(int(round(duration / dt)) + 1) * dt
    n = int(n_freq or math.ceil(duration / dt))
    dw = math.pi / dt / n
    wk = (np.arange(n) + 0.5) * dw
    amp = np.sqrt(4.0 * dw * (S0 or 1.0) * (omega_g**4 + 4 * zeta_g**2 * omega_g**2 * wk**2)
                  / ((omega_g**2 - wk**2) ** 2 + 4 * zeta_g**2 * omega_g**2 * wk**2))
    env = np.where(t < t1, (t / t1) ** 2, np.where(t <= t2, 1.0, np.exp(-c * (t - t2))))
    rng = np.random.default_rng(seed)
    acc = np.zeros((t.size, 3))
    for j in range(3):
        phi = rng.uniform(0.0, 2.0 * np.pi, n)
        if axes[j] != 0.0:
            a = sum(np.cos(np.outer(t, wk[k:k + 512]) + phi[k:k + 512]) @ amp[k:k + 512]   # blocks of 512 harmonics
                    for k in range(0, n, 512)) * env
            acc[:, j] = axes[j] * (a if pga is None else a * pga / np.max(np.abs(a)))
    return BaseMotion(t=t, accel=acc)
