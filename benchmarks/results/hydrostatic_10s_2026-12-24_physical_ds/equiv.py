import sys, time, jax, numpy as np
jax.config.update("jax_enable_x64", True)
import jaxsph
from jaxsph import solver
sc = jaxsph.scenes.hydrostatic(rsin=20.0, d0=2.5, kernel_frame="physical", **jaxsph.STILL_WATER)
s = jaxsph.run(sc, t_end=0.2, out=None, chunk=100, progress=False)
np.savez(sys.argv[1], xi=np.asarray(s.xi), zeta=np.asarray(s.zeta), u=np.asarray(s.u), v=np.asarray(s.v), p=np.asarray(s.p))
