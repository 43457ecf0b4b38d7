"""A small mesh library that uses the triangle package itself (``import triangle``), the
way higher-level packages wrap it: a Polygon class with holes and a size, a mesh object
with boundary facets grouped by marker, and a helper that builds the switch string."""
import numpy as np
import triangle


def switches(min_angle=None, max_area=None, quiet=True, neighbors=False, order=1,
             conforming=False):
    s = "p"
    if min_angle is not None:
        s += f"q{min_angle:g}"
    if max_area is not None:
        s += f"a{max_area:f}"
    if neighbors:
        s += "n"
    if order == 2:
        s += "o2"
    if conforming:
        s += "D"
    if quiet:
        s += "Q"
    return s


class Polygon:
    def __init__(self, exterior, holes=(), marker=1, hole_marker=2):
        self.exterior = np.asarray(exterior, float)
        self.holes = [np.asarray(h, float) for h in holes]
        self.marker, self.hole_marker = marker, hole_marker

    def pslg(self):
        verts, segs, marks, seeds = [], [], [], []
        off = 0
        for k, ring in enumerate([self.exterior] + self.holes):
            n = len(ring)
            verts.append(ring)
            segs.append(np.column_stack([off + np.arange(n), off + (np.arange(n) + 1) % n]))
            marks.append(np.full(n, self.marker if k == 0 else self.hole_marker))
            if k:
                seeds.append(ring.mean(axis=0))
            off += n
        d = {"vertices": np.vstack(verts), "segments": np.vstack(segs),
             "segment_markers": np.concatenate(marks).reshape(-1, 1)}
        if seeds:
            d["holes"] = np.array(seeds)
        return d


class Mesh:
    def __init__(self, raw):
        self.raw = raw
        self.points = raw["vertices"]
        self.cells = raw["triangles"]
        self.facets = {}
        for (a, b), m in zip(raw["segments"], raw["segment_markers"].ravel()):
            self.facets.setdefault(int(m), []).append((int(a), int(b)))

    def area(self):
        p = self.points[self.cells[:, :3]]
        return 0.5 * np.sum((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) -
                            (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))

    def boundary_length(self, marker):
        e = np.array(self.facets.get(marker, []), int).reshape(-1, 2)
        return float(np.linalg.norm(self.points[e[:, 0]] - self.points[e[:, 1]], axis=1).sum())


def generate(polygon, **kw):
    return Mesh(triangle.triangulate(polygon.pslg(), switches(**kw)))


def hull_of(points):
    return triangle.convex_hull(np.asarray(points, float))
