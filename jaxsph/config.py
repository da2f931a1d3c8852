"""The three kinds of solver input, kept apart (STYLE.md item 2).

* ``Config``: static, hashable choices and sizes (scheme, operator guards, stabilizers, solver);
  a jit static argument, so changing it recompiles and features it switches off are compiled out.
* ``Params``: a pytree of everything one may differentiate (bathymetry, viscosity, alpha,
  gravity, density, time step).
* ``State`` (see ``jaxsph.state``): the arrays carried through the time loop.
"""
from __future__ import annotations

import dataclasses
import json
from typing import NamedTuple

import jax
import numpy as np

from .bathymetry import Bathymetry

SCHEMES = ("2nd-1st", "0th-0th")  # paper Table 1
DTYPES = ("float64", "float32")
DS_MODES = ("velocity", "contact")  # where the dynamic stabilizer's correction goes
PRECONDS = ("auto", "multigrid", "jacobi")  # PPE preconditioners (jaxsph.multigrid, the diagonal)
PPE_GUESSES = ("previous", "extrapolated")  # the PPE's start (Config.ppe_guess)
PPE_PRECISIONS = ("float64", "refined")  # pressure.PRECISIONS
WALL_VSTARS = ("gravity", "zero")  # the wall particles' predicted velocity in <div v*>
SURFACE_DEPTHS = ("kernel", "half_spacing")  # the depth of the free-surface Dirichlet value (jaxsph.pressure)
RELAXATION_TARGETS = ("lattice", "initial")  # the density the PPE's relaxation term aims at
SURFACE_FRAMES = ("computational", "physical")  # where the free-surface flag's kernel ratio is read
KERNEL_FRAMES = ("computational", "physical")  # where the kernel's distance is measured
VISCOUS_LAPLACIANS = ("scheme", "signed", "dissipative")  # the viscous term's Laplacian
NORMAL_WALLS = ("all", "below")  # the wall ghosts the free-surface normal counts
BED_FRICTION_LAWS = ("log_layer", "manning")  # how the bed shear is sized (jaxsph.friction)
NEIGHBOR_BUILDS = ("packed", "jax-md")  # how a neighbor-list rebuild packs its pairs (jaxsph.neighbors)


class Params(NamedTuple):
    """Traced (differentiable) parameters.

    bathymetry: h(x) pytree [length]; nu: kinematic viscosity [length^2/s]; alpha: the PPE
    relaxation coefficient of eq. (11) [-]; gravity: g [length/s^2] (acting along -y);
    rho0: reference density [mass/length^3]; dt: the time step, or its upper bound with
    ``Config.adaptive_dt`` [s].
    """

    bathymetry: Bathymetry
    nu: float
    alpha: float
    gravity: float
    rho0: float
    dt: float


def _positive(name, v):
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"Config.{name} must be > 0, got {v!r}")


def _nonnegative(name, v, meaning):
    """ValueError unless v is finite and >= 0; ``meaning`` says what the value is (and what 0 does)."""
    if not (np.isfinite(v) and v >= 0):
        raise ValueError(f"Config.{name} must be >= 0 ({meaning}), got {v!r}")


# Still water (a tank at rest, gentle waves): the options that keep a still tank still, each a
# local error of the first steps removed (benchmarks/README.md "The still tank's surface"; the
# cone scan for beds steeper than |h'| ~ 2), and
# no shifting, which amplifies any disturbance of a still surface. Not the defaults: the dam
# breaks need shifting, and with it kept the formulation options lose a particle through a wall
# in the CADAM dam break within 1.5 s (d0 = 0.15 m). And the PPE started from its extrapolation,
# which a settling tank's pressure follows (the paper's tank: 9.0 -> 5.2 BiCGSTAB iterations a step
# at its fixed step, 12.3 -> 9.3 at the long one; a dam break gains nothing, CADAM loses 5 %:
# benchmarks/README.md "The PPE's start"). scenes.hydrostatic(..., **STILL_WATER).
STILL_WATER = dict(relaxation_target="initial", wall_vstar="gravity", free_surface_frame="physical",
                   clamp_wall_pressure=False, hydrostatic_split=True, normal_walls="below", surface_cone=True,
                   shifting=False, ppe_guess="extrapolated")

# The adaptive step at its force limit (Config.adaptive_dt; dt then its upper bound, e.g. 1 s):
# re-projections and a stronger surface XSPH, without which a free-surface particle mode grows
# by ~0.5 g dt^2 / d0 a step (benchmarks/README.md "The long step"). With STILL_WATER:
# scenes.hydrostatic(..., adaptive_dt=True, dt=1.0, **STILL_WATER, **LONG_STEP). The surface XSPH
# damps 0.56 xsph_eps a step, so less per second the longer the step (9 /s at the force limit),
# and the paper's viscous term grows the surface rows' modes at a rate per second (nu Re(lambda) =
# 10-60 /s at d0 = 0.5 cm, R = 20 cm with kernel_frame "physical"; the run crossed a wall at 3 s):
# the signed viscous Laplacian (SPH(2)'s rows but its one-sided ones) has no growing mode and
# keeps SPH(2)'s interior rows (with the dissipative one, as with nu = 0, the paper's kernel at
# R = 14 cm crosses a wall at 6-7 s; the mechanism not traced); with the surface XSPH at 0.1 the
# paper's full case holds at R = 2-14 cm (the paper's kernel) and 10-24 cm (the physical one)
# (benchmarks/README.md "The viscous term's growing surface modes", "The signed viscous Laplacian").
LONG_STEP = dict(reproject=4, reproject_tol=1e-3, xsph_eps=0.1, viscous_laplacian="signed")

# A faster forward dam break with the adaptive step (Config.adaptive_dt): Courant 0.3 instead of
# 0.2, and the PPE solved to 1e-4 instead of 1e-8 (PySPH's sisph solves to 5e-2). Measured
# (benchmarks/README.md "sisph at its largest step", "The Courant number on CADAM"):
# - PySPH's dam break over 0.25-0.5 s: 0.53x sisph's time per simulated second at its largest
#   stable step, the surge front within a point of sisph's;
# - CADAM, 40 s: at d0 = 0.15 m four of four ensemble runs at the defaults' records in 0.84x the
#   time, at 0.075 m one run in 0.56x; Courant 0.4 loses two of four; on the speed-accuracy
#   chart (both schemes, 0.15-0.05 m, bound 8x) 0.45-0.86x the adaptive defaults' wall time,
#   closer to Ritter's exact solution at seven points of eight (not resolved at each), 0th-0th at
#   0.075-0.05 m the front (0.05 m, three bounds: mean nRMSE 0.052 +- 0.002);
# - the paper's flume (d0 = 2.22 cm, the bound 8x its fixed step): 45 s 20x faster, its gauge
#   records 0.07-0.16 H0 from the fixed-step run's (as much as halving the resolution moves them);
#   the defaults at the same bound move them as much: the longer step does, with its smaller
#   shifting dose per unit time.
# Not the defaults, which the validation ran with, and not for gradients, whose transposed solves
# run to ppe_tol too. The step's bound (the scene's dt) must lie above the Courant limit for the
# preset to act, e.g. scenes.cadam_bump(d0=0.15, adaptive_dt=True, dt=0.022, **FAST_DAMBREAK)
# (8x its fixed step, as measured: 8-9.5x). The dam-break scenes' alpha defaults to 50 dt, so a
# larger bound also strengthens the PPE's relaxation term unless alpha is given.
FAST_DAMBREAK = dict(courant=0.3, ppe_tol=1e-4)

# The option sets by name (``jaxsph run --preset NAME``; ``jaxsph scenes`` lists them).
PRESETS = {"still_water": STILL_WATER, "long_step": LONG_STEP, "fast_dambreak": FAST_DAMBREAK}


@dataclasses.dataclass(frozen=True)
class Config:
    """Static solver configuration (hashable).

    Geometry: d0 particle spacing [length]; h_over_d0 smoothing length / d0 (METHOD.md §1);
    box_lower / box_upper the neighbor-search box in (xi, zeta) [length] (a particle leaving it
    stops the run); walls (xi_min, xi_max, zeta_min) of the closed tank [length]: a fluid
    particle beyond them has penetrated a wall.
    Operators: scheme "2nd-1st" or "0th-0th" (Table 1); transform False compiles the coordinate
    transformation out (flat bed); min_neighbors / max_cond the correction-matrix guard;
    max_stencil_spread: SPH(2) rows whose Laplacian diagonal D_i = -sum_j c_ij is not negative,
    or whose coefficients spread over more than this times their sum (sum |c_ij| > spread
    sum c_ij: a near-singular or wrong-signed PPE row) take the Espanol-Revenga stencil
    (``operators.sph2``; inf, the default: no such check; the dam-break scenes use 20, above the
    still tank's 7; a regular lattice's only rows with D_i >= 0 are its outermost layer). Off in
    the hydrostatic scenes: there every row it would reject is a Dirichlet surface row, and it was
    not found to help (benchmarks/README.md, "The sign of the diagonal").
    max_pair_share: SPH(2) rows whose largest coefficient exceeds this times their sum (the row
    couples its particle to the rest of the water by a net weight near zero or below), and rows
    whose sum is <= 0, take the Espanol-Revenga stencil (``operators.sph2``, on the frame
    Laplacian; inf, the default: no such check). 1.0, the dam breaks' value: the rest of the row
    nets >= 0; below 1 it also rejects rows whose strongest neighbor carries more than that share.
    min_pair_distance (x d0; 0, the default: off; 0.5 in the dam-break scenes): SPH(2) rows with a
    neighbor closer than this take the Espanol-Revenga stencil too (a CADAM row with a neighbor
    0.3 d0 away passed every other guard and gave it a coefficient of the diagonal's sign: 1.3 MPa
    in the PPE; ``operators.sph2``).
    Free surface: free_surface_beta: <rho>_i < beta rho0_ref flags a free-surface particle;
    surface_offset: Dirichlet value rho0 g max(n_y, 0) delta instead of 0 (jaxsph.pressure);
    surface_depth: how delta is found, "half_spacing" (default: d0 / 2 on every flagged particle)
    or "kernel" (d0 / 2 or deeper where the kernel deficit says so: right for the second-row
    particles a steep bed flags, 0.3 instead of 1.1 rho0 g d0 off, but no gain over whole
    still-tank runs, benchmarks/README.md "The still tank's surface").
    free_surface_frame: "computational" (default) flags <rho>_i / rho0_ref < beta in the frame;
    "physical" first maps the ratio to the particle's physical distance from the surface
    (``pressure.physical_ratio``): under a steep bed the sheared frame otherwise flags second-row
    particles and gives them a Dirichlet value a spacing too shallow (moot with kernel_frame
    "physical", whose ratio is already the physical one).
    kernel_frame: where the kernel's distance is measured. "computational" (default, the paper
    §3.2): W(|r_ij|) with r_ij in (xi, zeta), a support round in the frame, which the physical
    frame sees as a sheared ellipse (axes 2.86 and 0.35 x 2h at |h'| = 2.5; the transformed
    Laplacian's metric 67:1 anisotropic on it). "physical": W of the physical distance, a support
    round in (x, y), its gradient mapped to the frame by the chain rule (``operators.pairs``); the
    corrected operators are still assembled on the frame's offsets, hence as exact in (xi, zeta),
    and c_trans (eq. 17) maps them as before (scheme "2nd-1st" only: 0th-0th's operators assume a
    round support in the frame). The neighbor search then runs on the physical positions (x, y) =
    (xi, zeta + h(xi)), cutoff 2h + skin (``solver.KernelSearch``), in the box of (xi, zeta) with its
    zeta range widened by kernel_relief = (h_min, h_max), the bed's range over the box (a bed outside
    it puts particles outside the search box, which stops the run); kernel_slope, the bed's largest
    |h'|, sizes the multigrid's stencils to a pair's reach in the frame (``kernel_reach``). The
    scenes set both from their bed and lay enough wall rows below it to fill the physical support
    (``scenes.tank.tank_config``, ``bed_layers``). The
    dynamic stabilizer and the contact then measure physical distances too, and push along physical
    wall normals (``stabilization.physical_geometry``): the frame's distance fired the stabilizer on
    a pair 1.07 d0 apart by the wall of the R = 20 cm tank at 8.19 s, which set off a surface mode
    that crossed the bed at 8.3 s. The paper's tank at R = 20 cm then stays still over 1 s at d0 =
    1.25, 1 and 0.5 cm where the frame's kernel loses a particle by 0.65 / 0.8 / 0.2 s, and over the
    paper's 10 s at d0 = 1.25 cm (L2 0.036 %; benchmarks/README.md "A kernel round in the physical
    frame", "The stabilizer's distance").
    viscous_laplacian: the Laplacian of the predictor's viscous term nu lap(v) (eqs. 8, 19).
    "scheme" (default, the paper): the scheme's transformed Laplacian, the PPE's. Its SPH(2) rows
    at a one-sided support (the surface) are not dissipative: an open lattice's has eigenvalues
    of real part +12 / d0^2 at h' = 0 and +38 / d0^2 at h' = 1.41, so the explicit step grows
    their modes at nu Re(lambda) whatever dt. "dissipative": eq. (6) on the physical offsets
    (``operators.dissipative_laplacian_stencil``), every coefficient >= 0, no eigenvalue with a
    positive real part; first order (not consistent under disorder: -15 to 30 for lap(x^2 + y^2)
    = 4 under 0.2 d0 jitter), and low where the support is cut. "signed": SPH(2)'s rows where
    their diagonal -sum_j c_ij is negative, the dissipative rows where it is not (an open
    lattice's outermost layer): no growing mode on the lattices and physical-kernel tank states
    measured (+0.03-0.05 /s with the paper's kernel at R = 14-20 cm), the interior's viscous term
    still SPH(2)'s (``solver.viscous_stencil``). In the paper's tank (nu = 9.8e-3 cm^2/s) the
    surface rows' growth is nu Re(lambda) = 10.6 /s at the start at R = 20 cm, d0 = 0.5 cm with
    the physical kernel, 16 / 59 /s at the states of 3.7 / 10 s (1.6 /s
    at the start with the paper's kernel): above what LONG_STEP's surface XSPH damps at the
    force-limit step (9 /s), the run crossed a wall at 2.5-3.5 s; with "dissipative" or "signed"
    (LONG_STEP's) it holds the 10 s; with the paper's kernel at R = 14 cm "dissipative" crosses a
    wall at 6-7 s as nu = 0 does, "scheme" and "signed" hold (benchmarks/README.md "The viscous
    term's growing surface modes", "The signed viscous Laplacian").
    relaxation_target: the density the relaxation term of eq. (11) aims at, "lattice" (default,
    rho0_ref, the paper) or "initial" (each particle's kernel density of its first step, kept in
    State.rho_target): the scene's initial lattice is then at rest for the term, so the rows
    whose support the surface cuts and the columns the bed stretches are not pushed toward the
    flat lattice's density (the paper's tank at R = 10 cm, first step: 25 -> 0.7 rho0 g d0 rms).
    hydrostatic_split: the corrector takes grad p = grad(p + rho0 g y) - rho0 g e_y, the stencil
    acting on the departure from the hydrostatic field only (scheme "2nd-1st": a difference-form
    gradient). An identity of the continuum; discretely, the hydrostatic field is quadratic in
    the computational frame where h'' != 0, and the first-order gradient is wrong on it at rows
    whose support is one-sided (the free surface), an error h' turns into a horizontal force.
    Applied only where the first-order correction is accepted (the guard's plain gradient is not
    exact for the linear part: split there, a dam-break spray particle was shot out of the box).
    normal_walls: the wall ghosts the free-surface normal counts, "all" (default) or "below"
    (the ghosts above the particle left out: above the water line they tilt a corner particle's
    normal, and its Dirichlet value n_y rho0 g d0 / 2 falls 0.4 rho0 g d0 low at R = 10 cm).
    surface_cone: a particle with a fluid neighbor within 1.5 d0 in the 45-degree cone around its
    physical outward normal is not flagged (``pressure.covered``, the scan of Marrone et al.
    2010): under beds steeper than |h'| ~ 2 the kernel ratio flags second and third rows even in
    the physical frame.
    The options below (surface_depth, clamp_wall_pressure, wall_vstar) each remove a local
    error measured in the first steps of a still tank; none improved the whole runs, so the
    defaults keep the validated behaviour.
    free_surface_width: > 0 (default 0.05) blends the Dirichlet value into the PPE rows of
    flagged particles near the threshold, (beta - width) rho0_ref < <rho>_i < beta rho0_ref
    (``pressure.interior_weight``; XSPH weighted the same way): the run varies continuously with
    the particle positions and the bed, and particles that flicker across the threshold (under
    a steep bed) no longer jump between a Dirichlet value and a PPE row (still tank, d0 = 1.25
    cm, R = 10 cm, 0.5 s: 11 % -> 0.9-2.1 % L2 in two runs, benchmarks/README.md). 0: the
    Dirichlet value on every flagged particle (the paper's choice).
    clamp_pressure: negative pressures are set to 0 after the solve (fluid rows, and wall rows
    with clamp_wall_pressure), as in
    MPS/ISPH free-surface practice: without it the divergence and relaxation terms of thin,
    irregular films (a dam-break front two or three particles deep) give suctions of several
    rho0 g d0 that pull the front back (at d0 = H0 / 6 its leading water stalled at 0.06-0.4
    of 2 sqrt(g H0) instead of running at 0.84). A kink in the bed gradient: gradient work sets
    it False (README "Gradients"). clamp_wall_pressure: True (default) clamps the wall ghosts
    too; False keeps their extrapolated values, negative above the water line, which continue the
    linear field a corner particle's gradient needs where the surface meets a side wall (clamped,
    a still tank's corner particle has a 0.27 g gradient error at R = 10 cm).
    wall_vstar: the wall particles' predicted velocity in <div v*>: "zero" (default) v* = 0 (the
    paper, METHOD.md §5 step 5); "gravity": v_w - g dt, the walls' own body-force predictor,
    consistent with the extrapolation rows, which already carry rho0 g (a still tank then starts
    without a pressure transient: its first step's bulk pressure is 30-60 % high with "zero"; the
    dam-break front at d0 = 2 cm is slower with it, G1 not reached by 1 s against 0.97 s).
    PPE: ppe_solver (krylov.METHODS), ppe_tol (relative residual target), ppe_accept (a larger
    true residual, or one above ppe_tol where that is looser, stops the run), ppe_maxiter,
    ppe_fallback (a method that redoes a solve whose true residual exceeds that threshold, from
    where it stopped; None: no second try); ppe_precond:
    "multigrid" (one aggregation multigrid cycle, ``jaxsph.multigrid``: ~10x fewer iterations,
    each ~3.5x dearer), "jacobi", or "auto" (default: multigrid where ``multigrid.worthwhile``, i.e.
    from 2,000 particles in a box that is not mostly air, and from 10,000 whatever the box;
    where it takes Jacobi from 2,000 particles up, a failed solve is redone by ppe_solver
    preconditioned by the V-cycle (set up only then) instead of by ppe_fallback: a collapsing
    column 80 particles deep stalled Jacobi's BiCGSTAB and GMRES at 2e-5 where the V-cycle
    converged in 21 iterations). multigrid_capacity: the cells kept on each multigrid level
    (``multigrid.capacities``; (), the default: a bound from the particle count, mostly padding
    for water in bulk); ``jaxsph.run`` sets it to 1.25x the cells the state occupies
    (``solver.size_multigrid``) and grows it when the water spreads; a cell past its level's
    capacity only loses its coarse correction (a weaker preconditioner, never another answer).
    multigrid_cycle: "W" (default: each cell level corrected twice from the one below it; on PySPH's
    dam break 13 against 27 iterations, the solve 0.65x, the step 0.85-0.90x; the paper's tank as
    fast; the step's first compile ~2 s longer) or "V".
    ppe_precision: "float64" (the Krylov method and its preconditioner) or "refined" (float32
    Krylov solves to ppe_inner_tol, float32-preconditioned, inside float64 iterative refinement,
    ``krylov.refine``); the true residual is float64 and held to ppe_tol in both
    (``pressure.solve``), and a failed solve's retry is float64.
    ppe_guess: the Krylov solve's start, "previous" (default: each particle's last pressure) or
    "extrapolated" (p + dt * State.p_rate, the last step's pressure change carried on at its rate:
    a Lagrangian particle's pressure changes smoothly as it moves through the field).
    Stabilizers (METHOD.md §6), each switchable: xsph / xsph_eps (free-surface particles only);
    dynamic_stabilizer / ds_distance (x d0) / ds_kappa / ds_smooth / ds_mode: ds_smooth in [0, 1]
    is the width of a C1 onset of the push as a fraction of ds_distance (0, the default: the linear
    onset kappa (d_DS - r), a kink at r = d_DS that makes a loss of the run kinked in the bed;
    ``stabilization.onset``); "velocity" keeps the DS
    correction in the particle velocity (Tsuruta et al.; the default); "contact" only moves the
    particles by dt times it and removes the approach velocity of close pairs and the velocity
    into the wall (``stabilization.contact``). In a gradient the velocity mode makes each close
    pair an undamped spring of the tangent map (stiffness kappa / dt^2, eigenvalues on the unit
    circle) that the pair switch pumps: the adjoint grows exponentially (benchmarks/README.md,
    "Why long-run gradients explode"); ds_gradient False holds the DS (and contact) correction
    fixed in reverse and forward mode (stop_gradient): the forward run is unchanged, the gradient
    is that of the run with the correction taken as a given forcing (a surrogate that stays
    bounded where the exact one explodes); shifting / shifting_coeff (D = A h^2) /
    shifting_cap (x d0 per step) / shifting_dt: 0 (the default, the paper's) shifts by D every
    step, so a run's shifting per unit time is D / dt and a smaller step shifts more; a time > 0
    [time] scales D by dt / shifting_dt, the dose of a step of shifting_dt at any step (an adaptive
    or refined step then shifts the same per unit time; benchmarks/README.md "Shifting per step").
    reproject: extra projections of the corrected velocity (0: the paper's one). The approximate
    projection's Laplacian is not the divergence of its gradient where the support is one-sided,
    so the corrected field keeps a divergence near the free surface; each re-projection solves
    the PPE once more for it (p = 0 on the surface, no gravity, no relaxation, from a zero guess
    to the relative residual reproject_tol) and corrects the fluid velocities, an iteration
    toward the consistent projection. Without it a surface particle mode grows by ~0.5 g dt^2 / d0
    a step (a still tank at the force limit loses a particle in ~300 steps at any d0); with 2-4 and
    xsph_eps 0.1 it runs at that limit (``LONG_STEP``; benchmarks/README.md "The long step").
    bed_roughness: the equivalent sand roughness k_s [length] of a bed shear on the fluid layer
    next to the bed (``jaxsph.friction``; 0, the default: no bed friction beyond the no-slip
    viscous walls, compiled out). bed_friction_law sizes it: "log_layer" (the rough-wall log law
    at the first layer's height, from that layer's velocity) or "manning" (the stress of the
    depth-averaged Manning-Strickler law, n = k_s^(1/6) / (8.1 sqrt(g)), from each column's water
    depth and mean velocity: the shear a shallow-water model with that n applies).
    eddy_viscosity: the Smagorinsky constant C_s of a sub-particle-scale eddy viscosity
    nu_t = (C_s d0)^2 |S| added to the predictor's viscous term as div(nu_t grad v)
    (``jaxsph.turbulence``; 0, the default: laminar nu only, compiled out; 0.12 is SPH's SPS value,
    ``turbulence.SMAGORINSKY``). The adaptive step then keeps dt <= 0.125 d0^2 / (nu + max nu_t);
    a fixed step (adaptive_dt off) must keep that limit itself: nothing checks it. The step's info
    gives max nu_t as ``eddy_viscosity_max``.
    wall_guard: a fluid particle the step carries past a wall plane is mirrored back and loses
    its velocity into the wall (``stabilization.wall_guard``; counted per step in the diagnostics'
    ``wall_guarded``) instead of stopping the run with WALL_PENETRATION. Off by default (a still
    tank whose particle crosses the bed has failed); the dam-break scenes turn it on: their spray
    falls onto the bed faster than the pressure and the dynamic stabilizer stop it at the adaptive
    step (benchmarks/README.md "Accuracy against cost").
    Time step: adaptive_dt with courant (|v| dt / d0 <= courant), the viscous limit
    (nu dt m / d0^2 <= 0.125, m the transformed Laplacian's metric factor over the fluid,
    ``solver.viscous_metric``: 1 on a flat bed, 8.1 at |h'| = 2.5, 1 for the dissipative
    viscous Laplacian) and the force limit dt <= force_number sqrt(h / g) (METHOD.md §9;
    0.25 by default; the still tank at its force limit with LONG_STEP is where this binds);
    dt_min a floor below which the run stops.
    gauges: ((name, x), ...) water-level gauges recorded every step (jaxsph.gauges: a column
    integral of fluid volume under a 1D M4 kernel of smoothing length gauge_h d0 [x d0]).
    skin: Verlet skin of the neighbor list (x d0). neighbor_room (>= 1): the spare capacity a new
    list is allocated with, slots per particle and particles per cell, over the fullest row and
    cell (jax-md's capacity_multiplier; 1.5, jax-md's default 1.25). An overflow later costs a
    redone chunk and a compile for the grown list: PySPH's dam break overflowed its cells at step
    50 and its slots at step 75 at 1.25 and never in 0.1 s at 1.5, the whole 0.1 s after the first
    compile 0.34x the time (16.7 against 5.75 us per particle-step). Since the kernel-support
    slots no longer follow the list's (``support_slots``) a larger room costs a step nothing this
    machine resolves (0.92-1.10x on the dam break, the paper's tank, CADAM; benchmarks/README.md
    "Neighbor room"); 1.25 cost 1.02-1.20x before. neighbor_build: how a rebuild packs the pairs,
    "packed" (``NeighborSearch.update``: jax-md's cell list, packed by bits) or "jax-md" (its
    own Dense rebuild, 2.2-2.6x slower on the dam breaks); the same list either way. support_slots: the slots per particle
    the step keeps, holding each particle's pairs inside the kernel support 2h (``operators.compact``;
    the list's other slots, padding and the skin's pairs, hold zero coefficients and cost in every
    stencil and PPE matvec): 0 (default) 1.25 x a lattice particle's pairs inside 2h (25 at h = 1.2
    d0, ``operators.lattice_support_slots``), else that many; at most the list's slots (a value at
    or above them keeps the list whole, uncompacted); a step with more pairs inside 2h is an
    overflow, after which the driver grows them 1.5x (the list keeps its slots). dtype: "float64" or "float32" (the PPE
    matrix and right-hand side are built in the run's dtype and solved in float64 either way).
    """

    d0: float
    box_lower: tuple[float, float]
    box_upper: tuple[float, float]
    walls: tuple[float, float, float]
    scheme: str = "2nd-1st"
    h_over_d0: float = 1.2
    transform: bool = True
    min_neighbors: int = 6
    max_cond: float = 1e6
    max_stencil_spread: float = float("inf")
    max_pair_share: float = float("inf")
    min_pair_distance: float = 0.0
    free_surface_beta: float = 0.97
    free_surface_width: float = 0.05
    surface_offset: bool = True
    surface_depth: str = "half_spacing"
    wall_vstar: str = "zero"
    relaxation_target: str = "lattice"
    free_surface_frame: str = "computational"
    kernel_frame: str = "computational"
    viscous_laplacian: str = "scheme"
    kernel_slope: float = 0.0
    kernel_relief: tuple = (0.0, 0.0)
    hydrostatic_split: bool = False
    normal_walls: str = "all"
    surface_cone: bool = False
    clamp_pressure: bool = True
    clamp_wall_pressure: bool = True
    ppe_solver: str = "bicgstab"
    ppe_tol: float = 1e-8
    ppe_accept: float = 1e-6
    ppe_maxiter: int = 2000
    ppe_fallback: str | None = "scipy_gmres"
    ppe_precond: str = "auto"
    ppe_precision: str = "float64"
    ppe_guess: str = "previous"
    ppe_inner_tol: float = 1e-4
    multigrid_capacity: tuple[int, ...] = ()
    multigrid_cycle: str = "W"
    xsph: bool = True
    xsph_eps: float = 0.01
    dynamic_stabilizer: bool = True
    ds_distance: float = 0.9
    ds_kappa: float = 0.2
    ds_smooth: float = 0.0
    ds_mode: str = "velocity"
    ds_gradient: bool = True
    shifting: bool = True
    shifting_coeff: float = 0.2
    shifting_cap: float = 0.1
    shifting_dt: float = 0.0
    reproject: int = 0
    reproject_tol: float = 1e-3
    bed_roughness: float = 0.0
    bed_friction_law: str = "log_layer"
    eddy_viscosity: float = 0.0
    wall_guard: bool = False
    adaptive_dt: bool = False
    courant: float = 0.2
    force_number: float = 0.25
    dt_min: float = 0.0
    gauges: tuple[tuple[str, float], ...] = ()
    gauge_h: float = 1.0
    skin: float = 0.3
    neighbor_room: float = 1.5
    neighbor_build: str = "packed"
    support_slots: int = 0
    dtype: str = "float64"

    def __post_init__(self):
        from .krylov import METHODS

        _positive("d0", self.d0)
        _positive("h_over_d0", self.h_over_d0)
        if self.scheme not in SCHEMES:
            raise ValueError(f"Config.scheme must be one of {SCHEMES}, got {self.scheme!r}")
        if self.ppe_solver not in METHODS:
            raise ValueError(f"Config.ppe_solver must be one of {METHODS}, got {self.ppe_solver!r}")
        if self.ppe_fallback is not None and self.ppe_fallback not in METHODS:
            raise ValueError(f"Config.ppe_fallback must be None or one of {METHODS}, got {self.ppe_fallback!r}")
        if self.ppe_precond not in PRECONDS:
            raise ValueError(f"Config.ppe_precond must be one of {PRECONDS}, got {self.ppe_precond!r}")
        from .multigrid import CYCLES

        if self.multigrid_cycle not in CYCLES:
            raise ValueError(f"Config.multigrid_cycle must be 'W' or 'V', got {self.multigrid_cycle!r}")
        if self.ppe_guess not in PPE_GUESSES:
            raise ValueError(f"Config.ppe_guess must be one of {PPE_GUESSES}, got {self.ppe_guess!r}")
        if self.ppe_precision not in PPE_PRECISIONS:
            raise ValueError(f"Config.ppe_precision must be one of {PPE_PRECISIONS}, got {self.ppe_precision!r}")
        if self.ppe_precision == "refined" and self.ppe_solver not in ("bicgstab", "cg"):
            raise ValueError(f"Config.ppe_precision 'refined' needs ppe_solver 'bicgstab' or 'cg', "
                             f"got {self.ppe_solver!r}")
        if not 0 < self.ppe_inner_tol < 1:
            raise ValueError(f"Config.ppe_inner_tol must be in (0, 1), got {self.ppe_inner_tol!r}")
        if not (isinstance(self.multigrid_capacity, tuple)
                and all(isinstance(c, (int, np.integer)) and c >= 1 for c in self.multigrid_capacity)):
            raise ValueError(f"Config.multigrid_capacity must be a tuple of positive ints (cells per multigrid "
                             f"level; (): the bound from the particle count), got {self.multigrid_capacity!r}")
        if not (np.isfinite(self.ds_smooth) and 0 <= self.ds_smooth <= 1):
            raise ValueError(f"Config.ds_smooth must be in [0, 1] (a fraction of ds_distance), got {self.ds_smooth!r}")
        if self.ds_mode not in DS_MODES:
            raise ValueError(f"Config.ds_mode must be one of {DS_MODES}, got {self.ds_mode!r}")
        if self.wall_vstar not in WALL_VSTARS:
            raise ValueError(f"Config.wall_vstar must be one of {WALL_VSTARS}, got {self.wall_vstar!r}")
        if self.relaxation_target not in RELAXATION_TARGETS:
            raise ValueError(f"Config.relaxation_target must be one of {RELAXATION_TARGETS}, "
                             f"got {self.relaxation_target!r}")
        if self.normal_walls not in NORMAL_WALLS:
            raise ValueError(f"Config.normal_walls must be one of {NORMAL_WALLS}, got {self.normal_walls!r}")
        if self.hydrostatic_split and self.scheme != "2nd-1st":
            raise ValueError("Config.hydrostatic_split needs a difference-form pressure gradient, "
                             f"scheme '2nd-1st'; got scheme {self.scheme!r}")
        if self.kernel_frame not in KERNEL_FRAMES:
            raise ValueError(f"Config.kernel_frame must be one of {KERNEL_FRAMES}, got {self.kernel_frame!r}")
        if self.kernel_frame == "physical" and self.scheme != "2nd-1st":
            raise ValueError("Config.kernel_frame 'physical' needs scheme '2nd-1st' (its corrected operators are "
                             f"exact whatever the kernel's shape; 0th-0th's are not), got scheme={self.scheme!r}")
        if self.viscous_laplacian not in VISCOUS_LAPLACIANS:
            raise ValueError(f"Config.viscous_laplacian must be one of {VISCOUS_LAPLACIANS}, "
                             f"got {self.viscous_laplacian!r}")
        if not (np.isfinite(self.kernel_slope) and self.kernel_slope >= 0):
            raise ValueError(f"Config.kernel_slope must be a slope |h'| >= 0, got {self.kernel_slope!r}")
        relief = np.asarray(self.kernel_relief, float)
        if relief.shape != (2,) or not np.all(np.isfinite(relief)) or relief[0] > relief[1]:
            raise ValueError(f"Config.kernel_relief must be (h_min, h_max) [length] with h_min <= h_max, "
                             f"got {self.kernel_relief!r}")
        if self.free_surface_frame not in SURFACE_FRAMES:
            raise ValueError(f"Config.free_surface_frame must be one of {SURFACE_FRAMES}, "
                             f"got {self.free_surface_frame!r}")
        if self.surface_depth not in SURFACE_DEPTHS:
            raise ValueError(f"Config.surface_depth must be one of {SURFACE_DEPTHS}, got {self.surface_depth!r}")
        if self.dtype not in DTYPES:
            raise ValueError(f"Config.dtype must be one of {DTYPES}, got {self.dtype!r}")
        if not (isinstance(self.reproject, int) and self.reproject >= 0):
            raise ValueError(f"Config.reproject must be an int >= 0 (extra projections), got {self.reproject!r}")
        if not 0 < self.free_surface_beta < 1:
            raise ValueError(f"Config.free_surface_beta must be in (0, 1), got {self.free_surface_beta!r}")
        w = self.free_surface_width
        if not (np.isfinite(w) and 0 <= w < self.free_surface_beta):
            raise ValueError(f"Config.free_surface_width must be in [0, beta = {self.free_surface_beta!r}), "
                             f"got {w!r}")
        for name in ("ppe_tol", "ppe_accept", "reproject_tol", "xsph_eps", "ds_distance", "ds_kappa", "shifting_coeff",
                     "shifting_cap", "courant", "force_number", "max_cond"):
            _positive(name, getattr(self, name))
        if not (self.max_stencil_spread >= 1):  # a spread is never below its sum; inf turns the check off
            raise ValueError(f"Config.max_stencil_spread must be >= 1 (or inf: off), got {self.max_stencil_spread!r}")
        if not (np.isfinite(self.min_pair_distance) and 0 <= self.min_pair_distance < 2 * self.h / self.d0):
            raise ValueError(f"Config.min_pair_distance must be in [0, 2 h / d0) (x d0; 0: off), got {self.min_pair_distance!r}")
        if not (self.max_pair_share > 0):  # inf turns the check off
            raise ValueError(f"Config.max_pair_share must be > 0 (or inf: off), got {self.max_pair_share!r}")
        names = [g[0] for g in self.gauges]
        if len(set(names)) != len(names) or not all(isinstance(n, str) and n for n in names):
            raise ValueError(f"Config.gauges needs unique non-empty names, got {names!r}")
        for name, x in self.gauges:
            if not np.isfinite(x) or not self.box_lower[0] <= x <= self.box_upper[0]:
                raise ValueError(f"Config.gauges: gauge {name!r} at x = {x!r} is outside the box "
                                 f"{self.box_lower[0]} <= x <= {self.box_upper[0]}")
        _positive("gauge_h", self.gauge_h)
        _nonnegative("shifting_dt", self.shifting_dt, "a time; 0: D every step")
        _nonnegative("bed_roughness", self.bed_roughness, "a roughness length; 0: off")
        _nonnegative("eddy_viscosity", self.eddy_viscosity, "the Smagorinsky constant C_s, 0.12 in SPH's SPS; 0: off")
        if self.bed_friction_law not in BED_FRICTION_LAWS:
            raise ValueError(f"Config.bed_friction_law must be one of {BED_FRICTION_LAWS}, got {self.bed_friction_law!r}")
        if isinstance(self.support_slots, (bool, np.bool_)) or not (
                isinstance(self.support_slots, (int, np.integer)) and self.support_slots >= 0):
            raise ValueError(f"Config.support_slots must be an int >= 0 (kernel-support slots per particle; 0: 1.25 x "
                             f"a lattice particle's pairs inside 2h), got {self.support_slots!r}")
        _nonnegative("skin", self.skin, "the Verlet skin, x d0")
        _nonnegative("dt_min", self.dt_min, "the adaptive step's floor [s]; 0: none")
        if not (np.isfinite(self.neighbor_room) and self.neighbor_room >= 1):
            raise ValueError(f"Config.neighbor_room must be a spare-capacity factor >= 1, got {self.neighbor_room!r}")
        if self.neighbor_build not in NEIGHBOR_BUILDS:
            raise ValueError(f"Config.neighbor_build must be one of {NEIGHBOR_BUILDS}, got {self.neighbor_build!r}")
        if isinstance(self.ppe_maxiter, (bool, np.bool_)) or not (
                isinstance(self.ppe_maxiter, (int, np.integer)) and self.ppe_maxiter >= 1):
            raise ValueError(f"Config.ppe_maxiter must be an int >= 1, got {self.ppe_maxiter!r}")

    @property
    def h(self) -> float:
        return self.h_over_d0 * self.d0

    @property
    def physical_kernel(self) -> bool:
        """True where the kernel is round in the physical frame: ``kernel_frame`` "physical" with the
        transform on (without it the two frames coincide)."""
        return self.transform and self.kernel_frame == "physical"

    @property
    def kernel_reach(self) -> float:
        """The computational-frame distance, in units of the support 2h, out to which the kernel
        reaches: 1, or with ``kernel_frame`` "physical" the largest singular value of the map
        d(x, y)/d(xi, zeta) = [[1, 0], [h', 1]] at |h'| = kernel_slope, (s + sqrt(s^2 + 4)) / 2
        (2.86 at s = 2.51: the physical circle of radius 2h is an ellipse in the frame, of the
        same area, det J = 1)."""
        if not self.physical_kernel:
            return 1.0
        s = float(self.kernel_slope)
        return 0.5 * (s + float(np.sqrt(s * s + 4.0)))

    def to_json(self) -> str:
        return json.dumps(dataclasses.asdict(self))


def check_params(params: Params):
    """ValueError naming the parameter when a physical parameter is out of range."""
    for name, lo, strict in (("nu", 0.0, False), ("alpha", 0.0, False), ("gravity", 0.0, False),
                             ("rho0", 0.0, True), ("dt", 0.0, True)):
        raw = getattr(params, name)
        if isinstance(raw, (bool, np.bool_)):
            raise ValueError(f"Params.{name} must be a number, got {raw!r}")
        try:
            v = float(raw)
        except (TypeError, ValueError):
            if isinstance(raw, jax.core.Tracer):  # a scene built under jit / grad: JAX's own error says more
                raise
            raise ValueError(f"Params.{name} must be a number, got {raw!r}") from None
        if not np.isfinite(v) or v < lo or (strict and v <= lo):
            raise ValueError(f"Params.{name} must be {'>' if strict else '>='} {lo}, got {v!r}")
