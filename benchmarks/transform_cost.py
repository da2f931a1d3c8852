"""Step cost of the coordinate transformation on the CADAM flume (h != 0 only over the bump).

  python benchmarks/transform_cost.py [--d0 0.1] [--steps 50] [--repeats 3]

Times the same chunk of steps with the transformation applied everywhere (the default: where
h = 0 it reduces to the identity, J = I and c_trans = the plain Laplacian) and compiled out
(transform=False: what a flat bed costs; over the bump it would be wrong). The difference bounds
what restricting the transformation to the bump columns could save. The two are timed
alternately in one process. Writes results/transform_cost.json.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import RESULTS, alternate, write  # noqa: E402
from jaxsph import scenes  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--d0", type=float, default=0.1)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    base = scenes.cadam_bump(d0=args.d0)
    variants = {("applied_everywhere" if t else "compiled_out"):
                base._replace(config=dataclasses.replace(base.config, transform=t)) for t in (True, False)}
    row = alternate(variants, args.steps, args.repeats)
    n = int(base.state.xi.size)
    row["ratio"] = row["applied_everywhere"]["ms_per_step"] / row["compiled_out"]["ms_per_step"]
    print(row)
    print(write(f"transform_cost_d{args.d0:g}", {"d0": args.d0, "particles": n, "steps": args.steps, **row}, args.results))


if __name__ == "__main__":
    main()
