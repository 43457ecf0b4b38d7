"""3D readers behind lepp.read and the surface writers: round trips and bad files."""
import numpy as np
import pytest

import lepp
import shapes3d
from surface_check import check_surface


@pytest.fixture(scope="module")
def surf():
    V, F, A = shapes3d.ALL["rotated_prism"]()
    return lepp.triangulate_surface(V, F, min_angle=25, max_area=0.2,
                                    facet_markers=np.arange(1, len(F) + 1))


@pytest.mark.parametrize("ext, kw", [(".stl", {}), (".stl", {"ascii": True}), (".obj", {}),
                                     (".ply", {}), (".ply", {"ascii": True}), (".off", {})])
def test_round_trip(tmp_path, surf, ext, kw):
    path = tmp_path / ("s" + ext)
    surf.write(path, **kw)
    d = lepp.read(path)
    V, F = d["vertices"], d["facets"]
    assert len(F) == len(surf.triangles)
    if ext == ".stl":
        # STL lists triangles by coordinates (binary: float32); vertices are renumbered
        ref = surf.points[surf.triangles]
        if kw:
            assert np.array_equal(V[F], ref)
        else:
            assert np.array_equal(V[F], ref.astype(np.float32).astype(np.float64))
            return       # float32 rounding bends the facets of this rotated prism
    else:
        assert np.array_equal(V, surf.points) and np.array_equal(F, surf.triangles)
    if ext in (".obj", ".ply"):
        assert np.array_equal(d["facet_markers"], surf.facet_markers)
    s = lepp.triangulate_surface(**d)          # usable as keyword arguments
    A = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    check_surface(s.points, s.triangles, s.facets, V, list(F), A)


def test_vtu_through_meshio(tmp_path, surf):
    import meshio  # noqa: F401  (the test extra installs it)
    path = tmp_path / "s.vtu"
    surf.write(path)
    d = lepp.read(path)
    assert np.array_equal(d["vertices"], surf.points)
    assert np.array_equal(d["facets"], surf.triangles)
    assert np.array_equal(d["facet_markers"], surf.facet_markers)


POLY = """# a 3 x 2 x 1 block with a square tunnel (TetGen .poly, 1-based)
16 3 0 0
1 0 0 0
2 3 0 0
3 3 2 0
4 0 2 0
5 0 0 1
6 3 0 1
7 3 2 1
8 0 2 1
9 1 0.5 0
10 1 1.5 0
11 2 1.5 0
12 2 0.5 0
13 1 0.5 1
14 1 1.5 1
15 2 1.5 1
16 2 0.5 1
10 1
2 1 3
4 4 3 2 1
4 9 10 11 12
1 1.5 1 0
2 1 4
4 5 6 7 8
4 13 14 15 16
1 1.5 1 1
1 0 1
4 1 2 6 5
1 0 1
4 2 3 7 6
1 0 1
4 3 4 8 7
1 0 1
4 4 1 5 8
1 0 2
4 9 12 16 13
1 0 2
4 12 11 15 16
1 0 2
4 11 10 14 15
1 0 2
4 10 9 13 14
0
1
1 0.5 0.5 0.5 7 0.01
"""

SMESH = """# a unit cube, 0-based
8 3 0 0
0 0 0 0
1 1 0 0
2 1 1 0
3 0 1 0
4 0 0 1
5 1 0 1
6 1 1 1
7 0 1 1
6 1
4 3 2 1 0 5
4 4 5 6 7 6
4 0 1 5 4 1
4 1 2 6 5 2
4 2 3 7 6 3
4 3 0 4 7 4
0
"""


def test_tetgen_poly_with_facet_holes_and_regions(tmp_path):
    p = tmp_path / "tunnel.poly"
    p.write_text(POLY)
    d = lepp.read(p)
    assert d["vertices"].shape == (16, 3) and len(d["facets"]) == 10
    assert isinstance(d["facets"][0], dict) and d["facets"][0]["holes"] == [[1.5, 1.0, 0.0]]
    assert d["facet_markers"].tolist() == [3, 4, 1, 1, 1, 1, 2, 2, 2, 2]
    assert d["regions"].tolist() == [[0.5, 0.5, 0.5, 7.0, 0.01]]
    s = lepp.triangulate_surface(**d, min_angle=30, max_area=0.05)
    assert s.complete
    top = 0.5 * np.linalg.norm(np.cross(
        s.points[s.triangles[:, 1]] - s.points[s.triangles[:, 0]],
        s.points[s.triangles[:, 2]] - s.points[s.triangles[:, 0]]), axis=1)
    assert np.isclose(top[s.facets == 0].sum(), 6 - 1)      # the hole is not meshed


def test_smesh(tmp_path):
    p = tmp_path / "cube.smesh"
    p.write_text(SMESH)
    d = lepp.read(p)
    assert d["facet_markers"].tolist() == [5, 6, 1, 2, 3, 4]
    s = lepp.triangulate_surface(**d, min_angle=30, max_area=0.05)
    assert s.complete and set(s.facet_markers.tolist()) == {1, 2, 3, 4, 5, 6}


def test_2d_poly_still_2d(tmp_path):
    p = tmp_path / "sq.poly"
    p.write_text("4 2 0 0\n1 0 0\n2 1 0\n3 1 1\n4 0 1\n4 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n0\n")
    d = lepp.read(p)
    assert d["vertices"].shape == (4, 2)


@pytest.mark.parametrize("name, text, match", [
    ("a.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 7\n", "line 7: face 0 refers"),
    ("b.off", "OFF\n4 1\n0 0 0\n1 0 x\n", "line 4: vertex 1"),
    ("c.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n", "line 3: face index '3'"),
    ("d.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n",
     "a facet with 2 vertices"),
    ("e.stl", "garbage", "neither a binary STL"),
    ("f.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
     "needs 'vertex' and 'face'"),
    ("g.smesh", "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n1 0\n3 0 1 9\n",
     "line 7: facet 0 refers to point 9"),
])
def test_bad_files(tmp_path, name, text, match):
    p = tmp_path / name
    p.write_text(text)
    with pytest.raises(lepp.InputError, match=match):
        lepp.read(p)
