"""Campbell diagram: modes over a speed grid, ``jit`` + ``vmap``, tracked by MAC.

All speeds are solved in one vectorised call (``vmap`` of the state-space
eigenproblem; ``lax.map`` in batches when memory would be too large), then
modes are followed from speed to speed by the modal assurance criterion
``MAC(u, v) = |u^H v|^2 / (|u|^2 |v|^2)`` with a greedy one-to-one assignment
inside a ``lax.scan`` - not by sorting frequencies, so crossing and veering
curves keep their identity.
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from .._config import require_x64
from .._pytree import pytree_dataclass
from .._validate import speeds_array
from .linear import linear_model, node_xy_index, require_mass
from .modal import modal_core, modal_quantities

__all__ = ["CampbellResult", "campbell", "track_modes", "mac"]


def mac(U, V):
    """MAC matrix between the columns of ``U`` (n, a) and ``V`` (n, b)."""
    num = jnp.abs(jnp.conj(U).T @ V) ** 2
    den = jnp.real(jnp.sum(jnp.conj(U) * U, axis=0))[:, None] * jnp.real(jnp.sum(jnp.conj(V) * V, axis=0))[None, :]
    return num / jnp.where(den > 0, den, 1.0)


def _greedy_assign(S, n_track):
    """One-to-one assignment of ``n_track`` rows to columns maximising ``S`` greedily."""
    n_r, n_c = S.shape

    def body(k, carry):
        S_, assign = carry
        flat = jnp.argmax(S_)
        r, c = flat // n_c, flat % n_c
        assign = assign.at[r].set(c)
        S_ = S_.at[r, :].set(-jnp.inf).at[:, c].set(-jnp.inf)
        return S_, assign

    _, assign = jax.lax.fori_loop(0, n_track, body, (S, jnp.zeros(n_r, dtype=int)))
    return assign


def track_modes(shapes, n_track):
    """Order of candidates at each speed that follows modes by MAC.

    Parameters
    ----------
    shapes : (n_speeds, n, n_cand) complex
        Candidate mode shapes at each speed (sorted by frequency).
    n_track : int
        Number of modes to follow (the first ``n_track`` candidates at the first speed).

    Returns
    -------
    order : (n_speeds, n_track) int
        ``order[s, j]``: candidate index at speed ``s`` of tracked mode ``j``.
    mac_min : (n_speeds,) worst MAC of the assignment at each step (1 = clean).
    """
    def step(prev, cur):
        S = mac(prev, cur)
        a = _greedy_assign(S, n_track)
        return cur[:, a], (a, jnp.min(S[jnp.arange(n_track), a]))

    first = shapes[0][:, :n_track]
    _, (order, mmin) = jax.lax.scan(step, first, shapes[1:])
    order = jnp.concatenate([jnp.arange(n_track)[None, :], order], axis=0)
    mmin = jnp.concatenate([jnp.ones(1), mmin])
    return order, mmin


@pytree_dataclass(static=("topology", "critical"))
class CampbellResult:
    """Tracked modes over a speed grid.

    Attributes
    ----------
    speeds : (n_speeds,) [rad/s]
    eigenvalues, wd, wn, damping_ratio, log_dec : (n_speeds, n_modes)
        As in :class:`~rotorjax.ModalResult`, column ``j`` following one mode.
    whirl : (n_speeds, n_modes) int (+1 forward, -1 backward, 0 mixed)
        Relative to the positive reference spin (the sense of every shaft with
        a positive speed ratio); see :meth:`whirl_relative_to` for another shaft.
    whirl_ratio : (n_speeds, n_modes)
    modes : (n_speeds, n_dof, n_modes) complex mode shapes
    mac_min : (n_speeds,) worst MAC of the tracking step into each speed
    critical : tuple of CriticalSpeed, filled when ``harmonics`` were asked for
    speed_ratios : (n_shafts,) the rotor's shaft speed ratios (for excitation
        lines of other shafts and whirl relative to them)
    """

    speeds: object
    eigenvalues: object
    wd: object
    wn: object
    damping_ratio: object
    log_dec: object
    whirl: object
    whirl_ratio: object
    modes: object
    mac_min: object
    topology: object = None
    critical: tuple = ()
    speed_ratios: object = None

    @property
    def mode_whirl(self):
        """Whirl of each tracked mode (majority over speeds above the first)."""
        w = np.asarray(self.whirl)[1:] if np.shape(self.whirl)[0] > 1 else np.asarray(self.whirl)
        s = np.sign(np.sum(w, axis=0))
        return s.astype(int)

    def spin(self, shaft):
        """+1 if shaft ``shaft`` turns with the positive reference spin, -1 if it counter-rotates.

        Raises
        ------
        ValueError
            If the shaft does not exist or the speed ratios are unknown.
        """
        if self.speed_ratios is None:
            raise ValueError("CampbellResult.speed_ratios: unknown (result not made by rotorjax.campbell)")
        r = np.asarray(self.speed_ratios, dtype=float).reshape(-1)
        if isinstance(shaft, bool) or not isinstance(shaft, (int, np.integer)) or not 0 <= shaft < r.size:
            raise ValueError(f"CampbellResult.spin: shaft {shaft!r} does not exist (shafts 0..{r.size - 1})")
        return 1 if r[shaft] > 0 else -1

    def whirl_relative_to(self, shaft):
        """(n_speeds, n_modes) whirl relative to shaft ``shaft``'s spin (+1 forward, -1 backward, 0 mixed).

        ``whirl`` is relative to the positive reference spin; for a
        counter-rotating shaft forward and backward swap.
        """
        return np.asarray(self.whirl).astype(int) * self.spin(shaft)

    def mode_whirl_relative_to(self, shaft):
        """:attr:`mode_whirl` relative to shaft ``shaft``'s spin."""
        return self.mode_whirl * self.spin(shaft)

    @property
    def unstable(self):
        """(n_speeds, n_modes) bool: damping ratio below ``-1e-9`` (the tolerance of
        :func:`~rotorjax.stability_threshold`; conservative systems show round-off ~1e-13)."""
        from .critical import _UNSTABLE_TOL
        lam = np.asarray(self.eigenvalues)
        a = np.abs(lam)
        return np.real(lam) > _UNSTABLE_TOL * np.where(a > 0, a, np.inf)

    def table(self, unit="rpm", freq_unit="Hz", every=None):
        """Text table of tracked damped frequencies (rows: speeds) and the critical speeds."""
        from ..units import from_rads
        sp = np.asarray(self.speeds)
        wd = np.asarray(self.wd)
        step = every or max(1, len(sp) // 20)
        names = {1: "F", -1: "B", 0: "M"}
        mw = self.mode_whirl
        head = f"{'speed [' + unit + ']':>14} " + " ".join(f"{'mode ' + str(j) + names[int(mw[j])]:>11}" for j in range(wd.shape[1]))
        lines = [f"damped natural frequencies [{freq_unit}]", head]
        for i in list(range(0, len(sp), step)) + ([len(sp) - 1] if (len(sp) - 1) % step else []):
            lines.append(f"{float(from_rads(sp[i], unit)):14.6g} " + " ".join(
                f"{float(from_rads(x, freq_unit)):11.5g}" for x in wd[i]))
        if self.critical:
            lines.append("")
            lines.append("critical speeds")
            shafts = any(getattr(c, "shaft", None) is not None for c in self.critical)
            lines.append(f"{'harmonic':>8} {'mode':>5} {'whirl':>8} {'speed [' + unit + ']':>14} "
                         f"{'freq [' + freq_unit + ']':>12} {'log dec':>9}"
                         + (f" {'shaft':>5} {'whirl/shaft':>11}" if shafts else ""))
            for c in self.critical:
                extra = ""
                if shafts:
                    sh = "-" if c.shaft is None else str(c.shaft)
                    extra = f" {sh:>5} {c.shaft_whirl_name:>11}"
                lines.append(f"{c.harmonic:8.3g} {c.mode:5d} {c.whirl_name:>8} {float(from_rads(c.speed, unit)):14.6g} "
                             f"{float(from_rads(c.frequency, freq_unit)):12.6g} {c.log_dec:9.4g}" + extra)
        return "\n".join(lines)

    def plot(self, harmonics=(1,), unit="rpm", freq_unit="Hz", ax=None, shaft_names=None):
        """Campbell diagram; see :func:`rotorjax.plot.plot_campbell`."""
        from ..plot import plot_campbell
        return plot_campbell(self, harmonics=harmonics, unit=unit, freq_unit=freq_unit, ax=ax,
                             shaft_names=shaft_names)


def _n_candidates(m, n_modes):
    return min(m, n_modes + max(4, n_modes // 2))


def _campbell_arrays(rotor, speeds, n_modes, basis, ix, iy, batch):
    ix, iy = np.asarray(ix), np.asarray(iy)
    lm = linear_model(rotor, basis)
    n_cand = _n_candidates(lm.n, n_modes)
    f = lambda s: modal_core(lm, s, n_cand, ix, iy)
    if batch is None or batch >= speeds.shape[0]:
        r = jax.vmap(f)(speeds)
    else:
        r = jax.lax.map(f, speeds, batch_size=batch)
    # track in generalised coordinates: the reduced shapes are much shorter than the physical ones
    order, mmin = track_modes(r["shapes"] if basis is None else r["zshapes"], n_modes)
    take = lambda a: jnp.take_along_axis(a, order, axis=1)
    lam = take(r["eigenvalues"])
    rigid = take(r["rigid"])
    wd, wn, zeta, ld = modal_quantities(lam, rigid)
    shapes = jnp.take_along_axis(r["shapes"], order[:, None, :], axis=2)
    return dict(speeds=speeds, eigenvalues=lam, wd=wd, wn=wn, damping_ratio=zeta, log_dec=ld,
                whirl=take(r["whirl"]), whirl_ratio=take(r["whirl_ratio"]), modes=shapes, mac_min=mmin)


_campbell_jit = jax.jit(_campbell_arrays, static_argnums=(2, 4, 5, 6))


class _Key:
    """Hashable wrapper of a static index array (for jit static arguments)."""

    def __init__(self, a):
        self.a = np.asarray(a)
        self._h = hash(self.a.tobytes())

    def __hash__(self):
        return self._h

    def __eq__(self, o):
        return isinstance(o, _Key) and np.array_equal(self.a, o.a)

    def __array__(self, dtype=None, copy=None):
        return self.a if dtype is None else self.a.astype(dtype)


_MEMORY_BUDGET = 512 * 2**20      # bytes of eigen-workspace held at once by a sweep


def _auto_batch(m, n_speeds):
    """Speeds per batch so that the state matrices and eigenvectors of one batch stay within
    ``_MEMORY_BUDGET`` (about 48 bytes per entry of a 2m x 2m state matrix); None: all at once."""
    per_speed = 48 * (2 * m) ** 2
    b = max(1, _MEMORY_BUDGET // per_speed)
    return None if b >= n_speeds else int(b)


def campbell(rotor, speeds, n_modes=12, basis=None, harmonics=None, batch=None):
    """Campbell diagram over a speed grid (one compiled, vectorised call).

    Parameters
    ----------
    rotor : Rotor
    speeds : (n_speeds,) array
        Reference speeds [rad/s], non-negative, increasing (tracking runs in this order).
    n_modes : int
        Modes to track (the lowest ``n_modes`` by natural frequency at the first speed).
    basis : array, optional
        Reduced basis from :func:`rotorjax.reduction.modal_basis` for large models.
    harmonics : sequence, optional
        Excitation orders ``k`` (``frequency = k * speed``; 1 = synchronous,
        0.5, 2, ...) or pairs ``(k, shaft)`` (``k`` times that shaft's speed)
        whose crossings with every tracked mode are returned as
        ``result.critical`` (refined by Newton iteration on the eigenproblem;
        see :func:`rotorjax.critical_speeds`).
    batch : int, optional
        Solve the speeds in batches of this size (``lax.map``) to bound memory;
        default: chosen so that a batch holds about 512 MB of eigen-workspace
        (all speeds at once for small models).

    Returns
    -------
    CampbellResult
    """
    require_x64()
    speeds_array("campbell.speeds", speeds)
    speeds = jnp.atleast_1d(jnp.asarray(speeds, dtype=float))
    m = rotor.n_dof if basis is None else basis.shape[1]
    if not 1 <= int(n_modes) <= m:
        raise ValueError(f"campbell.n_modes: must be between 1 and {m}, got {n_modes}")
    require_mass(rotor, basis)
    if batch is None:
        batch = _auto_batch(m, speeds.shape[0])
    ix, iy = node_xy_index(rotor)
    out = _campbell_jit(rotor, speeds, int(n_modes), basis, _Key(ix), _Key(iy), batch)
    res = CampbellResult(topology=rotor.topology, speed_ratios=rotor.speed_ratios, **out)
    if harmonics:
        from .critical import critical_speeds
        crit = critical_speeds(rotor, res, harmonics=harmonics, basis=basis)
        res = res.replace(critical=tuple(crit))
    return res
