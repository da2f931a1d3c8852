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


def _refined(s, inner_tol=1e-4):
    """A solve of (A + s PERT) x = B (1 + s) by float32 BiCGSTAB inside float64 refinement."""
    m = A + s * PERT
    m32 = m.astype(jnp.float32)
    d32 = jnp.diag(m32)
    low = krylov.Low(lambda v: m32 @ v, lambda v: v / d32, inner_tol=inner_tol)
    return krylov.solve(lambda x: m @ x, B * (1 + s), jnp.zeros(N), method="bicgstab", tol=1e-13, low=low)


def test_refined_solve_reaches_the_float64_tolerance_and_its_gradient():
    """float32 inner solves, float64 residuals: the answer to a float64 tolerance that a float32
    solve alone cannot reach, and the implicit gradient (its transposed solve refined too)."""
    r = _refined(0.1)
    exact = np.linalg.solve(A + 0.1 * PERT, B * 1.1)
    assert float(r.residual) < 1e-12
    np.testing.assert_allclose(r.x, exact, rtol=1e-10, atol=1e-13)
    m32 = (A + 0.1 * PERT).astype(jnp.float32)
    x32, _ = krylov._bicgstab(lambda v: m32 @ v, (B * 1.1).astype(jnp.float32), jnp.zeros(N, jnp.float32),
                              lambda v: v, jnp.float32(1e-13), 1000)
    assert np.max(np.abs(np.asarray(x32, np.float64) - exact)) > 1e-9  # float32 alone stops far short
    assert 0 < int(r.iterations) < N
    f = lambda s: jnp.sum(_refined(s).x * jnp.arange(N))
    g = jax.grad(f)(0.1)
    fd = (f(0.1 + 1e-6) - f(0.1 - 1e-6)) / 2e-6
    assert float(g) == pytest.approx(float(fd), rel=1e-7)
    assert float(g) == pytest.approx(float(jax.grad(lambda s: loss(s, "bicgstab")[0])(0.1)), rel=1e-9)


def test_refinement_stops_when_a_correction_does_not_help():
    """An inner solver that returns garbage (here a float32 operator of another system) cannot
    make x worse: the corrections that raise the residual are not taken, the loop ends, and the
    true residual reports the failure."""
    wrong = (A.T * 3.0).astype(jnp.float32)
    low = krylov.Low(lambda v: wrong @ v, lambda v: v, inner_tol=1e-4)
    r = krylov.solve(lambda x: A @ x, B, jnp.zeros(N), method="bicgstab", tol=1e-13, low=low)
    assert np.isfinite(float(r.residual)) and float(r.residual) <= 1.0 + 1e-12
    assert float(r.residual) > 1e-6
    with pytest.raises(ValueError, match="refinement needs the PPE solver"):
        krylov.solve(lambda x: A @ x, B, jnp.zeros(N), method="scipy_gmres", low=low)
