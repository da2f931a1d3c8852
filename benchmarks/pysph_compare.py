"""jaxsph against PySPH 1.0b2 on PySPH's 2D dam break, in one go, on this machine.

  python benchmarks/pysph_compare.py [--dx 0.01] [--t 0.05 0.1] [--schemes sisph iisph]
      [--pysph-timestep 0.00026] [--dt-bounds 1 4]

PySPH lives in its own virtual environment (``--env``, default benchmarks/.pysph-env, created
and built on first use: ``pip install numpy cython mako compyle cyarray pytools beaker`` then
``pip install --no-build-isolation pysph==1.0b2``); it is not a dependency of jaxsph.

The case is ``pysph.examples.dam_break_2d`` (a 1 m x 2 m column in a 4 m x 4 m tank, SI units)
with ``--openmp`` (one thread per CPU the script may use: ``taskset -c 0 python
benchmarks/pysph_compare.py ...`` runs both codes on one core); its stock example keeps h and the
particle mass of dx = 0.03 whatever --dx says, so a subclass sets h = 1.3 dx and m = rho0 dx^2
from --dx. Each PySPH scheme is run to two end times and timed from outside: the difference of
the two wall times over the difference of the step counts (fixed dt = 0.125 h / sqrt(2 g H) for
sisph; iisph's adaptive step is counted from its solver) cancels start-up; a first, shorter run
generates and compiles PySPH's code.

jaxsph runs the same geometry (`scene`: the column on the lattice, d0 = dx, three wall layers,
flat bed so the transformation is compiled out), 2nd-1st, adaptive step (Courant 0.2) with the
step PySPH's sisph took as its upper bound (1e-3 s: the stock example prints 0.125 h / sqrt(2 g H)
but its second solver configuration leaves PySPH's default in place), with each PPE preconditioner, for t / dt steps (it may reach a little
less than t where the step shrinks), through the driver (which reallocates the neighbor list on
overflow) in chunks of 25 steps: the cost per step is the median compiled chunk (the first call, the calls
that overflowed and the recompiling calls after a reallocation left out); the overall cost counts
every call after the first. The time per simulated second takes the run's mean step (the time it
reached over its steps). ``--dt-bounds`` runs jaxsph with other bounds (multiples of sisph's step),
``--pysph-timestep`` sets sisph's step: its default, 1e-3 s, blows up between 0.4 and 0.45 s at
dx = 0.01 (benchmarks/README.md), the 2.6e-4 s the example prints runs through.
Reports us per particle-step and wall seconds per simulated second for each, the ratios, and each
run's surge front at its end time (PySPH's from its fluid particles, jaxsph's from the final state)
against Martin & Moyce's (``front``).
With --split STEPS also where a jaxsph step's time goes (``common.step_split``: neighbor update,
operator set-up, the first PPE solve, the rest) at step 2 x STEPS of the run from rest.
Writes results/pysph_compare*.json and, where a run's front falls inside Martin & Moyce's records
(T = t sqrt(2 g / a) from 0.83), its PNG: cost per simulated second against the front (``chart``).
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import re
import subprocess
import sys
import textwrap
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import RESULTS, compile_estimate, pinned, step_split, usable_cores, write  # noqa: E402

HERE = Path(__file__).resolve().parent
G, RHO0, H_COLUMN, W_COLUMN, TANK = 9.81, 1000.0, 2.0, 1.0, 4.0

DRIVER = textwrap.dedent('''
    import sys
    from pysph.examples.dam_break_2d import DamBreak2D

    class Scaled(DamBreak2D):
        """h and m from --dx (the stock example keeps those of dx = 0.03)."""
        def create_particles(self):
            particles = super().create_particles()
            for pa in particles:
                pa.h[:] = self.h
                pa.m[:] = self.dx ** 2 * 1000.0
            fluid = [pa for pa in particles if pa.name == "fluid"][0]
            print("WALL", fluid.x.min() - 0.5 * self.dx)  # the upstream wall's face: half a spacing
            return particles

    if __name__ == "__main__":
        app = Scaled(fname="dam_break_2d")
        app.run()
        print("PARTICLES", sum(pa.get_number_of_particles() for pa in app.particles))
        print("ITERATIONS", app.solver.count)
        print("TIME", app.solver.t)
        print("FRONT", [pa for pa in app.particles if pa.name == "fluid"][0].x.max())
''')


def ensure_env(env: Path) -> Path:
    """The PySPH environment's python, built on first use (a few minutes)."""
    py = env / "bin" / "python"
    if py.exists() and subprocess.run([str(py), "-c", "import pysph"], capture_output=True).returncode == 0:
        return py
    subprocess.run([sys.executable, "-m", "venv", str(env)], check=True)
    pip = [str(py), "-m", "pip", "install", "--quiet"]
    subprocess.run(pip + ["numpy", "cython", "mako", "compyle", "cyarray", "pytools", "beaker", "setuptools", "wheel"],
                   check=True)
    subprocess.run(pip + ["--no-build-isolation", "pysph==1.0b2"], check=True)
    return py


def run_pysph(py: Path, scheme: str, dx: float, tf: float, work: Path, cpus: int | None = None,
              timestep: float | None = None) -> dict:
    """One PySPH run of ``scheme`` to ``tf`` [s], timed from outside, one OpenMP thread per CPU:
    every CPU this process may use, or (``cpus``) its first ``cpus`` of them (``common.pinned``);
    ``timestep`` [s]: PySPH's --timestep (None: the example's own, 1e-3 s for sisph)."""
    work.mkdir(parents=True, exist_ok=True)
    driver = work / "driver.py"
    driver.write_text(DRIVER)
    cmd = [str(py), str(driver), "--scheme", scheme, "--openmp", "--dx", str(dx), "--tf", str(tf),
           "-d", str(work / f"{scheme}_tf{tf:g}"), "--disable-output", "-q"]
    cmd += [] if timestep is None else ["--timestep", str(timestep)]
    threads = usable_cores() if cpus is None else cpus
    t0 = time.perf_counter()
    r = subprocess.run(pinned(cpus) + cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"PySPH {scheme} failed: {r.stderr[-2000:]}")
    grab = lambda key, kind=int: kind(re.search(rf"^{key} (\S+)", r.stdout, re.M).group(1))
    return dict(wall_s=wall, particles=grab("PARTICLES"), steps=grab("ITERATIONS"), tf=tf, threads=threads,
                **front(grab("FRONT", float) - grab("WALL", float), grab("TIME", float)))


def pysph_cost(py: Path, scheme: str, dx: float, t: tuple[float, float], work: Path, cpus: int | None = None,
               timestep: float | None = None) -> dict:
    """PySPH's cost per particle-step and per simulated second for ``scheme``: runs to the two end
    times ``t`` [s] (``run_pysph``), their difference (start-up and code generation cancel)."""
    a, b = (run_pysph(py, scheme, dx, tf, work, cpus, timestep) for tf in t)
    wall = b["wall_s"] - a["wall_s"]
    return dict(runs=[a, b], particles=b["particles"], threads=b["threads"],
                us_per_particle_step=1e6 * wall / max(b["steps"] - a["steps"], 1) / b["particles"],
                wall_s_per_simulated_s=wall / (t[1] - t[0]))


def scene(dx: float, dt: float, ppe_precond: str, **config):
    """PySPH's dam break as a jaxsph scene: column 1 x 2 m at the left wall of a 4 x 4 m tank;
    config: Config overrides (None values left at the default)."""
    import numpy as np

    from jaxsph import bathymetry as bm
    from jaxsph.config import Params
    from jaxsph.scenes import Scene
    from jaxsph.scenes.tank import column_particles, initial_state, tank_config

    layers = 3
    flat = bm.Flat(0.0)
    xi, zeta, kind = column_particles(TANK, TANK, dx, layers, lambda x: np.where(x < W_COLUMN, H_COLUMN, -np.inf),
                                      flat, stretch=False)
    config, _ = tank_config(TANK, TANK, dx, layers, transform=False, adaptive_dt=True, ppe_precond=ppe_precond,
                         **{k: v for k, v in config.items() if v is not None})
    params = Params(bathymetry=flat, nu=1e-6, alpha=50.0 * dt, gravity=G, rho0=RHO0, dt=dt)
    return Scene("pysph_dam_break", config, params, initial_state(xi, zeta, kind, config.dtype), {"dx": dx}, "SI", 1.0, 0.1)


def front(z: float, t: float) -> dict:
    """The surge front Z [m] (the furthest fluid particle's distance from the upstream wall's face)
    at time t [s], as Z / a at T = t sqrt(2 g / a) (a = the column's width), against Martin & Moyce's
    Z / a at that T (their n^2 = 2 column, as this one: ``scenes.surge_front_data``; None outside
    their records). Plain numbers in: ``run_pysph`` passes those PySPH printed, ``run_jaxsph`` the
    final state's."""
    import numpy as np

    from jaxsph import scenes

    big_t = t * math.sqrt(2.0 * G / W_COLUMN)
    mm = scenes.surge_front_data()["Martin & Moyce 1952, a = 2.25 in"]
    inside = mm["T"].min() <= big_t <= mm["T"].max()
    z_mm = float(np.interp(big_t, mm["T"], mm["Z"])) if inside else None
    z_a = z / W_COLUMN
    return dict(t_reached=t, front_T=big_t, front_Z_over_a=z_a, front_Z_martin_moyce=z_mm,
                front_error=z_a / z_mm - 1 if z_mm else None)


def run_jaxsph(dx: float, dt: float, t_end: float, ppe_precond: str, **config) -> dict:
    """jaxsph.run (the driver: neighbor reallocation, error diagnosis) in chunks of 25 steps.

    us_per_particle_step: the median chunk that advanced 25 steps, compiled (neither the first call,
    nor a call that overflowed or followed a reallocation, nor the last call, which may stop short at
    t_end); overall_us_per_particle_step: every call after the first over the steps they advanced
    (reallocations and their recompiles included). Per simulated second: the same two, the steps
    taken at the run's mean dt (the time reached / steps; the step is adaptive, bounded by dt); the
    surge front of the final state against Martin & Moyce's (``front``)."""
    import numpy as np

    import jaxsph

    sc = scene(dx, dt, ppe_precond, **config)
    n = int(sc.state.xi.size)
    timings, events, res = [], [], dict(particles=n)
    try:
        final = jaxsph.run(sc, t_end, None, chunk=25, output_interval=t_end, progress=False,
                           timings=timings, events=events)
        res["diagnosis"] = "ok"
    except jaxsph.SimulationError as e:
        res["diagnosis"] = str(e)
        final = e.state
    steps = int(final.step)
    fluid = np.asarray(final.kind) == 0
    res.update(front(float(np.asarray(final.xi)[fluid].max()), float(final.t)))  # flat bed: xi = x; wall face at 0
    overflowed = {e["call"] for e in events}
    bad = {0, len(timings) - 1} | overflowed | {c + 1 for c in overflowed}  # compiling, cut short or short
    steady = [t for i, t in enumerate(timings) if i not in bad]
    mean_dt = float(final.t) / max(steps, 1)  # the steps over the time they reached (t_end or a little past)
    res.update(chunks=len(timings), steps=steps, mean_dt=mean_dt, reallocations=events,
               compile_s=compile_estimate(timings), chunk_wall_s=timings, steady_chunks=len(steady))
    if steady:
        res.update(us_per_particle_step=1e6 * float(np.median(steady)) / (25 * n),
                   wall_s_per_simulated_s_steady=float(np.median(steady)) / (25 * mean_dt))
    first_steps = min(steps, 25) if 0 not in overflowed else 0
    if steps > first_steps:
        res["overall_us_per_particle_step"] = 1e6 * sum(timings[1:]) / ((steps - first_steps) * n)
        res["wall_s_per_simulated_s"] = sum(timings[1:]) / ((steps - first_steps) * mean_dt)
    return res


# Config options each run in turn (their values' product with --preconds): (flag, Config field,
# type, the results key's suffix for a value, allowed values)
SWEEPS = (("--ppe-tols", "ppe_tol", float, "_tol{:g}", None),
          ("--support-slots", "support_slots", int, "_slots{:g}", None),
          ("--ppe-precisions", "ppe_precision", str, "_{}", ("float64", "refined")),
          ("--neighbor-rooms", "neighbor_room", float, "_room{:g}", None),
          ("--skins", "skin", float, "_skin{:g}", None),
          ("--courants", "courant", float, "_courant{:g}", None))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dx", type=float, default=0.01)
    ap.add_argument("--t", type=float, nargs=2, default=[0.05, 0.1], help="the two PySPH end times [s]")
    ap.add_argument("--schemes", nargs="+", default=["sisph", "iisph"])
    ap.add_argument("--preconds", nargs="+", default=["jacobi", "multigrid"])
    for flag, field, kind, fmt, choices in SWEEPS:
        ap.add_argument(flag, dest=field, type=kind, nargs="+", default=[None], choices=choices,
                        help=f"jaxsph's Config.{field}, each value run in turn (default: the Config default); "
                             f"results keyed <precond> followed by {fmt.replace('{:g}', '<value>').replace('{}', '<value>')}")
    ap.add_argument("--pysph-timestep", type=float, default=None,
                    help="sisph's fixed step [s] (default the example's: 1e-3 s, which blows up between 0.4 and "
                         "0.45 s at dx = 0.01; the 0.125 h / sqrt(2 g H) it prints, 2.6e-4 s, runs through)")
    ap.add_argument("--dt-bounds", type=float, nargs="+", default=[1.0],
                    help="jaxsph's adaptive step bound as multiples of the step sisph took (one run each)")
    ap.add_argument("--split", type=int, default=0, metavar="STEPS",
                    help="also split a jaxsph step's cost (common.step_split after 2 x STEPS steps from rest)")
    ap.add_argument("--skip-pysph", action="store_true", help="jaxsph only (the suite's smoke run)")
    ap.add_argument("--reuse-pysph", action="store_true", help="take the PySPH figures from the last results JSON")
    ap.add_argument("--env", type=Path, default=HERE / ".pysph-env")
    ap.add_argument("--work", type=Path, default=Path("/tmp/jaxsph_pysph_compare"))
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    h = 1.3 * args.dx
    dt = 0.125 * h / math.sqrt(2 * G * H_COLUMN)  # PySPH's sisph step
    out = dict(dx=args.dx, dt_sisph=dt, pysph={}, jaxsph={})
    if args.reuse_pysph:
        out["pysph"] = json.loads((args.results / "pysph_compare.json").read_text())["pysph"]
    for scheme in [] if args.skip_pysph or args.reuse_pysph else args.schemes:
        py = ensure_env(args.env)
        step = args.pysph_timestep if scheme == "sisph" else None
        run_pysph(py, scheme, args.dx, args.t[0] / 2, args.work, timestep=step)  # generates and compiles its code
        out["pysph"][scheme] = pysph_cost(py, scheme, args.dx, tuple(args.t), args.work, timestep=step)
        print("pysph", scheme, out["pysph"][scheme], flush=True)
    if "sisph" in out["pysph"]:  # the step sisph took (the stock example's solver set-up leaves
        # PySPH's default dt in place of the 0.125 h / sqrt(2 g H) it prints): jaxsph may use it too
        runs = out["pysph"]["sisph"]["runs"]
        dt = out["dt_sisph_taken"] = (runs[1]["tf"] - runs[0]["tf"]) / (runs[1]["steps"] - runs[0]["steps"])
    out["dt_jaxsph_max"] = dt
    keys = []
    fields = [field for _, field, _, _, _ in SWEEPS]
    for bound, p, *values in itertools.product(args.dt_bounds, args.preconds, *(getattr(args, f) for f in fields)):
        key = p + "".join("" if v is None else fmt.format(v) for v, (_, _, _, fmt, _) in zip(values, SWEEPS))
        key += "" if bound == 1.0 else f"_bound{bound:g}"
        out["jaxsph"][key] = run_jaxsph(args.dx, bound * dt, args.t[1], p, **dict(zip(fields, values)))
        out["jaxsph"][key]["dt_bound"] = bound * dt
        keys.append(key)
        print("jaxsph 2nd-1st", key, out["jaxsph"][key], flush=True)
    if args.split:
        out["jaxsph_split"] = {p + ("" if prec is None else f"_{prec}"): step_split(
            scene(args.dx, dt, p, ppe_precision=prec), args.split) for p in args.preconds for prec in args.ppe_precision}
        print("jaxsph split", json.dumps(out["jaxsph_split"], indent=1), flush=True)
    out["ratios"] = {f"jaxsph_{p}_over_pysph_{s}": dict(
        per_particle_step=out["jaxsph"][p]["us_per_particle_step"] / out["pysph"][s]["us_per_particle_step"],
        per_simulated_s_steady=out["jaxsph"][p]["wall_s_per_simulated_s_steady"] / out["pysph"][s]["wall_s_per_simulated_s"],
        overall_per_particle_step=out["jaxsph"][p]["overall_us_per_particle_step"] / out["pysph"][s]["us_per_particle_step"],
        overall_per_simulated_s=out["jaxsph"][p]["wall_s_per_simulated_s"] / out["pysph"][s]["wall_s_per_simulated_s"])
        for p in keys for s in out["pysph"] if "us_per_particle_step" in out["jaxsph"][p]}
    print(json.dumps(out["ratios"], indent=1))
    tols = "".join(fmt.format(v) for _, field, _, fmt, _ in SWEEPS for v in getattr(args, field) if v is not None)
    tols += "".join(f"_bound{b:g}" for b in args.dt_bounds if b != 1.0)
    tols += "" if args.pysph_timestep is None else f"_sisph{args.pysph_timestep:g}"
    path = write("pysph_compare" + ("_jaxsph_only" if args.skip_pysph else "") + tols, out, args.results)
    if chart(out, path.with_suffix(".png")):
        print(path.with_suffix(".png"))
    print(path)


def chart(out: dict, png: Path) -> bool:
    """Cost against accuracy: wall seconds per simulated second (x, log) against the surge front's
    distance from Martin & Moyce's at the last end time (y), a point per run, both codes. False
    (nothing drawn) where no run's front falls inside their records."""
    points = [(f"PySPH {s}", r["wall_s_per_simulated_s"], r["runs"][-1].get("front_error"))
              for s, r in out["pysph"].items()]
    points += [(f"jaxsph {k}", r.get("wall_s_per_simulated_s"), r.get("front_error")) for k, r in out["jaxsph"].items()]
    points = [(n, x, y) for n, x, y in points if x is not None and y is not None]
    if not points:
        return False
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for name, x, y in points:
        ax.plot(x, 100 * y, "s" if name.startswith("PySPH") else "o", ms=7, label=name)
    ax.set_xscale("log")
    ax.set_xlabel("wall seconds per simulated second (this machine)")
    ax.set_ylabel("surge front Z / a against Martin & Moyce [%]")
    ax.set_title(f"PySPH's 2D dam break, dx = {out['dx']:g} m: cost against the front")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return True


if __name__ == "__main__":
    main()
