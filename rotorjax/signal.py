"""Post-processing of transient results: orbits, spectra, waterfalls, Poincare sections, bifurcation diagrams.

Frequencies are in rad/s like the rest of rotorjax (convert with
:func:`rotorjax.rads_to_hz`). Spectra are single-sided *amplitude* spectra:
a sinusoid ``A cos(w t + p)`` shows a line of height ``A`` at ``w`` (the
window's coherent gain is divided out), so orbit sizes read directly off the
plot. The full (two-sided) spectrum of the complex signal ``x + i y``
separates forward (``w > 0``) and backward (``w < 0``) whirl.

Bifurcation diagrams follow Zheng et al. 2021 (Fig. 16): for each speed of a grid the
response is sampled once per revolution after the transient has died out;
the whole grid runs as one ``jax.vmap`` of :func:`rotorjax.transient`, each
speed on its own time grid ``t_k = 2 pi k / W`` so the samples fall exactly
on the once-per-revolution phase (no interpolation).
"""
from __future__ import annotations

import numpy as np
import jax
import jax.numpy as jnp

from ._deprecate import renamed
from ._validate import grid
from .progress import as_progress
from .analysis.time.transient import transient

__all__ = ["orbit", "window", "spectrum", "full_spectrum", "waterfall", "waterfall_grid", "poincare",
           "bifurcation", "dominant_frequency"]


def orbit(result, node, start=None):
    """``(x, y)`` of ``node`` from a :class:`~rotorjax.TransientResult`, optionally from time ``start`` on."""
    x, y = (np.asarray(a) for a in result.orbit(node))
    if start is not None:
        keep = np.asarray(result.t) >= start
        x, y = x[keep], y[keep]
    return x, y


def window(n, kind="hann"):
    """Window of length ``n``: 'hann' (default), 'hamming', 'blackman', 'flattop' or 'rect'."""
    k = str(kind).lower()
    if k in ("rect", "boxcar", "none"):
        return np.ones(n)
    if k == "flattop":
        a = [0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368]
        j = np.arange(n)
        return sum((-1) ** i * a[i] * np.cos(2 * np.pi * i * j / (n - 1)) for i in range(5))
    fn = {"hann": np.hanning, "hanning": np.hanning, "hamming": np.hamming, "blackman": np.blackman}.get(k)
    if fn is None:
        raise ValueError(f"window: unknown kind {kind!r}; use 'hann', 'hamming', 'blackman', 'flattop' or 'rect'")
    return fn(n)


def _dt(t=None, dt=None):
    if dt is not None:
        return float(dt)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError("spectrum: give dt or a time array of at least 2 samples")
    return float(t[1] - t[0])


def spectrum(x, dt=None, t=None, kind="hann", detrend=True, axis=0):
    """Single-sided amplitude spectrum.

    Parameters
    ----------
    x : array
        Samples along ``axis`` (equally spaced).
    dt : float, optional
        Sample spacing [s] (or give ``t``).
    t : array, optional
        Sample times (the spacing is taken from them).
    kind : str
        Window (see :func:`window`).
    detrend : bool
        Remove the mean first (the static offset would otherwise leak into low frequencies).
    axis : int

    Returns
    -------
    w : (n // 2 + 1,) frequencies [rad/s]
    amp : amplitudes, same units as ``x``; a line of height ``A`` for ``A cos(w t)``
    """
    x = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    n = x.shape[0]
    if n < 2:
        raise ValueError(f"spectrum: need at least 2 samples, got {n}")
    h = _dt(t, dt)
    if detrend:
        x = x - x.mean(axis=0, keepdims=True)
    wnd = window(n, kind).reshape((n,) + (1,) * (x.ndim - 1))
    X = np.fft.rfft(x * wnd, axis=0)
    amp = 2.0 * np.abs(X) / np.sum(wnd)
    amp[0] *= 0.5
    if n % 2 == 0:
        amp[-1] *= 0.5
    return 2 * np.pi * np.fft.rfftfreq(n, h), np.moveaxis(amp, 0, axis)


def full_spectrum(x, y, dt=None, t=None, kind="hann", detrend=True):
    """Full spectrum of ``x + i y``: forward whirl at positive, backward at negative frequency.

    Returns
    -------
    w : (n,) frequencies [rad/s], increasing
    amp : (n,) amplitude of the whirl circle at each frequency (radius of the forward or backward orbit)
    """
    z = np.asarray(x, dtype=float) + 1j * np.asarray(y, dtype=float)
    n = z.size
    h = _dt(t, dt)
    if detrend:
        z = z - z.mean()
    wnd = window(n, kind)
    Z = np.fft.fftshift(np.fft.fft(z * wnd)) / np.sum(wnd)
    return 2 * np.pi * np.fft.fftshift(np.fft.fftfreq(n, h)), np.abs(Z)


def dominant_frequency(x, dt=None, t=None, kind="hann", wmin=0.0):
    """Frequency [rad/s] of the largest spectral line above ``wmin`` (parabolic interpolation between bins)."""
    w, a = spectrum(x, dt, t, kind)
    a = np.where(w > wmin, a, 0.0)
    i = int(np.argmax(a))
    if 0 < i < a.size - 1:
        y0, y1, y2 = np.log(a[i - 1] + 1e-300), np.log(a[i] + 1e-300), np.log(a[i + 1] + 1e-300)
        den = y0 - 2 * y1 + y2
        d = 0.5 * (y0 - y2) / den if den != 0 else 0.0
        return float(w[i] + d * (w[1] - w[0]))
    return float(w[i])


def waterfall(t, x, speed, n_window, hop=None, kind="hann", wmax=None):
    """Short-time amplitude spectra along a run (a run-up or coast-down waterfall).

    Parameters
    ----------
    t, x : (n,) arrays
        Equally spaced times [s] and one response signal.
    speed : (n,) array
        Speed [rad/s] at each sample (``result.speed``).
    n_window : int
        Samples per spectrum.
    hop : int, optional
        Samples between window starts (default ``n_window // 2``).
    wmax : float, optional
        Keep frequencies up to ``wmax`` [rad/s].

    Returns
    -------
    speeds : (n_spec,) mean speed in each window [rad/s]
    w : (n_freq,) frequencies [rad/s]
    amp : (n_spec, n_freq) amplitudes
    """
    t, x, speed = (np.asarray(a, dtype=float) for a in (t, x, speed))
    n_window = int(n_window)
    if not 4 <= n_window <= x.size:
        raise ValueError(f"waterfall.n_window: between 4 and the number of samples ({x.size}), got {n_window}")
    hop = n_window // 2 if hop is None else int(hop)
    if hop < 1:
        raise ValueError(f"waterfall.hop: must be positive, got {hop}")
    starts = np.arange(0, x.size - n_window + 1, hop)
    segs = np.stack([x[s:s + n_window] for s in starts], axis=1)
    w, amp = spectrum(segs, t=t, kind=kind)
    sp = np.array([speed[s:s + n_window].mean() for s in starts])
    keep = slice(None) if wmax is None else w <= wmax
    return sp, w[keep], amp[keep].T


def waterfall_grid(speeds, t, x, kind="hann", start=None, wmax=None):
    """Amplitude spectra of steady responses at each speed of a grid (a "speed-grid" waterfall).

    Parameters
    ----------
    speeds : (n_s,) array [rad/s]
    t : (n,) or (n_s, n) times (one grid per speed allowed, e.g. revolutions-based grids)
    x : (n_s, n) responses
    start : float, optional
        Drop samples before this time (transient), or, with per-speed grids, before this fraction of each run.

    Returns
    -------
    speeds, w (n_s, n_freq) or (n_freq,), amp (n_s, n_freq)
    """
    x = np.asarray(x, dtype=float)
    t = np.asarray(t, dtype=float)
    rows_w, rows_a = [], []
    for i in range(x.shape[0]):
        ti = t if t.ndim == 1 else t[i]
        xi = x[i]
        if start is not None:
            cut = (ti >= start) if t.ndim == 1 else (ti >= ti[0] + start * (ti[-1] - ti[0]))
            ti, xi = ti[cut], xi[cut]
        w, a = spectrum(xi, t=ti, kind=kind)
        if wmax is not None:
            a = np.where(w <= wmax, a, np.nan)
        rows_w.append(w)
        rows_a.append(a)
    W = np.stack(rows_w)
    same = np.allclose(W, W[0])
    return np.asarray(speeds), (W[0] if same else W), np.stack(rows_a)


def poincare(result, probes=None, phase=0.0, start=None):
    """Once-per-revolution samples (Poincare section) of a transient result.

    The crossing times ``angle(t_k) = angle0 + phase + 2 pi k`` are located on
    the stored angle history and the stored displacements (and velocities,
    when stored) interpolated there: cubic Hermite when velocities are stored,
    otherwise cubic through four neighbours. For runs whose output spacing
    divides the revolution (e.g. :func:`bifurcation`), samples are exact.

    Parameters
    ----------
    result : TransientResult
    probes : sequence of (node, dof), optional
        Default: every stored column.
    phase : float
        Section phase [rad].
    start : float, optional
        Ignore revolutions before this time.

    Returns
    -------
    t_k : (n_rev,) section times
    q_k : (n_rev, n_probe) displacements
    v_k : (n_rev, n_probe) velocities, or None
    """
    t = np.asarray(result.t, dtype=float)
    ang = np.asarray(result.angle, dtype=float)
    cols = list(range(np.shape(result.q)[1])) if probes is None else [result.column(n, d) for n, d in probes]
    q = np.asarray(result.q)[:, cols]
    v = None if result.v is None else np.asarray(result.v)[:, cols]
    if np.any(np.diff(ang) <= 0):
        raise ValueError("poincare: the rotation angle must increase over the run (positive speed)")
    a0 = ang[0] + phase
    k = np.arange(np.ceil((ang[0] - a0) / (2 * np.pi) - 1e-9), np.floor((ang[-1] - a0) / (2 * np.pi) + 1e-9) + 1)
    targets = a0 + 2 * np.pi * k
    tk = np.interp(targets, ang, t)
    # (linear interpolation of the angle: exact at constant speed, second order in a run-up)
    if start is not None:
        keep = tk >= start
        tk = tk[keep]
    i = np.clip(np.searchsorted(t, tk) - 1, 0, t.size - 2)
    h = t[i + 1] - t[i]
    s = np.clip((tk - t[i]) / h, 0.0, 1.0)
    if v is not None:
        h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
        h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
        qk = h00[:, None] * q[i] + (h10 * h)[:, None] * v[i] + h01[:, None] * q[i + 1] + (h11 * h)[:, None] * v[i + 1]
        vk = (1 - s)[:, None] * v[i] + s[:, None] * v[i + 1]
    else:
        j = np.clip(i - 1, 0, t.size - 4)
        qk = np.empty((tk.size, q.shape[1]))
        for r in range(tk.size):
            tt = t[j[r]:j[r] + 4]
            for c in range(q.shape[1]):
                qk[r, c] = np.polyval(np.polyfit(tt - tt[0], q[j[r]:j[r] + 4, c], 3), tk[r] - tt[0])
        vk = None
    return tk, qk, vk


def bifurcation(rotor, speeds, probes, *, n_rev=200, n_keep=50, steps_per_rev=64, elements=(), unbalances=(),
                gravity=None, loads=None, basis=None, method="newmark", q0=None, store_velocity=False, progress=None,
                unbalance=None, **kw):
    """Bifurcation diagram: once-per-revolution samples at every speed of a grid, one ``vmap``.

    Each speed ``W`` runs ``n_rev`` revolutions on the time grid
    ``t_k = 2 pi k / W`` (one output per revolution, ``steps_per_rev``
    integration steps in between), so the outputs are the Poincare section at
    angle 0; the last ``n_keep`` are returned.

    Parameters
    ----------
    rotor : Rotor
    speeds : (n_s,) array [rad/s], positive
    probes : sequence of (node, dof)
    n_rev, n_keep, steps_per_rev : int
    elements, unbalances, gravity, loads, basis, method, q0, store_velocity, **kw
        Passed to :func:`rotorjax.transient` (``unbalances`` as its sequence of unbalances;
        ``q0='equilibrium'`` is not available here: give an array).
    unbalance : sequence, optional
        Deprecated name of ``unbalances``.
    progress : None, True, 'text', 'tqdm' or a :mod:`rotorjax.progress` meter
        One bar over the revolutions of the sweep (all speeds run in lockstep in one ``vmap``); default silent.

    Returns
    -------
    dict
        ``speeds`` (n_s,), ``samples`` (n_s, n_keep, n_probe), ``velocities``
        (or None), ``status`` (n_s,) and ``fail_time`` (n_s,).
    """
    unbalances = renamed("bifurcation", "unbalance", unbalance, "unbalances", unbalances)
    sp = jnp.asarray(speeds, dtype=float)
    grid("bifurcation.speeds", speeds, strictly_positive=True)   # positive: one revolution sets the time grid
    if not 1 <= int(n_keep) <= int(n_rev):
        raise ValueError(f"bifurcation.n_keep: between 1 and n_rev = {n_rev}, got {n_keep}")
    k = jnp.arange(int(n_rev) + 1, dtype=float)
    meter = as_progress(progress)

    def one(w):
        res = transient(rotor, 2 * jnp.pi * k / w, speed=w, elements=elements, unbalance=unbalances, gravity=gravity,
                        loads=loads, basis=basis, method=method, q0=q0, substeps=int(steps_per_rev), probes=probes,
                        store_velocity=store_velocity, check_dt=False, progress=meter if meter.enabled else None,
                        **kw)
        return res.q[-int(n_keep):], (res.v[-int(n_keep):] if store_velocity else None), res.status, res.fail_time

    with meter.start(int(n_rev), "bifurcation"):
        q, v, st, ft = jax.vmap(one)(sp)       # the engine's jit is reused (cached per configuration)
        if meter.enabled:
            jax.block_until_ready(q)
    return dict(speeds=sp, samples=q, velocities=v, status=st, fail_time=ft)
