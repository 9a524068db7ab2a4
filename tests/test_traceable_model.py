"""A JAX-native model: rotors built inside jit/grad/vmap, one bearing layout, traced-value validation.

The program of issue 11 (a function from parameters to a rotor to an eigenvalue) must just work under
``grad`` and ``jit(vmap(...))``; concrete bad values keep their named ``ValueError``; a bad traced value
raises the same text at run time; new element lengths or sampled rotors do not recompile.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest
import jax
import jax.numpy as jnp
from scipy.interpolate import PchipInterpolator

import rotorjax as rj
from rotorjax.model.bearing import bearing_blocks, stack_bearings

SPEEDS = np.array([0.0, 200.0, 450.0, 600.0])
KTAB = np.array([1.0, 1.6, 1.7, 3.0])          # monotone table, with a flat-ish middle (PCHIP matters)


def first_forward(d, k):
    """The program of issue 11, verbatim apart from the disk."""
    mat = rj.Material(E=211e9, rho=7810, nu=0.3)
    shaft = [rj.ShaftElement(L=0.25, outer_diameter=d, material=mat) for _ in range(6)]
    brg = [rj.Bearing(0, kxx=k, cxx=50.0), rj.Bearing(6, kxx=k, cxx=50.0)]
    rotor = rj.Rotor(shaft, disks=[rj.Disk(3, m=20.0, Id=0.2, Ip=0.4)], bearings=brg)
    return rj.modal(rotor, 300.0, n_modes=8).wd[1]


def rich_forward(d, k, w, mu, me):
    """Disk from geometry, a tabulated PCHIP bearing, a nonlinear journal bearing linearised into a
    bearing and an unbalance, all built inside the function; returns an eigenvalue plus a response."""
    mat = rj.Material(E=211e9, rho=7810, nu=0.3)
    shaft = [rj.ShaftElement(L=0.25, outer_diameter=d, material=mat) for _ in range(4)]
    disk = rj.Disk.from_geometry(2, mat, width=w, outer_diameter=0.3)
    journal = rj.forces.ShortJournalBearing(4, radius=0.025, length=0.02, clearance=1e-4, viscosity=mu)
    K, C = journal.linearize(d=jnp.array([0.0, -3e-5]), speed=300.0)
    brg = [rj.Bearing(0, kxx=k * KTAB, kyy=1.2 * k * KTAB, cxx=100.0, speeds=SPEEDS, interpolation="pchip"),
           rj.Bearing(4, kxx=K[0, 0], kxy=K[0, 1], kyx=K[1, 0], kyy=K[1, 1],
                      cxx=C[0, 0], cxy=C[0, 1], cyx=C[1, 0], cyy=C[1, 1])]
    rotor = rj.Rotor(shaft, disks=[disk], bearings=brg)
    unb = rj.Unbalance(node=2, amount=me)
    resp = rj.unbalance_response(rotor, jnp.array([250.0]), [unb])
    return rj.modal(rotor, 300.0, n_modes=6).wd[0] + 1e6 * jnp.abs(resp.x[0, 2])


def central(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


def test_issue_program_grad_equals_central_differences():
    g = jax.grad(first_forward, argnums=(0, 1))(0.05, 1e6)
    fd_d = central(lambda d: float(first_forward(d, 1e6)), 0.05, 1e-6)
    fd_k = central(lambda k: float(first_forward(0.05, k)), 1e6, 1.0)
    np.testing.assert_allclose(float(g[0]), fd_d, rtol=1e-6)
    np.testing.assert_allclose(float(g[1]), fd_k, rtol=1e-6)


def test_issue_program_jit_vmap_equals_loop():
    ks = jnp.linspace(5e5, 5e6, 16)
    batched = jax.jit(jax.vmap(lambda k: first_forward(0.05, k)))(ks)
    loop = np.array([float(first_forward(0.05, float(k))) for k in ks])
    # measured 1.2e-12 at worst (batched vs single LAPACK eig + refinement); 1e-12 elsewhere
    np.testing.assert_allclose(np.asarray(batched), loop, rtol=2e-12, atol=0)


def test_rich_program_grad_equals_central_differences():
    x0 = (0.05, 1e6, 0.05, 0.02, 1e-4)
    g = jax.grad(rich_forward, argnums=(0, 1, 2, 3, 4))(*x0)
    steps = (1e-6, 1.0, 1e-6, 1e-8, 1e-9)
    for j, h in enumerate(steps):
        def f(v, j=j):
            x = list(x0)
            x[j] = v
            return float(rich_forward(*x))
        np.testing.assert_allclose(float(g[j]), central(f, x0[j], h), rtol=1e-6, err_msg=f"argument {j}")


def test_concrete_bad_values_keep_named_errors_and_traced_ones_fail_at_run_time():
    with pytest.raises(ValueError, match=r"Bearing\.kxx: must be finite, got nan"):
        first_forward(0.05, float("nan"))
    with pytest.raises(ValueError, match=r"ShaftElement\.outer_diameter: must be positive, got -0\.05"):
        first_forward(-0.05, 1e6)
    # the same check on a traced value raises the same text when the compiled program runs
    # (a negative diameter fails two checks; callbacks are unordered, so either message may come first)
    with pytest.raises(Exception, match=r"ShaftElement\.(outer_diameter: must be positive|inner_diameter: must be "
                                        r"below outer_diameter)"):
        jax.block_until_ready(jax.jit(first_forward)(-0.05, 1e6))
        jax.effects_barrier()        # debug callbacks are unordered effects: wait for them
    with pytest.raises(Exception, match=r"Bearing\.cxx: direct damping must be non-negative"):
        jax.block_until_ready(jax.jit(lambda c: rj.Bearing(0, kxx=1e6, cxx=c).cxx)(-1.0))
        jax.effects_barrier()


# ------------------------------------------------------------------ no recompilation
class CompileCounter:
    """Counts XLA backend compilations through jax.monitoring."""

    def __init__(self):
        self.n = 0
        self.on = False
        jax.monitoring.register_event_duration_secs_listener(self._listen)

    def _listen(self, event, duration, **kw):
        if self.on and event == "/jax/core/compile/backend_compile_duration":
            self.n += 1

    def count(self, fn):
        self.n, self.on = 0, True
        try:
            jax.block_until_ready(fn())
        finally:
            self.on = False
        return self.n


COUNTER = CompileCounter()


def sampled_rotor(d, m, k):
    mat = rj.Material(E=211e9, rho=7810)
    shaft = [rj.ShaftElement(L=0.2, outer_diameter=d, material=mat) for _ in range(5)]
    return rj.Rotor(shaft, disks=[rj.Disk(2, m=m, Id=0.01 * m, Ip=0.02 * m)],
                    bearings=[rj.Bearing(0, kxx=k, cxx=80.0), rj.Bearing(5, kxx=2 * k, kxy=0.1 * k, cxx=80.0)])


def test_vmap_over_sampled_rotors_is_one_compiled_program():
    f = jax.jit(jax.vmap(lambda d, m, k: rj.modal(sampled_rotor(d, m, k), 200.0, n_modes=4).wd))
    rng = np.random.default_rng(0)

    def samples():
        return (jnp.asarray(rng.uniform(0.04, 0.06, 8)), jnp.asarray(rng.uniform(5.0, 15.0, 8)),
                jnp.asarray(rng.uniform(1e6, 1e7, 8)))

    a = samples()
    f(*a)                                     # compile once
    assert COUNTER.count(lambda: f(*samples())) == 0
    # each batch element equals the rotor built outside, one at a time
    out = np.asarray(f(*a))
    for j in (0, 5):
        one = rj.modal(sampled_rotor(*(float(x[j]) for x in a)), 200.0, n_modes=4).wd
        np.testing.assert_allclose(out[j], np.asarray(one), rtol=1e-12)


def test_new_element_lengths_do_not_recompile_and_positions_follow_lengths():
    mat = rj.Material(E=211e9, rho=7810)

    def rotor(L):
        return rj.Rotor([rj.ShaftElement(L=L, outer_diameter=0.05, material=mat) for _ in range(4)],
                        bearings=[rj.Bearing(0, kxx=1e7), rj.Bearing(4, kxx=1e7)])

    rj.modal(rotor(0.25), 100.0, n_modes=4)
    assert COUNTER.count(lambda: rj.modal(rotor(0.31), 100.0, n_modes=4).wd) == 0
    r = rotor(0.25).with_shaft(L=jnp.full(4, 0.75))
    np.testing.assert_allclose(np.asarray(r.nodes_pos), [0.0, 0.75, 1.5, 2.25, 3.0], rtol=1e-15)
    assert r.topology.node_position[-1] == pytest.approx(3.0)
    # traced lengths: positions are traced too
    g = jax.grad(lambda L: rotor(0.25).with_shaft(L=jnp.full(4, L)).nodes_pos[-1])(0.3)
    assert float(g) == pytest.approx(4.0)


# ------------------------------------------------------------------ bearing layout
def test_pchip_bearing_matches_scipy_and_linear_matches_interp():
    sp = np.array([0.0, 100.0, 150.0, 400.0, 420.0])
    ky = np.array([1e6, 2e6, 2.05e6, 1.5e6, 4e6])
    kx = np.array([2e6, 2e6, 3e6, 5e6, 5.5e6])
    b_p = rj.Bearing(0, kxx=kx, kyy=ky, speeds=sp, interpolation="pchip")
    b_l = rj.Bearing(0, kxx=kx, kyy=ky, speeds=sp)
    b_short = rj.Bearing(1, kxx=kx[:3], speeds=sp[:3], interpolation="pchip")   # shorter table, padded
    b_two = rj.Bearing(1, kxx=kx[1:3], speeds=sp[1:3], interpolation="pchip")
    b_c = rj.Bearing(2, kxx=3e6)
    bp = stack_bearings([b_p, b_l, b_short, b_two, b_c])
    assert bp.count == (5, 5, 3, 2, 1) and bp.n_table == 5
    w = np.linspace(-20.0, 450.0, 97)
    K = np.asarray(jax.vmap(lambda s: bearing_blocks(bp, s)[0])(jnp.asarray(w)))      # (n_w, nb, 2, 2)
    wc = np.clip(w, sp[0], sp[-1])
    np.testing.assert_allclose(K[:, 0, 0, 0], PchipInterpolator(sp, kx)(wc), rtol=1e-13)
    np.testing.assert_allclose(K[:, 0, 1, 1], PchipInterpolator(sp, ky)(wc), rtol=1e-13)
    np.testing.assert_allclose(K[:, 1, 1, 1], np.interp(w, sp, ky), rtol=1e-13)
    np.testing.assert_allclose(K[:, 2, 0, 0], PchipInterpolator(sp[:3], kx[:3])(np.clip(w, 0, 150)), rtol=1e-13)
    np.testing.assert_allclose(K[:, 3, 0, 0], np.interp(w, sp[1:3], kx[1:3]), rtol=1e-13)
    np.testing.assert_allclose(K[:, 4, 0, 0], 3e6, rtol=0)
    # hand-computed point: PCHIP on [0, 1, 2] with values [0, 1, 1]: slopes d0 = 1.5 (3-point end rule,
    # (2*1 + 1) * 1 - 1 * 0) / 2), d1 = 0 (secants 1 and 0), at x = 0.5: h00*0 + h10*1.5 + h01*1 + h11*0
    hand = rj.Bearing(0, kxx=np.array([0.0, 1.0, 1.0]), speeds=np.array([0.0, 1.0, 2.0]), interpolation="pchip")
    t = 0.5
    expect = t * (1 - t) ** 2 * 1.5 + t**2 * (3 - 2 * t)
    assert float(hand.coefficients(0.5)[0][0, 0]) == pytest.approx(expect, rel=1e-15)
    # gradient of an interpolated coefficient with respect to its table equals central differences
    g = jax.grad(lambda s: rj.Bearing(0, kxx=kx * s, speeds=sp,
                                      interpolation="pchip").coefficients(130.0)[0][0, 0])(1.0)
    assert float(g) == pytest.approx(float(PchipInterpolator(sp, kx)(130.0)), rel=1e-12)


def test_bearing_mass_coefficients_enter_the_mass_matrix():
    mat = rj.Material(E=211e9, rho=7810)
    els = [rj.ShaftElement(L=0.2, outer_diameter=0.05, material=mat) for _ in range(3)]
    inner = [rj.ShaftElement(L=0.2, outer_diameter=0.02, material=mat, shaft=1) for _ in range(2)]
    plain = rj.Rotor(els + inner, bearings=[rj.Bearing(0, kxx=1e7), rj.Bearing(3, kxx=1e7),
                                            rj.Bearing(1, kxx=1e6, node2=5)])
    heavy = rj.Rotor(els + inner, bearings=[rj.Bearing(0, kxx=1e7, mxx=2.0, mxy=0.5, myx=0.5, myy=3.0),
                                            rj.Bearing(3, kxx=1e7),
                                            rj.Bearing(1, kxx=1e6, node2=5, mxx=7.0)])
    dM = np.asarray(rj.assemble(heavy, 0.0).M - rj.assemble(plain, 0.0).M)
    ix = lambda n, d: heavy.dof_index(n, d)  # noqa: E731
    expect = np.zeros_like(dM)
    expect[ix(0, "x"), ix(0, "x")], expect[ix(0, "y"), ix(0, "y")] = 2.0, 3.0
    expect[ix(0, "x"), ix(0, "y")] = expect[ix(0, "y"), ix(0, "x")] = 0.5
    for a, b, s in ((1, 1, 1.0), (5, 5, 1.0), (1, 5, -1.0), (5, 1, -1.0)):   # journal minus other side
        for d in ("x", "y"):                                                  # myy defaults to mxx
            expect[ix(a, d), ix(b, d)] += 7.0 * s
    np.testing.assert_allclose(dM, expect, atol=1e-12)
    # tabulated mass: assemble evaluates it at the speed; speed-independent analyses refuse it
    tab = rj.Rotor(els, bearings=[rj.Bearing(0, kxx=1e7, mxx=np.array([1.0, 3.0]), speeds=np.array([0.0, 100.0])),
                                  rj.Bearing(3, kxx=1e7)])
    base = rj.Rotor(els, bearings=[rj.Bearing(0, kxx=1e7), rj.Bearing(3, kxx=1e7)])
    d50 = np.asarray(rj.assemble(tab, 50.0).M - rj.assemble(base, 50.0).M)
    assert d50[tab.dof_index(0, "x"), tab.dof_index(0, "x")] == pytest.approx(2.0)
    with pytest.raises(ValueError, match="tabulated .*bearing mass"):
        rj.unbalance_response(tab, [10.0], [rj.Unbalance(node=1, amount=1e-4)])


def test_layout_is_named_and_with_bearing_matches_a_rebuilt_rotor():
    r = sampled_rotor(0.05, 10.0, 1e6)
    assert r.names.bearings == ("", "") and r.names.disks == ("",)
    assert r.bearings.kxx.shape == (2, 1) and r.supports.m.shape == (0,)
    a = r.with_bearing(1, kxx=3e6, cxy=-5.0)
    b = rj.Rotor([rj.ShaftElement(L=0.2, outer_diameter=0.05, material=rj.Material(E=211e9, rho=7810))
                  for _ in range(5)], disks=[rj.Disk(2, m=10.0, Id=0.1, Ip=0.2)],
                 bearings=[rj.Bearing(0, kxx=1e6, cxx=80.0),
                           rj.Bearing(5, kxx=3e6, kyy=2e6, kxy=1e5, cxx=80.0, cxy=-5.0)])
    np.testing.assert_allclose(np.asarray(rj.assemble(a, 10.0).K), np.asarray(rj.assemble(b, 10.0).K), rtol=1e-15)
    np.testing.assert_allclose(np.asarray(rj.assemble(a, 10.0).C), np.asarray(rj.assemble(b, 10.0).C), rtol=1e-15)
    t = r.with_bearing(0, kxx=np.array([1e6, 2e6]), kyy=np.array([1e6, 2e6]), speeds=[0.0, 100.0])
    assert t.bearings.count == (2, 1)
    assert float(rj.assemble(t, 50.0).K[0, 0] - rj.assemble(r, 50.0).K[0, 0]) == pytest.approx(5e5, rel=1e-9)
    assert t.with_bearing(0, speeds=None).bearings.count == (1, 1)


def test_topology_edits_are_model_functions():
    r = sampled_rotor(0.05, 10.0, 1e6)
    added = rj.model.add_bearings(r, [rj.Bearing(2, kxx=5e5, support=rj.Support(m=3.0, kxx=1e8))])
    ref = rj.Rotor([rj.ShaftElement(L=0.2, outer_diameter=0.05, material=rj.Material(E=211e9, rho=7810))
                    for _ in range(5)], disks=[rj.Disk(2, m=10.0, Id=0.1, Ip=0.2)],
                   bearings=[rj.Bearing(0, kxx=1e6, cxx=80.0), rj.Bearing(5, kxx=2e6, kxy=1e5, cxx=80.0),
                             rj.Bearing(2, kxx=5e5, support=rj.Support(m=3.0, kxx=1e8))])
    assert added.topology == ref.topology
    np.testing.assert_allclose(np.asarray(rj.assemble(added, 5.0).K), np.asarray(rj.assemble(ref, 5.0).K), rtol=1e-15)
    r2, slots = rj.model.add_nodal(r, [rj.NodalElement(3)])
    assert slots == (0,) and r2.nodal_K.shape == (1, 4, 4) and r2.topology.nodal_nodes == (3,)


# ------------------------------------------------------------------ issue 12: model-level holes
def test_issue12_model_inputs_are_refused_with_named_errors():
    mat = rj.Material(E=211e9, rho=7810)
    els = [rj.ShaftElement(L=0.25, outer_diameter=0.05, material=mat) for _ in range(3)]
    with pytest.raises(ValueError, match=r"Rotor\.fixed node: must be a non-negative integer, got 0\.5"):
        rj.Rotor(els, fixed=[(0.5, "x")])
    r = rj.Rotor(els, bearings=[rj.Bearing(0, kxx=1e6, speeds=None), rj.Bearing(3, kxx=1e6)])
    with pytest.raises(ValueError, match=r"Bearing\.speeds: must be strictly increasing"):
        r.with_bearing(0, kxx=np.array([1e6, 2e6]), speeds=[1000.0, 0.0])
    with pytest.raises(ValueError, match=r"Bearing\.kxx: must be finite, got nan"):
        r.with_bearing(0, kxx=float("nan"))
    with pytest.raises(ValueError, match=r"with_bearing: bearing 5 does not exist \(the rotor has 2"):
        r.with_bearing(5, kxx=1e6)
    with pytest.raises(ValueError, match=r"Material\.E: must be a real number, got True"):
        rj.Material(E=True, rho=7810)
    with pytest.raises(ValueError, match=r"ShaftElement\.L: must be a real number, got '0\.25'"):
        rj.ShaftElement(L="0.25", outer_diameter=0.05, material=mat)
    with pytest.raises(ValueError, match=r"Disk\.m: must be real, got the complex value"):
        rj.Disk(1, m=1 + 2j, Id=0.1, Ip=0.2)
    with pytest.raises(ValueError, match=r"Bearing\.kxy: must be real, got complex"):
        rj.Bearing(0, kxx=1e6, kxy=np.array(1e5 + 1j))
    with pytest.raises(ValueError, match=r"Bearing\.cxx: direct damping must be non-negative"):
        rj.Bearing(0, kxx=1e6, cxx=-10.0)
    with pytest.raises(ValueError, match=r"Bearing\.cyy: direct damping must be non-negative"):
        r.with_bearing(1, cyy=-1.0)
    assert float(rj.Bearing(0, kxx=1e6, cxx=10.0, cxy=-50.0).cxy) == -50.0   # cross-coupled: any sign
    with pytest.warns(UserWarning, match=r"Rotor\.bearings\[1\]: node 0 already has bearing 0"):
        rj.Rotor(els, bearings=[rj.Bearing(0, kxx=1e6), rj.Bearing(0, kxx=2e6)])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rj.Rotor(els, bearings=[rj.Bearing(0, kxx=1e6), rj.Bearing(3, kxx=2e6)])


def test_issue12_x64_policy_for_models():
    mat = rj.Material(E=211e9, rho=7810)
    els = [rj.ShaftElement(L=np.float32(0.25), outer_diameter=jnp.float32(0.05), material=mat) for _ in range(3)]
    r = rj.Rotor(els, bearings=[rj.Bearing(0, kxx=np.float32(1e6)), rj.Bearing(3, kxx=1e6)])
    assert all(x.dtype == jnp.float64 for x in jax.tree_util.tree_leaves(r) if jnp.issubdtype(x.dtype, jnp.floating))
    jax.config.update("jax_enable_x64", False)
    try:
        with pytest.raises(RuntimeError, match="float64"):
            rj.assemble(r, 0.0)
        with pytest.raises(RuntimeError, match="float64"):
            rj.Rotor(els)
    finally:
        jax.config.update("jax_enable_x64", True)


def test_constructors_under_scan_and_jacfwd():
    def step(carry, k):
        r = sampled_rotor(0.05, 10.0, k)
        return carry + jnp.trace(rj.assemble(r, 50.0).K), rj.assemble(r, 50.0).K[0, 0]

    ks = jnp.linspace(1e6, 2e6, 5)
    total, k00 = jax.lax.scan(step, 0.0, ks)
    loop = [float(rj.assemble(sampled_rotor(0.05, 10.0, float(k)), 50.0).K[0, 0]) for k in ks]
    np.testing.assert_allclose(np.asarray(k00), loop, rtol=1e-15)
    J = jax.jacfwd(lambda p: rj.assemble(sampled_rotor(p[0], p[1], p[2]), 50.0).K[0, 0])(jnp.array([0.05, 10.0, 1e6]))
    assert float(J[2]) == pytest.approx(1.0, rel=1e-12) and float(J[1]) == 0.0


def test_building_a_concrete_model_compiles_no_xla_program():
    """A model built from concrete numbers (the TOML example, with bearings, disks and nodal elements) is a
    host computation: no XLA program is compiled (jnp.asarray/stack of host data compile one per shape)."""
    from rotorjax.io import load_model
    events = []

    def listen(name, duration, **kwargs):
        if name == "/jax/core/compile/backend_compile_duration":
            events.append(duration)
    jax.monitoring.register_event_duration_secs_listener(listen)
    try:
        rotor = load_model("examples/compressor.toml")
        mat = rj.Material(E=211e9, rho=7810, nu=0.3)
        rotor2 = rj.Rotor([rj.ShaftElement(L=0.25, outer_diameter=0.05, material=mat) for _ in range(4)],
                          disks=[rj.Disk(2, m=20.0, Id=0.2, Ip=0.4)],
                          nodal=[rj.NodalElement(1, K=np.eye(4) * 1e6)],
                          bearings=[rj.Bearing(0, kxx=KTAB * 1e7, kyy=1e7, speeds=SPEEDS),
                                    rj.Bearing(4, kxx=1e7, cxx=50.0)])
    finally:
        jax.monitoring.unregister_event_duration_listener(listen)
    assert rotor.n_dof > 0 and rotor2.n_dof == 20
    assert events == []
