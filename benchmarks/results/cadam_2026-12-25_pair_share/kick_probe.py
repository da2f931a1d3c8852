"""Replays the 0.02 m member run from its snapshot at step 5200 to the step (5352) where one particle
jumped from ~3.5 to 129 m/s, and takes that step apart."""
import sys, json
import numpy as np
import jax, jax.numpy as jnp
jax.config.update("jax_enable_x64", True)
from jaxsph import scenes, io, solver, driver, state as st, operators as op, coordinates as co
from jaxsph.solver import search_for, simulate_jit, size_multigrid, pair_slots

P = '/work/jaxsph_runs/s50/cadam_work/cadam_2nd-1st_d0.02_adaptive_dtTrue_courant0.3_dt0.0028_ppe_tol0.0001.h5'
scene = scenes.cadam_bump(d0=0.02, scheme="2nd-1st", courant=0.3, ppe_tol=1e-4, adaptive_dt=True, dt=0.0028)
config, params = scene.config, scene.params
snap = io.read_snapshot(P, "00005200")
s = driver._state_from_snapshot(snap, scene.state)
import dataclasses
if int(snap.get("support_slots", 0)) > config.support_slots:
    config = dataclasses.replace(config, support_slots=int(snap["support_slots"]))
search = search_for(config)
nbrs = driver._allocate(search, s, int(snap.get("neighbor_capacity", 0)) or None, int(snap.get("cell_capacity", 0)) or None, params.bathymetry)
config = size_multigrid(config, s, nbrs)
b = params.bathymetry

def chunk(s, nbrs, t_stop):
    nbrs = driver._rebuild_jit(search, s, nbrs, b)
    (s1, nb1), info = simulate_jit(config, params, s, nbrs, 200, jnp.asarray(t_stop, s.t.dtype))
    return s1, nb1, info

T_PRE = float(sys.argv[1]) if len(sys.argv) > 1 else 7.52089  # before step 5352 starts (7.5208916)
s0, nb0, info = chunk(s, nbrs, T_PRE)
act = np.asarray(info["active"])
print("replayed to step", int(s0.step), "t", float(s0.t), "status", int(s0.status), "max speed", np.asarray(info["max_speed"])[act].max())
# one more step
step = jax.jit(solver.make_step(config))
(s1, nb1), inf1 = step((s0, nb0), params)
sp1 = np.hypot(np.asarray(s1.u), np.asarray(s1.v)); k = int(np.argmax(np.where(np.asarray(s1.kind) == 0, sp1, 0)))
print("after step", int(s1.step), "dt", float(inf1["dt"]), "max speed", float(inf1["max_speed"]), "particle", k)
# the step's pieces for k, from s0
nbk = search.update(s0.xi, s0.zeta, nb0, b)
fluid = s0.kind == st.FLUID
n = s0.xi.shape[0]
vol = jnp.full(n, config.d0 ** 2)
hp = b.dh(s0.xi)
y = co.to_physical(s0.xi, s0.zeta, b)[1]
pr = op.pairs(s0.xi, s0.zeta, vol, nbk.idx, jnp.asarray(config.h), slots=pair_slots(config, nbk),
              y_kernel=y if config.physical_kernel else None, hp=hp if config.physical_kernel else None)
corr = op.corrected_kernel_gradient(pr, min_neighbors=config.min_neighbors, max_cond=config.max_cond)
g1 = op.first_order_gradient_stencil(pr, corr)
gp = co.physical_gradient(g1(s1.p), hp)
dt = float(inf1["dt"])
x0 = co.to_physical(s0.xi, s0.zeta, b)[0]
print(f"k={k}: x {float(x0[k]):.4f} y {float(y[k]):.4f} hp {float(hp[k]):.3f} free {bool(s1.free_surface[k])} was free {bool(s0.free_surface[k])}")
print(f"  u,v before {float(s0.u[k]):.3f},{float(s0.v[k]):.3f}  after {float(s1.u[k]):.3f},{float(s1.v[k]):.3f}")
print(f"  pressure part of dv: {-dt / 1000 * np.asarray(gp[k])}  (rho0 {float(params.rho0)})")
print(f"  p_k new {float(s1.p[k]):.1f}, old {float(s0.p[k]):.1f}; count {int(pr.count[k])}, corr ok {bool(corr.ok[k])} cond {float(corr.cond[k]):.3g}")
idx = np.asarray(pr.idx[k]); m = np.asarray(pr.mask[k])
for j, dx, dy, r in zip(idx[m], np.asarray(pr.dx[k])[m], np.asarray(pr.dy[k])[m], np.asarray(pr.r[k])[m]):
    print(f"   j {j:6d} kind {int(s0.kind[j])} free {bool(s1.free_surface[j])} r/d0 {r / config.d0:.3f} dx,dy/d0 {dx / config.d0:+.2f},{dy / config.d0:+.2f} p_new {float(s1.p[j]):10.1f} p_old {float(s0.p[j]):10.1f}")
# the largest |grad p| over fluid, and pressures
gpn = np.hypot(*np.asarray(gp).T); gpn = np.where(np.asarray(fluid), gpn, 0)
top = np.argsort(gpn)[-5:]
print("largest |grad p| [Pa/m]:", [(int(i), float(gpn[i])) for i in top], "max p new", float(jnp.max(s1.p)), "old", float(jnp.max(s0.p)))


# the PPE rows of the particles with the huge pressures
stepc = jax.jit(lambda c, p: solver.make_step(config)(c, p, capture=True))
(_, _), infc = stepc((s0, nb0), params)
ppe = infc["ppe"]
coef = np.asarray(ppe.matrix.coef[..., 0]); midx = np.asarray(ppe.matrix.idx); unk = np.asarray(ppe.unknown); rhs = np.asarray(ppe.rhs)
shift = np.asarray(ppe.shift)
pnew = np.asarray(s1.p)
sph2 = op.sph2(pr, corr, max_spread=config.max_stencil_spread, min_neighbors=config.min_neighbors, max_cond=config.max_cond)
big = np.where(pnew > 2e4)[0]
print("particles with p_new > 2e4 Pa:", big.tolist())
for i in big:
    row = coef[i]; nz = row != 0
    diag = row.sum() - shift[i]
    print(f" row {i}: unknown {unk[i]} free {bool(s1.free_surface[i])} count {int(pr.count[i])} sph2 ok {bool(sph2.ok[i])} cond {float(sph2.cond[i]):.3g} corr cond {float(corr.cond[i]):.3g}"
          f" diag(-sum) {-diag:.4g} rhs {rhs[i]:.4g} p {pnew[i]:.4g} rho/rho0 {float(s1.rho[i]) / 1000:.3f}")
    order = np.argsort(-np.abs(row))
    print("   largest coefficients:", [(int(midx[i, c]), round(float(row[c]), 1), bool(unk[midx[i, c]]) if midx[i, c] < len(unk) else None) for c in order[:8]])
# the component of unknowns holding them
adj = {}
import collections
seen = set(); comp = []
q = collections.deque([int(big[0])]) if len(big) else collections.deque()
while q:
    i = q.popleft()
    if i in seen: continue
    seen.add(i); comp.append(i)
    for c in range(midx.shape[1]):
        j = int(midx[i, c])
        if j < len(unk) and unk[j] and coef[i, c] != 0 and j not in seen: q.append(j)
    if len(comp) > 200: break
print("unknowns connected to", int(big[0]) if len(big) else None, ":", len(comp), "(capped 200)", sorted(comp)[:40])
