"""The projection-method ISPH step and the pure, jit-compiled time loop (METHOD.md §4-5).

One step (paper §2-4, corrected as in METHOD.md):
  1. neighbor list update in (xi, zeta) (reused through the skin); the pairs inside the kernel
     support compacted into Config.support_slots slots
  2. geometry: W, grad_w (of the frame's distance, or with Config.kernel_frame "physical" of the
     physical one, mapped to the frame by the chain rule), first-order correction (eq. 21), SPH(2) (eqs. 24-27) or
     Espanol-Revenga (eq. 23) stencils, the transformed Laplacian c_trans . D^ (eq. 17)
  3. <rho>_i and free-surface flags (<rho>_i < beta rho0_ref)
  4. predictor v* = v + dt (nu c_trans . D^ v + g)                       (eqs. 8, 19);
     optionally + div(nu_t grad v), a Smagorinsky eddy viscosity (Config.eddy_viscosity), and a
     bed shear on the first fluid layer (Config.bed_roughness)
  5. PPE with relaxation (eq. 11, corrected sign), walls extrapolated     (jaxsph.pressure);
     negative pressures clamped to 0 (``Config.clamp_pressure``)
  6. corrector v = v* - dt/rho0 J grad^ p (1st-order model or Monaghan eq. 22)   (eq. 10);
     optionally on p + rho0 g y with the hydrostatic gradient added exactly (Config.hydrostatic_split)
  7. XSPH on free-surface particles, dynamic stabilizer
  8. advection d xi/dt = u, d zeta/dt = v - h' u
  9. optimized particle shifting in (xi, zeta) with a Taylor correction of the velocity
 10. optionally the last-resort wall contact (Config.wall_guard)
Features a scene switches off in ``Config`` are not traced at all.

``simulate`` is the pure function gradients go through: lax.scan over ``make_step``.
"""
from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

from . import coordinates as co
from . import kernels
from . import operators as op
from . import friction, gauges, pressure, stabilization, turbulence
from . import multigrid as mg
from . import state as st
from .config import Config, Params
from .neighbors import NeighborSearch, overflowed, pair_mask


@dataclasses.dataclass(frozen=True)
class KernelSearch:
    """A configuration's neighbor search, on the positions its kernel measures distances in
    (hashable; a jit static argument): the frame's (xi, zeta), or with ``physical``
    (``Config.kernel_frame`` "physical") the physical (x, y) = (xi, zeta + h(xi)), so that the
    list holds the pairs inside the physical 2h + skin and its skin is a physical displacement.
    The methods take frame positions xi, zeta (N,) [length] and, for a physical search, the
    bathymetry; ``grid`` is the ``NeighborSearch`` on the search positions."""

    grid: NeighborSearch
    physical: bool = False

    def positions(self, xi, zeta, bathymetry=None):
        """The search positions (x, y) of frame positions xi, zeta (N,)."""
        if not self.physical:
            return xi, zeta
        if bathymetry is None:
            raise ValueError("a physical neighbor search (Config.kernel_frame 'physical') needs the bathymetry "
                             "to place the particles: pass params.bathymetry")
        return co.to_physical(xi, zeta, bathymetry)

    def allocate(self, xi, zeta, bathymetry=None, extra_capacity: int = 0):
        """``NeighborSearch.allocate`` at the search positions (host side)."""
        x, y = self.positions(xi, zeta, bathymetry)
        try:
            return self.grid.allocate(x, y, extra_capacity=extra_capacity)
        except ValueError as e:
            if not self.physical:
                raise
            raise ValueError(f"{e}: the physical search box is the (xi, zeta) box with its zeta range widened by "
                             "Config.kernel_relief = (h_min, h_max), which must hold the bed's range over the box") from e

    def update(self, xi, zeta, nbrs, bathymetry=None):
        """``NeighborSearch.update`` at the search positions (jittable)."""
        return self.grid.update(*self.positions(xi, zeta, bathymetry), nbrs)

    def outside(self, xi, zeta, bathymetry=None):
        """(N,) bool: particles outside the search box."""
        return self.grid.outside(*self.positions(xi, zeta, bathymetry))


def search_for(config: Config) -> KernelSearch:
    """The neighbor search a configuration implies (cutoff 2h, skin in units of d0, spare capacity
    ``Config.neighbor_room``): in (xi, zeta), or with ``kernel_frame`` "physical" in (x, y) over the
    box widened by ``kernel_relief``."""
    physical = config.physical_kernel
    lower, upper = config.box_lower, config.box_upper
    if physical:
        lo, hi = config.kernel_relief
        lower, upper = (lower[0], lower[1] + lo), (upper[0], upper[1] + hi)
    grid = NeighborSearch(tuple(lower), tuple(upper), kernels.SUPPORT * config.h, skin=config.skin * config.d0,
                          capacity_multiplier=config.neighbor_room, packed=config.neighbor_build == "packed")
    return KernelSearch(grid, physical)


def pair_slots(config: Config, nbrs) -> int | None:
    """The slots per particle the step's pair geometry keeps (``Config.support_slots``; None: all
    of the list's, uncompacted)."""
    slots = op.support_slots(nbrs.idx.shape[1], config.support_slots, config.h_over_d0)
    return slots if slots < nbrs.idx.shape[1] else None


def reference_density(config: Config, rho0=1.0) -> float:
    """rho0_ref = sum_j m_j W_ij at a full-support lattice particle (METHOD.md §1)."""
    r = kernels.lattice_distances(config.h_over_d0) * config.d0
    with jax.ensure_compile_time_eval():
        return float(rho0 * np.sum(np.asarray(kernels.w(jnp.asarray(r), config.h))) * config.d0**2)


@functools.lru_cache(maxsize=8)
def _grid(lower, upper, d0, reach) -> mg.Grid:
    """``multigrid.grid``, built once per box (0.1 s on PySPH's dam break; the driver's
    ``size_multigrid`` asks for it after every chunk)."""
    return mg.grid(lower, upper, d0, reach)


def multigrid_cells(config: Config) -> mg.Grid:
    """The multigrid cell hierarchy of a configuration (box, d0, the neighbor list's reach; the
    levels' capacities ``Config.multigrid_capacity``)."""
    reach = config.kernel_reach * (kernels.SUPPORT * config.h + config.skin * config.d0)  # a pair's (xi, zeta) reach
    g = _grid(tuple(config.box_lower), tuple(config.box_upper), config.d0, reach)
    if config.multigrid_capacity and len(config.multigrid_capacity) != len(g.shapes):
        raise ValueError(f"Config.multigrid_capacity must give one capacity per multigrid level ({len(g.shapes)} "
                         f"here), got {config.multigrid_capacity!r}")
    return g._replace(capacity=tuple(int(c) for c in config.multigrid_capacity))


def size_multigrid(config: Config, state, nbrs, margin: float = 1.25) -> Config:
    """``config`` with ``multigrid_capacity`` for ``state`` (host side, NumPy): ``margin`` x the
    cells occupied on each level by the particles that can be PPE unknowns (every fluid particle,
    and the wall particles with a fluid particle in their row of ``nbrs``); where ``config``
    already has capacities, only the levels whose occupied cells exceed them grow (so that a
    run recompiles only when its water has spread); unchanged where the PPE is
    Jacobi-preconditioned first ("jacobi", or "auto" where ``multigrid.worthwhile`` is false). The
    result changes only the preconditioner's padding, so a run gives the same answer to rounding
    (benchmarks/mg_capacity.py: PySPH's dam-break solve 0.80x, its step 0.90x)."""
    if config.ppe_precond == "jacobi":
        return config
    g = multigrid_cells(config)
    fluid = np.asarray(state.kind) == st.FLUID
    if config.ppe_precond == "auto" and not mg.worthwhile(g, fluid.size):
        return config  # Jacobi first (the V-cycle only rescues a failed solve): kept as it is
    idx = np.asarray(nbrs.idx)
    near = np.any(np.where(idx < fluid.size, fluid[np.minimum(idx, fluid.size - 1)], False), axis=1)
    occupied = mg.occupancy(g, state.xi, state.zeta, fluid | near)
    caps = mg.sized(g, occupied, fluid.size, margin)
    if config.multigrid_capacity:
        caps = tuple(old if o <= old else max(old, new)
                     for old, o, new in zip(config.multigrid_capacity, occupied, caps))
    return config if caps == config.multigrid_capacity else dataclasses.replace(config, multigrid_capacity=caps)


def through_walls(config: Config, fluid, xi, zeta):
    """(N,) bool: fluid particles past the side walls or below the bed in (xi, zeta) (the
    WALL_PENETRATION bit; the driver's diagnosis names them with the same test)."""
    xi_min, xi_max, zeta_min = config.walls
    return fluid & ((xi < xi_min) | (xi > xi_max) | (zeta < zeta_min))


def accept_threshold(config: Config, tol: float) -> float:
    """The true relative residual above which a solve to ``tol`` is redone by the fallback and,
    still above it, stops the run: Config.ppe_accept, or tol where that is looser."""
    return max(config.ppe_accept, tol)


def ppe_solver(config: Config):
    """solve(ppe, p_guess, xi, zeta, tol=None, hierarchy=None) -> (SolveResult, used_fallback): the
    configured PPE solve (method, tolerance, fallback, preconditioner; the multigrid cells fixed by
    the box; "auto" decides from the particle count, a static shape, when the step is traced, and
    where it takes Jacobi from AUTO_MIN_PARTICLES up, a failed solve is redone with the multigrid
    cycle); hierarchy: the matrix's multigrid set-up done already (``ppe_setup``)."""
    cells = _ppe_cells(config)

    def solve(ppe, p_guess, xi, zeta, tol=None, hierarchy=None):
        use = _uses_multigrid(config, cells, xi.shape[0])
        rescue = cells is not None and not use and xi.shape[0] >= mg.AUTO_MIN_PARTICLES  # "auto" chose Jacobi
        tol = config.ppe_tol if tol is None else tol
        return pressure.solve(ppe, p_guess, method=config.ppe_solver, tol=tol,
                              maxiter=config.ppe_maxiter, fallback=config.ppe_fallback,
                              accept=accept_threshold(config, tol), multigrid=(cells, xi, zeta) if use else None,
                              fallback_multigrid=(cells, xi, zeta) if rescue else None,
                              precision=config.ppe_precision, inner_tol=config.ppe_inner_tol,
                              cycle=config.multigrid_cycle, hierarchy=hierarchy if use else None)

    return solve


def _ppe_cells(config: Config):
    """The multigrid cells of the PPE's preconditioner (None where it is Jacobi)."""
    return multigrid_cells(config) if config.ppe_precond != "jacobi" else None


def _uses_multigrid(config: Config, cells, n: int) -> bool:
    """Whether the PPE solve is multigrid-preconditioned for n particles (static)."""
    return cells is not None and (config.ppe_precond == "multigrid" or mg.worthwhile(cells, n))


def ppe_setup(config: Config):
    """setup(ppe, xi, zeta) -> the multigrid hierarchy of ppe's matrix, or None where the solve is
    not multigrid-preconditioned: set up once for the solves of one matrix (a step's PPE and its
    re-projections, whose matrices are the same: ``pressure.assemble``'s coefficients depend on
    the particles and the surface flags only)."""
    cells = _ppe_cells(config)

    def setup(ppe, xi, zeta):
        return pressure.multigrid_setup(ppe, cells, xi, zeta) if _uses_multigrid(config, cells, xi.shape[0]) else None

    return setup


def ppe_start(config: Config, s: st.State, dt):
    """The PPE solve's start (N,) for state s and the step dt (Config.ppe_guess): s.p, or
    s.p + dt s.p_rate ("extrapolated")."""
    return s.p + dt * s.p_rate if config.ppe_guess == "extrapolated" else s.p


def relaxation_target(config: Config, previous, rho, rho0_ref):
    """The density (N,) or scalar the relaxation term of eq. (11) aims at (Config.relaxation_target).

    "lattice": rho0_ref everywhere. "initial": each particle's kernel density of its first step
    (previous (N,) is 0 until then), so that the scene's initial lattice is at rest for the
    relaxation term: a near-surface row whose support the surface cuts is not pulled toward the
    full-support density, nor a column that the bed stretches toward the flat lattice's.
    """
    if config.relaxation_target == "lattice":
        return rho0_ref
    return jnp.where(previous > 0, previous, rho)


def adaptive_dt(config: Config, params: Params, speed, metric=1.0, nu_eddy=None):
    """The adaptive step [s] (METHOD.md §9): params.dt capped by the Courant limit courant d0 / |v|max,
    the viscous limit 0.125 d0^2 / (nu metric) and the force limit force_number sqrt(h / g); speed: the
    fastest fluid particle's speed (a scalar, the scene's length unit per s); metric: how much stiffer
    the viscous Laplacian is than a flat bed's (``viscous_metric``); nu_eddy: the largest eddy
    viscosity (``Config.eddy_viscosity``), which the predictor applies with nu: the viscous limit is then
    0.125 d0^2 / (nu metric + nu_eddy)."""
    d0, h = config.d0, config.h
    dt = jnp.minimum(params.dt, config.courant * d0 / jnp.maximum(speed, 1e-30))
    nu = params.nu * metric if nu_eddy is None else params.nu * metric + nu_eddy  # both in one explicit term
    dt = jnp.minimum(dt, 0.125 * d0 * d0 / jnp.maximum(nu, 1e-30))
    return jnp.minimum(dt, config.force_number * jnp.sqrt(h / jnp.maximum(params.gravity, 1e-30)))


def viscous_metric(config: Config, hp, fluid):
    """The factor the transformed Laplacian's stiffness takes over a flat bed's (a scalar): the largest
    eigenvalue of its metric [[1, -h'], [-h', 1 + h'^2]] over the fluid particles, (2 + h'^2 + |h'|
    sqrt(h'^2 + 4)) / 2 (8.1 at |h'| = 2.5: the SPH(2) viscous term's most negative eigenvalue -62 / d0^2,
    not -8); 1 for the "dissipative" viscous Laplacian, which acts on physical offsets."""
    if not config.transform or config.viscous_laplacian == "dissipative":
        return 1.0
    a = jnp.max(jnp.where(fluid, jnp.abs(hp), 0.0))
    return 0.5 * (2.0 + a * a + a * jnp.sqrt(a * a + 4.0))


def viscous_stencil(config: Config, lap: op.Stencil, pr: op.Pairs, y, h) -> op.Stencil:
    """The predictor's viscous Laplacian (N, K, 1) (Config.viscous_laplacian): the scheme's transformed
    Laplacian lap, the dissipative one (``operators.dissipative_laplacian_stencil``, y (N,) the physical
    heights), or "signed": lap's rows where their diagonal -sum_j c_ij is negative, the dissipative
    rows where it is not (the one-sided rows of a surface)."""
    if config.viscous_laplacian == "scheme":
        return lap
    diss = op.dissipative_laplacian_stencil(pr, y, h)
    if config.viscous_laplacian == "dissipative":
        return diss
    unsigned = lap.diagonal()[:, 0] >= 0
    return op.Stencil(lap.idx, jnp.where(unsigned[:, None, None], diss.coef, lap.coef))


def operator_set(config: Config, pr: op.Pairs, hp, hpp=None):
    """The step's operators on the pairs pr (stage 2, with the Config's guards): the corrected kernel
    gradient (eq. 21), the first-order gradient stencil (N, K, 2) and the Laplacian stencil (N, K, 1),
    SPH(2)'s (eq. 24) or Espanol-Revenga's (eq. 23) second derivatives, transformed by hp = h'(xi),
    hpp = h''(xi) (eq. 17; hpp None: the transform is compiled out, xx + yy). Returns (corr, grad1, lap)."""
    guard = dict(min_neighbors=config.min_neighbors, max_cond=config.max_cond)
    corr = op.corrected_kernel_gradient(pr, **guard)
    grad1 = op.first_order_gradient_stencil(pr, corr)
    if config.scheme == "2nd-1st":
        second = op.sph2(pr, corr, max_spread=config.max_stencil_spread, max_pair_share=config.max_pair_share,
                         min_distance=config.min_pair_distance * config.d0, **guard).second
    else:
        second = op.espanol_revenga_stencil(pr)
    if hpp is not None:
        return corr, grad1, co.laplacian_stencil(second, grad1, hp, hpp)
    return corr, grad1, op.Stencil(pr.idx, second.coef[..., :1] + second.coef[..., 1:2])


def make_step(config: Config):
    """Returns step((state, nbrs), params) -> ((state, nbrs), info), pure and jittable."""
    search = search_for(config)
    d0, h = config.d0, config.h
    vol0 = d0 * d0
    lattice_ratio = reference_density(config)  # rho0_ref / rho0
    solve_ppe = ppe_solver(config)

    def step(carry, params: Params, capture: bool = False):
        """capture=True also returns the assembled PPE in info["ppe"] (for solver studies)."""
        s, nbrs = carry
        nbrs = search.update(s.xi, s.zeta, nbrs, params.bathymetry)
        dtype = s.u.dtype
        if dtype != jnp.dtype(config.dtype):  # the state's arrays set the run's precision
            raise ValueError(f"Config.dtype is {config.dtype!r} but the state's arrays are {dtype}: build the "
                             "state in the run's dtype (the scenes' dtype parameter, scenes.tank.initial_state(..., "
                             "dtype)) or set Config.dtype to match")
        params = jax.tree.map(lambda a: jnp.asarray(a, dtype), params)  # float32 runs stay float32
        b = params.bathymetry
        rho0 = params.rho0
        rho0_ref = rho0 * lattice_ratio
        fluid = s.kind == st.FLUID
        n = s.xi.shape[0]
        vol = jnp.full(n, vol0, dtype)
        if config.transform:
            hp, hpp = b.dh(s.xi), b.d2h(s.xi)
            y_phys = co.to_physical(s.xi, s.zeta, b)[1]
        else:
            hp = jnp.zeros_like(s.xi)
            y_phys = s.zeta
        physical_kernel = config.physical_kernel  # round in (x, y), not (xi, zeta)
        pr = op.pairs(s.xi, s.zeta, vol, nbrs.idx, jnp.asarray(h, dtype), slots=pair_slots(config, nbrs),
                      y_kernel=y_phys if physical_kernel else None, hp=hp if physical_kernel else None)
        corr, grad1, lap = operator_set(config, pr, hp, hpp if config.transform else None)

        nu_t = None  # the eddy viscosity (N,) of the step's start (Config.eddy_viscosity, jaxsph.turbulence)
        if config.eddy_viscosity > 0:
            gu0, gv0 = grad1(s.u), grad1(s.v)
            if config.transform:
                gu0, gv0 = co.physical_gradient(gu0, hp), co.physical_gradient(gv0, hp)
            nu_t = turbulence.smagorinsky_viscosity(gu0, gv0, config.eddy_viscosity * d0, fluid)
        if config.adaptive_dt:
            dt = adaptive_dt(config, params, jnp.max(jnp.where(fluid, kernels.safe_hypot(s.u, s.v), 0.0)),
                             viscous_metric(config, hp, fluid), None if nu_t is None else jnp.max(nu_t))
        else:
            dt = jnp.asarray(params.dt, dtype)

        rho = rho0 * op.density(pr, vol, h)
        m_all = op.missing_support(pr)  # the outward vector the kernel deficit of rho points along
        m_n = m_all  # the one surface normals use (normal_walls "below": no wall ghosts above)
        if config.normal_walls == "below":
            dry = ~fluid[pr.idx] & (y_phys[pr.idx] > y_phys[:, None])
            m_n = op.missing_support(pr._replace(vol=jnp.where(dry, 0.0, pr.vol)))
        ratio = rho / rho0_ref  # the free-surface flag's measure (Config.free_surface_frame)
        if config.transform and config.free_surface_frame == "physical" and not physical_kernel:
            ratio = pressure.physical_ratio(m_all, hp, ratio, h)
        if config.surface_cone:  # a particle with fluid ahead of its normal is not at the surface
            ratio = jnp.where(pressure.covered(pr, m_n, hp, fluid, y_phys, d0), jnp.maximum(ratio, 1.0), ratio)
        free = fluid & (ratio < config.free_surface_beta)
        interior = None  # blended free surface: the weight s of the PPE row (Config.free_surface_width)
        if config.free_surface_width > 0:
            interior = jnp.where(fluid, pressure.interior_weight(ratio, config.free_surface_beta,
                                                                 config.free_surface_width), 1.0)

        # predictor (eq. 8 transformed, eq. 19); walls are no-slip, v = 0
        lap_nu = viscous_stencil(config, lap, pr, y_phys, jnp.asarray(h, dtype))
        if nu_t is not None:  # nu lap + div(nu_t grad), the latter Morris's form on the dissipative Laplacian
            eddy = turbulence.eddy_stencil(op.dissipative_laplacian_stencil(pr, y_phys, jnp.asarray(h, dtype)), nu_t)
            lap_nu = op.Stencil(pr.idx, params.nu * lap_nu.coef + eddy.coef)
            fu, fv = lap_nu(s.u)[:, 0], lap_nu(s.v)[:, 0]
        else:
            fu, fv = params.nu * lap_nu(s.u)[:, 0], params.nu * lap_nu(s.v)[:, 0]
        us = s.u + dt * fu
        vs = s.v + dt * (fv - params.gravity)
        # walls: v* = 0 (the paper) or the body-force predictor v_w - g dt (Config.wall_vstar)
        wall_vs = 0.0 if config.wall_vstar == "zero" else -dt * params.gravity
        us, vs = jnp.where(fluid, us, 0.0), jnp.where(fluid, vs, wall_vs)
        if config.bed_roughness > 0:  # the bed shear on the first fluid layer (jaxsph.friction)
            column = None  # "log_layer": the log law at the layer's height
            if config.bed_friction_law == "manning":  # the depth-averaged law on each column's depth and speed
                column = friction.columns(s.xi, d0, config.walls[0], config.walls[1])
            us, vs = friction.bed_friction(us, vs, s.zeta, hp, fluid, dt, d0, config.bed_roughness, column)
        gu, gv = grad1(us), grad1(vs)
        div = co.physical_divergence(gu, gv, hp)  # hp = 0 when the transform is compiled out

        p_surf = None
        if config.surface_offset:
            p_surf = pressure.surface_pressure(m_n, hp, free, rho0=rho0, gravity=params.gravity, d0=d0, h=h,
                                               depth=config.surface_depth, ratio=rho / rho0_ref,
                                               beta=config.free_surface_beta, physical_kernel=physical_kernel)
        target = relaxation_target(config, s.rho_target, rho, rho0_ref)
        ppe = pressure.assemble(pr, lap, fluid, free, y_phys, div, rho, rho0=rho0, rho0_ref=target,
                                alpha=params.alpha, dt=dt, gravity=params.gravity, p_surface=p_surf,
                                interior=interior)
        shared = ppe_setup(config)(ppe, s.xi, s.zeta) if config.reproject else None  # one set-up, every solve
        sol, fell_back = solve_ppe(ppe, ppe_start(config, s, dt), s.xi, s.zeta, hierarchy=shared)
        p_new = sol.x.astype(dtype)
        if config.clamp_pressure:  # no tension at a free surface (Config.clamp_pressure)
            clamped = jnp.maximum(p_new, 0.0)
            p_new = clamped if config.clamp_wall_pressure else jnp.where(fluid, clamped, p_new)
        p_rate = s.p_rate  # the first step's change is from the zero start, not a rate
        if config.ppe_guess == "extrapolated":
            p_rate = jnp.where(s.step > 0, (p_new - s.p) / dt, 0.0).astype(dtype)

        # corrector (eq. 10 with J, METHOD.md §4.3)
        def pressure_gradient(f):  # the corrector's physical gradient of a pressure field (N, 2)
            if config.scheme == "2nd-1st":
                g = grad1(f)
            else:
                g = op.monaghan_pressure_gradient(pr, f, jnp.full(n, rho0, dtype), rho0 * vol)
            return co.physical_gradient(g, hp) if config.transform else g

        gp = pressure_gradient(p_new)
        if config.hydrostatic_split:  # grad (p + rho0 g y) - rho0 g e_y, where the stencil is exact for linear fields
            gs = grad1(p_new + rho0 * params.gravity * y_phys)
            gs = (co.physical_gradient(gs, hp) if config.transform else gs).at[:, 1].add(-rho0 * params.gravity)
            gp = jnp.where(corr.ok[:, None], gs, gp)
        u1 = jnp.where(fluid, us - dt / rho0 * gp[:, 0], 0.0)
        v1 = jnp.where(fluid, vs - dt / rho0 * gp[:, 1], 0.0)
        # re-projections (Config.reproject): the divergence the approximate projection left (its
        # Laplacian is not the divergence of its gradient where the support is one-sided) projected
        # out again, with p = 0 on the surface, no gravity and no relaxation
        rp_it = jnp.zeros((), jnp.int32)
        rp_ok = jnp.ones((), bool)
        for _ in range(config.reproject):
            div_1 = co.physical_divergence(grad1(u1), grad1(v1), hp)
            ppe_q = pressure.assemble(pr, lap, fluid, free, y_phys, div_1, rho, rho0=rho0, rho0_ref=rho,
                                      alpha=0.0, dt=dt, gravity=0.0, interior=interior)
            sol_q = solve_ppe(ppe_q, jnp.zeros_like(s.p), s.xi, s.zeta, tol=config.reproject_tol, hierarchy=shared)[0]
            rp_it = rp_it + sol_q.iterations
            rp_ok = rp_ok & (sol_q.residual <= accept_threshold(config, config.reproject_tol))
            gq = pressure_gradient(sol_q.x.astype(dtype))
            u1 = jnp.where(fluid, u1 - dt / rho0 * gq[:, 0], 0.0)
            v1 = jnp.where(fluid, v1 - dt / rho0 * gq[:, 1], 0.0)

        if config.xsph:
            du, dv = stabilization.xsph(pr, u1, v1, fluid, config.xsph_eps)
            xw = free.astype(dtype) if interior is None else 1 - interior  # free-surface particles
            u1, v1 = u1 + xw * du, v1 + xw * dv
        move_xi = move_zeta = 0.0  # a position rate that is not kept in the velocity
        if config.dynamic_stabilizer:
            normals = stabilization.wall_normals(s.xi, s.zeta, fluid, config.walls)
            geometry = None  # the frame's distances and normals, corrections as (xi, zeta) rates
            if physical_kernel:  # physical distances and normals, corrections as physical velocities
                geometry = stabilization.physical_geometry(pr, y_phys)
                normals = stabilization.physical_normals(normals, hp)

            def to_rates(a, b):  # a stabilizer's correction as (xi, zeta) rates
                return co.computational_velocity(a, b, hp) if physical_kernel else (a, b)

            dxi, dzeta = to_rates(*stabilization.dynamic_stabilizer(
                pr, fluid, config.ds_distance * d0, config.ds_kappa, dt, normals, config.ds_smooth, geometry))
            if not config.ds_gradient:  # a given forcing in the gradient (Config.ds_gradient)
                dxi, dzeta = lax.stop_gradient((dxi, dzeta))
            if config.ds_mode == "velocity":
                u1 = u1 + dxi
                v1 = v1 + dzeta + hp * dxi  # J^-T: back to physical components
            else:  # "contact": the push moves the particles; approach velocities are removed
                move_xi, move_zeta = dxi, dzeta
                vel = (u1, v1) if physical_kernel else co.computational_velocity(u1, v1, hp)
                cxi, czeta = to_rates(*stabilization.contact(pr, *vel, fluid, config.ds_distance * d0,
                                                             normals, geometry))
                if not config.ds_gradient:
                    cxi, czeta = lax.stop_gradient((cxi, czeta))
                u1, v1 = u1 + cxi, v1 + czeta + hp * cxi

        # advection in the computational frame
        rate_xi, rate_zeta = co.computational_velocity(u1, v1, hp)
        rate_xi, rate_zeta = rate_xi + move_xi, rate_zeta + move_zeta
        xi1 = jnp.where(fluid, s.xi + dt * rate_xi, s.xi)
        zeta1 = jnp.where(fluid, s.zeta + dt * rate_zeta, s.zeta)

        if config.shifting:
            # near the surface: a surface particle in the whole list (its skin's pairs included),
            # as before the compaction (Config.support_slots) dropped those pairs from pr
            near = free | jnp.any(pair_mask(nbrs.idx) & free[nbrs.idx], 1)
            coeff = config.shifting_coeff * (dt / config.shifting_dt if config.shifting_dt > 0 else 1.0)
            sx, sz = stabilization.shifting(pr, fluid, free, d0=d0, h=h, coeff=coeff,
                                            cap=config.shifting_cap, min_neighbors=config.min_neighbors,
                                            near=near)
            gu1, gv1 = grad1(u1), grad1(v1)  # Taylor correction of the velocity
            u1 = jnp.where(fluid, u1 + sx * gu1[:, 0] + sz * gu1[:, 1], 0.0)
            v1 = jnp.where(fluid, v1 + sx * gv1[:, 0] + sz * gv1[:, 1], 0.0)
            xi1, zeta1 = xi1 + sx, zeta1 + sz

        guarded = jnp.zeros((), jnp.int32)
        if config.wall_guard:  # the last-resort contact: a particle past a wall is mirrored back
            xi1, zeta1, u1, v1, hit = stabilization.wall_guard(xi1, zeta1, u1, v1, hp, fluid, config.walls)
            guarded = jnp.sum(hit.astype(jnp.int32))

        status = s.status
        finite = jnp.all(jnp.isfinite(xi1) & jnp.isfinite(zeta1) & jnp.isfinite(u1)
                         & jnp.isfinite(v1) & jnp.isfinite(p_new))
        status |= jnp.where(finite, 0, st.NAN)
        status |= jnp.where((sol.residual <= accept_threshold(config, config.ppe_tol)) & rp_ok, 0, st.PPE_NOT_CONVERGED)
        status |= jnp.where(jnp.any(through_walls(config, fluid, xi1, zeta1)), st.WALL_PENETRATION, 0)
        status |= jnp.where(jnp.any(search.outside(xi1, zeta1, b)), st.OUTSIDE_BOX, 0)
        status |= jnp.where(overflowed(nbrs) | op.dropped(pr), st.NEIGHBOR_OVERFLOW, 0)
        status |= jnp.where(dt < config.dt_min, st.DT_TOO_SMALL, 0)
        status = status.astype(jnp.int32)

        new = st.State(xi1, zeta1, u1, v1, p_new, rho, jnp.broadcast_to(target, rho.shape).astype(dtype), p_rate,
                       free, s.kind, s.t + dt, s.step + 1, status)
        bulk = fluid & ~free
        info = dict(t=new.t, dt=dt, ppe_iterations=sol.iterations, reproject_iterations=rp_it, ppe_residual=sol.residual, ppe_initial_residual=sol.initial_residual, ppe_fallback=fell_back, wall_guarded=guarded,
                    max_speed=jnp.max(jnp.where(fluid, kernels.safe_hypot(u1, v1), 0.0)),
                    free_surface_count=jnp.sum(free.astype(jnp.int32)),
                    fluid_volume=jnp.sum(jnp.where(bulk, rho0 * vol / rho, jnp.where(fluid, vol, 0.0))),
                    status=status)
        if config.gauges:  # water depth above the bed at each gauge, (G,)
            info["gauges"] = gauges.depth(new, [x for _, x in config.gauges], d0, config.gauge_h * d0)
        if nu_t is not None:  # the largest eddy viscosity of the step's start [length^2/s]
            info["eddy_viscosity_max"] = jnp.max(nu_t)
        if capture:
            info["ppe"] = ppe
        return (new, nbrs), info

    return step


def simulate(config: Config, params: Params, state: st.State, nbrs, n_steps: int, t_end=None,
             checkpoint=None):
    """Runs n_steps steps with lax.scan: the pure function gradients go through.

    Steps that start at or after ``t_end`` (or after an error bit is set) are skipped (lax.cond:
    not computed; their info is zeros, ``active`` False) and leave the state unchanged, so a
    chunk of fixed length ends a run at the first step reaching t_end (exactly t_end when it is
    a multiple of a fixed dt). Returns ((state, nbrs), info) with info arrays
    (n_steps, ...).

    checkpoint (static) sets what reverse mode stores: None keeps every step's intermediates
    (fastest for short runs, memory ~ n_steps x one step); "step" stores only each step's state
    and recomputes the step (memory ~ n_steps x one state); an int k (or "sqrt": k = ceil(sqrt
    n_steps)) nests two scans, n_steps / k stored chunk states and k recomputed inside the chunk
    being differentiated (memory ~ (n_steps / k + k) x one state, one extra forward pass).
    The neighbor list, free-surface flags and guard choices are discrete: they are held as the
    forward pass computed them and not differentiated.
    """
    step = make_step(config)
    t_end = jnp.inf if t_end is None else t_end

    # a step after t_end or after an error is skipped, not computed and discarded: from a failed
    # state (a particle out of the box) its solves would run to their iteration caps
    idle = jax.tree.map(lambda a: jnp.zeros(a.shape, a.dtype), jax.eval_shape(step, (state, nbrs), params)[1])

    def body(carry, i):
        s = carry[0]
        go = (s.t < t_end - 1e-12) & (s.status == 0) & (i < n_steps)
        out, info = lax.cond(go, lambda c: step(c, params), lambda c: (c, idle), carry)
        return out, dict(info, active=go)

    if checkpoint is None:
        return lax.scan(body, (state, nbrs), jnp.arange(n_steps))
    stepper = jax.checkpoint(body)
    if checkpoint == "step":
        return lax.scan(stepper, (state, nbrs), jnp.arange(n_steps))
    if isinstance(checkpoint, str) and checkpoint != "sqrt" or isinstance(checkpoint, float):
        raise ValueError(f"checkpoint must be None, 'step', 'sqrt' or an int >= 1, got {checkpoint!r}")
    k = int(np.ceil(np.sqrt(n_steps))) if checkpoint == "sqrt" else int(checkpoint)
    if k < 1:
        raise ValueError(f"checkpoint must be None, 'step', 'sqrt' or an int >= 1, got {checkpoint!r}")
    outer = -(-n_steps // k)

    @jax.checkpoint
    def chunk(carry, c):
        return lax.scan(stepper, carry, c * k + jnp.arange(k))

    carry, info = lax.scan(chunk, (state, nbrs), jnp.arange(outer))
    return carry, jax.tree.map(lambda a: a.reshape((outer * k,) + a.shape[2:])[:n_steps], info)


simulate_jit = jax.jit(simulate, static_argnums=(0, 4, 6))
