"""Dam-break scenes at coarse resolution: volume, walls, front celerity, gauge output."""
import math

import numpy as np
import pytest

import jaxsph
from jaxsph import io, scenes
from jaxsph.scenes.dambreak import (CADAM_GAUGES, arrival_time, compare_gauge, front_celerity, ritter_arrival,
                                    ritter_depth, ritter_volume_arrival)


T_SILL = 1.0


@pytest.fixture(scope="module")
def sill_run(tmp_path_factory):
    """The paper's flume at d0 = 2 cm (6 reservoir layers) for 1 s (the front passes G1)."""
    sc = scenes.dambreak_sill(d0=2.0, output_interval=0.1)
    out = tmp_path_factory.mktemp("db") / "sill.h5"
    jaxsph.run(sc, t_end=T_SILL, out=out, chunk=100, progress=False)
    return sc, out


def test_sill_scene_volume_walls_and_gauges(sill_run, report):
    sc, out = sill_run
    d = io.read_diagnostics(out)
    drift = float(np.max(np.abs(d["fluid_volume"] / d["fluid_volume"][0] - 1)))
    snap = io.read_snapshot(out)
    f = snap["kind"] == 0
    xi_min, xi_max, zeta_min = sc.config.walls
    inside = (snap["xi"][f] >= xi_min) & (snap["xi"][f] <= xi_max) & (snap["zeta"][f] >= zeta_min)
    g = io.read_gauges(out)
    assert set(g) == {"G1", "G2", "G3"} and g["G1"]["x"] == 393.5
    assert g["G1"]["t"].size == d["t"].size
    bed_g2 = np.asarray(sc.params.bathymetry.h(np.full(1, 492.5)))[0]
    assert np.allclose(g["G2"]["level"] - g["G2"]["depth"], bed_g2)
    report(f"dambreak_sill d0 = 2 cm, {T_SILL} s: volume drift {drift:.2e}; G3 pool depth "
           f"{g['G3']['depth'][0]:.2f} cm (lattice: 2.0)")
    assert drift < 5e-3
    assert inside.all()


@pytest.mark.xfail(strict=True, reason="known defect (issue 5 note): at d0 = 2 cm (6 reservoir layers) the first "
                   "water reaches G1 at 0.97 s against 0.71 s for 2 sqrt(g H0) (+36 %): the coherent front runs at "
                   "about 0.40 of 2 sqrt(g H0), the leading water at 0.73. At d0 = 1 cm the arrival is not "
                   "reproducible: 0.78 / 0.81 s in two runs (a few tip particles ahead at 1.16 x 2 sqrt(g H0)), "
                   "not by 0.9 s in a third (leading water at 0.65 x): benchmarks/README.md. Against Ritter's "
                   "front resolved to one particle's volume (the next test) the arrival is +6 %")
def test_sill_front_reaches_g1_with_the_dambreak_celerity(sill_run, report):
    """Arrival of the front at G1 (the G1 depth rising 0.02 H0) against the dry-bed dam-break
    celerity 2 sqrt(g H0) over the 154.5 cm from the gate, within 20 %."""
    sc, out = sill_run
    h0 = 2.0 * round(11.1 / 2.0)  # the lattice reservoir: n d0 deep
    g1 = io.read_gauges(out)["G1"]
    arrival = arrival_time(g1["t"], g1["depth"], 0.02 * h0)
    expected = (393.5 - 239.0) / front_celerity(980.0, h0)
    seen = f"at {arrival:.3f} s ({arrival / expected - 1:+.0%})" if math.isfinite(arrival) else f"not by {T_SILL} s"
    report(f"dambreak_sill d0 = 2 cm: front at G1 {seen}; 2 sqrt(g H0) gives {expected:.3f} s")
    assert abs(arrival / expected - 1) < 0.2


def test_sill_front_reaches_g1_with_ritters_front_resolved_to_one_particle(sill_run, report):
    """The same arrival against Ritter's solution resolved to the model's smallest volume: the
    time the first d0^2 of its water has passed G1 (0.918 s at d0 = 2 cm; the tip's 0.712 s is
    the limit d0 -> 0), within 20 %. Ritter's front thinner than one particle holds 22
    particles' volume spread over 130 cm at 1 s, which a particle model cannot carry."""
    sc, out = sill_run
    h0, d0 = 2.0 * round(11.1 / 2.0), 2.0
    g1 = io.read_gauges(out)["G1"]
    arrival = arrival_time(g1["t"], g1["depth"], 0.02 * h0)
    expected = ritter_volume_arrival(393.5 - 239.0, d0 * d0, 980.0, h0)
    report(f"dambreak_sill d0 = 2 cm: front at G1 at {arrival:.3f} s; Ritter's first d0^2 of water {expected:.3f} s "
           f"({arrival / expected - 1:+.1%})")
    assert abs(arrival / expected - 1) < 0.2


def test_cadam_scene_coarse_run(tmp_path, report):
    """The CADAM flume at d0 = 0.15 m (5 reservoir layers) for 1 s: volume, the pool, and the
    depth 0.5 and 1 m below the gate against Ritter's exact dry-bed solution over 0-1 s (nothing
    reflected reaches them by then). Measured 0.060 / 0.074 H0 RMS (2026-12-17); a record that
    stayed dry would be 0.27 / 0.19 H0 off."""
    gauges = dict(CADAM_GAUGES, R1=16.0, R2=16.5)
    sc = scenes.cadam_bump(d0=0.15, output_interval=0.25, gauges=tuple(gauges.items()))
    assert sc.state.xi.size < 2000
    out = tmp_path / "cadam.h5"
    jaxsph.run(sc, t_end=1.0, out=out, chunk=100, progress=False)
    d = io.read_diagnostics(out)
    drift = float(np.max(np.abs(d["fluid_volume"] / d["fluid_volume"][0] - 1)))
    g = io.read_gauges(out)
    assert list(g) == ["G4", "G10", "G13", "G20", "R1", "R2"]
    pool = g["G20"]["depth"][0]
    rms = {}
    for n in ("R1", "R2"):
        t, depth = g[n]["t"], g[n]["depth"]
        exact = ritter_depth(gauges[n] - 15.5, t[t > 0], 9.81, 0.75)
        rms[n] = float(np.sqrt(np.mean((depth[t > 0] - exact) ** 2)) / 0.75)
    report(f"cadam_bump d0 = 0.15 m, 1 s: volume drift {drift:.2e}; G20 (pool) depth {pool:.3f} m; depth "
           f"against Ritter 0.5 / 1 m below the gate RMS {rms['R1']:.3f} / {rms['R2']:.3f} H0")
    assert drift < 5e-3
    assert abs(pool - 0.15) < 0.02 and g["G4"]["depth"][0] == 0.0
    assert rms["R1"] < 0.1 and rms["R2"] < 0.1


def test_fast_dambreak_preset_reaches_the_step_and_the_solve():
    """jaxsph.FAST_DAMBREAK (its costs are measured in benchmarks/README.md, not here): the Courant
    number and the PPE tolerance reach the scene's Config, the acceptance threshold follows the
    looser tolerance (a 1e-4 solve is not refused against ppe_accept 1e-6), and nothing else moves."""
    from jaxsph import solver

    base = scenes.cadam_bump(d0=0.3, adaptive_dt=True, dt=0.044)
    fast = scenes.cadam_bump(d0=0.3, adaptive_dt=True, dt=0.044, **jaxsph.FAST_DAMBREAK)
    assert (fast.config.courant, fast.config.ppe_tol) == (0.3, 1e-4) != (base.config.courant, base.config.ppe_tol)
    assert solver.accept_threshold(fast.config, fast.config.ppe_tol) == 1e-4
    assert solver.accept_threshold(base.config, base.config.ppe_tol) == base.config.ppe_accept
    moved = {f for f in base.config.__dataclass_fields__ if getattr(base.config, f) != getattr(fast.config, f)}
    assert moved == set(jaxsph.FAST_DAMBREAK) and fast.params == base.params


def test_cadam_data_and_gauge_metrics():
    data = scenes.cadam_data()
    assert list(data) == ["G4", "G10", "G13", "G20"]
    for v in data.values():
        assert np.all(np.diff(v["t"]) >= 0) and v["t"].size > 50 and np.all(v["depth"] >= -0.01)
    t = np.linspace(0, 10, 101)
    dep = np.where(t > 2.0, 0.3, 0.0)
    m = compare_gauge(t, dep, t, dep, 0.75)
    assert m["nrmse"] == 0 and math.isclose(m["arrival_sim"], 2.1) and m["arrival_error"] == 0
    late = compare_gauge(t, np.where(t > 2.5, 0.3, 0.0), t, dep, 0.75)
    assert math.isclose(late["arrival_error"], 0.5 / 2.1) and late["nrmse"] > 0
    # a measured record that begins at the front (0.02 m, then 0.05 m) rises above the run's dry start
    starts = np.array([2.0, 2.1, 3.0, 10.0]), np.array([0.02, 0.05, 0.3, 0.3])
    assert compare_gauge(t, dep, *starts, 0.75, threshold=0.03)["arrival_data"] == 2.1
    assert compare_gauge(t, dep, *starts, 0.75, threshold=0.01)["arrival_data"] == 2.0


def test_ritter_arrival_inverts_ritters_profile():
    g, h0, x = 980.0, 11.1, 154.5
    assert math.isclose(ritter_arrival(x, 0.0, g, h0), x / front_celerity(g, h0))
    for depth in (0.222, 1.0, 4.0):
        t = ritter_arrival(x, depth, g, h0)
        c0 = math.sqrt(g * h0)
        assert math.isclose((2 * c0 - x / t) ** 2 / (9 * g), depth, rel_tol=1e-12)  # Ritter's h(x, t)
        assert math.isclose(float(ritter_depth(x, t, g, h0)), depth, rel_tol=1e-12)
    # the three pieces: undisturbed reservoir, the gate depth 4 h0 / 9 at x = 0, dry beyond the tip
    assert np.allclose(ritter_depth(np.array([-2 * c0, 0.0, 2.5 * c0]), 1.0, g, h0), [h0, 4 * h0 / 9, 0.0])
    with pytest.raises(ValueError, match="depth must be in"):
        ritter_arrival(x, 5.0, g, h0)


def test_ritter_volume_arrival_is_the_volume_beyond_the_gauge():
    g, h0, x = 980.0, 12.0, 154.5
    assert math.isclose(ritter_volume_arrival(x, 0.0, g, h0), x / front_celerity(g, h0))
    for volume in (1.0, 4.0, 50.0):
        t = ritter_volume_arrival(x, volume, g, h0)
        xs = np.linspace(x, 2 * math.sqrt(g * h0) * t, 20001)  # from the gauge to the tip
        h = ritter_depth(xs, t, g, h0)
        beyond = float(np.sum(0.5 * (h[1:] + h[:-1]) * np.diff(xs)))  # trapezoid rule
        assert math.isclose(beyond, volume, rel_tol=1e-6)
    with pytest.raises(ValueError, match="distance > 0"):
        ritter_volume_arrival(0.0, 1.0, g, h0)


def test_a_level_pool_has_the_same_depth_in_every_column():
    """The paper's 2.5 cm pool at d0 = 1 cm is a half-way depth: every column gets 3 particles
    (it got 2 or 3 where the bed evaluated to +-1e-17, and the pool started out of balance)."""
    sc = scenes.dambreak_sill(d0=1.0)
    xi, zeta, kind = (np.asarray(a) for a in (sc.state.xi, sc.state.zeta, sc.state.kind))
    pool = (kind == 0) & (xi > 495.0)
    counts = np.bincount(np.floor(xi[pool]).astype(int) - 495)
    assert counts.min() == counts.max() == 3


def test_bad_dambreak_input_names_the_field():
    with pytest.raises(ValueError, match="sill"):
        scenes.dambreak_sill(sill=(500.0, 445.0, 490.0))
    with pytest.raises(ValueError, match="pool_level"):
        scenes.cadam_bump(pool_level=0.9)
    with pytest.raises(ValueError, match="rounding"):
        scenes.cadam_bump(rounding=5.0)
    with pytest.raises(ValueError, match="d0"):
        scenes.cadam_bump(d0=-1.0)
    with pytest.raises(ValueError, match="a = 0.05715 must be a multiple of d0"):
        scenes.column_collapse(d0=0.01)
    with pytest.raises(ValueError, match="too coarse"):
        scenes.column_collapse(d0=scenes.collapse.MM_WIDTH / 2)
    with pytest.raises(ValueError, match="length"):
        scenes.column_collapse(length=0.05)
    with pytest.raises(ValueError, match="headroom must be > 0, got -1.0"):
        scenes.cadam_bump(d0=0.3, headroom=-1.0)
    default, low = scenes.cadam_bump(d0=0.3), scenes.cadam_bump(d0=0.3, headroom=1.5)  # the box above the walls
    assert default.config.box_upper[1] - low.config.box_upper[1] == pytest.approx(4 * 0.75 - 1.5)
    assert default.parameters["headroom"] == 4 * 0.75


def test_column_collapse_front_against_martin_moyce(tmp_path, report):
    """A column a wide and 2a high (a / d0 = 10) collapses on the dry bed: its surge front over
    T = t sqrt(2g/a) = 2-6.3 runs within 20 % of Martin & Moyce's (a = 2.25 in), and within 20 % of
    their Z on average; no particle crosses a wall. A sanity bound, not the validation
    (benchmarks/surge_front.py): at 10 particles across the tip is chaotic, and equally valid runs
    that differ only in the chunk length (where the neighbor list is rebuilt) gave speed errors from
    -13.4 % to +1.8 % and mean Z errors of 4.6-10.8 % (six chunk lengths, 2026-12-17; the 10 % bound
    this test had failed at the chunk of 200 on a 2-core AMD EPYC, -10.4 %, with the code before
    that day's changes too). A braked front (0.5 of the measured speed) or a stalled one fails it.
    The density-summation volume of the bulk dips 0.4-0.7 % as the surge thins (0.59 % here,
    0.71 % at a / d0 = 20: benchmarks/README.md "Surge front"), so this scene is held to 1 %, not
    the flumes' 0.5 %."""
    a = scenes.collapse.MM_WIDTH
    sc = scenes.column_collapse(d0=a / 10)
    out = tmp_path / "collapse.h5"
    jaxsph.run(sc, t_end=6.35 * scenes.collapse.time_scale(a), out=out, chunk=200, progress=False)
    T, Z = scenes.collapse.front_history(out, sc.config.d0, a)
    mm = scenes.surge_front_data()["Martin & Moyce 1952, a = 2.25 in"]
    m = scenes.collapse.compare_front(T, Z, mm["T"], mm["Z"])
    d = io.read_diagnostics(out)
    drift = float(np.max(np.abs(d["fluid_volume"] / d["fluid_volume"][0] - 1)))
    snap = io.read_snapshot(out)
    f = snap["kind"] == 0
    xi_min, xi_max, zeta_min = sc.config.walls
    report(f"column collapse a/d0 = 10: front speed {m['speed']:.3f} against Martin & Moyce {m['speed_data']:.3f} "
           f"({m['speed_error']:+.1%}) over T = {m['span'][0]:.2f}-{m['span'][1]:.2f}; mean |Z/Z_data - 1| "
           f"{m['z_error']:.1%}; volume drift {drift:.1e}")
    assert abs(m["speed_error"]) < 0.2 and m["z_error"] < 0.2
    assert drift < 1e-2
    assert ((snap["xi"][f] >= xi_min) & (snap["xi"][f] <= xi_max) & (snap["zeta"][f] >= zeta_min)).all()
