"""Differentiable observation operators: water depth and level at gauges, surface profiles,
pressure probes.

Each is a smooth function of the particle positions (no max over particles, no flags), so a loss
built on it differentiates through the whole run:

* depth at x: the column integral of fluid volume, sum_j V_j K(xi_j - x) over fluid particles,
  with K the 1D M4 spline of smoothing length h_g (support 2 h_g). On a lattice of spacing d0
  with h_g = d0 the shifted splines sum to one, so a column of n particles gives n d0 exactly.
  The computational frame has det J = 1, so this is the depth above the local bed [length].
* level at x: h(x) + depth, the free-surface elevation y [length].
* pressure at (x, y): the Shepard interpolation sum_j V_j p_j W_ij / sum_j V_j W_ij over fluid
  particles around the probe's computational position (x, y - h(x)).
"""
from __future__ import annotations

import jax.numpy as jnp

from . import kernels
from . import state as st


def m4_1d(s, h):
    """1D M4 spline W(s) [1/length], normalized: integral over s equals 1; s (...,), h > 0."""
    q = jnp.abs(s) / h
    inner = 1.0 - 1.5 * q**2 + 0.75 * q**3
    outer = 0.25 * jnp.clip(2.0 - q, 0.0) ** 3
    return (2.0 / (3.0 * h)) * jnp.where(q < 1.0, inner, outer)


def depth(state: st.State, x, d0, h_gauge=None):
    """Water depth above the bed at gauges x (G,) [length] -> (G,) [length]."""
    h_gauge = d0 if h_gauge is None else h_gauge
    x = jnp.atleast_1d(jnp.asarray(x, state.xi.dtype))
    fluid = (state.kind == st.FLUID).astype(state.xi.dtype)
    k = m4_1d(state.xi[None, :] - x[:, None], h_gauge)
    return (d0 * d0) * jnp.sum(k * fluid[None, :], axis=1)


def level(state: st.State, bathymetry, x, d0, h_gauge=None):
    """Free-surface elevation y = h(x) + depth at gauges x (G,) -> (G,) [length]."""
    x = jnp.atleast_1d(jnp.asarray(x, state.xi.dtype))
    return bathymetry.h(x) + depth(state, x, d0, h_gauge)


def surface_profile(state: st.State, bathymetry, x, d0, h_gauge=None):
    """The free surface y(x) along a line of stations x (M,): the same as ``level``."""
    return level(state, bathymetry, x, d0, h_gauge)


def pressure(state: st.State, bathymetry, x, y, h):
    """Pressure at probes (x, y) (P,) [physical length] -> (P,), Shepard-interpolated from fluid
    particles within 2h (kernel smoothing length h) of the probe in (xi, zeta); 0 where no fluid
    particle is in reach."""
    x = jnp.atleast_1d(jnp.asarray(x, state.xi.dtype))
    zeta = jnp.atleast_1d(jnp.asarray(y, state.xi.dtype)) - bathymetry.h(x)
    r = kernels.safe_hypot(state.xi[None, :] - x[:, None], state.zeta[None, :] - zeta[:, None])
    w = kernels.w(r, h) * (state.kind == st.FLUID)[None, :]
    total = jnp.sum(w, axis=1)
    return jnp.sum(w * state.p[None, :], axis=1) / jnp.where(total > 0, total, 1.0) * (total > 0)
