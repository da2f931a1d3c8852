"""How many SPH(2) rows the close-pair guard (min_pair_distance = 0.5 d0) takes from the 0.02 m run on
the dam breaks' defaults (run.sh), at its snapshots every 4 s: the fluid rows the other guards keep
and the close-pair guard rejects, and those the other guards reject, on the pairs at the snapshot's
positions (operators.pairs, the step's frame), the correction matrix as the step guards it. A count
of rows at snapshots, not of every step. Reads the run's HDF5 (not committed; compare.py's path).
python benchmarks/results/cadam_2026-12-25_defaults_0.02/rows_probe.py > rows_probe.out"""
import importlib.util
import json
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

jax.config.update("jax_enable_x64", True)
import jaxsph  # noqa: E402
from jaxsph import io, scenes  # noqa: E402
from jaxsph import operators as op  # noqa: E402

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("compare_0p02", HERE / "compare.py")
compare = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compare)
H5 = compare.H5


def main():
    scene = scenes.cadam_bump(d0=0.02, scheme="2nd-1st", adaptive_dt=True, courant=0.3, ppe_tol=1e-4,
                              dt=0.0029493400725830988)
    names, times = io.snapshot_times(str(H5))
    rows = []
    for target in (4.0, 8.0, 12.0, 16.0, 20.0, 24.0, 28.0, 32.0, 36.0, 40.0):
        step = int(names[int(np.argmin(np.abs(np.asarray(times) - target)))])
        config, s, nbrs = jaxsph.restore(scene, str(H5), step)
        d0 = config.d0
        fluid = np.asarray(s.kind) == 0
        pr = op.pairs(s.xi, s.zeta, jnp.full(s.xi.shape, d0 * d0), nbrs.idx, jnp.asarray(config.h))
        guard = dict(min_neighbors=config.min_neighbors, max_cond=config.max_cond)
        corr = op.corrected_kernel_gradient(pr, **guard)
        kw = dict(max_spread=config.max_stencil_spread, max_pair_share=config.max_pair_share, **guard)
        ok_other = np.asarray(op.sph2(pr, corr, **kw).ok)
        ok_all = np.asarray(op.sph2(pr, corr, min_distance=config.min_pair_distance * d0, **kw).ok)
        row = dict(step=step, t=float(s.t), fluid=int(fluid.sum()),
                   rejected_by_the_other_guards=int(np.sum(fluid & ~ok_other)),
                   rejected_by_the_close_pair_guard_only=int(np.sum(fluid & ok_other & ~ok_all)))
        rows.append(row)
        print(row, flush=True)
    (HERE / "rows_probe.json").write_text(json.dumps(dict(command="python " + str(Path(__file__).relative_to(
        HERE.parent.parent.parent)), run=str(H5), rows=rows), indent=1))


if __name__ == "__main__":
    main()
