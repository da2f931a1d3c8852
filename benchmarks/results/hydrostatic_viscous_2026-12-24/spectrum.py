"""The viscous step's growth rates at a saved state of the R = 20 cm, d0 = 0.5 cm tank (physical kernel):
the rightmost eigenvalues of nu L on the fluid rows (walls held at v = 0) for the scheme's transformed SPH(2)
Laplacian and for the dissipative one (Config.viscous_laplacian), where their eigenvectors sit, and the
largest row diagonals. usage: spectrum.py H5 [SNAPSHOT ...]  (snapshot names as in the file; none: the first),
or spectrum.py --initial R D0 FRAME (the scene's initial lattice, kernel_frame FRAME)."""
import json, sys, jax
jax.config.update("jax_enable_x64", True)
import h5py
import numpy as np, jax.numpy as jnp
import scipy.sparse as sp, scipy.sparse.linalg as spl
from jaxsph import coordinates as co, driver, io, operators as op, scenes, solver

EXTRA = {"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical",
         "clamp_wall_pressure": False, "hydrostatic_split": True, "normal_walls": "below", "surface_cone": True,
         "shifting": False, "reproject": 4, "reproject_tol": 0.001, "xsph_eps": 0.1, "adaptive_dt": True, "dt": 1.0,
         "kernel_frame": "physical"}


def stencils(sc, s):
    cfg, b = sc.config, sc.params.bathymetry
    search = solver.search_for(cfg)
    nbrs = search.allocate(s.xi, s.zeta, b)
    hp, hpp = b.dh(s.xi), b.d2h(s.xi)
    y = co.to_physical(s.xi, s.zeta, b)[1]
    vol = jnp.full(s.xi.shape[0], cfg.d0**2)
    phys = cfg.physical_kernel
    pr = op.pairs(s.xi, s.zeta, vol, nbrs.idx, jnp.asarray(cfg.h), slots=solver.pair_slots(cfg, nbrs),
                  y_kernel=y if phys else None, hp=hp if phys else None)
    corr = op.corrected_kernel_gradient(pr, min_neighbors=cfg.min_neighbors, max_cond=cfg.max_cond)
    grad1 = op.first_order_gradient_stencil(pr, corr)
    second = op.sph2(pr, corr, max_spread=cfg.max_stencil_spread, min_neighbors=cfg.min_neighbors,
                     max_cond=cfg.max_cond).second
    scheme = co.laplacian_stencil(second, grad1, hp, hpp)
    diss = op.dissipative_laplacian_stencil(pr, y, jnp.asarray(cfg.h))
    out = dict(scheme=scheme, dissipative=diss)
    # hybrids: the dissipative rows only where the scheme's diagonal is >= 0, or also in the top layers
    top = float(jnp.max(jnp.where(s.kind == 0, y, -jnp.inf)))
    for name, rows in (("hybrid_diagonal", scheme.diagonal()[:, 0] >= 0),
                       ("hybrid_top2", (scheme.diagonal()[:, 0] >= 0) | (y > top - 1.5 * cfg.d0)),
                       ("hybrid_top3", (scheme.diagonal()[:, 0] >= 0) | (y > top - 2.5 * cfg.d0))):
        out[name] = op.Stencil(pr.idx, jnp.where(rows[:, None, None], diss.coef, scheme.coef))
    return out


def fluid_matrix(stencil, fluid):
    """The sparse matrix of a stencil on the fluid rows and columns (other columns: v = 0)."""
    idx, coef = np.asarray(stencil.idx), np.asarray(stencil.coef)[..., 0]
    n = idx.shape[0]
    rows = np.repeat(np.arange(n), idx.shape[1])
    cols, vals = idx.ravel(), coef.ravel()
    keep = (cols < n) & (vals != 0)
    a = sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(n, n))
    a = a - sp.diags(np.asarray(a.sum(1)).ravel())
    f = np.flatnonzero(fluid)
    return a[f][:, f].tocsc(), f


def states():
    if sys.argv[1] == "--initial":
        r, d0, frame = float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
        sc = scenes.hydrostatic(rsin=r, d0=d0, scheme="2nd-1st", **dict(EXTRA, kernel_frame=frame))
        yield sc, sc.state, dict(rsin=r, d0=d0, kernel_frame=frame, t=0.0)
        return
    sc = scenes.hydrostatic(rsin=20.0, d0=0.5, scheme="2nd-1st", **EXTRA)
    path = sys.argv[1]
    with h5py.File(path, "r") as fh:
        names = sorted(fh["snapshots"].keys())
    for name in (sys.argv[2:] or names[:1]):
        snap = io.read_snapshot(path, name)
        yield sc, driver._state_from_snapshot(snap, sc.state), dict(snapshot=name, t=float(snap["t"]))


for sc, s, out in states():
    nu = float(sc.params.nu)
    out["nu"] = nu
    fluid = np.asarray(s.kind) == 0
    x, y = np.asarray(s.xi), np.asarray(co.to_physical(s.xi, s.zeta, sc.params.bathymetry)[1])
    for kind, st in stencils(sc, s).items():
        a, f = fluid_matrix(st, fluid)
        d = a.diagonal()
        vals, vecs = spl.eigs(nu * a, k=6, which="LR", tol=1e-8, maxiter=20000)
        top = np.argmax(vals.real)
        where = f[np.argmax(np.abs(vecs[:, top]))]
        out[kind] = dict(rate_per_s=float(vals.real[top]), rates=sorted(np.round(vals.real, 3).tolist(), reverse=True),
                         at=dict(particle=int(where), x=float(x[where]), y=float(y[where])),
                         rows_positive_diagonal=int(np.sum(d > 0)), max_diag_d0sq=float(d.max() * sc.config.d0**2))
    print(json.dumps(out), flush=True)
