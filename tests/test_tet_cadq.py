"""Small facet angles between coplanar facets at corners that are not flat (issue 14): an
STL-like CAD part (tests/plc3d_shapes.stl_block_hole), whose flat faces are fans of thin
triangles from the box corners (facet angles down to 0.6 degrees) and whose hole wall is
thin triangles (2.2 degrees).  The box corners have three orthogonal faces, the wall's
vertices a 90-degree edge: the rule "every facet at the corner within FLAT_TURN of
coplanar" protected none of them, and the small-angle cascade in the fans spent the
budget at the box corners (main: points down to 5e-7 from them)."""
import numpy as np

import lepp
from lepp.plc import validate
from lepp.refine3d import _small_facet_angles
from lepp.tet.check import check_plc_tetmesh

import plc3d_shapes as Z


def test_fan_sectors_are_listed_with_their_edges():
    # every sector below SMALL_ANGLE with the two input segments bounding it: at box
    # corner 0 the thinnest fan triangle (0, 39, 40), 0.6 degrees
    kw, _ = Z.stl_block_hole()
    plc = validate(kw["vertices"], kw["facets"])
    vm = np.asarray(plc.vertex_map)                  # input vertex -> PLC point
    inv = np.full(len(plc.points), -1)
    inv[vm] = np.arange(len(vm))
    fa, sec = _small_facet_angles(plc, sectors=True)
    assert len(sec) >= len(fa) > 0
    at0 = [(inv[a], inv[b], x) for v, a, b, x in sec if inv[v] == 0]
    a, b, x = min(at0, key=lambda s: s[2])
    assert {int(a), int(b)} == {39, 40} and abs(x - 0.6) < 0.05
    # the smallest sector of each facet corner is the facet angle listed
    best = {}
    for v, _, _, x in sec:
        best[v] = min(x, best.get(v, np.inf))
    assert min(best.values()) == min(x for *_, x in fa)


def test_cad_part_protects_corners_between_flat_edges():
    # measured at vol / 100: 13,192 vertices (budget), 1,067 still bad, all 104 corners
    # protected, smallest dihedral 1.14, checker passes; main (1673ec3): 0 corners
    # protected, 6,480 still bad, 4,276 added points within 0.01 of the box corners
    # (down to 1.6e-6 from them).  Not complete: the protected balls keep tetrahedra
    # on thin fan and wall subfaces that sliver removal does not repair.
    kw, vol = Z.stl_block_hole()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 100,
                            merge_coplanar=False)     # the fans as given
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False)
    imp = m.report["improvement"]
    assert imp["protected"]["corners"] == 104
    assert imp["still_bad"] < 3000
    # no point crowds the box corners
    X = m.points[len(kw["vertices"]):]
    V = np.asarray(kw["vertices"])
    corners = V[[0, 1, 2, 3, 52, 53, 54, 55]]
    d = np.linalg.norm(X[:, None] - corners[None], axis=2).min(axis=1)
    assert (d < 0.01).sum() == 0
