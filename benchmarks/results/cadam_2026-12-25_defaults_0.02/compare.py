"""The 0.02 m CADAM run on the dam breaks' defaults with both pair guards (run.sh, code 8af5fc9) against
the two earlier 0.02 m members: the first (bound 0.00295 s, neither guard; cadam_2026-12-25_0.02) and
the second (bound 0.0028 s, pair-share guard; cadam_2026-12-25_pair_share); at 0.05 m the close-pair
run and a second member on the defaults (run_member_0.05.sh: the bound 0.95x). Reads the committed
points (with cadam_2026-12-25_close_pair/compare.py's `compare`); writes compare.json, and from the run's
HDF5 (not committed; path below) gauges_0.02.png (its records against the data) and windows.json (the
error by time window, first water at 0.02 / 0.05 / 0.1 H0 and G4's reflected bore: the analysis of
cadam_2026-12-25_0.025, beside the first member's).
python benchmarks/results/cadam_2026-12-25_defaults_0.02/compare.py"""
import importlib.util
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = Path(__file__).resolve().parent
R = HERE.parent


def _load(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_close_pair = _load("close_pair_compare", R / "cadam_2026-12-25_close_pair" / "compare.py")
a025 = _load("analysis_0025", R / "cadam_2026-12-25_0.025" / "analysis.py")
H5 = Path("/work/jaxsph_runs/s54/run/cadam_work/cadam_2nd-1st_d0.02_adaptive_dtTrue_courant0.3_dt0.0029493400725830988"
          "_ppe_tol0.0001.h5")
FIRST = R / "cadam_2026-12-25_0.02"
LABEL, FIRST_LABEL = "defaults (both pair guards)", "2nd-1st d0 = 0.02 m"
SA = "speed_accuracy/cadam_2nd-1st_d0.02_adaptive_fast_dambreak{tag}.json"
POINTS = {
    "first member, neither guard": R / "cadam_2026-12-25_0.02" / SA.format(tag=""),
    "second member (dt 0.0028), pair share": R / "cadam_2026-12-25_pair_share" / SA.format(tag="_dt0.0028_max_pair_share1.0"),
    "defaults: pair share + min_pair_distance 0.5 (8af5fc9)": HERE / SA.format(tag=""),
    # 0.05 m: the close-pair run (cadam_2026-12-25_close_pair) and a second member on the defaults
    "0.05 m, pair share + min_pair_distance 0.5 (cfbeebc)": R / "cadam_2026-12-25_close_pair" /
    SA.replace("d0.02", "d0.05").format(tag="_min_pair_distance0.5"),
    "0.05 m, defaults, second member (bound 0.0070 s, 8af5fc9)": HERE / SA.replace("d0.02", "d0.05").format(tag="_dt0.007"),
}



def windows():
    """gauges_0.02.png and windows.json from the run's HDF5, the first member's from its windows.json."""
    data = a025.scenes.cadam_data()
    g = a025.io.read_gauges(str(H5))
    a025.cadam.gauge_figure(plt, data, [(dict(label=LABEL), g)], HERE / "gauges_0.02.png",
                            lambda m: f"2nd-1st, FAST_DAMBREAK, d0 = 0.02 m, {m['label']}")
    first = json.loads((FIRST / "windows.json").read_text())
    fw = a025.first_water(data, {LABEL: g})
    out = dict(command="python " + str(Path(__file__).relative_to(R.parent.parent)), run=str(H5),
               first_water={str(f): {n: {**v, FIRST_LABEL: first["first_water"][str(f)][n][FIRST_LABEL]}
                                     for n, v in rows.items()} for f, rows in fw.items()},
               g4_bore=a025.g4_bore(data, {LABEL: g}) | {FIRST_LABEL: first["g4_bore"][FIRST_LABEL]},
               windows={LABEL: a025.windows(data, g), FIRST_LABEL: first["gauges"]["2nd-1st"]})
    (HERE / "windows.json").write_text(json.dumps(out, indent=1))
    print("G4 bore:", out["g4_bore"])


if __name__ == "__main__":
    _close_pair.compare(POINTS, HERE)
    if H5.exists():
        windows()
