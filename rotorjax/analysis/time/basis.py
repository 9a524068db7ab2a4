"""Reduction basis for transients with nonlinear force elements.

:func:`transient_basis`: undamped modes plus the static (residual-flexibility) shapes of unit
loads at the element ports, re-orthonormalised by a Rayleigh-Ritz step.
"""
from __future__ import annotations

import numpy as np

from ..._config import require_x64
from ...model.assembly import assemble
from ...reduction import modal_basis
from .ports import check_elements, port_matrix

__all__ = ["transient_basis"]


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
    T : (n_dof, m) numpy array
    """
    require_x64()
    import scipy.linalg     # optional dependency (the `scipy` extra), deferred to the call
    elements = check_elements(rotor, elements)
    T0 = np.asarray(modal_basis(rotor, n_basis, speed))
    if not elements:
        return T0
    s = assemble(rotor, speed)
    M, K = np.asarray(s.M), np.asarray(s.K)
    K = 0.5 * (K + K.T)
    U = port_matrix(rotor, elements)
    for i, e in enumerate(tuple(e.bind(rotor) for e in elements)):
        Ke = np.asarray(e.linearize((0.0, 0.0), (0.0, 0.0), speed, 0.0)[0])
        w, V = np.linalg.eigh(0.5 * (Ke + Ke.T))
        K = K + U[:, 2 * i:2 * i + 2] @ (V * np.maximum(w, 0.0)) @ V.T @ U[:, 2 * i:2 * i + 2].T
    sh = 1e-6 * np.max(np.diag(K) / np.diag(M)) if shift is None else float(shift)
    S = np.linalg.solve(K + sh * M, U)
    S = S - T0 @ (T0.T @ (M @ S))
    g, V = np.linalg.eigh(S.T @ M @ S)
    keep = g > 1e-12 * g.max()
    Phi = np.concatenate([T0, (S @ V[:, keep]) / np.sqrt(g[keep])], axis=1)
    Mr, Kr = Phi.T @ M @ Phi, Phi.T @ K @ Phi
    _, Q = scipy.linalg.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
    return Phi @ Q
