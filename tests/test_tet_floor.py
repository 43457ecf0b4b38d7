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



def _nearest(P):
    from scipy.spatial import cKDTree
    d, _ = cKDTree(P).query(P, k=2)
    return d[:, 1]


def _spy_optimize(monkeypatch):
    """Wrap tet/optimize.optimize: record the points before it, the floor it is given
    and its report."""
    from lepp.tet import optimize as O
    from lepp.tet.mesh import FIRST
    box = {}
    real = O.optimize

    def spy(eng, imp, **kw):
        box["before"] = eng.S.P[FIRST:eng.nv].copy()
        box["floor2"] = imp.floor2
        box["rep"] = real(eng, imp, **kw)
        return box["rep"]

    monkeypatch.setattr(O, "optimize", spy)
    return box


def test_sliver_removal_keeps_the_floor(monkeypatch):
    """fan_cube(30) with sliver removal (the default): main e2814de's smoothing moved
    367 vertices to less than the floor (1.7e-12) from another one, the closest
    4.8e-14, and to 5.7e-13 from the corner at the origin (under half the floor).  Now
    a move keeps the vertex's distance to the faces of its star opposite it and its
    shortest edge at least the floor (tet/optimize.star_far): none of the 4,259 moved
    vertices ends within the floor of another vertex.  (The improvement itself leaves 462 vertices
    within the floor of another before the sliver removal, the closest 4.8e-14 apart:
    it keeps a new point half the floor from the ends of the edge it splits only.)"""
    box = _spy_optimize(monkeypatch)
    kw, vol = fan_cube(30)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_vertices=10000,
                            merge_coplanar=False)
    V = kw["vertices"]
    floor = R.resolution_floor(V)
    assert box["floor2"] == floor ** 2
    assert sum(box["rep"]["moves"]) > 1000
    P0, P = box["before"], m.points
    d0 = _nearest(P0)
    assert d0.min() < floor / 2                # the improvement's cascade is there
    near = _nearest(P)
    assert near.min() >= min(floor, d0.min())
    moved = np.flatnonzero(np.any(P[:len(P0)] != P0, axis=1))
    changed = np.r_[moved, np.arange(len(P0), len(P))]
    assert len(moved) > 1000
    assert (np.linalg.norm(P[moved], axis=1) < 1e-10).sum() > 100   # next to the corner
    assert near[changed].min() >= floor
    assert np.linalg.norm(P[len(V):], axis=1).min() >= floor / 2
    check_plc_tetmesh(m.points, m.tets, m.neighbors, V, kw["facets"], volume=vol,
                      delaunay=False)


def _moves_with_floor(eng, floor2, verts, boundary):
    """Each vertex of verts moved by the sliver removal's kernel (optimize.smooth_vertex,
    or bsmooth.smooth_boundary_vertex) from the same state with no floor and with
    floor2, then put back: (vertex, shortest edge before, nearest vertex after the move
    with the floor, with none) for those that moved either way."""
    from lepp.tet import bsmooth as BS
    from lepp.tet import optimize as O
    from lepp.tet.mesh import FIRST
    S, B = eng.S, eng.B
    FIXED = np.zeros(len(S.P), np.uint8)
    FIXED[:FIRST + eng.n_input] = 1
    STAR = np.zeros(4096, np.int32)
    PL, PLOK = BS.facet_planes(eng)
    BW = BS.new_bwork()
    Q = S.P[FIRST:eng.nv]
    out = []
    stamp = 1
    for v in verts:
        x0 = S.P[v].copy()
        e0 = np.sort(np.linalg.norm(Q - x0, axis=1))[1]
        got = []
        for f2 in (floor2, 0.0):
            B.VIS[:] = 0
            if boundary:
                g, _, _ = BS.smooth_boundary_vertex(S.P, S.T, S.NB, S.VT, B.IN, B.FM, B.VIS,
                                                    stamp, STAR, BW, PL, PLOK, v, 16,
                                                    np.int64(v + 7), FIXED, 0.0, 0.0, f2)
            else:
                g, _ = O.smooth_vertex(S.P, S.T, S.NB, S.VT, B.IN, B.FM, B.VIS, stamp, STAR,
                                       v, 16, np.int64(v + 7), FIXED, 0.0, 0.0, f2)
            d = np.linalg.norm(Q - S.P[v], axis=1)
            d[v - FIRST] = np.inf
            got.append(d.min() if g > 0 else None)
            S.P[v] = x0
        if got[0] is not None or got[1] is not None:
            out.append((v, e0, got[0], got[1]))
    return out


def test_sliver_removal_floor_that_binds(monkeypatch):
    """The smoothing kernels on the mesh sliver removal starts from (stl_block_hole,
    min_dihedral 15, vol / 300), each vertex moved from the same state with a floor of
    the median edge and with none: with the floor, a moved vertex ends at
    least min(floor, its shortest edge before) from every vertex (brute force over all
    of them; facet and segment points through the domain, which on this part is every
    way); without it some moves would end closer (the floor binds), and some moves are
    taken with the floor too (measured: 38 interior and 44 boundary moves with the
    floor; without it 277 and 139 end closer)."""
    from lepp.tet import optimize as O
    from lepp.tet.mesh import FIRST
    res = {}
    inner = O.optimize

    def run(eng, imp, **kw):
        S = eng.S
        ns = int(eng.CT[R.CT_SLOTS])
        T4 = S.T[:4 * ns].reshape(-1, 4)
        alive = (S.ALIVE[:ns] == 1) & (eng.B.IN[:ns] != 0) & np.all(T4 > 0, axis=1)
        E = np.unique(np.sort(np.concatenate([T4[alive][:, [i, j]] for i in range(4)
                                              for j in range(i + 1, 4)]), axis=1), axis=0)
        med = float(np.median(np.linalg.norm(S.P[E[:, 0]] - S.P[E[:, 1]], axis=1)))
        floor = med
        free = np.arange(FIRST + eng.n_input, eng.nv)
        onb = np.zeros(len(S.P), bool)
        FM = eng.B.FM[:4 * ns].reshape(-1, 4)
        t, k = np.nonzero((FM != 0) & alive[:, None])
        for j in range(4):
            sel = k != j
            onb[T4[t[sel], j]] = True
        res["floor"] = floor
        res["inner"] = _moves_with_floor(eng, floor ** 2, free[~onb[free]][:600], False)
        res["bnd"] = _moves_with_floor(eng, floor ** 2, free[onb[free]][:600], True)
        return inner(eng, imp, **kw)

    monkeypatch.setattr(O, "optimize", run)
    kw, vol = Z.stl_block_hole()
    lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300)
    floor = res["floor"]
    for name in ("inner", "bnd"):
        out = res[name]
        with_floor = [(e0, d) for v, e0, d, d0 in out if d is not None]
        assert len(with_floor) > 20, (name, len(with_floor))
        assert all(d >= min(floor, e0) for e0, d in with_floor)
        closer = [d0 for v, e0, d, d0 in out if d0 is not None and d0 < min(floor, e0)]
        assert len(closer) > 5, (name, len(closer))


def test_insert_star_keeps_the_floor():
    """flip.insert_star on test_tet_flips' flat tetrahedron under a ridge: with no floor
    the new vertex goes in, at d from the nearest vertex and h from the nearest face of
    its star opposite it; with a floor above d it does not (nothing changes); with one
    below min(d, h) it goes in (the random candidates follow the best one so far, which
    may then differ), at least the floor from every vertex and face."""
    from lepp.tet import flip as FL
    from lepp.tet.optimize import apex_near2
    from test_tet_flips import _engine, _result
    from lepp._codes import OK
    X = np.array([[-1, 0, 0], [1, 0, 0], [0, 1, 0.16], [0, -1, 0.16], [0, 0, 1.5]], float)

    def insert(floor2):
        eng = _engine(X, [[0, 1, 2, 3], [0, 2, 3, 4], [1, 2, 3, 4]])
        t = [s for s in range(3) if sorted(eng.tet_verts(s)) == [1, 2, 3, 4]][0]
        nv = eng.nv
        eng.S.P[nv] = 0.0
        code, gain, _ = FL.insert_star(eng.S, eng.W, eng.CT, eng.B, FL.new_flip_work(), t,
                                       nv, 0.0, 0.0, 0.5, 32, np.int64(88172645), floor2)
        if code != OK:
            return None
        eng.nv += 1
        P, T, _, _ = _result(eng)
        v = len(P) - 1
        h = min(apex_near2(P, v, *[int(x) for x in r if x != v])[1]
                for r in T if v in r) ** 0.5
        return P[v], _nearest(P)[-1], h
    x, d, h = insert(0.0)
    assert d > 0.1 and 0 < h < d
    assert insert((1.01 * d) ** 2) is None
    got = insert((0.9 * h) ** 2)
    assert got is not None and min(got[1], got[2]) >= 0.9 * h
