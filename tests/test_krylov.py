"""Krylov solves: convergence report, implicit gradients, and detection of a failed solve."""
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsph import krylov

N = 50
A = jnp.asarray(np.diag(np.full(N, -4.0)) + np.diag(np.full(N - 1, 1.3), 1) + np.diag(np.full(N - 1, 0.7), -1))
B = jnp.asarray(np.random.default_rng(0).normal(size=N))
PERT = jnp.diag(jnp.arange(N) * 0.01) + jnp.diag(jnp.full(N - 1, 0.2), 1)


def loss(s, method):
    r = krylov.solve(lambda x: (A + s * PERT) @ x, B * (1 + s), jnp.zeros(N), method=method, tol=1e-13)
    return jnp.sum(r.x * jnp.arange(N)), r


@pytest.mark.parametrize("method", ["bicgstab", "scipy_bicgstab", "scipy_gmres"])
def test_nonsymmetric_solve_and_gradient(method):
    val, r = loss(0.1, method)
    np.testing.assert_allclose(r.x, np.linalg.solve(A + 0.1 * PERT, B * 1.1), rtol=1e-9, atol=1e-12)
    assert float(r.residual) < 1e-12
    if method == "bicgstab":
        assert 0 < int(r.iterations) < N
    g = jax.grad(lambda s: loss(s, method)[0])(0.1)
    fd = (loss(0.1 + 1e-6, method)[0] - loss(0.1 - 1e-6, method)[0]) / 2e-6
    assert float(g) == pytest.approx(float(fd), rel=1e-7)


def test_cg_on_nonsymmetric_system_is_detected():
    _, r = loss(0.1, "cg")
    # cg assumes symmetry: here it does not converge, and the true residual says so
    assert float(r.residual) > 1e-6


def test_cg_symmetric_gradient_is_right():
    S = A + A.T
    f = lambda s: jnp.sum(krylov.solve(lambda x: (S + s * jnp.eye(N)) @ x, B, jnp.zeros(N), method="cg",
                                       tol=1e-13).x ** 2)
    g = jax.grad(f)(0.3)
    fd = (f(0.3 + 1e-6) - f(0.3 - 1e-6)) / 2e-6
    assert float(g) == pytest.approx(float(fd), rel=1e-6)


def test_unknown_method():
    with pytest.raises(ValueError, match="PPE solver must be one of"):
        krylov.solve(lambda x: x, B, B, method="lu")
