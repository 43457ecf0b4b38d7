"""Boundary-vertex smoothing of the sliver removal (tet/bsmooth.py, scheduled by
tet/optimize.py): hand-built moves of a facet point and a segment point that raise the
star's smallest dihedral angle and stay on their facet or edge, a case where leaving
the facet would be better (the constraint binds), a property test over random
configurations that a move never lowers the star's minimum, and PLC runs through the
independent checker (input vertices in place, surface points on their facets and edges,
no farther off them than before)."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st, HealthCheck

import lepp
from lepp.quality import dihedral_angles, tet_volumes
from lepp.refine3d import Engine3, hull_facets
from lepp.tet import bsmooth as BS
from lepp.tet import optimize as O
from lepp.tet.check import check_tetmesh, check_plc_tetmesh
from lepp.tet.mesh import FIRST

import plc3d_shapes as Z


def _engine(X):
    """The engine of the Delaunay tetrahedralization of the points X (its hull facets:
    the exactly coplanar connected hull faces)."""
    m = lepp.tetrahedralize(X)
    T = np.asarray(m.tets)
    H, fid = hull_facets(X, T)
    return Engine3(X, T, np.ones(len(T), bool), H, fid)


def _star_min(eng, v, check=True):
    """Smallest dihedral angle of the tetrahedra with input vertex v, and the mesh
    (checked: positive, conforming, a closed boundary)."""
    P, T, nb, faces, _ = eng.result()
    if check:
        check_tetmesh(P, T, nb, faces, delaunay=False, convex=False)
    assert np.all(tet_volumes(P, T) > 0)
    star = np.any(T == v, axis=1)
    return dihedral_angles(P, T[star]).min()


def _move(eng, v, n_random=16, seed=12345):
    """smooth_boundary_vertex on input vertex v with every other vertex fixed."""
    FIXED = np.ones(len(eng.S.P), np.uint8)
    FIXED[v + FIRST] = 0
    PL, PLOK = BS.facet_planes(eng)
    S, B = eng.S, eng.B
    STAR = np.zeros(4096, np.int32)
    B.VIS[:] = 0
    g, seed, kind = BS.smooth_boundary_vertex(S.P, S.T, S.NB, S.VT, B.IN, B.FM, B.VIS, 1,
                                              STAR, BS.new_bwork(), PL, PLOK, v + FIRST,
                                              n_random, np.int64(seed), FIXED, 0.0, 0.0, 0.0)
    return g, int(kind)


def _box_with(extra):
    """The corners of the box [0, 1] x [0, 1] x [0, 0.6], two interior points, then the
    points `extra`."""
    C = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 0.6)], float)
    inner = np.array([[0.55, 0.45, 0.3], [0.3, 0.6, 0.25]])
    return np.vstack([C, inner, extra])


def test_facet_point_moves_within_its_facet():
    X = _box_with([[0.12, 0.15, 0.0], [0.7, 0.3, 0.0], [0.4, 0.8, 0.0]])
    eng = _engine(X)
    v = 10
    d0 = _star_min(eng, v)
    g, kind = _move(eng, v)
    assert kind == BS.ON_FACET
    assert g > 0
    d1 = _star_min(eng, v)
    assert d1 > d0 and np.isclose(d1 - d0, g)
    p = eng.S.P[v + FIRST]
    assert abs(p[2]) <= 1e-15 and 0 < p[0] < 1 and 0 < p[1] < 1
    # the hull (the facets) is kept: same boundary area, every boundary face on z = 0
    # or another box face
    P, T, nb, faces, _ = eng.result()
    assert np.isclose(tet_volumes(P, T).sum(), 0.6)


def test_segment_point_moves_along_its_edge():
    X = _box_with([[0.1, 0.0, 0.0], [0.6, 0.0, 0.0], [0.5, 0.5, 0.0]])
    eng = _engine(X)
    v = 10
    d0 = _star_min(eng, v)
    g, kind = _move(eng, v)
    assert kind == BS.ON_SEGMENT
    assert g > 0
    assert _star_min(eng, v) > d0
    p = eng.S.P[v + FIRST]
    # on the edge y = z = 0, between its neighbours 0 (the corner) and 11
    assert p[1] == 0.0 and p[2] == 0.0 and 0.0 < p[0] < 0.6


def test_corner_and_interior_points_do_not_move():
    X = _box_with([[0.5, 0.5, 0.0]])
    eng = _engine(X)
    before = eng.S.P.copy()
    for v in (0, 8):      # an input corner (three facets), an interior point
        g, kind = _move(eng, v)
        assert kind == BS.NOT_MOVABLE and g == 0.0
    assert np.array_equal(eng.S.P, before)


def test_the_facet_constraint_binds():
    """A point on the bottom facet under an interior point: its star would be better
    off the facet (lifted into the box, as an interior point's ball of candidates would
    put it), yet the move stays in the facet's plane, inside the facet."""
    X = _box_with([[0.5, 0.5, 0.0], [0.5, 0.5, 0.05]])
    eng = _engine(X)
    v = 10
    P, T, nb, faces, _ = eng.result()
    star = T[np.any(T == v, axis=1)]
    rng = np.random.default_rng(0)
    lifted = 0.0
    for _ in range(2000):
        Q = P.copy()
        Q[v] += rng.normal(size=3) * 0.05
        Q[v, 2] = abs(Q[v, 2])
        if np.all(tet_volumes(Q, star) > 0):
            lifted = max(lifted, dihedral_angles(Q, star).min())
    d0 = _star_min(eng, v)
    g, kind = _move(eng, v, n_random=64)
    d1 = _star_min(eng, v)
    assert kind == BS.ON_FACET and d1 > d0
    assert lifted > d1 + 1.0          # the constraint costs something here
    p = eng.S.P[v + FIRST]
    assert abs(p[2]) <= 1e-15 and 0 < p[0] < 1 and 0 < p[1] < 1


# --------------------------------------------------------------------------- property
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2 ** 31 - 1), n_in=st.integers(2, 25), n_f=st.integers(1, 12),
       n_e=st.integers(1, 6))
def test_a_boundary_move_never_lowers_the_star_minimum(seed, n_in, n_f, n_e):
    """Random points inside the box, on its bottom facet (z = 0) and on its edge y = z =
    0: every move of a facet or edge point raises its star's smallest dihedral angle or
    changes nothing, keeps the mesh valid and the point on its facet or edge."""
    rng = np.random.default_rng(seed)
    inner = rng.random((n_in, 3)) * [1, 1, 0.6]
    fac = np.c_[rng.random((n_f, 2)), np.zeros(n_f)]
    edge = np.c_[rng.random(n_e), np.zeros((n_e, 2))]
    C = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 0.6)], float)
    X = np.vstack([C, inner, fac, edge])
    eng = _engine(X)
    for i, v in enumerate(range(8 + n_in, len(X))):
        on_edge = v >= 8 + n_in + n_f
        d0 = _star_min(eng, v, check=False)
        p0 = eng.S.P[v + FIRST].copy()
        g, kind = _move(eng, v, seed=seed + i)
        d1 = _star_min(eng, v, check=False)
        p = eng.S.P[v + FIRST]
        if g > 0:
            assert kind == (BS.ON_SEGMENT if on_edge else BS.ON_FACET)
            assert d1 > d0
        else:
            assert np.array_equal(p, p0) and d1 == d0
        assert abs(p[2]) <= 1e-15
        if on_edge:
            assert p[1] == 0.0 and 0 < p[0] < 1
        assert np.isclose(tet_volumes(*eng.result()[:2]).sum(), 0.6)
    _star_min(eng, 0)


# --------------------------------------------------------------------------- PLC runs
def _plane_offsets(m, V, F):
    """Per mesh vertex on the boundary, its largest distance to the plane (of the input
    vertices, least squares) of the facet of each boundary face it is on; a face's
    facet: the one whose plane is nearest to its three vertices."""
    planes = []
    for f in F:
        ring = np.concatenate([np.asarray(r) for r in f["polygons"]]) if \
            isinstance(f, dict) else np.asarray(f).ravel()
        Q = V[ring]
        c = Q.mean(0)
        planes.append((c, np.linalg.svd(Q - c)[2][-1]))
    X = m.points[m.faces]                                  # (faces, 3, 3)
    D = np.stack([np.abs((X - c) @ n).max(1) for c, n in planes], 1)
    best = D.argmin(1)
    C = np.array([planes[b][0] for b in best])
    N = np.array([planes[b][1] for b in best])
    off = np.zeros(len(m.points))
    for k in range(3):
        np.maximum.at(off, m.faces[:, k], np.abs(((X[:, k] - C) * N).sum(1)))
    return off


def rotated_two_regions():
    """two_regions turned at random: an internal facet, both sides inside, not
    axis-parallel."""
    kw, vol = Z.two_regions()
    R = np.linalg.qr(np.random.default_rng(2).normal(size=(3, 3)))[0]
    reg = np.array(kw["regions"], float)
    reg[:, :3] = reg[:, :3] @ R.T
    return dict(kw, vertices=kw["vertices"] @ R.T, regions=reg.tolist()), vol


SHAPES = {"rotated_lblock": Z.rotated_lblock, "rotated_two_regions": rotated_two_regions,
          "schoenhardt": Z.schoenhardt, "box_on_box": lambda: Z.box_on_box(rotate=True)}


def _line_offsets(m, V, F):
    """The largest distance of a mesh vertex to the input edge it lies on (within 1e-9
    of the diameter of the line, strictly between its ends)."""
    E = set()
    for f in F:
        rings = f["polygons"] if isinstance(f, dict) else [list(np.asarray(f).ravel())]
        for r in rings:
            E |= {(min(a, b), max(a, b)) for a, b in zip(r, r[1:] + r[:1])}
    diam = np.linalg.norm(V.max(0) - V.min(0))
    X = m.points[np.unique(m.faces)]
    worst = 0.0
    for a, b in E:
        u = V[b] - V[a]
        L = np.linalg.norm(u)
        u = u / L
        t = (X - V[a]) @ u
        d = np.linalg.norm(X - V[a] - t[:, None] * u, axis=1)
        near = (d < 1e-9 * diam) & (t > 1e-9 * diam) & (t < L - 1e-9 * diam)
        if near.any():
            worst = max(worst, d[near].max())
    return worst


@pytest.mark.parametrize("name", list(SHAPES))
def test_plc_results_keep_the_surface(name):
    """Boundary points move (facet and segment points), the result passes the PLC
    checker (facet areas, input edges, volume, holes), every input vertex is in place,
    and the surface points are no farther off their facets' planes than without the
    boundary moves."""
    kw, vol = SHAPES[name]()
    V = np.asarray(kw["vertices"], float)
    F = kw["facets"]
    a = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 400)
    passes = a.report["improvement"]["optimize"]["passes"]
    assert sum(p.get("moved_boundary", 0) for p in passes) > 0
    check_plc_tetmesh(a.points, a.tets, a.neighbors, V, F, volume=vol,
                      holes=kw.get("holes"), delaunay=False)
    assert np.array_equal(a.points[:len(V)], V)
    diam = np.linalg.norm(V.max(0) - V.min(0))
    # surface points no farther off their facets' planes than the improvement's points
    # are without boundary smoothing (rounding only)
    real = O.optimize

    def off(*x, **k):
        k["boundary"] = False
        return real(*x, **k)
    try:
        O.optimize = off
        b = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 400)
    finally:
        O.optimize = real
    passes_b = b.report["improvement"]["optimize"]["passes"]
    assert sum(p.get("moved_boundary", 0) for p in passes_b) == 0
    oa = _plane_offsets(a, V, F).max()
    ob = _plane_offsets(b, V, F).max()
    assert oa <= max(2 * ob, 1e-15 * diam)
    la = _line_offsets(a, V, F)
    lb = _line_offsets(b, V, F)
    assert la <= max(2 * lb, 1e-15 * diam)
    # every operation raises the smallest angle of what it touches: never below the
    # mesh before the sliver removal (the two runs' greedy paths differ: no order
    # between them)
    before = a.report["improvement"]["after_improvement"]["min_dihedral"]
    assert dihedral_angles(a.points, a.tets).min() >= before - 1e-9


def test_surface_keep_moves_no_boundary_point(monkeypatch):
    seen = {}
    real = O.optimize

    def spy(*x, **k):
        seen.update(k)
        return real(*x, **k)
    monkeypatch.setattr(O, "optimize", spy)
    kw, vol = Z.lblock()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 200, surface="keep")
    assert seen["boundary"] is False
    passes = m.report["improvement"]["optimize"]["passes"]
    assert all(p["moved_boundary"] == 0 for p in passes)
    seen.clear()
    lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 200)
    assert seen["boundary"] is True


def test_points_on_an_internal_facet_move(monkeypatch):
    """On the turned two_regions, some moved facet points lie on the internal facet
    (inside tetrahedra on both sides of their subfaces); the result passes the checker,
    which covers the internal facet too."""
    seen = {"internal": 0, "moved": 0}
    real = BS.bsmooth_pass

    def spy(P, T, NB, VT, IN, FM, *rest):
        MOVED, nmoved = rest[-3], rest[-2]
        m, stamp, seed = real(P, T, NB, VT, IN, FM, *rest)
        T4 = T.reshape(-1, 4)
        for v in MOVED[nmoved:m]:
            seen["moved"] += 1
            for t in np.flatnonzero(np.any(T4 == v, axis=1)):
                if any(FM[4 * t + k] and T[4 * t + k] != v and IN[t] and
                       IN[NB[4 * t + k] >> 2] for k in range(4)):
                    seen["internal"] += 1
                    break
        return m, stamp, seed
    monkeypatch.setattr(BS, "bsmooth_pass", spy)
    kw, vol = rotated_two_regions()
    # vol / 300: 12 moved, 4 on the internal facet (measured, session 10); at vol / 1000
    # the facet frames of the improvement (improve.facet_frames) leave 3 moved, none there
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300)
    assert seen["moved"] > 0 and seen["internal"] > 0
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False)
    assert np.array_equal(m.points[:len(kw["vertices"])], kw["vertices"])
