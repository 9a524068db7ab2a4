"""Reduced-order bases: Guyan condensation and undamped-mode (Ritz) bases.

A basis ``T`` (n_dof x m) maps generalised coordinates to the free DOFs,
``q = T z``; every analysis that accepts ``basis=`` projects
``M, K, C, G`` to ``T^T X T`` (Rayleigh-Ritz).

* :func:`guyan`: static condensation onto master DOFs (Guyan 1965).  Exact for
  slave DOFs that carry no mass, damping or gyroscopic terms, e.g. the massless
  shaft of the Jeffcott rotor in hydropower thesis 2022 section 2.3 ("a static reduced system
  where the disk's degrees of freedom are the master degrees of freedom").
* :func:`modal_basis`: the lowest undamped modes of ``(K_sym(Omega_ref), M)``
  from one symmetric ``eigh``, augmented with static attachment shapes at the
  bearing DOFs (residual flexibility, so speed-dependent or cross-coupled
  bearing coefficients are represented), re-orthonormalised by a Rayleigh-Ritz
  step.  The basis is held fixed (``stop_gradient``) under differentiation.
"""
from __future__ import annotations

import functools

import numpy as np
import jax
import jax.numpy as jnp

from ._config import fast_compile_jit, require_x64
from .model.assembly import assemble, bearing_port_matrix

__all__ = ["guyan", "modal_basis",
           # the two compiled stages of modal_basis, internal (also used by the refined Campbell sweep)
           "basis_stage1", "basis_stage2", "rayleigh_ritz"]


def guyan(rotor, masters, speed=0.0):
    """Guyan (static) condensation basis onto master DOFs.

    Parameters
    ----------
    rotor : Rotor
    masters : sequence of (node, dof)
        Master DOFs, e.g. ``[(1, 'x'), (1, 'y'), (1, 'alpha'), (1, 'beta')]``.
    speed : float
        Speed at which the stiffness (bearings) is evaluated.

    Returns
    -------
    T : (n_dof, n_masters) array with ``T[masters] = I`` and
        ``T[slaves] = -K_ss^-1 K_sm``.
    """
    require_x64()
    mi = tuple(rotor.dof_index(n, d) for n, d in masters)
    if len(set(mi)) != len(mi):
        raise ValueError(f"guyan.masters: repeated DOFs in {masters!r}")
    return _guyan(rotor, jnp.asarray(speed, dtype=float), mi)


@functools.partial(jax.jit, static_argnums=2)
def _guyan(rotor, speed, mi):
    K = assemble(rotor, speed).K
    K = 0.5 * (K + K.T)
    n = K.shape[0]
    si = [i for i in range(n) if i not in set(mi)]
    mi_a, si_a = np.asarray(mi), np.asarray(si, dtype=int)
    T = jnp.zeros((n, len(mi)))
    T = T.at[mi_a, np.arange(len(mi))].set(1.0)
    if si:
        Kss = K[np.ix_(si_a, si_a)]
        Ksm = K[np.ix_(si_a, mi_a)]
        T = T.at[si_a, :].set(-jnp.linalg.solve(Kss, Ksm))
    return T


def modal_basis(rotor, n_basis, speed=0.0, attachment=True, shift=None):
    """Undamped-mode Ritz basis with bearing attachment shapes.

    Parameters
    ----------
    rotor : Rotor
    n_basis : int
        Number of undamped modes of ``(K_sym, M)`` kept (about 2-3 times the
        number of modes to be analysed is a good start).
    speed : float
        Reference speed for the bearing stiffness.
    attachment : bool
        Add static shapes ``(K + shift M)^-1 P^T`` of the bearing DOFs.
    shift : float, optional
        Mass shift for the attachment shapes (needed for free-free rotors);
        default ``1e-6 * max(diag(K)/diag(M))``.

    Returns
    -------
    T : (n_dof, m) M-orthonormal basis (``T^T M T = I``), ``m = n_basis``
        plus the number of independent attachment shapes.
    """
    require_x64()
    n = rotor.n_dof
    if not 1 <= int(n_basis) <= n:
        raise ValueError(f"modal_basis.n_basis: must be between 1 and {n}, got {n_basis}")
    P = bearing_port_matrix(rotor)
    P = P[np.abs(P).sum(axis=1) > 0] if attachment else P[:0]
    Phi, S, g, U, ok = basis_stage1(rotor, jnp.asarray(speed, dtype=float), int(n_basis), jnp.asarray(P),
                                      None if shift is None else jnp.asarray(shift, dtype=float))
    if not bool(ok):
        raise ValueError("modal_basis: the mass matrix is not positive definite (massless DOFs?); use guyan()")
    keep = np.asarray(g) > 1e-10 if P.shape[0] else np.zeros(0, bool)
    keep &= np.cumsum(keep[::-1])[::-1] <= n - int(n_basis)      # never more columns than DOFs
    return basis_stage2(rotor, jnp.asarray(speed, dtype=float), Phi, S, g, U, jnp.asarray(np.nonzero(keep)[0]))


# the two stages run once per basis (assembly, a symmetric eig, a few solves: LAPACK-bound): compiled with
# rotorjax._config.RUN_ONCE_OPTIONS at top level
@functools.partial(fast_compile_jit, run_once=True, static_argnums=2)
def basis_stage1(rotor, speed, n_basis, P, shift):
    """First stage of :func:`modal_basis` (internal): the ``n_basis`` lowest undamped modes ``Phi`` at
    ``speed`` and the static shapes ``S`` of the load patterns ``P`` (rows) made M-orthogonal to them, with
    the eigen-decomposition ``g, U`` of their M-Gram matrix (``g`` relative to the shapes' size); ``ok`` is
    False when the mass matrix is not positive definite."""
    s = assemble(rotor, speed)
    M = jax.lax.stop_gradient(s.M)
    K = jax.lax.stop_gradient(0.5 * (s.K + s.K.T))
    n = M.shape[0]
    L = jnp.linalg.cholesky(M)
    ok = jnp.all(jnp.isfinite(L))
    Li = jax.scipy.linalg.solve_triangular(L, jnp.eye(n), lower=True)
    _, Y = jnp.linalg.eigh(Li @ K @ Li.T)
    Phi = Li.T @ Y[:, :n_basis]
    if P.shape[0] == 0:
        z = jnp.zeros((n, 0))
        return Phi, z, jnp.zeros(0), jnp.zeros((0, 0)), ok
    sh = 1e-6 * jnp.max(jnp.diag(K) / jnp.diag(M)) if shift is None else shift
    S = jnp.linalg.solve(K + sh * M, P.T)
    size = jnp.max(jnp.sum(S * (M @ S), axis=0))   # M-norm^2 of the shapes before projection
    S = S - Phi @ (Phi.T @ (M @ S))           # M-orthogonal to the kept modes
    g, U = jnp.linalg.eigh(S.T @ M @ S)
    # what remains after projection is only kept when it is not round-off of the original shapes
    return Phi, S, g / size, U, ok


@functools.partial(fast_compile_jit, run_once=True)
def basis_stage2(rotor, speed, Phi, S, g, U, keep):
    """Second stage of :func:`modal_basis` (internal): the basis ``[Phi, S U_keep]`` with the kept static
    directions ``keep`` (indices into ``g``) scaled and mass-orthonormalised."""
    s = assemble(rotor, speed)
    M = jax.lax.stop_gradient(s.M)
    K = jax.lax.stop_gradient(0.5 * (s.K + s.K.T))
    if keep.shape[0]:
        Sk = S @ U[:, keep]
        Sk = Sk / jnp.sqrt(jnp.sum(Sk * (M @ Sk), axis=0))[None, :]
        Phi = jnp.concatenate([Phi, Sk], axis=1)
    return jax.lax.stop_gradient(rayleigh_ritz(Phi, M, K))


def rayleigh_ritz(Phi, M, K):
    """The basis ``Phi Q`` of the same subspace, M-orthonormal (``T^T M T = I``) and diagonalising the
    symmetric ``K`` (internal; the last step of every modal basis): the projected generalised eigenproblem
    ``(Phi^T K Phi) Q = (Phi^T M Phi) Q Lambda`` by Cholesky reduction (Golub & Van Loan 2013, section 8.7)."""
    Mr = Phi.T @ M @ Phi
    Kr = Phi.T @ K @ Phi
    Lr = jnp.linalg.cholesky(0.5 * (Mr + Mr.T))
    Lri = jax.scipy.linalg.solve_triangular(Lr, jnp.eye(Mr.shape[0]), lower=True)
    _, Q = jnp.linalg.eigh(Lri @ Kr @ Lri.T)
    return Phi @ (Lri.T @ Q)
