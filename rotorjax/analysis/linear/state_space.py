"""The linear model in state-space form, with M^-1 applied once.

``A(Omega)`` of hydropower thesis 2022 eq. 1-5 / Hassan 2000 eq. 3.62 is affine in the
speed except for the (few) tabulated bearing coefficients, so
:func:`linear_model` forms ``M^-1 [K0, C0, G, Kc1]`` once and each speed adds
only the low-rank bearing terms ``M^-1 P^T K_b(Omega) P``.  The same object
serves the full model (generalised coordinates = free DOFs) and a reduced
model (``q = Phi z``; see :mod:`rotorjax.reduction`).
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import fast_compile_jit, require_x64
from ..._limits import check_memory
from ..._pytree import pytree_dataclass
from ...model.assembly import port_bearing_blocks, index_maps, assemble, assemble_parts, bearing_port_matrix

__all__ = ["LinearModel", "linear_model", "state_matrix", "node_xy_index"]


@pytree_dataclass(static=("n_full",))
class LinearModel:
    """Speed-independent pieces of the state matrix in generalised coordinates ``z``.

    Physical free-DOF displacements are ``q = T z`` (``T is None``: identity).
    """

    MiK: object     # M^-1 (K0 + Kh)
    MiKc1: object   # M^-1 Kc1   (per unit speed)
    MiC: object     # M^-1 C0
    MiG: object     # M^-1 G     (per unit speed)
    MiP: object     # M^-1 P^T   (m, 4 nb)
    P: object       # (4 nb, m): bearing port displacements
    bearings: object
    T: object       # (n_free, m) or None
    n_full: int

    @property
    def n(self):
        """Number of generalised coordinates."""
        return self.MiK.shape[0]


def reduced_parts(rotor):
    """Assembled speed-independent matrices on the free DOFs and the port matrix."""
    p = assemble_parts(rotor)
    free = index_maps(rotor.topology)["free"]
    sel = lambda A: A[np.ix_(free, free)]
    return dict(M=sel(p["M"]), K=sel(p["K0"] + p["Kh"]), C=sel(p["C0"]), G=sel(p["G"]), Kc1=sel(p["Kc1"]),
                P=jnp.asarray(bearing_port_matrix(rotor)))


def linear_model(rotor, basis=None):
    """Build the :class:`LinearModel` of a rotor, full or projected on ``basis``.

    One compiled program per topology (and basis shape), shared by every analysis that starts from the
    linear model (Campbell sweeps, modal analysis, critical speeds, the threshold speed and their
    sensitivities), so a first call of each pays the assembly's compilation once between them.

    Parameters
    ----------
    rotor : Rotor
    basis : (n_free, m) array, optional
        Projection basis ``q = basis @ z``; None for the full model.

    Raises
    ------
    ValueError
        (outside jit) if the mass matrix is singular, e.g. massless DOFs;
        condense them first (:func:`rotorjax.reduction.guyan`).
    """
    require_x64()
    lm, mass_diag = _linear_model_jit(rotor, basis)
    _check_mass(mass_diag)
    return lm


def _linear_model_impl(rotor, basis):
    d = reduced_parts(rotor)
    M, K, C, G, Kc1, P = d["M"], d["K"], d["C"], d["G"], d["Kc1"], d["P"]
    if basis is not None:
        T = basis
        M, K, C, G, Kc1 = (T.T @ X @ T for X in (M, K, C, G, Kc1))
        P = P @ T
    else:
        T = None
    lu = jax.scipy.linalg.lu_factor(M)
    solve = lambda X: jax.scipy.linalg.lu_solve(lu, X)
    m = M.shape[0]
    stacked = solve(jnp.concatenate([K, Kc1, C, G, P.T], axis=1))
    MiK, MiKc1, MiC, MiG, MiP = jnp.split(stacked, np.cumsum([m, m, m, m]), axis=1)
    return LinearModel(MiK=MiK, MiKc1=MiKc1, MiC=MiC, MiG=MiG, MiP=MiP, P=P, bearings=rotor.bearings,
                       T=T, n_full=rotor.n_dof), jnp.diagonal(M)


_linear_model_jit = fast_compile_jit(_linear_model_impl, run_once=True)


def require_mass(rotor, basis=None, mass=True):
    """Raise ``ValueError`` (outside jit) if the model's mass matrix has massless coordinates.

    Also refuses a model too large for the dense analysis (:func:`rotorjax._limits.check_memory`).
    ``mass=False`` skips the mass check, for callers that build :func:`linear_model` (which checks it).
    Does nothing when called under a JAX transformation (traced parameters).
    """
    check_memory("modal analysis", rotor.n_dof, "modal", None if basis is None else np.shape(basis)[-1])
    if not mass or any(isinstance(x, jax.core.Tracer) for x in jax.tree_util.tree_leaves((rotor, basis))):
        return
    M = assemble(rotor, 0.0).M
    _check_mass(jnp.diagonal(M if basis is None else basis.T @ M @ basis))


def _check_mass(mass_diag):
    """Refuse massless generalised coordinates from the mass matrix's diagonal (concrete values only)."""
    if isinstance(mass_diag, jax.core.Tracer):
        return
    d = np.asarray(mass_diag)
    if np.any(d <= 0):
        bad = np.nonzero(d <= 0)[0][:6].tolist()
        raise ValueError(
            f"mass matrix: generalised coordinates {bad} carry no mass (singular M); remove them with "
            "Rotor(fixed=...) or condense them with rotorjax.reduction.guyan before a state-space analysis")


def speed_matrices(lm, speed):
    """``(M^-1 K(Omega), M^-1 (C(Omega) + Omega G))`` at one speed."""
    Kb, Cb = port_bearing_blocks(lm.bearings, speed)
    nb = Kb.shape[0]
    if nb:
        # M^-1 P^T blockdiag(K_b) P as one contraction over the stacked (nb, 4, 4) blocks (no per-bearing
        # Python loop in the traced program); rows of P are bearing-major ports
        MiP3 = lm.MiP.reshape(lm.MiP.shape[0], nb, 4)
        P3 = lm.P.reshape(nb, 4, lm.P.shape[1])
        MiKb = jnp.einsum("mbi,bin->mn", MiP3, jnp.einsum("bij,bjn->bin", Kb, P3))
        MiCb = jnp.einsum("mbi,bin->mn", MiP3, jnp.einsum("bij,bjn->bin", Cb, P3))
    else:
        MiKb = MiCb = 0.0
    MiK = lm.MiK + speed * lm.MiKc1 + MiKb
    MiD = lm.MiC + MiCb + speed * lm.MiG
    return MiK, MiD


def state_matrix(lm, speed):
    """State matrix ``A(Omega)`` for ``z' = A z``, ``z = [q, q']`` (hydropower thesis 2022 eq. 1-5)."""
    MiK, MiD = speed_matrices(lm, speed)
    m = MiK.shape[0]
    return jnp.block([[jnp.zeros((m, m)), jnp.eye(m)], [-MiK, -MiD]])


def node_xy_index(rotor):
    """Static indices, in the free DOFs, of the orbit coordinates used for whirl.

    Returns ``(ix, iy)``, each of length ``2 n_nodes``: entries ``k < n_nodes``
    are node k's translations (x, y); entries ``n_nodes + k`` are its rotations
    (beta, alpha), whose orbit is that of the slopes ``(x', y') = (beta, -alpha)``
    (see :func:`rotorjax.analysis.linear.modal.whirl_of`). -1 marks a fixed DOF.
    """
    free = {g: i for i, g in enumerate(rotor.topology.free)}
    n = rotor.n_nodes
    ix = np.array([free.get(4 * k, -1) for k in range(n)] + [free.get(4 * k + 3, -1) for k in range(n)])
    iy = np.array([free.get(4 * k + 1, -1) for k in range(n)] + [free.get(4 * k + 2, -1) for k in range(n)])
    return ix, iy
