"""The plotting examples of the triangle package's documentation, on a non-interactive
backend: compare an input with its mesh, plot the sample data, a Voronoi diagram, and a
mesh with its regions and attributes; figures written to PNG files."""
import os
import tempfile

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import triangle as tr  # noqa: E402
import triangle.plot  # noqa: E402,F401 - the module is importable too

out_dir = tempfile.mkdtemp(prefix="tri_plots_")
saved = []


def save(name):
    path = os.path.join(out_dir, name + ".png")
    plt.savefig(path)
    plt.close("all")
    saved.append(path)


A = tr.get_data("A")
B = tr.triangulate(A, "pq")
tr.compare(plt, A, B)
save("A")

face = tr.get_data("face")
t = tr.triangulate(face, "pq")
tr.comparev(plt, face, t)
save("face")

pts = np.array([[0, 0], [0, 1], [0.5, 0.5], [1, 1], [1, 0]], float)
points, edges, ray_origin, ray_direct = tr.voronoi(pts)
d = dict(vertices=points, edges=edges, ray_origins=ray_origin, ray_directions=ray_direct)
ax = plt.axes()
tr.plot(ax, **dict(vertices=pts))
tr.plot(ax, **d)
save("voronoi")

la = tr.get_data("la")
mesh = tr.triangulate(la, "pq30Aa")
ax = plt.axes()
tr.plot(ax, **mesh)
n_lines = len(ax.lines)
save("la")

box = tr.get_data("box")
ax = plt.axes()
tr.plot(ax, labels=True, **tr.triangulate(box, "pc"))
save("box")

for p in saved:
    assert os.path.getsize(p) > 1000, p
print(f"{len(saved)} figures in {out_dir}")
