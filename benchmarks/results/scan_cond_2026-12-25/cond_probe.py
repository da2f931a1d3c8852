"""python benchmarks/results/scan_cond_2026-12-25/cond_probe.py 16 > cond_probe.out  (2026-12-25, the 2-core AMD EPYC, nothing else running)
The scan's bookkeeping: a 5-step chunk of solver.simulate (each step under lax.cond: skipped after
t_end or an error) against a plain lax.scan of the same step, alternated in one process, best of N."""
import sys, time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # benchmarks/, for pysph_compare
import jax, jax.numpy as jnp, numpy as np
from jax import lax
jax.config.update("jax_enable_x64", True)
import jaxsph
from jaxsph import solver
from jaxsph.driver import _allocate
import pysph_compare

sc = pysph_compare.scene(0.01, 1e-3, "multigrid")
s = jaxsph.run(sc, 0.05, None, chunk=25, progress=False)
config, params = sc.config, sc.params
search = solver.search_for(config)
nb = _allocate(search, s)
nb = _allocate(search, s, capacity=int(np.ceil(1.2 * nb.idx.shape[1])))
step = solver.make_step(config)
n = 5
plain = jax.jit(lambda st, nb: lax.scan(lambda c, i: step(c, params), (st, nb), jnp.arange(n)))
cond = lambda st, nb: solver.simulate_jit(config, params, st, nb, n)
fns = {"simulate (lax.cond per step)": cond, "plain scan": plain}
times = {k: [] for k in fns}
for k, f in fns.items():
    (o, _), info = jax.block_until_ready(f(s, nb))
    print(k, "status", int(np.max(np.asarray(info["status"]))), "PPE it", np.asarray(info["ppe_iterations"]), flush=True)
for r in range(int(sys.argv[1]) if len(sys.argv) > 1 else 8):
    for k, f in fns.items():
        t0 = time.perf_counter(); jax.block_until_ready(f(s, nb)); times[k].append(time.perf_counter() - t0)
for k, v in times.items():
    v = np.array(v) * 1e3 / n
    print(f"{k:32s} best {v.min():7.1f} ms/step  median {np.median(v):7.1f}")
print("ratio plain / cond, best:", min(times["plain scan"]) / min(times["simulate (lax.cond per step)"]))
