"""The Smagorinsky eddy viscosity (jaxsph.turbulence, Config.eddy_viscosity), float64."""
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsph import accuracy as acc
from jaxsph import operators as op
from jaxsph import solver, turbulence
from jaxsph.config import Config
from jaxsph.scenes import hydrostatic


def _lattice(jitter=0.0):
    x, y, vol = acc.jittered_lattice(20, 20, 1.0, jitter, seed=3)
    nbrs = acc.lattice_neighbors(x, y, 1.2)
    p = op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.asarray(vol), nbrs.idx, 1.2)
    return x, y, p, op.first_order_gradient_stencil(p, op.corrected_kernel_gradient(p))


def test_smagorinsky_viscosity_sees_strain_not_rotation():
    """nu_t = (C_s d0)^2 |S| from the corrected gradient (exact on linear fields, disorder too):
    a shear u = g y gives |S| = |g|, a stretch u = a x, v = -a y gives 2|a|, a rigid rotation
    none; walls carry none."""
    x, y, _, grad = _lattice(jitter=0.2)
    fluid = jnp.asarray(x < 15.0)
    length = 0.12 * 1.0

    def nu_t(u, v):
        return np.asarray(turbulence.smagorinsky_viscosity(grad(jnp.asarray(u)), grad(jnp.asarray(v)), length, fluid))

    f = np.asarray(fluid)
    np.testing.assert_allclose(nu_t(-2.5 * y, 0 * y)[f], length**2 * 2.5, rtol=1e-9)
    np.testing.assert_allclose(nu_t(1.5 * x, -1.5 * y)[f], length**2 * 3.0, rtol=1e-9)
    assert np.max(np.abs(nu_t(-0.7 * y, 0.7 * x))) < 1e-12 * length**2
    assert not np.any(nu_t(-2.5 * y, 0 * y)[~f])


def test_eddy_stencil_is_div_nu_grad_for_a_varying_viscosity():
    """div(nu grad phi) with nu = 1 + 0.2 x on phi = x^2 / 2 is 1 + 0.4 x: Morris's pair mean gives
    it (the plain nu_i lap phi = 1 + 0.2 x would miss grad nu . grad phi by 0.2 x, up to 3); every
    coefficient stays >= 0."""
    x, y, p, _ = _lattice()
    diss = op.dissipative_laplacian_stencil(p, jnp.asarray(y), 1.2)
    nu = 1.0 + 0.2 * x
    eddy = turbulence.eddy_stencil(diss, jnp.asarray(nu))
    got = np.asarray(eddy(jnp.asarray(0.5 * x**2)))[:, 0]
    inner = acc.interior(x, y, 2.4)
    np.testing.assert_allclose(got[inner], (1.0 + 0.4 * x)[inner], rtol=0.012)  # eq. (6): 0.9 % low on a lattice
    assert np.asarray(eddy.coef).min() >= 0


def test_eddy_viscosity_limits_the_adaptive_step_and_is_checked():
    """The adaptive step keeps dt <= 0.125 d0^2 / (nu + max nu_t), nu and nu_t in one explicit term;
    a negative C_s is refused by name."""
    config = Config(d0=0.5, box_lower=(0.0, 0.0), box_upper=(8.0, 8.0), walls=(0.0, 8.0, 0.0),
                    adaptive_dt=True, eddy_viscosity=0.12)
    prm = hydrostatic(d0=2.5).params
    free = float(solver.adaptive_dt(config, prm, jnp.asarray(0.0)))
    limited = float(solver.adaptive_dt(config, prm, jnp.asarray(0.0), nu_eddy=jnp.asarray(1000.0)))
    assert limited == pytest.approx(0.125 * 0.25 / (prm.nu + 1000.0), rel=1e-12) and limited < 0.1 * free
    with pytest.raises(ValueError, match=r"Config.eddy_viscosity must be >= 0 .*got -0.1"):
        Config(d0=0.5, box_lower=(0.0, 0.0), box_upper=(8.0, 8.0), walls=(0.0, 8.0, 0.0), eddy_viscosity=-0.1)


def test_the_step_limits_its_adaptive_dt_by_the_eddy_viscosity_it_applies():
    """In the step: a flat tank in a shear u = 40 zeta [1/s] with C_s = 2 (nu_t ~ (C_s d0)^2 40 = 1000
    cm^2/s) takes the step 0.125 d0^2 / (nu + max nu_t) (max nu_t the step's info
    ``eddy_viscosity_max``), far below the Courant and force limits; the shear's nu_t is the
    formula's wherever the corrected gradient sees the shear exactly."""
    sc = hydrostatic(d0=2.5, rsin=0.0, adaptive_dt=True, eddy_viscosity=2.0)
    fluid = np.asarray(sc.state.kind) == 0
    s = sc.state._replace(u=jnp.where(jnp.asarray(fluid), 40.0 * sc.state.zeta, 0.0))
    nbrs = solver.search_for(sc.config).allocate(s.xi, s.zeta, sc.params.bathymetry)
    _, info = solver.simulate_jit(sc.config, sc.params, s, nbrs, 1)
    dt, nu_max = float(info["dt"][0]), float(info["eddy_viscosity_max"][0])
    assert nu_max >= (2.0 * 2.5) ** 2 * 40.0 * (1 - 1e-9)
    assert dt == pytest.approx(0.125 * 2.5**2 / (float(sc.params.nu) + nu_max), rel=1e-9)
    speed = 40.0 * float(np.max(np.asarray(sc.state.zeta)[fluid]))
    assert dt < 0.25 * float(solver.adaptive_dt(sc.config, sc.params, jnp.asarray(speed)))  # the rest's limit
