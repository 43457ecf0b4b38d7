"""An independent checker of surface meshes (numpy only; imports nothing from lepp).

check_surface(points, triangles, tri_facets, V, facets, areas, ...) raises
AssertionError naming the first violated property:

- the input vertices are the first points, unchanged;
- closed and conforming: every mesh edge lies in at least two triangles; with
  ``manifold`` exactly two, traversed once in each direction (orientation agrees);
- every facet covered exactly: the triangles of each facet have normals along the
  facet's (Newell) normal, lie on its plane, and their areas add up to the facet's area;
- every input edge is a chain of mesh edges;
- the smallest angle of every triangle not in ``exempt`` is at least ``min_angle``.
"""
import numpy as np


def _rings(f):
    if isinstance(f, dict):
        return [np.asarray(r) for r in f["polygons"]]
    f = list(f)
    if len(f) and isinstance(f[0], (list, tuple, np.ndarray)):
        return [np.asarray(r) for r in f]
    return [np.asarray(f)]


def _newell(V, ring):
    q = V[ring]
    r = np.roll(q, -1, axis=0)
    return np.cross(q, r).sum(axis=0)


def min_angles(X, T):
    out = np.empty(len(T))
    for c in range(3):
        a = X[T[:, (c + 1) % 3]] - X[T[:, c]]
        b = X[T[:, (c + 2) % 3]] - X[T[:, c]]
        cos = np.sum(a * b, axis=1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
        ang = np.degrees(np.arccos(np.clip(cos, -1, 1)))
        out = ang if c == 0 else np.minimum(out, ang)
    return out


def check_surface(X, T, TF, V, facets, areas, *, manifold=True, min_angle=None,
                  exempt=(), rtol=1e-11):
    X = np.asarray(X, float)
    T = np.asarray(T, np.int64)
    TF = np.asarray(TF, np.int64)
    V = np.asarray(V, float)
    assert np.array_equal(X[:len(V)], V), "input vertices moved or reordered"
    size = float(np.linalg.norm(np.ptp(V, axis=0)))
    # closed and conforming
    n = len(X)
    d = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    key = np.minimum(d[:, 0], d[:, 1]) * n + np.maximum(d[:, 0], d[:, 1])
    uk, cnt = np.unique(key, return_counts=True)
    assert cnt.min() >= 2, f"open edges: {uk[cnt < 2][:5] // n}, {uk[cnt < 2][:5] % n}"
    if manifold:
        assert cnt.max() == 2, "an edge in more than two triangles"
        dk = d[:, 0] * n + d[:, 1]
        assert len(np.unique(dk)) == len(dk), "orientation disagrees across an edge"
    # facets covered exactly, planar, oriented
    cross = np.cross(X[T[:, 1]] - X[T[:, 0]], X[T[:, 2]] - X[T[:, 0]])
    tarea = 0.5 * np.linalg.norm(cross, axis=1)
    assert tarea.min() > 0, "a degenerate triangle"
    for f, fac in enumerate(facets):
        rings = _rings(fac)
        N = max((_newell(V, r) for r in rings if len(r) >= 3), key=np.linalg.norm)
        nn = N / np.linalg.norm(N)
        sel = TF == f
        assert sel.any(), f"facet {f} has no triangle"
        assert np.all(cross[sel] @ nn > 0), f"facet {f}: a triangle is flipped"
        got = tarea[sel].sum()
        assert abs(got - areas[f]) <= rtol * max(areas[f], size ** 2 * 1e-3), \
            f"facet {f}: area {got!r}, expected {areas[f]!r}"
        o = V[rings[0][0]]
        dist = np.abs((X[np.unique(T[sel])] - o) @ nn)
        assert dist.max() <= 1e-12 * size, f"facet {f}: a vertex {dist.max():.3g} off its plane"
    # every input edge is a chain of mesh edges
    edges = {tuple(sorted((int(a), int(b))))
             for fac in facets for r in _rings(fac) if len(r) >= 2
             for a, b in zip(r, np.roll(r, -1))}
    have = set(zip((uk // n).tolist(), (uk % n).tolist()))
    for a, b in edges:
        ab = X[b] - X[a]
        L2 = ab @ ab
        t = (X - X[a]) @ ab / L2
        off = np.linalg.norm(np.cross(X - X[a], ab), axis=1) / L2
        on = np.flatnonzero((t > 0) & (t < 1) & (off <= 1e-12))
        on = on[(on != a) & (on != b)]
        chain = [a] + list(on[np.argsort(t[on])]) + [b]
        for p, q in zip(chain[:-1], chain[1:]):
            assert (min(p, q), max(p, q)) in have, f"input edge ({a}, {b}) not covered"
    if min_angle is not None:
        ang = min_angles(X, T)
        mask = np.ones(len(T), bool)
        mask[list(exempt)] = False
        if mask.any():
            assert ang[mask].min() >= min_angle - 1e-9, \
                f"smallest non-exempt angle {ang[mask].min():.6f} < {min_angle}"
