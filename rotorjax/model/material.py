"""Isotropic linear-elastic material."""
from __future__ import annotations

from .._pytree import pytree_dataclass
from .._validate import positive, finite

__all__ = ["Material"]

_DEFAULT_NU = 0.3


@pytree_dataclass(static=("name",))
class Material:
    """Isotropic material.

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    rho : float
        Density [kg/m^3].
    G : float, optional
        Shear modulus [Pa]. If omitted it follows from ``nu``.
    nu : float, optional
        Poisson's ratio, in (-1, 0.5). If both ``G`` and ``nu`` are omitted,
        ``nu = 0.3`` is assumed (steel). If both are given they must agree with
        ``G = E / (2 (1 + nu))`` to 0.1 %.
    name : str, optional
        A label.

    Notes
    -----
    All numeric fields are traced pytree leaves: ``jax.grad`` works through
    ``E``, ``G`` and ``rho``.
    """

    E: object
    rho: object
    G: object = None
    nu: object = None
    name: str = "material"

    def __post_init__(self):
        positive("Material.E", self.E)
        positive("Material.rho", self.rho)
        nu, G = self.nu, self.G
        if nu is not None:
            finite("Material.nu", nu)
            if not (-1.0 < float(nu) < 0.5):
                raise ValueError(f"Material.nu: Poisson ratio must lie in (-1, 0.5), got {nu!r}")
        if G is not None:
            positive("Material.G", G)
        if G is None:
            nu = _DEFAULT_NU if nu is None else nu
            G = self.E / (2.0 * (1.0 + nu))
        elif nu is None:
            nu = self.E / (2.0 * G) - 1.0
            if not (-1.0 < float(nu) < 0.5):
                raise ValueError(
                    f"Material.G: G={G!r} with E={self.E!r} implies Poisson ratio {float(nu):.4g} outside (-1, 0.5)")
        else:
            G_nu = self.E / (2.0 * (1.0 + nu))
            if abs(float(G) - float(G_nu)) > 1e-3 * float(G_nu):
                raise ValueError(
                    f"Material.G: G={G!r} disagrees with E={self.E!r}, nu={nu!r} (which give G={float(G_nu):.6g})")
        object.__setattr__(self, "G", G)
        object.__setattr__(self, "nu", nu)
