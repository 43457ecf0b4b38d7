"""Small inputs: time per call of lepp against Triangle (issue 11, item 2).

    python benchmarks/bench_small.py [--repeats 5] [--footprints 10000] [--seed 0]
                                     [--no-rings] [--no-footprints] [--cpu] [--floor]
                                     [--point offcenter]
                                     [--phases [--phase-footprints 200]]
                                     [--perf-loop SECONDS [--perf-input jittered100]]

Part 1, rings: a regular n-gon (its vertices are cocircular, the exact in-circle stages
run on every test) and the same ring with 10% radial jitter, n = 10, 40, 100, as one
closed polygon; CDT (Triangle ``-p``) and quality at 30 degrees (``-pq30``); medians of
``--repeats`` samples, each the mean of enough back-to-back calls to fill 50 ms, lepp and
Triangle interleaved (A B, B A, ...).  ``--cpu`` times the process's CPU time instead of
wall time (on a loaded machine both contenders are preempted; CPU time leaves that out).

Part 2, footprints: ``--footprints`` building-footprint-like polygons from a seeded
generator (`footprints`): rectangles with corner notches, edge notches and bumps,
4 to 40 vertices, rotated, half of them with a little vertex noise (near-rectilinear),
some 15% with a rectangular courtyard (a hole: its ring as segments and a seed point).
Each contender meshes all of them in one loop, with ``-p``, ``-pq30`` and ``-pq30a<A/40>``
(A the footprint's area; lepp ``max_area`` the same); best total of ``--repeats`` loops
(fewer for the long loops: see --loop-repeats).  Both sides get the same PSLG (vertices,
segments, hole seeds) and build their result arrays; Triangle's input dict is made inside
its loop as lepp's arguments are passed inside lepp's.

Part 3, ``--floor`` (alone; no JSON): where the time of one small call goes, for the
jittered rings (lepp takes the fused path of lepp/tri/small.py there): the whole call,
the fused kernels called directly with prepared arrays, the same dispatch with no work
(an empty compiled function taking and returning the same arguments: numba's unboxing
and boxing), the TriMesh construction, and Triangle's call; medians as in part 1.

Part 4, ``--phases`` (alone; no JSON): where the time of a quality call (30 degrees,
lepp's defaults) goes inside the fused kernels, for the jittered rings of 40 and 100
vertices and the first ``--phase-footprints`` footprints (summed, per footprint).  The
kernels that tri/small.small_refine calls are called one by one from Python, in its
order and with its arguments, each on a fresh copy of the state it reads (so every call
does the same work); each time is the fastest of 7 samples (`_best`), in process CPU
time with ``--cpu``.  Rows: the whole call, small_cdt, small_refine (with and without the
cleanup, and with no criterion: its fixed costs on the CDT), then find_apexes,
fill_queue, refine_kernel (the insertions), thin (the cleanup), _needs_sweep,
final_scan, _finish; the cost of one dispatch from Python with the mesh tuple
(included in every kernel row), and the counts: insertions, Steiner vertices the
cleanup removed again (wasted insertions), the cleanup's tries (try_remove calls, by a
replica of thin's loop), output vertices and triangles, and Triangle's ('pq30').
Footprints whose refinement needs more room than the first allocation (the kernel
returns FULL) are left out of the phase rows (counted).

Part 5, ``--perf-loop S`` (alone): for profiling the kernels by name with Linux
``perf``.  Compiles and warms up, writes /tmp/perf-<pid>.map (the address of every
function in the code of lepp's compiled kernels, which numba keeps only when it compiled
them in this process: run with an empty ``NUMBA_CACHE_DIR``), then runs q30 calls on
``--perf-input`` (``jittered40``, ``jittered100`` or ``footprints``: the first 2,000)
for S seconds of CPU time.  With ``PERF_CTL`` naming a perf control FIFO, the counters
are enabled only around the loop (not during the compile)::

    mkfifo /tmp/ctl; NUMBA_CACHE_DIR=$(mktemp -d) PERF_CTL=/tmp/ctl perf record -D -1 \
        --control=fifo:/tmp/ctl -o perf.data python benchmarks/bench_small.py --perf-loop 8
    perf report -i perf.data --no-children --sort symbol

Prints markdown tables and writes benchmarks/results/small.json.
"""
from __future__ import annotations

import argparse
import gc
import math
import sys
import time

import numpy as np

import _harness as H


# --------------------------------------------------------------------------- inputs
def ring(n, jitter=0.0, seed=0):
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = 1.0 + jitter * np.random.default_rng(seed).uniform(-1.0, 1.0, n)
    pts = np.c_[r * np.cos(a), r * np.sin(a)]
    seg = np.c_[np.arange(n), (np.arange(n) + 1) % n]
    return {"vertices": pts, "segments": seg, "holes": np.zeros((0, 2))}


def _notched_rectangle(rng, w, h):
    """Counter-clockwise rectilinear ring in [0, w] x [0, h] (before bumps: outward
    rectangles on edges go below 0 or above w, h): each corner may lose a rectangular
    notch (within a quarter of each side), each edge may get one or two rectangular
    indentations or bumps (within its middle 0.3-0.7, depth under 0.2 of the other
    side), so no two features meet."""
    pts = []
    # edges in ccw order: bottom (0,0)->(w,0), right (w,0)->(w,h), top, left
    corners = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
    dirs = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)]
    lens = [w, h, w, h]
    # a corner notch with probability 0.35: a fraction a of the arriving edge, b of
    # the leaving one
    kinds = [("notch", rng.uniform(0.08, 0.25), rng.uniform(0.08, 0.25))
             if rng.random() < 0.35 else ("plain", 0.0, 0.0) for _ in corners]
    for k in range(4):
        cx, cy = corners[k]
        ux, uy = dirs[k]                 # direction of edge k (leaving corner k)
        px, py = dirs[k - 1]             # direction of the edge arriving at corner k
        L = lens[k]
        Lp = lens[k - 1]
        kind, a, b = kinds[k]
        if kind == "notch":
            # cut the corner: come in along the previous edge to a*Lp before the corner,
            # step inward (along u) by b*L, then out to the edge k at b*L along it
            pts.append((cx - px * a * Lp, cy - py * a * Lp))
            pts.append((cx - px * a * Lp + ux * b * L, cy - py * a * Lp + uy * b * L))
            pts.append((cx + ux * b * L, cy + uy * b * L))
        else:
            pts.append((cx, cy))
        # features on edge k, inside its middle (0.3, 0.7)
        nf = rng.choice([0, 0, 1, 1, 2])
        spans = [(0.3, 0.7)] if nf == 1 else ([(0.3, 0.48), (0.52, 0.7)] if nf == 2 else [])
        nx, ny = -uy, ux                 # inward normal (ccw ring)
        D = lens[k - 1]                  # the other side's length
        for lo, hi in spans:
            s0, s1 = np.sort(rng.uniform(lo, hi, 2))
            if s1 - s0 < 0.04:
                s1 = min(hi, s0 + 0.04)
            d = rng.uniform(0.05, 0.2) * D * (1.0 if rng.random() < 0.6 else -1.0)
            p0 = (cx + ux * s0 * L, cy + uy * s0 * L)
            p1 = (cx + ux * s1 * L, cy + uy * s1 * L)
            pts += [p0, (p0[0] + nx * d, p0[1] + ny * d), (p1[0] + nx * d, p1[1] + ny * d), p1]
    return np.array(pts, np.float64)


def _simple(pts, seg):
    """No two segments meet except consecutive ones at their shared end (float test,
    with a margin: a generator's filter, not a predicate)."""
    a, b = pts[seg[:, 0]], pts[seg[:, 1]]

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - \
            (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])
    A, B = a[:, None], b[:, None]
    C, D = a[None, :], b[None, :]
    d1, d2 = orient(A, B, C), orient(A, B, D)
    d3, d4 = orient(C, D, A), orient(C, D, B)
    meet = (d1 * d2 <= 0) & (d3 * d4 <= 0)
    share = (seg[:, None, 0] == seg[None, :, 1]) | (seg[:, None, 1] == seg[None, :, 0]) | \
        (seg[:, None, 0] == seg[None, :, 0]) | (seg[:, None, 1] == seg[None, :, 1])
    np.fill_diagonal(meet, False)
    return not np.any(meet & ~share)


def footprints(count, seed=0):
    """`count` building-footprint-like PSLGs (dicts vertices, segments, holes, area),
    4 to 40 boundary vertices, some with a courtyard; seeded, so always the same."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        w = rng.uniform(8.0, 60.0)
        h = w * rng.uniform(0.3, 1.0)
        outer = _notched_rectangle(rng, w, h)
        if not 4 <= len(outer) <= 40:
            continue
        rings = [outer]
        holes = np.zeros((0, 2))
        if rng.random() < 0.15 and min(w, h) > 15.0:
            x0, x1 = np.sort(rng.uniform(0.36, 0.64, 2) * w)
            y0, y1 = np.sort(rng.uniform(0.36, 0.64, 2) * h)
            if x1 - x0 > 0.05 * w and y1 - y0 > 0.05 * h:
                rings.append(np.array([(x0, y0), (x0, y1), (x1, y1), (x1, y0)]))
                holes = np.array([((x0 + x1) / 2, (y0 + y1) / 2)])
        pts = np.vstack(rings)
        if rng.random() < 0.5:   # near-rectilinear: surveying noise (the seed stays inside)
            pts = pts + rng.normal(0.0, 0.004 * w, pts.shape)
        theta = rng.uniform(0.0, np.pi)
        c, s = math.cos(theta), math.sin(theta)
        rot = np.array([[c, -s], [s, c]])
        origin = rng.uniform(0.0, 1000.0, 2)          # a 1 km tile
        pts = pts @ rot.T + origin
        if len(holes):
            holes = holes @ rot.T + origin
        seg, base = [], 0
        for r in rings:
            k = len(r)
            ids = np.arange(base, base + k)
            seg.append(np.c_[ids, np.roll(ids, -1)])
            base += k
        seg = np.vstack(seg)
        if not _simple(pts, seg):
            continue   # the noise made two features touch: draw another
        x, y = outer[:, 0], outer[:, 1]
        area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
        out.append({"vertices": pts, "segments": seg, "holes": holes, "area": float(area),
                    "n_outer": len(outer)})
    return out


# --------------------------------------------------------------------------- calls
def triangle_call(triangle, g, switches):
    d = {"vertices": g["vertices"], "segments": g["segments"]}
    if len(g["holes"]):
        d["holes"] = g["holes"]
    return triangle.triangulate(d, switches)


def lepp_call(triangulate, g, kwargs):
    holes = g["holes"] if len(g["holes"]) else None
    return triangulate(g["vertices"], g["segments"], holes, **kwargs)


MODES = {  # name -> (Triangle switches, lepp keyword arguments); a: area / 40
    "CDT (p)": ("p", {}),
    "q30 (pq30)": ("pq30", {"min_angle": 30.0}),
}


CLOCK = time.perf_counter      # --cpu: time.process_time (this process's CPU time)


def _loop(fn, items):
    gc.collect()
    gc.disable()
    try:
        t0 = CLOCK()
        for g in items:
            fn(g)
        return CLOCK() - t0
    finally:
        gc.enable()


def _interleaved(fns, repeats):
    """Median seconds per call of each contender: samples of enough back-to-back calls
    to fill 50 ms, the contenders alternating (A B, B A, ...)."""
    number = {}
    for name, f in fns.items():
        f()
        k = 1
        while True:
            t0 = CLOCK()
            for _ in range(k):
                f()
            if CLOCK() - t0 >= 0.05 or k >= 10000:
                break
            k *= 2
        number[name] = k
    times = {name: [] for name in fns}
    for r in range(repeats):
        for name in (list(fns) if r % 2 == 0 else list(fns)[::-1]):
            gc.collect()
            t0 = CLOCK()
            for _ in range(number[name]):
                out = fns[name]()
            times[name].append((CLOCK() - t0) / number[name])
    return {name: (float(np.median(t)), t) for name, t in times.items()}


# --------------------------------------------------------------------------- floor
def floor(repeats):
    """Part 3 (see the module docstring): one table row per jittered ring and mode."""
    import math as _m
    import numba
    import triangle
    import lepp
    from lepp.tri import small
    from lepp.trimesh import TriMesh

    @numba.njit(cache=False)
    def empty_cdt(xy, seg, seeds, markers, spare, finish):
        # numba's cost of taking small_cdt's arguments and returning a tuple of its shape
        e = np.zeros((0, 3), np.int32)
        return (0, 0, xy, 0, seg, markers, xy, e, e, seg, markers, seg)

    print("| input | mode | lepp call us | fused kernels us | empty dispatch us | "
          "TriMesh us | Triangle us |")
    print("|---|---|---|---|---|---|---|")
    for n in (10, 40, 100):
        g = ring(n, 0.1)
        v, s = g["vertices"], g["segments"]
        seg = s.astype(np.int64)
        mk = np.ones(len(s), np.int32)
        sd = np.zeros((0, 2))
        m = lepp.triangulate(v, s)
        tm = lambda: TriMesh(m.points, m.triangles, m.segments, m.segment_markers,  # noqa: E731
                             m.neighbors, None, True, {}, None)
        fns = {"call": lambda: lepp.triangulate(v, s),
               "kernel": lambda: small.small_cdt(v, seg, sd, mk, 0, True),
               "empty": lambda: empty_cdt(v, seg, sd, mk, 0, True),
               "trimesh": tm,
               "triangle": lambda: triangle.triangulate({"vertices": v, "segments": s}, "p")}
        r = _interleaved(fns, repeats)
        print(f"| jittered ring {n} | CDT | " + " | ".join(
            f"{r[k][0] * 1e6:.1f}" for k in fns) + " |", flush=True)
        s2b = _m.sin(_m.radians(30.0)) ** 2

        def fused_q30():
            st = small.small_cdt(v, seg, sd, mk, 0, False)
            return small.small_refine(st[2], st[3], st[4], st[5], v, st[1], s2b, _m.inf,
                                      _m.radians(30.0), 0, 0, 0.0, 30.0, -1.0,
                                      50_000_003, 2 ** 63 - 1, _m.radians(60.0), 1)
        m = lepp.triangulate(v, s, min_angle=30)
        fns = {"call": lambda: lepp.triangulate(v, s, min_angle=30),
               "kernel": fused_q30,
               "empty": lambda: (empty_cdt(v, seg, sd, mk, 0, True),
                                 empty_cdt(v, seg, sd, mk, 0, True)),
               "trimesh": tm,
               "triangle": lambda: triangle.triangulate({"vertices": v, "segments": s},
                                                        "pq30")}
        r = _interleaved(fns, repeats)
        print(f"| jittered ring {n} | q30 | " + " | ".join(
            f"{r[k][0] * 1e6:.1f}" for k in fns) + " |", flush=True)


# --------------------------------------------------------------------------- phases
def _best(fn, setup=None, budget=0.05, samples=7):
    """Fastest of `samples` means of back-to-back calls of fn (fn(setup()) when setup is
    given: setup runs before each call and is not timed)."""
    best = math.inf
    for _ in range(samples):
        k = 0
        tot = 0.0
        while tot < budget / samples:
            a = setup() if setup else None
            t0 = CLOCK()
            if setup:
                fn(a)
            else:
                fn()
            tot += CLOCK() - t0
            k += 1
        best = min(best, tot / k)
    return best


def _phases_of(g, triangle, budget=0.05):
    """The phase times (seconds) and counts of one quality call on g (--phases), or None
    when the refinement needs more room than small_refine allocates first.  Checks that
    the kernels called one by one make the fused call's mesh (its sizes, its removals)."""
    import lepp
    from lepp._codes import OK, NONE, SUPER
    from lepp.refine2d import shape_bounds
    from lepp.tri import small, thin
    from lepp.tri import refine as K
    from lepp.tri.state import Mesh, Marks, Queues, Trace, Bounds

    xy = np.ascontiguousarray(g["vertices"], dtype=np.float64)
    seg = np.ascontiguousarray(g["segments"], dtype=np.int64)
    seeds = np.ascontiguousarray(g["holes"], dtype=np.float64).reshape(-1, 2)
    mk = np.ones(len(seg), np.int32)
    holes = g["holes"] if len(g["holes"]) else None
    s2b, aspb, ex_rad, e_deg = shape_bounds(30.0, "angle", None)
    shell = math.radians(60.0)
    big_v, big_t = 50_000_000 + SUPER, 2 ** 63 - 1
    st = small.small_cdt(xy, seg, seeds, mk, 0, False)
    code, s, M0, n_tri0, seg_ends, seg_marker = st[:6]
    if code != OK:
        return None
    copy = lambda: Mesh(*[a.copy() for a in M0])       # noqa: E731

    def fused(M, cleanup, crit=True):
        if crit:
            return small.small_refine(M, n_tri0, seg_ends, seg_marker, xy, s, s2b, aspb,
                                      ex_rad, 0, 0, 0.0, e_deg, -1.0, big_v, big_t, shell,
                                      cleanup)
        return small.small_refine(M, n_tri0, seg_ends, seg_marker, xy, s, -1.0, math.inf,
                                  0.0, 0, 0, 0.0, 0.0, -1.0, big_v, big_t, shell, cleanup)

    # the state small_refine makes before its queue loop (same sizes, same contents)
    P, V, TW, C, VE, ALIVE = M0
    n_v0 = P.shape[0]
    B = Bounds(s2b, aspb, ex_rad, 0)

    def start():
        t_cap = max(ALIVE.shape[0], n_tri0 + 4 * n_v0 + 64)
        v_cap = 3 * n_v0 + 32

        def grown(a, n, fill):
            out = np.full(n, fill, a.dtype)
            out[:len(a)] = a
            return out
        Pn = np.zeros((v_cap, 2))
        Pn[:n_v0] = P
        M = Mesh(Pn, grown(V, 3 * t_cap, -1), grown(TW, 3 * t_cap, -1),
                 grown(C, 3 * t_cap, 0), grown(VE, v_cap, -1), grown(ALIVE, t_cap, 0))
        Km = Marks(np.full(t_cap, np.inf), np.full(t_cap, -1, np.int8),
                   np.zeros(v_cap, np.uint8), np.zeros(v_cap, np.int32), seg_ends)
        q = 2 * n_tri0 + 64
        Q = Queues(np.empty(q), np.empty(q, np.int32), np.empty(q, np.int64),
                   np.empty(q, np.int32), np.empty(q, np.int64))
        CT = np.zeros(K.N_CT, np.int64)
        CT[K.CUR_T] = NONE
        CT[K.N_TRI] = n_tri0
        CT[K.N_V] = n_v0
        CT[K.N_ALIVE] = int(np.count_nonzero(ALIVE[:n_tri0]))
        T = Trace(np.empty((1, 5)), np.empty(1), np.empty(1, np.int32),
                  np.empty(1, np.int64), np.zeros(4, np.int64))
        p = P[SUPER:n_v0]
        ext = max(np.ptp(p[:, 0]), np.ptp(p[:, 1]))
        mag = max(-p[:, 0].min(), p[:, 0].max(), -p[:, 1].min(), p[:, 1].max())
        min_len2 = max(ext * 2.0 ** -36, mag * 2.0 ** -40) ** 2
        return [M, Km, Q, T, CT, np.empty(v_cap + 16, np.int32), np.empty(256, np.int32),
                min_len2]

    def apexes(S):
        K.find_apexes(S[0], n_tri0, shell, ex_rad, S[1].APEX)
        return S

    def fill(S):
        K.fill_queue(S[0], S[1], S[2], S[4], 1, n_tri0, B)
        return S

    def refine(S):
        M, Km, Q, T, CT, stack, starbuf, min_len2 = S
        code = K.refine_kernel(M, Km, Q, T, CT, B, 0, 0.0, big_v, big_t, 200, 20000,
                               stack, starbuf, False, min_len2, e_deg)
        return code

    S = refine(fill(apexes(start())))
    if S != OK:
        return None               # FULL: small_refine would grow its buffers
    r = {}
    _best = (lambda f, setup=None, _b=globals()["_best"]: _b(f, setup, budget))  # noqa: E731
    r["call"] = _best(lambda: lepp.triangulate(g["vertices"], g["segments"], holes,
                                               min_angle=30))
    r["small_cdt"] = _best(lambda: small.small_cdt(xy, seg, seeds, mk, 0, False))
    r["small_refine"] = _best(lambda M: fused(M, 1), copy)
    r["small_refine, no cleanup"] = _best(lambda M: fused(M, 0), copy)
    r["small_refine, no criterion"] = _best(lambda M: fused(M, 1, False), copy)
    r["find_apexes"] = _best(apexes, start)
    r["fill_queue"] = _best(fill, lambda: apexes(start()))
    r["refine_kernel"] = _best(refine, lambda: fill(apexes(start())))
    S = fill(apexes(start()))
    refine(S)
    M, Km, CT = S[0], S[1], S[4]
    n_tri, n_v = int(CT[K.N_TRI]), int(CT[K.N_V])
    snap = lambda: (Mesh(*[a.copy() for a in M]), Marks(*[a.copy() for a in Km]))  # noqa: E731
    r["thin"] = _best(lambda a: thin.thin(a[0], a[1], B, thin.scratch(n_v), n_v0, n_v,
                                          thin.MAX_PASSES), snap)
    # the cleanup's tries: thin's loop, calling try_remove from here
    Mc, Kc = snap()
    Sc = thin.scratch(n_v)
    tries = removed = 0
    for _ in range(thin.MAX_PASSES):
        got = 0
        for v in range(n_v - 1, n_v0 - 1, -1):
            if Sc.MARK[v] == 0 or Mc.VE[v] < 0:
                continue
            Sc.MARK[v] = 0
            tries += 1
            if thin.try_remove(Mc, Kc, B, Sc, v) == 0:
                continue
            got += 1
            for w in Sc.W:
                if w < 0:
                    break
                if w >= n_v0:
                    Sc.NEXT[w] = 1
        removed += got
        if got == 0:
            break
        Sc.MARK[n_v0:n_v] = Sc.NEXT[n_v0:n_v]
        Sc.NEXT[n_v0:n_v] = 0
    n_v2 = thin.compact_vertices(Mc, Kc, n_v0, n_v, n_tri, np.empty(n_v, np.int32))
    r["_needs_sweep"] = _best(lambda: small._needs_sweep(Mc, n_tri))
    bufs = (np.empty(n_tri, np.int32), np.empty(n_tri, np.int32), np.empty(n_tri, np.int8))
    r["final_scan"] = _best(lambda: K.final_scan(Mc, Kc, n_tri, B, *bufs))
    r["_finish"] = _best(lambda: small._finish(Mc, n_tri, n_v2, xy, s, seg_marker))
    r["dispatch"] = _best(lambda: small._needs_sweep(Mc, 0))
    out = fused(copy(), 1)
    t = triangle_call(triangle, g, "pq30")
    counts = {"inserted": int(out[7][0]), "removed by the cleanup": int(out[7][6]),
              "cleanup tries": tries, "output vertices": len(out[1]),
              "output triangles": len(out[2]), "Triangle vertices": len(t["vertices"]),
              "Triangle triangles": len(t["triangles"])}
    assert removed == counts["removed by the cleanup"]
    assert n_v2 - SUPER == counts["output vertices"]
    assert int(CT[K.N_INSERTED]) == counts["inserted"]
    r["Triangle pq30"] = _best(lambda: triangle_call(triangle, g, "pq30"))
    return r, counts


def phases(n_footprints):
    """Part 4 (see the module docstring)."""
    import triangle
    cases = [("jittered ring 40", [ring(40, 0.1)]), ("jittered ring 100", [ring(100, 0.1)]),
             (f"footprints (first {n_footprints})", footprints(n_footprints, 0))]
    for name, items in cases:
        tot, cnt, left = {}, {}, 0
        for g in items:
            got = _phases_of(g, triangle)
            if got is None:
                left += 1
                continue
            for d, acc in zip(got, (tot, cnt)):
                for k, v in d.items():
                    acc[k] = acc.get(k, 0) + v
        n = len(items) - left
        note = f" ({left} left out: FULL)" if left else ""
        print(f"\n{name}{note}: per input" + (" (mean)" if n > 1 else ""))
        print("| phase | us |\n|---|---|")
        for k, v in tot.items():
            print(f"| {k} | {v / n * 1e6:.1f} |")
        print("| count | per input |\n|---|---|")
        for k, v in cnt.items():
            print(f"| {k} | {v / n:.1f} |", flush=True)


# --------------------------------------------------------------------------- perf
def _perf_name(name):
    """lepp.tri.thin._clip from numba's mangled _ZN4lepp3tri4thin5_clipB...."""
    import re
    m = re.match(r"_ZN(.*?)B\d", name)
    if not m:
        return name[:80]
    s, parts, i = m.group(1), [], 0
    while i < len(s) and s[i].isdigit():
        j = i
        while s[j].isdigit():
            j += 1
        k = int(s[i:j])
        parts.append(s[j:j + k])
        i = j + k
    return ".".join(parts) or name[:80]


def write_perf_map():
    """/tmp/perf-<pid>.map: start, size and name of each function defined in the code
    libraries of lepp's compiled kernels (sizes: up to the next function's start).
    Returns the number of functions (0 when the kernels came from numba's cache, which
    keeps no function list)."""
    import os
    import numba
    found = set()
    for modname, mod in list(sys.modules.items()):
        if not modname.startswith("lepp"):
            continue
        for v in list(vars(mod).values()):
            if not isinstance(v, numba.core.dispatcher.Dispatcher):
                continue
            for cres in v.overloads.values():
                lib = cres.library
                module = getattr(lib, "_final_module", None)
                if module is None:
                    continue
                for f in module.functions:
                    if f.is_declaration:
                        continue
                    try:
                        a = lib.get_pointer_to_function(f.name)
                    except Exception:      # not in the JIT's symbol table
                        a = 0
                    if a:
                        found.add((a, f.name))
    rows = sorted(found)
    with open(f"/tmp/perf-{os.getpid()}.map", "w") as out:
        for i, (a, name) in enumerate(rows):
            size = rows[i + 1][0] - a if i + 1 < len(rows) else 4096
            out.write(f"{a:x} {min(size, 1 << 20):x} {_perf_name(name)}\n")
    return len(rows)


def perf_loop(seconds, which):
    """Part 5 (see the module docstring)."""
    import os
    import lepp
    items = ({"jittered40": [ring(40, 0.1)], "jittered100": [ring(100, 0.1)]}.get(which)
             or footprints(2000, 0))
    calls = [(g["vertices"], g["segments"], g["holes"] if len(g["holes"]) else None)
             for g in items]
    for c in calls:
        lepp.triangulate(*c, min_angle=30)
    print(f"perf map: {write_perf_map()} functions", flush=True)
    ctl = os.environ.get("PERF_CTL")
    if ctl:
        with open(ctl, "w") as f:
            f.write("enable\n")
    gc.disable()
    t0 = time.process_time()
    n = 0
    while time.process_time() - t0 < seconds:
        for c in calls:
            lepp.triangulate(*c, min_angle=30)
            n += 1
    t = time.process_time() - t0
    if ctl:
        with open(ctl, "w") as f:
            f.write("disable\n")
    gc.enable()
    print(f"{n} calls, {t / n * 1e6:.1f} us per call (CPU time)")


# --------------------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--loop-repeats", type=int, default=3)
    ap.add_argument("--footprints", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cleanup", choices=("on", "off"), default="on",
                    help="lepp's cleanup after refinement (default on, lepp's default)")
    ap.add_argument("--point", default=None,
                    help="lepp's point rule for the quality meshes (e.g. offcenter; "
                         "default: lepp's default, the midpoint rule)")
    ap.add_argument("--no-rings", action="store_true")
    ap.add_argument("--no-footprints", action="store_true")
    ap.add_argument("--floor", action="store_true",
                    help="only part 3: where the time of one small call goes")
    ap.add_argument("--phases", action="store_true",
                    help="only part 4: the time of a quality call per phase of the fused "
                         "kernels")
    ap.add_argument("--phase-footprints", type=int, default=200)
    ap.add_argument("--perf-loop", type=float, default=None, metavar="SECONDS",
                    help="only part 5: q30 calls for SECONDS of CPU time, for perf")
    ap.add_argument("--perf-input", default="jittered100",
                    choices=("jittered40", "jittered100", "footprints"))
    ap.add_argument("--cpu", action="store_true",
                    help="time the process's CPU time instead of wall time (a loaded "
                         "machine preempts both contenders; CPU time leaves that out)")
    args = ap.parse_args(argv)
    global CLOCK
    if args.cpu:
        CLOCK = time.process_time
    print(f"clock: {'process CPU time' if args.cpu else 'wall time'}")

    import triangle
    triangulate, err = H.load_lepp()
    if err:
        sys.exit(f"lepp: not available ({err})")
    if args.cleanup == "off":
        # the paper's refinement alone (no cleanup pass): quality meshes then take the
        # fused small path (tri/small.py), which has no cleanup
        base = triangulate

        def triangulate(*a, **k):
            if any(x in k for x in ("min_angle", "max_area", "max_aspect")):
                k.setdefault("cleanup", False)
            return base(*a, **k)
    print(f"lepp cleanup: {args.cleanup}")
    if args.point is not None:
        base_p = triangulate

        def triangulate(*a, **k):
            if any(x in k for x in ("min_angle", "max_area", "max_aspect")):
                k.setdefault("point", args.point)
            return base_p(*a, **k)
        print(f"lepp point rule: {args.point}")
    triangulate(*[ring(8)[k] for k in ("vertices", "segments")], min_angle=30)  # compile

    if args.floor:
        floor(args.repeats)
        return
    if args.phases:
        phases(args.phase_footprints)
        return
    if args.perf_loop is not None:
        perf_loop(args.perf_loop, args.perf_input)
        return
    results = {"rings": [], "footprints": []}
    if not args.no_rings:
        print("| input | mode | lepp ms | Triangle ms | lepp / Triangle | triangles lepp / Triangle |")
        print("|---|---|---|---|---|---|")
        for jitter, label in ((0.0, "regular"), (0.1, "jittered")):
            for n in (10, 40, 100):
                g = ring(n, jitter)
                for mode, (sw, kw) in MODES.items():
                    fl = lambda: lepp_call(triangulate, g, kw)   # noqa: E731
                    ft = lambda: triangle_call(triangle, g, sw)  # noqa: E731
                    r = _interleaved({"lepp": fl, "triangle": ft}, args.repeats)
                    (tl, samples_l), (tt, samples_t) = r["lepp"], r["triangle"]
                    nl = len(fl().triangles)
                    nt = len(ft()["triangles"])
                    print(f"| {label} ring {n} | {mode} | {tl * 1e3:.3f} | {tt * 1e3:.3f} | "
                          f"{tl / tt:.2f} | {nl} / {nt} |", flush=True)
                    results["rings"].append({"input": f"{label} ring {n}", "mode": mode,
                                             "lepp_s": tl, "triangle_s": tt,
                                             "lepp_times": samples_l,
                                             "triangle_times": samples_t,
                                             "triangles": [nl, nt]})
    if not args.no_footprints:
        items = footprints(args.footprints, args.seed)
        nv = np.array([len(g["vertices"]) for g in items])
        nh = sum(1 for g in items if len(g["holes"]))
        print(f"\n{len(items)} footprints (seed {args.seed}): {nv.min()} to {nv.max()} "
              f"vertices, mean {nv.mean():.1f}; {nh} with a courtyard")
        modes = dict(MODES)
        modes["q30 + area (pq30a<A/40>)"] = (None, None)
        print("| mode | lepp s | Triangle s | lepp / Triangle | lepp us per polygon | "
              "Triangle us per polygon | triangles lepp / Triangle |")
        print("|---|---|---|---|---|---|---|")
        for mode, (sw, kw) in modes.items():
            if sw is None:
                # the same area bound on both sides: lepp gets the value Triangle parses
                fl = (lambda g: triangulate(g["vertices"], g["segments"],  # noqa: E731
                                            g["holes"] if len(g["holes"]) else None,
                                            min_angle=30.0,
                                            max_area=float(f"{g['area'] / 40.0:.6g}")))
                ft = lambda g: triangle_call(triangle, g, f"pq30a{g['area'] / 40.0:.6g}")  # noqa: E731
            else:
                fl = (lambda kw: (lambda g: lepp_call(triangulate, g, kw)))(kw)
                ft = (lambda sw: (lambda g: triangle_call(triangle, g, sw)))(sw)
            ntl = sum(len(fl(g).triangles) for g in items)          # warm and count
            ntt = sum(len(ft(g)["triangles"]) for g in items)
            tl, tt = [], []
            for r in range(args.loop_repeats):
                pair = ((fl, tl), (ft, tt)) if r % 2 == 0 else ((ft, tt), (fl, tl))
                for f, acc in pair:
                    acc.append(_loop(f, items))
            bl, bt = min(tl), min(tt)
            print(f"| {mode} | {bl:.3f} | {bt:.3f} | {bl / bt:.2f} | "
                  f"{bl / len(items) * 1e6:.1f} | {bt / len(items) * 1e6:.1f} | "
                  f"{ntl} / {ntt} |", flush=True)
            results["footprints"].append({"mode": mode, "lepp_s": tl, "triangle_s": tt,
                                          "triangles": [ntl, ntt], "count": len(items)})
    path = H.write_json("small.json", {"repeats": args.repeats, "seed": args.seed,
                                       "clock": "cpu" if args.cpu else "wall",
                                       **results})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
