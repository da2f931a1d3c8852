"""The step with its pairs compacted to the kernel support (``Config.support_slots``) against all
of the list's slots, side by side.

  python benchmarks/support_slots.py [--steps 5] [--rounds 3] [--small]

jax-md allocates a list with 1.25 x its fullest row, and the driver grows it 1.5x on every
overflow (a dam break's collapsing column overflows within the first 0.1 s): every slot past a
row's pairs inside 2h carries zeros through the operator set-up, every stencil and every PPE
matvec. ``support_slots`` = 0.75 (the default) keeps each row's pairs inside 2h in 0.75 x K slots,
never fewer than 25 (``operators.support_slots``). Variants, for each scene, each a chunk of
``--steps`` steps from the scene's initial state, timed ``--rounds`` times in turn in one process:
the fresh list (K from jax-md) with every slot and with the default; a list grown 1.5x (what one
overflow leaves) with every slot and with the default. Scenes: PySPH's dam break (d0 = 1 cm,
23,618 particles, the speed target's scene), the CADAM flume (d0 = 0.1 m), the paper's tank
(d0 = 0.5 cm, R = 6 cm). Reports ms per step (best chunk) and the largest pressure difference
against the fresh list's full run, relative to the largest pressure. Writes
results/support_slots.json.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write  # noqa: E402

VARIANTS = {"fresh list, every slot": (1.0, 1.0), "fresh list, compacted": (0.75, 1.0),
            "grown 1.5x, every slot": (1.0, 1.5), "grown 1.5x, compacted": (0.75, 1.5)}
SMALL = ("fresh list, every slot", "grown 1.5x, compacted")  # the suite's smoke run


def main():
    import jax
    import numpy as np

    import pysph_compare
    from jaxsph import scenes, solver
    from jaxsph.driver import _allocate

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--small", action="store_true", help="the suite's smoke size")
    ap.add_argument("--results", type=Path, default=None)
    args = ap.parse_args()
    if args.small:
        makers = {"hydrostatic d0=2.5 cm R=6": lambda: scenes.hydrostatic(rsin=6.0, d0=2.5)}
    else:
        makers = {"PySPH dam break d0=1 cm": lambda: pysph_compare.scene(0.01, 1e-3, "multigrid"),
                  "CADAM d0=0.1 m": lambda: scenes.cadam_bump(d0=0.1),
                  "hydrostatic d0=0.5 cm R=6": lambda: scenes.hydrostatic(rsin=6.0, d0=0.5)}
    rows = []
    for name, make in makers.items():
        sc = make()
        cases = {}
        variants = {v: VARIANTS[v] for v in SMALL} if args.small else VARIANTS
        for variant, (fraction, grow) in variants.items():
            config = dataclasses.replace(sc.config, support_slots=fraction)
            search = solver.search_for(config)
            nb = _allocate(search, sc.state)
            nb = _allocate(search, sc.state, capacity=int(np.ceil(grow * nb.idx.shape[1]))) if grow != 1 else nb
            t0 = time.perf_counter()
            (s, _), info = jax.block_until_ready(solver.simulate_jit(config, sc.params, sc.state, nb, args.steps))
            cases[variant] = dict(config=config, nbrs=nb, first=time.perf_counter() - t0, times=[], state=s,
                                  iterations=float(np.mean(np.asarray(info["ppe_iterations"]))))
        for _ in range(args.rounds):
            for c in cases.values():
                t0 = time.perf_counter()
                jax.block_until_ready(solver.simulate_jit(c["config"], sc.params, sc.state, c["nbrs"], args.steps))
                c["times"].append(time.perf_counter() - t0)
        p_ref = np.asarray(cases["fresh list, every slot"]["state"].p)
        out = {}
        for variant, c in cases.items():
            k = c["nbrs"].idx.shape[1]
            out[variant] = dict(list_slots=k, pair_slots=solver.pair_slots(c["config"], c["nbrs"]) or k,
                                ms_per_step=1e3 * min(c["times"]) / args.steps, chunk_s=c["times"],
                                compile_and_first_s=c["first"], ppe_iterations_mean=c["iterations"],
                                status=int(c["state"].status),
                                p_difference=float(np.max(np.abs(np.asarray(c["state"].p) - p_ref)) / np.max(np.abs(p_ref))))
        ms = {v: o["ms_per_step"] for v, o in out.items()}
        row = dict(scene=name, particles=int(sc.state.xi.size), variants=out)
        if not args.small:
            row.update(fresh_compacted_ratio=ms["fresh list, compacted"] / ms["fresh list, every slot"],
                       grown_full_ratio=ms["grown 1.5x, every slot"] / ms["fresh list, every slot"],
                       grown_compacted_ratio=ms["grown 1.5x, compacted"] / ms["grown 1.5x, every slot"])
        print(name, {v: (o["list_slots"], o["pair_slots"], round(o["ms_per_step"], 1), f"{o['p_difference']:.1e}")
                     for v, o in out.items()}, flush=True)
        rows.append(row)
    print(write("support_slots" + ("_small" if args.small else ""), dict(steps=args.steps, rounds=args.rounds, rows=rows),
                *([args.results] if args.results else [])))


if __name__ == "__main__":
    main()
