"""Closed tanks on the computational lattice with fixed wall ghost particles (METHOD.md §7).

Wall particles sit on the same (xi, zeta) lattice as the fluid (spacing d0) in ``layers`` rows
below zeta = 0 and beside xi = 0 and xi = width, corners filled, so that the bottom ghosts follow
the curved bed exactly in physical space.
"""
from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import numpy as np

from ..config import Config
from ..state import FLUID, WALL, State


def tank_particles(width, wall_top, d0, layers, fluid_mask_fn, bed_layers=None):
    """Lattice particles of a closed tank in (xi, zeta).

    Args:
      width: inner width [length] (a multiple of d0); wall_top: side-wall top in zeta [length];
      d0: spacing; layers: wall layers (>= ceil(2h/d0)); fluid_mask_fn(xi, zeta) -> bool (M,)
      choosing the fluid among inner lattice sites; bed_layers: rows below zeta = 0 (default
      ``layers``; ``bed_layers``).
    Returns (xi, zeta, kind) NumPy arrays.
    """
    nx = int(round(width / d0))
    nz = int(np.ceil(wall_top / d0))
    i = np.arange(-layers, nx + layers)
    j = np.arange(-(layers if bed_layers is None else bed_layers), nz)
    I, J = np.meshgrid(i, j, indexing="ij")
    xi, zeta = (I.ravel() + 0.5) * d0, (J.ravel() + 0.5) * d0
    inner = (I.ravel() >= 0) & (I.ravel() < nx) & (J.ravel() >= 0)
    fluid = inner & fluid_mask_fn(xi, zeta)
    wall = ~inner
    keep = fluid | wall
    kind = np.where(fluid, FLUID, WALL)[keep]
    return xi[keep], zeta[keep], kind.astype(np.int32)


def column_particles(width, wall_top, d0, layers, surface_fn, bathymetry, stretch=True, bed_layers=None):
    """A closed tank whose lattice columns are filled up to a physical surface.

    Column c (centre xi_c) holds n_c = round(depth_c / d0) fluid particles, depth_c =
    surface_fn(xi_c) - h(xi_c) (a column with depth below d0 / 2 stays dry; half-way depths round
    up in every column alike, so that a bed evaluating to +-1e-17 cannot give a level pool columns
    of n and n + 1 particles). With ``stretch``
    they are spaced uniformly to fill 0 < zeta < depth_c exactly: the initial physical surface is
    surface_fn, not a d0-jagged one (which would start grid-scale waves), spacing within
    d0 / (2 n_c) of d0. Without it they stay on the lattice: every particle holds exactly its
    volume d0^2 at rest density, and the column is n_c d0 deep.

    Args: surface_fn(x) -> surface elevation y [length] (NumPy, vectorized); bathymetry h(x).
    Returns (xi, zeta, kind) NumPy arrays.
    """
    xc = (np.arange(round(width / d0)) + 0.5) * d0
    depth = np.asarray(surface_fn(xc), float) - np.asarray(bathymetry.h(jnp.asarray(xc)))
    n_col = np.maximum(np.floor(depth / d0 + 0.5 + 1e-9), 0)
    column_of = lambda x: np.clip((x / d0).astype(int), 0, n_col.size - 1)
    xi, zeta, kind = tank_particles(width, wall_top, d0, layers, lambda x, z: z < d0 * n_col[column_of(x)],
                                    bed_layers)
    if not stretch:
        return xi, zeta, kind
    f = kind == FLUID
    scale = np.where(n_col > 0, depth / (d0 * np.maximum(n_col, 1)), 1.0)
    zeta = np.where(f, zeta * scale[column_of(xi)], zeta)
    return xi, zeta, kind


def state_over(xi, zeta, kind, surface_fn, bathymetry, dtype):
    """The initial state and ``state_for(bathymetry)`` for stretched columns under a surface.

    Each fluid particle keeps its fraction zeta / depth of its column, depth = surface(xi) - h(xi),
    so ``state_for(b)`` rebuilds the same particles over another bed b with the physical surface
    unchanged: a differentiable function of b (surface_fn must be jnp-traceable).
    ``state_for(b, surface)`` puts them under another initial surface y(x) (jnp-traceable), to
    differentiate with respect to the initial free surface; the columns keep their particle
    counts, so it should stay within about d0 / 2 of the scene's.
    """
    fluid = kind == FLUID
    depth0 = np.asarray(surface_fn(jnp.asarray(xi))) - np.asarray(bathymetry.h(jnp.asarray(xi)))
    frac = jnp.asarray(np.where(fluid, zeta / np.where(fluid, depth0, 1.0), 0.0), dtype)
    base = initial_state(xi, zeta, kind, dtype)
    xi_j, fluid_j = base.xi, jnp.asarray(fluid)

    def state_for(b, surface=None):
        depth = (surface_fn if surface is None else surface)(xi_j) - b.h(xi_j)
        return base._replace(zeta=jnp.where(fluid_j, frac * depth, base.zeta).astype(dtype))

    return base, state_for


def tank_config(width, wall_top, d0, layers, bathymetry=None, headroom=None, **kw) -> tuple[Config, int]:
    """(Config, bed_rows) of a closed tank over ``bathymetry`` (None: a flat bed): the search box
    reaches ``headroom`` above the wall tops (default 4 (layers + 2) d0: a particle thrown higher
    stops the run) and (bed_rows + 2) d0 below zeta = 0; bed_rows, the wall rows below the bed
    (``column_particles(bed_layers=)``), are ``layers``, or with ``kernel_frame`` "physical" in
    ``kw`` enough for the physical support (``bed_layers``), whose ``kernel_slope`` and
    ``kernel_relief`` are then set from the bed (``with_physical_search``): one sampling of the bed
    (``bed_range``) serves all three."""
    h_over_d0 = kw.get("h_over_d0", Config.__dataclass_fields__["h_over_d0"].default)
    if np.isfinite(h_over_d0) and np.ceil(2 * h_over_d0 - 1e-9) > layers:
        raise ValueError(f"h_over_d0 = {h_over_d0}: the kernel support 2h reaches past the {layers} wall layers "
                         f"(allowed: h_over_d0 <= {layers / 2})")
    margin = (layers + 2) * d0
    headroom = 4 * margin if headroom is None else headroom
    physical = bathymetry is not None and kw.get("kernel_frame", "computational") == "physical"
    slope, relief = bed_range(bathymetry, -margin, width + margin, d0) if physical else (0.0, (0.0, 0.0))
    rows = bed_layers(layers, h_over_d0, slope) if physical else layers
    config = Config(d0=d0, box_lower=(-margin, -(rows + 2) * d0), box_upper=(width + margin, wall_top + headroom),
                    walls=(0.0, width, 0.0), **kw)
    return (with_physical_search(config, slope, relief) if physical else config), rows


def bed_layers(layers, h_over_d0, slope) -> int:
    """Wall rows below a bed of largest |h'| ``slope`` for a kernel round in the physical frame:
    ceil(2h sqrt(1 + s^2) / d0), at least ``layers``; the depth below a sloping bed, measured
    vertically (along zeta), that a physical kernel circle of radius 2h around a particle on the
    bed reaches (at R = 20 cm in the paper's tank, 7 rows at h = 1.2 d0)."""
    return max(layers, int(np.ceil(2 * h_over_d0 * np.sqrt(1 + slope * slope) - 1e-9)))


def bed_range(bathymetry, lo, hi, d0) -> tuple[float, tuple[float, float]]:
    """(max |h'|, (min h, max h)) of the bed over lo <= x <= hi, sampled at d0 / 8."""
    x = jnp.asarray(np.arange(lo, hi + d0 / 8, d0 / 8))
    h = np.asarray(bathymetry.h(x))
    return float(np.max(np.abs(np.asarray(bathymetry.dh(x))))), (float(h.min()), float(h.max()))


def with_physical_search(config: Config, slope, relief) -> Config:
    """``config`` with the bed's extent for a physical kernel (``kernel_frame`` "physical"):
    ``kernel_slope`` 1.01 x its largest |h'| over the search box, ``slope`` (where it is 0;
    ValueError where it was given below that: the multigrid's stencils would miss pairs, since by
    the mean value theorem a pair 2h apart is at most (s + sqrt(s^2 + 4)) h apart in the frame, s
    the largest |h'| between them), and ``kernel_relief`` (h_min, h_max) ``relief`` widened by 2 d0
    each way (where it is (0, 0)), the zeta range the physical search box adds."""
    if not config.physical_kernel:
        return config
    slope = 1.01 * slope
    if config.kernel_slope == 0.0:
        config = dataclasses.replace(config, kernel_slope=slope)
    elif config.kernel_slope < slope * (1 - 1e-9):
        raise ValueError(f"kernel_slope = {config.kernel_slope} is below the bed's largest |h'| x 1.01 = {slope:.4g}: "
                         "the multigrid's stencils would miss pairs of the physical kernel (0 sets it from the bed)")
    if tuple(config.kernel_relief) == (0.0, 0.0):
        config = dataclasses.replace(config, kernel_relief=(relief[0] - 2 * config.d0, relief[1] + 2 * config.d0))
    return config


def initial_state(xi, zeta, kind, dtype) -> State:
    n = xi.size
    f = lambda a: jnp.asarray(a, dtype)
    z = jnp.zeros(n, dtype)
    # time is kept in float64 whatever the run's dtype: float32 time would drift past t_end
    return State(f(xi), f(zeta), z, z, z, z, z, z, jnp.zeros(n, bool), jnp.asarray(kind),
                 jnp.zeros((), jnp.float64), jnp.zeros((), jnp.int32), jnp.zeros((), jnp.int32))


def check_positive(name, v):
    """ValueError naming ``name`` unless v is a finite number > 0."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.number)):
        raise ValueError(f"{name} must be a number > 0, got {v!r}")
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be > 0, got {v!r}")


def check_multiple(name, v, d0):
    k = v / d0
    if abs(k - round(k)) > 1e-9 * max(1.0, k):
        raise ValueError(f"{name} = {v} must be a multiple of d0 = {d0}")
