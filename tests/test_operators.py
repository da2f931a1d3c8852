"""Accuracy of the operator library (METHOD.md §2, checks T1 and T2), float64."""
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsph import accuracy as acc
from jaxsph import coordinates as co
from jaxsph import operators as op
from jaxsph import solver
from jaxsph.config import Config


@pytest.mark.parametrize("h_over_d0", [1.2, 1.5])
@pytest.mark.parametrize("jitter,spread", [(0.0, 0.0), (0.3, 0.3)])
def test_sph2_exact_on_quadratics(h_over_d0, jitter, spread):
    x, y, vol = acc.jittered_lattice(24, 24, 1.0, jitter, seed=0, volume_spread=spread)
    e = acc.model_errors(x, y, vol, 1.0, acc.quadratic, h_over_d0=h_over_d0)
    # interior and truncated-support (edge / free-surface-like) particles alike
    assert max(e["sph2"]) <= 1e-9, e["sph2"]
    assert max(e["gradient_2nd"]) <= 1e-9, e["gradient_2nd"]
    # the 0th-order models are not exact on disorder (METHOD.md T1: 0.08-88 interior)
    if jitter:
        assert e["espanol_revenga"][0] > 1e-2 and e["laplacian_eq6"][0] > 1e-2


def _ops(x, y, vol, phi, h=1.2):
    nbrs = acc.lattice_neighbors(x, y, h)
    return nbrs, acc.all_operators(jnp.asarray(x), jnp.asarray(y), jnp.asarray(vol), nbrs.idx,
                                   jnp.asarray(h), jnp.asarray(phi))


def test_first_order_gradient_and_divergence_exact_for_linear_fields():
    x, y, vol = acc.jittered_lattice(24, 24, 1.0, 0.3, seed=4, volume_spread=0.3)
    phi = 0.4 * x - 1.1 * y + 3.0
    _, out = _ops(x, y, vol, phi)
    np.testing.assert_allclose(np.asarray(out["grad1"]), np.broadcast_to([0.4, -1.1], (x.size, 2)),
                               atol=1e-10)
    nbrs = acc.lattice_neighbors(x, y, 1.2)
    p = op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.asarray(vol), nbrs.idx, 1.2)
    g = op.first_order_gradient_stencil(p, op.corrected_kernel_gradient(p))
    div = op.divergence(g, jnp.asarray(2 * x + y), jnp.asarray(x - 0.5 * y))
    np.testing.assert_allclose(np.asarray(div), 1.5, atol=1e-10)


def test_stencil_form_equals_direct_eq24():
    """c_ij applied to phi equals 2 M^-1 b computed directly from eqs. (24)-(27)."""
    x, y, vol = acc.jittered_lattice(24, 24, 1.0, 0.3, seed=5, volume_spread=0.3)
    phi, _, _ = acc.smooth_field(x / 8, y / 8)
    nbrs = acc.lattice_neighbors(x, y, 1.2)
    p = op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.asarray(vol), nbrs.idx, 1.2)
    c = op.corrected_kernel_gradient(p)
    s = op.sph2(p, c)
    got = np.asarray(s.second(jnp.asarray(phi)))
    P = jax.tree.map(np.asarray, p)
    gx, gy, ok = np.asarray(c.gx), np.asarray(c.gy), np.asarray(s.ok)
    dphi = np.where(P.mask, phi[np.minimum(P.idx, x.size - 1)] - phi[:, None], 0.0)
    for i in np.nonzero(ok)[0][::37]:
        m = P.mask[i]
        dx, dy, v, f = P.dx[i, m], P.dy[i, m], P.vol[i, m], dphi[i, m]
        gwx, gwy = gx[i, m], gy[i, m]
        grad1 = np.array([np.sum(v * f * gwx), np.sum(v * f * gwy)])
        q = np.stack([dx * dx, dy * dy, dx * dy])
        g = np.stack([np.array([np.sum(v * qq * gwx), np.sum(v * qq * gwy)]) for qq in q])
        pv = q - (dx[None] * g[:, :1] + dy[None] * g[:, 1:])
        F = (dx * gwx + dy * gwy) / np.hypot(dx, dy) ** 4
        M = (v * F * q) @ pv.T
        b = (v * F * q) @ (f - (dx * grad1[0] + dy * grad1[1]))
        d = 2 * np.linalg.solve(M, b)
        np.testing.assert_allclose(got[i], [d[0], d[1], d[2] / 2], rtol=1e-9, atol=1e-12)


def test_convergence_under_disorder(report):
    d0s, table, orders = acc.convergence_table(resolutions=(10, 20, 40, 80), jitter=0.2)
    assert orders["sph2_laplacian"] >= 0.9, (table["sph2_laplacian"], orders)
    assert all(np.diff(table["sph2_laplacian"]) < 0)
    assert orders["gradient_2nd"] >= 1.8, orders
    assert orders["gradient_1st"] >= 0.9, orders
    for k in ("sph2_laplacian", "espanol_revenga_laplacian", "laplacian_eq6", "gradient_1st", "gradient_2nd"):
        report(f"T2 convergence, jitter 0.2 d0, d0 = 1/10..1/80: {k}: RMS errors "
               + ", ".join(f"{e:.3g}" for e in table[k]) + f"; fitted order {orders[k]:.2f}")


def test_zeroth_order_models_on_regular_lattice():
    """Eqs. (3), (4), (22) on an unjittered lattice, interior particles."""
    x, y, vol = acc.jittered_lattice(24, 24, 1.0, 0.0)
    h = 1.2
    nbrs = acc.lattice_neighbors(x, y, h)
    p = op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.asarray(vol), nbrs.idx, h)
    inner = acc.interior(x, y, 2 * h)
    one = jnp.ones(x.size)
    np.testing.assert_allclose(np.asarray(op.interpolate(p, one, jnp.asarray(vol), h))[inner], 0.99976, atol=1e-5)
    rho = op.density(p, jnp.asarray(vol), h)  # mass = volume (rho0 = 1)
    np.testing.assert_allclose(np.asarray(rho)[inner], 0.99976, atol=1e-5)
    pres = jnp.asarray(3.0 - 2.0 * y)
    g4 = np.asarray(op.gradient_stencil(p)(pres))[inner]
    gm = np.asarray(op.monaghan_pressure_gradient(p, pres, jnp.ones(x.size), jnp.asarray(vol)))[inner]
    np.testing.assert_allclose(gm, g4, atol=1e-10)  # symmetric lattice: sum_j V grad_w = 0
    # eq. (4) returns L . grad p: on a lattice with h = 1.2 d0 the moment L_yy is 0.9908, not 1
    lyy = np.asarray(op.correction_matrix(p))[inner, 1, 1]
    assert np.all(np.abs(lyy - 1) < 0.01)
    np.testing.assert_allclose(g4[:, 1], -2.0 * lyy, rtol=1e-12)
    np.testing.assert_allclose(g4[:, 0], 0.0, atol=1e-12)


def test_guard_never_nan_and_reports_fallback():
    # a lattice patch, one isolated particle and a collinear row: rejected correction matrices
    x, y, vol = acc.jittered_lattice(8, 8, 1.0, 0.1, seed=2)
    x = np.concatenate([x, [30.0], 40.0 + np.arange(8) * 0.9])
    y = np.concatenate([y, [30.0], np.full(8, 40.0)])
    vol = np.ones(x.size)
    phi = jnp.asarray(x**2 + y)
    nbrs = acc.lattice_neighbors(x, y, 1.2)

    def f(xx, yy, ph):
        p = op.pairs(xx, yy, jnp.asarray(vol), nbrs.idx, 1.2)
        c = op.corrected_kernel_gradient(p)
        s = op.sph2(p, c)
        return s.second(ph), s.gradient(ph), c.ok, s.ok

    d2, g2, okL, okM = f(jnp.asarray(x), jnp.asarray(y), phi)
    assert np.all(np.isfinite(np.asarray(d2))) and np.all(np.isfinite(np.asarray(g2)))
    assert not np.any(np.asarray(okM)[64:]) and not np.any(np.asarray(okL)[64:])
    assert np.all(np.asarray(okM)[:64][acc.interior(x[:64], y[:64], 2.4)])
    loss = lambda xx, yy, ph: jnp.sum(f(xx, yy, ph)[0] ** 2) + jnp.sum(f(xx, yy, ph)[1] ** 2)
    grads = jax.grad(loss, argnums=(0, 1, 2))(jnp.asarray(x), jnp.asarray(y), phi)
    assert all(np.all(np.isfinite(np.asarray(g))) for g in grads)


def test_spread_guard_rejects_only_near_singular_or_wrong_signed_laplacian_rows():
    """max_spread: a row whose SPH(2) Laplacian diagonal -sum_j c_ij is not negative, or whose
    coefficients spread over more than max_spread times their sum, takes Espanol-Revenga's
    stencil. On a regular lattice exactly the outermost layer has a positive diagonal (the
    second layer in is all-positive, spread 1); a sparse irregular cloud (40 % of a jittered
    lattice removed) has rows of both kinds; every other row is unchanged."""
    def build(x, y, max_spread):
        p = op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.ones(x.size), acc.lattice_neighbors(x, y, 1.2).idx, 1.2)
        return p, op.sph2(p, op.corrected_kernel_gradient(p), max_spread=max_spread)

    def sums(p, s):
        lap = np.asarray(jnp.where(p.mask, s.second.coef[..., 0] + s.second.coef[..., 1], 0.0))
        return lap.sum(1), np.abs(lap).sum(1)

    def check(x, y):
        p, free = build(x, y, np.inf)
        _, guarded = build(x, y, 20.0)
        total, absolute = sums(p, free)
        bad = np.asarray(free.ok) & ((total <= 0) | (absolute > 20 * total))
        np.testing.assert_array_equal(np.asarray(guarded.ok), np.asarray(free.ok) & ~bad)
        es = np.asarray(op.espanol_revenga_stencil(p).coef)
        np.testing.assert_allclose(np.asarray(guarded.second.coef)[bad], es[bad], rtol=1e-14, atol=0)
        np.testing.assert_allclose(np.asarray(guarded.second.coef)[~bad], np.asarray(free.second.coef)[~bad],
                                   rtol=1e-14, atol=0)
        return total, absolute, bad

    x, y, _ = acc.jittered_lattice(24, 24, 1.0, 0.0, seed=0)
    total, absolute, bad = check(x, y)
    edge = np.minimum.reduce([x - x.min(), x.max() - x, y - y.min(), y.max() - y]) < 0.5
    np.testing.assert_array_equal(bad, edge)  # the outermost layer: diagonal > 0
    assert np.all(total[edge] < 0) and np.all(absolute[~edge] < 1.01 * total[~edge])
    x, y, _ = acc.jittered_lattice(16, 16, 1.0, 0.45, seed=2)
    keep = np.random.default_rng(2).random(x.size) > 0.4
    total, absolute, bad = check(x[keep], y[keep])
    spread = absolute / np.abs(total)
    assert np.sum(bad & (spread > 20)) >= 2 and np.sum(bad & (spread <= 20)) >= 2  # near-singular; wrong sign
    assert np.sum(~bad & (spread > 3)) >= 2  # rows spread wider than a lattice's, rightly signed, are kept


def test_pair_share_guard_rejects_rows_tied_to_one_neighbor():
    """max_pair_share: a row whose largest SPH(2) Laplacian coefficient exceeds max_pair_share times
    the row's sum (its coupling to the rest of the water nets to <= 0 at share 1) takes
    Espanol-Revenga's stencil; every other row is unchanged. A regular lattice's inner rows share
    at most 0.19 and are kept; a sparse irregular cloud has such rows that the spread guard at 20
    keeps."""
    def build(x, y, **guard):
        p = op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.ones(x.size), acc.lattice_neighbors(x, y, 1.2).idx, 1.2)
        return p, op.sph2(p, op.corrected_kernel_gradient(p), **guard)

    def check(x, y):
        p, free = build(x, y)
        _, guarded = build(x, y, max_pair_share=1.0)
        lap = np.asarray(jnp.where(p.mask, free.second.coef[..., 0] + free.second.coef[..., 1], 0.0))
        total, largest, absolute = lap.sum(1), lap.max(1), np.abs(lap).sum(1)
        bad = np.asarray(free.ok) & (largest > total)
        np.testing.assert_array_equal(np.asarray(guarded.ok), np.asarray(free.ok) & ~bad)
        es = np.asarray(op.espanol_revenga_stencil(p).coef)
        np.testing.assert_allclose(np.asarray(guarded.second.coef)[bad], es[bad], rtol=1e-14, atol=0)
        np.testing.assert_allclose(np.asarray(guarded.second.coef)[~bad], np.asarray(free.second.coef)[~bad],
                                   rtol=1e-14, atol=0)
        return total, largest, absolute, bad

    x, y, _ = acc.jittered_lattice(24, 24, 1.0, 0.0, seed=0)
    total, largest, _, bad = check(x, y)
    edge = np.minimum.reduce([x - x.min(), x.max() - x, y - y.min(), y.max() - y]) < 0.5
    np.testing.assert_array_equal(bad, edge)  # the outermost layer (sum < 0) only
    assert np.all(largest[~edge] < 0.2 * total[~edge])
    x, y, _ = acc.jittered_lattice(16, 16, 1.0, 0.45, seed=2)
    keep = np.random.default_rng(2).random(x.size) > 0.4
    total, largest, absolute, bad = check(x[keep], y[keep])
    assert np.sum(bad & (total > 0) & (absolute <= 20 * total)) >= 5  # rightly signed, not spread: still tied


def test_close_pair_guard_rejects_the_rows_of_a_near_coincident_pair():
    """min_distance: the rows with a neighbor closer than it take Espanol-Revenga's stencil, every
    other row is unchanged; a lattice (spacing 1) has none at 0.5. With a particle planted 0.3 from
    an inner one, exactly the pair's two rows are rejected. (In a full lattice those two rows are
    benign: the pair's coefficient is positive, 0.26 of the row sum; the CADAM row that failed had
    a sparse, irregular neighborhood, operators.sph2.)"""
    def build(x, y, **guard):
        p = op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.ones(x.size), acc.lattice_neighbors(x, y, 1.2).idx, 1.2)
        return p, op.sph2(p, op.corrected_kernel_gradient(p), **guard)

    x, y, _ = acc.jittered_lattice(16, 16, 1.0, 0.0, seed=0)
    _, free = build(x, y)
    _, guarded = build(x, y, min_distance=0.5)
    np.testing.assert_array_equal(np.asarray(guarded.ok), np.asarray(free.ok))
    i = int(np.argmin(np.hypot(x - 8.0, y - 8.0)))
    x, y = np.append(x, x[i] + 0.3), np.append(y, y[i])
    p, free = build(x, y)
    _, guarded = build(x, y, min_distance=0.5)
    close = np.zeros(x.size, bool)
    close[[i, x.size - 1]] = True
    np.testing.assert_array_equal(np.asarray(guarded.ok), np.asarray(free.ok) & ~close)
    es = np.asarray(op.espanol_revenga_stencil(p).coef)
    np.testing.assert_allclose(np.asarray(guarded.second.coef)[close], es[close], rtol=1e-14, atol=0)
    np.testing.assert_allclose(np.asarray(guarded.second.coef)[~close], np.asarray(free.second.coef)[~close],
                               rtol=1e-14, atol=0)


def _matrix(stencil, n):
    """The dense (n, n) matrix of a one-component Stencil (NumPy)."""
    idx, coef = np.asarray(stencil.idx), np.asarray(stencil.coef)[..., 0]
    a = np.zeros((n, n))
    rows = np.repeat(np.arange(n), idx.shape[1])
    real = idx.ravel() < n
    np.add.at(a, (rows[real], idx.ravel()[real]), coef.ravel()[real])
    return a - np.diag(a.sum(1))


def test_dissipative_laplacian_is_eq6_on_physical_offsets_and_never_amplifies():
    """The viscous term's "dissipative" / "signed" Laplacians: eq. (6) on the physical offsets of a
    sheared frame (y = zeta + h(xi)), every coefficient >= 0, no eigenvalue with a positive real part, where the
    transformed SPH(2) Laplacian of the same open lattice has eigenvalues of +12 / d0^2 (h' = 0)
    and +38 / d0^2 (h' = 1.41): an explicit diffusion step u + dt nu L u that grows its
    one-sided (surface) rows' modes at a rate nu Re(lambda) whatever dt."""
    config = Config(d0=1.0, box_lower=(0.0, 0.0), box_upper=(16.0, 12.0), walls=(0.0, 16.0, 0.0),
                    viscous_laplacian="signed")
    x, zeta, vol = acc.jittered_lattice(16, 12, 1.0, 0.0)
    y = zeta + 0.3 * np.sin(2 * np.pi * x / 16)
    wide = acc.lattice_neighbors(x, zeta, 2.0).idx  # a superset of the physical support's pairs
    frame = op.pairs(jnp.asarray(x), jnp.asarray(zeta), jnp.asarray(vol), wide, 1.2)
    phys = op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.asarray(vol), wide, 1.2)
    lap = op.dissipative_laplacian_stencil(frame, jnp.asarray(y), 1.2)
    np.testing.assert_allclose(np.asarray(lap.coef), np.asarray(op.laplacian_stencil(phys).coef), rtol=1e-12,
                               atol=1e-14)
    assert np.asarray(lap.coef).min() >= 0
    assert np.max(np.linalg.eigvals(_matrix(lap, x.size)).real) < 1e-12
    inner = acc.interior(x, zeta, 2.4)  # eq. (6) on a flat lattice: 0.9 % low (its second moment)
    flat = op.dissipative_laplacian_stencil(frame, jnp.asarray(zeta), 1.2)
    np.testing.assert_allclose(np.asarray(flat(jnp.asarray(x**2 + zeta**2)))[inner, 0], 4.0, rtol=0.01)
    c = op.corrected_kernel_gradient(frame)
    second, grad1 = op.sph2(frame, c).second, op.first_order_gradient_stencil(frame, c)
    for hp, lo in ((0.0, 10.0), (1.41, 35.0)):
        sph2 = co.laplacian_stencil(second, grad1, jnp.full(x.size, hp), jnp.zeros(x.size))
        assert np.max(np.linalg.eigvals(_matrix(sph2, x.size)).real) > lo
        # "signed": the dissipative rows only where SPH(2)'s diagonal is not negative (the outermost
        # layer, 52 of 192 rows) remove every growing mode; the other rows stay exact on quadratics
        signed = solver.viscous_stencil(config, sph2, frame, jnp.asarray(y), 1.2)
        assert np.max(np.linalg.eigvals(_matrix(signed, x.size)).real) < 1e-12
        kept = np.asarray(sph2.diagonal()[:, 0] < 0)
        assert kept.sum() == 140
        np.testing.assert_array_equal(np.asarray(signed.coef)[kept], np.asarray(sph2.coef)[kept])


def test_compact_keeps_the_support_pairs_in_list_order():
    """operators.compact: each row keeps exactly its pairs inside 2h, in the list's order, padding
    after them; truncation is told by ``dropped``; the compacted stencils equal the full ones."""
    x, y, _ = acc.jittered_lattice(12, 12, 1.0, 0.2, seed=4)
    h, nbrs = 1.2, acc.lattice_neighbors(x, y, 1.4)  # a list reaching past the support 2h = 2.4
    idx = np.asarray(nbrs.idx)
    n = x.size
    slots = int(np.ceil(0.75 * idx.shape[1]))  # below the list's width
    assert slots < idx.shape[1]
    cidx, count = (np.asarray(a) for a in op.compact(jnp.asarray(x), jnp.asarray(y), nbrs.idx, h, slots))
    for i in range(n):
        js = [j for j in idx[i] if j < n and np.hypot(x[j] - x[i], y[j] - y[i]) < 2 * h]
        assert count[i] == len(js) and list(cidx[i, :len(js)]) == js and np.all(cidx[i, len(js):] == n)
    full = op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.ones(n), nbrs.idx, h)
    comp = op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.ones(n), nbrs.idx, h, slots=slots)
    assert not bool(op.dropped(comp)) and bool(op.dropped(op.pairs(jnp.asarray(x), jnp.asarray(y), jnp.ones(n),
                                                                  nbrs.idx, h, slots=int(count.max()) - 1)))
    np.testing.assert_array_equal(np.asarray(comp.count), np.asarray(full.count))
    phi = jnp.asarray(np.sin(x / 3) * y)
    a, b = (op.sph2(p, op.corrected_kernel_gradient(p)).second(phi) for p in (full, comp))
    np.testing.assert_allclose(np.asarray(b), np.asarray(a), rtol=1e-12, atol=1e-12)


def test_differentiable_in_positions_and_values():
    x, y, vol = acc.jittered_lattice(10, 10, 1.0, 0.2, seed=3)
    phi, _, _ = acc.smooth_field(x / 5, y / 5)
    nbrs = acc.lattice_neighbors(x, y, 1.2)

    def loss(xx, ph):
        p = op.pairs(xx, jnp.asarray(y), jnp.asarray(vol), nbrs.idx, 1.2)
        s = op.sph2(p, op.corrected_kernel_gradient(p))
        return jnp.sum(s.second(ph) ** 2) + jnp.sum(s.gradient(ph) ** 2)

    gx, gp = jax.grad(loss, argnums=(0, 1))(jnp.asarray(x), jnp.asarray(phi))
    rng = np.random.default_rng(0)
    for g, arg in ((gx, 0), (gp, 1)):
        t = rng.normal(size=x.size)
        eps = 1e-6
        a = [jnp.asarray(x), jnp.asarray(phi)]
        ap, am = list(a), list(a)
        ap[arg] = a[arg] + eps * t
        am[arg] = a[arg] - eps * t
        fd = (loss(*ap) - loss(*am)) / (2 * eps)
        assert float(jnp.dot(g, t)) == pytest.approx(float(fd), rel=1e-6)


def test_second_derivatives_api():
    x, y, vol = acc.jittered_lattice(16, 16, 0.1, 0.3, seed=7, volume_spread=0.2)
    pts = np.stack([x, y], -1)
    phi, _, second = acc.quadratic(x, y)
    d = op.second_derivatives(pts, phi, vol, 0.12)
    assert d.shape == (x.size, 3)
    inner = acc.interior(x, y, 0.24)
    np.testing.assert_allclose(np.asarray(d)[inner], second[inner], atol=1e-8)
    es = op.second_derivatives(pts, phi, vol, 0.12, model="espanol_revenga")
    assert es.shape == (x.size, 3) and np.all(np.isfinite(np.asarray(es)))
    with pytest.raises(ValueError, match="model must be one of"):
        op.second_derivatives(pts, phi, vol, 0.12, model="morris")
    with pytest.raises(ValueError, match=r"points must have shape \(N, 2\)"):
        op.second_derivatives(pts[:, :1], phi, vol, 0.12)
    bad = pts.copy(); bad[3, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        op.second_derivatives(bad, phi, vol, 0.12)
    with pytest.raises(ValueError, match="volumes must be positive"):
        op.second_derivatives(pts, phi, -vol, 0.12)
    with pytest.raises(ValueError, match="smoothing length"):
        op.second_derivatives(pts, phi, vol, -0.1)
    with pytest.raises(ValueError, match="values must have shape"):
        op.second_derivatives(pts, phi[:-1], vol, 0.12)


def test_float32_accuracy_cost(report):
    """float32 is available for speed; its cost on the quadratic test is measured here."""
    x, y, vol = acc.jittered_lattice(24, 24, 1.0, 0.3, seed=0, volume_spread=0.3)
    e32 = acc.model_errors(*(a.astype(np.float32) for a in (x, y, vol)), 1.0, acc.quadratic)
    e64 = acc.model_errors(x, y, vol, 1.0, acc.quadratic)
    # round-off of phi ~ 1e3 in float32 (eps 6e-8) amplified by 1/d0^2 and by cond(M) at the edges
    assert e32["sph2"][0] < 1e-3 and e32["sph2"][1] < 0.1
    assert e32["sph2"][0] > 100 * e64["sph2"][0]  # the cost is real, and float32 really ran
    report(f"float32 cost, quadratic on 24x24 jittered lattice (|phi| <= 1.3e3): SPH(2) max error "
           f"{e32['sph2'][0]:.2g} interior / {e32['sph2'][1]:.2g} truncated (float64: {e64['sph2'][0]:.2g} / "
           f"{e64['sph2'][1]:.2g}); 2nd-order gradient {e32['gradient_2nd'][0]:.2g} / {e32['gradient_2nd'][1]:.2g}")


@pytest.mark.parametrize("n", [2, 3])
def test_closed_form_inverse_matches_lapack_and_its_gradient(n):
    """op.det_adjugate (the guards' 2 x 2 and 3 x 3 inverses in closed form) against
    jnp.linalg: determinant, inverse and the reverse-mode derivative of the inverse."""
    a = jnp.asarray(np.random.default_rng(n).standard_normal((50, n, n)) + 2.0 * np.eye(n))
    det, adj = op.det_adjugate(a)
    np.testing.assert_allclose(det, jnp.linalg.det(a), rtol=1e-12)
    np.testing.assert_allclose(adj / det[:, None, None], jnp.linalg.inv(a), rtol=1e-10, atol=1e-12)
    w = jnp.asarray(np.random.default_rng(9).standard_normal((50, n, n)))
    f = lambda inv: lambda m: jnp.sum(w * inv(m))
    g_closed = jax.grad(f(lambda m: (lambda d, j: j / d[:, None, None])(*op.det_adjugate(m))))(a)
    np.testing.assert_allclose(g_closed, jax.grad(f(jnp.linalg.inv))(a), rtol=1e-9, atol=1e-10)
