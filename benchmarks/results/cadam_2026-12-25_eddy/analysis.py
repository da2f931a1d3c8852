"""CADAM, 2nd-1st with FAST_DAMBREAK, frictionless, with and without the Smagorinsky eddy viscosity
(``Config.eddy_viscosity`` = 0.12, SPH's SPS constant, not fitted): the runs of run.sh (0.05 m,
both) and run_0.03.sh (0.03 m, with it; without it: the committed point of
speed_accuracy_2026-12-24_0.03, whose HDF5 is gone). Reads the points' JSON here and the runs' HDF5
files (not committed; paths below; a missing one is skipped).
python benchmarks/results/cadam_2026-12-25_eddy/analysis.py

Writes eddy.json (per run: nRMSE and first water per gauge, first water at 0.02 / 0.05 / 0.1 H0 with
the 0.03 m bed-friction runs and the shallow-water reference, G4's reflected bore, the error by
time window) and gauges_<spacings>.png (the records against the data). The HDF5-derived entries of
runs whose files are gone are kept from the eddy.json already here (the 0.05 m pair and the
bed-friction runs were analysed with --spacings 0.05 before their files were lost)."""
import importlib.util
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("analysis_0025", HERE.parent / "cadam_2026-12-25_0.025/analysis.py")
a025 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(a025)
io, cadam, shallow_water = a025.io, a025.cadam, a025.shallow_water

WORK = Path("/work/jaxsph_runs/s50/eddy/cadam_work")
DT = {"0.05": "0.007373350181457748", "0.03": "0.004424010108874648"}
RUNS = {f"C_s {cs}, d0 = {d} m": WORK / f"cadam_2nd-1st_d{d}_adaptive_dtTrue_courant0.3_dt{DT[d]}_eddy_viscosity{cs}_ppe_tol0.0001.h5"
        for d, cs in (("0.05", "0.12"), ("0.05", "0.0"), ("0.03", "0.12"))}
POINTS = {f"C_s {cs}, d0 = {d} m": HERE / f"speed_accuracy/cadam_2nd-1st_d{d}_adaptive_fast_dambreak_eddy_viscosity{cs}.json"
          for d, cs in (("0.05", "0.12"), ("0.05", "0.0"), ("0.03", "0.12"))}
POINTS["none (earlier code), d0 = 0.03 m"] = HERE.parent / "speed_accuracy_2026-12-24_0.03/speed_accuracy/cadam_2nd-1st_d0.03_adaptive_fast_dambreak.json"
POINTS.update({f"bed friction {law}, d0 = 0.03 m": HERE.parent / "cadam_friction_2026-12-24_0.03/speed_accuracy" / f"cadam_2nd-1st_d0.03_adaptive_fast_dambreak{tag}_bed_roughness0.001017.json"
               for law, tag in (("log_layer", ""), ("manning", "_bed_friction_lawmanning"))})


def table():
    """{label: {mean, steps, wall_s, ppe_iterations_mean, gauges: {G: (nRMSE, first-water error)}}}."""
    out = {}
    for label, f in POINTS.items():
        if not f.exists():
            continue
        p = json.loads(f.read_text())
        out[label] = dict(mean=p["error"], steps=p["steps"], wall_s=p["wall_s"], ppe_iterations_mean=p["ppe_iterations_mean"],
                          gauges={n: dict(nrmse=v["nrmse"], first_water=v["arrival_error"]) for n, v in p["gauges"].items()})
        print(f"{label:38s} mean {p['error']:.3f} ", " ".join(f"{n} {v['nrmse']:.3f}" for n, v in p["gauges"].items()),
              " first water", " / ".join(f"{100 * v['arrival_error']:+.0f}" for v in p["gauges"].values()), "%",
              f" {p['steps']} steps {p['wall_s']:.0f} s")
    return out


def main():
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--spacings", nargs="+", default=["0.05", "0.03"], help="the spacings whose HDF5 files to read "
                    "(a run still being written must be left out)")
    spacings = ap.parse_args().spacings
    command = "python " + str(Path(__file__).relative_to(a025.R.parent.parent)) + " --spacings " + " ".join(spacings)
    data = a025.scenes.cadam_data()
    runs = {k: io.read_gauges(str(h5)) for k, h5 in RUNS.items() if h5.exists() and any(f"{d} m" in k for d in spacings)}
    cadam.gauge_figure(plt, data, [(dict(label=k), g) for k, g in runs.items()], HERE / f"gauges_{'_'.join(spacings)}.png",
                       lambda m: f"2nd-1st, FAST_DAMBREAK, {m['label']}")
    labelled = dict(runs)
    labelled.update({f"bed friction {law}, d0 = 0.03 m": io.read_gauges(str(h5)) for law, h5 in a025.FRICTION.items() if h5.exists()})
    for n in (0.0, 0.0125):  # the 1D shallow-water reference, instant gate, dx = 0.02 m
        labelled[f"shallow water n = {n:g}"] = shallow_water.simulate(dx=0.02, manning=n)[0]
    old = json.loads((HERE / "eddy.json").read_text()) if (HERE / "eddy.json").exists() else {}
    new = dict(first_water={str(f): v for f, v in a025.first_water(data, labelled).items()},
               g4_bore=a025.g4_bore(data, labelled), windows={k: a025.windows(data, g) for k, g in runs.items()})
    merged = {key: {**old.get(key, {}), **val} for key, val in new.items()}
    fw = old.get("first_water", {})  # {threshold: {gauge: {label: error}}}
    merged["first_water"] = {f: {n: {**fw.get(f, {}).get(n, {}), **v} for n, v in g.items()} for f, g in new["first_water"].items()}
    commands = [c for c in old.get("commands", [old["command"]] if "command" in old else []) if c != command] + [command]
    out = dict(commands=commands, runs={k: str(v) for k, v in RUNS.items()}, points=table(), **merged)
    (HERE / "eddy.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
