import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsph.neighbors import NeighborSearch, brute_force_pairs, list_pairs, overflowed

CUT = 1.0
SEARCH = NeighborSearch((0.0, 0.0), (12.0, 10.0), CUT, skin=0.3)
update = jax.jit(SEARCH.update)


def within(pairs, x, y, cut):
    return {(i, j) for i, j in pairs if np.hypot(x[j] - x[i], y[j] - y[i]) < cut}


def cloud(seed, n=600):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.5, 11.5, n), rng.uniform(0.5, 9.5, n)


def test_pairs_match_brute_force():
    x, y = cloud(0)
    nbrs = SEARCH.allocate(x, y)
    assert not bool(overflowed(nbrs))
    # the list holds exactly the pairs within cutoff + skin
    assert list_pairs(nbrs) == brute_force_pairs(x, y, CUT + SEARCH.skin)


def test_skin_reuse_and_rebuild():
    x, y = cloud(1)
    nbrs = SEARCH.allocate(x, y)
    rng = np.random.default_rng(2)
    # small moves (< skin/2): no rebuild, yet every pair within the cutoff is still present
    x2, y2 = x + rng.uniform(-0.1, 0.1, x.size), y + rng.uniform(-0.1, 0.1, x.size)
    assert not bool(SEARCH.needs_rebuild(x2, y2, nbrs))
    n2 = update(x2, y2, nbrs)
    np.testing.assert_array_equal(np.asarray(n2.reference_position), np.asarray(nbrs.reference_position))
    assert brute_force_pairs(x2, y2, CUT) <= list_pairs(n2)
    # one large move: rebuilt, exact again
    x3 = x2.copy(); x3[5] += 0.4
    assert bool(SEARCH.needs_rebuild(x3, y2, n2))
    n3 = update(x3, y2, n2)
    assert list_pairs(n3) == brute_force_pairs(x3, y2, CUT + SEARCH.skin)


def test_overflow_is_reported_then_fixed_by_reallocation():
    x, y = cloud(3)
    nbrs = SEARCH.allocate(x, y)
    # squeeze a third of the particles into a small cluster: far more neighbors than allocated
    xc, yc = x.copy(), y.copy()
    xc[:200] = 6.0 + 0.3 * (xc[:200] - 6.0) / 6.0
    yc[:200] = 5.0 + 0.3 * (yc[:200] - 5.0) / 5.0
    n2 = update(xc, yc, nbrs)
    assert bool(overflowed(n2)), "an overflowing update must raise the overflow bit"
    exact = brute_force_pairs(xc, yc, CUT + SEARCH.skin)
    assert not exact <= list_pairs(n2)  # pairs really were dropped: the bit is the only signal
    n3 = SEARCH.allocate(xc, yc)
    assert not bool(overflowed(n3))
    assert list_pairs(n3) == exact


def test_outside_box_and_bad_config():
    with pytest.raises(ValueError, match="outside the box"):
        SEARCH.allocate(np.array([1.0, 13.0]), np.array([1.0, 1.0]))
    with pytest.raises(ValueError, match="cutoff"):
        NeighborSearch((0.0, 0.0), (1.0, 1.0), -1.0)
    with pytest.raises(ValueError, match="upper > lower"):
        NeighborSearch((0.0, 0.0), (0.0, 1.0), 0.1)


JAXMD = NeighborSearch((0.0, 0.0), (12.0, 10.0), CUT, skin=0.3, packed=False)


@pytest.mark.parametrize("case", ["fits", "slots", "cells"])
def test_packed_rebuild_is_jax_mds_list_element_for_element(case):
    """The packed rebuild (the default) against jax-md's own Dense rebuild: the same idx, slot for
    slot, the same reference positions and the same overflow bits, for a rebuild that fits, one
    with too few slots per particle (10) and one whose cells overflow (a cluster)."""
    import dataclasses

    x, y = cloud(4)
    nbrs = SEARCH.allocate(x, y)
    if case == "slots":
        nbrs = dataclasses.replace(nbrs, idx=nbrs.idx[:, :10], max_occupancy=10)
    rng = np.random.default_rng(5)
    x2, y2 = x + rng.uniform(-0.3, 0.3, x.size), y + rng.uniform(-0.3, 0.3, x.size)
    if case == "cells":
        x2[:150] = 6.0 + 0.3 * (x2[:150] - 6.0) / 6.0
        y2[:150] = 5.0 + 0.3 * (y2[:150] - 5.0) / 5.0
    assert bool(SEARCH.needs_rebuild(x2, y2, nbrs))
    a, b = update(x2, y2, nbrs), jax.jit(JAXMD.update)(x2, y2, nbrs)
    np.testing.assert_array_equal(np.asarray(a.idx), np.asarray(b.idx))
    np.testing.assert_array_equal(np.asarray(a.reference_position), np.asarray(b.reference_position))
    assert int(a.error.code) == int(b.error.code) and bool(overflowed(a)) == (case != "fits")
    if case == "fits":
        assert list_pairs(a) == brute_force_pairs(x2, y2, CUT + SEARCH.skin)


@pytest.mark.parametrize("extra", [0, 4])
def test_allocation_is_jax_mds_list_element_for_element(extra):
    """NeighborSearch.allocate (two jitted programs) against jax-md's own allocation: the same idx,
    slot for slot, the same cell capacity, slots, cell size and error, for a random cloud, a
    clustered one (a crowded cell) and a lattice on the cell boundaries (cells of 12 / 9 = 4/3: jax-md
    bins in a float32 box), with and without extra capacity; a list of each updates alike."""
    x, y = cloud(6)
    xc, yc = x.copy(), y.copy()
    xc[:100] = 3.0 + 0.1 * (xc[:100] - 6.0) / 6.0  # a cluster: one cell far fuller than the rest
    lx, ly = (v.ravel() for v in np.meshgrid(np.arange(1, 35) / 3, np.arange(1, 29) / 3))
    for px, py in ((x, y), (xc, yc), (lx, ly)):
        a = SEARCH.allocate(px, py, extra_capacity=extra)
        b = SEARCH.fns.allocate(SEARCH._shifted(jnp.asarray(px), jnp.asarray(py)), extra_capacity=extra)
        np.testing.assert_array_equal(np.asarray(a.idx), np.asarray(b.idx))
        np.testing.assert_array_equal(np.asarray(a.reference_position), np.asarray(b.reference_position))
        assert (a.cell_list_capacity, a.max_occupancy, a.cell_size, int(a.error.code)) == \
            (b.cell_list_capacity, b.max_occupancy, b.cell_size, int(b.error.code))
        x2 = px + 0.4 * np.sign(np.sin(np.arange(px.size)))
        np.testing.assert_array_equal(np.asarray(update(x2, py, a).idx), np.asarray(update(x2, py, b).idx))
    assert list_pairs(SEARCH.allocate(x, y)) == brute_force_pairs(x, y, CUT + SEARCH.skin)
    tiny = NeighborSearch((0.0, 0.0), (1.0, 1.0), 0.5)  # cells under a third of the box: jax-md's own
    assert tiny.cells is None and list_pairs(tiny.allocate(x[:20] / 12, y[:20] / 10)) == \
        brute_force_pairs(x[:20] / 12, y[:20] / 10, 0.5)


def test_jaxsph_imports_only_the_cell_lists_of_jax_md():
    """jaxsph._jaxmd: a fresh ``import jaxsph`` loads jax_md.partition and space, not the rest of
    jax-md (8-11 s here); ``import jax_md`` after it still reaches every submodule, lazily."""
    import subprocess
    import sys

    code = ("import sys, jaxsph\n"
            "assert not {'jax_md.energy', 'jax_md.rigid_body', 'jax_md.nn'} & set(sys.modules), sorted(sys.modules)\n"
            "import jax_md\n"
            "assert jax_md.partition.neighbor_list is not None and callable(jax_md.smap.pair)\n"
            "assert 'jax_md.smap' in sys.modules and not hasattr(jax_md, 'no_such_module')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]


def test_pack_against_numpy_across_word_boundaries():
    """neighbors.pack (the rows' keep bits in 64-bit words): each row's kept candidates in row
    order, padding N, and the count before truncation, against NumPy, for tables of one word
    (49 columns), exactly one (64), several with a partial last word (117, 200), a full table and
    an empty one, with k below and above the fullest row (truncation stops at k trips), and no
    slots or no candidates at all."""
    from jaxsph.neighbors import pack

    rng = np.random.default_rng(3)
    jpack = jax.jit(pack, static_argnums=2)
    for c, k, p in ((49, 25, 0.5), (64, 10, 0.9), (117, 49, 0.3), (200, 70, 0.2), (70, 70, 1.0), (30, 5, 0.0),
                    (30, 0, 0.5), (0, 4, 0.5)):
        n = 40
        cand = rng.integers(0, n, (n, c)).astype(np.int32)
        keep = rng.random((n, c)) < p
        if c:
            keep[0, -1] = p > 0  # the last column of the last word
        idx, count = jpack(jnp.asarray(cand), jnp.asarray(keep), k)
        want = np.full((n, k), n)
        for i in range(n):
            row = cand[i][keep[i]][:k]
            want[i, :row.size] = row
        np.testing.assert_array_equal(np.asarray(idx), want)
        np.testing.assert_array_equal(np.asarray(count), keep.sum(1))
