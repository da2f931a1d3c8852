"""Stabilizers and the free-surface test on small hand-made particle sets (no time loop)."""

import jax.numpy as jnp
import numpy as np

from jaxsph import kernels, stabilization
from jaxsph import operators as op

D0 = 1.0
H = 1.2 * D0


def dense_pairs(x, y):
    """Pairs for all j != i within the support, as a Dense (N, K) list (padding = N)."""
    n = x.size
    r = np.hypot(x[:, None] - x[None], y[:, None] - y[None])
    near = (r < kernels.SUPPORT * H) & ~np.eye(n, dtype=bool)
    k = near.sum(1).max()
    idx = np.full((n, k), n)
    for i in range(n):
        j = np.nonzero(near[i])[0]
        idx[i, :j.size] = j
    return op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.full(n, D0 * D0), jnp.asarray(idx), H)


def lattice(nx, ny, y0=0.5):
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return (i.ravel() + 0.5) * D0, (j.ravel() + y0) * D0


def test_wall_push_is_normal_to_the_wall_and_fluid_pairs_conserve_momentum():
    # a wall lattice (3 layers below zeta = 0) and two fluid particles, one too close to the wall
    # at an offset from the wall particles (a particle sliding over the lattice), one pair too close
    wx, wy = lattice(12, 3, y0=-2.5)
    fx = np.array([5.3, 8.0, 8.7])
    fy = np.array([0.35, 2.0, 2.1])
    x, y = np.r_[wx, fx], np.r_[wy, fy]
    fluid = jnp.asarray(np.r_[np.zeros(wx.size, bool), np.ones(3, bool)])
    pr = dense_pairs(x, y)
    normals = stabilization.wall_normals(jnp.asarray(x), jnp.asarray(y), fluid, (0.0, 12.0, 0.0))
    dxi, dzeta = (np.asarray(a) for a in stabilization.dynamic_stabilizer(pr, fluid, 0.9 * D0, 0.2, 1e-3, normals))
    k = wx.size
    assert dzeta[k] > 0 and abs(dxi[k]) < 1e-12 * abs(dzeta[k])  # pushed off the wall, not braked
    np.testing.assert_allclose(dxi[k + 1] + dxi[k + 2], 0.0, atol=1e-9)  # equal and opposite
    np.testing.assert_allclose(dzeta[k + 1] + dzeta[k + 2], 0.0, atol=1e-9)
    assert dxi[k + 1] < 0 < dxi[k + 2]
    assert np.all(dxi[:k] == 0) and np.all(dzeta[:k] == 0)
