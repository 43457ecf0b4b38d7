"""FEM: -div(k grad u) = f on a plate with a circular hole, P1 elements.

A typical teaching/research FEM script: the PSLG carries boundary markers (1: outer
boundary, Dirichlet; 2: the hole, Dirichlet too), two material regions with their own
maximum area, and the solution is checked against a manufactured one.
"""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
import triangle as tr

OUTER, HOLE, INTERFACE = 1, 2, 3


def circle(cx, cy, r, n):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])


def ring_segments(start, n):
    i = np.arange(n)
    return np.column_stack([start + i, start + (i + 1) % n])


# geometry: [0, 2] x [0, 1], a hole at (0.5, 0.5), an interface at x = 1.2
box = np.array([[0, 0], [1.2, 0], [2, 0], [2, 1], [1.2, 1], [0, 1]], float)
hole = circle(0.5, 0.5, 0.2, 24)
vertices = np.vstack([box, hole])
segments = np.vstack([[[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 4]],
                      ring_segments(len(box), len(hole))])
markers = np.array([OUTER] * 6 + [INTERFACE] + [HOLE] * len(hole))
regions = np.array([[0.1, 0.1, 1.0, 0.004],      # x, y, material, max area
                    [1.6, 0.5, 2.0, 0.01]])
pslg = dict(vertices=vertices, segments=segments, segment_markers=markers,
            holes=[[0.5, 0.5]], regions=regions)
mesh = tr.triangulate(pslg, "pq30Aa")

P = mesh["vertices"]
T = mesh["triangles"]
material = mesh["triangle_attributes"][:, 0]
kappa = np.where(material == 1.0, 1.0, 1.0)     # same k: exact solution below holds


def exact(x, y):
    return np.sin(np.pi * x) * np.cosh(y) + x * y


def assemble(P, T, kappa):
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) -
                  (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    assert np.all(area > 0), "triangles must be counter-clockwise"
    # gradients of the barycentric functions
    G = np.empty((len(T), 3, 2))
    for k, (p, q) in enumerate(((b, c), (c, a), (a, b))):
        G[:, k, 0] = (p[:, 1] - q[:, 1]) / (2 * area)
        G[:, k, 1] = (q[:, 0] - p[:, 0]) / (2 * area)
    Ke = np.einsum("tid,tjd->tij", G, G) * (kappa * area)[:, None, None]
    rows = np.repeat(T, 3, axis=1).ravel()
    cols = np.tile(T, (1, 3)).ravel()
    K = sp.csr_matrix((Ke.ravel(), (rows, cols)), shape=(len(P), len(P)))
    return K, area


K, area = assemble(P, T, kappa)
# f = -Laplace(exact) = pi^2 sin(pi x) cosh y - sin(pi x) cosh y
cen = P[T].mean(axis=1)
f = (np.pi ** 2 - 1) * np.sin(np.pi * cen[:, 0]) * np.cosh(cen[:, 1])
F = np.zeros(len(P))
np.add.at(F, T.ravel(), np.repeat(f * area / 3, 3))

vm = mesh["vertex_markers"].ravel()
dirichlet = np.isin(vm, [OUTER, HOLE])
assert dirichlet.sum() > 0
u = np.zeros(len(P))
u[dirichlet] = exact(P[dirichlet, 0], P[dirichlet, 1])
free = ~dirichlet
rhs = F[free] - K[free][:, dirichlet] @ u[dirichlet]
u[free] = spla.spsolve(K[free][:, free].tocsc(), rhs)

err = np.abs(u - exact(P[:, 0], P[:, 1])).max()
print(f"{len(P)} nodes, {len(T)} elements, max nodal error {err:.2e}")
assert err < 0.05, err          # O(h^2) with h about 0.1
# the interface carries its marker, the two materials are where they should be
sm = mesh["segment_markers"].ravel()
mid = P[mesh["segments"]].mean(axis=1)
assert np.allclose(mid[sm == INTERFACE, 0], 1.2)
assert np.all(cen[material == 1.0, 0] < 1.2) and np.all(cen[material == 2.0, 0] > 1.2)
area_left = area[material == 1.0].sum()
assert abs(area_left - (1.2 - np.pi * 0.04)) < 2e-3     # polygonal hole
