"""Adaptive exact predicates: orient2d, incircle, orient3d, insphere.

Each predicate follows the staged scheme of Shewchuk (1997):

* **Stage A** (the public function, cheap and allocation-free): evaluate the
  determinant of the coordinate differences in plain float64 together with
  the *permanent* (the same expression with absolute values, an upper bound
  on the magnitudes involved).  If ``|det| > errboundA * permanent`` the sign
  is certainly right and ``det`` is returned at once.  This is the path
  taken by all but nearly degenerate inputs.
* **Stage B** (a separate, non-inlined ``_*_adapt`` routine): the
  differences are kept as rounded, but all products and sums are done
  exactly with expansion arithmetic; the result is wrong only through the
  rounding of the differences, bounded by ``errboundB * permanent``.
* **Stage C**: the rounding errors (tails) of the differences are computed
  exactly; if all are zero stage B was exact.  Otherwise the first-order
  effect of the tails is added in floating point and tested against
  ``errboundC * permanent + resulterrbound * |det|``.
* **Stage D**: exact.  orient2d adds the exact tail terms to the stage-B
  expansion; the others evaluate the whole determinant exactly from the raw
  coordinates (``_exact.py``).

The returned value always has the exact sign of the determinant (zero
exactly when the points are degenerate) and approximates its value.  All
guarantees assume finite inputs and no overflow or underflow in the
intermediate products (roughly: orient2d for |coordinates| in
[1e-130, 1e150], orient3d [1e-80, 1e100], incircle [1e-60, 1e75], insphere
[1e-45, 1e60], where a tiny nonzero coordinate *difference* counts as a
tiny coordinate).  NaN or infinite inputs give a NaN or meaningless result,
never a crash: all expansion lengths are bounded independently of values.

The error-free transforms underneath require that the compiler neither
reassociates floating-point operations nor contracts ``a * b + c`` into a
fused multiply-add; ``lepp._jit.njit`` therefore compiles with
``fastmath=False``.
"""
import numpy as np

from lepp._jit import njit
from ._expansion import (
    CCWERRBOUND_A, CCWERRBOUND_B, CCWERRBOUND_C,
    ICCERRBOUND_A, ICCERRBOUND_B, ICCERRBOUND_C,
    ISPERRBOUND_A, ISPERRBOUND_B, ISPERRBOUND_C,
    O3DERRBOUND_A, O3DERRBOUND_B, O3DERRBOUND_C,
    EPSILON,
    RESULTERRBOUND,
    cross_product_into,
    estimate,
    fast_expansion_sum_zeroelim,
    scale_expansion_zeroelim,
    sign_safe_value,
    two_diff_tail,
    two_product,
    two_sum,
    two_two_diff_into,
)
from ._exact import (
    incircle_exact,
    insphere_exact,
    lift2_scale_into,
    lift3_scale_into,
    orient3d_exact,
    sum3_into,
)


_f = float   # coerce int / float32 arguments: no-op for float64 in compiled code


# ===========================================================================
# orient2d
# ===========================================================================

@njit(refcount=False)
def orient2d_fast(ax, ay, bx, by, cx, cy):
    """Non-robust orient2d: ``(a - c) x (b - c)`` in plain float64.

    Positive for counter-clockwise a, b, c; the sign may be wrong (and a
    zero spurious) for nearly collinear points.  For filters only.
    """
    return (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


@njit
def _orient2d_adapt(ax, ay, bx, by, cx, cy, detsum):
    """Stages B-D of :func:`orient2d` (``detsum`` is the stage-A permanent)."""
    acx = ax - cx
    bcx = bx - cx
    acy = ay - cy
    bcy = by - cy

    # Stage B: exact determinant of the rounded differences.
    detleft, detlefttail = two_product(acx, bcy)
    detright, detrighttail = two_product(acy, bcx)
    b = np.empty(4, dtype=np.float64)
    two_two_diff_into(detleft, detlefttail, detright, detrighttail, b)
    det = estimate(4, b)
    errbound = CCWERRBOUND_B * detsum
    if det >= errbound or -det >= errbound:
        return det

    # Stage C: first-order correction for the rounding of the differences.
    acxtail = two_diff_tail(ax, cx, acx)
    bcxtail = two_diff_tail(bx, cx, bcx)
    acytail = two_diff_tail(ay, cy, acy)
    bcytail = two_diff_tail(by, cy, bcy)
    if acxtail == 0.0 and acytail == 0.0 and bcxtail == 0.0 and bcytail == 0.0:
        return det
    errbound = CCWERRBOUND_C * detsum + RESULTERRBOUND * abs(det)
    det += (acx * bcytail + bcy * acxtail) - (acy * bcxtail + bcx * acytail)
    if det >= errbound or -det >= errbound:
        return det

    # Stage D: add the three exact tail products to the stage-B expansion:
    # (acx + acxtail)(bcy + bcytail) - (acy + acytail)(bcx + bcxtail).
    u = np.empty(4, dtype=np.float64)
    c1 = np.empty(8, dtype=np.float64)
    c2 = np.empty(12, dtype=np.float64)
    d = np.empty(16, dtype=np.float64)
    s1, s0 = two_product(acxtail, bcy)
    t1, t0 = two_product(acytail, bcx)
    two_two_diff_into(s1, s0, t1, t0, u)
    c1len = fast_expansion_sum_zeroelim(4, b, 4, u, c1)
    s1, s0 = two_product(acx, bcytail)
    t1, t0 = two_product(acy, bcxtail)
    two_two_diff_into(s1, s0, t1, t0, u)
    c2len = fast_expansion_sum_zeroelim(c1len, c1, 4, u, c2)
    s1, s0 = two_product(acxtail, bcytail)
    t1, t0 = two_product(acytail, bcxtail)
    two_two_diff_into(s1, s0, t1, t0, u)
    dlen = fast_expansion_sum_zeroelim(c2len, c2, 4, u, d)
    return sign_safe_value(dlen, d)


@njit(refcount=False)
def orient2d(ax, ay, bx, by, cx, cy):
    """Exact orientation of three points in the plane.

    Returns a value whose sign is exactly that of the determinant
    ``| ax-cx  ay-cy ; bx-cx  by-cy |``: positive if a, b, c are in
    counter-clockwise order, negative if clockwise, exactly zero if they are
    collinear.  The magnitude approximates twice the signed area of the
    triangle.  Fast path: one float determinant and error bound (stage A),
    no allocation; only nearly collinear inputs go to the adaptive stages.

    Robustness: the sign is exact for all finite inputs as long as the
    intermediate products neither overflow nor underflow (see the module
    docstring for ranges).  It rests on error-free transforms that need
    IEEE-754 round-to-nearest arithmetic executed as written -- no
    reassociation, no fused multiply-add contraction -- hence
    ``fastmath=False``.  Integer or float32 arguments are converted to
    float64 first.
    """
    ax, ay, bx, by, cx, cy = _f(ax), _f(ay), _f(bx), _f(by), _f(cx), _f(cy)
    detleft = (ax - cx) * (by - cy)
    detright = (ay - cy) * (bx - cx)
    det = detleft - detright
    # One test for all sign cases (the paper's early exit when detleft and
    # detright differ in sign would be taken by this test anyway, and the
    # extra data-dependent branches cost more than they save).  Written as
    # "not <" so that NaN results return at once instead of going slow.
    detsum = abs(detleft) + abs(detright)
    if not (abs(det) < CCWERRBOUND_A * detsum):
        return det
    return _orient2d_adapt(ax, ay, bx, by, cx, cy, detsum)


# ===========================================================================
# incircle
# ===========================================================================

@njit(refcount=False)
def incircle_fast(ax, ay, bx, by, cx, cy, dx, dy):
    """Non-robust incircle in plain float64 (same expression as stage A).

    Positive if d is inside the circle through counter-clockwise a, b, c.
    The sign may be wrong for nearly cocircular points.  For filters only.
    """
    adx = ax - dx
    ady = ay - dy
    bdx = bx - dx
    bdy = by - dy
    cdx = cx - dx
    cdy = cy - dy
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    return (alift * (bdx * cdy - cdx * bdy)
            + blift * (cdx * ady - adx * cdy)
            + clift * (adx * bdy - bdx * ady))


@njit(refcount=False)
def _lift2_scale_ws(elen, e, x, y, h, ws):
    """``h = (x*x + y*y) * e`` exactly, as _exact.lift2_scale_into computes it, with
    the caller's scratch ``ws`` (10 * elen components) instead of allocated arrays;
    ``h`` needs ``8 * elen`` components.  Returns the length of ``h``."""
    t = ws[0:2 * elen]
    tx = ws[2 * elen:6 * elen]
    ty = ws[6 * elen:10 * elen]
    tlen = scale_expansion_zeroelim(elen, e, x, t)
    txlen = scale_expansion_zeroelim(tlen, t, x, tx)
    tlen = scale_expansion_zeroelim(elen, e, y, t)
    tylen = scale_expansion_zeroelim(tlen, t, y, ty)
    return fast_expansion_sum_zeroelim(txlen, tx, tylen, ty, h)


@njit(refcount=False)
def _incircle_b(adx, ady, bdx, bdy, cdx, cdy, w):
    """Stage B of :func:`incircle`: the estimate of alift*bc + blift*ca + clift*ab
    computed exactly for the rounded differences, in the work array ``w`` (300
    components, allocated once by the caller: the same arithmetic as
    _exact.lift2_scale_into and sum3_into, which allocate their own arrays; on
    cocircular input, where every test comes here, those 18 allocations were
    half its cost)::

        w[0:4] m    w[4:36] ta    w[36:68] tb    w[68:100] tc
        w[100:140] scratch of _lift2_scale_ws    w[140:204] ta + tb    w[204:300] fin
    """
    m = w[0:4]
    ta = w[4:36]
    tb = w[36:68]
    tc = w[68:100]
    ws = w[100:140]
    tab = w[140:204]
    fin = w[204:300]
    cross_product_into(bdx, bdy, cdx, cdy, m)
    talen = _lift2_scale_ws(4, m, adx, ady, ta, ws)
    cross_product_into(cdx, cdy, adx, ady, m)
    tblen = _lift2_scale_ws(4, m, bdx, bdy, tb, ws)
    cross_product_into(adx, ady, bdx, bdy, m)
    tclen = _lift2_scale_ws(4, m, cdx, cdy, tc, ws)
    tablen = fast_expansion_sum_zeroelim(talen, ta, tblen, tb, tab)
    finlen = fast_expansion_sum_zeroelim(tablen, tab, tclen, tc, fin)
    return estimate(finlen, fin)


@njit(refcount=False, inline="always")
def _incircle_c(adx, ady, bdx, bdy, cdx, cdy,
                adxtail, adytail, bdxtail, bdytail, cdxtail, cdytail):
    """Stage C's first-order correction of in-circle for the tails of the rounded
    differences (shared by _incircle_adapt and _incircle_dd)."""
    return (((adx * adx + ady * ady)
             * ((bdx * cdytail + cdy * bdxtail) - (bdy * cdxtail + cdx * bdytail))
             + 2.0 * (adx * adxtail + ady * adytail) * (bdx * cdy - bdy * cdx))
            + ((bdx * bdx + bdy * bdy)
               * ((cdx * adytail + ady * cdxtail) - (cdy * adxtail + adx * cdytail))
               + 2.0 * (bdx * bdxtail + bdy * bdytail) * (cdx * ady - cdy * adx))
            + ((cdx * cdx + cdy * cdy)
               * ((adx * bdytail + bdy * adxtail) - (ady * bdxtail + bdx * adytail))
               + 2.0 * (cdx * cdxtail + cdy * cdytail) * (adx * bdy - ady * bdx)))


@njit
def _incircle_adapt(ax, ay, bx, by, cx, cy, dx, dy, permanent):
    """Stages B-D of :func:`incircle` (``permanent`` from stage A)."""
    adx = ax - dx
    bdx = bx - dx
    cdx = cx - dx
    ady = ay - dy
    bdy = by - dy
    cdy = cy - dy

    # Stage B: alift*bc + blift*ca + clift*ab exactly, for the rounded
    # differences (bc = bdx*cdy - cdx*bdy, etc.).  At most 96 components.
    w = np.empty(300, dtype=np.float64)
    det = _incircle_b(adx, ady, bdx, bdy, cdx, cdy, w)
    errbound = ICCERRBOUND_B * permanent
    if det >= errbound or -det >= errbound:
        return det

    # Stage C: first-order correction for the rounding of the differences.
    adxtail = two_diff_tail(ax, dx, adx)
    adytail = two_diff_tail(ay, dy, ady)
    bdxtail = two_diff_tail(bx, dx, bdx)
    bdytail = two_diff_tail(by, dy, bdy)
    cdxtail = two_diff_tail(cx, dx, cdx)
    cdytail = two_diff_tail(cy, dy, cdy)
    if (adxtail == 0.0 and bdxtail == 0.0 and cdxtail == 0.0
            and adytail == 0.0 and bdytail == 0.0 and cdytail == 0.0):
        return det
    errbound = ICCERRBOUND_C * permanent + RESULTERRBOUND * abs(det)
    det += _incircle_c(adx, ady, bdx, bdy, cdx, cdy,
                       adxtail, adytail, bdxtail, bdytail, cdxtail, cdytail)
    if det >= errbound or -det >= errbound:
        return det

    # Stage D: exact evaluation.
    return incircle_exact(ax, ay, bx, by, cx, cy, dx, dy)


# The double-double stage of incircle (_incircle_dd): its error bound, a multiple of
# EPSILON^2 * permanent; the analysis in _incircle_dd's docstring gives 61, this is
# 1024 (2^-96), so that a slip in that count cannot make the bound too small.  Only
# permanents well inside the normal range use it (no underflow of any product).
DD_ERRBOUND = 1024.0 * EPSILON * EPSILON
DD_PERM_MIN = 2.0 ** -900
DD_PERM_MAX = 2.0 ** 900


@njit(refcount=False, inline="always")
def _dd_cross(ax, ay, bx, by):
    """``ax * by - bx * ay`` as a double-double (hi, lo), |lo| <= EPSILON |hi|, within
    4 EPSILON^2 (|ax by| + |bx ay|) of the exact value."""
    p1, p0 = two_product(ax, by)
    q1, q0 = two_product(bx, ay)
    s, e = two_sum(p1, -q1)
    return two_sum(s, e + (p0 - q0))


@njit(refcount=False, inline="always")
def _dd_lift(x, y):
    """``x * x + y * y`` as a double-double, within 4 EPSILON^2 of it (relative)."""
    u1, u0 = two_product(x, x)
    v1, v0 = two_product(y, y)
    s, e = two_sum(u1, v1)
    return two_sum(s, e + (u0 + v0))


@njit(refcount=False, inline="always")
def _dd_mul(ah, al, bh, bl):
    """(ah + al)(bh + bl) as a double-double, for normalised operands (|al| <= EPSILON
    |ah|, |bl| <= EPSILON |bh|): within 8 EPSILON^2 |ah bh| of the exact product."""
    p1, p0 = two_product(ah, bh)
    return two_sum(p1, p0 + (ah * bl + al * bh))


@njit(refcount=False)
def _incircle_dd(ax, ay, bx, by, cx, cy, dx, dy, permanent):
    """Between stages A and B of :func:`incircle`: (decided, value), the value with
    the exact sign of the determinant when decided.  Nearly cocircular input (a regular
    polygon: every Delaunay test of its vertices) comes here; the expansions of stage B
    cost some 0.4-0.8 us a test, this stage about a tenth of that.

    D_B, the determinant of the rounded differences (the value stage B computes as an
    exact expansion), is evaluated in double-double arithmetic: each 2x2 minor m and
    each lift L exactly rounded to a double-double (_dd_cross, _dd_lift: within 4 eps^2
    of the magnitudes |x y| + |x' y'| resp. L), each product L m (_dd_mul: within 8
    eps^2 |L m|, so with the operands' errors within 16.01 eps^2 L M, M the magnitude of
    m), then the three high parts summed exactly (two_sum) and the six low parts and
    the two sum errors added in floating point (4 roundings, each within eps of a sum
    of magnitudes at most 3 eps P): within 12.01 eps^2 P, P = sum of the L M, the exact
    permanent of the rounded differences; the final rounding hi + lo adds eps |value|.
    So |value - D_B| <= 61 eps^2 P + 2 eps |value| (P is at most the stage-A
    permanent times 1 + 7 eps); err below uses DD_ERRBOUND = 1024 eps^2 instead of 61.

    Then the stage tests of _incircle_adapt, each widened by err: stage B's exit when
    |value| >= ICCERRBOUND_B permanent + err (then D_B, hence the determinant, has the
    sign of value); with exact differences (all tails zero: D_B is the determinant) when
    |value| > err; stage C (the same first-order correction for the tails) when
    |det| >= ICCERRBOUND_C permanent + 2 RESULTERRBOUND |det| + 2 err (the second
    RESULTERRBOUND |det| for the rounding of the correction's sum).  Undecided:
    _incircle_adapt runs as before.  Exact when no product underflows or overflows
    (stage A's own assumption; checked: the permanent within 2^-900 .. 2^900)."""
    if not (permanent > DD_PERM_MIN and permanent < DD_PERM_MAX):
        return False, 0.0
    adx = ax - dx
    bdx = bx - dx
    cdx = cx - dx
    ady = ay - dy
    bdy = by - dy
    cdy = cy - dy
    bch, bcl = _dd_cross(bdx, bdy, cdx, cdy)
    cah, cal = _dd_cross(cdx, cdy, adx, ady)
    abh, abl = _dd_cross(adx, ady, bdx, bdy)
    lah, lal = _dd_lift(adx, ady)
    lbh, lbl = _dd_lift(bdx, bdy)
    lch, lcl = _dd_lift(cdx, cdy)
    t1h, t1l = _dd_mul(lah, lal, bch, bcl)
    t2h, t2l = _dd_mul(lbh, lbl, cah, cal)
    t3h, t3l = _dd_mul(lch, lcl, abh, abl)
    h, e1 = two_sum(t1h, t2h)
    h, e2 = two_sum(h, t3h)
    det = h + ((((t1l + t2l) + t3l) + e1) + e2)
    err = DD_ERRBOUND * permanent + 2.0 * EPSILON * abs(det)
    if not (err < DD_PERM_MAX):          # inf or NaN on the way (no decision)
        return False, 0.0
    if abs(det) >= ICCERRBOUND_B * permanent + err:
        return True, det
    adxtail = two_diff_tail(ax, dx, adx)
    adytail = two_diff_tail(ay, dy, ady)
    bdxtail = two_diff_tail(bx, dx, bdx)
    bdytail = two_diff_tail(by, dy, bdy)
    cdxtail = two_diff_tail(cx, dx, cdx)
    cdytail = two_diff_tail(cy, dy, cdy)
    if (adxtail == 0.0 and bdxtail == 0.0 and cdxtail == 0.0
            and adytail == 0.0 and bdytail == 0.0 and cdytail == 0.0):
        return abs(det) > err, det
    det += _incircle_c(adx, ady, bdx, bdy, cdx, cdy,
                       adxtail, adytail, bdxtail, bdytail, cdxtail, cdytail)
    errbound = ICCERRBOUND_C * permanent + 2.0 * RESULTERRBOUND * abs(det) + 2.0 * err
    return abs(det) >= errbound, det


@njit(refcount=False, inline="always")
def incircle_stage_a(ax, ay, bx, by, cx, cy, dx, dy):
    """In-circle's first stage on float64 coordinates: (det, permanent), the float
    determinant and the permanent its error bound scales (``abs(det) >
    ICCERRBOUND_A * permanent`` decides the sign).  Inlined, in incircle and where a
    caller tests the first stage itself before calling incircle (tri/thin.py)."""
    adx = ax - dx
    bdx = bx - dx
    cdx = cx - dx
    ady = ay - dy
    bdy = by - dy
    cdy = cy - dy

    bdxcdy = bdx * cdy
    cdxbdy = cdx * bdy
    alift = adx * adx + ady * ady

    cdxady = cdx * ady
    adxcdy = adx * cdy
    blift = bdx * bdx + bdy * bdy

    adxbdy = adx * bdy
    bdxady = bdx * ady
    clift = cdx * cdx + cdy * cdy

    det = (alift * (bdxcdy - cdxbdy)
           + blift * (cdxady - adxcdy)
           + clift * (adxbdy - bdxady))
    permanent = ((abs(bdxcdy) + abs(cdxbdy)) * alift
                 + (abs(cdxady) + abs(adxcdy)) * blift
                 + (abs(adxbdy) + abs(bdxady)) * clift)
    return det, permanent


@njit(refcount=False)
def incircle(ax, ay, bx, by, cx, cy, dx, dy):
    """Exact in-circle test.

    Returns a value with the exact sign of the determinant
    ``| adx ady adx^2+ady^2 ; bdx bdy ... ; cdx cdy ... |`` (``adx = ax - dx``
    etc.): positive if d lies inside the circle through a, b, c when a, b, c
    are counter-clockwise, negative if outside (signs flip for clockwise
    a, b, c), exactly zero if the four points are cocircular.  Fast path:
    float determinant plus permanent-based error bound, no allocation.

    Robustness: the sign is exact for all finite inputs as long as the
    intermediate products neither overflow nor underflow (see the module
    docstring for ranges).  It rests on error-free transforms that need
    IEEE-754 round-to-nearest arithmetic executed as written -- no
    reassociation, no fused multiply-add contraction -- hence
    ``fastmath=False``.  Integer or float32 arguments are converted to
    float64 first.
    """
    ax, ay, bx, by = _f(ax), _f(ay), _f(bx), _f(by)
    cx, cy, dx, dy = _f(cx), _f(cy), _f(dx), _f(dy)
    det, permanent = incircle_stage_a(ax, ay, bx, by, cx, cy, dx, dy)
    if not (abs(det) <= ICCERRBOUND_A * permanent):
        return det
    decided, det = _incircle_dd(ax, ay, bx, by, cx, cy, dx, dy, permanent)
    if decided:
        return det
    return _incircle_adapt(ax, ay, bx, by, cx, cy, dx, dy, permanent)


# ===========================================================================
# orient3d
# ===========================================================================

@njit(refcount=False)
def orient3d_fast(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz):
    """Non-robust orient3d in plain float64 (``det(a-d, b-d, c-d)``)."""
    adx = ax - dx
    bdx = bx - dx
    cdx = cx - dx
    ady = ay - dy
    bdy = by - dy
    cdy = cy - dy
    adz = az - dz
    bdz = bz - dz
    cdz = cz - dz
    return (adz * (bdx * cdy - cdx * bdy)
            + bdz * (cdx * ady - adx * cdy)
            + cdz * (adx * bdy - bdx * ady))


@njit
def _orient3d_adapt(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz, permanent):
    """Stages B-D of :func:`orient3d` (``permanent`` from stage A)."""
    adx = ax - dx
    bdx = bx - dx
    cdx = cx - dx
    ady = ay - dy
    bdy = by - dy
    cdy = cy - dy
    adz = az - dz
    bdz = bz - dz
    cdz = cz - dz

    # Stage B: adz*bc + bdz*ca + cdz*ab exactly (at most 24 components).
    m = np.empty(4, dtype=np.float64)
    ta = np.empty(8, dtype=np.float64)
    tb = np.empty(8, dtype=np.float64)
    tc = np.empty(8, dtype=np.float64)
    fin = np.empty(24, dtype=np.float64)
    cross_product_into(bdx, bdy, cdx, cdy, m)
    talen = scale_expansion_zeroelim(4, m, adz, ta)
    cross_product_into(cdx, cdy, adx, ady, m)
    tblen = scale_expansion_zeroelim(4, m, bdz, tb)
    cross_product_into(adx, ady, bdx, bdy, m)
    tclen = scale_expansion_zeroelim(4, m, cdz, tc)
    finlen = sum3_into(talen, ta, tblen, tb, tclen, tc, fin)
    det = estimate(finlen, fin)
    errbound = O3DERRBOUND_B * permanent
    if det >= errbound or -det >= errbound:
        return det

    # Stage C.
    adxtail = two_diff_tail(ax, dx, adx)
    bdxtail = two_diff_tail(bx, dx, bdx)
    cdxtail = two_diff_tail(cx, dx, cdx)
    adytail = two_diff_tail(ay, dy, ady)
    bdytail = two_diff_tail(by, dy, bdy)
    cdytail = two_diff_tail(cy, dy, cdy)
    adztail = two_diff_tail(az, dz, adz)
    bdztail = two_diff_tail(bz, dz, bdz)
    cdztail = two_diff_tail(cz, dz, cdz)
    if (adxtail == 0.0 and bdxtail == 0.0 and cdxtail == 0.0
            and adytail == 0.0 and bdytail == 0.0 and cdytail == 0.0
            and adztail == 0.0 and bdztail == 0.0 and cdztail == 0.0):
        return det
    errbound = O3DERRBOUND_C * permanent + RESULTERRBOUND * abs(det)
    det += ((adz * ((bdx * cdytail + cdy * bdxtail) - (bdy * cdxtail + cdx * bdytail))
             + adztail * (bdx * cdy - bdy * cdx))
            + (bdz * ((cdx * adytail + ady * cdxtail) - (cdy * adxtail + adx * cdytail))
               + bdztail * (cdx * ady - cdy * adx))
            + (cdz * ((adx * bdytail + bdy * adxtail) - (ady * bdxtail + bdx * adytail))
               + cdztail * (adx * bdy - ady * bdx)))
    if det >= errbound or -det >= errbound:
        return det

    # Stage D: exact evaluation.
    return orient3d_exact(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz)


@njit(refcount=False)
def orient3d(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz):
    """Exact orientation of four points in space (Shewchuk's convention).

    Returns a value with the exact sign of ``det(a - d, b - d, c - d)``
    (rows): positive if d lies below the plane through a, b, c, "below"
    meaning the side from which a, b, c do *not* appear counter-clockwise
    (i.e. a, b, c are counter-clockwise seen from above); negative if above;
    exactly zero if coplanar.  The magnitude approximates six times the
    signed volume of the tetrahedron.

    Robustness: the sign is exact for all finite inputs as long as the
    intermediate products neither overflow nor underflow (see the module
    docstring for ranges).  It rests on error-free transforms that need
    IEEE-754 round-to-nearest arithmetic executed as written -- no
    reassociation, no fused multiply-add contraction -- hence
    ``fastmath=False``.  Integer or float32 arguments are converted to
    float64 first.
    """
    ax, ay, az, bx, by, bz = _f(ax), _f(ay), _f(az), _f(bx), _f(by), _f(bz)
    cx, cy, cz, dx, dy, dz = _f(cx), _f(cy), _f(cz), _f(dx), _f(dy), _f(dz)
    adx = ax - dx
    bdx = bx - dx
    cdx = cx - dx
    ady = ay - dy
    bdy = by - dy
    cdy = cy - dy
    adz = az - dz
    bdz = bz - dz
    cdz = cz - dz

    bdxcdy = bdx * cdy
    cdxbdy = cdx * bdy
    cdxady = cdx * ady
    adxcdy = adx * cdy
    adxbdy = adx * bdy
    bdxady = bdx * ady

    det = (adz * (bdxcdy - cdxbdy)
           + bdz * (cdxady - adxcdy)
           + cdz * (adxbdy - bdxady))
    permanent = ((abs(bdxcdy) + abs(cdxbdy)) * abs(adz)
                 + (abs(cdxady) + abs(adxcdy)) * abs(bdz)
                 + (abs(adxbdy) + abs(bdxady)) * abs(cdz))
    if not (abs(det) <= O3DERRBOUND_A * permanent):
        return det
    return _orient3d_adapt(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz,
                           permanent)


# ===========================================================================
# insphere
# ===========================================================================

@njit(refcount=False)
def insphere_fast(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz,
                  ex, ey, ez):
    """Non-robust insphere in plain float64 (same expression as stage A)."""
    aex = ax - ex
    bex = bx - ex
    cex = cx - ex
    dex = dx - ex
    aey = ay - ey
    bey = by - ey
    cey = cy - ey
    dey = dy - ey
    aez = az - ez
    bez = bz - ez
    cez = cz - ez
    dez = dz - ez
    ab = aex * bey - bex * aey
    bc = bex * cey - cex * bey
    cd = cex * dey - dex * cey
    da = dex * aey - aex * dey
    ac = aex * cey - cex * aey
    bd = bex * dey - dex * bey
    abc = aez * bc - bez * ac + cez * ab
    bcd = bez * cd - cez * bd + dez * bc
    cda = cez * da + dez * ac + aez * cd
    dab = dez * ab + aez * bd + bez * da
    alift = aex * aex + aey * aey + aez * aez
    blift = bex * bex + bey * bey + bez * bez
    clift = cex * cex + cey * cey + cez * cez
    dlift = dex * dex + dey * dey + dez * dez
    return (dlift * abc - clift * dab) + (blift * cda - alift * bcd)


@njit
def _insphere_adapt(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz,
                    ex, ey, ez, permanent):
    """Stages B-D of :func:`insphere` (``permanent`` from stage A)."""
    aex = ax - ex
    bex = bx - ex
    cex = cx - ex
    dex = dx - ex
    aey = ay - ey
    bey = by - ey
    cey = cy - ey
    dey = dy - ey
    aez = az - ez
    bez = bz - ez
    cez = cz - ez
    dez = dz - ez

    # Stage B: (dlift*abc - clift*dab) + (blift*cda - alift*bcd) exactly for
    # the rounded differences; the 3x3 minors have at most 24 components,
    # each lifted term 288, the sum 1152.
    ab = np.empty(4, dtype=np.float64)
    bc = np.empty(4, dtype=np.float64)
    cd = np.empty(4, dtype=np.float64)
    da = np.empty(4, dtype=np.float64)
    ac = np.empty(4, dtype=np.float64)
    bd = np.empty(4, dtype=np.float64)
    cross_product_into(aex, aey, bex, bey, ab)
    cross_product_into(bex, bey, cex, cey, bc)
    cross_product_into(cex, cey, dex, dey, cd)
    cross_product_into(dex, dey, aex, aey, da)
    cross_product_into(aex, aey, cex, cey, ac)
    cross_product_into(bex, bey, dex, dey, bd)
    t1 = np.empty(8, dtype=np.float64)
    t2 = np.empty(8, dtype=np.float64)
    t3 = np.empty(8, dtype=np.float64)
    m3 = np.empty(24, dtype=np.float64)
    lifted = np.empty(288, dtype=np.float64)
    s1 = np.empty(576, dtype=np.float64)
    s2 = np.empty(576, dtype=np.float64)
    fin = np.empty(1152, dtype=np.float64)
    # dlift * abc, abc = aez*bc - bez*ac + cez*ab
    t1len = scale_expansion_zeroelim(4, bc, aez, t1)
    t2len = scale_expansion_zeroelim(4, ac, -bez, t2)
    t3len = scale_expansion_zeroelim(4, ab, cez, t3)
    m3len = sum3_into(t1len, t1, t2len, t2, t3len, t3, m3)
    liftedlen = lift3_scale_into(m3len, m3, dex, dey, dez, lifted)
    # - clift * dab, dab = dez*ab + aez*bd + bez*da
    t1len = scale_expansion_zeroelim(4, ab, -dez, t1)
    t2len = scale_expansion_zeroelim(4, bd, -aez, t2)
    t3len = scale_expansion_zeroelim(4, da, -bez, t3)
    m3len = sum3_into(t1len, t1, t2len, t2, t3len, t3, m3)
    s2len = lift3_scale_into(m3len, m3, cex, cey, cez, s2)
    s1len = fast_expansion_sum_zeroelim(liftedlen, lifted, s2len, s2, s1)
    # blift * cda, cda = cez*da + dez*ac + aez*cd
    t1len = scale_expansion_zeroelim(4, da, cez, t1)
    t2len = scale_expansion_zeroelim(4, ac, dez, t2)
    t3len = scale_expansion_zeroelim(4, cd, aez, t3)
    m3len = sum3_into(t1len, t1, t2len, t2, t3len, t3, m3)
    liftedlen = lift3_scale_into(m3len, m3, bex, bey, bez, lifted)
    # - alift * bcd, bcd = bez*cd - cez*bd + dez*bc
    t1len = scale_expansion_zeroelim(4, cd, -bez, t1)
    t2len = scale_expansion_zeroelim(4, bd, cez, t2)
    t3len = scale_expansion_zeroelim(4, bc, -dez, t3)
    m3len = sum3_into(t1len, t1, t2len, t2, t3len, t3, m3)
    s2len = lift3_scale_into(m3len, m3, aex, aey, aez, s2)
    finlen = sum3_into(s1len, s1, liftedlen, lifted, s2len, s2, fin)
    det = estimate(finlen, fin)
    errbound = ISPERRBOUND_B * permanent
    if det >= errbound or -det >= errbound:
        return det

    # Stage C: first-order (product-rule) correction for the tails.
    aextail = two_diff_tail(ax, ex, aex)
    aeytail = two_diff_tail(ay, ey, aey)
    aeztail = two_diff_tail(az, ez, aez)
    bextail = two_diff_tail(bx, ex, bex)
    beytail = two_diff_tail(by, ey, bey)
    beztail = two_diff_tail(bz, ez, bez)
    cextail = two_diff_tail(cx, ex, cex)
    ceytail = two_diff_tail(cy, ey, cey)
    ceztail = two_diff_tail(cz, ez, cez)
    dextail = two_diff_tail(dx, ex, dex)
    deytail = two_diff_tail(dy, ey, dey)
    deztail = two_diff_tail(dz, ez, dez)
    if (aextail == 0.0 and aeytail == 0.0 and aeztail == 0.0
            and bextail == 0.0 and beytail == 0.0 and beztail == 0.0
            and cextail == 0.0 and ceytail == 0.0 and ceztail == 0.0
            and dextail == 0.0 and deytail == 0.0 and deztail == 0.0):
        return det
    errbound = ISPERRBOUND_C * permanent + RESULTERRBOUND * abs(det)
    # float values of the 2x2 minors of the heads ...
    ab3 = aex * bey - bex * aey
    bc3 = bex * cey - cex * bey
    cd3 = cex * dey - dex * cey
    da3 = dex * aey - aex * dey
    ac3 = aex * cey - cex * aey
    bd3 = bex * dey - dex * bey
    # ... and their first-order variations
    abeps = (aex * beytail + bey * aextail) - (aey * bextail + bex * aeytail)
    bceps = (bex * ceytail + cey * bextail) - (bey * cextail + cex * beytail)
    cdeps = (cex * deytail + dey * cextail) - (cey * dextail + dex * ceytail)
    daeps = (dex * aeytail + aey * dextail) - (dey * aextail + aex * deytail)
    aceps = (aex * ceytail + cey * aextail) - (aey * cextail + cex * aeytail)
    bdeps = (bex * deytail + dey * bextail) - (bey * dextail + dex * beytail)
    det += ((((bex * bex + bey * bey + bez * bez)
              * ((cez * daeps + dez * aceps + aez * cdeps)
                 + (ceztail * da3 + deztail * ac3 + aeztail * cd3))
              + (dex * dex + dey * dey + dez * dez)
              * ((aez * bceps - bez * aceps + cez * abeps)
                 + (aeztail * bc3 - beztail * ac3 + ceztail * ab3)))
             - ((aex * aex + aey * aey + aez * aez)
                * ((bez * cdeps - cez * bdeps + dez * bceps)
                   + (beztail * cd3 - ceztail * bd3 + deztail * bc3))
                + (cex * cex + cey * cey + cez * cez)
                * ((dez * abeps + aez * bdeps + bez * daeps)
                   + (deztail * ab3 + aeztail * bd3 + beztail * da3))))
            + 2.0 * ((((bex * bextail + bey * beytail + bez * beztail)
                       * (cez * da3 + dez * ac3 + aez * cd3)
                       + (dex * dextail + dey * deytail + dez * deztail)
                       * (aez * bc3 - bez * ac3 + cez * ab3))
                      - ((aex * aextail + aey * aeytail + aez * aeztail)
                         * (bez * cd3 - cez * bd3 + dez * bc3)
                         + (cex * cextail + cey * ceytail + cez * ceztail)
                         * (dez * ab3 + aez * bd3 + bez * da3)))))
    if det >= errbound or -det >= errbound:
        return det

    # Stage D: exact evaluation.
    return insphere_exact(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz,
                          ex, ey, ez)


@njit(refcount=False)
def insphere(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz, ex, ey, ez):
    """Exact in-sphere test.

    Returns a value with the exact sign of the 4x4 determinant of rows
    ``(pex, pey, pez, pex^2+pey^2+pez^2)`` for p = a, b, c, d (``pex = px - ex``
    etc.): positive if e lies inside the sphere through a, b, c, d when
    ``orient3d(a, b, c, d) > 0``, negative if outside (signs flip when the
    orientation is negative), exactly zero if the five points are
    cospherical.

    Robustness: the sign is exact for all finite inputs as long as the
    intermediate products neither overflow nor underflow (see the module
    docstring for ranges).  It rests on error-free transforms that need
    IEEE-754 round-to-nearest arithmetic executed as written -- no
    reassociation, no fused multiply-add contraction -- hence
    ``fastmath=False``.  Integer or float32 arguments are converted to
    float64 first.
    """
    ax, ay, az, bx, by, bz = _f(ax), _f(ay), _f(az), _f(bx), _f(by), _f(bz)
    cx, cy, cz, dx, dy, dz = _f(cx), _f(cy), _f(cz), _f(dx), _f(dy), _f(dz)
    ex, ey, ez = _f(ex), _f(ey), _f(ez)
    aex = ax - ex
    bex = bx - ex
    cex = cx - ex
    dex = dx - ex
    aey = ay - ey
    bey = by - ey
    cey = cy - ey
    dey = dy - ey
    aez = az - ez
    bez = bz - ez
    cez = cz - ez
    dez = dz - ez

    aexbey = aex * bey
    bexaey = bex * aey
    ab = aexbey - bexaey
    bexcey = bex * cey
    cexbey = cex * bey
    bc = bexcey - cexbey
    cexdey = cex * dey
    dexcey = dex * cey
    cd = cexdey - dexcey
    dexaey = dex * aey
    aexdey = aex * dey
    da = dexaey - aexdey
    aexcey = aex * cey
    cexaey = cex * aey
    ac = aexcey - cexaey
    bexdey = bex * dey
    dexbey = dex * bey
    bd = bexdey - dexbey

    abc = aez * bc - bez * ac + cez * ab
    bcd = bez * cd - cez * bd + dez * bc
    cda = cez * da + dez * ac + aez * cd
    dab = dez * ab + aez * bd + bez * da

    alift = aex * aex + aey * aey + aez * aez
    blift = bex * bex + bey * bey + bez * bez
    clift = cex * cex + cey * cey + cez * cez
    dlift = dex * dex + dey * dey + dez * dez

    det = (dlift * abc - clift * dab) + (blift * cda - alift * bcd)

    aezp = abs(aez)
    bezp = abs(bez)
    cezp = abs(cez)
    dezp = abs(dez)
    abp = abs(aexbey) + abs(bexaey)
    bcp = abs(bexcey) + abs(cexbey)
    cdp = abs(cexdey) + abs(dexcey)
    dap = abs(dexaey) + abs(aexdey)
    acp = abs(aexcey) + abs(cexaey)
    bdp = abs(bexdey) + abs(dexbey)
    permanent = (((cdp * bezp + bdp * cezp + bcp * dezp) * alift
                  + (dap * cezp + acp * dezp + cdp * aezp) * blift)
                 + ((abp * dezp + bdp * aezp + dap * bezp) * clift
                    + (bcp * aezp + acp * bezp + abp * cezp) * dlift))
    if not (abs(det) <= ISPERRBOUND_A * permanent):
        return det
    return _insphere_adapt(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz,
                           ex, ey, ez, permanent)
