"""Linear bearings: 8 coefficients, constant or tabulated against speed.

A bearing acts on the translations (x, y) of a node, towards ground, towards a
second node (an inter-shaft bearing), or through a support (pedestal) with its
own mass, stiffness and damping (thesis 000 section 3.4 and case 6: coefficients
tabulated at 2400, 6000 and 9600 rpm).
"""
from __future__ import annotations

import numpy as np
import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .._validate import finite, nonnegative, positive

__all__ = ["Bearing", "Support", "bearing_coefficients"]

_NAMES = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


@pytree_dataclass(static=())
class Support:
    """A pedestal between a bearing and ground: mass, stiffness and damping per direction.

    Parameters
    ----------
    m : float
        Pedestal mass [kg] (both directions).
    kxx, kyy : float
        Pedestal stiffness to ground [N/m]; ``kyy`` defaults to ``kxx``.
    cxx, cyy : float
        Pedestal damping to ground [N s/m]; ``cyy`` defaults to ``cxx``.
    """

    m: object
    kxx: object
    kyy: object = None
    cxx: object = 0.0
    cyy: object = None

    def __post_init__(self):
        positive("Support.m", self.m)
        positive("Support.kxx", self.kxx)
        object.__setattr__(self, "kyy", self.kxx if self.kyy is None else self.kyy)
        object.__setattr__(self, "cyy", self.cxx if self.cyy is None else self.cyy)
        positive("Support.kyy", self.kyy)
        nonnegative("Support.cxx", self.cxx)
        nonnegative("Support.cyy", self.cyy)


@pytree_dataclass(static=("node", "node2", "name"))
class Bearing:
    """A linear bearing with 8 stiffness and damping coefficients.

    The force on the journal is ``f = -K d - C d'`` with ``d`` the journal
    displacement relative to ground, to ``node2`` or to the support.

    Parameters
    ----------
    node : int
        Node of the journal.
    kxx, kxy, kyx, kyy : float or array
        Stiffness coefficients [N/m]; ``kyy`` defaults to ``kxx``.
    cxx, cxy, cyx, cyy : float or array
        Damping coefficients [N s/m]; ``cyy`` defaults to ``cxx``.
    speeds : array, optional
        Speeds [rad/s] (strictly increasing) at which array-valued coefficients
        are tabulated; between them coefficients are interpolated linearly,
        outside they are held at the end values.
    node2 : int, optional
        Second node, on another shaft (inter-shaft bearing; ``Rotor.build``
        refuses two nodes of one shaft); omitted: the bearing acts to ground.
    support : Support, optional
        Pedestal between the bearing and ground (not with ``node2``).
    name : str, optional
    """

    node: int
    kxx: object
    kxy: object = 0.0
    kyx: object = 0.0
    kyy: object = None
    cxx: object = 0.0
    cxy: object = 0.0
    cyx: object = 0.0
    cyy: object = None
    speeds: object = None
    node2: int = None
    support: Support = None
    name: str = ""

    def __post_init__(self):
        for f in ("node", "node2"):
            v = getattr(self, f)
            if v is not None and (int(v) != v or v < 0):
                raise ValueError(f"Bearing.{f}: must be a non-negative integer, got {v!r}")
        if self.node2 is not None and self.node2 == self.node:
            raise ValueError(f"Bearing.node2: must differ from node ({self.node}), got {self.node2!r}")
        if self.node2 is not None and self.support is not None:
            raise ValueError("Bearing.support: an inter-shaft bearing (node2 given) cannot have a support")
        if self.kyy is None:
            object.__setattr__(self, "kyy", self.kxx)
        if self.cyy is None:
            object.__setattr__(self, "cyy", self.cxx)
        n = None
        if self.speeds is not None:
            sp = np.asarray(self.speeds, dtype=float)
            if sp.ndim != 1 or sp.size < 1:
                raise ValueError(f"Bearing.speeds: must be a 1-D array, got {self.speeds!r}")
            finite("Bearing.speeds", sp)
            if np.any(sp < 0):
                raise ValueError(f"Bearing.speeds: must be non-negative, got {self.speeds!r}")
            if np.any(np.diff(sp) <= 0):
                raise ValueError(f"Bearing.speeds: must be strictly increasing, got {self.speeds!r}")
            n = sp.size
        for f in _NAMES:
            v = np.asarray(getattr(self, f), dtype=float)
            finite(f"Bearing.{f}", v)
            if v.ndim > 1:
                raise ValueError(f"Bearing.{f}: must be a scalar or a 1-D table, got shape {v.shape}")
            if v.ndim == 1:
                if n is None:
                    raise ValueError(f"Bearing.{f}: a table of {v.size} values needs Bearing.speeds")
                if v.size != n:
                    raise ValueError(f"Bearing.{f}: table has {v.size} values but speeds has {n}")
        if self.support is not None and not isinstance(self.support, Support):
            raise ValueError(f"Bearing.support: expected a Support, got {self.support!r}")

    def coefficients(self, speed):
        """Stiffness and damping matrices ``(K, C)``, each (2, 2), at ``speed`` [rad/s]."""
        return bearing_coefficients(self, speed)


def bearing_coefficients(b, speed):
    """Interpolated ``(K, C)`` (2x2 each) at ``speed``; traceable.

    ``b`` is a :class:`Bearing` or the dict of its numbers held by a Rotor.
    Tabulated coefficients are interpolated linearly and held constant beyond
    the ends of the table.
    """
    get = b.get if isinstance(b, dict) else lambda f: getattr(b, f)

    def val(v):
        v = jnp.asarray(v, dtype=float)
        if v.ndim == 0:
            return v + 0.0 * speed
        return jnp.interp(speed, jnp.asarray(get("speeds"), dtype=float), v)

    kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy = (val(get(f)) for f in _NAMES)
    K = jnp.stack([jnp.stack([kxx, kxy]), jnp.stack([kyx, kyy])])
    C = jnp.stack([jnp.stack([cxx, cxy]), jnp.stack([cyx, cyy])])
    return K, C
