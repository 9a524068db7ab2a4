"""The result-code model (rotorjax._results): names, messages, worst-of-batch, throw= behaviour."""
import warnings

import numpy as np
import jax
import jax.numpy as jnp
import pytest

from rotorjax._results import RESULTS, ResultError, ResultWarning, check_result, message, worst


def test_codes_are_unique_and_named():
    codes = [c for c, _ in RESULTS]
    assert codes == sorted(set(codes)) and codes[0] == RESULTS.successful == 0
    assert RESULTS.name(RESULTS.clearance_exceeded) == "clearance_exceeded"
    assert "clearance" in message(RESULTS.clearance_exceeded)


def test_worst_ranks_errors_above_warnings():
    assert int(worst(jnp.array([0, 0]))) == 0
    assert int(worst(jnp.array([0, RESULTS.inaccurate_step, 0]))) == RESULTS.inaccurate_step
    assert int(worst(jnp.array([RESULTS.inaccurate_step, RESULTS.diverged]))) == RESULTS.diverged
    assert int(worst(jnp.array([RESULTS.singular, RESULTS.diverged]))) == RESULTS.diverged
    # traceable, and under vmap
    assert int(jax.jit(worst)(jnp.array([0, 4]))) == 4
    np.testing.assert_array_equal(jax.vmap(worst)(jnp.array([[0, 4], [8, 0]])), [4, 8])


def test_check_result_raises_with_where_and_when():
    assert check_result(0, "x") == 0
    with pytest.raises(ResultError, match=r"transient: .*clearance.*code 3.*t = 0.5 s") as e:
        check_result(np.array(3), "transient", when="t = 0.5 s")
    assert e.value.code == 3
    with pytest.raises(ResultError, match="batch element 2"):
        check_result(np.array([0, 0, 2, 4]), "sweep")
    check_result(np.array(2), "x", throw=False)        # no effect
    with pytest.warns(ResultWarning, match="time step"):
        check_result(RESULTS.inaccurate_step, "transient")


def test_check_result_ignores_tracers():
    @jax.jit
    def f(c):
        return check_result(c, "inside jit")
    assert int(f(jnp.int32(2))) == 2
