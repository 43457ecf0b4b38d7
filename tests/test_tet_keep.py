"""surface="keep" with a quality criterion: the interior is improved, the surface is not
touched (no point on a facet or an edge: the boundary triangles are those of the input),
and what the fixed surface forbids is reported in report["exempt"]["surface_keep"]."""
import numpy as np
import pytest

import lepp
from lepp.errors import InputError
from lepp.quality import tet_summary, tet_volumes
from lepp.tet.check import check_plc_tetmesh

import plc3d_shapes as Z


@pytest.fixture(scope="module")
def surface():
    """A triangulated L-block surface of 178 vertices and 352 triangles (the boundary of a
    refined mesh), whose Delaunay tetrahedralization conforms to it: surface="keep"
    meshes it with no point added."""
    kw, vol = Z.lblock()
    r = lepp.tetrahedralize(**kw, max_volume=vol / 300)
    used = np.unique(r.faces)
    remap = np.full(len(r.points), -1)
    remap[used] = np.arange(len(used))
    return r.points[used], remap[r.faces], vol


def _tri_set(P, F):
    return {tuple(sorted(map(tuple, P[f].tolist()))) for f in F}


@pytest.mark.parametrize("crit", [dict(min_dihedral=15), dict(min_quality=0.1, optimize=False),
                                  dict(min_dihedral=15, max_volume=0.0021)])
def test_keep_improves_the_interior_only(surface, crit):
    V, F, vol = surface
    m0 = lepp.tetrahedralize(vertices=V, facets=F, surface="keep")
    assert m0.complete and len(m0.points) == len(V)
    m = lepp.tetrahedralize(vertices=V, facets=F, surface="keep", **crit)
    check_plc_tetmesh(m.points, m.tets, m.neighbors, V, F, volume=vol, delaunay=False)
    assert np.all(tet_volumes(m.points, m.tets) > 0)
    # the surface is the input's: its vertices first, unmoved, the same boundary
    # triangles, and every added point strictly inside
    assert np.array_equal(m.points[:len(V)], V)
    assert _tri_set(m.points, m.faces) == _tri_set(V, F)
    st = m.report["steiner"]
    assert st["facets"] == 0 and st["segments"] == 0 and st["interior"] > 0
    assert len(m.points) == len(V) + st["interior"]
    onsurf = np.isin(np.arange(len(m.points)), m.faces)
    assert not onsurf[len(V):].any()
    # better than the unimproved mesh (measured: q_min 0.017 -> 0.024..0.031; the worst
    # tetrahedra left have all four vertices on the surface)
    s0, s = tet_summary(m0.points, m0.tets), tet_summary(m.points, m.tets)
    assert s["q_min"] > s0["q_min"]
    assert s["below_10"] < s0["below_10"]
    ex = m.report["exempt"]
    assert ex["surface_keep"] > 0
    # complete: every tetrahedron still failing a criterion is one the surface forbids
    if m.complete:
        assert m.report["improvement"]["still_bad"] == 0
    else:
        assert m.report["improvement"]["still_bad"] > 0 and "quality" in m.report["reason"]


def test_keep_on_a_cube_changes_nothing_on_the_surface():
    kw, vol = Z.cube()
    m = lepp.tetrahedralize(**kw, surface="keep", min_dihedral=15, max_volume=vol / 50)
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False)
    assert m.report["steiner"]["facets"] == m.report["steiner"]["segments"] == 0
    assert len(m.faces) == 12                 # the two triangles of each square, kept


def test_keep_with_criteria_needs_a_conforming_delaunay():
    # the Schoenhardt prism's vertices have no conforming Delaunay tetrahedralization: keep
    # cannot be improved (recovery is incomplete), and says so
    kw, vol = Z.schoenhardt()
    with pytest.raises(InputError, match="recovery is incomplete"):
        lepp.tetrahedralize(**kw, surface="keep", min_dihedral=15)
