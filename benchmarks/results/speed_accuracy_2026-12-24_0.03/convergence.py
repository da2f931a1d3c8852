"""CADAM with FAST_DAMBREAK, both schemes: gauge nRMSE and first-water error against d0 (0.15-0.03 m),
from the committed speed-accuracy points (a missing point is skipped).
python benchmarks/results/speed_accuracy_2026-12-24_0.03/convergence.py"""
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = Path(__file__).resolve().parent
R = HERE.parent


def files(scheme):
    out = [R / "speed_accuracy_2026-12-24/speed_accuracy" / f"cadam_{scheme}_d{d}_adaptive_fast_dambreak.json"
           for d in ("0.15", "0.1", "0.075", "0.05")]
    fine = "_headroom3.0" if scheme == "2nd-1st" else ""  # the 2nd-1st run with the box of the new default
    out += [R / f"speed_accuracy_2026-12-24_finer/speed_accuracy/cadam_{scheme}_d0.0375_adaptive_fast_dambreak{fine}.json",
            HERE / f"speed_accuracy/cadam_{scheme}_d0.03_adaptive_fast_dambreak.json"]
    return [f for f in out if f.exists()]


def collect(files) -> dict:
    """{scheme: [row per point]} of the points files(scheme) lists (JSON of speed_accuracy.py)."""
    rows = {}
    for scheme in ("2nd-1st", "0th-0th"):
        rows[scheme] = []
        for f in files(scheme):
            p = json.loads(f.read_text())
            rows[scheme].append(dict(d0=p["d0"], particles=p["particles"], steps=p["steps"], wall_s=p["wall_s"], mean=p["error"],
                                     **{g: v["nrmse"] for g, v in p["gauges"].items()},
                                     **{f"{g}_arrival": v["arrival_error"] for g, v in p["gauges"].items()},
                                     file=str(f.relative_to(R))))
    return rows


def chart(rows, out: Path, command: str):
    """convergence.png and .json in ``out`` from ``collect``'s rows; prints a line per point."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for scheme, line in (("2nd-1st", "-"), ("0th-0th", "--")):
        rs = rows[scheme]
        d0 = [r["d0"] for r in rs]
        for key, colour, marker in (("mean", "k", "o"), ("G4", "C0", "s"), ("G10", "C1", "^"), ("G13", "C2", "v"), ("G20", "C3", "D")):
            a.plot(d0, [r[key] for r in rs], line + marker, color=colour, label=f"{key}, {scheme}", mfc="none" if line == "--" else colour)
            if key != "mean":
                b.plot(d0, [100 * r[f"{key}_arrival"] for r in rs], line + marker, color=colour, label=f"{key}, {scheme}",
                       mfc="none" if line == "--" else colour)
    a.axhline(0.05, color="grey", ls=":", label="target at G4, G20")
    b.axhspan(-10, 10, color="grey", alpha=0.2, label="target +-10 %")
    a.set(xscale="log", xlabel="d0 [m]", ylabel="nRMSE (depth / H0)", title="CADAM, FAST_DAMBREAK (solid 2nd-1st, dashed 0th-0th)")
    b.set(xscale="log", xlabel="d0 [m]", ylabel="first water, simulated - measured [%]", title="first water (0.02 H0)")
    for ax in (a, b):
        ax.invert_xaxis()
    a.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=120)
    plt.close(fig)
    (out / "convergence.json").write_text(json.dumps(dict(command=command, rows=rows), indent=1))
    for scheme, rs in rows.items():
        for r in rs:
            print(scheme, r["d0"], r["particles"], r["steps"], round(r["wall_s"]), round(r["mean"], 3), *(round(r[g], 3) for g in ("G4", "G10", "G13", "G20")),
                  *(f"{100 * r[g + '_arrival']:+.0f}%" for g in ("G4", "G10", "G13", "G20")))


if __name__ == "__main__":
    chart(collect(files), HERE, "python " + str(Path(__file__).relative_to(R.parent.parent)))
