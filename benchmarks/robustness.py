"""How often a CADAM run fails: an ensemble of runs whose adaptive-step bound is perturbed.

  python benchmarks/robustness.py run --tag NAME [--d0 0.15] [--scheme 2nd-1st] [--factors 3.6 ...]
                                      [--dt-mode adaptive|fixed] [--over JSON] [--t-end 40] [--work DIR]
  python benchmarks/robustness.py report [--work DIR]   # results/robustness.json and .png

A dam-break run is chaotic: a difference in rounding (another CPU, another step bound) moves
where and whether a particle is thrown out, so one run that fails or passes says little. Here each
member is the CADAM scene with ``adaptive_dt=True`` and the step's bound ``factor`` x the fixed
step (the speed-accuracy chart's adaptive runs take 4.0), or (``--dt-mode fixed``) a fixed step of
``factor`` x the scene's (factors near 1, e.g. 0.96-1.04), ``--over`` a JSON of scene or Config
overrides (e.g. '{"max_stencil_spread": Infinity}'); the failure count over the ensemble is the
figure. Each run writes its HDF5 (the last good state of a failed one) and one line of
``results.jsonl`` in ``WORK/TAG``; a rerun skips the factors already done.
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import RESULTS, write  # noqa: E402

FACTORS = (3.6, 3.65, 3.7, 3.75, 3.8, 3.85, 3.9, 3.95, 4.05, 4.1, 4.15, 4.2, 4.25, 4.3, 4.35, 4.4)


def code_version(module) -> str:
    """The commit of the checkout ``module`` was imported from (a worktree of another commit, say)."""
    where = Path(module.__file__).resolve().parent
    r = subprocess.run(["git", "-C", str(where), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    dirty = subprocess.run(["git", "-C", str(where), "status", "--porcelain", "--", "."], capture_output=True, text=True)
    return (r.stdout.strip() or "unknown") + (" (modified)" if dirty.stdout.strip() else "")


def member_path(folder: Path, factor: float) -> Path:
    """A member's HDF5 output in its ensemble's folder."""
    return folder / f"f{factor:.3f}.h5"


def mean_sd(values) -> dict | None:
    """Mean and standard deviation of the finite ``values`` (NaN: a record too short to score);
    None below two."""
    v = [x for x in values if math.isfinite(x)]
    return dict(mean=statistics.mean(v), sd=statistics.stdev(v), n=len(v)) if len(v) > 1 else None


def scores(h5) -> dict:
    """A member's gauge figures (``cadam.gauge_scores``, ``cadam.ritter_rms``): nRMSE per gauge,
    their mean, and G4 against Ritter over the first 10 s."""
    import cadam
    from jaxsph import io, scenes

    g = io.read_gauges(h5)
    per = {k: v["nrmse"] for k, v in cadam.gauge_scores(g, scenes.cadam_data()).items()}
    return dict(nrmse=per, mean_nrmse=sum(per.values()) / len(per), g4_ritter_rms=cadam.ritter_rms(g["G4"]["t"], g["G4"]["depth"]))


def run(args):
    import numpy as np

    import jaxsph
    from jaxsph import io, scenes
    from jaxsph.driver import SimulationError

    over = json.loads(args.over)
    folder = Path(args.work) / args.tag
    folder.mkdir(parents=True, exist_ok=True)
    log = folder / "results.jsonl"
    done = {json.loads(line)["factor"] for line in log.read_text().splitlines()} if log.exists() else set()
    fixed = scenes.cadam_bump(d0=args.d0).params.dt
    for f in args.factors:
        if f in done:
            continue
        scene = scenes.cadam_bump(d0=args.d0, scheme=args.scheme, adaptive_dt=args.dt_mode == "adaptive",
                                  dt=f * fixed, **over)
        h5 = member_path(folder, f)
        h5.unlink(missing_ok=True)  # an interrupted member starts again
        t0 = time.perf_counter()
        try:
            jaxsph.run(scene, t_end=args.t_end, out=h5, progress=False)
            diagnosis = "ok"
        except SimulationError as e:
            diagnosis = str(e)
        d = io.read_diagnostics(h5)
        rec = dict(factor=f, dt=f * fixed, diagnosis=diagnosis, t_reached=float(d["t"][-1]) if d["t"].size else 0.0,
                   t_end=args.t_end, wall_s=time.perf_counter() - t0, steps=int(d["step"][-1]) if d["step"].size else 0,
                   wall_guarded=int(np.sum(d["wall_guarded"])), max_speed=float(d["max_speed"].max()) if d["t"].size else 0.0)
        if diagnosis == "ok" and "gauges" not in over:  # the scene's four gauges
            rec.update(scores(h5))
        with log.open("a") as fh:
            fh.write(json.dumps(rec) + "\n")
        print(f"{args.tag} factor {f}: {diagnosis[:100]} (t = {rec['t_reached']:.2f} s, {rec['wall_s']:.0f} s)", flush=True)
    meta = folder / "meta.json"
    meta.write_text(json.dumps(dict(tag=args.tag, d0=args.d0, scheme=args.scheme, dt_mode=args.dt_mode, over=over,
                                    t_end=args.t_end, code=code_version(jaxsph),
                                    command=" ".join(sys.argv)), indent=2))


def report(args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tags = {}
    for meta in sorted(Path(args.work).glob("*/meta.json")):
        m = json.loads(meta.read_text())
        runs = [json.loads(line) for line in (meta.parent / "results.jsonl").read_text().splitlines()]
        for r in runs:  # members recorded before the scores were
            h5 = member_path(meta.parent, r["factor"])
            if r["diagnosis"] == "ok" and "mean_nrmse" not in r and h5.exists():
                r.update(scores(h5))
        failed = [r for r in runs if r["diagnosis"] != "ok"]
        scored = [r for r in runs if "mean_nrmse" in r]
        tags[m["tag"]] = dict(m, runs=runs, members=len(runs), failed=len(failed),
                              failed_factors=[r["factor"] for r in failed],
                              wall_guarded=sum(r["wall_guarded"] for r in runs),
                              mean_nrmse=mean_sd(r["mean_nrmse"] for r in scored),
                              g4_ritter_rms=mean_sd(r["g4_ritter_rms"] for r in scored),
                              wall_s_ok_median=statistics.median(r["wall_s"] for r in runs if r["diagnosis"] == "ok")
                              if len(runs) > len(failed) else None)
    out = Path(args.results)
    path = write(args.name, dict(tags=tags), out)
    fig, ax = plt.subplots(figsize=(10, 4))
    for k, (tag, t) in enumerate(tags.items()):
        fs = [r["factor"] for r in t["runs"]]
        ts = [r["t_reached"] for r in t["runs"]]
        ax.plot(fs, ts, "os^vd"[k % 5], mfc="none", label=f"{tag}: {t['failed']} of {t['members']} failed")
    ax.set(xlabel="step (adaptive: its bound) / the scene's fixed step", ylabel="time reached [s]",
           title="CADAM ensembles: where each run stopped")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the axes: many ensembles
    fig.tight_layout()
    fig.savefig(out / f"{args.name}.png", dpi=120)
    for tag, t in tags.items():
        fig_ = lambda k: f"{t[k]['mean']:.4f} +- {t[k]['sd']:.4f}" if t[k] else "-"
        print(f"{tag}: {t['failed']} of {t['members']} failed {t['failed_factors']}; completed members: mean nRMSE "
              f"{fig_('mean_nrmse')}, G4 against Ritter {fig_('g4_ritter_rms')}")
    print(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("run", "report"))
    ap.add_argument("--tag", default="default")
    ap.add_argument("--d0", type=float, default=0.15)
    ap.add_argument("--scheme", default="2nd-1st")
    ap.add_argument("--factors", type=float, nargs="+", default=list(FACTORS))
    ap.add_argument("--dt-mode", choices=("adaptive", "fixed"), default="adaptive")
    ap.add_argument("--over", default="{}", help="JSON of scene / Config overrides")
    ap.add_argument("--t-end", type=float, default=40.0)
    ap.add_argument("--work", default="/work/jaxsph_runs/robustness")
    ap.add_argument("--results", default=str(RESULTS))
    ap.add_argument("--name", default="robustness")
    args = ap.parse_args(argv)
    (run if args.what == "run" else report)(args)


if __name__ == "__main__":
    main()
