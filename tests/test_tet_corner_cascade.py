"""Check (11) of check_plc_tetmesh (every input edge a union of mesh edges) next to a
refinement cascade towards a small input angle: vertices off an input edge but closer
to its end than the checker's tolerance (1e-9 of the PLC's diameter) must not be taken
for vertices on the edge (issue 14: an STL part whose improved mesh was conforming but
reported "the quality improvement lost conformity to the PLC")."""
import numpy as np
import pytest

import lepp
import plc3d_shapes as Z
from lepp.tet.check import TetCheckError, check_plc_tetmesh

CUBE = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)
CUBE_F = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]


def _cube_cluster():
    """The Delaunay tetrahedralization of the unit cube's corners and 12 points inside
    it within 1e-10 of corner 0 (at scales 1e-10 to 1e-14): it conforms to the cube
    (the cube's edges and faces are on its hull), and the points are within the
    checker's tolerance of the three edges at corner 0 but not on them."""
    rng = np.random.default_rng(1)
    for k in (1, 3, 6):
        rng.random((k, 3)), rng.uniform(10, 14, (k, 1))   # the stream the case was found with
    Q = (0.1 + rng.random((12, 3))) * 10.0 ** -rng.uniform(10, 14, (12, 1))
    return lepp.tetrahedralize(np.r_[CUBE, Q])


def test_cluster_at_a_corner_is_not_on_its_edges():
    m = _cube_cluster()
    r = np.linalg.norm(m.points[8:], axis=1)
    assert len(r) == 12 and r.max() < 1e-9 and r.min() > 0
    check_plc_tetmesh(m.points, m.tets, m.neighbors, CUBE, CUBE_F, volume=1.0)


def test_missing_edge_still_found_next_to_a_cluster():
    """The second try (vertices on the line within rounding of their own scale) does not
    pass an edge that is not there: a diagonal from corner 0 that the mesh does not have
    (as a two-vertex ring, an edge constraint), through the cluster."""
    m = _cube_cluster()
    E = {tuple(sorted(e)) for t in m.tets.tolist() for e in
         ((t[0], t[1]), (t[0], t[2]), (t[0], t[3]), (t[1], t[2]), (t[1], t[3]), (t[2], t[3]))}
    missing = [d for d in ((0, 3), (0, 5), (0, 6), (0, 7)) if d not in E]
    assert missing
    for d in missing:
        with pytest.raises(TetCheckError, match="input edges not a union"):
            check_plc_tetmesh(m.points, m.tets, m.neighbors, CUBE, CUBE_F + [list(d)],
                              volume=1.0)
    # and a present edge given so passes
    check_plc_tetmesh(m.points, m.tets, m.neighbors, CUBE, CUBE_F + [[0, 1]], volume=1.0)


def _stl_part(n):
    """The box with a vertical hole of n sides, STL-style (plc3d_shapes.stl_block_hole)."""
    kw, _ = Z.stl_block_hole(n)
    return kw["vertices"], np.asarray(kw["facets"], np.int64)


def test_stl_part_corner_cascade_keeps_conformity():
    """The issue's part with a 16-sided hole and 12,000 vertices: the improvement's
    cascade at corner 0 (at 1673ec3: 213 vertices within the tolerance, down to 7e-11
    from it) made the checker report 9 input edges lost; the mesh conforms."""
    P, F = _stl_part(16)
    a, b, c = P[F[:, 0]], P[F[:, 1]], P[F[:, 2]]
    vol = abs(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) / 6
    m = lepp.tetrahedralize(P, F, min_dihedral=15, max_volume=vol / 30, max_vertices=12000,
                            merge_coplanar=False)     # the fans as given
    assert not m.report.get("conformity_lost"), m.report.get("reason")
    assert "conformity" not in str(m.report.get("reason", ""))
    check_plc_tetmesh(m.points, m.tets, m.neighbors, P, F, volume=vol, delaunay=False)
