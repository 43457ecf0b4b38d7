"""The development set for vertex counts against Triangle (issue 11, item 1).

    python benchmarks/devset.py            # list the inputs and their sizes

Coastline-like PSLGs with many short boundary segments and small features, built
deterministically here (synthetic: no coastline data set is reachable from this machine),
plus Triangle's own sample files, read at run time from the installed ``triangle``
package (never copied into this repository).  Every input is a dict with ``vertices``
(n, 2) float64, ``segments`` (s, 2) int64, ``holes`` (h, 2) float64 and ``name``;
:func:`inputs` returns them all, :func:`names` their names.

Families (each generated with its own seed, roughness and scale, so that a rule tuned
on one is measured on the others):

- ``coast*``: midpoint-displacement islands (``lepp.examples.synthetic_coastline`` and
  others of different roughness, levels, seed and scale), spikes removed;
- ``lakes``: an island with fractal lakes (holes); ``sea``: a box of sea around a main
  island and smaller islands (holes), as ocean models mesh it;
- ``fjords``: a jagged coast cut by long narrow inlets of jagged walls;
- ``walk*``: long rings whose radius is a closed random walk, at random (very uneven)
  angular spacing;
- ``comb*``: combs with many thin teeth, one with jagged teeth;
- ``contours``: a square with thousands of short interior segments (closed wavy
  contour lines); ``dense_ring``: one ring of 4,000 short edges;
- ``border*``: country-outline-like rings: long straight borders of a few vertices
  next to densely sampled jagged coasts, spacing ratios up to 10^3 and more;
- ``tri_*``: Triangle's samples (``A``, ``box``, ``double_hex*``, ``face``, ``la``,
  ``square_circle_hole``) and ``tri_greenland``, the outline of the sample mesh
  ``greenland`` (its boundary edges as segments, its boundary vertices only).
"""
from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np

_SRC = Path(__file__).resolve().parent.parent / "src"
if importlib.util.find_spec("lepp") is None and str(_SRC) not in sys.path:
    sys.path.insert(0, str(_SRC))   # the working tree's lepp when none is installed

from lepp import examples as X  # noqa: E402
# the ring helpers of lepp.examples (midpoint displacement, spike removal, the simple-ring
# test) are private there; the development set uses them as they are
from lepp.examples import _crossing_edges, _displace, _remove_spikes, ring_area  # noqa: E402


# --------------------------------------------------------------------------- helpers
def _pslg(name, rings, holes=(), extra_segments=None, extra_vertices=None):
    """Rings (closed polylines, any orientation) -> PSLG dict."""
    vs, ss = [], []
    off = 0
    for r in rings:
        r = np.asarray(r, np.float64)
        n = len(r)
        vs.append(r)
        ss.append(np.c_[off + np.arange(n), off + (np.arange(n) + 1) % n])
        off += n
    if extra_vertices is not None:
        vs.append(np.asarray(extra_vertices, np.float64))
        if extra_segments is not None:
            ss.append(np.asarray(extra_segments, np.int64) + off)
    return {"vertices": np.concatenate(vs), "segments": np.concatenate(ss).astype(np.int64),
            "holes": np.asarray(holes, np.float64).reshape(-1, 2), "name": name}


def _blob(rng, n0=12, amp=0.6, center=(0.0, 0.0), radius=1.0):
    th = 2.0 * np.pi * np.arange(n0) / n0
    r = np.ones(n0)
    for k in range(2, 7):
        r += amp / k * rng.standard_normal() * np.cos(k * th + rng.uniform(0, 2 * np.pi))
    r = np.maximum(r, 0.3)
    return np.c_[center[0] + radius * r * np.cos(th), center[1] + radius * r * np.sin(th)]


def _fractal(seed, levels, rough, n0=12, amp=0.6, center=(0.0, 0.0), radius=1.0,
             min_angle=X.COAST_MIN_ANGLE):
    """A simple fractal ring (counter-clockwise)."""
    rng = np.random.default_rng(seed)
    ring = _displace(rng, _blob(rng, n0, amp, center, radius), levels, rough)
    ring = _remove_spikes(ring, min_angle)
    if _crossing_edges(ring).any():
        raise RuntimeError("devset: fractal ring is not simple")
    return ring if ring_area(ring) > 0 else ring[::-1].copy()


def _inside(p, ring):
    x, y = p
    xs, ys = ring[:, 0], ring[:, 1]
    xn, yn = np.roll(xs, -1), np.roll(ys, -1)
    c = ((ys > y) != (yn > y)) & (x < (xn - xs) * (y - ys) / (yn - ys + 1e-300) + xs)
    return bool(c.sum() % 2)


def _interior_point(ring):
    """A point strictly inside a simple ring (for hole seeds): the midpoint of the
    widest horizontal chord through the ring's centroid height."""
    y = float(np.mean(ring[:, 1]))
    a, b = ring, np.roll(ring, -1, axis=0)
    m = (a[:, 1] > y) != (b[:, 1] > y)
    xs = np.sort(a[m, 0] + (y - a[m, 1]) * (b[m, 0] - a[m, 0]) / (b[m, 1] - a[m, 1]))
    k = int(np.argmax(xs[1::2] - xs[0::2]))
    return (0.5 * (xs[2 * k] + xs[2 * k + 1]), y)


def _rings_apart(rings):
    """No edge of one ring meets an edge of another (and none is inside another unless
    asked): checked by the simple-ring test on their concatenation's edges."""
    for i in range(len(rings)):
        for j in range(i + 1, len(rings)):
            a, b = rings[i], rings[j]
            lo = np.minimum(a.min(0), b.min(0))
            if (a.max(0) < b.min(0)).any() or (b.max(0) < a.min(0)).any():
                continue
            del lo
            both = np.concatenate([a, b])
            if _crossing_edges(both).sum() > 4:   # the two joining edges are artificial
                return False
    return True


# --------------------------------------------------------------------------- families
def coast8():
    d = X.synthetic_coastline(8)
    return _pslg("coast8", [d["vertices"]])


def coast10():
    d = X.synthetic_coastline(10)
    return _pslg("coast10", [d["vertices"]])


def coast_rough():
    return _pslg("coast_rough", [_fractal(7, 8, 0.42)])


def coast_smooth():
    return _pslg("coast_smooth", [1e3 * _fractal(3, 9, 0.15)])


def coast_big_scale():
    # far from the origin, metres: a UTM-like placement
    r = _fractal(11, 8, 0.3, n0=20, amp=0.9)
    return _pslg("coast_utm", [np.c_[4.5e5 + 2e4 * r[:, 0], 6.1e6 + 2e4 * r[:, 1]]])


def lakes():
    main = _fractal(21, 8, 0.3, radius=1.0, amp=0.3)
    rng = np.random.default_rng(22)
    inner = []
    tries = 0
    while len(inner) < 5 and tries < 200:
        tries += 1
        c = rng.uniform(-0.6, 0.6, 2)
        lake = _fractal(int(rng.integers(1 << 30)), 5, 0.3, n0=8, amp=0.3, center=c,
                        radius=rng.uniform(0.05, 0.15))
        if all(_inside(p, main) for p in lake[::7]) and _rings_apart([main] + inner + [lake]):
            inner.append(lake)
    return _pslg("lakes", [main] + [lk[::-1] for lk in inner],
                 holes=[_interior_point(lk) for lk in inner])


def sea():
    rng = np.random.default_rng(31)
    box = np.array([[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]])
    # densify the box a little (an open-sea boundary, as ocean models have)
    t = np.linspace(0, 1, 16, endpoint=False)[:, None]
    box = np.concatenate([box[i] + t * (box[(i + 1) % 4] - box[i]) for i in range(4)])
    isl = [_fractal(32, 8, 0.3, radius=0.9, amp=0.4)]
    tries = 0
    while len(isl) < 7 and tries < 300:
        tries += 1
        c = rng.uniform(-1.7, 1.7, 2)
        r = _fractal(int(rng.integers(1 << 30)), 6, 0.33, n0=10, amp=0.4, center=c,
                     radius=rng.uniform(0.04, 0.25))
        if np.abs(r).max() < 1.9 and not any(_inside(r[0], o) or _inside(o[0], r)
                                             for o in isl) and _rings_apart(isl + [r]):
            isl.append(r)
    return _pslg("sea", [box] + [r[::-1] for r in isl], holes=[_interior_point(r) for r in isl])


def fjords():
    """A rectangle-ish coast whose top side is cut by 9 long narrow inlets with jagged
    walls (width 1-4 % of the length, depth 30-60 %)."""
    rng = np.random.default_rng(41)
    pts = [(0.0, 0.0), (10.0, 0.0), (10.0, 6.0)]
    xs = np.linspace(9.0, 1.0, 9)
    for x in xs:
        w = rng.uniform(0.1, 0.4)
        depth = rng.uniform(1.8, 3.6)
        n = 40
        ys = np.linspace(6.0, 6.0 - depth, n)
        jr = 0.25 * w * rng.standard_normal(n)
        jl = 0.25 * w * rng.standard_normal(n)
        jr[0] = jl[0] = 0.0
        pts += [(x + 0.5 * w + jr[i], ys[i]) for i in range(n)]
        pts += [(x - 0.5 * w + jl[i], ys[i]) for i in reversed(range(n))]
    pts.append((0.0, 6.0))
    ring = np.array(pts)
    # a jagged outer coast on the other three sides: displace only the long edges
    ring = _displace(np.random.default_rng(42), ring, 2, 0.05)
    if _crossing_edges(ring).any():
        raise RuntimeError("devset: fjords ring is not simple")
    return _pslg("fjords", [ring])


def _walk_ring(n, seed, amp=0.2):
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    walk = np.cumsum(rng.standard_normal(n))
    walk -= np.linspace(0.0, walk[-1] - walk[0], n)
    walk -= walk.mean()
    r = 1.0 + amp * walk / np.abs(walk).max()
    return np.c_[r * np.cos(ang), r * np.sin(ang)]


def walk2k():
    return _pslg("walk2k", [_walk_ring(2000, 5)])


def walk10k():
    return _pslg("walk10k", [_walk_ring(10000, 6, 0.3)])


def walk_even():
    # the same kind of ring at even angular spacing (rough, but no tiny segments)
    rng = np.random.default_rng(8)
    n = 3000
    ang = 2 * np.pi * np.arange(n) / n
    walk = np.cumsum(rng.standard_normal(n))
    walk -= np.linspace(0.0, walk[-1] - walk[0], n)
    r = 1.0 + 0.25 * (walk - walk.mean()) / np.abs(walk - walk.mean()).max()
    return _pslg("walk_even", [np.c_[r * np.cos(ang), r * np.sin(ang)]])


def comb40():
    d = X.comb(n_teeth=40, tooth_width=0.02, tooth_length=1.0, pitch=0.1, spine=0.3)
    return _pslg("comb40", [d["vertices"]])


def comb_jagged():
    """A comb of 25 teeth whose long sides are jagged polylines of 30 vertices."""
    rng = np.random.default_rng(51)
    pitch, w, L, spine = 0.2, 0.06, 1.5, 0.3
    n_t = 25
    pts = [(0.0, 0.0), (n_t * pitch, 0.0), (n_t * pitch, spine)]
    for i in reversed(range(n_t)):
        left = pitch * (i + 0.5) - 0.5 * w
        right = left + w
        ys = np.linspace(spine, spine + L, 30)
        jr = 0.15 * w * rng.standard_normal(30)
        jl = 0.15 * w * rng.standard_normal(30)
        jr[0] = jl[0] = 0.0
        pts += [(right + jr[k], ys[k]) for k in range(30)]
        pts += [(left + jl[k], ys[k]) for k in reversed(range(30))]
    pts.append((0.0, spine))
    return _pslg("comb_jagged", [np.array(pts)])


def contours():
    """A square with 6 closed wavy contour lines inside (2,400 short interior segments)
    and a coarse outer boundary."""
    rng = np.random.default_rng(61)
    box = np.array([[-1.5, -1.5], [1.5, -1.5], [1.5, 1.5], [-1.5, 1.5]])
    rings = [box]
    for k in range(6):
        n = 400
        th = 2 * np.pi * np.arange(n) / n
        r = 0.3 + 0.18 * k + 0.03 * np.sin(5 * th + k) + \
            0.004 * np.cumsum(rng.standard_normal(n)) / math.sqrt(n)
        r -= np.linspace(0, r[-1] - r[0], n) * 0  # small mismatch at the seam is fine
        rings.append(np.c_[r * np.cos(th), r * np.sin(th)])
    if not _rings_apart(rings[1:]):
        raise RuntimeError("devset: contours cross")
    return _pslg("contours", rings)


def dense_ring():
    """One smooth ring of 4,000 short edges with a bump (a densely digitised shore)."""
    n = 4000
    th = 2 * np.pi * np.arange(n) / n
    r = 1.0 + 0.2 * np.cos(3 * th) + 0.05 * np.sin(17 * th)
    return _pslg("dense_ring", [np.c_[r * np.cos(th), r * np.sin(th)]])


def _border(seed, levels, keep_frac, scale=1.0):
    """A fractal ring of which arcs are replaced by straight chords (land borders), so
    that its spacing ranges from the fractal's finest step to whole chords."""
    ring = _fractal(seed, levels, 0.33)
    n = len(ring)
    rng = np.random.default_rng(seed + 1)
    keep = np.ones(n, bool)
    i = 0
    while i < n:
        run = int(rng.integers(n // 40, n // 8))
        if rng.random() > keep_frac:
            # a straight border: keep its two ends, and a few points geometrically spaced
            keep[i + 1: min(n, i + run)] = False
            j = min(n - 1, i + run)
            for f in (0.5, 0.75, 0.875):
                p = int(i + f * (j - i))
                keep[p] = True
        i += run
    r = ring[keep]
    if _crossing_edges(r).any():
        # chords that cut the ring: fall back to fewer replacements
        return _border(seed + 100, levels, min(1.0, keep_frac + 0.2), scale)
    return scale * r


def border_a():
    return _pslg("border_a", [_border(71, 8, 0.5)])


def border_b():
    # a larger one with islands off its coast
    main = _border(81, 9, 0.6, 100.0)
    rng = np.random.default_rng(82)
    isl = []
    tries = 0
    while len(isl) < 4 and tries < 300:
        tries += 1
        c = rng.uniform(-160, 160, 2)
        r = _fractal(int(rng.integers(1 << 30)), 5, 0.3, n0=8, amp=0.3, center=c,
                     radius=rng.uniform(3, 12))
        if not _inside(r[0], main) and not _inside(main[0], r) and \
                not any(_inside(r[0], o) for o in isl) and _rings_apart([main] + isl + [r]):
            isl.append(r)
    return _pslg("border_b", [main] + isl)


def _tri_sample(name):
    import triangle
    d = triangle.get_data(name)
    out = {"vertices": np.asarray(d["vertices"], np.float64),
           "segments": np.asarray(d.get("segments", np.zeros((0, 2))), np.int64).reshape(-1, 2),
           "holes": np.asarray(d.get("holes", np.zeros((0, 2))), np.float64).reshape(-1, 2),
           "name": "tri_" + name}
    return out


def tri_greenland():
    import triangle
    d = triangle.get_data("greenland")
    T = np.asarray(d["triangles"])
    e = np.sort(np.r_[T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]], axis=1)
    u, c = np.unique(e, axis=0, return_counts=True)
    b = u[c == 1]
    used = np.unique(b)
    remap = np.full(len(d["vertices"]), -1, np.int64)
    remap[used] = np.arange(len(used))
    return {"vertices": np.asarray(d["vertices"], np.float64)[used],
            "segments": remap[b], "holes": np.zeros((0, 2)), "name": "tri_greenland"}


# ("box" is left out: its hole seed eats its whole domain, Triangle returns no triangles)
_TRI_SAMPLES = ("A", "double_hex", "double_hex2", "double_hex3", "face", "la",
                "square_circle_hole")

_FAMILIES = [coast8, coast10, coast_rough, coast_smooth, coast_big_scale, lakes, sea, fjords,
             walk2k, walk10k, walk_even, comb40, comb_jagged, contours, dense_ring, border_a,
             border_b]


def names():
    return [f.__name__ if f.__name__ != "coast_big_scale" else "coast_utm" for f in _FAMILIES] + \
        ["tri_" + n for n in _TRI_SAMPLES] + ["tri_greenland"]


def inputs(only=None, cache=True):
    """All inputs (or those named in `only`), in a fixed order.

    Building them takes a minute or two (the simple-ring tests of the fractal rings are
    quadratic), so the result is cached in benchmarks/results/ (untracked), keyed by the
    hash of this file and of lepp/examples.py; Triangle's samples are always read anew."""
    if cache:
        import hashlib
        import pickle
        here = Path(__file__).resolve()
        h = hashlib.sha1(here.read_bytes() + (_SRC / "lepp" / "examples.py").read_bytes())
        path = here.parent / "results" / f"devset-{h.hexdigest()[:12]}.pkl"
        if path.exists():
            built = pickle.loads(path.read_bytes())
        else:
            built = [f() for f in _FAMILIES]
            path.parent.mkdir(exist_ok=True)
            path.write_bytes(pickle.dumps(built))
        want = None if only is None else set(only)
        out = [d for d in built if want is None or d["name"] in want]
        for n in _TRI_SAMPLES:
            if want is None or "tri_" + n in want:
                out.append(_tri_sample(n))
        if want is None or "tri_greenland" in want:
            out.append(tri_greenland())
        return out
    out = []
    want = None if only is None else set(only)
    for f in _FAMILIES:
        nm = "coast_utm" if f.__name__ == "coast_big_scale" else f.__name__
        if want is None or nm in want:
            out.append(f())
    for n in _TRI_SAMPLES:
        if want is None or "tri_" + n in want:
            out.append(_tri_sample(n))
    if want is None or "tri_greenland" in want:
        out.append(tri_greenland())
    return out


def boundary_vertices(d):
    """Input vertices on segments (the size the '> 100 boundary vertices' rule uses)."""
    return int(len(np.unique(d["segments"])))


if __name__ == "__main__":
    import time
    t0 = time.perf_counter()
    for d in inputs():
        seg = d["segments"]
        v = d["vertices"]
        lens = np.hypot(*(v[seg[:, 1]] - v[seg[:, 0]]).T)
        ext = float(np.max(v.max(0) - v.min(0)))
        print(f"{d['name']:22s} {len(v):6d} vertices {len(seg):6d} segments "
              f"{len(d['holes']):2d} holes  segment length / extent "
              f"{lens.min() / ext:.1e} .. {lens.max() / ext:.1e}")
    print(f"built in {time.perf_counter() - t0:.1f} s")
