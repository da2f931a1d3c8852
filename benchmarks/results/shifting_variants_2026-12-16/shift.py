"""Still tank with STILL_WATER but shifting on: rms speed over steps, by SHIFT_MODE."""
import sys; sys.path.insert(0, "/work/jaxsph_runs/s15/wt")
import numpy as np, jax
jax.config.update("jax_enable_x64", True)
import jaxsph
from jaxsph import scenes, solver, coordinates as co
R = float(sys.argv[1]); d0 = float(sys.argv[2]); n = int(sys.argv[3]); import json; extra = json.loads(sys.argv[4]) if len(sys.argv) > 4 else {}
sc = scenes.hydrostatic(rsin=R, d0=d0, **{**jaxsph.STILL_WATER, "shifting": True, **extra})
cfg, prm, s = sc.config, sc.params, sc.state
search = solver.search_for(cfg); nbrs = search.allocate(s.xi, s.zeta, extra_capacity=8)
step = jax.jit(solver.make_step(cfg))
fluid = np.asarray(s.kind) == 0
for k in range(n):
    (s, nbrs), info = step((s, nbrs), prm)
    if (k + 1) % max(n // 10, 1) == 0 or k < 3:
        x, y = (np.asarray(a) for a in co.to_physical(s.xi, s.zeta, prm.bathymetry))
        sp = np.hypot(np.asarray(s.u), np.asarray(s.v)); sp[~fluid] = 0
        j = int(np.argmax(sp))
        p = np.asarray(s.p); ex = prm.rho0 * prm.gravity * (50 - y); e = (p - ex)[fluid]
        print(f"step {k+1} vrms {np.sqrt(np.mean(sp[fluid]**2)):.3g} vmax {sp[j]:.3g}@({x[j]:.1f},{y[j]:.1f}) L2 {np.sqrt(np.mean(e**2))/np.sqrt(np.mean(ex[fluid]**2)):.3g} status {int(s.status)}", flush=True)
        if int(s.status): break
