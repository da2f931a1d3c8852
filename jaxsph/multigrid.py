"""An aggregation multigrid preconditioner for the PPE (METHOD.md §8).

Jacobi-preconditioned BiCGSTAB needs O(L / d0) iterations on the pressure Poisson equation (the
smooth error components decay slowly: 330 iterations a step on the paper's tank at d0 = 0.5 cm,
benchmarks/README.md). This V-cycle removes the smooth components on coarse grids, so the Krylov
method only has to fix what the cycle leaves.

Coarsening: the particles' computational positions (xi, zeta) are binned into square cells of
2 d0 (level 1), then 4 d0, 8 d0, ... (each cell the union of 2 x 2 cells below it), fixed by the
neighbor-search box, so every level has a static size; level 1 keeps only its occupied cells (at
most ``capacity``), the coarser grids are whole. The prolongation P is piecewise constant
(unsmoothed aggregation); the coarse operators are Galerkin products C = P^T (D^-1 A) P of the
Jacobi-scaled system, stored as (cells, (2 r + 1)^2) stencils over neighboring cells; the
coarsest level (<= ``COARSEST`` cells) is solved with a dense inverse. Smoother: weighted Jacobi,
one sweep before the coarse correction on the particles (the costly level: each sweep is a PPE
matvec) and one before and after on the cells. On the paper's tank at d0 = 0.5 cm (R = 6 cm,
warm start, tolerance 1e-8) BiCGSTAB needs 27 iterations with it against 321 with Jacobi
(benchmarks/README.md, "PPE preconditioners").

The preconditioner only changes how fast the Krylov method converges, never what it converges
to (the true residual is checked as before); its data are held out of differentiation
(``stop_gradient``): the solve's derivative is the implicit one, which does not depend on them.
"""
from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

COARSEST = 128  # cells at most on the level solved by a dense inverse
AUTO_MIN_PARTICLES = 2000  # "auto": multigrid from this many particles ...
AUTO_MAX_CELLS_PER_PARTICLE = 0.5  # ... if the level-1 cells are at most this many per particle,
AUTO_ALWAYS_PARTICLES = 10000  # and from this many particles whatever the box
OMEGA = 0.7  # Jacobi weight of the smoother
GAMMA = 1.5  # weight of the fine level's coarse correction (piecewise-constant P undershoots)


class Grid(NamedTuple):
    """The static cell hierarchy: level-1 origin and cell size [length], and per coarse level
    (shape (nx, nz), neighbor stencil radius r, the neighbor cells (cells, (2r+1)^2) with the
    sentinel `cells` outside, the parent map (cells,) and the destination of each stencil entry
    in the next level's flattened stencil, (cells * (2r+1)^2,), sentinel beyond its end)."""

    lower: tuple[float, float]
    cell: float
    shapes: tuple[tuple[int, int], ...]
    radius: tuple[int, ...]
    nbr: tuple[np.ndarray, ...]
    parent: tuple[np.ndarray, ...]
    dest: tuple[np.ndarray, ...]


def _offsets(r):
    o = np.arange(-r, r + 1)
    return np.stack(np.meshgrid(o, o, indexing="ij"), -1).reshape(-1, 2)  # (S, 2), slot = (dx+r)(2r+1) + dz+r


def _neighbors(shape, r):
    nx, nz = shape
    cx, cz = np.divmod(np.arange(nx * nz), nz)
    off = _offsets(r)
    jx, jz = cx[:, None] + off[:, 0], cz[:, None] + off[:, 1]
    inside = (jx >= 0) & (jx < nx) & (jz >= 0) & (jz < nz)
    return np.where(inside, jx * nz + jz, nx * nz).astype(np.int32), cx, cz


def grid(box_lower, box_upper, d0, reach, factor=2.0) -> Grid:
    """The hierarchy for a neighbor-search box [length], spacing d0 and pair reach (the neighbor
    list's cutoff plus skin) [length]: level 1 has cells of ``factor`` d0 and the stencil radius
    that covers the reach; coarser levels halve the cells per direction until at most COARSEST
    remain (radius 1 from level 2 on)."""
    cell = factor * d0
    shape = tuple(int(max(1, np.ceil((hi - lo) / cell))) for lo, hi in zip(box_lower, box_upper))
    shapes, radius, nbrs, parents, dests = [shape], [int(np.floor(reach / cell)) + 1], [], [], []
    while True:
        nx, nz = shapes[-1]
        r = radius[-1]
        nbr, cx, cz = _neighbors((nx, nz), r)
        nbrs.append(nbr)
        if nx * nz <= COARSEST:
            break
        pshape = (-(-nx // 2), -(-nz // 2))
        parent = (cx // 2) * pshape[1] + cz // 2
        r_next = (r + 1) // 2  # cells r apart have parents at most ceil(r / 2) apart
        jx, jz = np.divmod(np.minimum(nbr, nx * nz - 1), nz)
        dx, dz = jx // 2 - cx[:, None] // 2, jz // 2 - cz[:, None] // 2
        slot = (dx + r_next) * (2 * r_next + 1) + (dz + r_next)
        size_next = pshape[0] * pshape[1] * (2 * r_next + 1) ** 2
        dest = np.where(nbr < nx * nz, parent[:, None] * (2 * r_next + 1) ** 2 + slot, size_next)
        parents.append(parent.astype(np.int32))
        dests.append(dest.reshape(-1).astype(np.int32))
        shapes.append(pshape)
        radius.append(r_next)
    return Grid(tuple(float(v) for v in box_lower), cell, tuple(shapes), tuple(radius), tuple(nbrs),
                tuple(parents), tuple(dests))


def worthwhile(g: Grid, n: int) -> bool:
    """Whether the V-cycle is likely to pay for n particles (Config.ppe_precond = "auto").

    On the small flumes (2.6-4.6k particles, 1.3-1.7 level-1 cells per particle in the box) the
    step was 0.83-0.94x as fast as with Jacobi (level 1 compacted to its occupied cells; 0.67-0.70x
    over the whole grid): Jacobi needs only 42-53 iterations there; at 634 particles (hydrostatic, d0 = 2.5 cm) the
    fixed costs of the cycle outweigh the saved iterations; the tank at 3,000 and 11,000 particles
    (0.42 / 0.35 cells per particle) ran 1.9x / 2.3x faster (benchmarks/precond_cost.py). Jacobi's
    iterations grow with the water depth in particles: on PySPH's dam break at 23,600 particles
    (1.85 cells per particle) its first solve did not converge in 2,000 iterations, and from
    AUTO_ALWAYS_PARTICLES the multigrid is taken whatever the box (a threshold between the
    measured 4,600 and 23,600, not tuned further; benchmarks/pysph_compare.py)."""
    nx, nz = g.shapes[0]
    return n >= AUTO_ALWAYS_PARTICLES or (n >= AUTO_MIN_PARTICLES and nx * nz <= AUTO_MAX_CELLS_PER_PARTICLE * n)


class Hierarchy(NamedTuple):
    """Per step: the level-1 aggregate of each particle (N,) (sentinel M1 for eliminated rows and
    overflowing cells), the unknown mask (N,), the fine Jacobi diagonal D (N,), the coarse stencils per level (level 1:
    (M1, S) over its occupied cells, then (cells, S) on the full grids), the level-1 neighbor
    table (M1, S) and parents (M1,) (sentinels past the ends), the coarsest inverse."""

    agg: jax.Array
    unknown: jax.Array
    diag: jax.Array
    coef: tuple[jax.Array, ...]
    nbr1: jax.Array
    parent1: jax.Array
    inverse: jax.Array


def _center(r):
    return (2 * r + 1) ** 2 // 2


def capacity(g: Grid, n: int) -> int:
    """M1, the level-1 cells kept for n particles: the occupied ones, at most n / 2 (a cell holds
    ~4 particles; cells past the capacity are left out of the coarse correction, which only
    weakens the preconditioner). The whole grid when it is the coarsest level."""
    n1 = g.shapes[0][0] * g.shapes[0][1]
    return n1 if len(g.shapes) == 1 else int(min(n1, max(COARSEST, n // 2)))


def setup(g: Grid, matrix, unknown, diag, xi, zeta) -> Hierarchy:
    """Builds the coarse operators for the PPE on ``unknown`` (N,) rows: off-diagonal entries from
    ``matrix`` (a Stencil, (N, K, 1)), the full diagonal ``diag`` (N,) (nonzero on unknowns), the
    particles' computational positions xi, zeta (N,) [length]. Level 1 keeps only the occupied
    cells (the boxes of dam breaks are mostly air)."""
    nx, nz = g.shapes[0]
    r = g.radius[0]
    side = 2 * r + 1
    n1 = nx * nz
    n = xi.shape[0]
    m1 = capacity(g, n)
    cx = jnp.clip(jnp.floor((xi - g.lower[0]) / g.cell).astype(jnp.int32), 0, nx - 1)
    cz = jnp.clip(jnp.floor((zeta - g.lower[1]) / g.cell).astype(jnp.int32), 0, nz - 1)
    cell = jnp.where(unknown, cx * nz + cz, n1)
    if len(g.shapes) == 1:
        agg, nbr1, parent1 = cell, jnp.asarray(g.nbr[0]), jnp.zeros(0, jnp.int32)
    else:  # compact: the first m1 occupied cells, in cell order
        occupied = jnp.zeros(n1 + 1, bool).at[cell].set(True)[:n1]
        full_of = jnp.nonzero(occupied, size=m1, fill_value=n1)[0]
        compact = jnp.full(n1 + 1, m1, jnp.int32).at[full_of].set(jnp.arange(m1, dtype=jnp.int32)).at[n1].set(m1)
        agg = compact[cell]
        nbr1 = compact[jnp.asarray(np.vstack([g.nbr[0], np.full((1, side**2), n1, np.int32)]))[full_of]]
        n2 = g.shapes[1][0] * g.shapes[1][1]
        parent1 = jnp.asarray(np.append(g.parent[0], n2).astype(np.int32))[full_of]
    idx, c = matrix.idx, matrix.coef[..., 0]
    j = jnp.minimum(idx, n - 1)
    dx, dz = cx[j] - cx[:, None], cz[j] - cz[:, None]
    ok = (agg < m1)[:, None] & unknown[j] & (idx < n) & (jnp.abs(dx) <= r) & (jnp.abs(dz) <= r) & (c != 0)
    slot = (dx + r) * side + (dz + r)
    b = c / diag[:, None]  # the Jacobi-scaled off-diagonal entries of D^-1 A
    dest = jnp.where(ok, agg[:, None] * side**2 + slot, m1 * side**2)
    # the diagonal of D^-1 A is 1 on every unknown row
    center = jnp.where(agg < m1, agg * side**2 + _center(r), m1 * side**2)
    flat = jnp.zeros(m1 * side**2 + 1, diag.dtype).at[dest.reshape(-1)].add(jnp.where(ok, b, 0.0).reshape(-1))
    flat = flat.at[center].add(jnp.where(agg < m1, 1.0, 0.0))
    coefs = [flat[:-1].reshape(m1, side**2)]
    for lev, dest_l in enumerate(g.dest):
        shape_next = g.shapes[lev + 1]
        s_next = (2 * g.radius[lev + 1] + 1) ** 2
        size = shape_next[0] * shape_next[1] * s_next
        if lev == 0:  # the compact rows' destinations (unused rows: the sentinel)
            dest_l = jnp.asarray(np.vstack([dest_l.reshape(n1, -1), np.full((1, side**2), size, np.int32)]))[full_of]
        flat = jnp.zeros(size + 1, diag.dtype).at[dest_l.reshape(-1)].add(coefs[-1].reshape(-1))
        coefs.append(flat[:-1].reshape(-1, s_next))
    last = coefs[-1]
    nbr = nbr1 if len(coefs) == 1 else jnp.asarray(g.nbr[-1])
    m = last.shape[0]
    dense = jnp.zeros((m, m + 1), diag.dtype).at[np.arange(m)[:, None], nbr].add(last)[:, :m]
    empty = jnp.all(dense == 0, axis=1)
    dense = dense + jnp.diag(jnp.where(empty, 1.0, 0.0))
    inverse = jnp.linalg.inv(dense)
    inverse = jnp.where(jnp.all(jnp.isfinite(inverse)), inverse, 0.0)  # singular: no coarsest correction
    h = Hierarchy(agg, unknown, diag, tuple(coefs), nbr1, parent1, inverse)
    return lax.stop_gradient(h)


def _pad(x):
    return jnp.pad(x, (0, 1))  # index len(x) (a sentinel) reads 0


def _apply(coef, nbr, x):
    """Coarse stencil matvec: y_I = sum_s coef[I, s] x[nbr[I, s]] (x zero beyond its end)."""
    return jnp.sum(coef * _pad(x)[nbr], axis=1)


def preconditioner(g: Grid, h: Hierarchy, matvec):
    """r -> M r, one V-cycle for A x = r (A applied by ``matvec``, zero on eliminated rows):
    a Jacobi sweep, the coarse correction (scaled by GAMMA) and, on coarse levels, a second
    sweep. Linear in r (``jax.linear_transpose`` gives the preconditioner of the transpose)."""
    m1 = h.coef[0].shape[0]
    unknown, d = h.unknown, h.diag

    def level(lev, f):
        if lev == len(h.coef) - 1:
            return h.inverse @ f
        coef = h.coef[lev]
        nbr, parent = (h.nbr1, h.parent1) if lev == 0 else (g.nbr[lev], g.parent[lev])
        dl = coef[:, _center(g.radius[lev])]
        dl = jnp.where(dl > 0, dl, 1.0)
        x = OMEGA * f / dl
        n_next = h.coef[lev + 1].shape[0]
        rc = jax.ops.segment_sum(f - _apply(coef, nbr, x), parent, n_next + 1)[:n_next]
        x = x + _pad(level(lev + 1, rc))[parent]
        return x + OMEGA * (f - _apply(coef, nbr, x)) / dl

    def apply(r):
        f = jnp.where(unknown, r / d, 0.0)  # the Jacobi-scaled system D^-1 A x = D^-1 r
        x = OMEGA * f
        res = jnp.where(unknown, f - matvec(x) / d, 0.0)
        rc = jax.ops.segment_sum(res, h.agg, m1 + 1)[:m1]
        x = x + GAMMA * _pad(level(0, rc))[h.agg]
        return jnp.where(unknown, x, 0.0)

    return apply
