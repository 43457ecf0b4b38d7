"""The 3D improvement on curved and non-axis-parallel boundaries (issue 14): boundary
points are rounded off their facets and edges, so their cavities are decided exactly and
combinatorially (tet/improve.exact_cavity).  Every result goes through the checker; a
smallest dihedral angle is asserted only where it is reached (the measured figures in
comments, this machine, optimize=True)."""
import numpy as np

import lepp
from lepp.quality import tet_summary, tet_volumes
from lepp.refine3d import improve_tets
from lepp.report.solids import spheroid_points
from lepp.tet.check import check_tetmesh, check_plc_tetmesh

import plc3d_shapes as Z
from test_tet_plc_large import torus


def _plc_check(m, kw, vol):
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, holes=kw.get("holes"), delaunay=False)
    assert np.all(tet_volumes(m.points, m.tets) > 0)
    assert not m.report.get("conformity_lost")


def test_spheroid_min_dihedral_15():
    # measured: complete, 1,114 vertices, 5,281 tetrahedra, smallest dihedral 15.17
    # (main: 0.51, incomplete, insertions refused DEGENERATE)
    X = spheroid_points()
    m0 = lepp.tetrahedralize(X)
    m = improve_tets(m0.points, m0.tets, min_dihedral=15)
    check_tetmesh(m.points, m.tets, m.neighbors, m.faces, input_points=X, delaunay=False,
                  convex=False)
    assert m.complete and m.report["failed_insertions"] == 0
    assert tet_summary(m.points, m.tets)["min_dihedral"] >= 15.0
    hull = lepp.tetrahedralize(X).volumes().sum()
    assert abs(m.volumes().sum() - hull) < 1e-9 * hull


def test_schoenhardt_keeps_the_plc():
    # measured at vol / 3000: incomplete (default budget hit, 6,576 vertices, 53 still
    # bad), smallest dihedral 8.41, checker passes; main: 8.25, incomplete
    kw, vol = Z.schoenhardt()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 3000)
    _plc_check(m, kw, vol)
    if m.complete:
        assert tet_summary(m.points, m.tets)["min_dihedral"] >= 15.0


def test_bumpy_sphere_ends_and_keeps_the_plc():
    # input dihedral angles down to 8.5 degrees: 15 is out of reach there; the default
    # budget ends the refinement (measured without max_vertices: 56,688 vertices, budget
    # hit, smallest dihedral 0.05, checker passes; main 0.15)
    kw, vol = Z.bumpy_sphere()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 3000, max_vertices=3000)
    _plc_check(m, kw, vol)
    assert not m.complete and m.report["improvement"]["budget_hit"]


def test_torus_2400_facets_keeps_the_plc():
    # measured at vol / 1000: complete, 78,532 vertices, smallest dihedral 15.01 (133
    # vertices inserted by sliver removal), checker passes (main 36d0d42: incomplete, 7
    # still bad, 2.87; session 5: conformity lost, no tetrahedra)
    P, F, vol = torus(40, 30)
    kw = dict(vertices=P, facets=F)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 1000,
                            merge_coplanar=False)     # the triangles as given
    _plc_check(m, kw, vol)
    assert len(m.tets) > 1000
    assert m.complete, m.report.get("reason")
    assert tet_summary(m.points, m.tets)["min_dihedral"] >= 15.0


def test_rotated_lblock_inserts_and_keeps_the_plc():
    # the L-block turned off the axes: its top and bottom facets are not exactly planar,
    # so flat tetrahedra lie between their subfaces and the hull.  main: every split was
    # redirected 32 times (ENCROACHED on a subface of the same facet, a cycle), 0 points
    # inserted, 18 tetrahedra.  measured here: 1,777 points inserted, incomplete (142 still
    # bad, 220 insertions refused), smallest dihedral 3.96, checker passes
    kw, vol = Z.rotated_lblock()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 3000)
    _plc_check(m, kw, vol)
    rep = m.report["improvement"]
    assert rep["inserted"] > 100 and rep["facet_points"] > 0 and rep["segment_points"] > 0
    assert len(m.tets) > 1000
    if m.complete:
        assert tet_summary(m.points, m.tets)["min_dihedral"] >= 15.0


def test_torus_2400_facets_reaches_15_degrees():
    # issue 14's torus of 2,400 facets (benchmarks/bench_tet_targets.py): main 11.46,
    # incomplete (3 still bad: tetrahedra with two subfaces on the two facets of a
    # 162-degree ridge, whose other two vertices are points on the quads' diagonals; no
    # flip or move can part the two subfaces).  Sliver removal's vertex insertion
    # (flip.insert_star) gives each such pair an inside vertex: measured complete,
    # 18.00 degrees, 16 vertices inserted by sliver removal
    P, F, vol = torus(60, 20)
    kw = dict(vertices=P, facets=F)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 3000,
                            merge_coplanar=False)     # the triangles as given
    _plc_check(m, kw, vol)
    assert m.complete, m.report.get("reason")
    assert tet_summary(m.points, m.tets)["min_dihedral"] >= 15.0
    imp = m.report["improvement"]
    assert imp["optimize"]["inserted"] > 0
    st = m.report["steiner"]
    assert st["segments"] + st["facets"] + st["interior"] == len(m.points) - len(P)


def test_torus_2400_facets_without_sliver_insertion(monkeypatch):
    # the same run with insert=False is main's result: the insertion is what helps
    import functools
    from lepp.tet import optimize as O
    monkeypatch.setattr(O, "optimize", functools.partial(O.optimize, insert=False))
    P, F, vol = torus(60, 20)
    m = lepp.tetrahedralize(vertices=P, facets=F, min_dihedral=15, max_volume=vol / 3000,
                            merge_coplanar=False)
    assert not m.complete and m.report["improvement"]["optimize"]["inserted"] == 0
    assert tet_summary(m.points, m.tets)["min_dihedral"] < 15.0


def test_sliver_insertion_respects_the_vertex_budget():
    P, F, vol = torus(60, 20)
    m = lepp.tetrahedralize(vertices=P, facets=F, min_dihedral=15, max_volume=vol / 3000,
                            max_vertices=6000, merge_coplanar=False)
    assert m.report["improvement"]["budget_hit"]
    assert len(m.points) <= 6000
    assert m.report["improvement"]["optimize"]["inserted"] == 0


def test_spheroid_pole_fans_do_not_cascade():
    # a UV spheroid whose pole fans have 12-degree facet corners: main spent its vertex
    # budget (11,416 vertices, 1.70 degrees, incomplete), 1,021 points within 1e-4 of
    # a pole, the splits of each spoke encroaching the next one's.  Bad tetrahedra
    # within the protected ball of such a corner are no targets (refine3d._protected);
    # measured (lead, main 159e196 and branch curved e951784): complete, 18.00 degrees,
    # 9,846 vertices, 897 protected skips
    kw, vol = Z.big_surface(30, 6)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300,
                            merge_coplanar=False)     # the pole fans as given
    _plc_check(m, kw, vol)
    imp = m.report["improvement"]
    assert not imp["budget_hit"]
    V = np.asarray(kw["vertices"])
    for pole in (V[0], V[-1]):
        assert np.linalg.norm(m.points[len(V):] - pole, axis=1).min() > 1e-3
    assert m.complete, m.report.get("reason")
    assert tet_summary(m.points, m.tets)["min_dihedral"] >= 15.0
    assert imp["protected"]["corners"] > 0 and imp["protected"]["skipped"] > 0


def test_protected_targets_left_bad_count():
    # protection only stops the targeting: without sliver removal, the bad tetrahedra
    # left in the protected balls are still bad and the result is not complete
    kw, vol = Z.big_surface(30, 6)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300, optimize=False,
                            merge_coplanar=False)
    _plc_check(m, kw, vol)
    imp = m.report["improvement"]
    assert imp["protected"]["skipped"] > 0
    assert not m.complete and imp["still_bad"] > 0
    assert m.report["exempt"]["tets"] == 0
