"""Memory and time of value-and-gradient through a whole run against the forward run.

  python benchmarks/gradients.py [--steps 100 1000 10000] [--run-max 1000] [--width 30 --d0 0.5]
  python benchmarks/gradients.py --steps 10000 --modes sqrt --run-max 10000 --name gradients_1e4

A sloshing tank (default 30 cm x 15 cm at d0 = 0.5 cm, about 2.3k particles) over a sinusoidal
bed; loss = time mean of a gauge depth; gradient with respect to the bed (amplitude,
wavelength). For each step count and checkpointing mode of ``solver.simulate`` (None: store
every step's intermediates; "step": recompute each step; "sqrt": nested scans) the compiled
program's memory (XLA memory_analysis: temporaries + arguments + outputs, bytes) is recorded; the
runs themselves are timed up to --run-max steps (the 1e4-step runs take hours on 2 cores; runs
beyond --warmup-max steps are timed on their first call: the programs are compiled ahead, so
that call does not compile). Each timed row also records the process's peak resident memory so
far (ru_maxrss). Writes benchmarks/results/<--name>.json and .png (default "gradients").
"""
from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp

sys.path.insert(0, str(Path(__file__).resolve().parent))
import jaxsph  # noqa: E402
from common import RESULTS, write  # noqa: E402
from jaxsph import bathymetry as bm  # noqa: E402
from jaxsph import scenes, solver  # noqa: E402
from jaxsph.driver import _allocate  # noqa: E402


def memory(compiled):
    m = compiled.memory_analysis()
    return {k: int(getattr(m, k)) for k in ("temp_size_in_bytes", "argument_size_in_bytes", "output_size_in_bytes")}


def peak_rss_mib() -> float:
    """Peak resident memory of this process so far [MiB] (Linux reports ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, nargs="+", default=[100, 1000, 10000])
    ap.add_argument("--run-max", type=int, default=1000)
    ap.add_argument("--run-none-max", type=int, default=100, help="largest run without checkpointing")
    ap.add_argument("--width", type=float, default=30.0)
    ap.add_argument("--d0", type=float, default=0.5)
    ap.add_argument("--modes", nargs="+", default=["none", "step", "sqrt"])
    ap.add_argument("--warmup-max", type=int, default=1000, help="runs up to this many steps are run once untimed first")
    ap.add_argument("--name", default="gradients", help="results file name (without .json)")
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    bed = bm.Sinusoidal(1.0, args.width)
    sc = scenes.sloshing(width=args.width, depth=args.width / 2, amplitude=0.5, d0=args.d0, bathymetry=bed,
                         gauges=(("a", args.width / 4),), shifting=False, dynamic_stabilizer=False, clamp_pressure=False)
    nbrs = _allocate(solver.search_for(sc.config), sc.state)
    n_part = int(sc.state.xi.size)
    rows = []
    for n in args.steps:
        def loss(b, mode):
            p = sc.params._replace(bathymetry=b)
            _, info = solver.simulate(sc.config, p, sc.state_for(b), nbrs, n, checkpoint=mode)
            return jnp.mean(info["gauges"][:, 0])

        fwd = jax.jit(lambda b: loss(b, None)).lower(bed).compile()
        row = {"steps": n, "particles": n_part, "forward_memory": memory(fwd)}
        if n <= args.run_max:
            if n <= args.warmup_max:
                jax.block_until_ready(fwd(bed))
            t0 = time.perf_counter()
            jax.block_until_ready(fwd(bed))
            row["forward_s"] = time.perf_counter() - t0
            row["forward_peak_rss_mib"] = peak_rss_mib()
            print(n, "forward", row["forward_s"], flush=True)
        for name in args.modes:
            mode = None if name == "none" else name
            t0 = time.perf_counter()
            vg = jax.jit(jax.value_and_grad(lambda b: loss(b, mode))).lower(bed).compile()
            r = {"compile_s": time.perf_counter() - t0, "memory": memory(vg)}
            if n <= (args.run_none_max if mode is None else args.run_max):
                if n <= args.warmup_max:
                    jax.block_until_ready(vg(bed))
                t0 = time.perf_counter()
                value, g = vg(bed)
                jax.block_until_ready(g)
                r["value_and_grad_s"] = time.perf_counter() - t0
                r["peak_rss_mib"] = peak_rss_mib()
                r["ratio_to_forward"] = r["value_and_grad_s"] / row["forward_s"]
                r["grad"] = [float(g.amplitude), float(g.wavelength)]
            row[name] = r
            print(n, name, r, flush=True)
        rows.append(row)
    path = write(args.name, {"scene": sc.parameters, "rows": rows}, args.results)
    _plot(rows, args)
    print(path)


def _plot(rows, args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    steps = [r["steps"] for r in rows]
    tot = lambda m: (m["temp_size_in_bytes"] + m["argument_size_in_bytes"] + m["output_size_in_bytes"]) / 2**20
    ax[0].loglog(steps, [tot(r["forward_memory"]) for r in rows], "k-o", label="forward")
    for name in args.modes:
        ax[0].loglog(steps, [tot(r[name]["memory"]) for r in rows], "-o", label=f"value+grad, checkpoint={name}")
    ax[0].axhline(4096, color="r", ls=":", label="4 GB")
    ax[0].set_xlabel("steps"); ax[0].set_ylabel("compiled memory [MiB]"); ax[0].legend(fontsize=7)
    timed = [r for r in rows if "forward_s" in r]
    for name in args.modes:
        pts = [(r["steps"], r[name]["ratio_to_forward"]) for r in timed if "ratio_to_forward" in r[name]]
        ax[1].semilogx(*zip(*pts), "-o", label=name)
    ax[1].axhline(5, color="r", ls=":", label="5x target")
    ax[1].set_xlabel("steps"); ax[1].set_ylabel("value+grad time / forward time"); ax[1].legend(fontsize=7)
    fig.suptitle(f"{rows[0]['particles']} particles, {jax.default_backend()}")
    fig.tight_layout()
    fig.savefig(Path(args.results) / f"{args.name}.png", dpi=110)


if __name__ == "__main__":
    main()
