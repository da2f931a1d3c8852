"""Twin experiments: recover a bed from synthetic gauge records with jaxsph.inverse.

  python benchmarks/inverse.py sill    [--iterations 50]   # (a) sill height and position, dam break
  python benchmarks/inverse.py wave --frozen-ds --max-cond 300 --t-record 0.6   # (a') the same under a wave
  python benchmarks/inverse.py wave --max-cond 300 --t-record 0.2 --optimizer lbfgs --extra '{"ds_smooth": 0.2}' --extra-tag dss0.2
                                                           # (a') met: the C1 stabilizer onset
  python benchmarks/inverse.py spline  [--iterations 40]   # (b) spline knots, sloshing tank
  python benchmarks/inverse.py ... --small                 # the suite's smoke size

(a) A dam break (reservoir 6 cm deep, 15 cm long) over a triangular sill 2 cm high between 30
and 40 cm, gauges 45 and 52 cm downstream of it, d0 = 0.5 cm, records of --t-record s (1 s: the
front, which runs at about half of 2 sqrt(g H0) here, passes both gauges). Records from the true sill;
the fit starts from height 1.5 cm, shifted by +2 cm. With --pool L the bed downstream of the gate
holds still water L cm deep, so a bore runs over the sill instead of a dry-bed front. Target: both within 2 % (position relative
to the sill length) in at most 50 iterations.
(a') The same two parameters under a gentle flow: a sloshing tank 40 cm x 10 cm (surface
10 + 1.5 cos(pi x / 40) cm) over a sill 3 cm high at 14-26 cm, gauges at 30 and 36 cm (--gauge-x), d0 = 1 cm,
dt = 2 ms; the fit starts from height 2.4 cm shifted by +2 cm. --frozen-ds and --max-cond set
Config.ds_gradient=False and Config.max_cond (the gradient settings of benchmarks/tangent_growth.py),
--fs-width Config.free_surface_width (the blended free surface: a run continuous in the bed).
(b) A sloshing tank 20 cm wide, 10 cm deep, over a natural cubic spline with 7 knots; the fit
starts from a flat bed and sees the free-surface level at M = 2, 4, 8 gauges; reports the error
per knot against M. Shifting and (unless --ds) the dynamic stabilizer are off: with the
stabilizer on, the gradient norm of this case reached 1e6-1e11 (a non-smooth map); --frozen-ds
and --max-cond apply here as in (a').
Each run writes benchmarks/results/inverse_<case>.json and .png with the wall time of each fit.
Fits run with OPS shifting off (jaxsph.inverse explains why); in (a) the dynamic stabilizer is
on (without it the dam-break front goes through the bed) and the gradient at the starting point
is checked against central finite differences.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import jaxsph  # noqa: E402
from common import RESULTS, sill_bed, sloshing_over_sill, write  # noqa: E402
from jaxsph import bathymetry as bm  # noqa: E402
from jaxsph import inverse, scenes  # noqa: E402


def sill_case(args):
    """(a) dam break over the sill (see the module docstring)."""
    d0 = args.d0 or (1.0 if args.small else 0.5)
    steps = int(round(args.t_record / (3e-4 * d0 / 0.5)))

    def make_bed(theta):
        s = theta["shift"]
        return bm.TriangularSill(30.0 + s, 35.0 + s, 40.0 + s, theta["height"], 2.0)

    wet = args.pool > 0  # a pool downstream of the gate: a bore instead of a dry-bed front
    sc = scenes.dambreak_sill(d0=d0, length=60.0, gate=15.0, h0=6.0, sill=(30.0, 35.0, 40.0), sill_height=2.0,
                              pool_level=args.pool, pool_from=15.0 if wet else 60.0, dt=3e-4 * d0 / 0.5, rounding=2.0,
                              gauges=(("A", 45.0), ("B", 52.0)), shifting=False, clamp_pressure=False,
                              **_overrides(args))
    return _two_parameter_fit(args, "sill", sc, steps, make_bed, truth={"height": 2.0, "shift": 0.0},
                              theta0={"height": 1.5, "shift": 2.0}, bounds={"height": (0.2, 4.0), "shift": (-8.0, 8.0)},
                              sill_length=10.0, depth_scale=6.0, x_range=(20.0, 50.0), extra=dict(pool_level=args.pool))


def wave_case(args):
    """(a') the sill under a sloshing wave (see the module docstring)."""
    d0 = args.d0 or (2.0 if args.small else 1.0)
    steps = int(round(args.t_record / (2e-3 * d0)))

    make_bed = lambda theta: sill_bed(theta["height"], theta["shift"])
    truth = {"height": 3.0, "shift": 0.0}
    sc = sloshing_over_sill(d0, make_bed(truth), gauge_x=args.gauge_x, amplitude=args.amplitude, **_overrides(args))
    return _two_parameter_fit(args, "wave", sc, steps, make_bed, truth=truth, theta0={"height": 2.4, "shift": 2.0},
                              bounds={"height": (0.5, 5.5), "shift": (-6.0, 6.0)}, sill_length=12.0,
                              depth_scale=10.0, x_range=(0.0, 40.0), extra={"amplitude": args.amplitude})


def _overrides(args) -> dict:
    out = {"ds_gradient": not args.frozen_ds, **(json.loads(args.extra) if args.extra else {})}
    if args.max_cond:
        out["max_cond"] = args.max_cond
    if args.fs_width is not None:
        out["free_surface_width"] = args.fs_width
    return out


def _two_parameter_fit(args, case, sc, steps, make_bed, *, truth, theta0, bounds, sill_length, depth_scale,
                       x_range, extra):
    """Records from the true (height, shift), a gradient check at theta0, an Adam fit; the
    position error is relative to the sill length."""
    observe = inverse.simulation_loss(sc, steps, make_bed, lambda info, s: jnp.zeros(()))
    key = {"depth": "gauges", "level": "levels"}[args.observe]
    record = _recorder(observe, truth, key)
    obs = record(truth)

    def misfit(info, s):
        return jnp.mean((info[key] - obs) ** 2) / depth_scale**2 * 1e4

    loss = inverse.simulation_loss(sc, steps, make_bed, misfit)
    rel = lambda t: {"height": abs(t["height"] - truth["height"]) / truth["height"],
                     "shift": abs(t["shift"] - truth["shift"]) / sill_length}
    head = dict(case=case, observe=args.observe, optimizer=args.optimizer, small=args.small, d0=sc.config.d0, t_record=args.t_record, steps=steps,
                gauges=[list(g) for g in sc.config.gauges],
                extra_config=json.loads(args.extra) if args.extra else {},
                particles=int(sc.state.xi.size), frozen_ds=args.frozen_ds, max_cond=sc.config.max_cond,
                free_surface_width=sc.config.free_surface_width, **extra)
    if args.scan:  # the landscape around the truth (the grid holds it)
        nh, ns = args.scan
        heights = np.linspace(truth["height"] * 2 / 3, truth["height"] * 4 / 3, nh)
        shifts = np.linspace(*(5 / 6 * np.asarray(bounds["shift"])), ns)
        return dict(head, truth=truth, start=theta0, scan=_scan(args, loss, truth, theta0, heights, shifts))
    scan = None
    if args.scan_start:  # a grid over the bounds' interior (not holding the truth), the fit from its best point
        nh, ns = args.scan_start
        heights, shifts = (np.linspace(*bounds[n], k + 2)[1:-1] for n, k in (("height", nh), ("shift", ns)))
        if np.isclose(heights, truth["height"]).any() and np.isclose(shifts, truth["shift"]).any():
            raise SystemExit(f"--scan-start {nh} {ns}: the grid holds the true bed; pick other sizes")
        if args.multistart:
            res, ms = _multistart(args, loss, truth, heights, shifts, bounds, rel)
            grid = _grid_report(args, heights, shifts, res.grid, ms["grid_wall_s"], truth, res.starts)
            out = dict(head, truth=truth, multistart=ms, scan=grid, loss=ms["starts"][ms["best_start"]]["loss"])
            _plot_fit(args, out, sc, make_bed, record, obs, res.starts[ms["best_start"]], ms["fitted"], truth, x_range)
            return out
        scan = _scan(args, loss, truth, theta0, heights, shifts)
        theta0 = {k: scan["lowest"][0][k] for k in ("height", "shift")}
        print("fit starts from the grid's best point", theta0, flush=True)
    if args.start:
        theta0 = dict(zip(("height", "shift"), args.start))
    check = None if args.small else _fd_check(loss, theta0, ("height", "shift"), args.fd_eps)  # the smoke size skips it
    if args.check_only:
        return dict(head, start=theta0, gradient_check=check)
    t0 = time.perf_counter()
    res = inverse.fit(loss, theta0, optimizer=args.optimizer, learning_rate=args.lr or 0.1, iterations=args.iterations,
                      bounds=bounds, progress=True)
    wall = time.perf_counter() - t0
    th = {k: float(v) for k, v in res.theta.items()}
    hist = [{k: float(v) for k, v in t.items()} for t in res.thetas]
    first_within = next((i for i, t in enumerate(hist) if max(rel(t).values()) <= 0.02), None)
    out = dict(head, truth=truth, start=theta0, fitted=th, relative_error=rel(th),
               first_iteration_within_2pct=first_within, loss=res.loss.tolist(), thetas=hist, wall_s=wall,
               s_per_iteration=wall / max(res.iterations, 1), gradient_check=check,
               target_met=first_within is not None and first_within <= 50, scan=scan)
    _plot_fit(args, out, sc, make_bed, record, obs, theta0, th, truth, x_range)
    return out


def _scan(args, loss, truth, theta0, heights, shifts):
    """The loss on the grid heights x shifts (``inverse.grid_search``) and ``_grid_report``."""
    t0 = time.perf_counter()
    _, grid = inverse.grid_search(loss, {"height": heights, "shift": shifts})
    return _grid_report(args, heights, shifts, grid, time.perf_counter() - t0, truth, [theta0])


def _grid_report(args, heights, shifts, grid, wall, truth, starts):
    """The grid's contour plot (with the truth and the starts) and its five lowest points."""
    order = np.argsort(grid, axis=None)[:5]
    lowest = [{"height": float(heights[i // len(shifts)]), "shift": float(shifts[i % len(shifts)]),
               "loss": float(grid.flat[i])} for i in order]
    print("scan lowest", lowest, flush=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    cs = ax.contourf(shifts, heights, np.log10(np.maximum(grid, 1e-6)), 20, cmap="viridis")
    fig.colorbar(cs, label="log10 loss")
    ax.plot(truth["shift"], truth["height"], "w*", ms=12, label="truth")
    for i, t in enumerate(starts):
        ax.plot(t["shift"], t["height"], "r^", ms=8, label="start" + ("s" if len(starts) > 1 else "") if i == 0 else None)
        if len(starts) > 1:
            ax.annotate(str(i), (t["shift"], t["height"]), color="r", fontsize=8, xytext=(4, 4), textcoords="offset points")
    ax.set_xlabel("sill shift [cm]"); ax.set_ylabel("sill height [cm]")
    ax.set_title(f"gauges at {args.gauge_x[0]:g}, {args.gauge_x[1]:g} cm; {args.t_record:g} s records", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(Path(args.results) / f"inverse_{args.case}{tag_of(args)}{'_grid' if args.scan_start else ''}.png", dpi=110)
    plt.close(fig)
    return {"heights": np.asarray(heights).tolist(), "shifts": np.asarray(shifts).tolist(), "loss": grid.tolist(),
            "lowest": lowest, "evaluations": int(grid.size), "wall_s": wall}


def _multistart(args, loss, truth, heights, shifts, bounds, rel):
    """``inverse.multistart`` from the grid's --multistart lowest local minima, the --iterations
    shared between them; per start: where it began and ended, and the first iteration within 2 %."""
    res = inverse.multistart(loss, {"height": heights, "shift": shifts}, starts=args.multistart,
                             iterations=args.iterations, optimizer=args.optimizer, learning_rate=args.lr or 0.1,
                             bounds=bounds, progress=True)
    rows, spent = [], 0
    for start, f in zip(res.starts, res.fits):
        r = f.partial if isinstance(f, inverse.FitError) else f
        row = dict(start=start, error=str(f) if isinstance(f, inverse.FitError) else None)
        if r is not None:
            hist = [{k: float(v) for k, v in t.items()} for t in r.thetas]
            within = next((i for i, t in enumerate(hist) if max(rel(t).values()) <= 0.02), None)
            row.update(fitted=hist[-1], relative_error=rel(hist[-1]), final_loss=float(r.loss[-1]), loss=r.loss.tolist(),
                       thetas=hist, iterations=r.iterations, wall_s=r.wall_s, first_iteration_within_2pct=within,
                       iterations_before=spent)
            spent += r.iterations
        rows.append(row)
    best = min((i for i, row in enumerate(rows) if "final_loss" in row), key=lambda i: rows[i]["final_loss"])  # res.best
    fit_wall = sum(row.get("wall_s", 0.0) for row in rows)
    grid_wall = res.wall_s - fit_wall
    print("multistart: best start", best, rows[best]["fitted"], "of", len(rows), flush=True)
    return res, dict(starts=rows, best_start=best, iterations_total=spent, grid_wall_s=grid_wall, wall_s=res.wall_s,
                     fitted=rows[best]["fitted"], relative_error=rows[best]["relative_error"],
                     target_met=max(rows[best]["relative_error"].values()) <= 0.02 and spent <= 50)


def _recorder(observe, truth, key="gauges"):
    """theta -> gauge records (steps, G), jitted: depths (key "gauges") or levels ("levels");
    the run with the true bed must succeed."""
    run = jax.jit(lambda th: observe(th)[1])
    status = int(run(truth)["status"])
    if status:
        raise SystemExit(f"the run with the true bed failed: {jaxsph.state.describe(status)}")
    return lambda th: run(th)[key]


def _fd_check(loss, theta, names, eps=(1e-6,)):
    """Reverse-mode gradient against central differences at each step size in eps: on a rough
    forward map the small steps see the roughness, the large ones the trend an optimizer follows.
    For each pair of runs it also records the first step at which their free-surface particle
    counts differ (a flag flip: a jump the gradient does not see) and their largest gauge gap."""
    vg = jax.jit(jax.value_and_grad(lambda t: loss(t)[0]))
    f = jax.jit(loss)
    _, g = vg(theta)
    out = {}
    for n in names:
        rows = []
        for e in eps:
            tp, tm = dict(theta), dict(theta)
            tp[n] = theta[n] + e
            tm[n] = theta[n] - e
            (lp, ap), (lm, am) = f(tp), f(tm)
            fd = float(lp - lm) / (2 * e)
            differ = np.flatnonzero(np.asarray(ap["free_surface_count"]) != np.asarray(am["free_surface_count"]))
            rows.append({"eps": e, "central_fd": fd, "rel": abs(float(g[n]) - fd) / max(abs(fd), 1e-30),
                         "first_flag_difference_step": int(differ[0]) if differ.size else None,
                         "max_gauge_gap": float(np.max(np.abs(np.asarray(ap["gauges"]) - np.asarray(am["gauges"]))))})
        out[n] = {"reverse": float(g[n]), "fd": rows}
    print("gradient check", out, flush=True)
    return out


def tag_of(args) -> str:
    spline = args.case == "spline" and not args.small
    return ((("_ds" if args.ds else "") + (f"_{args.steps}steps" if args.steps != 300 else "") if spline else "")
            + ("_small" if args.small else f"_d{args.d0:g}" if args.d0 else "") + (f"_pool{args.pool:g}" if args.pool else "")
            + (f"_t{args.t_record:g}" if args.t_record != 1.0 else "") + ("_frozen_ds" if args.frozen_ds else "")
            + (f"_cond{args.max_cond:g}" if args.max_cond else "") + (f"_fsw{args.fs_width:g}" if args.fs_width is not None else "")
            + (f"_gauges{args.gauge_x[0]:g}-{args.gauge_x[1]:g}" if tuple(args.gauge_x) != (30.0, 36.0) else "")
            + (f"_{args.extra_tag}" if args.extra_tag else "") + ("_level" if args.observe == "level" else "")
            + (f"_amp{args.amplitude:g}" if args.amplitude != 1.5 else "") + ("_lbfgs" if args.optimizer == "lbfgs" else "")
            + (f"_at{args.start[0]:g},{args.start[1]:g}" if args.start else "") + ("_check" if args.check_only else "") + ("_scan" if args.scan else "")
            + (f"_scanstart{args.scan_start[0]}x{args.scan_start[1]}" if args.scan_start else "")
            + (f"_multistart{args.multistart}" if args.multistart else ""))


def _plot_fit(args, out, sc, make_bed, rec, obs, theta0, th, truth, x_range):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(14, 3.6))
    x = np.linspace(*x_range, 400)
    for lab, t, st in (("true", truth, "k-"), ("initial", theta0, "r--"), ("fitted", th, "b:")):
        ax[0].plot(x, np.asarray(make_bed({k: jnp.asarray(v) for k, v in t.items()}).h(jnp.asarray(x))), st, label=lab)
    ax[0].set_xlabel("x [cm]"); ax[0].set_ylabel("bed h [cm]"); ax[0].legend()
    ax[1].semilogy(out["loss"]); ax[1].set_xlabel("iteration"); ax[1].set_ylabel("loss")
    t_axis = np.arange(1, out["steps"] + 1) * float(sc.params.dt)
    for i, name in enumerate(("A", "B")):
        ax[2].plot(t_axis, np.asarray(obs)[:, i], "k-", lw=1, label=f"{name} observed" if i == 0 else None)
        ax[2].plot(t_axis, np.asarray(rec({k: jnp.asarray(v) for k, v in theta0.items()}))[:, i], "r--", lw=1,
                   label="initial" if i == 0 else None)
        ax[2].plot(t_axis, np.asarray(rec({k: jnp.asarray(v) for k, v in th.items()}))[:, i], "b:", lw=1.5,
                   label="fitted" if i == 0 else None)
    ax[2].set_xlabel("t [s]"); ax[2].set_ylabel(f"gauge {args.observe} [cm]"); ax[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(Path(args.results) / f"inverse_{args.case}{tag_of(args)}.png", dpi=110)


def spline_case(args):
    small = args.small
    d0 = 2.0 if small else 1.0
    steps = 100 if small else args.steps
    knots_x = np.linspace(0.0, 20.0, 7)
    truth = jnp.asarray([0.0, 1.5, 2.5, 1.0, -1.0, 0.5, 1.5])
    make_bed = lambda k: bm.CubicSpline(jnp.asarray(knots_x), k)
    rows = []
    for m in ((2,) if small else args.gauges):
        xs = np.linspace(20.0 / (2 * m), 20.0 - 20.0 / (2 * m), m)
        sc = scenes.sloshing(width=20.0, depth=10.0, amplitude=1.0, d0=d0, bathymetry=make_bed(jnp.zeros(7)),
                             gauges=tuple((f"g{i}", float(x)) for i, x in enumerate(xs)), shifting=False, clamp_pressure=False,
                             dynamic_stabilizer=args.ds, **_overrides(args))
        observe = inverse.simulation_loss(sc, steps, make_bed, lambda info, s: jnp.zeros(()), capacity_factor=3.0)
        obs = _recorder(observe, truth)(truth)
        loss = inverse.simulation_loss(sc, steps, make_bed, lambda info, s: jnp.mean((info["gauges"] - obs) ** 2) * 1e2,
                                       capacity_factor=3.0)
        t0 = time.perf_counter()
        try:
            res = inverse.fit(loss, jnp.zeros(7), optimizer=args.optimizer, learning_rate=args.lr or 0.1,
                              iterations=args.iterations, bounds=(-4.0, 4.0), progress=True)
        except inverse.FitError as e:
            if e.partial is None:
                rows.append(dict(gauges=m, gauge_x=xs.tolist(), error=str(e), wall_s=time.perf_counter() - t0))
                continue
            res, stopped = e.partial, str(e)  # report the last good iterate
        else:
            stopped = None
        wall = time.perf_counter() - t0
        fitted = np.asarray(res.theta)
        rows.append(dict(gauges=m, gauge_x=xs.tolist(), fitted=fitted.tolist(), stopped=stopped,
                         error_per_knot=(fitted - np.asarray(truth)).tolist(),
                         rms_error=float(np.sqrt(np.mean((fitted - np.asarray(truth)) ** 2))),
                         loss=res.loss.tolist(), wall_s=wall, iterations=res.iterations))
    return dict(case="spline", small=small, dynamic_stabilizer=args.ds, d0=d0, steps=steps, knots_x=knots_x.tolist(), truth=np.asarray(truth).tolist(),
                fits=rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", choices=("sill", "wave", "spline"))
    ap.add_argument("--iterations", type=int, default=50)
    ap.add_argument("--lr", type=float, default=None)
    ap.add_argument("--optimizer", choices=("adam", "lbfgs"), default="adam",
                    help="(a, a'): optax Adam (learning rate --lr) or L-BFGS (zoom line search)")
    ap.add_argument("--small", action="store_true")
    ap.add_argument("--steps", type=int, default=300, help="(b): steps of each run (dt 2e-3 s)")
    ap.add_argument("--gauges", type=int, nargs="+", default=[2, 4, 8], help="(b): gauge counts")
    ap.add_argument("--t-record", type=float, default=1.0, help="(a): length of the gauge records [s]")
    ap.add_argument("--pool", type=float, default=0.0,
                    help="(a): still-water level downstream of the gate [cm] (0: dry bed)")
    ap.add_argument("--ds", action="store_true", help="(b): dynamic stabilizer on (default off: a smooth map)")
    ap.add_argument("--d0", type=float, default=None, help="(a): particle spacing [cm] (default 0.5)")
    ap.add_argument("--frozen-ds", action="store_true",
                    help="(a, b): Config.ds_gradient=False: the dynamic stabilizer held fixed in the gradient")
    ap.add_argument("--max-cond", type=float, default=None, help="(a, b): Config.max_cond (default 1e6)")
    ap.add_argument("--fs-width", type=float, default=None,
                    help="(a, b): Config.free_surface_width (default 0.05: blended, continuous; 0: flagged Dirichlet rows)")
    ap.add_argument("--gauge-x", type=float, nargs=2, default=(30.0, 36.0),
                    help="(a'): the two gauges' x [cm] (default 30 and 36, downstream of the sill)")
    ap.add_argument("--observe", choices=("depth", "level"), default="depth",
                    help="(a, a'): what the gauges record: the water depth above the bed, or the free-surface "
                         "elevation h(x_g) + depth (what a gauge fixed to the flume measures over an unknown bed)")
    ap.add_argument("--amplitude", type=float, default=1.5,
                    help="(a'): the sloshing wave's initial surface amplitude [cm] (default 1.5)")
    ap.add_argument("--fd-eps", type=float, nargs="+", default=[1e-6], help="(a): central-difference steps")
    ap.add_argument("--check-only", action="store_true", help="(a): the gradient check, no fit")
    ap.add_argument("--start", type=float, nargs=2, default=None, metavar=("HEIGHT", "SHIFT"),
                    help="(a, a'): start (and gradient check) at this sill height and shift [cm]")
    ap.add_argument("--scan", type=int, nargs=2, default=None, metavar=("NH", "NS"),
                    help="(a, a'): the loss on an NH x NS grid of (height, shift) instead of a fit")
    ap.add_argument("--scan-start", type=int, nargs=2, default=None, metavar=("NH", "NS"),
                    help="(a, a'): start the fit from the best point of an NH x NS grid over the bounds")
    ap.add_argument("--multistart", type=int, default=None, metavar="K",
                    help="(a, a'; with --scan-start): fit from the grid's K lowest local minima, --iterations shared")
    ap.add_argument("--extra", default="", help="JSON of further Config options for the scenes, e.g. jaxsph.STILL_WATER's")
    ap.add_argument("--extra-tag", default="", help="suffix naming the --extra set in the results file")
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    if args.multistart and not args.scan_start:
        ap.error("--multistart K needs --scan-start NH NS (the grid its starts come from)")
    Path(args.results).mkdir(parents=True, exist_ok=True)
    out = {"sill": sill_case, "wave": wave_case, "spline": spline_case}[args.case](args)
    path = write(f"inverse_{args.case}{tag_of(args)}", out, Path(args.results))
    print(path)


if __name__ == "__main__":
    main()
