"""Floating-point policy.

rotorjax computes in float64 throughout: eigenvalue problems of rotor models are
ill-conditioned (stiff bearings beside soft shafts, gyroscopic splitting of
nearly repeated pairs) and float32 silently loses the answer.  Importing
:mod:`rotorjax` therefore switches JAX's ``jax_enable_x64`` flag on.  If a user
turns it off again afterwards, :func:`require_x64` (called by every analysis)
refuses with a clear error instead of computing in float32.

Compilation cache: importing :mod:`rotorjax` also turns on JAX's persistent
compilation cache (:func:`enable_compilation_cache`), so that compiled XLA
programs (most of the time of a first call) are reused by the next process.

XLA:CPU intra-op pool: importing :mod:`rotorjax` also makes JAX create its CPU
backend with a one-thread intra-op pool (:func:`avoid_lapack_pool_deadlock`):
jaxlib 0.10's batched LAPACK kernels wait on that pool for their own chunks and
deadlock once every pool thread waits (two at once on a 2-core machine).
"""
from __future__ import annotations

import os

import jax
from jax.core import Tracer  # type: ignore[attr-defined]

__all__ = ["require_x64", "enable_compilation_cache", "cache_dir", "CPU_COMPILE_OPTIONS", "fast_compile_jit",
           "use_fast_cpu_compile", "avoid_lapack_pool_deadlock"]

jax.config.update("jax_enable_x64", True)


def require_x64():
    """Raise ``RuntimeError`` if JAX's 64-bit mode has been switched off."""
    if not jax.config.read("jax_enable_x64"):
        raise RuntimeError(
            "rotorjax needs float64: jax_enable_x64 was switched off after importing "
            "rotorjax. Call jax.config.update('jax_enable_x64', True).")


# ------------------------------------------------------------------------------------- compilation cache
#: programs that took less than this to compile are not written to the cache (JAX's default is 1 s; the
#: campbell / critical-speed / transient programs of a small rotor compile in 0.2-2 s, and reading an entry
#: back costs a few milliseconds)
CACHE_MIN_COMPILE_SECS = 0.2


def cache_dir():
    """The folder of rotorjax's persistent XLA cache, or None when it is turned off.

    ``$ROTORJAX_CACHE_DIR`` when set (empty: off), otherwise ``rotorjax/xla`` in the user's cache folder
    (``$XDG_CACHE_HOME``, default ``~/.cache``).
    """
    path = os.environ.get("ROTORJAX_CACHE_DIR")
    if path is None:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        path = os.path.join(base, "rotorjax", "xla")
    return path or None


def enable_compilation_cache():
    """Turn on JAX's persistent compilation cache in :func:`cache_dir` (called when rotorjax is imported).

    Leaves JAX alone when the user chose a cache folder (``jax_compilation_cache_dir`` or
    ``$JAX_COMPILATION_CACHE_DIR``), when ``ROTORJAX_CACHE_DIR`` is empty, or when the folder cannot be
    created. Several processes may share the folder: entries are keyed by a hash of the program, compile
    options and JAX/XLA versions, written once, and an entry that cannot be read (e.g. one being written by
    another process) is recompiled with a warning, never used. Returns the folder in use, or None.
    """
    current = jax.config.jax_compilation_cache_dir  # type: ignore[attr-defined]
    if current:
        return current
    path = cache_dir()
    if path is None:
        return None
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        return None
    jax.config.update("jax_compilation_cache_dir", path)
    # 1.0 s is JAX's default threshold: left alone only when the user chose it (environment or config)
    if "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS" not in os.environ \
            and jax.config.jax_persistent_cache_min_compile_time_secs == 1.0:  # type: ignore[attr-defined]
        jax.config.update("jax_persistent_cache_min_compile_time_secs", CACHE_MIN_COMPILE_SECS)
    return path


enable_compilation_cache()


# ------------------------------------------------------------------------------------- XLA:CPU compile speed
#: XLA:CPU's MLIR fusion emitters compile the many small elementwise fusions of rotorjax's programs (force
#: elements, Newton iterations, mode tracking) several times slower than the classic emitters, with no gain in
#: run time for kernels this small. Measured on the 2-core machine (loaded, interleaved runs): first transient of
#: the 40-element SFD benchmark rotor 55 -> 28 s, the README main job 109 -> 67 s and 83 -> 50 s.
#: LLVM's optimisation level 1 instead of XLA's default 3: the programs' run time is LAPACK (eig, LU), banded
#: solves and scans whose loop bodies O3 does not speed up, while its machine-code passes are a third of the
#: compile. Measured on the quiet 2-core machine, first call compile at level 3 -> 1: the 28-DOF Campbell
#: 1.38 -> 0.79 s and its critical speeds 0.73 -> 0.43 s, unbalance response 0.93 -> 0.65 s; 100 elements
#: Campbell 4.9 -> 3.6 s. Run time unchanged within the noise (28 DOF 1.06 -> 0.99 ms/speed; 100 elements
#: 6.0 -> 5.7 ms/speed; a 5,000-step Newmark transient 0.170 -> 0.184 s full, 0.090 -> 0.087 s reduced),
#: except the 50-element unbalance response, 0.18 -> 0.20-0.22 ms/speed in two runs (100 elements unchanged).
#: No fast-math at any level: results agree to round-off (the benchmark rotors' dense-path Campbell, unbalance
#: response and critical speeds were bitwise equal, the refined 50-element Campbell within 7.5e-11 relative,
#: under its 1e-9 agreement with dense eig; an elementwise sin may differ in its last bits).
CPU_COMPILE_OPTIONS = {"xla_cpu_use_fusion_emitters": False, "xla_backend_optimization_level": 1}
_FLAG = "--xla_cpu_use_fusion_emitters=false"


#: added for programs that run once per call and do little work (assembly of the model matrices): LLVM's
#: machine-code optimisation is skipped, which halves their compile time (the linear model of the 28-DOF
#: example 0.5 -> 0.2 s) and costs microseconds of run time
RUN_ONCE_OPTIONS = {"xla_backend_optimization_level": 0}


def fast_compile_jit(fun, run_once=False, **jit_kwargs):
    """``jax.jit(fun, **jit_kwargs)`` compiled with :data:`CPU_COMPILE_OPTIONS` when called at top level.

    JAX accepts ``compiler_options`` on top-level calls only: a call with traced arguments (inside a user's
    ``jit``, ``grad`` or ``vmap``) or staged into an outer ``jit`` goes to the plain ``jax.jit`` (the outer
    program's options apply). ``run_once``: a program whose run time does not matter (it runs once per call
    on small data) also gets :data:`RUN_ONCE_OPTIONS`. An option that ``$XLA_FLAGS`` names (read when the
    function is wrapped, i.e. at import) is left to the flag: ``--xla_backend_optimization_level=3`` restores
    XLA's default level for every program.
    """
    options = {k: v for k, v in {**CPU_COMPILE_OPTIONS, **(RUN_ONCE_OPTIONS if run_once else {})}.items()
               if k not in os.environ.get("XLA_FLAGS", "")}
    top = jax.jit(fun, compiler_options=options, **jit_kwargs)
    nested = jax.jit(fun, **jit_kwargs)

    def call(*args, **kwargs):
        # the options are XLA:CPU's; on an accelerator (or inside a transformation) the plain jit applies
        traced = any(isinstance(x, Tracer) for x in jax.tree_util.tree_leaves((args, kwargs)))
        if traced or jax.default_backend() != "cpu":
            return nested(*args, **kwargs)
        try:
            return top(*args, **kwargs)
        except ValueError as e:
            if "compiler_options" not in str(e):
                raise
            return nested(*args, **kwargs)

    call.__wrapped__ = fun
    call.__doc__ = fun.__doc__
    call._cache_size = lambda: top._cache_size() + nested._cache_size()  # type: ignore[attr-defined]  (tests)
    call.compiler_options = options  # type: ignore[attr-defined]
    return call


def use_fast_cpu_compile():
    """Set :data:`CPU_COMPILE_OPTIONS` for the whole process through ``$XLA_FLAGS`` (unless it names the flag).

    For programs that own their process (the ``rotorjax`` command, the test suite): XLA reads ``XLA_FLAGS``
    once, when its first backend starts, so this must run before the first computation; returns False (and
    changes nothing) when a backend is already running.
    """
    from jax._src import xla_bridge
    if xla_bridge._backends:
        return False
    flags = os.environ.get("XLA_FLAGS", "")
    if "xla_cpu_use_fusion_emitters" not in flags:
        os.environ["XLA_FLAGS"] = (flags + " " + _FLAG).strip()
    return True


# ------------------------------------------------------------------------------ XLA:CPU intra-op thread pool
def _host_devices_requested():
    """CPU devices asked for through ``jax_num_cpu_devices`` or ``--xla_force_host_platform_device_count``."""
    n = getattr(jax.config, "jax_num_cpu_devices", None)
    if isinstance(n, int) and n > 0:
        return int(n)
    for tok in os.environ.get("XLA_FLAGS", "").split():
        if tok.startswith("--xla_force_host_platform_device_count="):
            try:
                return int(tok.split("=", 1)[1])
            except ValueError:
                return 1
    return 1


def _restore_affinity(cpus):
    """Give every thread of the process the CPU set ``cpus`` again: the threads XLA started while the process
    was pinned (its pool and executor threads) inherited the one-CPU mask, and ``sched_setaffinity(0, ...)``
    sets only the calling thread's (two such processes would otherwise share one core)."""
    for tid in os.listdir("/proc/self/task") if os.path.isdir("/proc/self/task") else [0]:
        try:
            os.sched_setaffinity(int(tid), cpus)
        except OSError:          # a thread that ended meanwhile
            pass


def _one_thread_pool(factory):
    """``factory`` run with the process pinned to one CPU, so that XLA sizes its intra-op pool to one thread
    (the pool is sized from the affinity mask when the client starts); the mask is restored at once."""
    def make(*args, **kwargs):
        full = os.sched_getaffinity(0)
        if len(full) <= 1 or _host_devices_requested() > 1 or "ROTORJAX_XLA_POOL" in os.environ:
            return factory(*args, **kwargs)
        os.sched_setaffinity(0, {min(full)})
        try:
            return factory(*args, **kwargs)
        finally:
            _restore_affinity(full)
    make.__wrapped__ = factory  # type: ignore[attr-defined]
    return make


def _jaxlib_version():
    import jaxlib
    return tuple(int(p) for p in jaxlib.__version__.split(".")[:3] if p.isdigit())


def avoid_lapack_pool_deadlock():
    """Have JAX start its CPU backend with a one-thread intra-op pool (called when rotorjax is imported).

    jaxlib 0.10's LAPACK kernels (``getrf``, ``trsm``, ``geev``, ``potrf``, ...) split a batch into chunks on
    XLA:CPU's intra-op pool and block the calling pool thread until the chunks are done. When every pool
    thread is such a caller (two independent batched solves at once on a 2-core machine, e.g. the value and
    the gradient branch of a ``vmap``-ped program), no thread is left to run the chunks and the process
    waits forever at a few per cent CPU. Measured here: a ``jit(value_and_grad)`` of two vmapped
    ``jnp.linalg.solve`` hung in 300 calls on 2 CPUs (killed after 120 s) and ran in 4.2 s with a one-thread
    pool; the RBDO example hung for 15 min. A one-thread pool runs each kernel inline, which jaxlib 0.11.2
    does on every pool (its open-source build compiles the fan-out out).

    Only the pool's size changes: the process keeps all its CPUs (OpenBLAS, numpy, other processes). Left
    alone: jaxlib 0.11.2 or later; a backend already started; several host devices requested (their
    collectives need pool threads); a one-CPU process; no ``os.sched_setaffinity`` (not Linux); and
    ``$ROTORJAX_XLA_POOL`` set (any value: keep XLA's default pool). Returns True when the wrapped factory
    is installed.
    """
    if not hasattr(os, "sched_setaffinity") or _jaxlib_version() >= (0, 11, 2):
        return False
    from jax._src import xla_bridge
    import dataclasses
    reg = xla_bridge._backend_factories.get("cpu")
    if reg is None or xla_bridge._backends or hasattr(reg.factory, "__wrapped__"):
        return False
    xla_bridge._backend_factories["cpu"] = dataclasses.replace(reg, factory=_one_thread_pool(reg.factory))
    return True


avoid_lapack_pool_deadlock()
