"""Undamped critical speeds: synchronous whirl ``omega = Omega`` of the undamped rotor satisfies
``(K - Omega^2 (M - i G)) phi = 0`` with ``M - iG`` Hermitian: one Hermitian eigenproblem at speed 0
(:func:`synchronous_critical_speeds`), or one per bearing stiffness of a grid, vectorised
(:func:`critical_speed_map`, the undamped critical speed map)."""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import fast_compile_jit, require_x64
from ..._pytree import StaticArray, pytree_dataclass
from ..._results import RESULTS, ResultError
from ..._validate import grid
from ...model.assembly import assemble
from ._modes import whirl_of
from .state_space import node_xy_index

__all__ = ["synchronous_critical_speeds", "CriticalSpeedMap", "critical_speed_map"]


def synchronous_critical_speeds(rotor, n_modes=8, throw=True):
    """Undamped synchronous critical speeds from ``(K - Omega^2 (M - iG)) phi = 0``.

    Valid for a rotor whose stiffness is symmetric (no cross-coupling, no
    circulatory terms) and whose bearings are evaluated at speed 0. Damping is
    ignored. Massless DOFs are allowed.

    Returns
    -------
    speeds : (n_modes,) [rad/s] ascending
    whirl : (n_modes,) int, +1 forward, -1 backward

    Raises
    ------
    rotorjax.ResultError
        ``singular``: with ``throw=True`` (the default; outside jit) when ``K`` is indefinite (a negative
        stiffness, e.g. magnetic pull stronger than the supports), where no real critical speeds of this form
        exist. A free-free rotor (singular ``K``) is handled: its rigid-body modes are deflated (:func:`_sync`).
    """
    require_x64()
    s = assemble(rotor, 0.0)
    K = 0.5 * (s.K + s.K.T)
    if throw and not isinstance(K, jax.core.Tracer):
        ev = np.linalg.eigvalsh(np.asarray(K))
        if not np.all(np.isfinite(ev)) or ev[0] < -_NULL_TOL * max(abs(ev[-1]), 1e-300):
            raise ResultError(
                f"synchronous_critical_speeds: the stiffness matrix at speed 0 is indefinite (smallest eigenvalue "
                f"{ev[0]:.3g}, largest {ev[-1]:.3g}): a negative stiffness (e.g. magnetic pull) exceeds the "
                f"supports, and there are no undamped critical speeds of this form [result code "
                f"{RESULTS.singular}: singular]; throw=False returns the raw numbers.", RESULTS.singular)
    return _sync(s.M, s.G, K, n_modes, *node_xy_index(rotor))


_NULL_TOL = 1e-11     # stiffness eigenvalues below this fraction of the largest are rigid-body (free-free)


def _sync(M, G, K, n_modes, ix, iy):
    """Lowest synchronous critical speeds of ``(K - W^2 B) phi = 0``, ``B = M - i G`` (Hermitian pencil).

    ``mu = 1/W^2`` are the eigenvalues of ``L^-1 B L^-H`` with ``K = L L^H``.  An unsupported (free-free)
    rotor has a singular ``K``: its rigid-body null space ``Z`` (stiffness eigenvalues below ``_NULL_TOL``
    of the largest) is deflated by ``K_p = K + beta B Z Z^H B``.  Every elastic mode satisfies
    ``Z^H B phi = 0`` (premultiply ``K phi = W^2 B phi`` by ``Z^H``), so it is an eigenpair of
    ``(K_p, B)`` unchanged, and ``K_p`` is positive definite; the ``dim Z`` replacement modes lie in
    ``span Z`` and are dropped (``W = inf``), so rigid-body motion (``W = 0``) is not a critical speed.
    """
    kz, Q = jnp.linalg.eigh(K)
    null = kz <= _NULL_TOL * jnp.max(jnp.abs(kz))
    B = M.astype(complex) - 1j * G
    Zm = Q * null[None, :]                                   # null-space columns, the others zeroed
    BZ = B @ Zm
    beta = jnp.max(jnp.abs(kz)) / jnp.maximum(jnp.max(jnp.abs(B)) ** 2, 1e-300)
    Kp = jnp.where(jnp.any(null), K + beta * (BZ @ jnp.conj(BZ.T)), K.astype(complex))
    L = jnp.linalg.cholesky(Kp)
    Li = jax.scipy.linalg.solve_triangular(L, jnp.eye(K.shape[0], dtype=L.dtype), lower=True)
    H = Li @ B @ jnp.conj(Li.T)
    mu, Y = jnp.linalg.eigh(0.5 * (H + jnp.conj(H.T)))
    phi = jnp.conj(Li.T) @ Y
    # replacement modes of the deflated null space: Z^H B phi is not zero for them (0 for elastic modes)
    rz = jnp.linalg.norm(jnp.conj(Zm.T) @ (B @ phi), axis=0) / jnp.maximum(jnp.linalg.norm(B @ phi, axis=0), 1e-300)
    mu = jnp.where(rz > 1e-6, -jnp.inf, mu)
    order = jnp.argsort(-mu)
    mu, phi = mu[order], phi[:, order]
    pos = mu > 1e-300
    Om = jnp.where(pos, 1.0 / jnp.sqrt(jnp.where(pos, mu, 1.0)), jnp.inf)
    whirl, _ = whirl_of(phi, jnp.asarray(ix), jnp.asarray(iy))
    return Om[:n_modes], whirl[:n_modes]


@pytree_dataclass(static=())
class CriticalSpeedMap:
    """Undamped critical speeds against bearing stiffness.

    Attributes
    ----------
    stiffness : (n_k,) bearing stiffness [N/m]
    speeds : (n_k, n_modes) synchronous critical speeds [rad/s]
    whirl : (n_k, n_modes) +1 forward, -1 backward
    """

    stiffness: object
    speeds: object
    whirl: object

    def plot(self, unit="rpm", ax=None):
        """Log-log critical speed map; see :func:`rotorjax.plot.plot_critical_speed_map`."""
        from ...plot import plot_critical_speed_map  # deferred: rotorjax.plot loads matplotlib
        return plot_critical_speed_map(self, unit=unit, ax=ax)


def critical_speed_map(rotor, stiffness, n_modes=8, bearings=None):
    """Undamped critical speed map: critical speeds against bearing stiffness.

    Parameters
    ----------
    rotor : Rotor
    stiffness : (n_k,) array
        Bearing stiffness values [N/m] (applied as ``kxx = kyy = k``, cross
        terms and damping zero) to the chosen bearings.
    n_modes : int
        Critical speeds per stiffness value.
    bearings : sequence of int, optional
        Bearing indices to vary (default all).

    Returns
    -------
    CriticalSpeedMap
    """
    require_x64()
    grid("critical_speed_map.stiffness", stiffness, strictly_positive=True, unit="N/m")
    nb = rotor.n_bearings
    bearings = tuple(range(nb)) if bearings is None else tuple(bearings)
    for i in bearings:
        if not 0 <= i < nb:
            raise ValueError(f"critical_speed_map.bearings: bearing {i} does not exist (rotor has {nb})")
    ix, iy = node_xy_index(rotor)
    sp, wh = _ucs(rotor, jnp.asarray(stiffness, dtype=float), bearings, int(n_modes), StaticArray(ix), StaticArray(iy))
    return CriticalSpeedMap(stiffness=jnp.asarray(stiffness, dtype=float), speeds=sp, whirl=wh)


def _ucs_impl(rotor, ks, bearings, n_modes, ix, iy):
    z = jnp.zeros(())

    def one(k):
        r = rotor
        for i in bearings:
            r = r.with_bearing(i, kxx=k, kyy=k, kxy=z, kyx=z, cxx=z, cyy=z, cxy=z, cyx=z, speeds=None)
        s = assemble(r, 0.0)
        return _sync(s.M, s.G, 0.5 * (s.K + s.K.T), n_modes, np.asarray(ix), np.asarray(iy))

    return jax.vmap(one)(ks)


_ucs = fast_compile_jit(_ucs_impl, static_argnums=(2, 3, 4, 5))
