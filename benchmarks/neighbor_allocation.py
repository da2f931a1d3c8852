"""Neighbor-list allocation: jaxsph's (``NeighborSearch.allocate``, two jitted programs) against
jax-md's own (its operations run one by one, each compiled on first use), each in a fresh process.

  python benchmarks/neighbor_allocation.py [--rounds 2] [--small]

Every run, the driver allocates a list at the start and after each overflow, and so does every
benchmark and most tests; in a fresh process the allocation is mostly compilation. A child
(``--child``, the compilation cache off) builds its scene, then times the first allocation at the
scene's initial state and a second at the same positions (the compiled programs reused) with one
method; jax-md's is preceded by the box check and shift that jaxsph's allocation did before. The
parent runs the methods in turn (reversed every other round) and checks that both give the same
list (a digest of idx and the capacities). Scenes: PySPH's dam break (d0 = 1 cm), the paper's
tank (d0 = 0.5 cm, R = 6 cm), CADAM (d0 = 0.05 m). Writes results/neighbor_allocation.json.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write  # noqa: E402

METHODS = ("jaxsph", "jax-md")


def scenes(small: bool):
    import pysph_compare
    from jaxsph import scenes as sc

    if small:
        return {"PySPH dam break d0=5 cm": lambda: pysph_compare.scene(0.05, 5e-3, "multigrid")}
    return {"PySPH dam break d0=1 cm": lambda: pysph_compare.scene(0.01, 1e-3, "multigrid"),
            "hydrostatic d0=0.5 cm R=6": lambda: sc.hydrostatic(rsin=6.0, d0=0.5),
            "CADAM d0=0.05 m": lambda: sc.cadam_bump(d0=0.05)}


def child(name: str, method: str, small: bool) -> dict:
    import hashlib
    import time

    import jax
    import jax.numpy as jnp
    import numpy as np

    from jaxsph import solver

    sc = scenes(small)[name]()
    search = solver.search_for(sc.config).grid  # the flumes' and tanks' searches are in (xi, zeta)
    x, y = sc.state.xi, sc.state.zeta
    jax.block_until_ready((x, y))

    def jax_md(x, y):  # jaxsph's allocation before: the box check and shift, then jax-md's
        if bool(jnp.any(search.outside(x, y))):
            raise ValueError("outside the box")
        return search.fns.allocate(search._shifted(x, y))

    allocate = search.allocate if method == "jaxsph" else jax_md
    times = []
    for _ in range(2):
        t0 = time.perf_counter()
        nb = jax.block_until_ready(allocate(x, y))
        times.append(time.perf_counter() - t0)
    idx = np.asarray(nb.idx)
    return dict(particles=int(x.size), first_s=times[0], again_s=times[1], shape=list(idx.shape),
                cell_capacity=nb.cell_list_capacity, max_occupancy=nb.max_occupancy, error=int(nb.error.code),
                digest=hashlib.sha1(idx.tobytes()).hexdigest())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--small", action="store_true", help="the suite's smoke size")
    ap.add_argument("--child", nargs=2, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--results", type=Path, default=None)
    args = ap.parse_args(argv)
    if args.child:
        print("RESULT " + json.dumps(child(*args.child, args.small)))
        return None
    env = {k: v for k, v in os.environ.items() if k != "JAX_COMPILATION_CACHE_DIR"}
    rows = []
    for name in scenes(args.small):
        runs = {m: [] for m in METHODS}
        for r in range(args.rounds):
            for method in METHODS[::(-1) ** r]:
                cmd = [sys.executable, __file__, "--child", name, method] + (["--small"] if args.small else [])
                p = subprocess.run(cmd, capture_output=True, text=True, env=env)
                if p.returncode != 0:
                    raise RuntimeError(f"{name}, {method}: {p.stderr[-2000:]}")
                runs[method].append(json.loads(p.stdout.split("RESULT ", 1)[1]))
                print(name, method, json.dumps(runs[method][-1]), flush=True)
        keys = ("shape", "cell_capacity", "max_occupancy", "error", "digest")
        same = all({k: o[k] for k in keys} == {k: runs["jaxsph"][0][k] for k in keys} for v in runs.values() for o in v)
        best = {m: min(o["first_s"] for o in v) for m, v in runs.items()}
        row = dict(scene=name, particles=runs["jaxsph"][0]["particles"], runs=runs, same_list=same,
                   first_ratio=best["jaxsph"] / best["jax-md"])
        print(name, f"first allocation jaxsph / jax-md {row['first_ratio']:.2f}x, same list: {same}")
        rows.append(row)
    print(write("neighbor_allocation" + ("_small" if args.small else ""), dict(rounds=args.rounds, rows=rows),
                *([args.results] if args.results else [])))
    return rows


if __name__ == "__main__":
    main()
