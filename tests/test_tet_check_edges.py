"""check_plc_tetmesh's vectorised input-edge check (11) (lepp.tet.check._chain_edges) against
its per-edge loop: the same verdicts on good meshes, on refined ones, with merged
duplicates and on broken ones (an input edge that is no union of mesh edges, a facet left
uncovered), and the vectorised path really passes the edges of a good mesh."""
import numpy as np
import pytest

import lepp
import lepp.tet.check as C
from lepp.tet.check import TetCheckError, check_plc_tetmesh

import plc3d_shapes as Z


def _verdict(*args, **kw):
    try:
        check_plc_tetmesh(*args, **kw)
        return "pass"
    except TetCheckError as e:
        return (e.check, str(e))


def _both(monkeypatch, *args, **kw):
    """(verdict with the vectorised path, verdict with the per-edge loop alone, the
    edges the vectorised path passed, the distinct input edges)."""
    got = {}
    orig = C._chain_edges

    def rec(P, V, E, pairs, mg, tol, diam):
        r = orig(P, V, E, pairs, mg, tol, diam)
        got["ok"] = set(r)     # the checker adds to r
        got["all"] = {(min(a, b), max(a, b)) for a, b in pairs.tolist()}
        # E: the sorted unique mesh edges (the int64-key unique gives np.unique(axis=0)'s)
        assert np.array_equal(E, np.unique(E, axis=0))
        return r
    monkeypatch.setattr(C, "_chain_edges", rec)
    fast = _verdict(*args, **kw)
    monkeypatch.setattr(C, "_chain_edges", lambda *a: set())
    slow = _verdict(*args, **kw)
    monkeypatch.setattr(C, "_chain_edges", orig)
    return fast, slow, got.get("ok"), got.get("all")


CASES = [("cube", {}), ("lblock", {"max_volume": 0.01}), ("box_with_cavity", {}),
         ("schoenhardt", {"min_dihedral": 15}), ("two_regions", {"max_volume": 0.02}),
         ("rotated_tunnel", {"min_dihedral": 15})]


@pytest.mark.parametrize("name,opts", CASES)
def test_same_verdicts_as_the_loop(monkeypatch, name, opts):
    kw, vol = Z.ALL[name]()
    m = lepp.tetrahedralize(**kw, **opts)
    assert not m.report.get("conformity_lost")
    args = (m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"])
    opt = dict(volume=vol, holes=kw.get("holes"), merged=m.report.get("duplicates"),
               delaunay=False)
    fast, slow, ok, alle = _both(monkeypatch, *args, **opt)
    assert fast == slow == "pass"
    assert ok == alle          # every input edge passed by the vectorised path
    if opts:                   # refined: some input edges are split into chains
        assert len(m.points) > len(kw["vertices"])


def test_spheroid_refined_and_broken(monkeypatch):
    kw, vol = Z.big_surface(12, 9)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300,
                            merge_coplanar=False)     # every triangle's edges checked
    assert not m.report.get("conformity_lost")
    V, F = kw["vertices"], kw["facets"]
    opt = dict(volume=vol, merged=m.report.get("duplicates"), delaunay=False)
    fast, slow, ok, alle = _both(monkeypatch, m.points, m.tets, m.neighbors, V, F, **opt)
    assert fast == slow == "pass" and ok == alle
    # an input edge through the volume (a two-vertex ring): no union of mesh edges
    far = int(np.argmax(np.linalg.norm(V - V[0], axis=1)))
    F2 = list(map(list, F)) + [{"polygons": [[0, far]]}]
    fast, slow, ok, alle = _both(monkeypatch, m.points, m.tets, m.neighbors, V, F2, **opt)
    assert fast == slow and fast[0] == "edges" and f"edge 0-{far}" in fast[1]
    assert (0, far) not in ok and ok == alle - {(0, far)}
    # a facet left uncovered (a boundary tet dropped): fails before the edges
    bt = int(np.flatnonzero((m.neighbors < 0).any(axis=1))[0])
    T = np.delete(m.tets, bt, axis=0)
    fast, slow, _, _ = _both(monkeypatch, m.points, T, None, V, F, **opt)
    assert fast == slow and fast[0] == "facets"


def test_face_diagonals_not_in_the_mesh(monkeypatch):
    # both diagonals of a cube face as extra input edges (two-vertex rings): the
    # unrefined mesh splits the face along one, so the other is missing; the facets stay
    # covered, so check (11) is the one to fail, with the same message on both paths
    kw, vol = Z.cube()
    m = lepp.tetrahedralize(**kw)
    assert m.complete and len(m.points) == 8
    V = kw["vertices"]
    face = next(list(map(int, f)) for f in kw["facets"] if len(f) == 4)
    diag = [(min(face[0], face[2]), max(face[0], face[2])),
            (min(face[1], face[3]), max(face[1], face[3]))]
    F = list(kw["facets"]) + [{"polygons": [list(d)]} for d in diag]
    fast, slow, ok, alle = _both(monkeypatch, m.points, m.tets, m.neighbors, V, F,
                                 volume=vol, delaunay=False)
    assert fast == slow and fast[0] == "edges"
    missing = alle - ok
    assert len(missing) == 1 and missing < set(diag)
    for d in missing:
        assert f"edge {d[0]}-{d[1]}" in fast[1]


def test_merged_duplicates(monkeypatch):
    kw, vol = Z.cube()
    V = np.vstack([kw["vertices"], kw["vertices"][:1]])
    n0 = len(kw["vertices"])
    F = [list(f) for f in kw["facets"]]
    k = next(j for j, f in enumerate(F) if 0 in f)
    F[k] = [n0 if x == 0 else x for x in F[k]]
    m = lepp.tetrahedralize(V, F, max_volume=0.01)
    assert m.complete, m.report.get("reason")
    assert m.report.get("duplicates")
    fast, slow, ok, alle = _both(monkeypatch, m.points, m.tets, m.neighbors, V, F,
                                 volume=vol, merged=m.report["duplicates"], delaunay=False)
    assert fast == slow == "pass" and ok == alle


@pytest.mark.parametrize("seed", [2, 5])
def test_bumpy_spheres_split_edges(monkeypatch, seed):
    # small dihedral angles: many input edges split by segment points into chains
    kw, vol = Z.bumpy_sphere(2, seed, 0.6)
    m = lepp.tetrahedralize(**kw)
    assert not m.report.get("conformity_lost")
    assert m.report["steiner"]["segments"] >= 1
    fast, slow, ok, alle = _both(monkeypatch, m.points, m.tets, m.neighbors, kw["vertices"],
                                 kw["facets"], volume=vol, merged=m.report.get("duplicates"),
                                 delaunay=False)
    assert fast == slow == "pass" and ok == alle


@pytest.mark.parametrize("off,verdict", [(0.1, "pass"), (10.0, "edges")])
def test_vertex_off_an_input_edge(monkeypatch, off, verdict):
    # the refined cube's z = 0 face has mesh vertices along its diagonal 0-2; as an extra
    # input edge it is a chain.  One of them moved within the face, across the diagonal,
    # by `off` times the tolerance: within it the chain stands, beyond it the chain breaks
    kw, vol = Z.cube()
    m = lepp.tetrahedralize(**kw, max_volume=0.002)
    V = kw["vertices"]
    assert np.array_equal(V[0], [0, 0, 0]) and np.array_equal(V[2], [1, 1, 0])
    F = list(kw["facets"]) + [{"polygons": [[0, 2]]}]
    opt = dict(volume=vol, delaunay=False)
    fast, slow, ok, alle = _both(monkeypatch, m.points, m.tets, m.neighbors, V, F, **opt)
    assert fast == slow == "pass" and ok == alle
    P = m.points.copy()
    on = np.flatnonzero((P[:, 2] == 0) & (P[:, 0] == P[:, 1]) & (P[:, 0] > 0) & (P[:, 0] < 1))
    assert len(on) >= 2
    i = on[np.argmin(np.abs(P[on, 0] - 0.5))]
    tol = 1e-9 * np.sqrt(3.0)
    P[i] += off * tol * np.array([1.0, -1.0, 0.0]) / np.sqrt(2.0)
    fast, slow, ok, alle = _both(monkeypatch, P, m.tets, m.neighbors, V, F, **opt)
    if verdict == "pass":
        assert fast == slow == "pass" and ok == alle
    else:
        assert fast == slow and fast[0] == "edges" and "edge 0-2" in fast[1]
        assert ok == alle - {(0, 2)}
