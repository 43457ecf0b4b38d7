"""Tests of the independent mesh invariant checkers (lepp.tri.check).

The checkers are tested on meshes built by hand here, never on lepp's output,
so that a bug in the mesher cannot mask a bug in the checker.
"""
import itertools
import math
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

try:
    from lepp.tri import check as C
except ImportError:  # not installed: use the source tree
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    from lepp.tri import check as C

from lepp.tri.check import MeshCheckError, check_mesh  # noqa: E402


# ---------------------------------------------------------------------------
# hand-built meshes
# ---------------------------------------------------------------------------

SQ = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
SQ_T1 = np.array([[0, 1, 2], [0, 2, 3]])          # diagonal 0-2
SQ_T2 = np.array([[0, 1, 3], [1, 2, 3]])          # diagonal 1-3
SQ_SEG = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])


def fan(k=8, r=1.0, centre=(0.0, 0.0)):
    ang = 2 * np.pi * np.arange(k) / k
    P = np.vstack([centre, np.c_[centre[0] + r * np.cos(ang), centre[1] + r * np.sin(ang)]])
    T = np.array([[0, 1 + i, 1 + (i + 1) % k] for i in range(k)])
    return P, T


def grid(nx, ny, x0=0.0, y0=0.0, h=1.0, diag=0, rng=None):
    """Tensor grid of (nx-1)*(ny-1) squares, each split by a diagonal.

    With ``rng`` the diagonal is random per square, else ``diag`` (0 or 1) for all."""
    xs = x0 + h * np.arange(nx)
    ys = y0 + h * np.arange(ny)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    P = np.c_[X.ravel(), Y.ravel()]
    idx = np.arange(nx * ny).reshape(nx, ny)
    a = idx[:-1, :-1].ravel()
    b = idx[1:, :-1].ravel()
    c = idx[1:, 1:].ravel()
    d = idx[:-1, 1:].ravel()
    if rng is not None:
        flip = rng.random(a.size) < 0.5
    else:
        flip = np.full(a.size, bool(diag))
    t1 = np.where(flip[:, None], np.c_[a, b, d], np.c_[a, b, c])
    t2 = np.where(flip[:, None], np.c_[b, c, d], np.c_[a, c, d])
    T = np.concatenate([t1, t2])
    ring = np.r_[idx[:, 0], idx[-1, 1:], idx[-2::-1, -1], idx[0, -2:0:-1]]
    B = np.c_[ring, np.roll(ring, -1)]
    area = (xs[-1] - xs[0]) * (ys[-1] - ys[0])
    return P, T, B, area


def raises(check, fn, *args, **kw):
    with pytest.raises(MeshCheckError, match=r"^\[" + check + r"\]") as ei:
        fn(*args, **kw)
    assert ei.value.check == check
    return ei.value


# ---------------------------------------------------------------------------
# valid meshes are accepted
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("T", [SQ_T1, SQ_T2])
def test_square_both_diagonals_accepted(T):
    st_ = check_mesh(SQ, T, input_vertices=SQ, input_segments=SQ_SEG, segments=SQ_SEG,
                     area=1.0, min_angle=45.0, holes=[[2.0, 2.0]])
    assert st_["n_triangles"] == 2 and st_["n_edges"] == 5
    assert st_["n_boundary_edges"] == 4 and st_["n_interior_edges"] == 1
    assert st_["euler_characteristic"] == 1
    assert abs(st_["area"] - 1.0) < 1e-15
    assert abs(st_["min_angle"] - 45.0) < 1e-9
    assert C.brute_force_delaunay_ok(SQ, T) == []


def test_fan_accepted():
    P, T = fan(8)
    st_ = check_mesh(P, T, delaunay=True, area=C.polygon_area([P[1:]]), min_angle=22.4)
    assert st_["n_boundary_edges"] == 8
    assert C.brute_force_delaunay_ok(P, T) == []


@pytest.mark.parametrize("x0,h", [(0.0, 1.0), (0.0, 1 / 7), (1e9, 0.1), (-3e7, 1e-3)])
def test_grid_random_diagonals_accepted(x0, h):
    rng = np.random.default_rng(1)
    P, T, B, area = grid(9, 7, x0=x0, y0=x0 / 3, h=h, rng=rng)
    st_ = check_mesh(P, T, input_segments=B, segments=B, area=area, min_angle=44.9)
    # every diagonal is cocircular with its neighbours: exact fallback or exact zero
    assert st_["n_delaunay_edges_checked"] > 0
    assert C.brute_force_delaunay_ok(P, T) == []


def test_grid_exact_fallback_used():
    P, T, B, area = grid(6, 6, x0=1e9, y0=1e9, h=0.1, diag=0)
    st_ = check_mesh(P, T, input_segments=B, segments=B, area=area)
    assert st_["n_exact_incircle"] >= 25                  # all 25 diagonals are cocircular


def test_exact_area_with_fraction():
    P, T, B, _ = grid(5, 4, h=1 / 3)
    exact = C.polygon_area([P[B[:, 0]]], exact=True)
    assert isinstance(exact, Fraction)
    st_ = C.check_area(P, T, exact)
    assert st_["area_exact"] == exact
    raises("area", C.check_area, P, T, exact + Fraction(1, 2 ** 80))


def test_polygon_area_with_hole():
    outer = [[0, 0], [4, 0], [4, 4], [0, 4]]
    hole = [[1, 1], [1, 2], [2, 2], [2, 1]]                # clockwise: orientation ignored
    assert C.polygon_area([outer, hole]) == 15.0
    assert C.polygon_area([outer[::-1]]) == 16.0


def test_mesh_with_hole():
    # 3x3 grid of unit squares with the middle one removed
    P, T, B, _ = grid(4, 4, diag=0)
    cx = P[T].mean(axis=1)
    keep = ~((cx[:, 0] > 1) & (cx[:, 0] < 2) & (cx[:, 1] > 1) & (cx[:, 1] < 2))
    T = T[keep]
    hole_ring = np.array([5, 9, 10, 6])                  # (1,1),(2,1),(2,2),(1,2)
    HB = np.c_[hole_ring, np.roll(hole_ring, -1)]
    segs = np.r_[B, HB]
    st_ = check_mesh(P, T, input_vertices=P, input_segments=segs, segments=segs,
                     area=C.polygon_area([P[B[:, 0]], P[hole_ring]]), holes=[[1.5, 1.5]])
    assert st_["euler_characteristic"] == 0
    raises("holes", check_mesh, P, T, holes=[[0.5, 0.25]])
    raises("holes", check_mesh, P, T, holes=[[0.5, 0.5]])     # on an interior edge
    check_mesh(P, T, holes=[[1.0, 1.5]])                      # on a boundary edge: fine


# ---------------------------------------------------------------------------
# corruptions are rejected, naming the check
# ---------------------------------------------------------------------------

def test_flipped_triangle():
    T = SQ_T1.copy()
    T[1] = T[1, [0, 2, 1]]
    e = raises("orientation", check_mesh, SQ, T)
    assert "triangle 1" in str(e) and "clockwise" in str(e)


def test_degenerate_triangle():
    P = np.array([[0.0, 0.0], [1.0, 1.0], [3.0, 3.0]])
    e = raises("orientation", C.check_orientation, P, [[0, 1, 2]])
    assert "degenerate" in str(e)


def test_bad_indices():
    raises("orientation", check_mesh, SQ, [[0, 1, 4]])
    raises("orientation", check_mesh, SQ, [[0, 1, -1]])
    raises("orientation", check_mesh, SQ, [[0, 1, 1]])
    raises("input", check_mesh, SQ, [[0.0, 1.0, 2.0]])


def test_duplicate_triangle():
    e = raises("conformity", check_mesh, SQ, np.r_[SQ_T1, SQ_T1[:1]])
    assert "duplicate" in str(e)


def test_duplicate_triangle_other_rotation():
    e = raises("conformity", C.check_conformity, SQ, np.r_[SQ_T1, SQ_T1[:1, [1, 2, 0]]])
    assert "duplicate" in str(e)


def test_non_manifold_edge():
    P = np.r_[SQ, [[0.5, -1.0], [0.5, 0.5]]]
    T = np.r_[SQ_T1, [[1, 0, 4]], [[0, 1, 5]]]
    e = raises("conformity", check_mesh, P, T)
    assert "used by 3" in str(e)


def test_same_orientation_edge():
    # triangles on the same side of an edge: overlap
    P = np.r_[SQ, [[0.5, 0.5]]]
    T = np.array([[0, 1, 2], [0, 1, 4]])
    e = raises("conformity", check_mesh, P, T)
    assert "same orientation" in str(e)


def test_vertex_link_winding_twice():
    # star heptagon {7/2}: every triangle ccw, every edge fine, centre turns twice
    k = 7
    ang = 2 * np.pi * 2 * np.arange(k) / k
    P = np.vstack([[0.0, 0.0], np.c_[np.cos(ang), np.sin(ang)]])
    T = np.array([[0, 1 + i, 1 + (i + 1) % k] for i in range(k)])
    C.check_orientation(P, T)
    e = raises("conformity", check_mesh, P, T)
    assert "turn" in str(e)


def test_coincident_vertices():
    P = np.r_[SQ, SQ[:1]]
    T = np.array([[0, 1, 2], [4, 2, 3]])
    e = raises("conformity", check_mesh, P, T)
    assert "same location" in str(e)


def test_not_delaunay():
    P = SQ.copy()
    P[3] = [0.2, 0.8]                          # inside the circumcircle of (0, 1, 2)
    e = raises("constrained_delaunay", check_mesh, P, SQ_T1, segments=SQ_SEG)
    assert "edge (0, 2)" in str(e) or "edge (2, 0)" in str(e)
    raises("delaunay", check_mesh, P, SQ_T1)
    assert C.brute_force_delaunay_ok(P, SQ_T1) != []
    # constraining the diagonal makes it a valid CDT, unless delaunay=True
    segs = np.r_[SQ_SEG, [[0, 2]]]
    check_mesh(P, SQ_T1, segments=segs)
    raises("delaunay", check_mesh, P, SQ_T1, segments=segs, delaunay=True)
    check_mesh(P, SQ_T1, segments=segs, constrained_delaunay=False)


def test_missing_vertex():
    V = np.r_[SQ, [[0.5, 0.5]]]
    e = raises("vertices", check_mesh, V, SQ_T1, input_vertices=V)
    assert "input vertex 4" in str(e)
    check_mesh(V, SQ_T1, input_vertices=V, allow_missing=[4])
    check_mesh(V, SQ_T1, input_vertices=V, allow_missing=np.arange(5) == 4)


def test_input_vertices_must_come_first():
    P = SQ[[1, 0, 2, 3]]
    T = np.array([[1, 0, 2], [1, 2, 3]])
    raises("vertices", check_mesh, P, T, input_vertices=SQ)
    check_mesh(P, T, input_vertices=SQ, input_first=False)


def test_merged_duplicate_vertices():
    V = np.r_[SQ, SQ[2:3]]                     # input vertex 4 duplicates vertex 2
    P = np.r_[SQ, [[7.0, 7.0]]]                # lepp may leave anything at row 4
    segs_in = np.array([[0, 1], [1, 4], [4, 3], [3, 0]])
    for merged in ({4: 2}, np.array([[4, 2]]), np.array([0, 1, 2, 3, 2])):
        check_mesh(P, SQ_T1, input_vertices=V, input_segments=segs_in, segments=SQ_SEG,
                   merged=merged)
    raises("vertices", check_mesh, P, SQ_T1, input_vertices=V)
    raises("vertices", check_mesh, P, SQ_T1, input_vertices=V, merged={4: 1})


def test_segment_not_covered():
    raises("segments", check_mesh, SQ, SQ_T2, input_segments=[[0, 2]])
    check_mesh(SQ, SQ_T1, input_segments=[[0, 2]])


def test_segment_edge_dropped_from_segments():
    e = raises("segments", check_mesh, SQ, SQ_T1, input_segments=SQ_SEG, segments=SQ_SEG[:3])
    assert "missing from `segments`" in str(e)


def test_segments_must_be_edges():
    e = raises("segments", check_mesh, SQ, SQ_T2, segments=np.r_[SQ_SEG, [[0, 2]]])
    assert "not mesh edges" in str(e)
    e = raises("segments", check_mesh, SQ, SQ_T1, input_segments=SQ_SEG,
               segments=np.r_[SQ_SEG, [[0, 2]]])
    assert "not lying on any input segment" in str(e)


def test_segment_chain_through_collinear_vertex():
    P = np.r_[SQ, [[0.5, 0.0]]]
    T = np.array([[0, 4, 3], [4, 1, 2], [4, 2, 3]])
    chain = np.array([[0, 4], [4, 1], [1, 2], [2, 3], [3, 0]])
    st_ = check_mesh(P, T, input_vertices=SQ, input_segments=SQ_SEG, segments=chain, area=1.0)
    assert st_["n_segment_edges"] == 5
    # without `segments`, the chain found is used as the constrained set
    check_mesh(P, T, input_vertices=SQ, input_segments=SQ_SEG)
    # the vertex 2**-60 off the segment: not exactly collinear
    P2 = P.copy()
    P2[4, 1] = 2.0 ** -60
    e = raises("segments", check_mesh, P2, T, input_vertices=SQ, input_segments=SQ_SEG)
    assert "input segment 0" in str(e)
    check_mesh(P2, T, input_vertices=SQ, input_segments=SQ_SEG, collinear_tol=1e-12)


def test_long_chain_on_segment():
    # segment along the bottom of a grid: chain of 30 edges, exact collinearity
    P, T, B, area = grid(31, 3, x0=0.25, h=0.1, rng=np.random.default_rng(5))
    corners = np.array([0, 30 * 3, 30 * 3 + 2, 2])
    segs_in = np.c_[corners, np.roll(corners, -1)]
    st_ = C.check_segments_covered(P, T, segs_in, B)
    assert st_["n_segment_edges"] == len(B)


def test_wrong_area():
    e = raises("area", check_mesh, SQ, SQ_T1, area=1.0 + 1e-6)
    assert "area" in str(e)
    check_mesh(SQ, SQ_T1, area=1.0 + 1e-12)


def test_min_angle():
    P = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.2], [0.5, -1.5]])
    T = np.array([[0, 1, 2], [1, 0, 3]])          # triangle 0 has angles of ~21.8 deg
    e = raises("min_angle", check_mesh, P, T, min_angle=30.0)
    assert "triangle 0" in str(e)
    st_ = check_mesh(P, T, min_angle=30.0, angle_exempt=[0])
    assert st_["min_angle"] == pytest.approx(math.degrees(2 * math.atan2(0.5, 1.5)))
    check_mesh(P, T, min_angle=30.0, angle_exempt=np.array([True, False]))
    check_mesh(P, T, min_angle=math.degrees(math.atan2(0.2, 0.5)))


def test_error_message_lists_first_items():
    P, T, B, _ = grid(5, 5, diag=0)
    T = T[:, [0, 2, 1]]                                   # all 32 clockwise
    e = raises("orientation", check_mesh, P, T)
    assert str(e).count("triangle") == 1 + C._MAX_ITEMS and "and 27 more" in str(e)
    assert len(e.items) == 32


# ---------------------------------------------------------------------------
# exact predicates against Fraction
# ---------------------------------------------------------------------------

def _F(p):
    return (Fraction(float(p[0])), Fraction(float(p[1])))


def _orient_frac(a, b, c):
    a, b, c = _F(a), _F(b), _F(c)
    d = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (d > 0) - (d < 0)


def _incircle_frac(a, b, c, d):
    rows = []
    for p in (a, b, c):
        x, y = _F(p)
        dx, dy = _F(d)
        rows.append((x - dx, y - dy, (x - dx) ** 2 + (y - dy) ** 2))
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = rows
    det = a0 * (b1 * c2 - b2 * c1) - a1 * (b0 * c2 - b2 * c0) + a2 * (b0 * c1 - b1 * c0)
    return (det > 0) - (det < 0)


def test_orient_near_collinear_exact():
    rng = np.random.default_rng(2)
    m = 400
    off = rng.choice([0.0, 1e9, -1e-5, 1e15], size=(m, 1))
    a = off + rng.random((m, 2))
    c = off + rng.random((m, 2))
    t = rng.random((m, 1))
    b = a + t * (c - a)                       # rounded: almost collinear
    b[::4] = (a[::4] + c[::4]) / 2            # sometimes exactly the midpoint
    sign, _, n_exact = C._orient(a, b, c)
    assert n_exact > m // 4
    want = [_orient_frac(a[i], b[i], c[i]) for i in range(m)]
    assert sign.tolist() == want
    assert set(want) == {-1, 0, 1}


def test_orient_tiny_and_huge_coordinates():
    # outside the float filter's safe range: must go exact, not over/underflow
    for s in (2.0 ** -1060, 2.0 ** -700, 2.0 ** 600, 1e300):
        a = np.array([[0.0, 0.0]])
        b = np.array([[3 * s, s]])
        c = np.array([[s, -s]])
        assert C.orient_sign(a, b, c).tolist() == [_orient_frac(a[0], b[0], c[0])] == [-1]
        assert C.orient_sign(a, c, b).tolist() == [1]


def test_incircle_near_cocircular_offset_1e9():
    X = 1e9
    base = np.array([[X, X], [X + 3e8, X], [X + 3e8, X + 3e8], [X, X + 3e8]])
    cases = []
    for k in range(-3, 4):
        q = base.copy()
        v = q[3, 1]
        for _ in range(abs(k)):
            v = np.nextafter(v, np.inf if k > 0 else -np.inf)
        q[3, 1] = v
        cases.append(q)
    Q = np.array(cases)
    sign, n_exact = C._incircle(Q[:, 0], Q[:, 1], Q[:, 2], Q[:, 3])
    assert n_exact == len(cases)                          # all ambiguous in float
    want = [_incircle_frac(*q) for q in Q]
    assert sign.tolist() == want == [1, 1, 1, 0, -1, -1, -1]
    # as meshes: diagonal 0-2, vertex 3 moved by k ulps
    for q, w in zip(Q, want):
        bf = C.brute_force_delaunay_ok(q, SQ_T1)
        if w > 0:                                             # 3 inside circle(0,1,2)
            raises("delaunay", check_mesh, q, SQ_T1)
            assert bf != []
        else:
            check_mesh(q, SQ_T1)
            assert bf == []
        # the other diagonal is Delaunay exactly when this one is not (or cocircular)
        if w < 0:
            raises("delaunay", check_mesh, q, SQ_T2)
        else:
            check_mesh(q, SQ_T2)


def test_incircle_random_near_cocircular():
    rng = np.random.default_rng(3)
    m = 300
    cen = rng.choice([0.0, 1e9, 12345.678], size=(m, 1, 1)) + rng.random((m, 1, 2))
    r = rng.choice([1e-3, 1.0, 1e4], size=(m, 1, 1))
    th = np.sort(rng.random((m, 4)) * 2 * np.pi, axis=1)[:, :, None]
    Q = cen + r * np.concatenate([np.cos(th), np.sin(th)], axis=2)   # rounded: ~cocircular
    sign, n_exact = C._incircle(Q[:, 0], Q[:, 1], Q[:, 2], Q[:, 3])
    assert n_exact > 0
    want = [_incircle_frac(*q) * _orient_frac(*q[:3]) for q in Q]
    got = (sign * C.orient_sign(Q[:, 0], Q[:, 1], Q[:, 2])).tolist()
    assert got == want


def test_dyadic_rows_exact():
    F = np.array([[0.1, -2.5e-300, 0.0, 1e300, 5e-324, -0.0]])
    X = C._dyadic_rows(F)
    mant, expo = np.frexp(F[F != 0])
    K = int((expo - 53).min())
    back = [Fraction(int(x)) * Fraction(2) ** K for x in X[0]]
    assert back == [Fraction(float(v)) for v in F[0]]


# ---------------------------------------------------------------------------
# checker vs brute force on perturbed grids
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("seed", range(6))
def test_local_check_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    P, T, B, area = grid(6, 6, x0=[0.0, 1e9][seed % 2], h=1.0, rng=rng)
    inner = np.ones(len(P), bool)
    inner[B[:, 0]] = False                                 # keep the hull convex
    P = P.copy()
    P[inner] += rng.normal(scale=[0.0, 1e-9, 0.05][seed % 3] * (1 + seed % 2), size=(inner.sum(), 2))
    C.check_orientation(P, T)   # the fixed seeds fold no triangle (a fold would fail here)
    bf = C.brute_force_delaunay_ok(P, T)
    if bf:
        raises("delaunay", check_mesh, P, T, area=area, area_rtol=1e-6)
    else:
        check_mesh(P, T, area=area, area_rtol=1e-6)


# ---------------------------------------------------------------------------
# hypothesis: brute-force Delaunay triangulations are accepted
# ---------------------------------------------------------------------------

def brute_delaunay(P):
    """All triples with an empty circumcircle (general position assumed).

    Returns ccw triangles, or None if the points are not in general position
    (three collinear or four cocircular)."""
    n = len(P)
    F = [_F(p) for p in P]

    def orient(i, j, k):
        a, b, c = F[i], F[j], F[k]
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def incircle(i, j, k, m):
        rows = []
        for p in (F[i], F[j], F[k]):
            x, y = p[0] - F[m][0], p[1] - F[m][1]
            rows.append((x, y, x * x + y * y))
        (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = rows
        return a0 * (b1 * c2 - b2 * c1) - a1 * (b0 * c2 - b2 * c0) + a2 * (b0 * c1 - b1 * c0)

    tris = []
    for i, j, k in itertools.combinations(range(n), 3):
        o = orient(i, j, k)
        if o == 0:
            return None
        if o < 0:
            j, k = k, j
        ok = True
        for m in range(n):
            if m in (i, j, k):
                continue
            s = incircle(i, j, k, m)
            if s == 0:
                return None
            if s > 0:
                ok = False
                break
        if ok:
            tris.append((i, j, k))
    return np.array(tris, dtype=np.int64).reshape(-1, 3)


def convex_hull(P):
    """Gift wrapping with exact orientation; returns vertex indices ccw."""
    F = [_F(p) for p in P]
    start = min(range(len(P)), key=lambda i: (F[i][0], F[i][1]))
    hull = [start]
    while True:
        cur = hull[-1]
        cand = (cur + 1) % len(P)
        for m in range(len(P)):
            a, b, c = F[cur], F[cand], F[m]
            if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) < 0:
                cand = m
        if cand == start:
            return hull
        hull.append(cand)


coord = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(pts=st.lists(st.tuples(coord, coord), min_size=3, max_size=8, unique=True),
       offset=st.sampled_from([0.0, 1e9, -7.5]), scale=st.sampled_from([1.0, 1e-6, 1e3]))
def test_hypothesis_brute_force_delaunay_accepted(pts, offset, scale):
    P = offset + scale * np.array(pts)
    assume(len(np.unique(P, axis=0)) == len(P))
    T = brute_delaunay(P)
    assume(T is not None)
    hull = convex_hull(P)
    area = C.polygon_area([P[hull]], exact=True)
    B = np.c_[hull, np.roll(hull, -1)]
    st_ = check_mesh(P, T, input_vertices=P, input_segments=B, segments=B, delaunay=True,
                     area=area)
    assert st_["n_triangles"] == len(T)
    assert C.brute_force_delaunay_ok(P, T) == []
    # flipping any interior edge breaks it, as orientation (non-convex quad) or Delaunay
    mesh = C._Mesh(P, T)
    E = mesh.edges
    for h1, h2 in zip(E.h1.tolist(), E.h2.tolist()):
        a, b, c, d = E.u[h1], E.v[h1], E.w[h1], E.w[h2]
        T2 = T.copy()
        T2[h1 // 3] = [c, a, d]
        T2[h2 // 3] = [d, b, c]
        with pytest.raises(MeshCheckError) as ei:
            check_mesh(P, T2, delaunay=True, area=area)
        assert ei.value.check in ("orientation", "delaunay")
        if ei.value.check == "delaunay":
            assert C.brute_force_delaunay_ok(P, T2) != []


def test_moderate_grid():
    # 44k triangles through every check (no wall-clock bound: the suite's run time is
    # what shows a checker gone quadratic)
    P, T, B, area = grid(150, 150, h=1 / 149, rng=np.random.default_rng(9))
    st_ = check_mesh(P, T, input_vertices=P, input_segments=B, segments=B,
                     area=area, min_angle=44.99)
    assert st_["n_triangles"] == 2 * 149 * 149
