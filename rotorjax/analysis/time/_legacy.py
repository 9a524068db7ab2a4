"""The keyword arguments of :func:`rotorjax.transient` before the configuration objects (kept for one release).

Each old keyword maps onto a field of :class:`Forcing`, :class:`Newmark`/:class:`RK4`, :class:`SaveAt` or
:class:`InitialState`; :func:`from_keywords` builds those objects (the same numbers reach the engine) and
warns once per object with a DeprecationWarning naming the new spelling.
"""
from __future__ import annotations

from ..._deprecate import moved
from .forcing import BaseTerms, Forcing
from .solvers import RK4, Newmark
from .state import InitialState, SaveAt

__all__ = ["from_keywords", "LEGACY"]

# old keyword -> (group, field of the new object)
LEGACY = {
    "unbalance": ("forcing", "unbalances"), "gravity": ("forcing", "gravity"), "loads": ("forcing", "loads"),
    "force": ("forcing", "force"), "base": ("forcing", "base"),
    "method": ("solver", None), "beta": ("solver", "beta"), "gamma": ("solver", "gamma"),
    "newton_tol": ("solver", "newton_tol"), "newton_maxiter": ("solver", "max_iter"), "dt": ("solver", "dt"),
    "substeps": ("solver", "substeps"),
    "probes": ("saveat", "probes"), "store_velocity": ("saveat", "velocity"), "checkpoint": ("saveat", "checkpoint"),
    "q0": ("initial", "q"), "v0": ("initial", "v"), "angle0": ("initial", "angle"),
}
_HINT = {"forcing": "forcing=Forcing(unbalances=, gravity=, loads=, force=, base=BaseTerms(...))",
         "solver": "solver=Newmark(beta=, gamma=, newton_tol=, max_iter=, dt=, substeps=) or RK4(dt=, substeps=)",
         "saveat": "saveat=SaveAt(probes=, velocity=, checkpoint=)",
         "initial": "initial=InitialState(q=, v=, angle=)"}


def _base_terms(base):
    """The old ``base=`` tuple ``(C, K0, K1)`` or ``(C, K0, K1, Cs, Ks, coef)`` as :class:`BaseTerms`."""
    if base is None or isinstance(base, BaseTerms):
        return base
    if len(base) == 3:
        return BaseTerms(*base)
    if len(base) == 6:
        return BaseTerms(base[0], base[1], base[2], Cs=base[3], Ks=base[4], coef=base[5])
    raise ValueError(f"base: expected (C_B, K_B0, K_B1) or (C_B, K_B0, K_B1, Cs, Ks, coef), got {len(base)} items")


def from_keywords(where, legacy, forcing=None, solver=None, saveat=None, initial=None, skip=()):
    """``(forcing, solver, saveat, initial)`` from the new objects and the old keywords in ``legacy``.

    An old keyword beside its new object is an error; unknown keywords raise ``TypeError`` (as Python
    does); ``skip`` names old keywords the caller sets itself (refused here). Missing objects get their
    defaults.
    """
    unknown = sorted(n for n in legacy if n not in LEGACY or n in skip)
    if unknown:
        raise TypeError(f"{where}() got unexpected keyword arguments {unknown}")
    given = {"forcing": forcing, "solver": solver, "saveat": saveat, "initial": initial}
    groups = {g: {} for g in given}
    for name, value in legacy.items():
        group, field = LEGACY[name]
        if given[group] is not None:
            raise ValueError(f"{where}: give {group}= or the deprecated '{name}=', not both")
        groups[group][name if field is None else field] = value
    for group, kw in groups.items():
        moved(where, sorted(k for k, (g, _) in LEGACY.items() if g == group and k in legacy), _HINT[group])
    fk = groups["forcing"]
    if "base" in fk:
        fk["base"] = _base_terms(fk["base"])
    forcing = forcing if forcing is not None else Forcing(**fk)
    sk = groups["solver"]
    method = sk.pop("method", "newmark")
    if method not in ("newmark", "rk4"):
        raise ValueError(f"{where}.method: use 'newmark' or 'rk4', got {method!r}")
    if solver is None:
        # RK4 has no Newmark options: as before, beta/gamma/newton_* are ignored with method='rk4'
        solver = (RK4(dt=sk.get("dt"), substeps=sk.get("substeps")) if method == "rk4" else Newmark(**sk))
    saveat = saveat if saveat is not None else SaveAt(**groups["saveat"])
    initial = initial if initial is not None else InitialState(**groups["initial"])
    return forcing, solver, saveat, initial
