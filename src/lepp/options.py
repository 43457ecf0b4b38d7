"""Validation of what lepp.triangulate is given: the input arrays, the options, and the
input range of the exact predicates (with the power-of-two rescaling that keeps every
input of the documented range meshable).

Nothing here touches the engine; mesh2d.py and refine2d.py import from it.
"""
import math

import numpy as np

from .errors import InputError

VARIANTS = ("ordered", "non-ordered", "all-triangles")
POINTS = ("midpoint", "centroid", "offcenter")
CRITERIA = ("angle", "aspect")
PAPER_ANGLE = 30.0         # the paper's range of min_angle: expected to finish
MAX_ANGLE = 34.0           # above this the algorithms are not expected to terminate
# the effective defaults of the options that triangulate() takes as None
DEFAULTS = {"variant": "ordered", "point": "midpoint", "criterion": "angle",
            "max_vertices": None, "max_triangles": None, "trace": False,
            "progress": False, "callback": None, "cleanup": True}
# options that only steer the refinement: rejected when no criterion asks for one
# (cleanup: the vertex-removal pass after refinement, lepp.tri.thin; False is the
# paper's algorithms alone)
REFINEMENT_ONLY = ("variant", "point", "criterion", "max_vertices", "max_triangles",
                   "trace", "progress", "callback", "cleanup")
_OFF_OK = ("trace", "progress", "cleanup")   # False asks for nothing: accepted anyway
_REFINEMENT_SET = frozenset(REFINEMENT_ONLY)
_MIN = np.minimum.reduce
_MAX = np.maximum.reduce


# --------------------------------------------------------------------------- validation
def point_array(values, dim, name="vertices"):
    """`values` as a float64 (n, dim) array of finite numbers, or InputError naming what
    is wrong (the shared first check of 2D and 3D input)."""
    try:
        xy = np.array(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an (n, {dim}) array of numbers: {exc}") from None
    if xy.ndim != 2 or xy.shape[1] != dim:
        raise InputError(f"{name} must have shape (n, {dim}), got {xy.shape}")
    if not np.isfinite(xy).all():
        bad = np.flatnonzero(~np.isfinite(xy).all(axis=1))
        raise InputError(f"{name} {few(bad)} are not finite (NaN or inf)", bad.tolist())
    return xy


def _as_points(vertices):
    xy = point_array(vertices, 2)
    if len(xy) < 3:
        raise InputError(f"need at least 3 distinct vertices, got {len(xy)} vertices")
    return xy


def _as_segments(segments, n):
    if segments is None:
        return np.zeros((0, 2), np.int64)
    try:
        raw = np.array(segments)
    except (TypeError, ValueError) as exc:
        raise InputError(f"segments must be an (s, 2) array of vertex indices: {exc}") from None
    if raw.size == 0:
        return np.zeros((0, 2), np.int64)
    if raw.ndim != 2 or raw.shape[1] != 2:
        raise InputError(f"segments must have shape (s, 2), got {raw.shape}")
    if raw.dtype.kind not in "iu":
        if not np.issubdtype(raw.dtype, np.number) or not np.all(np.isfinite(raw)) or \
                np.any(raw != np.round(raw)):
            raise InputError("segments must hold integer vertex indices")
    seg = raw.astype(np.int64)
    if _MIN(seg, axis=None) < 0 or _MAX(seg, axis=None) >= n:
        bad = np.flatnonzero(((seg < 0) | (seg >= n)).any(axis=1))
        raise InputError(f"segments {few(bad)} refer to vertices outside 0..{n - 1}", bad)
    return seg


def _parse_holes(holes):
    """Split `holes` into seed points (h, 2) and rings (list of (k, 2) arrays)."""
    if holes is None:
        return np.zeros((0, 2)), []
    if isinstance(holes, np.ndarray) and holes.dtype != object and holes.ndim == 2:
        arr = holes.astype(np.float64)
        if arr.size == 0:
            return np.zeros((0, 2)), []
        if arr.shape[1] != 2:
            raise InputError(f"holes must be (h, 2) seed points, got shape {arr.shape}")
        bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
        if bad.size:
            raise InputError(f"holes {few(bad)} are not finite", bad)
        return arr, []
    seeds, rings = [], []
    for i, h in enumerate(holes):
        try:
            a = np.array(h, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"hole {i} is neither a point (x, y) nor a ring of points") from None
        if not np.all(np.isfinite(a)):
            raise InputError(f"hole {i} is not finite", [i])
        if a.shape == (2,):
            seeds.append(a)
        elif a.ndim == 2 and a.shape[1] == 2 and a.shape[0] >= 3:
            if np.all(a[0] == a[-1]):
                a = a[:-1]
            rings.append(a)
        else:
            raise InputError(f"hole {i} has shape {a.shape}: give a seed point (x, y) or a "
                             "ring of at least 3 points")
    return (np.array(seeds).reshape(-1, 2), rings)


def few(idx, k=8):
    """The first k of the indices idx, as text ("3, 5, 9, ...")."""
    idx = list(np.asarray(idx).ravel()[:k + 1])
    s = ", ".join(str(int(i)) for i in idx[:k])
    return s + (", ..." if len(idx) > k else "")


# --------------------------------------------------------------------------- options
def _number(name, value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite, got {value!r}")
    return v


def check_options(min_angle, max_area, variant, point, criterion, max_vertices,
                  max_triangles, max_aspect, size=None):
    """Raise InputError on an option that is not understood (before any work)."""
    if variant not in VARIANTS:
        raise InputError(f"variant must be one of {sorted(VARIANTS)}, got {variant!r}")
    if point not in POINTS:
        raise InputError(f"point must be one of {sorted(POINTS)}, got {point!r}")
    if criterion not in CRITERIA:
        raise InputError(f"criterion must be one of {sorted(CRITERIA)}, got {criterion!r}")
    if min_angle is not None:
        e = _number("min_angle", min_angle)
        if not (0.0 < e <= MAX_ANGLE):
            raise InputError(f"min_angle must be in (0, {MAX_ANGLE:g}] degrees (<= "
                             f"{PAPER_ANGLE:g}: the paper's range; ({PAPER_ANGLE:g}, "
                             f"{MAX_ANGLE:g}]: allowed, may stop incomplete), got {min_angle}")
    if max_area is not None:
        a = _number("max_area", max_area)
        if not (a > 0.0 and math.isfinite(a)):
            raise InputError(f"max_area must be a positive number, got {max_area}")
    if max_aspect is not None and not (_number("max_aspect", max_aspect) >=
                                       4.0 / math.sqrt(3.0)):
        raise InputError(f"max_aspect must be at least 4/sqrt(3) = 2.309 (the ratio of the "
                         f"30-60-90 triangle that longest-edge bisection makes; a smaller "
                         f"bound cannot be met), got {max_aspect}")
    for name, val in (("max_vertices", max_vertices), ("max_triangles", max_triangles)):
        if val is not None:
            v = _number(name, val)
            if int(v) != v or v < 1:
                raise InputError(f"{name} must be a positive integer, got {val!r}")
    if size is not None and not callable(size):
        raise InputError(f"size must be a callable size(x, y) -> edge length, got {size!r}")


def regional_areas(regions):
    """Whether `regions` carries a regional area bound: a fourth column with a positive
    finite value in some row (a row without a bound has 0, a negative number or inf)."""
    if regions is None:
        return False
    try:
        r = np.array(regions, dtype=np.float64)
    except (TypeError, ValueError):
        return False  # build_cdt names the problem
    if r.ndim != 2 or r.shape[1] != 4 or not len(r):
        return False
    a = r[:, 3]
    return bool(np.any(np.isfinite(a) & (a > 0)))


def resolve_options(*, min_angle, max_area, size, max_aspect, regions, **given):
    """Check the options of triangulate() and return (refine, opts).

    `given` holds the refinement-only options (REFINEMENT_ONLY) as passed, None for
    "not given".  Without a criterion (min_angle, max_aspect, max_area, size, or a
    regional area bound) they would do nothing: any of them given with a value that
    asks for something is an InputError naming them.  ``trace=False`` and
    ``progress=False`` and ``cleanup=False`` ask for nothing and are accepted.  `opts` maps every
    refinement-only option to its effective value (DEFAULTS for those not given)."""
    unknown = given.keys() - _REFINEMENT_SET
    if unknown:  # a programming error in the caller, not bad input
        raise TypeError(f"unknown options {sorted(unknown)}")
    refine = (min_angle is not None or max_area is not None or size is not None
              or max_aspect is not None or regional_areas(regions))
    if not refine:
        ignored = [k for k in REFINEMENT_ONLY if given.get(k) is not None
                   and not (k in _OFF_OK and given[k] is False)]
        if ignored:
            raise InputError(
                f"{', '.join(ignored)} {'does' if len(ignored) == 1 else 'do'} nothing "
                "without a refinement criterion (min_angle, max_aspect, max_area, size or "
                "a regional area bound): the result would be the constrained Delaunay "
                "triangulation either way; give a criterion, or drop "
                f"{'it' if len(ignored) == 1 else 'them'}", ignored)
    opts = {k: (DEFAULTS[k] if given.get(k) is None else given[k]) for k in REFINEMENT_ONLY}
    check_options(min_angle, max_area, opts["variant"], opts["point"], opts["criterion"],
                  opts["max_vertices"], opts["max_triangles"], max_aspect, size)
    if not isinstance(opts["cleanup"], (bool, np.bool_)):
        raise InputError(f"cleanup must be True or False, got {opts['cleanup']!r}")
    if opts["callback"] is not None and not callable(opts["callback"]):
        raise InputError(f"callback must be callable, got {opts['callback']!r}")
    return refine, opts


# --------------------------------------------------------------------------- input range
# Why these numbers (the derivation is in triangulate's docstring, "Input range"):
# every predicate value and every product the exact stages form is a polynomial of degree
# <= 4 in the coordinates (incircle's exact stage multiplies four raw coordinates).  If all
# coordinates are integer multiples of q = 2^-PREDICATE_BITS (in units where the extent
# is in [1, 2)), every such product is a multiple of q^4 = 2^-1020, so it is zero or a
# normal double: no product underflows, and Shewchuk's error analysis (which assumes
# none does) holds.  Nothing overflows: a coordinate is at most 2^54 times the extent
# (two distinct doubles differ by at least an ulp of the larger), so a product of four is
# below 2^220.  The input must leave room for the refinement: a midpoint has one more bit
# than its ends (a centroid of four two), so the input is held to 2^-RANGE_BITS, which
# leaves PREDICATE_BITS - RANGE_BITS = 83 bits for inserted points; after meshing
# triangulate checks that every vertex still is a multiple of 2^-PREDICATE_BITS.
PREDICATE_BITS = 255       # every vertex of the mesh: a multiple of 2^-255 of the extent
RANGE_BITS = 172           # every input coordinate: a multiple of 2^-172 of the extent
EXTENT_BITS = RANGE_BITS - 52   # sufficient: nonzero |coordinate| >= 2^-120 of the extent
SEED_BITS = 500            # hole and region seeds (orient2d only, degree 2: 2 * 500 <= 1020)


def low_bit_exponent(a):
    """For each float: the exponent of its lowest set bit (a = odd * 2^result), exactly;
    int64, a huge value for 0."""
    a = np.asarray(a, np.float64)
    m, e = np.frexp(a)
    mi = np.abs(m * 2.0 ** 53).astype(np.int64)      # the 53-bit significand, exactly
    low = (mi & -mi).astype(np.float64)              # its lowest set bit, a power of two
    out = e.astype(np.int64) - 53 + (np.frexp(low)[1].astype(np.int64) - 1)
    return np.where(a != 0.0, out, np.int64(1) << 40)


def _fine(a, s, bits):
    """Mask of the rows of `a` (k, 2) with a coordinate that is not a multiple of
    2^-bits once scaled by 2^s.  Only coordinates below 2^(53 - bits) can fail, so only
    those are looked at (a cheap test for the large inputs)."""
    if not len(a):
        return np.zeros(0, bool)
    lim = math.ldexp(1.0, 53 - bits - s) if 53 - bits - s > -1100 else 0.0
    absa = np.abs(a)
    below = absa < lim
    # the common case in two counts: every coordinate below lim is a zero
    if np.count_nonzero(below) == np.count_nonzero(a == 0.0):
        return np.zeros(len(a), bool)
    cand = below & (a != 0.0)
    rows = np.flatnonzero(cand.any(axis=1))
    lb = low_bit_exponent(a[rows]) + s
    bad = np.zeros(len(a), bool)
    bad[rows[(lb < -bits).any(axis=1)]] = True
    return bad


def input_scale(xy, rings=()):
    """The power of two 2^s that brings the extent of the input (vertices and hole-ring
    points) into [1, 2), after checking that the input lies in the range of the exact
    predicates.  Raises InputError naming the vertices outside the range.

    The extent is max(x range, y range), computed without overflow (the coordinates are
    first scaled by 2^-e, e the exponent of the largest |coordinate|).  Scaling by a
    power of two is exact (no bit is lost, no predicate changes sign) as long as nothing
    under- or overflows, which the range guarantees."""
    allp = np.vstack([xy] + [np.asarray(r, np.float64) for r in rings]) if rings else xy
    lo = tuple(_MIN(allp, axis=0).tolist())   # the ufunc reductions: cheaper than
    hi = tuple(_MAX(allp, axis=0).tolist())   # ndarray.min/max on small inputs
    big = max(abs(lo[0]), abs(lo[1]), abs(hi[0]), abs(hi[1]))
    if big == 0.0:
        raise InputError("all vertices coincide: nothing to triangulate")
    emax = math.frexp(big)[1]
    # the ranges of the coordinates scaled by 2^-emax (|.| < 1: no overflow)
    xr = math.ldexp(float(hi[0]), -emax) - math.ldexp(float(lo[0]), -emax)
    yr = math.ldexp(float(hi[1]), -emax) - math.ldexp(float(lo[1]), -emax)
    ext = max(xr, yr)
    if ext == 0.0:
        raise InputError("all vertices coincide: nothing to triangulate")
    s = 1 - math.frexp(ext)[1] - emax                 # ext * 2^(emax + s) in [1, 2)
    extent = math.ldexp(ext, emax) if emax < 1024 else math.inf
    bad = _fine(xy, s, RANGE_BITS)
    if bad.any():
        rows = np.flatnonzero(bad)
        i = int(rows[0])
        raise InputError(
            f"vertices {few(rows)} lie too close to other vertices or to the coordinate "
            f"axes for the extent ({extent:.3g}) of the input: e.g. vertex {i} at "
            f"({xy[i, 0]:.17g}, {xy[i, 1]:.17g}).  " + range_text(), rows)
    for j, r in enumerate(rings):
        bad = _fine(np.asarray(r, np.float64), s, RANGE_BITS)
        if bad.any():
            raise InputError(f"hole ring {j} has points {few(np.flatnonzero(bad))} too "
                             f"close to other vertices or to the coordinate axes for the "
                             f"extent ({extent:.3g}) of the input.  " + range_text(), [j])
    if xr == 0.0 or yr == 0.0:  # on one horizontal or vertical line
        k = len(np.unique(allp, axis=0))
        if k < 3:
            raise InputError(f"need at least 3 distinct vertices, got {k}")
        raise InputError("all vertices are collinear: nothing to triangulate")
    return s


def range_text():
    """The input range, in words (used by error messages and the docstring)."""
    return (f"lepp meshes exactly when, with the coordinates scaled by a power of two so "
            f"that the extent max(x range, y range) is in [1, 2), every coordinate is a "
            f"multiple of 2^-{RANGE_BITS}; it always is when every nonzero coordinate "
            f"(as given: the exact predicates also work with the raw coordinates) is at "
            f"least 2^-{EXTENT_BITS} = {math.ldexp(1.0, -EXTENT_BITS):.2g} times the "
            f"extent; every nonzero coordinate difference is then at least 2^-{RANGE_BITS} "
            f"= {math.ldexp(1.0, -RANGE_BITS):.2g} in the scaled units.  "
            "Finer input makes the exact predicates' products of four coordinate "
            "differences underflow; move, merge or snap these vertices, or mesh the small "
            "feature as a separate, smaller input")


def check_seeds(pts, s, what):
    """Hole or region seeds (k, 2): finite after scaling by 2^s; returns the scaled seeds,
    rounded to multiples of 2^-SEED_BITS so that orient2d on them is exact.  A seed beyond 2^60 extents lies outside."""
    pts = np.asarray(pts, np.float64)
    if not len(pts):
        return pts
    far = np.abs(pts).max(axis=1) > math.ldexp(1.0, 60 - s) if s > -900 else \
        np.zeros(len(pts), bool)
    if far.any():
        i = int(np.flatnonzero(far)[0])
        raise InputError(f"{what} {i} at ({pts[i, 0]:g}, {pts[i, 1]:g}) lies outside the "
                         "domain", [i])
    # a seed is only located (orient2d, degree 2): rounded to a multiple of 2^-SEED_BITS
    # of the extent (a move below 1e-150 of the extent, so only a seed that close to an
    # edge, already ambiguous, can change side), it is always located exactly
    scaled = np.ldexp(pts, s)
    return np.ldexp(np.round(np.ldexp(scaled, SEED_BITS)), -SEED_BITS)


def below_precision(points):
    """Rows of `points` (scaled so that the extent is in [1, 2)) that are not multiples
    of 2^-PREDICATE_BITS: the predicates on them may have been inexact."""
    return np.flatnonzero(_fine(points, 0, PREDICATE_BITS))
