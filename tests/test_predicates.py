"""Exact adaptive predicates against exact rational arithmetic.

Every predicate is compared, sign for sign, with the determinant evaluated in
``fractions.Fraction`` on the very float64 inputs, over near-degenerate and
exactly degenerate configurations (where the result must be exactly 0.0),
at scales from tiny to huge.  The error-free transforms are checked through
the compiled functions, so that a compiler reassociating or contracting
(FMA) floating-point operations would be caught.
"""
import inspect
import math
import os
import sys
from fractions import Fraction
from itertools import combinations, permutations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

try:  # run from a source checkout without installing
    import lepp  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), os.pardir, "src"))

from lepp.predicates import (  # noqa: E402
    incircle,
    incircle_fast,
    insphere,
    orient2d,
    orient2d_fast,
    orient3d,
    two_product,
    two_sum,
)
from lepp.predicates import _adaptive, _exact, _expansion  # noqa: E402

SETTINGS = settings(max_examples=300, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.filter_too_much])


# ---------------------------------------------------------------------------
# exact references
# ---------------------------------------------------------------------------

def sgn(x):
    return (x > 0) - (x < 0)


def _det(m):
    n = len(m)
    if n == 2:
        return m[0][0] * m[1][1] - m[0][1] * m[1][0]
    return sum((-1) ** j * m[0][j] * _det([r[:j] + r[j + 1:] for r in m[1:]])
               for j in range(n) if m[0][j])


def ref_orient2d(ax, ay, bx, by, cx, cy):
    ax, ay, bx, by, cx, cy = map(Fraction, (ax, ay, bx, by, cx, cy))
    return (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


def ref_incircle(*c):
    f = [Fraction(x) for x in c]
    dx, dy = f[6], f[7]
    rows = []
    for i in range(3):
        x, y = f[2 * i] - dx, f[2 * i + 1] - dy
        rows.append([x, y, x * x + y * y])
    return _det(rows)


def ref_orient3d(*c):
    f = [Fraction(x) for x in c]
    d = f[9:12]
    return _det([[f[3 * i + k] - d[k] for k in range(3)] for i in range(3)])


def ref_insphere(*c):
    f = [Fraction(x) for x in c]
    e = f[12:15]
    rows = []
    for i in range(4):
        r = [f[3 * i + k] - e[k] for k in range(3)]
        rows.append(r + [r[0] * r[0] + r[1] * r[1] + r[2] * r[2]])
    return _det(rows)


PREDICATES = {
    "orient2d": (orient2d, ref_orient2d, 3, 2),
    "incircle": (incircle, ref_incircle, 4, 2),
    "orient3d": (orient3d, ref_orient3d, 4, 3),
    "insphere": (insphere, ref_insphere, 5, 3),
}

# Largest |scale| (power of ten) keeping all exact intermediate products of
# the predicate clear of overflow and underflow (degree 2, 4, 3, 5).
MAX_EXP10 = {"orient2d": 100, "incircle": 50, "orient3d": 70, "insphere": 40}


def flat(points):
    return [float(c) for p in points for c in p]


def check(name, points):
    """Compare the predicate with the exact sign; return the exact sign."""
    pred, ref, _, _ = PREDICATES[name]
    args = flat(points)
    got = pred(*args)
    want = sgn(ref(*args))
    assert sgn(got) == want, (name, args, got, want)
    if want == 0:
        assert got == 0.0
    return want


def nudge(x, k):
    """``x`` moved by ``k`` ulps."""
    step = math.inf if k > 0 else -math.inf
    for _ in range(abs(k)):
        x = math.nextafter(x, step)
    return x


# ---------------------------------------------------------------------------
# error-free transforms, under the JIT
# ---------------------------------------------------------------------------

def test_constants():
    eps = _expansion.EPSILON
    assert eps == 2.0 ** -53 and 1.0 + eps == 1.0 and 1.0 + 2 * eps > 1.0
    assert _expansion.SPLITTER == 134217729.0
    assert _expansion.CCWERRBOUND_A == (3.0 + 16.0 * eps) * eps
    assert _expansion.ISPERRBOUND_C == (71.0 + 1408.0 * eps) * eps * eps


def test_two_sum_small_addend():
    assert two_sum(1.0, 1e-17) == (1.0, 1e-17)
    assert two_sum(1e-17, 1.0) == (1.0, 1e-17)
    assert _expansion.fast_two_sum(1.0, 1e-17) == (1.0, 1e-17)
    x, y = two_sum(1.0, -(1.0 + 2.0 ** -52))
    assert (x, y) == (-(2.0 ** -52), 0.0)


def test_two_product_known():
    # (1 + 2^-30)^2 = 1 + 2^-29 + 2^-60: the last term is the rounding error
    a = 1.0 + 2.0 ** -30
    assert two_product(a, a) == (1.0 + 2.0 ** -29, 2.0 ** -60)


def _random_doubles(rng, n):
    """Doubles with full random significands over a moderate exponent range."""
    m = rng.uniform(1.0, 2.0, n)
    e = rng.integers(-60, 60, n)
    s = rng.choice([-1.0, 1.0], n)
    return s * np.ldexp(m, e)


def test_eft_exact_random():
    rng = np.random.default_rng(1)
    a = _random_doubles(rng, 3000)
    b = _random_doubles(rng, 3000)
    nonzero = 0
    for x, y in zip(a.tolist(), b.tolist()):
        p, q = two_product(x, y)
        assert p == x * y
        assert Fraction(p) + Fraction(q) == Fraction(x) * Fraction(y)
        nonzero += q != 0.0
        s, t = two_sum(x, y)
        assert s == x + y
        assert Fraction(s) + Fraction(t) == Fraction(x) + Fraction(y)
        d = x - y
        assert Fraction(_expansion.two_diff_tail(x, y, d)) == \
            Fraction(x) - Fraction(y) - Fraction(d)
        hi, lo = _expansion.split(x)
        assert hi + lo == x
        assert abs(hi) < 2.0 ** 27 * 2.0 ** math.frexp(x)[1]
    assert nonzero > 2900          # the error terms are really there


@SETTINGS
@given(st.floats(-1e100, 1e100), st.floats(-1e100, 1e100))
def test_eft_hypothesis(x, y):
    p, q = two_product(x, y)
    if x == 0.0 or y == 0.0 or abs(x * y) > 1e-290:    # no underflow
        assert Fraction(p) + Fraction(q) == Fraction(x) * Fraction(y)
    s, t = two_sum(x, y)
    assert Fraction(s) + Fraction(t) == Fraction(x) + Fraction(y)
    assert (p, q) == two_product.py_func(x, y)
    assert (s, t) == two_sum.py_func(x, y)


def test_jit_matches_py_func():
    """Compiled code and the same code run by the Python interpreter (plain
    IEEE-754 doubles, no contraction) agree bit for bit."""
    rng = np.random.default_rng(2)
    a = _random_doubles(rng, 300).tolist()
    b = _random_doubles(rng, 300).tolist()
    for x, y in zip(a, b):
        assert two_product(x, y) == two_product.py_func(x, y)
        assert two_sum(x, y) == two_sum.py_func(x, y)
        p1, p0 = two_product(x, y)
        q1, q0 = two_product(y, 1.5 * x)
        assert _expansion.two_two_diff(p1, p0, q1, q0) == \
            _expansion.two_two_diff.py_func(p1, p0, q1, q0)
        assert _expansion.split(x) == _expansion.split.py_func(x)
    # the predicates and their adaptive stages, on near-degenerate inputs
    for _ in range(150):
        args = flat(_near_collinear(rng, 1.0, 0.0))
        assert orient2d(*args) == orient2d.py_func(*args)
        detsum = _permanent("orient2d", args)
        assert _adaptive._orient2d_adapt(*args, detsum) == \
            _adaptive._orient2d_adapt.py_func(*args, detsum)
        args = flat(_near_cocircular(rng, 1.0, 0.0))
        assert incircle(*args) == incircle.py_func(*args)
        perm = _permanent("incircle", args)
        assert _adaptive._incircle_adapt(*args, perm) == \
            _adaptive._incircle_adapt.py_func(*args, perm)


def _expansion_from(values):
    """An exact nonoverlapping expansion of the sum of ``values``."""
    h = np.zeros(1, dtype=np.float64)
    hlen = 1
    for v in values:
        out = np.empty(hlen + 1)
        hlen = _expansion.grow_expansion_zeroelim(hlen, h, float(v), out)
        h = out
    return hlen, h


def _value(elen, e):
    return sum((Fraction(float(c)) for c in e[:elen]), Fraction(0))


def _assert_nonoverlapping(elen, e):
    comps = [float(c) for c in e[:elen]]
    nz = [c for c in comps if c != 0.0]
    assert len(nz) == len(comps) or comps == [0.0]
    for lo, hi in zip(nz, nz[1:]):
        assert abs(lo) < abs(hi)
        # the lowest set bit of hi lies above the highest bit of lo
        assert Fraction(hi) / Fraction(math.ulp(abs(lo))) == \
            int(Fraction(hi) / Fraction(math.ulp(abs(lo))))


def test_expansion_arithmetic():
    rng = np.random.default_rng(3)
    for _ in range(300):
        n1, n2 = rng.integers(1, 8, 2)
        v1 = _random_doubles(rng, n1)
        v2 = _random_doubles(rng, n2) * (1 if rng.random() < 0.5 else 1e-20)
        elen, e = _expansion_from(v1)
        flen, f = _expansion_from(v2)
        assert _value(elen, e) == sum(map(Fraction, v1.tolist()), Fraction(0))
        _assert_nonoverlapping(elen, e)
        h = np.empty(elen + flen)
        hlen = _expansion.fast_expansion_sum_zeroelim(elen, e, flen, f, h)
        assert _value(hlen, h) == _value(elen, e) + _value(flen, f)
        _assert_nonoverlapping(hlen, h)
        b = float(_random_doubles(rng, 1)[0])
        g = np.empty(2 * hlen)
        glen = _expansion.scale_expansion_zeroelim(hlen, h, b, g)
        assert _value(glen, g) == _value(hlen, h) * Fraction(b)
        _assert_nonoverlapping(glen, g)
        est = _expansion.estimate(glen, g)
        exact = _value(glen, g)
        assert abs(Fraction(est) - exact) <= abs(exact) * Fraction(2.0 ** -50)
    # cancellation to zero gives the single component 0
    elen, e = _expansion_from([1.0, 1e-30])
    flen, f = _expansion_from([-1.0, -1e-30])
    h = np.empty(4)
    assert _expansion.fast_expansion_sum_zeroelim(elen, e, flen, f, h) == 1
    assert h[0] == 0.0


# ---------------------------------------------------------------------------
# orient2d
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("p, b, c", [
    ((0.5, 0.5), (12.0, 12.0), (24.0, 24.0)),
    ((0.50000000000002531, 0.5000000000000171 + 1117 * 2.0 ** -53),
     (17.300000000000001, 17.300000000000001), (24.00000000000005, 24.0000000000000053)),
    ((0.50000000000002531, 0.5000000000000171 + 1117 * 2.0 ** -53),
     (24.00000000000005, 24.0000000000000053), (17.300000000000001, 17.300000000000001)),
])
def test_orient2d_tiny_grid(p, b, c):
    """The classic experiment: a on a grid of spacing 2^-53 (one ulp) around
    p, against the line through b and c.  The float determinant gets many
    signs wrong here; the exact one must not.  (The grid of the second
    example is moved up by 1117 ulps, to where the line crosses it.)"""
    n = 128 if b[0] == 12.0 else 64
    step = 2.0 ** -53
    wrong_fast = 0
    signs = set()
    for i in range(n):
        ax = p[0] + (i - n // 2) * step
        for j in range(n):
            ay = p[1] + (j - n // 2) * step
            s = check("orient2d", [(ax, ay), b, c])
            signs.add(s)
            wrong_fast += sgn(orient2d_fast(ax, ay, *b, *c)) != s
    assert {-1, 1} <= signs
    if b[0] == 12.0:
        assert 0 in signs      # the diagonal y = x passes through the grid
    assert wrong_fast > 0      # the experiment really is hard


def test_orient2d_exactly_collinear():
    rng = np.random.default_rng(4)
    for _ in range(500):
        x = rng.standard_normal(3) * 10.0 ** rng.integers(-80, 80)
        y0 = float(rng.standard_normal())
        # y = x, y = 2x (exact doubling), y = const, x = const
        for pts in ([(t, t) for t in x], [(t, 2 * t) for t in x],
                    [(t, y0) for t in x], [(y0, t) for t in x]):
            assert orient2d(*flat(pts)) == 0.0
        # integer points a + k (b - a)
        a = rng.integers(-2 ** 20, 2 ** 20, 2)
        d = rng.integers(-2 ** 10, 2 ** 10, 2)
        k = rng.integers(-2 ** 10, 2 ** 10, 2)
        pts = [a, a + k[0] * d, a + k[1] * d]
        s = float(2.0 ** rng.integers(-200, 200))
        assert orient2d(*[c * s for c in flat(pts)]) == 0.0
        assert orient2d(*flat(pts)) == 0.0
    # coincident points
    assert orient2d(0.1, 0.3, 0.1, 0.3, 0.7, -2.0) == 0.0


def test_int_and_float32_arguments_are_coerced():
    """Integers (whose products would overflow int64) and float32 values are
    converted to float64 before any arithmetic."""
    big = 2 ** 40
    assert orient2d(0, 0, big, 0, 0, big) == 2.0 ** 80
    assert orient2d(0, 0, big, big, 2 * big, 2 * big) == 0.0
    f = np.float32(0.1)
    assert orient2d(f, f, 0.3, 0.3, 0.7, 0.7 + 2.0 ** -53) == \
        orient2d(float(f), float(f), 0.3, 0.3, 0.7, 0.7 + 2.0 ** -53)
    assert incircle(0, 0, big, 0, big, big, 0, big) == 0.0
    assert orient3d(0, 0, 0, big, 0, 0, 0, big, 0, 0, 0, -big) == 2.0 ** 120
    assert insphere(0, 0, 0, 4, 0, 0, 0, 4, 0, 0, 0, -4, 4, 4, 0) == 0.0


def _near_collinear(rng, scale, offset):
    p = rng.standard_normal(2) * scale + offset
    q = rng.standard_normal(2) * scale + offset
    t = rng.uniform(-1.0, 2.0)
    r = p + t * (q - p)
    r = [nudge(float(r[0]), int(rng.integers(-3, 4))),
         nudge(float(r[1]), int(rng.integers(-3, 4)))]
    pts = [p, q, r]
    rng.shuffle(pts)
    return pts


@pytest.mark.parametrize("exp10", [-100, -30, -9, -3, 0, 3, 9, 30, 100])
@pytest.mark.parametrize("offset", [0.0, 1e9])
def test_orient2d_near_collinear(exp10, offset):
    rng = np.random.default_rng(1000 + exp10)
    scale = 10.0 ** exp10
    off = offset * scale if abs(exp10) > 9 else offset
    counts = [0, 0, 0]
    for _ in range(250):
        counts[check("orient2d", _near_collinear(rng, scale, off)) + 1] += 1
    if scale > 1e-14 * abs(off):   # else every point rounds to the offset
        assert counts[0] and counts[2]


# ---------------------------------------------------------------------------
# incircle
# ---------------------------------------------------------------------------

def _lattice_circle_points(r2):
    r = int(math.isqrt(r2))
    return [(x, y) for x in range(-r, r + 1) for y in range(-r, r + 1)
            if x * x + y * y == r2]


def test_incircle_exactly_cocircular():
    rng = np.random.default_rng(5)
    circle = _lattice_circle_points(5525)          # 48 lattice points
    assert len(circle) >= 24
    for _ in range(600):
        idx = rng.choice(len(circle), 4, replace=False)
        pts = np.array([circle[i] for i in idx], dtype=np.float64)
        s = float(2.0 ** rng.integers(-40, 40))
        off = float(rng.integers(-1000, 1000)) * s / 8
        assert incircle(*flat(pts * s + off)) == 0.0
        # any four corners of an axis-aligned rectangle, arbitrary floats
        x1, x2, y1, y2 = rng.standard_normal(4) * 10.0 ** rng.integers(-40, 40)
        rect = [(x1, y1), (x2, y1), (x2, y2), (x1, y2)]
        rng.shuffle(rect)
        assert incircle(*flat(rect)) == 0.0
        # the unit-grid square, scaled by tenths (inexact coordinates)
        k = int(rng.integers(-50, 50))
        sq = [(0.1 * k, 0.1 * k), (0.1 * (k + 1), 0.1 * k),
              (0.1 * (k + 1), 0.1 * (k + 1)), (0.1 * k, 0.1 * (k + 1))]
        assert incircle(*flat(sq)) == 0.0
    # three collinear points and any fourth: the circle degenerates but the
    # determinant is exact (and zero when the fourth is on the line too)
    assert incircle(0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0) == 0.0


def _near_cocircular(rng, scale, offset):
    c = rng.standard_normal(2) * scale + offset
    r = scale * rng.uniform(0.1, 10.0)
    th = rng.uniform(0.0, 2.0 * np.pi, 4)
    pts = [[float(c[0] + r * np.cos(t)), float(c[1] + r * np.sin(t))] for t in th]
    k = int(rng.integers(0, 4))
    pts[k] = [nudge(pts[k][0], int(rng.integers(-2, 3))),
              nudge(pts[k][1], int(rng.integers(-2, 3)))]
    return pts


@pytest.mark.parametrize("exp10", [-50, -20, -9, 0, 9, 20, 50])
@pytest.mark.parametrize("offset", [0.0, 1e9])
def test_incircle_near_cocircular(exp10, offset):
    rng = np.random.default_rng(2000 + exp10)
    scale = 10.0 ** exp10
    off = offset * scale if abs(exp10) > 9 else offset
    counts = [0, 0, 0]
    for _ in range(200):
        counts[check("incircle", _near_cocircular(rng, scale, off)) + 1] += 1
    if scale > 1e-14 * abs(off):   # else every point rounds to the offset
        assert counts[0] and counts[2]


@pytest.mark.parametrize("exp10", [-50, -9, 0, 9, 50])
def test_incircle_double_double_stage(exp10):
    """_incircle_dd (between stages A and B) decides only with the exact sign, and it
    decides the Delaunay tests of a regular polygon's vertices (rounded cos/sin:
    nearly cocircular, where stage A never decides), also offset far from the
    origin; exactly cocircular integer points and points nudged by an ulp off a
    circle are left to the exact stages or decided correctly."""
    rng = np.random.default_rng(3000 + exp10)
    scale = 10.0 ** exp10
    decided = {"polygon": 0, "other": 0}
    for i in range(600):
        kind = i % 4
        if kind < 2:
            n = int(rng.integers(5, 300))
            th = 2.0 * np.pi * rng.choice(n, 4, replace=False) / n
            off = (rng.uniform(-1.0, 1.0, 2) * 1e6 * scale) if kind else np.zeros(2)
            pts = [[float(np.cos(t) * scale + off[0]), float(np.sin(t) * scale + off[1])]
                   for t in th]
        elif kind == 2:
            pts = _near_cocircular(rng, scale, 0.0)
        else:
            ring = [(3, 4), (-3, 4), (5, 0), (0, -5), (4, -3), (-4, 3), (0, 5), (-5, 0)]
            pts = [[ring[k][0] * scale, ring[k][1] * scale]
                   for k in rng.choice(len(ring), 4, replace=False)]
        args = flat(pts)
        ax, ay, bx, by, cx, cy, dx, dy = args
        adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
        perm = ((abs(bdx * cdy) + abs(cdx * bdy)) * (adx * adx + ady * ady)
                + (abs(cdx * ady) + abs(adx * cdy)) * (bdx * bdx + bdy * bdy)
                + (abs(adx * bdy) + abs(bdx * ady)) * (cdx * cdx + cdy * cdy))
        ok, v = _adaptive._incircle_dd(*args, perm)
        want = sgn(ref_incircle(*args))
        assert sgn(incircle(*args)) == want
        if ok:
            assert sgn(v) == want, args
            decided["polygon" if kind < 2 else "other"] += 1
        elif kind == 0 and want != 0:
            pytest.fail(f"a regular polygon's test left undecided: {args}")
    assert decided["polygon"] >= 250


def test_incircle_orientation_convention():
    # d inside the circle through counter-clockwise a, b, c
    assert incircle(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.2, 0.2) > 0.0
    assert incircle(0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.2, 0.2) < 0.0
    assert incircle(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 2.0, 2.0) < 0.0
    assert incircle_fast(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.2, 0.2) > 0.0
    assert orient2d(0.0, 0.0, 1.0, 0.0, 0.0, 1.0) > 0.0


# ---------------------------------------------------------------------------
# orient3d
# ---------------------------------------------------------------------------

def test_orient3d_convention():
    a, b, c = (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    assert orient3d(*a, *b, *c, 0.0, 0.0, -1.0) > 0.0       # d below
    assert orient3d(*a, *b, *c, 0.3, 0.2, 1.0) < 0.0        # d above
    assert orient3d(*a, *b, *c, 5.0, -7.0, 0.0) == 0.0


def test_orient3d_exactly_coplanar():
    rng = np.random.default_rng(6)
    for _ in range(600):
        x = rng.standard_normal(4) * 10.0 ** rng.integers(-60, 60)
        y = rng.standard_normal(4) * 10.0 ** rng.integers(-60, 60)
        for pts in (np.c_[x, y, np.zeros(4)], np.c_[x, y, x], np.c_[y, x, 2 * y]):
            assert orient3d(*flat(pts)) == 0.0
        # lattice points on 3x - 2y + 5z = k, scaled by a power of two
        xi = rng.integers(-1000, 1000, 4) * 5
        yi = rng.integers(-1000, 1000, 4) * 5
        k = int(rng.integers(-50, 50)) * 10
        zi = (k - 3 * xi + 2 * yi) // 5
        pts = np.c_[xi, yi, zi].astype(np.float64)
        assert np.all(3 * xi - 2 * yi + 5 * zi == k)
        assert orient3d(*flat(pts * float(2.0 ** rng.integers(-100, 100)))) == 0.0


def _near_coplanar(rng, scale, offset):
    o = rng.standard_normal(3) * scale + offset
    u = rng.standard_normal(3) * scale
    v = rng.standard_normal(3) * scale
    st_ = rng.uniform(-2.0, 2.0, (4, 2))
    pts = [[float(c) for c in o + s * u + t * v] for s, t in st_]
    k = int(rng.integers(0, 4))
    pts[k] = [nudge(c, int(rng.integers(-2, 3))) for c in pts[k]]
    return pts


@pytest.mark.parametrize("exp10", [-70, -20, -9, 0, 9, 20, 70])
@pytest.mark.parametrize("offset", [0.0, 1e9])
def test_orient3d_near_coplanar(exp10, offset):
    rng = np.random.default_rng(3000 + exp10)
    scale = 10.0 ** exp10
    off = offset * scale if abs(exp10) > 9 else offset
    counts = [0, 0, 0]
    for _ in range(200):
        counts[check("orient3d", _near_coplanar(rng, scale, off)) + 1] += 1
    if scale > 1e-14 * abs(off):   # else every point rounds to the offset
        assert counts[0] and counts[2]


# ---------------------------------------------------------------------------
# insphere
# ---------------------------------------------------------------------------

def test_insphere_convention():
    a, b, c, d = (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, -1.0)
    assert orient3d(*a, *b, *c, *d) > 0.0
    assert insphere(*a, *b, *c, *d, 0.25, 0.25, -0.25) > 0.0     # inside
    assert insphere(*a, *b, *c, *d, 3.0, 3.0, 3.0) < 0.0         # outside
    assert insphere(*b, *a, *c, *d, 0.25, 0.25, -0.25) < 0.0     # flipped
    assert insphere(*a, *b, *c, *d, 1.0, 1.0, 0.0) == 0.0        # on sphere


def _lattice_sphere_points(r2):
    r = int(math.isqrt(r2))
    rng_ = range(-r, r + 1)
    return [(x, y, z) for x in rng_ for y in rng_ for z in rng_
            if x * x + y * y + z * z == r2]


def test_insphere_exactly_cospherical():
    rng = np.random.default_rng(7)
    sphere = _lattice_sphere_points(50)
    assert len(sphere) >= 50
    for _ in range(500):
        idx = rng.choice(len(sphere), 5, replace=False)
        pts = np.array([sphere[i] for i in idx], dtype=np.float64)
        s = float(2.0 ** rng.integers(-30, 30))
        assert insphere(*flat(pts * s + s * 0.125)) == 0.0
        # any five corners of an axis-aligned box, arbitrary floats
        lo, hi = rng.standard_normal((2, 3)) * 10.0 ** rng.integers(-30, 30)
        corners = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                   for z in (lo[2], hi[2])]
        idx = rng.choice(8, 5, replace=False)
        assert insphere(*flat([corners[i] for i in idx])) == 0.0


def _near_cospherical(rng, scale, offset):
    c = rng.standard_normal(3) * scale + offset
    r = scale * rng.uniform(0.1, 10.0)
    d = rng.standard_normal((5, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    pts = [[float(v) for v in c + r * u] for u in d]
    k = int(rng.integers(0, 5))
    pts[k] = [nudge(v, int(rng.integers(-2, 3))) for v in pts[k]]
    return pts


@pytest.mark.parametrize("exp10", [-40, -9, 0, 9, 40])
@pytest.mark.parametrize("offset", [0.0, 1e9])
def test_insphere_near_cospherical(exp10, offset):
    rng = np.random.default_rng(4000 + exp10)
    scale = 10.0 ** exp10
    off = offset * scale if abs(exp10) > 9 else offset
    counts = [0, 0, 0]
    for _ in range(200):
        counts[check("insphere", _near_cospherical(rng, scale, off)) + 1] += 1
    if scale > 1e-14 * abs(off):   # else every point rounds to the offset
        assert counts[0] and counts[2]


# ---------------------------------------------------------------------------
# random near-degenerate configurations (hypothesis)
# ---------------------------------------------------------------------------

# coordinates far below the others would take the exact products into the
# subnormal range, where no error-free transform is exact: flush them to 0
coord = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False).map(
    lambda x: 0.0 if abs(x) < 1e-20 else x)
ulps = st.integers(-4, 4)
exponents = st.integers(-9, 9)


def _point(n):
    return st.tuples(*([coord] * n))


@st.composite
def degenerate_config(draw, name):
    """n points, the last a combination of the first ones (so the
    configuration is degenerate up to rounding), nudged by a few ulps, with
    all coordinates scaled by 10**k and offset, then shuffled."""
    _, _, npts, dim = PREDICATES[name]
    base = [np.array(draw(_point(dim))) for _ in range(npts - 1)]
    if name in ("orient2d", "orient3d"):
        w = [draw(st.floats(-2.0, 2.0)) for _ in range(npts - 2)]
        last = base[0] + sum(wi * (p - base[0]) for wi, p in zip(w, base[1:]))
        pts = base + [last]
    else:   # put every point on one circle / sphere
        centre = np.array(draw(_point(dim)))
        radius = draw(st.floats(1e-3, 1e3))
        pts = []
        for _ in range(npts):
            u = np.array(draw(st.tuples(*([st.floats(-1.0, 1.0)] * dim))))
            norm = float(np.linalg.norm(u))
            if norm < 1e-3:
                u, norm = np.eye(dim)[0], 1.0
            pts.append(centre + radius * u / norm)
    scale = 10.0 ** draw(exponents)
    offset = draw(st.sampled_from([0.0, 1e9 * scale, -7.5 * scale]))
    out = []
    for p in pts:
        q = [float(c * scale + offset) for c in p]
        # nudge nonzero coordinates (a nudged zero would be subnormal)
        out.append([nudge(c, draw(ulps)) if c != 0.0 and draw(st.booleans()) else c
                    for c in q])
    perm = draw(st.permutations(range(npts)))
    return [out[i] for i in perm]


@pytest.mark.parametrize("name", sorted(PREDICATES))
def test_hypothesis_near_degenerate(name):
    @SETTINGS
    @given(degenerate_config(name))
    def run(points):
        check(name, points)
    run()


@pytest.mark.parametrize("name", sorted(PREDICATES))
def test_antisymmetry(name):
    """Swapping two points negates each determinant exactly in sign (all
    four are alternating in all their points)."""
    pred, _, npts, dim = PREDICATES[name]
    rng = np.random.default_rng(8)
    gen = {"orient2d": _near_collinear, "incircle": _near_cocircular,
           "orient3d": _near_coplanar, "insphere": _near_cospherical}[name]
    perms = list(permutations(range(npts)))
    for trial in range(40 if npts < 5 else 12):
        pts = [list(map(float, p)) for p in gen(rng, 1.0, 0.0)]
        base = sgn(pred(*flat(pts)))
        for perm in perms:
            # parity of the permutation
            inv = sum(1 for i, j in combinations(range(npts), 2) if perm[i] > perm[j])
            s = sgn(pred(*flat([pts[i] for i in perm])))
            assert s == (base if inv % 2 == 0 else -base), (name, pts, perm)
    assert orient2d(0.0, 0.0, 1.0, 0.0, 0.0, 1.0) == -orient2d(1.0, 0.0, 0.0, 0.0, 0.0, 1.0)


# ---------------------------------------------------------------------------
# the exact stage-D routines on their own, and stage coverage
# ---------------------------------------------------------------------------

def test_exact_routines_random():
    rng = np.random.default_rng(9)
    for _ in range(300):
        p = _random_doubles(rng, 15) * 1e-10
        for f, ref, n in ((_exact.orient3d_exact, ref_orient3d, 12),
                          (_exact.incircle_exact, ref_incircle, 8),
                          (_exact.insphere_exact, ref_insphere, 15)):
            args = p[:n].tolist()
            want = ref(*args)
            got = f(*args)
            assert sgn(got) == sgn(want)
            if want:
                assert abs(Fraction(got) / want - 1) < Fraction(1, 2 ** 48)


def _returns_hit(func, arg_lists):
    """Line numbers of the ``return`` statements of ``func`` (a compiled
    dispatcher) and the subset executed by its pure-Python body."""
    py = func.py_func
    lines, start = inspect.getsourcelines(py)
    returns = {start + i for i, line in enumerate(lines)
               if line.strip().startswith("return")}
    hit = set()
    code = py.__code__

    def tracer(frame, event, arg):
        if frame.f_code is code:
            if event == "line" and frame.f_lineno in returns:
                hit.add(frame.f_lineno)
            return tracer
        return None

    old = sys.gettrace()
    sys.settrace(tracer)
    try:
        for args in arg_lists:
            py(*args)
    finally:
        sys.settrace(old)
    return returns, hit


def _degenerate(name, rng, integer):
    """An exactly degenerate configuration (collinear, cocircular, coplanar,
    cospherical) built so that exactness does not depend on rounding."""
    if integer:
        r = rng.integers(-2 ** 20, 2 ** 20, 6).astype(np.float64)
    else:
        r = rng.standard_normal(6)
    x1, x2, y1, y2, z1, z2 = r.tolist()
    if name == "orient2d":
        return [(x1, 3 * x1), (x2, 3 * x2), (y1, 3 * y1)]
    if name == "incircle":
        return [(x1, y1), (x2, y1), (x2, y2), (x1, y2)]
    if name == "orient3d":
        return [(x1, y1, x1), (x2, y2, x2), (z1, x1, z1), (y2, z2, y2)]
    corners = [(x, y, z) for x in (x1, x2) for y in (y1, y2) for z in (z1, z2)]
    return [corners[i] for i in rng.choice(8, 5, replace=False)]


def _adapt_args(name, rng, n):
    """Inputs for the adaptive routine, cycling through: near-degenerate
    random points and points in general position (stage B exits), exactly degenerate integer points (exact
    differences: the zero-tails exit), exactly degenerate float points with
    inexact differences (stage D), and the same nudged by an ulp (stage C)."""
    gen = {"orient2d": _near_collinear, "incircle": _near_cocircular,
           "orient3d": _near_coplanar, "insphere": _near_cospherical}[name]
    _, _, npts, dim = PREDICATES[name]
    out = []
    for i in range(n):
        kind = i % 5
        if kind == 4:          # general position
            pts = rng.standard_normal((npts, dim))
        elif kind == 0:
            pts = gen(rng, 1.0, 0.0)
        else:
            pts = [list(p) for p in _degenerate(name, rng, kind == 1)]
            if kind == 3:
                pts[0][0] = nudge(pts[0][0], 1)
        out.append(flat(pts))
    return out


@pytest.mark.parametrize("name, adapt", [
    ("orient2d", _adaptive._orient2d_adapt),
    ("incircle", _adaptive._incircle_adapt),
    ("orient3d", _adaptive._orient3d_adapt),
    ("insphere", _adaptive._insphere_adapt),
])
def test_every_stage_reached(name, adapt):
    """Stages B, C (both exits) and D are all exercised, and every result
    of the adaptive routine alone has the exact sign.  The stage-A
    permanent is recomputed here from the absolute values of the terms."""
    rng = np.random.default_rng(10)
    arg_lists = []
    pred, ref, _, _ = PREDICATES[name]
    for args in _adapt_args(name, rng, 120):
        args = args + [_permanent(name, args)]
        arg_lists.append(args)
        assert sgn(adapt(*args)) == sgn(ref(*args[:-1]))
    returns, hit = _returns_hit(adapt, arg_lists)
    assert hit == returns, sorted(returns - hit)


def _permanent(name, c):
    """The stage-A permanent, evaluated like the predicates do."""
    if name == "orient2d":
        ax, ay, bx, by, cx, cy = c
        return abs((ax - cx) * (by - cy)) + abs((ay - cy) * (bx - cx))
    if name == "incircle":
        ax, ay, bx, by, cx, cy, dx, dy = c
        adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
        return ((abs(bdx * cdy) + abs(cdx * bdy)) * (adx * adx + ady * ady)
                + (abs(cdx * ady) + abs(adx * cdy)) * (bdx * bdx + bdy * bdy)
                + (abs(adx * bdy) + abs(bdx * ady)) * (cdx * cdx + cdy * cdy))
    if name == "orient3d":
        a, b, cc, d = (np.array(c[i:i + 3]) for i in range(0, 12, 3))
        u, v, w = a - d, b - d, cc - d
        return ((abs(v[0] * w[1]) + abs(w[0] * v[1])) * abs(u[2])
                + (abs(w[0] * u[1]) + abs(u[0] * w[1])) * abs(v[2])
                + (abs(u[0] * v[1]) + abs(v[0] * u[1])) * abs(w[2]))
    a, b, cc, d = (np.array(c[i:i + 3]) - np.array(c[12:15]) for i in range(0, 12, 3))

    def p2(u, v):
        return abs(u[0] * v[1]) + abs(v[0] * u[1])

    def lift(u):
        return u[0] * u[0] + u[1] * u[1] + u[2] * u[2]

    az, bz, cz, dz = abs(a[2]), abs(b[2]), abs(cc[2]), abs(d[2])
    ab, bc, cd, da, ac, bd = p2(a, b), p2(b, cc), p2(cc, d), p2(d, a), p2(a, cc), p2(b, d)
    return float(((cd * bz + bd * cz + bc * dz) * lift(a)
                  + (da * cz + ac * dz + cd * az) * lift(b))
                 + ((ab * dz + bd * az + da * bz) * lift(cc)
                    + (bc * az + ac * bz + ab * cz) * lift(d)))
