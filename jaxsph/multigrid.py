"""An aggregation multigrid preconditioner for the PPE (METHOD.md §8).

Jacobi-preconditioned BiCGSTAB needs O(L / d0) iterations on the pressure Poisson equation (the
smooth error components decay slowly: 330 iterations a step on the paper's tank at d0 = 0.5 cm,
benchmarks/README.md). A multigrid cycle (by default a W-cycle over the cell levels, a V-cycle on
request: ``preconditioner``) removes the smooth components on coarse grids, so the Krylov method
only has to fix what the cycle leaves.

Coarsening: the particles' computational positions (xi, zeta) are binned into square cells of
2 d0 (level 1), then 4 d0, 8 d0, ... (each cell the union of 2 x 2 cells below it), fixed by the
neighbor-search box, so every level has a static size; level 1 keeps only its occupied cells (at
most ``capacity``), and so does every coarser level (``capacities``; the driver sizes them at 1.25x
the cells the state occupies, ``sized``, and grows them when the water spreads). The prolongation P is piecewise constant
(unsmoothed aggregation); the coarse operators are Galerkin products C = P^T (D^-1 A) P of the
Jacobi-scaled system, stored as (cells, (2 r + 1)^2) stencils over neighboring cells; the first
level that keeps at most ``COARSEST`` cells is the coarsest, solved with a dense inverse (``depth``:
the grid's own levels below it are not used). Smoother: weighted Jacobi,
one sweep before the coarse correction on the particles (the costly level: each sweep is a PPE
matvec) and one before and after on the cells. On the paper's tank at d0 = 0.5 cm (R = 6 cm,
warm start, tolerance 1e-8) BiCGSTAB needed 27 iterations with the V-cycle against 321 with
Jacobi (benchmarks/README.md, "PPE preconditioners"), 19 with the W-cycle ("Multigrid cycles").

The preconditioner only changes how fast the Krylov method converges, never what it converges
to (the true residual is checked as before); its data are held out of differentiation
(``stop_gradient``): the solve's derivative is the implicit one, which does not depend on them.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

from ._xla import materialize

COARSEST = 128  # cells at most on the level solved by a dense inverse
DENSE_MAX = COARSEST  # the first cell level that keeps at most this many cells is the dense one (``depth``)
AUTO_MIN_PARTICLES = 2000  # "auto": multigrid from this many particles ...
AUTO_MAX_CELLS_PER_PARTICLE = 0.5  # ... if the level-1 cells are at most this many per particle,
AUTO_ALWAYS_PARTICLES = 10000  # and from this many particles whatever the box
OMEGA = 0.7  # Jacobi weight of the smoother
GAMMA = 1.5  # weight of the fine level's coarse correction (piecewise-constant P undershoots)


class Grid(NamedTuple):
    """The static cell hierarchy: level-1 origin and cell size [length], and per coarse level
    (shape (nx, nz), neighbor stencil radius r, the neighbor cells (cells, (2r+1)^2) with the
    sentinel `cells` outside, the parent map (cells,) and the destination of each stencil entry
    in the next level's flattened stencil, (cells * (2r+1)^2,), sentinel beyond its end);
    ``capacity``: the cells kept per level (``capacities``; () for the bound from the particle
    count)."""

    lower: tuple[float, float]
    cell: float
    shapes: tuple[tuple[int, int], ...]
    radius: tuple[int, ...]
    nbr: tuple[np.ndarray, ...]
    parent: tuple[np.ndarray, ...]
    dest: tuple[np.ndarray, ...]
    capacity: tuple[int, ...] = ()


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
    """Whether the multigrid cycle is likely to pay for n particles (Config.ppe_precond = "auto").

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
    overflowing cells), the unknown mask (N,), the fine Jacobi diagonal D (N,), and per coarse
    level, over its occupied cells only (M_l of them, ``capacities``): the stencils (M_l, S_l),
    the neighbor tables (M_l, S_l) and, but on the coarsest, the parents (M_l,) (sentinels past
    the ends: M_l in the tables, the next level's M_{l+1} in the parents); the coarsest inverse."""

    agg: jax.Array
    unknown: jax.Array
    diag: jax.Array
    coef: tuple[jax.Array, ...]
    nbr: tuple[jax.Array, ...]
    parent: tuple[jax.Array, ...]
    inverse: jax.Array


def _center(r):
    return (2 * r + 1) ** 2 // 2


def capacity(g: Grid, n: int) -> int:
    """M1, the level-1 cells kept for n particles: the occupied ones, at most n / 2 (a cell holds
    ~4 particles; cells past the capacity are left out of the coarse correction, which only
    weakens the preconditioner). The whole grid when it is the coarsest level."""
    n1 = g.shapes[0][0] * g.shapes[0][1]
    return n1 if len(g.shapes) == 1 else int(min(n1, max(COARSEST, n // 2)))


def capacities(g: Grid, n: int) -> tuple[int, ...]:
    """M_l per level: the grid's own ``capacity`` where it has one (``sized``), else the bound
    from the particle count: M1 = ``capacity``, then half the level below (a parent has up to 4
    children; a film one cell deep gives 2), at least COARSEST, at most the whole grid. The bound
    is mostly padding for water in bulk (PySPH's dam break, 23,618 particles: 5,199 / 1,350 / 349
    cells occupied on levels 1-3 against 11,809 / 5,905 / 2,808; benchmarks/mg_capacity.py)."""
    if g.capacity:
        return g.capacity
    out = [capacity(g, n)]
    for nx, nz in g.shapes[1:]:
        out.append(int(min(nx * nz, max(COARSEST, -(-out[-1] // 2)))))
    return tuple(out)


def occupancy(g: Grid, xi, zeta, mask) -> tuple[int, ...]:
    """The cells occupied on each level (NumPy, on the host) by the particles where ``mask``
    (N,) bool, at computational positions xi, zeta (N,) [length]: level 1 bins them as ``setup``
    does, each level above holds the parents of the one below."""
    nx, nz = g.shapes[0]
    xi, zeta, mask = np.asarray(xi), np.asarray(zeta), np.asarray(mask, bool)
    cx = np.clip(np.floor((xi[mask] - g.lower[0]) / g.cell).astype(np.int64), 0, nx - 1)
    cz = np.clip(np.floor((zeta[mask] - g.lower[1]) / g.cell).astype(np.int64), 0, nz - 1)
    cells = np.unique(cx * nz + cz)
    out = [int(cells.size)]
    for parent in g.parent:
        cells = np.unique(parent[cells])
        out.append(int(cells.size))
    return tuple(out)


def sized(g: Grid, occupied, n: int, margin: float = 1.25) -> tuple[int, ...]:
    """Capacities for ``occupied`` cells per level (``occupancy``): ``margin`` x each, at least
    COARSEST, at most the bound from the particle count n; the grid's last level keeps the bound.
    The first level sized to COARSEST cells is the dense one (``depth``)."""
    bound = capacities(g._replace(capacity=()), n)
    return tuple(b if i == len(bound) - 1 else int(min(b, max(COARSEST, math.ceil(margin * o))))
                 for i, (b, o) in enumerate(zip(bound, occupied)))


def depth(g: Grid, ms) -> int:
    """The cell levels a cycle uses for capacities ``ms`` (``capacities``): down to the first that
    keeps at most DENSE_MAX cells, solved with a dense inverse of its capacity; the grid's levels
    below it are dropped. The grid itself stops where a level's whole grid holds at most COARSEST
    cells, which in a dam break's mostly dry box comes levels later: PySPH's dam break sized to its
    water keeps 6,632 / 1,754 / 455 / 128 / 128 / 49 cells on levels 1-6, and the W-cycle visited
    levels 5 and 6 16 and 32 times a cycle, each visit a handful of tiny operations, for a coarse
    solve no better than level 4's exact one (benchmarks/README.md, "The coarsest level").
    DENSE_MAX = 0: every level of the grid (the former hierarchy)."""
    for lev in range(len(g.shapes)):
        if ms[lev] <= DENSE_MAX:
            return lev + 1
    return len(g.shapes)


def _compact(full, n_full, m):
    """The first m occupied cells of a grid of n_full, in cell order: (full_of (m,), the map
    (n_full + 1,) from a full index to its compact one, m for the unoccupied, overflowing and the
    sentinel n_full); full (k,) the full cell of each row below (n_full: none)."""
    occupied = jnp.zeros(n_full + 1, bool).at[full].set(True)[:n_full]
    full_of = jnp.nonzero(occupied, size=m, fill_value=n_full)[0]
    to = jnp.full(n_full + 1, m, jnp.int32).at[full_of].set(jnp.arange(m, dtype=jnp.int32)).at[n_full].set(m)
    return full_of, to


def _padded(table, sentinel):
    """A static (cells, ...) table with one sentinel row appended (jnp)."""
    return jnp.asarray(np.concatenate([table, np.full((1,) + table.shape[1:], sentinel, table.dtype)]))


def setup(g: Grid, matrix, unknown, diag, xi, zeta) -> Hierarchy:
    """Builds the coarse operators for the PPE on ``unknown`` (N,) rows: off-diagonal entries from
    ``matrix`` (a Stencil, (N, K, 1)), the full diagonal ``diag`` (N,) (nonzero on unknowns), the
    particles' computational positions xi, zeta (N,) [length]. Every level keeps only its
    occupied cells (the boxes of dam breaks are mostly air): a cell is occupied if an unknown
    lies in it, on level 1, or if one of its children is, above."""
    nx, nz = g.shapes[0]
    r = g.radius[0]
    side = 2 * r + 1
    n1 = nx * nz
    n = xi.shape[0]
    ms = capacities(g, n)
    m1 = ms[0]
    cx = jnp.clip(jnp.floor((xi - g.lower[0]) / g.cell).astype(jnp.int32), 0, nx - 1)
    cz = jnp.clip(jnp.floor((zeta - g.lower[1]) / g.cell).astype(jnp.int32), 0, nz - 1)
    cell = jnp.where(unknown, cx * nz + cz, n1)
    full_of, to = _compact(cell, n1, m1)
    agg = to[cell]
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
    coefs, nbrs, parents = [flat[:-1].reshape(m1, side**2)], [], []
    levels = depth(g, ms)
    for lev in range(levels):
        n_l = g.shapes[lev][0] * g.shapes[lev][1]
        nbrs.append(to[_padded(g.nbr[lev], n_l)[full_of]])  # (M_l, S_l) in compact numbering
        if lev == levels - 1:
            break
        n_next = g.shapes[lev + 1][0] * g.shapes[lev + 1][1]
        s_next = (2 * g.radius[lev + 1] + 1) ** 2
        m_next = ms[lev + 1]
        parent_full = _padded(g.parent[lev], n_next)[full_of]  # (M_l,)
        dest_full = _padded(g.dest[lev].reshape(n_l, -1), n_next * s_next)[full_of]  # (M_l, S_l)
        full_of, to = _compact(parent_full, n_next, m_next)
        parents.append(to[parent_full])
        # the Galerkin product's destinations in the next level's compact stencil rows
        into = to[jnp.minimum(dest_full // s_next, n_next)]
        dest = jnp.where(into < m_next, into * s_next + dest_full % s_next, m_next * s_next)
        flat = jnp.zeros(m_next * s_next + 1, diag.dtype).at[dest.reshape(-1)].add(coefs[-1].reshape(-1))
        coefs.append(flat[:-1].reshape(m_next, s_next))
    last, nbr = coefs[-1], nbrs[-1]
    m = last.shape[0]
    dense = jnp.zeros((m, m + 1), diag.dtype).at[np.arange(m)[:, None], nbr].add(last)[:, :m]
    empty = jnp.all(dense == 0, axis=1)
    dense = dense + jnp.diag(jnp.where(empty, 1.0, 0.0))
    inverse = jnp.linalg.inv(dense)
    inverse = jnp.where(jnp.all(jnp.isfinite(inverse)), inverse, 0.0)  # singular: no coarsest correction
    h = Hierarchy(agg, unknown, diag, tuple(coefs), tuple(nbrs), tuple(parents), inverse)
    return lax.stop_gradient(h)


def _pad(x):
    return jnp.pad(x, (0, 1))  # index len(x) (a sentinel) reads 0


def _apply(coef, nbr, x):
    """Coarse stencil matvec: y_I = sum_s coef[I, s] x[nbr[I, s]] (x zero beyond its end), x
    materialized first (``_xla.materialize``)."""
    return jnp.sum(coef * materialize(_pad(x))[nbr], axis=1)


CYCLES = ("W", "V")  # the coarse levels' recursion (Config.multigrid_cycle)


def preconditioner(g: Grid, h: Hierarchy, matvec, cycle: str = "W"):
    """r -> M r, one multigrid cycle for A x = r (A applied by ``matvec``, zero on eliminated
    rows): a Jacobi sweep, the coarse correction (scaled by GAMMA) and, on coarse levels, a second
    sweep. ``cycle``: "V" (each coarse level corrected once) or "W" (each cell level corrected
    twice from the level below it, the particles once: the cells cost a fraction of a particle
    matvec). The W-cycle cut BiCGSTAB's iterations 27 -> 13 on PySPH's dam break and 25 -> 19 on the
    paper's tank, the solve 0.65x and 0.99-1.07x (benchmarks/README.md, "Multigrid cycles"); its second
    correction is a two-trip ``fori_loop``, traced once (unrolled, the levels' 2^l visits took the
    step's compile from 7 to 32 s). Linear in r (``jax.linear_transpose`` gives the
    preconditioner of the transpose)."""
    if cycle not in CYCLES:
        raise ValueError(f"multigrid cycle must be one of {CYCLES}, got {cycle!r}")
    m1 = h.coef[0].shape[0]
    unknown, d = h.unknown, h.diag

    def level(lev, f):
        if lev == len(h.coef) - 1:
            return h.inverse @ f
        coef = h.coef[lev]
        nbr, parent = h.nbr[lev], h.parent[lev]
        dl = coef[:, _center(g.radius[lev])]
        dl = jnp.where(dl > 0, dl, 1.0)
        x = OMEGA * f / dl
        n_next = h.coef[lev + 1].shape[0]

        def correct(x):
            rc = jax.ops.segment_sum(f - _apply(coef, nbr, x), parent, n_next + 1)[:n_next]
            return x + _pad(level(lev + 1, rc))[parent]

        x = correct(x) if cycle == "V" else lax.fori_loop(0, 2, lambda _, x: correct(x), x)
        return x + OMEGA * (f - _apply(coef, nbr, x)) / dl

    def apply(r):
        f = jnp.where(unknown, r / d, 0.0)  # the Jacobi-scaled system D^-1 A x = D^-1 r
        x = OMEGA * f
        res = jnp.where(unknown, f - matvec(x) / d, 0.0)
        rc = jax.ops.segment_sum(res, h.agg, m1 + 1)[:m1]
        x = x + GAMMA * _pad(materialize(level(0, rc)))[h.agg]  # level 1 computed once, not per particle
        return jnp.where(unknown, x, 0.0)

    return apply
