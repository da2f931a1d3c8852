"""The transformed operators (METHOD.md §3, checks T3a, T3b, T6), float64."""
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsph import accuracy as acc
from jaxsph import bathymetry as bm
from jaxsph import coordinates as co

RHO, G, H = 1.0, 980.0, 50.0


def _run(b, lattice, d0, field):
    xi, zeta, vol, nbrs = lattice
    x, y = co.to_physical(jnp.asarray(xi), jnp.asarray(zeta), b)
    out = acc.transformed_operators(jnp.asarray(xi), jnp.asarray(zeta), jnp.asarray(vol), nbrs.idx,
                                    jnp.asarray(acc.H_OVER_D0 * d0), b, field(np.asarray(x), np.asarray(y)))
    return jax.tree.map(np.asarray, out), acc.interior(xi, zeta, 2 * acc.H_OVER_D0 * d0)


def hydrostatic(x, y):
    return jnp.asarray(RHO * G * (H - y))


def test_mapping_and_jacobian():
    b = bm.Sinusoidal(6.0)
    x = jnp.linspace(0, 50, 7)
    xi, zeta = co.to_computational(x, jnp.full(7, 20.0), b)
    np.testing.assert_allclose(co.to_physical(xi, zeta, b)[1], 20.0)
    hp = b.dh(x)
    # J_ab = d xi_b / d x_a by autodiff of the map (x, y) -> (xi, zeta)
    f = lambda r: jnp.stack(co.to_computational(r[0], r[1], b))
    jac = jax.vmap(jax.jacfwd(f))(jnp.stack([x, jnp.full(7, 20.0)], -1))  # [b, a] = d xi_b / d x_a
    np.testing.assert_allclose(np.swapaxes(jac, 1, 2), co.jacobian(hp), atol=1e-14)
    np.testing.assert_allclose(co.c_trans(hp, b.d2h(x))[:, 3], -2 * hp)


def test_hydrostatic_over_parabola_is_exact():
    """p = rho g (H - y) is quadratic in (xi, zeta) over h = c x^2: exact to round-off."""
    b = bm.Polynomial(jnp.array([0.0, 0.0, 0.02]))
    lattice = acc.computational_lattice(20, 20, 1.0, 0.3, seed=2, origin=(-10.0, 0.0))
    out, _ = _run(b, lattice, 1.0, hydrostatic)
    ok = out["ok"]
    assert ok.mean() > 0.99
    g = out["grad2"][ok]
    assert np.abs(g[:, 0]).max() / (RHO * G) <= 1e-8
    assert np.abs(g[:, 1] + RHO * G).max() / (RHO * G) <= 1e-8
    assert np.abs(out["lap_sph2"][ok]).max() / (RHO * G / 1.0) <= 1e-8
    # the seed's Jacobian sign (J = [[1, +h'], [0, 1]]) would give dp/dx = -2 rho g h' instead
    hp = np.asarray(b.dh(jnp.asarray(lattice[0])))[ok]
    assert np.abs(hp).max() > 0.3


WAVY = acc.computational_lattice  # alias for readability below
D0S = (1.0, 0.5, 0.25)
LATTICES = {}


def wavy_lattice(d0):
    if d0 not in LATTICES:  # 50 cm wide, the 10 cm band above the bed where curvature acts
        n = round(1 / d0)
        LATTICES[d0] = WAVY(50 * n, 10 * n, d0, 0.2, seed=1)
    return LATTICES[d0]


@pytest.mark.parametrize("R", [2.0, 6.0, 10.0, 14.0])
def test_hydrostatic_over_wavy_bottom_converges(R, report):
    b = bm.Sinusoidal(R)
    errs = {k: [] for k in ("grad1", "grad2", "lap_sph2", "lap_es")}
    for d0 in D0S:
        out, inner = _run(b, wavy_lattice(d0), d0, hydrostatic)
        for k in ("grad1", "grad2"):
            e = out[k] - np.array([0.0, -RHO * G])
            errs[k].append(np.sqrt(np.mean(np.sum(e[inner] ** 2, 1))) / (RHO * G))
        errs["lap_sph2"].append(np.sqrt(np.mean(out["lap_sph2_g1"][inner] ** 2)))
        errs["lap_es"].append(np.sqrt(np.mean(out["lap_es"][inner] ** 2)))
        np.testing.assert_allclose(out["lap_stencil"], out["lap_sph2_g1"], rtol=1e-9, atol=1e-6)
    orders = {k: acc.fitted_order(D0S, v) for k, v in errs.items()}
    assert orders["grad1"] >= 0.9, (errs, orders)
    assert orders["grad2"] >= 1.8, (errs, orders)
    assert orders["lap_sph2"] >= 0.9, (errs, orders)
    for k, v in errs.items():
        report(f"T3b R={R:g} cm, d0 = 1, 0.5, 0.25 cm: {k} RMS " + ", ".join(f"{e:.3g}" for e in v)
               + f" ({'relative to rho g' if 'grad' in k else 'g/cm^3 * cm/s^2 / cm'}); order {orders[k]:.2f}")


def test_transformed_laplacian_of_general_field(report):
    """T6: phi = sin(a x) cos(b y) over R = 10 cm, against its exact Laplacian -(a^2 + b^2) phi."""
    a, bb = 2 * np.pi / 25, np.pi / 10
    b = bm.Sinusoidal(10.0)
    field = lambda x, y: jnp.asarray(np.sin(a * x) * np.cos(bb * y))
    errs, errs_es = [], []
    for d0 in D0S:
        xi, zeta, vol, nbrs = wavy_lattice(d0)
        out, inner = _run(b, (xi, zeta, vol, nbrs), d0, field)
        y = zeta + np.asarray(b.h(jnp.asarray(xi)))
        exact = -(a * a + bb * bb) * np.sin(a * xi) * np.cos(bb * y)
        errs.append(np.sqrt(np.mean((out["lap_sph2_g1"] - exact)[inner] ** 2)))
        errs_es.append(np.sqrt(np.mean((out["lap_es"] - exact)[inner] ** 2)))
    order = acc.fitted_order(D0S, errs)
    assert order >= 0.9, errs
    assert errs[-1] < 0.02 * (a * a + bb * bb)
    report(f"T6 R=10: SPH(2) c_trans Laplacian RMS {', '.join(f'{e:.3g}' for e in errs)} (order {order:.2f}); "
           f"Espanol-Revenga {', '.join(f'{e:.3g}' for e in errs_es)} (order {acc.fitted_order(D0S, errs_es):.2f})")


def test_physical_kernel_keeps_the_frame_operators_exact_and_its_support_round():
    """Config.kernel_frame "physical" (operators.pairs with y_kernel, hp): over a steep parabola
    (|h'| up to 2.4) each particle's pairs are exactly those within 2h physically (a list of the
    frame's reach 1 misses some), W is the physical distance's, the uncorrected kernel gradient
    is the derivative of that W in (xi_i, zeta_i) (the chain rule's A^T, against autodiff), and SPH(2) stays exact on quadratics in (xi, zeta): the hydrostatic
    pressure's transformed Laplacian vanishes to round-off."""
    from jaxsph import kernels
    from jaxsph import operators as op

    c, d0, h = 0.12, 1.0, acc.H_OVER_D0
    b = bm.Polynomial(jnp.array([0.0, 0.0, c]))
    xi, zeta, vol = acc.jittered_lattice(20, 20, d0, 0.2, seed=5, origin=(-10.0, 0.0))
    hp_np = 2 * c * xi
    s = np.abs(hp_np).max()
    reach = 0.5 * (s + np.sqrt(s * s + 4))
    assert s > 2.3 and reach > 2.6
    y = zeta + c * xi**2
    nbrs = op.cloud_neighbors(np.stack([xi, zeta], -1), h * reach * 1.01)[1]
    short = acc.lattice_neighbors(xi, zeta, h)  # the frame's own reach
    args = dict(y_kernel=jnp.asarray(y), hp=jnp.asarray(hp_np))
    pr = op.pairs(jnp.asarray(xi), jnp.asarray(zeta), jnp.asarray(vol), nbrs.idx, h, **args)
    pr_short = op.pairs(jnp.asarray(xi), jnp.asarray(zeta), jnp.asarray(vol), short.idx, h, **args)
    dist = np.hypot(xi[None, :] - xi[:, None], y[None, :] - y[:, None])
    brute = np.sum((dist < 2 * h) & (dist > 0), 1)
    np.testing.assert_array_equal(np.asarray(pr.count), brute)
    assert np.sum(np.asarray(pr_short.count) < brute) > 20
    idx, mask = np.asarray(pr.idx), np.asarray(pr.mask)
    rows = np.nonzero(mask)[0]
    d_pair = dist[rows, idx[mask]]
    np.testing.assert_allclose(np.asarray(pr.w)[mask], np.asarray(kernels.w(jnp.asarray(d_pair), h)), rtol=1e-9, atol=1e-14)

    # grad_w_ij is the derivative of W(|x(xi_j, zeta_j) - x(xi_i, zeta_i)|) in (xi_i, zeta_i) (autodiff)
    def w_of(ci, cj):
        xi_, yi_ = ci[0], ci[1] + c * ci[0] ** 2
        return kernels.w(jnp.hypot(cj[0] - xi_, cj[1] + c * cj[0] ** 2 - yi_), h)

    dw = jax.vmap(jax.grad(w_of))(jnp.stack([xi[rows], zeta[rows]], -1), jnp.stack([xi[idx[mask]], zeta[idx[mask]]], -1))
    far = d_pair > 1e-6
    np.testing.assert_allclose(np.asarray(pr.gx)[mask][far], np.asarray(dw[:, 0])[far], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(np.asarray(pr.gy)[mask][far], np.asarray(dw[:, 1])[far], rtol=1e-9, atol=1e-12)
    assert np.abs(hp_np[rows]).max() > 2.3

    corr = op.corrected_kernel_gradient(pr)
    sph2 = op.sph2(pr, corr)
    ok = np.asarray(sph2.ok)
    assert ok.mean() >= 0.98  # (the cloud's corners)
    phi = 1.3 * xi**2 - 0.7 * xi * zeta + 2.1 * zeta**2 + 0.4 * xi - 1.1 * zeta
    d2 = np.asarray(sph2.second(jnp.asarray(phi)))[ok]
    np.testing.assert_allclose(d2, np.broadcast_to([2.6, 4.2, -0.7], d2.shape), atol=1e-9)
    g1 = np.asarray(op.first_order_gradient_stencil(pr, corr)(jnp.asarray(0.4 * xi - 1.1 * zeta)))
    np.testing.assert_allclose(g1[np.asarray(corr.ok)], np.broadcast_to([0.4, -1.1], g1[np.asarray(corr.ok)].shape),
                               atol=1e-10)
    p = RHO * G * (H - y)
    hp, hpp = b.dh(jnp.asarray(xi)), b.d2h(jnp.asarray(xi))
    lap = np.asarray(co.physical_laplacian(sph2.second(jnp.asarray(p)), sph2.gradient(jnp.asarray(p)), hp, hpp))
    assert np.abs(lap[ok]).max() / (RHO * G) <= 1e-8
