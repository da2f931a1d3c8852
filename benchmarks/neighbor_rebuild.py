"""The neighbor-list rebuild packed with one flat scatter (``Config.neighbor_build = "packed"``,
``neighbors.pack``) against jax-md's own Dense rebuild ("jax-md"), side by side.

  python benchmarks/neighbor_rebuild.py [--steps 15] [--rounds 3] [--small]

A Verlet list is rebuilt when a particle has moved half the skin (0.3 d0): in a dam break that is
most steps. Both builds take jax-md's cell list and the same candidates (3 x 3 cells); jax-md packs
the pairs with a (row, rank) scatter over a (N, 9 x cell capacity) table after a second distance
pass, "packed" with one flat int32 scatter. For each scene, from a developed state (``develop``
steps from rest, each scene's own step): the rebuild alone (best of 5; the lists must be equal
element for element) and a chunk of ``--steps`` steps with each build, timed ``--rounds`` times in
turn in one process (the order alternating), with the last pressure difference. Scenes: PySPH's dam break (d0 = 1 cm, the
speed target's scene), the CADAM flume (d0 = 0.1 m), the paper's tank (d0 = 0.5 cm, R = 6 cm: still
water, rebuilds are rare). Writes results/neighbor_rebuild.json.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import timeit, write  # noqa: E402

BUILDS = ("packed", "jax-md")


def main(argv=None):
    import jax
    import numpy as np

    import pysph_compare
    from jaxsph import scenes, solver
    from jaxsph.driver import _allocate, _rebuild_jit

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=15)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--small", action="store_true", help="the suite's smoke size")
    ap.add_argument("--results", type=Path, default=None)
    ap.add_argument("--only", default="", help="only the scenes whose name contains this")
    args = ap.parse_args(argv)
    if args.small:
        makers = {"PySPH dam break d0=5 cm": (lambda: pysph_compare.scene(0.05, 5e-3, "jacobi"), 20)}
    else:
        makers = {"PySPH dam break d0=1 cm": (lambda: pysph_compare.scene(0.01, 1e-3, "multigrid"), 60),
                  "CADAM d0=0.1 m": (lambda: scenes.cadam_bump(d0=0.1), 300),
                  "hydrostatic d0=0.5 cm R=6": (lambda: scenes.hydrostatic(rsin=6.0, d0=0.5), 20)}
    rows = []
    for name, (make, develop) in [(k, v) for k, v in makers.items() if args.only in k]:
        sc = make()
        search = solver.search_for(sc.config)
        nb = _allocate(search, sc.state)
        nb = _allocate(search, sc.state, capacity=int(np.ceil(1.5 * nb.idx.shape[1])))
        (s, _), _ = solver.simulate_jit(solver.size_multigrid(sc.config, sc.state, nb), sc.params, sc.state, nb, develop)
        if int(s.status):
            raise RuntimeError(f"{name}: developing the state stopped (status {int(s.status)})")
        cases, lists = {}, {}
        for build in BUILDS:
            config = dataclasses.replace(sc.config, neighbor_build=build)
            se = solver.search_for(config)
            nb = _allocate(se, s)
            nb = _allocate(se, s, capacity=int(np.ceil(1.3 * nb.idx.shape[1])))  # room for the chunk
            config = solver.size_multigrid(config, s, nb)
            rebuilt = _rebuild_jit(se, s, nb)
            lists[build] = np.asarray(rebuilt.idx)
            t_rebuild = timeit(_rebuild_jit, se, s, nb)[1]
            t0 = time.perf_counter()
            (s1, _), info = jax.block_until_ready(solver.simulate_jit(config, sc.params, s, nb, args.steps))
            cases[build] = dict(config=config, nbrs=nb, first=time.perf_counter() - t0, times=[], state=s1,
                                rebuild_ms=1e3 * t_rebuild, iterations=float(np.mean(np.asarray(info["ppe_iterations"]))))
        for r in range(args.rounds):  # ABBA: the order alternates (the first of a pair ran faster here)
            for c in list(cases.values())[::(-1) ** r]:
                t0 = time.perf_counter()
                jax.block_until_ready(solver.simulate_jit(c["config"], sc.params, s, c["nbrs"], args.steps))
                c["times"].append(time.perf_counter() - t0)
        p = {b: np.asarray(c["state"].p) for b, c in cases.items()}
        out = {b: dict(ms_per_step=1e3 * min(c["times"]) / args.steps, chunk_s=c["times"], rebuild_ms=c["rebuild_ms"],
                       compile_and_first_s=c["first"], ppe_iterations_mean=c["iterations"],
                       status=int(c["state"].status)) for b, c in cases.items()}
        row = dict(scene=name, particles=int(s.xi.size), t=float(s.t), slots=int(cases["packed"]["nbrs"].idx.shape[1]),
                   same_list=bool(np.array_equal(lists["jax-md"], lists["packed"])),
                   p_difference=float(np.max(np.abs(p["packed"] - p["jax-md"])) / np.max(np.abs(p["jax-md"]))),
                   rebuild_ratio=out["packed"]["rebuild_ms"] / out["jax-md"]["rebuild_ms"],
                   step_ratio=out["packed"]["ms_per_step"] / out["jax-md"]["ms_per_step"], builds=out)
        print(name, {b: (round(o["rebuild_ms"], 1), round(o["ms_per_step"], 1)) for b, o in out.items()},
              f"same list {row['same_list']}, p difference {row['p_difference']:.1e}, "
              f"rebuild {row['rebuild_ratio']:.2f}x, step {row['step_ratio']:.2f}x", flush=True)
        rows.append(row)
    print(write("neighbor_rebuild" + ("_small" if args.small else ""), dict(steps=args.steps, rounds=args.rounds, rows=rows),
                *([args.results] if args.results else [])))
    return rows


if __name__ == "__main__":
    main()
