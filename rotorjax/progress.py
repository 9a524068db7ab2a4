"""Progress meters for long runs: transients, sweeps, optimisation and identification loops.

A meter is a small frozen object passed as ``progress=`` to the long-running functions.
It has two faces:

* inside traced code (a ``lax.scan`` body), :meth:`tick` reports the step counter through
  ``jax.debug.callback`` every ``stride`` steps, as diffrax's progress meters do
  (Kidger 2021, diffrax ``TqdmProgressMeter``). :class:`NoProgress` (the default) traces
  *nothing*: the compiled program is the same as without a meter.
* on the host (Python loops of the optimisers), :meth:`update` is called directly with the
  iteration number and named values (loss, gradient norm ...).

The host-side state (an open bar) lives in a module-level stack: :meth:`start` opens a bar
and returns a handle, the traced callbacks update the bar on top of the stack, and
:meth:`Handle.close` closes it. A meter is hashable by its settings, so it can be a
static argument of a ``jax.jit`` function without recompiling for a new instance.

Usage::

    import rotorjax as rj
    from rotorjax.progress import TextProgress
    res = rj.transient(rotor, t, speed=run_up(...), progress=TextProgress())
"""
from __future__ import annotations

import dataclasses
import sys
import time

import jax
import jax.numpy as jnp

__all__ = ["AbstractProgress", "NoProgress", "TextProgress", "TqdmProgress", "as_progress"]

_BARS = []          # open host-side bars, innermost last (traced callbacks report to _BARS[-1])


def _emit(i, total):
    """Host callback of :meth:`AbstractProgress.tick`: advance the innermost open bar."""
    if _BARS:
        _BARS[-1].set(int(i), int(total))


class _Handle:
    """An open bar (returned by :meth:`AbstractProgress.start`); a context manager."""

    def __init__(self, meter, total, desc):
        self.meter, self.total, self.desc = meter, int(total), desc
        self.n, self.info = 0, {}
        self.t0 = time.perf_counter()
        self.first = None                     # (time, n) of the first report: compile time is not run time
        self._bar = meter._open(self)
        _BARS.append(self)

    def set(self, n, total=None, **info):
        """Position ``n`` of ``total`` with optional named values (loss=..., grad_norm=...)."""
        if total is not None:
            self.total = int(total)
        self.n = int(n)
        if self.first is None:
            self.first = (time.perf_counter(), self.n)
        self.info.update(info)
        self.meter._show(self)

    def close(self):
        if self in _BARS:
            _BARS.remove(self)
            self.meter._close(self)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


@dataclasses.dataclass(frozen=True)
class AbstractProgress:
    """Base of the progress meters.

    Attributes
    ----------
    updates : int
        About how many times a traced run reports (the stride of :meth:`tick` is
        ``max(1, total // updates)``).
    """

    updates: int = 20

    enabled = True

    def stride(self, total):
        """Steps between two reports of a traced run of ``total`` steps."""
        return max(1, int(total) // max(1, int(self.updates)))

    def tick(self, i, total):
        """Report step ``i`` (traced int, counted from 1) of ``total`` (static) from inside traced code.

        Emits one ``jax.debug.callback`` under a ``lax.cond``, taken every :meth:`stride`
        steps and at the last step. Returns None.
        """
        total = int(total)
        k = self.stride(total)
        i = jnp.asarray(i)
        hit = (i % k == 0) | (i == total)
        jax.lax.cond(hit, lambda j: jax.debug.callback(_emit, j, total, ordered=False), lambda j: None, i)

    def start(self, total, desc=""):
        """Open a bar of ``total`` steps on the host; returns a handle (context manager)."""
        return _Handle(self, total, desc)

    # host-side rendering (subclasses)
    def _open(self, h):
        return None

    def _show(self, h):
        pass

    def _close(self, h):
        pass


@dataclasses.dataclass(frozen=True)
class NoProgress(AbstractProgress):
    """No progress reports (the library default): :meth:`tick` traces nothing, :meth:`start` opens nothing."""

    enabled = False

    def tick(self, i, total):
        return None

    def start(self, total, desc=""):
        return _NullHandle()


class _NullHandle:
    def set(self, n, total=None, **info):
        pass

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def _info_text(info):
    return "  ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in info.items())


@dataclasses.dataclass(frozen=True)
class TextProgress(AbstractProgress):
    """A plain text bar on standard error (one rewritten line; a newline when closed).

    Attributes
    ----------
    width : int
        Characters of the bar.
    """

    width: int = 30

    def _line(self, h):
        frac = min(1.0, h.n / h.total) if h.total > 0 else 1.0
        fill = int(round(frac * self.width))
        now = time.perf_counter()
        t1, n1 = h.first if h.first is not None else (now, h.n)
        rate = (h.n - n1) / (now - t1) if now > t1 and h.n > n1 else None
        eta = f" eta {(h.total - h.n) / rate:.1f}s" if rate and h.n < h.total else ""
        info = _info_text(h.info)
        head = f"{h.desc}: " if h.desc else ""
        return (f"\r{head}[{'#' * fill}{'.' * (self.width - fill)}] {100 * frac:5.1f}% {h.n}/{h.total} "
                f"{now - h.t0:.1f}s{eta}" + (f"  {info}" if info else ""))

    def _show(self, h):
        line = self._line(h)
        pad = max(0, getattr(h, "_width", 0) - len(line))      # blank out the rest of a longer previous line
        h._width = len(line)
        sys.stderr.write(line + " " * pad)
        sys.stderr.flush()

    def _close(self, h):
        sys.stderr.write("\n")
        sys.stderr.flush()


@dataclasses.dataclass(frozen=True)
class TqdmProgress(AbstractProgress):
    """A ``tqdm`` bar (needs the optional dependency ``tqdm``: ``pip install rotorjax[progress]``)."""

    def _open(self, h):
        try:
            from tqdm.auto import tqdm
        except ImportError:
            raise ImportError("TqdmProgress needs tqdm: pip install tqdm (or rotorjax[progress])") from None
        return tqdm(total=h.total, desc=h.desc or None, leave=True)

    def _show(self, h):
        bar = h._bar
        if bar.total != h.total:
            bar.total = h.total
        bar.update(h.n - bar.n)
        if h.info:
            bar.set_postfix({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in h.info.items()},
                            refresh=False)

    def _close(self, h):
        h._bar.close()


def as_progress(progress):
    """A meter from ``None``/``False`` (:class:`NoProgress`), ``True`` or ``'text'`` (:class:`TextProgress`),
    ``'tqdm'`` (:class:`TqdmProgress`) or a meter instance.

    Raises
    ------
    ValueError
        For anything else.
    """
    if progress is None or progress is False:
        return NoProgress()
    if progress is True or progress == "text":
        return TextProgress()
    if progress == "tqdm":
        return TqdmProgress()
    if isinstance(progress, AbstractProgress):
        return progress
    raise ValueError(f"progress: use None, True, 'text', 'tqdm' or a rotorjax.progress meter, got {progress!r}")
