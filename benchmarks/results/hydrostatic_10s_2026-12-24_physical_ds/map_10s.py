"""The still tank's stability map over the paper's 10 s (run from this folder): 2nd-1st with STILL_WATER
at the fixed step, the paper's kernel (round in the frame) and the physical one (kernel_frame
"physical", its dynamic stabilizer measuring physical distances) at d0 = 2.5 cm, and the physical one
at d0 = 1.25 cm (R = 16-24 cm) and 1 cm (R = 20, 24 cm), each stable run annotated with its pressure L2 error averaged over the
second half (the value at 10 s alone moves with the slow sloshing of a run whose particles drift).
Reads the per-run JSON under d2.5/, d2.5_frame/, d1.25/, d1/; writes stability_10s.png."""
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from jaxsph import plotting  # noqa: E402

HERE = Path(__file__).resolve().parent
rows = []
for folder, label in (("d2.5_frame", "frame's kernel, d0 2.5"), ("d2.5", "physical kernel, d0 2.5"),
                      ("d1.25", "physical kernel, d0 1.25"), ("d1", "physical kernel, d0 1")):
    for f in sorted((HERE / folder).glob("sweep_*.json")):
        r = json.loads(f.read_text())
        rows.append(dict(scheme=label, rsin=r["rsin"], stable=r["failed_because"] is None,
                         l2=r["l2_mean_second_half"] if r["failed_because"] is None else None))
plotting.stability_map(rows, HERE / "stability_10s.png", title="still tank, 2nd-1st, STILL_WATER, fixed step, 10 s\n(L2: mean of 5-10 s)")
