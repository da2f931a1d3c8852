"""The pair-share guard on the member run's failing step: the share max_j c_ij / sum_j c_ij over the
PPE's unknown fluid rows at step 5351, then step 5352 and a replay from step 5200 with the guard."""
import sys, dataclasses
import numpy as np
import jax, jax.numpy as jnp
jax.config.update("jax_enable_x64", True)
from jaxsph import scenes, io, solver, driver, state as st
from jaxsph.solver import search_for, simulate_jit, size_multigrid

P = '/work/jaxsph_runs/s50/cadam_work/cadam_2nd-1st_d0.02_adaptive_dtTrue_courant0.3_dt0.0028_ppe_tol0.0001.h5'
scene = scenes.cadam_bump(d0=0.02, scheme="2nd-1st", courant=0.3, ppe_tol=1e-4, adaptive_dt=True, dt=0.0028)
config0, params = scene.config, scene.params
snap = io.read_snapshot(P, "00005200")
s = driver._state_from_snapshot(snap, scene.state)
search = search_for(config0)
nbrs = driver._allocate(search, s, int(snap.get("neighbor_capacity", 0)) or None, int(snap.get("cell_capacity", 0)) or None, params.bathymetry)
config0 = size_multigrid(config0, s, nbrs)
b = params.bathymetry

def chunk(config, s, nbrs, t_stop, n=200):
    nbrs = driver._rebuild_jit(search, s, nbrs, b)
    return simulate_jit(config, params, s, nbrs, n, jnp.asarray(t_stop, s.t.dtype))

(s0, nb0), _ = chunk(config0, s, nbrs, 7.52089)
print("at step", int(s0.step))
(_, _), inf = jax.jit(lambda c, p: solver.make_step(config0)(c, p, capture=True))((s0, nb0), params)
ppe = inf["ppe"]
coef = np.asarray(ppe.matrix.coef[..., 0]); unk = np.asarray(ppe.unknown); fluid = np.asarray(s0.kind) == st.FLUID
rows = unk & fluid
share = coef.max(1)[rows] / coef.sum(1)[rows]
free = np.asarray(s0.free_surface)
print(f"unknown fluid rows {rows.sum()}: share percentiles 50/90/99/99.9/max:",
      np.round(np.percentile(share, [50, 90, 99, 99.9, 100]), 3), "rows above 0.5/0.7/0.9/1.0:",
      [int((share > x).sum()) for x in (0.5, 0.7, 0.9, 1.0)])
for x in [float(a) for a in sys.argv[1:]]:
    cfg = dataclasses.replace(config0, max_pair_share=x)
    (s1, _), i1 = jax.jit(solver.make_step(cfg))((s0, nb0), params)
    print(f"max_pair_share {x}: step 5352 max speed {float(i1['max_speed']):.3f} m/s, max p {float(jnp.max(jnp.where(s1.kind == 0, s1.p, 0))):.4g} Pa, PPE {int(i1['ppe_iterations'])} it")
    sr, nr = s, nbrs
    for _ in range(3):  # 600 steps from 5200 with the guard
        (sr, nr), ir = chunk(cfg, sr, nr, 40.0)
        a = np.asarray(ir["active"])
        print(f"   replay: step {int(sr.step)} t {float(sr.t):.4f} status {int(sr.status)} max speed {np.asarray(ir['max_speed'])[a].max():.3f}")
        if int(sr.status): break
