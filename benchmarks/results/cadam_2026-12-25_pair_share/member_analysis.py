"""The second 0.02 m member with the pair-share guard (run_member.sh: 2nd-1st, FAST_DAMBREAK, the step's
bound 0.0028 s, ``max_pair_share=1.0``) against the first member (cadam_2026-12-25_0.02: the bound
0.00295 s, no guard, code 7e55f99; its HDF5 is gone, its point and windows.json are committed).
python benchmarks/results/cadam_2026-12-25_pair_share/member_analysis.py

Reads the member's point (speed_accuracy/ here) and HDF5 (not committed; path below), writes
gauges_member_0.02.png (its records against the data) and member.json: per gauge the nRMSE and
first water of both members, first water at 0.02 / 0.05 / 0.1 H0 and G4's reflected bore (the
analysis of cadam_2026-12-25_0.025), the error by time window."""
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
io, cadam = a025.io, a025.cadam

H5 = Path("/work/jaxsph_runs/s52/member/cadam_work/"
          "cadam_2nd-1st_d0.02_adaptive_dtTrue_courant0.3_dt0.0028_max_pair_share1.0_ppe_tol0.0001.h5")
POINT = HERE / "speed_accuracy/cadam_2nd-1st_d0.02_adaptive_fast_dambreak_dt0.0028_max_pair_share1.0.json"
FIRST = HERE.parent / "cadam_2026-12-25_0.02"
LABEL, FIRST_LABEL = "member, bound 0.0028 s, max_pair_share 1.0", "2nd-1st d0 = 0.02 m"


def main():
    data = a025.scenes.cadam_data()
    g = io.read_gauges(str(H5))
    cadam.gauge_figure(plt, data, [(dict(label=LABEL), g)], HERE / "gauges_member_0.02.png",
                       lambda m: f"2nd-1st, FAST_DAMBREAK, d0 = 0.02 m, {m['label']}")
    first_point = json.loads((FIRST / "speed_accuracy/cadam_2nd-1st_d0.02_adaptive_fast_dambreak.json").read_text())
    first_windows = json.loads((FIRST / "windows.json").read_text())
    point = json.loads(POINT.read_text()) if POINT.exists() else None
    points = {FIRST_LABEL: first_point, **({LABEL: point} if point else {})}
    for label, p in points.items():
        print(f"{label:45s} mean {p['error']:.3f}", " ".join(f"{n} {v['nrmse']:.3f}" for n, v in p["gauges"].items()),
              " first water", " / ".join(f"{100 * v['arrival_error']:+.0f}" for v in p["gauges"].values()), "%",
              f" {p['steps']} steps {p['wall_s']:.0f} s")
    fw = a025.first_water(data, {LABEL: g})
    first_water = {str(f): {n: {**v, FIRST_LABEL: first_windows["first_water"][str(f)][n][FIRST_LABEL]}
                            for n, v in rows.items()} for f, rows in fw.items()}
    bore = a025.g4_bore(data, {LABEL: g}) | {FIRST_LABEL: first_windows["g4_bore"][FIRST_LABEL]}
    windows = {LABEL: a025.windows(data, g), FIRST_LABEL: first_windows["gauges"]["2nd-1st"]}
    out = dict(command="python " + str(Path(__file__).relative_to(a025.R.parent.parent)), run=str(H5),
               points={k: dict(mean=p["error"], steps=p["steps"], wall_s=p["wall_s"], t_reached=p["t_reached"],
                               ppe_iterations_mean=p["ppe_iterations_mean"],
                               gauges={n: dict(nrmse=v["nrmse"], first_water=v["arrival_error"])
                                       for n, v in p["gauges"].items()}) for k, p in points.items()},
               first_water=first_water, g4_bore=bore, windows=windows)
    (HERE / "member.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
