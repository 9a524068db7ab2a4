"""Persistent compilation cache set up by ``import rotorjax`` (rotorjax._config.enable_compilation_cache)."""
import jax
import pytest

from rotorjax import _config


@pytest.fixture
def no_cache_dir(monkeypatch):
    """JAX's cache settings as if nothing had set them; restored afterwards."""
    saved = (jax.config.jax_compilation_cache_dir, jax.config.jax_persistent_cache_min_compile_time_secs)
    jax.config.update("jax_compilation_cache_dir", None)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
    monkeypatch.delenv("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", raising=False)
    yield
    jax.config.update("jax_compilation_cache_dir", saved[0])
    jax.config.update("jax_persistent_cache_min_compile_time_secs", saved[1])


def test_cache_folder_from_the_environment(no_cache_dir, monkeypatch, tmp_path):
    """ROTORJAX_CACHE_DIR sets the folder (created) and the 0.2 s threshold; empty turns the cache off; without
    it the user's cache folder ($XDG_CACHE_HOME/rotorjax/xla) is used."""
    monkeypatch.setenv("ROTORJAX_CACHE_DIR", str(tmp_path / "xla"))
    assert _config.enable_compilation_cache() == str(tmp_path / "xla")
    assert (tmp_path / "xla").is_dir()
    assert jax.config.jax_compilation_cache_dir == str(tmp_path / "xla")
    assert jax.config.jax_persistent_cache_min_compile_time_secs == _config.CACHE_MIN_COMPILE_SECS

    jax.config.update("jax_compilation_cache_dir", None)
    monkeypatch.setenv("ROTORJAX_CACHE_DIR", "")
    assert _config.enable_compilation_cache() is None
    assert jax.config.jax_compilation_cache_dir is None

    monkeypatch.delenv("ROTORJAX_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "home-cache"))
    assert _config.cache_dir() == str(tmp_path / "home-cache" / "rotorjax" / "xla")


def test_a_folder_the_user_chose_is_kept(no_cache_dir, monkeypatch, tmp_path):
    """A jax_compilation_cache_dir set before (by the user or $JAX_COMPILATION_CACHE_DIR) and a threshold the
    user changed are left alone."""
    jax.config.update("jax_compilation_cache_dir", str(tmp_path / "mine"))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 3.0)
    monkeypatch.setenv("ROTORJAX_CACHE_DIR", str(tmp_path / "other"))
    assert _config.enable_compilation_cache() == str(tmp_path / "mine")
    assert jax.config.jax_compilation_cache_dir == str(tmp_path / "mine")
    assert jax.config.jax_persistent_cache_min_compile_time_secs == 3.0
    assert not (tmp_path / "other").exists()

    jax.config.update("jax_compilation_cache_dir", None)
    assert _config.enable_compilation_cache() == str(tmp_path / "other")
    assert jax.config.jax_persistent_cache_min_compile_time_secs == 3.0      # not JAX's default: the user's


_POOL_SCRIPT = """
import os, sys
import rotorjax
import jax, jax.numpy as jnp
cpus = len(os.sched_getaffinity(0))
def f(A, b):
    x = jax.vmap(jnp.linalg.solve)(A, b)
    y = jax.vmap(jnp.linalg.solve)(A + jnp.eye(A.shape[-1]), b)
    return jnp.sum(x ** 2) + jnp.sum(jnp.sin(y))
g = jax.jit(jax.value_and_grad(f))
A = jax.random.normal(jax.random.key(0), (256, 20, 20)) + 5 * jnp.eye(20)
b = jnp.ones((256, 20))
for i in range(int(sys.argv[1])):
    g(A * (1 + 1e-3 * i), b)[0].block_until_ready()
threads = {len(os.sched_getaffinity(int(t))) for t in os.listdir("/proc/self/task")}
print("POOL_OK", cpus, min(threads))
"""


@pytest.mark.skipif(not hasattr(__import__("os"), "sched_setaffinity") or _config._jaxlib_version() >= (0, 11, 2),
                    reason="the one-thread pool is only installed for jaxlib < 0.11.2 on Linux")
def test_batched_lapack_in_a_gradient_program_does_not_deadlock():
    """Two vmapped solves in one value_and_grad program, 200 calls: on 2 CPUs with XLA's default pool this hangs
    (jaxlib 0.10's LAPACK kernels wait on the pool for their own chunks); with the one-thread pool that
    ``import rotorjax`` installs it finishes in seconds, and every thread of the process (XLA's own included,
    started while the process was pinned) keeps all its CPUs: two such processes run in parallel (14.3 s
    each, against 27.5 s when XLA's threads stayed on one CPU)."""
    import os
    import subprocess
    import sys
    env = {k: v for k, v in os.environ.items() if k != "ROTORJAX_XLA_POOL"}
    env["XLA_FLAGS"] = " ".join(t for t in env.get("XLA_FLAGS", "").split()
                                if not t.startswith("--xla_force_host_platform_device_count"))
    out = subprocess.run([sys.executable, "-c", _POOL_SCRIPT, "200"], capture_output=True, text=True, timeout=300,
                         env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    before, after = out.stdout.split("POOL_OK")[1].split()
    assert before == after == str(len(os.sched_getaffinity(0)))
    assert _config.avoid_lapack_pool_deadlock() is False          # installed once, backend running: no-op


def test_fast_compile_jit_options_and_results(monkeypatch):
    """The options of a top-level call; an option ``$XLA_FLAGS`` names is left to the flag; the results equal
    plain ``jax.jit`` at top level, inside an outer ``jit`` and under ``grad``."""
    import jax.numpy as jnp

    def f(x):
        return jnp.sin(x) * jnp.sum(x ** 2)

    monkeypatch.setenv("XLA_FLAGS", "--xla_cpu_use_fusion_emitters=false")
    g = _config.fast_compile_jit(f)
    assert g.compiler_options == {"xla_backend_optimization_level": 1}
    assert _config.fast_compile_jit(f, run_once=True).compiler_options == {"xla_backend_optimization_level": 0}
    monkeypatch.setenv("XLA_FLAGS", "")
    assert _config.fast_compile_jit(f).compiler_options == _config.CPU_COMPILE_OPTIONS
    monkeypatch.setenv("XLA_FLAGS", "--xla_backend_optimization_level=3 --xla_cpu_use_fusion_emitters=true")
    assert _config.fast_compile_jit(f, run_once=True).compiler_options == {}

    x = jnp.linspace(0.1, 1.0, 7)
    ref = jax.jit(f)(x)
    # LLVM's level may change the machine code of sin (vectorised or not): round-off, not bitwise
    assert jnp.allclose(g(x), ref, rtol=1e-14, atol=0)
    assert jnp.allclose(jax.jit(lambda v: g(v))(x), ref, rtol=1e-14, atol=0)
    assert jnp.allclose(jax.grad(lambda v: g(v).sum())(x), jax.grad(lambda v: f(v).sum())(x), rtol=1e-14)
