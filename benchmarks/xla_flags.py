"""XLA's YNN fusions on the CPU on and off (``jaxsph._xla``), side by side.

  python benchmarks/xla_flags.py [--rounds 2] [--steps 10] [--small] [--only NAME]

The option is process-wide and read when JAX starts, so each measurement is a fresh process
(``--child``), the two settings in turn (ABBA over the rounds). A child develops its scene from
rest (``develop`` steps), then times the scene's step (best and median of 5 chunks of ``--steps``
steps, the PPE's iterations) and, separately, best of 5: the operator set-up (pairs, corrected
gradient, SPH(2), transformed Laplacian), the PPE solve of the next step's system, and the
neighbor rebuild. Scenes: PySPH's dam break (d0 = 1 cm, the speed target's scene), the paper's
tank (d0 = 0.5 cm, R = 6 cm), the CADAM flume (d0 = 0.05 m). Writes results/xla_flags.json.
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

SETTINGS = {"ynn off (jaxsph's default)": {}, "ynn on": {"JAXSPH_XLA_YNN": "on"}}


def scenes(small: bool):
    import pysph_compare
    from jaxsph import scenes as sc

    if small:
        return {"PySPH dam break d0=5 cm": (lambda: pysph_compare.scene(0.05, 5e-3, "multigrid"), 10)}
    return {"PySPH dam break d0=1 cm": (lambda: pysph_compare.scene(0.01, 1e-3, "multigrid"), 60),
            "hydrostatic d0=0.5 cm R=6": (lambda: sc.hydrostatic(rsin=6.0, d0=0.5), 20),
            "CADAM d0=0.05 m": (lambda: sc.cadam_bump(d0=0.05), 300)}


def child(name: str, steps: int, small: bool) -> dict:
    import time

    import jax
    import numpy as np

    from common import developed, operator_setup, timeit
    from jaxsph import _xla
    from jaxsph import solver
    from jaxsph.driver import _rebuild_jit

    make, develop = scenes(small)[name]
    sc = make()
    config, s, nb, search = developed(sc, develop)
    t0 = time.perf_counter()
    (s1, _), info = jax.block_until_ready(solver.simulate_jit(config, sc.params, s, nb, steps))
    first = time.perf_counter() - t0
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        jax.block_until_ready(solver.simulate_jit(config, sc.params, s, nb, steps))
        times.append(time.perf_counter() - t0)
    setup = operator_setup(config)
    _, cap = jax.jit(lambda c, p: solver.make_step(config)(c, p, capture=True))((s, nb), sc.params)
    solve = solver.ppe_solver(config)
    t_ppe = timeit(jax.jit(lambda g: solve(cap["ppe"], g, s.xi, s.zeta)), s.p)[1]
    t_setup = timeit(jax.jit(setup), s, nb, sc.params)[1]
    t_rebuild = timeit(_rebuild_jit, search, s, nb)[1]
    return dict(ynn_disabled=_xla.ynn_disabled(), particles=int(s.xi.size), status=int(s1.status),
                ms_per_step=1e3 * min(times) / steps, ms_per_step_median=1e3 * float(np.median(times)) / steps,
                compile_and_first_s=first, ppe_iterations_mean=float(np.mean(np.asarray(info["ppe_iterations"]))),
                split_ms=dict(operator_setup=1e3 * t_setup, ppe=1e3 * t_ppe, neighbors_rebuild=1e3 * t_rebuild))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--small", action="store_true", help="the suite's smoke size")
    ap.add_argument("--only", default="", help="only the scenes whose name contains this")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--results", type=Path, default=None)
    args = ap.parse_args(argv)
    if args.child:
        print("RESULT " + json.dumps(child(args.child, args.steps, args.small)))
        return None
    names = [n for n in scenes(args.small) if args.only in n]
    runs = {n: {k: [] for k in SETTINGS} for n in names}
    for r in range(args.rounds):
        for name in names:
            for setting in list(SETTINGS)[::(-1) ** r]:
                env = {k: v for k, v in os.environ.items() if k not in ("JAXSPH_XLA_YNN", "XLA_FLAGS")}
                cmd = [sys.executable, __file__, "--child", name, "--steps", str(args.steps)] + (["--small"] if args.small else [])
                p = subprocess.run(cmd, capture_output=True, text=True, env={**env, **SETTINGS[setting]})
                if p.returncode != 0:
                    raise RuntimeError(f"{name}, {setting}: {p.stderr[-2000:]}")
                res = json.loads(p.stdout.split("RESULT ", 1)[1])
                runs[name][setting].append(res)
                print(name, setting, json.dumps(res), flush=True)
    rows = []
    off, on = SETTINGS
    for name in names:
        best = {k: min(v, key=lambda x: x["ms_per_step"]) for k, v in runs[name].items()}
        row = dict(scene=name, particles=best[off]["particles"], runs=runs[name],
                   step_ratio=min(x["ms_per_step"] for x in runs[name][off]) / min(x["ms_per_step"] for x in runs[name][on]),
                   split_ratio={k: min(x["split_ms"][k] for x in runs[name][off]) / min(x["split_ms"][k] for x in runs[name][on])
                                for k in best[off]["split_ms"]})
        print(name, f"step off / on {row['step_ratio']:.2f}x", {k: round(v, 2) for k, v in row["split_ratio"].items()})
        rows.append(row)
    print(write("xla_flags" + ("_small" if args.small else ""), dict(rounds=args.rounds, steps=args.steps, rows=rows),
                *([args.results] if args.results else [])))
    return rows


if __name__ == "__main__":
    main()
