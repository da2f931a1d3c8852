"""Shared helpers for benchmarks: timing, machine description, result files."""
from __future__ import annotations

import json
import os
import platform
import shutil
import sys
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"


def machine() -> dict:
    import jax

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            names = [l.split(":", 1)[1].strip() for l in f if l.startswith("model name")]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "cores_used": usable_cores(), "python": sys.version.split()[0],
            "jax": jax.__version__, "backend": jax.default_backend(), "platform": platform.platform()}


def usable_cores() -> int:
    """The CPUs this process may run on (its affinity: ``taskset -c 0 python ...`` gives 1)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def pinned(cpus: int | None) -> list[str]:
    """The command prefix that runs a child on this process's first ``cpus`` CPUs (``taskset -c``);
    [] for None (every CPU this process may use)."""
    if cpus is None:
        return []
    mine = sorted(os.sched_getaffinity(0))
    if not 1 <= cpus <= len(mine):
        raise ValueError(f"cpus must be in 1..{len(mine)} (the CPUs this process may use), got {cpus!r}")
    if shutil.which("taskset") is None:
        raise RuntimeError("pinning a run to some CPUs needs taskset (util-linux), which is not on PATH")
    return ["taskset", "-c", ",".join(map(str, mine[:cpus]))]


def timeit(fn, *args, repeats=5):
    """(first-call seconds, best steady-state seconds) of fn(*args), blocking on the result."""
    import jax

    t0 = time.perf_counter()
    jax.block_until_ready(fn(*args))
    first = time.perf_counter() - t0
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(fn(*args))
        best = min(best, time.perf_counter() - t0)
    return first, best


def compile_estimate(timings) -> float | None:
    """Compile time [s] from a run's chunk wall times (``jaxsph.run(..., timings=[])``): the first
    call minus the median of the rest; None where that is not measurable: a single call, or a
    negative estimate (the chunks' own times moved by more than the compile took: a run whose
    neighbors on the machine came or went gave -31 s)."""
    import statistics

    if len(timings) < 2:
        return None
    estimate = float(timings[0] - statistics.median(timings[1:]))
    return estimate if estimate >= 0 else None


def write(name: str, payload: dict, out_dir: Path = RESULTS) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}.json"
    payload = {"command": " ".join([Path(sys.executable).name] + sys.argv), "machine": machine(), **payload}
    path.write_text(json.dumps(payload, indent=2))
    return path


def sill_bed(height, shift=0.0):
    """The triangular sill (3 cm nominal) of the sloshing twin and the tangent study: 14-26 cm
    shifted by ``shift``, rounding 2 cm."""
    from jaxsph import bathymetry as bm

    return bm.TriangularSill(14.0 + shift, 20.0 + shift, 26.0 + shift, height, 2.0)


def sloshing_over_sill(d0, bed, gauge_x=(30.0, 36.0), amplitude=1.5, **config):
    """A sloshing tank 40 x 10 cm (surface 10 + amplitude cos(pi x / 40) cm, default 1.5) over
    ``bed``, gauges A, B at gauge_x (default 30 and 36 cm), shifting off, no pressure clamp (the
    gradient setting); config: Config overrides."""
    from jaxsph import scenes

    return scenes.sloshing(width=40.0, depth=10.0, amplitude=amplitude, d0=d0, bathymetry=bed,
                           gauges=tuple(zip(("A", "B"), map(float, gauge_x))), shifting=False, clamp_pressure=False,
                           **config)


def operator_setup(config):
    """(state, nbrs, params) -> the step's operator set-up for ``config`` (pairs compacted to the
    support slots, then ``solver.operator_set``: corrected gradient, first-order gradient and
    Laplacian stencils, with the step's guards): the piece ``step_split`` times."""
    import jax.numpy as jnp

    from jaxsph import coordinates as co
    from jaxsph import operators as op
    from jaxsph import solver

    def setup(s, nb, params):
        vol = jnp.full(s.xi.shape, config.d0**2, s.xi.dtype)
        b = params.bathymetry
        physical = config.physical_kernel  # the kernel round in (x, y)
        kernel = dict(y_kernel=co.to_physical(s.xi, s.zeta, b)[1], hp=b.dh(s.xi)) if physical else {}
        pr = op.pairs(s.xi, s.zeta, vol, nb.idx, config.h, slots=solver.pair_slots(config, nb), **kernel)
        _, g1, lap = solver.operator_set(config, pr, b.dh(s.xi), b.d2h(s.xi) if config.transform else None)
        return lap.coef, g1.coef

    return setup


def speed_scenes(small: bool) -> dict:
    """The scenes the step-cost benchmarks compare code on: {key: (label, scene maker, steps to
    develop from rest)}: PySPH's dam break (d0 = 1 cm, V-cycle: the speed target's scene), the
    paper's tank (d0 = 0.5 cm, R = 6 cm) and the CADAM flume (d0 = 0.05 m); ``small`` (the suite's
    smoke runs): the dam break at d0 = 5 cm alone."""
    import pysph_compare
    from jaxsph import scenes as sc

    if small:
        return {"dambreak": ("PySPH dam break d0=5 cm", lambda: pysph_compare.scene(0.05, 5e-3, "multigrid"), 10)}
    return {"dambreak": ("PySPH dam break d0=1 cm", lambda: pysph_compare.scene(0.01, 1e-3, "multigrid"), 60),
            "tank": ("hydrostatic d0=0.5 cm R=6", lambda: sc.hydrostatic(rsin=6.0, d0=0.5), 20),
            "cadam": ("CADAM d0=0.05 m", lambda: sc.cadam_bump(d0=0.05), 300)}


def long_step_tank(d0: float = 0.5, **config):
    """The paper's tank (R = 6 cm) with STILL_WATER + LONG_STEP at the force limit (the adaptive
    step bounded by 1 s): the scene the re-projection benchmarks time; config: more overrides."""
    from jaxsph import LONG_STEP, STILL_WATER, scenes as sc

    return sc.hydrostatic(rsin=6.0, d0=d0, adaptive_dt=True, dt=1.0, **{**STILL_WATER, **LONG_STEP, **config})


def developed(scene, steps: int, room: float = 1.3):
    """(config, state, nbrs, search): ``scene`` run ``steps`` steps from rest (multigrid levels
    sized as ``jaxsph.run`` sizes them), then a fresh neighbor list with ``room`` x its slots and
    the levels sized again, so that a timed chunk from there starts as the driver would."""
    import numpy as np

    from jaxsph import solver
    from jaxsph.driver import _allocate

    search, b = solver.search_for(scene.config), scene.params.bathymetry
    nb = _allocate(search, scene.state, bathymetry=b)
    config = solver.size_multigrid(scene.config, scene.state, nb)
    (s, nb), _ = solver.simulate_jit(config, scene.params, scene.state, nb, steps)
    if int(s.status):
        raise RuntimeError(f"developing {scene.name} stopped (status {int(s.status)})")
    nb = _allocate(search, s, bathymetry=b)
    nb = _allocate(search, s, capacity=int(np.ceil(room * nb.idx.shape[1])), bathymetry=b)
    return solver.size_multigrid(config, s, nb), s, nb, search


def step_split(scene, steps: int) -> dict:
    """A step's cost and its split, one warm process: ``steps`` steps from the scene's initial
    state (compiling), ``steps`` more timed; then from the state reached, separately timed
    (best of 3): the neighbor update (reuse) and rebuild, the operator set-up (pairs compacted
    to the support slots, corrected gradient, second-derivative and transformed Laplacian stencils) and the first PPE solve;
    rest = step - update - set-up - PPE (re-projection solves fall in rest). Also PPE iterations,
    compile seconds and the peak RSS. The multigrid levels are sized as ``jaxsph.run`` sizes them
    (``solver.size_multigrid`` on the initial state)."""
    import resource

    import jax
    import numpy as np

    from jaxsph import solver
    from jaxsph.driver import _rebuild_jit
    from jaxsph.state import describe

    config, params = scene.config, scene.params

    setup = operator_setup(config)

    best = lambda fn, *a: timeit(fn, *a, repeats=3)[1]
    search = solver.search_for(config)
    nb = search.allocate(scene.state.xi, scene.state.zeta, params.bathymetry)
    config = solver.size_multigrid(config, scene.state, nb)  # the multigrid levels jaxsph.run gives
    t0 = time.perf_counter()
    (s, nb), info = jax.block_until_ready(solver.simulate_jit(config, params, scene.state, nb, steps))
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    (s, nb), info = jax.block_until_ready(solver.simulate_jit(config, params, s, nb, steps))
    wall = (time.perf_counter() - t0) / steps
    if int(s.status):
        raise RuntimeError(f"step_split: the run stopped: {describe(int(s.status))}; take fewer steps")
    n = int(s.xi.size)
    step = solver.make_step(config)
    _, cap = jax.jit(lambda c, p: step(c, p, capture=True))((s, nb), params)
    solve_ppe = solver.ppe_solver(config)
    t_ppe = best(jax.jit(lambda g: solve_ppe(cap["ppe"], g, s.xi, s.zeta)), s.p)
    t_setup = best(jax.jit(setup), s, nb, params)
    t_reuse = best(jax.jit(search.update), s.xi, s.zeta, nb, params.bathymetry)
    t_rebuild = best(_rebuild_jit, search, s, nb, params.bathymetry)
    it = np.asarray(info["ppe_iterations"])
    return dict(particles=n, ms_per_step=1e3 * wall, us_per_particle_step=1e6 * wall / n, steps_per_s=1 / wall,
                compile_s=compile_estimate([first, wall * steps]), ppe_iterations_mean=float(it.mean()),
                reproject_iterations_mean=float(np.asarray(info["reproject_iterations"]).mean()),
                dt_mean=float(np.asarray(info["dt"]).mean()),
                ppe_initial_residual_median=float(np.median(np.asarray(info["ppe_initial_residual"]))),
                split_ms=dict(neighbors_reuse=1e3 * t_reuse, neighbors_rebuild=1e3 * t_rebuild,
                              operator_setup=1e3 * t_setup, ppe=1e3 * t_ppe,
                              rest=1e3 * (wall - t_reuse - t_setup - t_ppe)),
                peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)


def alternate(scenes: dict, steps: int, repeats: int, slots: float = 1.0) -> dict:
    """Times a chunk of ``steps`` steps of each scene (name -> jaxsph Scene), the scenes taken in
    turn ``repeats`` times in one process (so machine noise hits them alike); each from its own
    state, with a neighbor list of ``slots`` times jax-md's slots per particle (more room, so that
    a chunk from a moving state does not overflow). Returns name -> dict(ms_per_step (best chunk),
    us_per_particle_step, compile_and_first_s, ppe_iterations_mean, ppe_residual_max and status
    (the highest over the first chunk), chunk_s (the timed chunks))."""
    import jax
    import numpy as np

    from jaxsph import solver
    from jaxsph.driver import _allocate

    cases = {}
    for name, sc in scenes.items():
        search = solver.search_for(sc.config)
        nb = _allocate(search, sc.state, bathymetry=sc.params.bathymetry)
        if slots != 1.0:
            nb = _allocate(search, sc.state, capacity=int(np.ceil(slots * nb.idx.shape[1])),
                           bathymetry=sc.params.bathymetry)
        t0 = time.perf_counter()
        _, info = jax.block_until_ready(solver.simulate_jit(sc.config, sc.params, sc.state, nb, steps))
        cases[name] = dict(scene=sc, nbrs=nb, first=time.perf_counter() - t0, times=[],
                           iterations=float(np.mean(np.asarray(info["ppe_iterations"]))),
                           residual=float(np.max(np.asarray(info["ppe_residual"]))),
                           status=int(np.max(np.asarray(info["status"]))))
    for _ in range(repeats):
        for c in cases.values():
            sc = c["scene"]
            t0 = time.perf_counter()
            jax.block_until_ready(solver.simulate_jit(sc.config, sc.params, sc.state, c["nbrs"], steps))
            c["times"].append(time.perf_counter() - t0)
    return {name: dict(ms_per_step=1e3 * min(c["times"]) / steps,
                       us_per_particle_step=1e6 * min(c["times"]) / steps / c["scene"].state.xi.size,
                       compile_and_first_s=c["first"], ppe_iterations_mean=c["iterations"],
                       ppe_residual_max=c["residual"], status=c["status"], chunk_s=c["times"])
            for name, c in cases.items()}


def run_resumable(scene, name: str, t_end: float, work: Path, chunk: int = 200, **meta) -> dict:
    """Runs (or resumes) ``scene`` to ``t_end`` [s] into ``work/name.h5``; returns the sidecar
    metadata ``work/name.json`` (``meta``, particle counts, dt, the diagnosis, the wall time
    accumulated over resumes, the compile estimate of the latest session)."""
    import numpy as np

    import jaxsph
    from jaxsph import io

    work.mkdir(parents=True, exist_ok=True)
    h5, side = work / f"{name}.h5", work / f"{name}.json"
    info = json.loads(side.read_text()) if side.exists() else {"wall_s": 0.0}
    resume = h5.exists() and len(io.snapshot_names(h5)) > 1
    info.update(meta, particles=int(scene.state.xi.size), fluid=int((np.asarray(scene.state.kind) == 0).sum()),
                dt=scene.params.dt, adaptive_dt=scene.config.adaptive_dt, t_end=t_end)
    if resume and float(io.read_snapshot(h5)["t"]) >= t_end - 1e-9:
        return info
    t0, timings = time.perf_counter(), []
    try:
        jaxsph.run(scene, t_end, h5, resume=resume, chunk=chunk, timings=timings)
        info["diagnosis"] = "ok"
    except jaxsph.SimulationError as e:
        info["diagnosis"] = str(e)
    except KeyboardInterrupt:  # kill -INT: the sidecar still gets the wall time; resumable as ever
        last = f"t = {float(io.read_snapshot(h5)['t']):.6g} s" if h5.exists() and io.snapshot_names(h5) else "no snapshot"
        info["diagnosis"] = f"interrupted ({last} on disk)"
        raise
    finally:
        info["wall_s"] += time.perf_counter() - t0
        info["compile_s"] = compile_estimate(timings)
        side.write_text(json.dumps(info, indent=2))
    return info
