"""The free-surface Dirichlet value (pressure.surface_pressure) on a lattice, float64."""
import jax
import jax.numpy as jnp
import numpy as np

from jaxsph import operators as op
from jaxsph import pressure, scenes, solver

D0 = 1.0


def _surface(xi, zeta, free, config):
    nbrs = solver.search_for(config).allocate(xi, zeta)
    pr = op.pairs(xi, zeta, jnp.full(xi.shape, D0 * D0), nbrs.idx, jnp.asarray(config.h))
    return pressure.surface_pressure(pr, jnp.zeros_like(xi), free, rho0=1.0, gravity=980.0, d0=D0, h=config.h)


def test_surface_value_on_a_flat_lattice_and_bounded_where_the_normal_vanishes():
    """Top row of a flat still tank: p_s = 0.984 rho0 g d0 / 2 (the regularized normal). A
    particle deep in the lattice, flagged free and moved down by 1e-6 d0 (m then points up), has
    an almost vanishing m = -sum V grad_w: its offset must stay ~0 and its derivative bounded
    (m / |m| gives a unit normal in an arbitrary direction: the full 490 there)."""
    sc = scenes.hydrostatic(rsin=0.0, d0=D0)
    s, c = sc.state, sc.config
    fluid = np.asarray(s.kind) == 0
    zeta = np.asarray(s.zeta)
    top = fluid & (zeta > zeta[fluid].max() - 0.3 * D0)
    mid = fluid & (np.abs(np.asarray(s.xi) - 25.5) < 0.3) & (np.abs(zeta - 20.5) < 0.3)
    assert mid.sum() == 1
    i = int(np.argmax(mid))
    free = jnp.asarray(top | mid)
    ps = np.asarray(_surface(s.xi, s.zeta, free, c))
    away = top & (np.asarray(s.xi) > 5) & (np.asarray(s.xi) < 45)  # clear of the side walls
    np.testing.assert_allclose(ps[away], 0.984 * 980.0 * D0 / 2, rtol=2e-3)
    assert np.all(ps[fluid & ~(top | mid)] == 0)

    def p_mid(dz):
        return _surface(s.xi, s.zeta.at[i].add(dz), free, c)[i]

    value, slope = jax.value_and_grad(p_mid)(-1e-6 * D0)
    assert abs(float(value)) < 1e-2  # m / |m| gives rho0 g d0 / 2 = 490 here
    assert abs(float(slope)) < 10 * 980.0  # ~3.3e3 per cm: 10 h / d0 times the offset's scale
