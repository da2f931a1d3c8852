"""The pressure Poisson equation (paper eq. 11 with the corrected sign; METHOD.md §4.1, §7, §8).

Rows:
* fluid particles off the free surface:  <lap p>_i = (rho0/dt) <div v*>_i + alpha (rho0_ref - <rho>_i)/dt^2
* wall ghost particles with fluid neighbors (Adami-type extrapolation with hydrostatic
  correction, METHOD.md §7 option A, solved implicitly in the same system):
      p_w sum_f W_wf - sum_f W_wf p_f = rho0 g . sum_f (r_w - r_f)_phys W_wf
  with physical offsets, so p_w = rho0 g (H - y_w) holds exactly for a hydrostatic field on any
  bed shape;
* free-surface fluid particles and wall particles without fluid neighbors: p = 0, eliminated
  (their entries are removed from the unknowns, not kept as identity rows).

The operator is not symmetric (SPH(2), c_trans, extrapolation rows), so the default solver is
BiCGSTAB with Jacobi preconditioning and a warm start from the previous pressure.
"""
from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from . import krylov
from .operators import Pairs, Stencil


class PPE(NamedTuple):
    """The assembled system: matrix stencil (N, K, 1), rhs (N,), unknown mask (N,)."""

    matrix: Stencil
    rhs: jax.Array
    unknown: jax.Array


def rhs_fluid(div_vstar, rho, rho0, rho0_ref, alpha, dt):
    """Eq. (11), corrected sign: (rho0/dt) div v* + alpha (rho0_ref - <rho>)/dt^2."""
    return rho0 / dt * div_vstar + alpha * (rho0_ref - rho) / dt**2


def assemble(pr: Pairs, laplacian: Stencil, fluid, free_surface, y_phys, div_vstar, rho,
             *, rho0, rho0_ref, alpha, dt, gravity) -> PPE:
    """Builds the PPE on all particles (fluid rows, wall extrapolation rows, Dirichlet p = 0)."""
    fluid_j = pr.mask & fluid[pr.idx]
    w_f = jnp.where(fluid_j, pr.w, 0.0)
    wall = ~fluid
    wall_active = wall & (jnp.sum(w_f, 1) > 0)
    unknown = (fluid & ~free_surface) | wall_active
    coef = jnp.where(fluid[:, None], laplacian.coef[..., 0], -w_f)
    dy = jnp.where(pr.mask, y_phys[pr.idx] - y_phys[:, None], 0.0)  # y_f - y_w for wall rows
    rhs_w = rho0 * gravity * jnp.sum(w_f * dy, 1)
    rhs = jnp.where(fluid, rhs_fluid(div_vstar, rho, rho0, rho0_ref, alpha, dt), rhs_w)
    return PPE(Stencil(pr.idx, coef[..., None]), jnp.where(unknown, rhs, 0.0), unknown)


def solve(ppe: PPE, p_guess, *, method, tol, maxiter) -> krylov.SolveResult:
    """Solves the PPE in float64 (matrix-free, Jacobi-preconditioned, warm-started)."""
    f64 = jnp.float64 if jax.config.jax_enable_x64 else jnp.float32
    a = Stencil(ppe.matrix.idx, ppe.matrix.coef.astype(f64))
    unknown = ppe.unknown
    diag = a.diagonal()[:, 0]
    diag = jnp.where(unknown & (diag != 0), diag, 1.0)

    def matvec(x):
        return jnp.where(unknown, a(jnp.where(unknown, x, 0.0))[:, 0], 0.0)

    res = krylov.solve(matvec, ppe.rhs.astype(f64), jnp.where(unknown, p_guess, 0.0).astype(f64),
                       method=method, precond=lambda r: r / diag, tol=tol, maxiter=maxiter)
    return res._replace(x=jnp.where(unknown, res.x, 0.0))
