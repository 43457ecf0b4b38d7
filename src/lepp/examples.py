"""Bundled example inputs (PSLGs) for tests, the CLI and the benchmarks.

Every example is a plain dict::

    {
        "vertices": (n, 2) float64,
        "segments": (s, 2) int64 (0-based, possibly (0, 2)),
        "holes":    (h, 2) float64 seed points (possibly (0, 2)),
        "segment_markers": (s,) int64  (1 outer boundary, 2 + k hole k, 0 interior),
        "name": str, "description": str,
        "area": float,   # area of the meshed domain (shoelace over its rings)
    }

All outer boundaries are listed counterclockwise and hole boundaries
clockwise, but nothing relies on that.  The examples are generated here,
except :func:`triangle_A`, which is read at call time from the data files of
the installed ``triangle`` package (it is not redistributed with lepp).
"""
from __future__ import annotations

import math
import os

import numpy as np

__all__ = [
    "square",
    "square_with_hole",
    "l_shape",
    "plate_with_holes",
    "comb",
    "interior_edge",
    "minimal_polygon",
    "triangle_A",
    "random_points",
    "get",
    "names",
    "benchmark_set",
    "ring_area",
    "ring_interior_angles",
    "synthetic_coastline",
]

COAST_MIN_ANGLE = 5.0          # synthetic coastline: spikes sharper than this are removed


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------

def ring_area(points):
    """Signed shoelace area of a closed polygon given by its vertices in
    order (positive when counterclockwise)."""
    p = np.asarray(points, dtype=np.float64)
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    return 0.5 * math.fsum((x * yn - xn * y).tolist())


def _circle(cx, cy, r, n, clockwise=False, phase=0.0):
    """n vertices of a regular n-gon inscribed in the circle (cx, cy, r)."""
    t = phase + 2.0 * math.pi * np.arange(n) / n
    if clockwise:
        t = -t
    return np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])


class _Builder:
    """Accumulates closed rings and free segments into a PSLG dict."""

    def __init__(self):
        self.vertices = []
        self.segments = []
        self.markers = []
        self.holes = []
        self.area = []          # signed contributions, summed exactly at the end

    def ring(self, points, marker, sign):
        """Add a closed ring; ``sign`` is +1 for a boundary enclosing domain,
        -1 for a hole boundary."""
        points = np.asarray(points, dtype=np.float64)
        start = len(self.vertices)
        k = len(points)
        self.vertices.extend(points.tolist())
        for i in range(k):
            self.segments.append((start + i, start + (i + 1) % k))
            self.markers.append(marker)
        self.area.append(sign * abs(ring_area(points)))
        return start

    def vertex(self, x, y):
        self.vertices.append((float(x), float(y)))
        return len(self.vertices) - 1

    def segment(self, a, b, marker=0):
        self.segments.append((a, b))
        self.markers.append(marker)

    def hole(self, x, y):
        self.holes.append((float(x), float(y)))

    def build(self, name, description):
        return {
            "vertices": np.array(self.vertices, dtype=np.float64).reshape(-1, 2),
            "segments": np.array(self.segments, dtype=np.int64).reshape(-1, 2),
            "holes": np.array(self.holes, dtype=np.float64).reshape(-1, 2),
            "segment_markers": np.array(self.markers, dtype=np.int64),
            "name": name,
            "description": description,
            "area": math.fsum(self.area),
        }


# ---------------------------------------------------------------------------
# the examples
# ---------------------------------------------------------------------------

def square(n_boundary=40):
    """The unit square [0, 1]^2 with ``n_boundary`` vertices uniformly spaced
    along its boundary (corners included; ``n_boundary`` divisible by 4)."""
    n_boundary = int(n_boundary)
    if n_boundary < 4 or n_boundary % 4:
        raise ValueError(f"n_boundary must be a positive multiple of 4, not {n_boundary}")
    m = n_boundary // 4
    t = np.arange(m) / m                       # 0, 1/m, ..., (m-1)/m
    one, zero = np.ones(m), np.zeros(m)
    pts = np.concatenate([
        np.column_stack([t, zero]),            # bottom, left to right
        np.column_stack([one, t]),             # right, bottom to top
        np.column_stack([1.0 - t, one]),       # top, right to left
        np.column_stack([zero, 1.0 - t]),      # left, top to bottom
    ])
    b = _Builder()
    b.ring(pts, marker=1, sign=+1)
    return b.build(
        f"square{n_boundary}",
        f"unit square with {n_boundary} uniformly spaced boundary vertices")


def square_with_hole(n_hole=24):
    """The square [0, 4]^2 with a polygonal circular hole (``n_hole``
    vertices, radius 1) in the middle; the hole is given by a seed point."""
    b = _Builder()
    b.ring([(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)], marker=1, sign=+1)
    b.ring(_circle(2.0, 2.0, 1.0, n_hole, clockwise=True), marker=2, sign=-1)
    b.hole(2.0, 2.0)
    return b.build(
        "square_with_hole",
        f"square [0,4]^2 with a {n_hole}-gon hole of radius 1 at its centre")


def l_shape():
    """The L-shaped polygon [0,2]^2 minus [1,2]^2, by its 6 corners only."""
    b = _Builder()
    b.ring([(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)],
           marker=1, sign=+1)
    return b.build("l_shape", "L-shaped hexagon [0,2]^2 \\ [1,2]^2 (6 corner vertices)")


def plate_with_holes(n_holes=3, n_per_hole=32):
    """The rectangle [0, 10] x [0, 4] (4 corners) with ``n_holes`` polygonal
    circular holes of ``n_per_hole`` vertices each, evenly spaced along the
    mid-line y = 2, each given by a seed point at its centre."""
    n_holes, n_per_hole = int(n_holes), int(n_per_hole)
    if n_holes < 0 or n_per_hole < 3:
        raise ValueError("need n_holes >= 0 and n_per_hole >= 3")
    b = _Builder()
    b.ring([(0.0, 0.0), (10.0, 0.0), (10.0, 4.0), (0.0, 4.0)], marker=1, sign=+1)
    pitch = 10.0 / max(n_holes, 1)
    radius = min(1.0, 0.3 * pitch)
    for k in range(n_holes):
        cx = pitch * (k + 0.5)
        b.ring(_circle(cx, 2.0, radius, n_per_hole, clockwise=True), marker=2 + k, sign=-1)
        b.hole(cx, 2.0)
    return b.build(
        "plate",
        f"plate [0,10]x[0,4] with {n_holes} circular holes ({n_per_hole}-gons, "
        f"radius {radius:g})")


def comb(n_teeth=8, tooth_width=0.05, tooth_length=1.0, pitch=0.5, spine=0.25):
    """A comb: a spine [0, n_teeth*pitch] x [0, spine] with ``n_teeth`` thin
    rectangular teeth (width ``tooth_width``, length ``tooth_length``) on top,
    one centred in each pitch interval; minimal vertices (4 + 4 n_teeth)."""
    n_teeth = int(n_teeth)
    if n_teeth < 1 or not 0 < tooth_width < pitch:
        raise ValueError("need n_teeth >= 1 and 0 < tooth_width < pitch")
    width = n_teeth * pitch
    top = spine + tooth_length
    pts = [(0.0, 0.0), (width, 0.0), (width, spine)]
    for i in reversed(range(n_teeth)):          # along the top, right to left
        left = pitch * (i + 0.5) - 0.5 * tooth_width
        right = left + tooth_width
        pts += [(right, spine), (right, top), (left, top), (left, spine)]
    pts.append((0.0, spine))
    b = _Builder()
    b.ring(pts, marker=1, sign=+1)
    return b.build(
        "comb",
        f"comb with {n_teeth} teeth of width {tooth_width:g} and length "
        f"{tooth_length:g}, pitch {pitch:g}")


def interior_edge():
    """A regular hexagon (circumradius 1, centred at the origin) with two
    interior constrained edges and no hole: one with both endpoints inside
    the domain, one dangling from a boundary vertex into the interior."""
    b = _Builder()
    b.ring(_circle(0.0, 0.0, 1.0, 6), marker=1, sign=+1)   # vertex 0 is (1, 0)
    a = b.vertex(-0.5, -0.25)
    c = b.vertex(0.25, 0.5)
    b.segment(a, c)                      # free-floating interior edge
    d = b.vertex(0.5, -0.125)
    b.segment(0, d)                      # edge from the boundary vertex (1, 0)
    return b.build(
        "interior_edge",
        "hexagon with an interior constrained edge and one dangling from the boundary")


def minimal_polygon():
    """An 18-vertex non-convex outline (a house: door notch, V notch in the
    left wall, overhanging eaves, chimney), minimal vertices."""
    pts = [
        (0.0, 0.0), (1.4, 0.0), (1.4, 1.2), (2.0, 1.2), (2.0, 0.0),   # door
        (4.0, 0.0), (4.0, 2.5), (4.4, 2.5),                           # right wall, eave
        (3.4, 3.5), (3.4, 4.4), (3.0, 4.4), (3.0, 3.9),               # chimney
        (2.0, 4.9), (-0.4, 2.5), (0.0, 2.5),                          # apex, left eave
        (0.0, 1.6), (0.5, 1.3), (0.0, 1.0),                           # V notch
    ]
    b = _Builder()
    b.ring(pts, marker=1, sign=+1)
    return b.build("minimal_polygon", "18-vertex non-convex house outline")


def _triangle_data_dir():
    try:
        import triangle
    except ImportError as exc:
        raise ImportError(
            "example 'A' is read from the data files of the 'triangle' package, "
            "which is not installed (pip install triangle, or lepp[bench])") from exc
    try:
        from triangle.data import get_data_dir
        return get_data_dir()
    except ImportError:
        return os.path.join(os.path.dirname(triangle.__file__), "data")


def triangle_A():
    """Triangle's sample input "A" (the letter A, with its triangular hole).

    Read from ``A.poly`` in the installed ``triangle`` package: the file comes
    from Shewchuk's Triangle distribution, whose licence is not compatible
    with lepp's, so lepp does not redistribute it.  Raises ImportError if the
    ``triangle`` package is missing.
    """
    from lepp.io.poly import read_poly

    path = os.path.join(_triangle_data_dir(), "A.poly")
    if not os.path.exists(path):
        raise ImportError(f"the 'triangle' package has no {path}")
    data = read_poly(path)
    out = {
        "vertices": data["vertices"],
        "segments": data["segments"],
        "holes": data["holes"],
        "name": "A",
        "description": "Triangle's sample 'A': the letter A with a hole "
                       "(read from the triangle package)",
    }
    if "segment_markers" in data:
        out["segment_markers"] = data["segment_markers"]
    out["area"] = _area_from_rings(out["vertices"], out["segments"])
    return out


def random_points(n, seed=0):
    """``n`` uniform random points in the unit square (vertices only).
    ``"area"`` is the area of their convex hull."""
    n = int(n)
    rng = np.random.default_rng(seed)
    pts = rng.random((n, 2))
    return {
        "vertices": pts,
        "segments": np.empty((0, 2), dtype=np.int64),
        "holes": np.empty((0, 2), dtype=np.float64),
        "name": f"random{n}",
        "description": f"{n} uniform random points in the unit square (seed {seed})",
        "area": _hull_area(pts),
    }


# ---------------------------------------------------------------------------
# areas of less regular inputs
# ---------------------------------------------------------------------------

def _rings(vertices, segments):
    """Split a segment set into its closed rings (lists of vertex indices),
    after pruning dangling chains.  Vertices of degree > 2 are not handled."""
    segs = [tuple(map(int, s)) for s in np.asarray(segments).reshape(-1, 2)]
    adj = {}
    for a, b in segs:
        adj.setdefault(a, set()).add(b)
        adj.setdefault(b, set()).add(a)
    leaves = [v for v, nb in adj.items() if len(nb) == 1]
    while leaves:
        v = leaves.pop()
        for w in adj.pop(v, ()):
            adj[w].discard(v)
            if len(adj[w]) == 1:
                leaves.append(w)
    if any(len(nb) != 2 for nb in adj.values()):
        raise ValueError("segments do not form disjoint simple rings")
    rings, seen = [], set()
    for start in adj:
        if start in seen:
            continue
        ring, prev, cur = [start], None, start
        seen.add(start)
        while True:
            a, b = adj[cur]
            nxt = a if a != prev else b
            if nxt == start:
                break
            ring.append(nxt)
            seen.add(nxt)
            prev, cur = cur, nxt
        rings.append(ring)
    return rings


def _inside(point, polygon):
    """Even-odd point in polygon test."""
    x, y = point
    inside = False
    n = len(polygon)
    for i in range(n):
        x0, y0 = polygon[i]
        x1, y1 = polygon[(i + 1) % n]
        if (y0 > y) != (y1 > y):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            if xc > x:
                inside = not inside
    return inside


def _area_from_rings(vertices, segments):
    """Area enclosed by rings, alternating sign with nesting depth (outer
    boundaries +, holes -, islands in holes +)."""
    v = np.asarray(vertices, dtype=np.float64)
    polys = [v[r] for r in _rings(v, segments)]
    total = []
    for i, p in enumerate(polys):
        depth = sum(_inside(p[0], q) for j, q in enumerate(polys) if j != i)
        total.append((-1) ** depth * abs(ring_area(p)))
    return math.fsum(total)


def _hull_area(pts):
    """Area of the convex hull (monotone chain on the points that survive an
    extreme-octagon filter)."""
    pts = np.asarray(pts, dtype=np.float64)
    if len(pts) < 3:
        return 0.0
    # discard points strictly inside the polygon of the extreme points in
    # eight directions (listed counterclockwise)
    ext = []
    for k in range(8):
        t = k * math.pi / 4
        q = pts[np.argmax(pts[:, 0] * math.cos(t) + pts[:, 1] * math.sin(t))]
        if not ext or (q != ext[-1]).any():
            ext.append(q)
    if len(ext) > 1 and (ext[0] == ext[-1]).all():
        ext.pop()
    keep = np.zeros(len(pts), dtype=bool) if len(ext) >= 3 else np.ones(len(pts), dtype=bool)
    for k in range(len(ext) if len(ext) >= 3 else 0):
        a, b = ext[k], ext[(k + 1) % len(ext)]
        cross = (b[0] - a[0]) * (pts[:, 1] - a[1]) - (b[1] - a[1]) * (pts[:, 0] - a[0])
        keep |= cross <= 0.0
    cand = sorted(set(map(tuple, pts[keep].tolist())))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in cand:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(cand):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]
    if len(hull) < 3:
        return 0.0
    return abs(ring_area(hull))


# ---------------------------------------------------------------------------
# lookup by name
# ---------------------------------------------------------------------------

_REGISTRY = {
    "square40": lambda: square(40),
    "square400": lambda: square(400),
    "square_with_hole": square_with_hole,
    "l_shape": l_shape,
    "plate": plate_with_holes,
    "comb": comb,
    "interior_edge": interior_edge,
    "minimal_polygon": minimal_polygon,
    "A": triangle_A,
}

_BENCHMARK_SET = ["square40", "square400", "A", "l_shape", "plate", "comb", "interior_edge"]


def names():
    """Names accepted by :func:`get`."""
    return list(_REGISTRY)


def get(name):
    """The example called ``name`` (see :func:`names`) as a fresh PSLG dict."""
    try:
        factory = _REGISTRY[name]
    except KeyError:
        raise KeyError(
            f"unknown example {name!r}; known examples: {', '.join(_REGISTRY)}") from None
    return factory()


def benchmark_set():
    """Names of the examples in the benchmark set."""
    return list(_BENCHMARK_SET)


# --------------------------------------------------------------------------- coastline
def _crossing_edges(ring):
    """Mask of the edges (i -> i+1) of a closed ring that meet a non-adjacent edge."""
    n = len(ring)
    a = ring
    b = np.roll(ring, -1, axis=0)
    lo = np.minimum(a, b)
    hi = np.maximum(a, b)
    bad = np.zeros(n, bool)
    idx = np.arange(n)

    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    for s in range(0, n, 512):
        i = idx[s:s + 512]
        ov = ((lo[i, None, 0] <= hi[None, :, 0]) & (lo[None, :, 0] <= hi[i, None, 0]) &
              (lo[i, None, 1] <= hi[None, :, 1]) & (lo[None, :, 1] <= hi[i, None, 1]))
        d = np.abs(i[:, None] - idx[None, :])
        ov &= np.minimum(d, n - d) > 1
        ii, jj = np.nonzero(ov)
        if not len(ii):
            continue
        ii = i[ii]
        o1 = orient(a[ii], b[ii], a[jj])
        o2 = orient(a[ii], b[ii], b[jj])
        o3 = orient(a[jj], b[jj], a[ii])
        o4 = orient(a[jj], b[jj], b[ii])
        hit = (o1 * o2 <= 0) & (o3 * o4 <= 0)
        bad[ii[hit]] = True
        bad[jj[hit]] = True
    return bad


def _displace(rng, ring, levels, rough):
    """Midpoint displacement of a simple closed ring: every level puts a point beside the
    midpoint of each edge, off along the edge normal by rough * length * N(0, 1) (clipped);
    displacements that would make the ring cross itself are halved until it does not."""
    for _ in range(levels):
        a = ring
        b = np.roll(ring, -1, axis=0)
        mid = 0.5 * (a + b)
        d = b - a
        length = np.hypot(d[:, 0], d[:, 1])
        normal = np.column_stack([-d[:, 1], d[:, 0]]) / length[:, None]
        amp = rough * length * np.clip(rng.standard_normal(len(ring)), -2.5, 2.5)
        new = np.empty((2 * len(ring), 2))
        new[0::2] = ring
        for attempt in range(40):
            new[1::2] = mid + amp[:, None] * normal
            bad = np.flatnonzero(_crossing_edges(new))
            if not len(bad):
                break
            k = np.unique(np.concatenate([bad // 2, ((bad + 1) % len(new)) // 2]))
            amp[k] = 0.0 if attempt >= 30 else 0.5 * amp[k]
        ring = new
    return ring


def _ring_angles(ring):
    """Angle (degrees, in (0, 180]) between the two edges at every vertex of a ring."""
    u = np.roll(ring, 1, axis=0) - ring
    w = np.roll(ring, -1, axis=0) - ring
    return np.degrees(np.abs(np.arctan2(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0],
                                        (u * w).sum(axis=1))))


def _segment_hits_ring(ring, p, q, skip):
    """Does the segment p-q meet an edge (i -> i+1) of the ring, edges in `skip` aside?"""
    a = ring
    b = np.roll(ring, -1, axis=0)

    def orient(u, v, w):
        return (v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - \
            (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0])

    hit = (orient(p, q, a) * orient(p, q, b) <= 0) & (orient(a, b, p) * orient(a, b, q) <= 0)
    hit[list(skip)] = False
    return bool(hit.any())


def ring_interior_angles(ring):
    """Interior angle (degrees, in (0, 360)) at every vertex of a counter-clockwise ring."""
    u = np.roll(ring, 1, axis=0) - ring
    w = np.roll(ring, -1, axis=0) - ring
    return np.degrees(np.arctan2(w[:, 0] * u[:, 1] - w[:, 1] * u[:, 0],
                                 (u * w).sum(axis=1))) % 360.0


def _remove_spikes(ring, min_angle):
    """Drop the vertices where the ring turns back sharper than min_angle (needle
    spikes left by the displacement), one at a time, keeping the ring simple."""
    for _ in range(len(ring)):
        ang = _ring_angles(ring)
        n = len(ring)
        removed = False
        for i in np.argsort(ang)[:16]:
            if ang[i] >= min_angle:
                break
            p, q = ring[(i - 1) % n], ring[(i + 1) % n]
            # the new edge p-q replaces edges i-1 and i; its neighbours share endpoints
            skip = {(i - 2) % n, (i - 1) % n, i % n, (i + 1) % n}
            if not _segment_hits_ring(ring, p, q, skip):
                ring = np.delete(ring, i, axis=0)
                removed = True
                break
        if not removed:
            break
    return ring


def synthetic_coastline(levels=8, seed=1996):
    """A deterministic, synthetic coastline-like island: a smooth random blob of 12
    vertices, then ``levels`` rounds of midpoint displacement (roughness 0.3 of the edge
    length), so about 12 * 2**levels vertices; needle spikes sharper than
    COAST_MIN_ANGLE degrees are removed.

    Returns an example dict (see the module docstring).  ``lepp.report`` uses it for the
    paper report's coastline, the tests for fractal-coastline contracts.  Not real data (there is no network access to
    coastline data sets here); the ring is checked to be simple."""
    rng = np.random.default_rng(seed)
    n0 = 12
    th = 2.0 * np.pi * np.arange(n0) / n0
    r = np.ones(n0)
    for k in range(2, 7):
        r += 0.6 / k * rng.standard_normal() * np.cos(k * th + rng.uniform(0.0, 2.0 * np.pi))
    ring = np.column_stack([r * np.cos(th), r * np.sin(th)])
    ring = _displace(rng, ring, int(levels), 0.3)
    ring = _remove_spikes(ring, COAST_MIN_ANGLE)
    if _crossing_edges(ring).any():
        raise RuntimeError("synthetic coastline is not simple")
    if ring_area(ring) < 0:
        ring = ring[::-1].copy()
    n = len(ring)
    seg = np.column_stack([np.arange(n), (np.arange(n) + 1) % n]).astype(np.int64)
    return {"vertices": ring, "segments": seg, "holes": np.zeros((0, 2)),
            "segment_markers": np.ones(n, np.int64), "name": "coastline",
            "description": f"synthetic coastline-like island ({n} vertices, midpoint "
                           f"displacement, {levels} levels, seed {seed}, spikes below "
                           f"{COAST_MIN_ANGLE:g} degrees removed)",
            "area": ring_area(ring)}
