"""kick_probe.py's step 6430 again from the same state (the snapshot of step 6400, 29 steps on), with
Config.min_pair_distance = R_MIN (x d0: the SPH(2) rows with a neighbor closer than R_MIN d0 take
Espanol-Revenga's stencil). Prints the step's largest speed and pressure for each R_MIN (0: off, the
code as it ran). A replay of one step, not a run.
python benchmarks/results/cadam_2026-12-25_guard_0.03/close_pair_probe.py > close_pair_probe.out"""
import dataclasses
import importlib.util
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

jax.config.update("jax_enable_x64", True)
from jaxsph import operators as op  # noqa: E402
from jaxsph import solver  # noqa: E402

_spec = importlib.util.spec_from_file_location("kick_probe", Path(__file__).resolve().parent / "kick_probe.py")
kick_probe = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(kick_probe)
scene, config, search, s, nbrs = kick_probe.before_the_kick()
fluid = np.asarray(s.kind) == 0
p0 = op.pairs(s.xi, s.zeta, jnp.full(s.xi.shape, config.d0**2), nbrs.idx, jnp.asarray(config.h))
dist2 = np.where(np.asarray(p0.mask), np.asarray(p0.dx) ** 2 + np.asarray(p0.dy) ** 2, np.inf)
for r_min in (0.0, 0.4, 0.5, 0.6):
    cfg = dataclasses.replace(config, min_pair_distance=r_min)
    (s1, _), info = jax.jit(solver.make_step(cfg))((s, nbrs), scene.params)
    close = int(np.sum(np.any(dist2 < (r_min * config.d0) ** 2, axis=1) & fluid))
    print(f"min_pair_distance {r_min}: step {int(s1.step)} max speed {float(info['max_speed']):.2f} m/s, max p "
          f"{float(np.max(np.asarray(s1.p)[fluid])):.0f} Pa, PPE it {int(info['ppe_iterations'])}, "
          f"fluid rows with a neighbor that close: {close}")
