"""Bed friction: a rough-wall log law on the fluid layer next to the bed (``Config.bed_roughness``).

The walls are no-slip with the laminar viscosity nu, which a particle spacing of centimetres
cannot resolve into a turbulent boundary layer: a dam-break bore over a real bed feels far more
shear than nu gives. The standard closure (a wall function) takes the velocity u_p of the first
fluid layer, at distance y from the bed, to lie on the rough-wall log law

    u_p / u_tau = ln(30 y / k_s) / kappa,   kappa = 0.41,

and applies the bed shear stress tau_b = rho u_tau^2 to that layer as a tangential deceleration
tau_b / (rho d0) (the layer of thickness d0 carries the stress of its column). k_s is the
equivalent sand roughness; from a Manning coefficient n (SI) ``manning_roughness`` gives
k_s = (8.1 sqrt(g) n)^6 (the Manning-Strickler form of the rough law; n = 0.0125: k_s = 1.0 mm).
"""
from __future__ import annotations

import math

import jax.numpy as jnp

KAPPA = 0.41


def manning_roughness(n, g=9.81) -> float:
    """Equivalent sand roughness k_s [m] of a Manning coefficient n [s/m^(1/3)]: (8.1 sqrt(g) n)^6."""
    return (8.1 * math.sqrt(g) * n) ** 6


def bed_friction(u, v, zeta, hp, fluid, dt, d0, ks):
    """The bed's log-law shear on the fluid layer next to it, implicit in the tangential velocity.

    Args:
      u, v: (N,) predicted physical velocity [length/s]; zeta: (N,) height above the bed
      [length] (the computational coordinate); hp: (N,) bed slope h'(xi); fluid: (N,) bool;
      dt [s], d0 [length], ks: equivalent sand roughness [length] (> 0).
    Returns (u, v) with the tangential component u_t along the bed reduced to
    u_t / (1 + dt w c_f |u_t| / d0), c_f = (kappa / ln(30 y / k_s))^2, y = zeta / sqrt(1 + h'^2)
    the normal distance (floored at k_s), w = clip(1.5 - y / d0, 0, 1): 1 on the first lattice
    row, 0 from the second (a ramp, so that the force varies continuously with y).
    """
    c = jnp.sqrt(1.0 + hp * hp)
    tx, tz = 1.0 / c, hp / c
    y = jnp.maximum(zeta / c, ks)
    cf = (KAPPA / jnp.log(30.0 * y / ks)) ** 2
    w = jnp.where(fluid, jnp.clip(1.5 - y / d0, 0.0, 1.0), 0.0)
    ut = u * tx + v * tz
    dut = ut / (1.0 + dt * w * cf * jnp.abs(ut) / d0) - ut
    return u + dut * tx, v + dut * tz
