"""Test configuration: single-threaded BLAS (see DEVELOPERS notes) and float64."""
import ctypes
import ctypes.util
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
# LLVM at -O0 for the suite's programs: XLA's own HLO passes and the floating-point semantics (no fast-math)
# are unchanged, only the machine-code optimisation is skipped. The suite is compilation-bound: the
# default-exact and design tests 154 -> 87 s on 2 workers (the compiled code of a large refined Campbell runs
# about 3x slower, which no test here notices). The library, the CLI and the benchmarks compile at level 1
# (rotorjax._config.CPU_COMPILE_OPTIONS; the flag here overrides it); ROTORJAX_TEST_XLA_OPT=default runs the
# suite at the library's levels.
if os.environ.get("ROTORJAX_TEST_XLA_OPT", "0") != "default" \
        and "xla_backend_optimization_level" not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = (os.environ["XLA_FLAGS"] + " --xla_backend_optimization_level=0").strip()

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

# compiled XLA programs are kept on disk between test runs (and shared with the CLI): `import rotorjax` turns
# the persistent cache on (rotorjax._config.enable_compilation_cache); ROTORJAX_CACHE_DIR= (empty) turns it off.
import rotorjax  # noqa: E402,F401


#: clear JAX's in-memory compiled programs after a test only above these (see below)
_MAX_MAPPINGS = 30_000
_MAX_RSS_BYTES = 1_400_000_000


def _mappings_and_rss():
    """(memory mappings, resident bytes) of this process; (0, 0) where /proc is not there."""
    try:
        with open("/proc/self/maps") as f:
            maps = sum(1 for _ in f)
        with open("/proc/self/statm") as f:
            rss = int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return 0, 0
    return maps, rss


def _return_freed_memory():
    """glibc's ``malloc_trim(0)``: hand the heap pages that ``free`` kept back to the system (elsewhere a no-op).

    XLA's executables are allocated from many threads' arenas; freed, their pages stay resident until trimmed
    (measured after tests/test_modal.py alone: 1,282 MB resident, 1,257 MB after ``jax.clear_caches``, 411 MB
    after the trim)."""
    try:
        ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):      # not glibc (macOS, musl without the symbol)
        pass


@pytest.fixture(autouse=True)
def _release_compiled_programs():
    """Drop JAX's in-memory compiled programs after a test when the process holds too many.

    Every XLA CPU executable keeps its own memory mappings and its code for as long as a jit cache holds it;
    the whole suite in one process compiles enough programs to pass the kernel's limit of 65,530 mappings per
    process (measured: 30,000 mappings a quarter of the way through), after which XLA crashes (an abort or a
    segmentation fault inside the compilation cache), and each pytest-xdist worker grew to 2.3 GB resident.
    Clearing after every module made later modules recompile the programs they share with earlier ones (the
    same example rotors, the same analyses), so the caches are cleared only above ``_MAX_MAPPINGS`` mappings
    or ``_MAX_RSS_BYTES`` resident memory, checked after every test (one test adds at most about 0.4 GB), and
    the freed memory is handed back to the system.
    """
    yield
    maps, rss = _mappings_and_rss()
    if maps > _MAX_MAPPINGS or rss > _MAX_RSS_BYTES:
        jax.clear_caches()
        gc.collect()
        _return_freed_memory()


@pytest.fixture(autouse=True)
def _close_figures():
    """Close every matplotlib figure a test opened (only if pyplot was imported)."""
    yield
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long-running test, excluded by default (run with -m slow)")
