"""Operator benchmark: time per particle of the neighbor list, SPH(2) set-up and stencils.

For each N and dtype: a jittered lattice (0.1 d0), h = 1.2 d0, cutoff 2h, skin 0.3 d0.
  neighbors_rebuild   one jitted update that rebuilds the list (skin 0, particles moved; the
                      default packed rebuild, neighbors.pack)
  neighbors_rebuild_jaxmd  the same with jax-md's own Dense rebuild (the same list)
  neighbors_reuse     one jitted update inside the skin (displacement check only)
  walk_rebuilds       rebuilds counted over 100 steps of a random walk of 0.02 d0 per step
  sph2_setup          pairs + first-order correction + SPH(2) stencils (the geometric set-up)
  stencil_sph2        applying the (N, K, 3) second-derivative stencil to one field
  stencil_laplacian   applying the scalar transformed-Laplacian stencil (one PPE matvec)
  recompute_sph2      pairs + set-up + one application (what a stencil application avoids)
  inverses_closed     determinants and inverses of N 2 x 2 and N 3 x 3 matrices in closed form
                      (operators.det_adjugate, what the set-up's guards use)
  inverses_lapack     the same with jnp.linalg.det and inv (LAPACK's batched LU)
Compile time (first call minus steady state) is reported separately. Results go to
benchmarks/results/operators.json and operators.png; the table in benchmarks/README.md is made
from them.

Usage: python benchmarks/operators.py [--sizes 10000 40000 160000] [--repeats 5] [--out DIR]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import jax

jax.config.update("jax_enable_x64", True)
import jax.numpy as jnp
import numpy as np

from common import RESULTS, timeit, write
from jaxsph import accuracy as acc
from jaxsph import bathymetry as bm
from jaxsph import coordinates as co
from jaxsph import operators as op
from jaxsph.neighbors import NeighborSearch

H = 1.2
SKIN = 0.3


def setup(x, y, vol, idx, h):
    p = op.pairs(x, y, vol, idx, h)
    c = op.corrected_kernel_gradient(p)
    return op.sph2(p, c), op.first_order_gradient_stencil(p, c)


@jax.jit
def sph2_setup(x, y, vol, idx, h):
    s, g1 = setup(x, y, vol, idx, h)
    return s.second.coef, s.gradient.coef, g1.coef


@jax.jit
def laplacian_coef(x, y, vol, idx, h, b):
    s, g1 = setup(x, y, vol, idx, h)
    return co.laplacian_stencil(s.second, g1, b.dh(x), b.d2h(x)).coef


@jax.jit
def apply(idx, coef, phi):
    return op.Stencil(idx, coef)(phi)


@jax.jit
def recompute(x, y, vol, idx, h, phi):
    return setup(x, y, vol, idx, h)[0].second(phi)


def bench(n, dtype, repeats):
    side = int(round(np.sqrt(n)))
    x, y, vol = acc.jittered_lattice(side, side, 1.0, 0.1, seed=0)
    n = x.size
    cast = lambda a: jnp.asarray(a, dtype)
    x, y, vol = cast(x), cast(y), cast(vol)
    h = cast(H)
    lower, upper = (-3.0, -3.0), (side + 3.0, side + 3.0)
    res = {"n": n, "dtype": jnp.dtype(dtype).name}

    # neighbor lists: with a skin (reuse) and without (every update rebuilds)
    skin = NeighborSearch(lower, upper, 2 * H, skin=SKIN)
    bare = NeighborSearch(lower, upper, 2 * H, skin=0.0)
    nb_skin = skin.allocate(x, y)
    nb_bare = bare.allocate(x, y)
    rng = np.random.default_rng(1)
    x2 = x + cast(rng.uniform(-0.05, 0.05, n))
    up_skin, up_bare = jax.jit(skin.update), jax.jit(bare.update)
    f, t = timeit(up_bare, x2, y, nb_bare, repeats=repeats)
    res["neighbors_rebuild"], res["compile_neighbors"] = t, f - t
    jaxmd = NeighborSearch(lower, upper, 2 * H, skin=0.0, packed=False)
    res["neighbors_rebuild_jaxmd"] = timeit(jax.jit(jaxmd.update), x2, y, nb_bare, repeats=repeats)[1]
    f, t = timeit(up_skin, x2, y, nb_skin, repeats=repeats)
    res["neighbors_reuse"] = t
    res["capacity_k"] = int(nb_skin.idx.shape[1])
    res["mean_neighbors"] = float(jnp.mean(jnp.sum(nb_bare.idx < n, 1)))
    rebuilds, xw, yw, nb = 0, x, y, nb_skin
    for _ in range(100):
        xw = xw + cast(rng.normal(0, 0.02, n))
        yw = yw + cast(rng.normal(0, 0.02, n))
        rebuilds += int(skin.needs_rebuild(xw, yw, nb))
        nb = up_skin(xw, yw, nb)
    res["walk_rebuilds_per_100"] = rebuilds

    idx = nb_bare.idx
    f, t = timeit(sph2_setup, x, y, vol, idx, h, repeats=repeats)
    res["sph2_setup"], res["compile_sph2_setup"] = t, f - t
    c2, _, _ = sph2_setup(x, y, vol, idx, h)
    phi = cast(np.sin(np.asarray(x) / 7) * np.cos(np.asarray(y) / 5))
    f, t = timeit(apply, idx, c2, phi, repeats=repeats)
    res["stencil_sph2"], res["compile_stencil"] = t, f - t
    cl = laplacian_coef(x, y, vol, idx, h, bm.Sinusoidal(cast(6.0)))
    _, t = timeit(apply, idx, cl, phi, repeats=repeats)
    res["stencil_laplacian"] = t
    f, t = timeit(recompute, x, y, vol, idx, h, phi, repeats=repeats)
    res["recompute_sph2"] = t
    m2, m3 = (cast(rng.standard_normal((n, k, k)) + 2 * np.eye(k)) for k in (2, 3))
    res["inverses_closed"] = timeit(inverses_closed, m2, m3, repeats=repeats)[1]
    res["inverses_lapack"] = timeit(inverses_lapack, m2, m3, repeats=repeats)[1]
    return res


@jax.jit
def inverses_closed(m2, m3):
    return [(d, a / d[:, None, None]) for d, a in map(op.det_adjugate, (m2, m3))]


@jax.jit
def inverses_lapack(m2, m3):
    return [(jnp.linalg.det(m), jnp.linalg.inv(m)) for m in (m2, m3)]


KEYS = ("neighbors_rebuild", "neighbors_rebuild_jaxmd", "neighbors_reuse", "sph2_setup", "stencil_sph2",
        "stencil_laplacian", "recompute_sph2", "inverses_closed", "inverses_lapack")


def table(rows):
    head = "| N | dtype | K | " + " | ".join(KEYS) + " | rebuilds / 100 walk steps | compile (nbrs / set-up / stencil) s |"
    lines = [head, "|" + "---|" * (len(KEYS) + 5)]
    for r in rows:
        us = " | ".join(f"{1e6 * r[k] / r['n']:.3g}" for k in KEYS)
        lines.append(f"| {r['n']} | {r['dtype']} | {r['capacity_k']} | {us} | {r['walk_rebuilds_per_100']} | "
                     f"{r['compile_neighbors']:.2f} / {r['compile_sph2_setup']:.2f} / {r['compile_stencil']:.2f} |")
    return "\n".join(lines)


def plot(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, dt in zip(axes, ("float32", "float64")):
        sel = [r for r in rows if r["dtype"] == dt]
        for k in KEYS:
            ax.loglog([r["n"] for r in sel], [1e6 * r[k] / r["n"] for r in sel], "o-", label=k)
        ax.set(title=dt, xlabel="particles N", ylabel="microseconds per particle")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000, 40_000, 160_000])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args()
    rows = []
    for n in args.sizes:
        for dtype in (jnp.float32, jnp.float64):
            rows.append(bench(n, dtype, args.repeats))
            print(table(rows[-1:]).splitlines()[-1], flush=True)
    path = write("operators", {"rows": rows, "units": "seconds per call; table: microseconds per particle"},
                 args.out)
    plot(rows, args.out / "operators.png")
    print(table(rows))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
