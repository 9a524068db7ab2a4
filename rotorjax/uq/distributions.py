"""Probability distributions of uncertain parameters, as a pytree matching the user's parameters.

Every distribution is a map from a standard normal germ ``z ~ N(0, 1)`` to the physical value
(an *isoprobabilistic transform*, ``x = F^-1(Phi(z))``; Lebrun & Dutfoy 2009, eq. 2).  A
:class:`Joint` holds a pytree whose leaves are distributions (e.g. ``{"k": LogNormal(1e6, 0.1),
"m": Normal(20.0, 1.0)}``) and optionally a correlation matrix of the Gaussian copula (Nataf
transform; Liu & Der Kiureghian 1986, eq. 9: ``z = L eps`` with ``L`` the Cholesky factor of the
correlation of the normal germs).  Sampling, Monte Carlo and polynomial chaos all work in the space
of independent standard normal (or uniform) germs and map through :meth:`Joint.transform`.

A distribution whose parameters are arrays (e.g. ``LogNormal(jnp.array([5.0, 8.0]), 0.1)`` for two
disk masses) is one leaf of that shape with independent entries.
"""
from __future__ import annotations

import math

import numpy as np
import jax
import jax.numpy as jnp
from jax.scipy.special import ndtr, ndtri

from .._pytree import pytree_dataclass

__all__ = ["Distribution", "Normal", "LogNormal", "Uniform", "TruncatedNormal", "Samples", "Joint",
           "as_joint"]

EPS = 1e-15   # clip of the uniform variable away from 0 and 1 before an inverse CDF


def _arr(x):
    return jnp.asarray(x, dtype=float)


def _concrete(*xs):
    return not any(isinstance(x, jax.core.Tracer) for x in xs)


def _check(name, cond, msg):
    """Raise ``ValueError(name: msg)`` unless ``cond()`` holds (skipped for traced parameters)."""
    if not bool(np.all(cond())):
        raise ValueError(f"{name}: {msg}")


class Distribution:
    """Base class: a marginal distribution, defined by its map from a standard normal germ."""

    #: polynomial family of the germ of polynomial chaos: "hermite" (normal germ) or "legendre" (uniform)
    germ = "hermite"

    @property
    def shape(self):
        """Shape of one sample."""
        raise NotImplementedError

    def from_normal(self, z):
        """Physical value of a standard normal germ ``z`` (shape ``shape``, or batched in front)."""
        return self.from_uniform(jnp.clip(ndtr(z), EPS, 1 - EPS))

    def from_uniform(self, u):
        """Physical value of a uniform variable ``u`` in (0, 1) (inverse CDF)."""
        return self.from_normal(ndtri(jnp.clip(u, EPS, 1 - EPS)))

    def from_germ(self, xi):
        """Physical value of this distribution's polynomial-chaos germ (``N(0,1)`` or ``U(-1,1)``)."""
        return self.from_normal(xi) if self.germ == "hermite" else self.from_uniform((xi + 1) / 2)


@pytree_dataclass(static=())
class Normal(Distribution):
    """Normal distribution by mean and standard deviation."""

    mean: object
    std: object

    def __post_init__(self):
        object.__setattr__(self, "mean", _arr(self.mean))
        object.__setattr__(self, "std", _arr(self.std))
        if _concrete(self.std):
            _check("Normal.std", lambda: np.asarray(self.std) > 0, f"must be positive, got {np.asarray(self.std)}")

    @property
    def shape(self):
        return jnp.broadcast_shapes(self.mean.shape, self.std.shape)

    def from_normal(self, z):
        return self.mean + self.std * z


@pytree_dataclass(static=())
class LogNormal(Distribution):
    """Lognormal distribution by its mean and coefficient of variation (std / mean), as tolerances are quoted.

    ``log x ~ N(mu, s^2)`` with ``s^2 = log(1 + cov^2)`` and ``mu = log(mean) - s^2 / 2``
    (Johnson, Kotz & Balakrishnan 1994, eq. 14.8a-b).
    """

    mean: object
    cov: object

    def __post_init__(self):
        object.__setattr__(self, "mean", _arr(self.mean))
        object.__setattr__(self, "cov", _arr(self.cov))
        if _concrete(self.mean, self.cov):
            _check("LogNormal.mean", lambda: np.asarray(self.mean) > 0, f"must be positive, got {self.mean}")
            _check("LogNormal.cov", lambda: np.asarray(self.cov) > 0, f"must be positive, got {self.cov}")

    @property
    def shape(self):
        return jnp.broadcast_shapes(self.mean.shape, self.cov.shape)

    @property
    def sigma_log(self):
        """Standard deviation of ``log x``."""
        return jnp.sqrt(jnp.log1p(self.cov**2))

    @property
    def mu_log(self):
        """Mean of ``log x``."""
        return jnp.log(self.mean) - 0.5 * self.sigma_log**2

    @property
    def std(self):
        return self.mean * self.cov

    def from_normal(self, z):
        return jnp.exp(self.mu_log + self.sigma_log * z)


@pytree_dataclass(static=())
class Uniform(Distribution):
    """Uniform distribution on ``[low, high]`` (Legendre germ in polynomial chaos)."""

    low: object
    high: object
    germ = "legendre"

    def __post_init__(self):
        object.__setattr__(self, "low", _arr(self.low))
        object.__setattr__(self, "high", _arr(self.high))
        if _concrete(self.low, self.high):
            _check("Uniform.high", lambda: np.asarray(self.high) > np.asarray(self.low),
                   f"must exceed low, got low={self.low}, high={self.high}")

    @property
    def shape(self):
        return jnp.broadcast_shapes(self.low.shape, self.high.shape)

    @property
    def mean(self):
        return 0.5 * (self.low + self.high)

    @property
    def std(self):
        return (self.high - self.low) / math.sqrt(12.0)

    def from_uniform(self, u):
        return self.low + (self.high - self.low) * u

    def from_normal(self, z):
        return self.from_uniform(ndtr(z))


@pytree_dataclass(static=())
class TruncatedNormal(Distribution):
    """Normal ``N(mean, std^2)`` truncated to ``[low, high]`` (parameters of the parent normal).

    Inverse CDF ``x = mean + std Phi^-1(Phi(a) + u (Phi(b) - Phi(a)))`` with ``a, b`` the standardised
    bounds (Johnson, Kotz & Balakrishnan 1994, sec. 10.1).
    """

    mean: object
    std: object
    low: object = -jnp.inf
    high: object = jnp.inf

    def __post_init__(self):
        for f in ("mean", "std", "low", "high"):
            object.__setattr__(self, f, _arr(getattr(self, f)))
        if _concrete(self.std, self.low, self.high):
            _check("TruncatedNormal.std", lambda: np.asarray(self.std) > 0, f"must be positive, got {self.std}")
            _check("TruncatedNormal.high", lambda: np.asarray(self.high) > np.asarray(self.low),
                   f"must exceed low, got low={self.low}, high={self.high}")

    @property
    def shape(self):
        return jnp.broadcast_shapes(self.mean.shape, self.std.shape, self.low.shape, self.high.shape)

    def from_uniform(self, u):
        pa = ndtr((self.low - self.mean) / self.std)
        pb = ndtr((self.high - self.mean) / self.std)
        p = jnp.clip(pa + u * (pb - pa), EPS, 1 - EPS)
        return jnp.clip(self.mean + self.std * ndtri(p), self.low, self.high)

    def from_normal(self, z):
        return self.from_uniform(ndtr(z))


@pytree_dataclass(static=())
class Samples(Distribution):
    """Empirical distribution of user samples ``values`` (shape ``(n_samples, *shape)``).

    The inverse CDF is the sample quantile function (linear between order statistics), so the germ maps
    onto the measured spread; correlations between entries of one leaf are not kept (use :class:`Joint`'s
    correlation for that).
    """

    values: object

    def __post_init__(self):
        v = jnp.sort(_arr(self.values), axis=0)
        _check("Samples.values", lambda: v.ndim >= 1 and v.shape[0] >= 2,
               f"need at least two samples along axis 0, got shape {v.shape}")
        if _concrete(v):
            _check("Samples.values", lambda: np.isfinite(np.asarray(v)), "must be finite")
        object.__setattr__(self, "values", v)

    @property
    def shape(self):
        return self.values.shape[1:]

    @property
    def mean(self):
        return jnp.mean(self.values, axis=0)

    @property
    def std(self):
        return jnp.std(self.values, axis=0, ddof=1)

    def from_uniform(self, u):
        n = self.values.shape[0]
        flat = self.values.reshape(n, -1)
        u = jnp.asarray(u)
        uu = u.reshape(u.shape[:u.ndim - len(self.shape)] + (-1,))
        t = jnp.clip(uu, 0.0, 1.0) * (n - 1)
        i = jnp.clip(jnp.floor(t).astype(int), 0, n - 2)
        w = t - i
        cols = jnp.arange(flat.shape[1])
        lo, hi = flat[i, cols], flat[i + 1, cols]
        return (lo + w * (hi - lo)).reshape(u.shape)


def _is_dist(x):
    return isinstance(x, Distribution)


@pytree_dataclass(static=("treedef", "shapes", "germs"))
class Joint:
    """A joint distribution: a pytree of marginals (leaves are :class:`Distribution`) and a copula.

    Parameters
    ----------
    marginals : pytree of Distribution
        The structure the user's function receives (dict, tuple, dataclass...).
    correlation : (d, d) array, optional
        Correlation matrix of the Gaussian copula over the ``d`` scalar entries (leaves flattened in
        ``jax.tree_util`` order, each leaf's entries in C order); default independent.  For normal
        marginals it is their correlation; for others it is the correlation of the normal germs
        (Nataf model, Liu & Der Kiureghian 1986).

    Notes
    -----
    Build with :func:`as_joint`.  The germ space has ``d`` independent coordinates; with a correlation
    every coordinate is standard normal (uniform marginals then use a normal germ too).
    """

    leaves: tuple
    chol: object
    treedef: object
    shapes: tuple
    germs: tuple

    @property
    def dim(self):
        """Number of scalar random variables ``d``."""
        return int(sum(int(np.prod(s)) for s in self.shapes))

    @property
    def correlated(self):
        return self.chol is not None

    def transform(self, xi):
        """Map germs ``xi`` (shape ``(..., d)``; ``N(0,1)`` or ``U(-1,1)`` per :attr:`germs`) to parameters.

        Returns the user's pytree with each leaf of shape ``(..., *leaf_shape)``.
        """
        xi = jnp.asarray(xi, dtype=float)
        batch = xi.shape[:-1]
        if self.chol is not None:
            xi = xi @ self.chol.T
        out, k = [], 0
        for leaf, shape in zip(self.leaves, self.shapes):
            size = int(np.prod(shape))
            part = xi[..., k:k + size].reshape(batch + tuple(shape))
            out.append(leaf.from_normal(part) if self.chol is not None else leaf.from_germ(part))
            k += size
        return jax.tree_util.tree_unflatten(self.treedef, out)

    def from_uniform(self, u):
        """Map points of the unit hypercube ``u`` (shape ``(..., d)``) to parameters (through the copula)."""
        u = jnp.clip(jnp.asarray(u, dtype=float), EPS, 1 - EPS)
        if self.chol is not None:
            return self.transform(ndtri(u))
        xi = jnp.stack([ndtri(u[..., j]) if g == "hermite" else 2 * u[..., j] - 1
                        for j, g in enumerate(self.germs)], axis=-1) if self.dim else u
        return self.transform(xi)

    @property
    def mean(self):
        """Pytree of marginal means (where the marginal defines one)."""
        return jax.tree_util.tree_unflatten(self.treedef, [jnp.broadcast_to(l.mean, s)
                                                           for l, s in zip(self.leaves, self.shapes)])


def as_joint(distributions, correlation=None):
    """A :class:`Joint` from a pytree of distributions (a :class:`Joint` is returned unchanged).

    Raises
    ------
    ValueError
        For a leaf that is not a :class:`Distribution`, or a correlation matrix that is not a symmetric
        positive-definite ``(d, d)`` matrix with unit diagonal.
    """
    if isinstance(distributions, Joint):
        if correlation is not None:
            raise ValueError("as_joint.correlation: the Joint already has its copula")
        return distributions
    leaves, treedef = jax.tree_util.tree_flatten(distributions, is_leaf=_is_dist)
    for i, l in enumerate(leaves):
        if not _is_dist(l):
            raise ValueError(f"distributions: leaf {i} is {type(l).__name__} {l!r}, not a rotorjax.uq "
                             f"Distribution (Normal, LogNormal, Uniform, TruncatedNormal, Samples)")
    if not leaves:
        raise ValueError("distributions: no uncertain parameter given")
    shapes = tuple(tuple(int(s) for s in l.shape) for l in leaves)
    germs = []
    for l, s in zip(leaves, shapes):
        germs += [l.germ] * int(np.prod(s))
    d = len(germs)
    chol = None
    if correlation is not None:
        R = np.asarray(correlation, dtype=float)
        if R.shape != (d, d):
            raise ValueError(f"correlation: expected a ({d}, {d}) matrix (one row per scalar parameter), "
                             f"got shape {R.shape}")
        if not np.allclose(R, R.T, atol=1e-12) or not np.allclose(np.diag(R), 1.0, atol=1e-12):
            raise ValueError("correlation: must be symmetric with a unit diagonal")
        try:
            chol = jnp.asarray(np.linalg.cholesky(R))
        except np.linalg.LinAlgError:
            raise ValueError("correlation: not positive definite") from None
        germs = ["hermite"] * d
    return Joint(leaves=tuple(leaves), chol=chol, treedef=treedef, shapes=shapes, germs=tuple(germs))
