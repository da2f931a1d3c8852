"""A lead, not a fix: kick_probe.py's step 6430 again from the same state (the snapshot of step 6400,
29 steps on), with the SPH(2) rows that have a neighbor closer than R_MIN d0 also given
Espanol-Revenga's stencil (operators.sph2 wrapped here; no such Config option exists). Prints the
step's largest speed and pressure for each R_MIN (0: the code as it is).
python benchmarks/results/cadam_2026-12-25_guard_0.03/close_pair_probe.py > close_pair_probe.out"""
import jax
import jax.numpy as jnp
import numpy as np

jax.config.update("jax_enable_x64", True)
import jaxsph  # noqa: E402
from jaxsph import operators as op  # noqa: E402
from jaxsph import scenes, solver  # noqa: E402

H5 = ("/work/jaxsph_runs/s53/guard/cadam_work/"
      "cadam_2nd-1st_d0.03_adaptive_dtTrue_courant0.3_dt0.004424010108874648_ppe_tol0.0001.h5")
scene = scenes.cadam_bump(d0=0.03, scheme="2nd-1st", adaptive_dt=True, courant=0.3, ppe_tol=1e-4,
                          dt=0.004424010108874648)
config, s, nbrs = jaxsph.restore(scene, H5, 6400)
search = solver.search_for(config)
(s, nbrs), _ = jaxsph.driver.advance(config, scene.params, s, nbrs, 29, None, search)
real = op.sph2
for r_min in (0.0, 0.4, 0.5, 0.6):
    def guarded(p, c, r_min=r_min, **kw):
        out = real(p, c, **kw)
        close = jnp.any(p.mask & (p.r < r_min * config.d0), axis=1)
        es = op.espanol_revenga_stencil(p).coef
        keep = ~close[:, None, None]
        return out._replace(ok=out.ok & ~close, second=op.Stencil(out.second.idx, jnp.where(keep, out.second.coef, es)))
    op.sph2 = guarded
    (s1, _), info = jax.jit(solver.make_step(config))((s, nbrs), scene.params)
    fluid = np.asarray(s.kind) == 0
    print(f"R_MIN {r_min}: step {int(s1.step)} max speed {float(info['max_speed']):.2f} m/s, max p "
          f"{float(np.max(np.asarray(s1.p)[fluid])):.0f} Pa, PPE it {int(info['ppe_iterations'])}, rows with a neighbor "
          f"closer: {int(np.sum(np.asarray(jnp.any(op.pairs(s.xi, s.zeta, jnp.full(s.xi.shape, config.d0**2), nbrs.idx, jnp.asarray(config.h)).r < max(r_min, 1e-9) * config.d0, axis=1)) & fluid))}")
op.sph2 = real
