"""Bathymetry h(x): the bottom elevation, as differentiable pytrees of parameters.

Every bathymetry gives h, h' = dh/dx and h'' = d^2h/dx^2 in closed form (the coordinate
transformation needs all three, METHOD.md §3). Parameters are pytree leaves, so jax.grad of a
whole simulation with respect to them works. Construction with concrete values validates them
and raises ValueError naming the field; reconstruction under a JAX transformation (tracers)
skips validation.

Units: whatever length unit the scene uses (cm for the paper's cases, m for CADAM).
"""
from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np


def _concrete(v):
    """v as a NumPy float array, or None when v is a tracer (a user building a bathymetry
    inside a jitted function: then only the values' shapes are known)."""
    if isinstance(v, jax.core.Tracer):
        return None
    return np.asarray(v, dtype=float)


def _require(ok, msg):
    if not ok:
        raise ValueError(msg)


class Bathymetry:
    """Base class: subclasses define h, dh, d2h for x of any shape."""

    def h(self, x):
        raise NotImplementedError

    def dh(self, x):
        raise NotImplementedError

    def d2h(self, x):
        raise NotImplementedError

    def __call__(self, x):
        return self.h(x)

    def check_covers(self, x_min, x_max):
        """Raises ValueError if h is not defined on [x_min, x_max] (default: defined everywhere)."""


def _pytree(cls):
    """Frozen dataclass whose fields are all pytree leaves.

    Unflattening bypasses __init__, so validation runs only when a user builds the object, not
    when JAX rebuilds it from tracers, cotangents or placeholders.
    """
    cls = dataclasses.dataclass(frozen=True)(cls)
    fields = tuple(f.name for f in dataclasses.fields(cls))

    def flatten(obj):
        return tuple(getattr(obj, f) for f in fields), None

    def unflatten(_, leaves):
        obj = object.__new__(cls)
        for f, v in zip(fields, leaves):
            object.__setattr__(obj, f, v)
        return obj

    jax.tree_util.register_pytree_node(cls, flatten, unflatten)
    return cls


@_pytree
class Flat(Bathymetry):
    """h(x) = level (a flat bottom; level 0 makes the transformation the identity)."""

    level: float = 0.0

    def __post_init__(self):
        v = _concrete(self.level)
        if v is not None:
            _require(v.ndim == 0 and np.isfinite(v), f"Flat.level must be a finite scalar, got {self.level!r}")

    def h(self, x):
        return jnp.zeros_like(x) + self.level

    def dh(self, x):
        return jnp.zeros_like(x)

    def d2h(self, x):
        return jnp.zeros_like(x)


@_pytree
class Sinusoidal(Bathymetry):
    """The paper's wavy bottom (eq. 29): h(x) = -amplitude sin(2 pi x / wavelength).

    amplitude: R [length]; wavelength: [length], 50 cm in the paper.
    """

    amplitude: float
    wavelength: float = 50.0

    def __post_init__(self):
        a, lam = _concrete(self.amplitude), _concrete(self.wavelength)
        if a is not None:
            _require(a.ndim == 0 and np.isfinite(a), f"Sinusoidal.amplitude must be a finite scalar, got {self.amplitude!r}")
        if lam is not None:
            _require(lam.ndim == 0 and np.isfinite(lam) and lam > 0,
                     f"Sinusoidal.wavelength must be a positive length, got {self.wavelength!r}")

    def _k(self):
        return 2.0 * math.pi / self.wavelength

    def h(self, x):
        return -self.amplitude * jnp.sin(self._k() * x)

    def dh(self, x):
        return -self.amplitude * self._k() * jnp.cos(self._k() * x)

    def d2h(self, x):
        return self.amplitude * self._k() ** 2 * jnp.sin(self._k() * x)


@_pytree
class Polynomial(Bathymetry):
    """h(x) = sum_k coeffs[k] x^k (e.g. the parabola c x^2 of the exactness tests).

    coeffs: (n,) [length^(1-k)], lowest order first.
    """

    coeffs: jax.Array

    def __post_init__(self):
        c = _concrete(self.coeffs)
        if c is not None:
            _require(c.ndim == 1 and c.size >= 1 and np.all(np.isfinite(c)),
                     f"Polynomial.coeffs must be a finite 1-D array, got {self.coeffs!r}")

    def _c(self):
        return jnp.asarray(self.coeffs)

    def h(self, x):
        return jnp.polyval(self._c()[::-1], x)

    def dh(self, x):
        c = self._c()
        return jnp.polyval((c[1:] * jnp.arange(1, c.shape[0]))[::-1], x) if c.shape[0] > 1 else jnp.zeros_like(x)

    def d2h(self, x):
        c = self._c()
        k = jnp.arange(2, c.shape[0])
        return jnp.polyval((c[2:] * k * (k - 1))[::-1], x) if c.shape[0] > 2 else jnp.zeros_like(x)


# Smooth ramp: the ramp max(s, 0) convolved with the biweight kernel
# K(s) = 15/(16 w) (1 - (s/w)^2)^2 on [-w, w]. R'' = K is continuous, so the result is C^2
# (in fact C^3), equals max(s, 0) for |s| >= w and keeps the area under the profile.
def _ramp(s, w):
    t = jnp.clip(s / w, -1.0, 1.0)
    inner = w * (t / 2 + 5 / 32 + 15 / 32 * t**2 - 5 / 32 * t**4 + t**6 / 32)
    return jnp.where(s >= w, s, jnp.where(s <= -w, 0.0, inner))


def _ramp1(s, w):
    t = jnp.clip(s / w, -1.0, 1.0)
    return 0.5 + 15 / 16 * (t - 2 * t**3 / 3 + t**5 / 5)


def _ramp2(s, w):
    t = jnp.clip(s / w, -1.0, 1.0)
    return jnp.where(jnp.abs(s) < w, 15 / (16 * w) * (1 - t**2) ** 2, 0.0)


@_pytree
class TriangularSill(Bathymetry):
    """A triangular sill of given height between x_start and x_end, crest at x_crest.

    The three kinks are rounded to C^2 by convolving the piecewise-linear profile with a biweight
    kernel of half-width ``rounding`` [length] (METHOD.md §3: h'' would otherwise be Dirac deltas).
    h = 0 outside [x_start - rounding, x_end + rounding]; the sill's area is unchanged.
    """

    x_start: float
    x_crest: float
    x_end: float
    height: float
    rounding: float

    def __post_init__(self):
        vals = [_concrete(getattr(self, f)) for f in ("x_start", "x_crest", "x_end", "height", "rounding")]
        if any(v is None for v in vals):
            return
        x0, xc, x1, hh, w = (float(v) for v in vals)
        _require(all(np.isfinite([x0, xc, x1, hh, w])), f"TriangularSill fields must be finite, got {self!r}")
        _require(x0 < xc < x1, f"TriangularSill needs x_start < x_crest < x_end, got {x0}, {xc}, {x1}")
        _require(w > 0, f"TriangularSill.rounding must be > 0 (a sharp kink has no h''), got {w}")
        half = 0.5 * min(xc - x0, x1 - xc)
        _require(w <= half, f"TriangularSill.rounding = {w} must be <= {half} (half the shorter "
                            "flank), or the roundings of neighboring kinks overlap")

    def _slopes(self):
        s1 = self.height / (self.x_crest - self.x_start)
        s2 = -self.height / (self.x_end - self.x_crest)
        return s1, s2

    def _sum(self, f, x):
        s1, s2 = self._slopes()
        w = self.rounding
        return (s1 * f(x - self.x_start, w) + (s2 - s1) * f(x - self.x_crest, w)
                - s2 * f(x - self.x_end, w))

    def h(self, x):
        return self._sum(_ramp, x)

    def dh(self, x):
        return self._sum(_ramp1, x)

    def d2h(self, x):
        return self._sum(_ramp2, x)


@_pytree
class CubicSpline(Bathymetry):
    """A natural cubic spline through samples (x_knots, h_knots), for measured bathymetry.

    x_knots: (n,) strictly increasing [length], n >= 3; h_knots: (n,) [length] (differentiable).
    Beyond the end knots h continues linearly (h'' = 0 there, so h stays C^2). The spline is
    defined everywhere, but ``check_covers`` reports a domain that leaves the sampled range.
    """

    x_knots: jax.Array
    h_knots: jax.Array

    def __post_init__(self):
        xk, hk = _concrete(self.x_knots), _concrete(self.h_knots)
        if xk is not None:
            _require(xk.ndim == 1 and xk.size >= 3, f"CubicSpline.x_knots must be 1-D with >= 3 knots, got shape {xk.shape}")
            _require(np.all(np.isfinite(xk)) and np.all(np.diff(xk) > 0),
                     "CubicSpline.x_knots must be finite and strictly increasing")
        if hk is not None:
            _require(np.all(np.isfinite(hk)), "CubicSpline.h_knots must be finite")
            if xk is not None:
                _require(hk.shape == xk.shape, f"CubicSpline.h_knots shape {hk.shape} != x_knots shape {xk.shape}")

    def check_covers(self, x_min, x_max):
        xk = np.asarray(self.x_knots)
        _require(xk[0] <= x_min and x_max <= xk[-1],
                 f"CubicSpline knots span [{xk[0]}, {xk[-1]}] but the domain needs [{x_min}, {x_max}]")

    def _moments(self):
        """Second derivatives at the knots (natural end conditions), (n,)."""
        xk, yk = jnp.asarray(self.x_knots), jnp.asarray(self.h_knots)
        d = jnp.diff(xk)
        n = xk.shape[0]
        rhs = 6.0 * (jnp.diff(yk[1:]) / d[1:] - jnp.diff(yk[:-1]) / d[:-1])
        a = (jnp.diag(2.0 * (d[:-1] + d[1:])) + jnp.diag(d[1:-1], 1) + jnp.diag(d[1:-1], -1))
        inner = jnp.linalg.solve(a, rhs) if n > 3 else rhs / a[0, 0]
        return jnp.concatenate([jnp.zeros(1, inner.dtype), inner.reshape(-1), jnp.zeros(1, inner.dtype)])

    def _eval(self, x):
        xk, yk = jnp.asarray(self.x_knots), jnp.asarray(self.h_knots)
        m = self._moments()
        xc = jnp.clip(x, xk[0], xk[-1])
        i = jnp.clip(jnp.searchsorted(xk, xc) - 1, 0, xk.shape[0] - 2)
        dx = xk[i + 1] - xk[i]
        a = (xk[i + 1] - xc) / dx
        b = (xc - xk[i]) / dx
        h = a * yk[i] + b * yk[i + 1] + ((a**3 - a) * m[i] + (b**3 - b) * m[i + 1]) * dx**2 / 6
        dh = (yk[i + 1] - yk[i]) / dx + ((1 - 3 * a**2) * m[i] + (3 * b**2 - 1) * m[i + 1]) * dx / 6
        d2h = a * m[i] + b * m[i + 1]
        outside = x != xc
        return h + dh * (x - xc), dh, jnp.where(outside, 0.0, d2h)

    def h(self, x):
        return self._eval(x)[0]

    def dh(self, x):
        return self._eval(x)[1]

    def d2h(self, x):
        return self._eval(x)[2]
