"""The transient facade's configuration pytrees (Newmark/RK4, Forcing/BaseTerms, SaveAt, InitialState):
validation, leaves against static fields, the deprecated keywords (same numbers), jit/vmap/grad over a traced
leaf, and no recompilation when only a leaf's number changes.

All runs share one small rotor (compressor(6), 28 DOFs) with two squeeze-film dampers and one short output
grid, so the tests reuse a handful of compiled scans.
"""
import importlib
import warnings

import numpy as np
import jax
import jax.numpy as jnp
import pytest

import rotorjax as rj
from rotorjax import RK4, BaseTerms, Forcing, InitialState, Newmark, SaveAt, Unbalance, transient
from rotorjax.forces import SqueezeFilmDamper

from helpers import compressor

R6 = compressor(6, cxx=2000.0)
SFDS = [SqueezeFilmDamper(n, radius=0.04, length=0.02, clearance=2e-4, viscosity=0.01, centring_stiffness=1e6)
        for n in (1, 5)]
W = 300.0
T = np.linspace(0.0, 0.04, 41)
PROBES = [(3, "x"), (3, "y")]
tr_mod = importlib.import_module("rotorjax.analysis.time.transient")   # the module (the package exports the function)


def ext_force(t):
    """50 N cos(150 t) along x at node 4 (module level: one compiled function)."""
    return jnp.zeros(R6.n_dof).at[R6.dof_index(4, "x")].set(50.0 * jnp.cos(150.0 * t))


def test_config_objects_validate_and_split_leaves_from_static_fields():
    """Numbers are leaves, choices static (treedef); bad values are refused naming the field."""
    nm = Newmark(beta=0.3, gamma=0.6, newton_tol=1e-9, max_iter=20, substeps=4)
    leaves, tree = jax.tree_util.tree_flatten(nm)
    assert leaves == [0.3, 0.6, 1e-9]
    assert jax.tree_util.tree_flatten(nm.replace(beta=0.26))[1] == tree          # a new number: same structure
    assert jax.tree_util.tree_flatten(nm.replace(max_iter=21))[1] != tree        # a static choice: another one
    assert jax.tree_util.tree_leaves(RK4(dt=1e-4)) == [] and RK4().method == "rk4"
    assert jax.tree_util.tree_leaves(SaveAt(probes=PROBES, velocity=True)) == []
    assert SaveAt(probes=[[3, "x"]]).probes == ((3, "x"),)
    ini = InitialState(q="equilibrium", angle=0.5)
    assert ini.equilibrium and ini.q is None and jax.tree_util.tree_leaves(ini) == [0.5]
    f = Forcing(unbalances=[(2, 1e-4, 0.3)], gravity=9.81)
    assert isinstance(f.unbalances[0], Unbalance) and jax.tree_util.tree_leaves(f) == [1e-4, 0.3, 9.81]
    with pytest.raises(ValueError, match=r"Newmark\.beta: must be positive"):
        Newmark(beta=0.0)
    with pytest.raises(ValueError, match=r"Newmark\.gamma: must be >= 0\.5"):
        Newmark(gamma=0.4)
    with pytest.raises(ValueError, match=r"Newmark\.max_iter: must be a positive integer, got 0"):
        Newmark(max_iter=0)
    with pytest.raises(ValueError, match=r"RK4: give dt= or substeps=, not both"):
        RK4(dt=1e-4, substeps=2)
    with pytest.raises(ValueError, match=r"Newmark\.substeps: must be a positive integer, got 1\.5"):
        Newmark(substeps=1.5)
    with pytest.raises(ValueError, match=r"InitialState\.q: an array or 'equilibrium', got 'rest'"):
        InitialState(q="rest")
    with pytest.raises(ValueError, match=r"BaseTerms\.K1: expected a square"):
        BaseTerms(np.zeros((4, 4)), np.zeros((4, 4)), np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"BaseTerms: give Cs, Ks and coef together"):
        BaseTerms(np.zeros((4, 4)), np.zeros((4, 4)), np.zeros((4, 4)), Cs=np.zeros((1, 4, 4)))
    with pytest.raises(ValueError, match=r"transient\.solver: expected a Newmark or RK4, got str"):
        transient(R6, T, solver="rk4")
    with pytest.raises(TypeError, match=r"unexpected keyword arguments \['gravty'\]"):
        transient(R6, T, gravty=9.81)
    with pytest.raises(ValueError, match=r"give forcing= or the deprecated 'gravity=', not both"):
        transient(R6, T, forcing=Forcing(), gravity=9.81)


def test_deprecated_keywords_warn_and_give_identical_numbers():
    """Every old keyword of transient() maps onto a config field: the same run through both spellings is
    bit-for-bit identical (Newmark with its options and the SFDs; RK4 on the linear rotor)."""
    q0 = 1e-6 * np.sin(np.arange(R6.n_dof))
    new = transient(R6, T, speed=W, elements=SFDS,
                    forcing=Forcing(unbalances=[Unbalance(2, 2e-4, 0.3)], gravity=9.81, loads=[(3, "x", 20.0)],
                                    force=ext_force),
                    solver=Newmark(beta=0.3, gamma=0.6, newton_tol=1e-9, max_iter=25, substeps=4),
                    saveat=SaveAt(probes=PROBES, velocity=True, checkpoint=False),
                    initial=InitialState(q=q0, v=0.1 * q0, angle=0.2))
    with pytest.warns(DeprecationWarning) as rec:
        old = transient(R6, T, speed=W, elements=SFDS, unbalance=[(2, 2e-4, 0.3)], gravity=9.81,
                        loads=[(3, "x", 20.0)], force=ext_force, beta=0.3, gamma=0.6, newton_tol=1e-9,
                        newton_maxiter=25, substeps=4, probes=PROBES, store_velocity=True, checkpoint=False, q0=q0,
                        v0=0.1 * q0, angle0=0.2)
    text = " ".join(str(w.message) for w in rec)
    for hint in ("forcing=Forcing(", "solver=Newmark(", "saveat=SaveAt(", "initial=InitialState("):
        assert hint in text
    assert new.ok and np.max(np.abs(np.asarray(new.q))) > 1e-7
    for a, b in ((new.q, old.q), (new.v, old.v), (new.forces, old.forces), (new.q_final, old.q_final)):
        assert np.array_equal(np.asarray(a), np.asarray(b))
    rk_new = transient(R6, T, speed=W, forcing=Forcing(unbalances=[Unbalance(2, 2e-4)]), solver=RK4(dt=2.5e-5),
                       saveat=SaveAt(probes=PROBES))
    with pytest.warns(DeprecationWarning):
        rk_old = transient(R6, T, speed=W, unbalance=[Unbalance(2, 2e-4)], method="rk4", dt=2.5e-5, probes=PROBES)
    assert rk_new.method == "rk4" and np.array_equal(np.asarray(rk_new.q), np.asarray(rk_old.q))


def _tip(g, solver=Newmark(substeps=4)):
    """x and y at node 3, last output, under gravity ``g`` plus an unbalance (linear rotor: a cheap compile)."""
    res = transient(R6, T, speed=W, forcing=Forcing(unbalances=[Unbalance(2, 2e-4)], gravity=g), solver=solver,
                    saveat=SaveAt(probes=PROBES))
    return res.q[-1]


def test_grad_and_vmap_over_traced_config_leaves_without_recompiling():
    """d(orbit)/d(gravity) (a Forcing leaf) equals central differences; vmap over Newmark objects that differ in
    gamma (a solver leaf) equals the loop; new leaf numbers at top level reuse the compiled scan."""
    g0, h = 9.81, 1e-2
    jac = np.asarray(jax.jacfwd(_tip)(g0))
    fd = (np.asarray(_tip(g0 + h)) - np.asarray(_tip(g0 - h))) / (2 * h)
    assert np.all(np.abs(fd) > 1e-9)
    assert np.max(np.abs(jac - fd)) < 1e-7 * np.max(np.abs(fd))
    n = tr_mod._impl_jit._cache_size()
    with warnings.catch_warnings():
        warnings.simplefilter("error")                      # the new API warns nothing
        loop = [np.asarray(_tip(g0, Newmark(beta=0.3, gamma=gm, newton_tol=tol, substeps=4)))
                for gm, tol in ((0.5, 1e-10), (0.6, 1e-8))]
    assert tr_mod._impl_jit._cache_size() == n              # other beta, gamma, tolerance, gravity: same program
    solvers = Newmark(beta=jnp.array([0.3, 0.3]), gamma=jnp.array([0.5, 0.6]), newton_tol=jnp.array([1e-10, 1e-8]),
                      substeps=4)
    batched = np.asarray(jax.vmap(lambda s: _tip(g0, s))(solvers))
    assert np.max(np.abs(batched - np.stack(loop))) < 1e-12 * np.max(np.abs(batched))
    assert np.max(np.abs(loop[1] - loop[0])) > 1e-6 * np.max(np.abs(loop[0]))     # gamma does change the orbit


def test_initial_state_from_result_continues_a_run():
    """Two halves (the second from InitialState.from_result) equal one run over the whole grid."""
    lin = dict(speed=W, forcing=Forcing(unbalances=[Unbalance(2, 2e-4)]), solver=Newmark(substeps=4))
    whole = transient(R6, np.linspace(0.0, 0.08, 81), **lin)
    first = transient(R6, T, **lin)
    second = transient(R6, T + T[-1], initial=InitialState.from_result(first), **lin)
    assert np.max(np.abs(np.asarray(second.q) - np.asarray(whole.q)[40:])) < 1e-9 * np.max(np.abs(whole.q))


def test_base_transient_composes_the_config_objects():
    """base_transient with Forcing/Newmark/SaveAt/InitialState equals its deprecated keywords, and refuses a
    Forcing that already carries base terms."""
    motion = rj.BaseMotion(accel=(0.0, -2.0 * 9.81, 0.0), omega=(0.1, 0.0, 0.0))
    new = rj.base_transient(R6, T, motion, speed=W, forcing=Forcing(unbalances=[Unbalance(2, 2e-4)], gravity=9.81),
                            solver=Newmark(substeps=4), saveat=SaveAt(probes=PROBES), initial=InitialState(
                                q="equilibrium"))
    with pytest.warns(DeprecationWarning):
        old = rj.base_transient(R6, T, motion, speed=W, unbalance=[Unbalance(2, 2e-4)], gravity=9.81, substeps=4,
                                probes=PROBES, q0="equilibrium")
    assert new.ok and np.array_equal(np.asarray(new.q), np.asarray(old.q))
    terms = BaseTerms(np.zeros((28, 28)), np.zeros((28, 28)), np.zeros((28, 28)))
    with pytest.raises(ValueError, match=r"base_transient\.forcing: base= is built here"):
        rj.base_transient(R6, T, motion, forcing=Forcing(base=terms))


def test_user_scan_of_the_stepper_reproduces_transient():
    """transient_stepper's init/step pair in a user's jitted lax.scan (k steps per output, observe at each)
    gives transient's stored outputs and final state (the linear rotor of _tip: its compiled run is reused)."""
    kw = dict(speed=W, forcing=Forcing(unbalances=[Unbalance(2, 2e-4)], gravity=9.81), solver=Newmark(substeps=4),
              saveat=SaveAt(probes=PROBES))
    ref = transient(R6, T, **kw)
    st = rj.transient_stepper(R6, T, **kw)
    assert st.substeps == 4 and st.dt == pytest.approx(float(ref.dt))

    def body(c, _):
        c = jax.lax.fori_loop(0, st.substeps, lambda i, c: st.step(c), c)
        return c, st.observe(c)["q"]

    end, q = jax.jit(lambda c: jax.lax.scan(body, c, None, length=T.size - 1))(st.init)
    scale = np.max(np.abs(np.asarray(ref.q)))
    assert scale > 1e-7 and ref.ok and int(end["status"]) == 0
    assert np.max(np.abs(np.asarray(q) - np.asarray(ref.q)[1:])) < 1e-10 * scale
    assert np.max(np.abs(np.asarray(st.finish(end)["q"]) - np.asarray(ref.q_final))) < 1e-10 * scale


def test_deprecated_base_tuple_and_bifurcation_keywords_give_identical_numbers():
    """The old ``base=(C, K0, K1)`` tuple equals Forcing(base=BaseTerms(...)); bifurcation's old keywords
    (unbalance=, q0=, store_velocity=, beta=) equal forcing=/initial=/velocity=/solver=."""
    n = R6.n_dof
    C, K0, K1 = 5.0 * np.eye(n), 1e4 * np.eye(n), 0.1 * np.eye(n)
    unb = Forcing(unbalances=[Unbalance(2, 2e-4)])
    new = transient(R6, T, speed=W, forcing=unb.replace(base=BaseTerms(C, K0, K1)), solver=Newmark(substeps=4),
                    saveat=SaveAt(probes=PROBES))
    plain = transient(R6, T, speed=W, forcing=unb, solver=Newmark(substeps=4), saveat=SaveAt(probes=PROBES))
    with pytest.warns(DeprecationWarning) as rec:
        old = transient(R6, T, speed=W, unbalance=[Unbalance(2, 2e-4)], base=(C, K0, K1), substeps=4, probes=PROBES)
    assert any("'base=', 'unbalance=' are deprecated" in str(w.message) for w in rec)
    assert np.array_equal(np.asarray(new.q), np.asarray(old.q))
    assert np.max(np.abs(np.asarray(new.q) - np.asarray(plain.q))) > 1e-3 * np.max(np.abs(np.asarray(plain.q)))
    from rotorjax.signal import bifurcation
    q0 = 1e-6 * np.ones(n)
    kw = dict(n_rev=4, n_keep=2, steps_per_rev=8)
    b_new = bifurcation(R6, [250.0, 300.0], [(2, "x")], forcing=unb, initial=InitialState(q=q0), velocity=True,
                        solver=Newmark(beta=0.3), **kw)
    with pytest.warns(DeprecationWarning):
        b_old = bifurcation(R6, [250.0, 300.0], [(2, "x")], unbalance=[Unbalance(2, 2e-4)], q0=q0,
                            store_velocity=True, beta=0.3, **kw)
    for key in ("samples", "velocities", "status"):
        assert np.array_equal(np.asarray(b_new[key]), np.asarray(b_old[key]))
    with pytest.raises(ValueError, match=r"bifurcation\.solver: the step is set by steps_per_rev"):
        bifurcation(R6, [250.0], [(2, "x")], solver=Newmark(substeps=4), **kw)
