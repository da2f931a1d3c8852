import jax
jax.config.update("jax_enable_x64", True)
import jaxsph, h5py, numpy as np
extra = {"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": False, "normal_walls": "below", "surface_cone": True, "shifting": False, "hydrostatic_split": True, "kernel_frame": "physical"}
sc = jaxsph.scenes.hydrostatic(rsin=20.0, d0=1.25, t_end=10.0, **extra)
jaxsph.run(sc, t_end=8.4, out="phys.h5", resume=True, chunk=10, output_interval=1.0, progress=False)
d=h5py.File("phys.h5")['diagnostics']; t=d['t'][:]; k0=np.searchsorted(t,8.187)
for k in range(k0,len(t),40): print(d['step'][k], round(t[k],5), d['max_speed'][k], d['ppe_iterations'][k], d['ppe_initial_residual'][k])
