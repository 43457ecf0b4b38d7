"""Surface meshing: validation and triangulate_surface time and vertex counts.

    python benchmarks/bench_surface.py [--nu 250 --nv 200] [--angles 25 30]

Inputs: a triangulated torus (R = 1, r = 0.3) of 100,000 facets, whose grid triangles
have smallest angles near 20 degrees (input corners: exempt, so most facets are kept);
a geodesic spheroid of 20 * freq**2 facets (100,820), meshed with max_area half the
mean facet area; and, for the coplanar merge, a box whose six faces are given as 2 * 40 * 40
triangles each (19,200 facets).  JIT compilation is excluded (a warm-up call on a
small box first).  One run each (these take seconds to minutes); prints a table.
"""
import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
try:
    import lepp  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, os.path.join(HERE, "..", "src"))
import lepp
from lepp.plc import validate


def torus(nu, nv, R=1.0, r=0.3):
    u = 2 * np.pi * np.arange(nu) / nu
    v = 2 * np.pi * np.arange(nv) / nv
    U, W = np.meshgrid(u, v, indexing="ij")
    X = np.stack([(R + r * np.cos(W)) * np.cos(U), (R + r * np.cos(W)) * np.sin(U),
                  r * np.sin(W)], axis=-1).reshape(-1, 3)

    def idx(i, j):
        return (i % nu) * nv + (j % nv)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    i, j = i.ravel(), j.ravel()
    a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
    F = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return X, F


def geodesic_spheroid(freq, axes=(1.0, 0.9, 0.7)):
    """The icosahedron's faces each cut into freq**2 triangles, projected on the unit
    sphere and scaled to a spheroid: 20 * freq**2 facets (freq 71: 100,820)."""
    t = (1 + 5 ** 0.5) / 2
    I = np.array([(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
                  (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)],
                 float)
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9),
             (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2),
             (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10),
             (8, 6, 7), (9, 8, 1)]
    index, pts, F = {}, [], []

    def vid(a, b, c, i, j):
        # grid point (i, j) of face (a, b, c), keyed exactly by its integer
        # barycentric coordinates so that shared edges share vertices
        w = {a: freq - i - j, b: i, c: j}
        key = tuple(sorted((v, x) for v, x in w.items() if x))
        if key not in index:
            p = sum(x * I[v] for v, x in w.items()) / freq
            index[key] = len(pts)
            pts.append(p / np.linalg.norm(p))
        return index[key]
    for a, b, c in faces:
        for i in range(freq):
            for j in range(freq - i):
                p0, p1, p2 = vid(a, b, c, i, j), vid(a, b, c, i + 1, j), vid(a, b, c, i, j + 1)
                F.append((p0, p1, p2))
                if i + j < freq - 1:
                    F.append((p1, vid(a, b, c, i + 1, j + 1), p2))
    return np.array(pts) * np.array(axes), np.array(F)


def tessellated_box(k):
    g = np.linspace(0, 1, k + 1)
    pts, F, index = [], [], {}

    def vid(p):
        key = tuple(np.round(p, 12))
        if key not in index:
            index[key] = len(pts)
            pts.append(p)
        return index[key]
    for axis in range(3):
        for side in (0.0, 1.0):
            for s in range(k):
                for t in range(k):
                    q = []
                    for (a, b) in ((s, t), (s + 1, t), (s + 1, t + 1), (s, t + 1)):
                        p = np.zeros(3)
                        p[axis] = side
                        p[(axis + 1) % 3] = g[a]
                        p[(axis + 2) % 3] = g[b]
                        q.append(vid(p))
                    if side == 0.0:
                        q = q[::-1]
                    F += [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
    return np.array(pts), np.array(F)


def _fmt(x):
    return "all exempt" if x is None else f"{x:.2f}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--freq", type=int, default=71)
    ap.add_argument("--angles", type=float, nargs="+", default=[25.0, 30.0])
    args = ap.parse_args()
    V, F = tessellated_box(2)
    lepp.triangulate_surface(V, F, min_angle=25, merge_coplanar=True)   # warm-up (JIT):
    lepp.triangulate_surface(V, F, min_angle=25, max_area=0.1)          # both facet paths
    rows = []
    for name, (X, T), area in (("torus", torus(250, 200), None),
                               ("spheroid", geodesic_spheroid(args.freq), "half")):
        t = time.perf_counter()
        p = validate(X, T)
        tv = time.perf_counter() - t
        rows.append((f"{name} validate", len(T), len(X), tv, p.report["pairs_tested"], "", ""))
        ma = None
        if area == "half":   # every facet split about twice
            Q = X[T]
            ma = 0.25 * np.linalg.norm(np.cross(Q[:, 1] - Q[:, 0], Q[:, 2] - Q[:, 0]),
                                       axis=1).mean()
        for a in args.angles:
            t = time.perf_counter()
            s = lepp.triangulate_surface(X, T, min_angle=a, max_area=ma, plc=p)
            ts = time.perf_counter() - t
            rows.append((f"{name} mesh {a:g}" + (" max_area" if ma else ""), len(T),
                         len(s.points), ts, s.report["rounds"],
                         _fmt(s.report["min_angle_non_exempt"]), s.complete))
    V, F = tessellated_box(40)
    t = time.perf_counter()
    q = validate(V, F, merge_coplanar=True)
    tm = time.perf_counter() - t
    rows.append(("box 19200 tri, merge", len(F), q.n_facets, tm, "", "", ""))
    for a in args.angles:
        t = time.perf_counter()
        s = lepp.triangulate_surface(V, F, min_angle=a, max_area=0.01, plc=q)
        ts = time.perf_counter() - t
        rows.append((f"merged box mesh {a:g}", q.n_facets, len(s.points), ts,
                     s.report["rounds"], _fmt(s.report["min_angle_non_exempt"]), s.complete))
    print("| case | facets | vertices out | seconds | rounds / pairs | min angle | complete |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(f"{x:.2f}" if isinstance(x, float) else str(x) for x in r)
              + " |")


if __name__ == "__main__":
    main()
