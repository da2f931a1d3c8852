"""The 2D cubic-spline (M4) smoothing kernel, support 2h (paper eq. 7; METHOD.md §1).

Sign convention (METHOD.md §1): with r_ij = r_j - r_i,
    grad_w_ij = dW(|r_i - r_j|, h)/dr_i = -W'(r) r_ij / r,
which points from i towards j, so that r_ij . grad_w_ij = -W'(r) r >= 0 and
sum_j V_j grad_w_ij (x) r_ij -> +I in the continuum.
"""
from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

SUPPORT = 2.0  # kernel support radius in units of h


def lattice_distances(h_over_d0: float):
    """Distances [x d0] (NumPy, self included) from a particle of a square lattice of spacing d0
    to every lattice point within one spacing beyond the kernel support."""
    n = int(np.ceil(SUPPORT * h_over_d0)) + 1
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    return np.hypot(i, j).ravel()


def sigma(h):
    """2D normalisation 10 / (7 pi h^2) [1/length^2]."""
    return 10.0 / (7.0 * math.pi) / h**2


def w(r, h):
    """Kernel value W(r, h) [1/length^2]; r >= 0, any shape."""
    q = r / h
    inner = 1.0 - 1.5 * q**2 + 0.75 * q**3
    outer = 0.25 * jnp.clip(2.0 - q, 0.0) ** 3
    return sigma(h) * jnp.where(q < 1.0, inner, outer)


def dw_over_r(r, h):
    """W'(r) / r [1/length^4], finite at r = 0 (the limit -3 sigma / h^2).

    Written without dividing by r on the inner branch, so it has neither a NaN value
    nor a NaN derivative at r = 0.
    """
    q = r / h
    inner = (-3.0 + 2.25 * q) / h**2
    r_safe = jnp.where(q < 1.0, h, r)  # outer branch only ever sees r >= h
    outer = -0.75 * jnp.clip(2.0 - q, 0.0) ** 2 / (h * r_safe)
    return sigma(h) * jnp.where(q < 1.0, inner, outer)


def safe_hypot(x, y):
    """sqrt(x^2 + y^2) whose derivative is 0, not NaN, where x = y = 0."""
    r2 = x * x + y * y
    return jnp.where(r2 > 0, jnp.sqrt(jnp.where(r2 > 0, r2, 1.0)), 0.0)


def grad_w(dx, dy, h):
    """Kernel gradient with respect to r_i for the offset r_ij = (dx, dy) = r_j - r_i.

    Returns (gx, gy) = -W'(r) r_ij / r, each of the shape of dx [1/length^3].
    """
    r2 = dx * dx + dy * dy
    r = jnp.sqrt(jnp.where(r2 > 0, r2, 1.0))  # guarded: no NaN derivative at r = 0
    f = -jnp.where(r2 > 0, dw_over_r(r, h), dw_over_r(0.0, h))
    return f * dx, f * dy
