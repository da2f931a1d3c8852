"""The collapse of a water column on a flat dry bed (Martin & Moyce 1952; Koshizuka & Oka 1996).

A column a wide and n^2 a high stands against the upstream wall of a closed tank, released at
rest at t = 0 (no gate). Its surge front Z(t), the front's distance from the upstream wall, is
measured for n^2 = 2 (``surge_front_data``): in the scaled variables T = t sqrt(2 g / a), Z / a
the records of different widths collapse onto one curve. The bed is flat, so the coordinate
transformation is compiled out. SI units.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import bathymetry as bm
from ..config import SCHEMES, Params, check_params
from ..state import FLUID
from . import Scene
from .tank import check_multiple, check_positive, column_particles, initial_state, tank_config

LAYERS = 3
MM_WIDTH = 2.25 * 0.0254  # Martin & Moyce's wider column, 2.25 in [m]

PARAMETERS = (
    ("a", MM_WIDTH, "column width a [m] (default Martin & Moyce's 2.25 in)"),
    ("n2", 2.0, "column height / width (Martin & Moyce's n^2; the data are for 2)"),
    ("d0", None, "particle spacing [m]; default a / 20 (a must be a multiple of d0)"),
    ("length", None, "tank length [m]; default 16 a (the front meets the far wall near T = 10)"),
    ("scheme", "2nd-1st", f"operator set of Table 1, one of {SCHEMES}"),
    ("dt", None, "time step [s]; default 0.1 d0 / (2 sqrt(g n^2 a)) (Courant 0.1 at the front celerity)"),
    ("alpha", None, "PPE relaxation coefficient; default 50 dt (the Table 3 rule)"),
    ("nu", 1e-6, "kinematic viscosity [m^2/s]"),
    ("g", 9.81, "gravity [m/s^2]"),
    ("rho0", 1000.0, "density [kg/m^3]"),
    ("t_end", None, "default end time [s]; default T = t sqrt(2 g / a) = 9"),
    ("output_interval", None, "snapshot interval [s]; default T = 0.25"),
    ("dtype", "float64", "float64 or float32 (PPE in float64 either way)"),
    ("adaptive_dt", False, "adaptive time step (dt is then its upper bound)"),
    ("xsph", True, "XSPH on free-surface particles"),
    ("dynamic_stabilizer", True, "dynamic stabilizer"),
    ("shifting", True, "optimized particle shifting"),
)


def time_scale(a, g=9.81) -> float:
    """sqrt(a / (2 g)) [s]: the unit of the scaled time T = t sqrt(2 g / a) of the measured fronts."""
    return math.sqrt(a / (2.0 * g))


def column_collapse(a=MM_WIDTH, n2=2.0, d0=None, length=None, scheme="2nd-1st", dt=None, alpha=None, nu=1e-6,
                    g=9.81, rho0=1000.0, t_end=None, output_interval=None, dtype="float64", adaptive_dt=False,
                    xsph=True, dynamic_stabilizer=True, shifting=True, **config_overrides) -> Scene:
    """A column a x n2 a at x = 0 of a flat closed tank (see the module docstring)."""
    check_positive("a", a)
    check_positive("n2", n2)
    d0 = a / 20.0 if d0 is None else d0
    check_positive("d0", d0)
    check_multiple("a", a, d0)
    if a / d0 < 4 or n2 * a / d0 < 4:
        raise ValueError(f"d0 = {d0} is too coarse: the column needs at least 4 particles across and up")
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    length = 16.0 * a if length is None else length
    check_positive("length", length)
    if length < 2 * a:
        raise ValueError(f"length = {length} must be >= 2 a = {2 * a} (room for the surge)")
    unit = time_scale(a, g)  # t = T unit
    t_end = 9.0 * unit if t_end is None else t_end
    output_interval = 0.25 * unit if output_interval is None else output_interval
    check_positive("t_end", t_end)
    check_positive("output_interval", output_interval)
    height = n2 * a
    dt = 0.1 * d0 / (2.0 * math.sqrt(g * height)) if dt is None else dt
    alpha = 50.0 * dt if alpha is None else alpha
    flat = bm.Flat(0.0)
    params = Params(bathymetry=flat, nu=nu, alpha=alpha, gravity=g, rho0=rho0, dt=dt)
    check_params(params)
    width = math.floor(length / d0 + 1e-9) * d0
    wall_top = 1.25 * height + LAYERS * d0
    config, _ = tank_config(width, wall_top, d0, LAYERS, headroom=height, scheme=scheme, transform=False, dtype=dtype,
                         xsph=xsph, dynamic_stabilizer=dynamic_stabilizer, shifting=shifting,
                         adaptive_dt=adaptive_dt, **config_overrides)
    surface = lambda x: np.where(x < a, height, -np.inf)
    xi, zeta, kind = column_particles(width, wall_top, d0, LAYERS, surface, flat, stretch=False)
    args = dict(a=a, n2=n2, d0=d0, length=width, scheme=scheme, dt=dt, alpha=alpha, nu=nu, g=g, rho0=rho0,
                t_end=t_end, output_interval=output_interval, dtype=dtype, adaptive_dt=adaptive_dt, xsph=xsph,
                dynamic_stabilizer=dynamic_stabilizer, shifting=shifting, **config_overrides)
    return Scene("column_collapse", config, params, initial_state(xi, zeta, kind, dtype), args,
                 "m, kg, s (pressure in Pa)", t_end, output_interval)


column_collapse.PARAMETERS = PARAMETERS


def surge_front(x, kind, d0) -> float:
    """The surge front Z [length]: the leading fluid particle's x plus d0 / 2 (its extent), so
    that Z = a at t = 0. x, kind: (N,) arrays of a snapshot."""
    x, kind = np.asarray(x), np.asarray(kind)
    return float(x[kind == FLUID].max()) + 0.5 * d0


def surge_front_data() -> dict[str, dict]:
    """The measured surge fronts for n^2 = 2: {series: {"T": (n,), "Z": (n,)}} in T = t sqrt(2 g / a)
    and Z / a (a the column width; Koshizuka & Oka's L), sorted in T. jaxsph/data/surge_front/README.md
    gives the provenance."""
    root = Path(__file__).resolve().parent.parent / "data" / "surge_front"
    out = {}
    for name, file in (("Martin & Moyce 1952, a = 2.25 in", "pysph_martin_moyce_n2_2_a2.25in.dat"),
                       ("Martin & Moyce 1952, a = 1.125 in", "pysph_martin_moyce_n2_2_a1.125in.dat"),
                       ("Koshizuka & Oka 1996", "pysph_koshizuka_oka1996.dat")):
        T, Z = np.loadtxt(root / file, comments="#", unpack=True)
        out[name] = {"T": T, "Z": Z}
    t, z = np.loadtxt(root / "trixiparticles_exp_surge_front.csv", delimiter=",", skiprows=1, unpack=True)
    out["Martin & Moyce 1952 (TrixiParticles' extraction)"] = {"T": t * math.sqrt(2.0), "Z": z}
    for v in out.values():
        order = np.argsort(v["T"], kind="stable")
        v["T"], v["Z"] = v["T"][order], v["Z"][order]
    return out


def front_history(path, d0, a, g=9.81) -> tuple[np.ndarray, np.ndarray]:
    """(T, Z / a) of every snapshot of a run's HDF5 file, T = t sqrt(2 g / a)."""
    from .. import io

    rows = []
    for name in io.snapshot_names(path):
        s = io.read_snapshot(path, name)
        rows.append((float(s["t"]) / time_scale(a, g), surge_front(s["x"], s["kind"], d0) / a))
    T, Z = np.array(rows).T
    return T, Z


def compare_front(T, Z, data_T, data_Z, span=(2.0, 6.3)) -> dict:
    """A simulated front (T, Z / a) against a measured one.

    Returns {"speed": dZ/dT between the measured points nearest to span's ends (both series
    interpolated there; NaN unless the run covers them), "speed_data", "speed_error" (relative), "z_error": mean |Z - Z_data| /
    Z_data over the measured points within the simulated T range, "z_error_max"}. The mean speed
    is insensitive to a release delay of the experiment (its column starts to fall late)."""
    T, Z, data_T, data_Z = (np.asarray(v, float) for v in (T, Z, data_T, data_Z))
    inside = (data_T >= T[0]) & (data_T <= T[-1])
    rel = np.abs(np.interp(data_T[inside], T, Z) / data_Z[inside] - 1.0)
    lo, hi = (float(data_T[np.argmin(np.abs(data_T - s))]) for s in span)
    covered = T[0] <= lo and hi <= T[-1]
    speed = (np.interp(hi, T, Z) - np.interp(lo, T, Z)) / (hi - lo) if covered else math.nan
    speed_data = (np.interp(hi, data_T, data_Z) - np.interp(lo, data_T, data_Z)) / (hi - lo)
    return {"span": [lo, hi], "speed": float(speed), "speed_data": float(speed_data),
            "speed_error": float(speed / speed_data - 1.0), "z_error": float(rel.mean()) if rel.size else math.nan,
            "z_error_max": float(rel.max()) if rel.size else math.nan}
