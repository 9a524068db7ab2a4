"""Residuals in twice the working precision, for iterative refinement of linear solves (float64 only).

A backward-stable solve of ``A y = b`` (LU with partial pivoting) has a forward error of about
``cond(A) eps``: two such solvers of the same matrix (a banded and a dense LU) differ by that much, 1e-9 at a
lightly damped resonance. One step of refinement with the residual ``b - A y`` accumulated in extended
precision, ``y <- y + A^-1 r``, takes the forward error to about ``eps`` while ``cond(A) eps << 1``
(Wilkinson 1963; Moler 1967; Higham 2002, sec. 12.1, Theorem 12.1): every solver then returns the solution
of the same matrix to round-off.

The residual is built from exact products and sums of float64 numbers (error-free transformations):
Dekker's 1971 split product (the split made by masking bits) and Knuth's 1969 two-sum, accumulated as a
double-double (Ogita, Rump & Oishi 2005, Algorithm 4.3 "Dot2"), written so that an FMA the compiler
contracts a product into cannot change a result. The products must stay finite, which holds for
equilibrated matrices.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp

__all__ = ["two_sum", "split_product", "residual"]

_HIGH = 0xFFFFFFFFF8000000    # float64 bits that keep the sign, the exponent and the top 26 significant bits


def two_sum(a, b):
    """``s, e`` with ``s = fl(a + b)`` and ``s + e = a + b`` exactly (Knuth 1969)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def _split(a):
    """``a = hi + lo`` exactly, ``hi`` the top 26 significant bits of ``a`` (by masking its bits: Veltkamp's
    ``c - (c - a)`` with ``c = (2^27 + 1) a`` is broken when the compiler contracts ``c - a`` into an FMA,
    which XLA:CPU's LLVM does inside loops)."""
    bits = jax.lax.bitcast_convert_type(a, jnp.uint64) & jnp.uint64(_HIGH)
    hi = jax.lax.bitcast_convert_type(bits, a.dtype)
    return hi, a - hi


def split_product(a, b):
    """``a b`` as four float64 products that sum to it: ``ah bh``, ``ah bl``, ``al bh`` exactly and ``al bl`` to
    ``2^-52`` of itself (about ``2^-105 |a b|``).

    Dekker's 1971 product without ``fl(a b)`` itself: XLA:CPU's LLVM contracts ``ah bh - fl(a b)`` into an FMA
    that uses the exact ``a b``, which cancels the very rounding error the error term is meant to catch. A
    product of split halves is exact, so contracting it into a sum changes nothing.
    """
    a, b = jnp.broadcast_arrays(a, b)
    return _parts(_split(a), _split(b))


def _parts(a, b):
    """The four products of split numbers ``a = (ah, al)``, ``b = (bh, bl)`` (see :func:`split_product`)."""
    (ah, al), (bh, bl) = a, b
    return ah * bh, ah * bl, al * bh, al * bl


def residual(A, Y, b):
    """``b - sum_j A[:, j] * Y[:, j]`` accumulated in double-double, rounded to float64 once at the end.

    Parameters
    ----------
    A : (n, w) complex or real
        The matrix by rows in any row-term layout: a dense matrix (``w = n``) or band storage.
    Y : (n, w, k) or (w, k)
        The solution entry each term multiplies (gathered by the caller; zero where ``A`` has no entry), or,
        for a dense ``A``, the solution itself (term ``j`` of every row multiplies ``Y[j]``).
    b : (n, k)
        Right-hand sides.

    Returns
    -------
    (n, k) residual, of the dtype of ``b``, with an error of about ``eps |r| + w eps^2 (|A| |Y| + |b|)``.
    """
    cplx = jnp.iscomplexobj(A) or jnp.iscomplexobj(Y) or jnp.iscomplexobj(b)
    ar, ai = jnp.real(A), jnp.imag(A) if cplx else jnp.zeros_like(jnp.real(A))
    yr, yi = jnp.real(Y), jnp.imag(Y) if cplx else jnp.zeros_like(jnp.real(Y))

    def add(acc, a, b):        # acc (hi, lo) += a b for split a, b: the four parts each by an exact two-sum
        hi, lo = acc
        for t in _parts(a, b):
            hi, e = two_sum(hi, t)
            lo = lo + e
        return hi, lo

    def column(carry, x):      # one stored column of A (a scan: measured faster than a pairwise tree)
        re, im = carry
        arj, aij, yrj, yij = x                               # (n,), (n,), (n, k) or (k,)
        # each factor split once (masking commutes with negation: split(-a) = -split(a), exactly)
        ar_, ai_ = _split(arj[:, None]), _split(aij[:, None])
        yr_, yi_ = _split(yrj), _split(yij)
        neg = lambda h: (-h[0], -h[1])
        re = add(add(re, neg(ar_), yr_), ai_, yi_)                       # - (ar yr - ai yi)
        im = add(add(im, neg(ar_), yi_), neg(ai_), yr_)                  # - (ar yi + ai yr)
        return (re, im), None

    zero = jnp.zeros(b.shape, jnp.real(b).dtype)
    start = ((jnp.real(b), zero), (jnp.imag(b) if cplx else zero, zero))
    cols = (lambda v: v) if Y.ndim == 2 else (lambda v: jnp.moveaxis(v, 1, 0))   # (w, k) rows share Y[j]
    xs = (ar.T, ai.T, cols(yr), cols(yi))
    (re, im), _ = jax.lax.scan(column, start, xs)
    r_re = re[0] + re[1]
    return r_re + 1j * (im[0] + im[1]) if cplx else r_re
