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
"""
from __future__ import annotations

import os

import jax
from jax.core import Tracer  # type: ignore[attr-defined]

__all__ = ["require_x64", "enable_compilation_cache", "cache_dir", "CPU_COMPILE_OPTIONS", "fast_compile_jit",
           "use_fast_cpu_compile"]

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
CPU_COMPILE_OPTIONS = {"xla_cpu_use_fusion_emitters": False}
_FLAG = "--xla_cpu_use_fusion_emitters=false"


def fast_compile_jit(fun, **jit_kwargs):
    """``jax.jit(fun, **jit_kwargs)`` compiled with :data:`CPU_COMPILE_OPTIONS` when called at top level.

    JAX accepts ``compiler_options`` on top-level calls only: a call with traced arguments (inside a user's
    ``jit``, ``grad`` or ``vmap``) or staged into an outer ``jit`` goes to the plain ``jax.jit`` (the outer
    program's options apply).
    """
    top = jax.jit(fun, compiler_options=CPU_COMPILE_OPTIONS, **jit_kwargs)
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
