"""The order of crossings along a segment: an exact predicate and a float interval filter.

Segment a -> b is crossed properly by the lines c_i -> d_i.  With the orientations
u = orient(c, d, a) and w = orient(c, d, b) (of opposite signs for a proper crossing),
the crossing lies at the parameter t = u / (u - w) = |u| / (|u| + |w|) along a -> b.

``crossing_interval`` (float, a filter) and ``crossing_order`` (exact sign) decide which
of two crossings comes first.  Neither allocates: ``crossing_order`` works in a scratch
array from ``crossing_scratch()``, made once by the caller for all its comparisons.
Exact barring overflow or underflow of products of four coordinates (the range the
drivers check before any kernel runs).
"""
import numpy as np

from .._jit import njit
from ._expansion import (CCWERRBOUND_A, cross_product_into, fast_expansion_sum_zeroelim,
                         scale_expansion_zeroelim)

# scratch rows of crossing_order: 0-3 the orientations u1, w1, u2, w2 (12 components
# each), 4-6 their cross products (4), 7 a partial sum (8), 8 t1 (24), 9 t2, 10 p, 11 q
# (288 = 2 * 12 * 12), 12 the difference p - q (576)
_ROWS = 13
_WIDTH = 576


@njit
def crossing_scratch():
    """The scratch array of crossing_order (float64, shape (13, 576)); reuse it for every
    comparison (callable from Python and from kernels)."""
    return np.empty((_ROWS, _WIDTH), np.float64)


@njit(refcount=False)
def _orient_into(px, py, qx, qy, rx, ry, W, row):
    """orient2d(p, q, r) as an exact expansion (12 components) in W[row]: the 3x3 minor
    |p 1; q 1; r 1| = (p x q) + (q x r) + (r x p), each cross product exact (Two-Product,
    Two-Diff).  Returns its length."""
    cross_product_into(px, py, qx, qy, W[4])
    cross_product_into(qx, qy, rx, ry, W[5])
    cross_product_into(rx, ry, px, py, W[6])
    tlen = fast_expansion_sum_zeroelim(4, W[4], 4, W[5], W[7])
    return fast_expansion_sum_zeroelim(tlen, W[7], 4, W[6], W[row])


@njit(refcount=False)
def _product_into(elen, e, flen, f, h, t1, t2):
    """h = e * f exactly for expansions (h, t2 need 2 * elen * flen components, t1
    2 * elen); returns the length of h."""
    hlen = scale_expansion_zeroelim(elen, e, f[0], h)
    for k in range(1, flen):
        tlen = scale_expansion_zeroelim(elen, e, f[k], t1)
        nlen = fast_expansion_sum_zeroelim(hlen, h, tlen, t1, t2)
        for i in range(nlen):
            h[i] = t2[i]
        hlen = nlen
    return hlen


@njit(refcount=False)
def crossing_order(ax, ay, bx, by, c1x, c1y, d1x, d1y, c2x, c2y, d2x, d2y, W):
    """Sign of t1 - t2, exact: t1, t2 the parameters along a -> b of its proper crossings
    with the lines c1-d1 and c2-d2; 0 when both cross a-b at the same point.

    With u_i = orient(c_i, d_i, a), w_i = orient(c_i, d_i, b) (u_i, w_i of opposite signs),
    t_i = u_i / (u_i - w_i), so
        t1 - t2 = (u1 (u2 - w2) - u2 (u1 - w1)) / ((u1 - w1)(u2 - w2))
                = (u2 w1 - u1 w2) / ((u1 - w1)(u2 - w2)),
    and sign(u_i - w_i) = sign(u_i): sign(t1 - t2) = sign(u2 w1 - u1 w2) sign(u1) sign(u2),
    a degree-4 polynomial in the coordinates, evaluated as an exact expansion (its sign is
    that of its largest component).  W: scratch from crossing_scratch().  Robust:
    exact for all finite inputs whose products of four coordinates neither overflow
    nor underflow.
    """
    lu1 = _orient_into(c1x, c1y, d1x, d1y, ax, ay, W, 0)
    lw1 = _orient_into(c1x, c1y, d1x, d1y, bx, by, W, 1)
    lu2 = _orient_into(c2x, c2y, d2x, d2y, ax, ay, W, 2)
    lw2 = _orient_into(c2x, c2y, d2x, d2y, bx, by, W, 3)
    lp = _product_into(lu2, W[2], lw1, W[1], W[10], W[8], W[9])
    lq = _product_into(lu1, W[0], lw2, W[3], W[11], W[8], W[9])
    q = W[11]
    for k in range(lq):
        q[k] = -q[k]
    ld = fast_expansion_sum_zeroelim(lp, W[10], lq, q, W[12])
    top = W[12, ld - 1]
    if top == 0.0:
        return 0
    sgn = 1 if top > 0.0 else -1
    if W[0, lu1 - 1] < 0.0:
        sgn = -sgn
    if W[2, lu2 - 1] < 0.0:
        sgn = -sgn
    return sgn


@njit(refcount=False)
def crossing_interval(ax, ay, bx, by, cx, cy, dx, dy):
    """An interval [lo, hi] that holds the exact parameter t along a -> b of its proper
    crossing with the line c-d: if hi1 < lo2 then t1 < t2 (a filter for crossing_order).

    Derivation.  U is the float value of |u| = |orient(c, d, a)| evaluated from the
    differences, fl(fl(cx - ax) fl(dy - ay) - fl(cy - ay) fl(dx - ax)), with p, q the two
    float products.  Shewchuk's bound for orient2d (1997, sec. 4.3, ccwerrboundA) gives
    |U - |u|| <= (3 eps + 16 eps^2)(|p| + |q|), eps = 2^-53; the factor 2 used here also
    covers the rounding of |p| + |q| itself, so |u| lies in [U - eu, U + eu] with
    eu = 2 CCWERRBOUND_A (|p| + |q|); the same for w with ew.  For a proper crossing
    t = |u| / (|u| + |w|), increasing in |u| and decreasing in |w|, so
        t >= ulo / (ulo + W + ew),  ulo = max(U - eu, 0)   (0 when ulo = 0),
        t <= (U + eu) / (U + eu + wlo),  wlo = max(W - ew, 0)   (1 when that is 0/0).
    Each bound is evaluated with two additions of non-negative numbers and one division,
    each rounding by a relative eps at most, so the float bound is within (1 + eps)^3 - 1
    < 3.4e-16 (relative, hence absolute as t <= 1) of the exact one; widening both ends
    by 1e-15 covers it.  Valid while no product underflows (the drivers' range).
    """
    u = (cx - ax) * (dy - ay)
    v = (cy - ay) * (dx - ax)
    U = abs(u - v)
    eu = 2.0 * CCWERRBOUND_A * (abs(u) + abs(v))
    u = (cx - bx) * (dy - by)
    v = (cy - by) * (dx - bx)
    W = abs(u - v)
    ew = 2.0 * CCWERRBOUND_A * (abs(u) + abs(v))
    ulo = max(U - eu, 0.0)
    wlo = max(W - ew, 0.0)
    lo = ulo / (ulo + W + ew) if ulo > 0.0 else 0.0
    hi = (U + eu) / (U + eu + wlo) if U + eu + wlo > 0.0 else 1.0
    return lo - 1e-15, hi + 1e-15
