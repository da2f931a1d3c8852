"""The paper's §5.1 hydrostatic tank over a wavy bottom (METHOD.md §10.1), cm-g-s units."""
from __future__ import annotations

import math

import numpy as np

from .. import bathymetry as bm
from ..config import SCHEMES, Params, check_params
from . import Scene
from .tank import check_multiple, check_positive, column_particles, state_over, tank_config

PARAMETERS = (
    ("rsin", 6.0, "bottom amplitude R [cm]: bed y = -R sin(2 pi x / 50 cm) (eq. 29)"),
    ("d0", 0.5, "particle spacing [cm]"),
    ("scheme", "2nd-1st", f"operator set of Table 1, one of {SCHEMES}"),
    ("dt", None, "time step [s]; default 1e-4 s * d0 / 0.5 cm (Table 2)"),
    ("alpha", 1e-2, "PPE relaxation coefficient (eq. 11)"),
    ("nu", 9.8e-3, "kinematic viscosity [cm^2/s]"),
    ("g", 980.0, "gravity [cm/s^2]"),
    ("rho0", 1.0, "density [g/cm^3]"),
    ("width", 50.0, "tank width [cm]"),
    ("depth", 50.0, "still-water level H above y = 0 [cm]"),
    ("t_end", 10.0, "default end time [s]"),
    ("output_interval", 0.1, "snapshot interval [s]"),
    ("dtype", "float64", "float64 or float32 (PPE in float64 either way)"),
    ("ppe_solver", "bicgstab", "PPE Krylov method (jaxsph.krylov.METHODS)"),
    ("xsph", True, "XSPH on free-surface particles"),
    ("dynamic_stabilizer", True, "dynamic stabilizer"),
    ("shifting", True, "optimized particle shifting"),
    ("adaptive_dt", False, "adaptive time step (dt is then its upper bound)"),
    ("transform", None, "apply the coordinate transformation (default: only if rsin != 0)"),
)
LAYERS = 3


def hydrostatic(rsin=6.0, d0=0.5, scheme="2nd-1st", dt=None, alpha=1e-2, nu=9.8e-3, g=980.0, rho0=1.0,
                width=50.0, depth=50.0, t_end=10.0, output_interval=0.1, dtype="float64",
                ppe_solver="bicgstab", xsph=True, dynamic_stabilizer=True, shifting=True,
                adaptive_dt=False, transform=None, **config_overrides) -> Scene:
    """Still water of depth H over y = -R sin(2 pi x / 50) in a closed tank (paper Table 2).

    The fluid fills each lattice column with round((H - h) / d0) particles, stretched uniformly to
    0 < zeta < H - h(xi): a flat physical surface at y = H (METHOD.md §10.1). Exact solution
    p = rho0 g (H - y). Side walls reach zeta = H + R + 3 d0.
    """
    check_positive("d0", d0)
    check_positive("width", width)
    check_positive("depth", depth)
    check_multiple("width", width, d0)
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    if not np.isfinite(rsin):
        raise ValueError(f"rsin must be finite, got {rsin!r}")
    if abs(rsin) > depth - 2 * d0:
        raise ValueError(f"rsin = {rsin} cm: the bottom would reach the free surface (depth {depth} cm "
                         f"leaves at most |rsin| <= {depth - 2 * d0} cm with two particle layers)")
    if transform is not None and not isinstance(transform, (bool, np.bool_)):
        raise ValueError(f"transform must be true, false or None (None: only where rsin != 0), got {transform!r}")
    if transform is False and rsin != 0:
        raise ValueError(f"transform=False with rsin = {rsin}: a curved bed needs the transformation")
    dt = 1e-4 * d0 / 0.5 if dt is None else dt
    bed = bm.Sinusoidal(float(rsin)) if rsin != 0 else bm.Flat(0.0)
    params = Params(bathymetry=bed, nu=nu, alpha=alpha, gravity=g, rho0=rho0, dt=dt)
    check_params(params)
    check_positive("t_end", t_end)
    check_positive("output_interval", output_interval)
    wall_top = depth + abs(rsin) + LAYERS * d0
    config, below = tank_config(width, wall_top, d0, LAYERS, bed, scheme=scheme, transform=(rsin != 0) if transform is None else bool(transform), dtype=dtype,
                         ppe_solver=ppe_solver, xsph=xsph, dynamic_stabilizer=dynamic_stabilizer,
                         shifting=shifting, adaptive_dt=adaptive_dt, **config_overrides)
    surface = lambda x: depth + 0.0 * x
    xi, zeta, kind = column_particles(width, wall_top, d0, LAYERS, surface, bed, bed_layers=below)
    state, state_for = state_over(xi, zeta, kind, surface, bed, dtype)
    args = dict(rsin=rsin, d0=d0, scheme=scheme, dt=dt, alpha=alpha, nu=nu, g=g, rho0=rho0, width=width,
                depth=depth, t_end=t_end, output_interval=output_interval, dtype=dtype, ppe_solver=ppe_solver,
                xsph=xsph, dynamic_stabilizer=dynamic_stabilizer, shifting=shifting, adaptive_dt=adaptive_dt,
                transform=transform, **config_overrides)
    return Scene("hydrostatic", config, params, state, args, "cm, g, s (pressure in g/(cm s^2) = 0.1 Pa)",
                 t_end, output_interval, state_for)


hydrostatic.PARAMETERS = PARAMETERS


def exact_pressure(y, depth=50.0, rho0=1.0, g=980.0):
    """p = rho0 g (H - y) [g/(cm s^2)]."""
    return rho0 * g * (depth - y)


def pressure_errors(x, y, p, depth=50.0, rho0=1.0, g=980.0, bed=None):
    """Relative L2 and max errors of fluid pressure against rho0 g (H - y), overall and in the
    bottom third of the depth (y below the bed + (H - bed)/3 at that x)."""
    ex = exact_pressure(y, depth, rho0, g)
    scale = rho0 * g * depth
    err = p - ex
    l2 = math.sqrt(np.sum(err**2) / np.sum(ex**2))
    bed_y = np.zeros_like(x) if bed is None else np.asarray(bed.h(x))
    low = y < bed_y + (depth - bed_y) / 3
    l2_low = math.sqrt(np.sum(err[low] ** 2) / np.sum(ex[low] ** 2))
    return {"l2": l2, "max": float(np.max(np.abs(err)) / scale), "l2_bottom_third": l2_low}
