"""The step with the multigrid's coarse levels compacted (the code) against whole coarse grids (before).

  python benchmarks/mg_compaction.py [--steps 10] [--rounds 2] [--small]

Since 2026-12-17 every coarse level keeps only its occupied cells (``multigrid.capacities``);
before, the levels above the first covered the whole neighbor-search box. "whole" restores that by
giving every level above the first its full grid as capacity (the same operator: the extra rows are
empty). Scenes: PySPH's dam break (d0 = 1 cm, 23,618 particles, the speed target's scene) and the
CADAM flume (d0 = 0.05 m, multigrid forced), each split by ``common.step_split`` after ``--steps``
steps from rest, the two variants alternated ``--rounds`` times in one process (jax's caches
cleared between variants, so each compiles its own step). Writes results/mg_compaction.json.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import step_split, write  # noqa: E402

import jax  # noqa: E402

from jaxsph import multigrid as mg  # noqa: E402
from jaxsph import scenes  # noqa: E402

COMPACT = mg.capacities


def whole(g, n):
    """The capacities before 2026-12-17: level 1 compacted, every coarser level its whole grid."""
    return (COMPACT(g, n)[0],) + tuple(nx * nz for nx, nz in g.shapes[1:])


def main():
    import pysph_compare

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--small", action="store_true", help="the suite's smoke size")
    ap.add_argument("--results", type=Path, default=None)
    args = ap.parse_args()
    if args.small:
        cases = {"CADAM d0=0.15 m": lambda: scenes.cadam_bump(d0=0.15, ppe_precond="multigrid")}
    else:
        cases = {"PySPH dam break d0=1 cm": lambda: pysph_compare.scene(0.01, 1e-3, "multigrid"),
                 "CADAM d0=0.05 m": lambda: scenes.cadam_bump(d0=0.05, ppe_precond="multigrid")}
    rows = []
    for name, make in cases.items():
        sc = make()
        runs = {"compact": [], "whole": []}
        for _ in range(args.rounds):
            for variant, caps in (("compact", COMPACT), ("whole", whole)):
                mg.capacities = caps
                jax.clear_caches()
                try:
                    runs[variant].append(step_split(sc, args.steps))
                finally:
                    mg.capacities = COMPACT
        best = {v: min(r, key=lambda x: x["ms_per_step"]) for v, r in runs.items()}
        row = dict(scene=name, particles=best["compact"]["particles"], runs=runs,
                   ms_per_step={v: b["ms_per_step"] for v, b in best.items()},
                   ppe_ms={v: b["split_ms"]["ppe"] for v, b in best.items()},
                   ppe_iterations={v: b["ppe_iterations_mean"] for v, b in best.items()},
                   step_ratio=best["compact"]["ms_per_step"] / best["whole"]["ms_per_step"],
                   ppe_ratio=best["compact"]["split_ms"]["ppe"] / best["whole"]["split_ms"]["ppe"])
        print({k: v for k, v in row.items() if k != "runs"}, flush=True)
        rows.append(row)
    print(write("mg_compaction" + ("_small" if args.small else ""), dict(steps=args.steps, rows=rows),
                *([args.results] if args.results else [])))


if __name__ == "__main__":
    main()
