"""Memory estimates and limits: refuse a model or an analysis that cannot fit, before allocating.

Every analysis assembles dense ``n_dof x n_dof`` matrices (:func:`rotorjax.assemble`); the complex
eigenproblems of :func:`rotorjax.modal` and :func:`rotorjax.campbell` work on the ``2 m x 2 m`` state
matrix (``m = n_dof``, or the basis size with ``basis=``).  :func:`estimate_bytes` counts those arrays
(float64: 8 bytes, complex128: 16) with the working copies LAPACK and XLA make; :func:`check_memory`
raises :class:`ModelTooLarge` (a ``ValueError``) with the estimate and how to proceed when it exceeds
:func:`memory_limit`: 80 % of this machine's physical memory, or ``ROTORJAX_MEMORY_LIMIT`` (bytes, or
with a ``kB``/``MB``/``GB``/``TB`` suffix).
"""
from __future__ import annotations

import os

__all__ = ["ModelTooLarge", "estimate_bytes", "memory_limit", "check_memory", "format_bytes"]

# dense float64 n x n arrays alive while the model is assembled: M, K, C, G and the scatter's copies
_ASSEMBLY_ARRAYS = 8
# state-matrix eigenproblem, in units of (2m)^2 float64: A, its LAPACK copy, V (complex: 2), V^-1 work (2),
# Hessenberg/Schur workspace (2)
_EIG_ARRAYS = 8
# forced response: the complex dynamic stiffness and its LU (2 x complex)
_FORCED_ARRAYS = 4
_CAMPBELL_BATCH = 512 * 2 ** 20      # campbell/threshold batch workspace (see campbell._auto_batch)


class ModelTooLarge(ValueError):
    """The model or the analysis needs more memory than the limit (raised before allocating)."""


def format_bytes(n):
    """``1.5 GB``-style rendering."""
    n = float(n)
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1000 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1000.0
    return f"{n:.3g} PB"


def memory_limit():
    """Bytes an analysis may use: ``ROTORJAX_MEMORY_LIMIT`` if set, else 80 % of physical memory."""
    text = os.environ.get("ROTORJAX_MEMORY_LIMIT", "").strip()
    if text:
        scale = {"kb": 1e3, "mb": 1e6, "gb": 1e9, "tb": 1e12}
        low = text.lower().replace(" ", "")
        for suffix, f in scale.items():
            if low.endswith(suffix):
                return float(low[:-len(suffix)]) * f
        return float(low)
    try:
        return 0.8 * os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):       # no sysconf (e.g. Windows): do not refuse
        return float("inf")


def estimate_bytes(n_dof, analysis="model", basis_size=None):
    """Estimated peak memory [bytes] of an analysis on a model with ``n_dof`` free DOFs.

    Parameters
    ----------
    n_dof : int
        Free degrees of freedom of the full model (``4 (n_nodes)`` minus fixed ones).
    analysis : {'model', 'modal', 'campbell', 'forced', 'transient'}
        ``'model'`` counts the dense assembly only (every analysis needs it).
    basis_size : int, optional
        Columns of a reduction basis (the eigenproblem is then ``2 basis_size`` square).
    """
    n = float(n_dof)
    base = _ASSEMBLY_ARRAYS * 8.0 * n * n
    m = n if basis_size is None else float(basis_size)
    if analysis == "model":
        return base
    if analysis == "modal":
        return base + _EIG_ARRAYS * 8.0 * (2 * m) ** 2
    if analysis == "campbell":
        return base + _EIG_ARRAYS * 8.0 * (2 * m) ** 2 + _CAMPBELL_BATCH
    if analysis == "forced":
        return base + _FORCED_ARRAYS * 16.0 * m * m
    if analysis == "transient":
        return base + 4 * 8.0 * m * m
    raise ValueError(f"estimate_bytes.analysis: unknown analysis {analysis!r}")


def check_memory(where, n_dof, analysis="model", basis_size=None):
    """Raise :class:`ModelTooLarge` naming ``where``, the estimate and the way out if it exceeds the limit."""
    need = estimate_bytes(n_dof, analysis, basis_size)
    limit = memory_limit()
    if need <= limit:
        return need
    base = estimate_bytes(n_dof, "model")
    if base > limit:
        how = (f"the dense assembly alone needs {format_bytes(base)}: use fewer shaft elements (a few per "
               f"span between disks and bearings converge the lowest modes)")
    else:
        how = ("pass a reduced basis (basis=rotorjax.reduction.modal_basis(rotor, n_basis)) so that the "
               "eigenproblem is small")
    what = "its dense matrices" if analysis == "model" else f"{analysis} analysis"
    raise ModelTooLarge(f"{where}: a model with {int(n_dof)} DOFs needs about {format_bytes(need)} for "
                        f"{what}, more than the memory limit {format_bytes(limit)} (80% of this machine's "
                        f"memory, or ROTORJAX_MEMORY_LIMIT); {how}")
