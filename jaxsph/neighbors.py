"""Neighbor search on jax-md cell lists in a non-periodic box (walls are particles).

The list is jax-md's Dense format: ``idx`` of shape (N, K) with padding index N, a fixed
capacity K chosen at allocation, an overflow bit carried in the list, and a Verlet skin:
the list holds every pair closer than ``cutoff + skin`` and ``update`` rebuilds it only when
some particle has moved more than ``skin / 2`` since the last build (jax-md's
``dr_threshold``), so inside ``jit`` a reused list costs one displacement check.

Allocation infers the capacity from the positions and cannot be jit-compiled; updates can.
An overflowed list is never silently truncated: ``overflowed(nbrs)`` is True and the caller
must re-allocate (``allocate``) and redo the work.
"""
from __future__ import annotations

import dataclasses
from functools import partial
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from ._jaxmd import partition, space

NeighborList = partition.NeighborList

# the 3 x 3 cell offsets (dx, dy) in jax-md's order (partition._neighboring_cells_arr(2)), so that
# a rebuild lists the candidates, hence the pairs, in jax-md's order
SHIFTS = np.stack(np.meshgrid(np.arange(-1, 2), np.arange(-1, 2), indexing="ij"), -1).reshape(-1, 2).astype(np.int32)


@dataclasses.dataclass(frozen=True)
class NeighborSearch:
    """Static description of a neighbor search (hashable; safe as a jit static argument).

    Attributes:
      lower, upper: corners (x, y) of the box that must contain every particle [length].
      cutoff: interaction radius, 2h for the M4 kernel [length].
      skin: Verlet skin [length]; 0 rebuilds on every update.
      capacity_multiplier: spare capacity factor applied at allocation.
      packed: rebuild with ``pack`` (default) or, False, with jax-md's own Dense rebuild (the
        same list; kept for comparison, benchmarks/neighbor_rebuild.py).
    """

    lower: tuple[float, float]
    upper: tuple[float, float]
    cutoff: float
    skin: float = 0.0
    capacity_multiplier: float = 1.25
    packed: bool = True
    fns: Any = dataclasses.field(default=None, compare=False, hash=False, repr=False)
    cells: Any = dataclasses.field(default=None, compare=False, hash=False, repr=False)

    def __post_init__(self):
        if not (np.isfinite(self.cutoff) and self.cutoff > 0):
            raise ValueError(f"NeighborSearch.cutoff must be a positive length, got {self.cutoff!r}")
        if not (np.isfinite(self.skin) and self.skin >= 0):
            raise ValueError(f"NeighborSearch.skin must be >= 0, got {self.skin!r}")
        if self.capacity_multiplier < 1.0:
            raise ValueError(
                f"NeighborSearch.capacity_multiplier must be >= 1, got {self.capacity_multiplier!r}")
        size = np.asarray(self.upper, float) - np.asarray(self.lower, float)
        if size.shape != (2,) or np.any(~np.isfinite(size)) or np.any(size <= 0):
            raise ValueError(f"NeighborSearch box must have upper > lower in x and y, got "
                             f"lower={self.lower!r}, upper={self.upper!r}")
        fns = partition.neighbor_list(
            space.free()[0], jnp.asarray(size), r_cutoff=self.cutoff, dr_threshold=self.skin,
            capacity_multiplier=self.capacity_multiplier,
            format=partition.NeighborListFormat.Dense)
        object.__setattr__(self, "fns", fns)
        # jax-md's cell list for this box as its allocation makes one (the box in float32, cells
        # of at least cutoff + skin, used where they are under a third of the box), one per
        # search, so that lists of the same capacities are the same static data to jit
        reach = self.cutoff + self.skin
        usable = bool(np.all(reach < self.box32 / 3.0))
        object.__setattr__(self, "cells", partition.cell_list(self.box32, reach, self.capacity_multiplier)
                           if usable else None)

    @property
    def box32(self) -> np.ndarray:
        """The box size (1, 2) as jax-md's neighbor list holds it (float32) [length]."""
        return (np.asarray(self.upper, float) - np.asarray(self.lower, float)).astype(np.float32).reshape(1, -1)

    def _shifted(self, x, y):
        return jnp.stack([x - self.lower[0], y - self.lower[1]], axis=-1)

    def allocate(self, x, y, extra_capacity: int = 0) -> NeighborList:
        """Builds a new list (host side, not jittable: its capacities come from the positions).
        x, y: (N,) [length]; extra_capacity: added to the cell capacity and the slots per
        particle, as in jax-md.

        jax-md's list, element for element and with the same capacities (cell capacity: the
        fullest cell x capacity_multiplier; slots: the fullest row x capacity_multiplier, at most
        the candidates of 3 x 3 cells and N - 1), from two jitted programs (``_filling``,
        ``_allocation``) where jax-md's allocation runs some 60 operations one by one, each
        compiled on first use (benchmarks/README.md, "Neighbor allocation"). A box too small
        for cells (jax-md's test: a cell under a third of the box) is left to jax-md."""
        pos, outside, filling = _filling(self, jnp.asarray(x), jnp.asarray(y))
        if bool(outside):
            raise ValueError("NeighborSearch.allocate: some particles lie outside the box "
                             f"lower={self.lower}, upper={self.upper}")
        if self.cells is None:
            return self.fns.allocate(pos, extra_capacity=extra_capacity)
        n = pos.shape[0]
        cap = int(int(filling) * self.capacity_multiplier) + extra_capacity
        idx, fullest, err = _allocation(self, pos, cap)
        k = max(0, min(int(int(fullest) * self.capacity_multiplier + extra_capacity), idx.shape[1], n - 1))
        return NeighborList(jnp.asarray(np.asarray(idx)[:, :k]), pos, err, cap, k, partition.NeighborListFormat.Dense,
                            self.cutoff + self.skin, self.cells, self.fns.update)

    def update(self, x, y, nbrs: NeighborList) -> NeighborList:
        """Reuses or rebuilds ``nbrs`` for new positions (jittable). x, y: (N,).

        A rebuild takes jax-md's cell list and gathers each particle's candidates from its 3 x 3
        cells as jax-md does, but packs the pairs by their rows' bits (``pack``; a flat scatter
        until 2026-12-21, in 0.39-0.47x the time of jax-md's Dense rebuild on PySPH's dam break,
        23,618 particles, 99 candidates a row, a rebuild in every step, and CADAM:
        benchmarks/neighbor_rebuild.py): the same list, element for element."""
        if not self.packed or nbrs.cell_list_fn is None:  # (no cells: a box too small for them)
            return self.fns.update(self._shifted(x, y), nbrs)
        return jax.lax.cond(self.needs_rebuild(x, y, nbrs), self._rebuild, lambda p, nb: nb,
                            self._shifted(x, y), nbrs)

    def _rebuild(self, pos, nbrs: NeighborList) -> NeighborList:
        """``nbrs`` rebuilt at shifted positions pos (N, 2): capacity unchanged, overflow flags
        of the cell list and of the slots added to the list's error (sticky, as in jax-md)."""
        cl = nbrs.cell_list_fn.update(pos, nbrs.cell_list_capacity)
        cand, inside = self._candidates(pos, cl)
        idx, count = pack(cand, inside, nbrs.idx.shape[1])
        err = nbrs.error.update(partition.PEC.CELL_LIST_OVERFLOW, cl.did_buffer_overflow)
        err = err.update(partition.PEC.NEIGHBOR_LIST_OVERFLOW, jnp.max(count) > nbrs.max_occupancy)
        return dataclasses.replace(nbrs, idx=idx.astype(nbrs.idx.dtype), reference_position=pos, error=err)

    def _candidates(self, pos, cl):
        """(cand (N, 9 C), inside (N, 9 C) bool): each particle's candidates from the 3 x 3 cells
        around its own in the cell list ``cl`` (capacity C), hashed as jax-md hashes them (cells
        wrap, as in jax-md; the distance test drops the far side), itself replaced by the
        padding N; inside: a real candidate closer than cutoff + skin."""
        n = pos.shape[0]
        buf, cap = cl.id_buffer.shape[:2], cl.id_buffer.shape[2]
        c = jnp.mod(cl.particle_cell_id[:, None, :] + jnp.asarray(SHIFTS)[None], jnp.array(buf[::-1], jnp.int32))
        cand = cl.id_buffer.reshape(-1, cap)[(c[..., 0] + c[..., 1] * buf[1]).reshape(-1)].reshape(n, -1)
        cand = jnp.where(cand == jnp.arange(n, dtype=cand.dtype)[:, None], n, cand)
        xp, yp = jnp.pad(pos[:, 0], (0, 1)), jnp.pad(pos[:, 1], (0, 1))
        dx, dy = xp[cand] - pos[:, :1], yp[cand] - pos[:, 1:]
        return cand, (cand < n) & (dx * dx + dy * dy < (self.cutoff + self.skin) ** 2)

    def needs_rebuild(self, x, y, nbrs: NeighborList):
        """True where ``update`` will rebuild: some particle moved more than skin / 2."""
        d = self._shifted(x, y) - nbrs.reference_position
        return jnp.any(jnp.sum(d * d, axis=-1) > (0.5 * self.skin) ** 2)

    def outside(self, x, y):
        """(N,) bool: particles outside the box (the cell list cannot place them)."""
        return ((x < self.lower[0]) | (x >= self.upper[0])
                | (y < self.lower[1]) | (y >= self.upper[1]))


@partial(jax.jit, static_argnums=0)
def _filling(search: NeighborSearch, x, y):
    """(pos (N, 2) shifted into the box, any particle outside it, the particles in the fullest
    cell of ``search``'s cell list (jax-md's count; 0 without cells))."""
    pos = search._shifted(x, y)
    fullest = 0 if search.cells is None else jnp.max(partition.count_cell_filling(pos, search.box32,
                                                                                search.cutoff + search.skin))
    return pos, jnp.any(search.outside(x, y)), fullest


@partial(jax.jit, static_argnums=(0, 2))
def _allocation(search: NeighborSearch, pos, cell_capacity: int):
    """(idx (N, 9 C), the fullest row's pairs, error): every particle's candidates inside cutoff +
    skin packed to the front of all 9 C slots its 3 x 3 cells of capacity C hold (a list cut to
    its first k slots is the list of k slots), and the cell list's overflow as jax-md's error."""
    cl = search.cells.update(pos, cell_capacity)
    cand, inside = search._candidates(pos, cl)
    idx, count = pack(cand, inside, cand.shape[1])
    err = partition.PartitionError(jnp.zeros((), jnp.uint8)).update(partition.PEC.CELL_LIST_OVERFLOW,
                                                                     cl.did_buffer_overflow)
    return idx.astype(jnp.int32), jnp.max(count), err


def pack(cand, keep, k: int):
    """(idx (N, k), count (N,)): each row's kept candidates (cand (N, C) int, keep (N, C) bool)
    moved to the front in row order, padding N after them; count before truncation to k.

    Each row's keep bits go into C / 64 words (32 without float64), and a loop takes the lowest set
    bit of every row's first nonzero word per trip (its column: the population count below it),
    clears it, and stops when all words are clear (the fullest row's kept candidates, at most k
    trips); one gather then reads the columns. XLA's CPU scatter, which packed them until
    2026-12-21 (each candidate sent to its rank's slot), is a loop of one trip per candidate:
    PySPH's dam break's rebuild scattered 23,618 x 117 of them and the step's compaction to the
    support slots 23,618 x 49, 13.7 ms a step. A (23,618, 117) table alone 6-8 against 16-24 ms;
    the rebuild 0.54x / 0.57x / 0.69x on the dam break, the paper's tank and CADAM, the same lists
    (benchmarks/README.md, "Neighbor rebuild")."""
    n, c = cand.shape
    if c == 0 or k == 0:  # nothing to pack into or from
        return jnp.full((n, k), n, cand.dtype), jnp.sum(keep, axis=1, dtype=jnp.int32)
    bits, utype = (64, jnp.uint64) if jax.config.jax_enable_x64 else (32, jnp.uint32)
    w = -(-c // bits)
    padded = jnp.pad(keep, ((0, 0), (0, w * bits - c)))
    # bit b of word j: column j * bits + b (packbits little-endian, bytes read low first)
    words = jax.lax.bitcast_convert_type(
        jnp.packbits(padded, axis=1, bitorder="little").reshape(n, w, bits // 8), utype).T  # (w, N)
    count = jnp.sum(jax.lax.population_count(words).astype(jnp.int32), axis=0)
    one = utype(1)

    def trip(carry):
        s, words, cols = carry
        x, first = words[w - 1], jnp.full(n, w - 1, jnp.int32)  # each row's first nonzero word
        for j in range(w - 2, -1, -1):
            x, first = jnp.where(words[j] != 0, words[j], x), jnp.where(words[j] != 0, j, first)
        col = jax.lax.population_count((x & (~x + one)) - one).astype(jnp.int32) + bits * first
        cols = jax.lax.dynamic_update_slice(cols, jnp.where(x != 0, col, c)[None], (s, jnp.int32(0)))
        words = jnp.where(jnp.arange(w)[:, None] == first[None], (x & (x - one))[None], words)
        return s + 1, words, cols

    _, _, cols = jax.lax.while_loop(lambda a: (a[0] < k) & jnp.any(a[1] != 0), trip,
                                    (jnp.int32(0), words, jnp.full((k, n), c, jnp.int32)))
    idx = jnp.take_along_axis(jnp.pad(cand, ((0, 0), (0, 1)), constant_values=n), cols.T, axis=1)
    return idx, count


def overflowed(nbrs: NeighborList):
    """True when the list (or its cell list) ran out of capacity and dropped pairs."""
    return jnp.asarray(nbrs.did_buffer_overflow, bool)


def pair_mask(idx):
    """(N, K) bool: real pairs in a Dense list (padding entries hold the index N)."""
    return idx < idx.shape[0]


def brute_force_pairs(x, y, cutoff) -> set[tuple[int, int]]:
    """Reference: all ordered pairs (i, j), i != j, closer than ``cutoff`` (NumPy, O(N^2))."""
    p = np.stack([np.asarray(x), np.asarray(y)], -1)
    d2 = np.sum((p[:, None, :] - p[None, :, :]) ** 2, -1)
    i, j = np.nonzero((d2 < cutoff**2) & ~np.eye(len(p), dtype=bool))
    return set(zip(i.tolist(), j.tolist()))


def list_pairs(nbrs: NeighborList) -> set[tuple[int, int]]:
    """All ordered pairs (i, j) held in a Dense list."""
    idx = np.asarray(nbrs.idx)
    i, k = np.nonzero(idx < idx.shape[0])
    return set(zip(i.tolist(), idx[i, k].tolist()))


def box_around(x, y, margin) -> tuple[tuple[float, float], tuple[float, float]]:
    """Box corners enclosing the points with a margin [length] on every side."""
    x, y = np.asarray(x), np.asarray(y)
    return ((float(x.min() - margin), float(y.min() - margin)),
            (float(x.max() + margin), float(y.max() + margin)))


jax.tree_util.register_static(NeighborSearch)
