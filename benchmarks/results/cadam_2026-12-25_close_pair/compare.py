"""The close-pair guard's runs (run.sh: min_pair_distance = 0.5 on the dam breaks' defaults) against
the runs without it: at 0.03 m the run with only the pair-share guard (stopped at 14.87 s,
cadam_2026-12-25_guard_0.03) and the one with neither (speed_accuracy_2026-12-24_0.03, code c5470a7);
at 0.05 m the pair-share run (cadam_2026-12-25_pair_share) and the one with neither (the eddy runs'
C_s = 0 point, code 6263007). Reads the committed points; writes compare.json.
python benchmarks/results/cadam_2026-12-25_close_pair/compare.py"""
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
R = HERE.parent
SA = "speed_accuracy/cadam_2nd-1st_d{d}_adaptive_fast_dambreak{tag}.json"
POINTS = {
    "0.03 m, neither guard (c5470a7)": R / "speed_accuracy_2026-12-24_0.03" / SA.format(d="0.03", tag=""),
    "0.03 m, pair share (49edc32)": R / "cadam_2026-12-25_guard_0.03" / SA.format(d="0.03", tag=""),
    "0.03 m, pair share + min_pair_distance 0.5 (cfbeebc)": HERE / SA.format(d="0.03", tag="_min_pair_distance0.5"),
    "0.05 m, neither guard (6263007)": R / "cadam_2026-12-25_eddy" / SA.format(d="0.05", tag="_eddy_viscosity0.0"),
    "0.05 m, pair share": R / "cadam_2026-12-25_pair_share" / SA.format(d="0.05", tag="_max_pair_share1.0"),
    "0.05 m, pair share + min_pair_distance 0.5 (cfbeebc)": HERE / SA.format(d="0.05", tag="_min_pair_distance0.5"),
}


def compare(points, here):
    """Print each point's records and write here/compare.json; points: {label: path of a point JSON}."""
    out = {}
    for label, path in points.items():
        if not path.exists():
            print(f"{label}: no point ({path.name})")
            continue
        p = json.loads(path.read_text())
        out[label] = dict(point=str(path.relative_to(R)), t_reached=p["t_reached"], steps=p["steps"], wall_s=p["wall_s"],
                          stable=p["stable"], mean=p["error"],
                          gauges={n: dict(nrmse=v["nrmse"], first_water=v["arrival_error"]) for n, v in p["gauges"].items()})
        print(f"{label:55s} to {p['t_reached']:5.2f} s, {p['steps']} steps, {p['wall_s']:.0f} s: mean {p['error']:.3f} ",
              " ".join(f"{n} {v['nrmse']:.3f}" for n, v in p["gauges"].items()), " first water",
              " / ".join(f"{100 * v['arrival_error']:+.0f}" for v in p["gauges"].values()), "%")
    script = Path(here) / "compare.py"
    (Path(here) / "compare.json").write_text(json.dumps(dict(command="python " + str(script.relative_to(R.parent.parent)),
                                                             points=out), indent=1))


def main():
    compare(POINTS, HERE)

if __name__ == "__main__":
    main()
