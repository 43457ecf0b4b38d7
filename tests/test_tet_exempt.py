"""What the input forbids in 3D: report["exempt"] lists the input dihedral angles between
adjacent facets and the facet angles (between input segments of a facet) below 60
degrees; a bad tetrahedron whose smallest dihedral angle is below min_dihedral at an edge
touching such an input edge or corner of an angle below min_dihedral is exempt (not a
target, not a failure)."""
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
