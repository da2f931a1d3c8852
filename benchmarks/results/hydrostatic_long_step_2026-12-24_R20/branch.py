"""Branches of the R = 20 cm, d0 = 0.5 cm LONG_STEP run from its snapshot at step 484 (3.00 s; probe20.h5,
a snapshot every step), the surface particle #9044 seeded: Config overrides given as JSON on the command line,
run to 3.6 s; prints the fastest particle every 0.05 s and #9044's peak speed."""
import json, sys, time, jax
jax.config.update("jax_enable_x64", True)
import numpy as np
import jaxsph
from jaxsph import driver, io, scenes
name, over = sys.argv[1], json.loads(sys.argv[2])
t_end = float(sys.argv[3]) if len(sys.argv) > 3 else 3.6
extra = json.load(open("/work/jaxsph_runs/s43/hydro_extra_phys.json"))
extra.update(over)
sc = scenes.hydrostatic(rsin=20.0, d0=0.5, scheme="2nd-1st", output_interval=0.05, **extra)
snap = io.read_snapshot("probe20.h5", "00000484")
sc = sc._replace(state=driver._state_from_snapshot(snap, sc.state))
out = f"branch_{name}.h5"
t0 = time.time()
try:
    jaxsph.run(sc, t_end=t_end, out=out, chunk=20, progress=False)
    res = "ok"
except jaxsph.SimulationError as e:
    res = str(e)[:300]
d = io.read_diagnostics(out)
print(json.dumps(dict(name=name, over=over, result=res, steps=int(d["step"].size), t=float(d["t"][-1]),
                      vmax=float(d["max_speed"].max()), vmax_t=float(d["t"][np.argmax(d["max_speed"])]),
                      v_end=float(d["max_speed"][-1]), it=float(d["ppe_iterations"].mean()), wall=time.time() - t0)), flush=True)
