"""The step with its pairs compacted to the kernel support (``Config.support_slots``) against all
of the list's slots and against the former rule, side by side.

  python benchmarks/support_slots.py [--steps 5] [--rounds 3] [--small]

jax-md allocates a list with 1.25 x its fullest row, and the driver grows it 1.5x on every
overflow (a dam break's collapsing column overflows within the first 0.1 s): every slot past a
row's pairs inside 2h carries zeros through the operator set-up, every stencil and every PPE
matvec. ``support_slots`` = 0 (the default) keeps each row's pairs inside 2h in 1.25 x a lattice
particle's pairs (25 slots at h = 1.2 d0, ``operators.lattice_support_slots``) whatever the list's
K; until 2026-12-21 the default was 0.75 x K, never fewer than 25 (variant "0.75 K", given here as
that many slots). Variants, for each scene, each a chunk of ``--steps`` steps from the scene's
initial state, timed ``--rounds`` times in turn in one process (the order reversed every other
round): the fresh list (K from jax-md) with every slot and compacted; a list grown 1.5x (what one
overflow leaves) with every slot, with 0.75 K slots and compacted. Scenes: PySPH's dam break
(d0 = 1 cm, 23,618 particles, the speed target's scene), the CADAM flume (d0 = 0.1 m), the paper's
tank (d0 = 0.5 cm, R = 6 cm). Reports ms per step (best and median chunk) and the largest pressure
difference against the fresh list's full run, relative to the largest pressure. Writes
results/support_slots.json.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402

from common import write  # noqa: E402

EVERY = 10**9  # support_slots at or above the list's slots: the whole list, uncompacted
VARIANTS = {"fresh list, every slot": ("every", 1.0), "fresh list, compacted": ("support", 1.0),
            "grown 1.5x, every slot": ("every", 1.5), "grown 1.5x, 0.75 K": ("0.75 K", 1.5),
            "grown 1.5x, compacted": ("support", 1.5)}
SMALL = ("fresh list, every slot", "grown 1.5x, compacted")  # the suite's smoke run


def former(k: int, slots: int, h_over_d0: float) -> int:
    """``operators.support_slots`` as it was before 2026-12-21: 0.75 x the list's K slots, never
    fewer than the lattice floor (``slots`` > 0: that many), at most K."""
    from jaxsph import operators as op

    return min(k, slots) if slots > 0 else min(k, max(math.ceil(0.75 * k), op.lattice_support_slots(h_over_d0)))


def slots_for(rule: str, k: int, h_over_d0: float) -> int:
    """Config.support_slots of a variant's ``rule`` for a K-slot list (the former rule: ``former``)."""
    if rule == "0.75 K":
        return former(k, 0, h_over_d0)
    return {"every": EVERY, "support": 0}[rule]


def main():
    import jax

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
        for variant, (rule, grow) in variants.items():
            search = solver.search_for(sc.config)
            nb = _allocate(search, sc.state)
            nb = _allocate(search, sc.state, capacity=int(np.ceil(grow * nb.idx.shape[1]))) if grow != 1 else nb
            config = dataclasses.replace(sc.config, support_slots=slots_for(rule, nb.idx.shape[1], sc.config.h_over_d0))
            t0 = time.perf_counter()
            (s, _), info = jax.block_until_ready(solver.simulate_jit(config, sc.params, sc.state, nb, args.steps))
            cases[variant] = dict(config=config, nbrs=nb, first=time.perf_counter() - t0, times=[], state=s,
                                  iterations=float(np.mean(np.asarray(info["ppe_iterations"]))))
        for r in range(args.rounds):
            for c in (list(cases.values()) if r % 2 == 0 else list(cases.values())[::-1]):
                t0 = time.perf_counter()
                jax.block_until_ready(solver.simulate_jit(c["config"], sc.params, sc.state, c["nbrs"], args.steps))
                c["times"].append(time.perf_counter() - t0)
        p_ref = np.asarray(cases["fresh list, every slot"]["state"].p)
        out = {}
        for variant, c in cases.items():
            k = c["nbrs"].idx.shape[1]
            out[variant] = dict(list_slots=k, pair_slots=solver.pair_slots(c["config"], c["nbrs"]) or k,
                                ms_per_step=1e3 * min(c["times"]) / args.steps,
                                ms_per_step_median=1e3 * float(np.median(c["times"])) / args.steps, chunk_s=c["times"],
                                compile_and_first_s=c["first"], ppe_iterations_mean=c["iterations"],
                                status=int(c["state"].status),
                                p_difference=float(np.max(np.abs(np.asarray(c["state"].p) - p_ref)) / np.max(np.abs(p_ref))))
        ms = {v: o["ms_per_step"] for v, o in out.items()}
        row = dict(scene=name, particles=int(sc.state.xi.size), variants=out)
        if not args.small:
            row.update(fresh_compacted_ratio=ms["fresh list, compacted"] / ms["fresh list, every slot"],
                       grown_full_ratio=ms["grown 1.5x, every slot"] / ms["fresh list, every slot"],
                       grown_compacted_ratio=ms["grown 1.5x, compacted"] / ms["grown 1.5x, every slot"],
                       grown_compacted_over_former=ms["grown 1.5x, compacted"] / ms["grown 1.5x, 0.75 K"])
        print(name, {v: (o["list_slots"], o["pair_slots"], round(o["ms_per_step"], 1), f"{o['p_difference']:.1e}")
                     for v, o in out.items()}, flush=True)
        rows.append(row)
    print(write("support_slots" + ("_small" if args.small else ""), dict(steps=args.steps, rounds=args.rounds, rows=rows),
                *([args.results] if args.results else [])))


if __name__ == "__main__":
    main()
