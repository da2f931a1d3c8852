"""The paper's §5.2 flume (dam break over a triangular sill): both schemes at affordable
resolutions, compared as the paper's Figs. 7-10 do (water level at G1-G3 against time, the free
surface around the sill), and the paper's claim that 2nd-1st changes less with d0 than 0th-0th.

  python benchmarks/sill_flume.py run --d0 2 --scheme 2nd-1st [--t-end 45] [--work DIR]
  python benchmarks/sill_flume.py report [--work DIR]   # JSON + PNG under benchmarks/results

The experiment's series are not public, so nothing here is compared with measurements: the
figures are the schemes and resolutions against each other. Runs are resumable (HDF5 in --work).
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
from jaxsph.scenes.dambreak import arrival_time, ritter_arrival, ritter_volume_arrival  # noqa: E402

H0 = 11.1  # the reservoir depth [cm] (scenes.dambreak_sill's h0)
GATE, SILL_TOE, CREST = 239.0, 400.0, 445.0  # [cm]
CREST_TIMES = (5.0, 12.0, 45.0)  # [s]
SCHEMES = ("0th-0th", "2nd-1st")
WINDOWS = ((5.0, 15.0), (15.0, 30.0), (30.0, 45.0))  # [s] for the wave-decay figure
SURFACE_TIMES = (1.0, 2.0, 4.0, 8.0, 16.0, 45.0)  # [s] for the free-surface figure


def tag(scheme, d0):
    return f"sill_{scheme}_d{d0:g}"


def run(args):
    scene = scenes.dambreak_sill(d0=args.d0, scheme=args.scheme)
    run_resumable(scene, tag(args.scheme, args.d0), args.t_end, Path(args.work), scheme=args.scheme, d0=args.d0)


def gauge_metrics(g, d0) -> dict:
    """Per gauge: the first rise of 0.02 H0 and of d0 / 2 above the initial depth, and for gauges
    before the sill (dry bed from the gate) the time Ritter's solution reaches each depth there
    (``ritter_arrival``; the 0.02 H0 rise is mostly single tip particles, d0 / 2 a film half a
    particle thick) and when its first d0^2 of water has passed (``ritter_volume_arrival``); the
    level's standard deviation in each of WINDOWS (how much the waves have decayed) and mean, and
    its mean over the last 5 s covered."""
    out = {}
    for n, r in g.items():
        t, level = r["t"], r["level"]
        arrivals = {}
        for key, depth in (("0.02H0", 0.02 * H0), ("d0/2", 0.5 * d0)):
            seen = arrival_time(t, r["depth"], depth)
            ritter = ritter_arrival(r["x"] - GATE, depth, 980.0, H0) if GATE < r["x"] < SILL_TOE else None
            arrivals[key] = dict(depth=depth, t=seen, ritter=ritter, error=(seen / ritter - 1) if ritter else None)
        if GATE < r["x"] < SILL_TOE:  # the first rise against Ritter's front resolved to one particle (d0^2)
            first = ritter_volume_arrival(r["x"] - GATE, d0 * d0, 980.0, H0)
            arrivals["0.02H0"].update(ritter_particle=first, error_particle=arrivals["0.02H0"]["t"] / first - 1)
        inside = {f"{a:g}-{b:g}": level[(t >= a) & (t < b)] for a, b in WINDOWS if t[-1] >= b - 1e-6}
        late = t >= t[-1] - 5.0
        out[n] = dict(x=r["x"], arrival=arrivals, level_std={k: float(v.std()) for k, v in inside.items()},
                      level_mean={k: float(v.mean()) for k, v in inside.items()}, final_level=float(level[late].mean()))
    return out


def snapshots_near(h5, times) -> dict:
    """{t: the snapshot nearest t, or None where the run has not reached t}."""
    names, ts = io.snapshot_times(h5)
    return {t: io.read_snapshot(h5, names[int(np.argmin(np.abs(ts - t)))]) if ts[-1] >= t - 1e-6 else None
            for t in times}


def beyond_crest(h5, times=CREST_TIMES) -> dict:
    """{t: fraction of the fluid particles beyond the sill's crest (x > 445 cm)} at the snapshots
    nearest each of ``times`` covered: how much of the reservoir the flow has carried over."""
    out = {}
    for t, snap in snapshots_near(h5, times).items():
        if snap is not None:
            fluid = snap["kind"] == 0
            out[f"{t:g}"] = float(np.mean(snap["x"][fluid] > CREST))
    return out


def resolution_change(rows) -> list:
    """For each scheme and each pair of resolutions run to a common time: the RMS difference of
    each gauge's level record between them / H0 (the paper: smaller for 2nd-1st), the change of
    each window's mean level / H0 (finer minus coarser; the wave phases left out) and of the
    fraction carried beyond the crest."""
    out = []
    for scheme in SCHEMES:
        runs = sorted(((m, g) for m, g in rows if m["scheme"] == scheme), key=lambda mg: -mg[0]["d0"])
        for i, (ma, ga) in enumerate(runs):
            for mb, gb in runs[i + 1:]:
                t_hi = min(ma["t_reached"], mb["t_reached"])
                rms = {}
                for n in ga:
                    t = ga[n]["t"][ga[n]["t"] <= t_hi]
                    diff = np.interp(t, gb[n]["t"], gb[n]["level"]) - ga[n]["level"][: t.size]
                    rms[n] = float(np.sqrt(np.mean(diff**2)) / H0)
                ka, kb = ma["gauges"], mb["gauges"]
                mean = {n: {w: (kb[n]["level_mean"][w] - ka[n]["level_mean"][w]) / H0 for w in ka[n]["level_mean"]
                            if w in kb[n]["level_mean"]} for n in ka}
                crest = {t: mb["beyond_crest"][t] - ma["beyond_crest"][t] for t in ma["beyond_crest"] if t in mb["beyond_crest"]}
                out.append(dict(scheme=scheme, d0=[ma["d0"], mb["d0"]], t_compared=t_hi, rms_change=rms,
                                window_mean_change=mean, beyond_crest_change=crest))
    return out


def level_figure(plt, rows, path):
    """Paper Figs. 9-10: water level at G1-G3 against time, one column per scheme, one line per d0."""
    names = sorted({n for _, g in rows for n in g})
    fig, axes = plt.subplots(len(names), 2, figsize=(11, 2.5 * len(names)), sharex=True, sharey="row", squeeze=False)
    for j, scheme in enumerate(SCHEMES):
        for meta, g in sorted((mg for mg in rows if mg[0]["scheme"] == scheme), key=lambda mg: -mg[0]["d0"]):
            for i, n in enumerate(names):
                axes[i, j].plot(g[n]["t"], g[n]["level"], lw=0.8, label=f"d0 = {meta['d0']:g} cm")
        axes[0, j].set_title(scheme)
        axes[-1, j].set_xlabel("t [s]")
    for i, n in enumerate(names):
        x = next(g[n]["x"] for _, g in rows)
        axes[i, 0].set_ylabel(f"{n} (x = {x:g} cm)\nwater level [cm]")
    for ax in axes[0]:
        if ax.lines:
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def surface_figure(plt, work, rows, path):
    """Paper Figs. 7-8: fluid particles over the sill (x 300-560 cm) at SURFACE_TIMES, each scheme
    at its finest resolution, with the bed."""
    finest = {s: min((m for m, _ in rows if m["scheme"] == s), key=lambda m: m["d0"], default=None) for s in SCHEMES}
    reached = max(m["t_reached"] for m in finest.values() if m)
    times = [t for t in SURFACE_TIMES if t <= reached + 1e-6] or [reached]
    fig, axes = plt.subplots(len(times), 1, figsize=(10, 1.6 * len(times)), sharex=True, squeeze=False)
    x_bed = np.linspace(300.0, 560.0, 521)
    bed = scenes.dambreak_sill(d0=min(m["d0"] for m in finest.values() if m)).params.bathymetry  # its rounding
    for ax, t in zip(axes[:, 0], times):
        ax.fill_between(x_bed, -1.0, np.asarray(bed(x_bed)), color="0.8")
        for (scheme, meta), colour in zip(finest.items(), ("tab:blue", "tab:red")):
            if meta is None or meta["t_reached"] < t - 1e-6:
                continue
            snap = snapshots_near(work / f"{meta['name']}.h5", [t])[t]
            fluid = (snap["kind"] == 0) & (snap["x"] >= 300.0)
            ax.plot(snap["x"][fluid], snap["y"][fluid], ".", ms=1.0, color=colour,
                    label=f"{scheme}, d0 = {meta['d0']:g} cm")
        ax.text(0.005, 0.75, f"t = {t:g} s", transform=ax.transAxes)
        ax.set_ylim(-1.0, 13.0)
        ax.set_ylabel("y [cm]")
    axes[0, 0].legend(fontsize=7, loc="upper right", markerscale=6)
    axes[-1, 0].set_xlabel("x [cm]")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def report(args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    work, out = Path(args.work), Path(args.results)
    rows = []
    for side in sorted(work.glob("sill_*.json")):
        h5 = side.with_suffix(".h5")
        if not h5.exists():
            continue
        meta = json.loads(side.read_text())
        d = io.read_diagnostics(h5)
        g = io.read_gauges(h5)
        meta.update(name=side.stem, t_reached=float(d["t"][-1]), steps=int(d["step"][-1]),
                    ppe_iterations_mean=float(d["ppe_iterations"].mean()),
                    volume_drift=float(d["fluid_volume"][-1] / d["fluid_volume"][0] - 1),
                    us_per_particle_step=1e6 * meta["wall_s"] / (int(d["step"][-1]) * meta["particles"]),
                    gauges=gauge_metrics(g, meta["d0"]), beyond_crest=beyond_crest(h5))
        rows.append((meta, g))
    out.mkdir(parents=True, exist_ok=True)
    level_figure(plt, rows, out / "sill_flume_levels.png")
    surface_figure(plt, work, rows, out / "sill_flume_surface.png")
    change = resolution_change(rows)
    path = write("sill_flume", {"runs": [m for m, _ in rows], "resolution_change": change}, out)
    for m, _ in rows:
        print(m["name"], f"t {m['t_reached']:.2f} s, {m['steps']} steps, wall {m['wall_s']:.0f} s,",
              f"volume {m['volume_drift']:+.1e}, {m['diagnosis'][:60]}, beyond the crest {m['beyond_crest']}")
        for n, v in m["gauges"].items():
            arr = ", ".join(f"{k} at {a['t']:.3f} s" + (f" (Ritter {a['ritter']:.3f} s, {a['error']:+.1%})"
                                                         if a["ritter"] else "")
                            + (f" (Ritter's first d0^2 {a['ritter_particle']:.3f} s, {a['error_particle']:+.1%})"
                               if "ritter_particle" in a else "") for k, a in v["arrival"].items())
            print("  ", n, arr, "std", {k: round(s, 3) for k, s in v["level_std"].items()},
                  f"final {v['final_level']:.2f} cm")
    for c in change:
        print("change", c["scheme"], c["d0"], {n: round(v, 4) for n, v in c["rms_change"].items()},
              "window means", {n: {w: round(v, 3) for w, v in m.items()} for n, m in c["window_mean_change"].items()},
              "beyond crest", {t: round(v, 3) for t, v in c["beyond_crest_change"].items()})
    print(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=("run", "report"))
    ap.add_argument("--d0", type=float, default=2.0)
    ap.add_argument("--scheme", default="2nd-1st", choices=SCHEMES)
    ap.add_argument("--t-end", type=float, default=45.0)
    ap.add_argument("--work", default="/work/jaxsph_runs/sill_flume")
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    run(args) if args.mode == "run" else report(args)


if __name__ == "__main__":
    main()
