"""jaxsph.inverse.fit on analytic losses: bounds, histories, optimizers and every stop."""
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsph import inverse
from jaxsph import state as st


def quadratic(target):
    return lambda th: (jnp.sum((th["a"] - target) ** 2) + (th["b"] - 1.0) ** 2, {"status": jnp.int32(0)})


@pytest.mark.parametrize("optimizer,lr,iterations", [("adam", 0.1, 300), ("lbfgs", None, 30)])
def test_fit_recovers_the_minimum_inside_the_bounds(optimizer, lr, iterations):
    loss = quadratic(jnp.asarray([0.3, -0.2]))
    res = inverse.fit(loss, {"a": jnp.zeros(2), "b": 0.0}, optimizer=optimizer, learning_rate=lr or 0.05,
                      iterations=iterations, bounds={"a": (-1.0, 1.0), "b": None})
    assert np.allclose(res.theta["a"], [0.3, -0.2], atol=1e-3) and abs(res.theta["b"] - 1.0) < 1e-3
    assert res.loss.shape == (res.iterations + 1,) and len(res.thetas) == res.loss.size
    assert res.loss[-1] < 1e-6 < res.loss[0]


def test_bounds_hold_when_the_minimum_lies_outside():
    res = inverse.fit(quadratic(jnp.asarray([3.0, 0.0])), {"a": jnp.zeros(2), "b": 1.0}, iterations=200,
                      learning_rate=0.2, bounds={"a": (-1.0, 1.0), "b": None})
    assert all(np.all(np.abs(t["a"]) < 1.0) for t in res.thetas)
    assert res.theta["a"][0] > 0.95


def test_every_failure_stops_with_a_named_cause():
    theta0 = {"a": jnp.zeros(2), "b": 0.0}
    nan = lambda th: (jnp.sum(th["a"]) * jnp.nan, {"status": jnp.int32(0)})
    with pytest.raises(inverse.FitError, match="loss is nan"):
        inverse.fit(nan, theta0, iterations=3)
    failed = lambda th: (jnp.sum(th["a"] ** 2), {"status": jnp.int32(st.NEIGHBOR_OVERFLOW)})
    with pytest.raises(inverse.FitError, match="run inside the loss failed: .*neighbor"):
        inverse.fit(failed, theta0, iterations=3)

    def check(th):
        if float(th["b"]) > 0.5:
            raise ValueError("b = height above the surface")

    with pytest.raises(inverse.FitError, match="iteration [1-9].*rejected: b = height") as e:
        inverse.fit(quadratic(jnp.zeros(2)), theta0, iterations=100, learning_rate=0.2, check=check)
    assert float(e.value.theta["b"]) > 0.5
    part = e.value.partial  # what was done before the failure is kept
    assert part is not None and part.iterations == e.value.iteration - 1 and len(part.loss) == e.value.iteration
    assert float(part.theta["b"]) <= 0.5
    with pytest.raises(ValueError, match="outside its bounds"):
        inverse.fit(quadratic(jnp.zeros(2)), theta0, bounds={"a": (0.5, 1.0), "b": None})
    with pytest.raises(ValueError, match="optimizer"):
        inverse.fit(quadratic(jnp.zeros(2)), theta0, optimizer="sgd")


def test_grid_search_finds_the_basin_and_skips_failed_runs():
    def loss(th):  # two minima; the run "fails" where a > 0.9
        a, b = th["a"], th["b"]
        value = (a**2 - 0.25) ** 2 + 0.1 * (a - 0.5) ** 2 + (b - th["c"]) ** 2
        return value - 10.0 * (a > 0.9), {"status": jnp.where(a > 0.9, st.NAN, 0).astype(jnp.int32)}

    best, grid = inverse.grid_search(loss, {"a": np.linspace(-1, 1, 11), "b": [0.0, 1.0, 2.0]}, fixed={"c": 1.0})
    assert grid.shape == (11, 3) and np.isinf(grid[-1]).all() and np.isfinite(grid[:-1]).all()
    assert best["c"] == 1.0 and best["b"] == 1.0 and abs(best["a"] - 0.4) < 1e-12  # the global basin, not a = -0.5
    with pytest.raises(ValueError, match="non-empty 1D"):
        inverse.grid_search(loss, {"a": []})
