"""PPE solver study: the hydrostatic system after a short run, solved by each Krylov method.

For both schemes: matrix asymmetry ||A - A^T||_F / ||A||_F (small case, A materialised), and for
each method (bicgstab, cg, scipy_gmres, scipy_bicgstab) and preconditioner (Jacobi, multigrid)
from a cold start (x0 = 0) and a warm start (the previous step's pressure): iterations, true
relative residual, wall time.

Usage: python benchmarks/ppe.py [--d0 1.0] [--rsin 6] [--warmup 200] [--preconds jacobi multigrid]
"""
from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import jax
import jax.numpy as jnp
import numpy as np

from common import write

import jaxsph  # noqa: F401  (float64)
from jaxsph import pressure, scenes, solver


def study(scheme, d0, rsin, warmup, methods, tol, preconds):
    scene = scenes.hydrostatic(rsin=rsin, d0=d0, scheme=scheme)
    search = solver.search_for(scene.config)
    nb = search.allocate(scene.state.xi, scene.state.zeta)
    (s, nb), _ = solver.simulate_jit(scene.config, scene.params, scene.state, nb, warmup)
    step = solver.make_step(scene.config)
    _, info = jax.jit(lambda c, p: step(c, p, capture=True))((s, nb), scene.params)
    ppe = info["ppe"]
    out = {"scheme": scheme, "d0": d0, "rsin": rsin, "unknowns": int(ppe.unknown.sum()), "methods": []}
    unknown = np.asarray(ppe.unknown)
    if unknown.sum() <= 4000:
        a = np.asarray(jax.jacfwd(pressure.matvec(ppe))(jnp.zeros(unknown.size)))[np.ix_(unknown, unknown)]
        d = np.diag(a)
        out["asymmetry"] = float(np.linalg.norm(a - a.T) / np.linalg.norm(a))
        out["asymmetry_jacobi_scaled"] = float(np.linalg.norm(a / d[:, None] - (a / d[:, None]).T)
                                               / np.linalg.norm(a / d[:, None]))
    cells = solver.multigrid_cells(scene.config)
    for method, precond in itertools.product(methods, preconds):
        for start, guess in (("cold", jnp.zeros_like(s.p)), ("warm", s.p)):
            mgr = (cells, s.xi, s.zeta) if precond == "multigrid" else None
            f = jax.jit(lambda g: pressure.solve(ppe, g, method=method, tol=tol, maxiter=5000, multigrid=mgr))
            r = f(guess)[0]
            jax.block_until_ready(r)
            t0 = time.perf_counter()
            for _ in range(3):
                r = f(guess)[0]
                jax.block_until_ready(r)
            out["methods"].append(dict(method=method, precond=precond, start=start, iterations=int(r.iterations),
                                       residual=float(r.residual), initial_residual=float(r.initial_residual),
                                       seconds=(time.perf_counter() - t0) / 3))
            print(scheme, out["methods"][-1], flush=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--d0", type=float, default=1.0)
    ap.add_argument("--rsin", type=float, default=6.0)
    ap.add_argument("--warmup", type=int, default=200)
    ap.add_argument("--tol", type=float, default=1e-8)
    ap.add_argument("--methods", nargs="+", default=["bicgstab", "cg", "scipy_gmres", "scipy_bicgstab"])
    ap.add_argument("--preconds", nargs="+", default=["jacobi", "multigrid"], choices=("jacobi", "multigrid"))
    ap.add_argument("--results", type=Path, default=None, help="where the JSON goes")
    args = ap.parse_args()
    rows = [study(sch, args.d0, args.rsin, args.warmup, args.methods, args.tol, args.preconds) for sch in ("2nd-1st", "0th-0th")]
    print(write(f"ppe_d{args.d0:g}_R{args.rsin:g}", {"rows": rows, "tol": args.tol, "preconds": args.preconds}, *([args.results] if args.results else [])))


if __name__ == "__main__":
    main()
