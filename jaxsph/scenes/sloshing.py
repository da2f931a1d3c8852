"""A sloshing tank over an arbitrary bed: the small scene of gradient checks and bathymetry fits.

Still water of depth H with its surface displaced in the first sloshing mode,
y = H + a cos(pi x / W), released at rest over any bathymetry (default flat), cm-g-s units.
Its columns are stretched to the curved surface, and ``Scene.state_for`` rebuilds the same
particles over another bed, the initial surface held: the free-surface record then depends on
the bed only through the flow.
"""
from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

from .. import bathymetry as bm
from ..config import SCHEMES, Params, check_params
from . import Scene
from .tank import check_multiple, check_positive, column_particles, state_over, tank_config

LAYERS = 3

PARAMETERS = (
    ("width", 20.0, "tank width W [cm]"),
    ("depth", 10.0, "mean water depth H above y = 0 [cm]"),
    ("amplitude", 1.0, "initial surface displacement a [cm] of y = H + a cos(pi x / W)"),
    ("d0", 1.0, "particle spacing [cm]"),
    ("bathymetry", None, "a jaxsph.bathymetry pytree (Python only); default flat"),
    ("scheme", "2nd-1st", f"operator set of Table 1, one of {SCHEMES}"),
    ("dt", None, "time step [s]; default 2e-3 s * d0 / 1 cm"),
    ("alpha", 1e-2, "PPE relaxation coefficient (eq. 11)"),
    ("nu", 9.8e-3, "kinematic viscosity [cm^2/s]"),
    ("g", 980.0, "gravity [cm/s^2]"),
    ("rho0", 1.0, "density [g/cm^3]"),
    ("gauges", (), "water-level gauges ((name, x [cm]), ...)"),
    ("t_end", 1.0, "default end time [s]"),
    ("output_interval", 0.05, "snapshot interval [s]"),
    ("dtype", "float64", "float64 or float32 (PPE in float64 either way)"),
)


def sloshing(width=20.0, depth=10.0, amplitude=1.0, d0=1.0, bathymetry=None, scheme="2nd-1st", dt=None,
             alpha=1e-2, nu=9.8e-3, g=980.0, rho0=1.0, gauges=(), t_end=1.0, output_interval=0.05,
             dtype="float64", **config_overrides) -> Scene:
    """First-mode sloshing in a closed tank over ``bathymetry`` (see the module docstring)."""
    for k, v in (("width", width), ("depth", depth), ("d0", d0), ("t_end", t_end),
                 ("output_interval", output_interval)):
        check_positive(k, v)
    check_multiple("width", width, d0)
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
    bed = bm.Flat(0.0) if bathymetry is None else bathymetry
    if not isinstance(bed, bm.Bathymetry):
        raise ValueError(f"bathymetry must be a jaxsph.bathymetry pytree, got {type(bed).__name__}")
    xs = np.linspace(0.0, width, 201)
    surface = lambda x: depth + amplitude * jnp.cos(math.pi * x / width)
    lowest = float(np.min(np.asarray(surface(jnp.asarray(xs))) - np.asarray(bed.h(jnp.asarray(xs)))))
    if lowest < 2 * d0:
        raise ValueError(f"the water column is {lowest:.3g} cm deep somewhere: the bed reaches within two "
                         f"particle spacings (2 d0 = {2 * d0} cm) of the surface")
    dt = 2e-3 * d0 if dt is None else dt
    params = Params(bathymetry=bed, nu=nu, alpha=alpha, gravity=g, rho0=rho0, dt=dt)
    check_params(params)
    top = float(np.max(np.asarray(bed.h(jnp.asarray(xs))))) if not isinstance(bed, bm.Flat) else 0.0
    wall_top = depth + abs(amplitude) + max(top, 0.0) + LAYERS * d0
    config, below = tank_config(width, wall_top, d0, LAYERS, bed, scheme=scheme, transform=not isinstance(bed, bm.Flat),
                         dtype=dtype, gauges=tuple((str(n), float(x)) for n, x in gauges), **config_overrides)
    xi, zeta, kind = column_particles(width, wall_top, d0, LAYERS, surface, bed, bed_layers=below)
    state, state_for = state_over(xi, zeta, kind, surface, bed, dtype)
    args = dict(width=width, depth=depth, amplitude=amplitude, d0=d0, bathymetry=repr(bed), scheme=scheme,
                dt=dt, alpha=alpha, nu=nu, g=g, rho0=rho0, gauges=[list(gg) for gg in gauges], t_end=t_end,
                output_interval=output_interval, dtype=dtype, **config_overrides)
    return Scene("sloshing", config, params, state, args, "cm, g, s (pressure in g/(cm s^2) = 0.1 Pa)",
                 t_end, output_interval, state_for)


sloshing.PARAMETERS = PARAMETERS
