"""The one-step gain of every flagged particle's horizontal velocity at the seeded state (step 484 of
probe20.h5), LONG_STEP with surface XSPH 0.1 / 0.5: five steps each, every fifth surface particle perturbed
together by 0.01 cm/s (2.5 cm apart, beyond each other's support); prints the distribution and where gain > 1."""
import json, sys, jax
jax.config.update("jax_enable_x64", True)
import numpy as np
from jaxsph import driver, io, scenes, solver
from jaxsph import coordinates as co
extra = json.load(open("/work/jaxsph_runs/s43/hydro_extra_phys.json"))
snap = io.read_snapshot("probe20.h5", "00000484")
for eps in (0.1, 0.5):
    sc = scenes.hydrostatic(rsin=20.0, d0=0.5, scheme="2nd-1st", **dict(extra, xsph_eps=eps))
    s = driver._state_from_snapshot(snap, sc.state)
    nbrs = solver.search_for(sc.config).allocate(s.xi, s.zeta, sc.params.bathymetry)
    step = jax.jit(solver.make_step(sc.config))
    u0 = np.asarray(step((s, nbrs), sc.params)[0][0].u)
    surf = np.nonzero(np.asarray(s.free_surface))[0]
    surf = surf[np.argsort(np.asarray(s.xi)[surf])]
    gain = np.zeros(surf.size)
    for k in range(5):
        sel = surf[k::5]
        u1 = np.asarray(step((s._replace(u=s.u.at[sel].add(0.01)), nbrs), sc.params)[0][0].u)
        gain[k::5] = (u1[sel] - u0[sel]) / 0.01
    x = np.asarray(s.xi)[surf]
    print(json.dumps(dict(xsph_eps=eps, n=int(surf.size), gain_min=float(gain.min()), gain_median=float(np.median(gain)),
                          gain_max=float(gain.max()), above_1=int((gain > 1).sum()),
                          where_above_1=[[round(float(a), 2), round(float(g), 3)] for a, g in zip(x, gain) if g > 1],
                          gain_9044=float(gain[list(surf).index(9044)]))), flush=True)
