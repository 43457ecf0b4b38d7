"""Quality improvement (3D LEPP-Delaunay + sliver removal) of PLC meshes: boundary
recovery's conforming mesh handed to refine3d.improve_tets, checked by the independent
PLC checker (facets covered, edges kept, volume, holes empty, regions)."""
import numpy as np
import pytest

import lepp
from lepp.quality import tet_summary, tet_volumes
from lepp.tet.check import check_plc_tetmesh

import plc3d_shapes as Z

AXIS = ["lblock", "box_with_cavity", "two_regions", "extruded_nonconvex_with_hole",
        "tunnel_block"]


def _check(m, kw, vol):
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, holes=kw.get("holes"), delaunay=False)
    assert np.all(tet_volumes(m.points, m.tets) > 0)
    assert len(m.faces) == len(m.face_markers)


@pytest.mark.parametrize("name", AXIS)
def test_min_dihedral_15_on_plcs(name):
    kw, vol = getattr(Z, name)()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 3000)
    assert m.complete, m.report.get("reason")
    _check(m, kw, vol)
    s = tet_summary(m.points, m.tets)
    assert s["min_dihedral"] >= 15.0
    assert s["tetrahedra"] > 2000          # the volume bound was honoured: a real mesh
    assert np.abs(tet_volumes(m.points, m.tets)).max() <= vol / 3000 * (1 + 1e-9)
    assert m.report["steiner"]["interior"] > 0


@pytest.mark.parametrize("name", AXIS)
def test_paper_algorithm_alone_on_plcs(name):
    kw, vol = getattr(Z, name)()
    m = lepp.tetrahedralize(**kw, min_quality=0.125, optimize=False)
    assert m.complete, m.report.get("reason")
    _check(m, kw, vol)
    assert tet_summary(m.points, m.tets)["q_min"] >= 0.125


def test_regions_survive_the_improvement():
    kw, vol = Z.two_regions()
    m0 = lepp.tetrahedralize(**kw)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 2000)
    assert m.complete
    _check(m, kw, vol)
    V0 = tet_volumes(m0.points, m0.tets)
    V = tet_volumes(m.points, m.tets)
    for a in np.unique(m0.tet_attributes):
        assert V[m.tet_attributes == a].sum() == pytest.approx(V0[m0.tet_attributes == a].sum())
    # the internal facet's faces are still there, with their marker
    assert len(m.faces) > len(m0.faces)


def test_same_mesh_twice():
    kw, vol = Z.box_with_cavity()
    a = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 500)
    b = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 500)
    assert np.array_equal(a.points, b.points) and np.array_equal(a.tets, b.tets)


def test_incomplete_improvement_says_why():
    # the Schoenhardt prism's side facets are not axis-parallel: points placed on them are
    # off by rounding, and the improvement gives up targets instead of breaking the PLC
    kw, vol = Z.schoenhardt()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 200)
    _check(m, kw, vol)
    if m.complete:
        assert tet_summary(m.points, m.tets)["min_dihedral"] >= 15.0
    else:
        assert "quality criteria" in m.report["reason"]
