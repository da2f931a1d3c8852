"""Takes apart the step that doomed run.sh's run. It stopped at 14.87 s (step 7000) when a particle
left the box; its diagnostics show the kick 570 steps before: at step 6430 (14.80 s) the largest
speed went from 3.1 to 71.8 m/s in one step, and the Courant limit then cut dt from 2.9 to 0.12 ms.
jaxsph.restore at the snapshot of step 6400, 29 steps as the run's chunk steps them (driver.advance),
then one step at a time until a fluid particle runs faster than 10 m/s, and that step's PPE: the particles the solve gave > 20 kPa, their rows
(unknown, SPH(2) kept or rejected, the largest coefficient's share of the row sum, spread,
cond(M)), the kicked particle and the neighbor its pressure gradient came from.
python benchmarks/results/cadam_2026-12-25_guard_0.03/kick_probe.py > kick_probe.out"""
import jax
import jax.numpy as jnp
import numpy as np

jax.config.update("jax_enable_x64", True)
import jaxsph  # noqa: E402
from jaxsph import coordinates as co  # noqa: E402
from jaxsph import operators as op  # noqa: E402
from jaxsph import scenes, solver  # noqa: E402

H5 = ("/work/jaxsph_runs/s53/guard/cadam_work/"
      "cadam_2nd-1st_d0.03_adaptive_dtTrue_courant0.3_dt0.004424010108874648_ppe_tol0.0001.h5")


def before_the_kick():
    """(scene, config, search, state, nbrs) at step 6429: the snapshot of step 6400 and 29 steps."""
    scene = scenes.cadam_bump(d0=0.03, scheme="2nd-1st", adaptive_dt=True, courant=0.3, ppe_tol=1e-4,
                              dt=0.004424010108874648)
    config, s, nbrs = jaxsph.restore(scene, H5, 6400)
    search = solver.search_for(config)
    (s, nbrs), info = jaxsph.driver.advance(config, scene.params, s, nbrs, 29, None, search)
    print("restored step 6400, advanced to", int(s.step), "t", float(s.t), "max speed", float(np.max(info["max_speed"])))
    return scene, config, search, s, nbrs


def main():
    scene, config, search, s, nbrs = before_the_kick()
    params, b = scene.params, scene.params.bathymetry
    step = jax.jit(lambda c, p: solver.make_step(config)(c, p, capture=True))
    fluid = np.asarray(s.kind) == 0
    for _ in range(40):
        (s1, nb1), info = step((s, nbrs), params)
        speed = float(info["max_speed"])
        print(f"step {int(s1.step)} t {float(s1.t):.5f} dt {float(info['dt']):.2e} max speed {speed:.2f} "
              f"PPE it {int(info['ppe_iterations'])} res {float(info['ppe_residual']):.1e} status {int(s1.status)}")
        if speed > 10.0 or int(s1.status):
            break
        s, nbrs = s1, nb1
    ppe = info["ppe"]
    coef, midx = np.asarray(ppe.matrix.coef[..., 0]), np.asarray(ppe.matrix.idx)
    unk, rhs, p1 = np.asarray(ppe.unknown), np.asarray(ppe.rhs), np.asarray(s1.p)
    sp1 = np.where(fluid, np.hypot(np.asarray(s1.u), np.asarray(s1.v)), 0.0)
    k = int(np.argmax(sp1))
    # the step's own pairs and SPH(2) rows, guards off, to read each row's share and spread
    nbk = search.update(s.xi, s.zeta, nbrs, b)
    hp, y = b.dh(s.xi), co.to_physical(s.xi, s.zeta, b)[1]
    x = np.asarray(co.to_physical(s.xi, s.zeta, b)[0])
    pr = op.pairs(s.xi, s.zeta, jnp.full(s.xi.shape, config.d0**2), nbk.idx, jnp.asarray(config.h),
                  slots=solver.pair_slots(config, nbk), y_kernel=y if config.physical_kernel else None,
                  hp=hp if config.physical_kernel else None)
    corr = op.corrected_kernel_gradient(pr, min_neighbors=config.min_neighbors, max_cond=config.max_cond)
    raw = op.sph2(pr, corr, min_neighbors=config.min_neighbors, max_cond=config.max_cond)
    lap = np.asarray(jnp.where(pr.mask, raw.second.coef[..., 0] + raw.second.coef[..., 1], 0.0))
    total, largest, spread = lap.sum(1), lap.max(1), np.abs(lap).sum(1)
    guarded = np.asarray(op.sph2(pr, corr, min_neighbors=config.min_neighbors, max_cond=config.max_cond,
                                 max_spread=config.max_stencil_spread, max_pair_share=config.max_pair_share).ok)
    print(f"kicked: particle {k} at ({x[k]:.3f}, {float(y[k]):.3f}) m, speed {float(np.hypot(s.u[k], s.v[k])):.2f} -> "
          f"{sp1[k]:.2f} m/s, p {float(s.p[k]):.1f} -> {p1[k]:.1f} Pa, free {bool(s1.free_surface[k])}")
    big = np.where(p1 > 2e4)[0]
    print(f"particles with p > 20 kPa: {big.tolist()[:30]} ({big.size}); water's median p {np.median(p1[fluid]):.0f} Pa")
    for i in list(big[:12]) + ([k] if k not in big else []):
        row = coef[i]
        order = np.argsort(-np.abs(row))
        print(f" row {i}: ({x[i]:.3f}, {float(y[i]):.3f}) unknown {bool(unk[i])} free {bool(s1.free_surface[i])} "
              f"count {int(pr.count[i])} SPH(2) raw ok {bool(raw.ok[i])} kept {bool(guarded[i])} cond {float(raw.cond[i]):.3g} "
              f"share {largest[i] / total[i] if total[i] else np.inf:.3f} spread {spread[i] / total[i] if total[i] else np.inf:.2f} "
              f"sum {total[i]:.4g} rhs {rhs[i]:.4g} p {p1[i]:.4g}")
        print("   largest PPE coefficients (j, c, unknown, r/d0):",
              [(int(midx[i, c]), round(float(row[c]), 1), bool(unk[midx[i, c]]) if midx[i, c] < unk.size else None,
                round(float(np.hypot(x[i] - x[min(midx[i, c], x.size - 1)], float(y[i] - y[min(midx[i, c], x.size - 1)])) / config.d0), 2))
               for c in order[:6]])
    near = np.hypot(x - x[k], np.asarray(y) - float(y[k])) < 2 * config.h
    print("shares of the rows within 2h of the kicked particle:",
          sorted([(int(i), round(float(largest[i] / total[i]), 3) if total[i] > 0 else None, bool(guarded[i]))
                  for i in np.where(near & fluid)[0]], key=lambda t: -(t[1] or 9))[:12])


if __name__ == "__main__":
    main()
