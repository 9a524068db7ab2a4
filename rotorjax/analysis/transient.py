"""Transient response: ``lax.scan`` integrators with nonlinear bearing forces.

Equations of motion (free DOFs, thesis 002 eq. 11-14 with time-varying speed):

    M q'' + (C(W) + W G) q' + K(W) q = f_g + f_c + f_u(t) + f_ext(t) + sum_e U_e F_e(U_e^T q, U_e^T q', W, t)

with the speed ``W(t)`` of a profile (:class:`ConstantSpeed`, :class:`LinearRamp`,
:class:`SpeedFunction`), the gyroscopic, circulatory and tabulated-bearing terms
evaluated at the current speed, gravity ``f_g = M r_g`` (``r_g`` the rigid
translation field scaled by the acceleration of gravity, the consistent load),
constant loads ``f_c``, unbalance ``f_u`` with the angular-acceleration term
(``m e (W^2 cos a + W' sin a, W^2 sin a - W' cos a)``, ``a`` the shaft angle
integrated from ``W``; Friswell et al. 2010 eq. 3.118), a user force
``f_ext(t)`` and nonlinear force elements (:mod:`rotorjax.forces`) on their
ports ``U_e`` (the x, y DOFs of a node, or differences of two nodes).

Integrators: implicit Newmark-beta (:mod:`rotorjax.analysis.newmark`) and
explicit RK4 (:mod:`rotorjax.analysis.rk4`), both as ``init``/``step`` pieces
driven by a *nested* ``lax.scan``: the outer scan runs once per stored output,
the inner one over the ``k`` integration steps between outputs. Only the
outputs are stored, and the outer body is wrapped in ``jax.checkpoint`` so
reverse-mode gradients keep one state per output plus one output interval
of recomputed steps: memory ``O(n_out + k)`` states for ``n_out * k`` steps.

Modal reduction: with ``basis=T`` (``q = T z``, e.g. :func:`transient_basis`
or :func:`rotorjax.modal_basis`) the linear part is projected (``T^T M T`` ...)
while nonlinear forces stay physical at their nodes (``U_g = T^T U``).

Failure handling: after every step the state is checked; a non-finite state,
a Newton failure or an element displacement above ``max_displacement``
gives status ``diverged``, an element reaching its clearance
(``clearance_ratio >= 1``) ``clearance_exceeded``. From then on the state is
frozen (no NaN propagates into the outputs) and the time and element index
are recorded.
"""
from __future__ import annotations

import math

import numpy as np
import jax
import jax.numpy as jnp

from .._config import require_x64
from .._pytree import pytree_dataclass
from .._validate import finite, positive
from ..forces.linear import ForceElement
from ..model.assembly import _bearing_blocks
from .linear import reduced_parts
from .newmark import newmark_matrices, newmark_step
from .rk4 import RK4_LIMIT, rk4_step
from ._speed import (ConstantSpeed, LinearRamp, SpeedFunction, Unbalance, angle_increment, as_profile,  # noqa: F401
                     coast_down, run_up)

__all__ = ["transient", "TransientResult", "transient_basis", "highest_frequency", "STATUS",
           "ConstantSpeed", "LinearRamp", "SpeedFunction", "Unbalance", "run_up", "coast_down"]

STATUS = {0: "ok", 1: "diverged", 2: "clearance_exceeded"}
_DOF = {"x": 0, "y": 1, "alpha": 2, "beta": 3}


@pytree_dataclass(static=("probes", "method", "dof_labels"))
class TransientResult:
    """Result of :func:`transient` (arrays at the stored times).

    Attributes
    ----------
    t : (n_out,) times [s]
    q : (n_out, n_probe) displacements at the probes (all free DOFs when no probes were given)
    v : (n_out, n_probe) velocities, or None (``store_velocity=False``)
    forces : (n_out, n_elements, 2) force of each element on its node [N]
    displacements : (n_out, n_elements, 2) element (relative) displacements [m]
    speed, angle : (n_out,) reference speed [rad/s] and rotation angle [rad]
    status : int, 0 ok, 1 diverged, 2 clearance_exceeded (:attr:`status_name`)
    fail_time : float, time of the first failed step (nan when ok)
    fail_element : int, element index for ``clearance_exceeded`` (-1 otherwise)
    q_final, v_final : (n_dof,) physical state at the end (continue a run from it)
    dt : float, integration step [s]
    probes : tuple of (node, dof) or None (static)
    """

    t: object
    q: object
    v: object
    forces: object
    displacements: object
    speed: object
    angle: object
    status: object
    fail_time: object
    fail_element: object
    q_final: object
    v_final: object
    dt: object
    probes: object = None
    method: str = "newmark"
    dof_labels: object = None

    @property
    def status_name(self):
        """'ok', 'diverged' or 'clearance_exceeded'."""
        return STATUS[int(self.status)]

    @property
    def ok(self):
        """True when the run finished without failure."""
        return int(self.status) == 0

    @property
    def valid(self):
        """(n_out,) bool: stored points before the first failure."""
        t = np.asarray(self.t)
        return np.ones(t.shape, bool) if self.ok else t < float(self.fail_time)

    def column(self, node, dof):
        """Column of ``q`` holding ``(node, dof)``."""
        key = (int(node), str(dof))
        if key not in self.dof_labels:
            raise ValueError(f"TransientResult: ({node}, {dof!r}) was not stored; stored probes: "
                             f"{list(self.dof_labels)[:8]}{' ...' if len(self.dof_labels) > 8 else ''}")
        return self.dof_labels.index(key)

    def displacement(self, node, dof):
        """(n_out,) displacement history of ``(node, dof)``."""
        return self.q[:, self.column(node, dof)]

    def velocity(self, node, dof):
        """(n_out,) velocity history of ``(node, dof)`` (needs ``store_velocity=True``)."""
        if self.v is None:
            raise ValueError("TransientResult.velocity: run transient(..., store_velocity=True)")
        return self.v[:, self.column(node, dof)]

    def orbit(self, node):
        """``(x, y)`` histories of ``node``."""
        return self.displacement(node, "x"), self.displacement(node, "y")


# ------------------------------------------------------------------------------------------------ engine
def _dof_labels(rotor):
    """``(node, dof)`` label of every free DOF (support DOFs as ``(-1 - s, 'x'|'y')``)."""
    n = rotor.n_nodes
    names = ("x", "y", "alpha", "beta")
    return tuple((g // 4, names[g % 4]) if g < 4 * n else (-1 - (g - 4 * n) // 2, "xy"[(g - 4 * n) % 2])
                 for g in rotor.topology.free)


def _plant(rotor, unbalance, gravity, loads, basis, U_np):
    """Matrices and forcing in generalised coordinates (traced)."""
    d = reduced_parts(rotor)
    f0 = gravity_load(rotor, d["M"], gravity) + loads
    nu = len(unbalance)
    Bu = np.zeros((rotor.n_dof, 2 * nu))
    for i, u in enumerate(unbalance):
        Bu[rotor.dof_index(u.node, "x"), 2 * i] = 1.0
        Bu[rotor.dof_index(u.node, "y"), 2 * i + 1] = 1.0
    stack = lambda vals: jnp.stack([jnp.asarray(v, float) for v in vals]) if nu else jnp.zeros(0)  # noqa: E731
    U, Bu = jnp.asarray(U_np), jnp.asarray(Bu)
    M, K0, C0, G, Kc1, P = d["M"], d["K"], d["C"], d["G"], d["Kc1"], d["P"]
    Tt = None
    if basis is not None:
        T = basis
        M, K0, C0, G, Kc1 = (T.T @ X @ T for X in (M, K0, C0, G, Kc1))
        P, U, Bu, f0, Tt = P @ T, T.T @ U, T.T @ Bu, T.T @ f0, T.T
    return dict(M=M, K0=K0, C0=C0, G=G, Kc1=Kc1, P=P, U=U, Bu=Bu, f0=f0, Tt=Tt, Mphys=d["M"],
                unb_ratio=stack([rotor.speed_ratios[rotor.topology.node_shaft[u.node]] for u in unbalance]),
                unb_me=stack([u.me for u in unbalance]), unb_phase=stack([u.phase for u in unbalance]))


def _speed_matrices(pl, bearings, W):
    """Generalised ``K(W)``, ``D(W) = C(W) + W G``."""
    K = pl["K0"] + W * pl["Kc1"]
    D = pl["C0"] + W * pl["G"]
    if bearings:
        Kb, Cb = _bearing_blocks(bearings, W)
        Pr = pl["P"].reshape(len(bearings), 4, -1)
        K = K + jnp.einsum("bkm,bkl,bln->mn", Pr, Kb, Pr)
        D = D + jnp.einsum("bkm,bkl,bln->mn", Pr, Cb, Pr)
    return K, D


def _unbalance_force(pl, prof, t, th):
    """(2 n_u,) unbalance forces ``[x0, y0, x1, ...]`` at time ``t``, angle ``th``."""
    r = pl["unb_ratio"]
    W, Wd = r * prof.speed(t), r * prof.accel(t)
    a = r * th + pl["unb_phase"]
    c, s = jnp.cos(a), jnp.sin(a)
    me = pl["unb_me"]
    return jnp.stack([me * (W**2 * c + Wd * s), me * (W**2 * s - Wd * c)], axis=1).reshape(-1)


# ------------------------------------------------------------------------------------------------ engine
def _impl(rotor, elements, prof, unbalance, gvec, loads, basis, q0, v0, th0, t0, dt_out, beta, gamma, newton_tol,
          max_disp, *, method, k, n_out, probe_idx, store_velocity, checkpoint, newton_maxiter, force_fn, U_np):
    elements = tuple(e.bind(rotor) for e in elements)
    pl = _plant(rotor, elements, unbalance, gvec, loads, basis, U_np)
    bearings = rotor.bearings[0]
    h = dt_out / k
    U = pl["U"]
    ne = len(elements)
    M = pl["M"]
    Tt = pl["Tt"]
    if basis is None:
        z0, w0 = q0, v0
    else:
        MT = pl["Tt"] @ reduced_parts(rotor)["M"]
        z0, w0 = jnp.linalg.solve(M, MT @ q0), jnp.linalg.solve(M, MT @ v0)
    scale = min([e.length_scale() for e in elements], key=lambda x: 0) if ne else 1e-6
    scale = jnp.min(jnp.stack([jnp.asarray(e.length_scale(), float) for e in elements])) if ne else scale
    nopts = (newton_tol * scale, newton_tol, newton_maxiter)

    def f_lin(t, th):
        f = pl["f0"] + (pl["Bu"] @ _unbalance_force(pl, prof, t, th) if unbalance else 0.0)
        if force_fn is not None:
            fe = jnp.asarray(force_fn(t), float)
            f = f + (fe if Tt is None else Tt @ fe)
        return f

    def F_el(dp, vp, t, th):
        return _element_forces(elements, dp, vp, prof.speed(t), t, th) if ne else jnp.zeros(0)

    def angle_at(t, tau, th):
        return th + angle_increment(prof, t, tau)

    Minv = jnp.linalg.solve(M, jnp.eye(M.shape[0]))
    KDc = _speed_matrices(pl, bearings, prof.speed(t0)) if prof.constant else None

    def KD(t):
        return KDc if prof.constant else _speed_matrices(pl, bearings, prof.speed(t))

    def accel(t, z, v, th):
        K, D = KD(t)
        f = f_lin(t, th) - K @ z - D @ v
        if ne:
            f = f + U @ F_el(U.T @ z, U.T @ v, t, th)
        return Minv @ f

    if method == "newmark":
        c0, c1 = 1.0 / (beta * h * h), gamma / (beta * h)
        if prof.constant:
            Kc, Dc = KDc
            NM = newmark_matrices(M, Kc, Dc, U, h, beta, gamma)

            def lin_solve(qt, vt, t1):
                th1 = lin_solve.th1
                return NM["AE"] @ qt - NM["AD"] @ vt + NM["Ai"] @ f_lin(t1, th1), NM["AiU"], NM["S"]
        else:
            def lin_solve(qt, vt, t1):
                K1, D1 = KD(t1)
                E = c0 * M + c1 * D1
                b = f_lin(t1, lin_solve.th1) + E @ qt - D1 @ vt
                sol = jnp.linalg.solve(E + K1, jnp.concatenate([b[:, None], U], axis=1))
                AiU = sol[:, 1:]
                return sol[:, 0], AiU, U.T @ AiU

    def step(c):
        t = t0 + c["i"] * h
        t1 = t + h
        if method == "newmark":
            th1 = angle_at(t, h, c["th"])
            lin_solve.th1 = th1
            nlf = (lambda dp, vp, tt: F_el(dp, vp, tt, th1)) if ne else None
            z1, v1, a1, F1, ok = newmark_step((c["z"], c["v"], c["a"], c["F"]), t1, h, beta, gamma, lin_solve, nlf,
                                              U, nopts)
        else:
            z1, v1, th1, _ = rk4_step((c["z"], c["v"], c["th"]), t, h, accel, angle_at)
            a1, F1, ok = c["a"], c["F"], jnp.asarray(True)
        d1 = U.T @ z1
        good = jnp.all(jnp.isfinite(z1)) & jnp.all(jnp.isfinite(v1)) & jnp.all(jnp.isfinite(a1)) & ok
        if ne:
            dmag = jnp.sqrt(jnp.sum(d1.reshape(-1, 2) ** 2, axis=1))
            good = good & (jnp.max(dmag) <= max_disp)
            rat = _ratios(elements, d1)
            clear = jnp.all(rat < 1.0)
            worst = jnp.argmax(rat)
        else:
            clear, worst = jnp.asarray(True), jnp.asarray(-1)
        new_status = jnp.where(~good, 1, jnp.where(~clear, 2, 0))
        first = (c["status"] == 0) & (new_status != 0)
        upd = (c["status"] == 0) & (new_status == 0)
        out = dict(c)
        for key, val in (("z", z1), ("v", v1), ("a", a1), ("F", F1), ("th", th1)):
            out[key] = jnp.where(upd, val, c[key])
        out["status"] = jnp.where(first, new_status, c["status"])
        out["fail_t"] = jnp.where(first, t1, c["fail_t"])
        out["fail_el"] = jnp.where(first & (new_status == 2), worst, c["fail_el"])
        out["i"] = c["i"] + 1
        return out

    def observe(c):
        t = t0 + c["i"] * h
        z, v, th = c["z"], c["v"], c["th"]
        dp, vp = U.T @ z, U.T @ v
        F = c["F"] if method == "newmark" else F_el(dp, vp, t, th)
        q = z if basis is None else basis @ z
        vv = v if basis is None else basis @ v
        o = dict(t=t, speed=prof.speed(t), angle=th, F=F.reshape(ne, 2), d=dp.reshape(ne, 2))
        o["q"] = q if probe_idx is None else q[np.asarray(probe_idx, dtype=int)]
        if store_velocity:
            o["v"] = vv if probe_idx is None else vv[np.asarray(probe_idx, dtype=int)]
        return o

    # initial state
    F0 = F_el(U.T @ z0, U.T @ w0, t0, th0)
    K0_, D0_ = KD(t0)
    f_init = f_lin(t0, th0) - K0_ @ z0 - D0_ @ w0 + (U @ F0 if ne else 0.0)
    a0 = Minv @ f_init
    carry = dict(z=z0, v=w0, a=a0, F=F0, th=jnp.asarray(th0, float), i=jnp.zeros((), jnp.int64),
                 status=jnp.zeros((), jnp.int32), fail_t=jnp.asarray(jnp.nan), fail_el=jnp.asarray(-1, jnp.int64))
    if ne:
        bad0 = jnp.any(_ratios(elements, U.T @ z0) >= 1.0)
        carry["status"] = jnp.where(bad0, 2, 0).astype(jnp.int32)
        carry["fail_t"] = jnp.where(bad0, t0, jnp.nan)
        carry["fail_el"] = jnp.where(bad0, jnp.argmax(_ratios(elements, U.T @ z0)), -1)

    def inner(c, _):
        return step(c), None

    def outer(c, _):
        c, _ = jax.lax.scan(inner, c, None, length=k)
        return c, observe(c)

    if checkpoint:
        outer = jax.checkpoint(outer)
    obs0 = observe(carry)
    carry, obs = jax.lax.scan(outer, carry, None, length=n_out - 1)
    obs = jax.tree_util.tree_map(lambda a, b: jnp.concatenate([a[None], b], axis=0), obs0, obs)
    qf = carry["z"] if basis is None else basis @ carry["z"]
    vf = carry["v"] if basis is None else basis @ carry["v"]
    return obs, dict(status=carry["status"], fail_t=carry["fail_t"], fail_el=carry["fail_el"], q=qf, v=vf), h


_STATIC = ("method", "k", "n_out", "probe_idx", "store_velocity", "checkpoint", "newton_maxiter", "force_fn", "U_np")


class _Key:
    """Hashable wrapper of a numpy array for static arguments."""

    def __init__(self, a):
        self.a = np.asarray(a)
        self._h = hash((self.a.shape, self.a.tobytes()))

    def __hash__(self):
        return self._h

    def __eq__(self, other):
        return isinstance(other, _Key) and self.a.shape == other.a.shape and np.array_equal(self.a, other.a)


def _impl_key(*args, U_np, **kw):
    return _impl(*args, U_np=U_np.a, **kw)


_impl_jit = jax.jit(_impl_key, static_argnames=_STATIC)
