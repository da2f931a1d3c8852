import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsph import kernels


def test_partition_of_unity_on_lattice():
    # sum_j V_j W_ij on a full-support lattice point, h = 1.2 d0 (METHOD.md §1: 0.99976)
    d0, h = 1.0, 1.2
    i, j = np.meshgrid(np.arange(-4, 5), np.arange(-4, 5))
    r = np.hypot(i, j).ravel() * d0
    s = float(jnp.sum(kernels.w(jnp.asarray(r), h)) * d0**2)
    assert abs(s - 0.99976) < 1e-4
    # and the kernel integrates to one (fine lattice)
    d = 0.02
    i, j = np.meshgrid(np.arange(-150, 151), np.arange(-150, 151))
    assert abs(float(jnp.sum(kernels.w(jnp.asarray(np.hypot(i, j).ravel() * d), 1.0))) * d * d - 1) < 1e-6


def test_gradient_matches_autodiff_and_sign():
    h = 1.3
    rng = np.random.default_rng(0)
    dx, dy = rng.uniform(-3, 3, 200), rng.uniform(-3, 3, 200)
    gx, gy = kernels.grad_w(jnp.asarray(dx), jnp.asarray(dy), h)
    # grad_w_ij = dW(|r_i - r_j|)/dr_i with r_ij = r_j - r_i = (dx, dy), i.e. r_i = -(dx, dy) for r_j = 0
    wi = lambda ri: kernels.w(jnp.sqrt(jnp.sum(ri**2)), h)
    ref = jax.vmap(jax.grad(wi))(jnp.stack([-dx, -dy], -1))
    np.testing.assert_allclose(np.stack([gx, gy], -1), ref, atol=1e-12)
    # points from i towards j: r_ij . grad_w_ij >= 0
    assert np.all(dx * np.asarray(gx) + dy * np.asarray(gy) >= -1e-15)


def test_compact_support_and_no_nan_at_zero():
    h = 0.7
    r = jnp.array([2 * h, 2 * h + 1e-9, 3 * h, 10.0])
    assert np.all(np.asarray(kernels.w(r, h)) == 0)
    assert np.all(np.asarray(kernels.dw_over_r(r, h)) == 0)
    assert float(kernels.w(2 * h - 1e-3, h)) > 0
    for f in (lambda d: kernels.grad_w(d[0], d[1], h)[0], lambda d: kernels.w(jnp.sqrt(d @ d + 0.0), h)):
        val = f(jnp.zeros(2))
        assert np.isfinite(val)
    jac = jax.jacfwd(lambda d: jnp.stack(kernels.grad_w(d[0], d[1], h)))(jnp.zeros(2))
    assert np.all(np.isfinite(np.asarray(jac)))
    assert np.isfinite(float(jax.grad(kernels.dw_over_r)(0.0, h)))
    # W(0) = 10 / (7 pi h^2)
    assert float(kernels.w(0.0, h)) == pytest.approx(10 / (7 * np.pi * h * h))
