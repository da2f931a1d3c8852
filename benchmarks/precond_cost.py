"""Step cost with the multigrid and the Jacobi PPE preconditioner, on each kind of scene.

  python benchmarks/precond_cost.py [--steps 40] [--repeats 3] [--small]

Scenes: the hydrostatic tank (R = 6 cm, d0 = 1 cm and 0.5 cm), the paper's flume (d0 = 1 cm) and
the CADAM flume (d0 = 0.1 m), each from its initial state. Each pair is timed alternately in one
process (``common.alternate``): best chunk of ``--steps`` steps, mean PPE iterations, compile.
The flumes' neighbor-search boxes are mostly air, and the multigrid cells cover the whole box,
so there the coarse levels cost more per fluid particle. Writes results/precond_cost.json.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import RESULTS, alternate, write  # noqa: E402
from jaxsph import scenes  # noqa: E402

SCENES = {  # name: (builder, arguments); --small: the suite's smoke size
    "hydrostatic d0=1 cm": (scenes.hydrostatic, dict(rsin=6.0, d0=1.0)),
    "hydrostatic d0=0.5 cm": (scenes.hydrostatic, dict(rsin=6.0, d0=0.5)),
    "paper's flume d0=1 cm": (scenes.dambreak_sill, dict(d0=1.0)),
    "CADAM d0=0.1 m": (scenes.cadam_bump, dict(d0=0.1)),
}
SMALL = {"hydrostatic d0=2.5 cm": (scenes.hydrostatic, dict(rsin=6.0, d0=2.5))}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--small", action="store_true")
    ap.add_argument("--scenes", nargs="+", default=None, help="a subset of the scene names")
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    rows = []
    for name, (make, kw) in (SMALL if args.small else SCENES).items():
        if args.scenes and name not in args.scenes:
            continue
        pair = {p: make(**kw, ppe_precond=p) for p in ("multigrid", "jacobi")}
        r = alternate(pair, args.steps, args.repeats)
        rows.append(dict(scene=name, particles=int(pair["jacobi"].state.xi.size), **r,
                         speedup=r["jacobi"]["ms_per_step"] / r["multigrid"]["ms_per_step"]))
        print(rows[-1], flush=True)
    print(write("precond_cost" + ("_small" if args.small else ""), {"steps": args.steps, "rows": rows}, args.results))


if __name__ == "__main__":
    main()
