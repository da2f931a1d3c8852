"""One row per run of this study: its fastest fluid particle (peak, when, the peak after 1 s, at the end),
steps, and the pressure L2 of its validate JSON. usage: summary.py RUNS_DIR -> RUNS_DIR/summary.json + stdout."""
import glob, json, os, sys
import numpy as np
from jaxsph import io

runs = sys.argv[1]
rows = []
for h5 in sorted(glob.glob(os.path.join(runs, "work", "*.h5"))):
    d = io.read_diagnostics(h5)
    t, v = np.asarray(d["t"]), np.asarray(d["max_speed"])
    if t.size == 0:  # started, no chunk written yet
        continue
    late = t > 1.0
    name = os.path.basename(h5)[:-3]
    res = glob.glob(os.path.join(runs, "results", "hydrostatic", f"validate_{name}.json"))
    l2 = json.load(open(res[0])).get("l2") if res else None
    rows.append(dict(run=name, steps=int(t.size), t_end=float(t[-1]), peak_cm_s=float(v.max()), peak_t=float(t[np.argmax(v)]),
                     peak_after_1s=float(v[late].max()) if late.any() else None,
                     peak_after_1s_t=float(t[late][np.argmax(v[late])]) if late.any() else None,
                     end_cm_s=float(v[-1]), l2=l2))
    r = rows[-1]
    print(f"{name}: {r['steps']} steps to {r['t_end']:.2f} s, peak {r['peak_cm_s']:.3f} cm/s at {r['peak_t']:.2f} s, "
          f"after 1 s {r['peak_after_1s']} at {r['peak_after_1s_t']}, end {r['end_cm_s']:.3f}, L2 {l2}")
json.dump(rows, open(os.path.join(runs, "summary.json"), "w"), indent=1)
