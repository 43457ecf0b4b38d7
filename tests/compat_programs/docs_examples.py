"""The examples of the triangle package's docstrings and documentation pages, run as its
users copy them (the checks are on structure, not on Triangle's exact numbers)."""
import numpy as np
import triangle as tr
from triangle import data  # noqa: F401 - the submodule is importable

# docstring of triangulate: the unit square with a maximum area
v = [[0, 0], [0, 1], [1, 1], [1, 0]]
t = tr.triangulate({"vertices": v}, "a0.2")
assert t["vertices"].tolist()[:4] == [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]
assert t["vertex_markers"].shape == (len(t["vertices"]), 1)
assert t["triangles"].shape[1] == 3

# docstring of delaunay and convex_hull
pts = [[0, 0], [0, 1], [0.5, 0.5], [1, 1], [1, 0]]
tri = tr.delaunay(pts)
assert len(tri) == 4
segments = tr.convex_hull([[0, 0], [0, 1], [1, 1], [1, 0]])
assert sorted(map(sorted, segments.tolist())) == [[0, 1], [0, 3], [1, 2], [2, 3]]

# docstring of voronoi
points, edges, ray_origin, ray_direct = tr.voronoi(pts)
assert len(points) == 4 and len(edges) == 4 and len(ray_origin) == 4

# documentation: "quality meshing" of the square with a hole
A = dict(vertices=np.array(((0, 0), (1, 0), (1, 1), (0, 1))))
B = tr.triangulate(A, "qa0.1")
assert len(B["vertices"]) > 4

# documentation: holes
def circle(N, R):
    i = np.arange(N)
    theta = i * 2 * np.pi / N
    pts = np.stack([np.cos(theta), np.sin(theta)], axis=1) * R
    seg = np.stack([i, i + 1], axis=1) % N
    return pts, seg


pts0, seg0 = circle(30, 1.4)
pts1, seg1 = circle(16, 0.6)
pts_h = np.vstack([pts0, pts1])
seg_h = np.vstack([seg0, seg1 + seg0.shape[0]])
A = dict(vertices=pts_h, segments=seg_h, holes=[[0, 0]])
B = tr.triangulate(A, "qpa0.05")
cen = B["vertices"][B["triangles"]].mean(axis=1)
assert np.all(np.hypot(*cen.T) > 0.55)

# documentation: the sample data sets with their switches
for name, opts in [("A", "pq"), ("box", "pc"), ("dots", ""), ("ell", "q"),
                   ("face", "pq"), ("la", "pq30Aa"), ("spiral", "q"), ("double_hex", "pq"),
                   ("bbox.1", "ra"), ("greenland", "")]:
    d = tr.get_data(name)
    out = tr.triangulate(d, opts)
    assert "triangles" in out, name
    assert out["vertices"].dtype == np.float64 and out["triangles"].dtype == np.int32
    if "p" in opts and "segments" in d:
        assert "segments" in out and "segment_markers" in out

# documentation: regions with attributes and areas
pts = np.array([[0, 0], [0, 1], [0.5, 0.5], [1, 1], [1, 0]])
A = dict(vertices=pts, segments=[[0, 1], [1, 3], [3, 4], [4, 0], [0, 2], [2, 3]],
         regions=[[0.1, 0.5, 1, 0.01], [0.9, 0.5, 2, 0.05]])
B = tr.triangulate(A, "pA")
assert set(np.unique(B["triangle_attributes"])) == {1.0, 2.0}
C = tr.triangulate(A, "pAa")
assert len(C["vertices"]) > len(B["vertices"])

# documentation: refine a mesh with per-triangle areas
ell = tr.get_data("ell")
mesh = tr.triangulate(ell, "q")
mesh["triangle_max_area"] = np.full((len(mesh["triangles"]), 1), 0.5)
refined = tr.triangulate({"vertices": mesh["vertices"], "triangles": mesh["triangles"],
                          "triangle_max_area": mesh["triangle_max_area"]}, "ra")
assert len(refined["triangles"]) >= len(mesh["triangles"])
print("documentation examples: ok")
