"""The still tank at long steps: which option carries the growth of the free-surface mode.

  python benchmarks/long_step.py variants [--d0 2.5] [--dt 1.0] [--t-end 2] --tag T  '{}' '{"reproject": 4}' ...
  python benchmarks/long_step.py jacobian [--d0 2.5] [--dts 0.0005 0.0138] --tag T  '{}' ...

``variants``: the paper's tank (R = 6 cm) with jaxsph.STILL_WATER, the adaptive step (dt its
cap; 1 s: the force limit sets it) and one JSON set of overrides per run (scene or Config
keys); records the fastest particle at quarters of t_end, steps, PPE and re-projection
iterations, and how a failed run stopped. ``jacobian``: the one-step map d(xi, zeta, u, v)_{n+1}
/ d(xi, zeta, u, v)_n of the fluid particles (jax.jacfwd, flags and neighbor list held) about the
state after ``--settle`` s at the paper's step, at fixed dt; its largest eigenvalues and where
the leading modes live (the weight on free-surface particles). Results:
benchmarks/results/long_step/<mode>_<tag>.json.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np

from common import RESULTS, write

import jax

jax.config.update("jax_enable_x64", True)

import jaxsph  # noqa: E402
from jaxsph import driver, io, scenes, solver  # noqa: E402
from jaxsph import state as st  # noqa: E402

OUT = RESULTS / "long_step"


def scene(args, overrides, **fixed):
    opts = dict(jaxsph.STILL_WATER, **fixed)
    opts.update(overrides)
    return scenes.hydrostatic(**dict(dict(rsin=args.rsin, d0=args.d0), **opts))


def variants(args, work: Path):
    rows = []
    for k, text in enumerate(args.sets):
        sc = scene(args, json.loads(text), adaptive_dt=True, dt=args.dt, output_interval=args.t_end)
        out = work / f"{args.tag}_{k}.h5"
        out.unlink(missing_ok=True)
        t0, err = time.time(), None
        try:
            jaxsph.run(sc, t_end=args.t_end, out=out, chunk=50, progress=False)
        except jaxsph.SimulationError as e:
            err = str(e).split(";")[0]
        d = io.read_diagnostics(out)
        t = d["t"]
        at = {}
        for q in (0.25, 0.5, 0.75, 1.0):
            i = np.searchsorted(t, q * args.t_end - 1e-9)
            at[f"{q:g}"] = float(d["max_speed"][min(i, len(t) - 1)]) if len(t) and t[-1] >= q * args.t_end - 1e-9 else None
        rows.append(dict(overrides=json.loads(text), steps=int(len(t)), t_reached=float(t[-1]) if len(t) else 0.0,
                         dt_median=float(np.median(d["dt"])) if len(t) else None,
                         ppe_iterations_median=float(np.median(d["ppe_iterations"])) if len(t) else None,
                         reproject_iterations_median=float(np.median(d["reproject_iterations"])) if len(t) else None,
                         max_speed_at_fraction_of_t_end=at, stopped=err, wall_s=time.time() - t0))
        print(json.dumps(rows[-1]), flush=True)
    return rows


def jacobian(args):
    rows = []
    for text in args.sets:
        sc = scene(args, json.loads(text))
        s0 = jaxsph.run(sc, t_end=args.settle, progress=False)
        nbrs = driver._allocate(solver.search_for(sc.config), s0)
        step = solver.make_step(sc.config)
        fl = np.flatnonzero(np.asarray(s0.kind) == st.FLUID)
        nf = len(fl)
        free = np.asarray(s0.free_surface)[fl]
        for dt in args.dts:
            params = sc.params._replace(dt=dt)

            def f(z):
                xi, ze, u, v = z.reshape(4, nf)
                s = s0._replace(xi=s0.xi.at[fl].set(xi), zeta=s0.zeta.at[fl].set(ze), u=s0.u.at[fl].set(u),
                                v=s0.v.at[fl].set(v))
                (s1, _), _ = step((s, nbrs), params)
                return jax.numpy.concatenate([s1.xi[fl], s1.zeta[fl], s1.u[fl], s1.v[fl]])

            z0 = jax.numpy.concatenate([s0.xi[fl], s0.zeta[fl], s0.u[fl], s0.v[fl]])
            t0 = time.time()
            lam, vec = np.linalg.eig(np.asarray(jax.jit(jax.jacfwd(f))(z0)))
            o = np.argsort(-np.abs(lam))[:6]
            modes = []
            for k in o:
                w = (np.abs(vec[:, k].reshape(4, nf)) ** 2).sum(0)
                modes.append(dict(abs=float(abs(lam[k])), angle_rad=float(np.angle(lam[k])),
                                  free_surface_weight=float(w[free].sum() / w.sum())))
            rows.append(dict(overrides=json.loads(text), dt=dt, n_fluid=nf, n_free=int(free.sum()),
                             eigenvalues_above_1=int(np.sum(np.abs(lam) > 1 + 1e-9)), leading=modes,
                             wall_s=time.time() - t0))
            print(json.dumps(rows[-1]), flush=True)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=("variants", "jacobian"))
    ap.add_argument("sets", nargs="+", help="JSON overrides of STILL_WATER, one run each ('{}': the set alone)")
    ap.add_argument("--d0", type=float, default=2.5)
    ap.add_argument("--rsin", type=float, default=6.0)
    ap.add_argument("--dt", type=float, default=1.0, help="variants: the adaptive step's cap [s]")
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--settle", type=float, default=0.05, help="jacobian: s at the paper's step first")
    ap.add_argument("--dts", type=float, nargs="+", default=[0.0005, 0.0138], help="jacobian: fixed steps [s]")
    ap.add_argument("--tag", required=True)
    ap.add_argument("--work", type=Path, default=Path("runs/long_step"))
    ap.add_argument("--results", type=Path, default=OUT)
    args = ap.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    rows = variants(args, args.work) if args.mode == "variants" else jacobian(args)
    write(f"{args.mode}_{args.tag}", dict(d0=args.d0, rsin=args.rsin, t_end=args.t_end, rows=rows), args.results)


if __name__ == "__main__":
    main()
