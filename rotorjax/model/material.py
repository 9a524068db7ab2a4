"""Isotropic linear-elastic material."""
from __future__ import annotations

from .._pytree import Leaf, PyTree, pytree_dataclass, static_field
from .._validate import check, finite, is_traced, positive, real, show

__all__ = ["Material"]

_DEFAULT_NU = 0.3


@pytree_dataclass
class Material(PyTree):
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
    All numeric fields are traced pytree leaves (float64): ``jax.grad`` works through
    ``E``, ``G`` and ``rho``, and a Material can be built inside ``jit``/``grad``/``vmap``
    (value checks on traced numbers run at run time, see :mod:`rotorjax._validate`).
    """

    E: Leaf
    rho: Leaf
    G: Leaf = None
    nu: Leaf = None
    name: str = static_field(default="material")

    def __post_init__(self):
        E = positive("Material.E", self.E)
        rho = positive("Material.rho", self.rho)
        nu, G = self.nu, self.G
        in_range = lambda xp, v: (v > -1.0) & (v < 0.5)  # noqa: E731
        if nu is not None:
            nu = finite("Material.nu", nu)
            check("Material.nu", nu, in_range, "Poisson ratio must lie in (-1, 0.5)")
        if G is not None:
            G = positive("Material.G", G)
        if G is None:
            nu = _DEFAULT_NU if nu is None else nu
            G = E / (2.0 * (1.0 + nu))
        elif nu is None:
            nu = E / (2.0 * G) - 1.0
            nu_s = "" if is_traced(nu) else f" {float(nu):.4g}"
            check("Material.G", nu, in_range,
                  f"G={show(G)} with E={show(E)} implies Poisson ratio{nu_s} outside (-1, 0.5)")
        else:
            G_nu = E / (2.0 * (1.0 + nu))
            check("Material.G", (G, G_nu), lambda xp, g, g_nu: xp.abs(g - g_nu) <= 1e-3 * g_nu,
                  f"G={show(G)} disagrees with E={show(E)}, nu={show(nu)} (which give G={show(G_nu)}; "
                  f"they must agree to 0.1 %)")
        for f, v in (("E", E), ("rho", rho), ("G", G), ("nu", nu)):
            object.__setattr__(self, f, real(f"Material.{f}", v))
