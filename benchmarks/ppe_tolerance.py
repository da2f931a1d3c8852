"""The PPE tolerance (Config.ppe_tol, default 1e-8) against step cost and accuracy.

  python benchmarks/ppe_tolerance.py --tols 1e-8 1e-6 1e-4 1e-3     # the three parts below
  python benchmarks/ppe_tolerance.py --small                        # the suite's smoke size
  python benchmarks/ppe_tolerance.py --parts cadam --tols 9e-9 1e-8  # one part: two tight solves

speed     PySPH's 2D dam break as a jaxsph scene (benchmarks/pysph_compare.py, --dx 0.01: 23,618
          particles): from the state after --warmup steps at the default tolerance, --steps steps with
          each tolerance, the tolerances taken in turn --repeats times in one process (so machine
          noise hits them alike); ms a step (best chunk), us per particle-step, PPE iterations.
cadam     the CADAM dam break at --cadam-d0 (default 0.15 m) to --cadam-t s (default 10): RMSE / H0
          per gauge against the measured records, and the RMS gap (/ H0) from the tightest
          tolerance's own records (how far the looser solve moves the answer).
tank      the §5.1 tank with jaxsph.STILL_WATER, R = 6 cm, d0 = --tank-d0 (2.5 cm), 1 s: pressure L2
          against rho g (H - y), where the solve's error shows most directly.

A looser tolerance stops BiCGSTAB earlier from the same warm start; the true residual is still
checked (a solve above max(ppe_accept, ppe_tol) is retried, then stops the run). Gradient work keeps
the default: the transposed solves of reverse mode run to the same tolerance. Writes
results/ppe_tolerance.json and ppe_tolerance.png (error against ms a step).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cadam  # noqa: E402
import hydrostatic  # noqa: E402
import pysph_compare  # noqa: E402
from common import RESULTS, alternate, write  # noqa: E402
from jaxsph import STILL_WATER, io, scenes  # noqa: E402


def speed(args) -> dict:
    """Step cost per tolerance, alternating in one process from one warm state (``common.alternate``)."""
    import jax

    from jaxsph import solver
    from jaxsph.driver import _allocate

    sc = pysph_compare.scene(args.dx, 1e-3, "auto")
    nb = _allocate(solver.search_for(sc.config), sc.state)
    (state, _), _ = jax.block_until_ready(solver.simulate_jit(sc.config, sc.params, sc.state, nb, args.warmup))
    if int(state.status):
        raise SystemExit(f"speed: the warm-up run stopped ({int(state.status)}); take fewer --warmup steps")
    # from the warmed state, 1.5x the slots, so that no tolerance's chunk overflows
    variants = {tol: sc._replace(config=dataclasses.replace(sc.config, ppe_tol=tol), state=state) for tol in args.tols}
    timed = alternate(variants, args.steps, args.repeats, slots=1.5)
    rows = [dict(tol=tol, **r) for tol, r in timed.items()]
    for row in rows:
        print("speed", row, flush=True)
    return dict(particles=int(state.xi.size), dx=args.dx, warmup_steps=args.warmup, steps=args.steps,
                repeats=args.repeats, rows=rows)


def cadam_part(args) -> dict:
    """Gauge scores against the data and the gap from the tightest tolerance's records."""
    work = Path(args.work) / "cadam"
    data = scenes.cadam_data()
    rows, ref = [], None
    for tol in sorted(args.tols):  # the tightest first: the reference
        extra = {"ppe_tol": tol}
        meta = cadam.run_point("2nd-1st", args.cadam_d0, args.cadam_t, work, extra)
        h5 = work / f"{cadam.tag('2nd-1st', args.cadam_d0, extra)}.h5"
        g = io.read_gauges(h5)
        per = cadam.gauge_scores(g, data)
        rec = {n: (np.asarray(v["t"]), np.asarray(v["depth"])) for n, v in g.items()}
        ref = rec if ref is None else ref
        gap = {}
        for name, (t, d) in rec.items():
            tr, dr = ref[name]
            tt = np.linspace(0.0, min(t[-1], tr[-1]), 400)
            gap[name] = float(np.sqrt(np.mean((np.interp(tt, t, d) - np.interp(tt, tr, dr)) ** 2)) / cadam.H0)
        diag = io.read_diagnostics(h5)
        rows.append(dict(tol=tol, nrmse={n: v["nrmse"] for n, v in per.items()},
                         nrmse_mean=float(np.mean([v["nrmse"] for v in per.values()])),
                         arrival_error={n: v["arrival_error"] for n, v in per.items()}, gap_to_tightest=gap,
                         gap_mean=float(np.mean(list(gap.values()))), diagnosis=meta["diagnosis"], wall_s=meta["wall_s"],
                         steps=int(diag["step"][-1]), ppe_iterations_mean=float(diag["ppe_iterations"].mean()),
                         particles=meta["particles"]))
        print("cadam", rows[-1], flush=True)
    return dict(d0=args.cadam_d0, t_end=args.cadam_t, reference_tol=min(args.tols), rows=rows)


def tank_part(args) -> dict:
    work = Path(args.work) / "tank"
    work.mkdir(parents=True, exist_ok=True)
    rows = []
    for tol in sorted(args.tols):
        r = hydrostatic.one_run("2nd-1st", 6.0, args.tank_d0, args.tank_t, work, dict(STILL_WATER, ppe_tol=tol))
        rows.append(dict(tol=tol, l2=r["l2"], max=r["max"], stable=r["stable"], diagnosis=r["diagnosis"],
                         steps=r["steps"], ppe_iterations_mean=r["ppe_iterations_mean"],
                         wall_s=r["wall_s_this_session"], particles=r["particles"]))
        print("tank", rows[-1], flush=True)
    return dict(rsin=6.0, d0=args.tank_d0, t_end=args.tank_t, formulation="STILL_WATER", rows=rows)


def figure(out, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ms = {r["tol"]: r["ms_per_step"] for r in out["speed"]["rows"]}
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    for a, part, key, label in ((ax[0], "cadam", "nrmse_mean", "CADAM: mean gauge RMSE / H0 (data)"),
                                (ax[1], "tank", "l2", "tank: pressure L2 (exact)")):
        rows = [r for r in out[part]["rows"] if r["tol"] in ms]
        x = [ms[r["tol"]] for r in rows]
        a.loglog(x, [r[key] for r in rows], "o-", label=label)
        if part == "cadam":  # the reference (gap 0) left out
            gap = [(xi, r["gap_mean"]) for xi, r in zip(x, rows) if r["tol"] != out["cadam"]["reference_tol"]]
            a.loglog(*zip(*gap), "s--", label=f"CADAM: RMS gap to tol {out['cadam']['reference_tol']:g}'s records / H0")
        for xi, r in zip(x, rows):
            a.annotate(f"{r['tol']:g}", (xi, r[key]), fontsize=8, xytext=(4, 4), textcoords="offset points")
        a.set_xlabel(f"ms a step, PySPH's dam break ({out['speed']['particles']} particles)")
        a.legend(fontsize=7)
    fig.suptitle("PPE tolerance (labels) against step cost and accuracy", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tols", type=float, nargs="+", default=[1e-8, 1e-6, 1e-4, 1e-3])
    ap.add_argument("--dx", type=float, default=0.01, help="speed: PySPH dam-break spacing [m]")
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cadam-d0", type=float, default=0.15)
    ap.add_argument("--cadam-t", type=float, default=10.0)
    ap.add_argument("--tank-d0", type=float, default=2.5)
    ap.add_argument("--tank-t", type=float, default=1.0)
    ap.add_argument("--small", action="store_true", help="smoke size: dx 0.05, 3 steps, CADAM 0.2 s, tank 0.05 s")
    ap.add_argument("--work", type=Path, default=Path("ppe_tolerance_work"))
    ap.add_argument("--results", type=Path, default=RESULTS)
    ap.add_argument("--parts", nargs="+", choices=("speed", "cadam", "tank"), default=["speed", "cadam", "tank"])
    ap.add_argument("--replot", action="store_true", help="redraw the figure from the results' JSON")
    args = ap.parse_args()
    if args.replot:
        name = "ppe_tolerance" + ("_small" if args.small else "")
        figure(json.loads((Path(args.results) / f"{name}.json").read_text()), Path(args.results) / f"{name}.png")
        return
    if args.small:
        args.dx, args.warmup, args.steps, args.repeats = 0.05, 3, 3, 1
        args.cadam_t, args.tank_t = 0.2, 0.05
    parts = {"speed": speed, "cadam": cadam_part, "tank": tank_part}
    out = {p: parts[p](args) for p in args.parts}
    name = "ppe_tolerance" + ("_small" if args.small else "") + ("" if len(args.parts) == 3 else "_" + "_".join(args.parts))
    path = write(name, out, Path(args.results))
    if len(args.parts) == 3:
        figure(out, Path(args.results) / f"{name}.png")
    print(path)


if __name__ == "__main__":
    main()
