"""Dam breaks over a triangular bottom sill (paper §5.2, METHOD.md §10.2) and the CADAM bump test.

Both are closed flumes: a reservoir of depth H0 behind a gate removed at t = 0, a dry bed beyond
it, a triangular sill (``bathymetry.TriangularSill``, kinks rounded to C^2) and a pool of still
water downstream. The coordinate transformation is exact wherever h = 0 (J = I, c_trans = the
plain Laplacian), so one transformed operator set covers the whole flume.
"""
from __future__ import annotations

import math

import numpy as np

from .. import bathymetry as bm
from ..config import SCHEMES, Params, check_params
from . import Scene
from .tank import check_positive, column_particles, initial_state, tank_config

LAYERS = 3
# Config.max_stencil_spread of the dam breaks: above the still tank's rows (at most 7.2, R = 10 cm,
# d0 = 1 cm), below the 51 of the CADAM row whose PPE solution spiked (d0 = 0.075 m, 15.15 s); the
# guard also rejects every row with a positive diagonal (thin layers: spikes of ~1 MPa)
STENCIL_SPREAD = 20.0
# Config.max_pair_share of the dam breaks: a row tied to one neighbor (its coupling to the rest nets to
# <= 0; the largest share of CADAM's 30,250 rows at d0 = 0.02 m, 7.52 s: 1.019, the 99.9th percentile 0.345,
# a lattice's inner rows <= 0.19), whose close pair's PPE block spiked to 2.2 MPa there
PAIR_SHARE = 1.0
# Config.min_pair_distance of the dam breaks (x d0): a CADAM row at d0 = 0.03 m, 14.80 s, passed the
# guards above with a neighbor 0.30 d0 away of coefficient -0.70 x its row sum (1.34 MPa, a particle
# kicked out of the box); 0.4-0.6 all reject that pair's 2 rows alone (benchmarks/README.md)
CLOSE_PAIR = 0.5
GUARDS = dict(wall_guard=True, max_stencil_spread=STENCIL_SPREAD, max_pair_share=PAIR_SHARE,
              min_pair_distance=CLOSE_PAIR)  # the dam breaks' Config defaults

_COMMON = (
    ("scheme", "2nd-1st", f"operator set of Table 1, one of {SCHEMES}"),
    ("rounding", None, "half-width of the C^2 rounding of the sill's kinks [length]; default 4 d0"),
    ("dtype", "float64", "float64 or float32 (PPE in float64 either way)"),
    ("ppe_solver", "bicgstab", "PPE Krylov method (jaxsph.krylov.METHODS)"),
    ("adaptive_dt", False, "adaptive time step (dt is then its upper bound)"),
    ("xsph", True, "XSPH on free-surface particles"),
    ("dynamic_stabilizer", True, "dynamic stabilizer"),
    ("shifting", True, "optimized particle shifting"),
    ("gauges", None, "water-level gauges ((name, x), ...); default the scene's"),
    ("headroom", None, "height of the neighbor-search box above the wall tops [length]; default 4 h0 (a particle "
                       "thrown higher stops the run)"),
    ("wall_guard", GUARDS["wall_guard"], "mirror a fluid particle the step carried past a wall back (Config.wall_guard)"),
    ("max_stencil_spread", GUARDS["max_stencil_spread"], "SPH(2) rows with a non-negative diagonal or spread beyond this x their sum take Espanol-Revenga's (Config)"),
    ("max_pair_share", GUARDS["max_pair_share"], "SPH(2) rows whose largest coefficient exceeds this x their sum take Espanol-Revenga's (Config)"),
    ("min_pair_distance", GUARDS["min_pair_distance"], "SPH(2) rows with a neighbor closer than this x d0 take Espanol-Revenga's (Config)"),
)

SILL_PARAMETERS = (
    ("d0", 0.4, "particle spacing [cm] (Table 3: 0.4 and 0.2)"),
    ("dt", None, "time step [s]; default 1e-4 s * d0 / 0.4 cm (Table 3)"),
    ("alpha", None, "PPE relaxation coefficient; default 50 dt (Table 3, METHOD.md item 10)"),
    ("nu", 9.8e-3, "kinematic viscosity [cm^2/s]"),
    ("g", 980.0, "gravity [cm/s^2]"),
    ("rho0", 1.0, "density [g/cm^3]"),
    ("length", 560.0, "flume length [cm], closed at both ends"),
    ("gate", 239.0, "gate position [cm]; reservoir 0 < x < gate"),
    ("h0", 11.1, "reservoir depth H0 [cm]"),
    ("sill", (400.0, 445.0, 490.0), "sill start, crest and end [cm]"),
    ("sill_height", 6.5, "sill height [cm]"),
    ("pool_level", 2.5, "still-water level of the downstream pool [cm]"),
    ("pool_from", 490.0, "pool upstream edge [cm] (water wherever the bed is below pool_level)"),
    ("t_end", 45.0, "default end time [s]"),
    ("output_interval", 0.1, "snapshot interval [s]"),
) + _COMMON
SILL_GAUGES = (("G1", 393.5), ("G2", 492.5), ("G3", 557.5))

CADAM_PARAMETERS = (
    ("d0", 0.05, "particle spacing [m]"),
    ("dt", None, "time step [s]; default 0.1 d0 / (2 sqrt(g H0)) (Courant 0.1 at the front celerity)"),
    ("alpha", None, "PPE relaxation coefficient; default 50 dt (the Table 3 rule)"),
    ("nu", 1e-6, "kinematic viscosity [m^2/s]"),
    ("g", 9.81, "gravity [m/s^2]"),
    ("rho0", 1000.0, "density [kg/m^3]"),
    ("length", 38.0, "flume length [m], closed at both ends"),
    ("gate", 15.5, "gate position [m]; reservoir 0 < x < gate"),
    ("h0", 0.75, "reservoir depth H0 [m]"),
    ("sill", (25.5, 28.5, 31.5), "bump toe, crest and lee toe [m]"),
    ("sill_height", 0.4, "bump height [m]"),
    ("pool_level", 0.15, "still-water level of the downstream pool [m]"),
    ("pool_from", 28.5, "pool upstream edge [m] (water wherever the bed is below pool_level)"),
    ("t_end", 40.0, "default end time [s]"),
    ("output_interval", 0.5, "snapshot interval [s]"),
) + _COMMON
# Gn stands n metres downstream of the gate (../shared/data/README.md)
CADAM_GAUGES = (("G4", 19.5), ("G10", 25.5), ("G13", 28.5), ("G20", 35.5))


def _gauge_pairs(gauges) -> tuple:
    """((name, x), ...) from gauges given as pairs; ValueError naming ``gauges`` otherwise."""
    try:
        pairs = tuple((str(n), float(x)) for n, x in gauges)
    except (TypeError, ValueError):
        raise ValueError(f"gauges must be (name, x) pairs, e.g. (('G4', 19.5), ('G20', 35.5)), got {gauges!r}") from None
    return pairs


def _flume(name, units, default_gauges, *, gauges, d0, dt, alpha, nu, g, rho0, length, gate, h0, sill, sill_height,
           pool_level, pool_from, t_end, output_interval, scheme, rounding, dtype, ppe_solver,
           adaptive_dt, xsph, dynamic_stabilizer, shifting, headroom, default_dt, **config_overrides) -> Scene:
    gauges = default_gauges if gauges is None else _gauge_pairs(gauges)
    args = {k: v for k, v in locals().items() if k not in ("name", "units", "default_gauges", "default_dt",
                                                            "config_overrides")}
    args["gauges"] = [list(g) for g in gauges]
    args.update(config_overrides)
    for k in ("d0", "length", "gate", "h0", "sill_height", "g", "rho0", "t_end", "output_interval"):
        check_positive(k, args[k])  # nu >= 0 is checked with the other Params
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    x0, xc, x1 = (float(v) for v in sill)
    if not 0 < gate < x0 < xc < x1 < length:
        raise ValueError(f"need 0 < gate < sill start < crest < end < length, got gate = {gate}, "
                         f"sill = {tuple(sill)}, length = {length}")
    if not 0 <= pool_level < h0:
        raise ValueError(f"pool_level must be in [0, h0 = {h0}), got {pool_level!r}")
    if length / d0 < 8 or h0 / d0 < 2:
        raise ValueError(f"d0 = {d0} is too coarse: need length >= 8 d0 and h0 >= 2 d0")
    width = math.floor(length / d0 + 1e-9) * d0  # the flume as a whole number of lattice columns
    if rounding is not None and (isinstance(rounding, bool) or not isinstance(rounding, (int, float, np.number))):
        raise ValueError(f"rounding must be a length [the scene's unit] or None (4 d0), got {rounding!r}")
    rounding = 4 * d0 if rounding is None else float(rounding)
    check_positive("rounding", rounding)
    half_flank = 0.5 * min(xc - x0, x1 - xc)
    if rounding > half_flank:
        raise ValueError(f"rounding = {rounding} must be <= {half_flank} (half the shorter flank)")
    bed = bm.TriangularSill(x0, xc, x1, float(sill_height), rounding)
    dt = default_dt(d0) if dt is None else dt
    alpha = 50.0 * dt if alpha is None else alpha
    params = Params(bathymetry=bed, nu=nu, alpha=alpha, gravity=g, rho0=rho0, dt=dt)
    check_params(params)
    wall_top = 2.0 * h0 + LAYERS * d0
    # 4 h0: a CADAM run at d0 = 0.0375 m threw a spray particle 2 h0 above the walls at 8.9 s (the
    # box of 2 h0 stopped it there); the taller box cost nothing measurable (benchmarks/README.md)
    headroom = 4.0 * h0 if headroom is None else headroom
    check_positive("headroom", headroom)
    config_overrides = {**GUARDS, **config_overrides}  # spray on the bed, sparse surface clouds
    config, below = tank_config(width, wall_top, d0, LAYERS, bed, headroom=float(headroom), scheme=scheme, transform=True,
                         dtype=dtype, ppe_solver=ppe_solver, xsph=xsph, dynamic_stabilizer=dynamic_stabilizer,
                         shifting=shifting, adaptive_dt=adaptive_dt,
                         gauges=tuple((n, float(x)) for n, x in gauges if x < width), **config_overrides)
    surface = lambda x: np.where(x < gate, h0, np.where(x > pool_from, pool_level, -np.inf))
    # unstretched: a column holds n d0 of water with n = round(depth / d0); a stretched column
    # would start compressed and expand to n d0 anyway (every particle has volume d0^2)
    xi, zeta, kind = column_particles(width, wall_top, d0, LAYERS, surface, bed, stretch=False, bed_layers=below)
    args.update(dt=dt, alpha=alpha, rounding=rounding, sill=[x0, xc, x1], headroom=float(headroom))
    return Scene(name, config, params, initial_state(xi, zeta, kind, dtype), args, units, t_end,
                 output_interval)


def dambreak_sill(d0=0.4, scheme="2nd-1st", dt=None, alpha=None, nu=9.8e-3, g=980.0, rho0=1.0,
                  length=560.0, gate=239.0, h0=11.1, sill=(400.0, 445.0, 490.0), sill_height=6.5,
                  pool_level=2.5, pool_from=490.0, t_end=45.0, output_interval=0.1, rounding=None,
                  dtype="float64", ppe_solver="bicgstab", adaptive_dt=False, xsph=True,
                  dynamic_stabilizer=True, shifting=True, gauges=None, headroom=None, **config_overrides) -> Scene:
    """The paper's §5.2 flume (Soares-Frazao 2007 layout, METHOD.md §10.2), cm-g-s units.

    Gauges G1 = 393.5, G2 = 492.5, G3 = 557.5 cm. The experiment's series are not public: this
    scene compares schemes and resolutions (paper Figs. 7-10); it is not validated against data.
    """
    return _flume("dambreak_sill", "cm, g, s (pressure in g/(cm s^2) = 0.1 Pa)", SILL_GAUGES, **{
        k: v for k, v in locals().items() if k not in ("config_overrides",)},
        default_dt=lambda d: 1e-4 * d / 0.4, **config_overrides)


def cadam_bump(d0=0.05, scheme="2nd-1st", dt=None, alpha=None, nu=1e-6, g=9.81, rho0=1000.0,
               length=38.0, gate=15.5, h0=0.75, sill=(25.5, 28.5, 31.5), sill_height=0.4,
               pool_level=0.15, pool_from=28.5, t_end=40.0, output_interval=0.5, rounding=None,
               dtype="float64", ppe_solver="bicgstab", adaptive_dt=False, xsph=True,
               dynamic_stabilizer=True, shifting=True, gauges=None, headroom=None, **config_overrides) -> Scene:
    """The CADAM dam break over a triangular bump (38 m flume), SI units.

    Gauges G4 = 19.5, G10 = 25.5 (bump toe), G13 = 28.5 (crest), G20 = 35.5 m, whose measured
    depths are in ../shared/data/cadam_bump_digitized (``jaxsph.scenes.cadam_data``).
    """
    return _flume("cadam_bump", "m, kg, s (pressure in Pa)", CADAM_GAUGES, **{
        k: v for k, v in locals().items() if k not in ("config_overrides",)},
        default_dt=lambda d: 0.1 * d / (2.0 * math.sqrt(g * h0)), **config_overrides)


dambreak_sill.PARAMETERS = SILL_PARAMETERS
cadam_bump.PARAMETERS = CADAM_PARAMETERS


def front_celerity(g, h0):
    """Ritter's dry-bed dam-break front speed 2 sqrt(g H0) [length/s]."""
    return 2.0 * math.sqrt(g * h0)


def ritter_arrival(distance, depth, g, h0):
    """Time [s] at which Ritter's dry-bed solution h = (2 c0 - x/t)^2 / (9 g), c0 = sqrt(g H0),
    first reaches ``depth`` at ``distance`` downstream of the gate: distance / (2 c0 - 3 sqrt(g depth));
    depth -> 0 gives the tip, distance / (2 c0). Valid for 0 <= depth < 4 H0 / 9 (the gate depth)."""
    if not 0.0 <= depth < 4.0 * h0 / 9.0:
        raise ValueError(f"depth must be in [0, 4 H0 / 9) = [0, {4 * h0 / 9:g}), got {depth!r}")
    return distance / (2.0 * math.sqrt(g * h0) - 3.0 * math.sqrt(g * depth))


def ritter_depth(distance, t, g, h0):
    """Ritter's frictionless dry-bed dam-break depth [length] at ``distance`` downstream of an
    instantaneous gate (negative: upstream) and times ``t`` > 0 [s] (arrays broadcast):
    h0 for x/t <= -c0, (2 c0 - x/t)^2 / (9 g) up to the tip x/t = 2 c0, 0 beyond; c0 = sqrt(g h0)."""
    c0 = math.sqrt(g * h0)
    s = np.asarray(distance, float) / np.asarray(t, float)
    return np.where(s <= -c0, h0, np.clip(2.0 * c0 - s, 0.0, None) ** 2 / (9.0 * g))


def ritter_volume_arrival(distance, volume, g, h0):
    """Time [s] at which the first ``volume`` [length^2 per unit width] of Ritter's dry-bed
    solution has passed ``distance`` > 0 downstream of the gate: the solution's front resolved
    to a given volume (one particle's, d0^2, for a particle model; volume -> 0 gives the tip,
    distance / (2 c0)). The water beyond x/t = s holds t (2 c0 - s)^3 / (27 g); solved for t."""
    c0 = math.sqrt(g * h0)
    if not (distance > 0 and volume >= 0):
        raise ValueError(f"need distance > 0 and volume >= 0, got {distance!r}, {volume!r}")
    lo, hi = distance / (2.0 * c0), distance / (2.0 * c0) + 1.0
    passed = lambda t: t * (2.0 * c0 - distance / t) ** 3 / (27.0 * g) - volume  # increasing in t > lo
    while passed(hi) < 0:
        hi *= 2.0
    for _ in range(100):  # bisection to round-off
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if passed(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def arrival_time(t, depth, threshold, base=None):
    """First time [s] the depth rises ``threshold`` above its initial value (``base``); NaN if never."""
    t, depth = np.asarray(t, float), np.asarray(depth, float)
    base = depth[0] if base is None else base
    hit = np.nonzero(depth > base + threshold)[0]
    return float(t[hit[0]]) if hit.size else math.nan


def compare_gauge(t_sim, depth_sim, t_data, depth_data, h0, threshold=None):
    """Simulated against measured depth at one gauge.

    Returns {"nrmse": RMSE / H0 over the measured times within the simulated span,
    "arrival_sim", "arrival_data" [s] (rise of ``threshold``, default 0.02 H0, above the
    simulated record's initial depth, the still water both start from: a digitized record may
    begin at the front, as CADAM's do at G4-G13 with 0.01-0.02 m), "arrival_error" (relative to
    the measured arrival), "t_covered" (last compared time)}.

    A lone particle over a gauge reads 2/3 d0 (``gauges.depth``'s kernel at its peak): where that is
    above ``threshold`` the simulated arrival is the first particle's, where it is below, a
    thicker film's (CADAM at 0.02 H0: d0 above or below 0.0225 m). Compare arrivals across
    spacings at a threshold above 2/3 d0 as well (benchmarks/README.md, "Finer again").
    """
    t_sim, depth_sim = np.asarray(t_sim, float), np.asarray(depth_sim, float)
    t_data, depth_data = np.asarray(t_data, float), np.asarray(depth_data, float)
    threshold = 0.02 * h0 if threshold is None else threshold
    inside = t_data <= t_sim[-1]
    err = np.interp(t_data[inside], t_sim, depth_sim) - depth_data[inside]
    a_sim = arrival_time(t_sim, depth_sim, threshold)
    a_data = arrival_time(t_data, depth_data, threshold, base=depth_sim[0])
    return {"nrmse": float(np.sqrt(np.mean(err**2)) / h0) if err.size else math.nan,
            "arrival_sim": a_sim, "arrival_data": a_data,
            "arrival_error": (a_sim - a_data) / a_data if np.isfinite(a_data) else math.nan,
            "t_covered": float(t_data[inside].max()) if inside.any() else 0.0}
