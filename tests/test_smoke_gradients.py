"""Smoke runs of the gradient, inverse, CADAM, long-step and PPE-tolerance benchmarks at tiny
size, so none can rot (apart from tests/test_smoke.py, so that the two test workers share them)."""
import json

import numpy as np


def test_gradient_inverse_and_cadam_benchmarks_smoke(tmp_path, bench):
    run = bench
    r = run("gradients.py", "--steps", "8", "--run-max", "8", "--width", "8", "--d0", "1",
            "--modes", "sqrt", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    row = json.loads((tmp_path / "gradients.json").read_text())["rows"][0]
    assert row["sqrt"]["memory"]["temp_size_in_bytes"] > 0 and row["sqrt"]["ratio_to_forward"] > 0
    r = run("inverse.py", "sill", "--small", "--d0", "2", "--iterations", "1", "--t-record", "0.3",
            "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    fit = json.loads((tmp_path / "inverse_sill_small_t0.3.json").read_text())
    assert len(fit["loss"]) == 2 and np.isfinite(fit["loss"]).all()
    r = run("inverse.py", "wave", "--small", "--t-record", "0.04", "--scan-start", "2", "3",
            "--multistart", "2", "--iterations", "2", "--optimizer", "lbfgs", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    ms = json.loads((tmp_path / "inverse_wave_small_t0.04_lbfgs_scanstart2x3_multistart2.json").read_text())
    assert np.asarray(ms["scan"]["loss"]).shape == (2, 3) and min(p["loss"] for p in ms["scan"]["lowest"]) >= 0
    assert ms["multistart"]["iterations_total"] <= 2 and ms["loss"][-1] < ms["loss"][0]
    r = run("inverse_slice.py", "--d0", "2", "--fresh-d0", "2", "--step", "0.5", "--lo", "0",
            "--hi", "1", "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    curves = json.loads((tmp_path / "inverse_slice_h3.5.json").read_text())["curves"]
    assert [len(c["rows"]) for c in curves] == [2, 2] and all(r["loss"] > 0 for c in curves for r in c["rows"])
    work = tmp_path / "cadam"
    r = run("cadam.py", "run", "--d0", "0.15", "--t-end", "0.1", "--work", work)
    assert r.returncode == 0, r.stderr[-2000:]
    r = run("cadam.py", "report", "--work", work, "--results", tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    report = json.loads((tmp_path / "cadam.json").read_text())
    runs = report["runs"]
    assert runs[0]["t_reached"] >= 0.1 - 1e-9 and set(runs[0]["gauges"]) == {"G4", "G10", "G13", "G20"}
    assert np.isnan(runs[0]["g4_ritter_rms"])  # 0.1 s does not cover Ritter's 10 s window
    assert set(report["ritter"]["arrival"]) == {"G4", "G10"} and report["ritter"]["arrival"]["G4"]["error"] < -0.25
    assert (tmp_path / "cadam_gauges.png").exists()


def test_long_step_study_smoke(tmp_path, bench):
    run = lambda *a: bench("long_step.py", *a, "--work", tmp_path, "--results", tmp_path)
    r = run("variants", '{"reproject": 1}', "--d0", "5", "--t-end", "0.03", "--tag", "smoke")
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / "variants_smoke.json").read_text())["rows"]
    assert row["steps"] >= 2 and row["stopped"] is None and row["reproject_iterations_median"] > 0
    r = run("jacobian", "{}", "--d0", "10", "--settle", "0.002", "--dts", "0.01", "--tag", "smoke")
    assert r.returncode == 0, r.stderr[-2000:]
    (row,) = json.loads((tmp_path / "jacobian_smoke.json").read_text())["rows"]
    assert row["n_fluid"] == 25 and len(row["leading"]) == 6 and row["leading"][0]["abs"] > 0


def test_ppe_tolerance_benchmark_smoke(tmp_path):
    """benchmarks/ppe_tolerance.py at its smoke size; a tolerance looser than Config.ppe_accept runs
    (it used to stop every run at its first step: the status compared with ppe_accept alone).

    A fresh process (2026-12-24): run inside a worker of the whole suite, two suites in a row aborted
    the worker in JAX's compilation-cache write of this script's tank run ("Fatal Python error:
    Aborted", compilation_cache.put_executable_and_time); alone it passes (cause not found)."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parent.parent / "benchmarks" / "ppe_tolerance.py"
    r = subprocess.run([sys.executable, str(script), "--small", "--tols", "1e-8", "1e-4", "--work",
                        str(tmp_path / "work"), "--results", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads((tmp_path / "ppe_tolerance_small.json").read_text())
    speed = {row["tol"]: row for row in out["speed"]["rows"]}
    assert all(row["status"] == 0 and row["ms_per_step"] > 0 for row in speed.values())
    assert speed[1e-4]["ppe_iterations_mean"] < speed[1e-8]["ppe_iterations_mean"]
    assert 1e-6 < speed[1e-4]["ppe_residual_max"] <= 1e-4
    assert all(row["diagnosis"] == "ok" for row in out["cadam"]["rows"]) and out["cadam"]["rows"][0]["gap_mean"] == 0
    assert all(row["stable"] for row in out["tank"]["rows"]) and (tmp_path / "ppe_tolerance_small.png").exists()
