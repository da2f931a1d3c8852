import json, sys, jax
jax.config.update("jax_enable_x64", True)
import jaxsph
extra = {"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": False, "normal_walls": "below", "surface_cone": True, "shifting": False, "hydrostatic_split": True, "kernel_frame": "physical"}
extra.update(kernel_frame="physical")
sc = jaxsph.scenes.hydrostatic(rsin=20.0, d0=1.25, t_end=10.0, **extra)
jaxsph.run(sc, t_end=8.1875, out="probe.h5", resume=True, chunk=100, output_interval=1.0, progress=False)
jaxsph.run(sc, t_end=8.1900, out="probe.h5", resume=True, chunk=1, output_interval=0.00025, progress=False)
