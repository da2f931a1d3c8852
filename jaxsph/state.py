"""The state carried through the time loop, and its error bits.

All particles (fluid and fixed wall ghosts) live in one set of arrays, distinguished by ``kind``.
Positions are computational (xi, zeta); velocities are physical (u, v) (METHOD.md §3).
"""
from __future__ import annotations

from typing import NamedTuple

import jax

FLUID, WALL = 0, 1

# Status bits, carried in State.status and checked on the host between chunks.
NAN = 1
PPE_NOT_CONVERGED = 2
WALL_PENETRATION = 4
OUTSIDE_BOX = 8
NEIGHBOR_OVERFLOW = 16
DT_TOO_SMALL = 32

MESSAGES = {
    NAN: "NaN or inf in positions, velocities or pressure",
    PPE_NOT_CONVERGED: "the pressure Poisson solve did not converge (true residual above ppe_accept); "
                       "raise ppe_maxiter, check the time step, or use ppe_solver='scipy_gmres'",
    WALL_PENETRATION: "a fluid particle crossed a wall; reduce dt or enable the dynamic stabilizer",
    OUTSIDE_BOX: "a particle left the neighbor-search box; enlarge the domain (the flumes' headroom) or reduce dt",
    NEIGHBOR_OVERFLOW: "the neighbor list overflowed (or its kernel-support slots did) and could not be re-allocated",
    DT_TOO_SMALL: "the adaptive time step fell below its floor",
}


def describe(status: int) -> str:
    """Human-readable diagnosis of a status word."""
    return "; ".join(m for bit, m in MESSAGES.items() if status & bit) or "ok"


class State(NamedTuple):
    """Particle state; arrays are (N,).

    xi, zeta: computational positions [length]; u, v: physical velocity [length/s];
    p: pressure [mass/(length s^2)]; rho: kernel density <rho>_i of the last step
    [mass/length^3]; rho_target: each particle's relaxation target density [mass/length^3]
    (``Config.relaxation_target``; 0 until the first step sets it); p_rate: the last step's
    pressure change over its dt [mass/(length s^3)] (the PPE's extrapolated start,
    ``Config.ppe_guess``; 0 before the first step); free_surface: flags of the last step; kind: FLUID or WALL; t: time [s]; step: step count; status: error bits (0 = ok).
    """

    xi: jax.Array
    zeta: jax.Array
    u: jax.Array
    v: jax.Array
    p: jax.Array
    rho: jax.Array
    rho_target: jax.Array
    p_rate: jax.Array
    free_surface: jax.Array
    kind: jax.Array
    t: jax.Array
    step: jax.Array
    status: jax.Array
