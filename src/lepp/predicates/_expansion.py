"""Error-free transforms and floating-point expansion arithmetic.

This module implements the building blocks of J. R. Shewchuk, *Adaptive
Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates*,
Discrete & Computational Geometry 18 (1997), written afresh from the
algorithms described there.

An *expansion* is a sum ``e[0] + e[1] + ... + e[n-1]`` of float64 components
that are sorted by increasing magnitude and *nonoverlapping* (the lowest set
bit of each component lies above the highest set bit of the previous one).
Its value is therefore exact, its sign is the sign of its largest (last)
nonzero component, and that component alone approximates the value to
within one rounding.

Everything here assumes IEEE-754 binary64 arithmetic with round-to-nearest
(ties to even), and that no operation overflows or underflows.  The
transforms are *error-free* only if every ``+``, ``-`` and ``*`` is executed
exactly as written: a compiler that reassociates floating-point expressions
(``(a + b) - a`` -> ``b``) or contracts a multiply and an add into one fused
multiply-add silently turns the computed error terms into zero or garbage.
That is why :func:`lepp._jit.njit` keeps numba's ``fastmath`` off (LLVM then
neither reassociates nor contracts); the test-suite checks that the compiled
transforms are still exact.

Expansions are held in caller-provided float64 arrays; routines that produce
an expansion write it to an output array and return its length.  The output
array must be long enough for the worst case stated in each docstring (no
bounds checks are made in compiled code), and must not be one of the inputs.
"""
from lepp._jit import njit

SIG_2F_2F = "UniTuple(float64, 2)(float64, float64)"

# ---------------------------------------------------------------------------
# Constants.  ``EPSILON`` is half an ulp of 1.0 (the relative rounding error
# of round-to-nearest); ``SPLITTER`` splits a 53-bit significand into two
# 26-bit halves.  The error-bound coefficients are those derived in the paper
# for the evaluation orders used in ``_adaptive.py`` (A: floating-point
# filter, B: exact products of rounded differences, C: first-order
# correction for the rounding of the differences).
# ---------------------------------------------------------------------------
EPSILON = 2.0 ** -53
SPLITTER = 2.0 ** 27 + 1.0

RESULTERRBOUND = (3.0 + 8.0 * EPSILON) * EPSILON
CCWERRBOUND_A = (3.0 + 16.0 * EPSILON) * EPSILON
CCWERRBOUND_B = (2.0 + 12.0 * EPSILON) * EPSILON
CCWERRBOUND_C = (9.0 + 64.0 * EPSILON) * EPSILON * EPSILON
O3DERRBOUND_A = (7.0 + 56.0 * EPSILON) * EPSILON
O3DERRBOUND_B = (3.0 + 28.0 * EPSILON) * EPSILON
O3DERRBOUND_C = (26.0 + 288.0 * EPSILON) * EPSILON * EPSILON
ICCERRBOUND_A = (10.0 + 96.0 * EPSILON) * EPSILON
ICCERRBOUND_B = (4.0 + 48.0 * EPSILON) * EPSILON
ICCERRBOUND_C = (44.0 + 576.0 * EPSILON) * EPSILON * EPSILON
ISPERRBOUND_A = (16.0 + 224.0 * EPSILON) * EPSILON
ISPERRBOUND_B = (5.0 + 72.0 * EPSILON) * EPSILON
ISPERRBOUND_C = (71.0 + 1408.0 * EPSILON) * EPSILON * EPSILON


# ---------------------------------------------------------------------------
# Error-free transforms of two doubles.
# ---------------------------------------------------------------------------

@njit(SIG_2F_2F, refcount=False)
def fast_two_sum(a, b):
    """Fast-Two-Sum: ``(x, y)`` with ``x = fl(a + b)`` and ``x + y == a + b``.

    Requires ``|a| >= |b|`` (or ``a == 0``).  Three flops.  Exact under
    round-to-nearest; meaningless if the compiler reassociates.
    """
    x = a + b
    b_virtual = x - a
    y = b - b_virtual
    return x, y


@njit(SIG_2F_2F, refcount=False)
def two_sum(a, b):
    """Two-Sum (Knuth): ``(x, y)`` with ``x = fl(a + b)`` and ``x + y == a + b``.

    No precondition on the magnitudes.  Six flops.  ``y`` is the exact
    rounding error of the addition; it is zero when the sum is exact.
    Algebraically ``y`` is 0: a compiler allowed to reassociate (fastmath)
    would simplify it away, which is why fastmath must stay off.
    """
    x = a + b
    b_virtual = x - a
    a_virtual = x - b_virtual
    b_roundoff = b - b_virtual
    a_roundoff = a - a_virtual
    y = a_roundoff + b_roundoff
    return x, y


@njit("float64(float64, float64, float64)", refcount=False)
def two_diff_tail(a, b, x):
    """The rounding error ``(a - b) - x`` of ``x = fl(a - b)``, exactly.

    ``x`` must be the value computed as ``a - b`` in float64.
    """
    nb = -b
    b_virtual = x - a
    a_virtual = x - b_virtual
    b_roundoff = nb - b_virtual
    a_roundoff = a - a_virtual
    return a_roundoff + b_roundoff


@njit("UniTuple(float64, 2)(float64)", refcount=False)
def split(a):
    """Split (Dekker): ``(hi, lo)`` with ``hi + lo == a``, each half fitting
    in 26 bits of significand (the sign of ``lo`` carries the 27th bit), so
    that products of halves are exact.  Overflows for ``|a|`` > ~2**996.
    Relies on ``c - (c - a)`` being evaluated as written (no reassociation).
    """
    c = SPLITTER * a
    a_big = c - a
    hi = c - a_big
    lo = a - hi
    return hi, lo


@njit(SIG_2F_2F, refcount=False)
def two_product(a, b):
    """Two-Product (Dekker/Veltkamp): ``(x, y)`` with ``x = fl(a * b)`` and
    ``x + y == a * b`` exactly (barring underflow/overflow).

    Computed from the split halves of both factors; a fused multiply-add
    would give ``y`` in one instruction, but contraction is exactly what must
    *not* happen to the expressions below, so none is used.
    """
    x = a * b
    a_hi, a_lo = split(a)
    b_hi, b_lo = split(b)
    err1 = x - a_hi * b_hi
    err2 = err1 - a_lo * b_hi
    err3 = err2 - a_hi * b_lo
    y = a_lo * b_lo - err3
    return x, y


@njit("UniTuple(float64, 2)(float64, float64, float64, float64)", refcount=False)
def two_product_presplit(a, b, b_hi, b_lo):
    """Two-Product where ``b`` has already been split into ``(b_hi, b_lo)``."""
    x = a * b
    a_hi, a_lo = split(a)
    err1 = x - a_hi * b_hi
    err2 = err1 - a_lo * b_hi
    err3 = err2 - a_hi * b_lo
    y = a_lo * b_lo - err3
    return x, y


@njit("UniTuple(float64, 4)(float64, float64, float64, float64)", refcount=False)
def two_two_diff(a1, a0, b1, b0):
    """``(a1 + a0) - (b1 + b0)`` as a 4-component expansion ``(x0, x1, x2, x3)``
    (increasing magnitude, possibly with zero components).

    The inputs are 2-component expansions (``a0``, ``b0`` the small parts),
    e.g. the outputs of :func:`two_product`.  This is Expansion-Sum
    (two successive Grow-Expansions) unrolled for these sizes: subtracting
    ``b0`` from ``(a0, a1)`` gives ``(x0, m, j)``; subtracting ``b1`` then only
    needs to touch the upper components ``(m, j)``.
    """
    i, x0 = two_sum(a0, -b0)
    j, m = two_sum(a1, i)
    i, x1 = two_sum(m, -b1)
    x3, x2 = two_sum(j, i)
    return x0, x1, x2, x3


@njit("intp(float64, float64, float64, float64, float64[::1])", refcount=False)
def two_two_diff_into(a1, a0, b1, b0, h):
    """:func:`two_two_diff` written into ``h[0:4]``; returns 4."""
    x0, x1, x2, x3 = two_two_diff(a1, a0, b1, b0)
    h[0] = x0
    h[1] = x1
    h[2] = x2
    h[3] = x3
    return 4


@njit("intp(float64, float64, float64, float64, float64[::1])", refcount=False)
def cross_product_into(ax, ay, bx, by, h):
    """``ax * by - bx * ay`` exactly, as a 4-component expansion in ``h[0:4]``.

    The 2x2 minor is the basic block of every determinant here.  Returns 4.
    """
    p1, p0 = two_product(ax, by)
    q1, q0 = two_product(bx, ay)
    return two_two_diff_into(p1, p0, q1, q0, h)


# ---------------------------------------------------------------------------
# Expansion arithmetic.
# ---------------------------------------------------------------------------

@njit(refcount=False)
def grow_expansion_zeroelim(elen, e, b, h):
    """Grow-Expansion: ``h = e + b`` for an expansion ``e`` and a double ``b``.

    ``b`` is carried up through the components with Two-Sum; each rounding
    error left behind is an output component.  Zero components are dropped
    (an all-zero result is the single component 0).  ``h`` needs room for
    ``elen + 1`` components; returns the length of ``h``.
    """
    q = b
    hindex = 0
    for i in range(elen):
        q, hh = two_sum(q, e[i])
        if hh != 0.0:
            h[hindex] = hh
            hindex += 1
    if q != 0.0 or hindex == 0:
        h[hindex] = q
        hindex += 1
    return hindex


@njit("intp(intp, float64[::1], intp, float64[::1], float64[::1])", refcount=False)
def fast_expansion_sum_zeroelim(elen, e, flen, f, h):
    """Fast-Expansion-Sum with zero elimination: ``h = e + f``.

    The components of ``e`` and ``f`` are merged by increasing magnitude and
    summed with one running Two-Sum chain (Fast-Two-Sum for the first step,
    where the order of magnitudes is known).  Correct for nonoverlapping
    (strongly nonoverlapping, as produced by every routine here) inputs
    under round-to-nearest-even.  ``elen`` and ``flen`` must be >= 1;
    ``h`` needs room for ``elen + flen`` components; returns the length of
    ``h`` (zero components dropped, at least one component).
    """
    eindex = 0
    findex = 0
    enow = e[0]
    fnow = f[0]
    # Take the component of smaller magnitude first.
    if (fnow > enow) == (fnow > -enow):
        q = enow
        eindex += 1
    else:
        q = fnow
        findex += 1
    hindex = 0
    if eindex < elen and findex < flen:
        enow = e[eindex]
        fnow = f[findex]
        if (fnow > enow) == (fnow > -enow):
            q, hh = fast_two_sum(enow, q)
            eindex += 1
        else:
            q, hh = fast_two_sum(fnow, q)
            findex += 1
        if hh != 0.0:
            h[hindex] = hh
            hindex += 1
        while eindex < elen and findex < flen:
            enow = e[eindex]
            fnow = f[findex]
            if (fnow > enow) == (fnow > -enow):
                q, hh = two_sum(q, enow)
                eindex += 1
            else:
                q, hh = two_sum(q, fnow)
                findex += 1
            if hh != 0.0:
                h[hindex] = hh
                hindex += 1
    while eindex < elen:
        q, hh = two_sum(q, e[eindex])
        eindex += 1
        if hh != 0.0:
            h[hindex] = hh
            hindex += 1
    while findex < flen:
        q, hh = two_sum(q, f[findex])
        findex += 1
        if hh != 0.0:
            h[hindex] = hh
            hindex += 1
    if q != 0.0 or hindex == 0:
        h[hindex] = q
        hindex += 1
    return hindex


@njit("intp(intp, float64[::1], float64, float64[::1])", refcount=False)
def scale_expansion_zeroelim(elen, e, b, h):
    """Scale-Expansion with zero elimination: ``h = b * e`` exactly.

    Each component is multiplied with Two-Product (``b`` split once) and the
    partial products are accumulated with Two-Sum / Fast-Two-Sum.  ``elen``
    must be >= 1; ``h`` needs room for ``2 * elen`` components; returns the
    length of ``h``.
    """
    b_hi, b_lo = split(b)
    q, hh = two_product_presplit(e[0], b, b_hi, b_lo)
    hindex = 0
    if hh != 0.0:
        h[hindex] = hh
        hindex += 1
    for i in range(1, elen):
        p1, p0 = two_product_presplit(e[i], b, b_hi, b_lo)
        s, hh = two_sum(q, p0)
        if hh != 0.0:
            h[hindex] = hh
            hindex += 1
        q, hh = fast_two_sum(p1, s)
        if hh != 0.0:
            h[hindex] = hh
            hindex += 1
    if q != 0.0 or hindex == 0:
        h[hindex] = q
        hindex += 1
    return hindex


@njit("float64(intp, float64[::1])", refcount=False)
def estimate(elen, e):
    """Approximate value of an expansion: the float sum of its components
    (smallest first).  Its error is less than one ulp of the value for a
    nonoverlapping expansion -- used only for the error-bound tests."""
    q = e[0]
    for i in range(1, elen):
        q += e[i]
    return q


@njit("float64(intp, float64[::1])", refcount=False)
def sign_safe_value(elen, e):
    """The value of a (zero-eliminated, nonoverlapping) expansion as one
    double, with the exact sign.

    The sign of an expansion is that of its largest component, but that
    component alone may be off by up to a factor of two (the lower ones may
    add up to almost its last bit).  The float sum of all components is
    accurate to a few ulps, yet its sign could in principle be lost to
    rounding; it is returned when its sign agrees, the largest component
    otherwise.
    """
    top = e[elen - 1]
    est = estimate(elen, e)
    if (est > 0.0 and top > 0.0) or (est < 0.0 and top < 0.0):
        return est
    return top
