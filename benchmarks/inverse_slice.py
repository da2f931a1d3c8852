"""The loss of twin (a') (benchmarks/inverse.py wave) along the sill's shift at one height: is its
side valley a feature of the flow or of the particle lattice?

  python benchmarks/inverse_slice.py [--height 3.5] [--d0 1 0.5] [--fresh-d0 1] [--step 0.25]

For each spacing d0 in --d0: the loss that the fits minimize (``inverse.simulation_loss``: the true
bed's particles, their columns stretched over each bed by ``Scene.state_for``) against gauge
records of the true bed (height 3 cm, shift 0) at the same spacing, at shifts -2.5 to 3 cm every
--step x d0 cm; 0.2 s records, gauges 30 / 36 cm, max_cond 300, as in inverse.py's
``wave --max-cond 300 --t-record 0.2``. With --fresh-d0 D also a forward model that builds a new
scene for every bed (its own column counts: not differentiable in the bed) at spacing D. A valley
that stays at the same shift when d0 halves belongs to the flow; one that moves with d0 to the
lattice. Writes results/inverse_slice_h<height>.json and .png.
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
from common import RESULTS, sill_bed, sloshing_over_sill, write  # noqa: E402
from jaxsph import inverse  # noqa: E402

T_RECORD, DEPTH_SCALE, TRUTH = 0.2, 10.0, {"height": 3.0, "shift": 0.0}
make_bed = lambda th: sill_bed(th["height"], th["shift"])


def records(scene, steps):
    """theta -> (gauge records (steps, 2), status) of ``scene`` run over make_bed(theta), jitted."""
    f = jax.jit(inverse.simulation_loss(scene, steps, make_bed, lambda info, s: jnp.zeros(())))
    return lambda th: (lambda aux: (np.asarray(aux["gauges"]), int(aux["status"])))(f(th)[1])


def misfit(g, obs):  # inverse.py's: mean square over steps and gauges / depth^2, x 1e4
    return float(np.mean((g - obs) ** 2) / DEPTH_SCALE**2 * 1e4)


def slice_at(d0, height, shifts, fresh):
    steps = int(round(T_RECORD / (2e-3 * d0)))
    truth = sloshing_over_sill(d0, make_bed(TRUTH), max_cond=300.0)
    run = records(truth, steps)
    obs, status = run(TRUTH)
    if status:
        raise SystemExit(f"d0 = {d0}: the run with the true bed failed (status {status})")
    rows = []
    t0 = time.perf_counter()
    for s in shifts:
        th = {"height": height, "shift": float(s)}
        if fresh:  # a new scene over this bed: its own column counts and particle number
            sc = sloshing_over_sill(d0, make_bed(th), max_cond=300.0)
            g, status = records(sc, steps)(th)
            n = int(sc.state.xi.size)
        else:
            g, status = run(th)
            n = int(truth.state.xi.size)
        rows.append(dict(shift=float(s), loss=misfit(g, obs) if not status else None, status=status, particles=n))
        print(d0, "fresh" if fresh else "stretched", rows[-1], flush=True)
    return dict(d0=d0, model="fresh scene per bed" if fresh else "stretched true columns (the fits' loss)",
                steps=steps, rows=rows, wall_s=time.perf_counter() - t0)


def local_minima(curve):
    loss = np.array([r["loss"] if r["loss"] is not None else np.inf for r in curve["rows"]])
    return [curve["rows"][i]["shift"] for (i,) in inverse.grid_minima(loss)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--height", type=float, default=3.5, help="sill height of the slice [cm] (truth 3)")
    ap.add_argument("--d0", type=float, nargs="+", default=[1.0, 0.5], help="spacings of the stretched model [cm]")
    ap.add_argument("--fresh-d0", type=float, default=1.0, help="spacing of the fresh-scene model [cm]; 0: none")
    ap.add_argument("--step", type=float, default=0.25, help="shift step in units of d0")
    ap.add_argument("--lo", type=float, default=-2.5)
    ap.add_argument("--hi", type=float, default=3.0)
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    jax.config.update("jax_enable_x64", True)
    grid = lambda d0: np.arange(args.lo, args.hi + 1e-9, args.step * d0)
    curves = [slice_at(d0, args.height, grid(d0), False) for d0 in args.d0]
    if args.fresh_d0:
        curves.append(slice_at(args.fresh_d0, args.height, grid(args.fresh_d0), True))
    for c in curves:
        c["local_minima_shift"] = local_minima(c)
    name = f"inverse_slice_h{args.height:g}"
    print(write(name, dict(height=args.height, truth=TRUTH, t_record=T_RECORD, gauges=[30.0, 36.0], curves=curves),
                args.results))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for c in curves:
        s = [r["shift"] for r in c["rows"]]
        v = [r["loss"] if r["loss"] is not None else np.nan for r in c["rows"]]
        ax.semilogy(s, v, "o-" if "fresh" in c["model"] else ".-", ms=3,
                    label=f"d0 = {c['d0']:g} cm, {'fresh scene per bed' if 'fresh' in c['model'] else 'stretched (fit loss)'}")
    ax.set_xlabel("sill shift [cm]"); ax.set_ylabel("loss")
    ax.set_title(f"twin (a'): loss along the shift at height {args.height:g} cm (truth 3 cm, shift 0)", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(Path(args.results) / f"{name}.png", dpi=110)


if __name__ == "__main__":
    main()
