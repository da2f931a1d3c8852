"""The 0.02 m CADAM run on the dam breaks' defaults with both pair guards (run.sh, code 8af5fc9) against
the two earlier 0.02 m members: the first (bound 0.00295 s, neither guard; cadam_2026-12-25_0.02) and
the second (bound 0.0028 s, pair-share guard; cadam_2026-12-25_pair_share). Reads the committed
points (with cadam_2026-12-25_close_pair/compare.py's `compare`); writes compare.json.
python benchmarks/results/cadam_2026-12-25_defaults_0.02/compare.py"""
import importlib.util
from pathlib import Path

HERE = Path(__file__).resolve().parent
R = HERE.parent
_spec = importlib.util.spec_from_file_location("close_pair_compare", R / "cadam_2026-12-25_close_pair" / "compare.py")
_close_pair = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_close_pair)
SA = "speed_accuracy/cadam_2nd-1st_d0.02_adaptive_fast_dambreak{tag}.json"
POINTS = {
    "first member, neither guard": R / "cadam_2026-12-25_0.02" / SA.format(tag=""),
    "second member (dt 0.0028), pair share": R / "cadam_2026-12-25_pair_share" / SA.format(tag="_dt0.0028_max_pair_share1.0"),
    "defaults: pair share + min_pair_distance 0.5 (8af5fc9)": HERE / SA.format(tag=""),
}

if __name__ == "__main__":
    _close_pair.compare(POINTS, HERE)
