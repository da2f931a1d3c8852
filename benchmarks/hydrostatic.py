"""The paper's §5.1 hydrostatic tank: validation runs, the stability sweep, and performance.

  python benchmarks/hydrostatic.py validate [--d0 0.5] [--t-end 10] [--rsin 2 6 10]
  python benchmarks/hydrostatic.py sweep    [--d0 1.0] [--t-end 1] [--rsin 2 4 ... 24]
  python benchmarks/hydrostatic.py perf     [--d0 0.5] [--steps 50]

Runs are resumable: each run's HDF5 output (not committed) lives in --work and is resumed if it
is unfinished; each finished run's metrics go to <results>/<mode>_<tag>.json at once, so a killed
batch loses at most the run in progress. Figures (PNG) and the summary JSON go to
benchmarks/results/.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np

from common import RESULTS, compile_estimate, machine, step_split, write

import jaxsph
from jaxsph import io, plotting, scenes
from jaxsph.scenes.hydrostatic import exact_pressure, pressure_errors

OUT = RESULTS / "hydrostatic"


PRESETS = (("STILL_WATER", jaxsph.STILL_WATER), ("LONG_STEP", jaxsph.LONG_STEP))


def suffix(extra) -> str:
    """File-name suffix of the extra scene parameters, e.g. "_dt0.001". One longer than 120
    characters names the presets it contains in full (jaxsph.STILL_WATER, jaxsph.LONG_STEP) and
    lists the rest: "_STILL_WATER_LONG_STEP_adaptive_dtTrue_dt1.0"."""
    extra = dict(extra or {})
    full = "".join(f"_{k}{v}" for k, v in sorted(extra.items()))
    if len(full) <= 120:
        return full
    names = [name for name, preset in PRESETS if all(k in extra and extra[k] == v for k, v in preset.items())]
    for name in names:
        for k in dict(PRESETS)[name]:
            extra.pop(k, None)
    return "".join(f"_{n}" for n in names) + "".join(f"_{k}{v}" for k, v in sorted(extra.items()))


def tag(scheme, rsin, d0, t_end, extra=None):
    return f"{scheme}_R{rsin:g}_d{d0:g}_t{t_end:g}{suffix(extra)}"


def one_run(scheme, rsin, d0, t_end, work: Path, extra: dict):
    """Runs (or resumes) one case; returns its metrics dict."""
    scene = scenes.hydrostatic(rsin=rsin, d0=d0, scheme=scheme, output_interval=max(t_end / 10, 1e-3), **extra)
    h5 = work / f"{tag(scheme, rsin, d0, t_end, extra)}.h5"
    resume = h5.exists() and len(io.snapshot_names(h5)) > 1
    t0, timings = time.perf_counter(), []
    res = dict(scheme=scheme, rsin=rsin, d0=d0, t_end=t_end, particles=int(scene.state.xi.size),
               fluid=int((np.asarray(scene.state.kind) == 0).sum()), dt=scene.params.dt, extra=extra)
    try:
        jaxsph.run(scene, t_end, h5, resume=resume, chunk=200, timings=timings)
        res.update(stable=True, diagnosis="ok")
    except jaxsph.SimulationError as e:
        res.update(stable=False, diagnosis=str(e))
    res["wall_s_this_session"] = time.perf_counter() - t0
    res["compile_s"] = compile_estimate(timings)
    snap = io.read_snapshot(h5)
    f = snap["kind"] == 0
    res["t_reached"] = float(snap["t"])
    res.update(pressure_errors(snap["x"][f], snap["y"][f], snap["p"][f], bed=scene.params.bathymetry))
    d = io.read_diagnostics(h5)
    res["steps"] = int(d["step"][-1]) if d["step"].size else 0
    res["ppe_iterations_mean"] = float(d["ppe_iterations"].mean()) if d["step"].size else None
    res["ppe_iterations_max"] = float(d["ppe_iterations"].max()) if d["step"].size else None
    res["max_speed_final"] = float(d["max_speed"][-1]) if d["step"].size else None
    fs0 = io.read_snapshot(h5, io.snapshot_names(h5)[1]) if len(io.snapshot_names(h5)) > 1 else snap
    res["free_surface_count"] = [int(fs0["free_surface"].sum()), int(snap["free_surface"].sum())]
    # failure criteria of the stability map: NaN / wall penetration (SimulationError),
    # free-surface break-up (flagged particles grow by half), pressure error above 5 %
    broke = res["free_surface_count"][1] > 1.5 * max(res["free_surface_count"][0], 1)
    res["failed_because"] = (None if res["stable"] and not broke and res["l2"] <= 0.05 else
                             res["diagnosis"] if not res["stable"] else
                             "free-surface break-up" if broke else "L2 error above 5 %")
    res["h5"] = str(h5)
    res.update(l2_history(h5))
    return res


def l2_history(h5) -> dict:
    """L2 error [fraction] at every snapshot after the first, and its mean over the second half of
    the run: where the bed is steep the error at one instant fluctuates (two runs of one setting
    compiled differently, R = 10 cm: 0.9 % and 2.1 % at t_end, 0.65-2.1 % on the way)."""
    series = []
    for name in io.snapshot_names(h5)[1:]:
        s = io.read_snapshot(h5, name)
        f = s["kind"] == 0
        series.append(pressure_errors(s["x"][f], s["y"][f], s["p"][f])["l2"])
    half = series[len(series) // 2:]
    return {"l2_series": series, "l2_mean_second_half": float(np.mean(half)) if half else None}


def batch(mode, args):
    OUT.mkdir(parents=True, exist_ok=True)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    extra = json.loads(args.extra) if args.extra else {}
    rows = []
    for rsin in args.rsin:
        for scheme in args.schemes:
            path = OUT / f"{mode}_{tag(scheme, rsin, args.d0, args.t_end, extra)}.json"
            if path.exists():
                r = json.loads(path.read_text())
                if "l2_series" not in r and Path(r["h5"]).exists():  # runs finished before it was recorded
                    r.update(l2_history(r["h5"]))
                    path.write_text(json.dumps(r, indent=2))
                rows.append(r)
                continue
            r = one_run(scheme, rsin, args.d0, args.t_end, work, extra)
            r["machine"] = machine()
            path.write_text(json.dumps(r, indent=2))
            rows.append(r)
            print(json.dumps({k: r[k] for k in ("scheme", "rsin", "stable", "l2", "l2_bottom_third", "steps",
                                                "wall_s_this_session", "failed_because")}), flush=True)
    write(f"hydrostatic_{mode}_d{args.d0:g}_t{args.t_end:g}{suffix(extra)}", {"rows": rows}, RESULTS)
    return rows


def figures(rows, prefix):
    by_r = {}
    for r in rows:
        by_r.setdefault(r["rsin"], {})[r["scheme"]] = r
    for rsin, runs in by_r.items():
        snaps = {f"{s} (L2 {100 * r['l2']:.2g} %)": io.read_snapshot(r["h5"]) for s, r in sorted(runs.items())
                 if Path(r["h5"]).exists()}
        if not snaps:
            continue
        t = next(iter(runs.values()))["t_reached"]
        plotting.pressure_fields(snaps, RESULTS / f"{prefix}_field_R{rsin:g}.png",
                                 title=f"hydrostatic tank, R = {rsin:g} cm, t = {t:g} s")
        plotting.pressure_profile(snaps, RESULTS / f"{prefix}_profile_R{rsin:g}.png", exact_pressure,
                                  title=f"R = {rsin:g} cm, x in [10, 15] cm (under a crest)", x_band=(10, 15))


VARIANTS = {  # name: (scene arguments); "model no more than a scene needs" pairs
    "2nd-1st R=6": dict(rsin=6.0),
    "2nd-1st R=6 Jacobi PPE": dict(rsin=6.0, ppe_precond="jacobi"),
    "0th-0th R=6": dict(rsin=6.0, scheme="0th-0th"),
    "0th-0th R=6 Jacobi PPE": dict(rsin=6.0, scheme="0th-0th", ppe_precond="jacobi"),
    "2nd-1st R=6 no stabilizers": dict(rsin=6.0, xsph=False, dynamic_stabilizer=False, shifting=False),
    "2nd-1st flat, transform compiled out": dict(rsin=0.0),
    "2nd-1st flat, transform computed": dict(rsin=0.0, transform=True),
    "2nd-1st R=6 STILL_WATER": dict(rsin=6.0, **jaxsph.STILL_WATER),
    "2nd-1st R=6 STILL_WATER, adaptive dt (no cap)": dict(rsin=6.0, adaptive_dt=True, dt=1.0, **jaxsph.STILL_WATER),
    "2nd-1st R=6 STILL_WATER + LONG_STEP, adaptive dt (no cap)": dict(rsin=6.0, adaptive_dt=True, dt=1.0,
                                                                     **jaxsph.STILL_WATER, **jaxsph.LONG_STEP),
    # the kernel round in the physical frame (Config.kernel_frame), against the frame's, on a gentle and a steep bed
    "2nd-1st R=6 STILL_WATER, physical kernel": dict(rsin=6.0, kernel_frame="physical", **jaxsph.STILL_WATER),
    "2nd-1st R=20 STILL_WATER": dict(rsin=20.0, **jaxsph.STILL_WATER),
    "2nd-1st R=20 STILL_WATER, physical kernel": dict(rsin=20.0, kernel_frame="physical", **jaxsph.STILL_WATER),
    "2nd-1st R=20 STILL_WATER Jacobi PPE": dict(rsin=20.0, ppe_precond="jacobi", **jaxsph.STILL_WATER),
    "2nd-1st R=20 STILL_WATER Jacobi PPE, physical kernel": dict(rsin=20.0, ppe_precond="jacobi",
                                                                 kernel_frame="physical", **jaxsph.STILL_WATER),
}


def perf(args):
    """Step cost and its split (neighbors, operator set-up, PPE, rest), one warm process."""
    rows = []
    variants = [(k, v, "float64") for k, v in VARIANTS.items()] + [("2nd-1st R=6", VARIANTS["2nd-1st R=6"], "float32")]
    if args.variants:
        unknown = set(args.variants) - set(VARIANTS)
        if unknown:
            raise SystemExit(f"--variants: unknown {sorted(unknown)}; known: {sorted(VARIANTS)}")
        variants = [v for v in variants if v[0] in args.variants]
    for name, kw, dtype in variants:
        rows.append(dict(variant=name, dtype=dtype, **step_split(scenes.hydrostatic(d0=args.d0, dtype=dtype, **kw),
                                                                  args.steps)))
        print(rows[-1], flush=True)
    write(f"hydrostatic_perf_d{args.d0:g}" + (f"_{args.tag}" if args.tag else ""), {"rows": rows, "steps": args.steps,
                                             "note": "split: separately timed pieces of one step; rest = step - the others"}, RESULTS)


def main():
    global RESULTS, OUT
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=("validate", "sweep", "perf"))
    ap.add_argument("--d0", type=float, default=0.5)
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--rsin", type=float, nargs="+", default=None)
    ap.add_argument("--schemes", nargs="+", default=["2nd-1st", "0th-0th"])
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--variants", nargs="+", default=None, help="perf: only these VARIANTS (float64 and float32)")
    ap.add_argument("--tag", default="", help="perf: suffix of the results file (hydrostatic_perf_d<d0>_<tag>.json)")
    ap.add_argument("--work", default="/tmp/jaxsph_hydrostatic_runs")
    ap.add_argument("--extra", default="", help="JSON of extra scene parameters")
    ap.add_argument("--results", type=Path, default=RESULTS, help="where JSON and PNG go")
    args = ap.parse_args()
    RESULTS, OUT = args.results, args.results / "hydrostatic"
    if args.mode == "perf":
        return perf(args)
    if args.rsin is None:
        args.rsin = [2.0, 6.0, 10.0] if args.mode == "validate" else [float(r) for r in range(2, 25, 2)]
    rows = batch(args.mode, args)
    extra = json.loads(args.extra) if args.extra else {}
    prefix = f"hydrostatic_{args.mode}_d{args.d0:g}_t{args.t_end:g}{suffix(extra)}"
    if args.mode == "validate":
        figures(rows, prefix)
    else:
        plotting.stability_map([dict(r, stable=r["failed_because"] is None) for r in rows],
                               RESULTS / f"{prefix}_stability.png", title=f"stability, d0 = {args.d0:g} cm, t = {args.t_end:g} s")


if __name__ == "__main__":
    main()
