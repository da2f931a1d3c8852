"""The linear response (also to a vertical displacement) of one step at the seeded state (step 484, particle #9044): the change of #9044's
velocity after one step per unit horizontal displacement (stiffness, 1/s^2 after / dt) and per unit
horizontal velocity (the step's gain), for Config overrides given as JSON."""
import json, sys, jax
jax.config.update("jax_enable_x64", True)
import numpy as np, jax.numpy as jnp
from jaxsph import driver, io, scenes, solver
i = 9044
extra = json.load(open("/work/jaxsph_runs/s43/hydro_extra_phys.json"))
for arg in sys.argv[1:]:
    over = json.loads(arg)
    sc = scenes.hydrostatic(rsin=20.0, d0=0.5, scheme="2nd-1st", **dict(extra, **over))
    s = driver._state_from_snapshot(io.read_snapshot("probe20.h5", "00000484"), sc.state)
    search = solver.search_for(sc.config)
    nbrs = search.allocate(s.xi, s.zeta, sc.params.bathymetry)
    step = jax.jit(solver.make_step(sc.config))
    def after(st):
        (n, _), info = step((st, nbrs), sc.params)
        return np.asarray(n.u), np.asarray(n.v), float(info["dt"])
    u0, v0, dt = after(s)
    eps, du = 1e-3, 1e-2  # cm, cm/s
    ux, vx, _ = after(s._replace(xi=s.xi.at[i].add(eps)))
    uu, vu, _ = after(s._replace(u=s.u.at[i].add(du)))
    uz, vz, _ = after(s._replace(zeta=s.zeta.at[i].add(eps)))  # a vertical displacement (zeta at fixed xi)
    print(json.dumps(dict(over=over, dt=dt, stiffness_xx=(ux[i] - u0[i]) / eps / dt, stiffness_yx=(vx[i] - v0[i]) / eps / dt,
                          stiffness_xy=(uz[i] - u0[i]) / eps / dt, stiffness_yy=(vz[i] - v0[i]) / eps / dt,
                          gain_uu=(uu[i] - u0[i]) / du, gain_vu=(vu[i] - v0[i]) / du,
                          neighbours_moved=int(np.sum(np.abs(ux - u0) > 1e-3 * np.abs(ux[i] - u0[i]))))), flush=True)
