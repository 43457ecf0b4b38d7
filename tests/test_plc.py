"""lepp.plc.validate: valid PLCs pass, every kind of bad input gives a clear InputError."""
import numpy as np
import pytest

import lepp
from lepp.plc import validate
from lepp.plc.validate import _sheets_in_no_cycle

import shapes3d


@pytest.mark.parametrize("name", sorted(shapes3d.ALL))
def test_valid_shapes_pass(name):
    V, F, A = shapes3d.ALL[name]()
    p = validate(V, F)
    assert p.n_facets == len(F)
    # the facet triangulations cover each facet's area
    X = p.points
    T = p.triangles
    ar = 0.5 * np.linalg.norm(np.cross(X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]]), axis=1)
    got = np.bincount(p.triangle_facets, ar, minlength=len(F))
    assert np.allclose(got, A, rtol=1e-12)
    if name == "two_boxes_sharing_an_edge":
        assert p.report["nonmanifold_edges"] == 1


def _box():
    V, F, _ = shapes3d.box()
    return V.copy(), [list(f) for f in F]


def _err(V, F, match, **kw):
    with pytest.raises(lepp.InputError, match=match):
        validate(V, F, **kw)


def test_non_finite_and_bad_indices():
    V, F = _box()
    V[3, 1] = np.nan
    _err(V, F, "vertices 3 are not finite")
    V, F = _box()
    F[2] = [0, 1, 99, 4]
    _err(V, F, "facet 2, polygon 0 refers to vertices 99 outside")
    _err(V, np.array([[0, 1, 2], [0, 1, -1]]), "facets 1 refer to vertices")
    _err(np.zeros((8, 2)), F, r"shape \(n, 3\)")


def test_non_planar_and_zero_area():
    V, F = _box()
    V[5, 2] += 1e-3            # vertex 5 is on the top facet (1) and two sides
    _err(V, F, "is not planar")
    V, F = _box()
    V[5, 2] += 1e-12           # within the relative tolerance 1e-8
    validate(V, F)
    V, F = _box()
    _err(V, F + [[0, 1, 0]], "zero area")
    V2 = np.concatenate([V, [[0.5, 0.5, 0.5], [0.6, 0.6, 0.6], [0.7, 0.7, 0.7]]])
    _err(V2, F + [[8, 9, 10]], "zero area")


def test_open_boundary_names_the_edges():
    V, F = _box()
    with pytest.raises(lepp.InputError, match="the surface is open: 4 edges") as e:
        validate(V, F[:-1])
    assert e.value.items == [0, 1, 2, 4]   # the neighbours of the removed side 5


def test_crossing_boxes():
    V1, F1, _ = shapes3d.box()
    V2, F2, _ = shapes3d.box((0.5, 0.5, 0.5), (1.5, 1.5, 1.5))
    F2 = [[v + 8 for v in f] for f in F2]
    _err(np.concatenate([V1, V2]), F1 + F2, "cross")


def test_touching_vertex_is_a_crossing():
    """A box whose corner touches the middle of another box's face (a T contact)."""
    V1, F1, _ = shapes3d.box()
    V2 = np.array([[0.5, 0.5, 1.0], [0.2, 0.2, 2], [0.8, 0.2, 2], [0.5, 0.8, 2]])
    F2 = [[8, 10, 9], [8, 9, 11], [8, 11, 10], [9, 10, 11]]
    _err(np.concatenate([V1, V2]), F1 + F2, "cross")


def test_duplicate_facet_is_an_overlap():
    V, F, _ = shapes3d.icosphere(1)
    F = np.concatenate([F, F[:1]])
    # the repeated triangle makes its three edges non-manifold and overlaps exactly
    with pytest.raises(lepp.InputError, match="overlap|bound no volume"):
        validate(V, F)


def test_folded_coplanar_overlap():
    """A box whose top is split in two triangles plus a third triangle over one of them."""
    V, F = _box()
    top = F[1]
    F = F[:1] + F[2:] + [[top[0], top[1], top[2]], [top[0], top[2], top[3]],
                          [top[0], top[1], top[2]][::-1], [top[0], top[1], top[2]]]
    with pytest.raises(lepp.InputError, match="overlap|bound no volume"):
        validate(V, F)


def test_edge_through_facet_interior():
    """A wall attached along the diagonal of a quad that does not list it."""
    V, F = _box()
    V = np.concatenate([V, [[0.5, 0.5, 2.0]]])
    # facet 1 is the top z = 1 (vertices 4..7 by shapes3d.extrude); a tent on its
    # diagonal 4-6 touches its interior
    F2 = F + [[4, 6, 8], [6, 4, 8]]
    _err(V, F2, "crosses the interior of facet 1|cross|overlap")


def test_duplicates_merged_and_reported():
    V, F = _box()
    V2 = np.concatenate([V, V[:1]])
    F2 = [list(f) for f in F]
    F2[0] = [8 if v == 0 else v for v in F2[0]]
    p = validate(V2, F2)
    assert p.report["duplicates"] == {8: 0}
    assert len(p.points) == 8 and p.vertex_map[8] == 0


def test_coplanar_merge_of_a_triangulated_box():
    V, F = _box()
    T = np.array([t for f in F for t in ([f[0], f[1], f[2]], [f[0], f[2], f[3]])])
    p = validate(V, T)
    assert p.n_facets == 12
    p = validate(V, T, merge_coplanar=True)
    assert p.n_facets == 6
    assert sorted(len(g) for g in p.report["merged_facets"].values()) == [2] * 6
    s = lepp.triangulate_surface(V, T, merge_coplanar=True, min_angle=30, max_area=0.05)
    assert s.complete and len(np.unique(s.facets)) == 6


def test_coplanar_merge_finds_holes():
    """A tunnel block given as triangles: the merged top and bottom have a hole."""
    V, F, A = shapes3d.tunnel_block()
    p = validate(V, F)
    T = p.triangles
    q = validate(V, T, merge_coplanar=True)
    assert q.n_facets == 10
    X = q.points
    ar = 0.5 * np.linalg.norm(np.cross(X[q.triangles[:, 1]] - X[q.triangles[:, 0]],
                                       X[q.triangles[:, 2]] - X[q.triangles[:, 0]]), axis=1)
    assert np.isclose(ar.sum(), A.sum(), rtol=1e-12)
    assert len(q.facet_holes) >= 2


def test_sheet_algebra():
    """GF(2): sheets in no mod-2 cycle of the edge x sheet incidence."""
    # three sheets on one edge: any two form a cycle -> all bound volume
    assert _sheets_in_no_cycle({0: {0: 1, 1: 1, 2: 1}}) == set()
    # a sheet alone on an edge with odd parity and nothing else: in no cycle
    assert _sheets_in_no_cycle({0: {0: 1}, 1: {1: 1, 2: 1}}) == {0}
    # x0 + x1 = 0 and x1 = 0 force sheets 0 and 1 out; 2 and 3 close each other
    assert _sheets_in_no_cycle({0: {0: 1, 1: 1}, 1: {1: 1}, 2: {2: 1, 3: 1}}) == {0, 1}
    # a cycle through all three: every sheet in it
    assert _sheets_in_no_cycle({0: {0: 1, 1: 1}, 1: {1: 1, 2: 1}, 2: {0: 1, 1: 1}}) == set()
