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
import time
from pathlib import Path

import jax

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import RESULTS, write  # noqa: E402
from jaxsph import scenes, solver  # noqa: E402
from jaxsph.driver import _allocate  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--d0", type=float, default=0.1)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    cases = {}
    for transform in (True, False):
        sc = scenes.cadam_bump(d0=args.d0)
        sc = sc._replace(config=dataclasses.replace(sc.config, transform=transform))
        nb = _allocate(solver.search_for(sc.config), sc.state)
        t0 = time.perf_counter()
        jax.block_until_ready(solver.simulate_jit(sc.config, sc.params, sc.state, nb, args.steps))
        cases[transform] = dict(scene=sc, nbrs=nb, compile_and_first_s=time.perf_counter() - t0, times=[])
    for _ in range(args.repeats):
        for transform, c in cases.items():
            sc = c["scene"]
            t0 = time.perf_counter()
            jax.block_until_ready(solver.simulate_jit(sc.config, sc.params, sc.state, c["nbrs"], args.steps))
            c["times"].append(time.perf_counter() - t0)
    n = int(cases[True]["scene"].state.xi.size)
    row = {("applied_everywhere" if t else "compiled_out"):
           dict(ms_per_step=1e3 * min(c["times"]) / args.steps, us_per_particle_step=1e6 * min(c["times"]) / args.steps / n,
                compile_and_first_s=c["compile_and_first_s"]) for t, c in cases.items()}
    row["ratio"] = row["applied_everywhere"]["ms_per_step"] / row["compiled_out"]["ms_per_step"]
    print(row)
    print(write(f"transform_cost_d{args.d0:g}", {"d0": args.d0, "particles": n, "steps": args.steps, **row}, args.results))


if __name__ == "__main__":
    main()
