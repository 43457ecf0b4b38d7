"""Adaptive FEM loop: mesh, estimate an error per triangle, mark the worst, refine them
with 'r' and per-triangle 'triangle_max_area' (-1: leave alone), carry a material id in
'triangle_attributes' through the refinements, repeat.  The target is a function with a
sharp layer near a corner, so the marked triangles cluster there."""
import numpy as np
import triangle as tr


def target(x, y):
    return np.arctan(60 * (np.hypot(x - 1, y - 1) - 0.5))


def areas(P, T):
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def indicator(P, T):
    """Interpolation error at the centroid against the linear interpolant."""
    cen = P[T].mean(axis=1)
    return np.abs(target(*cen.T) - target(P[:, 0], P[:, 1])[T].mean(axis=1)) * np.sqrt(areas(P, T))


square = {"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]],
          "segments": [[0, 1], [1, 2], [2, 3], [3, 0]], "segment_markers": [1, 2, 3, 4]}
mesh = tr.triangulate(square, "pq30a0.02")
mesh["triangle_attributes"] = np.where(mesh["vertices"][mesh["triangles"]].mean(axis=1)[:, 0] < 0.5,
                                       1.0, 2.0).reshape(-1, 1)
history = []
for step in range(4):
    P, T = mesh["vertices"], mesh["triangles"]
    eta = indicator(P, T)
    marked = eta > 0.3 * eta.max()
    tma = np.where(marked, areas(P, T) / 2, -1.0)
    history.append((len(P), float(np.sqrt((eta ** 2).sum()))))
    mesh = tr.triangulate({"vertices": P, "triangles": T, "triangle_max_area": tma,
                           "triangle_attributes": mesh["triangle_attributes"]}, "rpq25a")
    new_P, new_T = mesh["vertices"], mesh["triangles"]
    assert np.array_equal(new_P[:len(P)], P)             # refinement keeps the vertices
    assert abs(areas(new_P, new_T).sum() - 1.0) < 1e-12
    assert len(new_P) > len(P)
    # Triangle averages the attributes of triangles it re-forms: round to the material
    attr = mesh["triangle_attributes"]
    assert attr.min() >= 1.0 and attr.max() <= 2.0
    mesh["triangle_attributes"] = np.round(attr)

P, T = mesh["vertices"], mesh["triangles"]
history.append((len(P), float(np.sqrt((indicator(P, T) ** 2).sum()))))
print("vertices / estimated error:", history)
assert history[-1][1] < history[0][1]
# the refinement went where the layer is
cen = P[T].mean(axis=1)
near = np.abs(np.hypot(cen[:, 0] - 1, cen[:, 1] - 1) - 0.5) < 0.05
assert areas(P, T)[near].mean() < areas(P, T)[~near].mean()
material = np.round(mesh["triangle_attributes"][:, 0])
assert np.all(material[cen[:, 0] < 0.3] == 1.0) and np.all(material[cen[:, 0] > 0.7] == 2.0)
