import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsph import bathymetry as bm

X = jnp.linspace(-20.0, 80.0, 1201)
CASES = {
    "flat": bm.Flat(0.3),
    "sinusoidal": bm.Sinusoidal(6.0),
    "polynomial": bm.Polynomial(jnp.array([0.1, -0.02, 0.01, 1e-4])),
    "sill": bm.TriangularSill(10.0, 25.0, 40.0, 6.5, 3.0),
    "spline": bm.CubicSpline(jnp.linspace(0.0, 60.0, 8), jnp.array([0, 1, 3, 2, -1, 0.5, 1, 0.0])),
}


@pytest.mark.parametrize("name", CASES)
def test_derivatives_match_autodiff(name):
    b = CASES[name]
    d1 = jax.vmap(jax.grad(b.h))(X)
    d2 = jax.vmap(jax.grad(jax.grad(b.h)))(X)
    np.testing.assert_allclose(b.dh(X), d1, atol=1e-12)
    np.testing.assert_allclose(b.d2h(X), d2, atol=1e-12)
    # h is C^2 on a fine grid: no jumps in h''
    assert float(jnp.max(jnp.abs(jnp.diff(b.d2h(X))))) < 0.05


def test_paper_wavy_bottom_eq29():
    b = bm.Sinusoidal(10.0)
    k = 2 * np.pi / 50
    x = np.linspace(0, 50, 11)
    np.testing.assert_allclose(b.h(x), -10 * np.sin(k * x), atol=1e-12)
    np.testing.assert_allclose(b.dh(x), -10 * k * np.cos(k * x), atol=1e-12)
    np.testing.assert_allclose(b.d2h(x), 10 * k * k * np.sin(k * x), atol=1e-12)


def test_sill_rounding_keeps_shape_and_area():
    s = CASES["sill"]
    # exact piecewise-linear profile away from the rounded kinks
    for x, want in [(0.0, 0.0), (17.5, 6.5 / 2), (32.5, 6.5 / 2), (50.0, 0.0), (14.0, 6.5 * 4 / 15)]:
        assert float(s.h(x)) == pytest.approx(want, abs=1e-12)
    xs = jnp.linspace(0, 50, 20001)
    assert float(jnp.trapezoid(s.h(xs), xs)) == pytest.approx(0.5 * 30 * 6.5, rel=1e-6)
    assert 6.0 < float(s.h(25.0)) < 6.5  # the crest is lowered by the rounding


def test_spline_interpolates_knots_and_extends_linearly():
    s = CASES["spline"]
    np.testing.assert_allclose(s.h(s.x_knots), s.h_knots, atol=1e-12)
    assert float(s.d2h(-5.0)) == 0.0 and float(s.d2h(0.0)) == pytest.approx(0.0, abs=1e-12)
    assert float(s.h(-5.0)) == pytest.approx(float(s.h(0.0) - 5 * s.dh(0.0)))
    with pytest.raises(ValueError, match="knots span"):
        s.check_covers(-1.0, 50.0)
    s.check_covers(0.0, 60.0)


def test_parameters_are_differentiable():
    g = jax.grad(lambda b: jnp.sum(b.h(X[:50]) ** 2))(CASES["spline"])
    assert np.all(np.isfinite(np.asarray(g.h_knots))) and float(jnp.abs(g.h_knots).sum()) > 0
    g = jax.grad(lambda b: b.h(12.0))(CASES["sill"])
    assert float(g.height) > 0 and np.isfinite(float(g.rounding))
    # jit and vmap reconstruct the pytree from tracers without tripping validation
    f = jax.jit(lambda b: b.d2h(jnp.array(5.0)))
    assert np.isfinite(float(f(CASES["sinusoidal"])))


def test_bad_input_is_rejected_at_construction():
    with pytest.raises(ValueError, match="rounding must be > 0"):
        bm.TriangularSill(10.0, 25.0, 40.0, 6.5, 0.0)
    with pytest.raises(ValueError, match="rounding = 9.0 must be <= 7.5"):
        bm.TriangularSill(10.0, 25.0, 40.0, 6.5, 9.0)
    with pytest.raises(ValueError, match="x_start < x_crest < x_end"):
        bm.TriangularSill(30.0, 25.0, 40.0, 6.5, 1.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        bm.CubicSpline(jnp.array([0.0, 2.0, 1.0]), jnp.zeros(3))
    with pytest.raises(ValueError, match=">= 3 knots"):
        bm.CubicSpline(jnp.array([0.0, 1.0]), jnp.zeros(2))
    with pytest.raises(ValueError, match="wavelength must be a positive"):
        bm.Sinusoidal(2.0, -50.0)
    with pytest.raises(ValueError, match="amplitude must be a finite"):
        bm.Sinusoidal(float("nan"))
