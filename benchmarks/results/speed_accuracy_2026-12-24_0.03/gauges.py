"""CADAM gauge records of 2nd-1st with FAST_DAMBREAK at d0 = 0.0375 and 0.03 m against the data, and G10's
error by time window. Reads the runs' HDF5 files (not committed; paths below).
python benchmarks/results/speed_accuracy_2026-12-24_0.03/gauges.py"""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))
import cadam  # noqa: E402
from jaxsph import io, scenes  # noqa: E402

RUNS = {0.0375: "/work/jaxsph_runs/s40/cadam_work/cadam_2nd-1st_d0.0375_adaptive_dtTrue_courant0.3_dt0.00553001263609331_headroom3.0_ppe_tol0.0001.h5",
        0.03: "/work/jaxsph_runs/s41/cadam_work/cadam_2nd-1st_d0.03_adaptive_dtTrue_courant0.3_dt0.004424010108874648_ppe_tol0.0001.h5"}
data = scenes.cadam_data()
runs = [({"d0": d0}, io.read_gauges(h5)) for d0, h5 in RUNS.items()]
cadam.gauge_figure(plt, data, runs, HERE / "gauges.png", lambda m: f"2nd-1st, FAST_DAMBREAK, d0 = {m['d0']:g} m")
windows = [(0, 5), (5, 10), (10, 20), (20, 30), (30, 40)]
out = {}
for meta, g in runs:
    ref = data["G10"]
    sim = np.interp(ref["t"], g["G10"]["t"], g["G10"]["depth"])
    err = (sim - ref["depth"]) / cadam.H0
    out[meta["d0"]] = {f"{a}-{b} s": float(np.sqrt(np.mean(err[(ref["t"] >= a) & (ref["t"] < b)] ** 2))) for a, b in windows}
    print(meta["d0"], {k: round(v, 3) for k, v in out[meta["d0"]].items()})
(HERE / "gauges.json").write_text(json.dumps(dict(g10_rms_by_window=out, runs=RUNS), indent=1))
