"""The aggregation multigrid preconditioner of the PPE (jaxsph.multigrid), float64.

The system is the 2nd-1st PPE of the wavy-bottom tank (R = 6 cm, d0 = 1.25 cm, three levels)
one step in: fluid, wall and blended surface rows, non-symmetric."""
import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsph import multigrid as mg
from jaxsph import pressure, scenes, solver


@pytest.fixture(scope="module")
def system():
    sc = scenes.hydrostatic(rsin=6.0, d0=1.25, ppe_precond="multigrid")  # "auto" would pick Jacobi here
    c, s = sc.config, sc.state
    nbrs = nbrs0 = solver.search_for(c).allocate(s.xi, s.zeta)
    step = solver.make_step(c)
    (s1, nbrs), info = jax.jit(lambda cr, p: step(cr, p, capture=True))((s, nbrs), sc.params)
    ppe = info["ppe"]
    g = solver.multigrid_cells(c)
    diag = ppe.matrix.diagonal()[:, 0] + ppe.shift
    diag = jnp.where(ppe.unknown & (diag != 0), diag, 1.0)
    h = mg.setup(g, ppe.matrix, ppe.unknown, diag, s.xi, s.zeta)
    return dict(ppe=ppe, grid=g, hier=h, diag=diag, state=s, p=s1.p, iterations=int(info["ppe_iterations"]),
                config=c, nbrs=nbrs0)


def test_hierarchy_shapes_and_galerkin_coarse_operator(system):
    """Levels halve the cells down to <= COARSEST; each level keeps the occupied cells only; level 1's
    operator is exactly P^T D^-1 A P (P: piecewise constant on the 2 d0 cells), tested on a
    random coarse vector, and level 2 is the same product of level 1."""
    g, h, ppe, diag = system["grid"], system["hier"], system["ppe"], system["diag"]
    sizes = [nx * nz for nx, nz in g.shapes]
    assert len(sizes) == 3 and all(a > b for a, b in zip(sizes, sizes[1:])) and sizes[-1] <= mg.COARSEST
    m1 = h.coef[0].shape[0]
    used = int(jnp.max(jnp.where(ppe.unknown, h.agg, -1))) + 1  # occupied cells, numbered first
    assert m1 == mg.capacity(g, ppe.unknown.size) and 0 < used < m1 <= sizes[0]
    assert bool(jnp.all(jnp.where(ppe.unknown, h.agg < m1, h.agg == m1)))  # no cell overflowed here
    a = pressure.matvec(ppe)
    xc = jax.random.normal(jax.random.PRNGKey(0), (m1,))
    fine = jnp.where(ppe.unknown, jnp.pad(xc, (0, 1))[h.agg], 0.0)
    expected = jax.ops.segment_sum(jnp.where(ppe.unknown, a(fine) / diag, 0.0), h.agg, m1 + 1)[:m1]
    np.testing.assert_allclose(np.asarray(mg._apply(h.coef[0], h.nbr[0], xc)), np.asarray(expected),
                               rtol=1e-12, atol=1e-12 * float(jnp.max(jnp.abs(expected))))
    m2 = h.coef[1].shape[0]  # level 2, compact too: the same product of level 1
    assert m2 == mg.capacities(g, ppe.unknown.size)[1] <= sizes[1]
    x2 = jax.random.normal(jax.random.PRNGKey(1), (m2,))
    up = mg._apply(h.coef[0], h.nbr[0], jnp.pad(x2, (0, 1))[h.parent[0]])
    np.testing.assert_allclose(np.asarray(mg._apply(h.coef[1], h.nbr[1], x2)),
                               np.asarray(jax.ops.segment_sum(up, h.parent[0], m2 + 1)[:m2]), rtol=1e-11, atol=1e-11)


def test_levels_sized_to_the_occupied_cells_give_the_same_preconditioner(system):
    """multigrid.occupancy counts the cells each level of ``setup`` fills; capacities ``sized``
    from it (1.25x, the coarsest level kept) hold every one, cut level 1's padding, and give the
    V-cycle of the static bound to rounding (the padding rows are zeros). A capacity per level
    is required, and only positive ints."""
    ppe, g, h, s, diag = system["ppe"], system["grid"], system["hier"], system["state"], system["diag"]
    n = s.xi.size
    occupied = mg.occupancy(g, s.xi, s.zeta, ppe.unknown)
    assert list(occupied) == [int(np.sum(np.any(np.asarray(c) != 0, axis=1))) for c in h.coef]
    caps = mg.sized(g, occupied, n)
    bound = mg.capacities(g, n)
    assert all(o <= c <= b for o, c, b in zip(occupied, caps, bound)) and caps[0] < bound[0] and caps[-1] == bound[-1]
    tight = g._replace(capacity=caps)
    h2 = mg.setup(tight, ppe.matrix, ppe.unknown, diag, s.xi, s.zeta)
    assert [c.shape[0] for c in h2.coef] == list(caps)
    r = jnp.where(ppe.unknown, jax.random.normal(jax.random.PRNGKey(5), s.p.shape), 0.0)
    a = pressure.matvec(ppe)
    want = np.asarray(mg.preconditioner(g, h, a)(r))
    np.testing.assert_allclose(np.asarray(mg.preconditioner(tight, h2, a)(r)), want, rtol=0, atol=1e-12 * np.abs(want).max())
    config = system["config"]
    assert solver.multigrid_cells(dataclasses.replace(config, multigrid_capacity=caps)).capacity == caps
    with pytest.raises(ValueError, match="one capacity per multigrid level"):
        solver.multigrid_cells(dataclasses.replace(config, multigrid_capacity=caps[:-1]))
    with pytest.raises(ValueError, match="multigrid_capacity must be a tuple of positive ints"):
        dataclasses.replace(config, multigrid_capacity=(0, 5, 5))
    sized = solver.size_multigrid(config, s, system["nbrs"])  # every fluid particle and the walls next to them
    assert all(o <= c for o, c in zip(occupied, sized.multigrid_capacity)) and sized.multigrid_capacity[0] < bound[0]
    assert solver.size_multigrid(sized, s, system["nbrs"]) is sized  # nothing spread: kept as it is


def test_preconditioned_solve_agrees_with_jacobi_in_far_fewer_iterations(system):
    """Same solution to the tolerance, true residual below it, at least 4x fewer BiCGSTAB
    iterations than with Jacobi, cold and warm started; the step itself (which solved with the
    V-cycle) gives the pressure of a Jacobi solve of its system."""
    ppe, g, s = system["ppe"], system["grid"], system["state"]
    jac, _ = pressure.solve(ppe, s.p, method="bicgstab", tol=1e-10, maxiter=3000)
    scale = float(jnp.max(jnp.abs(jac.x)))
    np.testing.assert_allclose(np.asarray(system["p"]), np.maximum(np.asarray(jac.x), 0.0), atol=1e-6 * scale)
    assert 0 < system["iterations"] < 40
    for guess in (jnp.zeros_like(system["p"]), s.p):
        jac, _ = pressure.solve(ppe, guess, method="bicgstab", tol=1e-10, maxiter=3000)
        mgr, _ = pressure.solve(ppe, guess, method="bicgstab", tol=1e-10, maxiter=3000, multigrid=(g, s.xi, s.zeta))
        assert float(mgr.residual) <= 1e-10 and float(jac.residual) <= 1e-10
        scale = float(jnp.max(jnp.abs(jac.x)))
        np.testing.assert_allclose(np.asarray(mgr.x), np.asarray(jac.x), atol=1e-7 * scale)
        assert 4 * int(mgr.iterations) <= int(jac.iterations), (int(mgr.iterations), int(jac.iterations))


def test_preconditioner_is_linear_with_a_transpose_and_leaves_the_gradient_alone(system):
    """M is linear and <M x, y> = <x, M^T y> with M^T from jax.linear_transpose (what the
    transposed solves of reverse mode use); the gradient of a loss of the solved pressure with
    respect to the right-hand side's scale equals Jacobi's and the exact value (the pressure is
    linear in that scale on the unknowns: dL/ds = sum_i w_i cos(p_i / 1e4) p_i / 1e4)."""
    ppe, g, h, s = system["ppe"], system["grid"], system["hier"], system["state"]
    m = mg.preconditioner(g, h, pressure.matvec(ppe))
    kx, ky = jax.random.split(jax.random.PRNGKey(2))
    x = jnp.where(ppe.unknown, jax.random.normal(kx, s.p.shape), 0.0)
    y = jnp.where(ppe.unknown, jax.random.normal(ky, s.p.shape), 0.0)
    np.testing.assert_allclose(np.asarray(m(2.0 * x - 3.0 * y)), np.asarray(2.0 * m(x) - 3.0 * m(y)), rtol=1e-9,
                               atol=1e-12 * float(jnp.max(jnp.abs(m(x)))))
    mt = jax.linear_transpose(m, x)
    np.testing.assert_allclose(float(jnp.vdot(m(x), y)), float(jnp.vdot(x, mt(y)[0])), rtol=1e-10)

    def loss(scale, multi):
        # tol 1e-12: at 1e-11 Jacobi's gradient lay 0.7-1.1e-7 from the exact one (the transposed
        # solve's error, up to the condition number x tol; which side of 1e-7 depended on XLA's
        # summation order); at 1e-12 1.6e-8 or less
        r, _ = pressure.solve(ppe._replace(rhs=ppe.rhs * scale), s.p, method="bicgstab", tol=1e-12, maxiter=3000,
                              multigrid=(g, s.xi, s.zeta) if multi else None)
        return jnp.sum(jnp.sin(r.x / 1e4) * w), r.x

    w = jnp.where(ppe.unknown, jnp.arange(s.p.size), 0.0) / s.p.size  # the unknowns (Dirichlet values do not scale)

    g_mg, p = jax.grad(loss, has_aux=True)(1.0, True)
    g_jac = jax.grad(loss, has_aux=True)(1.0, False)[0]
    exact = jnp.sum(jnp.cos(p / 1e4) * p / 1e4 * w)
    assert float(g_mg) != 0.0
    np.testing.assert_allclose(float(g_mg), float(g_jac), rtol=1e-7)
    np.testing.assert_allclose(float(g_mg), float(exact), rtol=1e-7)


def test_unknown_preconditioner_is_refused_and_auto_picks_by_size():
    """"auto": Jacobi for a few hundred particles and for a flume box that is mostly air,
    multigrid for the paper's tank at d0 = 1 cm (benchmarks/precond_cost.py)."""
    with pytest.raises(ValueError, match="ppe_precond must be one of"):
        scenes.hydrostatic(rsin=0.0, d0=2.5, ppe_precond="ilu")
    pick = lambda sc: mg.worthwhile(solver.multigrid_cells(sc.config), sc.state.xi.size)
    assert pick(scenes.hydrostatic(rsin=6.0, d0=1.0)) and not pick(scenes.hydrostatic(rsin=6.0, d0=2.5))
    assert not pick(scenes.cadam_bump(d0=0.1))


def test_auto_rescues_a_failed_jacobi_solve_with_the_v_cycle():
    """Where "auto" takes Jacobi (the CADAM flume at d0 = 0.1 m: 2,605 particles, mostly air),
    a failed solve is redone by BiCGSTAB with the V-cycle: capped at 12 iterations, Jacobi's
    BiCGSTAB from rest cannot converge (it needs ~40), and a second Jacobi BiCGSTAB from where it
    stopped cannot either (the run with Jacobi forced stops); the V-cycle's converges."""
    def two_steps(sc):
        search = solver.search_for(sc.config)
        nbrs = search.allocate(sc.state.xi, sc.state.zeta)
        (s, _), info = solver.simulate_jit(sc.config, sc.params, sc.state, nbrs, 2)
        return s, jax.tree.map(np.asarray, info)

    capped = dict(d0=0.1, ppe_maxiter=12, ppe_fallback="bicgstab")
    s, info = two_steps(scenes.cadam_bump(**capped))
    assert int(s.status) == 0 and info["ppe_fallback"][0]
    assert np.all(info["ppe_residual"] <= 1e-6)
    s, info = two_steps(scenes.cadam_bump(ppe_precond="jacobi", **capped))
    assert int(s.status) != 0 and info["ppe_fallback"][0]


def test_refined_solve_keeps_the_float64_answer_and_gradient(system):
    """``Config.ppe_precision="refined"``: float32 BiCGSTAB with a float32 V-cycle inside float64
    refinement gives the float64 solution to the tolerance in about as many iterations, from a
    cold and a warm start, and the exact gradient of a loss of the solved pressure (as in the
    test above)."""
    precision = "refined"
    ppe, g, s = system["ppe"], system["grid"], system["state"]
    mgr = (g, s.xi, s.zeta)
    for guess in (jnp.zeros_like(system["p"]), s.p):
        ref, _ = pressure.solve(ppe, guess, method="bicgstab", tol=1e-10, maxiter=3000, multigrid=mgr)
        low, fell = pressure.solve(ppe, guess, method="bicgstab", tol=1e-10, maxiter=3000, multigrid=mgr,
                                   precision=precision)
        assert float(low.residual) <= 1e-10 and not bool(fell)
        scale = float(jnp.max(jnp.abs(ref.x)))
        np.testing.assert_allclose(np.asarray(low.x), np.asarray(ref.x), atol=1e-7 * scale)
        assert int(low.iterations) <= 1.5 * int(ref.iterations) + 3, (int(low.iterations), int(ref.iterations))
    w = jnp.where(ppe.unknown, jnp.arange(s.p.size), 0.0) / s.p.size

    def loss(scale):
        # tol 1e-12: at 1e-11 Jacobi's gradient lay 0.7-1.1e-7 from the exact one (the transposed
        # solve's error, up to the condition number x tol; which side of 1e-7 depended on XLA's
        # summation order); at 1e-12 1.6e-8 or less
        r, _ = pressure.solve(ppe._replace(rhs=ppe.rhs * scale), s.p, method="bicgstab", tol=1e-12, maxiter=3000,
                              multigrid=mgr, precision="refined")
        return jnp.sum(jnp.sin(r.x / 1e4) * w), r.x

    grad, p = jax.grad(loss, has_aux=True)(1.0)
    np.testing.assert_allclose(float(grad), float(jnp.sum(jnp.cos(p / 1e4) * p / 1e4 * w)), rtol=1e-7)
    with pytest.raises(ValueError, match="ppe_precision must be one of"):
        scenes.hydrostatic(rsin=0.0, d0=2.5, ppe_precision="float16")
    with pytest.raises(ValueError, match="'refined' needs ppe_solver"):
        scenes.hydrostatic(rsin=0.0, d0=2.5, ppe_precision="refined", ppe_solver="scipy_gmres")


def test_w_and_v_cycles_are_linear_and_the_w_cycle_needs_fewer_iterations(system):
    """Both cycles are linear with a linear_transpose; solved with each (cold start, 1e-10) the
    pressures agree to the tolerance and the W-cycle takes fewer BiCGSTAB iterations; an unknown
    cycle is refused by the preconditioner and by Config."""
    ppe, g, h, s = system["ppe"], system["grid"], system["hier"], system["state"]
    x = jnp.where(ppe.unknown, jax.random.normal(jax.random.PRNGKey(5), s.p.shape), 0.0)
    its = {}
    for cycle in ("V", "W"):
        m = mg.preconditioner(g, h, pressure.matvec(ppe), cycle)
        np.testing.assert_allclose(np.asarray(m(3.0 * x)), 3.0 * np.asarray(m(x)), rtol=1e-9,
                                   atol=1e-12 * float(jnp.max(jnp.abs(m(x)))))
        np.testing.assert_allclose(float(jnp.vdot(m(x), x + 1.0)), float(jnp.vdot(x, jax.linear_transpose(m, x)(x + 1.0)[0])),
                                   rtol=1e-10)
        r, _ = pressure.solve(ppe, jnp.zeros_like(s.p), method="bicgstab", tol=1e-10, maxiter=3000,
                              multigrid=(g, s.xi, s.zeta), cycle=cycle)
        assert float(r.residual) <= 1e-10
        its[cycle] = (int(r.iterations), np.asarray(r.x))
    np.testing.assert_allclose(its["W"][1], its["V"][1], atol=1e-7 * np.abs(its["V"][1]).max())
    assert its["W"][0] < its["V"][0], (its["W"][0], its["V"][0])
    with pytest.raises(ValueError, match="multigrid cycle must be one of"):
        mg.preconditioner(g, h, pressure.matvec(ppe), "F")
    with pytest.raises(ValueError, match="Config.multigrid_cycle must be 'W' or 'V', got 'w'"):
        dataclasses.replace(system["config"], multigrid_cycle="w")


def test_coarsest_level_is_the_first_that_keeps_few_cells(monkeypatch):
    """PySPH's dam break at d0 = 5 cm, levels sized to its water: the grid has four cell levels, but
    level 2 keeps COARSEST cells, so the hierarchy stops there with that level's exact inverse
    (``depth``); solved with it and with every level (DENSE_MAX = 0: the former hierarchy), cold
    start to 1e-10, the pressures agree to the tolerance, in no more iterations than the full depth
    needs."""
    from pathlib import Path

    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))  # undone after the test
    import pysph_compare
    from jaxsph.driver import _allocate

    sc = pysph_compare.scene(0.05, 5e-3, "multigrid")
    nbrs = _allocate(solver.search_for(sc.config), sc.state)
    c = solver.size_multigrid(sc.config, sc.state, nbrs)
    (s, nbrs), info = jax.jit(lambda cr, p: solver.make_step(c)(cr, p, capture=True))((sc.state, nbrs), sc.params)
    ppe = info["ppe"]
    g = solver.multigrid_cells(c)
    assert len(g.shapes) == 4 and g.capacity[1] == mg.COARSEST < g.capacity[0] and mg.depth(g, g.capacity) == 2
    diag = jnp.where(ppe.unknown, ppe.matrix.diagonal()[:, 0] + ppe.shift, 1.0)
    h = mg.setup(g, ppe.matrix, ppe.unknown, diag, s.xi, s.zeta)
    assert len(h.coef) == 2 and h.inverse.shape == (mg.COARSEST, mg.COARSEST)
    m = mg.COARSEST  # the inverse is that of level 2's operator (its empty rows set to identity)
    dense = np.zeros((m, m + 1))
    np.add.at(dense, (np.arange(m)[:, None], np.asarray(h.nbr[1])), np.asarray(h.coef[1]))
    dense = dense[:, :m] + np.diag(np.all(dense[:, :m] == 0, axis=1).astype(float))
    np.testing.assert_allclose(np.asarray(h.inverse) @ dense, np.eye(m), atol=1e-9)
    out = {}
    for dense_max in (mg.COARSEST, 0):
        monkeypatch.setattr(mg, "DENSE_MAX", dense_max)
        assert len(mg.setup(g, ppe.matrix, ppe.unknown, diag, s.xi, s.zeta).coef) == (2 if dense_max else 4)
        r, _ = pressure.solve(ppe, jnp.zeros_like(s.p), method="bicgstab", tol=1e-10, maxiter=3000,
                              multigrid=(g, s.xi, s.zeta))
        assert float(r.residual) <= 1e-10
        out[dense_max] = (int(r.iterations), np.asarray(r.x))
    np.testing.assert_allclose(out[mg.COARSEST][1], out[0][1], atol=1e-7 * np.abs(out[0][1]).max())
    assert out[mg.COARSEST][0] <= out[0][0], (out[mg.COARSEST][0], out[0][0])


def test_reprojections_share_the_steps_multigrid_set_up(system, monkeypatch):
    """A step with re-projections (Config.reproject) sets the multigrid up once for its PPE and its
    re-projections, whose matrices are the same (``solver.ppe_setup``): the step equals, to
    rounding, the step whose every solve sets up its own hierarchy (a hierarchy of another matrix
    would still converge, but to other iterates: the re-projections' tolerance is 1e-3)."""
    c = dataclasses.replace(system["config"], reproject=2, reproject_tol=1e-3)
    carry = (system["state"], system["nbrs"])
    params = scenes.hydrostatic(rsin=6.0, d0=1.25).params
    shared = jax.jit(solver.make_step(c))(carry, params)
    monkeypatch.setattr(solver, "ppe_setup", lambda config: (lambda ppe, xi, zeta: None))
    own = jax.jit(solver.make_step(c))(carry, params)
    (s1, _), i1 = shared
    (s2, _), i2 = own
    assert int(i1["reproject_iterations"]) == int(i2["reproject_iterations"]) > 0
    assert int(i1["ppe_iterations"]) == int(i2["ppe_iterations"])
    for k in ("u", "v", "p", "xi", "zeta"):
        a, b = np.asarray(getattr(s1, k)), np.asarray(getattr(s2, k))
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * max(np.max(np.abs(b)), 1.0))
