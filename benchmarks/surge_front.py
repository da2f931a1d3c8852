"""The surge front of a collapsing column against Martin & Moyce (1952) and Koshizuka & Oka (1996).

  python benchmarks/surge_front.py [--n 10 20 40] [--schemes 2nd-1st 0th-0th] [--adaptive]
  python benchmarks/surge_front.py --small      # the suite's smoke size

``jaxsph.scenes.column_collapse`` (a = 2.25 in, n^2 = 2, tank 16 a, defaults otherwise) at a / d0 =
n particles across the column, to T = t sqrt(2 g / a) = --t-end (default 9). Each point's front
history is kept in --work (a point already there is not rerun: the script resumes). Reports, for
each point and each measured series, the front's mean speed dZ/dT over T = 2-6.3 (insensitive to
the experiment's late release) and the mean |Z / Z_data - 1|; writes results/surge_front.json and
.png (Z / a against T with the data). Nothing is fitted to the data.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import jaxsph  # noqa: E402
from common import RESULTS, write  # noqa: E402
from jaxsph.scenes import collapse  # noqa: E402

REFERENCE = "Martin & Moyce 1952, a = 2.25 in"


def run_point(n, scheme, adaptive, t_end_T, work: Path) -> dict:
    tag = f"n{n}_{scheme}" + ("_adaptive" if adaptive else "") + f"_T{t_end_T:g}"
    done = work / f"{tag}.json"
    if done.exists():
        return json.loads(done.read_text())
    a = collapse.MM_WIDTH
    extra = dict(adaptive_dt=True, dt=None) if adaptive else {}
    sc = collapse.column_collapse(d0=a / n, scheme=scheme, **extra)
    if adaptive:  # the bound: 4x the fixed step, as in the CADAM runs
        sc = sc._replace(params=sc.params._replace(dt=4.0 * sc.params.dt))
    t_end = t_end_T * collapse.time_scale(a)
    out = work / f"{tag}.h5"
    out.unlink(missing_ok=True)
    t0 = time.perf_counter()
    status = "ok"
    try:
        final = jaxsph.run(sc, t_end=t_end, out=out, chunk=100, progress=False)
        steps = int(final.step)
    except jaxsph.SimulationError as e:
        status, steps = str(e), int(e.state.step)
    wall = time.perf_counter() - t0
    T, Z = collapse.front_history(out, sc.config.d0, a)
    data = collapse.surge_front_data()
    point = dict(n=n, scheme=scheme, adaptive=adaptive, d0=sc.config.d0, particles=int(sc.state.xi.size),
                 fluid=int((np.asarray(sc.state.kind) == 0).sum()), steps=steps, wall_s=wall, status=status,
                 T=T.tolist(), Z=Z.tolist(),
                 against={k: collapse.compare_front(T, Z, v["T"], v["Z"]) for k, v in data.items()})
    done.write_text(json.dumps(point))
    return point


def plot(points, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    for name, v in collapse.surge_front_data().items():
        ax.plot(v["T"], v["Z"], "o" if "2.25" in name else ".", ms=5, label=name, color="k" if "2.25" in name else None)
    T = np.linspace(0, 10, 50)
    ax.plot(T, 1 + 2 * T, "k:", lw=1, label="Ritter: Z/a = 1 + 2T")
    for p in points:
        ax.plot(p["T"], p["Z"], "-", label=f"jaxsph {p['scheme']}, a/d0 = {p['n']}" + (" adaptive" if p["adaptive"] else ""))
    ax.set(xlabel="T = t sqrt(2g/a)", ylabel="Z / a", xlim=(0, max(max(p["T"]) for p in points) + 0.2),
           ylim=(0, None), title="Collapsing column (n^2 = 2): surge front")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, nargs="+", default=[10, 20, 40], help="particles across the column")
    ap.add_argument("--schemes", nargs="+", default=["2nd-1st", "0th-0th"])
    ap.add_argument("--adaptive", action="store_true", help="also the adaptive step (bound 4x the fixed one)")
    ap.add_argument("--t-end", type=float, default=9.0, help="end time in T = t sqrt(2 g / a)")
    ap.add_argument("--small", action="store_true")
    ap.add_argument("--work", type=Path, default=Path("/tmp/jaxsph_surge_front"))
    ap.add_argument("--results", type=Path, default=RESULTS)
    ap.add_argument("--name", default="surge_front")
    args = ap.parse_args(argv)
    if args.small:
        args.n, args.schemes, args.t_end = [6], ["2nd-1st"], 1.0
    args.work.mkdir(parents=True, exist_ok=True)
    points = [run_point(n, s, ad, args.t_end, args.work) for n in args.n for s in args.schemes
              for ad in ((False, True) if args.adaptive else (False,))]
    for p in points:
        ref = p["against"][REFERENCE]
        print(f"{p['scheme']:8s} a/d0 = {p['n']:3d}{' adaptive' if p['adaptive'] else '':9s} {p['particles']:6d} "
              f"particles {p['steps']:6d} steps {p['wall_s']:7.0f} s: speed {ref['speed']:.3f} against "
              f"{ref['speed_data']:.3f} ({ref['speed_error']:+.1%}), mean |Z/Z_data - 1| {ref['z_error']:.1%} "
              f"[{p['status'][:60]}]", flush=True)
    write(args.name, {"reference": REFERENCE, "t_end_T": args.t_end, "points": points}, args.results)
    plot(points, args.results / f"{args.name}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
