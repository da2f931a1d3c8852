"""Closed tanks on the computational lattice with fixed wall ghost particles (METHOD.md §7).

Wall particles sit on the same (xi, zeta) lattice as the fluid (spacing d0) in ``layers`` rows
below zeta = 0 and beside xi = 0 and xi = width, corners filled, so that the bottom ghosts follow
the curved bed exactly in physical space.
"""
from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from ..config import Config
from ..state import FLUID, WALL, State


def tank_particles(width, wall_top, d0, layers, fluid_mask_fn):
    """Lattice particles of a closed tank in (xi, zeta).

    Args:
      width: inner width [length] (a multiple of d0); wall_top: side-wall top in zeta [length];
      d0: spacing; layers: wall layers (>= ceil(2h/d0)); fluid_mask_fn(xi, zeta) -> bool (M,)
      choosing the fluid among inner lattice sites.
    Returns (xi, zeta, kind) NumPy arrays.
    """
    nx = int(round(width / d0))
    nz = int(np.ceil(wall_top / d0))
    i = np.arange(-layers, nx + layers)
    j = np.arange(-layers, nz)
    I, J = np.meshgrid(i, j, indexing="ij")
    xi, zeta = (I.ravel() + 0.5) * d0, (J.ravel() + 0.5) * d0
    inner = (I.ravel() >= 0) & (I.ravel() < nx) & (J.ravel() >= 0)
    fluid = inner & fluid_mask_fn(xi, zeta)
    wall = ~inner
    keep = fluid | wall
    kind = np.where(fluid, FLUID, WALL)[keep]
    return xi[keep], zeta[keep], kind.astype(np.int32)


def tank_config(width, wall_top, d0, layers, **kw) -> Config:
    margin = (layers + 2) * d0
    return Config(d0=d0, box_lower=(-margin, -margin), box_upper=(width + margin, wall_top + 4 * margin),
                  walls=(0.0, width, 0.0), **kw)


def initial_state(xi, zeta, kind, dtype) -> State:
    n = xi.size
    f = lambda a: jnp.asarray(a, dtype)
    z = jnp.zeros(n, dtype)
    # time is kept in float64 whatever the run's dtype: float32 time would drift past t_end
    return State(f(xi), f(zeta), z, z, z, z, jnp.zeros(n, bool), jnp.asarray(kind),
                 jnp.zeros((), jnp.float64), jnp.zeros((), jnp.int32), jnp.zeros((), jnp.int32))


def check_positive(name, v):
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be > 0, got {v!r}")


def check_multiple(name, v, d0):
    k = v / d0
    if abs(k - round(k)) > 1e-9 * max(1.0, k):
        raise ValueError(f"{name} = {v} must be a multiple of d0 = {d0}")
