"""Constrained Delaunay triangulation (lepp.triangulate without quality options).

Every mesh goes through the independent checker (lepp.tri.check) with the exact
(constrained) Delaunay property; see conftest.assert_valid.
"""
import math
from fractions import Fraction

import numpy as np
import pytest

import lepp
from lepp import InputError, examples
from lepp.tri import check
from lepp.tri.check import MeshCheckError, check_mesh

from conftest import (assert_valid, edge_set, mesh_edges, pslg_of, regression_cases,
                      run_regression_case)



def load(name):
    return examples.get(name)


def run(pslg, **kw):
    return lepp.triangulate(pslg["vertices"], pslg.get("segments"), pslg.get("holes"), **kw)


def canonical(triangles):
    """Triangles as a set of vertex tuples rotated to start at the smallest index."""
    return {tuple(np.roll(t, -int(np.argmin(t))).tolist()) for t in np.asarray(triangles)}


def square_pslg(k=0):
    """The square [0, 4]^2 with k extra vertices on each side (k + 1 edges per side)."""
    pts = []
    for (x0, y0), (x1, y1) in (((0, 0), (4, 0)), ((4, 0), (4, 4)), ((4, 4), (0, 4)),
                               ((0, 4), (0, 0))):
        for i in range(k + 1):
            t = i / (k + 1)
            pts.append((x0 + t * (x1 - x0), y0 + t * (y1 - y0)))
    n = len(pts)
    seg = [(i, (i + 1) % n) for i in range(n)]
    return {"vertices": np.array(pts, float), "segments": np.array(seg), "area": 16.0}


def exact_hull_size(points):
    """Number of strict corners of the convex hull (exact, Fraction arithmetic)."""
    P = sorted({(Fraction(float(x)), Fraction(float(y))) for x, y in points})

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in P:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(P):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return len(lower) + len(upper) - 2


def segments_containing(points, a, b, input_vertices, input_segments):
    """Indices of the input segments that contain the mesh edge (a, b) (exact)."""
    S = np.asarray(input_segments)
    V = np.asarray(input_vertices, float)
    p, q = points[a], points[b]
    A, B = V[S[:, 0]], V[S[:, 1]]
    on = ((check.orient_sign(A, B, np.broadcast_to(p, A.shape)) == 0)
          & (check.orient_sign(A, B, np.broadcast_to(q, A.shape)) == 0))
    lo, hi = np.minimum(A, B), np.maximum(A, B)
    within = (((lo <= p) & (p <= hi)).all(axis=1) & ((lo <= q) & (q <= hi)).all(axis=1))
    return np.flatnonzero(on & within)


# ---------------------------------------------------------------------------
# the bundled examples
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", examples.benchmark_set() + ["square_with_hole",
                                                             "minimal_polygon"])
def test_examples_cdt(name):
    ex = load(name)
    mesh = run(ex, segment_markers=ex.get("segment_markers"))
    stats = assert_valid(mesh, pslg_of(ex))
    assert mesh.complete
    assert mesh.triangle_attributes is None
    # a connected domain with h holes has Euler characteristic 1 - h
    n_holes = len(ex["holes"])
    assert stats["euler_characteristic"] == 1 - n_holes
    # no Steiner points in a CDT of a PSLG without crossings
    assert len(mesh.points) == len(ex["vertices"])
    assert set(np.unique(mesh.triangles)) == set(range(len(ex["vertices"])))
    # every mesh segment carries the marker of the input segment it lies on
    markers = ex.get("segment_markers")
    if markers is not None:
        for (a, b), mk in zip(mesh.segments, mesh.segment_markers):
            on = segments_containing(mesh.points, a, b, ex["vertices"], ex["segments"])
            assert mk in set(np.asarray(markers)[on].tolist())


@pytest.mark.parametrize("name", ["square40", "plate", "comb", "l_shape", "A"])
def test_examples_same_triangle_count_as_triangle(name):
    import triangle
    ex = load(name)
    mesh = run(ex)
    t = {"vertices": ex["vertices"], "segments": ex["segments"]}
    if len(ex["holes"]):
        t["holes"] = ex["holes"]
    ref = triangle.triangulate(t, "pQ")
    assert len(mesh.triangles) == len(ref["triangles"])


# ---------------------------------------------------------------------------
# pure Delaunay of point sets
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("seed", range(12))
def test_random_points_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 31))
    pts = rng.random((n, 2))
    mesh = lepp.triangulate(pts)
    assert_valid(mesh, {"vertices": pts})
    assert check.brute_force_delaunay_ok(mesh.points, mesh.triangles) == []
    # points in general position: t = 2n - 2 - h
    h = exact_hull_size(pts)
    assert len(mesh.triangles) == 2 * n - 2 - h
    assert len(mesh.segments) == h


@pytest.mark.parametrize("n", [100, 1000, 5000])
def test_random_points_larger(n):
    pts = examples.random_points(n, seed=n)["vertices"]
    mesh = lepp.triangulate(pts)
    assert_valid(mesh, {"vertices": pts, "area": examples.random_points(n, seed=n)["area"]})
    h = len(mesh.segments)
    assert len(mesh.triangles) == 2 * n - 2 - h


def test_three_points_one_triangle():
    mesh = lepp.triangulate([[0, 0], [1, 0], [0, 1]])
    assert mesh.triangles.tolist() == [[0, 1, 2]] or canonical(mesh.triangles) == {(0, 1, 2)}
    assert mesh.neighbors.tolist() == [[-1, -1, -1]]
    # clockwise input still gives a counter-clockwise triangle
    mesh = lepp.triangulate([[0, 0], [0, 1], [1, 0]])
    assert_valid(mesh, {"vertices": [[0, 0], [0, 1], [1, 0]], "area": 0.5})


@pytest.mark.parametrize("k", [2, 3, 5, 8])
def test_grid_all_cells_cocircular(k):
    g = np.arange(k, dtype=float)
    pts = np.array([(x, y) for y in g for x in g])
    mesh = lepp.triangulate(pts)
    stats = assert_valid(mesh, {"vertices": pts, "area": float((k - 1) ** 2)})
    assert len(mesh.triangles) == 2 * (k - 1) ** 2
    P = mesh.points[mesh.triangles]
    area2 = ((P[:, 1, 0] - P[:, 0, 0]) * (P[:, 2, 1] - P[:, 0, 1])
             - (P[:, 1, 1] - P[:, 0, 1]) * (P[:, 2, 0] - P[:, 0, 0]))
    assert np.all(area2 == 1.0)         # every triangle is half a unit cell
    # the collinear hull points are all on the boundary
    assert len(mesh.segments) == 4 * (k - 1)
    assert stats["n_used_vertices"] == k * k
    if k * k <= 30:
        assert check.brute_force_delaunay_ok(mesh.points, mesh.triangles) == []


def test_grid_rotated_and_shuffled():
    """A 10 x 10 lattice in random order, with a dyadic rotation-free shear."""
    rng = np.random.default_rng(7)
    g = np.arange(10, dtype=float)
    pts = np.array([(x + 0.5 * y, y) for y in g for x in g])
    pts = pts[rng.permutation(len(pts))]
    mesh = lepp.triangulate(pts)
    assert_valid(mesh, {"vertices": pts, "area": 81.0})
    assert len(mesh.triangles) == 2 * 81


def test_points_on_a_circle():
    """All points cocircular: any triangulation of the polygon is Delaunay."""
    t = 2 * np.pi * np.arange(16) / 16
    pts = np.column_stack([np.cos(t), np.sin(t)])
    mesh = lepp.triangulate(pts)
    assert_valid(mesh, {"vertices": pts})
    assert len(mesh.triangles) == 14
    # exactly cocircular dyadic points: the 8 lattice points at distance 5
    pts = np.array([(5, 0), (4, 3), (3, 4), (0, 5), (-3, 4), (-4, 3), (-5, 0), (-4, -3),
                    (-3, -4), (0, -5), (3, -4), (4, -3)], float)
    mesh = lepp.triangulate(pts)
    assert_valid(mesh, {"vertices": pts})
    assert len(mesh.triangles) == len(pts) - 2


def test_collinear_runs_on_the_hull():
    # a triangle with many points on each side and a few inside
    side = np.linspace(0, 1, 9)[:-1]
    a, b, c = np.array([0.0, 0.0]), np.array([8.0, 0.0]), np.array([0.0, 8.0])
    pts = np.vstack([a + side[:, None] * (b - a), b + side[:, None] * (c - b),
                     c + side[:, None] * (a - c), [[1, 1], [2, 3], [3, 1]]])
    mesh = lepp.triangulate(pts)
    assert_valid(mesh, {"vertices": pts, "area": 32.0})
    assert len(mesh.segments) == 24
    # t = 2n - 2 - b with b boundary vertices (collinear ones included)
    assert len(mesh.triangles) == 2 * len(pts) - 2 - 24


def test_collinear_run_inside():
    pts = np.array([[0, 0], [10, 0], [10, 10], [0, 10]] + [[i, 5] for i in range(1, 10)],
                   float)
    mesh = lepp.triangulate(pts)
    assert_valid(mesh, {"vertices": pts, "area": 100.0})
    assert len(mesh.triangles) == 2 * len(pts) - 2 - 4


# ---------------------------------------------------------------------------
# duplicates
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("seed", range(5))
def test_duplicates_merged_and_reported(seed):
    rng = np.random.default_rng(seed)
    base = rng.random((25, 2))
    dup_src = rng.integers(0, 25, 15)
    pts = np.vstack([base, base[dup_src]])
    perm = rng.permutation(len(pts))
    pts = pts[perm]
    mesh = lepp.triangulate(pts)
    assert np.array_equal(mesh.points[:len(pts)], pts)     # nothing lost or moved
    dups = mesh.report["duplicates"]
    assert len(dups) == len(pts) - 25
    for i, k in dups.items():
        assert i != k and k not in dups
        assert np.array_equal(pts[i], pts[k])
    used = set(np.unique(mesh.triangles).tolist())
    assert used.isdisjoint(dups)
    assert used | set(dups) == set(range(len(pts)))
    assert_valid(mesh, {"vertices": pts})
    ref = lepp.triangulate(base)
    assert len(mesh.triangles) == len(ref.triangles)


def test_duplicates_in_segments_and_negative_zero():
    V = [[0, 0], [4, 0], [4, 4], [0, 4], [-0.0, 0.0], [4, 4], [0.0, -0.0]]
    S = [[0, 1], [1, 5], [5, 3], [3, 4]]
    mesh = lepp.triangulate(V, S)
    assert mesh.report["duplicates"] == {4: 0, 5: 2, 6: 0}
    assert np.array_equal(mesh.points[:7], np.array(V, float))
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 16.0})
    assert len(mesh.triangles) == 2


def test_zero_length_and_repeated_segments_reported():
    V = [[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0], [1, 0], [0, 4], [2, 3]]
    mesh = lepp.triangulate(V, S)
    assert mesh.report["zero_length_segments"] == [5]
    assert sorted(mesh.report["repeated_segments"]) == [4, 6]
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 16.0})


# ---------------------------------------------------------------------------
# crossing, overlapping and vertex-piercing segments
# ---------------------------------------------------------------------------

def test_crossing_diagonals_split_exactly():
    V = [[0, 0], [2, 0], [2, 2], [0, 2]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3]]
    mesh = lepp.triangulate(V, S, segment_markers=[1, 1, 1, 1, 7, 8])
    assert mesh.report["crossing_vertices"] == 1
    assert mesh.points[4].tolist() == [1.0, 1.0]
    assert len(mesh.triangles) == 4
    # the crossing is exactly representable: the exact check applies
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 4.0}, segments_exact=True)
    mk = {tuple(sorted(s)): m for s, m in zip(mesh.segments.tolist(),
                                                mesh.segment_markers.tolist())}
    assert mk[(0, 4)] == mk[(2, 4)] == 7
    assert mk[(1, 4)] == mk[(3, 4)] == 8


def test_crossing_grid_of_segments():
    """k horizontal and k vertical segments inside a square: k^2 crossings."""
    k = 6
    V = [[0, 0], [8, 0], [8, 8], [0, 8]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0]]
    for i in range(k):
        c = 1 + i
        V += [[0.5, c], [7.5, c], [c, 0.5], [c, 7.5]]
        b = len(V) - 4
        S += [[b, b + 1], [b + 2, b + 3]]
    mesh = lepp.triangulate(V, S)
    assert mesh.report["crossing_vertices"] == k * k
    assert len(mesh.points) == len(V) + k * k
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 64.0}, segments_exact=True)
    # all crossings are exact lattice points
    new = mesh.points[len(V):]
    assert np.all(new == np.round(new))


def test_crossing_not_representable():
    """(0,0)-(3,7) crosses (0,1)-(1,0) at (0.3, 0.7): the split vertex is rounded."""
    V = [[0, 0], [3, 0], [3, 7], [0, 7], [0, 1], [1, 0]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [4, 5]]
    mesh = lepp.triangulate(V, S)
    assert mesh.report["crossing_vertices"] == 1
    x, y = mesh.points[6]
    assert abs(x - 0.3) < 1e-15 and abs(y - 0.7) < 1e-15
    # the pieces of the split segments are what the mesh constrains
    check_mesh(mesh.points, mesh.triangles, segments=mesh.segments, area=21.0,
               input_vertices=V)
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 21.0})
    # every input segment is covered (approximately collinear at the rounded vertex)
    pieces = {tuple(sorted(s)) for s in mesh.segments.tolist()}
    assert {(0, 6), (2, 6), (4, 6), (5, 6)} <= pieces


def test_segment_soup_crossings_random():
    rng = np.random.default_rng(11)
    box = [[0, 0], [1, 0], [1, 1], [0, 1]]
    inner = rng.uniform(0.05, 0.95, (24, 2))
    V = np.vstack([box, inner])
    S = [[0, 1], [1, 2], [2, 3], [3, 0]] + [[4 + 2 * i, 5 + 2 * i] for i in range(12)]
    mesh = lepp.triangulate(V, S)
    assert mesh.report.get("crossing_vertices", 0) > 0
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 1.0})


def test_segment_crossing_the_boundary_from_outside():
    V = [[0, 0], [2, 0], [2, 2], [0, 2], [1, -1], [1, 3]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5]]
    mesh = lepp.triangulate(V, S)
    assert mesh.report["crossing_vertices"] == 2
    assert mesh.report["vertices_outside_domain"] == [4, 5]
    assert np.array_equal(mesh.points[:6], np.array(V, float))
    # the parts outside the domain are not meshed; the inside part is constrained
    pieces = edge_set(mesh.segments)
    assert tuple(sorted((6, 7))) in pieces
    check_mesh(mesh.points, mesh.triangles, segments=mesh.segments, area=4.0,
               input_vertices=V, allow_missing=[4, 5])


def test_overlapping_collinear_segments():
    V = [[0, 0], [4, 0], [4, 4], [0, 4], [1, 1], [3, 1], [2, 1], [0.5, 1], [2.5, 1]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [6, 5], [7, 8]]
    markers = [1, 1, 1, 1, 5, 6, 7]
    mesh = lepp.triangulate(V, S, segment_markers=markers)
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 16.0})
    # the union of the overlapping segments, 0.5..3 on y = 1, is split at every vertex
    on_line = sorted(tuple(sorted(map(float, mesh.points[[a, b], 0])))
                     for a, b in mesh.segments if mesh.points[a, 1] == mesh.points[b, 1] == 1)
    assert on_line == [(0.5, 1.0), (1.0, 2.0), (2.0, 2.5), (2.5, 3.0)]
    for (a, b), mk in zip(mesh.segments, mesh.segment_markers):
        on = segments_containing(mesh.points, a, b, V, S)
        assert mk in {markers[i] for i in on}


def test_overlapping_identical_support_reversed():
    V = [[0, 0], [4, 0], [4, 4], [0, 4], [1, 2], [3, 2]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 4]]
    mesh = lepp.triangulate(V, S)
    assert mesh.report["repeated_segments"] == [5]
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 16.0})


def test_segments_through_vertices():
    V = [[0, 0], [4, 0], [4, 4], [0, 4], [1, 1], [2, 2], [3, 3], [1, 3]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [3, 5]]
    mesh = lepp.triangulate(V, S)
    assert "crossing_vertices" not in mesh.report   # they meet at the vertex (2, 2)
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 16.0})
    pieces = edge_set(mesh.segments)
    assert {(0, 4), (4, 5), (5, 6), (2, 6), (5, 7), (3, 7)} <= pieces
    assert len(mesh.points) == len(V)
    # the same with the crossing vertex an endpoint of an overlapping segment
    S2 = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [3, 1], [5, 7]]
    mesh = lepp.triangulate(V, S2)
    assert_valid(mesh, {"vertices": V, "segments": S2, "area": 16.0})
    assert len(mesh.points) == len(V)
    assert {(3, 7), (5, 7), (1, 5)} <= edge_set(mesh.segments)


def test_segments_crossing_at_a_free_vertex():
    V = [[0, 0], [4, 0], [4, 4], [0, 4], [2, 2]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3]]
    mesh = lepp.triangulate(V, S)
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 16.0})
    assert len(mesh.points) == 5 and len(mesh.triangles) == 4


def _concurrent_segments(rng, k, box=40):
    """k segments with integer endpoints through one common rational point p = (a, b) / q
    that is not representable: segment u -> (1 - q) u + (a, b) passes through p at
    parameter 1 / q."""
    q = int(rng.choice([3, 7, 11]))
    a, b = (int(x) for x in rng.integers(1, 3 * q, 2))
    while a % q == 0 or b % q == 0:
        a, b = (int(x) for x in rng.integers(1, 3 * q, 2))
    V, S, dirs = [], [], set()
    while len(S) < k:
        u = rng.integers(-3, 4, 2)
        v = (1 - q) * u + np.array([a, b])
        d = tuple(np.sign(v - u) * (v - u) // np.gcd.reduce(np.abs(v - u)))
        if not np.any(u != v) or d in dirs:
            continue  # one line per direction: no overlaps
        dirs.add(d)
        V += [u.tolist(), v.tolist()]
        S.append([len(V) - 2, len(V) - 1])
    return V, S, (Fraction(a, q), Fraction(b, q))


def _boxed(V, S, margin=1):
    """The PSLG inside a box around all its vertices (the box vertices first)."""
    P = np.asarray(V, float)
    lo, hi = P.min(axis=0) - margin, P.max(axis=0) + margin
    box = [[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]]
    Vb = box + [list(map(float, v)) for v in V]
    Sb = [[0, 1], [1, 2], [2, 3], [3, 0]] + [[i + 4, j + 4] for i, j in S]
    area = float((hi[0] - lo[0]) * (hi[1] - lo[1]))
    return Vb, Sb, area


def _permuted(V, S, rng):
    """The same PSLG with the vertices permuted, every segment reversed and the segment
    order shuffled; returns (V, S, new index of every old vertex)."""
    n = len(V)
    p = rng.permutation(n)
    inv = np.empty(n, int)
    inv[p] = np.arange(n)
    V2 = [V[i] for i in p]
    S2 = [[int(inv[b]), int(inv[a])] for a, b in S]
    S2 = [S2[i] for i in rng.permutation(len(S2))]
    return V2, S2, inv


@pytest.mark.parametrize("seed", range(6))
def test_concurrent_segments_one_crossing_vertex(seed):
    """k segments through one non-representable point: one crossing vertex, at the same
    coordinates whatever the vertex order and segment orientation, within a few ulps (of
    the largest coordinate) of the exact point; every segment covered."""
    rng = np.random.default_rng(seed)
    V, S, (fx, fy) = _concurrent_segments(rng, 3 + seed % 3)
    V, S, area = _boxed(V, S)
    mesh = lepp.triangulate(V, S)
    assert mesh.report["crossing_vertices"] == 1
    assert_valid(mesh, {"vertices": V, "segments": S, "area": area})
    x, y = mesh.points[len(V)]
    ulp = np.spacing(np.abs(np.asarray(V, float)).max())
    assert abs(Fraction(x) - fx) <= 4 * ulp and abs(Fraction(y) - fy) <= 4 * ulp
    for _ in range(3):
        V2, S2, _ = _permuted(V, S, rng)
        m2 = lepp.triangulate(V2, S2)
        assert m2.report["crossing_vertices"] == 1
        assert m2.points[len(V2)].tolist() == [x, y]
        assert_valid(m2, {"vertices": V2, "segments": S2, "area": area})


@pytest.mark.parametrize("seed", range(6))
def test_vertices_on_crossed_segments_kept(seed):
    """Segments through lattice vertices exactly on them, overlapping each other
    collinearly, crossed by random segments at rounded points: every vertex is meshed,
    every segment covered, overlapping pieces give one crossing vertex per crossing."""
    rng = np.random.default_rng(100 + seed)
    V, S = [], []
    for _ in range(2):
        o = rng.integers(0, 10, 2)
        d = rng.integers(1, 4, 2) * rng.choice([-1, 1], 2)
        pts = [(o + i * d).tolist() for i in range(7)]
        base = len(V)
        V += pts
        # overlapping collinear segments along the line (chains A-C, B-D, ...)
        for i, j in [(0, 3), (1, 5), (2, 6), (4, 6)]:
            S.append([base + i, base + j])
    for _ in range(4):
        V += rng.uniform(-15, 30, (2, 2)).tolist()
        S.append([len(V) - 2, len(V) - 1])
    V, S, area = _boxed(V, S)
    mesh = lepp.triangulate(V, S)
    assert "vertices_outside_domain" not in mesh.report
    assert_valid(mesh, {"vertices": V, "segments": S, "area": area})
    V2, S2, inv = _permuted(V, S, rng)
    m2 = lepp.triangulate(V2, S2)
    assert "vertices_outside_domain" not in m2.report
    assert m2.report.get("crossing_vertices") == mesh.report.get("crossing_vertices")
    assert_valid(m2, {"vertices": V2, "segments": S2, "area": area})


def test_crossing_point_canonical():
    """The rounded crossing of two segments does not depend on their order or
    orientation, an axis-parallel segment gives its coordinate exactly, and the point
    is within rounding of both lines even when they are nearly parallel."""
    from lepp.tri.crossings import crossing_point
    rng = np.random.default_rng(5)
    for _ in range(200):
        xy = rng.uniform(-1, 1, (4, 2))
        if rng.random() < 0.3:
            xy[1, 1] = xy[0, 1]  # a horizontal segment
        if check.orient_sign(xy[0], xy[1], xy[2]) * check.orient_sign(xy[0], xy[1], xy[3]) >= 0:
            continue
        if check.orient_sign(xy[2], xy[3], xy[0]) * check.orient_sign(xy[2], xy[3], xy[1]) >= 0:
            continue
        pts = {crossing_point(xy, a, b, c, d)
               for (a, b), (c, d) in [((0, 1), (2, 3)), ((2, 3), (0, 1))]
               for a, b in [(a, b), (b, a)] for c, d in [(c, d), (d, c)]}
        assert len(pts) == 1
        x, y = pts.pop()
        if xy[1, 1] == xy[0, 1]:
            assert y == xy[0, 1]
    # nearly parallel segments (a tiny crossing angle): the crossing is ill-conditioned
    # along the lines, but the point must stay on (near) both of them
    for _ in range(200):
        p0, d = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
        xy = np.array([p0 - d, p0 + d, p0 - d * 0.7, p0 + d * 1.3])
        xy[2:] += rng.uniform(-1, 1, (2, 2)) * 1e-15
        if check.orient_sign(xy[0], xy[1], xy[2]) * check.orient_sign(xy[0], xy[1], xy[3]) >= 0:
            continue
        if check.orient_sign(xy[2], xy[3], xy[0]) * check.orient_sign(xy[2], xy[3], xy[1]) >= 0:
            continue
        x, y = crossing_point(xy, 0, 1, 2, 3)
        for i, j in [(0, 1), (2, 3)]:
            u = xy[j] - xy[i]
            dist = abs(u[0] * (y - xy[i, 1]) - u[1] * (x - xy[i, 0])) / np.hypot(*u)
            assert dist < 1e-14, dist


def test_crossings_ordered_exactly_along_a_segment():
    """Lines crossing a segment within ulps of one point (some exactly at it): the order
    along the segment is the exact one and only the exactly equal crossings merge."""
    from lepp.tri.crossings import order_crossings, segment_crossings
    rng = np.random.default_rng(3)
    for trial in range(20):
        V, S, _ = _concurrent_segments(rng, 5)
        xy = np.array(V, float)
        # nudge the far endpoints of some lines by an ulp: crossings a hair apart
        for k in range(1, 5):
            if rng.random() < 0.5:
                v = S[k][1]
                xy[v, 0] = np.nextafter(xy[v, 0], np.inf)
        seg = np.array(S, np.int64)
        ci, cj, px, py, ti, tj = segment_crossings(xy, seg)
        piece, event, root, gx, gy = order_crossings(xy, seg, ci, cj, ti, tj, px, py)
        F = [[Fraction(float(c)) for c in p] for p in xy]

        def t_exact(s, o):
            (ax, ay), (bx, by) = F[seg[s, 0]], F[seg[s, 1]]
            (cx, cy), (dx, dy) = F[seg[o, 0]], F[seg[o, 1]]
            u = (cx - ax) * (dy - ay) - (cy - ay) * (dx - ax)
            w = (cx - bx) * (dy - by) - (cy - by) * (dx - bx)
            return u / (u - w)

        for s in np.unique(piece):
            ev = event[piece == s]
            other = [int(cj[e]) if ci[e] == s else int(ci[e]) for e in ev]
            ts = [t_exact(s, o) for o in other]
            assert ts == sorted(ts), (trial, s)
            for k in range(1, len(ev)):
                assert (root[ev[k]] == root[ev[k - 1]]) == (ts[k] == ts[k - 1])


def _outside_mesh(points, triangles, p):
    """p lies in no closed triangle of the mesh (exact)."""
    T = np.asarray(triangles)
    A, B, C = (points[T[:, k]] for k in range(3))
    q = np.broadcast_to(np.asarray(p, float), A.shape)
    inside = ((check.orient_sign(A, B, q) >= 0) & (check.orient_sign(B, C, q) >= 0)
              & (check.orient_sign(C, A, q) >= 0))
    return not inside.any()


@pytest.mark.parametrize("case", [c for c in regression_cases("cdt")
                                  if (c.values[0].get("expect") or {}).get("strict", True)])
def test_regression_fixture_strict(case):
    """Every cdt fixture with the strict checks: each input segment covered by a chain of
    mesh edges, each input vertex meshed unless reported outside the domain, and those
    reported outside lie outside the mesh.  Fixtures marked "strict": false
    (near-degenerate inputs: the tolerant collinearity test does not apply) are not
    collected here; test_regression_fixture runs them."""
    mesh = lepp.triangulate(case["vertices"], case.get("segments"), case.get("holes"),
                            **(case.get("options") or {}))
    assert_valid(mesh, {"vertices": case["vertices"], "segments": case.get("segments"),
                        "holes": case.get("holes")})
    for v in mesh.report.get("vertices_outside_domain", []):
        assert _outside_mesh(mesh.points, mesh.triangles, case["vertices"][v]), v


def test_boundary_through_vertex_on_it():
    """A square side given as one segment with an extra vertex on it."""
    V = [[0, 0], [4, 0], [4, 4], [0, 4], [2, 0], [1, 0], [2, 2]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0]]
    mesh = lepp.triangulate(V, S)
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 16.0})
    assert {(0, 5), (4, 5), (1, 4)} <= edge_set(mesh.segments)


# ---------------------------------------------------------------------------
# scale and offset
# ---------------------------------------------------------------------------

def _general_position_pslg():
    """A polygon with interior points and an interior segment, dyadic coordinates
    (multiples of 1/64) in general position."""
    rng = np.random.default_rng(5)
    outer = np.array([[0, 0], [16, 1], [17, 12], [9, 17], [-1, 13]], float)
    inner = rng.integers(64, 15 * 64, (40, 2)) / 64.0
    inner = inner[[
        i for i in range(len(inner))
        if check.orient_sign(outer[[0]], outer[[2]], inner[[i]])[0] != 0]]
    V = np.vstack([outer, inner, [[4, 5], [11, 9]]])
    n = len(V)
    S = [[i, (i + 1) % 5] for i in range(5)] + [[n - 2, n - 1]]
    return {"vertices": V, "segments": np.array(S)}


def test_scale_sweep_powers_of_two_same_topology():
    pslg = _general_position_pslg()
    base = run(pslg)
    assert_valid(base, pslg)
    for k in range(-30, 31, 5):          # 2^-30 ~ 1e-9 .. 2^30 ~ 1e9
        s = 2.0 ** k
        scaled = dict(pslg, vertices=pslg["vertices"] * s)
        mesh = run(scaled)
        assert_valid(mesh, scaled)
        assert canonical(mesh.triangles) == canonical(base.triangles), k
        assert edge_set(mesh.segments) == edge_set(base.segments)


@pytest.mark.parametrize("s", [1e-9, 1e-6, 1e-3, 7.0, 1e3, 1e6, 1e9])
def test_scale_sweep_decimal(s):
    pslg = _general_position_pslg()
    scaled = dict(pslg, vertices=pslg["vertices"] * s)
    mesh = run(scaled)
    assert_valid(mesh, scaled)
    assert len(mesh.triangles) == len(run(pslg).triangles)


@pytest.mark.parametrize("offset", [1e9, -1e9, 2.0 ** 30, (1e9, -3e8)])
def test_offset_same_topology(offset):
    pslg = _general_position_pslg()
    base = run(pslg)
    shifted = dict(pslg, vertices=pslg["vertices"] + np.asarray(offset, float))
    # exactly representable: multiples of 1/64 below 2^36
    assert np.array_equal(shifted["vertices"] - np.asarray(offset, float), pslg["vertices"])
    mesh = run(shifted)
    assert_valid(mesh, shifted)
    assert canonical(mesh.triangles) == canonical(base.triangles)


def test_scale_extremes_examples():
    ex = examples.get("plate")
    for s in (2.0 ** -40, 2.0 ** 40):
        scaled = dict(pslg_of(ex), vertices=ex["vertices"] * s, holes=ex["holes"] * s,
                      area=ex["area"] * s * s)
        mesh = run(scaled)
        assert_valid(scaled and mesh, scaled)
        assert canonical(mesh.triangles) == canonical(run(ex).triangles)


def test_huge_and_tiny_coordinates_mesh():
    """Inside the input range whatever the scale (more in test_input_range.py): the
    same triangles as at unit scale, never an InputError."""
    P = np.array([[0, 0], [1, 0], [0, 1], [0.3, 0.3]])
    unit = lepp.triangulate(P)
    for k in (160, -170, 1000, -1000):
        mesh = lepp.triangulate(P * 10.0 ** (k / 10 * 10 if abs(k) < 400 else 0) * 2.0 **
                                (k if abs(k) >= 400 else 0))
        assert canonical(mesh.triangles) == canonical(unit.triangles)


def test_extent_that_overflows_meshes():
    # the x range 0..1e308 and the bounding triangle (32x the extent) overflow unscaled
    mesh = lepp.triangulate([[0, 0], [1e308, 0], [0, 1e308]])
    assert len(mesh.triangles) == 1
    assert np.array_equal(mesh.points, [[0, 0], [1e308, 0], [0, 1e308]])


# ---------------------------------------------------------------------------
# holes
# ---------------------------------------------------------------------------

def _square_with_ring_hole():
    V = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)
    S = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    ring = np.array([[1, 1], [3, 1], [3, 3], [1, 3]], float)
    return V, S, ring


def test_hole_seed_vs_hole_ring():
    V, S, ring = _square_with_ring_hole()
    # as a seed: the ring must be given as segments
    V2 = np.vstack([V, ring])
    S2 = np.vstack([S, [[4, 5], [5, 6], [6, 7], [7, 4]]])
    by_seed = lepp.triangulate(V2, S2, holes=[[2, 2]])
    assert_valid(by_seed, {"vertices": V2, "segments": S2, "holes": np.array([[2.0, 2.0]]),
                           "area": 12.0})
    by_ring = lepp.triangulate(V, S, holes=[ring])
    assert_valid(by_ring, {"vertices": V, "segments": S, "holes": [ring], "area": 12.0})
    assert np.array_equal(by_ring.points, by_seed.points)
    assert canonical(by_ring.triangles) == canonical(by_seed.triangles)
    # ring orientation and a repeated closing point do not matter
    for r in (ring[::-1], np.vstack([ring, ring[:1]])):
        m = lepp.triangulate(V, S, holes=[r])
        assert len(m.triangles) == len(by_ring.triangles)
        assert abs(check_mesh(m.points, m.triangles)["area"] - 12.0) < 1e-12


def test_hole_seeds_several_in_one_hole_and_mixed():
    ex = examples.get("plate")
    seeds = np.vstack([ex["holes"], ex["holes"] + [0.1, 0.2]])
    mesh = lepp.triangulate(ex["vertices"], ex["segments"], seeds)
    assert_valid(mesh, dict(pslg_of(ex), holes=seeds))
    ref = run(ex)
    assert canonical(mesh.triangles) == canonical(ref.triangles)
    # a list that mixes seeds and a ring
    V, S, ring = _square_with_ring_hole()
    V2 = np.vstack([V, [[0.25, 0.25], [0.75, 0.25], [0.5, 0.75]]])
    S2 = np.vstack([S, [[4, 5], [5, 6], [6, 4]]])
    holes = [(0.5, 0.4), ring]
    mesh = lepp.triangulate(V2, S2, holes=holes)
    assert_valid(mesh, {"vertices": V2, "segments": S2, "holes": holes,
                        "area": 16.0 - 4.0 - 0.125})


def test_hole_ring_sharing_input_vertices():
    V = [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0]]
    ring = [[0.25, 0.25], [0.75, 0.25], [0.5, 0.5]]
    mesh = lepp.triangulate(V, S, holes=[ring])
    assert mesh.report["duplicates"] == {7: 4}
    assert_valid(mesh, {"vertices": V, "segments": S, "holes": [ring],
                        "area": 1.0 - 0.0625})


def test_example_holes_are_empty():
    for name in ("square_with_hole", "plate"):
        ex = examples.get(name)
        mesh = run(ex)
        check.check_holes(mesh.points, mesh.triangles, ex["holes"])
        stats = assert_valid(mesh, pslg_of(ex))
        assert stats["n_holes"] == len(ex["holes"])
        # the same domain without hole seeds covers the holes too
        full = lepp.triangulate(ex["vertices"], ex["segments"])
        with pytest.raises(MeshCheckError, match="holes"):
            check.check_holes(full.points, full.triangles, ex["holes"])


# ---------------------------------------------------------------------------
# regions, markers, neighbors
# ---------------------------------------------------------------------------

def _two_rooms():
    V = [[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1], [0.5, 0.5], [1.5, 0.25]]
    S = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 4]]
    return np.array(V, float), np.array(S)


def test_regions_attributes():
    V, S = _two_rooms()
    mesh = lepp.triangulate(V, S, regions=[[0.2, 0.8, 7.0], [1.8, 0.8, -3.5]])
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 2.0})
    cen = mesh.points[mesh.triangles].mean(axis=1)
    expect = np.where(cen[:, 0] < 1.0, 7.0, -3.5)
    assert np.array_equal(mesh.triangle_attributes, expect)


def test_region_without_seed_gets_zero_and_max_area_column_accepted():
    V, S = _two_rooms()
    mesh = lepp.triangulate(V, S, regions=[[1.8, 0.8, 2.0]])
    cen = mesh.points[mesh.triangles].mean(axis=1)
    assert np.array_equal(mesh.triangle_attributes, np.where(cen[:, 0] < 1.0, 0.0, 2.0))
    # regions with a hole ring inside: attributes only on the remaining triangles
    Vh, Sh, ring = _square_with_ring_hole()
    mesh = lepp.triangulate(Vh, Sh, holes=[ring], regions=[[0.5, 0.5, 4.0]])
    assert np.all(mesh.triangle_attributes == 4.0)
    assert len(mesh.triangle_attributes) == len(mesh.triangles)


def test_no_regions_no_attributes():
    V, S = _two_rooms()
    assert lepp.triangulate(V, S).triangle_attributes is None


def test_segment_markers_on_subsegments():
    pslg = square_pslg(k=3)
    n = len(pslg["vertices"])
    markers = np.repeat([10, 20, 30, 40], 4)          # one marker per side
    interior_v = np.vstack([pslg["vertices"], [[1, 1], [3, 3], [1, 3], [3, 1]]])
    S = np.vstack([pslg["segments"], [[n, n + 1], [n + 2, n + 3]]])  # crossing diagonals
    markers = np.concatenate([markers, [5, 6]])
    mesh = lepp.triangulate(interior_v, S, segment_markers=markers)
    assert_valid(mesh, {"vertices": interior_v, "segments": S, "area": 16.0})
    assert mesh.report["crossing_vertices"] == 1
    assert len(mesh.segments) == 16 + 4
    for (a, b), mk in zip(mesh.segments, mesh.segment_markers):
        on = segments_containing(mesh.points, a, b, interior_v, S)
        assert len(on) == 1 and mk == markers[on[0]]
    # default marker is 1, hole ring edges get 1 too
    V, S0, ring = _square_with_ring_hole()
    m = lepp.triangulate(V, S0, holes=[ring], segment_markers=[3, 3, 3, 3])
    ring_edges = [i for i, (a, b) in enumerate(m.segments) if a >= 4 and b >= 4]
    assert len(ring_edges) == 4
    assert np.all(m.segment_markers[ring_edges] == 1)
    others = np.setdiff1d(np.arange(len(m.segments)), ring_edges)
    assert np.all(m.segment_markers[others] == 3)
    assert np.all(lepp.triangulate(V, S0).segment_markers == 1)


def test_neighbors_consistent():
    for name in ("plate", "comb", "square400"):
        mesh = run(examples.get(name))
        T, N = mesh.triangles, mesh.neighbors
        for t in range(len(T)):
            for k in range(3):
                j = N[t, k]
                a, b = T[t, (k + 1) % 3], T[t, (k + 2) % 3]
                if j < 0:
                    continue
                assert t in N[j]
                assert {a, b} <= set(T[j].tolist())
        # boundary neighbors are exactly the boundary edges, which are all segments
        n_boundary = int((N < 0).sum())
        _, bd = mesh_edges(T)
        assert n_boundary == len(bd)
        assert edge_set(bd) <= edge_set(mesh.segments)


def test_determinism_bit_identical():
    for name in ("plate", "comb", "interior_edge"):
        ex = examples.get(name)
        a, b = run(ex), run(ex)
        for f in ("points", "triangles", "segments", "segment_markers", "neighbors"):
            x, y = getattr(a, f), getattr(b, f)
            assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), f
        assert a.report == b.report
    pts = examples.random_points(2000, seed=9)["vertices"]
    a, b = lepp.triangulate(pts), lepp.triangulate(pts)
    assert a.triangles.tobytes() == b.triangles.tobytes()


def test_input_not_modified_and_types_coerced():
    V = np.array([[0, 0], [4, 0], [4, 4], [0, 4], [2, 1]], dtype=np.int32)
    S = [(0, 1), (1, 2), (2, 3), (3, 0)]
    V0 = V.copy()
    mesh = lepp.triangulate(V, S)
    assert np.array_equal(V, V0)
    assert mesh.points.dtype == np.float64
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 16.0})
    m32 = lepp.triangulate(V.astype(np.float32), np.array(S, dtype=np.uint8))
    assert canonical(m32.triangles) == canonical(mesh.triangles)
    mf = lepp.triangulate(V.tolist(), np.array(S, dtype=float))
    assert canonical(mf.triangles) == canonical(mesh.triangles)


def test_vertices_outside_domain_reported():
    V = [[0, 0], [1, 0], [1, 1], [0, 1], [5, 5], [0.5, 0.5]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0]]
    mesh = lepp.triangulate(V, S)
    assert mesh.report["vertices_outside_domain"] == [4]
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 1.0})
    # inside a hole too
    Vh, Sh, ring = _square_with_ring_hole()
    V2 = np.vstack([Vh, [[2, 2]]])
    m = lepp.triangulate(V2, Sh, holes=[ring])
    assert m.report["vertices_outside_domain"] == [4]


# ---------------------------------------------------------------------------
# input errors
# ---------------------------------------------------------------------------

SQ = [[0, 0], [1, 0], [1, 1], [0, 1]]
SQS = [[0, 1], [1, 2], [2, 3], [3, 0]]


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_error_non_finite_names_vertex(bad):
    V = [[0, 0], [1, 0], [1, 1], [0.5, bad], [0, 1], [bad, 2]]
    with pytest.raises(InputError, match=r"vertices 3, 5 .*not finite") as exc:
        lepp.triangulate(V)
    assert list(exc.value.items) == [3, 5]
    assert isinstance(exc.value, ValueError)


@pytest.mark.parametrize("V", [[[0, 0], [1, 0]], [[0, 0], [1, 0], [0, 0]],
                               [[2, 2]] * 5, [[0, 0], [1, 1], [0.0, -0.0], [1, 1]]])
def test_error_fewer_than_three_distinct(V):
    with pytest.raises(InputError, match="at least 3 distinct|coincide"):
        lepp.triangulate(V)


def test_error_all_collinear():
    with pytest.raises(InputError, match="collinear"):
        lepp.triangulate([[0, 0], [1, 1], [2, 2], [3, 3], [1, 1]])
    with pytest.raises(InputError, match="collinear"):
        lepp.triangulate([[0, 0], [1, 1], [2, 2]], [[0, 2]])


@pytest.mark.parametrize("seg, idx", [([[0, 1], [1, 4]], "1"), ([[0, 1], [1, 2], [-1, 0]], "2"),
                                      ([[9, 0], [0, 1], [1, 9]], "0, 2")])
def test_error_segment_index_out_of_range(seg, idx):
    with pytest.raises(InputError, match=rf"segments {idx} refer to vertices outside 0\.\.3"):
        lepp.triangulate(SQ, seg)


@pytest.mark.parametrize("kw, pattern", [
    (dict(vertices=[[0, 0, 0], [1, 0, 0], [1, 1, 0]]), "shape"),
    (dict(vertices=[0, 1, 2, 3]), "shape"),
    (dict(vertices=[[[0, 0]], [[1, 0]], [[1, 1]]]), "shape"),
    (dict(vertices=[[0, 0], [1, 0], [1]]), "vertices"),
    (dict(vertices="abc"), "vertices"),
    (dict(vertices=SQ, segments=[[0, 1, 2]]), "segments must have shape"),
    (dict(vertices=SQ, segments=[0, 1]), "segments must have shape"),
    (dict(vertices=SQ, segments=[[0.5, 1]]), "integer"),
    (dict(vertices=SQ, segments=SQS, segment_markers=[1, 2]), "segment_markers"),
    (dict(vertices=SQ, segments=SQS, holes=[[0.5]]), "hole 0"),
    (dict(vertices=SQ, segments=SQS, holes=[[0.5, 0.5, 0.5]]), "hole"),
    (dict(vertices=SQ, segments=SQS, holes=[[0.5, np.nan]]), "hole"),
    (dict(vertices=SQ, segments=SQS, regions=[[0.5, 0.5]]), "regions"),
    (dict(vertices=SQ, segments=SQS, regions=[[0.5, np.nan, 1]]), "regions"),
])
def test_error_bad_shapes_and_values(kw, pattern):
    with pytest.raises(InputError, match=pattern):
        lepp.triangulate(**kw)


def test_error_empty_vertices():
    with pytest.raises(InputError):
        lepp.triangulate(np.zeros((0, 2)))


def test_error_hole_seed_outside_domain_names_hole():
    with pytest.raises(InputError, match=r"hole 1 at \(5, 5\) lies outside") as exc:
        lepp.triangulate(SQ, SQS, holes=[[0.5, 0.5], [5, 5]])
    assert exc.value.items == [1]
    with pytest.raises(InputError, match=r"hole 0 .*on a segment or vertex"):
        lepp.triangulate(SQ, SQS, holes=[[0.5, 0.0]])
    with pytest.raises(InputError, match=r"hole 0 .*on a segment or vertex"):
        lepp.triangulate(SQ, SQS, holes=[[1.0, 1.0]])


def test_error_holes_cover_everything():
    with pytest.raises(InputError, match="holes cover the whole domain"):
        lepp.triangulate(SQ, SQS, holes=[[0.5, 0.5]])
    ex = examples.get("plate")
    with pytest.raises(InputError, match="holes cover"):
        lepp.triangulate(ex["vertices"], ex["segments"], np.vstack([ex["holes"], [[0.1, 0.1]]]))


def test_error_degenerate_hole_ring():
    with pytest.raises(InputError, match="hole ring 0 is degenerate"):
        lepp.triangulate(SQ, SQS, holes=[[[0.2, 0.2], [0.4, 0.4], [0.6, 0.6]]])


@pytest.mark.parametrize("seg", [[[0, 1]], [[0, 1], [1, 2]], [[0, 1], [1, 2], [2, 3]],
                                 [[0, 2], [1, 3]]])
def test_error_segments_enclose_nothing(seg):
    with pytest.raises(InputError, match="enclose no region"):
        lepp.triangulate(SQ, seg)


def test_error_region_seed_outside_names_region():
    V, S = _two_rooms()
    with pytest.raises(InputError, match=r"region 1 .*outside") as exc:
        lepp.triangulate(V, S, regions=[[0.5, 0.5, 1.0], [3.0, 3.0, 2.0]])
    assert exc.value.items == [1]


def test_error_messages_list_few_items():
    V = np.zeros((30, 2))
    V[:, 0] = np.arange(30)
    V[:, 1] = np.arange(30) % 2
    V[::2, 1] = np.nan
    with pytest.raises(InputError, match=r"vertices 0, 2, 4, 6, 8, 10, 12, 14, \.\.\.") as exc:
        lepp.triangulate(V)
    assert list(exc.value.items) == list(range(0, 30, 2))


# ---------------------------------------------------------------------------
# regression fixtures (tests/regressions/*.json, kind "cdt")
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("case", regression_cases("cdt"))
def test_regression_fixture(case):
    run_regression_case(case)


def test_to_quadratic_native():
    """TriMesh.to_quadratic: shared midpoint nodes, Triangle's o2 node order."""
    import lepp
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    m = lepp.triangulate(sq, [[0, 1], [1, 2], [2, 3], [3, 0]], min_angle=25)
    P6, T6 = m.to_quadratic()
    assert T6.shape == (len(m.triangles), 6)
    assert np.array_equal(P6[:len(m.points)], m.points)
    edges = {tuple(sorted(e)) for t in m.triangles for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    assert len(P6) == len(m.points) + len(edges)
    for t, t6 in zip(m.triangles, T6):
        for k in range(3):
            a, b = t[(k + 1) % 3], t[(k + 2) % 3]
            assert np.allclose(P6[t6[3 + k]], 0.5 * (m.points[a] + m.points[b]))
