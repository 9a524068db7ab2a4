"""The one eigenvalue-crossing root (rotorjax.analysis.linear.crossing) on closed forms: the bracket rescues
Newton where it diverges, a zero slope keeps the iterate instead of NaN, and the implicit derivative of a
crossing equals the closed form (grad and jvp) while the primal loop is never differentiated."""
import dataclasses
import functools

import numpy as np
import jax
import jax.numpy as jnp
import pytest

from rotorjax.analysis.linear.crossing import crossing_root, newton, root_result
from rotorjax.linalg import eigenvalue_slope


def _atan(s, aux):
    return jnp.arctan(s - 1.0), 1.0 / (1.0 + (s - 1.0) ** 2), aux


def test_bracket_rescues_newton_where_it_diverges():
    # plain Newton on atan(s - 1) from s = 9 overshoots and diverges (|s - 1| > 1.39); in [-10, 10] it converges
    s_free, _ = newton(_atan, jnp.asarray(9.0), (), 8)
    assert not abs(float(s_free) - 1.0) < 1.0
    lo, hi = jnp.asarray(-10.0), jnp.asarray(10.0)
    s, _ = newton(_atan, jnp.asarray(9.0), (), 60, bracket=(lo, hi, jnp.arctan(lo - 1.0)), tol=1e-14)
    assert float(s) == pytest.approx(1.0, abs=1e-13)
    # fixed number of steps (tol None) reaches the same root
    s12, _ = newton(_atan, jnp.asarray(9.0), (), 40, bracket=(lo, hi, jnp.arctan(lo - 1.0)))
    assert float(s12) == pytest.approx(1.0, abs=1e-13)


def test_zero_slope_keeps_the_iterate():
    flat = lambda s, aux: (s ** 2 + 1.0, 2.0 * s, aux)          # no root; slope 0 at s = 0
    s, _ = newton(flat, jnp.asarray(0.0), (), 5)
    assert float(s) == 0.0
    assert int(root_result(s, jnp.asarray(1.0 + 0j), 1.0, 0.0, 0.0)) != 0


def _matrix(theta, s):
    # x'' + (theta^2 - s) x' + k x = 0: Re(lambda) = (s - theta^2) / 2 (underdamped), crossing at s* = theta^2
    return jnp.array([[0.0, 1.0], [-4.0e4, s - theta ** 2]])


def _solve(theta, guess):
    def evaluate(s, lam):
        A, dA = jax.jvp(lambda t: _matrix(theta, t), (s,), (jnp.ones_like(s),))
        w, V = jnp.linalg.eig(A)
        j = jnp.argmax(jnp.imag(w))
        return jnp.real(w[j]), jnp.real(eigenvalue_slope(V, dA, j)), w[j]

    return newton(evaluate, guess, jnp.zeros((), complex), 10)


def test_implicit_derivative_of_a_crossing_matches_the_closed_form():
    root = functools.partial(crossing_root, _solve, _matrix, 1.0, 0.0, 0.0)
    th = jnp.asarray(3.0)
    s, lam = root(th, jnp.asarray(8.0))
    assert float(s) == pytest.approx(9.0, rel=1e-13)
    assert complex(lam) == pytest.approx(200j, rel=1e-12)
    assert float(jax.grad(lambda t: root(t, jnp.asarray(8.0))[0])(th)) == pytest.approx(6.0, rel=1e-12)
    # the eigenvalue at the root, sqrt(k - (s - theta^2)^2 / 4) i, does not move with theta along the crossing
    _, dlam = jax.jvp(lambda t: root(t, jnp.asarray(8.0))[1], (th,), (jnp.ones_like(th),))
    assert abs(complex(dlam)) < 1e-9
    # vmapped over designs equals the loop
    ths = jnp.asarray([2.0, 3.0, 4.0])
    np.testing.assert_allclose(jax.vmap(lambda t: root(t, t ** 2 - 1.0)[0])(ths), np.asarray(ths) ** 2, rtol=1e-13)


def test_critical_speeds_and_threshold_carry_the_root_result_code():
    """Every refined crossing reports its root's RESULTS code (successful here), as does the threshold."""
    from helpers import compressor
    import rotorjax as rj
    from rotorjax._results import RESULTS
    r = compressor(6, cxx=100.0, kxy=2e4, kyx=-2e4)
    c = rj.campbell(r, np.linspace(0.0, 3000.0, 31), 6)
    cs = rj.critical_speeds(r, c)
    assert cs and all(x.result == RESULTS.successful for x in cs)
    t = rj.stability_threshold(r, None, 6, campbell_result=c)
    assert t.status == "threshold" and t.root_result == RESULTS.successful and t.result == RESULTS.successful
    bad = dataclasses.replace(t, root_result=int(RESULTS.max_iterations_reached))
    assert bad.result == RESULTS.max_iterations_reached
