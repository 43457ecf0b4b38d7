"""What the input forbids in 3D: report["exempt"] lists the input dihedral angles between
adjacent facets and the facet angles (between input segments of a facet) below 60
degrees (the facet angles: their count, the smallest and the 16 smallest corners); a bad
tetrahedron whose smallest dihedral angle is below min_dihedral at an edge touching such
an input edge of a dihedral angle below min_dihedral is exempt (not a target, not a
failure).  Facet angles exempt nothing: they do not force a small dihedral angle
(refine3d._Improver._input_exempt)."""
import numpy as np
import pytest

import lepp
from lepp.quality import dihedral_angles, tet_summary, _TE
from lepp.tet.check import check_plc_tetmesh

import plc3d_shapes as Z


def wedge(deg=30.0, h=0.5):
    """A triangular prism whose vertical edge 0-3 has the dihedral angle `deg`; the
    triangles have the facet angle `deg` at vertices 0 and 3, (180 - deg) / 2 at the
    others; every other dihedral angle is 90 or (180 - deg) / 2."""
    a = np.radians(deg)
    B = np.array([(0, 0), (1, 0), (np.cos(a), np.sin(a))])
    V = np.array([(x, y, z) for z in (0, h) for x, y in B])
    F = [[0, 2, 1], [3, 4, 5], [0, 1, 4, 3], [1, 2, 5, 4], [2, 0, 3, 5]]
    vol = 0.5 * np.sin(a) * h
    return dict(vertices=V, facets=F), vol


def test_wedge_report_names_the_small_angles():
    kw, vol = wedge(30.0)
    m = lepp.tetrahedralize(**kw)
    ex = m.report["exempt"]
    d = ex["dihedral_angles"]
    assert d["count"] == 1 and d["smallest"] == pytest.approx(30.0, abs=1e-9)
    assert [(a, b) for a, b, _ in d["edges"]] == [(0, 3)]
    f = ex["facet_angles"]
    assert f["count"] == 2 and f["smallest"] == pytest.approx(30.0, abs=1e-9)
    assert sorted((fac, v) for fac, v, _ in f["corners"]) == [(0, 0), (1, 3)]
    assert ex["tets"] == 0 and ex["surface_keep"] == 0


def test_wedge_75_degrees_is_not_small():
    # the two other vertical edges have 75 degrees: only a narrower wedge is reported
    kw, vol = wedge(50.0)
    ex = lepp.tetrahedralize(**kw).report["exempt"]
    assert ex["dihedral_angles"]["count"] == 1
    assert ex["dihedral_angles"]["smallest"] == pytest.approx(50.0, abs=1e-9)
    # 65-degree corners are not below 60
    assert ex["facet_angles"]["count"] == 2


@pytest.mark.parametrize("name", ["lblock", "box_with_cavity", "two_regions", "tunnel_block",
                                  "extruded_nonconvex_with_hole"])
def test_right_angled_inputs_have_nothing_exempt(name):
    kw, vol = getattr(Z, name)()
    ex = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300).report["exempt"]
    assert ex["dihedral_angles"]["count"] == 0 and ex["facet_angles"]["count"] == 0
    assert ex["tets"] == 0


def test_criterion_above_the_input_angle_exempts_instead_of_cascading():
    # min_dihedral 35 at a 30-degree input edge cannot be met there; before the exemption
    # the improvement ran into its vertex budget (20000 vertices, smallest angle 0)
    kw, vol = wedge(30.0)
    m = lepp.tetrahedralize(**kw, min_dihedral=35, max_vertices=2000)
    assert m.complete, m.report.get("reason")
    assert len(m.points) < 100
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False)
    D = dihedral_angles(m.points, m.tets)
    e = np.argmin(D, axis=1)
    low = np.flatnonzero(D[np.arange(len(D)), e] < 35)
    assert len(low) == m.report["exempt"]["tets"] > 0
    # each is exempt for a reason: its worst edge touches the edge 0-3 (x = y = 0)
    ends = m.tets[low[:, None], _TE[e[low]]]
    P = m.points[ends]
    assert np.all(np.any(np.hypot(P[..., 0], P[..., 1]) < 1e-12, axis=1))
    assert tet_summary(m.points, m.tets)["min_dihedral"] > 15


def test_criterion_below_the_input_angle_exempts_nothing():
    kw, vol = wedge(30.0)
    m = lepp.tetrahedralize(**kw, min_dihedral=25)
    assert m.complete and m.report["exempt"]["tets"] == 0
    assert tet_summary(m.points, m.tets)["min_dihedral"] >= 25


def pyramid(apex_deg):
    """A regular triangular pyramid whose three apex corners have the facet angle
    apex_deg between two ridges; its dihedral angles are all above 60 degrees."""
    a = np.radians(apex_deg)
    L, R = 0.5 / np.sin(a / 2), 1 / np.sqrt(3)
    h = np.sqrt(L * L - R * R)
    V = np.array([(R * np.cos(t), R * np.sin(t), 0.0) for t in np.radians([90, 210, 330])] +
                 [(0.0, 0.0, h)])
    F = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]
    return dict(vertices=V, facets=F), np.sqrt(3) / 4 * h / 3


def test_small_facet_angle_between_ridges_does_not_force_a_small_dihedral():
    # the reason facet angles exempt nothing: 5-degree apex corners between ridges, and
    # the bound is met there (measured: 20.07 degrees, 153 vertices, on main too)
    kw, vol = pyramid(5.0)
    m = lepp.tetrahedralize(**kw, min_dihedral=20, max_volume=vol / 100)
    ex = m.report["exempt"]
    assert ex["dihedral_angles"]["count"] == 0
    assert ex["facet_angles"]["count"] >= 3
    assert ex["facet_angles"]["smallest"] == pytest.approx(5.0, abs=1e-6)
    assert m.complete and ex["tets"] == 0
    # nor is the apex protected (refine3d._protected): its facets are far from coplanar
    assert m.report["improvement"]["protected"] == {"corners": 0, "skipped": 0}
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False)
    assert tet_summary(m.points, m.tets)["min_dihedral"] >= 20.0


def test_small_facet_angles_exempt_no_tetrahedron():
    # a spheroid whose pole fans have 12-degree corners (input dihedral angles near 180):
    # main exempted 36 tetrahedra at the poles by their facet angle
    kw, vol = Z.big_surface(30, 6)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300,
                            merge_coplanar=False)     # the pole fans as given
    ex = m.report["exempt"]
    assert ex["dihedral_angles"]["count"] == 0
    assert ex["facet_angles"]["smallest"] < 15
    imp = m.report["improvement"]
    assert ex["tets"] == 0 and imp["exempt"]["input_angle_tets"] == 0
    # why targets were given up, one reason each
    assert set(imp["given_up_why"]) == {"tries", "failed", "stalled", "budget", "resolution"}
    assert sum(imp["given_up_why"].values()) >= imp["exempt"]["given_up"] > 0
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False)


def test_facet_angle_listing_is_bounded():
    # nearly every corner of a triangulated surface is below 60 degrees: the report
    # lists the count, the smallest and the 16 smallest corners (main: all of them)
    from lepp.plc import validate
    from lepp.refine3d import _small_facet_angles
    kw, vol = Z.big_surface(30, 6)
    f = lepp.tetrahedralize(**kw, merge_coplanar=False).report["exempt"]["facet_angles"]
    every = _small_facet_angles(validate(kw["vertices"], kw["facets"]))
    assert f["count"] == len(every) > 100
    assert len(f["corners"]) == 16
    angles = [x for _, _, x in f["corners"]]
    assert angles == sorted(angles) and angles[0] == f["smallest"]
    assert angles == sorted(x for _, _, x in every)[:16]
    # every corner listed is a corner of its facet (input facet, input vertex)
    for fac, v, _ in f["corners"]:
        assert v in kw["facets"][fac]
