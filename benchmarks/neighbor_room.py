"""The neighbor list's spare capacity (``Config.neighbor_room``: slots per particle and particles
per cell over the fullest row and cell of a new list) side by side: what a larger room costs a step
once the kernel-support slots no longer follow the list's slots (``Config.support_slots``).

  python benchmarks/neighbor_room.py [--rooms 1.25 1.5] [--rounds 5] [--small] [--results DIR]

Per scene (``common.speed_scenes``), from its developed state: for each room a fresh list allocated
at that state as the driver allocates one (``driver._allocate``), the multigrid sized for it, a
chunk (the dam break 5 steps, the others 10) compiled, then the chunks timed in turn for
``--rounds`` rounds (3 chunks each, the order reversed every other round). Reports the list's
slots and cell capacity, the support slots kept, ms per step (best and median), the chunk's
status (0: every step taken; an overflow would be the driver's reallocation) and the largest
pressure difference against the first room (padding slots carry zeros: rounding). What a room
saves in a run (the reallocations it avoids, each a redone chunk and a compile) is measured on
the whole run by ``pysph_compare.py --neighbor-rooms``. Writes results/neighbor_room.json
(``--small``: results/neighbor_room_small.json).
"""
from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import developed, speed_scenes, write  # noqa: E402


def main(argv=None):
    import jax
    import numpy as np

    from jaxsph import solver
    from jaxsph.driver import _allocate

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rooms", type=float, nargs="+", default=[1.25, 1.5])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--small", action="store_true", help="the suite's smoke run: one coarse scene")
    ap.add_argument("--results", type=Path, default=None)
    a = ap.parse_args(argv)
    rows = {}
    for key, (label, make, develop) in speed_scenes(a.small).items():
        sc = make()
        config0, s, _, _ = developed(sc, develop)
        steps = 5 if key == "dambreak" else 10
        cases = {}
        for room in a.rooms:
            config = dataclasses.replace(config0, neighbor_room=room)
            nb = _allocate(solver.search_for(config), s)
            config = solver.size_multigrid(config, s, nb)

            def simulate(*args):  # a function of its own per room: one compiled chunk each
                return solver.simulate(*args)

            t0 = time.perf_counter()
            chunk = jax.jit(simulate, static_argnums=(0, 4)).trace(config, sc.params, s, nb, steps).lower().compile()
            compile_s = time.perf_counter() - t0
            (s1, _), info = jax.block_until_ready(chunk(sc.params, s, nb))
            cases[room] = dict(chunk=chunk, nb=nb, out=dict(
                list_slots=int(nb.idx.shape[1]), cells=nb.cell_list_capacity,
                support_slots=solver.pair_slots(config, nb) or int(nb.idx.shape[1]), compile_s=compile_s,
                status=int(s1.status), ppe_iterations_mean=float(np.mean(np.asarray(info["ppe_iterations"]))),
                ms=[]), p=np.asarray(s1.p))
        order = list(cases)
        for r in range(a.rounds):
            for room in (order if r % 2 == 0 else order[::-1]):
                c = cases[room]
                for _ in range(3):
                    t0 = time.perf_counter()
                    jax.block_until_ready(c["chunk"](sc.params, s, c["nb"]))
                    c["out"]["ms"].append(1e3 * (time.perf_counter() - t0) / steps)
        p0 = cases[order[0]]["p"]
        out = {}
        for room, c in cases.items():
            o = c["out"]
            o.update(ms_per_step_best=min(o["ms"]), ms_per_step_median=statistics.median(o["ms"]),
                     p_difference=float(np.max(np.abs(c["p"] - p0)) / np.max(np.abs(p0))))
            out[f"{room:g}"] = o
        first = out[f"{order[0]:g}"]
        rows[label] = dict(particles=int(s.xi.size), steps=steps, rooms=out,
                           ratio_best={k: o["ms_per_step_best"] / first["ms_per_step_best"] for k, o in out.items()},
                           ratio_median={k: o["ms_per_step_median"] / first["ms_per_step_median"] for k, o in out.items()})
        print(label, {k: (o["list_slots"], o["cells"], o["support_slots"], round(o["ms_per_step_best"], 1),
                          round(o["ms_per_step_median"], 1), o["status"]) for k, o in out.items()},
              "ratio best / median", {k: round(v, 3) for k, v in rows[label]["ratio_best"].items()},
              {k: round(v, 3) for k, v in rows[label]["ratio_median"].items()}, flush=True)
    print("wrote", write("neighbor_room" + ("_small" if a.small else ""), dict(rounds=a.rounds, scenes=rows),
                         *([a.results] if a.results else [])))
    return rows


if __name__ == "__main__":
    main()
