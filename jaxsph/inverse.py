"""Bathymetry fitting: gradient-based inverse problems through whole runs, with optax.

Two pieces:

* ``simulation_loss(scene, n_steps, make_bathymetry, misfit)``: a loss theta -> (value, aux)
  that builds the bed from the parameters theta, runs the pure, checkpointed
  ``solver.simulate`` from the scene's initial state (``Scene.state_for`` where the initial state
  depends on the bed) and scores the run with ``misfit(info, final_state)``. aux holds the run's
  status bits and the gauge records.
* ``fit(loss, theta0, ...)``: Adam or L-BFGS (optax) on theta, with box bounds by a smooth
  reparametrization theta = lo + (hi - lo) sigmoid(z) (the optimizer never sees an
  out-of-range bed), returning the loss and parameter history; ``checkpoint=`` writes each
  iteration to disk (atomically) and resumes from it, so a killed fit loses nothing.
* ``grid_search(loss, axes)``: the loss on a grid of a few parameters (forward runs only), to
  start ``fit`` in the right basin where the loss has several minima.
* ``multistart(loss, axes, ...)``: ``fit`` from each of the grid's lowest local minima
  (``grid_minima``), the iteration budget shared between them; the lowest end wins. For losses
  whose valleys are too close for the grid's best point alone to pick the right one.

A run that fails inside the loss (NaN, neighbor overflow, an unconverged PPE, a particle
outside the box: ``aux["status"]``), a NaN loss or gradient, or parameters that the user's
``check`` rejects raise ``FitError`` naming the cause and the iteration; no NaN reaches the
optimizer. Discrete parts of the run (neighbor lists, free-surface flags) are not
differentiated. OPS shifting switches on free-surface neighborhoods and normalized normals,
so fits run with ``shifting=False`` and ``clamp_pressure=False`` (the pressure clamp's kink
breaks the finite-difference agreement), keeping the default blended free surface
(``free_surface_width=0.05``: a flag flip is then no jump of the run); the dynamic stabilizer
(a pair-distance switch) is also non-smooth, but without it dam-break fronts and coarse flows
push particles through the bed, so benchmarks/inverse.py keeps it on; ``ds_smooth=0.2`` (a C1
onset of its push) removes its kink at r = d_DS, where L-BFGS fits otherwise stall (the sill
twin with two downstream gauges: within 2 % at iteration 4 with it, stalled or in a side valley
without). tests/test_gradients.py measures agreement with finite differences in that setting
with the stabilizer off.
"""
from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Callable, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import optax

from . import solver
from . import state as st


class FitError(RuntimeError):
    """A fit stopped: ``iteration`` and ``theta`` (the parameters it failed at) say where;
    ``partial`` (set by ``fit``) is the FitResult of the iterations evaluated before it (None if
    the first one failed), so the history and the last good parameters are not lost."""

    def __init__(self, message, iteration, theta):
        super().__init__(message)
        self.iteration, self.theta, self.partial = iteration, theta, None


class FitResult(NamedTuple):
    """theta: the fitted parameters; loss: (iterations + 1,) history (the last entry is the
    loss at theta); thetas: list of parameter pytrees, one per entry of loss; grad_norm: the
    gradient norm with respect to theta at each entry; wall_s: seconds; iterations."""

    theta: object
    loss: np.ndarray
    thetas: list
    grad_norm: np.ndarray
    wall_s: float
    iterations: int


def simulation_loss(scene, n_steps: int, make_bathymetry: Callable, misfit: Callable, *,
                    checkpoint="sqrt", capacity_factor: float = 1.5):
    """loss(theta) -> (value, aux) for a scene run n_steps steps over make_bathymetry(theta).

    misfit(info, state) -> scalar, with info the per-step records of ``solver.simulate``
    (``info["gauges"]`` (n_steps, G) depths at the scene's gauges; ``info["levels"]`` the same as
    free-surface elevations h(x_g) + depth, what a gauge fixed to the flume measures when the bed
    is unknown) and state the final state.
    The neighbor list is allocated once, with capacity_factor times the initial occupancy (and
    as many extra slots per cell of its cell list); an overflow during a run shows in
    aux["status"] (and makes ``fit`` stop).
    """
    search = solver.search_for(scene.config)
    probe = search.allocate(scene.state.xi, scene.state.zeta, scene.params.bathymetry)
    # extra slots in the neighbor rows *and* in the cells of the cell list (jax-md adds
    # extra_capacity to both): particles that bunch up in a cell overflow it otherwise
    extra = int(np.ceil((capacity_factor - 1.0) * probe.max_occupancy))
    nbrs = search.allocate(scene.state.xi, scene.state.zeta, scene.params.bathymetry, extra_capacity=extra)
    gauge_x = jnp.asarray([x for _, x in scene.config.gauges], scene.state.xi.dtype) if scene.config.gauges else None

    def loss(theta):
        b = make_bathymetry(theta)
        s0 = scene.state_for(b) if scene.state_for is not None else scene.state
        params = scene.params._replace(bathymetry=b)
        (s, _), info = solver.simulate(scene.config, params, s0, nbrs, n_steps, checkpoint=checkpoint)
        if gauge_x is not None:
            info = dict(info, levels=info["gauges"] + b.h(gauge_x))
        return misfit(info, s), {"status": s.status, "gauges": info.get("gauges"), "levels": info.get("levels"),
                                 "free_surface_count": info["free_surface_count"]}

    return loss


def _is_bound(b):
    return b is None or isinstance(b, tuple)


def _map_bounded(f, tree, bounds):
    """f(x, lo, hi) on each leaf that has bounds (lo, hi); leaves with None stay as they are."""
    return jax.tree.map(lambda x, b: x if b is None else f(x, *b), tree, bounds, is_leaf=_is_bound)


def _to_unbounded(theta, bounds):
    def logit(x, lo, hi):
        u = jnp.clip((x - lo) / (hi - lo), 1e-9, 1 - 1e-9)
        return jnp.log(u) - jnp.log1p(-u)

    return _map_bounded(logit, theta, bounds)


def _to_bounded(z, bounds):
    return _map_bounded(lambda x, lo, hi: lo + (hi - lo) * jax.nn.sigmoid(x), z, bounds)


def _check_bounds(theta, bounds):
    leaves = jax.tree.leaves(theta)
    bl = jax.tree.leaves(bounds, is_leaf=_is_bound)
    if len(bl) != len(leaves):
        raise ValueError(f"bounds must have one entry (None or (lo, hi)) per parameter leaf: "
                         f"{len(leaves)} leaves, {len(bl)} bounds")
    for i, (x, b) in enumerate(zip(leaves, bl)):
        if b is None:
            continue
        lo, hi = (float(v) for v in b)
        x = np.asarray(x)
        if not lo < hi:
            raise ValueError(f"bounds[{i}] = {b}: need lo < hi")
        if np.any(x <= lo) or np.any(x >= hi):
            raise ValueError(f"theta leaf {i} = {x} lies outside its bounds ({lo}, {hi})")


def _fingerprint(**args) -> str:
    """The arguments a checkpoint belongs to, as text (arrays by their values): a resume with other
    arguments is refused rather than silently continued."""
    return json.dumps({k: jax.tree.map(lambda x: np.asarray(x).tolist(), v) for k, v in args.items()}, sort_keys=True)


def _save_checkpoint(path: Path, fingerprint, z, opt_state, history, thetas, gnorms, k_next, done, wall_s):
    """Writes the fit's state atomically (a temporary file renamed over ``path``): after a kill the
    file holds the last completed iteration, never a partial write."""
    arrays = {f"z{i}": np.asarray(x) for i, x in enumerate(jax.tree.leaves(z))}
    arrays.update({f"s{i}": np.asarray(x) for i, x in enumerate(jax.tree.leaves(opt_state))})
    if thetas:
        arrays.update({f"t{i}": np.stack(x) for i, x in enumerate(zip(*(jax.tree.leaves(t) for t in thetas)))})
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        np.savez(f, fingerprint=fingerprint, history=np.asarray(history, float), gnorms=np.asarray(gnorms, float),
                 k_next=k_next, done=done, wall_s=wall_s, **arrays)
    os.replace(tmp, path)


def _load_checkpoint(path: Path, fingerprint, z, opt_state, theta0):
    """(z, opt_state, history, thetas, gnorms, k_next, done, wall_s) from ``path``, shaped like
    the templates z, opt_state, theta0; ValueError naming what does not match."""
    with np.load(path) as f:
        if "fingerprint" not in f.files or str(f["fingerprint"]) != fingerprint:
            theirs = json.loads(str(f["fingerprint"])) if "fingerprint" in f.files else {}
            differ = sorted(k for k, v in json.loads(fingerprint).items() if theirs.get(k) != v)
            raise ValueError(f"checkpoint {str(path)!r} belongs to a fit with other {', '.join(differ) or 'arguments'}; "
                             "remove it or give another file to start afresh")

        def restore(tree, key, what):
            leaves, treedef = jax.tree.flatten(tree)
            found = sorted((k for k in f.files if k[0] == key and k[1:].isdigit()), key=lambda k: int(k[1:]))
            if len(found) != len(leaves) or any(f[k].shape != np.shape(x) for k, x in zip(found, leaves)):
                raise ValueError(f"checkpoint {str(path)!r}: its {what} do not match this fit's "
                                 f"({len(found)} arrays against {len(leaves)}, or other shapes)")
            return treedef, [jnp.asarray(f[k], jnp.asarray(x).dtype) for k, x in zip(found, leaves)]

        zdef, zl = restore(z, "z", "parameters")
        sdef, sl = restore(opt_state, "s", "optimizer state")
        history, gnorms = list(f["history"]), list(f["gnorms"])
        tdef = jax.tree.structure(theta0)
        stacked = [f[k] for k in sorted((k for k in f.files if k[0] == "t" and k[1:].isdigit()), key=lambda k: int(k[1:]))]
        thetas = [jax.tree.unflatten(tdef, [a[i] for a in stacked]) for i in range(len(history))]
        return (jax.tree.unflatten(zdef, zl), jax.tree.unflatten(sdef, sl), history, thetas, gnorms,
                int(f["k_next"]), bool(f["done"]), float(f["wall_s"]))


class _CompiledOnce:
    """``fn`` (jitted) compiled ahead of time at its first call for each set of argument shapes,
    then only run: no retrace from another thread's context (L-BFGS's callbacks, ``_host_loss``),
    and nothing compiled for a fit that stops before its first evaluation (``check``)."""

    def __init__(self, fn):
        self.fn, self._compiled = fn, {}

    def compiled(self, *args):
        leaves, tree = jax.tree.flatten(args)
        key = (tree, tuple((jnp.shape(x), jnp.result_type(x)) for x in leaves))
        if key not in self._compiled:
            self._compiled[key] = self.fn.lower(*args).compile()
        return self._compiled[key]

    def __call__(self, *args):
        return self.compiled(*args)(*args)


_GRADIENTS: dict = {}  # (loss, the bounds' values) -> _CompiledOnce, the last GRADIENTS_KEPT
GRADIENTS_KEPT = 4


def _gradient(loss: Callable, bounds) -> _CompiledOnce:
    """z -> ((loss, aux), d loss / d z) for theta = ``_to_bounded(z, bounds)``, compiled once per
    loss and bounds in a process: the starts of ``multistart`` and a fit continued with the same
    loss share one compile (the last GRADIENTS_KEPT are kept)."""
    key = (loss, _fingerprint(bounds=bounds))  # every value (a repr elides those of long arrays)
    if key not in _GRADIENTS:
        while len(_GRADIENTS) >= GRADIENTS_KEPT:
            _GRADIENTS.pop(next(iter(_GRADIENTS)))
        _GRADIENTS[key] = _CompiledOnce(jax.jit(jax.value_and_grad(lambda z: loss(_to_bounded(z, bounds)),
                                                                   has_aux=True)))
    return _GRADIENTS[key]


def _host_loss(value_and_grad, z):
    """z -> loss for L-BFGS's line search, which takes the loss and its gradient inside the
    compiled update: host callbacks to ``fit``'s compiled gradient (``value_and_grad``, a
    ``_CompiledOnce``), so that the update's program holds no second copy of the
    simulation and its adjoint (with it the update compiled in 34-57 s against the gradient's 25 s
    on the sloshing twin of benchmarks/inverse.py; benchmarks/README.md "A fit's compile cost")."""
    def shapes():  # (the loss, the gradient) as compiled (called when the update is traced)
        (value, _), grads = value_and_grad.compiled(z).out_info
        return jax.tree.map(lambda x: jax.ShapeDtypeStruct(x.shape, x.dtype), (value, grads))

    def host_value_and_grad(z):
        (value, _), g = value_and_grad(z)
        return np.asarray(value), jax.tree.map(np.asarray, g)

    @jax.custom_vjp
    def value_fn(z):
        return jax.pure_callback(lambda z: host_value_and_grad(z)[0], shapes()[0], z)

    def forward(z):
        return jax.pure_callback(host_value_and_grad, shapes(), z)

    value_fn.defvjp(forward, lambda g, ct: (jax.tree.map(lambda x: ct * x, g),))
    return value_fn


def fit(loss: Callable, theta0, *, optimizer: str = "adam", learning_rate: float = 0.05,
        iterations: int = 50, bounds=None, tol: float = 0.0, check: Callable | None = None,
        progress: bool = False, checkpoint=None) -> FitResult:
    """Minimizes loss(theta) -> (value, aux) from theta0 with optax.

    optimizer: "adam" (learning_rate in the unbounded variables z) or "lbfgs" (line search).
    bounds: a pytree like theta0 of None or (lo, hi) per leaf; theta0 must lie strictly inside.
    tol: stop when the loss falls below it. check(theta): raises ValueError for a parameter set
    that is not physical (e.g. a bed crossing the free surface); it is called before each
    evaluation. checkpoint: a file (.npz) written after every iteration (parameters, optimizer
    state, history); if it exists the fit continues from it, so a killed fit resumed with the
    same arguments ends where an uninterrupted one would (a finished one returns its result);
    other arguments (optimizer, learning_rate, iterations, tol, bounds, theta0) are refused
    (ValueError). The loss itself is not recorded: a changed loss needs a new file.
    Raises FitError (see the module docstring), carrying the iterations done so far in
    ``FitError.partial`` (and, with a checkpoint, on disk). The gradient is traced and compiled
    once per loss and bounds in a process (``_gradient``); L-BFGS's line search calls it back.
    """
    if optimizer not in ("adam", "lbfgs"):
        raise ValueError(f"optimizer must be 'adam' or 'lbfgs', got {optimizer!r}")
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations!r}")
    bounds = jax.tree.map(lambda _: None, theta0) if bounds is None else bounds
    _check_bounds(theta0, bounds)
    theta_of = lambda z: _to_bounded(z, bounds)
    # strongly typed from the start (a Python float gives weak-typed z, and the optimizer's first
    # update, strong, would compile the gradient a second time), compiled once (``_CompiledOnce``)
    z = _to_unbounded(jax.tree.map(lambda x: jnp.asarray(x, jnp.asarray(x).dtype), theta0), bounds)
    value_and_grad = _gradient(loss, bounds)
    opt = optax.adam(learning_rate) if optimizer == "adam" else optax.lbfgs()
    value_fn = _host_loss(value_and_grad, z) if optimizer == "lbfgs" else None
    update = jax.jit(lambda g, s, z, v: opt.update(g, s, z) if optimizer == "adam" else
                     opt.update(g, s, z, value=v, grad=g, value_fn=value_fn))
    opt_state = opt.init(z)
    history, thetas, gnorms = [], [], []
    k_first, done, wall0 = 0, False, 0.0
    path = Path(checkpoint) if checkpoint is not None else None
    fingerprint = _fingerprint(optimizer=optimizer, learning_rate=learning_rate, iterations=iterations, tol=tol,
                               bounds=repr(bounds), theta0=theta0)
    if path is not None and path.exists():
        z, opt_state, history, thetas, gnorms, k_first, done, wall0 = _load_checkpoint(path, fingerprint, z, opt_state,
                                                                                       theta0)
        if progress:
            print(f"fit: resumed {path} at iteration {k_first}", flush=True)
    t0 = time.perf_counter() - wall0

    def evaluate(z, k):
        theta = theta_of(z)
        if check is not None:
            try:
                check(theta)
            except ValueError as e:
                raise FitError(f"iteration {k}: parameters rejected: {e}", k, theta) from e
        (value, aux), g = value_and_grad(z)
        status = int(aux["status"])
        if status:
            raise FitError(f"iteration {k}: the run inside the loss failed: {st.describe(status)}", k, theta)
        if not np.isfinite(float(value)):
            raise FitError(f"iteration {k}: the loss is {float(value)} at theta = {theta}", k, theta)
        if not all(np.all(np.isfinite(np.asarray(x))) for x in jax.tree.leaves(g)):
            raise FitError(f"iteration {k}: the gradient is not finite at theta = {theta}", k, theta)
        return theta, float(value), g

    for k in range(k_first, iterations + 1) if not done else ():
        try:
            theta, value, g = evaluate(z, k)
        except FitError as e:
            if thetas:
                e.partial = FitResult(thetas[-1], np.asarray(history), thetas, np.asarray(gnorms),
                                      time.perf_counter() - t0, k - 1)
            raise
        history.append(value)
        thetas.append(jax.tree.map(np.asarray, theta))
        gnorms.append(float(optax.tree.norm(g)))
        if progress:
            print(f"fit {k}: loss {value:.6g}  |grad| {gnorms[-1]:.3g}  theta {thetas[-1]}", flush=True)
        done = k == iterations or value < tol
        if not done:
            updates, opt_state = update(g, opt_state, z, value)
            z = optax.apply_updates(z, updates)
        if path is not None:
            _save_checkpoint(path, fingerprint, z, opt_state, history, thetas, gnorms, k + 1, done,
                             time.perf_counter() - t0)
        if done:
            break
    return FitResult(thetas[-1], np.asarray(history), thetas, np.asarray(gnorms), time.perf_counter() - t0,
                     len(history) - 1)


def grid_search(loss: Callable, axes: dict, fixed: dict | None = None):
    """Evaluates loss(theta) -> (value, aux) on the tensor grid of ``axes`` ({name: 1D values}),
    theta = {**fixed, name: value, ...}; a run that fails (``aux["status"]`` set) or a non-finite
    loss counts as +inf. Returns (the lowest grid point as theta, the values (n_0, n_1, ...)).
    For a few parameters whose loss has several minima: a start for ``fit`` in the right basin
    (each point costs one forward run, no gradient)."""
    names = list(axes)
    values = [np.asarray(axes[n], float) for n in names]
    if any(v.ndim != 1 or v.size == 0 for v in values):
        raise ValueError(f"axes must map names to non-empty 1D arrays, got shapes {[v.shape for v in values]}")
    f = jax.jit(loss)
    fixed = {} if fixed is None else dict(fixed)
    grid = np.empty([v.size for v in values])
    for idx in np.ndindex(*grid.shape):
        value, aux = f({**fixed, **{n: jnp.asarray(v[i]) for n, v, i in zip(names, values, idx)}})
        value = float(value)
        grid[idx] = value if np.isfinite(value) and not int(aux["status"]) else np.inf
    return _grid_point(axes, np.unravel_index(np.argmin(grid), grid.shape), fixed), grid


def _grid_point(axes: dict, idx, fixed: dict | None) -> dict:
    """theta at grid index idx of ``axes`` (floats), with the fixed parameters."""
    return {**(fixed or {}), **{n: float(np.asarray(axes[n], float)[i]) for n, i in zip(axes, idx)}}


def grid_minima(grid) -> list:
    """Indices of the local minima of a grid of loss values, lowest first: points no higher than
    their axis neighbours (2 per axis; not the diagonals: on a coarse grid across valleys that
    run diagonally, as a sill's height and position trade off, a diagonal neighbour lies in the
    next valley and would hide this one) and lower than at least one finite one (or with none
    finite: a lone point among failed runs); of neighbouring minima of equal value (a tie across
    a symmetric grid) only the first is kept. Non-finite points are never minima."""
    g = np.asarray(grid, float)
    padded = np.pad(g, 1, constant_values=np.inf)
    no_higher, lower, alone = np.isfinite(g), np.zeros(g.shape, bool), np.ones(g.shape, bool)
    for axis in range(g.ndim):
        for o in (0, 2):
            nb = padded[tuple(slice(o, o + n) if a == axis else slice(1, n + 1) for a, n in enumerate(g.shape))]
            no_higher &= g <= nb
            lower |= (g < nb) & np.isfinite(nb)
            alone &= ~np.isfinite(nb)
    candidates = sorted((tuple(int(i) for i in ix) for ix in np.argwhere(no_higher & (lower | alone))),
                        key=lambda ix: (g[ix], ix))
    kept = []
    for ix in candidates:
        if not any(sum(abs(a - b) for a, b in zip(ix, k)) <= 1 for k in kept):
            kept.append(ix)
    return kept


class MultiStartResult(NamedTuple):
    """best: the FitResult with the lowest final loss; fits: one FitResult (or the FitError that
    stopped it) per start; starts: the starting parameters; grid: the grid values (see
    ``grid_search``); wall_s: seconds, grid included."""

    best: FitResult
    fits: list
    starts: list
    grid: np.ndarray
    wall_s: float


def multistart(loss: Callable, axes: dict, *, starts: int = 3, iterations: int = 50, fixed: dict | None = None,
               checkpoint=None, **fit_options) -> MultiStartResult:
    """``grid_search`` on ``axes``, then ``fit`` from each of the ``starts`` lowest local minima of
    the grid (``grid_minima``; fewer where the grid has fewer), iterations // (number of starts)
    iterations each, so that all fits together take at most ``iterations``. A start whose fit
    stops with FitError keeps its partial history (or none) and the others go on. fit_options go
    to ``fit`` (optimizer, bounds, tol, ...). checkpoint: a path prefix; the grid is kept in
    ``<prefix>_grid.npz`` and start i's fit in ``<prefix>_start<i>.npz`` (``fit``'s checkpoint),
    so a killed multistart called again with the same arguments goes on where it stopped (other
    axes, fixed parameters or fit arguments are refused).
    Returns MultiStartResult; raises FitError if every start failed."""
    if starts < 1:
        raise ValueError(f"starts must be >= 1, got {starts!r}")
    t0 = time.perf_counter()
    grid_file = Path(f"{checkpoint}_grid.npz") if checkpoint is not None else None
    fingerprint = _fingerprint(axes={k: np.asarray(v, float) for k, v in axes.items()}, fixed=fixed or {})
    if grid_file is not None and grid_file.exists():
        with np.load(grid_file) as f:
            if str(f["fingerprint"]) != fingerprint:
                raise ValueError(f"checkpoint {str(grid_file)!r} belongs to other axes or fixed parameters; "
                                 "remove it or give another prefix to start afresh")
            grid = f["grid"]
    else:
        _, grid = grid_search(loss, axes, fixed)
        if grid_file is not None:
            tmp = grid_file.with_name(grid_file.name + ".tmp")
            with open(tmp, "wb") as f:
                np.savez(f, grid=grid, fingerprint=fingerprint)
            os.replace(tmp, grid_file)
    if not np.isfinite(grid).any():
        raise FitError("multistart: every grid point failed (a failed run or a non-finite loss)", 0, None)
    # a grid without a local minimum (a plateau) still starts from its lowest point
    minima = grid_minima(grid)[:starts] or [tuple(int(i) for i in np.unravel_index(np.argmin(grid), grid.shape))]
    each = iterations // len(minima)
    if each < 1:
        raise ValueError(f"iterations = {iterations} cannot be shared between {len(minima)} starts")
    thetas0 = [_grid_point(axes, ix, fixed) for ix in minima]
    fits = []
    for i, theta0 in enumerate(thetas0):
        own = None if checkpoint is None else f"{checkpoint}_start{i}.npz"
        try:
            fits.append(fit(loss, theta0, iterations=each, checkpoint=own, **fit_options))
        except FitError as e:
            fits.append(e)
    done = [f.partial if isinstance(f, FitError) else f for f in fits]
    done = [f for f in done if f is not None]
    if not done:
        raise FitError(f"multistart: the fit failed from every start: {[str(f) for f in fits]}", 0, thetas0[0])
    best = min(done, key=lambda f: f.loss[-1])
    return MultiStartResult(best, fits, thetas0, grid, time.perf_counter() - t0)


def tikhonov(theta, prior, weight):
    """weight * sum of squared differences from a prior pytree: a regularization term."""
    return weight * sum(jnp.sum((a - b) ** 2) for a, b in zip(jax.tree.leaves(theta), jax.tree.leaves(prior)))
