"""Matrix-free Krylov solves for the pressure Poisson equation (METHOD.md §8).

``solve(matvec, b, x0, method=...)`` returns the solution with the achieved true residual
||b - A x|| / ||b|| and the iteration count, which jax.scipy.sparse.linalg does not report.

* "bicgstab" (default) and "cg": the preconditioned algorithms of jax.scipy.sparse.linalg,
  re-stated here so that they also return their iteration count, wrapped in
  ``lax.custom_linear_solve``: their derivative is the implicit one (a solve with the transposed
  operator), never an unrolled loop. bicgstab's transpose solve uses the true transpose, so its
  gradient is right for the non-symmetric SPH(2) and transformed operators; "cg" declares the
  operator symmetric, so on a non-symmetric system its gradient is wrong even when its forward
  solve converges: use it only with symmetric operators (Morris eq. 6 without transformation).
* "scipy_bicgstab", "scipy_gmres", "scipy_cg": jax.scipy.sparse.linalg itself (iterations
  reported as -1).

With ``low`` (a float32 copy of the operator and of its preconditioner), "bicgstab" and "cg" run
as mixed-precision iterative refinement (``refine``): float32 Krylov solves for the correction,
the residual and the solution in float64, so the answer reaches the float64 tolerance while most
of the work is done in float32 (a float32 solve alone stalls at a true residual of 1e-3 to 1e-2).

Every result carries the true residual, recomputed from the returned x, so a solve that has not
converged is detected, never silently accepted.
"""
from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import lax
from jax.scipy.sparse import linalg as jsl

METHODS = ("bicgstab", "cg", "scipy_bicgstab", "scipy_gmres", "scipy_cg")


class SolveResult(NamedTuple):
    x: jax.Array
    iterations: jax.Array  # int32; -1 where the backend does not report it
    residual: jax.Array  # true relative residual ||b - A x|| / ||b|| (absolute if b = 0)
    initial_residual: jax.Array  # the same for the initial guess x0 (how good the warm start was)


def _bicgstab(a, b, x0, m, tol, maxiter):
    atol2 = tol**2 * jnp.vdot(b, b)

    def cond(val):
        x, r, *_, k = val
        return (jnp.vdot(r, r) > atol2) & (k < maxiter) & (k >= 0)

    def body(val):
        x, r, rhat, alpha, omega, rho, p, q, k = val
        rho_ = jnp.vdot(rhat, r)
        beta = rho_ / rho * alpha / omega
        p_ = r + beta * (p - omega * q)
        phat = m(p_)
        q_ = a(phat)
        alpha_ = rho_ / jnp.vdot(rhat, q_)
        s = r - alpha_ * q_
        early = jnp.vdot(s, s) < atol2
        shat = m(s)
        t = a(shat)
        omega_ = jnp.vdot(t, s) / jnp.vdot(t, t)
        x_ = jnp.where(early, x + alpha_ * phat, x + alpha_ * phat + omega_ * shat)
        r_ = jnp.where(early, s, s - omega_ * t)
        broke = (omega_ == 0) | (alpha_ == 0) | (rho_ == 0) | ~jnp.isfinite(omega_) | ~jnp.isfinite(alpha_)
        x_ = jnp.where(broke, x, x_)  # keep the last finite iterate on a breakdown
        r_ = jnp.where(broke, r, r_)
        k_ = jnp.where(broke, -k - 1, k + 1)
        return x_, r_, rhat, alpha_, omega_, rho_, p_, q_, k_

    r0 = b - a(x0)
    one = jnp.ones((), b.dtype)
    x, *_, k = lax.while_loop(cond, body, (x0, r0, r0, one, one, one, r0, r0, jnp.int32(0)))
    return x, jnp.abs(k)  # a breakdown (negative k) still reports how far it got


def _cg(a, b, x0, m, tol, maxiter):
    atol2 = tol**2 * jnp.vdot(b, b)

    def cond(val):
        x, r, gamma, p, k = val
        return (jnp.vdot(r, r) > atol2) & (k < maxiter)

    def body(val):
        x, r, gamma, p, k = val
        ap = a(p)
        alpha = gamma / jnp.vdot(p, ap)
        x_ = x + alpha * p
        r_ = r - alpha * ap
        z_ = m(r_)
        gamma_ = jnp.vdot(r_, z_)
        return x_, r_, gamma_, z_ + gamma_ / gamma * p, k + 1

    r0 = b - a(x0)
    z0 = m(r0)
    x, *_, k = lax.while_loop(cond, body, (x0, r0, jnp.vdot(r0, z0), z0, jnp.int32(0)))
    return x, k


class Low(NamedTuple):
    """The float32 side of a refined solve: ``matvec`` and ``precond`` (float32 (n,) -> (n,)),
    ``precond_t`` (M^T; None: M), and the relative tolerance of each inner solve."""

    matvec: object
    precond: object
    precond_t: object = None
    inner_tol: float = 1e-4


REFINEMENTS = 10  # float32 corrections at most per refined solve


def refine(kernel, a, b, x0, a_low, m_low, tol, inner_tol, maxiter):
    """Mixed-precision iterative refinement: x <- x + |r| K(r / |r|) with r = b - A x in float64
    and K a float32 ``kernel`` solve (matvec ``a_low``, preconditioner ``m_low``) to the relative
    tolerance max(inner_tol, tol |b| / (2 |r|)) (the last correction is not over-solved), until
    |r| <= tol |b|, ``maxiter`` inner iterations in all, REFINEMENTS corrections, or a correction
    that does not lower |r| (it is then not taken). Returns (x, inner iterations)."""
    low = jnp.float32
    bn = jnp.linalg.norm(b)
    goal = tol * bn

    def cond(c):
        x, r, rn, k, n, go = c
        return go & (rn > goal) & (k < maxiter) & (n < REFINEMENTS)

    def body(c):
        x, r, rn, k, n, _ = c
        inner = jnp.maximum(inner_tol, 0.5 * goal / rn).astype(low)
        d, kk = kernel(a_low, (r / rn).astype(low), jnp.zeros(r.shape, low), m_low, inner, maxiter - k)
        x_ = x + rn * jnp.where(jnp.isfinite(d), d, 0.0).astype(b.dtype)
        r_ = b - a(x_)
        rn_ = jnp.linalg.norm(r_)
        better = rn_ < rn  # NaN: False
        return (jnp.where(better, x_, x), jnp.where(better, r_, r), jnp.where(better, rn_, rn), k + kk, n + 1,
                better)

    r0 = b - a(x0)
    x, *_, k, _, _ = lax.while_loop(cond, body, (x0, r0, jnp.linalg.norm(r0), jnp.int32(0), jnp.int32(0),
                                                 jnp.ones((), bool)))
    return x, k


def _implicit(kernel, matvec, b, x0, precond, precond_t, tol, maxiter, symmetric, low=None):
    """Wraps a Krylov kernel in custom_linear_solve (implicit differentiation); with ``low`` (a
    Low), each solve is a mixed-precision ``refine``."""

    def run(a, rhs, start, m, transposed):
        if low is None:
            return kernel(a, rhs, start, m, tol, maxiter)
        a_low, m = low.matvec, low.precond
        if transposed:
            if not symmetric:
                a_low = lambda v, f=low.matvec: jax.linear_transpose(f, v)(v)[0]
            m = low.precond_t if low.precond_t is not None else low.precond
        return refine(kernel, a, rhs, start, a_low, m, tol, low.inner_tol, maxiter)

    def solve(a, rhs):
        return run(a, rhs, lax.stop_gradient(x0), precond, False)

    def transpose_solve(at, rhs):
        return run(at, rhs, jnp.zeros_like(rhs), precond_t, True)

    return lax.custom_linear_solve(matvec, b, solve, transpose_solve=transpose_solve,
                                   symmetric=symmetric, has_aux=True)


def solve(matvec, b, x0, *, method="bicgstab", precond=None, precond_t=None, tol=1e-8, maxiter=1000,
          restart=50, low: Low | None = None) -> SolveResult:
    """Solves A x = b for a linear ``matvec``; b, x0 (n,). precond: x -> M x (e.g. Jacobi);
    precond_t: x -> M^T x for the transposed solves of reverse mode (None: M, right for a
    diagonal M; any preconditioner gives the same gradient, M^T only converges fastest).
    low: a ``Low`` for mixed-precision refinement ("bicgstab" and "cg"; precond is then unused);
    iterations then counts the float32 ones."""
    if method not in METHODS:
        raise ValueError(f"PPE solver must be one of {METHODS}, got {method!r}")
    if low is not None and method not in ("bicgstab", "cg"):
        raise ValueError(f"mixed-precision refinement needs the PPE solver 'bicgstab' or 'cg', got {method!r}")
    m = precond if precond is not None else (lambda v: v)
    mt = precond_t if precond_t is not None else m
    if method == "bicgstab":
        x, k = _implicit(_bicgstab, matvec, b, x0, m, mt, tol, maxiter, False, low)
    elif method == "cg":
        x, k = _implicit(_cg, matvec, b, x0, m, mt, tol, maxiter, True, low)
    else:
        kw = dict(x0=x0, tol=tol, atol=0.0, maxiter=maxiter, M=m)
        if method == "scipy_gmres":
            kw.update(restart=restart, solve_method="batched")
        fn = {"scipy_bicgstab": jsl.bicgstab, "scipy_gmres": jsl.gmres, "scipy_cg": jsl.cg}[method]
        x, _ = fn(matvec, b, **kw)
        k = jnp.int32(-1)
    bn = jnp.linalg.norm(b)
    rel = lambda v: lax.stop_gradient(jnp.linalg.norm(b - matvec(v)) / jnp.where(bn > 0, bn, 1.0))
    return SolveResult(x, k, rel(x), rel(x0))
