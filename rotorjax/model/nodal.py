"""General 4x4 nodal elements: point masses, springs to ground, magnetic pull."""
from __future__ import annotations

import numpy as np
import jax.numpy as jnp

from .._pytree import Leaf, PyTree, pytree_dataclass, static_field
from .._validate import check, check_array, finite, integer, nonnegative, positive

__all__ = ["NodalElement", "point_mass", "magnetic_pull"]


@pytree_dataclass
class NodalElement(PyTree):
    """A 4x4 stiffness/damping/mass element between a node's DOFs (x, y, alpha, beta) and ground.

    Parameters
    ----------
    node : int
    K, C, M : (4, 4) arrays, optional
        Stiffness [N/m, N/rad, N m/rad], damping and mass. Omitted ones are zero.
        ``M`` must be symmetric.
    name : str, optional
    """

    node: int = static_field()
    K: Leaf = None
    C: Leaf = None
    M: Leaf = None
    name: str = static_field(default="")

    def __post_init__(self):
        object.__setattr__(self, "node", integer("NodalElement.node", self.node))
        for f in ("K", "C", "M"):
            v = getattr(self, f)
            v = np.zeros((4, 4)) if v is None else v
            v = check_array(f"NodalElement.{f}", v, (4, 4))
            object.__setattr__(self, f, jnp.asarray(v, dtype=jnp.float64))
        check("NodalElement.M", self.M, lambda xp, m: xp.abs(m - m.T) <= 1e-8 * (1.0 + xp.abs(m)),
              "must be symmetric")


def point_mass(node, m, name=""):
    """A point mass ``m`` [kg] at ``node`` (translations only)."""
    m = positive("point_mass.m", m)
    return NodalElement(node=node, M=jnp.diag(jnp.array([1.0, 1.0, 0.0, 0.0])) * m, name=name)


def magnetic_pull(node, k_m, offset, rim_length, name="magnetic pull"):
    """Unbalanced magnetic pull stiffness K_MAG (hydropower thesis 2022 eq. 40-41).

    ``K_MAG = k_m [[1, 0, 0, l], [0, 1, -l, 0], [0, -l, Gamma, 0], [l, 0, 0, Gamma]]``
    with ``Gamma = ((h/2 + l)^3 + (h/2 - l)^3) / (3 h)``.

    Parameters
    ----------
    node : int
        Node of the shaft at the rotor spider.
    k_m : float
        Scalar magnetic stiffness [N/m]; negative for a destabilising pull
        (hydropower thesis 2022 uses -0.2 GN/m). See :func:`magnetic_stiffness` for eq. 42.
    offset : float
        Distance l [m] from the node to the centre of the rotor rim.
    rim_length : float
        Rotor rim length h [m].
    """
    k_m = finite("magnetic_pull.k_m", k_m)
    offset = finite("magnetic_pull.offset", offset)
    rim_length = positive("magnetic_pull.rim_length", rim_length)
    h, l = rim_length, offset
    gam = ((h / 2 + l) ** 3 + (h / 2 - l) ** 3) / (3.0 * h)
    K = k_m * jnp.array([[1.0, 0, 0, l], [0, 1.0, -l, 0], [0, -l, gam, 0], [l, 0, 0, gam]])
    return NodalElement(node=node, K=K, name=name)


def magnetic_stiffness(S_s, r_s, h, p, air_gap, mu0=4e-7 * np.pi):
    """Scalar magnetic stiffness ``k_m = mu0 S_s^2 r_s^3 h pi / (2 p^2 dr^2)`` (hydropower thesis 2022 eq. 42).

    The attraction is destabilising, so use ``-magnetic_stiffness(...)`` as ``k_m``.
    """
    air_gap = positive("magnetic_stiffness.air_gap", air_gap)
    p = positive("magnetic_stiffness.p", p)
    S_s = nonnegative("magnetic_stiffness.S_s", S_s)
    r_s, h = finite("magnetic_stiffness.r_s", r_s), finite("magnetic_stiffness.h", h)
    return mu0 * S_s**2 * r_s**3 * h * np.pi / (2.0 * p**2 * air_gap**2)
