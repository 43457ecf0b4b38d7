"""Boundary recovery of PLCs: lepp.tetrahedralize(vertices, facets, ...) (issue 13).

Every mesh goes through the independent checker (lepp.tet.check.check_plc_tetmesh):
orientation, conformity, local Delaunay, facets covered by area, input edges as unions of
mesh edges, every vertex kept, the PLC's volume, holes empty.
"""
import numpy as np
import pytest

import lepp
from lepp.tet.check import check_plc_tetmesh, TetCheckError

import plc3d_shapes as Z


def check(m, kw, vol):
    assert m.complete, m.report.get("reason")
    st = check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                           volume=vol, holes=kw.get("holes"),
                           merged=m.report.get("duplicates"),
                           coplanar=(m.report.get("merged_facets") or {}).get("groups"))
    assert len(m.faces) == len(m.face_markers) == len(m.report["face_facets"])
    st_ = m.report["steiner"]
    assert len(m.points) == len(kw["vertices"]) + st_["segments"] + st_["facets"] + \
        st_["interior"]
    return st


@pytest.mark.parametrize("name", sorted(Z.ALL))
def test_plc_shapes(name):
    kw, vol = Z.ALL[name]()
    m = lepp.tetrahedralize(**kw)
    check(m, kw, vol)
    # the faces on facets: boundary faces oriented outward (positive with the tet inside)
    assert m.faces.dtype == np.int32 and m.tets.dtype == np.int32


def test_same_input_same_mesh():
    for name in ("schoenhardt", "rotated_tunnel", "two_regions"):
        kw, _ = Z.ALL[name]()
        a = lepp.tetrahedralize(**kw)
        b = lepp.tetrahedralize(**kw)
        for x, y in ((a.points, b.points), (a.tets, b.tets), (a.neighbors, b.neighbors),
                     (a.faces, b.faces), (a.face_markers, b.face_markers)):
            assert np.array_equal(x, y)


def test_schoenhardt_needs_steiner_points():
    kw, vol = Z.schoenhardt()
    m = lepp.tetrahedralize(**kw)
    check(m, kw, vol)
    st = m.report["steiner"]
    assert st["segments"] + st["facets"] >= 1
    # keep the surface: the Delaunay tetrahedralization of the six vertices cannot conform
    k = lepp.tetrahedralize(**kw, surface="keep")
    assert not k.complete
    assert "keep" in k.report["reason"]
    assert k.report["missing_facets"] or k.report["missing_segments"]
    assert len(k.points) == 6
    with pytest.raises(TetCheckError):
        check_plc_tetmesh(k.points, k.tets, k.neighbors, kw["vertices"], kw["facets"],
                          volume=vol)


def test_keep_accepts_a_conforming_delaunay():
    kw, vol = Z.lblock()
    m = lepp.tetrahedralize(**kw, surface="keep")
    check(m, kw, vol)
    assert len(m.points) == len(kw["vertices"])


def test_budget_overflow_is_reported():
    kw, vol = Z.schoenhardt()
    m = lepp.tetrahedralize(**kw, max_steiner=0)
    assert not m.complete
    assert "budget" in m.report["reason"]
    assert m.report["missing_facets"] or m.report["missing_segments"]
    kw, vol = Z.big_surface(nu=40, nv=20)
    m = lepp.tetrahedralize(**kw, max_steiner=3, merge_coplanar=False)
    assert not m.complete and "budget" in m.report["reason"]


def test_regions_and_internal_facet():
    kw, vol = Z.two_regions()
    m = lepp.tetrahedralize(**kw)
    check(m, kw, vol)
    a = m.tet_attributes
    assert set(np.unique(a).tolist()) == {10.0, 20.0}
    v = m.volumes()
    assert abs(v[a == 10.0].sum() - 1.0) < 1e-12 and abs(v[a == 20.0].sum() - 1.0) < 1e-12
    # every tet is on the side of its region's seed
    c = m.points[m.tets].mean(axis=1)
    assert np.all((c[:, 0] < 1) == (a == 10.0))
    # the internal facet x = 1 (marker 3) is carried: its faces lie between two regions
    internal = m.faces[m.face_markers == 3]
    assert len(internal) >= 2
    assert np.all(m.points[internal][:, :, 0] == 1.0)
    assert abs(sum(0.5 * np.linalg.norm(np.cross(p[1] - p[0], p[2] - p[0]))
                   for p in m.points[internal]) - 1.0) < 1e-12
    assert set(np.unique(m.face_markers).tolist()) == set(range(1, 12))
    r = m.report["regions"]
    assert [x["max_volume"] for x in r] == [0.01, 0.02]
    assert [x["tets"] for x in r] == [int((a == 10.0).sum()), int((a == 20.0).sum())]


def test_boundary_faces_oriented_outward():
    kw, vol = Z.extruded_nonconvex_with_hole()
    m = lepp.tetrahedralize(**kw)
    check(m, kw, vol)
    # the signed volume enclosed by the faces (divergence theorem) is the mesh volume
    p = m.points[m.faces]
    enclosed = np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0
    assert abs(enclosed - vol) < 1e-9 * vol


def test_cavity_without_hole_seed_is_a_region():
    kw, vol = Z.box_with_cavity()
    del kw["holes"]
    m = lepp.tetrahedralize(**kw)
    check(m, kw, 27.0)
    # both sides of the cavity's facets are in the mesh: its faces are internal
    assert len(m.faces) > 12


def test_large_triangulated_surface():
    kw, vol = Z.big_surface()           # 10,200 triangle facets
    assert len(kw["facets"]) >= 10_000
    m = lepp.tetrahedralize(**kw)
    check(m, kw, vol)


def test_invalid_plc_is_input_error():
    kw, _ = Z.cube()
    with pytest.raises(lepp.InputError):
        lepp.tetrahedralize(kw["vertices"], kw["facets"][:-1])     # open boundary
    with pytest.raises(lepp.InputError):
        lepp.tetrahedralize(**kw, surface="move")
    with pytest.raises(lepp.InputError):
        lepp.tetrahedralize(kw["vertices"], holes=[[0.5, 0.5, 0.5]])


def test_read_off(tmp_path):
    kw, vol = Z.big_surface(nu=12, nv=8)
    V, F = kw["vertices"], kw["facets"]
    path = tmp_path / "s.off"
    with open(path, "w") as f:
        f.write(f"OFF\n{len(V)} {len(F)} 0\n")
        for x in V:
            f.write(" ".join(repr(float(c)) for c in x) + "\n")
        for t in F:
            f.write(f"3 {t[0]} {t[1]} {t[2]}\n")
    d = lepp.read(str(path))
    m = lepp.tetrahedralize(**d)
    check(m, d, vol)


def test_checker_catches_a_missing_facet():
    kw, vol = Z.lblock()
    m = lepp.tetrahedralize(**kw)
    # drop the tet(s) on one facet: volume and coverage must fail
    with pytest.raises(TetCheckError):
        check_plc_tetmesh(m.points, m.tets[1:], None, kw["vertices"], kw["facets"],
                          volume=vol)
    # a filled hole
    kc, volc = Z.box_with_cavity()
    filled = lepp.tetrahedralize(kc["vertices"], kc["facets"])
    with pytest.raises(TetCheckError, match="hole"):
        check_plc_tetmesh(filled.points, filled.tets, filled.neighbors, kc["vertices"],
                          kc["facets"], holes=kc["holes"])
    # a wrong volume
    with pytest.raises(TetCheckError):
        check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                          volume=vol * 1.01)


def test_bumpy_sphere_needs_facet_points():
    kw, vol = Z.bumpy_sphere(3, 2, 0.6)      # 1,280 facets, small dihedral angles
    m = lepp.tetrahedralize(**kw)
    check(m, kw, vol)
    assert m.report["steiner"]["facets"] >= 1 and m.report["steiner"]["segments"] >= 100


def _write_poly3(path, kw):
    """A TetGen .poly file (1-based) of the PLC kw."""
    V = kw["vertices"]
    lines = [f"{len(V)} 3 0 0"] + [f"{i + 1} {x!r} {y!r} {z!r}"
                                   for i, (x, y, z) in enumerate(V.tolist())]
    F = kw["facets"]
    mk = kw.get("facet_markers") or [0] * len(F)
    lines.append(f"{len(F)} 1")
    for f, m in zip(F, mk):
        rings = f["polygons"] if isinstance(f, dict) else [f]
        holes = f.get("holes", []) if isinstance(f, dict) else []
        lines.append(f"{len(rings)} {len(holes)} {m}")
        lines += [f"{len(r)} " + " ".join(str(v + 1) for v in r) for r in rings]
        lines += [f"{i + 1} " + " ".join(repr(float(x)) for x in h)
                  for i, h in enumerate(holes)]
    H = kw.get("holes", [])
    lines.append(f"{len(H)}")
    lines += [f"{i + 1} " + " ".join(repr(float(x)) for x in h) for i, h in enumerate(H)]
    R = kw.get("regions", [])
    lines.append(f"{len(R)}")
    lines += [f"{i + 1} " + " ".join(repr(float(x)) for x in r) for i, r in enumerate(R)]
    path.write_text("\n".join(lines) + "\n")


def test_read_poly(tmp_path):
    for name in ("box_with_cavity", "two_regions", "tunnel_block"):
        kw, vol = Z.ALL[name]()
        p = tmp_path / f"{name}.poly"
        _write_poly3(p, kw)
        d = lepp.read(str(p))
        m = lepp.tetrahedralize(**d)
        check(m, d, vol)
        ref = lepp.tetrahedralize(**kw)
        assert np.array_equal(m.tets, ref.tets) and np.array_equal(m.points, ref.points)
        if "regions" in kw:
            assert np.array_equal(m.tet_attributes, ref.tet_attributes)
