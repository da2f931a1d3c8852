import sys, json, time
sys.path.insert(0, "benchmarks")
from pathlib import Path
import pysph_compare as pc
py = Path("benchmarks/.pysph-env/bin/python")
work = Path("/tmp/sisph_probe")
for tf in (0.15, 0.2, 0.25):
    try:
        r = pc.run_pysph(py, "sisph", 0.01, tf, work)
        print("default dt", tf, json.dumps(r), flush=True)
    except RuntimeError as e:
        print("default dt", tf, "FAILED", str(e)[-200:], flush=True)
