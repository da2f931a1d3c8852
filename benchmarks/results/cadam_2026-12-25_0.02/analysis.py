"""CADAM with FAST_DAMBREAK at d0 = 0.02 m (both schemes) against the coarser spacings: the 0.025 m
analysis (``cadam_2026-12-25_0.025/analysis.py``'s ``report``) with the 0.02 m points added to the
convergence chart and these runs' HDF5 files (not committed; paths below).
python benchmarks/results/cadam_2026-12-25_0.02/analysis.py [--schemes 2nd-1st]

Writes convergence.png / .json (0.15-0.02 m, both schemes), gauges.png (the 0.02 m records against
the data) and windows.json (error by time window, first water at 0.02 /
0.05 / 0.1 H0, G4's reflected bore), and records.json: the RMS difference (/ H0) between the
simulated records themselves, per gauge over 40 s, between every pair of the 0.02 and 0.025 m runs
(the two 2nd-1st members at 0.025 m against each other: the scatter of equally valid runs, for
scale)."""
import importlib.util
import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("analysis_0025", HERE.parent / "cadam_2026-12-25_0.025/analysis.py")
a025 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(a025)

RUNS = {s: Path("/work/jaxsph_runs/s49/cadam_work") / f"cadam_{s}_d0.02_adaptive_dtTrue_courant0.3_dt0.0029493400725830988_ppe_tol0.0001.h5"
        for s in ("2nd-1st", "0th-0th")}  # run.sh, run_0th-0th.sh


def record_differences(runs: dict) -> dict:
    """{"a vs b": {gauge: RMS of depth_a - depth_b over 0-40 s, on a 0.01 s grid, / H0}} for each
    pair of ``runs`` ({label: HDF5})."""
    g = {k: a025.io.read_gauges(str(h5)) for k, h5 in runs.items() if h5.exists()}
    t = np.arange(0.0, 40.0, 0.01)
    labels = list(g)
    out = {}
    for i, a in enumerate(labels):
        for b in labels[i + 1:]:
            out[f"{a} vs {b}"] = {n: float(np.sqrt(np.mean(((np.interp(t, g[a][n]["t"], g[a][n]["depth"])
                                                              - np.interp(t, g[b][n]["t"], g[b][n]["depth"])) / a025.cadam.H0) ** 2)))
                                  for n in g[a] if n in g[b]}
            print(f"{a} vs {b}:", " ".join(f"{n} {v:.3f}" for n, v in out[f"{a} vs {b}"].items()))
    return out


def points(scheme):
    fine = HERE / f"speed_accuracy/cadam_{scheme}_d0.02_adaptive_fast_dambreak.json"
    return a025.points(scheme) + ([fine] if fine.exists() else [])


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--schemes", nargs="+", default=list(RUNS), help="the 0.02 m runs to read (a run still being "
                    "written must be left out)")
    schemes = ap.parse_args().schemes
    command = "python " + str(Path(__file__).relative_to(a025.R.parent.parent)) + " --schemes " + " ".join(schemes)
    a025.report(HERE, {s: h5 for s, h5 in RUNS.items() if s in schemes}, points, "0.02", command)
    pairs = {f"{s} 0.02 m": RUNS[s] for s in schemes}
    pairs.update({f"{s} 0.025 m": h5 for s, h5 in a025.RUNS.items()})
    (HERE / "records.json").write_text(json.dumps(dict(command=command, runs={k: str(v) for k, v in pairs.items()},
                                                       rms_difference_over_H0=record_differences(pairs)), indent=1))
