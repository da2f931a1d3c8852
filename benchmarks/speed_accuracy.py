"""Accuracy against cost: error (log) against wall time here (log), both schemes, three
resolutions, the fixed (paper's) time step and the adaptive one, for two cases:

  hydrostatic  the §5.1 tank, R = 6 cm, t = 1 s: relative L2 error of the fluid pressure
               against rho g (H - y)
  cadam        the CADAM dam break over the bump, 40 s: RMSE / H0 at G4, G10, G13, G20
               (mean of the four) against the measured records
  cadam_ritter the same flume's first 10 s: RMSE / H0 of the depth at G4 against Ritter's exact
               frictionless dry-bed solution (``cadam.ritter_rms``): an exact reference, where the
               records' error is dominated by what the model leaves out (friction, the gate, 3D)

  python benchmarks/speed_accuracy.py run --case hydrostatic [--d0 2.5 1.6667 1] [--dt-modes fixed adaptive]
  python benchmarks/speed_accuracy.py run --case cadam [--d0 0.15 0.1 0.075] [--schemes 2nd-1st]
  python benchmarks/speed_accuracy.py run --case cadam_ritter     # 10 s runs of their own
  python benchmarks/speed_accuracy.py run --case hydrostatic --formulations still_water   # jaxsph.STILL_WATER
  python benchmarks/speed_accuracy.py run --case cadam --dt-modes adaptive --formulations fast_dambreak
  python benchmarks/speed_accuracy.py chart      # speed_accuracy.json + speed_accuracy_<case>.png

"adaptive" is Config.adaptive_dt (Courant 0.2 on the fastest fluid particle, viscous and force
limits) with its upper bound ``--adaptive-factor`` (default 4) times the fixed step.
``--formulations`` picks the Config options each point runs with: "default", "still_water"
(``jaxsph.STILL_WATER``; for 0th-0th without the hydrostatic split, which its Monaghan gradient
cannot take) or "fast_dambreak" (``jaxsph.FAST_DAMBREAK``: Courant 0.3, ppe_tol 1e-4; its
adaptive points take the bound 8x the fixed step whatever ``--adaptive-factor`` says, so that
the Courant limit binds). Every point
is resumable (HDF5 in --work) and writes its JSON under results/speed_accuracy/ as soon as it
ends, so several processes may share the grid (give them disjoint --d0/--schemes lists). The
"cadam" points share their work folder with benchmarks/cadam.py, so the fixed-dt ones are the
validation runs themselves; the "cadam_ritter" runs (10 s) live in --work. A run that stopped has
no Ritter error (NaN): the chart draws it open, above the others.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cadam  # noqa: E402
import hydrostatic  # noqa: E402
from common import RESULTS, machine, write  # noqa: E402
import jaxsph  # noqa: E402
from jaxsph import io, scenes  # noqa: E402

POINTS = RESULTS / "speed_accuracy"
CASES = {  # case: (default resolutions, t_end, error label)
    "hydrostatic": ((2.5, 50 / 30, 1.0), 1.0, "pressure L2 error (relative), R = 6 cm, t = 1 s"),
    "cadam": ((0.15, 0.1, 0.075), 40.0, "gauge RMSE / H0, mean of G4, G10, G13, G20, 40 s"),
    "cadam_ritter": ((0.15, 0.1, 0.075), cadam.RITTER_WINDOW, "G4 depth RMSE / H0 against Ritter's exact solution, 0-10 s"),
}
RSIN = 6.0
COLOURS = {("2nd-1st", "default"): "C0", ("0th-0th", "default"): "C3",
           ("2nd-1st", "still_water"): "C2", ("0th-0th", "still_water"): "C1",
           ("2nd-1st", "fast_dambreak"): "C4", ("0th-0th", "fast_dambreak"): "C5"}
FORMULATIONS = ("default", "still_water", "fast_dambreak")
FAST_FACTOR = 8.0  # FAST_DAMBREAK's adaptive step bound / the fixed step, as in its measured runs


def formulation_options(name, scheme) -> dict:
    """The Config options of a formulation: "default" (none), "still_water" (jaxsph.STILL_WATER,
    less the hydrostatic split for 0th-0th) or "fast_dambreak" (jaxsph.FAST_DAMBREAK)."""
    if name not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {FORMULATIONS}, got {name!r}")
    if name == "default":
        return {}
    if name == "fast_dambreak":
        return dict(jaxsph.FAST_DAMBREAK)
    return {k: v for k, v in jaxsph.STILL_WATER.items() if scheme == "2nd-1st" or k != "hydrostatic_split"}


def extra_for(case, mode, d0, factor, scheme="2nd-1st", formulation="default") -> dict:
    """A point's Config options: its formulation's, and for the adaptive step the bound ``factor``
    x the scene's fixed step (FAST_FACTOR for "fast_dambreak", whose Courant limit must bind)."""
    out = formulation_options(formulation, scheme)
    if mode == "fixed":
        return out
    make = scenes.hydrostatic if case == "hydrostatic" else scenes.cadam_bump  # cadam, cadam_ritter
    factor = FAST_FACTOR if formulation == "fast_dambreak" else factor
    return {**out, "adaptive_dt": True, "dt": factor * make(d0=d0).params.dt}


def point_path(case, scheme, d0, mode, formulation="default", scene_extra=None) -> Path:
    more = "".join(f"_{k}{v}" for k, v in sorted((scene_extra or {}).items()))
    return POINTS / f"{case}_{scheme}_d{d0:.4g}_{mode}{'' if formulation == 'default' else '_' + formulation}{more}.json"


def run_point(case, scheme, d0, mode, args, formulation="default") -> dict:
    t_end = args.t_end or CASES[case][1]
    extra = extra_for(case, mode, d0, args.adaptive_factor, scheme, formulation) | args.scene_extra
    work = Path(args.work) / case
    work.mkdir(parents=True, exist_ok=True)
    if case == "hydrostatic":
        r = hydrostatic.one_run(scheme, RSIN, d0, t_end, work, extra)
        h5 = Path(r["h5"])
        point = dict(error=r["l2"], stable=r["stable"], diagnosis=r["diagnosis"], wall_s=r["wall_s_this_session"],
                     compile_s=r["compile_s"], particles=r["particles"], t_reached=r["t_reached"])
    else:  # the 40 s validation runs live with cadam.py's; the 10 s ones apart (their wall time is their own)
        folder = Path(args.cadam_work) if case == "cadam" else work
        meta = cadam.run_point(scheme, d0, t_end, folder, extra)
        h5 = folder / f"{cadam.tag(scheme, d0, extra)}.h5"
        g = io.read_gauges(h5)
        if case == "cadam":
            per = cadam.gauge_scores(g, scenes.cadam_data())
            point = dict(error=sum(v["nrmse"] for v in per.values()) / len(per), gauges=per)
        else:
            point = dict(error=cadam.ritter_rms(g["G4"]["t"], g["G4"]["depth"], t_max=t_end))  # NaN if stopped
        point.update(stable=meta["diagnosis"] == "ok", diagnosis=meta["diagnosis"], wall_s=meta["wall_s"],
                     compile_s=meta.get("compile_s"), particles=meta["particles"])
        point["t_reached"] = float(io.read_snapshot(h5)["t"])
    d = io.read_diagnostics(h5)
    point.update(case=case, scheme=scheme, d0=d0, dt_mode=mode, formulation=formulation, extra=extra, t_end=t_end,
                 steps=int(d["step"][-1]) if d["step"].size else 0,
                 ppe_iterations_mean=float(d["ppe_iterations"].mean()) if d["step"].size else None,
                 machine=machine(), command=" ".join(sys.argv))
    return point


def run(args):
    POINTS.mkdir(parents=True, exist_ok=True)
    for d0 in args.d0 or CASES[args.case][0]:
        for mode in args.dt_modes:
            for scheme in args.schemes:
                for formulation in args.formulations:
                    path = point_path(args.case, scheme, d0, mode, formulation, args.scene_extra)
                    if path.exists() and not args.redo:
                        continue
                    p = run_point(args.case, scheme, d0, mode, args, formulation)
                    path.write_text(json.dumps(p, indent=2))
                    print(json.dumps({k: p[k] for k in ("case", "scheme", "d0", "dt_mode", "formulation", "error",
                                                        "wall_s", "steps", "stable")}), flush=True)


def front(points):
    """The points no other point beats in both error and wall time (the Pareto front)."""
    ok = [p for p in points if p["stable"] and math.isfinite(p["error"])]
    return [p for p in ok if not any(q["error"] <= p["error"] and q["wall_s"] <= p["wall_s"] and q is not p
                                     and (q["error"] < p["error"] or q["wall_s"] < p["wall_s"]) for q in ok)]


def chart(args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker  # noqa: F401

    summary = {}
    for case, (_, _, label) in CASES.items():
        points = [p for p in (json.loads(f.read_text()) for f in sorted(POINTS.glob(f"{case}_*.json")))
                  if p["case"] == case]  # "cadam_*" also matches the cadam_ritter points
        if not points:
            continue
        finite = [p["error"] for p in points if math.isfinite(p["error"])]
        ceiling = 1.5 * max(finite) if finite else 1.0  # where a run with no error (it stopped) is drawn
        best = front(points)
        fig, ax = plt.subplots(figsize=(8.4, 4.4))
        for p in points:
            p.setdefault("formulation", "default")  # points run before formulations existed
            colour = COLOURS[p["scheme"], p["formulation"]]
            marker = "o" if p["dt_mode"] == "fixed" else "s"
            err = p["error"] if math.isfinite(p["error"]) else ceiling
            ax.plot(p["wall_s"], err, marker, color=colour, mfc=colour if p["stable"] else "none", ms=7)
            ax.annotate(f"{p['d0']:.3g}" + ("" if p["stable"] else f" (stopped at {p['t_reached']:.3g} s)"),
                        (p["wall_s"], err), textcoords="offset points", xytext=(5, 3), fontsize=7)
        f = sorted(best, key=lambda p: p["wall_s"])
        ax.plot([p["wall_s"] for p in f], [p["error"] for p in f], "k:", lw=1, label="front")
        for (scheme, formulation), colour in COLOURS.items():
            if any(p["scheme"] == scheme and p["formulation"] == formulation for p in points):
                ax.plot([], [], "o", color=colour, label=scheme + ("" if formulation == "default" else f", {formulation}"))
        ax.plot([], [], "ko", mfc="none", label="fixed dt (o) / adaptive (s); open = stopped")
        ax.set(xscale="log", yscale="log", xlabel="wall time here [s] (2-core CPU, shared)", ylabel=label,
               title=f"{case}: accuracy against cost (labels: d0)")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.tight_layout()
        fig.savefig(RESULTS / f"speed_accuracy_{case}.png", dpi=120)
        summary[case] = {"points": points, "front": [(p["scheme"], p["d0"], p["dt_mode"], p["formulation"]) for p in f]}
        for p in sorted(points, key=lambda p: (p["formulation"], p["scheme"], p["dt_mode"], -p["d0"])):
            print(case, p["scheme"], p["formulation"], f"d0 {p['d0']:.3g}", p["dt_mode"], f"N {p['particles']}", f"steps {p['steps']}",
                  f"wall {p['wall_s']:.0f} s", f"compile {p['compile_s'] or float('nan'):.0f} s",
                  f"error {p['error']:.4g}", "" if p["stable"] else "STOPPED", "FRONT" if p in best else "")
    print(write("speed_accuracy", summary, RESULTS))


def main():
    global RESULTS, POINTS
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=("run", "chart"))
    ap.add_argument("--case", choices=tuple(CASES), default="hydrostatic")
    ap.add_argument("--d0", type=float, nargs="+", default=None)
    ap.add_argument("--schemes", nargs="+", default=["2nd-1st", "0th-0th"])
    ap.add_argument("--dt-modes", nargs="+", choices=("fixed", "adaptive"), default=["fixed", "adaptive"])
    ap.add_argument("--adaptive-factor", type=float, default=4.0)
    ap.add_argument("--formulations", nargs="+", choices=FORMULATIONS, default=["default"])
    ap.add_argument("--t-end", type=float, default=None, help="override the case's end time [s] (smoke runs)")
    ap.add_argument("--redo", action="store_true", help="rerun points whose JSON exists")
    ap.add_argument("--scene-extra", type=json.loads, default={},
                    help='JSON of scene parameters added to every point (e.g. \'{"headroom": 3.0}\'; in the point\'s name)')
    ap.add_argument("--results", type=Path, default=RESULTS, help="where JSON and PNG go")
    ap.add_argument("--work", default="/work/jaxsph_runs/speed_accuracy")
    ap.add_argument("--cadam-work", default="/work/jaxsph_runs/cadam_v2")
    args = ap.parse_args()
    RESULTS, POINTS = args.results, args.results / "speed_accuracy"
    run(args) if args.mode == "run" else chart(args)


if __name__ == "__main__":
    main()
