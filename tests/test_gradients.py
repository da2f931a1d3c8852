"""Gradients through whole runs: reverse mode against central finite differences (float64).

A sloshing tank (374 particles, 100 steps) over a sinusoidal bed and over a triangular sill (and,
over the sine, 50 steps against viscosity, alpha and the initial surface);
loss = time mean of a gauge depth + half the time mean of another gauge's squared depth. Every
run is checked to have run all its steps: a run that fails (a particle through a wall: the sine
bed at 1.2x lost one at step 96-180; a neighbor overflow) freezes, and its loss is then a jump,
not the run's (with 1.25x capacity the loss jumped 3 % at 0.89x where the cells overflowed at
step 85: the earlier 200-step sign test had compared frozen runs). The loss roughens with the run
length (the exploding tangent, README "Gradients"): at 150 steps the sill's x_crest gradient is
1.2e-3 off the central difference and its misfit slope at 0.9x the height is +72. The
gradient setting: no shifting, stabilizer or pressure clamp; the blended free surface (the
default Config.free_surface_width) keeps the run continuous in the bed: with flagged Dirichlet
rows (width 0) a flag flip is a jump, and the sill's sign test failed on one (slope -52 at 0.8 of
the true height, a flag flipping at eps 1e-4).
"""
import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsph import bathymetry as bm
from jaxsph import scenes, solver
from jaxsph.driver import _allocate

STEPS = 100
BEDS = {"sinusoidal": bm.Sinusoidal(1.0, 10.0), "sill": bm.TriangularSill(2.0, 5.0, 8.0, 1.0, 1.0)}


def _scene(bed):
    sc = scenes.sloshing(width=10.0, depth=5.0, amplitude=0.5, d0=0.5, bathymetry=bed,
                         gauges=(("a", 2.0), ("b", 7.5)), ppe_tol=1e-12, ppe_maxiter=4000,
                         shifting=False, dynamic_stabilizer=False, clamp_pressure=False)
    search = solver.search_for(sc.config)
    # 1.5x the initial capacity (slots and cells): with jax-md's 1.25x the run over 0.89 of the
    # true amplitude overflowed its cells at step 85 and froze there, a 3 % jump in the loss
    probe = _allocate(search, sc.state)
    nbrs = _allocate(search, sc.state, capacity=-(-3 * probe.max_occupancy // 2),
                     cells=-(-3 * probe.cell_list_capacity // 2))
    return sc, nbrs


def _loss(info):
    g = info["gauges"]
    return jnp.mean(g[:, 0]) + 0.5 * jnp.mean(g[:, 1] ** 2)


def _setup(bed):
    sc, nbrs = _scene(bed)

    def run(b, checkpoint):
        p = sc.params._replace(bathymetry=b)
        _, info = solver.simulate(sc.config, p, sc.state_for(b), nbrs, STEPS, checkpoint=checkpoint)
        return _loss(info), info

    return sc, run


def _ok(info):
    """A failed run (overflow, ...) freezes its state, and the loss of a frozen run is not the
    run's loss: every evaluation here checks that all steps ran."""
    assert int(np.max(np.asarray(info["status"]))) == 0 and bool(np.all(np.asarray(info["active"])))


@pytest.fixture(scope="module", params=list(BEDS))
def case(request):
    bed = BEDS[request.param]
    sc, run = _setup(bed)
    forward = jax.jit(lambda b: run(b, None))
    value_and_grad = jax.jit(jax.value_and_grad(lambda b: run(b, "sqrt")[0]))
    return request.param, bed, forward, value_and_grad


def test_gradient_matches_central_differences(case, report):
    name, bed, forward, value_and_grad = case
    value, grad = value_and_grad(bed)
    ref, info = forward(bed)
    _ok(info)
    assert np.isclose(value, ref, rtol=1e-12)  # checkpointing does not change the value
    assert float(info["ppe_residual"].max()) < 1e-10
    eps = 1e-6
    for field in dataclasses.fields(bed):
        x = float(getattr(bed, field.name))
        (lp, ip), (lm, im) = (forward(dataclasses.replace(bed, **{field.name: x + d})) for d in (eps, -eps))
        _ok(ip), _ok(im)
        fd = float(lp - lm) / (2 * eps)
        ad = float(getattr(grad, field.name))
        rel = abs(ad - fd) / max(abs(fd), 1e-12)
        report(f"gradient {name}.{field.name}: reverse mode {ad:.8g}, central FD {fd:.8g}, rel. diff {rel:.1e}")
        assert np.isfinite(ad) and rel < 1e-4


SIGN_PROBES = {"sinusoidal": "amplitude", "sill": "height"}


def test_gradient_changes_sign_at_the_true_bed(case, report):
    """Misfit (L(b) - L(true))^2 along one bed parameter p (the sine's amplitude, the sill's
    height): its derivative is < 0 at 0.9 p_true and > 0 at 1.1 p_true (the same compiled
    value-and-gradient as the check above). Farther out the loss roughens: at 1.15-1.25 of the
    sine's amplitude it steps by +-0.06 per 0.005 (the exploding tangent of README "Gradients")."""
    name, bed, forward, value_and_grad = case
    field = SIGN_PROBES[name]
    p_true = float(getattr(bed, field))
    truth, _ = value_and_grad(bed)
    slopes = []
    for factor in (0.9, 1.1):
        value, grad = value_and_grad(dataclasses.replace(bed, **{field: factor * p_true}))
        _ok(forward(dataclasses.replace(bed, **{field: factor * p_true}))[1])
        slopes.append(2.0 * float(value - truth) * float(getattr(grad, field)))
    report(f"{name}: d misfit / d {field}: {slopes[0]:.4g} at 0.9x, {slopes[1]:.4g} at 1.1x the true value")
    assert slopes[0] < 0 < slopes[1]


def test_gradient_in_viscosity_alpha_and_initial_surface(report):
    """The same loss over 50 steps against nu, alpha (Params) and the initial surface's amplitude
    a (y = 5 + a cos(pi x / 10) cm, through ``Scene.state_for(bed, surface)``): reverse mode
    against central differences at relative steps of 1e-4 (at 1e-6 the differences' round-off was
    2e-4 of the small nu derivative)."""
    bed = BEDS["sinusoidal"]
    sc, nbrs = _scene(bed)

    def run(theta):
        nu, alpha, a = theta
        p = sc.params._replace(nu=nu, alpha=alpha)
        s0 = sc.state_for(bed, lambda x: 5.0 + a * jnp.cos(jnp.pi * x / 10.0))
        _, info = solver.simulate(sc.config, p, s0, nbrs, 50, checkpoint="sqrt")
        return _loss(info), info

    forward = jax.jit(run)
    theta = (sc.params.nu, sc.params.alpha, 0.5)
    value, grad = jax.jit(jax.value_and_grad(lambda th: run(th)[0]))(theta)
    ref, info = forward(theta)
    _ok(info)
    assert np.isclose(value, ref, rtol=1e-12)
    for k, name in enumerate(("nu", "alpha", "amplitude")):
        eps = 1e-4 * abs(float(theta[k]))
        (lp, ip), (lm, im) = (forward(tuple(t + d if i == k else t for i, t in enumerate(theta))) for d in (eps, -eps))
        _ok(ip), _ok(im)
        fd = float(lp - lm) / (2 * eps)
        rel = abs(float(grad[k]) - fd) / max(abs(fd), 1e-12)
        report(f"gradient sloshing {name}: reverse mode {float(grad[k]):.8g}, central FD {fd:.8g}, rel. diff {rel:.1e}")
        assert np.isfinite(float(grad[k])) and float(grad[k]) != 0.0 and rel < 1e-4
