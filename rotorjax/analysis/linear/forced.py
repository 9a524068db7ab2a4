"""Steady harmonic forced response: unbalance, harmonic forces and receptance FRFs.

With a force ``f(t) = Re(F e^{i w t})`` the steady particular solution of

    M q'' + (C(W) + W G) q' + K(W) q = f(t)

is ``q(t) = Re(Q e^{i w t})`` with the dynamic stiffness

    D(W, w) Q = F,    D = K(W) - w^2 M + i w (C(W) + W G)

(hydropower thesis 2022 eq. 6-10 in second-order form: eq. 10 is the same system written for
the real state amplitudes ``a, b`` of ``r = a sin(w t) + b cos(w t)``;
Hassan 2000 eq. 3.64-3.65 and section 4.6 solve it as a complex static
problem).  ``W`` is the rotor (reference) speed: it sets the gyroscopic term,
the speed-dependent bearings and the circulatory internal-damping terms;
``w`` is the excitation frequency (``w = W`` for unbalance, times the
shaft's ``|speed ratio|``).

Every point of a sweep is solved in one compiled call: the speeds (or
frequencies) are ``vmap``-ed, in cache-sized batches with ``lax.map``; no
Python loop.  Each point is equilibrated (``D -> S D S`` with
``S = diag(|K| + w^2 |M| + w |C|)^{-1/2}``), LU-factorised once and its
1-norm reciprocal condition number estimated from the same factors with one
extra right-hand side (Dixon 1983: ``||A^-1||_1 >= ||A^-1 r||_1 / ||r||_1``
for a fixed random unimodular ``r``, tight to a modest factor with high
probability, ``~1/eps`` for an exactly singular system).  A point is flagged
``singular`` when that estimate is below ``rcond_tol`` (default ``1e-13``:
relative error bound ``kappa eps`` of a few 1e-3) or the solution is not
finite, e.g. an undamped rotor driven exactly at a natural frequency; its
complex amplitudes are then NaN and its amplitudes ``inf`` - never a
silently wrong finite number, and never an exception inside ``jit``.  The
flag is about ``D``, not the load: an undamped isotropic rotor at a backward
critical speed is flagged even though unbalance does not excite that mode
(the solution is then not unique).  Everything is differentiable (``jax.grad``
through the LU); gradients at singular points are NaN.

A reduced basis ``T`` (``q = T z``, e.g. :func:`rotorjax.modal_basis` or
:func:`rotorjax.guyan`) projects ``M, K, C, G`` and the bearing port matrix
(Rayleigh-Ritz), so the bearing terms stay exact functions of the speed.
"""
from __future__ import annotations

import math

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import fast_compile_jit, require_x64
from ..._deprecate import renamed
from ..._pytree import pytree_dataclass
from ..._limits import check_memory
from ..._results import RESULTS, HasResult
from ..._validate import grid, show
from ...units import LENGTH_SCALE, from_rads
from ...model.rotor import DOF_NAMES
from ._dynamic_stiffness import auto_batch, solver_parts, sweep
from .state_space import node_xy_index
from .unbalance import check_unbalances, peaks, unbalance_load

__all__ = ["ForcedResponse", "FRFResult", "unbalance_response", "harmonic_response", "frequency_response",
           "RCOND_TOL"]

RCOND_TOL = 1e-13       # points with an estimated reciprocal condition number below this are singular


# ------------------------------------------------------------------ validation
def _scalar_speed(name, value):
    if isinstance(value, jax.core.Tracer):
        return value
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 0 or not math.isfinite(float(arr)) or float(arr) < 0:
        raise ValueError(f"{name}: must be a finite non-negative scalar [rad/s], got {show(value)}")
    return value


def _dof_indices(rotor, what, pairs):
    """Free-DOF indices of ``(node, dof)`` pairs (one pair or a sequence); clear ValueError otherwise."""
    if isinstance(pairs, tuple) and len(pairs) == 2 and not isinstance(pairs[0], (tuple, list)):
        pairs = [pairs]
    pairs = [tuple(p) for p in pairs]
    if not pairs:
        raise ValueError(f"{what}: give at least one (node, dof) pair")
    out = []
    for p in pairs:
        if len(p) != 2:
            raise ValueError(f"{what}: entries must be (node, dof) pairs, got {p!r}")
        try:
            out.append(rotor.dof_index(*p))
        except ValueError as e:
            raise ValueError(f"{what}: {str(e).replace('dof_index: ', '')}") from None
    return tuple(pairs), tuple(out)


# ------------------------------------------------------------------ the solver
def _sabs(z):
    """``|z|`` with a zero (not NaN) derivative at ``z = 0``."""
    zero = z == 0
    return jnp.where(zero, 0.0, jnp.abs(jnp.where(zero, 1.0, z)))


def _sangle(z):
    zero = z == 0
    return jnp.where(zero, 0.0, jnp.angle(jnp.where(zero, 1.0, z)))


def _orbit(x, y):
    """Forward/backward circles and ellipse of the orbit ``(Re(x e^{iwt}), Re(y e^{iwt}))``.

    ``x + i y`` (as a point of the plane) ``= p e^{iwt} + conj(m) e^{-iwt}`` with
    ``p = (X + iY)/2``, ``m = (X - iY)/2``: forward radius ``|p|``, backward ``|m|``,
    semi-axes ``|p| + |m|`` and ``||p| - |m||``, major axis at ``(arg p - arg m)/2``.
    """
    p, m = 0.5 * (x + 1j * y), 0.5 * (x - 1j * y)
    rf, rb = _sabs(p), _sabs(m)
    incl = 0.5 * (_sangle(p) - _sangle(m))
    incl = jnp.mod(incl + 0.5 * jnp.pi, jnp.pi) - 0.5 * jnp.pi       # (-pi/2, pi/2]
    return dict(forward=rf, backward=rb, major=rf + rb, minor=jnp.abs(rf - rb), inclination=incl)


def _finish(rotor, parts, speeds, freqs, X, rcond, Kb, Cb, scale, basis, tol):
    """Physical response, node orbits, bearing forces and the singular mask (traced)."""
    q = X[..., 0] * scale[:, None]
    if basis is not None:
        q = q @ basis.T
    sing = (rcond < tol) | ~jnp.all(jnp.isfinite(q), axis=1)
    q = jnp.where(sing[:, None], jnp.nan, q)
    ix, iy = node_xy_index(rotor)
    k = rotor.n_nodes
    pad = jnp.concatenate([q, jnp.zeros((q.shape[0], 1), q.dtype)], axis=1)
    xs, ys = pad[:, ix[:k]], pad[:, iy[:k]]
    orb = _orbit(xs, ys)
    orb = {key: jnp.where(sing[:, None], jnp.inf if key != "inclination" else jnp.nan, v) for key, v in orb.items()}
    nb = Kb.shape[1]
    if nb:
        ports = (q @ parts["P_full"].T).reshape(q.shape[0], nb, 4)
        d = ports[..., :2] - ports[..., 2:]
        Z = Kb + 1j * freqs[:, None, None, None] * Cb
        fb = -jnp.einsum("pbij,pbj->pbi", Z, d)
    else:
        fb = jnp.zeros((q.shape[0], 0, 2), complex)
    return dict(speeds=speeds, frequencies=freqs, response=q, x=xs, y=ys, bearing_forces=fb, singular=sing,
                rcond=rcond, **orb)


def _unbalance_impl(rotor, speeds, unbalances, basis, batch, tol, method):
    parts = solver_parts(rotor, basis, method)
    f0, ratio = unbalance_load(rotor, unbalances)
    freqs = ratio * speeds
    B = (f0 if basis is None else basis.T @ f0)[:, None]
    X, rc, Kb, Cb = sweep(parts, rotor.bearings, speeds, freqs, B, batch)
    return _finish(rotor, parts, speeds, freqs, X, rc, Kb, Cb, freqs**2, basis, tol)


def _harmonic_impl(rotor, speed, freqs, F, basis, batch, tol, method):
    parts = solver_parts(rotor, basis, method)
    speeds = jnp.full_like(freqs, speed)
    B = (F if basis is None else basis.T @ F)[:, None]
    X, rc, Kb, Cb = sweep(parts, rotor.bearings, speeds, freqs, B, batch)
    return _finish(rotor, parts, speeds, freqs, X, rc, Kb, Cb, jnp.ones_like(freqs), basis, tol)


def _frf_impl(rotor, speed, freqs, inp, out, basis, batch, tol, method):
    parts = solver_parts(rotor, basis, method)
    speeds = jnp.full_like(freqs, speed)
    n = rotor.n_dof
    E = jnp.zeros((n, len(inp))).at[np.asarray(inp), np.arange(len(inp))].set(1.0)
    B = (E if basis is None else basis.T @ E).astype(complex)
    X, rc, _, _ = sweep(parts, rotor.bearings, speeds, freqs, B, batch)
    H = X[:, np.asarray(out), :] if basis is None else jnp.einsum("oi,pij->poj", basis[np.asarray(out)], X)
    sing = (rc < tol) | ~jnp.all(jnp.isfinite(H), axis=(1, 2))
    H = jnp.where(sing[:, None, None], jnp.nan, H)
    return dict(frequencies=freqs, H=H, singular=sing, rcond=rc)


_unbalance_jit = fast_compile_jit(_unbalance_impl, static_argnums=(4, 5, 6))
_harmonic_jit = fast_compile_jit(_harmonic_impl, static_argnums=(5, 6, 7))
_frf_jit = fast_compile_jit(_frf_impl, static_argnums=(3, 4, 6, 7, 8))


# ------------------------------------------------------------------ results
@pytree_dataclass(static=("topology", "kind"))
class ForcedResponse(HasResult):
    """Steady harmonic response over a sweep (unbalance: speeds; harmonic force: frequencies).

    Motion is ``Re(A e^{i w t})`` for every complex amplitude ``A``.

    Attributes
    ----------
    speeds : (n,) rotor reference speed [rad/s] of each point
    frequencies : (n,) excitation frequency ``w`` [rad/s] (unbalance: ``|r| speed``)
    response : (n, n_dof) complex amplitudes on the free DOFs [m, rad]
    x, y : (n, n_nodes) complex translation amplitudes of each node (0 where fixed)
    forward, backward : (n, n_nodes) forward / backward circle radii ``|X + iY|/2``, ``|X - iY|/2``
    major, minor : (n, n_nodes) orbit ellipse semi-axes (``forward + backward``, ``|forward - backward|``)
    inclination : (n, n_nodes) angle of the major axis from ``x`` towards ``y`` [rad], in (-pi/2, pi/2]
    bearing_forces : (n, n_bearings, 2) complex force of each bearing on its journal (x, y) [N],
        ``f = -(K_b + i w C_b) d`` with ``d`` the journal displacement relative to the other side
        (ground, support or second node); the force transmitted to the other side is ``-f``
    singular : (n,) bool, True where the solve is singular (amplitudes inf, complex values NaN);
        :attr:`result` gives the same as :data:`rotorjax.RESULTS` codes (``check()`` raises on one)
    rcond : (n,) estimated reciprocal condition number of the equilibrated dynamic stiffness
    kind : ``'unbalance'`` or ``'harmonic'``
    """

    speeds: object
    frequencies: object
    response: object
    x: object
    y: object
    forward: object
    backward: object
    major: object
    minor: object
    inclination: object
    bearing_forces: object
    singular: object
    rcond: object
    topology: object = None
    kind: str = "unbalance"

    @property
    def result(self):
        """(n,) :data:`rotorjax.RESULTS` code per point: ``singular`` where the solve was singular."""
        return jnp.where(jnp.asarray(self.singular), RESULTS.singular, RESULTS.successful).astype(jnp.int32)

    @property
    def x_axis(self):
        """Sweep variable: ``speeds`` for unbalance responses, ``frequencies`` otherwise."""
        return self.speeds if self.kind == "unbalance" else self.frequencies

    @property
    def whirl(self):
        """(n, n_nodes) int: +1 forward orbit, -1 backward, 0 straight line / no motion."""
        d = np.asarray(self.forward) - np.asarray(self.backward)
        tol = 1e-9 * np.maximum(np.asarray(self.major), 1e-300)
        return np.where(d > tol, 1, np.where(d < -tol, -1, 0))

    def dof(self, node, dof):
        """Complex amplitude series of ``(node, dof)``; ``dof`` a DOF name or a probe angle [rad].

        A probe at angle ``theta`` from ``x`` towards ``y`` reads ``x cos(theta) + y sin(theta)``.
        """
        self._check_node(node)
        if isinstance(dof, str):
            if dof == "x":
                return np.asarray(self.x)[:, node]
            if dof == "y":
                return np.asarray(self.y)[:, node]
            if dof not in DOF_NAMES:
                raise ValueError(f"dof: unknown DOF {dof!r}; use one of {DOF_NAMES}, 'major', 'minor', "
                                 "'forward', 'backward' or a probe angle")
            g = 4 * node + DOF_NAMES.index(dof)
            free = self.topology.free
            if g not in free:
                return np.zeros(np.shape(self.response)[0], complex)
            return np.asarray(self.response)[:, free.index(g)]
        th = float(dof)
        return np.cos(th) * np.asarray(self.x)[:, node] + np.sin(th) * np.asarray(self.y)[:, node]

    def amplitude(self, node, dof="major"):
        """Amplitude series (``inf`` at singular points) of a DOF, probe angle or orbit measure."""
        self._check_node(node)
        if isinstance(dof, str) and dof in ("major", "minor", "forward", "backward"):
            return np.asarray(getattr(self, dof))[:, node]
        a = np.abs(self.dof(node, dof))
        return np.where(np.asarray(self.singular), np.inf, a)

    def phase(self, node, dof="x"):
        """Phase [rad] of a DOF or probe: ``x(t) = |X| cos(w t + phase)`` (NaN where singular)."""
        return np.angle(self.dof(node, dof))

    def index(self, value):
        """Index of the grid point nearest to ``value`` (speed or frequency, rad/s)."""
        return int(np.argmin(np.abs(np.asarray(self.x_axis) - float(value))))

    def table(self, node, dof="major", speed_unit="rpm", every=None, length_unit="um", *, unit=None):
        """Text table of amplitude and phase at ``node`` over the sweep."""
        speed_unit = renamed("ForcedResponse.table", "unit", unit, "speed_unit", speed_unit)
        f = LENGTH_SCALE[length_unit]
        x = np.asarray(self.x_axis)
        a = self.amplitude(node, dof) * f
        ph = np.degrees(self.phase(node, "x" if isinstance(dof, str) and dof not in DOF_NAMES else dof))
        step = every or max(1, len(x) // 20)
        name = "speed" if self.kind == "unbalance" else "frequency"
        lines = [f"{name + ' [' + speed_unit + ']':>16} {'amp ' + str(dof) + ' [' + length_unit + ']':>18} "
                 f"{'phase [deg]':>12} singular"]
        for i in range(0, len(x), step):
            lines.append(f"{float(from_rads(x[i], speed_unit)):16.6g} {a[i]:18.6g} {ph[i]:12.2f} "
                         f"{bool(np.asarray(self.singular)[i])}")
        return "\n".join(lines)

    def _check_node(self, node):
        n = self.topology.n_nodes
        if not isinstance(node, (int, np.integer)) or not 0 <= node < n:
            raise ValueError(f"node {node!r} does not exist (nodes 0..{n - 1})")

    def peaks(self, node, dof="major", operating=None, min_relative=1e-3):
        """Response peaks with API 684 amplification factors; see :func:`rotorjax.peaks`."""
        return peaks(self, node, dof, operating=operating, min_relative=min_relative)

    def plot(self, node, dof="major", **kw):
        """Bode plot; see :func:`rotorjax.plot.plot_bode`."""
        from ...plot.forced import plot_bode  # deferred: rotorjax.plot loads matplotlib
        return plot_bode(self, node, dof, **kw)

    def plot_polar(self, node, dof="x", **kw):
        """Polar (Nyquist) plot; see :func:`rotorjax.plot.plot_polar`."""
        from ...plot.forced import plot_polar  # deferred: rotorjax.plot loads matplotlib
        return plot_polar(self, node, dof, **kw)

    def plot_orbit(self, at, nodes=None, **kw):
        """Orbits at one speed; see :func:`rotorjax.plot.plot_orbit`."""
        from ...plot.forced import plot_orbit  # deferred: rotorjax.plot loads matplotlib
        return plot_orbit(self, at, nodes, **kw)


@pytree_dataclass(static=("inputs", "outputs"))
class FRFResult(HasResult):
    """Receptance frequency response functions at one rotor speed.

    Attributes
    ----------
    speed : rotor speed [rad/s]
    frequencies : (n,) excitation frequencies [rad/s]
    H : (n, n_outputs, n_inputs) complex receptance ``Q_out / F_in`` [m/N, rad/(N m), ...]
    singular : (n,) bool (H is NaN there)
    rcond : (n,) estimated reciprocal condition number
    inputs, outputs : tuples of (node, dof)
    """

    speed: object
    frequencies: object
    H: object
    singular: object
    rcond: object
    inputs: tuple = ()
    outputs: tuple = ()

    @property
    def result(self):
        """(n,) :data:`rotorjax.RESULTS` code per point: ``singular`` where the solve was singular."""
        return jnp.where(jnp.asarray(self.singular), RESULTS.singular, RESULTS.successful).astype(jnp.int32)

    def get(self, output, input):
        """Complex receptance series for one ``output`` and ``input`` (node, dof) pair."""
        try:
            i = self.outputs.index(tuple(output))
            j = self.inputs.index(tuple(input))
        except ValueError:
            raise ValueError(f"FRFResult.get: pair not computed; outputs {self.outputs}, inputs {self.inputs}") \
                from None
        return np.asarray(self.H)[:, i, j]

    @property
    def magnitude(self):
        """``|H|`` (inf where singular)."""
        return np.where(np.asarray(self.singular)[:, None, None], np.inf, np.abs(np.asarray(self.H)))

    @property
    def phase(self):
        """``angle(H)`` [rad]."""
        return np.angle(np.asarray(self.H))

    def plot(self, pairs=None, **kw):
        """Magnitude and phase; see :func:`rotorjax.plot.plot_frf`."""
        from ...plot.forced import plot_frf  # deferred: rotorjax.plot loads matplotlib
        return plot_frf(self, pairs, **kw)


# ------------------------------------------------------------------ public API
def unbalance_response(rotor, speeds, unbalances, basis=None, batch=None, rcond_tol=RCOND_TOL, method="auto"):
    """Steady synchronous unbalance response over a speed grid (one compiled, vectorised call).

    Solves ``(K(W) - w^2 M + i w (C(W) + W G)) Q = w^2 f0`` at each speed ``W``
    with ``w = |r| W`` (``r``: speed ratio of the unbalanced shaft) and ``f0``
    the unbalance load of Hassan 2000 eq. 3.57-3.60 (force convention in
    :mod:`rotorjax.analysis.linear.unbalance`: ``Fx = m e w^2 e^{i phi}``,
    ``Fy = -i m e w^2 e^{i phi}``). Speed-dependent bearings are evaluated
    at each speed.

    Parameters
    ----------
    rotor : Rotor
    speeds : (n,) array
        Reference speeds [rad/s], finite and non-negative.
    unbalances : Unbalance or sequence of Unbalance
        Acting together (one load case); all on shafts with the same ``|r|``.
    basis : (n_dof, m) array, optional
        Reduced basis ``q = basis @ z`` (:func:`rotorjax.modal_basis`, :func:`rotorjax.guyan`).
    batch : int, optional
        Points per ``vmap`` batch (default: about 10 MB of matrices per batch, which keeps
        the batch in cache; larger batches are slower on CPU).
    rcond_tol : float
        Points whose estimated reciprocal condition number is below this are flagged ``singular``.
    method : {'auto', 'banded', 'dense'}
        Factorisation of the full model's dynamic stiffness: ``'auto'`` (default) uses the banded LU
        with partial pivoting on a reverse Cuthill-McKee ordering for models of 60 DOFs or more with a
        narrow band, else LAPACK's dense LU; both solve the same system to round-off (see
        :mod:`rotorjax.analysis.linear._dynamic_stiffness`). A reduced ``basis`` is always solved densely.

    Returns
    -------
    ForcedResponse

    Raises
    ------
    ValueError
        Bad speeds (negative, NaN), unbalance on a missing node or element, mismatched basis.
    """
    require_x64()
    grid("unbalance_response.speeds", speeds)
    unbalances = check_unbalances(rotor, unbalances)
    speeds = jnp.atleast_1d(jnp.asarray(speeds, dtype=float))
    _check_basis("unbalance_response", rotor, basis)
    method = _check_method("unbalance_response", method, basis)
    out = _unbalance_jit(rotor, speeds, unbalances, basis, auto_batch(rotor, basis, speeds.shape[0], batch, method),
                         float(rcond_tol), method)
    return ForcedResponse(topology=rotor.topology, kind="unbalance", **out)


def harmonic_response(rotor, speed, frequencies, forces, basis=None, batch=None, rcond_tol=RCOND_TOL,
                      method="auto"):
    """Steady response to harmonic forces at frequencies other than the rotor speed.

    Example: Hassan 2000 Appendix B case 5, ``F = 10 sin(100 t)`` kN in ``y`` at
    1000 rpm: ``harmonic_response(rotor, rpm_to_rads(1000), 100.0,
    [(node, 'y', 1e4, -pi/2)])`` (``sin(w t) = cos(w t - pi/2)``).

    Parameters
    ----------
    rotor : Rotor
    speed : float
        Rotor speed [rad/s] (gyroscopics, speed-dependent bearings; bearing
        coefficients depend on the speed only, not on ``w``).
    frequencies : float or (n,) array
        Excitation frequencies ``w`` [rad/s], finite and non-negative.
    forces : sequence of (node, dof, amplitude[, phase]) or (n_dof,) complex array
        Each force is ``amplitude cos(w t + phase)`` on ``(node, dof)`` (a moment
        for ``'alpha'``/``'beta'``); ``amplitude`` may be complex (then
        ``Re(amplitude e^{i phase} e^{i w t})``) and traced. An array gives the
        complex amplitudes on the free DOFs directly.
    basis, batch, rcond_tol, method
        As in :func:`unbalance_response`.

    Returns
    -------
    ForcedResponse
        With ``kind = 'harmonic'`` (``x_axis`` is the frequencies).
    """
    require_x64()
    _scalar_speed("harmonic_response.speed", speed)
    grid("harmonic_response.frequencies", frequencies)
    F = _force_vector(rotor, forces)
    freqs = jnp.atleast_1d(jnp.asarray(frequencies, dtype=float))
    _check_basis("harmonic_response", rotor, basis)
    out = _harmonic_jit(rotor, jnp.asarray(speed, dtype=float), freqs, F, basis,
                        auto_batch(rotor, basis, freqs.shape[0], batch, method), float(rcond_tol),
                        _check_method("harmonic_response", method, basis))
    return ForcedResponse(topology=rotor.topology, kind="harmonic", **out)


def frequency_response(rotor, speed, frequencies, input_dof, output_dof, basis=None, batch=None,
                       rcond_tol=RCOND_TOL, method="auto"):
    """Receptance FRFs ``H_oi(w) = [D(speed, w)^-1]_oi`` between (node, dof) pairs.

    Parameters
    ----------
    rotor : Rotor
    speed : float
        Rotor speed [rad/s].
    frequencies : float or (n,) array
        Excitation frequencies [rad/s], finite and non-negative.
    input_dof, output_dof : (node, dof) or sequence of them
        ``dof`` one of ``'x', 'y', 'alpha', 'beta'``; all inputs are solved together
        (one LU per frequency).
    basis, batch, rcond_tol, method
        As in :func:`unbalance_response`.

    Returns
    -------
    FRFResult
        ``H[k, o, i]``: output ``o`` per unit harmonic input ``i`` at ``frequencies[k]``.
    """
    require_x64()
    _scalar_speed("frequency_response.speed", speed)
    grid("frequency_response.frequencies", frequencies)
    ins, ii = _dof_indices(rotor, "frequency_response.input_dof", input_dof)
    outs, oi = _dof_indices(rotor, "frequency_response.output_dof", output_dof)
    freqs = jnp.atleast_1d(jnp.asarray(frequencies, dtype=float))
    _check_basis("frequency_response", rotor, basis)
    out = _frf_jit(rotor, jnp.asarray(speed, dtype=float), freqs, ii, oi, basis,
                   auto_batch(rotor, basis, freqs.shape[0], batch, method), float(rcond_tol),
                   _check_method("frequency_response", method, basis))
    return FRFResult(speed=jnp.asarray(speed, dtype=float), inputs=ins, outputs=outs, **out)


def _check_method(what, method, basis):
    if method not in ("auto", "banded", "dense"):
        raise ValueError(f"{what}.method: one of 'auto', 'banded', 'dense', got {method!r}")
    if method == "banded" and basis is not None:
        raise ValueError(f"{what}.method: 'banded' solves the full model; a reduced basis is solved densely")
    return method


def _check_basis(what, rotor, basis):
    check_memory(what, rotor.n_dof, "forced", None if basis is None else np.shape(basis)[-1])
    if basis is None:
        return rotor.n_dof
    if basis.ndim != 2 or basis.shape[0] != rotor.n_dof:
        raise ValueError(f"{what}.basis: expected shape ({rotor.n_dof}, m), got {tuple(basis.shape)}")
    return basis.shape[1]


def _force_vector(rotor, forces):
    """Complex free-DOF force amplitudes from ``(node, dof, amplitude[, phase])`` entries or an array."""
    n = rotor.n_dof
    if hasattr(forces, "shape") and not isinstance(forces, (list, tuple)):
        F = jnp.asarray(forces, dtype=complex)
        if F.shape != (n,):
            raise ValueError(f"harmonic_response.forces: an array must have shape ({n},), got {F.shape}")
        return F
    if isinstance(forces, tuple) and forces and not isinstance(forces[0], (tuple, list)):
        forces = [forces]
    forces = list(forces)
    if not forces:
        raise ValueError("harmonic_response.forces: give at least one (node, dof, amplitude[, phase]) entry")
    F = jnp.zeros(n, dtype=complex)
    for f in forces:
        f = tuple(f)
        if len(f) not in (3, 4):
            raise ValueError(f"harmonic_response.forces: entries are (node, dof, amplitude[, phase]), got {f!r}")
        try:
            i = rotor.dof_index(f[0], f[1])
        except ValueError as e:
            raise ValueError(f"harmonic_response.forces: {str(e).replace('dof_index: ', '')}") from None
        amp, ph = f[2], (f[3] if len(f) == 4 else 0.0)
        for v in (amp, ph):
            if not isinstance(v, jax.core.Tracer) and not np.all(np.isfinite(np.asarray(v, dtype=complex))):
                raise ValueError(f"harmonic_response.forces: amplitude and phase must be finite, got {f!r}")
        F = F.at[i].add(jnp.asarray(amp, dtype=complex) * jnp.exp(1j * jnp.asarray(ph, dtype=float)))
    return F
