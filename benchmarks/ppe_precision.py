"""The PPE solve in float64 and as float32 solves inside float64 iterative refinement
(``Config.ppe_precision``), side by side.

  python benchmarks/ppe_precision.py [--steps 10] [--rounds 3] [--small] [--only NAME]

For each scene, from a developed state (``develop`` steps from rest): the PPE of the next step
captured and solved by each precision (the scene's own preconditioner, warm start from the last
pressure and cold start from zero: iterations, float64 true residual, best of ``--rounds`` solve
times, the precisions in turn), then a chunk of ``--steps`` steps with each precision, timed
``--rounds`` times in turn (order alternating; the best and the median), with the pressure difference at its end against
float64. Scenes: PySPH's dam break (d0 = 1 cm, the speed target's scene), the paper's tank
(d0 = 0.5 cm, R = 6 cm, the full validation case), the CADAM flume (d0 = 0.05 m). Writes
results/ppe_precision.json.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import developed, write  # noqa: E402

PRECISIONS = ("float64", "refined")


def main(argv=None):
    import jax
    import jax.numpy as jnp
    import numpy as np

    import pysph_compare
    from jaxsph import scenes, solver

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--small", action="store_true", help="the suite's smoke size")
    ap.add_argument("--only", default="", help="only the scenes whose name contains this")
    ap.add_argument("--results", type=Path, default=None)
    args = ap.parse_args(argv)
    if args.small:
        makers = {"PySPH dam break d0=5 cm": (lambda: pysph_compare.scene(0.05, 5e-3, "multigrid"), 10)}
    else:
        makers = {"PySPH dam break d0=1 cm": (lambda: pysph_compare.scene(0.01, 1e-3, "multigrid"), 60),
                  "hydrostatic d0=0.5 cm R=6": (lambda: scenes.hydrostatic(rsin=6.0, d0=0.5), 20),
                  "CADAM d0=0.05 m": (lambda: scenes.cadam_bump(d0=0.05), 300)}
    rows = []
    for name, (make, develop) in [(k, v) for k, v in makers.items() if args.only in k]:
        sc = make()
        base, s, nb, _ = developed(sc, develop)
        _, info = jax.jit(lambda c, p: solver.make_step(base)(c, p, capture=True))((s, nb), sc.params)
        ppe = info["ppe"]
        configs = {p: dataclasses.replace(base, ppe_precision=p) for p in PRECISIONS}
        solves = {}
        for p, config in configs.items():
            f = jax.jit(lambda guess, solve=solver.ppe_solver(config): solve(ppe, guess, s.xi, s.zeta))
            for start, guess in (("warm", s.p), ("cold", jnp.zeros_like(s.p))):
                res, fell = jax.block_until_ready(f(guess))
                solves[p, start] = dict(fn=f, guess=guess, times=[], iterations=int(res.iterations),
                                        residual=float(res.residual), fallback=bool(fell))
        for r in range(args.rounds):
            for key in list(solves)[::(-1) ** r]:
                c = solves[key]
                t0 = time.perf_counter()
                jax.block_until_ready(c["fn"](c["guess"]))
                c["times"].append(time.perf_counter() - t0)
        chunks = {}
        for p, config in configs.items():
            t0 = time.perf_counter()
            (s1, _), inf = jax.block_until_ready(solver.simulate_jit(config, sc.params, s, nb, args.steps))
            chunks[p] = dict(first=time.perf_counter() - t0, times=[], state=s1,
                             iterations=float(np.mean(np.asarray(inf["ppe_iterations"]))),
                             residual_max=float(np.max(np.asarray(inf["ppe_residual"]))),
                             fallbacks=int(np.sum(np.asarray(inf["ppe_fallback"]))))
        for r in range(args.rounds):
            for p in list(chunks)[::(-1) ** r]:
                t0 = time.perf_counter()
                jax.block_until_ready(solver.simulate_jit(configs[p], sc.params, s, nb, args.steps))
                chunks[p]["times"].append(time.perf_counter() - t0)
        p64 = np.asarray(chunks["float64"]["state"].p)
        out = {}
        for p in PRECISIONS:
            c = chunks[p]
            out[p] = dict(
                solve={start: dict(ms=1e3 * min(solves[p, start]["times"]), iterations=solves[p, start]["iterations"],
                                   residual=solves[p, start]["residual"], fallback=solves[p, start]["fallback"])
                       for start in ("warm", "cold")},
                ms_per_step=1e3 * min(c["times"]) / args.steps,
                ms_per_step_median=1e3 * float(np.median(c["times"])) / args.steps, chunk_s=c["times"], compile_and_first_s=c["first"],
                ppe_iterations_mean=c["iterations"], ppe_residual_max=c["residual_max"], fallbacks=c["fallbacks"],
                status=int(c["state"].status),
                p_difference=float(np.max(np.abs(np.asarray(c["state"].p) - p64)) / np.max(np.abs(p64))))
        ref = out["float64"]
        for p in PRECISIONS:
            out[p]["solve_ratio_warm"] = out[p]["solve"]["warm"]["ms"] / ref["solve"]["warm"]["ms"]
            out[p]["step_ratio"] = out[p]["ms_per_step"] / ref["ms_per_step"]
        row = dict(scene=name, particles=int(s.xi.size), unknowns=int(np.sum(np.asarray(ppe.unknown))), t=float(s.t),
                   precond=base.ppe_precond, tol=base.ppe_tol, inner_tol=base.ppe_inner_tol, precisions=out)
        for p, o in out.items():
            print(name, p, f"solve warm {o['solve']['warm']['ms']:.1f} ms ({o['solve']['warm']['iterations']} it, "
                  f"{o['solve']['warm']['residual']:.1e}, {o['solve_ratio_warm']:.2f}x), cold "
                  f"{o['solve']['cold']['ms']:.1f} ms ({o['solve']['cold']['iterations']} it); step "
                  f"{o['ms_per_step']:.1f} ms ({o['step_ratio']:.2f}x, {o['ppe_iterations_mean']:.1f} it, "
                  f"max residual {o['ppe_residual_max']:.1e}, p difference {o['p_difference']:.1e})", flush=True)
        rows.append(row)
    print(write("ppe_precision" + ("_small" if args.small else ""), dict(steps=args.steps, rounds=args.rounds, rows=rows),
                *([args.results] if args.results else [])))
    return rows


if __name__ == "__main__":
    main()
