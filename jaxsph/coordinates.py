"""The bottom-boundary-fitted coordinate transformation (paper eqs. 12-20, METHOD.md §3).

    xi = x,  zeta = y - h(x)                                   (eqs. 12-13)
    J = [[d xi/dx, d zeta/dx], [d xi/dy, d zeta/dy]] = [[1, -h'], [0, 1]]   (eq. 14, sign corrected)
    grad phi = J grad^ phi:     phi_x = phi_xi - h' phi_zeta,  phi_y = phi_zeta       (eq. 15)
    lap phi = c_trans . D^ phi, c_trans = [0, -h'', 1, -2h', 1 + h'^2],
                                D^ = [d_xi, d_zeta, d_xixi, d_xizeta, d_zetazeta]   (eqs. 16-18)
    d xi/dt = u,  d zeta/dt = v - h' u  (= J^T v: particles are advected in (xi, zeta))

det J = 1, so volumes are the same in both frames. SPH sums are evaluated in (xi, zeta);
velocities stay physical (u, v). h' and h'' are taken at each particle's xi.
"""
from __future__ import annotations

import jax.numpy as jnp

from .bathymetry import Bathymetry
from .operators import Stencil


def to_computational(x, y, bathymetry: Bathymetry):
    """(x, y) physical -> (xi, zeta) computational [length]."""
    return x, y - bathymetry.h(x)


def to_physical(xi, zeta, bathymetry: Bathymetry):
    """(xi, zeta) computational -> (x, y) physical [length]."""
    return xi, zeta + bathymetry.h(xi)


def jacobian(hp):
    """J (eq. 14, corrected) for h' of shape (N,): (N, 2, 2) = [[1, -h'], [0, 1]]."""
    one, zero = jnp.ones_like(hp), jnp.zeros_like(hp)
    return jnp.stack([jnp.stack([one, -hp], -1), jnp.stack([zero, one], -1)], -2)


def c_trans(hp, hpp):
    """c_trans (eq. 17) for h', h'' of shape (N,): (N, 5)."""
    return jnp.stack([jnp.zeros_like(hp), -hpp, jnp.ones_like(hp), -2 * hp, 1 + hp**2], -1)


def physical_gradient(grad_c, hp):
    """J grad^ phi: (N, 2) [phi_xi, phi_zeta] -> (N, 2) [phi_x, phi_y]."""
    return jnp.stack([grad_c[:, 0] - hp * grad_c[:, 1], grad_c[:, 1]], -1)


def physical_divergence(grad_u, grad_v, hp):
    """div v = u_xi - h' u_zeta + v_zeta = tr(J G), from the computational gradients (N, 2)."""
    return grad_u[:, 0] - hp * grad_u[:, 1] + grad_v[:, 1]


def physical_laplacian(second_c, grad_c, hp, hpp):
    """c_trans . D^ phi: second_c (N, 3) [phi_xixi, phi_zetazeta, phi_xizeta], grad_c (N, 2)."""
    return (-hpp * grad_c[:, 1] + second_c[:, 0] - 2 * hp * second_c[:, 2]
            + (1 + hp**2) * second_c[:, 1])


def laplacian_stencil(second: Stencil, gradient: Stencil, hp, hpp) -> Stencil:
    """The transformed Laplacian as one scalar stencil (N, K, 1): the PPE matrix rows.

    second: [xixi, zetazeta, xizeta] stencil; gradient: the stencil used for phi_zeta.
    """
    c2, cg = second.coef, gradient.coef
    coef = (-hpp[:, None] * cg[..., 1] + c2[..., 0] - 2 * hp[:, None] * c2[..., 2]
            + (1 + hp**2)[:, None] * c2[..., 1])
    return Stencil(second.idx, coef[..., None])


def computational_velocity(u, v, hp):
    """(d xi/dt, d zeta/dt) = J^T (u, v) = (u, v - h' u)."""
    return u, v - hp * u
