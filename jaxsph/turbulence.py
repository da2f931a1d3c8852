"""Sub-particle-scale (SPS) eddy viscosity: the Smagorinsky closure (``Config.eddy_viscosity``).

A 2D model with the laminar viscosity nu keeps the energy that a real bore loses in its turbulent
roller. The SPS closure of SPH (Gotoh, Shao & Memita 2004 for ISPH; Dalrymple & Rogers 2006)
adds the eddy viscosity of the scales below the particle spacing,

    nu_t = (C_s Delta)^2 |S|,   |S| = sqrt(2 S_ab S_ab),   S = (grad v + grad v^T) / 2,

with Delta = d0 and C_s = 0.12 their constant (``SMAGORINSKY``), and the predictor's viscous term
gains div(nu_t grad v): Morris's form, the pair coefficient (nu_t,i + nu_t,j) / 2 on the
dissipative Laplacian (eq. 6 on physical offsets, ``operators.dissipative_laplacian_stencil``),
first-order consistent for div(nu grad v) where nu varies. The transposed part div(nu_t grad v^T)
is left out, as in that form. Wall ghosts carry no eddy viscosity (their pairs with fluid take
half the fluid particle's): the closure's length scale falls to zero at a wall.
"""
from __future__ import annotations

import jax.numpy as jnp

from . import operators as op

SMAGORINSKY = 0.12  # C_s of Dalrymple & Rogers (2006), the SPH dam-break and breaking-wave value


def strain_rate(grad_u, grad_v):
    """|S| = sqrt(2 S_ab S_ab) [1/s] from the physical velocity gradients (N, 2) [d/dx, d/dy] of u
    and v: sqrt(2 u_x^2 + 2 v_y^2 + (u_y + v_x)^2)."""
    ux, uy = grad_u[:, 0], grad_u[:, 1]
    vx, vy = grad_v[:, 0], grad_v[:, 1]
    return jnp.sqrt(2.0 * (ux * ux + vy * vy) + (uy + vx) ** 2)


def smagorinsky_viscosity(grad_u, grad_v, length, fluid):
    """nu_t = length^2 |S| (N,) [length^2/s] on fluid particles, 0 on walls; length = C_s Delta."""
    return jnp.where(fluid, length * length * strain_rate(grad_u, grad_v), 0.0)


def eddy_stencil(dissipative: op.Stencil, nu_t) -> op.Stencil:
    """div(nu_t grad phi) (N, K, 1): the dissipative Laplacian's pair coefficients times
    (nu_t,i + nu_t,j) / 2; nu_t (N,). Every coefficient stays >= 0, so an explicit step with it
    alone never amplifies while dt <= 0.125 d0^2 / max nu_t; beside nu's term the adaptive step
    keeps dt <= 0.125 d0^2 / (nu + max nu_t) (``solver.adaptive_dt``)."""
    pair = 0.5 * (nu_t[:, None] + nu_t[dissipative.idx])
    return op.Stencil(dissipative.idx, dissipative.coef * pair[..., None])
