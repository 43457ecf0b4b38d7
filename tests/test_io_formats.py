"""File formats: a .poly file and a GeoJSON file are meshed and written as .vtu and .msh;
meshio reads them back with the segment markers and region attributes, and the meshes
read back pass the independent checker.  Also: Triangle's files, SVG, PNG, XDMF,
shapely geometries, lepp.read."""
import json

import numpy as np
import pytest

import lepp
from lepp.io import from_geojson, read_geojson, write
from lepp.tri.check import check_mesh

POLY = """\
# a 4 x 2 rectangle cut in two regions by the segment x = 2, a square hole in the left one
10 2 0 1
1 0 0 0
2 2 0 0
3 4 0 0
4 4 2 0
5 2 2 0
6 0 2 0
7 0.5 0.5 0
8 1.5 0.5 0
9 1.5 1.5 0
10 0.5 1.5 0
11 1
1 1 2 1
2 2 3 1
3 3 4 2
4 4 5 1
5 5 6 1
6 6 1 3
7 2 5 4
8 7 8 5
9 8 9 5
10 9 10 5
11 10 7 5
1
1 1 1
2
1 3 1 10 0.2
2 1 0.2 20 0.1
"""

GEOJSON = {
    "type": "FeatureCollection",
    "features": [
        {"type": "Feature", "properties": {"attribute": 5},
         "geometry": {"type": "Polygon", "coordinates": [
             [[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]],
             [[0.5, 0.5], [0.5, 1.5], [1.5, 1.5], [1.5, 0.5], [0.5, 0.5]]]}},
        {"type": "Feature", "properties": {"region": 7},
         "geometry": {"type": "MultiPolygon", "coordinates": [
             [[[2, 0], [4, 0], [4, 2], [2, 2], [2, 0]]]]}},
    ],
}


def _mesh(pslg, **kw):
    return lepp.triangulate(pslg["vertices"], pslg.get("segments"), pslg.get("holes"),
                            regions=pslg.get("regions"),
                            segment_markers=pslg.get("segment_markers"), **kw)


def _canon(mesh):
    """Geometry-keyed multisets: triangles with attributes, segment edges with markers
    (files may renumber points and reorder cells)."""
    P = mesh.points
    attrs = (mesh.triangle_attributes if mesh.triangle_attributes is not None
             else [None] * len(mesh.triangles))
    tri = sorted(tuple(sorted(map(tuple, P[t].tolist()))) + (a,)
                 for t, a in zip(mesh.triangles, attrs))
    seg = sorted(tuple(sorted(map(tuple, P[s].tolist()))) + (int(m),)
                 for s, m in zip(mesh.segments, mesh.segment_markers))
    return tri, seg


def _check(mesh, area):
    return check_mesh(mesh.points, mesh.triangles, segments=mesh.segments, area=area,
                      area_rtol=1e-12)


@pytest.fixture(scope="module")
def poly_mesh(tmp_path_factory):
    path = tmp_path_factory.mktemp("poly") / "two.poly"
    path.write_text(POLY)
    pslg = lepp.read(path)
    assert pslg["segments"].shape == (11, 2) and pslg["regions"].shape == (2, 4)
    mesh = _mesh(pslg, min_angle=25)
    # region attributes and areas
    cen = mesh.points[mesh.triangles].mean(axis=1)
    assert set(np.unique(mesh.triangle_attributes[cen[:, 0] < 2])) == {20.0}
    assert set(np.unique(mesh.triangle_attributes[cen[:, 0] > 2])) == {10.0}
    return pslg, mesh


@pytest.fixture(scope="module")
def geojson_mesh(tmp_path_factory):
    path = tmp_path_factory.mktemp("geo") / "two.geojson"
    path.write_text(json.dumps(GEOJSON))
    pslg = lepp.read(path)
    mesh = _mesh(pslg, min_angle=25, max_area=0.1)
    return pslg, mesh


AREA = 8.0 - 1.0


def test_geojson_pslg():
    d = from_geojson(GEOJSON)
    # the shared edge x = 2 once, the 4 + 4 + 4 ring vertices with (2,0), (2,2) merged
    assert len(d["vertices"]) == 10 and len(d["segments"]) == 11
    assert sorted(set(d["segment_markers"].tolist())) == [1, 2, 3]
    assert [r["hole"] for r in d["rings"]] == [False, True, False]
    assert d["holes"].shape == (1, 2)
    hx, hy = d["holes"][0]
    assert 0.5 < hx < 1.5 and 0.5 < hy < 1.5
    assert d["regions"][:, 2].tolist() == [5.0, 7.0]
    (x0, y0), (x1, y1) = d["regions"][0, :2], d["regions"][1, :2]
    assert 0 < x0 < 2 and not (0.5 <= x0 <= 1.5 and 0.5 <= y0 <= 1.5)
    assert 2 < x1 < 4 and 0 < y1 < 2
    assert from_geojson(json.dumps(GEOJSON))["segments"].shape == (11, 2)


def test_geojson_mesh_is_valid(geojson_mesh):
    pslg, mesh = geojson_mesh
    _check(mesh, AREA)
    cen = mesh.points[mesh.triangles].mean(axis=1)
    assert np.all(mesh.triangle_attributes[cen[:, 0] < 2] == 5.0)
    assert np.all(mesh.triangle_attributes[cen[:, 0] > 2] == 7.0)
    # the hole ring keeps its own marker
    mid = mesh.points[mesh.segments].mean(axis=1)
    inner = (mid[:, 0] > 0.4) & (mid[:, 0] < 1.6) & (mid[:, 1] > 0.4) & (mid[:, 1] < 1.6)
    assert np.all(mesh.segment_markers[inner] == 2)


def test_shapely_geometry():
    import shapely.geometry as shapely
    from lepp.io import from_shapely
    g = shapely.MultiPolygon([
        shapely.Polygon([(0, 0), (2, 0), (2, 2), (0, 2)],
                        [[(0.5, 0.5), (0.5, 1.5), (1.5, 1.5), (1.5, 0.5)]]),
        shapely.Polygon([(2, 0), (4, 0), (4, 2), (2, 2)])])
    d = from_shapely(g)
    mesh = _mesh(d, min_angle=20)
    _check(mesh, g.area)
    assert set(np.unique(mesh.triangle_attributes)) == {1.0, 2.0}


@pytest.mark.parametrize("which", ["poly", "geojson"])
@pytest.mark.parametrize("fmt", [".vtu", ".msh", "-22.msh"])
def test_written_mesh_reads_back(which, fmt, poly_mesh, geojson_mesh, tmp_path):
    import meshio
    pslg, mesh = poly_mesh if which == "poly" else geojson_mesh
    _check(mesh, AREA)
    path = tmp_path / ("out" + fmt)
    write(mesh, path, **({"gmsh_version": "2.2"} if fmt.startswith("-22") else {}))
    m = meshio.read(path)
    types = {c.type for c in m.cells}
    assert types == {"triangle", "line"}
    n_tri = sum(len(c.data) for c in m.cells if c.type == "triangle")
    n_line = sum(len(c.data) for c in m.cells if c.type == "line")
    assert n_tri == len(mesh.triangles) and n_line == len(mesh.segments)
    phys = m.cell_data["gmsh:physical"]
    tri_tags = np.concatenate([p for p, c in zip(phys, m.cells) if c.type == "triangle"])
    line_tags = np.concatenate([p for p, c in zip(phys, m.cells) if c.type == "line"])
    # the physical tags are the region attributes and the segment markers themselves
    assert sorted(set(tri_tags.tolist())) == sorted(set(mesh.triangle_attributes.tolist()))
    assert sorted(set(line_tags.tolist())) == sorted(set(mesh.segment_markers.tolist()))
    if fmt.endswith(".msh"):
        names = {k: tuple(np.asarray(v).tolist()) for k, v in m.field_data.items()}
        for a in set(mesh.triangle_attributes.tolist()):
            assert names[f"region:{a:g}"] == (int(a), 2)
    # and lepp.read gives the same mesh back, markers and attributes included
    back = lepp.read(path)
    assert _canon(back) == _canon(mesh)
    _check(back, AREA)
    if fmt != ".msh":            # gmsh 4.1 groups nodes by entity: points are permuted
        assert np.array_equal(back.points, mesh.points)
        assert np.array_equal(back.segment_markers, mesh.segment_markers)


def test_non_integer_attributes_and_zero_markers(tmp_path):
    d = from_geojson(GEOJSON)
    d["regions"][:, 2] = [0.5, -2.25]
    mesh = _mesh(dict(d, segment_markers=d["segment_markers"] - 1))
    for name in ("a.msh", "a.vtu"):
        write(mesh, tmp_path / name)
        back = lepp.read(tmp_path / name)
        assert _canon(back) == _canon(mesh)


def test_to_meshio_and_trimesh_methods(poly_mesh, tmp_path):
    _, mesh = poly_mesh
    m = mesh.to_meshio()
    assert m.points.shape == (len(mesh.points), 3)
    assert np.array_equal(m.cell_data["attribute"][0], mesh.triangle_attributes)
    assert np.array_equal(m.cell_data["marker"][1], mesh.segment_markers)
    pm = m.point_data["marker"]
    on_seg = np.zeros(len(mesh.points), bool)
    on_seg[mesh.segments.ravel()] = True
    assert np.all(pm[on_seg] > 0) and np.all(pm[~on_seg] == 0)
    assert mesh.write(tmp_path / "m.vtu") == str(tmp_path / "m.vtu")


def test_triangle_files_and_svg_need_nothing(poly_mesh, tmp_path):
    _, mesh = poly_mesh
    write(mesh, tmp_path / "m.node")
    for ext in (".node", ".ele", ".poly"):
        assert (tmp_path / ("m" + ext)).exists()
    back = lepp.read(tmp_path / "m.ele")
    assert np.array_equal(back.points, mesh.points)
    assert np.array_equal(back.triangles, mesh.triangles)
    assert np.array_equal(back.triangle_attributes, mesh.triangle_attributes)
    assert _canon(back) == _canon(mesh)
    node = lepp.read(tmp_path / "m.node")            # a .node alone is a point set
    assert node["segments"].shape == (0, 2)
    write(mesh, tmp_path / "m.svg")
    assert (tmp_path / "m.svg").read_text().startswith("<svg")


def test_png_and_plot(poly_mesh, tmp_path):
    _, mesh = poly_mesh
    write(mesh, tmp_path / "m.png")
    assert (tmp_path / "m.png").stat().st_size > 1000
    import matplotlib.pyplot as plt
    ax = mesh.plot()
    assert ax is not None
    plt.close("all")


def test_xdmf(poly_mesh, tmp_path):
    _, mesh = poly_mesh
    write(mesh, tmp_path / "m.xdmf")
    back = lepp.read(tmp_path / "m.xdmf")
    assert _canon(back) == _canon(mesh)


def test_read_errors(tmp_path):
    with pytest.raises(lepp.InputError):
        lepp.read(tmp_path / "missing.poly")
    bad = tmp_path / "bad.geojson"
    bad.write_text("{not json")
    with pytest.raises(lepp.InputError):
        read_geojson(bad)
    bad.write_text(json.dumps({"type": "Polygon", "coordinates": [[[0, 0], [1, 1]]]}))
    with pytest.raises(lepp.InputError):
        read_geojson(bad)
    bad.write_text(json.dumps({"type": "Torus"}))
    with pytest.raises(lepp.InputError):
        read_geojson(bad)
