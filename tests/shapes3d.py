"""Polyhedra for the PLC and surface tests: (vertices, facets, areas) with facets as
lepp takes them and the exact area of every facet (outer ring minus hole rings)."""
import numpy as np


def _ring_area(V, ring):
    q = np.asarray(V)[ring]
    r = np.roll(q, -1, axis=0)
    return 0.5 * np.linalg.norm(np.cross(q, r).sum(axis=0))


def extrude(poly, z0=0.0, z1=1.0, inner=None):
    """A prism over the CCW polygon `poly` (k, 2), optionally with a CW inner ring
    `inner` (a tunnel: the top and bottom facets get a hole)."""
    poly = np.asarray(poly, float)
    k = len(poly)
    V = [np.column_stack([poly, np.full(k, z0)]), np.column_stack([poly, np.full(k, z1)])]
    bot = list(range(k))[::-1]
    top = list(range(k, 2 * k))
    F = []
    areas = []
    sides = [[i, (i + 1) % k, k + (i + 1) % k, k + i] for i in range(k)]
    if inner is None:
        F += [bot, top]
    else:
        inner = np.asarray(inner, float)
        m = len(inner)
        V += [np.column_stack([inner, np.full(m, z0)]), np.column_stack([inner, np.full(m, z1)])]
        b = 2 * k
        ibot = list(range(b, b + m))[::-1]
        itop = list(range(b + m, b + 2 * m))
        c = inner.mean(axis=0)
        F += [{"polygons": [bot, ibot], "holes": [[c[0], c[1], z0]]},
              {"polygons": [top, itop], "holes": [[c[0], c[1], z1]]}]
        sides += [[b + i, b + (i + 1) % m, b + m + (i + 1) % m, b + m + i] for i in range(m)]
    F += sides
    V = np.concatenate(V)
    for f in F:
        if isinstance(f, dict):
            r = f["polygons"]
            areas.append(_ring_area(V, r[0]) - _ring_area(V, r[1]))
        else:
            areas.append(_ring_area(V, f))
    return V, F, np.array(areas)


def box(lo=(0, 0, 0), hi=(1, 1, 1)):
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    return extrude([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], z0, z1)


def lblock():
    return extrude([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)], 0, 0.7)


def hex_prism():
    t = np.linspace(0, 2 * np.pi, 7)[:-1] + 0.1
    return extrude(np.column_stack([np.cos(t), np.sin(t)]), -0.3, 0.9)


def rotate(shape, seed=3):
    V, F, A = shape
    R = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))[0]
    if np.linalg.det(R) < 0:
        R[:, 0] = -R[:, 0]
    sh = np.array([0.3, -1.7, 2.1])
    F = [dict(f, holes=(np.asarray(f["holes"], float) @ R.T + sh).tolist())
         if isinstance(f, dict) else f for f in F]
    return V @ R.T + sh, F, A


def box_with_cavity():
    V1, F1, A1 = box((0, 0, 0), (3, 3, 3))
    V2, F2, A2 = box((1, 1, 1), (2, 1.5, 2.2))
    n = len(V1)
    F2 = [[v + n for v in f[::-1]] for f in F2]   # inward: the cavity
    return np.concatenate([V1, V2]), F1 + F2, np.concatenate([A1, A2])


def tunnel_block():
    return extrude([(0, 0), (3, 0), (3, 2), (0, 2)], 0, 1,
                   inner=[(1, 0.5), (1, 1.5), (2, 1.5), (2, 0.5)])


def two_boxes_sharing_an_edge():
    V1, F1, A1 = box((0, 0, 0), (1, 1, 1))
    V2, F2, A2 = box((1, 1, 0), (2, 2, 1))
    # share the vertices of the edge x = y = 1
    n = len(V1)
    remap, extra = [], []
    for j in range(len(V2)):
        same = [i for i in range(n) if np.all(V2[j] == V1[i])]
        if same:
            remap.append(same[0])
        else:
            remap.append(n + len(extra))
            extra.append(V2[j])
    V = np.concatenate([V1, np.array(extra)])
    F2 = [[int(remap[v]) for v in f] for f in F2]
    return V, F1 + F2, np.concatenate([A1, A2])


def thin_slab(t=0.01):
    return box((0, 0, 0), (1, 0.6, t))


def spheroid(nu=12, nv=8, a=1.0, c=0.6):
    """A UV spheroid with poles; triangle facets (poles: fans)."""
    V = [(0, 0, -c)]
    for j in range(1, nv):
        th = np.pi * j / nv - np.pi / 2
        for i in range(nu):
            ph = 2 * np.pi * i / nu
            V.append((a * np.cos(th) * np.cos(ph), a * np.cos(th) * np.sin(ph), c * np.sin(th)))
    V.append((0, 0, c))
    V = np.array(V)
    top = len(V) - 1

    def idx(j, i):
        return 1 + (j - 1) * nu + i % nu
    F = []
    for i in range(nu):
        F.append([0, idx(1, i + 1), idx(1, i)])
        F.append([top, idx(nv - 1, i), idx(nv - 1, i + 1)])
    for j in range(1, nv - 1):
        for i in range(nu):
            a0, a1, b0, b1 = idx(j, i), idx(j, i + 1), idx(j + 1, i), idx(j + 1, i + 1)
            F.append([a0, a1, b1])
            F.append([a0, b1, b0])
    F = np.array(F)
    A = np.array([_ring_area(V, f) for f in F])
    return V, F, A


def icosphere(level=2):
    t = (1 + 5 ** 0.5) / 2
    V = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    F = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    V = [np.array(v, float) / np.linalg.norm(v) for v in V]
    for _ in range(level):
        mid = {}
        G = []

        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                p = V[a] + V[b]
                V.append(p / np.linalg.norm(p))
                mid[key] = len(V) - 1
            return mid[key]
        for a, b, c in F:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            G += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        F = G
    V = np.array(V)
    F = np.array(F)
    return V, F, np.array([_ring_area(V, f) for f in F])


ALL = {
    "box": box, "lblock": lblock, "hex_prism": hex_prism,
    "rotated_lblock": lambda: rotate(lblock()), "rotated_prism": lambda: rotate(hex_prism(), 5),
    "box_with_cavity": box_with_cavity, "tunnel_block": tunnel_block,
    "rotated_tunnel": lambda: rotate(tunnel_block(), 7),
    "two_boxes_sharing_an_edge": two_boxes_sharing_an_edge, "thin_slab": thin_slab,
    "spheroid": spheroid, "icosphere": icosphere,
}
MANIFOLD = set(ALL) - {"two_boxes_sharing_an_edge"}
