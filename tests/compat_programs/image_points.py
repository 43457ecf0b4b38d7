"""Image meshing: sample points on the edges and in the flat areas of a synthetic
grey-level image, triangulate them (Delaunay, then the convex hull with 'c' and
neighbours with 'n'), and colour every triangle with the mean intensity of its
corners, as image-vectorisation and "low-poly" tools do."""
import numpy as np
import triangle as tr

H, W = 120, 160
yy, xx = np.mgrid[0:H, 0:W]
image = ((xx - 60) ** 2 + (yy - 50) ** 2 < 35 ** 2).astype(float) * 0.8 + 0.1 * (xx / W)

# points: strong gradient pixels plus a coarse grid (a point cloud with duplicates)
gy, gx = np.gradient(image)
strength = np.hypot(gx, gy)
ey, ex = np.nonzero(strength > 0.2)
keep = np.random.default_rng(0).random(len(ex)) < 0.5
pts = np.column_stack([ex[keep], ey[keep]]).astype(float)
grid = np.stack(np.meshgrid(np.arange(8, W - 1, 16), np.arange(8, H - 1, 16)), -1).reshape(-1, 2)
corners = np.array([[0, 0], [W - 1, 0], [W - 1, H - 1], [0, H - 1]], float)
pts = np.vstack([corners, pts, grid, grid[:5]])       # 5 duplicates, as real clouds have

tris = tr.delaunay(pts)
mesh = tr.triangulate({"vertices": pts}, "cn")
assert mesh["triangles"].shape[1] == 3 and mesh["neighbors"].shape == mesh["triangles"].shape
hull = tr.convex_hull(pts)
hull_set = {tuple(sorted(e)) for e in hull.tolist()}
assert {0, 1, 2, 3} <= set(np.unique(hull))            # the image corners are on the hull

P = mesh["vertices"]
T = mesh["triangles"]
xi = np.clip(P[:, 0].round().astype(int), 0, W - 1)
yi = np.clip(P[:, 1].round().astype(int), 0, H - 1)
colour = image[yi, xi][T].mean(axis=1)
assert colour.shape == (len(T),)
# the triangulation covers the image rectangle
a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
assert abs(area.sum() - (W - 1) * (H - 1)) < 1e-6
assert len(tris) == len(T)                              # same Delaunay count
# duplicates are in no triangle
used = np.zeros(len(pts), bool)
used[T.ravel()] = True
assert used.sum() == len(np.unique(pts, axis=0))
print(f"{len(pts)} points, {len(T)} triangles, {len(hull)} hull edges")
