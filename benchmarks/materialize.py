"""The PPE's vectors materialized (``jaxsph._xla.materialize``) against left to XLA's fusion, side
by side in one process.

  python benchmarks/materialize.py [--rounds 3] [--steps N] [--small] [--results DIR]

"off" replaces ``materialize`` by the identity in ``jaxsph.pressure`` and ``jaxsph.multigrid``
(and in ``jaxsph.neighbors`` until its pack stopped using it on 2026-12-21) before tracing: the
program the code compiled to before (its ``optimization_barrier`` calls left no trace in the
compiled program: the same fusions). Per
scene, from a developed state (``common.developed``): each variant's chunk (10 steps, the dam
break 5) compiled, then in turn for ``--rounds`` rounds (the order reversed every other round)
the chunk (best and median of 3), the PPE solve of the next step's captured system and the
neighbor rebuild (each best of 5). Also the PPE iterations, the largest pressure difference
between the variants after one chunk (the same arithmetic: expected 0 or rounding), whether the
rebuilds give the same list, and the chunk's status (0: every step taken). Scenes: PySPH's dam
break (d0 = 1 cm, V-cycle), the paper's tank (d0 = 0.5 cm, R = 6 cm, V-cycle), the CADAM flume
(d0 = 0.05 m, Jacobi). Writes results/materialize.json
(``--small``: results/materialize_small.json).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import developed, speed_scenes, timeit, write  # noqa: E402

VARIANTS = ("on", "off")


def scenes(small: bool):
    """{label: (scene maker, steps to develop, steps a chunk)} of ``common.speed_scenes``: chunks of
    10 steps, the dam break's 5 (its list overflows within 10)."""
    return {label: (make, develop, 5 if key == "dambreak" else 10)
            for key, (label, make, develop) in speed_scenes(small).items()}


def _setting(variant: str):
    """Sets ``materialize`` in the PPE's modules for ``variant`` (the next trace sees it)."""
    from jaxsph import _xla, multigrid, pressure

    fn = _xla.materialize if variant == "on" else (lambda x: x)
    pressure.materialize = multigrid.materialize = fn


MATERIALIZE = {v: ((lambda v=v: _setting(v)), (lambda c: c)) for v in VARIANTS}


def measure(make, develop: int, steps: int, rounds: int, variants: dict = MATERIALIZE) -> dict:
    """Two variants side by side on one scene: variants {name: (set-up before tracing, config ->
    the variant's config)}, the new one first; ratios are new / old."""
    import jax
    import numpy as np

    from jaxsph import solver

    sc = make()
    config0, s, nb, search = developed(sc, develop)
    names = list(variants)
    new, old = names
    chunks, solves, rebuilds, out = {}, {}, {}, {}
    for v, (setting, configure) in variants.items():
        setting()
        config = configure(config0)
        def simulate(*a):  # a function of its own: jit's trace cache would hand back the other variant's
            return solver.simulate(*a)

        t0 = time.perf_counter()
        chunk = jax.jit(simulate, static_argnums=(0, 4)).trace(config, sc.params, s, nb, steps).lower().compile()
        compile_s = time.perf_counter() - t0
        (s1, _), info = jax.block_until_ready(chunk(sc.params, s, nb))
        _, cap = jax.jit(lambda c, p: solver.make_step(config)(c, p, capture=True))((s1, nb), sc.params)
        solve = jax.jit(lambda g, cap=cap, st=s1, sv=solver.ppe_solver(config): sv(cap["ppe"], g, st.xi, st.zeta)[0])
        guess = solver.ppe_start(config, s1, cap["dt"])  # as the step starts it
        res = solve(guess)
        rebuild = jax.jit(lambda s, nb, b=sc.params.bathymetry: search.grid._rebuild(
            search.grid._shifted(*search.positions(s.xi, s.zeta, b)), nb))
        rebuilds[v] = lambda s, nb, f=rebuild: f(s, nb).idx
        rebuilds[v](s, nb)  # traced now, under this variant's setting
        chunks[v], solves[v] = chunk, (lambda solve=solve, guess=guess: solve(guess).x)  # this variant's state
        out[v] = dict(compile_s=compile_s, chunk_ms=[], solve_ms=[], rebuild_ms=[], status=int(s1.status),
                      ppe_iterations_mean=float(np.mean(info["ppe_iterations"])),
                      solve_iterations=int(res.iterations), p=np.asarray(s1.p))
    variants[new][0]()  # the modules left as the new variant sets them
    for r in range(rounds):
        for v in (names if r % 2 == 0 else names[::-1]):
            times = []
            for _ in range(3):
                t0 = time.perf_counter()
                jax.block_until_ready(chunks[v](sc.params, s, nb))
                times.append(1e3 * (time.perf_counter() - t0) / steps)
            out[v]["chunk_ms"].append(times)
            out[v]["solve_ms"].append(1e3 * timeit(solves[v])[1])
            out[v]["rebuild_ms"].append(1e3 * timeit(rebuilds[v], s, nb)[1])
    p_new, p_old = out[new].pop("p"), out[old].pop("p")
    for v in names:
        flat = [t for ts in out[v]["chunk_ms"] for t in ts]
        out[v].update(ms_per_step_best=min(flat), ms_per_step_median=statistics.median(flat),
                      solve_ms_best=min(out[v]["solve_ms"]), rebuild_ms_best=min(out[v]["rebuild_ms"]))
    return dict(particles=int(s.xi.size), steps=steps, variants=out,
                max_pressure_difference=float(np.max(np.abs(p_new - p_old))),
                pressure_scale=float(np.max(np.abs(p_old))),
                step_ratio_best=out[new]["ms_per_step_best"] / out[old]["ms_per_step_best"],
                step_ratio_median=out[new]["ms_per_step_median"] / out[old]["ms_per_step_median"],
                solve_ratio_best=out[new]["solve_ms_best"] / out[old]["solve_ms_best"],
                rebuild_ratio_best=out[new]["rebuild_ms_best"] / out[old]["rebuild_ms_best"],
                same_rebuild=bool(np.array_equal(np.asarray(rebuilds[new](s, nb)), np.asarray(rebuilds[old](s, nb)))))


def report(name: str, r: dict) -> None:
    """Prints one scene's comparison (``measure``'s result), new against old."""
    (new, on), (old, off) = r["variants"].items()
    print(f"{name} ({r['particles']} particles), {old} -> {new}: step {off['ms_per_step_best']:.1f} -> "
          f"{on['ms_per_step_best']:.1f} ms best ({r['step_ratio_best']:.2f}x), median {r['step_ratio_median']:.2f}x; "
          f"PPE solve {off['solve_ms_best']:.1f} -> {on['solve_ms_best']:.1f} ms ({r['solve_ratio_best']:.2f}x, "
          f"{off['solve_iterations']} / {on['solve_iterations']} iterations); compile {off['compile_s']:.1f} / "
          f"{on['compile_s']:.1f} s; pressures differ by {r['max_pressure_difference']:.3g} of {r['pressure_scale']:.3g}; "
          f"status {on['status']} / {off['status']}; neighbor rebuild {off['rebuild_ms_best']:.1f} -> "
          f"{on['rebuild_ms_best']:.1f} ms ({r['rebuild_ratio_best']:.2f}x, the same list: {r['same_rebuild']})", flush=True)


def cli(argv, description: str, name: str, variants: dict, skip=(), scenes_of=None) -> dict:
    """The command line of a two-variant comparison: every scene of ``scenes_of`` (small -> {label:
    (maker, steps to develop, steps a chunk)}; default ``scenes``) not in ``skip`` measured
    (``measure``) and reported, written to results/<name>.json (<name>_small.json)."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=None, help="steps a chunk (default: the scene's)")
    ap.add_argument("--small", action="store_true", help="the suite's smoke run: one coarse scene")
    ap.add_argument("--results", type=Path, default=None)
    a = ap.parse_args(argv)
    results = {}
    for scene, (make, develop, steps) in (scenes_of or scenes)(a.small).items():
        if scene.split()[0] in skip:
            continue
        results[scene] = r = measure(make, develop, a.steps or steps, a.rounds, variants)
        report(scene, r)
    path = write(f"{name}_small" if a.small else name, {"scenes": results}, *([a.results] if a.results else []))
    print("wrote", path)
    return results


def main(argv=None):
    return cli(argv, __doc__.splitlines()[0], "materialize", MATERIALIZE)


if __name__ == "__main__":
    main()
