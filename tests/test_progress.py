"""Progress meters (rotorjax.progress): silent by default with nothing traced, reports from inside
lax.scan when on, host-side reports of the optimisation/identification loops."""
import io
import contextlib

import numpy as np
import jax
import jax.numpy as jnp
import pytest

from rotorjax.analysis.time.transient import transient
from rotorjax import Forcing, InitialState
from rotorjax.progress import NoProgress, TextProgress, TqdmProgress, as_progress

from helpers import compressor

R = compressor(4, cxx=2000.0)
T = np.linspace(0.0, 0.05, 41)


def _jaxpr_text(progress):
    # concrete inputs: a traced q0 would add the run-time input check of traced values
    # (rotorjax._validate.error_if, one debug callback outside the scan), which is not the meter's
    f = lambda: transient(R, T, speed=300.0, progress=progress,
                          initial=InitialState(q=jnp.zeros(R.n_dof))).q      # noqa: E731
    return str(jax.make_jaxpr(f)())


def test_no_progress_traces_no_callback_and_text_progress_does():
    # traced through make_jaxpr, transient's input checks of the (now traced) inputs are run-time checks
    # (rotorjax._validate.error_if: debug callbacks outside the scan); the meter adds its own only when on
    off = _jaxpr_text(None)
    assert off == _jaxpr_text(NoProgress())          # the default is NoProgress: the same program
    on = _jaxpr_text(TextProgress(updates=4))
    assert on.count("debug_callback") > off.count("debug_callback")


def test_text_progress_reports_from_inside_the_scan_and_results_are_unchanged():
    ref = transient(R, T, speed=300.0, forcing=Forcing(unbalances=[(2, 1e-4, 0.0)]))
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        res = transient(R, T, speed=300.0, progress=TextProgress(updates=4),
                        forcing=Forcing(unbalances=[(2, 1e-4, 0.0)]))
    text = err.getvalue()
    # 40 output intervals, stride 10: reports at 10, 20, 30, 40 (order of debug callbacks is not guaranteed)
    reported = sorted(int(s.split()[0].split("/")[0]) for s in text.split("%")[1:])
    assert reported == [10, 20, 30, 40], text
    assert "40/40" in text and text.endswith("\n")
    np.testing.assert_array_equal(np.asarray(res.q), np.asarray(ref.q))


def test_tqdm_progress_and_host_updates_with_loss_and_gradient_norm():
    pytest.importorskip("tqdm")
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        with TqdmProgress().start(3, "fit") as bar:
            for k in range(1, 4):
                bar.set(k, loss=1.0 / k, grad_norm=0.5 / k)
    out = err.getvalue()
    assert "fit" in out and "3/3" in out and "loss" in out and "grad_norm" in out


def test_as_progress_and_bad_values():
    assert as_progress(None) == NoProgress() and as_progress(False) == NoProgress()
    assert isinstance(as_progress(True), TextProgress) and isinstance(as_progress("tqdm"), TqdmProgress)
    assert hash(TextProgress()) == hash(TextProgress())      # static jit argument: no recompile per instance
    with pytest.raises(ValueError, match="progress"):
        as_progress("loud")
    with NoProgress().start(5) as bar:                        # a no-op handle
        bar.set(3, loss=1.0)


def test_least_squares_reports_loss_and_gradient_norm_per_iteration():
    from rotorjax.design.identify import solve_least_squares
    A = jnp.asarray([[2.0, 0.0], [1.0, 3.0], [0.0, 1.0]])
    b = jnp.asarray([1.0, 2.0, 3.0])
    res = jax.jit(lambda x: jnp.tanh(A @ x) - 0.5 * b / 3.0)
    jac = jax.jit(jax.jacfwd(res))
    calls = []

    class Recorder(TextProgress):
        def _show(self, h):
            calls.append((h.n, dict(h.info)))

    x, r, cost, it, code = solve_least_squares(res, jac, None, jnp.zeros(2), "lm", 20, None, 1e-14, "fit",
                                               progress=Recorder())
    assert it >= 2 and len(calls) == it + 1 and code == 0
    assert [c[0] for c in calls] == list(range(it)) + [it]
    losses = [c[1]["loss"] for c in calls]
    assert all(a > b for a, b in zip(losses, losses[1:]))        # LM accepts only decreasing steps
    r0 = res(jnp.zeros(2))
    assert losses[0] == pytest.approx(0.5 * float(r0 @ r0))
    assert calls[0][1]["grad_norm"] == pytest.approx(float(jnp.linalg.norm(jac(jnp.zeros(2)).T @ r0)))
    assert losses[-1] == pytest.approx(cost)


def test_bifurcation_sweep_reports_one_bar_over_its_revolutions():
    from rotorjax.signal import bifurcation
    kw = dict(n_rev=4, n_keep=2, steps_per_rev=8, forcing=Forcing(unbalances=[(2, 1e-4, 0.0)]),
              initial=InitialState(q=np.zeros(R.n_dof)))
    ref = bifurcation(R, [250.0, 300.0], [(2, "x")], **kw)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        res = bifurcation(R, [250.0, 300.0], [(2, "x")], progress=TextProgress(updates=4), **kw)
    text = err.getvalue()
    assert "bifurcation" in text and "4/4" in text and text.endswith("\n"), text
    np.testing.assert_array_equal(np.asarray(res["samples"]), np.asarray(ref["samples"]))
