"""Plots of uncertainty results: percentile bands, histograms, Sobol' indices (arrays in, Axes out)."""
from __future__ import annotations

import numpy as np

from ._style import new_figure

__all__ = ["plot_campbell_bands", "plot_bode_bands", "plot_histogram", "plot_sobol"]


def _ax(ax):
    if ax is None:
        ax = new_figure().subplots()
    return ax


def _valid(samples, result):
    s = np.asarray(samples, dtype=float)
    if result is not None:
        s = s[np.asarray(result).reshape(-1) == 0]
    if s.shape[0] == 0:
        raise ValueError("plot: no successful sample to plot")
    return s


def _bands(ax, x, s, percentiles, color, label):
    lo, mid, hi = np.percentile(s, [percentiles[0], 50, percentiles[1]], axis=0)
    ax.fill_between(x, lo, hi, color=color, alpha=0.25, lw=0)
    ax.plot(x, mid, color=color, lw=1.5, label=label)


def plot_campbell_bands(speeds, wd, result=None, percentiles=(5, 95), harmonics=(1,), speed_scale=1.0,
                        freq_scale=1.0, speed_label="speed [rad/s]", freq_label="frequency [rad/s]", ax=None):
    """Campbell diagram with percentile bands.

    Parameters
    ----------
    speeds : (n_speeds,) array
    wd : (n_samples, n_speeds, n_modes) array
        Damped natural frequencies of every sample (e.g. ``MonteCarloResult.outputs['wd']``), rad/s.
    result : (n_samples,) int array, optional
        Per-sample result codes; failed samples are left out.
    percentiles : (low, high)
        The band; the line is the median.
    harmonics : sequence of float
        Excitation lines ``k * speed``.
    speed_scale, freq_scale : float
        Factors from rad/s to the plotted units (e.g. ``60 / (2 pi)`` for rpm, ``1 / (2 pi)`` for Hz).
    """
    ax = _ax(ax)
    s = _valid(wd, result) * freq_scale
    x = np.asarray(speeds, dtype=float) * speed_scale
    colors = [f"C{j % 10}" for j in range(s.shape[2])]
    for j in range(s.shape[2]):
        _bands(ax, x, s[:, :, j], percentiles, colors[j], f"mode {j}")
    for h in harmonics:
        ax.plot(x, h * np.asarray(speeds) * freq_scale, "k--", lw=0.8, label=f"{h:g}X")
    ax.set_xlabel(speed_label)
    ax.set_ylabel(freq_label)
    ax.set_title(f"Campbell diagram: median and {percentiles[0]:g}-{percentiles[1]:g} % band "
                 f"({s.shape[0]} samples)")
    ax.legend(fontsize="small", ncol=2)
    return ax


def plot_bode_bands(speeds, amplitude, result=None, percentiles=(5, 95), speed_scale=1.0,
                    speed_label="speed [rad/s]", amp_label="amplitude [m]", log=True, ax=None):
    """Bode amplitude with percentile bands: ``amplitude`` is ``(n_samples, n_speeds)`` or
    ``(n_samples, n_speeds, n_probes)``."""
    ax = _ax(ax)
    s = np.abs(_valid(amplitude, result))
    if s.ndim == 2:
        s = s[:, :, None]
    x = np.asarray(speeds, dtype=float) * speed_scale
    for j in range(s.shape[2]):
        _bands(ax, x, s[:, :, j], percentiles, f"C{j % 10}", f"probe {j}")
    if log:
        ax.set_yscale("log")
    ax.set_xlabel(speed_label)
    ax.set_ylabel(amp_label)
    ax.set_title(f"unbalance response: median and {percentiles[0]:g}-{percentiles[1]:g} % band")
    ax.legend(fontsize="small")
    return ax


def plot_histogram(values, result=None, threshold=None, bins=40, label="output", ax=None):
    """Histogram of one scalar output with an optional threshold line and P(x < threshold) in the legend."""
    ax = _ax(ax)
    v = _valid(values, result).reshape(-1)
    ax.hist(v, bins=bins, density=True, color="C0", alpha=0.7)
    if threshold is not None:
        p = float(np.mean(v < threshold))
        ax.axvline(threshold, color="C3", lw=1.5, label=f"threshold {threshold:g}: P(below) = {p:.3g}")
        ax.legend(fontsize="small")
    ax.set_xlabel(label)
    ax.set_ylabel("probability density")
    ax.set_title(f"{v.size} samples")
    return ax


def plot_sobol(first, total, names=None, ax=None):
    """Bar chart of first-order and total Sobol' indices (``(d,)`` each)."""
    ax = _ax(ax)
    first, total = np.asarray(first, dtype=float).reshape(-1), np.asarray(total, dtype=float).reshape(-1)
    names = list(names) if names is not None else [f"x{i}" for i in range(first.size)]
    if len(names) != first.size or total.size != first.size:
        raise ValueError(f"plot_sobol: {first.size} first-order, {total.size} total indices, {len(names)} names")
    x = np.arange(first.size)
    ax.bar(x - 0.2, first, 0.4, label="first order")
    ax.bar(x + 0.2, total, 0.4, label="total")
    ax.set_xticks(x)
    ax.set_xticklabels(names, rotation=30, ha="right")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("Sobol' index")
    ax.legend()
    return ax
