"""The pressure Poisson equation (paper eq. 11 with the corrected sign; METHOD.md §4.1, §7, §8).

Rows:
* fluid particles off the free surface:  <lap p>_i = (rho0/dt) <div v*>_i + alpha (rho0_ref - <rho>_i)/dt^2
* wall ghost particles with fluid neighbors (Adami-type extrapolation with hydrostatic
  correction, METHOD.md §7 option A, solved implicitly in the same system):
      p_w sum_f W_wf - sum_f W_wf p_f = rho0 g . sum_f (r_w - r_f)_phys W_wf
  with physical offsets, so p_w = rho0 g (H - y_w) holds exactly for a hydrostatic field on any
  bed shape;
* free-surface fluid particles: a Dirichlet value, eliminated (known values move to the right-hand
  side; no identity rows). Either p = 0 at the particle (the paper's choice), or, with
  ``surface_offset``, the hydrostatic pressure at the particle's distance below the surface,
  p_s = rho0 g max(n_y, 0) delta with n the physical outward normal: free-surface particles
  sit half a spacing or more below the water line, and p = 0 there shifts the whole pressure
  field by rho0 g d0 / 2 (0.9 % L2 in the paper's tank at d0 = 0.5 cm). delta is d0 / 2
  (``depth="half_spacing"``) or read from the particle's kernel deficit (``depth="kernel"``,
  ``surface_pressure``), which also covers the second-row particles a steep bed flags;
* wall particles without fluid neighbors: p = 0, eliminated.

With a blended free surface (``Config.free_surface_width`` > 0, ``interior_weight``) a fluid row
is s_i (PPE row) + (1 - s_i) D_i (p_i - p_s,i), D_i the row's diagonal, with s_i rising smoothly
from 0 at <rho>_i = (beta - width) rho0_ref to 1 at the flag threshold beta rho0_ref: the
system, and so the run, then varies continuously with the particle positions (a flag flip is a
jump in the solution), which is what gradients and finite differences of a run need. Rows with
s_i = 0 are eliminated as before.

The operator is not symmetric (SPH(2), c_trans, extrapolation rows), so the default solver is
BiCGSTAB, preconditioned by Jacobi or an aggregation multigrid cycle (``jaxsph.multigrid``), warm-started
from the previous pressure, in float64 or (``precision="refined"``) as float32 solves inside float64
iterative refinement.
"""
from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from . import kernels, krylov
from ._xla import materialize
from .config import PPE_PRECISIONS as PRECISIONS, SURFACE_DEPTHS
from . import multigrid as mg
from .operators import Pairs, Stencil


class PPE(NamedTuple):
    """The assembled system A p = rhs, A p = matrix(p) + shift p: matrix stencil (N, K, 1), rhs
    (N,) (Dirichlet values already moved to it), unknown mask (N,), Dirichlet values (N,) (zero on
    unknowns), shift (N,) the extra diagonal of blended surface rows (zero elsewhere)."""

    matrix: Stencil
    rhs: jax.Array
    unknown: jax.Array
    known: jax.Array
    shift: jax.Array


def rhs_fluid(div_vstar, rho, rho0, rho0_ref, alpha, dt):
    """Eq. (11), corrected sign: (rho0/dt) div v* + alpha (rho0_ref - <rho>)/dt^2."""
    return rho0 / dt * div_vstar + alpha * (rho0_ref - rho) / dt**2


SURFACE_NORMAL_FLOOR = 0.1  # [1/h]: the floor of |m| in the regularized normal of surface_pressure


def interior_weight(ratio, beta, width):
    """s (N,) in [0, 1] (ratio = <rho>_i / rho0_ref): 0 below beta - width, 1 from beta on (the
    particles the flag leaves in the PPE), a C1 smoothstep between. Only flagged particles
    (ratio < beta) get s < 1: the ones near the threshold keep part of their PPE row."""
    t = jnp.clip((ratio - beta) / width + 1.0, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


@functools.lru_cache(maxsize=None)
def _half_plane_fraction():
    """(q, F): F(q), q = d / h in [-2, 2], the fraction of the M4 kernel's weight lying below a
    straight surface at distance d above the particle (a uniform continuum), increasing from 0 to 1
    (F(0) = 1/2). Tabulated once on a fine quadrature."""
    q = np.linspace(-2.0, 2.0, 801)
    x = np.linspace(-2.0, 2.0, 3201)
    with jax.ensure_compile_time_eval():  # a constant, also when first called inside jit
        w = np.asarray(kernels.w(np.hypot(x[None, :], q[:, None]), 1.0), np.float64)
    line = w.sum(1)
    f = np.concatenate([[0.0], np.cumsum(0.5 * (line[1:] + line[:-1]))])
    return q, f / f[-1]


def kernel_depth(ratio, h):
    """The distance d [length] of a particle below a straight free surface, in the pairs' frame,
    from its kernel density ratio = <rho>_i / rho0_ref: d = h F^-1(ratio) (``_half_plane_fraction``),
    (N,). A lattice surface row (ratio 0.76 at h = 1.2 d0) gives d0 / 2, the second row (0.99)
    3 d0 / 2; ratio below 1/2 (spray) gives d < 0."""
    q, f = _half_plane_fraction()
    return h * jnp.interp(ratio, jnp.asarray(f, ratio.dtype), jnp.asarray(q, ratio.dtype))


def physical_ratio(m, hp, ratio, h):
    """The kernel density ratio (N,) a particle would have at its physical distance from the surface;
    m = (m_xi, m_zeta) the missing support (``operators.missing_support``), (N,) x 2 [1/length].

    The computational frame is sheared where h' != 0: a straight surface tilts there and a
    particle sits at d_c = h F^-1(ratio) from it in the frame (``kernel_depth``), but at
    d_p = d_c / |J^-T n_c| physically (n_c the frame's unit outward normal, m / |m| with the floor
    of ``surface_pressure``; |J^-T n_c| = 1 / sqrt(1 + h'^2) under a flat physical surface). Returns
    max(ratio, F(d_p / h)): only raised, so a particle whose cut support the shear explains is not
    flagged (the paper's tank, R = 10 cm, d0 = 1.25 cm: second-row ratios 0.92-1.0, physically
    0.97-1.0), while a poorly defined normal (|m| small: ratio near 1) cannot flag anything."""
    mx, mz = m
    floor2 = (SURFACE_NORMAL_FLOOR / h) ** 2
    scale = jnp.sqrt((mx**2 + mz**2 + floor2) / ((mx - hp * mz) ** 2 + mz**2 + floor2))  # 1 / |J^-T n_c|
    d_c = kernel_depth(jnp.clip(ratio, 0.5, 1.0), h)
    q, f = _half_plane_fraction()
    raised = jnp.interp(d_c * scale / h, jnp.asarray(q, ratio.dtype), jnp.asarray(f, ratio.dtype))
    return jnp.where(ratio > 0.5, jnp.maximum(ratio, raised), ratio)


def covered(pr: Pairs, m, hp, fluid, y_phys, d0, cone=0.7071):
    """(N,) bool: a fluid neighbor of ``pr`` lies in the cone around the particle's physical outward
    normal (from the missing support m, (N,) x 2, J applied)
    (half-angle arccos(cone), 45 degrees by default) within 1.5 d0 (Marrone et al. 2010's scan,
    physical distances: dx_ij = dxi_ij, dy_ij = y_j - y_i). Such a particle is not at the surface,
    whatever its kernel ratio: under a bed steeper than h' ~ 2 the frame's support is a staircase
    of columns offset by h' d0, and ``physical_ratio`` still flags second and third rows."""
    mx, mz = m
    nx, ny = mx - hp * mz, mz
    nn = kernels.safe_hypot(nx, ny)
    nx, ny = nx / jnp.where(nn > 0, nn, 1.0), ny / jnp.where(nn > 0, nn, 1.0)
    dy = y_phys[pr.idx] - y_phys[:, None]
    r = kernels.safe_hypot(pr.dx, dy)
    ahead = pr.dx * nx[:, None] + dy * ny[:, None]
    hit = pr.mask & fluid[pr.idx] & (r < 1.5 * d0) & (ahead > cone * r)
    return jnp.any(hit, 1) & (nn > 0)


def surface_pressure(m, hp, free_surface, *, rho0, gravity, d0, h, depth="half_spacing", ratio=None,
                     beta=None, physical_kernel=False):
    """p_s = rho0 g max(n_y, 0) delta where ``free_surface`` (N,) is set (0 elsewhere).

    n: the physical outward normal from the missing support m = -sum_j V_j grad_w_ij ((N,) x 2,
    ``operators.missing_support``; J applied), normalized with a
    floor, n = m / sqrt(|m|^2 + (0.1 / h)^2). At a flat lattice surface |m| h = 0.56, so n_y =
    0.984 there (p_s 1.6 % below rho0 g d0 / 2); where m vanishes (a flagged particle supported
    on all sides) the offset goes smoothly to 0. The plain normalization m / |m| has a derivative
    ~ 1 / |m|: in a sloshing run it amplified the tangent (d gauge / d bed) 500-fold in one step.

    depth = "half_spacing": delta = d0 / 2, the depth of a lattice surface row. "kernel": the larger
    of that and the physical distance to the surface read from the kernel deficit,
    ``kernel_depth(min(ratio, beta), h)`` (ratio (N,) = <rho>_i / rho0_ref, beta the flag
    threshold) in the computational frame, divided by |J^-T n_c| (n_c the computational unit
    normal) to make it physical: d0 / 2 on the top row (exact there for a lattice; the kernel
    estimate scatters by +-0.08 d0), the kernel depth on the deeper flagged particles. Under a
    steep bed the computational frame is sheared: the surface tilts there (slope |h'|), the
    kernel sees the second row at 1 / sqrt(1 + h'^2) of its depth and flags it, and d0 / 2 then
    sets it a spacing too shallow (the paper's tank, R = 10 cm, d0 = 1.25 cm: 18 such particles
    clear of the walls, p_s 1.08-1.11 rho0 g d0 low); the kernel depth is 0.30-0.34 low there (the
    staircase tilts the estimated normal, which scales the value by n_y). With ``physical_kernel``
    (``Config.kernel_frame`` "physical") the kernel depth is already physical: n_y times it.
    """
    if depth not in SURFACE_DEPTHS:
        raise ValueError(f"surface_pressure: depth must be one of {SURFACE_DEPTHS}, got {depth!r}")
    mx, mz = m
    mx_phys, my_phys = mx - hp * mz, mz
    floor2 = (SURFACE_NORMAL_FLOOR / h) ** 2
    n_y = my_phys / jnp.sqrt(mx_phys**2 + my_phys**2 + floor2)
    value = jnp.maximum(n_y, 0.0) * 0.5 * d0
    if depth == "kernel":
        # n_y delta = n_y d_c / |J^-T n_c| = m_z |m| d_c / |J^-T m|^2, floored as above
        if physical_kernel:
            vertical = n_y
        else:
            vertical = mz * jnp.sqrt(mx**2 + mz**2 + floor2) / (mx_phys**2 + my_phys**2 + floor2)
        d_c = jnp.maximum(kernel_depth(jnp.minimum(ratio, beta), h), 0.0)
        value = jnp.maximum(value, jnp.maximum(vertical, 0.0) * d_c)
    return jnp.where(free_surface, rho0 * gravity * value, 0.0)


def assemble(pr: Pairs, laplacian: Stencil, fluid, free_surface, y_phys, div_vstar, rho,
             *, rho0, rho0_ref, alpha, dt, gravity, p_surface=None, interior=None) -> PPE:
    """Builds the PPE on all particles: fluid rows, wall extrapolation rows, Dirichlet values
    ``p_surface`` (N,) on free-surface particles (None: p = 0). With ``interior`` (N,), the
    weights s of ``interior_weight``, fluid rows are blended (module docstring) and
    ``free_surface`` is ignored: rows with s = 0 are eliminated."""
    fluid_j = pr.mask & fluid[pr.idx]
    w_f = jnp.where(fluid_j, pr.w, 0.0)
    wall = ~fluid
    wall_active = wall & (jnp.sum(w_f, 1) > 0)
    lap = laplacian.coef[..., 0]
    rhs_f = rhs_fluid(div_vstar, rho, rho0, rho0_ref, alpha, dt)
    p_s = jnp.zeros_like(rhs_f) if p_surface is None else p_surface
    shift = jnp.zeros_like(rhs_f)
    if interior is None:
        unknown = (fluid & ~free_surface) | wall_active
    else:
        s = jnp.where(fluid, interior, 1.0)
        unknown = (fluid & (s > 0)) | wall_active
        d = -jnp.sum(lap, 1)  # the diagonal D_i of the fluid row
        lap = s[:, None] * lap
        shift = jnp.where(fluid, (1 - s) * d, 0.0)
        rhs_f = s * rhs_f + (1 - s) * d * p_s
    coef = jnp.where(fluid[:, None], lap, -w_f)
    dy = jnp.where(pr.mask, y_phys[pr.idx] - y_phys[:, None], 0.0)  # y_f - y_w for wall rows
    rhs_w = rho0 * gravity * jnp.sum(w_f * dy, 1)
    rhs = jnp.where(fluid, rhs_f, rhs_w)
    matrix = Stencil(pr.idx, coef[..., None])
    known = jnp.where(unknown, 0.0, p_s)
    if p_surface is not None:  # move the known values to the right-hand side
        rhs = rhs - matrix(known)[:, 0]
    return PPE(matrix, jnp.where(unknown, rhs, 0.0), unknown, known, shift)


ROW_BLOCK = 32  # XLA's CPU compiler splits a longer row sum into a reduce-window and a reduce


def row_sum(a):
    """(N,) sums of a (N, K) over K, in blocks of ROW_BLOCK columns: a (23,618, 34) PPE matvec
    0.49 against 0.69 ms summed whole, 0.56 against 0.85 ms at 38 slots (benchmarks/README.md,
    "The PPE's vectors materialized"); the same sum up to K = ROW_BLOCK."""
    blocks = [jnp.sum(a[:, i:i + ROW_BLOCK], axis=1) for i in range(0, a.shape[1], ROW_BLOCK)]
    return functools.reduce(jnp.add, blocks)


def matvec(ppe: PPE, dtype=None):
    """x -> A x restricted to the unknowns (zero on eliminated entries), optionally in ``dtype``:
    sum_k c_ik x_j - (sum_k c_ik - shift_i) x_i, x materialized first (``_xla.materialize``: fused
    into the gather, x's producer ran once per stencil entry), the rows summed by ``row_sum``."""
    coef = ppe.matrix.coef[..., 0] if dtype is None else ppe.matrix.coef[..., 0].astype(dtype)
    idx = ppe.matrix.idx
    diag = jnp.sum(coef, axis=1) - (ppe.shift if dtype is None else ppe.shift.astype(dtype))

    def apply(x):
        x = materialize(jnp.where(ppe.unknown, x, 0.0))
        y = row_sum(coef * x[idx]) - diag * x
        return jnp.where(ppe.unknown, y, 0.0)

    return apply


def system(ppe: PPE):
    """(A in float64, its diagonal (N,), 1 on eliminated rows, and the f64 dtype) of ``ppe``."""
    f64 = jnp.float64 if jax.config.jax_enable_x64 else jnp.float32
    a64 = Stencil(ppe.matrix.idx, ppe.matrix.coef.astype(f64))
    diag = a64.diagonal()[:, 0] + ppe.shift.astype(f64)
    return a64, jnp.where(ppe.unknown & (diag != 0), diag, 1.0), f64


def multigrid_setup(ppe: PPE, grid, xi, zeta):
    """The multigrid hierarchy of ``ppe``'s matrix (``jaxsph.multigrid.setup``, float64) on the
    cells ``grid``, the particles at computational xi, zeta (N,): what ``solve(..., hierarchy=)``
    takes, so that solves of one matrix (a step's PPE and its re-projections) share one set-up."""
    a64, diag, _ = system(ppe)
    return mg.setup(grid, a64, ppe.unknown, diag, xi, zeta)


def solve(ppe: PPE, p_guess, *, method, tol, maxiter, fallback=None, accept=None, multigrid=None,
          fallback_multigrid=None, precision="float64", inner_tol=1e-4, cycle="W", hierarchy=None):
    """Solves the PPE to a float64 true residual (matrix-free, warm-started), Jacobi-preconditioned
    or, with ``multigrid`` = (grid, xi, zeta) (a ``jaxsph.multigrid.Grid`` and the computational
    positions (N,)), preconditioned by one aggregation multigrid cycle (``cycle``: "W" or "V",
    ``jaxsph.multigrid.preconditioner``).

    precision: "float64" (the Krylov method and its preconditioner) or "refined" (float32 Krylov
    solves to ``inner_tol``, float32-preconditioned, inside float64 iterative refinement,
    ``krylov.refine``); the true residual is always float64 and held to ``tol``.

    With ``fallback`` (a krylov method) and ``accept``: a solve whose true residual exceeds
    ``accept`` (a BiCGSTAB breakdown or stagnation) is redone in float64 with the fallback method,
    started from where the first stopped; with ``fallback_multigrid`` (as ``multigrid``) the
    second solve is instead ``method`` again, preconditioned by the V-cycle, whose set-up then
    runs only when the first solve failed (a Jacobi solve can stall outright where the water is
    deep in particles). ``hierarchy``: ``multigrid``'s set-up done already (``multigrid_setup`` of
    this matrix), used instead of setting it up again. Returns (SolveResult, used_fallback).
    """
    if precision not in PRECISIONS:
        raise ValueError(f"PPE precision must be one of {PRECISIONS}, got {precision!r}")
    a64, diag, f64 = system(ppe)
    if f64 == jnp.float32:
        precision = "float64"  # nothing lower to go to
    unknown = ppe.unknown
    rhs = ppe.rhs.astype(f64)
    a = matvec(ppe, f64)
    transpose = lambda m: (lambda r: jax.linear_transpose(m, r)(r)[0])

    def preconditioners(mgrid, dtype=f64, apply=a, h=None):
        """(M, M^T) in dtype: Jacobi (its own transpose) or, with mgrid, one multigrid cycle (set
        up in float64 unless ``h`` is that set-up; its fine-level matvec ``apply``, in dtype) and
        its transpose."""
        if mgrid is None:
            d = diag.astype(dtype)
            m = lambda r: r / d
            return m, m
        g, xi, zeta = mgrid
        if h is None:
            h = mg.setup(g, a64, unknown, diag, xi, zeta)
        if dtype != f64:
            h = jax.tree.map(lambda v: v.astype(dtype) if jnp.issubdtype(v.dtype, jnp.floating) else v, h)
        m = mg.preconditioner(g, h, apply, cycle)
        return m, transpose(m)

    def go(meth, x0, pc, low=None):
        return krylov.solve(a, rhs, x0, method=meth, precond=pc[0], precond_t=pc[1], tol=tol, maxiter=maxiter,
                            low=low)

    start = jnp.where(unknown, p_guess, 0.0).astype(f64)
    if precision == "refined":
        a32 = matvec(ppe, jnp.float32)
        m32, m32t = preconditioners(multigrid, jnp.float32, a32, hierarchy)
        res = go(method, start, (None, None), krylov.Low(a32, m32, m32t, inner_tol))
        first = None
    else:
        first = preconditioners(multigrid, h=hierarchy)
        res = go(method, start, first)
    used = jnp.zeros((), bool)
    if fallback is not None:
        used = ~(res.residual <= accept)  # NaN residual (breakdown) included
        restart = jnp.where(jnp.isfinite(res.x), res.x, start)
        if fallback_multigrid is None:  # float64, the first preconditioner where it was float64
            meth, pcs = fallback, lambda: first if precision == "float64" else preconditioners(multigrid, h=hierarchy)
        else:  # the first method again, V-cycle-preconditioned (jax's GMRES stops on the
            # preconditioned residual, which the V-cycle can shrink while the true one stays)
            meth, pcs = method, lambda: preconditioners(fallback_multigrid)  # set up inside the branch
        second = lambda r: go(meth, restart, pcs())._replace(iterations=r.iterations,
                                                            initial_residual=r.initial_residual)
        res = jax.lax.cond(used, second, lambda r: r, res)
    return res._replace(x=jnp.where(unknown, res.x, ppe.known.astype(res.x.dtype))), used
