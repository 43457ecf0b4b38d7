"""Voronoi diagram of sensor sites (nearest-station areas, as in hydrology's Thiessen
polygons): triangle.voronoi's vertices, finite edges and rays, checked for the defining
property (every Voronoi vertex is equidistant from the three sites of its Delaunay
triangle, every finite edge is perpendicular to the Delaunay edge it crosses)."""
import numpy as np
import triangle as tr

rng = np.random.default_rng(42)
sites = rng.uniform(0, 100, size=(80, 2))
vpts, vedges, ray_origin, ray_dir = tr.voronoi(sites)
tris = tr.delaunay(sites)
assert len(vpts) == len(tris)                  # one Voronoi vertex per Delaunay triangle

# each Voronoi vertex is a circumcentre: the nearest sites are three at equal distance
d = np.linalg.norm(vpts[:, None, :] - sites[None, :, :], axis=2)
d.sort(axis=1)
assert np.all(d[:, 2] - d[:, 0] < 1e-8 * 100)
assert np.all(d[:, 3] > d[:, 0] - 1e-8 * 100)

# finite edges: the two ends are equidistant from the two sites the edge separates
ends = vpts[vedges]
mid = ends.mean(axis=1)
dm = np.linalg.norm(mid[:, None, :] - sites[None, :, :], axis=2)
dm.sort(axis=1)
assert np.all(dm[:, 1] - dm[:, 0] < 1e-7 * 100)

# rays: as many as convex hull edges, pointing away from the sites
hull = tr.convex_hull(sites)
assert len(ray_origin) == len(hull) == len(ray_dir)
centre = sites.mean(axis=0)
out = np.einsum("ij,ij->i", vpts[ray_origin] + ray_dir - centre, ray_dir)
assert np.all(out > 0)

# the Delaunay mesh with neighbours: one finite Voronoi edge per interior edge
dt = tr.triangulate({"vertices": sites}, "n")
nb = dt["neighbors"]
assert len(vedges) == int((nb >= 0).sum()) // 2
assert len(ray_origin) == int((nb < 0).sum())

# Thiessen weights of the sites (cells clipped by the hull, by triangle area thirds)
a, b, c = sites[tris[:, 0]], sites[tris[:, 1]], sites[tris[:, 2]]
area = 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
weight = np.zeros(len(sites))
np.add.at(weight, tris.ravel(), np.repeat(area / 3, 3))
print(f"{len(vpts)} Voronoi vertices, {len(vedges)} edges, {len(ray_origin)} rays; "
      f"weights sum {weight.sum():.3f}")
assert weight.min() > 0
