import json, time, sys, jax
jax.config.update("jax_enable_x64", True)
import jaxsph
extra = json.load(open("/work/jaxsph_runs/s42/hydro_extra_phys.json"))
sc = jaxsph.scenes.hydrostatic(rsin=20.0, d0=0.5, t_end=10.0, **extra)
timings, events = [], []
try:
    jaxsph.run(sc, t_end=5.3, out="/tmp/r20_probe.h5", resume=True, chunk=10, output_interval=0.06, timings=timings, events=events)
finally:
    print("timings", [round(t, 1) for t in timings], flush=True)
    print("events", events, flush=True)
