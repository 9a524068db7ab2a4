"""Ground-motion models: a synthetic Kanai-Tajimi earthquake.

Returns a sampled :class:`rotorjax.analysis.base.base_motion.BaseMotion` for
:func:`rotorjax.analysis.base.base_motion.base_transient` (recorded motions: :func:`rotorjax.io.read_ground_motion_csv`).
"""
from __future__ import annotations

import math

import numpy as np

from ..._validate import positive
from .base_motion import BaseMotion, vec3

__all__ = ["kanai_tajimi"]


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
    axes = np.asarray(vec3("kanai_tajimi.axes", axes))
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
