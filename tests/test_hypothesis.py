"""Property-based tests: random PSLGs through lepp.triangulate and the independent checker.

Strategies
----------
* star-shaped polygons (random angles and radii around a centre, random scale and
  offset) with star-shaped holes inside their inscribed disk (given as seed points or as
  rings) and interior segments in the fan triangles (they may cross one another; no
  endpoint within rounding of another interior segment);
* point clouds with duplicates (floats; coordinates below 1e-30 snapped to 0 so that
  products of coordinate differences stay out of the underflow range);
* points snapped to a coarse integer grid (many collinear and cocircular subsets), with
  power-of-two scales and offsets;
* segment soups: random vertex pairs of grid or float points (crossing, overlapping,
  dangling, zero-length, repeated, enclosing nothing).

Properties
----------
CDT: the result is a valid mesh (conftest.assert_valid; conftest.assert_valid_loose for
soups, whose domain is not known in advance) or an InputError -- never another
exception; inputs that are valid by construction are never refused, point sets are
refused exactly when they have fewer than 3 distinct points or are collinear, and the
triangle count of a point set is 2n - 2 - b (b points on the hull boundary).
Refinement (min_angle in [20, 30], random variant and point rule, capped at
REFINE_BUDGET vertices, so that a run that would not terminate stops at the cap and
fails): a valid mesh whose triangles all have their angles >= min_angle except the
reported exempt ones, the run "done" and complete.  No input is left out: the old
exclusions (near-zero input angles, offsets, stalls at small input angles) cited bugs
that the fixtures in tests/regressions/ now guard as fixed.

The ci profile (conftest) is derandomized; the CDT tests run 1500 examples in all.
"""
import math
from fractions import Fraction

import numpy as np
import pytest

from hypothesis import HealthCheck, assume, event, given, note, settings
from hypothesis import strategies as st

import lepp  # noqa: E402
from lepp import InputError  # noqa: E402
from lepp.tri import check  # noqa: E402

from conftest import assert_valid, assert_valid_loose, effective_pslg  # noqa: E402

# examples per test in the ci profile (the dev profile multiplies them)
_DEV = settings().max_examples > 100


def n_examples(k):
    return 3 * k if _DEV else k


VARIANTS = ["ordered", "non-ordered", "all-triangles"]
POINTS = ["midpoint", "centroid"]


# ---------------------------------------------------------------------------
# strategies
# ---------------------------------------------------------------------------

def _star(center, radii, phases):
    """Star-shaped polygon: vertex i at angle 2 pi (i + 0.4 phase_i) / k, so consecutive
    angles differ by at most 0.94 pi and the centre is well inside."""
    k = len(radii)
    t = 2 * np.pi * (np.arange(k) + 0.4 * np.asarray(phases)) / k
    P = np.column_stack([center[0] + np.asarray(radii) * np.cos(t),
                         center[1] + np.asarray(radii) * np.sin(t)])
    # stay inside lepp's input range (lepp.options.EXTENT_BITS): a phase of 1e-266
    # gives a coordinate 1e-266 beside unit ones, an InputError by design
    P[np.abs(P) < 2.0 ** -100 * np.max(radii)] = 0.0
    return P


def _inradius(poly, c):
    """Distance from c to the polygon's boundary."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(((c - a) * ab).sum(axis=1) / (ab * ab).sum(axis=1), 0, 1)
    closest = a + t[:, None] * ab
    return float(np.sqrt(((closest - c) ** 2).sum(axis=1)).min())


def _seg_dist(c, p, q):
    pq = q - p
    t = np.clip(np.dot(c - p, pq) / max(np.dot(pq, pq), 1e-300), 0, 1)
    return float(np.linalg.norm(p + t * pq - c))


unit = st.floats(0.0, 1.0, allow_nan=False, exclude_max=True)


@st.composite
def star_pslgs(draw, max_vertices=24, max_holes=3, max_interior=4, min_ratio=0.3):
    """Star polygon with star holes and interior segments, as a dict for assert_valid
    plus the triangulate keyword arguments."""
    k = draw(st.integers(3, max_vertices))
    radii = draw(st.lists(st.floats(min_ratio, 1.0), min_size=k, max_size=k))
    phases = draw(st.lists(unit, min_size=k, max_size=k))
    scale = 2.0 ** draw(st.integers(-20, 20))
    center = np.array([draw(st.integers(-1000, 1000)), draw(st.integers(-1000, 1000))],
                      float) * scale
    outer = _star(center, np.array(radii) * scale, phases)
    # drop vertices that came out (nearly) on a line with their neighbours
    o = check.orient_sign(np.roll(outer, 1, axis=0), outer, np.roll(outer, -1, axis=0))
    assume(np.all(o != 0) and len(np.unique(outer, axis=0)) == k)
    r_in = _inradius(outer, center)
    assume(r_in > 1e-3 * scale)
    n_holes = draw(st.integers(0, max_holes))
    as_rings = draw(st.booleans())
    V = [outer]
    S = [np.stack([np.arange(k), (np.arange(k) + 1) % k], axis=1)]
    holes_seeds, hole_rings, area_rings = [], [], [outer]
    phi0 = draw(unit) * 2 * np.pi
    for j in range(n_holes):
        if n_holes == 1:
            hc, hr = center, 0.6 * r_in
        else:
            a = phi0 + 2 * np.pi * j / n_holes
            hc = center + 0.5 * r_in * np.array([math.cos(a), math.sin(a)])
            hr = (0.3 if n_holes == 3 else 0.4) * r_in
        m = draw(st.integers(3, 8))
        hradii = draw(st.lists(st.floats(0.4, 1.0), min_size=m, max_size=m))
        hphases = draw(st.lists(unit, min_size=m, max_size=m))
        ring = _star(hc, np.array(hradii) * hr, hphases)
        o = check.orient_sign(np.roll(ring, 1, axis=0), ring, np.roll(ring, -1, axis=0))
        if np.any(o == 0) or len(np.unique(ring, axis=0)) < m:
            continue
        area_rings.append(ring)
        if as_rings:
            hole_rings.append(ring)
        else:
            base = sum(len(v) for v in V)
            V.append(ring)
            S.append(base + np.stack([np.arange(m), (np.arange(m) + 1) % m], axis=1))
            holes_seeds.append(hc)
    # interior segments, each inside one fan triangle (centre, v_i, v_i+1), clear of holes
    n_int = draw(st.integers(0, max_interior))
    interior = []
    for _ in range(n_int):
        i = draw(st.integers(0, k - 1))
        tri = np.array([center, outer[i], outer[(i + 1) % k]])
        pts = []
        for _ in range(2):
            # weights bounded away from 0: the point is well inside the fan triangle
            # (rounding cannot put it on or across the boundary)
            w = np.array([draw(st.floats(0.02, 0.2)), draw(st.floats(0.05, 1.0)),
                          draw(st.floats(0.05, 1.0))])
            pts.append(w @ tri / w.sum())
        p, q = pts
        if np.all(p == q):
            continue
        if area_rings[1:] and _seg_dist(center, p, q) <= 0.85 * r_in:
            continue
        # no near-degenerate T-junctions or shared endpoints between interior segments:
        # an endpoint within rounding of another segment makes lepp's split vertex an
        # ulp away from it, which the tolerant chain walk of the checker cannot follow
        # (such inputs are exercised by the segment soups, with the loose check)
        gap = 1e-6 * scale
        if any(min(_seg_dist(p, a, b), _seg_dist(q, a, b), _seg_dist(a, p, q),
                   _seg_dist(b, p, q)) <= gap for a, b in interior):
            continue
        interior.append((p, q))
        base = sum(len(v) for v in V)
        V.append(np.array([p, q]))
        S.append(np.array([[base, base + 1]]))
    vertices = np.vstack(V)
    segments = np.vstack(S).astype(np.int64)
    holes = None
    if hole_rings:
        holes = [r for r in hole_rings]
    elif holes_seeds:
        holes = np.array(holes_seeds)
    area = check.polygon_area(area_rings)
    return {"vertices": vertices, "segments": segments, "holes": holes, "area": area,
            "scale": scale}


def _snap(x):
    """Keep coordinates away from the underflow range of the predicates."""
    return 0.0 if abs(x) < 1e-30 else x


coord = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False,
                  allow_subnormal=False).map(_snap)


@st.composite
def point_clouds(draw, max_points=40):
    n = draw(st.integers(1, max_points))
    pts = draw(st.lists(st.tuples(coord, coord), min_size=n, max_size=n))
    pts = np.array(pts, float).reshape(-1, 2)
    n_dup = draw(st.integers(0, n))
    if n_dup:
        idx = draw(st.lists(st.integers(0, n - 1), min_size=n_dup, max_size=n_dup))
        pts = np.vstack([pts, pts[idx]])
        perm = draw(st.permutations(range(len(pts))))
        pts = pts[list(perm)]
    return pts


@st.composite
def grid_points(draw, size=6, max_points=40, shifts=(0.0, 1e6, -3.5)):
    n = draw(st.integers(1, max_points))
    g = st.integers(0, size)
    pts = np.array(draw(st.lists(st.tuples(g, g), min_size=n, max_size=n)), float)
    scale = 2.0 ** draw(st.integers(-10, 10))
    shift = draw(st.sampled_from(shifts))
    return pts * scale + shift


@st.composite
def segment_soups(draw, shifts=(0.0, 1e6, -3.5)):
    if draw(st.booleans()):
        pts = draw(grid_points(size=8, max_points=16, shifts=shifts))
    else:
        n = draw(st.integers(3, 16))
        pts = np.array(draw(st.lists(st.tuples(st.integers(-100, 100),
                                               st.integers(-100, 100)),
                                     min_size=n, max_size=n)), float) / 8.0
    n = len(pts)
    m = draw(st.integers(0, 3 * n))
    seg = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)),
                        min_size=m, max_size=m))
    return pts, np.array(seg, np.int64).reshape(-1, 2)


# ---------------------------------------------------------------------------
# exact references
# ---------------------------------------------------------------------------

def _frac(points):
    return [(Fraction(float(x)), Fraction(float(y))) for x, y in points]


def distinct_and_collinear(points):
    """(number of distinct points, whether they are all collinear) -- exact."""
    P = sorted(set(_frac(points)))
    if len(P) < 3:
        return len(P), True
    a, b = P[0], P[-1]
    for c in P[1:-1]:
        if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) != 0:
            return len(P), False
    return len(P), True


def hull_boundary_count(points):
    """Distinct points on the boundary of the convex hull (collinear ones included)."""
    P = sorted(set(_frac(points)))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in P:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) < 0:
            lower.pop()
        lower.append(p)
    for p in reversed(P):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) < 0:
            upper.pop()
        upper.append(p)
    return len(set(lower[:-1] + upper[:-1]))


def check_soup(mesh, V, S):
    """A soup mesh: the domain is whatever the segments enclose."""
    return assert_valid_loose(mesh, V, S)


def smallest_segment_angle(mesh):
    """Smallest angle (degrees) between two constrained edges of ``mesh`` at a vertex."""
    P, S = mesh.points, np.asarray(mesh.segments)
    if not len(S):
        return 180.0
    ends = np.concatenate([S, S[:, ::-1]])
    d = P[ends[:, 1]] - P[ends[:, 0]]
    ang = np.arctan2(d[:, 1], d[:, 0])
    best = 180.0
    for v in np.unique(ends[:, 0]):
        a = np.sort(ang[ends[:, 0] == v])
        if len(a) < 2:
            continue
        gaps = np.diff(np.r_[a, a[0] + 2 * np.pi])
        best = min(best, float(np.degrees(gaps.min())))
    return best


# refinement runs in the property tests are capped: reaching the cap counts as not
# terminating
REFINE_BUDGET = 30_000


def refined_outcome(mesh, cdt, e):
    """The outcome of a refinement run: "done" and complete, also at input angles below
    the bound (their triangles exempt).  Returns the exempt triangles."""
    rep = mesh.report
    small = smallest_segment_angle(cdt)
    note(f"stopped: {rep['stopped']}; smallest input angle {small:.3g} deg")
    if small < e:
        event("input angle below the bound")
    assert rep["stopped"] == "done", rep["stopped"]
    assert mesh.complete and rep["still_bad"] == 0
    return list(rep["small_input_angle_triangles"])


def effective(pslg):
    """(vertices, segments) with hole rings appended as lepp does."""
    V, S, _ = effective_pslg(pslg)
    return V, S


# ---------------------------------------------------------------------------
# CDT properties
# ---------------------------------------------------------------------------

def events(mesh):
    """Label the example for --hypothesis-show-statistics."""
    rep = mesh.report
    for key in ("duplicates", "crossing_vertices", "vertices_outside_domain",
                "zero_length_segments", "repeated_segments"):
        if key in rep:
            event(key)
    event(f"triangles: {'<10' if len(mesh.triangles) < 10 else '10-99' if len(mesh.triangles) < 100 else '100+'}")


CDT = settings(max_examples=n_examples(400),
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@CDT
@given(star_pslgs())
def test_star_polygons_cdt(pslg):
    note(f"scale {pslg['scale']}")
    mesh = lepp.triangulate(pslg["vertices"], pslg["segments"], pslg["holes"])
    assert mesh.complete
    # by construction every vertex is in the closed domain and used
    assert "vertices_outside_domain" not in mesh.report
    events(mesh)
    holes = pslg["holes"]
    event(f"holes: {0 if holes is None else len(holes)} ({type(holes).__name__})")
    assert_valid(mesh, pslg)


@settings(max_examples=n_examples(400),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(point_clouds())
def test_point_clouds_cdt(pts):
    n_distinct, collinear = distinct_and_collinear(pts)
    try:
        mesh = lepp.triangulate(pts)
    except InputError as exc:
        # only degenerate inputs are refused
        assert n_distinct < 3 or collinear, f"valid input refused: {exc}"
        event("InputError")
        return
    assert n_distinct >= 3 and not collinear
    events(mesh)
    assert_valid(mesh, {"vertices": pts})
    assert len(mesh.report.get("duplicates", {})) == len(pts) - n_distinct
    assert len(np.unique(mesh.triangles)) == n_distinct
    b = hull_boundary_count(pts)
    assert len(mesh.triangles) == 2 * n_distinct - 2 - b
    assert len(mesh.segments) == b


@settings(max_examples=n_examples(300))
@given(grid_points())
def test_grid_points_cdt(pts):
    n_distinct, collinear = distinct_and_collinear(pts)
    try:
        mesh = lepp.triangulate(pts)
    except InputError as exc:
        assert n_distinct < 3 or collinear, f"valid input refused: {exc}"
        event("InputError")
        return
    assert n_distinct >= 3 and not collinear
    events(mesh)
    assert_valid(mesh, {"vertices": pts})
    b = hull_boundary_count(pts)
    assert len(mesh.triangles) == 2 * n_distinct - 2 - b
    if n_distinct <= 20:
        assert check.brute_force_delaunay_ok(mesh.points, mesh.triangles) == []


@settings(max_examples=n_examples(400))
@given(segment_soups())
def test_segment_soups_cdt(soup):
    V, S = soup
    try:
        mesh = lepp.triangulate(V, S)
    except InputError as exc:
        note(f"InputError: {exc}")
        event(f"InputError: {' '.join(str(exc).split()[:4])}")
        return
    events(mesh)
    check_soup(mesh, V, S)
    assert mesh.complete


# ---------------------------------------------------------------------------
# refinement properties
# ---------------------------------------------------------------------------

@settings(max_examples=n_examples(200),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(star_pslgs(max_vertices=14, max_holes=2, max_interior=2, min_ratio=0.5),
       st.floats(20.0, 30.0), st.sampled_from(VARIANTS), st.sampled_from(POINTS))
def test_star_polygons_refine(pslg, e, variant, point):
    note(f"scale {pslg['scale']}")
    cdt = lepp.triangulate(pslg["vertices"], pslg["segments"], pslg["holes"])
    mesh = lepp.triangulate(pslg["vertices"], pslg["segments"], pslg["holes"],
                            min_angle=e, variant=variant, point=point,
                            max_vertices=REFINE_BUDGET)
    exempt = refined_outcome(mesh, cdt, e)
    # crossing interior segments: rounded split vertices, so the soup-style check of the
    # segments (the chain walk's tolerance is ambiguous at small crossing angles)
    if "crossing_vertices" in mesh.report:
        assert_valid_loose(mesh, *effective(pslg))
        check.check_area(mesh.points, mesh.triangles, pslg["area"])
    else:
        assert_valid(mesh, pslg, refined=True)
    check.check_min_angle(mesh.points, mesh.triangles, e, angle_exempt=exempt)


@settings(max_examples=n_examples(100))
@given(grid_points(size=5, max_points=25), st.floats(20.0, 30.0),
       st.sampled_from(VARIANTS), st.sampled_from(POINTS))
def test_grid_points_refine(pts, e, variant, point):
    n_distinct, collinear = distinct_and_collinear(pts)
    assume(n_distinct >= 3 and not collinear)
    mesh = lepp.triangulate(pts, min_angle=e, variant=variant, point=point,
                            max_vertices=REFINE_BUDGET)
    assert mesh.report["stopped"] == "done", mesh.report["stopped"]
    assert mesh.complete
    assert_valid(mesh, {"vertices": pts}, refined=True, min_angle=e)


@settings(max_examples=n_examples(120),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(segment_soups(), st.floats(20.0, 30.0), st.sampled_from(VARIANTS),
       st.sampled_from(POINTS))
def test_segment_soups_refine(soup, e, variant, point):
    V, S = soup
    try:
        mesh0 = lepp.triangulate(V, S)
    except InputError:
        assume(False)
    small = smallest_segment_angle(mesh0)
    sliver = check.check_mesh(mesh0.points, mesh0.triangles,
                              constrained_delaunay=False)["min_angle"]
    note(f"smallest input angle {small:.3g} deg, smallest CDT angle {sliver:.3g} deg")
    mesh = lepp.triangulate(V, S, min_angle=e, variant=variant, point=point,
                            max_vertices=REFINE_BUDGET)
    exempt = refined_outcome(mesh, mesh0, e)
    stats = check_soup(mesh, V, S)
    check.check_min_angle(mesh.points, mesh.triangles, e, angle_exempt=exempt)
    # refinement does not change the domain, but for the rounding of the points it puts on
    # slanted segments: each moves the boundary by at most an ulp of the coordinates, so
    # the area moves by at most about eps * max|x| * (total segment length)
    a0 = check.check_mesh(mesh0.points, mesh0.triangles, constrained_delaunay=False)["area"]
    length = float(np.hypot(*(V[S[:, 0]] - V[S[:, 1]]).T).sum()) if len(S) else 0.0
    slack = 4 * np.finfo(float).eps * float(np.abs(V).max()) * length
    assert stats["area"] == pytest.approx(a0, rel=1e-9, abs=slack)
