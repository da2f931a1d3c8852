"""Shared helpers for benchmarks: timing, machine description, result files."""
from __future__ import annotations

import json
import os
import platform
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
    return {"cpu": cpu, "cores": os.cpu_count(), "python": sys.version.split()[0],
            "jax": jax.__version__, "backend": jax.default_backend(), "platform": platform.platform()}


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
    call minus the median of the rest."""
    import statistics

    return float(timings[0] - statistics.median(timings[1:])) if len(timings) > 1 else None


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


def sloshing_over_sill(d0, bed, gauge_x=(30.0, 36.0), **config):
    """A sloshing tank 40 x 10 cm (surface 10 + 1.5 cos(pi x / 40) cm) over ``bed``, gauges A, B
    at gauge_x (default 30 and 36 cm), shifting off, no pressure clamp (the gradient setting);
    config: Config overrides."""
    from jaxsph import scenes

    return scenes.sloshing(width=40.0, depth=10.0, amplitude=1.5, d0=d0, bathymetry=bed,
                           gauges=tuple(zip(("A", "B"), map(float, gauge_x))), shifting=False, clamp_pressure=False,
                           **config)


def alternate(scenes: dict, steps: int, repeats: int) -> dict:
    """Times a chunk of ``steps`` steps of each scene (name -> jaxsph Scene), the scenes taken in
    turn ``repeats`` times in one process (so machine noise hits them alike). Returns name ->
    dict(ms_per_step (best chunk), us_per_particle_step, compile_and_first_s, ppe_iterations_mean)."""
    import jax
    import numpy as np

    from jaxsph import solver
    from jaxsph.driver import _allocate

    cases = {}
    for name, sc in scenes.items():
        nb = _allocate(solver.search_for(sc.config), sc.state)
        t0 = time.perf_counter()
        _, info = jax.block_until_ready(solver.simulate_jit(sc.config, sc.params, sc.state, nb, steps))
        cases[name] = dict(scene=sc, nbrs=nb, first=time.perf_counter() - t0, times=[],
                           iterations=float(np.mean(np.asarray(info["ppe_iterations"]))))
    for _ in range(repeats):
        for c in cases.values():
            sc = c["scene"]
            t0 = time.perf_counter()
            jax.block_until_ready(solver.simulate_jit(sc.config, sc.params, sc.state, c["nbrs"], steps))
            c["times"].append(time.perf_counter() - t0)
    return {name: dict(ms_per_step=1e3 * min(c["times"]) / steps,
                       us_per_particle_step=1e6 * min(c["times"]) / steps / c["scene"].state.xi.size,
                       compile_and_first_s=c["first"], ppe_iterations_mean=c["iterations"])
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
    info["wall_s"] += time.perf_counter() - t0
    info["compile_s"] = compile_estimate(timings)
    side.write_text(json.dumps(info, indent=2))
    return info
