"""Where exact gradients through long runs blow up: the forward-mode tangent d gauge(t) / d height.

  python benchmarks/tangent_growth.py [--steps 750] [--variants default frozen_ds ...]
  python benchmarks/tangent_growth.py --small        # the suite's smoke size

A sloshing tank 40 cm x 10 cm (surface y = H + 1.5 cos(pi x / W)) over a triangular sill 3 cm
high at 16-28 cm (rounding 2 cm), d0 = 1 cm, dt = 2 ms, shifting off, no pressure clamp: a gentle
flow with a smooth physical response. For each solver variant, one jax.jvp of the two gauge
records (x = 30, 36 cm) with respect to the sill height gives |d gauge / d height| at every
step (cm / cm; O(1) for the physical response). A reverse-mode gradient of a loss over the run
is a sum of such sensitivities, so where they grow exponentially no gradient is useful.
Variants (Config overrides): default; frozen_ds (ds_gradient=False); frozen_ds_cond1e3 (and
max_cond=1e3); frozen_ds_cond300 (max_cond=300); frozen_ds_cond1e3_no_offset (and
surface_offset=False); ds_off (no dynamic stabilizer). Writes results/tangent_growth.json and
.png with the per-step maxima, the growth factor over the run and the status of each run.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import jaxsph  # noqa: E402,F401  (float64)
from common import RESULTS, sill_bed, sloshing_over_sill, write  # noqa: E402
from jaxsph import inverse  # noqa: E402
from jaxsph import state as st  # noqa: E402

VARIANTS = {
    "default": {},
    "frozen_ds": {"ds_gradient": False},
    "frozen_ds_cond1e3": {"ds_gradient": False, "max_cond": 1e3},
    "frozen_ds_cond300": {"ds_gradient": False, "max_cond": 300.0},
    "frozen_ds_cond1e3_no_offset": {"ds_gradient": False, "max_cond": 1e3, "surface_offset": False},
    "ds_off": {"dynamic_stabilizer": False},
}
HEIGHT, SHIFT = 3.0, 2.0  # the start of the twin (a') fit, shifted; its true sill is 3 cm at 14-26 cm


def growth(variant: dict, steps: int, d0: float):
    """(steps,) max over gauges of |d gauge / d height|, the run's status and wall seconds."""
    sc = sloshing_over_sill(d0, sill_bed(HEIGHT, SHIFT), **variant)
    observe = inverse.simulation_loss(sc, steps, lambda h: sill_bed(h, SHIFT), lambda info, s: jnp.zeros(()),
                                      checkpoint=None)
    t0 = time.perf_counter()
    aux, tangent = jax.jit(lambda h: jax.jvp(lambda x: observe(x)[1], (h,), (jnp.ones(()),)))(jnp.asarray(HEIGHT))
    tg = np.abs(np.asarray(tangent["gauges"])).max(1)
    status = int(aux["status"])
    return tg, status, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=750)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--small", action="store_true", help="d0 = 2 cm, 20 steps, the first variant only")
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    d0, steps = (2.0, 20) if args.small else (1.0, args.steps)
    names = args.variants[:1] if args.small else args.variants
    rows = []
    for name in names:
        tg, status, wall = growth(VARIANTS[name], steps, d0)
        stop = int(np.argmax(tg == tg[-1])) if status else steps  # records freeze once a run stops
        early = float(np.max(tg[: max(steps // 10, 1)]))
        row = dict(variant=name, config=VARIANTS[name], status=st.describe(status), steps_run=stop,
                   max_tangent_first_tenth=early, max_tangent=float(np.max(tg[:stop])),
                   growth=float(np.max(tg[:stop]) / max(early, 1e-300)), wall_s=wall,
                   tangent_every_10=tg[::10].tolist())
        rows.append(row)
        print({k: row[k] for k in ("variant", "status", "steps_run", "max_tangent_first_tenth", "max_tangent", "wall_s")},
              flush=True)
    out = dict(scene="sloshing 40 x 10 cm over a 3 cm sill", d0=d0, steps=steps, dt=2e-3 * d0, rows=rows)
    path = write("tangent_growth" + ("_small" if args.small else ""), out, args.results)
    _plot(out, args)
    print(path)


def _plot(out, args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for r in out["rows"]:
        t = np.arange(0, out["steps"], 10)[: len(r["tangent_every_10"])]
        keep = t < r["steps_run"]
        ax.semilogy(t[keep], np.maximum(np.asarray(r["tangent_every_10"])[keep], 1e-12), label=r["variant"])
    ax.axhline(1.0, color="k", ls=":", lw=0.8)
    ax.set_xlabel("step"); ax.set_ylabel("max |d gauge / d sill height| [cm/cm]")
    ax.set_title(f"tangent growth, {out['scene']}, d0 = {out['d0']:g} cm", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(Path(args.results) / ("tangent_growth" + ("_small" if args.small else "") + ".png"), dpi=110)


if __name__ == "__main__":
    main()
