"""How much the multigrid's padded coarse levels cost: the PPE solve with the levels' capacities
as the code sizes them against capacities of 1.25x the cells each level actually occupies.

  python benchmarks/mg_capacity.py [--rounds 5] [--steps 10] [--small]

``multigrid.capacities`` sizes the levels statically from the particle count alone: level 1 keeps
up to n / 2 cells (a film one cell deep), each coarser level half the one below (a parent of a
film has 2 children). Water in bulk fills a 2 d0 cell with 4 particles and a parent with 4
children, so most of those rows are padding that every V-cycle still multiplies. Here a scene's
state is advanced to ``t`` with the driver, its first PPE of the next step captured, and the solve
(multigrid-preconditioned BiCGSTAB, tolerance as configured) timed with both sets of capacities,
alternated ``--rounds`` times in one process; the iterations and the solution's difference tell
whether the tighter levels changed the preconditioner (cells past a capacity lose their coarse
correction; the answer is the same either way, the true residual is checked). Then the whole step
from that state, chunks of ``--steps`` steps (``common.alternate``), with the static bound against
the levels ``solver.size_multigrid`` gives them (what ``jaxsph.run`` does). Scenes: PySPH's dam
break (d0 = 1 cm, 23,618 particles, the speed target's scene) at 0.05 s, the paper's tank (d0 =
0.5 cm, R = 6 cm) and the CADAM flume (d0 = 0.1 m, multigrid forced) at rest. Writes
results/mg_capacity.json (``--small``: the d0 = 2.5 cm tank, the suite's smoke run).
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import alternate, write  # noqa: E402


def measure(scene, t: float, rounds: int, step_chunk: int) -> dict:
    import jax
    import numpy as np

    import jaxsph
    from jaxsph import multigrid as mg
    from jaxsph import solver
    from jaxsph.driver import _allocate

    config = scene.config
    s = jaxsph.run(scene, t, None, chunk=25, progress=False) if t > 0 else scene.state
    nb = _allocate(solver.search_for(config), s)
    _, cap = jax.jit(lambda c, p: solver.make_step(config)(c, p, capture=True))((s, nb), scene.params)
    ppe, g, n = cap["ppe"], solver.multigrid_cells(config), s.xi.shape[0]
    occupied = list(mg.occupancy(g, s.xi, s.zeta, ppe.unknown))  # the cells of the PPE's unknowns
    code, tight = mg.capacities(g, n), mg.sized(g, occupied, n)  # the coarsest level kept in both
    cases = {}
    for name, caps in (("code", code), ("occupied x 1.25", tight)):
        solve = solver.ppe_solver(dataclasses.replace(config, multigrid_capacity=caps))
        fn = jax.jit(lambda p, solve=solve: solve(ppe, p, s.xi, s.zeta))
        res, _ = jax.block_until_ready(fn(s.p))
        cases[name] = dict(fn=fn, times=[], iterations=int(res.iterations), residual=float(res.residual),
                           x=np.asarray(res.x))
    for _ in range(rounds):
        for c in cases.values():
            t0 = time.perf_counter()
            jax.block_until_ready(c["fn"](s.p))
            c["times"].append(time.perf_counter() - t0)
    # the whole step, side by side: the static bound against the driver's sizing (size_multigrid)
    at, sized = scene._replace(state=s), solver.size_multigrid(config, s, nb)
    steps = alternate({"code": at._replace(config=dataclasses.replace(config, multigrid_capacity=code)),
                       "sized": at._replace(config=sized)}, step_chunk, rounds, slots=1.2)
    ref = cases["code"]["x"]
    out = {name: dict(capacities=list(caps), ms_best=1e3 * min(c["times"]), ms_median=1e3 * float(np.median(c["times"])),
                      iterations=c["iterations"], residual=c["residual"],
                      x_difference=float(np.max(np.abs(c["x"] - ref)) / max(np.max(np.abs(ref)), 1e-300)))
           for (name, c), caps in zip(cases.items(), (code, tight))}
    return dict(particles=int(n), unknowns=int(ppe.unknown.sum()), t=t, occupied=occupied, variants=out,
                sized=list(sized.multigrid_capacity), step=steps,
                step_ratio=steps["sized"]["ms_per_step"] / steps["code"]["ms_per_step"],
                ratio_best=out["occupied x 1.25"]["ms_best"] / out["code"]["ms_best"],
                ratio_median=out["occupied x 1.25"]["ms_median"] / out["code"]["ms_median"])


def main():
    import jax

    jax.config.update("jax_enable_x64", True)
    import pysph_compare
    from jaxsph import scenes

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=10, help="steps of the timed chunks of the whole step")
    ap.add_argument("--small", action="store_true", help="the suite's smoke size")
    ap.add_argument("--results", type=Path, default=None)
    args = ap.parse_args()
    force = lambda sc: sc._replace(config=dataclasses.replace(sc.config, ppe_precond="multigrid"))
    if args.small:
        cases = {"hydrostatic d0=2.5 cm R=6": (lambda: force(scenes.hydrostatic(rsin=6.0, d0=2.5)), 0.0)}
    else:
        cases = {"PySPH dam break d0=1 cm": (lambda: pysph_compare.scene(0.01, 1e-3, "multigrid"), 0.05),
                 "hydrostatic d0=0.5 cm R=6": (lambda: force(scenes.hydrostatic(rsin=6.0, d0=0.5)), 0.0),
                 "CADAM d0=0.1 m": (lambda: force(scenes.cadam_bump(d0=0.1)), 0.0)}
    rows = []
    for name, (make, t) in cases.items():
        rows.append(dict(scene=name, **measure(make(), t, args.rounds, args.steps)))
        print(rows[-1], flush=True)
    kw = {} if args.results is None else {"out_dir": args.results}
    print(write("mg_capacity" + ("_small" if args.small else ""), {"rows": rows}, **kw))


if __name__ == "__main__":
    main()
