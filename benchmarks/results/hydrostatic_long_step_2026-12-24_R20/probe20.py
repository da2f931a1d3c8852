"""R = 20 cm, d0 = 0.5 cm, STILL_WATER + LONG_STEP, physical kernel (commit 146aca3): resumed from the failing
run's 2.47 s snapshot with a snapshot every step, to find the step and the particles where it goes wrong."""
import json, sys, jax
jax.config.update("jax_enable_x64", True)
import jaxsph
from jaxsph import scenes
extra = json.load(open("/work/jaxsph_runs/s43/hydro_extra_phys.json"))
sc = scenes.hydrostatic(rsin=20.0, d0=0.5, scheme="2nd-1st", output_interval=1.0, **extra)
try:
    jaxsph.run(sc, t_end=3.6, out="probe20.h5", resume=True, chunk=1, output_interval=1e-4, progress=False)
except jaxsph.SimulationError as e:
    print("stopped:", e)
