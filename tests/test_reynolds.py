"""Finite-length Reynolds solver (rotorjax.forces.reynolds): each check against an independent number.

Short-bearing limit against the closed-form Ocvirk film (rotorjax.forces.journal.short_film_force), long-bearing
limit against Sommerfeld's full-film closed form (Hamrock 1994 section 11.3), the observed order of mesh
convergence, the block solver against a dense LU, implicit derivatives against central differences, and the
mass-conserving (JFO) model on a 1-D cosine slider against an independent quadrature of its fronts and pressure.
"""
import math

import numpy as np
import jax
import jax.numpy as jnp
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from rotorjax.forces import short_film_force
from rotorjax.forces._blocksolve import cyclic_block_solve
from rotorjax.forces.film_geometry import FilmMesh, axial_groove_pads, film_mesh, plain_pads
from rotorjax.forces.reynolds import solve_reynolds

R, C, MU, W = 0.05, 1e-4, 0.01, 700.0


def _force_and_jac(mesh, L, model="swift_stieber", **kw):
    """jit(vmap) of (force, d force / d(d, v)) over a batch of states; one compiled program per call site."""
    def one(x):
        def f(y):
            s = solve_reynolds(mesh, y[:2], y[2:], W / 2, R, L, C, MU, cavitation=model, **kw)
            return s.force, s.result
        J, res = jax.jacfwd(f, has_aux=True)(x)
        return f(x)[0], J, res
    return jax.jit(jax.vmap(one))


def test_short_bearing_limit_within_one_percent_of_ocvirk():
    """L/D = 0.1, mesh 180 x 8 (half length): force, K = -dF/dd and C = -dF/dv within 1 % of the closed-form
    short-bearing film (measured 0.23 %, 0.44 %, 0.39 % at eps 0.3) for eps 0.2-0.5 at three angles."""
    L = 0.1 * 2 * R
    mesh = film_mesh(plain_pads(), 180, 8)
    eps = np.array([0.2, 0.35, 0.5])
    ang = np.array([0.3, 2.0, -1.2])
    X = np.stack([eps * C * np.cos(ang), eps * C * np.sin(ang), 0 * eps, 0 * eps], 1)
    F, J, res = _force_and_jac(mesh, L)(jnp.asarray(X))
    assert np.all(np.asarray(res) == 0)
    for k in range(len(eps)):
        d, v = jnp.asarray(X[k, :2]), jnp.zeros(2)
        Fs = short_film_force(d, v, W / 2, R, L, C, MU)
        Js = jnp.concatenate([jax.jacfwd(short_film_force, 0)(d, v, W / 2, R, L, C, MU),
                              jax.jacfwd(short_film_force, 1)(d, v, W / 2, R, L, C, MU)], axis=1)
        assert np.linalg.norm(F[k] - Fs) < 0.01 * np.linalg.norm(Fs)
        Jk, Js = np.asarray(J[k]), np.asarray(Js)
        for sl in (slice(0, 2), slice(2, 4)):          # stiffness and damping blocks
            assert np.abs(Jk[:, sl] - Js[:, sl]).max() < 0.01 * np.abs(Js[:, sl]).max()


@pytest.mark.slow
def test_long_bearing_limit_and_mesh_convergence_order():
    """Full film (no cavitation) at L/D = 40: the mid-plane pressure equals Sommerfeld's long-bearing solution
    p = 6 mu U R eps sin(t)(2 + eps cos t) / (c^2 (2 + eps^2)(1 + eps cos t)^2), U = 2 R omega_bar, within 1 % of
    its peak; at L/D = 1 the force converges at an observed order >= 1.8 (second-order scheme) on meshes
    16x2, 32x4, 64x8. Slow: four meshes, four compiled programs."""
    eps = 0.5
    d = jnp.array([eps * C, 0.0])              # h = c (1 - eps cos theta): thickest at theta = pi
    mesh = film_mesh(plain_pads(), 96, 8)
    s = solve_reynolds(mesh, d, jnp.zeros(2), W / 2, R, 40 * 2 * R, C, MU, cavitation="full_film")
    t = np.asarray(mesh.theta) - np.pi          # angle from the thickest film, h = c (1 + eps cos t)
    U = 2 * R * W / 2
    p_ref = 6 * MU * U * R * eps * np.sin(t) * (2 + eps * np.cos(t)) / (C**2 * (2 + eps**2) * (1 + eps * np.cos(t)) ** 2)
    p_mid = np.asarray(s.pressure[:, 0])
    assert np.abs(p_mid - p_ref).max() < 0.01 * np.abs(p_ref).max()
    F = []
    for nt, nz in ((16, 2), (32, 4), (64, 8)):
        m = film_mesh(plain_pads(), nt, nz)
        F.append(np.asarray(solve_reynolds(m, d, jnp.zeros(2), W / 2, R, 2 * R, C, MU, cavitation="full_film").force))
    order = math.log2(np.linalg.norm(F[0] - F[1]) / np.linalg.norm(F[1] - F[2]))
    assert order >= 1.8


def test_cyclic_block_solver_equals_dense_lu():
    """Random block-diagonally dominant periodic system (N = 7 blocks of 3): equals numpy's dense solve to 1e-12."""
    rng = np.random.default_rng(0)
    N, m = 7, 3
    a, c, r = rng.normal(size=(N, m)), rng.normal(size=(N, m)), rng.normal(size=(N, m))
    D = rng.normal(size=(N, m, m)) + 8 * np.eye(m)
    A = np.zeros((N * m, N * m))
    for i in range(N):
        A[i * m:(i + 1) * m, i * m:(i + 1) * m] = D[i]
        A[i * m:(i + 1) * m, ((i - 1) % N) * m:((i - 1) % N + 1) * m] += np.diag(a[i])
        A[i * m:(i + 1) * m, ((i + 1) % N) * m:((i + 1) % N + 1) * m] += np.diag(c[i])
    x = np.asarray(cyclic_block_solve(jnp.asarray(a), jnp.asarray(D), jnp.asarray(c), jnp.asarray(r)))
    np.testing.assert_allclose(x.ravel(), np.linalg.solve(A, r.ravel()), rtol=0, atol=1e-12)


def test_derivatives_are_implicit_and_match_central_differences():
    """Two-axial-groove bearing, L/D = 0.8, eps 0.6 (cavitated, Swift-Stieber): d F / d(d, v) and the gradient of
    F_y with respect to clearance, length, viscosity and supply pressure agree with central differences (1e-6)."""
    pads = axial_groove_pads(2, math.radians(20.0))

    def Fy(x, p):
        mesh = film_mesh(pads, 36, 4, supply_pressure=p[3])
        return solve_reynolds(mesh, x[:2], x[2:], W / 2, R, p[1], p[0], p[2]).force

    x0 = jnp.array([0.3 * C, -0.52 * C, 1e-4 * W * C, -2e-4 * W * C])
    p0 = jnp.array([C, 0.8 * 2 * R, MU, 2e4])
    f = jax.jit(Fy)
    Jx = np.asarray(jax.jit(jax.jacfwd(Fy, 0))(x0, p0))
    Jp = np.asarray(jax.jit(jax.jacrev(lambda p: Fy(x0, p)[1]))(p0))
    for k in range(4):
        h = 1e-6 * (C if k < 2 else W * C)
        e = jnp.zeros(4).at[k].set(h)
        fd = (np.asarray(f(x0 + e, p0)) - np.asarray(f(x0 - e, p0))) / (2 * h)
        assert np.abs(Jx[:, k] - fd).max() < 1e-6 * np.abs(Jx).max(axis=1).max()
        hp = 1e-6 * float(p0[k])
        ep = jnp.zeros(4).at[k].set(hp)
        fdp = (float(f(x0, p0 + ep)[1]) - float(f(x0, p0 - ep)[1])) / (2 * hp)
        assert Jp[k] == pytest.approx(fdp, rel=1e-6, abs=1e-9 * abs(float(f(x0, p0)[1])) / float(p0[k]))


def _slider(N, a, p_s, h0=1e-4):
    """1-D cosine slider h = h0 (1 + a cos(2 pi x / Lx)) on a periodic mesh: cell 0 a feed groove at p_s (held at
    both ends of the film), axial length 1e8 x Lx (no side flow)."""
    dth = 2 * math.pi / N
    Lx = (N - 1) * dth
    th = (np.arange(N) + 0.5) * dth
    xc, xf = th - dth, th - 0.5 * dth
    hx = lambda x: h0 * (1 + a * np.cos(2 * np.pi * x / Lx))     # noqa: E731
    fixed = np.zeros(N)
    fixed[0] = 1.0
    mesh = FilmMesh(n_theta=N, n_z=1, theta=jnp.asarray(th), h0=jnp.asarray(hx(xc) / h0)[:, None],
                    h0_face=jnp.asarray(hx(xf) / h0)[:, None], h0_zface=jnp.asarray(hx(xc) / h0)[:, None],
                    fixed=jnp.asarray(fixed), p_fixed=jnp.asarray(fixed * p_s))
    return mesh, Lx, xc, xf, hx


def test_jfo_slider_fronts_pressure_and_mass_balance_match_quadrature():
    """Mass-conserving cavitation on a 1-D cosine slider fed at both ends (a = 0.5, p_s = 0.02 x 6 mu U Lx / h0^2,
    400 cells): rupture (p = p' = 0) and reformation (flux balance) fronts from an independent quadrature within
    1 % of Lx, pressures within 1 % of the peak, inflow = outflow to 1e-10; with p_s = 0 (no reformation)
    Swift-Stieber and JFO pressures agree (1 % of the peak) while with p_s > 0 Swift-Stieber, which loses mass,
    reforms early."""
    N, a, mu, wbar, h0 = 401, 0.5, 0.01, 1.0, 1e-4
    U = wbar                                   # mean surface speed, R = 1
    for p_frac in (0.0, 0.02):
        mesh, Lx, xc, xf, hx = _slider(N, a, 0.0, h0)
        p_s = p_frac * 6 * mu * U * Lx / h0**2
        mesh = mesh.replace(p_fixed=mesh.fixed * p_s)
        sol = {m: solve_reynolds(mesh, jnp.zeros(2), jnp.zeros(2), wbar, 1.0, 1e8 * Lx, h0, mu, cavitation=m,
                                 max_iter=120) for m in ("swift_stieber", "jfo")}
        assert all(int(s.result) == 0 for s in sol.values())

        def p_full(x, q, x0, p0):
            return p0 + quad(lambda s: 12 * mu * (U * hx(s) - q) / hx(s) ** 3, x0, x, epsabs=0, epsrel=1e-11,
                             limit=200)[0]

        xr = brentq(lambda x: p_full(x, U * hx(x), 0.0, p_s), 0.5 * Lx + 1e-9, 0.999 * Lx)
        q = U * hx(xr)
        xfr = brentq(lambda x: p_full(Lx, q, x, 0.0) - p_s, xr, Lx * (1 - 1e-9)) if p_s > 0 else Lx
        s = sol["jfo"]
        cav = np.flatnonzero(np.asarray(s.cavitated[:, 0]))
        assert abs((xc[cav[0]] - 0.5 * (xc[1] - xc[0])) - xr) < 0.01 * Lx
        assert abs((xc[cav[-1]] + 0.5 * (xc[1] - xc[0])) - xfr) < 0.01 * Lx
        pq = np.array([p_full(x, q, 0.0, p_s) if x < xr else (0.0 if x < xfr else p_full(x, q, xfr, 0.0))
                       for x in xc[1:]])
        p = np.asarray(s.pressure[:, 0])
        assert np.abs(p[1:] - pq).max() < 0.01 * pq.max()
        # flux through the two faces of the feed cell (mean velocity U, film fraction upwind = the feed's 1 / the last cell's)
        dx = xc[2] - xc[1]
        phi = np.asarray(s.fraction[:, 0])
        h_in, h_out = hx(0.0), hx(Lx)
        q_in = U * h_in - h_in**3 / (12 * mu) * (p[1] - p_s) / (dx / 2)
        q_out = U * phi[-1] * h_out - h_out**3 / (12 * mu) * (p_s - p[-1]) / (dx / 2)
        assert abs(q_in - q_out) < 1e-10 * q_in
        p_ss = np.asarray(sol["swift_stieber"].pressure[:, 0])
        if p_s == 0:
            assert np.abs(p_ss - p).max() < 0.01 * p.max()
        else:
            cav_ss = np.flatnonzero(np.asarray(sol["swift_stieber"].cavitated[:, 0]))
            assert xc[cav_ss[-1]] < xfr - 0.05 * Lx


def test_pressure_field_plot_draws_the_data():
    """plot_film_pressure mirrors the half bearing, hatches the cavitated cells and draws the mid-plane profile."""
    from rotorjax.plot import plot_film_pressure
    th = (np.arange(12) + 0.5) * 2 * np.pi / 12
    p = np.outer(np.maximum(np.sin(th), 0.0), [1.0, 0.5]) * 1e6
    ax, ax2 = plot_film_pressure(th, p, 0.05, cavitated=p <= 0)
    line = [ln for ln in ax2.get_lines() if ln.get_gid() == "midplane"][0]
    np.testing.assert_allclose(line.get_ydata(), p[:, 0] * 1e-6)
    with pytest.raises(ValueError, match="unit"):
        plot_film_pressure(th, p, 0.05, unit="bar")


def test_second_derivatives_of_the_coefficients_match_central_differences():
    """d K / d(clearance, length, viscosity) of a two-axial-groove bearing (24 x 3 mesh, eps 0.58, whirling): the
    implicit JVP rule is itself differentiable, so forward-over-forward derivatives of the stiffness and damping equal
    central differences of them (1e-7 of the largest; measured 4e-10; reverse over forward measured the same, left
    out of the default suite for its compile time)."""
    def K(x, p):
        mesh = film_mesh(axial_groove_pads(2, math.radians(20.0)), 24, 3)
        return jax.jacfwd(lambda y: solve_reynolds(mesh, y[:2], y[2:], W / 2, R, p[1], p[0], p[2]).force)(x)

    x0 = jnp.array([0.3 * C, -0.5 * C, 1e-3 * W * C, -2e-3 * W * C])
    p0 = jnp.array([C, R, MU])
    Jf = np.asarray(jax.jit(jax.jacfwd(K, 1))(x0, p0))
    f = jax.jit(K)
    for k in range(3):
        h = 1e-6 * float(p0[k])
        e = jnp.zeros(3).at[k].set(h)
        fd = (np.asarray(f(x0, p0 + e)) - np.asarray(f(x0, p0 - e))) / (2 * h)
        assert np.abs(Jf[..., k] - fd).max() < 1e-7 * np.abs(fd).max()
