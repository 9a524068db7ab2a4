"""Measurement data: synchronous unbalance responses and orbits (time samples) at probes, validated on
construction. Read and written by :mod:`rotorjax.io.csv`; fitted by :mod:`rotorjax.design.identify`."""
from __future__ import annotations

import dataclasses

import numpy as np

from .._validate import show, time_grid
from ..analysis.linear.unbalance import Unbalance

__all__ = ["UnbalanceMeasurement", "OrbitMeasurement", "parse_probe", "check_probes"]


def parse_probe(where, p):
    """``(node, dof)`` of one probe entry, ``dof`` in 'x', 'y'; ValueError naming ``where`` otherwise."""
    try:
        node, dof = p
    except (TypeError, ValueError):
        raise ValueError(f"{where}: entries must be (node, dof) pairs, got {p!r}") from None
    if dof not in ("x", "y"):
        raise ValueError(f"{where}: dof must be 'x' or 'y', got {dof!r} (probe {p!r})")
    return node, dof


@dataclasses.dataclass(frozen=True)
class UnbalanceMeasurement:
    """Measured synchronous responses of one unbalance load case.

    Attributes
    ----------
    speeds : (n_speeds,) [rad/s]
    unbalances : sequence of Unbalance
        The known unbalance of this run.
    probes : tuple of (node, dof)
        Probe locations, ``dof`` in ``'x', 'y'``.
    values : (n_speeds, n_probes) complex amplitudes [m] (motion ``Re(A e^{i W t})``).
    sigma : float or array, optional
        Standard deviation of the noise on each real and imaginary part [m];
        None: estimated from the residual.
    """

    speeds: np.ndarray
    unbalances: tuple
    probes: tuple
    values: np.ndarray
    sigma: object = None


def check_probes(where, probes):
    out = []
    for p in probes:
        node, dof = parse_probe(where, p)
        if not isinstance(node, (int, np.integer)) or node < 0:
            raise ValueError(f"{where}: node must be a non-negative integer, got {node!r} (probe {p!r})")
        out.append((int(node), str(dof)))
    if not out:
        raise ValueError(f"{where}: give at least one probe")
    if len(set(out)) != len(out):
        raise ValueError(f"{where}: repeated probe in {out}")
    return tuple(out)


@dataclasses.dataclass(frozen=True)
class OrbitMeasurement:
    """Measured probe displacements of one run at constant speed (validated on construction).

    Attributes
    ----------
    t : (n_t,) equally spaced, strictly increasing time samples [s]; the model starts at ``t[0]``.
    speed : float, constant speed [rad/s].
    unbalances : sequence of Unbalance (or ``(node, me, phase)`` tuples), the known unbalance of the run.
    probes : tuple of (node, dof), ``dof`` in ``'x', 'y'``.
    values : (n_t, n_probes) displacements [m].
    sigma : float or array broadcastable to ``values``, optional
        Noise standard deviation [m]; None: estimated from the residual.
    gravity : float or (2,), optional
        ``g`` [m/s^2] along -y or ``(gx, gy)`` acting on the model (as for :func:`rotorjax.transient`).
    loads : list of (node, dof, value) or (n_dof,) array, optional
        Constant loads on the model [N, N m].
    t_skip : int
        Samples at the start excluded from the fit (the start-up transient).
    """

    t: np.ndarray
    speed: float
    unbalances: tuple
    probes: tuple
    values: np.ndarray
    sigma: object = None
    gravity: object = None
    loads: object = None
    t_skip: int = 0

    def __post_init__(self):
        def put(name, value):
            object.__setattr__(self, name, value)
        put("t", time_grid("OrbitMeasurement.t", self.t))
        try:
            speed = float(self.speed)
        except (TypeError, ValueError):
            raise ValueError(f"OrbitMeasurement.speed: expected one constant speed [rad/s], got {self.speed!r}") \
                from None
        if not np.isfinite(speed):
            raise ValueError(f"OrbitMeasurement.speed: must be finite, got {self.speed!r}")
        put("speed", speed)
        put("unbalances", tuple(u if isinstance(u, Unbalance) else Unbalance(*u) for u in self.unbalances))
        put("probes", check_probes("OrbitMeasurement.probes", self.probes))
        vals = np.asarray(self.values, dtype=float)
        if vals.shape != (self.t.size, len(self.probes)):
            raise ValueError(f"OrbitMeasurement.values: shape {vals.shape} does not match {self.t.size} time samples "
                             f"x {len(self.probes)} probes")
        if not np.all(np.isfinite(vals)):
            raise ValueError(f"OrbitMeasurement.values: must be finite, got {show(vals)}")
        put("values", vals)
        if self.sigma is not None:
            sig = np.asarray(self.sigma, dtype=float)
            try:
                np.broadcast_to(sig, vals.shape)
            except ValueError:
                raise ValueError(f"OrbitMeasurement.sigma: shape {sig.shape} does not broadcast to the values' "
                                 f"{vals.shape}") from None
            if not np.all(sig > 0) or not np.all(np.isfinite(sig)):
                raise ValueError(f"OrbitMeasurement.sigma: must be positive and finite, got {show(sig)}")
            put("sigma", sig)
        if self.gravity is not None:
            g = np.asarray(self.gravity, dtype=float)
            if g.shape not in ((), (2,)) or not np.all(np.isfinite(g)):
                raise ValueError(f"OrbitMeasurement.gravity: expected a finite g [m/s^2] (along -y) or (gx, gy), "
                                 f"got {show(self.gravity)}")
            put("gravity", np.array([0.0, -float(g)]) if g.ndim == 0 else g)
        if not (isinstance(self.t_skip, (int, np.integer)) and 0 <= self.t_skip < self.t.size):
            raise ValueError(f"OrbitMeasurement.t_skip: must be an integer in 0..{self.t.size - 1} (samples "
                             f"excluded at the start), got {self.t_skip!r}")
        put("t_skip", int(self.t_skip))

    @property
    def fitted(self):
        """(n_t - t_skip, n_probes) the samples that enter the fit [m]."""
        return self.values[self.t_skip:]

    @property
    def weights(self):
        """(n_t - t_skip, n_probes) ``sigma`` of every fitted sample; the RMS of the fitted signal when unknown."""
        v = self.fitted
        if self.sigma is None:
            return np.full(v.shape, np.sqrt(np.mean(v ** 2)) or 1.0)
        return np.broadcast_to(self.sigma, self.values.shape)[self.t_skip:]
