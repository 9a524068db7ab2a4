"""Rigid disk (Hassan 2000 eq. 3.56; hydropower thesis 2022 eq. 12-13, 21-23)."""
from __future__ import annotations

import math

import jax.numpy as jnp

from .._pytree import Leaf, PyTree, pytree_dataclass, static_field
from .._validate import show, check, integer, nonnegative, positive
from .material import Material

__all__ = ["Disk", "disk_matrices"]


def disk_matrices(m, Id, Ip):
    """Mass and gyroscopic matrices of a rigid disk on DOFs (x, y, alpha, beta).

    ``M = diag(m, m, Id, Id)`` and ``G[2, 3] = Ip = -G[3, 2]`` (hydropower thesis 2022 eq. 12-13),
    so that ``M q'' + Omega G q' + K q = 0`` gives forward whirl rising with speed.
    """
    z = jnp.zeros_like(m)
    M = jnp.diag(jnp.stack([m, m, Id, Id]))
    G = jnp.array([[0.0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1.0], [0, 0, -1.0, 0]]) * (Ip + z)
    return M, G


@pytree_dataclass
class Disk(PyTree):
    """Rigid disk at a node.

    Parameters
    ----------
    node : int
        Node number.
    m : float
        Mass [kg].
    Id : float
        Diametral moment of inertia [kg m^2].
    Ip : float
        Polar moment of inertia [kg m^2].
    name : str, optional
    """

    node: int = static_field()
    m: Leaf = None
    Id: Leaf = None
    Ip: Leaf = None
    name: str = static_field(default="")

    def __post_init__(self):
        object.__setattr__(self, "node", integer("Disk.node", self.node))
        object.__setattr__(self, "m", positive("Disk.m", self.m))
        object.__setattr__(self, "Id", nonnegative("Disk.Id", self.Id))
        object.__setattr__(self, "Ip", nonnegative("Disk.Ip", self.Ip))

    @classmethod
    def from_geometry(cls, node, material, width, outer_diameter, inner_diameter=0.0, name=""):
        """Disk from its geometry (hydropower thesis 2022 eq. 21-23, hollow form).

        ``m = rho pi w (R^2 - r^2)``, ``Ip = m (R^2 + r^2) / 2``,
        ``Id = m (R^2 + r^2) / 4 + m w^2 / 12``.

        Parameters
        ----------
        node : int
        material : Material
        width : float
            Axial thickness [m].
        outer_diameter, inner_diameter : float
            [m]; the inner diameter must be below the outer one.
        """
        if not isinstance(material, Material):
            raise ValueError(f"Disk.material: expected a Material, got {material!r}")
        width = positive("Disk.width", width)
        outer_diameter = positive("Disk.outer_diameter", outer_diameter)
        inner_diameter = nonnegative("Disk.inner_diameter", inner_diameter)
        check("Disk.inner_diameter", (inner_diameter, outer_diameter), lambda xp, di, do: di < do,
              f"must be below outer_diameter ({show(outer_diameter)})")
        R2, r2 = (outer_diameter / 2) ** 2, (inner_diameter / 2) ** 2
        m = material.rho * math.pi * width * (R2 - r2)
        Ip = 0.5 * m * (R2 + r2)
        Id = 0.25 * m * (R2 + r2) + m * width**2 / 12.0
        return cls(node=node, m=m, Id=Id, Ip=Ip, name=name)
