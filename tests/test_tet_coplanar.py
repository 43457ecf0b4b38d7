"""Coplanar facets merged for CAD/STL input (issue 14): lepp.tetrahedralize's
merge_coplanar (default on with surface="refine", as TetGen without -M), the report
(merged_facets, facet ids as input facet ids), markers, surface="keep", the tolerance,
and the checker's coplanar groups (tet/check.py), which must still catch real losses."""
import numpy as np
import pytest

import lepp
import plc3d_shapes as Z
from lepp.cli import main
from lepp.quality import tet_summary
from lepp.tet.check import TetCheckError, check_plc_tetmesh

CUBE = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)
QUADS = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]


def _check(m, kw, vol=None, **extra):
    groups = (m.report.get("merged_facets") or {}).get("groups")
    return check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                             volume=vol, holes=kw.get("holes"), delaunay=False,
                             coplanar=groups, **extra)


def _fan_cube():
    """The unit cube, every face a fan of 4 triangles around a vertex inside it, off its
    diagonals (a vertex inside the merged facet, on none of its boundary edges)."""
    P = list(CUBE)
    F = []
    for q in QUADS:
        c = len(P)
        P.append(CUBE[q].T @ np.array([0.4, 0.3, 0.2, 0.1]))
        F += [[q[k], q[(k + 1) % 4], c] for k in range(4)]
    return dict(vertices=np.array(P), facets=F)


def _roof(deg):
    """A unit cube whose top is a roof of two halves meeting at `deg` degrees along
    x = 0.5 (end walls pentagons), each half two triangles."""
    h = 0.5 * np.tan(np.radians((180.0 - deg) / 2))
    V = np.r_[CUBE, [[0.5, 0, 1 + h], [0.5, 1, 1 + h]]]
    F = [[0, 2, 3, 1], [1, 3, 7, 5], [0, 4, 6, 2], [0, 1, 5, 8, 4], [2, 6, 9, 7, 3]]
    for q in ([4, 8, 9, 6], [8, 5, 7, 9]):
        F += [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
    return dict(vertices=V, facets=F)


# ------------------------------------------------------------------- the STL part
def test_stl_block_hole_merged_reaches_18_degrees():
    """The part's thin coplanar fan triangles stopped the improvement at 1.51 degrees
    (budget hit) without merging; merged (the default), complete at 18."""
    kw, vol = Z.stl_block_hole()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 3000)
    mf = m.report["merged_facets"]
    assert mf["count"] == 54 and mf["facets"] == 208      # top, bottom, 4 sides, 48 wall quads
    assert m.complete, m.report.get("reason")
    s = tet_summary(m.points, m.tets)
    assert s["min_dihedral"] >= 17.5
    _check(m, kw, vol)
    # every facet id reported is an input facet id: a group's smallest member
    firsts = {g[0] for g in mf["groups"]}
    assert set(np.unique(m.report["face_facets"]).tolist()) == firsts
    # the user's diagonals are gone: the check against the facets as given fails
    with pytest.raises(TetCheckError):
        check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                          volume=vol, delaunay=False)


def test_merge_off_keeps_every_facet():
    """merge_coplanar=False (--no-merge, TetGen's -M) meshes the facets as given: every
    diagonal of the user's triangulation is a union of mesh edges, nothing is merged,
    and the thin fan triangles bound the quality as before (a small budget)."""
    kw, vol = Z.stl_block_hole()
    m = lepp.tetrahedralize(**kw, merge_coplanar=False)
    assert "merged_facets" not in m.report and m.complete
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol)
    assert set(np.unique(m.report["face_facets"]).tolist()) == set(range(208))
    m = lepp.tetrahedralize(**kw, merge_coplanar=False, min_dihedral=15,
                            max_volume=vol / 3000, max_vertices=3000)
    assert not m.complete
    assert tet_summary(m.points, m.tets)["min_dihedral"] < 10
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False)


def test_surface_keep_keeps_the_triangles():
    """surface="keep": the user's triangles are the surface (no merge by default, an
    error when both are asked); the interior is improved, the faces stay the fans'."""
    kw, vol = Z.stl_block_hole()
    with pytest.raises(lepp.InputError, match="keep"):
        lepp.tetrahedralize(**kw, surface="keep", merge_coplanar=True)
    kw = _fan_cube()
    m = lepp.tetrahedralize(**kw, surface="keep", min_dihedral=15, max_volume=0.01)
    assert "merged_facets" not in m.report
    assert len(m.points) > len(kw["vertices"])                 # interior points only
    F = {tuple(sorted(f)) for f in kw["facets"]}
    assert {tuple(sorted(f)) for f in m.faces.tolist()} == F
    assert sorted(m.report["face_facets"].tolist()) == list(range(24))
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=1.0, delaunay=False)


def test_stl_bracket_merged_recovers_with_few_points():
    """The L-bracket of 1,120 triangle facets (plc3d_shapes.stl_bracket) merges into 281
    facets; the conforming tetrahedralization then needs 17 Steiner points (measured
    unmerged: 14,452, 11.7 s), and an improved mesh keeps the merged PLC."""
    kw, vol = Z.stl_bracket()
    assert len(kw["facets"]) == 1120
    m = lepp.tetrahedralize(**kw)
    mf = m.report["merged_facets"]
    assert mf["count"] == 281 and mf["facets"] == 1120
    assert m.complete and len(m.points) < 600
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, coplanar=mf["groups"])           # and Delaunay
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300, max_vertices=10000)
    assert not m.report.get("conformity_lost"), m.report.get("reason")
    _check(m, kw, vol)


def test_torus_quads_merge():
    """A triangulated torus: each quad of the parametrisation is planar (an isosceles
    trapezoid, within rounding), so its two triangles merge; measured at vol / 3000:
    complete, 4,643 vertices, 15.47 degrees (unmerged: 15,135 vertices, 18.00)."""
    from test_tet_plc_large import torus
    P, F, vol = torus(60, 20)
    kw = dict(vertices=P, facets=F)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 3000)
    mf = m.report["merged_facets"]
    assert mf["count"] == 1200 and all(len(g) == 2 for g in mf["groups"])
    assert m.complete, m.report.get("reason")
    assert tet_summary(m.points, m.tets)["min_dihedral"] >= 15
    _check(m, kw, vol)


@pytest.mark.parametrize("name", ["cube", "lblock", "tunnel_block"])
def test_triangulated_polygons_mesh_as_the_polygons(name):
    """A PLC given as polygons (the tunnel block's with holes) and the same PLC given as
    its facets' triangulations (lepp.plc.validate's, as an STL export would): merged,
    the improved meshes are the same, bit for bit."""
    from lepp.plc import validate
    kw, vol = Z.ALL[name]()
    T = validate(kw["vertices"], kw["facets"]).triangles
    assert len(T) > len(kw["facets"])
    a = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 500)
    b = lepp.tetrahedralize(kw["vertices"], T, min_dihedral=15, max_volume=vol / 500)
    assert b.report["merged_facets"]["count"] == len(kw["facets"])
    assert a.complete and b.complete
    assert np.array_equal(a.points, b.points) and np.array_equal(a.tets, b.tets)


# ------------------------------------------------------------------- markers, ids
def test_markers_keep_facets_apart():
    """The cube's top split into two rectangles of different markers, every face two
    triangles: the rectangles' triangles merge, the rectangles do not, and every mesh
    face on the top keeps its rectangle's marker."""
    V = np.r_[CUBE, [[0.5, 0, 1], [0.5, 1, 1]]]
    faces = [([0, 2, 3, 1], 10), ([0, 1, 5, 8, 4], 12), ([2, 6, 9, 7, 3], 13),
             ([0, 4, 6, 2], 14), ([1, 3, 7, 5], 15), ([4, 8, 9, 6], 1), ([8, 5, 7, 9], 2)]
    F, mk = [], []
    for q, marker in faces:                      # each face a fan from its first vertex
        F += [[q[0], q[i], q[i + 1]] for i in range(1, len(q) - 1)]
        mk += [marker] * (len(q) - 2)
    kw = dict(vertices=V, facets=F, facet_markers=mk)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=0.002)
    assert m.complete, m.report.get("reason")
    groups = m.report["merged_facets"]["groups"]
    assert len(groups) == 7 and sorted(map(len, groups)) == [2] * 5 + [3] * 2
    assert all(len({mk[f] for f in g}) == 1 for g in groups)
    _check(m, kw, 1.0)
    c = m.points[m.faces].mean(axis=1)
    top = np.abs(c[:, 2] - 1) < 1e-12
    assert np.all(m.face_markers[top & (c[:, 0] < 0.5)] == 1)
    assert np.all(m.face_markers[top & (c[:, 0] > 0.5)] == 2)
    assert top.sum() > 20
    # face_facets name the smallest input facet of each group, consistent with markers
    ff = m.report["face_facets"]
    assert np.all(np.asarray(mk)[ff] == m.face_markers)


def test_vertex_inside_a_merged_facet_is_kept():
    kw = _fan_cube()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=0.005)
    assert m.report["merged_facets"]["count"] == 6
    assert m.complete and tet_summary(m.points, m.tets)["min_dihedral"] >= 15
    assert np.array_equal(m.points[:14], kw["vertices"])
    assert np.isin(np.arange(8, 14), m.tets).all()
    _check(m, kw, 1.0)


# ------------------------------------------------------------------- the tolerance
def test_rotated_part_still_merges():
    """The part turned by a random rotation: its coordinates are rounded, its flat faces
    only nearly planar; the default tolerance still merges them all."""
    kw, vol = Z.stl_block_hole()
    R = np.linalg.qr(np.random.default_rng(5).normal(size=(3, 3)))[0]
    if np.linalg.det(R) < 0:
        R[:, 0] = -R[:, 0]
    kw["vertices"] = kw["vertices"] @ R.T + [0.3, -1.7, 2.1]
    # the top face (z = 1 before) is no longer exactly flat in float64
    X = kw["vertices"]
    top = np.unique(np.asarray(kw["facets"])[52:104])
    nrm = np.cross(X[top[1]] - X[top[0]], X[top[2]] - X[top[0]])
    d = np.abs((X[top] - X[top[0]]) @ (nrm / np.linalg.norm(nrm)))
    assert 0 < d.max() < 1e-14
    m = lepp.tetrahedralize(**kw)
    assert m.report["merged_facets"]["count"] == 54
    assert m.complete, m.report.get("reason")
    _check(m, kw, vol)
    # improved: the Steiner points on the tilted merged facets are rounded off them;
    # the result still conforms (measured at vol / 3000: both merged and not, the
    # improvement does not reach 15 degrees on this tilted part, as on the rotated
    # L-block of test_tet_curved)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300, max_vertices=3000)
    assert not m.report.get("conformity_lost"), m.report.get("reason")
    assert len(m.points) > 1000
    _check(m, kw, vol)


def test_bent_surface_does_not_merge():
    """A roof bent by 1 degree (179 between its halves) is not flat at the default
    tolerance (its vertices are 0.009 of the size off a half's plane): each half's two
    triangles merge, the halves do not; a tolerance of 0.05 merges them, and the
    checker at the default tolerance rejects that group."""
    kw = _roof(179.0)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=0.01)
    assert m.report["merged_facets"]["groups"] == [[5, 6], [7, 8]]
    assert m.complete
    _check(m, kw)
    m = lepp.tetrahedralize(**kw, merge_coplanar=0.05)
    assert m.report["merged_facets"]["groups"] == [[5, 6, 7, 8]]
    with pytest.raises(TetCheckError, match="coplanar"):
        _check(m, kw)


def test_merge_coplanar_argument():
    kw = _fan_cube()
    for bad in (-1.0, float("nan"), "yes", 0.0):
        with pytest.raises(lepp.InputError, match="merge_coplanar"):
            lepp.tetrahedralize(**kw, merge_coplanar=bad)
    m = lepp.tetrahedralize(**kw, merge_coplanar=1e-6)
    assert m.report["merged_facets"]["count"] == 6


# ------------------------------------------------------------------- the checker
def test_checker_still_catches_losses():
    """With coplanar groups the checker rebuilds each merged facet from the user's
    facets: a mesh missing a piece of a merged facet, a group that is not coplanar, and
    a group the mesher did not merge all fail."""
    kw = _fan_cube()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=0.01)
    groups = m.report["merged_facets"]["groups"]
    P, T, NB = m.points, m.tets, m.neighbors
    check_plc_tetmesh(P, T, NB, kw["vertices"], kw["facets"], volume=1.0, coplanar=groups,
                      delaunay=False)
    # a tetrahedron on the boundary removed: a dent in one merged facet
    on_b = np.flatnonzero((NB < 0).any(axis=1))
    keep = np.ones(len(T), bool)
    keep[on_b[len(on_b) // 2]] = False
    with pytest.raises(TetCheckError) as e:
        check_plc_tetmesh(P, T[keep], None, kw["vertices"], kw["facets"], coplanar=groups,
                          delaunay=False)
    assert e.value.check == "facets"
    # two facets of different planes claimed as one group
    bad = [groups[0] + groups[1]] + groups[2:]
    with pytest.raises(TetCheckError, match="coplanar"):
        check_plc_tetmesh(P, T, NB, kw["vertices"], kw["facets"], coplanar=bad,
                          delaunay=False)
    # a facet in two groups, or out of range
    with pytest.raises(TetCheckError, match="coplanar"):
        check_plc_tetmesh(P, T, NB, kw["vertices"], kw["facets"],
                          coplanar=groups + [[0, 30]], delaunay=False)


def test_checker_group_of_a_face_with_a_hole():
    """The part's groups (its top and bottom: faces with a hole once merged) pass; a
    hole's wall strip claimed as a part of the top does not."""
    kw, vol = Z.stl_block_hole(16)
    m = lepp.tetrahedralize(**kw)
    groups = m.report["merged_facets"]["groups"]
    _check(m, kw, vol)
    # the hole's wall taken for a part of the top: the checker names the group
    top = max(groups, key=len)
    wall = [g for g in groups if len(g) == 2][-1]
    others = [g for g in groups if g is not top and g is not wall]
    with pytest.raises(TetCheckError, match="coplanar"):
        check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                          coplanar=others + [top + wall], delaunay=False)


# ------------------------------------------------------------------- the CLI
@pytest.fixture
def stl_off(tmp_path):
    kw, _ = Z.stl_block_hole(16)
    p = tmp_path / "part.off"
    V, F = kw["vertices"], kw["facets"]
    lines = ["OFF", f"{len(V)} {len(F)} 0"] + [" ".join(map(repr, map(float, q))) for q in V]
    lines += [f"{len(r)} " + " ".join(map(str, r)) for r in F]
    p.write_text("\n".join(lines) + "\n")
    return p, len(F)


def test_cli_merges_unless_no_merge(stl_off, capsys):
    p, nf = stl_off
    assert main(["mesh", str(p)]) == 0
    out = capsys.readouterr().out
    assert f"merged         {nf} coplanar input facets into 22 facets" in out
    assert main(["mesh", str(p), "--no-merge"]) == 0
    out = capsys.readouterr().out
    assert "merged" not in out and "complete       True" in out
    assert main(["mesh", str(p), "--surface", "keep"]) == 0
    assert "merged" not in capsys.readouterr().out
