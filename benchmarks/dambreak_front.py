"""The dry-bed dam-break front in the paper's sill flume against 2 sqrt(g H0).

  python benchmarks/dambreak_front.py --d0 2 --t-end 1.0 [--set clamp_pressure=false ...]

Tracks, every 0.05 s: the coherent front (the furthest reservoir particle with at least 3 others
within 2 d0), the leading water (the furthest reservoir particle, spray included) and the G1
arrival (depth rising 0.02 H0), each against Ritter's 2 sqrt(g H0) with H0 the lattice
reservoir depth. Writes results/dambreak_front_<tag>.json.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).resolve().parent))
import jaxsph  # noqa: E402
from common import RESULTS, write  # noqa: E402
from jaxsph import io, scenes  # noqa: E402
from jaxsph.scenes.dambreak import SILL_GAUGES, arrival_time, front_celerity  # noqa: E402

G1 = dict(SILL_GAUGES)["G1"]


def fronts(path, d0, sill_start):
    rows = []
    for name in io.snapshot_names(path):
        s = io.read_snapshot(path, name)
        res = (s["kind"] == 0) & (s["x"] < sill_start)  # the reservoir's water, not the pool
        pts = np.c_[s["x"][res], s["y"][res]]
        crowd = np.array([len(n) for n in cKDTree(pts).query_ball_point(pts, 2.0 * d0)])
        rows.append({"t": float(s["t"]), "leading": float(pts[:, 0].max()),
                     "coherent": float(pts[crowd >= 4, 0].max())})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--d0", type=float, default=2.0)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--set", nargs="*", default=[], help="scene/config overrides KEY=VALUE (JSON values)")
    ap.add_argument("--work", type=Path, default=Path("/tmp/jaxsph_front"))
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    extra = {k: json.loads(v) for k, v in (kv.split("=", 1) for kv in args.set)}
    tag = f"d{args.d0:g}_t{args.t_end:g}" + "".join(f"_{k}{v}" for k, v in sorted(extra.items()))
    args.work.mkdir(parents=True, exist_ok=True)
    out = args.work / f"front_{tag}.h5"
    scene = scenes.dambreak_sill(d0=args.d0, output_interval=0.05, **extra)
    t0 = time.perf_counter()
    jaxsph.run(scene, t_end=args.t_end, out=out, chunk=50, progress=False)
    wall = time.perf_counter() - t0
    p = scene.parameters
    gate = p["gate"]
    h0 = args.d0 * round(p["h0"] / args.d0)  # the lattice reservoir
    c = front_celerity(p["g"], h0)
    rows = fronts(out, args.d0, p["sill"][0])
    for r in rows:
        r["ritter"] = gate + c * r["t"]
    g1 = io.read_gauges(out)["G1"]
    arrival = arrival_time(g1["t"], g1["depth"], 0.02 * h0)
    result = {"d0": args.d0, "t_end": args.t_end, "overrides": extra, "h0_lattice": h0, "celerity": c,
              "wall_s": wall, "particles": int(scene.state.xi.size), "g1_arrival": arrival,
              "g1_ritter": (G1 - gate) / c, "fronts": rows}
    write(f"dambreak_front_{tag}", result, args.results)
    last = rows[-1]
    print(f"d0 = {args.d0} cm, t = {last['t']:.2f} s: coherent front advance "
          f"{(last['coherent'] - gate) / (c * last['t']):.2f}, leading water "
          f"{(last['leading'] - gate) / (c * last['t']):.2f} of Ritter's; G1 arrival {arrival:.3f} s "
          f"(Ritter {(G1 - gate) / c:.3f} s); {wall:.0f} s wall")
    return 0


if __name__ == "__main__":
    sys.exit(main())
