"""Smoke runs of the demo and the benchmark at tiny size, so neither can rot."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_accuracy_table_runs(capsys):
    from jaxsph import cli

    assert cli.main(["accuracy", "--resolutions", "10", "20", "40"]) == 0
    out = capsys.readouterr().out
    assert "sph2" in out and "order" in out


def test_demo_runs(capsys, tmp_path):
    from jaxsph import cli

    prefix = str(tmp_path / "demo")
    assert cli.main(["demo", "--d0", "2.5", "--t-end", "0.02", "--prefix", prefix, "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "2nd-1st" in out and "0th-0th" in out and "L2" in out
    assert (tmp_path / "demo_pressure.png").exists() and (tmp_path / "demo_2nd-1st.h5").exists()


def test_operator_benchmark_smoke(tmp_path, bench):
    r = bench("operators.py", "--sizes", "900", "--repeats", "1", "--out", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    data = json.loads((tmp_path / "operators.json").read_text())
    assert {row["dtype"] for row in data["rows"]} == {"float32", "float64"}
    assert all(row["stencil_sph2"] > 0 for row in data["rows"])
    assert (tmp_path / "operators.png").exists()


def test_long_option_sets_get_short_file_names():
    """Result names list the extra parameters, and name the presets they contain once that list
    would pass 120 characters (file systems refuse names of more than 255)."""
    import importlib.util

    import jaxsph

    spec = importlib.util.spec_from_file_location("bench_hydrostatic", ROOT / "benchmarks" / "hydrostatic.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    assert bench.suffix({"dt": 0.001}) == "_dt0.001"
    extra = dict(jaxsph.STILL_WATER, **jaxsph.LONG_STEP, adaptive_dt=True, dt=1.0)
    assert bench.suffix(extra) == "_STILL_WATER_LONG_STEP_adaptive_dtTrue_dt1.0"
    assert bench.suffix(dict(extra, shifting=True)) == "_LONG_STEP_adaptive_dtTrue_clamp_wall_pressureFalse_dt1.0" \
        "_free_surface_framephysical_hydrostatic_splitTrue_normal_wallsbelow_ppe_guessextrapolated" \
        "_relaxation_targetinitial_shiftingTrue_surface_coneTrue_wall_vstargravity"


def test_hydrostatic_and_ppe_benchmarks_smoke(tmp_path, bench):
    run = bench
    r = run("hydrostatic.py", "sweep", "--d0", "2.5", "--t-end", "0.005", "--rsin", "6",
            "--schemes", "2nd-1st", "--work", tmp_path / "runs", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    rows = json.loads((tmp_path / "hydrostatic_sweep_d2.5_t0.005.json").read_text())["rows"]
    assert rows[0]["steps"] == 10 and rows[0]["stable"]
    assert (tmp_path / "hydrostatic_sweep_d2.5_t0.005_stability.png").exists()
    long_step = "2nd-1st R=6 STILL_WATER + LONG_STEP, adaptive dt (no cap)"
    r = run("hydrostatic.py", "perf", "--d0", "2.5", "--steps", "2", "--variants",
            long_step, "--tag", "smoke", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / "hydrostatic_perf_d2.5_smoke.json").read_text())["rows"]
    assert row["variant"] == long_step and row["ms_per_step"] > 0 and row["split_ms"]["ppe"] > 0
    assert row["reproject_iterations_mean"] > 0 and row["dt_mean"] > 0.01
    r = run("ppe.py", "--d0", "2.5", "--warmup", "2", "--methods", "bicgstab",
            "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    ppe = json.loads((tmp_path / "ppe_d2.5_R6.json").read_text())["rows"]
    assert all(m["residual"] < 1e-6 for row in ppe for m in row["methods"])
    assert {m["precond"] for row in ppe for m in row["methods"]} == {"jacobi", "multigrid"}
    r = run("precond_cost.py", "--small", "--steps", "5", "--repeats", "1", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    row = json.loads((tmp_path / "precond_cost_small.json").read_text())["rows"][0]
    assert row["multigrid"]["ppe_iterations_mean"] < row["jacobi"]["ppe_iterations_mean"] and row["speedup"] > 0
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "mg_compaction.py"), "--small", "--steps", "2",
                        "--rounds", "1", "--results", str(tmp_path)], capture_output=True, text=True, timeout=600)  # swaps mg.capacities
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / "mg_compaction_small.json").read_text())["rows"]
    assert row["step_ratio"] > 0 and abs(row["ppe_iterations"]["compact"] - row["ppe_iterations"]["whole"]) <= 2
    r = run("support_slots.py", "--small", "--steps", "2", "--rounds", "1", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / "support_slots_small.json").read_text())["rows"]
    grown = row["variants"]["grown 1.5x, compacted"]
    assert grown["status"] == 0 and grown["pair_slots"] < grown["list_slots"] and grown["p_difference"] < 1e-6
    r = run("mg_capacity.py", "--small", "--rounds", "1", "--steps", "2", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / "mg_capacity_small.json").read_text())["rows"]
    tight = row["variants"]["occupied x 1.25"]
    assert tight["capacities"][0] < row["variants"]["code"]["capacities"][0] and tight["x_difference"] < 1e-6
    assert tight["iterations"] == row["variants"]["code"]["iterations"] and row["occupied"][0] > 0
    assert row["occupied"][0] <= row["sized"][0] < row["variants"]["code"]["capacities"][0]  # the driver's sizing
    assert row["step"]["sized"]["status"] == 0 and row["step_ratio"] > 0
    r = run("pysph_compare.py", "--skip-pysph", "--dx", "0.1", "--t", "0.025", "0.05",
            "--preconds", "jacobi", "--split", "2", "--results", tmp_path)  # the jaxsph half (PySPH takes minutes to build)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads((tmp_path / "pysph_compare_jaxsph_only.json").read_text())
    j = out["jaxsph"]["jacobi"]
    assert j["diagnosis"] == "ok" and j["chunks"] >= 1 and j["steps"] >= 1
    assert j["front_Z_over_a"] > 0.9 and j["t_reached"] > 0.04 and j["front_Z_martin_moyce"] is None  # T < their first
    assert out["jaxsph_split"]["jacobi"]["split_ms"]["ppe"] > 0
    r = run("surface_study.py", "--rsin", "6", "--d0", "2.5", "--t-end", "0.005", "--bed", "cos",
            "--variant", "flagged", '{"free_surface_width": 0.0}', "--work", tmp_path / "runs", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    case = json.loads((tmp_path / "surface_study" / "cos_R6_d2.5_t0.005_flagged.json").read_text())
    assert case["diagnosis"] == "ok" and case["rows"] and 0 < case["mean2"] < 0.05
    assert "cos_R6_d2.5_t0.005_flagged" in json.loads((tmp_path / "surface_study.json").read_text())["table"]


def test_dambreak_front_benchmark_smoke(tmp_path, bench):
    r = bench("dambreak_front.py", "--d0", "2", "--t-end", "0.1", "--work", tmp_path, "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    res = json.loads((tmp_path / "dambreak_front_d2_t0.1.json").read_text())
    assert len(res["fronts"]) == 3 and res["fronts"][-1]["leading"] > 239.0
    assert len(res["runs"]) == 1 and res["g1_ritter_volume"] > res["g1_ritter"] > 0
    assert res["fronts"][-1]["coherent"] <= res["fronts"][-1]["leading"]
    run = lambda *a: bench("sill_flume.py", *a)
    r = run("run", "--d0", "2.22", "--t-end", "0.05", "--work", tmp_path / "sill")
    assert r.returncode == 0, r.stderr[-2000:]
    r = run("report", "--work", tmp_path / "sill", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    (m,) = json.loads((tmp_path / "sill_flume.json").read_text())["runs"]
    assert m["diagnosis"] == "ok" and m["t_reached"] >= 0.05 - 1e-9 and set(m["gauges"]) == {"G1", "G2", "G3"}
    assert m["gauges"]["G1"]["arrival"]["0.02H0"]["ritter_particle"] > m["gauges"]["G1"]["arrival"]["0.02H0"]["ritter"]
    assert abs(m["volume_drift"]) < 5e-3 and (tmp_path / "sill_flume_levels.png").exists()


def test_surge_front_benchmark_smoke(tmp_path, bench):
    run = lambda: bench("surge_front.py", "--small", "--work", tmp_path / "w", "--results", tmp_path)
    r = run()
    assert r.returncode == 0, r.stderr[-2000:]
    res = json.loads((tmp_path / "surge_front.json").read_text())
    (p,) = res["points"]
    assert p["status"] == "ok" and p["T"][0] == 0 and abs(p["Z"][0] - 1) < 1e-9 and p["Z"][-1] > 1.0
    assert (tmp_path / "surge_front.png").exists()
    r = run()  # the point is kept in --work and not rerun
    assert r.returncode == 0 and json.loads((tmp_path / "surge_front.json").read_text())["points"] == res["points"]


def test_speed_accuracy_benchmark_smoke(tmp_path, bench):
    run = lambda *a: bench("speed_accuracy.py", *a)
    r = run("run", "--case", "hydrostatic", "--d0", "2.5", "--t-end", "0.005", "--schemes", "2nd-1st",
            "--dt-modes", "adaptive", "--formulations", "default", "still_water", "--work", tmp_path / "runs",
            "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    points = {f: json.loads((tmp_path / "speed_accuracy" / f"hydrostatic_2nd-1st_d2.5_adaptive{f}.json").read_text())
              for f in ("", "_still_water")}
    for p in points.values():
        assert p["extra"]["adaptive_dt"] and p["steps"] > 0 and 0 < p["error"] < 0.1
    assert points["_still_water"]["extra"]["hydrostatic_split"] and "hydrostatic_split" not in points[""]["extra"]
    r = run("chart", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    summary = json.loads((tmp_path / "speed_accuracy.json").read_text())
    assert len(summary["hydrostatic"]["points"]) == 2
    a, b = points[""], points["_still_water"]  # the front: each point unless the other beats it in both
    beats = lambda q, p: q["error"] <= p["error"] and q["wall_s"] <= p["wall_s"] and (q["error"], q["wall_s"]) != (p["error"], p["wall_s"])
    expected = {f for f, p, q in (("default", a, b), ("still_water", b, a)) if not beats(q, p)}
    assert {row[3] for row in summary["hydrostatic"]["front"]} == expected
    assert (tmp_path / "speed_accuracy_hydrostatic.png").exists()
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import speed_accuracy as sa  # the FAST_DAMBREAK points: the preset's options, the bound 8x the fixed step

    import jaxsph
    from jaxsph import scenes

    fixed = scenes.cadam_bump(d0=0.3).params.dt
    fast = sa.extra_for("cadam", "adaptive", 0.3, 4.0, "2nd-1st", "fast_dambreak")
    assert fast == {**jaxsph.FAST_DAMBREAK, "adaptive_dt": True, "dt": sa.FAST_FACTOR * fixed} and sa.FAST_FACTOR == 8
    assert sa.extra_for("cadam", "adaptive", 0.3, 4.0, "0th-0th")["dt"] == 4.0 * fixed
    with pytest.raises(ValueError, match="formulation must be one of .*got 'fast'"):
        sa.formulation_options("fast", "2nd-1st")
    named = sa.point_path("cadam", "2nd-1st", 0.0375, "adaptive", "fast_dambreak", {"headroom": 3.0}).name
    assert named == "cadam_2nd-1st_d0.0375_adaptive_fast_dambreak_headroom3.0.json"  # --scene-extra in the name


def test_tangent_growth_benchmark_smoke(tmp_path, bench):
    r = bench("tangent_growth.py", "--small", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    rows = json.loads((tmp_path / "tangent_growth_small.json").read_text())["rows"]
    assert [row["variant"] for row in rows] == ["default"]
    assert all(row["status"] == "ok" and 0 < row["max_tangent"] < 1e3 for row in rows)  # 20 steps: no growth yet
    assert (tmp_path / "tangent_growth_small.png").exists()


def test_an_interrupted_benchmark_run_keeps_its_sidecar(tmp_path, monkeypatch):
    """kill -INT of a resumable benchmark run: the sidecar JSON is still written (wall time and the
    diagnosis), so the report and a resume see the run."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import common

    import jaxsph
    from jaxsph import scenes

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(jaxsph, "run", interrupted)
    with pytest.raises(KeyboardInterrupt):
        common.run_resumable(scenes.hydrostatic(d0=5.0), "cut", 0.1, tmp_path)
    side = json.loads((tmp_path / "cut.json").read_text())
    assert side["diagnosis"].startswith("interrupted") and side["wall_s"] >= 0


def test_compile_estimate_is_none_where_not_measurable():
    """benchmarks' compile time: the first chunk call minus the median of the rest; None for a
    single call, and None (not a negative time) where the chunks' times moved by more than that."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from common import compile_estimate

    assert compile_estimate([10.0, 2.0, 3.0, 2.5]) == 7.5
    assert compile_estimate([5.0]) is None and compile_estimate([1.0, 30.0, 35.0]) is None


def test_shallow_water_reference_is_well_balanced_and_arrives_with_ritter(tmp_path):
    """benchmarks/shallow_water.py (the depth-averaged reference for CADAM): the pool at rest on
    the bump's lee slope stays at rest until the bore comes (a wrong bed-slope balance moves it
    at once), the frictionless front reaches G4 when Ritter's exact solution does, and the
    flume's Manning friction delays it, as a gate lifted over 0.5 s does (by less than 0.5 s,
    the flume keeping its water); the script writes its JSON and PNG."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import shallow_water as sw

    from jaxsph.scenes.dambreak import ritter_arrival

    runs = {n: sw.simulate(dx=0.02, manning=n, t_end=1.5) for n in (0.0, 0.0125)}
    rec = {n: r[0] for n, r in runs.items()}
    x, h, q = runs[0.0][1]
    pool = x > sw.CREST  # the bore is still 8 m upstream of the crest at 1.5 s
    assert float(abs(q[pool]).max()) < 1e-12 and float(abs(h[pool] + sw.bed(x[pool]) - sw.POOL)[h[pool] > 0].max()) < 1e-12
    first = {n: sw.arrival_of(r["G4"]) for n, r in rec.items()}
    exact = ritter_arrival(4.0, 0.02 * sw.H0, sw.G, sw.H0)
    assert abs(first[0.0] - exact) < 0.05 * exact, (first, exact)
    assert first[0.0125] > first[0.0] + 0.05, first
    # a gate lifted in 0.5 s: the water leaves under it from the start, so G4's first water comes
    # later than with the instantaneous gate but by less than the lift; the flume keeps its water
    rec_g, (_, h_g, _) = sw.simulate(dx=0.02, manning=0.0, t_end=1.5, gate_lift=0.5)
    late = sw.arrival_of(rec_g["G4"]) - first[0.0]
    assert 0.02 < late < 0.5, late
    assert abs(h_g.sum() - h.sum()) < 1e-9 * h.sum()
    runs = sw.main(["--dx", "0.1", "--t-end", "2", "--results", str(tmp_path)])
    assert (tmp_path / "shallow_water_cadam.json").exists() and (tmp_path / "shallow_water_cadam.png").exists()
    assert {r["manning"] for r in runs} == {0.0, 0.0125}


def test_neighbor_rebuild_benchmark_smoke(tmp_path, bench):
    """benchmarks/neighbor_rebuild.py at tiny size: the packed and jax-md rebuilds give the same
    list and the same steps (pressure bitwise equal), and the script writes its JSON."""
    r = bench("neighbor_rebuild.py", "--small", "--steps", "5", "--rounds", "1", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    row = json.loads((tmp_path / "neighbor_rebuild_small.json").read_text())["rows"][0]
    assert row["same_list"] and row["p_difference"] == 0.0
    assert all(b["status"] == 0 and b["rebuild_ms"] > 0 for b in row["builds"].values())


def test_neighbor_allocation_benchmark_smoke(tmp_path):
    """benchmarks/neighbor_allocation.py at tiny size: jaxsph's and jax-md's allocations, each in
    a fresh process, give the same list, and the script writes its JSON."""
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "neighbor_allocation.py"), "--small", "--rounds", "1",
                        "--results", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / "neighbor_allocation_small.json").read_text())["rows"]
    assert row["same_list"] and row["first_ratio"] > 0
    assert all(o["first_s"] > 0 and o["again_s"] > 0 and o["error"] == 0 for v in row["runs"].values() for o in v)


def test_ppe_precision_benchmark_smoke(tmp_path, bench):
    """benchmarks/ppe_precision.py at tiny size: float64 and refined solves of the same captured
    system reach the tolerance (float64 true residual) without the fallback, and a chunk with
    each stays within the tolerance's reach of the other."""
    r = bench("ppe_precision.py", "--small", "--steps", "3", "--rounds", "1", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / "ppe_precision_small.json").read_text())["rows"]
    for o in row["precisions"].values():
        assert o["status"] == 0 and o["fallbacks"] == 0 and o["ppe_residual_max"] <= row["tol"]
        assert all(v["residual"] <= row["tol"] and not v["fallback"] for v in o["solve"].values())
    assert row["precisions"]["refined"]["p_difference"] < 1e-6


def test_xla_flags_benchmark_smoke(tmp_path):
    """benchmarks/xla_flags.py at tiny size with its default setting and another checkout
    (``--trees``; here this one again: each child compiles its scene five times, uncached, 35-45 s
    a setting; every switch's effect in a child is tested in tests/test_xla.py): one child process
    per setting, the tree's jaxsph the one its child ran, YNN fusions off in both, the same
    iterations, and the script writes its JSON; a --trees value that is not NAME=DIR of a checkout
    is refused before any child runs."""
    script = str(ROOT / "benchmarks" / "xla_flags.py")
    r = subprocess.run([sys.executable, script, "--small", "--steps", "2", "--rounds", "1", "--settings",
                        "jaxsph's default", "--trees", f"same={ROOT}", "--results", str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / "xla_flags_small.json").read_text())["rows"]
    (base,), (same,) = row["runs"].values()
    assert Path(same["jaxsph"]).resolve() == (ROOT / "jaxsph" / "__init__.py").resolve()
    for o in (base, same):
        assert o["ynn_disabled"] and o["fusion_emitters_disabled"]
        assert o["status"] == 0 and abs(o["ppe_iterations_mean"] - base["ppe_iterations_mean"]) <= 1
        assert o["compile_s"] > 0 and o["trace_lower_s"] > 0 and all(v > 0 for v in o["split_ms"].values())
    assert set(row["ratios"]) == {"same"} and row["ratios"]["same"]["step"] > 0
    bad = subprocess.run([sys.executable, script, "--small", "--trees", f"old={tmp_path}"],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode != 0 and "--trees" in bad.stderr and "old=" in bad.stderr


def _two_variant_row(tmp_path, name):
    """benchmarks/<name>.py (``materialize.measure``'s two variants) run at its smoke size: its
    one scene's row of results/<name>_small.json."""
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / f"{name}.py"), "--small", "--steps", "3",
                        "--rounds", "1", "--results", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / f"{name}_small.json").read_text())["scenes"].values()
    return row


def test_materialize_benchmark_smoke(tmp_path):
    """benchmarks/materialize.py at tiny size: both variants compiled apart (each its own compile),
    every step taken, the PPE iterations within one, the same pressures to rounding and the same
    neighbor rebuild, and the JSON written."""
    row = _two_variant_row(tmp_path, "materialize")
    on, off = row["variants"]["on"], row["variants"]["off"]
    assert on["status"] == off["status"] == 0 and on["compile_s"] > 0.5 and off["compile_s"] > 0.5
    assert abs(on["solve_iterations"] - off["solve_iterations"]) <= 1
    assert row["max_pressure_difference"] <= 1e-9 * row["pressure_scale"] and row["same_rebuild"]
    assert row["step_ratio_best"] > 0 and on["rebuild_ms_best"] > 0


def test_profile_step_benchmark_smoke(tmp_path, bench):
    """benchmarks/profile_step.py at tiny size: a profiled chunk whose operations are attributed to
    the step's phases (the PPE solve and the neighbor update among them) and to source lines."""
    r = bench("profile_step.py", "--small", "--steps", "3", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    row = json.loads((tmp_path / "profile_step_dambreak_small.json").read_text())
    assert row["status"] == 0 and row["ms_per_step"] > 0 and row["attributed_ms_per_step"] > 0
    phases = " ".join(row["phase"])
    # the neighbor update: the phase is the step's own call, solver.KernelSearch.update since the physical
    # search wrapped the grid's NeighborSearch.update (which the step called before)
    assert "ppe_solver.<locals>.solve" in phases
    assert "KernelSearch.update" in phases or "NeighborSearch.update" in phases
    assert any(k.startswith("pressure.py:") for k in row["line"])


def test_neighbor_room_benchmark_smoke(tmp_path, bench):
    """benchmarks/neighbor_room.py at tiny size: each room's list allocated and its chunk taken,
    the larger room a longer list with the same support slots and the same pressures to rounding."""
    r = bench("neighbor_room.py", "--small", "--rounds", "1", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / "neighbor_room_small.json").read_text())["scenes"].values()
    small, large = row["rooms"]["1.25"], row["rooms"]["1.5"]
    assert small["status"] == large["status"] == 0 and large["list_slots"] > small["list_slots"]
    assert large["support_slots"] == small["support_slots"] and large["p_difference"] <= 1e-9


def test_mg_cycle_benchmark_smoke(tmp_path):
    """benchmarks/mg_cycle.py at tiny size: the W- and V-cycle chunks compiled apart, every step
    taken, the W-cycle's solve in no more iterations (at this size the hierarchy is level 1 and a
    dense level 2, ``multigrid.depth``, where the two cycles differ only in level 1's second
    correction: 10 / 10 iterations since the coarsest level became the first with at most 128
    cells; the W-cycle's fewer iterations are tests/test_multigrid.py's, on the tank's system),
    pressures within the solver's reach, JSON."""
    row = _two_variant_row(tmp_path, "mg_cycle")
    w, v = row["variants"]["W"], row["variants"]["V"]
    assert w["status"] == v["status"] == 0 and w["compile_s"] > 0.5 and v["compile_s"] > 0.5
    assert w["solve_iterations"] <= v["solve_iterations"]
    assert row["max_pressure_difference"] <= 1e-6 * row["pressure_scale"] and row["same_rebuild"]


def test_ppe_guess_benchmark_smoke(tmp_path):
    """benchmarks/ppe_guess.py at tiny size: both starts compiled apart from one developed state,
    every step taken, the extrapolated start's solve in fewer iterations (still water), pressures
    within the solver's reach, JSON."""
    row = _two_variant_row(tmp_path, "ppe_guess")
    ex, prev = row["variants"]["extrapolated"], row["variants"]["previous"]
    assert ex["status"] == prev["status"] == 0 and ex["compile_s"] > 0.5 and prev["compile_s"] > 0.5
    assert ex["solve_iterations"] < prev["solve_iterations"]
    assert row["max_pressure_difference"] <= 1e-6 * row["pressure_scale"] and row["same_rebuild"]


def test_ppe_setup_share_benchmark_smoke(tmp_path):
    """benchmarks/ppe_setup_share.py at tiny size: the shared and the own set-up compiled apart,
    every step taken, the same iterations and the same pressures (the same hierarchy), JSON."""
    row = _two_variant_row(tmp_path, "ppe_setup_share")
    shared, own = row["variants"]["shared"], row["variants"]["own"]
    assert shared["status"] == own["status"] == 0 and shared["compile_s"] > 0.5 and own["compile_s"] > 0.5
    assert shared["ppe_iterations_mean"] == own["ppe_iterations_mean"]
    assert row["max_pressure_difference"] <= 1e-12 * row["pressure_scale"] and row["same_rebuild"]


def test_cores_benchmark_smoke(tmp_path):
    """benchmarks/cores.py at tiny size, jaxsph only: one child pinned to one CPU (XLA compiles
    for it: the child sees one core), one free on every CPU this process may use, the same PPE
    iterations, every step taken, the paired summary and JSON written; ``common.pinned`` refuses a
    CPU count this process does not have, naming the allowed range."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from common import pinned, usable_cores

    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "cores.py"), "--small", "--rounds", "1",
                        "--skip-pysph", "--results", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads((tmp_path / "cores_small.json").read_text())
    (row,) = out["rounds"]
    one, every = row["one"]["jaxsph"], row["all"]["jaxsph"]
    assert one["cores_used"] == 1 and every["cores_used"] == usable_cores() == out["cores_all"]
    assert one["status"] == every["status"] == 0 and one["ppe_iterations_mean"] == every["ppe_iterations_mean"]
    assert out["jaxsph"]["ms_per_step"]["all_over_one"] > 0 and out["pysph"] == {}
    assert pinned(None) == [] and pinned(1)[:2] == ["taskset", "-c"]
    with pytest.raises(ValueError, match=r"cpus must be in 1\.\.\d+.*got 0"):
        pinned(0)


def test_robustness_benchmark_smoke(tmp_path, bench):
    """benchmarks/robustness.py at tiny size: two members of a coarse CADAM ensemble (d0 = 0.3 m,
    0.3 s) each recorded once (a rerun skips them), a fixed-step member apart, the report
    counting members and failures per ensemble, JSON and PNG."""
    common = ["--work", tmp_path / "w", "--results", tmp_path, "--name", "rb"]
    run = ["run", "--tag", "t", "--d0", "0.3", "--t-end", "0.3", "--factors", "3.9", "4.1"] + common
    for _ in range(2):
        r = bench("robustness.py", *run)
        assert r.returncode == 0, r.stderr[-2000:]
    fixed = ["run", "--tag", "f", "--d0", "0.3", "--t-end", "0.05", "--factors", "1.0", "--dt-mode", "fixed"]
    assert bench("robustness.py", *fixed, *common).returncode == 0
    r = bench("robustness.py", "report", *common)
    assert r.returncode == 0, r.stderr[-2000:]
    t = json.loads((tmp_path / "rb.json").read_text())["tags"]["t"]
    assert t["members"] == 2 and [m["factor"] for m in t["runs"]] == [3.9, 4.1]
    assert t["failed"] == sum(m["diagnosis"] != "ok" for m in t["runs"])
    ok = [m for m in t["runs"] if m["diagnosis"] == "ok"]
    assert all(set(m["nrmse"]) == {"G4", "G10", "G13", "G20"} for m in ok)  # scored: NaN, 0.3 s before any record
    assert t["mean_nrmse"] is None and t["g4_ritter_rms"] is None  # no member with finite figures to summarize
    assert all(abs(m["t_reached"] - 0.3) < 0.05 or m["diagnosis"] != "ok" for m in t["runs"])
    (f,) = json.loads((tmp_path / "rb.json").read_text())["tags"]["f"]["runs"]
    assert f["diagnosis"] == "ok" and f["steps"] == 10 and 0.05 <= f["t_reached"] < 0.056  # dt = 0.0055 s
    assert (tmp_path / "rb.png").stat().st_size > 0


def test_pysph_compare_front_and_chart(tmp_path, monkeypatch):
    """benchmarks/pysph_compare.py's surge front against Martin & Moyce (inside their records: the
    relative error of Z / a; before their first T: None) and its chart of both codes' runs, drawn
    only where a front has an error."""
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    import pysph_compare as pc

    inside = pc.front(2.9, 0.5)  # T = 2.21: Martin & Moyce's Z / a is 2.57
    assert abs(inside["front_T"] - 0.5 * (2 * 9.81) ** 0.5) < 1e-12
    assert 2.5 < inside["front_Z_martin_moyce"] < 2.65
    assert abs(inside["front_error"] - (2.9 / inside["front_Z_martin_moyce"] - 1)) < 1e-12
    assert pc.front(1.05, 0.05)["front_error"] is None
    run = lambda err: dict(wall_s_per_simulated_s=300.0, front_error=err)
    out = dict(dx=0.01, pysph={"sisph": dict(wall_s_per_simulated_s=800.0, runs=[run(0.19), run(0.15)])},
               jaxsph={"multigrid": run(0.14), "short": run(None)})
    assert pc.chart(out, tmp_path / "c.png") and (tmp_path / "c.png").stat().st_size > 0
    assert not pc.chart(dict(out, pysph={}, jaxsph={"short": run(None)}), tmp_path / "none.png")
    assert not (tmp_path / "none.png").exists()
