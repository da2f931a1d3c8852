"""The ISPH solver on the hydrostatic tank (short, coarse runs), float64."""
import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxsph
from jaxsph import coordinates as co
from jaxsph import operators as op
from jaxsph import pressure, scenes, solver
from jaxsph.scenes.hydrostatic import pressure_errors

COARSE = dict(d0=2.5, rsin=6.0)
STEPS = 120  # 0.06 s at dt = 5e-4 s


def run_steps(scene, n=STEPS, chunk=40):
    search = solver.search_for(scene.config)
    nbrs = search.allocate(scene.state.xi, scene.state.zeta, scene.params.bathymetry)
    s = scene.state
    for _ in range(n // chunk):
        (s, nbrs), info = solver.simulate_jit(scene.config, scene.params, s, nbrs, chunk)
    return s, jax.tree.map(np.asarray, info)


def errors(scene, s):
    f = np.asarray(s.kind) == 0
    x, y = (np.asarray(a) for a in co.to_physical(s.xi, s.zeta, scene.params.bathymetry))
    return pressure_errors(x[f], y[f], np.asarray(s.p)[f], bed=scene.params.bathymetry)


@pytest.fixture(scope="module")
def reference_run():
    scene = scenes.hydrostatic(**COARSE)
    s, info = run_steps(scene)
    return scene, s, info


def test_hydrostatic_balance_short_run(reference_run, report):
    scene, s, info = reference_run
    assert int(s.status) == 0
    e = errors(scene, s)
    # tolerance: the correct solver gives 1.1 % here (d0 = 2.5 cm barely resolves the bed);
    # the seed's Jacobian sign gives ~25 % and the seed's PPE sign blows up (tests below)
    assert e["l2"] < 0.03, e
    assert e["l2_bottom_third"] < 0.03, e
    assert np.all(info["ppe_residual"] <= scene.config.ppe_accept)
    assert np.all(info["ppe_iterations"] > 0)
    report(f"hydrostatic d0=2.5 cm R=6 cm 2nd-1st after {STEPS} steps: {e}; PPE iterations "
           f"{int(info['ppe_iterations'].min())}-{int(info['ppe_iterations'].max())}")


def test_seed_jacobian_sign_fails_the_balance(monkeypatch):
    """The tolerance above catches the paper's J = [[1, +h'], [0, 1]]."""
    orig_g, orig_d, orig_l = co.physical_gradient, co.physical_divergence, co.laplacian_stencil
    monkeypatch.setattr(co, "physical_gradient", lambda g, hp: orig_g(g, -hp))
    monkeypatch.setattr(co, "physical_divergence", lambda gu, gv, hp: orig_d(gu, gv, -hp))
    monkeypatch.setattr(co, "laplacian_stencil", lambda s, g, hp, hpp: orig_l(s, g, -hp, hpp))
    jax.clear_caches()
    try:
        scene = scenes.hydrostatic(**COARSE)
        s, _ = run_steps(scene)
        assert errors(scene, s)["l2"] > 0.1
    finally:
        jax.clear_caches()


def test_seed_ppe_sign_fails(monkeypatch):
    orig = pressure.rhs_fluid
    monkeypatch.setattr(pressure, "rhs_fluid", lambda div, *a: orig(-div, *a))
    jax.clear_caches()
    try:
        scene = scenes.hydrostatic(**COARSE)
        s, _ = run_steps(scene)
        assert int(s.status) != 0 or errors(scene, s)["l2"] > 0.1
    finally:
        jax.clear_caches()


def test_free_surface_detection_lattice_and_splash():
    scene = scenes.hydrostatic(d0=2.5, rsin=0.0)
    s, _ = run_steps(scene, n=1, chunk=1)
    fluid = np.asarray(s.kind) == 0
    free = np.asarray(s.free_surface)
    zeta = np.asarray(scene.state.zeta)
    top = fluid & (zeta > 50 - 2.5)
    np.testing.assert_array_equal(free, top)  # exactly the top row, none beside the walls
    # a splash: one particle far above the surface is flagged, its neighbors-free pressure is 0
    st0 = scene.state
    k = int(np.nonzero(top)[0][5])
    splash = st0._replace(zeta=st0.zeta.at[k].set(60.0))
    s2, _ = run_steps(scene._replace(state=splash), n=1, chunk=1)
    assert bool(s2.free_surface[k]) and abs(float(s2.p[k])) < 1e-12
    assert np.isfinite(np.asarray(s2.u)).all()


def test_both_schemes_run(report):
    for scheme in ("0th-0th",):
        scene = scenes.hydrostatic(scheme=scheme, **COARSE)
        s, info = run_steps(scene)
        assert int(s.status) == 0
        report(f"hydrostatic d0=2.5 cm R=6 cm {scheme} after {STEPS} steps: {errors(scene, s)}")


@pytest.mark.parametrize("kw,match", [
    (dict(d0=0.0), "d0 must be > 0"),
    (dict(d0=-1.0), "d0 must be > 0"),
    (dict(rsin=55.0), "rsin = 55.0 cm: the bottom would reach the free surface"),
    (dict(scheme="4th-4th"), "scheme must be one of"),
    (dict(nu=-1.0), "Params.nu must be >= 0"),
    (dict(d0=0.3), "width = 50.0 must be a multiple of d0"),
    (dict(ppe_solver="lu"), "ppe_solver must be one of"),
    (dict(ds_mode="spring"), "ds_mode must be one of"),
    (dict(transform=False), "a curved bed needs the transformation"),
    (dict(h_over_d0=1.6), "reaches past the 3 wall layers"),
    (dict(kernel_frame="metric"), "kernel_frame must be one of"),
    (dict(kernel_frame="physical", scheme="0th-0th"), "kernel_frame 'physical' needs scheme '2nd-1st'"),
    (dict(kernel_frame="physical", kernel_slope=0.5), r"kernel_slope = 0.5 is below the bed's largest \|h'\|"),
    (dict(kernel_slope=-1.0), "kernel_slope must be a slope"),
    (dict(kernel_frame="physical", kernel_relief=(3.0, -3.0)), r"kernel_relief must be \(h_min, h_max\)"),
    (dict(kernel_relief=(0.0, float("nan"))), "kernel_relief must be"),
    (dict(force_number=0.0), "force_number must be > 0"),
    (dict(viscous_laplacian="eq6"), r"viscous_laplacian must be one of \('scheme', 'signed', 'dissipative'\), got 'eq6'"),
])
def test_bad_scene_parameters(kw, match):
    with pytest.raises(ValueError, match=match):
        scenes.hydrostatic(**kw)


def test_ppe_fallback_rescues_a_stalled_solve():
    """BiCGSTAB capped at 3 iterations cannot converge; the GMRES retry does, and says so."""
    scene = scenes.hydrostatic(ppe_maxiter=3, **COARSE)
    s, info = run_steps(scene, n=4, chunk=4)
    assert int(s.status) == 0
    assert info["ppe_fallback"].all() and np.all(info["ppe_residual"] <= scene.config.ppe_accept)


def test_float32_run_stays_float32():
    scene = scenes.hydrostatic(dtype="float32", **COARSE)
    s, info = run_steps(scene, n=4, chunk=4)
    assert s.u.dtype == np.float32 and s.xi.dtype == np.float32 and s.t.dtype == np.float64
    assert int(s.status) == 0
    # a Config.dtype the state does not have is refused, naming both (it used to run silently in
    # the state's precision)
    wrong = scenes.hydrostatic(**COARSE)
    wrong = wrong._replace(config=dataclasses.replace(wrong.config, dtype="float32"))
    with pytest.raises(ValueError, match=r"Config.dtype is 'float32' but the state's arrays are float64"):
        jaxsph.run(wrong, float(wrong.params.dt), None, progress=False)


def test_contact_mode_equals_the_default_while_no_pair_is_close(reference_run):
    """ds_mode="contact" changes only pairs closer than d_DS; in the still tank none comes that
    close in 120 steps, so the run must equal the default one (what the mode does to close pairs:
    tests/test_stabilization.py). The two are different programs, whose sums XLA may order
    differently, and each PPE is solved to 1e-8: equal to 1e-8 of each field's magnitude (a
    contact correction moves a particle by dt times a velocity, 1e-3 of d0 and more)."""
    scene, ref, _ = reference_run
    s, _ = run_steps(scenes.hydrostatic(ds_mode="contact", **COARSE))
    assert int(s.status) == 0
    for a, b in ((s.xi, ref.xi), (s.zeta, ref.zeta), (s.u, ref.u), (s.p, ref.p)):
        scale = float(np.max(np.abs(np.asarray(b))))
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=0, atol=1e-8 * scale)


def test_shifting_dt_gives_each_step_the_dose_of_a_step_of_that_length(reference_run):
    """Config.shifting_dt scales the shifting's D by dt / shifting_dt: with shifting_dt = 2 dt,
    40 steps of the tank equal those with half the coefficient shifted every step, to within
    2 % of how far either is from the default run (the two are different programs, and the still
    tank amplifies their rounding: 0.03-0.6 % of that distance measured, 2.5 % after 120 steps)."""
    scene, _, _ = reference_run  # its compiled 40-step chunk is reused
    dt = float(scene.params.dt)
    ref, _ = run_steps(scene, n=40)
    a, _ = run_steps(scenes.hydrostatic(shifting_dt=2 * dt, **COARSE), n=40)
    b, _ = run_steps(scenes.hydrostatic(shifting_coeff=0.5 * scene.config.shifting_coeff, **COARSE), n=40)
    assert int(a.status) == 0 and int(b.status) == 0
    for field in ("xi", "zeta", "u", "v", "p"):
        x, y, r = (np.asarray(getattr(s, field)) for s in (a, b, ref))
        assert np.max(np.abs(x - y)) < 0.02 * np.max(np.abs(x - r)), field
    with pytest.raises(ValueError, match="shifting_dt must be >= 0"):
        dataclasses.replace(scene.config, shifting_dt=-1.0)


def test_frozen_ds_gradient_drops_only_the_stabilizer_term():
    """Config.ds_gradient=False: the dynamic stabilizer is a given forcing in derivatives. On a
    tank whose fluid columns are squeezed to 0.8 d0 (< d_DS = 0.9 d0, so the stabilizer acts), the
    tangent of the horizontal velocity after one step with respect to the bed amplitude must
    equal that of the same step with the stabilizer off, while the forward velocities differ."""
    kw = dict(COARSE, shifting=False)
    scene = scenes.hydrostatic(ds_gradient=False, **kw)
    s = scene.state
    fluid = np.asarray(s.kind) == 0
    col = np.floor(np.asarray(s.xi) / COARSE["d0"]).astype(int)  # fluid at (k + 1/2) d0
    squeeze = np.where(fluid & (col % 2 == 1), -0.2 * COARSE["d0"], 0.0)  # odd columns toward even
    s = s._replace(xi=s.xi + squeeze)
    nbrs = solver.search_for(scene.config).allocate(s.xi, s.zeta)
    bed = scene.params.bathymetry

    def u_after_one_step(config, amplitude):
        p = scene.params._replace(bathymetry=dataclasses.replace(bed, amplitude=amplitude))
        (new, _), _ = solver.make_step(config)((s, nbrs), p)
        return new.u

    frozen, t_frozen = jax.jvp(lambda a: u_after_one_step(scene.config, a), (6.0,), (1.0,))
    off_config = scenes.hydrostatic(dynamic_stabilizer=False, **kw).config
    off, t_off = jax.jvp(lambda a: u_after_one_step(off_config, a), (6.0,), (1.0,))
    assert np.max(np.abs(np.asarray(frozen - off))) > 1e-3  # the stabilizer acted in the forward step
    assert np.max(np.abs(np.asarray(t_off))) > 1e-6  # the tangent is not trivially zero
    np.testing.assert_allclose(np.asarray(t_frozen), np.asarray(t_off), rtol=0, atol=1e-12)


def steps_from_rest(scene, nbrs, n=1, **overrides):
    """The state after n jit-compiled steps from the scene's initial state, Config overrides applied."""
    step = jax.jit(solver.make_step(dataclasses.replace(scene.config, **overrides)))
    carry = (scene.state, nbrs)
    for _ in range(n):
        carry, _ = step(carry, scene.params)
    return carry[0]


def top_row(scene, d0):
    """(fluid, y, top): fluid mask, physical y and the top fluid row of a still tank 50 cm deep, (N,)."""
    fluid = np.asarray(scene.state.kind) == 0
    y = np.asarray(co.to_physical(scene.state.xi, scene.state.zeta, scene.params.bathymetry)[1])
    return fluid, y, fluid & (y > 50.0 - d0)


def test_wall_options_on_a_still_tank():
    """A flat still tank, one step from rest. wall_vstar="gravity" (the walls' v* = -g dt) leaves
    the bulk pressure near hydrostatic (measured 5.4 % L2, the offset the relaxation term makes on
    the second row; with v*_w = 0 the fluid falls into the bed in <div v*>: 41 %), and clamp_wall_pressure=False keeps negative
    extrapolated values on the side-wall ghosts above the water line (clamped: none)."""
    sc = scenes.hydrostatic(rsin=0.0, d0=1.25, width=20.0, depth=20.0)
    nbrs = solver.search_for(sc.config).allocate(sc.state.xi, sc.state.zeta)
    fluid = np.asarray(sc.state.kind) == 0
    wall = ~fluid
    deep = fluid & (np.asarray(sc.state.zeta) < 10.0)
    out = {}
    for name, kw in {"zero": {}, "gravity": dict(wall_vstar="gravity", clamp_wall_pressure=False)}.items():
        s1 = steps_from_rest(sc, nbrs, **kw)
        p1, y = np.asarray(s1.p), np.asarray(s1.zeta)
        exact = 980.0 * (20.0 - y)
        out[name] = (np.linalg.norm((p1 - exact)[deep]) / np.linalg.norm(exact[deep]), p1[wall & (y > 20.0)].min())
    assert out["gravity"][0] < 0.1 and out["zero"][0] > 0.3, out
    assert out["gravity"][1] < 0.0 == out["zero"][1]


def test_initial_relaxation_target_and_physical_surface_frame_under_a_steep_bed():
    """The paper's tank at R = 10 cm (d0 = 2.5 cm), one step from rest, walls' v* with gravity.
    The lattice reference pulls the stretched columns and the cut-support rows toward the flat
    lattice's density (pressure 25 rho0 g d0 rms off); each particle's initial density as the
    target removes that (measured 0.68); the physical surface frame stops the sheared frame from
    flagging second-row particles (11 of them) and with them the d0 / 2 Dirichlet values a spacing
    too shallow (0.09)."""
    d0 = 2.5
    sc = scenes.hydrostatic(rsin=10.0, d0=d0)
    nbrs = solver.search_for(sc.config).allocate(sc.state.xi, sc.state.zeta)
    fluid, y, top = top_row(sc, d0)
    out = {}
    for name, kw in {"lattice": {}, "initial": dict(relaxation_target="initial"),
                     "physical": dict(relaxation_target="initial", free_surface_frame="physical")}.items():
        s1 = steps_from_rest(sc, nbrs, wall_vstar="gravity", **kw)
        err = (np.asarray(s1.p) - 980.0 * (50.0 - y))[fluid] / (980.0 * d0)
        flagged = np.asarray(s1.free_surface)
        out[name] = (float(np.sqrt(np.mean(err**2))), int((flagged & ~top).sum()), int((flagged & top).sum()))
        if name != "lattice":  # the target is each particle's first-step density
            np.testing.assert_allclose(np.asarray(s1.rho_target), np.asarray(s1.rho))
    assert out["lattice"][0] > 10 and out["initial"][0] < 1.0 and out["physical"][0] < 0.2, out
    assert out["initial"][1] > 5 and out["physical"][1] == 0, out
    assert out["lattice"][2] == out["physical"][2] == top.sum(), out


def test_hydrostatic_split_and_normal_walls_keep_a_steep_bed_tank_still():
    """R = 10 cm, d0 = 2.5 cm, 50 steps from rest with the still-tank options (initial target,
    walls' v* with gravity, physical surface frame, unclamped wall ghosts, no shifting). The
    first-order gradient of the hydrostatic field, quadratic in the frame where h'' != 0, is
    wrong on the one-sided surface rows (h' times it drives the top row along x), and the wall
    ghosts above the water tilt the corner particles' normals (their Dirichlet values 0.4 low).
    Measured rms speed: 0.27 cm/s with neither fix, 0.032 with both (0.12 / 0.26 with one)."""
    sc = scenes.hydrostatic(rsin=10.0, d0=2.5)
    nbrs0 = solver.search_for(sc.config).allocate(sc.state.xi, sc.state.zeta)
    fluid = np.asarray(sc.state.kind) == 0
    still = {k: v for k, v in jaxsph.STILL_WATER.items() if k not in ("hydrostatic_split", "normal_walls", "surface_cone")}
    vrms = {}
    for name, kw in {"neither": {}, "both": dict(hydrostatic_split=True, normal_walls="below")}.items():
        s = steps_from_rest(sc, nbrs0, 50, **still, **kw)
        assert int(s.status) == 0
        vrms[name] = float(np.sqrt(np.mean((np.asarray(s.u) ** 2 + np.asarray(s.v) ** 2)[fluid])))
    assert vrms["both"] < 0.06 and vrms["neither"] > 0.15, vrms
    with pytest.raises(ValueError, match="hydrostatic_split"):
        dataclasses.replace(sc.config, scheme="0th-0th", hydrostatic_split=True)
    with pytest.raises(ValueError, match="normal_walls"):
        dataclasses.replace(sc.config, normal_walls="above")


def test_surface_cone_keeps_second_rows_unflagged_under_a_very_steep_bed():
    """R = 20 cm (|h'| up to 2.5), d0 = 2.5 cm, one step with STILL_WATER: the frame's support is a
    staircase of columns offset by 2.5 d0, and the physical ratio alone still flags 10 particles
    below the top row (the run then breaks up by 0.2 s); with the cone scan (a fluid neighbor
    ahead of the normal unflags) none, and the top row keeps its flags (measured: all 20)."""
    d0 = 2.5
    sc = scenes.hydrostatic(rsin=20.0, d0=d0, **jaxsph.STILL_WATER)
    nbrs = solver.search_for(sc.config).allocate(sc.state.xi, sc.state.zeta)
    top = top_row(sc, d0)[2]
    out = {}
    for cone in (False, True):
        s1 = steps_from_rest(sc, nbrs, surface_cone=cone)
        flagged = np.asarray(s1.free_surface)
        out[cone] = (int((flagged & ~top).sum()), int((flagged & top).sum()))
    assert out[False][0] >= 5 and out[True][0] == 0, out
    assert out[True][1] == top.sum(), (out, top.sum())


def test_physical_kernel_holds_a_bed_the_frame_kernel_cannot():
    """R = 24 cm (|h'| up to 3.0), d0 = 2.5 cm, STILL_WATER, 40 steps (0.02 s). With the frame's
    kernel a fluid particle crosses the bed within the first 0.013 s (measured; its support, round
    in (xi, zeta), is a sliver 0.3 x 2h wide physically); with kernel_frame "physical" (the scene
    sets kernel_slope 3.05 and 8 wall rows below the bed) the tank stays still (measured over 1 s:
    L2 0.07-0.09 %, the fastest particle below 1.1 cm/s; benchmarks/README.md "A kernel round in
    the physical frame")."""
    sc = {f: scenes.hydrostatic(rsin=24.0, d0=2.5, kernel_frame=f, **jaxsph.STILL_WATER)
          for f in ("computational", "physical")}
    cfg = sc["physical"].config
    assert abs(cfg.kernel_slope - 1.01 * 24 * 2 * np.pi / 50) < 1e-3 and cfg.kernel_reach > 3.3
    assert np.min(np.asarray(sc["physical"].state.zeta)) == pytest.approx(-7.5 * 2.5)  # 8 rows below
    assert np.min(np.asarray(sc["computational"].state.zeta)) == pytest.approx(-2.5 * 2.5)
    frame, _ = run_steps(sc["computational"], n=40, chunk=40)
    assert int(frame.status) & jaxsph.state.WALL_PENETRATION
    s, info = run_steps(sc["physical"], n=40, chunk=40)
    assert int(s.status) == 0
    e = errors(sc["physical"], s)
    assert e["l2"] < 0.003, e
    fluid = np.asarray(s.kind) == 0
    assert np.max(np.hypot(np.asarray(s.u), np.asarray(s.v))[fluid]) < 2.0


def test_physical_search_lists_the_physical_support_and_follows_a_physical_skin():
    """kernel_frame "physical": the search runs on (x, y) = (xi, zeta + h(xi)) (solver.KernelSearch)
    in the (xi, zeta) box widened by kernel_relief, so each row holds exactly the pairs within the
    physical 2h + skin (brute force), its slots a fraction of a frame search's out to kernel_reach
    x 2h (which the step would compact to the same pairs); its skin is a physical displacement:
    moving every particle by 0.4 skin along the bed keeps the list, by 0.6 skin rebuilds it, and so
    does a shift of 0.3 skin in xi at fixed zeta (a frame search would keep its list). A
    physical search without the bathymetry, or over a bed outside kernel_relief, is refused."""
    import dataclasses

    from jaxsph.neighbors import NeighborSearch

    sc = scenes.hydrostatic(rsin=24.0, d0=2.5, kernel_frame="physical", **jaxsph.STILL_WATER)
    cfg, b = sc.config, sc.params.bathymetry
    lo, hi = cfg.kernel_relief
    assert lo == pytest.approx(-24.0 - 5.0, abs=0.01) and hi == pytest.approx(24.0 + 5.0, abs=0.01)
    search = solver.search_for(cfg)
    assert search.physical and search.grid.cutoff == pytest.approx(2 * cfg.h)
    nb = search.allocate(sc.state.xi, sc.state.zeta, b)
    x, y = (np.asarray(a) for a in co.to_physical(sc.state.xi, sc.state.zeta, b))
    n = x.size
    dist = np.hypot(x[None] - x[:, None], y[None] - y[:, None])
    want = [set(np.nonzero((dist[i] < 2 * cfg.h + search.grid.skin) & (np.arange(n) != i))[0]) for i in range(n)]
    idx = np.asarray(nb.idx)
    assert [set(r[r < n]) for r in idx] == want
    frame = NeighborSearch(cfg.box_lower, cfg.box_upper, 2 * cfg.h * cfg.kernel_reach, skin=search.grid.skin)
    wide = frame.allocate(sc.state.xi, sc.state.zeta)
    assert idx.shape[1] < 0.3 * wide.idx.shape[1], (idx.shape, wide.idx.shape)
    hp = np.asarray(b.dh(sc.state.xi))
    step = lambda f: f * search.grid.skin / np.sqrt(1 + hp * hp)  # a physical displacement f skin along the bed
    for f, rebuilt in ((0.4, False), (0.6, True)):
        xi = sc.state.xi + step(f)
        zeta = sc.state.zeta + (np.asarray(b.h(sc.state.xi)) - np.asarray(b.h(xi))) + hp * step(f)
        assert bool(search.grid.needs_rebuild(*search.positions(xi, zeta, b), nb)) == rebuilt, f
    xi = sc.state.xi + 0.3 * search.grid.skin  # along xi at fixed zeta: 0.3 skin in the frame, up to
    assert not bool(frame.needs_rebuild(xi, sc.state.zeta, wide))  # 0.3 sqrt(1 + h'^2) = 0.95 skin physically
    assert bool(search.grid.needs_rebuild(*search.positions(xi, sc.state.zeta, b), nb))
    with pytest.raises(ValueError, match="needs the bathymetry"):
        search.allocate(sc.state.xi, sc.state.zeta)
    tight = solver.search_for(dataclasses.replace(cfg, kernel_relief=(0.0, 0.0)))
    with pytest.raises(ValueError, match="kernel_relief"):
        tight.allocate(sc.state.xi, sc.state.zeta, b)


def test_adaptive_step_takes_the_tightest_of_its_limits():
    """solver.adaptive_dt (METHOD.md §9): the bound params.dt, Courant courant d0 / |v|, viscous
    0.125 d0^2 / nu, force force_number sqrt(h / g), each binding in turn."""
    sc = scenes.hydrostatic(**COARSE)
    cfg, par = sc.config, sc.params
    force = 0.25 * np.sqrt(cfg.h / 980.0)
    dt = lambda c, p, v: float(solver.adaptive_dt(c, p, jnp.asarray(v)))
    assert dt(cfg, par._replace(dt=1e-4), 0.0) == pytest.approx(1e-4)  # the bound
    assert dt(cfg, par._replace(dt=1.0), 0.0) == pytest.approx(force)  # still water: the force limit
    assert dt(dataclasses.replace(cfg, force_number=0.1), par._replace(dt=1.0), 0.0) == pytest.approx(0.4 * force)
    assert dt(cfg, par._replace(dt=1.0), 100.0) == pytest.approx(0.2 * cfg.d0 / 100.0)  # Courant
    assert dt(cfg, par._replace(dt=1.0, nu=100.0), 0.0) == pytest.approx(0.125 * cfg.d0**2 / 100.0)  # viscous
    # over a bed of slope 2.5 the transformed Laplacian is 8.1x stiffer (its metric's largest eigenvalue)
    metric = float(solver.viscous_metric(cfg, jnp.array([0.0, -2.5, 2.5]), jnp.array([True, True, False])))
    assert metric == pytest.approx((2 + 6.25 + 2.5 * np.sqrt(10.25)) / 2) and metric == pytest.approx(8.13, abs=0.005)
    assert float(solver.adaptive_dt(cfg, par._replace(dt=1.0, nu=100.0), jnp.asarray(0.0), metric)) == pytest.approx(
        0.125 * cfg.d0**2 / 100.0 / metric)
    assert solver.viscous_metric(dataclasses.replace(cfg, viscous_laplacian="dissipative"), jnp.array([2.5]),
                                 jnp.array([True])) == 1.0


def test_reprojection_holds_a_still_tank_at_the_force_limit():
    """d0 = 2.5 cm, R = 6 cm, STILL_WATER, the adaptive step at its force limit (13.8 ms), 110
    steps (1.5 s). With the paper's single projection a free-surface particle mode grows by
    ~0.5 g dt^2 / d0 a step (the run loses a particle at 3.7 s); LONG_STEP's four re-projections
    and surface XSPH 0.1 hold it (benchmarks/README.md "The long step"). Measured fastest
    particle: 6.5 cm/s with one projection, 0.58 cm/s with LONG_STEP."""
    sc = scenes.hydrostatic(rsin=6.0, d0=2.5, dt=1.0, adaptive_dt=True, **jaxsph.STILL_WATER)
    nbrs = solver.search_for(sc.config).allocate(sc.state.xi, sc.state.zeta)
    fluid = np.asarray(sc.state.kind) == 0
    vmax = {}
    for name, kw in {"one": {}, "long": jaxsph.LONG_STEP}.items():
        s = steps_from_rest(sc, nbrs, 110, **kw)
        assert int(s.status) == 0, name
        vmax[name] = float(np.max(np.hypot(np.asarray(s.u), np.asarray(s.v))[fluid]))
    assert vmax["long"] < 1.5 and vmax["one"] > 3 * vmax["long"], vmax
    with pytest.raises(ValueError, match="reproject"):
        dataclasses.replace(sc.config, reproject=-1)
    with pytest.raises(ValueError, match="reproject_tol"):
        dataclasses.replace(sc.config, reproject_tol=0.0)


def test_dissipative_viscous_laplacians_hold_a_viscous_tank_the_scheme_laplacian_blows_up(report):
    """Config.viscous_laplacian: the transformed SPH(2) Laplacian's surface rows have eigenvalues of
    positive real part (here +6.7 / d0^2, R = 20 cm, physical kernel, d0 = 2.5 cm; nu = 250 cm^2/s,
    dt nu / d0^2 = 0.02: 0.13 a step, where its most negative eigenvalue, -62 / d0^2, is still
    stable), which the explicit predictor grows whatever dt; the dissipative Laplacian (eq. 6 on
    physical offsets) has none, nor the signed one (SPH(2) but on its rows whose diagonal is not
    negative)."""
    speeds = {}
    for vl in ("scheme", "signed", "dissipative"):
        scene = scenes.hydrostatic(d0=2.5, rsin=20.0, dt=5e-4, nu=250.0, **jaxsph.STILL_WATER, kernel_frame="physical",
                                   xsph=False, viscous_laplacian=vl)
        s, info = run_steps(scene, n=80, chunk=40)
        speeds[vl] = (int(s.status), float(np.nanmax(info["max_speed"])))
    report(f"viscous tank, 80 steps: (status, fastest cm/s) {speeds}")
    assert speeds["scheme"][0] != 0 or speeds["scheme"][1] > 20.0
    for vl in ("signed", "dissipative"):
        assert speeds[vl][0] == 0 and speeds[vl][1] < 1.0, speeds


def test_extrapolated_start_saves_ppe_iterations_on_a_still_tank_and_keeps_its_pressures():
    """Config.ppe_guess="extrapolated" (STILL_WATER's): the solve starts from p + dt p_rate (the last
    step's change carried on), which a still tank's slowly settling pressure follows closely. d0 = 2.5 cm, R = 6
    cm, STILL_WATER, 40 fixed steps (Jacobi at this size). Measured: the warm start's relative
    residual 1.3e-3 -> 6.1e-5 (median), 47.6 -> 37.8 BiCGSTAB iterations a step, pressures equal to
    3e-9 of the largest (both solved to 1e-8)."""
    runs = {}
    for g in ("previous", "extrapolated"):
        runs[g] = run_steps(scenes.hydrostatic(d0=2.5, rsin=6.0, **dict(jaxsph.STILL_WATER, ppe_guess=g)), n=40, chunk=40)
    (s0, i0), (s1, i1) = runs["previous"], runs["extrapolated"]
    assert int(s0.status) == int(s1.status) == 0
    assert np.median(i1["ppe_initial_residual"][3:]) < 0.2 * np.median(i0["ppe_initial_residual"][3:])
    assert i1["ppe_iterations"][3:].mean() < 0.9 * i0["ppe_iterations"][3:].mean()
    p0, p1 = np.asarray(s0.p), np.asarray(s1.p)
    assert np.max(np.abs(p1 - p0)) < 1e-6 * np.max(np.abs(p0))
    assert not np.any(np.asarray(s0.p_rate)) and np.any(np.asarray(s1.p_rate))
    with pytest.raises(ValueError, match="Config.ppe_guess must be one of .*got 'linear'"):
        scenes.hydrostatic(d0=2.5, ppe_guess="linear")


def test_bed_roughness_and_eddy_viscosity_brake_the_flow():
    """Config.bed_roughness wires the bed shear into the step (jaxsph.friction; its formulas:
    tests/test_stabilization.py): a sloshing tank loses more kinetic energy with the log law, and
    the first fluid layer most. The "manning" law reaches the step too: its first layer ends slower
    than without friction, and the run is not the log law's. (Its c_f here, 0.0056 on the 10 cm
    depth against the log law's 0.0145, moves the total energy by less than 80 steps' other
    responses do: +3.6 of 18,407, so only the first layer is asserted.) Config.eddy_viscosity
    (jaxsph.turbulence; its formulas: tests/test_turbulence.py) takes energy out of the whole tank."""
    kinetic = {}
    for name, extra in (("plain", {}), ("log", dict(bed_roughness=0.5)),
                        ("manning", dict(bed_roughness=0.5, bed_friction_law="manning")),
                        ("eddy", dict(eddy_viscosity=0.5))):
        sc = scenes.sloshing(d0=1.0, amplitude=1.5, **extra)
        s, info = run_steps(sc, n=80, chunk=80)
        assert int(s.status) == 0
        f = np.asarray(s.kind) == 0
        bottom = f & (np.asarray(s.zeta) < 1.0)
        e = np.asarray(s.u) ** 2 + np.asarray(s.v) ** 2
        kinetic[name] = (e[f].sum(), np.abs(np.asarray(s.u))[bottom].mean())
    plain, log, manning, eddy = (kinetic[k] for k in ("plain", "log", "manning", "eddy"))
    assert log[0] < plain[0] and log[1] < 0.99 * plain[1]
    assert manning[1] < plain[1] and manning != log
    assert eddy[0] < 0.99 * plain[0]
