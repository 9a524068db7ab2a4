"""Sampling designs on the unit hypercube and their map to parameters.

Designs: plain Monte Carlo from a ``jax.random`` key; Latin hypercube (McKay, Beckman & Conover 1979:
one point in each of ``n`` equal strata per coordinate, strata paired by random permutations); scrambled
Sobol' (Sobol' 1967 with Owen's 1998 nested scrambling as implemented by ``scipy.stats.qmc``, an optional
dependency: ``pip install rotorjax[uq]``).  Points are mapped to the user's parameters through
:meth:`rotorjax.uq.Joint.from_uniform` (inverse CDFs and the Gaussian copula).
"""
from __future__ import annotations

from functools import partial

import numpy as np
import jax
import jax.numpy as jnp
from jax.scipy.special import ndtri

from .distributions import EPS, as_joint

__all__ = ["METHODS", "unit_samples", "germ_samples", "sample"]

METHODS = ("mc", "lhs", "sobol")


def check_n(n, name="n"):
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"{name}: expected a positive integer number of samples, got {n!r}")
    return int(n)


def unit_samples(d, n, key, method="mc"):
    """``(n, d)`` points in the open unit hypercube.

    Parameters
    ----------
    d : int
        Dimension.
    n : int
        Number of points.
    key : jax.random key
    method : {'mc', 'lhs', 'sobol'}
        Plain Monte Carlo, Latin hypercube, or Owen-scrambled Sobol' (needs scipy; ``n`` a power of two
        keeps its balance properties).

    Returns
    -------
    (n, d) array
    """
    n = check_n(n)
    if method in ("mc", "lhs"):
        return _unit_jax(key, n, int(d), method)
    elif method == "sobol":
        try:
            from scipy.stats import qmc
        except ImportError:       # pragma: no cover - scipy present in dev installs
            raise ImportError("unit_samples(method='sobol') needs scipy (pip install rotorjax[uq]); "
                              "'mc' and 'lhs' need nothing extra") from None
        seed = int(np.asarray(jax.random.randint(key, (), 0, 2**31 - 1)))
        u = jnp.asarray(qmc.Sobol(d, scramble=True, seed=seed).random(n))
    else:
        raise ValueError(f"method: expected one of {METHODS}, got {method!r}")
    return jnp.clip(u, EPS, 1 - EPS)


@partial(jax.jit, static_argnums=(1, 2, 3))
def _unit_jax(key, n, d, method):
    if method == "mc":
        u = jax.random.uniform(key, (n, d), dtype=float)
    else:
        # Latin hypercube: stratum indices from the ranks of uniforms (a random permutation per column)
        kp, ku = jax.random.split(key)
        perms = jnp.argsort(jax.random.uniform(kp, (n, d)), axis=0)
        u = (perms + jax.random.uniform(ku, (n, d), dtype=float)) / n
    return jnp.clip(u, EPS, 1 - EPS)


@partial(jax.jit, static_argnums=(1,))
def _to_germs(u, germs):
    cols = [ndtri(u[:, j]) if g == "hermite" else 2 * u[:, j] - 1 for j, g in enumerate(germs)]
    return jnp.stack(cols, axis=1)


def germ_samples(distributions, n, key, method="mc"):
    """``(n, d)`` samples of the independent germs of a joint distribution (``N(0,1)`` or ``U(-1,1)``)."""
    joint = as_joint(distributions)
    return _to_germs(unit_samples(joint.dim, n, key, method), tuple(joint.germs))


def sample(distributions, n, key, method="mc"):
    """``n`` samples of the parameters: the user's pytree with a leading axis ``n`` on every leaf.

    Parameters
    ----------
    distributions : pytree of Distribution, or Joint
    n : int
    key : jax.random key
    method : {'mc', 'lhs', 'sobol'}

    Examples
    --------
    >>> import jax, rotorjax.uq as uq
    >>> p = uq.sample({"k": uq.LogNormal(1e6, 0.1)}, 1000, jax.random.key(0), "lhs")
    >>> p["k"].shape
    (1000,)
    """
    joint = as_joint(distributions)
    return _transform(joint, germ_samples(joint, n, key, method))


@jax.jit
def _transform(joint, xi):
    return joint.transform(xi)
