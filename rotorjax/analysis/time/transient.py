"""Transient response: ``lax.scan`` integrators with nonlinear bearing forces.

Equations of motion (free DOFs, hydropower thesis 2022 eq. 11-14 with time-varying speed):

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

Integrators: implicit Newmark-beta (:mod:`rotorjax.analysis.time.newmark`) and
explicit RK4 (:mod:`rotorjax.analysis.time.rk4`): an initial state (``a0`` from the
equations at ``t0``) and a step function per method, driven by a *nested*
``lax.scan``: the outer scan runs once per stored output, the inner one over
the ``k`` integration steps between outputs. Only the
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

import warnings
from typing import Any

import numpy as np
import jax
import jax.numpy as jnp

from ..._config import fast_compile_jit, require_x64
from ..._limits import check_memory
from ..._pytree import StaticArray
from ..._results import RESULTS, ResultWarning, check_result
from .result import STATUS, TransientResult
from ..._validate import finite, positive, time_grid
from ...model.assembly import port_bearing_blocks
from ..linear.state_space import reduced_parts
from .newmark import newmark_matrices, newmark_step
from .rk4 import RK4_LIMIT, highest_frequency, linearised_eigenvalues, rk4_step, rk4_step_in_doubt
from .speed import ConstantSpeed, LinearRamp, SpeedFunction, angle_increment, as_profile, coast_down, run_up
from .basis import transient_basis
from .equilibrium import static_equilibrium
from .ports import (check_elements, clearance_ratios, element_forces, element_forces_stateful, element_states,
                    gravity_load, gravity_vector, length_scale, port_matrix)
from ..linear.unbalance import Unbalance, unbalance_load      # the forced-response module's unbalance (point or distributed)
from .forcing import BaseTerms, Forcing
from .solvers import RK4, Newmark
from .state import InitialState, SaveAt
from ._legacy import from_keywords
from ...progress import as_progress

__all__ = ["transient", "TransientResult", "transient_basis", "highest_frequency", "STATUS", "ConstantSpeed",
           "LinearRamp", "SpeedFunction", "Unbalance", "run_up", "coast_down", "as_profile", "Forcing", "BaseTerms",
           "Newmark", "RK4", "SaveAt", "InitialState"]
# ``Unbalance`` is :class:`rotorjax.analysis.linear.unbalance.Unbalance`, re-exported here

# ------------------------------------------------------------------------------------------------ engine
def _dof_labels(rotor):
    """``(node, dof)`` label of every free DOF (support DOFs as ``(-1 - s, 'x'|'y')``)."""
    n = rotor.n_nodes
    names = ("x", "y", "alpha", "beta")
    return tuple((g // 4, names[g % 4]) if g < 4 * n else (-1 - (g - 4 * n) // 2, "xy"[(g - 4 * n) % 2])
                 for g in rotor.topology.free)


def _plant(rotor, unbalance, gravity, loads, basis, U_np, base=None):
    """Matrices and forcing in generalised coordinates (traced).

    Unbalance patterns ``f0_u`` per unit ``w^2`` come from
    :func:`rotorjax.analysis.linear.unbalance.unbalance_load` (point and distributed
    unbalances, speed ratios and counter-rotation included).
    """
    d = reduced_parts(rotor)
    f0 = gravity_load(rotor, d["M"], gravity) + loads
    U = jnp.asarray(U_np)
    if unbalance:
        pats = [unbalance_load(rotor, [u]) for u in unbalance]
        Fu = jnp.stack([f for f, _ in pats], axis=1)                  # (n_dof, n_u) complex
        ratio = jnp.stack([jnp.asarray(r, float) for _, r in pats])   # |speed ratio| of each unbalance
    else:
        Fu, ratio = jnp.zeros((rotor.n_dof, 0), complex), jnp.zeros(0)
    M, K0, C0, G, Kc1, P = d["M"], d["K"], d["C"], d["G"], d["Kc1"], d["P"]
    Cb = Kb = jnp.zeros((0,) + M.shape)
    if base is not None:      # added (C, K, K per unit speed) of a moving base (rotorjax.analysis.base.base_motion)
        C0, K0, Kc1 = C0 + base[0], K0 + base[1], Kc1 + base[2]
        if len(base) > 3:     # time-varying terms sum_i c_i(t) Cb_i, sum_j k_j(t) Kb_j
            Cb, Kb = jnp.asarray(base[3], float), jnp.asarray(base[4], float)
    Tt = None
    if basis is not None:
        T = basis
        M, K0, C0, G, Kc1 = (T.T @ X @ T for X in (M, K0, C0, G, Kc1))
        Cb, Kb = (jnp.einsum("mi,kmn,nj->kij", T, X, T) for X in (Cb, Kb))
        P, U, Fu, f0, Tt = P @ T, T.T @ U, T.T @ Fu, T.T @ f0, T.T
    return dict(M=M, K0=K0, C0=C0, G=G, Kc1=Kc1, P=P, U=U, Fu=Fu, f0=f0, Tt=Tt, Mphys=d["M"], unb_ratio=ratio,
                Cb=Cb, Kb=Kb)


def _speed_matrices(pl, bearings, W):
    """Generalised ``K(W)``, ``D(W) = C(W) + W G``."""
    K = pl["K0"] + W * pl["Kc1"]
    D = pl["C0"] + W * pl["G"]
    if bearings:
        Kb, Cb = port_bearing_blocks(bearings, W)
        Pr = pl["P"].reshape(len(bearings), 4, -1)
        K = K + jnp.einsum("bkm,bkl,bln->mn", Pr, Kb, Pr)
        D = D + jnp.einsum("bkm,bkl,bln->mn", Pr, Cb, Pr)
    return K, D


def _unbalance_force(pl, prof, t, th):
    """Unbalance force on the generalised coordinates at time ``t``, reference angle ``th``.

    With ``r = |speed ratio|``, ``w = r W``: ``F = Re(f0 (w^2 - i r W') e^{i r th})``, i.e. for a point
    unbalance ``me (w^2 cos a + w' sin a, w^2 sin a - w' cos a)``, ``a = r th + phase`` (Friswell et al.
    2010 eq. 3.118 with the angular-acceleration term; Hassan 2000 eq. 3.64 at constant speed).
    """
    r = pl["unb_ratio"]
    c = ((r * prof.speed(t)) ** 2 - 1j * r * prof.accel(t)) * jnp.exp(1j * r * th)
    return jnp.real(pl["Fu"] @ c)


def _strong(x):
    """A float leaf as a float64 array (strongly typed); other leaves unchanged."""
    if isinstance(x, (float, np.floating)) or (isinstance(x, np.ndarray) and x.dtype.kind == "f"):
        return jnp.asarray(x, dtype=jnp.float64)
    return x


def _result_code(status, inaccurate):
    """RESULTS code of a run from its status (0 ok, 1 diverged, 2 clearance) and the step check."""
    ok = RESULTS.inaccurate_step if inaccurate else RESULTS.successful
    return jnp.where(status == 1, RESULTS.diverged, jnp.where(status == 2, RESULTS.clearance_exceeded, ok)
                     ).astype(jnp.int32)


# ------------------------------------------------------------------------------------------------ scan
# compiled with XLA:CPU's classic fusion emitters (rotorjax._config.fast_compile_jit): first transient call of the
# 40-element SFD benchmark rotor 2x less compile time
_plant_jit = fast_compile_jit(lambda rotor, unbalance, gvec, loads, basis, U_key, base=None: _plant(
                         rotor, unbalance, gvec, loads, basis, U_key.a, base),
                            static_argnames=("U_key",), run_once=True)


def _system(pl, bearings, elements, prof, unbalance, basis, q0, v0, th0, t0, dt_out, beta, gamma, newton_tol,
            max_disp, *, method, k, probe_idx, store_velocity, newton_maxiter, force_fn, base_coef=None):
    """``(carry, step, observe, finish)``: the initial state (a dict pytree), one integration step ``carry ->
    carry``, the stored quantities of a state, and the final state in physical coordinates."""
    h = dt_out / k
    U, M, Tt = pl["U"], pl["M"], pl["Tt"]
    ne = len(elements)
    if basis is None:
        z0, w0 = q0, v0
    else:
        MT = Tt @ pl["Mphys"]
        z0, w0 = jnp.linalg.solve(M, MT @ q0), jnp.linalg.solve(M, MT @ v0)
    nopts = (newton_tol * length_scale(elements), newton_tol, newton_maxiter)
    Minv = jnp.linalg.solve(M, jnp.eye(M.shape[0]))
    const = prof.constant and base_coef is None      # constant matrices: Newmark operators formed once
    KDc = _speed_matrices(pl, bearings, prof.speed(t0)) if const else None

    def KD(t):
        if const:
            return KDc
        K, D = _speed_matrices(pl, bearings, prof.speed(t))
        if base_coef is not None:         # time-varying base-motion terms (rotorjax.analysis.base.base_motion)
            cc, ck = base_coef(t)
            D = D + jnp.tensordot(jnp.asarray(cc, float), pl["Cb"], 1)
            K = K + jnp.tensordot(jnp.asarray(ck, float), pl["Kb"], 1)
        return K, D

    def f_lin(t, th):
        f = pl["f0"] + (_unbalance_force(pl, prof, t, th) if unbalance else 0.0)
        if force_fn is not None:
            fe = jnp.asarray(force_fn(t), float)
            f = f + (fe if Tt is None else Tt @ fe)
        return f

    def F_el(dp, vp, t, th):
        return element_forces(elements, dp, vp, prof.speed(t), t, th)

    def angle_at(t, tau, th):
        return th + angle_increment(prof, t, tau)

    def accel(t, z, v, th):
        K, D = KD(t)
        f = f_lin(t, th) - K @ z - D @ v
        if ne:
            f = f + U @ F_el(U.T @ z, U.T @ v, t, th)
        return Minv @ f

    if method == "newmark":
        c0, c1 = 1.0 / (beta * h * h), gamma / (beta * h)
        NM = newmark_matrices(M, KDc[0], KDc[1], U, h, beta, gamma) if const else None
        if const:               # one matrix-vector product per step: [AE, -AD, Ai] @ [q~; v~; f]
            NM["W"] = jnp.concatenate([NM["AE"], -NM["AD"], NM["Ai"]], axis=1)

        def lin_solve(qt, vt, t1, th1):
            if const:
                return NM["W"] @ jnp.concatenate([qt, vt, f_lin(t1, th1)]), NM["AiU"], NM["S"]
            K1, D1 = KD(t1)
            E = c0 * M + c1 * D1
            sol = jnp.linalg.solve(E + K1, jnp.concatenate([(f_lin(t1, th1) + E @ qt - D1 @ vt)[:, None], U], 1))
            return sol[:, 0], sol[:, 1:], U.T @ sol[:, 1:]

    def step(c):
        t = t0 + c["i"] * h
        t1 = t + h
        if method == "newmark":
            th1 = angle_at(t, h, c["th"])
            ls = lambda qt, vt, tt: lin_solve(qt, vt, tt, th1)                         # noqa: E731
            nlf = (lambda dp, vp, tt, s: element_forces_stateful(elements, dp, vp, prof.speed(tt), tt, th1, s)
                   ) if ne else None                                                    # noqa: E731
            z1, v1, a1, F1, S1, ok, nit = newmark_step(
                (c["z"], c["v"], c["a"], c["F"], c["S"]), t1, h, beta, gamma, ls, nlf, U, nopts,
                ratio=lambda dp: clearance_ratios(elements, dp))
        else:
            z1, v1, th1, _ = rk4_step((c["z"], c["v"], c["th"]), t, h, accel, angle_at)
            a1, F1, S1, ok, nit = c["a"], c["F"], c["S"], jnp.asarray(True), jnp.zeros((), int)
        good = jnp.all(jnp.isfinite(z1)) & jnp.all(jnp.isfinite(v1)) & jnp.all(jnp.isfinite(a1)) & ok
        clear, worst = jnp.asarray(True), jnp.asarray(-1)
        near = jnp.asarray(False)
        if ne:
            d1 = U.T @ z1
            good = good & (jnp.max(jnp.sqrt(jnp.sum(d1.reshape(-1, 2) ** 2, axis=1))) <= max_disp)
            rat = clearance_ratios(elements, d1)
            # a failed step (the film forces are not finite outside the clearance) is attributed to the
            # clearance when the journal, moving on at its last velocity, would reach it within the step
            rat_ext = clearance_ratios(elements, U.T @ (c["z"] + h * c["v"]))
            rat = jnp.where(good, rat, jnp.where(jnp.isfinite(rat), jnp.maximum(rat, rat_ext), rat_ext))
            clear, worst = jnp.all(rat < 1.0), jnp.argmax(rat)
            near = ~good & ~clear
        new = jnp.where(~good & ~near, 1, jnp.where(~clear, 2, 0)).astype(jnp.int32)
        first = (c["status"] == 0) & (new != 0)
        upd = (c["status"] == 0) & (new == 0)
        out = dict(c)
        for key, val in (("z", z1), ("v", v1), ("a", a1), ("F", F1), ("th", th1)):
            out[key] = jnp.where(upd, val, c[key])           # freeze on failure: no NaN reaches the outputs
        out["status"] = jnp.where(first, new, c["status"])
        out["fail_t"] = jnp.where(first, t1, c["fail_t"])
        out["fail_el"] = jnp.where(first & (new == 2), worst, c["fail_el"])
        out["i"] = c["i"] + 1
        out["S"] = jax.tree_util.tree_map(lambda x1, x: jnp.where(upd, x1, x), S1, c["S"])     # elements' warm start
        out["nit"] = c["nit"] + nit                          # Newton iterations (force evaluations), all steps
        return out

    def observe(c):
        t = t0 + c["i"] * h
        z, v, th = c["z"], c["v"], c["th"]
        dp, vp = U.T @ z, U.T @ v
        F = c["F"] if method == "newmark" else F_el(dp, vp, t, th)
        F = jnp.where(jnp.isfinite(F), F, 0.0)      # outside the clearance at t0: no force defined, no NaN
        q = z if basis is None else basis @ z
        o = dict(t=t, speed=prof.speed(t), angle=th, F=F.reshape(ne, 2), d=dp.reshape(ne, 2))
        sel = (lambda a: a) if probe_idx is None else (lambda a: a[np.asarray(probe_idx, dtype=int)])  # noqa: E731
        o["q"] = sel(q)
        if store_velocity:
            o["v"] = sel(v if basis is None else basis @ v)
        return o

    F0 = F_el(U.T @ z0, U.T @ w0, t0, th0)
    K0_, D0_ = KD(t0)
    a0 = Minv @ (f_lin(t0, th0) - K0_ @ z0 - D0_ @ w0 + (U @ F0 if ne else 0.0))
    r0 = clearance_ratios(elements, U.T @ z0) if ne else jnp.zeros(1)
    bad0 = jnp.any(r0 >= 1.0)
    S0 = element_states(elements, U.T @ z0, U.T @ w0, prof.speed(t0), t0, th0) if method == "newmark" else ()
    carry = dict(z=z0, v=w0, a=a0, F=jnp.where(jnp.isfinite(F0), F0, 0.0), th=jnp.asarray(th0, float), S=S0,
                 i=jnp.zeros((), jnp.int64), nit=jnp.zeros((), jnp.int64),
                 status=jnp.where(bad0, 2, 0).astype(jnp.int32), fail_t=jnp.where(bad0, t0, jnp.nan),
                 fail_el=jnp.where(bad0 & (ne > 0), jnp.argmax(r0), -1).astype(jnp.int64))

    def finish(c):
        qf = c["z"] if basis is None else basis @ c["z"]
        vf = c["v"] if basis is None else basis @ c["v"]
        return dict(status=c["status"], fail_t=c["fail_t"], fail_el=c["fail_el"], q=qf, v=vf, h=h, nit=c["nit"])

    return carry, step, observe, finish


def _impl(pl, bearings, elements, prof, unbalance, basis, q0, v0, th0, t0, dt_out, beta, gamma, newton_tol,
          max_disp, *, method, k, n_out, probe_idx, store_velocity, checkpoint, newton_maxiter, force_fn,
          base_coef=None, progress=None):
    carry, step, observe, finish = _system(pl, bearings, elements, prof, unbalance, basis, q0, v0, th0, t0, dt_out,
                                           beta, gamma, newton_tol, max_disp, method=method, k=k,
                                           probe_idx=probe_idx, store_velocity=store_velocity,
                                           newton_maxiter=newton_maxiter, force_fn=force_fn, base_coef=base_coef)

    def inner(c, _):
        return step(c), None

    def outer(c, _):
        c, _ = jax.lax.scan(inner, c, None, length=k)
        if progress is not None:                  # rotorjax.progress meter (NoProgress traces nothing)
            progress.tick(c["i"] // k, n_out - 1)
        return c, observe(c)

    if checkpoint:
        outer = jax.checkpoint(outer)
    obs0 = observe(carry)
    carry, obs = jax.lax.scan(outer, carry, None, length=n_out - 1)
    obs = jax.tree_util.tree_map(lambda a, b: jnp.concatenate([a[None], b], axis=0), obs0, obs)
    return obs, finish(carry)


_impl_jit = fast_compile_jit(_impl, static_argnames=("method", "k", "n_out", "probe_idx", "store_velocity",
                                                     "checkpoint", "newton_maxiter", "force_fn", "base_coef",
                                                     "progress"))


# ------------------------------------------------------------------------------------------------ API
def _tracing(*xs):
    return any(isinstance(x, jax.core.Tracer) for x in jax.tree_util.tree_leaves(xs))


def output_grid(t, dt, substeps):
    """Validate the output grid; returns ``(t0, spacing, n_out, k)``."""
    if _tracing(t):
        ta = jnp.asarray(t, float)
        if ta.ndim != 1 or ta.shape[0] < 2:
            raise ValueError(f"transient.t: expected a 1-D array of at least 2 output times, got shape {ta.shape}")
        if dt is not None and not _tracing(dt):
            raise ValueError("transient.dt: with traced output times give substeps= instead of dt=")
        return ta[0], ta[1] - ta[0], ta.shape[0], int(substeps or 1)
    ta = time_grid("transient.t", t, hint="; integrate with dt= and store at equal intervals")
    sp = (ta[-1] - ta[0]) / (ta.size - 1)
    if dt is not None and substeps is not None:
        raise ValueError("transient: give dt= or substeps=, not both")
    if dt is not None:
        positive("transient.dt", dt)
        k = max(1, int(np.ceil(sp / float(dt) * (1 - 1e-9))))
    else:
        k = 1 if substeps is None else int(substeps)
        if k < 1:
            raise ValueError(f"transient.substeps: must be a positive integer, got {substeps!r}")
    return float(ta[0]), float(sp), int(ta.size), k


def transient(rotor, t, *, speed=0.0, elements=(), forcing=None, solver=None, saveat=None, initial=None,
              basis=None, max_displacement=None, check_dt=True, progress=None, throw=False, **deprecated):
    """Transient response of a rotor with nonlinear force elements (module docstring).

    Parameters
    ----------
    rotor : Rotor
        Linear model (shaft, disks, linear bearings, supports).
    t : (n_out,) array
        Equally spaced output times [s] (may be traced, e.g. under ``vmap``;
        then give the solver's ``substeps``). The state at ``t[0]`` is the initial state.
    speed : float, callable or profile
        Reference speed [rad/s]: a number, ``f(t)``, :func:`run_up`, :func:`coast_down`, ...
    elements : sequence of force elements (:mod:`rotorjax.forces`)
    forcing : :class:`Forcing`, optional
        Unbalance, gravity, constant loads, a user force ``f(t)`` and moving-base terms (default: none).
    solver : :class:`Newmark` or :class:`RK4`, optional
        Integrator with its options and step (``dt`` or ``substeps``); default ``Newmark()``, average
        acceleration, one step per output.
    saveat : :class:`SaveAt`, optional
        Stored DOFs (``probes``), velocities, reverse-mode checkpointing (default: every free DOF,
        displacements only, checkpointed).
    initial : :class:`InitialState`, optional
        Initial displacement, velocity and shaft angle (default: rest at angle 0);
        ``InitialState(q='equilibrium')`` starts from :func:`rotorjax.static_equilibrium`.
    basis : (n_dof, m) array, optional
        Reduction basis ``q = T z`` (e.g. :func:`transient_basis`).
    max_displacement : float, optional
        Element displacement [m] above which the run counts as diverged.
    check_dt : bool
        Refuse explicit steps beyond the stability limit (below).
    progress : None, True, 'text', 'tqdm' or a :mod:`rotorjax.progress` meter
        Report progress over the stored outputs (default None: silent, nothing traced).
    throw : bool
        Raise :class:`rotorjax.ResultError` on failure (outside jit).
    **deprecated
        The keywords of the previous release (``unbalance, gravity, loads, force, base, method, beta, gamma,
        dt, substeps, newton_tol, newton_maxiter, probes, store_velocity, checkpoint, q0, v0, angle0``),
        accepted with a DeprecationWarning and turned into the objects above (README changelog).

    Returns
    -------
    TransientResult

    Raises
    ------
    ValueError
        Non-increasing or unequally spaced ``t``; invalid configuration objects; elements on fixed or missing
        DOFs; and, for :class:`RK4`, ``dt * w_max > 2.8`` with ``w_max`` the highest
        undamped natural frequency of the (reduced) model with the elements
        linearised at the initial state (:func:`highest_frequency`); for
        Newmark with ``2 beta < gamma`` (conditionally stable),
        ``dt * w_max > 1 / sqrt(gamma / 2 - beta)``.
    rotorjax.ResultError
        With ``throw=True`` (outside jit), when the run diverged or reached a clearance (its
        message gives the time and element). The default ``throw=False`` returns the result with
        ``status``/``result`` set (a status was always returned, so the default keeps it).
    """
    require_x64()
    forcing, solver, saveat, initial = from_keywords("transient", deprecated, forcing, solver, saveat, initial)
    run = _prepare(rotor, t, speed, elements, forcing, solver, saveat, initial, basis, max_displacement, check_dt)
    meter = as_progress(progress)
    # traced (inside the caller's vmap or jit, e.g. a bifurcation sweep): the caller holds the bar, which the
    # callbacks of the compiled run advance; a bar opened here would close at trace time
    n_out = run["static"]["n_out"]
    bar = meter.start(n_out - 1, "transient") if not run["traced"] else as_progress(None).start(0)
    obs, fin = _impl_jit(*run["args"], **run["static"], progress=meter if meter.enabled else None)
    if meter.enabled and not _tracing(fin):
        jax.block_until_ready(fin)
    bar.close()
    res = TransientResult(t=obs["t"], q=obs["q"], v=obs.get("v"), forces=obs["F"], displacements=obs["d"],
                          speed=obs["speed"], angle=obs["angle"], status=fin["status"], fail_time=fin["fail_t"],
                          fail_element=fin["fail_el"], q_final=fin["q"], v_final=fin["v"], dt=fin["h"],
                          probes=saveat.probes, method=solver.method, dof_labels=run["labels"],
                          result=_result_code(fin["status"], run["inaccurate"]), newton_iterations=fin["nit"])
    if throw and not isinstance(res.status, jax.core.Tracer) and int(res.status) != 0:
        check_result(res.result, "transient", when=f"t = {float(res.fail_time):.6g} s, element "
                     f"{int(res.fail_element)}")
    return res


def _prepare(rotor, t, speed, elements, forcing, solver, saveat, initial, basis, max_displacement,
             check_dt) -> dict[str, Any]:
    """Validate a transient's inputs and build the plant: ``dict(args, static, labels, inaccurate, traced)`` for
    :func:`_impl` (``args`` traced, ``static`` its static arguments; ``traced``: called inside a transformation)."""
    for name, obj, cls in (("forcing", forcing, Forcing), ("solver", solver, (Newmark, RK4)),
                           ("saveat", saveat, SaveAt), ("initial", initial, InitialState)):
        if not isinstance(obj, cls):
            want = " or ".join(c.__name__ for c in (cls if isinstance(cls, tuple) else (cls,)))
            raise ValueError(f"transient.{name}: expected a {want}, got {type(obj).__name__}")
    method = solver.method
    t0, sp, n_out, k = output_grid(t, solver.dt, solver.substeps)
    elements = check_elements(rotor, elements)
    forcing = forcing.resolve(rotor)
    unbalance, gravity, loads = forcing.unbalances, forcing.gravity, forcing.loads
    for i, u in enumerate(unbalance):
        if u.node is not None:
            rotor.dof_index(u.node, "x")
        elif not 0 <= u.element < rotor.n_elements:
            raise ValueError(f"unbalance[{i}]: element {u.element} does not exist (0..{rotor.n_elements - 1})")
    check_memory("transient", rotor.n_dof, "transient", None if basis is None else np.shape(basis)[-1])
    if isinstance(speed, (int, float, np.ndarray, jnp.ndarray)) and not _tracing(speed):
        finite("transient.speed", speed)
        if np.any(np.asarray(speed, dtype=float) < 0):
            raise ValueError(f"transient.speed: must be non-negative (as in modal), got {speed!r}")
    if not _tracing(gravity, loads):
        finite("transient.gravity", gravity_vector(gravity))
        finite("transient.loads", loads)
    prof = as_profile(speed)
    # RK4 ignores the Newmark numbers (fixed placeholders keep one program signature)
    nm = solver if isinstance(solver, Newmark) else Newmark()
    beta, gamma, newton_tol, max_iter = nm.beta, nm.gamma, nm.newton_tol, nm.max_iter
    probes = saveat.probes
    if probes is None:
        probe_idx, labels = None, _dof_labels(rotor)
    else:
        probe_idx = tuple(rotor.dof_index(n, d) for n, d in probes)
        labels = probes
    q0, v0 = initial.q, initial.v
    if initial.equilibrium:
        q0 = static_equilibrium(rotor, elements, prof.speed(t0), gravity, loads, t0).q
    q0 = jnp.zeros(rotor.n_dof) if q0 is None else jnp.asarray(q0, float)
    v0 = jnp.zeros(rotor.n_dof) if v0 is None else jnp.asarray(v0, float)
    for nm, x in (("q0", q0), ("v0", v0)):
        if x.shape != (rotor.n_dof,):
            raise ValueError(f"transient.{nm}: expected shape ({rotor.n_dof},) (the free DOFs), got {x.shape}")
        finite(f"transient.{nm}", x)
    h = sp / k
    inaccurate = False
    if check_dt and solver.explicit and not _tracing(rotor, elements, basis, q0, h, prof.speed(t0)):
        wmax = highest_frequency(rotor, elements, float(prof.speed(t0)), basis, q0, t0)
        limit = RK4_LIMIT if method == "rk4" else 1.0 / np.sqrt(0.5 * float(gamma) - float(beta))
        if h * wmax > limit:
            raise ValueError(
                f"transient.dt: dt = {h:.4g} s exceeds the {method} stability limit dt * w_max <= {limit:.3g} "
                f"(highest natural frequency w_max = {wmax:.5g} rad/s, so dt <= {limit / wmax:.4g} s); use a "
                "smaller dt, Newmark() (average acceleration is unconditionally stable) or a reduced basis")
        if method == "rk4":       # the damped spectrum too (film damping): see rotorjax.analysis.time.rk4
            lam = linearised_eigenvalues(rotor, elements, float(prof.speed(t0)), basis, q0, v0, t0)
            doubt, worst, dt_ok = rk4_step_in_doubt(lam, h)
            if doubt:
                inaccurate = True
                warnings.warn(f"transient: RK4 step dt = {h:.4g} s is outside the stability region of the "
                              f"linearised mode lambda = {worst:.4g} 1/s (damping of the nonlinear elements "
                              f"included); the result may be inaccurate (result code inaccurate_step); use "
                              f"dt <= {dt_ok:.4g} s or Newmark()", ResultWarning, stacklevel=3)
    U = port_matrix(rotor, elements)
    gvec = gravity_vector(gravity)
    md = jnp.inf if max_displacement is None else jnp.asarray(max_displacement, float)
    # numbers as float64 arrays: a Python float put in by ``replace`` (weakly typed) would otherwise change the
    # compiled program's signature and recompile it
    bound = jax.tree_util.tree_map(_strong, tuple(e.bind(rotor) for e in elements))
    bt, base, base_coef = forcing.base, None, None
    if bt is not None:
        base = (bt.C, bt.K0, bt.K1) if not bt.varying else (bt.C, bt.K0, bt.K1, bt.Cs, bt.Ks)
        base_coef = bt.coef
    pl = _plant_jit(rotor, unbalance, gvec, loads, basis, StaticArray(U), base)
    args = (pl, rotor.bearings, bound, prof, unbalance, basis, q0, v0, jnp.asarray(initial.angle, float),
            jnp.asarray(t0, float), jnp.asarray(sp, float), jnp.asarray(beta, float), jnp.asarray(gamma, float),
            jnp.asarray(newton_tol, float), md)
    static = dict(method=method, k=int(k), n_out=int(n_out), probe_idx=probe_idx, store_velocity=saveat.velocity,
                  checkpoint=saveat.checkpoint, newton_maxiter=int(max_iter), force_fn=forcing.total_force(),
                  base_coef=base_coef)
    return dict(args=args, static=static, labels=labels, inaccurate=inaccurate, traced=_tracing((rotor, sp, q0, t0)))
