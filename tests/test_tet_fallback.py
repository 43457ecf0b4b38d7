"""When the final conformity check rejects the improved mesh, lepp.tetrahedralize
returns the conforming tetrahedralization the improvement started from (mesh3d's
fallback), says so, and keeps the improvement's report; if that mesh fails the check
too, the improved mesh is returned with both reasons.  The loss is simulated by a
checker that rejects the first mesh it sees (a real loss is rare: session 7's was a
false alarm of the checker, tests/test_tet_corner_cascade.py)."""
import numpy as np
import pytest

import lepp
import lepp.tet.check as C
import plc3d_shapes as Z


def _rejecting(monkeypatch, times):
    real = C.check_plc_tetmesh
    seen = []

    def check(points, tets, *a, **k):
        seen.append(len(points))
        if len(seen) <= times:
            raise C.TetCheckError("edges", "simulated: input edge 0-1 is not a union of mesh edges")
        return real(points, tets, *a, **k)
    monkeypatch.setattr(C, "check_plc_tetmesh", check)
    return seen


@pytest.mark.parametrize("shape", ["lblock", "two_regions"])
def test_the_conforming_mesh_is_returned(monkeypatch, shape):
    kw, vol = getattr(Z, shape)()
    # recovery alone (regional volume bounds would start the improvement)
    plain = lepp.tetrahedralize(**{**kw, "regions": [r[:4] for r in kw.get("regions", [])]
                                   or None})
    seen = _rejecting(monkeypatch, 1)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300)
    assert len(seen) == 2 and seen[0] > seen[1] == len(plain.points)
    assert not m.complete and m.report["conformity_lost"]
    assert m.report["returned"] == "recovered"
    assert "lost conformity" in m.report["reason"] and "before the improvement" in \
        m.report["reason"]
    # the mesh is the recovered one, bit for bit, and its report describes it
    for a, b in ((m.points, plain.points), (m.tets, plain.tets),
                 (m.neighbors, plain.neighbors), (m.faces, plain.faces),
                 (m.face_markers, plain.face_markers)):
        assert np.array_equal(a, b)
    if plain.tet_attributes is not None:
        assert np.array_equal(m.tet_attributes, plain.tet_attributes)
        assert [r["tets"] for r in m.report["regions"]] == \
            [r["tets"] for r in plain.report["regions"]]
    assert m.report["n_tets"] == len(m.tets) and m.report["n_faces"] == len(m.faces)
    assert np.array_equal(m.report["face_facets"], plain.report["face_facets"])
    assert m.report["steiner"] == plain.report["steiner"]
    # the improvement's report stays (it describes the mesh dropped)
    assert m.report["improvement"]["inserted"] > 0
    C.check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                        delaunay=False)


def test_both_rejected_returns_the_improved_mesh(monkeypatch):
    kw, vol = Z.lblock()
    seen = _rejecting(monkeypatch, 2)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300)
    assert len(seen) == 2
    assert not m.complete and m.report["conformity_lost"]
    assert "returned" not in m.report
    assert "fails the check too" in m.report["reason"]
    assert len(m.points) == seen[0]
