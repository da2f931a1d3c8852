"""Accuracy checks of the operators on jittered lattices (used by ``jaxsph demo`` and tests).

The fields and figures here are the ones METHOD.md §2.3 reports (T1 exactness on quadratics,
T2 convergence under disorder); the test suite asserts them, the demo prints them.
"""
from __future__ import annotations


import jax
import jax.numpy as jnp
import numpy as np

from . import operators as op

H_OVER_D0 = 1.2  # METHOD.md §1 [REC]: h = 1.2 d0


def jittered_lattice(nx, ny, d0, jitter, seed=0, volume_spread=0.0, origin=(0.0, 0.0)):
    """A square lattice of nx * ny points, spacing d0, each moved by U(-jitter, jitter) d0.

    Returns x, y, volumes as float NumPy arrays (N,); volumes are d0^2 (1 + U(-s, s)).
    """
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    x = origin[0] + (i.ravel() + 0.5) * d0 + rng.uniform(-jitter, jitter, i.size) * d0
    y = origin[1] + (j.ravel() + 0.5) * d0 + rng.uniform(-jitter, jitter, i.size) * d0
    vol = d0**2 * (1.0 + rng.uniform(-volume_spread, volume_spread, i.size))
    return x, y, vol


def lattice_neighbors(x, y, h):
    """Allocates a Dense neighbor list (cutoff 2h) around the points x, y (N,)."""
    return op.cloud_neighbors(np.stack([np.asarray(x), np.asarray(y)], -1), h)[1]


@jax.jit
def all_operators(x, y, vol, idx, h, phi):
    """Every second-derivative and gradient model applied to phi.

    Returns a dict of (N, ...) arrays: sph2 / es (N, 3) [xx, yy, xy], lap6 (N,), grad1 / grad2
    (N, 2), and sph2_ok (N,) (the guard accepted M_i).
    """
    p = op.pairs(x, y, vol, idx, h)
    c = op.corrected_kernel_gradient(p)
    s = op.sph2(p, c)
    return dict(sph2=s.second(phi), es=op.espanol_revenga_stencil(p)(phi),
                lap6=op.laplacian_stencil(p)(phi)[:, 0], grad1=op.first_order_gradient_stencil(p, c)(phi),
                grad2=s.gradient(phi), sph2_ok=s.ok)


def quadratic(x, y):
    """phi = 1.3x^2 - 0.7xy + 2.1y^2 + 0.4x - 1.1y + 0.25 and its exact derivatives."""
    phi = 1.3 * x**2 - 0.7 * x * y + 2.1 * y**2 + 0.4 * x - 1.1 * y + 0.25
    grad = np.stack([2.6 * x - 0.7 * y + 0.4, -0.7 * x + 4.2 * y - 1.1], -1)
    second = np.broadcast_to(np.array([2.6, 4.2, -0.7]), (x.size, 3))
    return phi, grad, second


def smooth_field(x, y):
    """phi = sin(2x) cos(3y) + x^3 y (METHOD.md T2) and its exact derivatives."""
    phi = np.sin(2 * x) * np.cos(3 * y) + x**3 * y
    grad = np.stack([2 * np.cos(2 * x) * np.cos(3 * y) + 3 * x**2 * y,
                     -3 * np.sin(2 * x) * np.sin(3 * y) + x**3], -1)
    second = np.stack([-4 * np.sin(2 * x) * np.cos(3 * y) + 6 * x * y,
                       -9 * np.sin(2 * x) * np.cos(3 * y),
                       -6 * np.cos(2 * x) * np.sin(3 * y) + 3 * x**2], -1)
    return phi, grad, second


def interior(x, y, margin):
    """(N,) bool: points farther than ``margin`` from the bounding box of the cloud."""
    return ((x > x.min() + margin) & (x < x.max() - margin)
            & (y > y.min() + margin) & (y < y.max() - margin))


def _evaluate(x, y, vol, d0, field, h_over_d0):
    """all_operators on ``field`` sampled at the points: (outputs as NumPy, interior mask,
    (exact gradient, exact second derivatives))."""
    h = h_over_d0 * d0
    phi, grad, second = field(x, y)
    nbrs = lattice_neighbors(x, y, h)
    out = jax.tree.map(np.asarray, all_operators(jnp.asarray(x), jnp.asarray(y), jnp.asarray(vol),
                                                 nbrs.idx, jnp.asarray(h), jnp.asarray(phi)))
    return out, interior(x, y, 2 * h), (grad, second)


def model_errors(x, y, vol, d0, field, *, h_over_d0=H_OVER_D0):
    """Max abs errors of each model against ``field``'s exact derivatives.

    Returns {model: (interior error, truncated-support error)}; 'lap' compares Laplacians.
    Truncated-support particles are those within 2h of the cloud's edge; only particles whose
    SPH(2) guard accepted M_i are counted for sph2 and grad2 (the rest fall back, by design).
    """
    out, inner, (grad, second) = _evaluate(x, y, vol, d0, field, h_over_d0)
    ok = out["sph2_ok"]
    lap = second[:, 0] + second[:, 1]
    errs = {
        "sph2": np.abs(out["sph2"] - second).max(1),
        "espanol_revenga": np.abs(out["es"] - second).max(1),
        "sph2_laplacian": np.abs(out["sph2"][:, 0] + out["sph2"][:, 1] - lap),
        "laplacian_eq6": np.abs(out["lap6"] - lap),
        "gradient_1st": np.abs(out["grad1"] - grad).max(1),
        "gradient_2nd": np.abs(out["grad2"] - grad).max(1),
    }
    guarded = {"sph2", "sph2_laplacian", "gradient_2nd"}
    res = {}
    for k, e in errs.items():
        sel = ok if k in guarded else np.ones_like(ok)
        res[k] = (float(e[inner & sel].max()), float(e[~inner & sel].max()))
    return res


def rms_errors(x, y, vol, d0, field, *, h_over_d0=H_OVER_D0):
    """RMS errors (over particles at least 2h inside the cloud) of each Laplacian model."""
    out, inner, (grad, second) = _evaluate(x, y, vol, d0, field, h_over_d0)
    lap = second[:, 0] + second[:, 1]
    rms = lambda e: float(np.sqrt(np.mean(e[inner] ** 2)))
    return {"sph2_laplacian": rms(out["sph2"][:, 0] + out["sph2"][:, 1] - lap),
            "espanol_revenga_laplacian": rms(out["es"][:, 0] + out["es"][:, 1] - lap),
            "laplacian_eq6": rms(out["lap6"] - lap),
            "gradient_1st": rms(np.linalg.norm(out["grad1"] - grad, axis=1)),
            "gradient_2nd": rms(np.linalg.norm(out["grad2"] - grad, axis=1))}


def fitted_order(d0s, errors):
    """Least-squares slope of log(error) against log(d0)."""
    return float(np.polyfit(np.log(d0s), np.log(errors), 1)[0])


def convergence_table(resolutions=(10, 20, 40, 80), jitter=0.2, seed=1):
    """Laplacian / gradient RMS errors of sin(2x)cos(3y) + x^3 y on [0, 1]^2 under jitter.

    Returns (d0s, {model: [error per resolution]}, {model: fitted order}).
    """
    d0s, table = [], {}
    for n in resolutions:
        d0 = 1.0 / n
        x, y, vol = jittered_lattice(n, n, d0, jitter, seed=seed)
        for k, e in rms_errors(x, y, vol, d0, smooth_field).items():
            table.setdefault(k, []).append(e)
        d0s.append(d0)
    return d0s, table, {k: fitted_order(d0s, v) for k, v in table.items()}


@jax.jit
def transformed_operators(xi, zeta, vol, idx, h, bathymetry, phi):
    """Physical derivatives of phi sampled at computational positions (xi, zeta).

    Returns a dict: grad1 / grad2 (N, 2) physical gradients [phi_x, phi_y] from the 1st / 2nd
    order computational gradient; lap_sph2 (c_trans . D^ with SPH(2) and the 2nd-order phi_zeta),
    lap_sph2_g1 (with the 1st-order phi_zeta, the solver's default), lap_es (Espanol-Revenga with
    the 1st-order phi_zeta), lap_stencil (the single-stencil form of lap_sph2_g1), ok (N,).
    """
    from . import coordinates as co

    p = op.pairs(xi, zeta, vol, idx, h)
    c = op.corrected_kernel_gradient(p)
    s = op.sph2(p, c)
    hp, hpp = bathymetry.dh(xi), bathymetry.d2h(xi)
    grad1 = op.first_order_gradient_stencil(p, c)
    g1 = grad1(phi)
    g2 = s.gradient(phi)
    d2 = s.second(phi)
    es = op.espanol_revenga_stencil(p)(phi)
    lap = co.laplacian_stencil(s.second, grad1, hp, hpp)
    return dict(grad1=co.physical_gradient(g1, hp), grad2=co.physical_gradient(g2, hp),
                lap_sph2=co.physical_laplacian(d2, g2, hp, hpp),
                lap_sph2_g1=co.physical_laplacian(d2, g1, hp, hpp),
                lap_es=co.physical_laplacian(es, g1, hp, hpp), lap_stencil=lap(phi)[:, 0], ok=s.ok)


def computational_lattice(nx, nz, d0, jitter, seed=0, origin=(0.0, 0.0)):
    """A jittered (xi, zeta) lattice with volumes d0^2 (det J = 1) and its neighbor list."""
    xi, zeta, vol = jittered_lattice(nx, nz, d0, jitter, seed=seed, origin=origin)
    return xi, zeta, vol, lattice_neighbors(xi, zeta, H_OVER_D0 * d0)
