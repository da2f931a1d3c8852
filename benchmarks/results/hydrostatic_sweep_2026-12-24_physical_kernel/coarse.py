"""d0 = 2.5 cm, R = 24 cm, STILL_WATER at the scene's fixed step: the frame's kernel against the physical one."""
import sys, time, numpy as np, jax
jax.config.update("jax_enable_x64", True)
import jaxsph
from jaxsph import scenes, solver, coordinates as co
from jaxsph.scenes.hydrostatic import pressure_errors
R = float(sys.argv[1]); n_chunks = int(sys.argv[2]); chunk = 50
for frame in ("computational", "physical"):
    sc = scenes.hydrostatic(rsin=R, d0=2.5, kernel_frame=frame, **jaxsph.STILL_WATER)
    nbrs = solver.search_for(sc.config).allocate(sc.state.xi, sc.state.zeta)
    s = sc.state; t0 = time.time()
    for k in range(n_chunks):
        (s, nbrs), info = solver.simulate_jit(sc.config, sc.params, s, nbrs, chunk)
        f = np.asarray(s.kind) == 0
        x, y = (np.asarray(a) for a in co.to_physical(s.xi, s.zeta, sc.params.bathymetry))
        e = pressure_errors(x[f], y[f], np.asarray(s.p)[f], bed=sc.params.bathymetry)
        vmax = float(np.max(np.hypot(np.asarray(s.u), np.asarray(s.v))[f]))
        print(frame, f"t={float(s.t):.3f} status={int(s.status)} l2={e['l2']:.4g} vmax={vmax:.3g} n={s.xi.shape[0]} wall={time.time()-t0:.1f}", flush=True)
        if int(s.status): break
