"""The 3D improvement's resolution floor (refine3d.resolution_floor, tet/improve.py
_too_short) and the grid index of the protected corners (refine3d._in_balls,
_corner_grids), issue 14."""
import numpy as np

import lepp
import plc3d_shapes as Z
from lepp import refine3d as R
from lepp.tet.check import check_plc_tetmesh


def fan_cube(k):
    """The unit cube whose bottom face is a fan of k triangle facets from the origin
    (sectors of about 90 / k degrees between coplanar facets), the rim on the edges
    x = 1 and y = 1 of the face."""
    rim = []
    for t in np.linspace(0, np.pi / 2, k + 1):
        x, y = np.cos(t), np.sin(t)
        rim.append([x / max(x, y), y / max(x, y), 0.0])
    rim = np.array(rim)
    if not np.any(np.all(np.abs(rim - [1, 1, 0]) < 1e-12, axis=1)):
        i = int(np.searchsorted(np.arctan2(rim[:, 1], rim[:, 0]), np.pi / 4))
        rim = np.r_[rim[:i], [[1.0, 1.0, 0.0]], rim[i:]]
    n = len(rim)
    V = np.r_[[[0.0, 0, 0]], rim, [[0.0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]]
    top = n + 1
    F = [[0, j + 2, j + 1] for j in range(n - 1)]
    F += [[top, top + 1, top + 2, top + 3], [0, 1, top + 1, top], [n, 0, top, top + 3],
          [j + 1 for j in range(n) if abs(rim[j, 0] - 1) < 1e-12] + [top + 2, top + 1],
          [j + 1 for j in range(n) if abs(rim[j, 1] - 1) < 1e-12] + [top + 3, top + 2]]
    return dict(vertices=V, facets=F), 1.0


def test_resolution_floor_value():
    X = np.array([[0, 0, 0], [2, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    assert R.resolution_floor(X) == R.FLOOR * np.sqrt(6.0)
    assert R.resolution_floor(X + 1e6) == R.resolution_floor(X)
    # never below the exact predicates' range
    from lepp.mesh3d import MIN_EXTENT
    assert R.MIN_EXTENT == MIN_EXTENT
    assert R.resolution_floor(X * 1e-40) == MIN_EXTENT


def test_fan_corner_at_the_origin_stops_at_the_floor():
    """30 facet sectors of 3 degrees at the origin, no volume bound (so no protected
    corner): the splits towards the corner cascade.  Boundary edges were not split
    below 1e-6 of their coordinates only, which never binds at the origin: main
    615dcf8 put 3,813 points within 1e-9 of the diameter of the corner, the closest
    3.1e-16 away (31,296 vertices without the budget: 25,068 within 1e-9, the closest
    1.7e-52, smallest dihedral 0.00).  With the floor (1.7e-12 here) no edge shorter
    than it is split, a new point is at least half of it from the ends of the edge
    it splits, and the targets stopped there are given up and counted: not complete.
    The sectors stay separate facets (merge_coplanar=False: merged, the bottom is one
    square and nothing cascades)."""
    kw, vol = fan_cube(30)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_vertices=10000, optimize=False,
                            merge_coplanar=False)
    V = kw["vertices"]
    floor = R.resolution_floor(V)
    d = np.linalg.norm(m.points[len(V):], axis=1)
    assert d.min() >= 0.5 * floor, (d.min(), floor)
    assert (d < 1e-9 * np.sqrt(3.0)).sum() > 0          # the cascade is there
    imp = m.report["improvement"]
    assert imp["given_up_why"]["resolution"] > 0
    assert imp["resolution_floor"] >= imp["given_up_why"]["resolution"]
    assert not m.complete and imp["still_bad"] > 0
    check_plc_tetmesh(m.points, m.tets, m.neighbors, V, kw["facets"], volume=vol,
                      delaunay=False)


def _loop(X, C, rad):
    """main 615dcf8's _protected ball test, one corner at a time."""
    inside = np.zeros(len(X), bool)
    for c in range(len(C)):
        inside |= (((X - C[c]) ** 2).sum(axis=2) < rad[c] ** 2).all(axis=1)
    return inside


def test_in_balls_is_the_loop_bit_for_bit():
    """Balls of radii from 1e-7 to 1 (several grid classes) and tetrahedra about them,
    many with vertices within rounding of the sphere (where 1-ulp differences in the
    squared radius would show: the numpy scalar's rad ** 2 differs from rad * rad in
    the last bit for about 0.1% of values), and far away."""
    rng = np.random.default_rng(5)
    k = 300
    C = rng.uniform(-1, 1, (k, 3)) * 10.0 ** rng.integers(-3, 3, (k, 1))
    rad = 10.0 ** rng.uniform(-7, 0, k)
    grids = R._corner_grids(C, rad)
    assert len(grids) >= 3
    c = rng.integers(0, k, 10000)
    u = rng.normal(size=(10000, 4, 3))
    u /= np.linalg.norm(u, axis=2)[:, :, None]
    s = np.where(rng.random((10000, 4, 1)) < 0.5, 1.0 + rng.normal(0, 1e-15, (10000, 4, 1)),
                 rng.uniform(0, 1.2, (10000, 4, 1)))
    X = C[c][:, None] + rad[c][:, None, None] * s * u
    X = np.r_[X, rng.uniform(-100, 100, (2000, 4, 3))]
    ref = _loop(X, C, rad)
    got = R._in_balls(X, C, grids)
    assert ref.sum() > 1000 and (~ref).sum() > 1000
    assert np.array_equal(ref, got)
    # on the sphere exactly (the squared distance is rad * rad): inside where the
    # scalar's rad ** 2 rounds above it, as in the loop
    r = 10.0 ** rng.uniform(-3, 3, 100000)
    odd = r[np.array([x ** 2 for x in r]) != r * r]
    assert len(odd) > 20
    E = np.array([[[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]])
    seen = set()
    for x in odd[:40]:
        C1, r1 = np.zeros((1, 3)), np.array([x])
        ref = _loop(E * x, C1, r1)
        assert np.array_equal(R._in_balls(E * x, C1, R._corner_grids(C1, r1)), ref)
        seen.add(bool(ref[0]))
    assert seen == {True, False}


def _plate_improver(monkeypatch, n):
    """The _Improver of a fine STL-style plate (strip_plate(n)), captured before it
    runs (the run is stopped there)."""
    box = {}

    class Stop(Exception):
        pass

    def run(self):
        box["imp"] = self
        raise Stop

    monkeypatch.setattr(R._Improver, "run", run)
    kw, vol = strip_plate(n)
    try:
        lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 1000,
                            merge_coplanar=False)
    except Stop:
        pass
    return box["imp"]


def strip_plate(n, h=0.2):
    """[0, 1] x [0, 1] x [0, h], every facet a triangle: top and bottom each a strip of
    2 n thin triangles between y = 0 and y = 1 (corners of about 1/n radians between
    coplanar facets), the sides y = 0 and y = 1 strips of 2 n triangles, x = 0 and
    x = 1 two triangles each."""
    x = np.linspace(0, 1, n + 1)
    m = n + 1
    P = np.array([[xi, y, z] for z in (0.0, h) for y in (0.0, 1.0) for xi in x])

    def idx(z, y, i):
        return (2 * z + y) * m + i
    F = []
    for z in (0, 1):
        for i in range(n):
            a, b, c, d = idx(z, 0, i), idx(z, 0, i + 1), idx(z, 1, i + 1), idx(z, 1, i)
            t = [[a, b, d], [b, c, d]]
            F += t if z == 1 else [u[::-1] for u in t]
    for y in (0, 1):
        for i in range(n):
            a, b, c, d = idx(0, y, i), idx(0, y, i + 1), idx(1, y, i + 1), idx(1, y, i)
            t = [[a, b, c], [a, c, d]]
            F += t if y == 0 else [u[::-1] for u in t]
    for i in (0, n):
        a, b, c, d = idx(0, 0, i), idx(0, 1, i), idx(1, 1, i), idx(1, 0, i)
        t = [[a, b, c], [a, c, d]]
        F += t if i == 0 else [u[::-1] for u in t]
    return dict(vertices=P, facets=F), h


def test_plate_with_thousands_of_protected_corners(monkeypatch):
    """strip_plate(500): 1,996 protected corners.  The grid query gives the loop's
    result on the mesh's tetrahedra and on small tetrahedra about the corners (measured
    in a run of that plate, 20,000 vertices: 142 s in the loop, 1.4 s with the grid,
    6,527 calls)."""
    imp = _plate_improver(monkeypatch, 500)
    C, rad = imp.protect
    assert len(C) > 1500
    eng = imp.eng
    ns = int(eng.CT[R.CT_SLOTS])
    slots = np.flatnonzero((eng.S.ALIVE[:ns] == 1) & (eng.B.IN[:ns] != 0))
    X = eng.S.P[eng.S.T.reshape(-1, 4)[slots[::4]]]
    rng = np.random.default_rng(2)
    c = rng.integers(0, len(C), 4000)
    Y = C[c][:, None] + rad[c][:, None, None] * rng.uniform(-0.7, 0.7, (4000, 4, 3))
    X = np.r_[X, Y]
    ref = _loop(X, C, rad)
    got = R._in_balls(X, C, imp.protect_grid)
    assert ref.sum() > 1000
    assert np.array_equal(ref, got)
    # per call on batches of 32 slots (the driver's batches are the new tetrahedra of
    # one insertion); the speed is a benchmark's matter (docs/benchmarks.md), not a test's
    for x in X[:320].reshape(10, 32, 4, 3):
        assert np.array_equal(_loop(x, C, rad), R._in_balls(x, C, imp.protect_grid))


def test_protected_in_a_run_is_the_loop(monkeypatch):
    """Every _protected call of a real run (pole fans of a UV spheroid, 62 protected
    corners, test_tet_curved) answers as the loop over the corners."""
    calls = {"n": 0, "hits": 0}
    grid = R._Improver._protected

    def both(self, slots):
        a = grid(self, slots)
        C, rad = self.protect
        X = self.eng.S.P[self.eng.S.T.reshape(-1, 4)[slots]]
        ref = _loop(X, C, rad)
        got = R._in_balls(X, C, self.protect_grid)
        assert np.array_equal(ref, got)
        assert not (a & ~got).any()      # a: inside and within the volume bound
        calls["n"] += 1
        calls["hits"] += int(got.sum())
        return a

    monkeypatch.setattr(R._Improver, "_protected", both)
    kw, vol = Z.big_surface(30, 6)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300, optimize=False,
                            merge_coplanar=False)
    assert m.report["improvement"]["protected"]["skipped"] > 0
    assert calls["n"] > 100 and calls["hits"] > 100
