"""jaxsph.inverse.fit on analytic losses: bounds, histories, optimizers and every stop."""
import jax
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


@pytest.mark.parametrize("optimizer", ["adam", "lbfgs"])
def test_a_fit_from_python_floats_traces_its_loss_once(optimizer):
    """theta0 of Python floats (as grid points are) gives the same program as the updates' arrays:
    the gradient traced and compiled once, not again at iteration 1, nor for a second fit of the
    same loss and bounds (multistart's starts); L-BFGS's line search calls that program back
    instead of holding a copy of the loss in its own."""
    calls = []

    def loss(th):
        calls.append(1)  # runs when jax traces the loss, not when a compiled program runs
        return quadratic(jnp.asarray(0.3))(th)

    bounds = {"a": (-1.0, 1.0), "b": None}
    res = inverse.fit(loss, {"a": 0.0, "b": 0.5}, optimizer=optimizer, iterations=3, bounds=bounds)
    assert len(calls) == 1 and res.loss[-1] < res.loss[0]
    again = inverse.fit(loss, {"a": 0.5, "b": 0.0}, optimizer=optimizer, iterations=2, bounds=dict(bounds))
    assert len(calls) == 1 and again.loss[-1] < again.loss[0]  # the same loss and bounds: compiled once
    inverse.fit(loss, {"a": 0.5, "b": 0.0}, optimizer=optimizer, iterations=1, bounds={"a": (-2.0, 2.0), "b": None})
    assert len(calls) == 2  # other bounds: another program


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


@pytest.mark.parametrize("optimizer", ["adam", "lbfgs"])
def test_a_killed_fit_resumed_from_its_checkpoint_ends_where_an_uninterrupted_one_does(optimizer, tmp_path):
    """The kill: a KeyboardInterrupt before iteration 4 is evaluated (the checkpoint then holds
    iterations 0-3, as after a kill -9 between iterations). Resumed, the fit ends on the
    uninterrupted history bit for bit; a finished fit is returned without evaluating anything."""
    loss = quadratic(jnp.asarray([0.3, -0.2]))
    theta0 = {"a": jnp.zeros(2), "b": 0.0}
    opts = dict(optimizer=optimizer, learning_rate=0.1, iterations=8, bounds={"a": (-1.0, 1.0), "b": None})
    full = inverse.fit(loss, theta0, **opts)
    seen = []

    def killed_at_4(theta):
        seen.append(theta)
        if len(seen) == 5:
            raise KeyboardInterrupt

    path = tmp_path / "fit.npz"
    with pytest.raises(KeyboardInterrupt):
        inverse.fit(loss, theta0, checkpoint=path, check=killed_at_4, **opts)
    assert int(np.load(path)["k_next"]) == 4 and np.load(path)["history"].size == 4
    evaluated = []
    resumed = inverse.fit(loss, theta0, checkpoint=path, check=evaluated.append, **opts)
    assert len(evaluated) == 5  # iterations 4-8 only: it went on from the checkpoint
    np.testing.assert_array_equal(resumed.loss, full.loss)
    np.testing.assert_array_equal(resumed.theta["a"], full.theta["a"])
    assert resumed.iterations == full.iterations == 8 and len(resumed.thetas) == 9

    def never(theta):
        raise AssertionError("a finished fit evaluated the loss again")

    again = inverse.fit(loss, theta0, checkpoint=path, check=never, **opts)
    np.testing.assert_array_equal(again.loss, full.loss)
    other = "lbfgs" if optimizer == "adam" else "adam"
    with pytest.raises(ValueError, match="belongs to a fit with other optimizer"):
        inverse.fit(loss, theta0, checkpoint=path, **dict(opts, optimizer=other))
    with pytest.raises(ValueError, match="other iterations, theta0"):
        inverse.fit(loss, {"a": jnp.ones(2) * 0.1, "b": 0.0}, checkpoint=path, **dict(opts, iterations=9))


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


def test_grid_minima_lists_axis_neighbour_minima_lowest_first():
    g = np.array([[3.0, 2.0, 3.0, 4.0],
                  [2.5, 5.0, 1.0, 4.0],
                  [0.5, 5.0, 5.0, np.inf]])
    assert inverse.grid_minima(g) == [(2, 0), (1, 2), (0, 1)]  # (0, 1): its diagonal neighbour (1, 2) does not count
    assert inverse.grid_minima(np.full((2, 2), np.inf)) == []
    assert inverse.grid_minima(np.array([1.0, 0.0, 0.0, 1.0, 0.5, 2.0])) == [(1,), (4,)]  # a tie counts once
    assert inverse.grid_minima(np.ones((2, 3))) == []  # a plateau has no minimum


def _narrow_and_wide(th):
    """A narrow global valley at a = 1 (depth 1) and a wide local one at a = -1 (depth 0.8); b: a bowl at
    0.5; positive everywhere (fit's default tol stops below 0)."""
    a, b = th["a"], th["b"]
    value = 2.0 - jnp.exp(-(a - 1.0) ** 2 / 0.02) - 0.8 * jnp.exp(-(a + 1.0) ** 2 / 0.5) + (b - 0.5) ** 2
    return value, {"status": jnp.zeros((), jnp.int32)}


def test_multistart_reaches_the_valley_the_grid_best_misses():
    axes = {"a": np.linspace(-1.9, 1.9, 8), "b": [0.0, 1.0]}
    best, grid = inverse.grid_search(_narrow_and_wide, axes)
    assert best["a"] < 0  # the grid's lowest point lies in the wide, wrong valley
    res = inverse.multistart(_narrow_and_wide, axes, starts=2, iterations=30, optimizer="lbfgs",
                             bounds={"a": (-2.0, 2.0), "b": (-1.0, 2.0)})
    assert len(res.starts) == 2 and res.starts[0]["a"] < 0 < res.starts[1]["a"]
    assert all(f.iterations <= 15 for f in res.fits)  # the budget is shared
    assert abs(float(res.best.theta["a"]) - 1.0) < 1e-3 and abs(float(res.best.theta["b"]) - 0.5) < 1e-3
    assert float(res.best.loss[-1]) < float(res.fits[0].loss[-1]) - 0.1
    assert abs(float(res.fits[0].theta["a"]) + 1.0) < 1e-3  # the other start ends in the local valley
    np.testing.assert_array_equal(res.grid, grid)


def test_multistart_resumes_from_its_checkpoint(tmp_path):
    """Called again with the checkpoint of a finished multistart, nothing is evaluated (a loss that
    would fail everywhere gives the same result); the grid and each start keep their own file."""
    axes, opts = {"a": np.linspace(-1.9, 1.9, 8), "b": [0.0, 1.0]}, dict(starts=2, iterations=30, optimizer="lbfgs",
                                                                       bounds={"a": (-2.0, 2.0), "b": (-1.0, 2.0)})
    prefix = tmp_path / "ms"
    first = inverse.multistart(_narrow_and_wide, axes, checkpoint=prefix, **opts)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ms_grid.npz", "ms_start0.npz", "ms_start1.npz"]
    broken = lambda th: (jnp.nan * th["a"], {"status": jnp.int32(st.NAN)})
    again = inverse.multistart(broken, axes, checkpoint=prefix, **opts)
    np.testing.assert_array_equal(again.grid, first.grid)
    np.testing.assert_array_equal(again.best.loss, first.best.loss)
    with pytest.raises(ValueError, match="belongs to other axes"):  # same shape, other values
        inverse.multistart(broken, {"a": np.linspace(-1.8, 1.8, 8), "b": [0.0, 1.0]}, checkpoint=prefix, **opts)
    with pytest.raises(ValueError, match="other iterations"):  # each start's share of another budget
        inverse.multistart(broken, axes, checkpoint=prefix, **dict(opts, iterations=20))


def test_multistart_goes_on_past_a_failed_start_and_checks_its_input():
    def check(th):
        if th["a"] < -0.5:
            raise ValueError(f"a = {float(th['a'])} < -0.5")

    res = inverse.multistart(_narrow_and_wide, {"a": np.linspace(-1.9, 1.9, 8), "b": [0.0, 1.0]}, starts=2,
                             iterations=30, optimizer="lbfgs", bounds={"a": (-2.0, 2.0), "b": (-1.0, 2.0)}, check=check)
    assert isinstance(res.fits[0], inverse.FitError) and abs(float(res.best.theta["a"]) - 1.0) < 1e-3
    with pytest.raises(inverse.FitError, match="failed from every start"):
        inverse.multistart(_narrow_and_wide, {"a": [-1.5, -1.0, -0.6], "b": [0.4]}, starts=1, iterations=5,
                           check=check)
    with pytest.raises(ValueError, match="starts must be >= 1"):
        inverse.multistart(_narrow_and_wide, {"a": [0.0], "b": [0.0]}, starts=0)
    with pytest.raises(ValueError, match="cannot be shared"):
        inverse.multistart(_narrow_and_wide, {"a": np.linspace(-1.9, 1.9, 8), "b": [0.0, 1.0]}, starts=2,
                           iterations=1)


def test_simulation_loss_records_depths_and_levels():
    """info["levels"] is the free-surface elevation h(x_g) + depth: a gauge on the sill's crest
    sees the two differ by the bed, one over the flat bed not at all."""
    from jaxsph import bathymetry as bm
    from jaxsph import scenes

    make = lambda hgt: bm.TriangularSill(2.0, 4.0, 6.0, hgt, 1.0)
    sc = scenes.sloshing(width=10.0, depth=4.0, amplitude=0.5, d0=1.0, bathymetry=make(1.0),
                         gauges=(("crest", 4.0), ("flat", 8.5)), shifting=False, dynamic_stabilizer=False)
    loss = inverse.simulation_loss(sc, 3, make, lambda info, s: jnp.sum(info["levels"][:, 0]))
    value, aux = jax.jit(loss)(1.0)
    depth, level = np.asarray(aux["gauges"]), np.asarray(aux["levels"])
    assert depth.shape == level.shape == (3, 2) and int(aux["status"]) == 0
    assert np.allclose(level[:, 0] - depth[:, 0], float(make(1.0).h(jnp.asarray(4.0))), atol=1e-12)
    assert np.allclose(level[:, 1], depth[:, 1], atol=1e-12) and np.isclose(value, level[:, 0].sum())
