"""CADAM with FAST_DAMBREAK at d0 = 0.025 m against the coarser spacings, and where G4's and G20's
error sits in time. Reads the committed speed-accuracy points (0.15-0.025 m) and the 0.025 m runs'
HDF5 files (not committed; paths below; a missing one is skipped).
python benchmarks/results/cadam_2026-12-25_0.025/analysis.py

Writes convergence.png / .json (nRMSE and first water against d0, both schemes), gauges.png (the
0.025 m records against the data) and windows.json: the first water at rises of 0.02 / 0.05 / 0.1
H0 and the time the bore reflected from the bump passes G4 upstream, for these runs, the two
friction runs at 0.03 m (cadam_friction_2026-12-24_0.03), the 1D shallow-water reference with and
without the Manning n (instant gate, dx = 0.02 m) and Ritter (G4, G10); per gauge of these runs
the RMS error (/ H0) by time window, each window's share of the squared error, and a diagnostic
(not a validation figure): the nRMSE after shifting the simulated record in time by its
first-water error (how much of the error is the front's timing)."""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

HERE = Path(__file__).resolve().parent
R = HERE.parent
sys.path.insert(0, str(R.parent))
import cadam  # noqa: E402
import shallow_water  # noqa: E402

sys.path.insert(0, str(R / "speed_accuracy_2026-12-24_0.03"))
from convergence import chart, collect  # noqa: E402  (the 0.15-0.03 m chart, here with the 0.025 m points)
from jaxsph import io, scenes  # noqa: E402
from jaxsph.scenes.dambreak import arrival_time, ritter_arrival  # noqa: E402

WORK = Path("/work/jaxsph_runs/s48/cadam_work")
RUNS = {s: WORK / f"cadam_{s}_d0.025_adaptive_dtTrue_courant0.3_dt0.003686675090728874_ppe_tol0.0001.h5"
        for s in ("2nd-1st", "0th-0th")}
RUNS["2nd-1st bound 0.95x"] = WORK / "cadam_2nd-1st_d0.025_adaptive_dtTrue_courant0.3_dt0.0035_ppe_tol0.0001.h5"  # run_member.sh
FRICTION = {law: Path("/work/jaxsph_runs/s47_friction/cadam_work") / f"cadam_2nd-1st_d0.03_adaptive_dtTrue{tag}_bed_roughness0.001017_courant0.3_dt0.004424010108874648_ppe_tol0.0001.h5"
            for law, tag in (("log_layer", ""), ("manning", "_bed_friction_lawmanning"))}  # cadam_friction_2026-12-24_0.03
WINDOWS = [(0, 3), (3, 5), (5, 10), (10, 20), (20, 30), (30, 40)]
THRESHOLDS = (0.02, 0.05, 0.1)  # first water at these rises / H0 (0.02: the figure compare_gauge reports)


def points(scheme):
    out = [R / "speed_accuracy_2026-12-24/speed_accuracy" / f"cadam_{scheme}_d{d}_adaptive_fast_dambreak.json"
           for d in ("0.15", "0.1", "0.075", "0.05")]
    fine = "_headroom3.0" if scheme == "2nd-1st" else ""  # the 2nd-1st run with the box of the new default
    out += [R / f"speed_accuracy_2026-12-24_finer/speed_accuracy/cadam_{scheme}_d0.0375_adaptive_fast_dambreak{fine}.json",
            R / f"speed_accuracy_2026-12-24_0.03/speed_accuracy/cadam_{scheme}_d0.03_adaptive_fast_dambreak.json",
            HERE / f"speed_accuracy/cadam_{scheme}_d0.025_adaptive_fast_dambreak.json"]
    return [f for f in out if f.exists()]


def windows(data, g):
    """Per gauge: the nRMSE and first water of ``cadam.gauge_scores``, the error by WINDOWS and the
    nRMSE with the record shifted by its first-water error."""
    scores = cadam.gauge_scores(g, data)
    out = {}
    for n, ref in data.items():
        inside = ref["t"] <= g[n]["t"][-1]
        t, depth = ref["t"][inside], ref["depth"][inside]
        err = (np.interp(t, g[n]["t"], g[n]["depth"]) - depth) / cadam.H0
        total = float(np.sum(err**2))
        by = {}
        for a, b in WINDOWS:
            w = (t >= a) & (t < b)
            by[f"{a}-{b} s"] = dict(rms=float(np.sqrt(np.mean(err[w] ** 2))) if w.any() else None,
                                    share=float(np.sum(err[w] ** 2) / total))
        shift = scores[n]["arrival_data"] - scores[n]["arrival_sim"]
        aligned = (np.interp(t, g[n]["t"] + shift, g[n]["depth"]) - depth) / cadam.H0
        out[n] = dict(nrmse=scores[n]["nrmse"], windows=by, first_water_shift_s=float(shift),
                      nrmse_shifted_to_first_water=float(np.sqrt(np.mean(aligned**2))))
    return out


def first_water(data, runs):
    """{threshold: {gauge: {"data": [s], "ritter": error (G4, G10), run label: error}}}: the first water
    at each rise of THRESHOLDS x H0 above the initial depth (the flume's still water for the data),
    errors relative to the measured time."""
    out = {}
    for f in THRESHOLDS:
        thr = f * cadam.H0
        out[f] = {}
        for n, ref in data.items():
            x = np.array([ref["x"]])  # the measured rise above the flume's still water (a record may begin at the front)
            a = arrival_time(ref["t"], ref["depth"], thr, base=float(shallow_water.initial_depth(x, shallow_water.bed(x))[0]))
            row = {"data": a}
            if cadam.GATE < ref["x"] <= cadam.BUMP_TOE:
                row["ritter"] = (ritter_arrival(ref["x"] - cadam.GATE, thr, cadam.G, cadam.H0) - a) / a
            for label, g in runs.items():
                row[label] = (arrival_time(g[n]["t"], g[n]["depth"], thr) - a) / a
            out[f][n] = row
        print(f"first water at {f:g} H0:", " | ".join(
            f"{n} {r['data']:.2f} s: " + " ".join(f"{k} {100 * v:+.0f}%" for k, v in r.items() if k != "data")
            for n, r in out[f].items()))
    return out


def g4_bore(data, runs, after=8.0, level=0.4):
    """The bore reflected from the bump passing G4 upstream: the first time [s] after ``after`` at
    which G4's depth exceeds ``level`` [m] (between the ~0.3 m before it and the ~0.5 m behind it),
    for the data and each run, with the run's offset [s]."""
    def crossing(t, depth):
        hit = np.nonzero((t > after) & (depth > level))[0]
        return float(t[hit[0]]) if hit.size else float("nan")

    measured = crossing(data["G4"]["t"], data["G4"]["depth"])
    out = {"data": measured, **{k: crossing(g["G4"]["t"], g["G4"]["depth"]) - measured for k, g in runs.items()}}
    print(f"G4's reflected bore (> {level} m after {after} s): data {measured:.2f} s;",
          " ".join(f"{k} {v:+.2f} s" for k, v in out.items() if k != "data"))
    return out


def report(here: Path, run_files: dict, points_of, d0: str, command: str):
    """convergence.png / .json (the points ``points_of(scheme)`` lists), and for the runs
    ``run_files`` ({scheme label: HDF5}, missing files skipped; all at spacing ``d0`` [m])
    gauges.png and windows.json in ``here``: the error by window, first water at THRESHOLDS (with
    the friction runs, the shallow-water reference and Ritter) and G4's reflected bore."""
    chart(collect(points_of), here, command)
    data = scenes.cadam_data()
    runs = [(dict(scheme=s), io.read_gauges(str(h5))) for s, h5 in run_files.items() if h5.exists()]
    if not runs:
        return
    cadam.gauge_figure(plt, data, runs, here / "gauges.png", lambda m: f"{m['scheme']}, FAST_DAMBREAK, d0 = {d0} m")
    out = {m["scheme"]: windows(data, g) for m, g in runs}
    labelled = {f"{m['scheme']} d0 = {d0} m": g for m, g in runs}
    labelled.update({f"2nd-1st d0 = 0.03 m, {law}": io.read_gauges(str(h5)) for law, h5 in FRICTION.items() if h5.exists()})
    for n in (0.0, 0.0125):  # the 1D shallow-water reference, instant gate, dx = 0.02 m
        labelled[f"shallow water n = {n:g}"] = shallow_water.simulate(dx=0.02, manning=n)[0]
    arrivals = first_water(data, labelled)
    bore = g4_bore(data, labelled)
    for s, gs in out.items():
        for n, w in gs.items():
            print(s, n, f"nRMSE {w['nrmse']:.3f}", f"shifted {w['first_water_shift_s']:+.2f} s -> {w['nrmse_shifted_to_first_water']:.3f}",
                  {k: (None if v["rms"] is None else round(v["rms"], 3), round(v["share"], 2)) for k, v in w["windows"].items()})
    (here / "windows.json").write_text(json.dumps(dict(command=command, runs={s: str(h5) for s, h5 in run_files.items()},
                                                       friction_runs={k: str(v) for k, v in FRICTION.items()}, gauges=out,
                                                       first_water={str(f): v for f, v in arrivals.items()}, g4_bore=bore), indent=1))


def main():
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--schemes", nargs="+", default=list(RUNS), help="the 0.025 m runs to read (a run still being "
                    "written must be left out)")
    schemes = ap.parse_args().schemes
    report(HERE, {s: h5 for s, h5 in RUNS.items() if s in schemes}, points, "0.025",
           "python " + str(Path(__file__).relative_to(R.parent.parent)))


if __name__ == "__main__":
    main()
