"""Test configuration: single-threaded BLAS (see DEVELOPERS notes) and float64."""
import gc
import os
import sys

import pytest

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
# XLA:CPU's classic fusion emitters: the suite is mostly compilation, and they compile rotorjax's many small
# fusions about 2x faster (rotorjax._config.CPU_COMPILE_OPTIONS); set before JAX starts its backend
if "xla_cpu_use_fusion_emitters" not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "") + " --xla_cpu_use_fusion_emitters=false").strip()

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

# compiled XLA programs are kept on disk between test runs (and shared with the CLI): `import rotorjax` turns
# the persistent cache on (rotorjax._config.enable_compilation_cache); ROTORJAX_CACHE_DIR= (empty) turns it off.
import rotorjax  # noqa: E402,F401


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """Drop JAX's in-memory compiled programs after each test module.

    Every XLA CPU executable keeps its own memory mappings for as long as a jit cache holds it; the whole
    suite in one process compiles enough programs to pass the kernel's limit of 65,530 mappings per process
    (measured: 30,000 mappings a quarter of the way through), after which XLA crashes (an abort or a
    segmentation fault inside the compilation cache). The persistent cache on disk is kept, so a module's
    programs that another module needs again are reloaded, not recompiled.
    """
    yield
    jax.clear_caches()
    gc.collect()


@pytest.fixture(autouse=True)
def _close_figures():
    """Close every matplotlib figure a test opened (only if pyplot was imported)."""
    yield
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long-running test, excluded by default (run with -m slow)")
