import sys, json, time, os, subprocess, re
sys.path.insert(0, "benchmarks")
from pathlib import Path
import pysph_compare as pc
py = Path("benchmarks/.pysph-env/bin/python")
work = Path("/tmp/sisph_probe")
def run(tf, extra=()):
    cmd = [str(py), str(work / "driver.py"), "--scheme", "sisph", "--openmp", "--dx", "0.01", "--tf", str(tf),
           "-d", str(work / f"x_tf{tf:g}{''.join(extra)}"), "--disable-output", "-q", *extra]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="2"))
    w = time.perf_counter() - t0
    ok = r.returncode == 0
    steps = re.search(r"^ITERATIONS (\d+)", r.stdout, re.M)
    print(tf, extra, "ok" if ok else "FAILED " + r.stderr[-150:].replace("\n", " "), f"{w:.1f} s", steps.group(1) if steps else "", flush=True)
for tf in (0.3, 0.35, 0.4, 0.45):
    run(tf)
run(0.5, ("--timestep", "0.00026"))
