"""Reduction basis for transients with nonlinear force elements.

:func:`transient_basis`: :func:`rotorjax.modal_basis` (undamped modes plus bearing attachment shapes) plus the
static (residual-flexibility) shapes of unit loads at the element ports, re-orthonormalised by the same
Rayleigh-Ritz step (:func:`rotorjax.reduction.rayleigh_ritz`); JAX throughout, like ``modal_basis``.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import require_x64
from ...model.assembly import assemble
from ...reduction import modal_basis, rayleigh_ritz
from .ports import check_elements, port_matrix

__all__ = ["transient_basis"]


@jax.jit
def _port_shapes(M, K, U, Ke, T0, shift):
    """``K_ref`` (symmetric stiffness plus the positive part of each element's linearisation on its ports),
    the port shapes ``S = (K_ref + s M)^-1 U`` made M-orthogonal to ``T0``, and the eigen-decomposition of
    their M-Gram matrix. ``shift`` NaN: ``s = 1e-6 max(diag K_ref / diag M)``."""
    n, n_e = U.shape[0], Ke.shape[0]
    w, V = jnp.linalg.eigh(0.5 * (Ke + jnp.swapaxes(Ke, 1, 2)))
    Kp = jnp.einsum("eij,ej,ekj->eik", V, jnp.maximum(w, 0.0), V)         # positive part of each element
    Ue = U.reshape(n, n_e, 2)
    K = 0.5 * (K + K.T) + jnp.einsum("aei,eij,bej->ab", Ue, Kp, Ue)
    sh = jnp.where(jnp.isnan(shift), 1e-6 * jnp.max(jnp.diag(K) / jnp.diag(M)), shift)
    S = jnp.linalg.solve(K + sh * M, U)
    S = S - T0 @ (T0.T @ (M @ S))
    g, Vg = jnp.linalg.eigh(S.T @ M @ S)
    return K, S, g, Vg


_rayleigh_ritz = jax.jit(rayleigh_ritz)


def transient_basis(rotor, n_basis, elements=(), speed=0.0, shift=None):
    """Reduction basis for transients: :func:`rotorjax.modal_basis` plus attachment shapes at the element ports.

    ``modal_basis`` adds static shapes only at the rotor's own bearings; nonlinear
    elements act elsewhere, so their ports get static (residual-flexibility)
    shapes ``(K_ref + s M)^-1 U`` as well, with ``K_ref`` the symmetric
    stiffness plus each element linearised at zero displacement (positive part).
    The result is re-orthonormalised (``T^T M T = I``) by a Rayleigh-Ritz step.

    Parameters
    ----------
    rotor : Rotor
    n_basis : int
        Undamped modes kept (as for ``modal_basis``).
    elements : sequence of force elements
    speed : float
        Speed for the stiffness.
    shift : float, optional
        Mass shift ``s`` (free-free rotors); default ``1e-6 * max(diag K / diag M)``.

    Returns
    -------
    T : (n_dof, m) JAX array (it was a numpy array before: ``np.asarray(T)`` gives one)
    """
    require_x64()
    elements = check_elements(rotor, elements)
    T0 = modal_basis(rotor, n_basis, speed)
    if not elements:
        return T0
    s = assemble(rotor, speed)
    Ke = jnp.stack([jnp.asarray(e.linearize((0.0, 0.0), (0.0, 0.0), speed, 0.0)[0], float)
                    for e in (e.bind(rotor) for e in elements)])
    K, S, g, V = _port_shapes(s.M, s.K, jnp.asarray(port_matrix(rotor, elements)), Ke, T0,
                              jnp.asarray(np.nan if shift is None else shift, float))
    gn = np.asarray(g)
    keep = np.nonzero(gn > 1e-12 * gn.max())[0]           # independent port shapes (a concrete choice)
    Phi = jnp.concatenate([T0, (S @ V[:, keep]) / jnp.sqrt(g[keep])], axis=1)
    return _rayleigh_ritz(Phi, s.M, K)
