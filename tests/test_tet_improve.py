"""3D LEPP-Delaunay improvement (refine3d.improve_tets, tet/improve.py) and sliver removal
(tet/optimize.py): every result passes the tet checker; quality targets; budgets;
the boundary stays conforming."""
import itertools

import numpy as np
import pytest

import lepp
from lepp.quality import tet_q, tet_summary, dihedral_angles
from lepp.refine3d import improve_tets
from lepp.tet.check import check_tetmesh
from lepp.report.solids import spheroid_points   # the paper's spheroid, as the report


def box_surface_points(dims=(2.0, 1.0, 0.2), max_area=0.0075):
    a, b, c = dims
    V = np.array([[0, 0, 0], [a, 0, 0], [a, b, 0], [0, b, 0],
                  [0, 0, c], [a, 0, c], [a, b, c], [0, b, c]], float)
    F = [[3, 2, 1, 0], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    return lepp.triangulate_surface(V, F, min_angle=25, max_area=max_area,
                                    variant="non-ordered").points


def cube_points(k=4, seed=0):
    g = np.linspace(0.0, 1.0, k)
    X = np.array([p for p in itertools.product(g, g, g) if min(p) == 0 or max(p) == 1])
    rng = np.random.default_rng(seed)
    return np.vstack([X, 0.1 + 0.8 * rng.random((10, 3))])


def cylinder_points(n=16, h=1.0, rings=4):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = [np.column_stack([np.cos(t), np.sin(t), np.full(n, z)])
           for z in np.linspace(0, h, rings)]
    return np.vstack(pts + [[[0, 0, 0], [0, 0, h]]])


def _check(X, m, convex=True, delaunay=True):
    return check_tetmesh(m.points, m.tets, m.neighbors, m.faces, input_points=X,
                         convex=convex, delaunay=delaunay)


def _facet_areas(m):
    """Area of the boundary per face marker group is not tracked by markers (all 1 on
    a hull); instead: total boundary area."""
    p = m.points[m.faces]
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()


@pytest.mark.parametrize("variant", ["ordered", "non-ordered"])
def test_cube_min_quality_checker(variant):
    X = cube_points()
    m0 = lepp.tetrahedralize(X)
    m = improve_tets(m0.points, m0.tets, min_quality=0.12, variant=variant, optimize=False)
    st = _check(X, m)
    assert m.complete and m.report["still_bad"] == 0
    assert tet_q(m.points, m.tets).min() >= 0.12
    assert np.isclose(m.volumes().sum(), 1.0)
    assert np.isclose(_facet_areas(m), 6.0)
    assert st["vertices"] == len(m.points)          # every point is a vertex
    assert np.array_equal(m.points[:len(X)], X)      # input first, in order
    assert m.report["inserted"] == len(m.points) - len(X)


def test_paper_spheroid_target():
    """The paper's algorithm alone on its 62-vertex spheroid: q_min >= 0.098 within 130
    vertices (paper: 130 vertices, q_min 0.098)."""
    X = spheroid_points()
    m0 = lepp.tetrahedralize(X)
    assert tet_q(m0.points, m0.tets).min() < 0.01       # the boundary slivers
    m = improve_tets(m0.points, m0.tets, min_quality=0.098, optimize=False)
    # a hull edge's midpoint is rounded to a hair off the edge: not exactly convex; the
    # exact facet cavity of such a point (tet/improve.exact_cavity) never crosses a
    # subface, so the mesh near it is valid but not exactly Delaunay
    _check(X, m, convex=False, delaunay=False)
    assert m.complete
    assert tet_q(m.points, m.tets).min() >= 0.098
    assert len(m.points) <= 130


def test_paper_plate_target():
    """The plate (a 2 x 1 x 0.2 box, surface by the surface LEPP algorithm): q_min
    0.125 with at most a third more vertices."""
    X = box_surface_points()
    m0 = lepp.tetrahedralize(X)
    m = improve_tets(m0.points, m0.tets, min_quality=0.125, optimize=False)
    _check(X, m)
    assert m.complete
    assert tet_q(m.points, m.tets).min() >= 0.125
    assert len(m.points) <= len(X) * 4 / 3
    assert np.isclose(m.volumes().sum(), 2 * 1 * 0.2)


def test_budget_stops_and_reports_incomplete():
    X = cube_points()
    m0 = lepp.tetrahedralize(X)
    m = improve_tets(m0.points, m0.tets, min_quality=0.3, max_vertices=len(X) + 25,
                     optimize=False)
    _check(X, m)
    assert not m.complete and m.report["budget_hit"]
    assert len(m.points) <= len(X) + 25
    assert m.report["still_bad"] > 0


def test_dihedral_and_volume_criteria_and_trace():
    X = cylinder_points()
    m0 = lepp.tetrahedralize(X)
    m = improve_tets(m0.points, m0.tets, min_dihedral=12.0, max_volume=0.01,
                     optimize=False, trace=True, max_vertices=5000)
    _check(X, m, convex=False, delaunay=False)   # curved: crease midpoints are rounded
    hull = lepp.tetrahedralize(X).volumes().sum()
    assert abs(m.volumes().sum() - hull) < 1e-12 * hull
    if m.complete:
        assert dihedral_angles(m.points, m.tets).min() >= 12.0
        assert m.volumes().max() <= 0.01
    tr = m.trace
    assert tr["vertices"][0] == len(X) and tr["vertices"][-1] == len(m.points)
    assert np.all(np.diff(tr["vertices"]) >= 0)
    assert tr["q_classes"].sum(axis=1).tolist() == tr["tetrahedra"].tolist()


def test_size_function():
    X = cube_points()
    m0 = lepp.tetrahedralize(X)
    m = improve_tets(m0.points, m0.tets, size=lambda c: 0.15 + 0.3 * c[:, 0],
                     optimize=False, max_vertices=20000)
    _check(X, m)
    assert m.complete
    p = m.points[m.tets]
    L = np.linalg.norm(p[:, [0, 0, 0, 1, 1, 2]] - p[:, [1, 2, 3, 2, 3, 3]], axis=2).max(1)
    assert np.all(L <= 0.15 + 0.3 * p.mean(axis=1)[:, 0] + 1e-12)


def test_same_input_same_mesh():
    X = spheroid_points()
    m0 = lepp.tetrahedralize(X)
    a = improve_tets(m0.points, m0.tets, min_quality=0.098)
    b = improve_tets(m0.points, m0.tets, min_quality=0.098)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.tets, b.tets)


@pytest.mark.parametrize("shape", ["cube", "spheroid", "cylinder"])
def test_optimize_keeps_a_valid_mesh_and_does_not_lower_quality(shape):
    X = {"cube": cube_points, "spheroid": spheroid_points, "cylinder": cylinder_points}[shape]()
    m0 = lepp.tetrahedralize(X)
    a = improve_tets(m0.points, m0.tets, min_quality=0.1, optimize=False)
    b = improve_tets(m0.points, m0.tets, min_quality=0.1, optimize=True)
    # sliver removal moves vertices: a valid tetrahedralization, no longer Delaunay
    check_tetmesh(b.points, b.tets, b.neighbors, b.faces, input_points=X, delaunay=False,
                  convex=False)
    # flips change the topology, not the domain; smoothing alone keeps the topology
    assert np.isclose(b.volumes().sum(), a.volumes().sum())
    c = improve_tets(m0.points, m0.tets, min_quality=0.1, optimize_options={"flips": False})
    assert np.array_equal(a.tets, c.tets)
    da = dihedral_angles(a.points, a.tets).min()
    db = dihedral_angles(b.points, b.tets).min()
    assert db >= da
    # input vertices do not move; boundary Steiner points move within the hull's
    # facets or along its edges (tet/bsmooth.py): on the hull of X within rounding
    assert np.array_equal(b.points[:len(X)], X)
    F = a.points[a.faces]
    nrm = np.cross(F[:, 1] - F[:, 0], F[:, 2] - F[:, 0])
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    nrm *= np.sign(((F[:, 0] - X.mean(0)) * nrm).sum(1))[:, None]     # outward
    onb = np.unique(b.faces)
    h = ((b.points[onb][:, None, :] - F[None, :, 0]) * nrm[None]).sum(2).max(1)
    assert np.abs(h).max() <= 1e-12 * np.ptp(X, axis=0).max()


def test_tetrahedralize_routes_quality_options():
    X = cube_points()
    m = lepp.tetrahedralize(X, min_quality=0.12, optimize=False)
    _check(X, m)
    assert m.complete and tet_q(m.points, m.tets).min() >= 0.12
    assert "delaunay" in m.report
    with pytest.raises(lepp.InputError):
        lepp.tetrahedralize(X, min_quality=0.1, variant="all-tets")


def test_conforming_model_with_an_internal_facet_and_outside_tets():
    """The model boundary recovery hands over: the whole Delaunay tetrahedralization, an
    inside mark and subfaces.  A 5^3 grid (every Delaunay tetrahedron lies in one grid
    cube, so the plane x = 0.5 is a union of faces), the domain the half x <= 0.5, the
    plane an internal facet: the improvement keeps the domain and its boundary."""
    from lepp.refine3d import hull_facets
    g = np.linspace(0.0, 1.0, 5)
    X = np.array(list(itertools.product(g, g, g)))
    m0 = lepp.tetrahedralize(X)
    P, T = m0.points, m0.tets
    inside = P[T].mean(axis=1)[:, 0] < 0.5
    H, fid = hull_facets(P, T)
    F = T[:, [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]].reshape(-1, 3)
    on = np.all(P[F][:, :, 0] == 0.5, axis=1)
    mid = np.unique(np.sort(F[on], axis=1), axis=0)
    subfaces = np.vstack([H, mid])
    facets = np.concatenate([fid, np.full(len(mid), fid.max() + 1)])
    markers = np.r_[np.ones(fid.max() + 1, np.int32), 7]
    m = improve_tets(P, T, inside, subfaces, facets, markers, min_quality=0.2,
                     optimize=False, max_vertices=3000)
    assert m.complete
    assert tet_q(m.points, m.tets).min() >= 0.2
    c = m.points[m.tets]
    assert np.all(c[:, :, 0] <= 0.5)
    assert np.isclose(m.volumes().sum(), 0.5)
    assert np.isclose(_facet_areas(m), 4.0)
    # the internal facet is the boundary face with marker 7, area 1
    p = m.points[m.faces[m.face_markers == 7]]
    assert np.all(p[:, :, 0] == 0.5)
    assert np.isclose(0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]),
                                           axis=1).sum(), 1.0)
    # the points outside the domain are not vertices of the result: check the used ones
    check_tetmesh(m.points, m.tets, m.neighbors, m.faces, input_points=m.points[:0])
