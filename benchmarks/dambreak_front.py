"""The dry-bed dam-break front in the paper's sill flume against 2 sqrt(g H0).

  python benchmarks/dambreak_front.py --d0 2 --t-end 1.0 [--set clamp_pressure=false ...] [--chunks 50 100 ...]

Tracks, every 0.05 s: the coherent front (the furthest reservoir particle with at least 3 others
within 2 d0), the leading water (the furthest reservoir particle, spray included) and the G1
arrival (depth rising 0.02 H0), each against Ritter's 2 sqrt(g H0) with H0 the lattice
reservoir depth, and the G1 arrival against Ritter's first d0^2 of water past G1 (the suite's
check). Several --chunks run the same scene with the neighbor list rebuilt at other steps: equally
valid runs that sample the tip's scatter (their mean and spread are reported). Writes
results/dambreak_front_<tag>.json.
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
from jaxsph.driver import SimulationError  # noqa: E402
from jaxsph.scenes.dambreak import SILL_GAUGES, arrival_time, front_celerity, ritter_volume_arrival  # noqa: E402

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
    ap.add_argument("--chunks", type=int, nargs="+", default=[50], help="chunk lengths, one run each")
    ap.add_argument("--work", type=Path, default=Path("/tmp/jaxsph_front"))
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    extra = {k: json.loads(v) for k, v in (kv.split("=", 1) for kv in args.set)}
    tag = f"d{args.d0:g}_t{args.t_end:g}" + "".join(f"_{k}{v}" for k, v in sorted(extra.items()))
    if args.chunks != [50]:
        tag += "_chunks" + "-".join(str(c) for c in args.chunks)
    args.work.mkdir(parents=True, exist_ok=True)
    scene = scenes.dambreak_sill(d0=args.d0, output_interval=0.05, **extra)
    p = scene.parameters
    gate = p["gate"]
    h0 = args.d0 * round(p["h0"] / args.d0)  # the lattice reservoir
    c = front_celerity(p["g"], h0)
    volume_arrival = ritter_volume_arrival(G1 - gate, args.d0 ** 2, p["g"], h0)
    runs = []
    for chunk in args.chunks:
        out = args.work / f"front_{tag}_c{chunk}.h5"
        t0 = time.perf_counter()
        try:
            jaxsph.run(scene, t_end=args.t_end, out=out, chunk=chunk, progress=False)
            diagnosis = "ok"
        except SimulationError as e:  # the record up to the last good state still counts
            diagnosis = str(e)
        wall = time.perf_counter() - t0
        rows = fronts(out, args.d0, p["sill"][0])
        for r in rows:
            r["ritter"] = gate + c * r["t"]
        g1 = io.read_gauges(out)["G1"]
        arrival = arrival_time(g1["t"], g1["depth"], 0.02 * h0)
        runs.append({"chunk": chunk, "wall_s": wall, "g1_arrival": arrival, "diagnosis": diagnosis, "fronts": rows})
        last = rows[-1]
        print(f"d0 = {args.d0} cm, chunk {chunk}, t = {last['t']:.2f} s: coherent front advance "
              f"{(last['coherent'] - gate) / (c * last['t']):.2f}, leading water "
              f"{(last['leading'] - gate) / (c * last['t']):.2f} of Ritter's; G1 arrival {arrival:.3f} s "
              f"(Ritter's tip {(G1 - gate) / c:.3f} s, first d0^2 {volume_arrival:.3f} s); {wall:.0f} s wall; "
              f"{diagnosis[:80]}", flush=True)
    arrivals = np.array([r["g1_arrival"] for r in runs])  # NaN: not by t_end
    reached = arrivals[np.isfinite(arrivals)]
    result = {"d0": args.d0, "t_end": args.t_end, "overrides": extra, "h0_lattice": h0, "celerity": c,
              "particles": int(scene.state.xi.size), "g1_ritter": (G1 - gate) / c, "g1_ritter_volume": volume_arrival,
              "g1_arrival_mean": float(reached.mean()) if reached.size else None,
              "g1_arrival_std": float(reached.std(ddof=1)) if reached.size > 1 else None,
              "g1_reached": f"{reached.size} of {arrivals.size}",
              "g1_volume_error_mean": float(reached.mean() / volume_arrival - 1) if reached.size else None,
              "wall_s": sum(r["wall_s"] for r in runs), "runs": runs,
              # the single run's fields, as before
              "g1_arrival": runs[0]["g1_arrival"], "fronts": runs[0]["fronts"]}
    write(f"dambreak_front_{tag}", result, args.results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
