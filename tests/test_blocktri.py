"""Block-tridiagonal LU (rotorjax._blocktri) against dense numpy solves."""
import numpy as np
import jax
import jax.numpy as jnp
import pytest

from rotorjax import _blocktri as bd


def _pattern(n, wide=True):
    P = np.zeros((n, n), bool)
    for i in range(0, n - 4, 4):
        P[i:i + 8, i:i + 8] = True
    if wide:                                  # a far coupling (inter-shaft bearing): RCM must absorb it
        P[1, n - 2] = P[n - 2, 1] = True
    return P


@pytest.mark.parametrize("wide", [False, True])
def test_block_tridiagonal_solve_matches_dense(wide):
    n = 24
    rng = np.random.default_rng(1)
    P = _pattern(n, wide)
    lay = bd.layout(P)
    assert lay.b * lay.nb >= n and lay.b <= 12
    A = np.where(P | P.T, rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n)), 0) + 4 * np.eye(n)
    blocks = bd.to_blocks(jnp.asarray(A), lay)
    np.testing.assert_array_equal(np.asarray(bd.from_blocks(*blocks, lay)), A)
    x = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    np.testing.assert_allclose(np.asarray(bd.matvec(blocks, jnp.asarray(x), lay)), A @ x, rtol=0, atol=1e-12)
    ref = np.linalg.solve(A, x)
    got = np.asarray(bd.solve(bd.factor(blocks), jnp.asarray(x), lay))
    assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(ref))
    refh = np.linalg.solve(A.conj().T, x)
    goth = np.asarray(bd.solve(bd.factor(bd.conj_transpose(blocks)), jnp.asarray(x), lay))
    assert np.max(np.abs(goth - refh)) <= 1e-12 * np.max(np.abs(refh))


def test_block_solve_vmaps_and_pivots():
    """A zero leading diagonal entry needs the partial pivoting inside the blocks; vmap equals a loop."""
    n = 24
    rng = np.random.default_rng(2)
    P = _pattern(n, False)
    lay = bd.layout(P)
    As = np.stack([np.where(P, rng.standard_normal((n, n)), 0) + 3 * np.eye(n) for _ in range(3)]).astype(complex)
    As[:, 0, 0] = 0.0
    xs = rng.standard_normal((3, n)) + 0j
    f = jax.jit(jax.vmap(lambda A, x: bd.solve(bd.factor(bd.to_blocks(A, lay)), x, lay)))
    got = np.asarray(f(jnp.asarray(As), jnp.asarray(xs)))
    for k in range(3):
        np.testing.assert_allclose(got[k], np.linalg.solve(As[k], xs[k]), rtol=1e-11, atol=1e-12)


def test_solve_once_matches_dense():
    n = 24
    rng = np.random.default_rng(3)
    P = _pattern(n, True)
    lay = bd.layout(P)
    A = np.where(P | P.T, rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n)), 0) + 6 * np.eye(n)
    x = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    ref = np.linalg.solve(A, x)
    for pivot in (False, True):
        got = np.asarray(bd.solve_once(bd.to_blocks(jnp.asarray(A), lay), jnp.asarray(x), lay, pivot=pivot))
        assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(ref))
