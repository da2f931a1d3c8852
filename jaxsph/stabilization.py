"""Particle regularisation, in the (xi, zeta) frame (METHOD.md §6).

Each returns a correction; the step decides where it applies. Distances, kernels and unit
vectors are computational quantities, except where the dynamic stabilizer and the contact are
given a ``Geometry`` in the physical frame (``physical_geometry``, ``Config.kernel_frame``
"physical"): their distances, unit vectors, normals and corrections are then physical.
"""
from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from . import kernels
from ._xla import materialize
from .operators import Pairs, outward_normal


class Geometry(NamedTuple):
    """The pair offsets the close-pair stabilizers measure, each (N, K): dx, dy [length] and r,
    |r_ij| (1 on padding and coincident pairs, never 0)."""

    dx: jax.Array
    dy: jax.Array
    r: jax.Array


def frame_geometry(pr: Pairs) -> Geometry:
    """The (xi, zeta) offsets of the pairs (the paper's frame)."""
    return Geometry(pr.dx, pr.dy, pr.r)


def physical_geometry(pr: Pairs, y_phys) -> Geometry:
    """The physical offsets (dxi_ij, y_j - y_i) of the pairs, y_phys (N,) [length]. Under a steep
    bed the frame's distance is not the physical one: at |h'| = 2.5 two particles 1.07 d0 apart
    in a column by the wall were 0.90 d0 apart in (xi, zeta), and the frame's stabilizer fired on
    them (benchmarks/README.md, "A kernel round in the physical frame")."""
    dy = jnp.where(pr.mask, y_phys[pr.idx] - y_phys[:, None], 0.0)
    r2 = pr.dx * pr.dx + dy * dy
    return Geometry(pr.dx, dy, jnp.sqrt(jnp.where(pr.mask & (r2 > 0), r2, 1.0)))


def physical_normals(wall_normal, hp):
    """The frame's wall normals (``wall_normals``) as physical unit normals: a side wall xi =
    const is the vertical x = const, normal (+-1, 0) in both frames; the bed rows zeta = const
    have the physical normal (-h', 1) / sqrt(1 + h'^2) at the particle's xi. hp (N,) h'(xi)."""
    nx, nz = wall_normal
    bed = nz != 0
    norm = jnp.sqrt(1.0 + hp * hp)
    return jnp.where(bed, -hp * nz / norm, nx), jnp.where(bed, nz / norm, nz)


def xsph(pr: Pairs, u, v, fluid, eps):
    """XSPH (Monaghan 1994; METHOD.md §6.3): eps sum_j (m_j/rho_ij)(v_j - v_i) W_ij.

    With constant density m_j / rho_ij = V_j; only fluid neighbors contribute. -> (du, dv) (N,).
    """
    wv = jnp.where(pr.mask & fluid[pr.idx], pr.vol * pr.w, 0.0)
    u, v = materialize(u), materialize(v)  # gathered once each (_xla.materialize)
    return (eps * jnp.sum(wv * (u[pr.idx] - u[:, None]), 1),
            eps * jnp.sum(wv * (v[pr.idx] - v[:, None]), 1))


def onset(x, width):
    """The stabilizer's overlap profile: max(x, 0) for width 0 (a kink at x = 0); for width > 0
    [length] the C1 ramp x^2 / (2 width) on [0, width], x - width / 2 beyond (so the push starts
    smoothly and its derivative is continuous). x (...,) [length]."""
    if width <= 0:
        return jnp.maximum(x, 0.0)
    return jnp.where(x <= 0, 0.0, jnp.where(x < width, x * x / (2.0 * width), x - 0.5 * width))


def dynamic_stabilizer(pr: Pairs, fluid, d_ds, kappa, dt, wall_normal, smooth=0.0, geometry=None):
    """Dynamic stabilizer (Tsuruta, Khayyer, Gotoh 2013; METHOD.md §6.2, reading (a)).

    Fluid pairs closer than d_ds [length] get the relative normal velocity kappa (d_ds - r)/dt
    that restores d_ds over ~1/kappa steps, half each (equal masses; momentum-conserving).
    A wall particle j closer than d_ds pushes fluid particle i by the same rate, but along the
    wall's unit normal n_j only (``wall_normal`` (nx, nz) each (N,), zero on fluid and corner
    particles) and scaled by n_j . r_ij / r: the wall acts as a smooth plane. Pushing along
    r_ij instead (a wall taken as one more particle) drains the tangential momentum of anything
    sliding over the wall lattice: a thin dam-break front was braked by ~1e3 cm/s^2.
    smooth: the width of a C1 onset (``onset``) as a fraction of d_ds (0: the linear onset, whose
    kink at r = d_ds is a kink of the whole run in its inputs). geometry: the offsets measured
    (``Geometry``; default the frame's, ``frame_geometry``), with wall_normal in the same frame.
    Returns the rate corrections (N,) in that frame: (xi, zeta) rates, or physical velocities.
    """
    g = frame_geometry(pr) if geometry is None else geometry
    nx, nz = materialize(wall_normal[0]), materialize(wall_normal[1])
    fluid_j = fluid[pr.idx]
    close = pr.mask & fluid_j & (g.r < d_ds) & fluid[:, None]
    overlap = onset(d_ds - g.r, smooth * d_ds)
    du = jnp.where(close, 0.5 * kappa * overlap / dt, 0.0)
    ax, az = -jnp.sum(du * g.dx / g.r, 1), -jnp.sum(du * g.dy / g.r, 1)
    njx, njz = nx[pr.idx], nz[pr.idx]
    sep = -(njx * g.dx + njz * g.dy)  # n_j . (r_i - r_j)
    wall = pr.mask & ~fluid_j & fluid[:, None] & (g.r < d_ds)
    push = jnp.where(wall, kappa * overlap / dt * jnp.maximum(sep, 0.0) / g.r, 0.0)
    return ax + jnp.sum(push * njx, 1), az + jnp.sum(push * njz, 1)


def contact(pr: Pairs, rate_xi, rate_zeta, fluid, d_ds, wall_normal, geometry=None):
    """Inelastic contact of close pairs (the velocity half of ``Config.ds_mode="contact"``).

    Fluid pairs closer than d_ds [length] lose their approach velocity (v_j - v_i) . e_ij < 0,
    half each (momentum-conserving); a fluid particle closer than d_ds to wall particles loses its
    velocity into the wall along their mean normal. A projection, so its tangent map does not
    amplify (the velocity-mode DS makes each close pair an undamped spring of the tangent map).
    rate_xi, rate_zeta (N,): (xi, zeta) position rates, or the physical velocities with a physical
    ``geometry`` and normals (as in ``dynamic_stabilizer``). Returns their corrections (N,).
    """
    g = frame_geometry(pr) if geometry is None else geometry
    nx, nz = wall_normal
    fluid_j = fluid[pr.idx]
    ex, ez = g.dx / g.r, g.dy / g.r  # unit vector from i to j
    close = pr.mask & fluid_j & fluid[:, None] & (g.r < d_ds)
    vn = (rate_xi[pr.idx] - rate_xi[:, None]) * ex + (rate_zeta[pr.idx] - rate_zeta[:, None]) * ez
    a = jnp.where(close, 0.5 * jnp.minimum(vn, 0.0), 0.0)
    dxi, dzeta = jnp.sum(a * ex, 1), jnp.sum(a * ez, 1)
    sep = -(nx[pr.idx] * g.dx + nz[pr.idx] * g.dy)
    wall = pr.mask & ~fluid_j & fluid[:, None] & (g.r < d_ds)
    weight = jnp.where(wall, jnp.maximum(sep, 0.0) / g.r, 0.0)
    wx, wz = jnp.sum(weight * nx[pr.idx], 1), jnp.sum(weight * nz[pr.idx], 1)
    norm = kernels.safe_hypot(wx, wz)
    on = norm > 0
    wx, wz = jnp.where(on, wx / jnp.where(on, norm, 1.0), 0.0), jnp.where(on, wz / jnp.where(on, norm, 1.0), 0.0)
    into = jnp.minimum(rate_xi * wx + rate_zeta * wz, 0.0)
    return dxi - into * wx, dzeta - into * wz


def wall_guard(xi, zeta, u, v, hp, fluid, walls):
    """The last-resort wall contact (``Config.wall_guard``): a fluid particle that the step has
    carried past a wall plane (xi_min, xi_max, zeta_min = ``walls``) is mirrored back across it
    and loses its velocity into that wall (an inelastic contact in the (xi, zeta) frame: the
    computational rate (u, v - h' u) along the wall normal is set to 0, the other rate kept; on a
    sloping bed this is an oblique projection in the physical frame).
    A particle the pressure and the dynamic stabilizer left to cross a wall (spray hitting the bed
    faster than they act) would otherwise stop the run. xi, zeta (N,) the step's new positions,
    u, v (N,) physical velocities, hp (N,) h'(xi). Returns (xi, zeta, u, v, hit (N,) bool)."""
    xi_min, xi_max, zeta_min = walls
    low, high, below = fluid & (xi < xi_min), fluid & (xi > xi_max), fluid & (zeta < zeta_min)
    rate_xi, rate_zeta = u, v - hp * u
    rate_xi = jnp.where(low, jnp.maximum(rate_xi, 0.0), jnp.where(high, jnp.minimum(rate_xi, 0.0), rate_xi))
    rate_zeta = jnp.where(below, jnp.maximum(rate_zeta, 0.0), rate_zeta)
    xi = jnp.where(low, 2 * xi_min - xi, jnp.where(high, 2 * xi_max - xi, xi))
    zeta = jnp.where(below, 2 * zeta_min - zeta, zeta)
    hit = low | high | below
    return xi, zeta, jnp.where(hit, rate_xi, u), jnp.where(hit, rate_zeta + hp * rate_xi, v), hit


def wall_normals(xi, zeta, fluid, walls):
    """Unit normals (nx, nz) (N,) of the wall lattice in the (xi, zeta) frame, pointing into the
    tank (xi_min, xi_max, zeta_min = ``walls``); zero on fluid particles and in the corners."""
    xi_min, xi_max, zeta_min = walls
    side = jnp.where(xi < xi_min, 1.0, jnp.where(xi > xi_max, -1.0, 0.0))
    bottom = jnp.where(zeta < zeta_min, 1.0, 0.0)
    corner = (side != 0) & (bottom != 0)
    keep = ~fluid & ~corner
    return jnp.where(keep, side, 0.0), jnp.where(keep, bottom, 0.0)


def shifting(pr: Pairs, fluid, free_surface, *, d0, h, coeff, cap, min_neighbors, near=None):
    """Optimized particle shifting (Khayyer, Gotoh, Shimizu 2017; METHOD.md §6.1).

    grad C_i = sum_j V_j [1 + 0.2 (W_ij / W(d0))^4] grad_w_ij;  delta r = -coeff h^2 grad C,
    projected on the tangent (I - n n) at free-surface particles and their neighbors (``near``
    (N,) bool; default: those in ``pr``), with
    n = -sum V grad_w / |.|; zero for splashed particles (fewer than min_neighbors); capped at
    cap * d0. Returns (dxi, dzeta) (N,) [length], zero on walls.
    """
    w0 = kernels.w(d0, h)
    f = pr.vol * (1.0 + 0.2 * (pr.w / w0) ** 4)
    gcx, gcy = jnp.sum(f * pr.gx, 1), jnp.sum(f * pr.gy, 1)
    dx, dy = -coeff * h * h * gcx, -coeff * h * h * gcy
    nx, ny = outward_normal(pr)
    if near is None:
        near = free_surface | jnp.any(pr.mask & free_surface[pr.idx], 1)
    dot = dx * nx + dy * ny
    dx, dy = jnp.where(near, dx - dot * nx, dx), jnp.where(near, dy - dot * ny, dy)
    mag = kernels.safe_hypot(dx, dy)
    scale = jnp.where(mag > cap * d0, cap * d0 / jnp.where(mag > 0, mag, 1.0), 1.0)
    keep = fluid & (pr.count >= min_neighbors)
    return jnp.where(keep, dx * scale, 0.0), jnp.where(keep, dy * scale, 0.0)
