"""CADAM dam break over a triangular bump: water depth at G4, G10, G13, G20 against the
measured records (jaxsph/data/cadam_bump, digitized; provenance in its README).

  python benchmarks/cadam.py run --d0 0.075 --scheme 2nd-1st [--t-end 40] [--work DIR]
  python benchmarks/cadam.py report [--work DIR]      # JSON + PNG under benchmarks/results

Runs are resumable (HDF5 in --work, resumed when present; wall time accumulated in a sidecar
JSON). Nothing here is fitted to the data: the scene's parameters are the experiment's geometry
and the Table 3 rules.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import RESULTS, run_resumable, write  # noqa: E402
from jaxsph import io, scenes  # noqa: E402
from jaxsph.scenes.dambreak import CADAM_GAUGES, arrival_time, compare_gauge, ritter_arrival, ritter_depth  # noqa: E402


H0 = 0.75  # the CADAM reservoir depth [m] (scenes.cadam_bump's h0): the scale of every nRMSE
GATE, BUMP_TOE, G = 15.5, 25.5, 9.81  # [m], [m], [m/s^2]


def ritter_arrivals(data, threshold=0.02 * H0) -> dict:
    """At the gauges on the flat bed between the gate and the bump (G4, G10): the time [s] at
    which Ritter's exact frictionless dry-bed solution (instantaneous gate) first reaches
    ``threshold`` [m] of depth, and its error against the measured arrival: what any model
    without bed friction and gate opening gives for the first water."""
    out = {}
    for n, x in CADAM_GAUGES:
        if GATE < x <= BUMP_TOE and n in data:
            t = ritter_arrival(x - GATE, threshold, G, H0)
            measured = arrival_time(data[n]["t"], data[n]["depth"], threshold, base=0.0)  # a dry bed
            out[n] = {"ritter": t, "measured": measured, "error": (t - measured) / measured}
    return out


def gauge_scores(g, data) -> dict:
    """{gauge: compare_gauge(...)} of a run's gauge records g (io.read_gauges) against the data."""
    return {n: compare_gauge(g[n]["t"], g[n]["depth"], data[n]["t"], data[n]["depth"], H0) for n in data if n in g}


def tag(scheme, d0, extra):
    return f"cadam_{scheme}_d{d0:g}" + "".join(f"_{k}{v}" for k, v in sorted(extra.items()))


RITTER_WINDOW = 10.0  # [s]: at G4 Ritter's solution holds until the bump's reflected bore and the
# reservoir's back-wall reflection arrive (~11-13 s; measured G4 follows it to 12 s)


def ritter_rms(t, depth, distance=dict(CADAM_GAUGES)["G4"] - GATE, t_max=RITTER_WINDOW) -> float:
    """RMS / H0 of a depth record (t (n,) [s], depth (n,) [m]) against Ritter's exact frictionless
    dry-bed depth ``distance`` [m] downstream of the gate (G4 by default) over 0 < t <= t_max
    (at most RITTER_WINDOW, where it holds); NaN for a record that stops before t_max (a run that
    failed: fewer, earlier samples would score better)."""
    t, depth = np.asarray(t, float), np.asarray(depth, float)
    t_max = min(t_max, RITTER_WINDOW)
    if t.size == 0 or t[-1] < t_max - 1e-9:
        return float("nan")
    m = (t > 0) & (t <= t_max)
    return float(np.sqrt(np.mean((depth[m] - ritter_depth(distance, t[m], G, H0)) ** 2)) / H0)


def run_point(scheme, d0, t_end, work: Path, extra: dict) -> dict:
    """Runs (or resumes) one CADAM case in ``work``; returns its sidecar metadata."""
    scene = scenes.cadam_bump(d0=d0, scheme=scheme, **extra)
    return run_resumable(scene, tag(scheme, d0, extra), t_end, work, scheme=scheme, d0=d0, extra=extra)


def run(args):
    run_point(args.scheme, args.d0, args.t_end, Path(args.work), json.loads(args.extra) if args.extra else {})


def report(args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    work, out = Path(args.work), Path(args.results)
    data = scenes.cadam_data()
    rows = []
    for side in sorted(work.glob("cadam_*.json")):
        meta = json.loads(side.read_text())
        h5 = side.with_suffix(".h5")
        if not h5.exists():
            continue
        g = io.read_gauges(h5)
        d = io.read_diagnostics(h5)
        meta.update(t_reached=float(d["t"][-1]) if d["t"].size else 0.0, steps=int(d["step"][-1]) if d["step"].size else 0,
                    ppe_iterations_mean=float(d["ppe_iterations"].mean()) if d["step"].size else None,
                    volume_drift=float(d["fluid_volume"][-1] / d["fluid_volume"][0] - 1) if d["step"].size else None,
                    gauges=gauge_scores(g, data), g4_ritter_rms=ritter_rms(g["G4"]["t"], g["G4"]["depth"]))
        meta["name"] = side.stem
        meta.setdefault("extra", {})
        rows.append((meta, g))
    base = [(m, g) for m, g in rows if not m["extra"]]  # fixed dt, default rounding
    gauge_figure(plt, data, base, out / "cadam_gauges.png", lambda m: f"{m['scheme']} d0 = {m['d0']:g} m")
    study = rounding_study(rows)
    for scheme, d0 in sorted({(r["scheme"], r["d0"]) for r in study}):
        group = [(m, g) for m, g in rows if m["scheme"] == scheme and m["d0"] == d0 and set(m["extra"]) <= {"rounding"}]
        gauge_figure(plt, data, sorted(group, key=lambda mg: rounding_of(mg[0])),
                     out / f"cadam_rounding_{scheme}_d{d0:g}.png", lambda m: f"rounding {rounding_of(m):g} m")
    ritter = {"arrival": ritter_arrivals(data), "g4_window_s": RITTER_WINDOW,
              "g4_data_rms": ritter_rms(data["G4"]["t"], data["G4"]["depth"]),
              "g4_convergence": ritter_convergence([m for m, _ in base])}
    path = write("cadam", {"runs": [m for m, _ in rows], "rounding_study": study, "ritter": ritter}, out)
    for meta, _ in rows:
        print(meta["name"], f"t {meta['t_reached']:.2f} s", f"wall {meta['wall_s']:.0f} s",
              {n: (round(v["nrmse"], 4), round(v["arrival_error"], 3)) for n, v in meta["gauges"].items()})
    for r in study:
        print("rounding", r["scheme"], r["d0"], r["rounding"], {n: round(v, 4) for n, v in r["rms_change"].items()})
    print(f"G4 against Ritter, 0-{RITTER_WINDOW:g} s, RMS / H0: measured {ritter['g4_data_rms']:.4f}; runs",
          {m["name"]: round(m["g4_ritter_rms"], 4) for m, _ in rows}, "orders", ritter["g4_convergence"])
    for n, r in ritter["arrival"].items():
        print(f"Ritter (frictionless, instantaneous gate) first water at {n}: {r['ritter']:.2f} s against "
              f"{r['measured']:.2f} s measured ({r['error']:+.0%})")
    print(path)


def ritter_convergence(runs) -> dict:
    """{scheme: {"d0": [...], "rms": [...], "order": slope of log RMS against log d0}} of the G4
    records against Ritter, for the schemes run (fixed dt, defaults) at two or more spacings."""
    out = {}
    for scheme in sorted({m["scheme"] for m in runs}):
        pts = sorted((m["d0"], m["g4_ritter_rms"]) for m in runs if m["scheme"] == scheme and m["t_reached"] >= RITTER_WINDOW)
        if len(pts) >= 2:
            d0, rms = map(np.array, zip(*pts))
            out[scheme] = {"d0": d0.tolist(), "rms": rms.tolist(), "order": float(np.polyfit(np.log(d0), np.log(rms), 1)[0])}
    return out


def rounding_of(meta) -> float:
    """The half-width [m] of the kink rounding of a run (the scene's default is 4 d0)."""
    return float(meta["extra"].get("rounding", 4 * meta["d0"]))


def rounding_study(rows) -> list:
    """For runs that differ from a default run (same scheme, d0, fixed dt) only in the rounding
    width: the RMS change of each gauge's depth record against the default run, / H0, over the
    times both cover, beside the run's own nRMSE against the data."""
    out = []
    for m, g in rows:
        if set(m["extra"]) != {"rounding"}:
            continue
        ref = next(((mb, gb) for mb, gb in rows if not mb["extra"] and mb["scheme"] == m["scheme"]
                    and mb["d0"] == m["d0"]), None)
        if ref is None:
            continue
        change = {}
        for n in g:
            t_hi = min(g[n]["t"][-1], ref[1][n]["t"][-1])
            t = ref[1][n]["t"][ref[1][n]["t"] <= t_hi]
            diff = np.interp(t, g[n]["t"], g[n]["depth"]) - ref[1][n]["depth"][: t.size]
            change[n] = float(np.sqrt(np.mean(diff**2)) / H0)
        out.append(dict(scheme=m["scheme"], d0=m["d0"], rounding=rounding_of(m), default_rounding=rounding_of(ref[0]),
                        t_compared=float(min(m["t_reached"], ref[0]["t_reached"])), rms_change=change,
                        nrmse={n: v["nrmse"] for n, v in m["gauges"].items()},
                        nrmse_default={n: v["nrmse"] for n, v in ref[0]["gauges"].items()},
                        arrival_error={n: v["arrival_error"] for n, v in m["gauges"].items()}))
    return out


def gauge_figure(plt, data, runs, path, label):
    """Depth at each gauge against time: the measured record and one line per run."""
    fig, axes = plt.subplots(len(data), 1, figsize=(8, 2.4 * len(data)), sharex=True)
    for ax, (n, ref) in zip(axes, data.items()):
        ax.plot(ref["t"], ref["depth"], "k.", ms=3, label="experiment (CADAM, digitized)")
        for meta, g in runs:
            if n in g:
                ax.plot(g[n]["t"], g[n]["depth"], lw=1, label=label(meta))
        if GATE < ref["x"] < BUMP_TOE:  # flat dry bed from the gate: Ritter's solution until reflections
            t = np.linspace(0.05, RITTER_WINDOW, 200)
            ax.plot(t, ritter_depth(ref["x"] - GATE, t, G, H0), "k--", lw=0.8, label="Ritter (frictionless, instant gate)")
        ax.set_ylabel(f"{n} depth [m]")
        ax.text(0.01, 0.85, f"{n}: x = {ref['x']} m", transform=ax.transAxes)
    axes[0].legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=("run", "report"))
    ap.add_argument("--d0", type=float, default=0.075)
    ap.add_argument("--scheme", default="2nd-1st")
    ap.add_argument("--t-end", type=float, default=40.0)
    ap.add_argument("--extra", default="", help="JSON of extra scene parameters")
    ap.add_argument("--work", default="/work/jaxsph_runs/cadam")
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    run(args) if args.mode == "run" else report(args)


if __name__ == "__main__":
    main()
