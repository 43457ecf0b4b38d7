"""Second-order elements: 'o2' gives 6-node triangles (corners, then the midpoints of
the edges opposite corners 0, 1, 2).  A structural-mechanics pre-processor checks the node
layout, integrates x^2 exactly with the quadratic shape functions and writes the element
table with the marker of every node."""
import numpy as np
import triangle as tr

plate = {"vertices": [[0, 0], [4, 0], [4, 1], [0, 1]],
         "segments": [[0, 1], [1, 2], [2, 3], [3, 0]], "segment_markers": [10, 20, 30, 40]}
mesh = tr.triangulate(plate, "pq30a0.1o2en")
P, T6 = mesh["vertices"], mesh["triangles"]
assert T6.shape[1] == 6 and T6.dtype == np.int32
corners = np.unique(T6[:, :3])
mids = np.unique(T6[:, 3:])
assert len(np.intersect1d(corners, mids)) == 0
for k, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):
    assert np.allclose(P[T6[:, 3 + k]], 0.5 * (P[T6[:, i]] + P[T6[:, j]]))
# each midpoint is shared by the two triangles of its edge: 'edges' has one per edge
assert len(mids) == len(mesh["edges"])

# integrate f = x^2 over the plate with the 6-node element (3-point rule, exact for P2)
gauss = np.array([[1 / 6, 1 / 6], [2 / 3, 1 / 6], [1 / 6, 2 / 3]])


def shape(xi, eta):
    l1, l2, l0 = xi, eta, 1 - xi - eta
    return np.array([l0 * (2 * l0 - 1), l1 * (2 * l1 - 1), l2 * (2 * l2 - 1),
                     4 * l1 * l2, 4 * l2 * l0, 4 * l0 * l1])


total = 0.0
for t in T6:
    X = P[t]
    J = np.array([X[1] - X[0], X[2] - X[0]]).T
    detJ = np.linalg.det(J)
    assert detJ > 0
    for xi, eta in gauss:
        x = shape(xi, eta) @ X[:, 0]
        total += x * x * detJ / 6
assert abs(total - 64 / 3) < 1e-9, total

# node markers: midpoints on a side carry that side's marker
vm = mesh["vertex_markers"].ravel()
side = {10: P[:, 1] == 0, 20: P[:, 0] == 4, 30: P[:, 1] == 1, 40: P[:, 0] == 0}
for m, on in side.items():
    inner = on & ~np.isin(np.arange(len(P)), [0, 1, 2, 3])
    assert np.all(vm[inner] == m), m
assert np.all(vm[mids][~np.any([on[mids] for on in side.values()], axis=0)] == 0)
table = "\n".join(" ".join(map(str, row)) for row in T6[:3])
print(f"{len(P)} nodes, {len(T6)} quadratic elements; first rows:\n{table}")
