"""Non-intrusive polynomial chaos by least-squares regression, with Sobol' indices.

The output is expanded in polynomials orthonormal under the germs' distribution (Xiu & Karniadakis
2002, Wiener-Askey scheme): probabilists' Hermite ``He_k / sqrt(k!)`` for standard normal germs (normal,
lognormal, truncated normal and empirical marginals through their isoprobabilistic transform, and every
coordinate of a correlated joint), Legendre ``sqrt(2k + 1) P_k`` for uniform germs on ``[-1, 1]``.  The
multi-indices form the total-degree set ``|alpha| <= p``.  Coefficients solve the least-squares problem on
sampled germs (Berveiller, Sudret & Lemaire 2006); by default ``3 P`` samples for ``P`` terms.

Moments and Sobol' indices follow from orthonormality (Sudret 2008, eqs. 31-38):
``mean = c_0``, ``var = sum_{alpha != 0} c_alpha^2``, the first-order index of germ ``i`` sums
``c_alpha^2`` over ``alpha`` with only ``alpha_i > 0``, the total index over ``alpha`` with ``alpha_i > 0``,
each divided by ``var``.  With a correlated joint the indices refer to the independent germs.
"""
from __future__ import annotations

import itertools
import math

import numpy as np
import jax

from .._pytree import pytree_dataclass
from .distributions import as_joint
from .montecarlo import monte_carlo
from .statistics import valid_values

__all__ = ["PolynomialChaos", "multi_indices", "basis_matrix", "fit_pce", "pce"]


def multi_indices(d, degree):
    """``(P, d)`` total-degree multi-indices ``|alpha| <= degree``, graded (the constant term first)."""
    if degree < 0:
        raise ValueError(f"degree: must be non-negative, got {degree}")
    out = []
    for total in range(degree + 1):
        for c in itertools.combinations_with_replacement(range(d), total):
            a = [0] * d
            for i in c:
                a[i] += 1
            out.append(a)
    # combinations_with_replacement yields each multiset once; reverse-lexicographic within a degree
    return np.asarray(out, dtype=int).reshape(-1, d)


def _orthonormal_1d(family, x, degree):
    """``(n, degree + 1)`` orthonormal polynomials of one germ (three-term recurrences)."""
    x = np.asarray(x, dtype=float)
    P = np.empty((x.shape[0], degree + 1))
    P[:, 0] = 1.0
    if degree >= 1:
        P[:, 1] = x
    for k in range(1, degree):
        if family == "hermite":      # He_{k+1} = x He_k - k He_{k-1}
            P[:, k + 1] = x * P[:, k] - k * P[:, k - 1]
        else:                        # (k+1) P_{k+1} = (2k+1) x P_k - k P_{k-1}
            P[:, k + 1] = ((2 * k + 1) * x * P[:, k] - k * P[:, k - 1]) / (k + 1)
    k = np.arange(degree + 1)
    norm = np.sqrt([math.factorial(int(i)) for i in k]) if family == "hermite" else 1 / np.sqrt(2 * k + 1)
    return P / norm


def basis_matrix(germs, xi, alphas):
    """``(n, P)`` values of the orthonormal chaos polynomials at germ samples ``xi`` (``(n, d)``)."""
    xi = np.asarray(xi, dtype=float)
    deg = int(alphas.max()) if alphas.size else 0
    one = [_orthonormal_1d(g, xi[:, j], deg) for j, g in enumerate(germs)]
    Psi = np.ones((xi.shape[0], alphas.shape[0]))
    for j in range(len(germs)):
        Psi *= one[j][:, alphas[:, j]]
    return Psi


@pytree_dataclass(static=("germs",))
class PolynomialChaos:
    """A polynomial chaos expansion ``y(xi) = sum_alpha c_alpha Psi_alpha(xi)``.

    Attributes
    ----------
    coefficients : (P, *out_shape) array
    alphas : (P, d) int array
    germs : tuple of {'hermite', 'legendre'}
    residual : array
        Relative leave-one-out error of the regression (Blatman & Sudret 2010, eq. 12), per output.
    """

    coefficients: object
    alphas: object
    residual: object
    germs: tuple

    @property
    def mean(self):
        return self.coefficients[0]

    @property
    def variance(self):
        return np.sum(self.coefficients[1:] ** 2, axis=0)

    @property
    def std(self):
        return np.sqrt(self.variance)

    def _partial(self, select):
        c2 = self.coefficients ** 2
        d = self.alphas.shape[1]
        var = self.variance
        out = []
        for i in range(d):
            m = select(self.alphas, i)
            out.append(np.sum(c2[m], axis=0) / np.where(var > 0, var, np.inf))
        return np.stack(out)

    @property
    def sobol_first(self):
        """``(d, *out_shape)`` first-order Sobol' indices of the germs."""
        return self._partial(lambda a, i: (a[:, i] > 0) & (a.sum(axis=1) == a[:, i]))

    @property
    def sobol_total(self):
        """``(d, *out_shape)`` total Sobol' indices of the germs."""
        return self._partial(lambda a, i: a[:, i] > 0)

    def predict(self, xi):
        """The expansion at germ samples ``xi`` (``(n, d)``)."""
        Psi = basis_matrix(self.germs, xi, self.alphas)
        return np.tensordot(Psi, self.coefficients, axes=(1, 0))


def fit_pce(distributions, xi, y, degree, result=None):
    """Least-squares chaos coefficients from germ samples ``xi`` ``(n, d)`` and outputs ``y`` ``(n, ...)``.

    Failed samples (non-zero ``result``) are left out; fewer successful samples than terms is refused.
    """
    joint = as_joint(distributions)
    xi = np.asarray(xi, dtype=float)
    alphas = multi_indices(joint.dim, int(degree))
    ok = np.ones(xi.shape[0], bool) if result is None else np.asarray(result).reshape(-1) == 0
    y, _ = valid_values(y, result, "fit_pce.y")
    xi = xi[ok]
    P = alphas.shape[0]
    if xi.shape[0] < P:
        raise ValueError(f"fit_pce: {xi.shape[0]} successful samples for {P} terms (degree {degree}, "
                         f"{joint.dim} germs); need at least {P}, better 2-3 times as many")
    Psi = basis_matrix(joint.germs, xi, alphas)
    Y = y.reshape(y.shape[0], -1)
    Q, R = np.linalg.qr(Psi)
    c = np.linalg.solve(R, Q.T @ Y)
    # leave-one-out residuals from the hat matrix diagonal h = diag(Q Q^T)
    h = np.sum(Q**2, axis=1)
    loo = (Y - Psi @ c) / (1 - h)[:, None]
    var = np.var(Y, axis=0)
    err = np.mean(loo**2, axis=0) / np.where(var > 0, var, np.inf)
    return PolynomialChaos(coefficients=c.reshape((P,) + y.shape[1:]), alphas=alphas,
                           residual=err.reshape(y.shape[1:]), germs=tuple(joint.germs))


def pce(fn, distributions, degree, key, n=None, method="lhs", **mc_kw):
    """Polynomial chaos of ``fn`` by regression on ``n`` samples (default three times the number of terms).

    Parameters
    ----------
    fn, distributions, key, method, **mc_kw
        As for :func:`rotorjax.uq.monte_carlo` (the samples are evaluated by it).
    degree : int
        Total polynomial degree.

    Returns
    -------
    (PolynomialChaos, MonteCarloResult)
        The expansion (of every output leaf when ``fn`` returns an array) and the evaluated samples.
    """
    joint = as_joint(distributions)
    P = multi_indices(joint.dim, int(degree)).shape[0]
    n = 3 * P if n is None else n
    res = monte_carlo(fn, joint, n, key, method=method, **mc_kw)
    y = res.outputs
    if not hasattr(y, "shape"):
        leaves = jax.tree_util.tree_leaves(y)
        if len(leaves) != 1:
            raise ValueError("pce: fn must return one array (fit several outputs with fit_pce)")
        y = leaves[0]
    return fit_pce(joint, res.germs, y, degree, res.result), res
