"""Floating-point policy.

rotorjax computes in float64 throughout: eigenvalue problems of rotor models are
ill-conditioned (stiff bearings beside soft shafts, gyroscopic splitting of
nearly repeated pairs) and float32 silently loses the answer.  Importing
:mod:`rotorjax` therefore switches JAX's ``jax_enable_x64`` flag on.  If a user
turns it off again afterwards, :func:`require_x64` (called by every analysis)
refuses with a clear error instead of computing in float32.
"""
from __future__ import annotations

import jax

__all__ = ["require_x64"]

jax.config.update("jax_enable_x64", True)


def require_x64():
    """Raise ``RuntimeError`` if JAX's 64-bit mode has been switched off."""
    if not jax.config.read("jax_enable_x64"):
        raise RuntimeError(
            "rotorjax needs float64: jax_enable_x64 was switched off after importing "
            "rotorjax. Call jax.config.update('jax_enable_x64', True).")
