"""SPH operators on 2D point clouds: all of the paper's Table 1 plus SPH(2).

Layout: every per-pair quantity lives on the padded neighbor axis of a Dense list, shape (N, K),
with x and y components held as separate arrays (a gather of (N,) arrays is several times faster
than of (N, 2)). Padding entries (index N) carry zero coefficients.

Operators that are linear in the field are returned as a ``Stencil``: per-pair coefficients c_ij
with  <D phi>_i = sum_j c_ij (phi_j - phi_i).  Building a stencil costs the kernel evaluations and
the small matrix inversions once; applying it to any number of fields (or inside a Krylov solve)
is a gather-multiply-add. Second-derivative stencils return [phi_xx, phi_yy, phi_xy] (note: the
paper's eq. 24 returns 2 phi_xy in the third slot; it is halved here, METHOD.md §0 item 11).

Conventions (METHOD.md §1): r_ij = r_j - r_i, phi_ij = phi_j - phi_i, V_j = m_j / rho_j,
grad_w_ij = -W'(r) r_ij / r points from i to j.

Equation numbers are the paper's (Fujioka, Tsuji, Mitsume, Asai), with METHOD.md's corrections.
"""
from __future__ import annotations

from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from . import kernels
from ._xla import materialize
from .neighbors import NeighborSearch, box_around, pack, pair_mask

# Guard defaults (METHOD.md §2.3 "Safeguards"): a correction matrix is used only where the
# particle has at least MIN_NEIGHBORS neighbors and the matrix is well conditioned.
MIN_NEIGHBORS = 6
MAX_COND = 1e6


class Pairs(NamedTuple):
    """Per-pair geometry, each (N, K) except ``count`` (N,).

    idx: neighbor indices (padding = N); mask: real pairs; dx, dy: r_ij [length];
    r: |r_ij| (1 on padding and coincident pairs, never 0, so that divisions stay finite);
    w: W_ij [1/length^2]; gx, gy: grad_w_ij [1/length^3]; vol: V_j (0 on padding) [length^2];
    count: neighbors per i inside the kernel support 2h.
    """

    idx: jax.Array
    mask: jax.Array
    dx: jax.Array
    dy: jax.Array
    r: jax.Array
    w: jax.Array
    gx: jax.Array
    gy: jax.Array
    vol: jax.Array
    count: jax.Array


class Stencil(NamedTuple):
    """A linear operator  out_i[m] = sum_k coef[i, k, m] (phi[idx[i, k]] - phi[i]).

    idx: (N, K) int; coef: (N, K, M) with zeros on padding entries.
    """

    idx: jax.Array
    coef: jax.Array

    def __call__(self, phi):
        """Applies the stencil to a field phi (N,) and returns (N, M)."""
        phi = materialize(phi)  # computed once, not once per pair by a fused producer (_xla.materialize)
        dphi = phi[self.idx] - phi[:, None]  # padding gathers phi[N-1]; its coef is 0
        # one row sum per component, as in _row_sums: 0.4-0.6x the einsum "nkm,nk->nm"
        return jnp.stack([jnp.sum(self.coef[..., m] * dphi, axis=1) for m in range(self.coef.shape[-1])], -1)

    def diagonal(self):
        """(N, M): the matrix diagonal -sum_k coef (the coefficient of phi_i)."""
        return -jnp.sum(self.coef, axis=1)


def lattice_support_slots(h_over_d0: float) -> int:
    """1.25 x the pairs inside 2h of a lattice particle (25 at h = 1.2 d0): the default kernel-support
    slots (``Config.support_slots`` = 0)."""
    r = kernels.lattice_distances(h_over_d0)
    return int(np.ceil(1.25 * np.sum((r > 0) & (r < kernels.SUPPORT * h_over_d0))))


def support_slots(k: int, slots: int, h_over_d0: float) -> int:
    """Slots per particle the pair geometry keeps of a K-slot list (``Config.support_slots``):
    ``slots``, or for 0 ``lattice_support_slots``, at most K (the whole list). They depend on the
    kernel support, not on K: a list holds its skin's pairs and padding (``Config.neighbor_room`` x
    the fullest row, and the driver grows a list 1.5x per overflow), and sizing the slots as 0.75 x K
    kept 31 of a 41-slot list on PySPH's dam break, whose rows hold at most 20 pairs inside 2h."""
    return min(k, slots if slots > 0 else lattice_support_slots(h_over_d0))


def compact(x, y, idx, h, slots: int, y_kernel=None):
    """(idx (N, slots), count (N,)): each row's pairs inside the kernel support 2h, moved to the
    front in list order (padding N after them), and how many there are before truncation.

    A Verlet list holds padding (``Config.neighbor_room`` x the fullest row, and the driver grows a
    list 1.5x per overflow) and the skin's pairs, out to 2h + skin, on which every kernel quantity
    vanishes: a lattice particle has 20 pairs inside 2h at h = 1.2 d0, a list grown once 38
    slots, and every slot costs in the set-up, every stencil and every PPE matvec.
    ``count > slots`` means pairs were dropped (the caller flags an overflow).
    """
    mask = pair_mask(idx)
    yk = y if y_kernel is None else y_kernel  # the kernel's distance: in the frame, or physical
    dx = jnp.where(mask, x[idx] - x[:, None], 0.0)
    dy = jnp.where(mask, yk[idx] - yk[:, None], 0.0)
    inside = mask & (dx * dx + dy * dy < (kernels.SUPPORT * h) ** 2)
    if slots >= idx.shape[1]:
        return jnp.where(inside, idx, idx.shape[0]), jnp.sum(inside, axis=1)
    # the row's pairs inside 2h in list order (neighbors.pack, by the row's bits: a loop of as many
    # trips as the fullest row has pairs inside 2h)
    return pack(idx, inside, slots)


def pairs(x, y, volume, idx, h, slots: int | None = None, y_kernel=None, hp=None) -> Pairs:
    """Per-pair geometry for positions x, y (N,) [length], volumes (N,), Dense idx (N, K).

    With ``slots`` (static), only the pairs inside the kernel support are kept, compacted into
    (N, slots) (``compact``); ``count`` is then taken before truncation, so ``count > slots``
    (``dropped``) tells that some were lost.

    With ``y_kernel`` (N,) and ``hp`` (N,) (``Config.kernel_frame`` "physical"): x, y are the
    frame's (xi, zeta), and the kernel is round in the physical frame, W(|r_ij|_phys) with r_ij
    physical = (dxi_ij, y_kernel_j - y_kernel_i); its gradient with respect to (xi_i, zeta_i) is
    the chain rule's A_i^T grad_x w_ij, A = d(x, y)/d(xi, zeta) = [[1, 0], [h'_i, 1]]. dx, dy and
    r stay the frame's offsets, which the corrected operators' moments use, so that they are
    exact in (xi, zeta) as before: only their weights change."""
    if slots is not None:
        idx, count = compact(x, y, idx, h, slots, y_kernel)
    mask = pair_mask(idx)
    dx = jnp.where(mask, x[idx] - x[:, None], 0.0)
    dy = jnp.where(mask, y[idx] - y[:, None], 0.0)
    r2 = dx * dx + dy * dy
    safe = mask & (r2 > 0)
    r = jnp.sqrt(jnp.where(safe, r2, 1.0))
    if y_kernel is None:
        rk, rk2, dyk, safe_k = r, r2, dy, safe
    else:
        dyk = jnp.where(mask, y_kernel[idx] - y_kernel[:, None], 0.0)
        rk2 = dx * dx + dyk * dyk
        safe_k = mask & (rk2 > 0)
        rk = jnp.sqrt(jnp.where(safe_k, rk2, 1.0))
    w = jnp.where(mask, kernels.w(jnp.where(safe_k, rk, 0.0), h), 0.0)  # coincident pairs: W(0)
    f = jnp.where(mask, -kernels.dw_over_r(rk, h), 0.0)
    gx, gy = f * dx, f * dyk
    if y_kernel is not None:
        gx = gx + hp[:, None] * gy  # A_i^T: d y_i / d xi_i = h'_i
    vol = jnp.where(mask, volume[idx], 0.0)
    if slots is None:  # neighbors inside the kernel support (the list also holds the skin's pairs)
        count = jnp.sum(mask & (rk2 < (kernels.SUPPORT * h) ** 2), axis=1)
    return Pairs(idx, mask, dx, dy, r, w, gx, gy, vol, count)


def dropped(p: Pairs):
    """True when some row has more pairs inside the support than its slots (``pairs(slots=)``)."""
    return jnp.any(p.count > p.idx.shape[1])


# ----------------------------------------------------------------------------- 0th order
def interpolate(p: Pairs, phi, volume, h):
    """Eq. (3): <phi>_i = sum_j V_j phi_j W_ij, self term included. phi (N,) -> (N,)."""
    return jnp.sum(p.vol * phi[p.idx] * p.w, axis=1) + volume * phi * kernels.w(0.0, h)


def density(p: Pairs, mass, h):
    """<rho>_i = sum_j m_j W_ij with the self term [mass/length^2]; mass (N,)."""
    m_j = jnp.where(p.mask, mass[p.idx], 0.0)
    return jnp.sum(m_j * p.w, axis=1) + mass * kernels.w(0.0, h)


def gradient_stencil(p: Pairs) -> Stencil:
    """Eq. (4): <grad phi>_i = sum_j V_j phi_ij grad_w_ij. Coefficients (N, K, 2)."""
    return Stencil(p.idx, jnp.stack([p.vol * p.gx, p.vol * p.gy], -1))


def _rdotgw_over_r2(p: Pairs):
    return jnp.where(p.mask, (p.dx * p.gx + p.dy * p.gy) / p.r**2, 0.0)


def laplacian_stencil(p: Pairs) -> Stencil:
    """Eq. (6), corrected: <lap phi>_i = 2 sum_j V_j phi_ij (r_ij . grad_w_ij) / |r_ij|^2."""
    return Stencil(p.idx, (2.0 * p.vol * _rdotgw_over_r2(p))[..., None])


def dissipative_laplacian_stencil(p: Pairs, y, h) -> Stencil:
    """Eq. (6) on the physical offsets: <lap phi>_i = 2 sum_j V_j phi_ij (-W'(r)/r), r = |r_ij|_phys
    with r_ij = (dx_ij, y_j - y_i), y (N,) the physical heights [length] (the frame's zeta without
    the transform). -> (N, K, 1), the physical Laplacian with every coefficient >= 0, so its diagonal
    -sum_j c_ij is negative on every row: an explicit diffusion step with it never amplifies
    (``Config.viscous_laplacian`` "dissipative"). First-order consistent in a full support; a
    one-sided support (a free surface) underestimates it, on the dissipative side."""
    dy = jnp.where(p.mask, y[p.idx] - y[:, None], 0.0)
    r2 = p.dx * p.dx + dy * dy
    real = p.mask & (r2 > 0)  # coincident pairs: no direction, no term
    f = -kernels.dw_over_r(jnp.sqrt(jnp.where(real, r2, 1.0)), h)
    return Stencil(p.idx, jnp.where(real, 2.0 * p.vol * f, 0.0)[..., None])


def espanol_revenga_stencil(p: Pairs) -> Stencil:
    """Eq. (23), 2D: V_j phi_ij (r.grad_w)/r^2 (4 e^I e^J - delta^IJ) -> [phi_xx, phi_yy, phi_xy].

    Uses the uncorrected grad_w; its trace is eq. (6).
    """
    return Stencil(p.idx, jnp.stack(_espanol_revenga(p), -1))


def _espanol_revenga(p: Pairs):
    """The coefficients of ``espanol_revenga_stencil`` by component: 3 x (N, K)."""
    f = p.vol * _rdotgw_over_r2(p)
    ex, ey = p.dx / p.r, p.dy / p.r
    return f * (4 * ex * ex - 1), f * (4 * ey * ey - 1), f * 4 * ex * ey


def monaghan_pressure_gradient(p: Pairs, pressure, rho, mass):
    """Eq. (22): <grad p>_i = rho_i sum_j m_j (p_j/rho_j^2 + p_i/rho_i^2) grad_w_ij. -> (N, 2)."""
    m_j = jnp.where(p.mask, mass[p.idx], 0.0)
    s = m_j * (pressure[p.idx] / rho[p.idx] ** 2 + (pressure / rho**2)[:, None])
    return rho[:, None] * jnp.stack([jnp.sum(s * p.gx, 1), jnp.sum(s * p.gy, 1)], -1)


# ----------------------------------------------------------------------------- guards
def det_adjugate(a):
    """(det (N,), adjugate (N, n, n)) of (N, n, n) matrices, n = 2 or 3, in closed form
    (cofactors; A^-1 = adj / det): elementwise over N, where LAPACK's batched LU is a loop of
    tiny calls (23,618 3 x 3 matrices: det and inverse 0.3 ms against 9.9 ms, reverse mode 4 ms
    against 19 ms on this project's 2-core CPU)."""
    n = a.shape[-1]
    if n == 2:
        det = a[:, 0, 0] * a[:, 1, 1] - a[:, 0, 1] * a[:, 1, 0]
        return det, jnp.stack([jnp.stack([a[:, 1, 1], -a[:, 0, 1]], -1),
                               jnp.stack([-a[:, 1, 0], a[:, 0, 0]], -1)], -2)
    if n != 3:
        raise ValueError(f"det_adjugate: matrices must be 2 x 2 or 3 x 3, got {n} x {n}")
    e = lambda i, j: a[:, i % 3, j % 3]
    # cofactor C_ij = a_(i+1)(j+1) a_(i+2)(j+2) - a_(i+1)(j+2) a_(i+2)(j+1) (indices mod 3)
    cof = [[e(i + 1, j + 1) * e(i + 2, j + 2) - e(i + 1, j + 2) * e(i + 2, j + 1) for j in range(3)] for i in range(3)]
    det = a[:, 0, 0] * cof[0][0] + a[:, 0, 1] * cof[0][1] + a[:, 0, 2] * cof[0][2]
    return det, jnp.stack([jnp.stack([cof[j][i] for j in range(3)], -1) for i in range(3)], -2)  # adj = C^T


def _guarded_inverse(a, count, min_neighbors, max_cond):
    """Batched inverse of (N, n, n) matrices with a validity mask, never NaN.

    A matrix is accepted when its particle has >= min_neighbors neighbors and its Frobenius
    condition number ||A|| ||A^-1|| is below max_cond. Rejected (and exactly singular) matrices
    are replaced by the identity before inversion, so neither the value nor the derivative of
    the result is NaN. Returns (inverse (N, n, n), ok (N,) bool, cond (N,)).
    """
    n = a.shape[-1]
    eye = jnp.eye(n, dtype=a.dtype)
    norm2 = jnp.sum(a * a, axis=(-2, -1))
    norm = jnp.where(norm2 > 0, jnp.sqrt(jnp.where(norm2 > 0, norm2, 1.0)), 0.0)  # NaN-free at 0
    det = det_adjugate(a)[0]
    # relative determinant: 1 for a scaled rotation, 0 for a singular matrix
    scale = jnp.where(norm > 0, norm / np.sqrt(n), 1.0)
    rdet = jnp.abs(det) / scale**n
    usable = (count >= min_neighbors) & (rdet > 1e-12) & jnp.isfinite(norm)
    a_safe = jnp.where(usable[:, None, None], a, eye)
    det_safe, adj = det_adjugate(a_safe)
    inv = adj / det_safe[:, None, None]
    cond = norm * jnp.sqrt(jnp.sum(inv * inv, axis=(-2, -1)))
    ok = usable & (cond < max_cond)
    return jnp.where(ok[:, None, None], inv, eye), ok, jnp.where(usable, cond, jnp.inf)


class Corrected(NamedTuple):
    """First-order (Bonet-Lok) correction, eq. (21).

    gx, gy: corrected kernel gradients L_i^-1 grad_w_ij, (N, K) (the plain grad_w where the
    guard rejected L_i); ok: (N,) L_i accepted; cond: (N,) Frobenius condition number of L_i.
    """

    gx: jax.Array
    gy: jax.Array
    ok: jax.Array
    cond: jax.Array


def missing_support(p: Pairs):
    """m = -sum_j V_j grad_w_ij in the pairs' frame, (N,) x 2 [1/length]: zero inside a full
    support, pointing out of the fluid where the support is cut (|m| h = 0.56 at a flat lattice
    surface, h = 1.2 d0)."""
    return -jnp.sum(p.vol * p.gx, 1), -jnp.sum(p.vol * p.gy, 1)


def outward_normal(p: Pairs):
    """Unit outward normal m / |m| (``missing_support``) in the pairs' frame, (N,) x 2 (0 where m
    vanishes, e.g. deep inside a lattice)."""
    nx, ny = missing_support(p)
    nn = kernels.safe_hypot(nx, ny)
    nn_safe = jnp.where(nn > 0, nn, 1.0)
    return jnp.where(nn > 0, nx / nn_safe, 0.0), jnp.where(nn > 0, ny / nn_safe, 0.0)


def _row_sums(rows, cols):
    """(N, len(rows), len(cols)): sum_k rows[a][:, k] cols[b][:, k], each a (N, K) array.

    The per-particle small-matrix algebra of the set-up is written on separate (N, K) components
    and row sums, never as batched products over the pair axis (einsum "nkc,nkd->ncd"), which
    XLA's CPU compiler runs as loops of tiny matrix products: SPH(2)'s stencils for 23,716
    particles x 25 pairs 46-48 ms that way against 9-11 ms, a step 0.8-0.9x (benchmarks/README.md,
    "The set-up's small matrices by component")."""
    return jnp.stack([jnp.stack([jnp.sum(a * b, axis=1) for b in cols], -1) for a in rows], -2)


def correction_matrix(p: Pairs):
    """L_i = sum_j V_j grad_w_ij (x) r_ij, (N, 2, 2), L_ab = sum V (grad_w)_a (r)_b."""
    return _row_sums((p.vol * p.gx, p.vol * p.gy), (p.dx, p.dy))


def corrected_kernel_gradient(p: Pairs, *, min_neighbors=MIN_NEIGHBORS, max_cond=MAX_COND):
    """Eq. (21): grad~w_ij = L_i^-1 grad_w_ij, with the guard of ``_guarded_inverse``.

    Fallback where L_i is rejected: the uncorrected grad_w (0th-order gradient).
    """
    linv, ok, cond = _guarded_inverse(correction_matrix(p), p.count, min_neighbors, max_cond)
    gx = linv[:, 0, 0, None] * p.gx + linv[:, 0, 1, None] * p.gy
    gy = linv[:, 1, 0, None] * p.gx + linv[:, 1, 1, None] * p.gy
    return Corrected(gx, gy, ok, cond)


def first_order_gradient_stencil(p: Pairs, c: Corrected) -> Stencil:
    """Eq. (21): <grad phi>^1st_i = sum_j V_j phi_ij grad~w_ij, exact for linear phi."""
    return Stencil(p.idx, jnp.stack([p.vol * c.gx, p.vol * c.gy], -1))


def divergence(grad: Stencil, u, v):
    """<div (u, v)>_i = <du/dx> + <dv/dy> with any gradient stencil (eq. 5 / eq. 21). -> (N,)."""
    return grad(u)[:, 0] + grad(v)[:, 1]


# ----------------------------------------------------------------------------- SPH(2)
class SPH2(NamedTuple):
    """SPH(2) (eqs. 24-27, inverse of M restored) in linear-stencil form.

    second: stencil for [phi_xx, phi_yy, phi_xy] (N, K, 3), the Espanol-Revenga stencil on
        particles whose M_i was rejected by the guard;
    gradient: the second-order gradient stencil (N, K, 2), the first-order one where M_i was
        rejected;
    ok: (N,) M_i accepted (and L_i accepted); cond: (N,) Frobenius condition number of M_i.
    """

    second: Stencil
    gradient: Stencil
    ok: jax.Array
    cond: jax.Array


def sph2(p: Pairs, c: Corrected, *, min_neighbors=MIN_NEIGHBORS, max_cond=MAX_COND, max_spread=np.inf,
         max_pair_share=np.inf, min_distance=0.0) -> SPH2:
    """Builds the SPH(2) second-derivative and second-order gradient stencils (METHOD.md §2.3).

        q_ij = [x^2, y^2, xy],  g_i^c = sum_k V_k q_ik[c] grad~w_ik,  p_ij = q_ij - r_ij . g_i
        F_ij = r_ij . grad~w_ij / r^4,  M_i = sum_j V_j F_ij q_ij p_ij^T,  s_i = sum V F q (x) r
        c_ij = 2 M_i^-1 (V_j F_ij q_ij - V_j s_i grad~w_ij)   -> [phi_xx, phi_yy, 2 phi_xy]
        <grad phi>^2nd = <grad phi>^1st - 1/2 sum_c g_i^c D_c

    Exact for quadratic fields at any particle with an accepted M_i (truncated support too).
    Rejected rows (too few neighbors, cond M_i > max_cond, or, with a finite max_spread, a
    Laplacian row whose diagonal -sum_j c_ij is not negative or whose spread sum_j |c_ij|
    exceeds max_spread sum_j c_ij) take Espanol-Revenga's stencil and the first-order gradient.
    The spread is ~1-7 on a still tank's rows; a sparse, irregular cloud at a dam-break surface
    gave 51 (coefficients of +-1e4 summing to a diagonal of -845 /m^2), a near-singular PPE row
    whose solution spiked to 250x the hydrostatic pressure. A positive diagonal (sum_j c_ij < 0,
    as on a regular lattice's outermost layer) is a wrong-signed row: unknown rows of that kind
    in a thin layer of water made the PPE return ~1 MPa (benchmarks/README.md, "The adaptive
    2nd-1st failures and the two guards", and "Failure rate").
    With a finite max_pair_share, a row whose largest coefficient exceeds max_pair_share sum_j c_ij
    is rejected too: such a row ties its particle to one neighbor and to the rest of the water by
    a net weight near zero or negative. Two such rows on a close pair (0.65 d0 apart in a CADAM
    splash at d0 = 0.02 m, shares 0.99 and 1.02, spreads only ~2) made a near-singular 2 x 2 block:
    the PPE returned 2.2 MPa there and kicked a neighbor to 129 m/s (benchmarks/README.md, "A
    splash's near-singular pair"). Rows whose sum is <= 0 are rejected by either guard. Both
    measure the frame Laplacian xx + yy; the transformed PPE row (METHOD.md §3) adds the h' and h''
    terms to it, small where the bed is gentle (CADAM's bump: |h'| <= 0.13).
    With min_distance > 0 [length], a row with a neighbor closer than that is rejected as well.
    A row of 9 neighbors on CADAM's lee slope at d0 = 0.03 m, one of them 0.3 d0 away (share 0.84,
    spread 3.2, cond 10: past every other guard), gave that neighbor the coefficient -1333 /m^2,
    the diagonal's sign, in a row summing to 1914; the PPE returned 1.3 MPa there and threw the
    particle to 72 m/s (benchmarks/README.md, "A pair 0.3 d0 apart"). Within a lattice such a pair
    is benign (its coefficient positive, ~0.26 of the row sum).
    """
    q = (p.dx * p.dx, p.dy * p.dy, p.dx * p.dy)  # 3 x (N, K); every quantity by component (_row_sums)
    vg = (p.vol * c.gx, p.vol * c.gy)  # 2 x (N, K) = first-order coefficients
    g = _row_sums(q, vg)  # (N, 3, 2)
    pvec = [qc - (p.dx * g[:, a, 0, None] + p.dy * g[:, a, 1, None]) for a, qc in enumerate(q)]
    vf = jnp.where(p.mask, p.vol * (p.dx * c.gx + p.dy * c.gy) / p.r**4, 0.0)
    vq = [vf * qc for qc in q]
    m = _row_sums(vq, pvec)  # (N, 3, 3)
    s = _row_sums(vq, (p.dx, p.dy))  # (N, 3, 2)
    minv, ok, cond = _guarded_inverse(m, p.count, min_neighbors, max_cond)
    ok = ok & c.ok
    t = [vq[a] - (s[:, a, 0, None] * vg[0] + s[:, a, 1, None] * vg[1]) for a in range(3)]
    raw = [2.0 * sum(minv[:, a, e, None] * t[e] for e in range(3)) for a in range(3)]  # [xx, yy, 2xy]
    grad2 = [vg[d] - 0.5 * sum(g[:, a, d, None] * raw[a] for a in range(3)) for d in range(2)]
    second = (raw[0], raw[1], 0.5 * raw[2])
    if min_distance > 0:
        ok = ok & ~jnp.any(p.mask & (p.dx * p.dx + p.dy * p.dy < min_distance * min_distance), axis=1)
    if np.isfinite(max_spread) or np.isfinite(max_pair_share):
        lap = jnp.where(p.mask, second[0] + second[1], 0.0)  # the frame Laplacian's row (N, K)
        total = jnp.sum(lap, 1)
        if np.isfinite(max_spread):
            ok = ok & (jnp.sum(jnp.abs(lap), 1) <= max_spread * total)  # also false where sum c <= 0
        if np.isfinite(max_pair_share):
            ok = ok & (total > 0) & (jnp.max(lap, 1, initial=0.0) <= max_pair_share * total)
    es = _espanol_revenga(p)
    okk = ok[:, None]
    return SPH2(Stencil(p.idx, jnp.stack([jnp.where(okk, second[a], es[a]) for a in range(3)], -1)),
                Stencil(p.idx, jnp.stack([jnp.where(okk, grad2[d], vg[d]) for d in range(2)], -1)), ok, cond)


# ----------------------------------------------------------------------------- convenience
SECOND_DERIVATIVE_MODELS = ("sph2", "espanol_revenga")


@partial(jax.jit, static_argnames=("model",))
def _second_derivatives(x, y, values, volumes, idx, h, model):
    p = pairs(x, y, volumes, idx, h)
    if model == "sph2":
        st = sph2(p, corrected_kernel_gradient(p)).second
    else:
        st = espanol_revenga_stencil(p)
    return st(values)


def _check_cloud(points, volumes, h):
    points = jnp.asarray(points)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {points.shape}")
    n = points.shape[0]
    if not bool(jnp.all(jnp.isfinite(points))):
        raise ValueError("points contain NaN or inf; every position must be finite")
    volumes = jnp.broadcast_to(jnp.asarray(volumes, points.dtype), (n,))
    if not bool(jnp.all(volumes > 0)):
        raise ValueError("volumes must be positive (V_j = m_j / rho_j [length^2])")
    if not (np.isfinite(h) and h > 0):
        raise ValueError(f"h (smoothing length) must be a positive length, got {h!r}")
    return points, volumes


def cloud_neighbors(points, h, *, skin=0.0):
    """Allocates a Dense neighbor list (cutoff 2h) for a bare point cloud (N, 2)."""
    points = jnp.asarray(points)
    cut = kernels.SUPPORT * float(h)
    lower, upper = box_around(points[:, 0], points[:, 1], cut + skin)
    search = NeighborSearch(lower, upper, cut, skin)
    return search, search.allocate(points[:, 0], points[:, 1])


def second_derivatives(points, values, volumes, h, model="sph2"):
    """Second derivatives of a field sampled on a bare 2D point cloud.

    Args:
      points: (N, 2) positions [length].
      values: (N,) field values.
      volumes: (N,) or scalar particle volumes V = m / rho [length^2].
      h: smoothing length [length]; the M4 kernel support is 2h.
      model: "sph2" (eqs. 24-27, exact for quadratics) or "espanol_revenga" (eq. 23).

    Returns:
      (N, 3) array [phi_xx, phi_yy, phi_xy].
    """
    if model not in SECOND_DERIVATIVE_MODELS:
        raise ValueError(f"model must be one of {SECOND_DERIVATIVE_MODELS}, got {model!r}")
    points, volumes = _check_cloud(points, volumes, h)
    values = jnp.asarray(values, points.dtype)
    if values.shape != (points.shape[0],):
        raise ValueError(f"values must have shape ({points.shape[0]},), got {values.shape}")
    _, nbrs = cloud_neighbors(points, h)
    return _second_derivatives(points[:, 0], points[:, 1], values, volumes, nbrs.idx,
                               jnp.asarray(h, points.dtype), model)
