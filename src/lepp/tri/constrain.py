"""Constrained Delaunay triangulation: segment recovery, convex hull, exterior and holes.

Segments are recovered by Sloan's flip method (queue of crossing edges, flip those whose
quadrilateral is strictly convex) followed by constrained Lawson legalisation of the new
edges.  A vertex lying exactly on a segment splits it.  Crossing segments are split
beforehand (mesh2d._split_crossings): `segment_crossings` finds the crossings,
`vertices_on_segments` the vertices exactly on the crossing segments (walks in the
Delaunay triangulation), `order_crossings` orders the crossings exactly along each segment
and merges those at one point, `crossing_point` rounds a crossing canonically, and the
driver inserts the crossing points as vertices.
"""
import math

import numpy as np

from .._jit import njit
from .._codes import NONE, OK, FAILED, CROSSING, FULL
from ..predicates import orient2d, incircle
from ..predicates._expansion import (CCWERRBOUND_A, fast_expansion_sum_zeroelim,
                                     scale_expansion_zeroelim)
from ..predicates._exact import minor_xy1_into
from .mesh import nxt, prv, find_edge, HULL
from .delaunay import locate, locate_scan
from .topology import flip


@njit
def convex_hull(P, idx):
    """Strictly convex hull vertices (counter-clockwise) of P[idx] by the monotone chain.

    `idx` must be sorted lexicographically by (x, y) and free of duplicates.  Exact
    orientation; collinear points are dropped.  Returns the hull as an int32 array (empty
    if all points are collinear).
    """
    n = idx.shape[0]
    H = np.empty(2 * n + 1, np.int32)
    k = 0
    for i in range(n):
        p = idx[i]
        while k >= 2 and orient2d(P[H[k - 2], 0], P[H[k - 2], 1], P[H[k - 1], 0],
                                  P[H[k - 1], 1], P[p, 0], P[p, 1]) <= 0.0:
            k -= 1
        H[k] = p
        k += 1
    lower = k + 1
    for i in range(n - 2, -1, -1):
        p = idx[i]
        while k >= lower and orient2d(P[H[k - 2], 0], P[H[k - 2], 1], P[H[k - 1], 0],
                                      P[H[k - 1], 1], P[p, 0], P[p, 1]) <= 0.0:
            k -= 1
        H[k] = p
        k += 1
    k -= 1  # the last point repeats the first
    if k < 3:
        return H[:0].copy()
    return H[:k].copy()


@njit
def hull_candidates(P, idx):
    """Drop the points of P[idx] strictly inside the octagon of their extreme points
    (Akl-Toussaint): none of them can be a hull vertex.  Exact orientation."""
    n = idx.shape[0]
    ext = np.empty(8, np.int64)
    best = np.empty(8)
    for k in range(8):
        ext[k] = idx[0]
    px = P[idx[0], 0]
    py = P[idx[0], 1]
    # directions, counter-clockwise: -x, -(x+y), -y, x-y, x, x+y, y, y-x
    best[0] = -px
    best[1] = -(px + py)
    best[2] = -py
    best[3] = px - py
    best[4] = px
    best[5] = px + py
    best[6] = py
    best[7] = py - px
    for i in range(1, n):
        v = idx[i]
        x = P[v, 0]
        y = P[v, 1]
        vals = (-x, -(x + y), -y, x - y, x, x + y, y, y - x)
        for k in range(8):
            if vals[k] > best[k]:
                best[k] = vals[k]
                ext[k] = v
    poly = np.empty(8, np.int64)
    m = 0
    for k in range(8):
        if m == 0 or ext[k] != poly[m - 1]:
            poly[m] = ext[k]
            m += 1
    if m > 1 and poly[m - 1] == poly[0]:
        m -= 1
    keep = np.ones(n, np.bool_)
    if m >= 3:
        for i in range(n):
            v = idx[i]
            inside = True
            for k in range(m):
                a = poly[k]
                b = poly[(k + 1) % m]
                if orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[v, 0], P[v, 1]) <= 0.0:
                    inside = False
                    break
            if inside:
                keep[i] = False
    return idx[keep]


@njit
def outer_triangles(V, n_tri, n_super):
    """Slots of the triangles that have a bounding-triangle vertex."""
    out = np.empty(n_tri, np.int32)
    m = 0
    for t in range(n_tri):
        if V[3 * t] < n_super or V[3 * t + 1] < n_super or V[3 * t + 2] < n_super:
            out[m] = t
            m += 1
    return out[:m]


@njit
def finish_carving(TW, C, ALIVE, label, n_tri):
    """Kill labelled triangles; their neighbours' edges become boundary edges."""
    for t in range(n_tri):
        if label[t] != 0:
            ALIVE[t] = 0
    for e in range(3 * n_tri):
        if ALIVE[e // 3] == 0:
            continue
        f = TW[e]
        if f >= 0 and ALIVE[f // 3] == 0:
            TW[e] = -1
        if C[e] == HULL:
            C[e] = 0


@njit
def compact(V, TW, C, ALIVE, n_tri, n_super):
    """Alive triangles renumbered: (triangles, neighbors, segment edges, their C)."""
    newi = np.full(n_tri, -1, np.int64)
    m = 0
    for t in range(n_tri):
        if ALIVE[t] != 0:
            newi[t] = m
            m += 1
    tri = np.empty((m, 3), np.int32)
    nb = np.empty((m, 3), np.int32)
    ns = 0
    for t in range(n_tri):
        if ALIVE[t] == 0:
            continue
        for k in range(3):
            e = 3 * t + k
            if C[e] > 0 and (TW[e] < 0 or e < TW[e]):
                ns += 1
    seg = np.empty((ns, 2), np.int32)
    segc = np.empty(ns, np.int32)
    j = 0
    for t in range(n_tri):
        if ALIVE[t] == 0:
            continue
        i = newi[t]
        for k in range(3):
            e = 3 * t + k
            tri[i, k] = V[e] - n_super
            # neighbour opposite corner k is across half-edge (k + 1) % 3
            f = TW[3 * t + (k + 1) % 3]
            nb[i, k] = -1 if f < 0 else newi[f // 3]
            if C[e] > 0 and (TW[e] < 0 or e < TW[e]):
                seg[j, 0] = V[e] - n_super
                seg[j, 1] = V[nxt(e)] - n_super
                segc[j] = C[e]
                j += 1
    return tri, nb, seg, segc


@njit
def _mark(C, TW, h, mark):
    cur = C[h]
    if cur > 0 and mark == HULL:
        return
    if cur > 0 and mark > 0 and cur < mark:
        return  # overlapping segments: the first one keeps the edge
    C[h] = mark
    f = TW[h]
    if f >= 0:
        C[f] = mark


@njit
def _legalize_pairs(P, V, TW, C, VE, stack, ns):
    """Constrained Lawson flips over a stack of vertex pairs (u, v) stored flat."""
    guard = 0
    while ns > 0:
        guard += 1
        if guard > 100000000:
            return FAILED
        ns -= 2
        u = stack[ns]
        v = stack[ns + 1]
        h = find_edge(V, TW, VE, u, v)
        if h < 0:
            continue
        f = TW[h]
        if f < 0 or C[h] != 0:
            continue
        c = V[prv(h)]
        d = V[prv(f)]
        if incircle(P[u, 0], P[u, 1], P[v, 0], P[v, 1], P[c, 0], P[c, 1],
                    P[d, 0], P[d, 1]) > 0.0:
            flip(V, TW, C, VE, h)
            if ns + 8 > stack.shape[0]:
                return FAILED
            stack[ns] = c
            stack[ns + 1] = u
            stack[ns + 2] = u
            stack[ns + 3] = d
            stack[ns + 4] = d
            stack[ns + 5] = v
            stack[ns + 6] = v
            stack[ns + 7] = c
            ns += 8
    return OK


@njit
def insert_segments(P, V, TW, C, VE, ends, marks, start, qbuf, lbuf, offset):
    """insert_segment for ends[k] + offset with marker marks[k], k = start, start + 1, ...

    One call for all the segments (a Python loop over a million segments cost more than
    the insertions).  Returns (code, k, info, overflowed): code OK when all are in; else
    the code and info of segment k (FULL: grow the buffers and call again from k; the
    others are errors).  `overflowed` tells that some legalisation stack overflowed
    (-FULL of insert_segment): the caller must finish with legalize_all."""
    overflowed = False
    for k in range(start, ends.shape[0]):
        code, info = insert_segment(P, V, TW, C, VE, ends[k, 0] + offset, ends[k, 1] + offset,
                                    marks[k], qbuf, lbuf)
        if code == -FULL:
            overflowed = True
            continue
        if code != OK:
            return code, k, info, overflowed
    return OK, ends.shape[0], 0, overflowed


@njit
def insert_segment(P, V, TW, C, VE, a, b, mark, qbuf, lbuf):
    """Make a -> b a chain of constrained mesh edges carrying `mark`.

    Returns (code, info): OK; CROSSING with info = the marker of a constrained edge that
    crosses a -> b; FULL when the scratch buffers are too small (nothing was changed: grow
    them and call again); -FULL when the segment is in but the legalisation stack
    overflowed (the caller must finish with legalize_all); FAILED on an internal
    inconsistency.
    qbuf and lbuf are scratch int32 buffers (pairs, flat) sized by the caller.
    """
    qcap = qbuf.shape[0] // 2
    while a != b:
        ax = P[a, 0]
        ay = P[a, 1]
        bx = P[b, 0]
        by = P[b, 1]
        start = VE[a]
        e = start
        wedge = NONE
        nxt_a = NONE
        guard = 0
        while True:
            guard += 1
            if guard > V.shape[0]:
                return FAILED, -1
            x = V[nxt(e)]
            y = V[prv(e)]
            if x == b:
                _mark(C, TW, e, mark)
                nxt_a = b
                break
            ox = orient2d(ax, ay, P[x, 0], P[x, 1], bx, by)
            if ox == 0.0 and (P[x, 0] - ax) * (bx - ax) + (P[x, 1] - ay) * (by - ay) > 0.0:
                _mark(C, TW, e, mark)
                nxt_a = x
                break
            if ox > 0.0:
                oy = orient2d(ax, ay, P[y, 0], P[y, 1], bx, by)
                if oy < 0.0:
                    wedge = e
                    break
            f = TW[prv(e)]
            if f < 0:
                return FAILED, -1
            e = f
            if e == start:
                return FAILED, -1
        if nxt_a != NONE:
            a = nxt_a
            continue
        # walk along a -> b collecting the crossed edges as vertex pairs
        cur = nxt(wedge)
        head = 0
        count = 0
        endpoint = NONE
        while True:
            if C[cur] != 0:
                return CROSSING, C[cur]
            if count >= qcap or 2 * count + 2 > lbuf.shape[0]:
                return FULL, -1  # nothing changed yet: the caller grows the buffers
            slot = (head + count) % qcap
            qbuf[2 * slot] = V[cur]
            qbuf[2 * slot + 1] = V[nxt(cur)]
            count += 1
            g = TW[cur]
            if g < 0:
                return FAILED, -1
            z = V[prv(g)]
            if z == b:
                endpoint = b
                break
            o = orient2d(ax, ay, bx, by, P[z, 0], P[z, 1])
            if o == 0.0:
                endpoint = z
                break
            cur = nxt(g) if o > 0.0 else prv(g)
        # Sloan: flip crossing edges whose quadrilateral is strictly convex
        nl = 0
        guard = 0
        while count > 0:
            guard += 1
            if guard > 100000000:
                return FAILED, -1
            u = qbuf[2 * head]
            v = qbuf[2 * head + 1]
            head = (head + 1) % qcap
            count -= 1
            h = find_edge(V, TW, VE, u, v)
            if h < 0:
                return FAILED, -1
            f = TW[h]
            c = V[prv(h)]
            d = V[prv(f)]
            o1 = orient2d(P[c, 0], P[c, 1], P[d, 0], P[d, 1], P[u, 0], P[u, 1])
            o2 = orient2d(P[c, 0], P[c, 1], P[d, 0], P[d, 1], P[v, 0], P[v, 1])
            if (o1 > 0.0 and o2 < 0.0) or (o1 < 0.0 and o2 > 0.0):
                flip(V, TW, C, VE, h)
                oc = orient2d(ax, ay, bx, by, P[c, 0], P[c, 1])
                od = orient2d(ax, ay, bx, by, P[d, 0], P[d, 1])
                if (oc > 0.0 and od < 0.0) or (oc < 0.0 and od > 0.0):
                    slot = (head + count) % qcap
                    qbuf[2 * slot] = c
                    qbuf[2 * slot + 1] = d
                    count += 1
                else:
                    if 2 * nl + 2 > lbuf.shape[0]:
                        return FAILED, -1
                    lbuf[2 * nl] = c
                    lbuf[2 * nl + 1] = d
                    nl += 1
            else:
                slot = (head + count) % qcap
                qbuf[2 * slot] = u
                qbuf[2 * slot + 1] = v
                count += 1
        h = find_edge(V, TW, VE, a, endpoint)
        if h < 0:
            return FAILED, -1
        _mark(C, TW, h, mark)
        if _legalize_pairs(P, V, TW, C, VE, lbuf, 2 * nl) != OK:
            a = endpoint
            if a == b:
                return -FULL, 0  # stack overflow: valid but not yet legal everywhere
            continue
        a = endpoint
    return OK, 0


@njit
def flood(V, TW, C, label, seeds, value, stack):
    """Give `value` to every triangle reachable from `seeds` without crossing a segment.

    Only input segments (C > 0) stop the flood; free and convex-hull edges are crossed.
    Triangles already carrying `value` are not entered again.  Returns the count labelled.
    """
    ns = 0
    count = 0
    for i in range(seeds.shape[0]):
        t = seeds[i]
        if t >= 0 and label[t] != value:
            label[t] = value
            count += 1
            stack[ns] = t
            ns += 1
    while ns > 0:
        ns -= 1
        t = stack[ns]
        for k in range(3):
            e = 3 * t + k
            if C[e] > 0:
                continue
            f = TW[e]
            if f < 0:
                continue
            u = f // 3
            if label[u] != value:
                label[u] = value
                count += 1
                stack[ns] = u
                ns += 1
    return count


@njit
def _on_ray(P, a, b, x):
    """x is b, or lies exactly on the ray from a through b (exact orientation)."""
    if x == b:
        return True
    return orient2d(P[a, 0], P[a, 1], P[x, 0], P[x, 1], P[b, 0], P[b, 1]) == 0.0 and \
        (P[x, 0] - P[a, 0]) * (P[b, 0] - P[a, 0]) + \
        (P[x, 1] - P[a, 1]) * (P[b, 1] - P[a, 1]) > 0.0


@njit
def edge_toward(P, V, TW, VE, a, b):
    """The half-edge leaving a along the ray a -> b (first piece of segment a-b), or NONE."""
    start = VE[a]
    if start < 0:
        return NONE
    e = start
    guard = 0
    while guard < V.shape[0]:
        guard += 1
        if _on_ray(P, a, b, V[nxt(e)]):
            return e
        f = TW[prv(e)]
        if f < 0:
            break
        e = f
        if e == start:
            return NONE
    # boundary reached: go clockwise
    e = start
    guard = 0
    while guard < V.shape[0]:
        guard += 1
        f = TW[e]
        if f < 0:
            return NONE
        e = nxt(f)
        if e == start:
            return NONE
        if _on_ray(P, a, b, V[nxt(e)]):
            return e
    return NONE


@njit
def _lex_less(xy, u, v):
    """Vertex u before vertex v in (x, y) order."""
    return xy[u, 0] < xy[v, 0] or (xy[u, 0] == xy[v, 0] and xy[u, 1] < xy[v, 1])


@njit
def _along(xy, p0, p1, q0, q1):
    """The crossing of segment p0-p1 with the line q0-q1 along p0-p1, from the nearer
    endpoint: (x, y) rounded."""
    o0 = orient2d(xy[q0, 0], xy[q0, 1], xy[q1, 0], xy[q1, 1], xy[p0, 0], xy[p0, 1])
    o1 = orient2d(xy[q0, 0], xy[q0, 1], xy[q1, 0], xy[q1, 1], xy[p1, 0], xy[p1, 1])
    t = o0 / (o0 - o1)
    if t <= 0.5:
        return (xy[p0, 0] + t * (xy[p1, 0] - xy[p0, 0]),
                xy[p0, 1] + t * (xy[p1, 1] - xy[p0, 1]))
    s = o1 / (o1 - o0)
    return (xy[p1, 0] + s * (xy[p0, 0] - xy[p1, 0]),
            xy[p1, 1] + s * (xy[p0, 1] - xy[p1, 1]))


@njit
def crossing_point(xy, a, b, c, d):
    """The rounded crossing point of the properly crossing segments a-b and c-d.

    Canonical: the same for either order of the two segments and of their endpoints
    (each segment is taken from its (x, y)-smaller endpoint, the (x, y)-smaller segment
    first).  Computed along one segment -- the longer one (the error along it grows
    with the length of the other; the first one on a tie) -- so that the point is on
    that line up to rounding and near the other even when the two are nearly parallel;
    the constant coordinate of an axis-parallel segment is kept exactly.
    """
    if _lex_less(xy, b, a):
        a, b = b, a
    if _lex_less(xy, d, c):
        c, d = d, c
    if _lex_less(xy, c, a) or (c == a and _lex_less(xy, d, b)):
        a, b, c, d = c, d, a, b
    l1 = (xy[b, 0] - xy[a, 0]) ** 2 + (xy[b, 1] - xy[a, 1]) ** 2
    l2 = (xy[d, 0] - xy[c, 0]) ** 2 + (xy[d, 1] - xy[c, 1]) ** 2
    if l2 > l1:
        a, b, c, d = c, d, a, b
    x, y = _along(xy, a, b, c, d)
    if xy[c, 0] == xy[d, 0]:
        x = xy[c, 0]
    if xy[c, 1] == xy[d, 1]:
        y = xy[c, 1]
    return x, y


@njit
def segment_crossings(xy, seg):
    """Proper crossings between segments (interiors crossing at one point).

    A uniform grid of bounding boxes finds the candidate pairs; exact orientation tests.
    Returns
    arrays (i, j, px, py, ti, tj): the two segments, the rounded crossing point
    (`crossing_point`: the same for any order and orientation of the two segments) and
    its parameters along each segment.  Segments sharing an endpoint cannot cross
    properly; collinear overlaps are not crossings (the driver splits the crossing
    segments at the vertices on them first, so overlapping segments that cross a third
    one become the same pieces; the others are left to segment recovery).
    """
    s = seg.shape[0]
    minx = np.empty(s)
    maxx = np.empty(s)
    miny = np.empty(s)
    maxy = np.empty(s)
    for k in range(s):
        a = seg[k, 0]
        b = seg[k, 1]
        minx[k] = min(xy[a, 0], xy[b, 0])
        maxx[k] = max(xy[a, 0], xy[b, 0])
        miny[k] = min(xy[a, 1], xy[b, 1])
        maxy[k] = max(xy[a, 1], xy[b, 1])
    cap = 16
    oi = np.empty(cap, np.int64)
    oj = np.empty(cap, np.int64)
    ox = np.empty(cap)
    oy = np.empty(cap)
    oti = np.empty(cap)
    otj = np.empty(cap)
    n = 0
    if s < 2:
        return oi[:0], oj[:0], ox[:0], oy[:0], oti[:0], otj[:0]
    # broad phase: a uniform grid of cells about a quarter of a segment long.  Each
    # segment is listed in the cells it passes through (per column of cells, the rows
    # its y-range over that column covers, widened by a relative 1e-9 of a cell so that
    # rounding cannot drop a cell it touches); a pair is then tested once, from its lower
    # segment, with a stamp per segment.  A sweep over x alone, or bounding-box cells,
    # is quadratic when many segments share a range (a jagged coastline: 400k segments
    # took 2.6 s, 1M ~20 s).
    x0 = minx.min()
    y0 = miny.min()
    w = maxx.max() - x0
    hgt = maxy.max() - y0
    ext = 0.0
    for k in range(s):
        ext += max(maxx[k] - minx[k], maxy[k] - miny[k])
    h = max(0.25 * ext / s, max(w, hgt) / (4.0 * s))
    if w * hgt > 0.0:
        h = max(h, math.sqrt(w * hgt / (4.0 * s)))
    nothing = np.empty(0, np.int64)
    while True:
        nx = int(w / h) + 1
        ny = int(hgt / h) + 1
        entries = 0
        for k in range(s):
            entries += _segment_cells(xy, seg, k, x0, y0, h, nx, ny, nothing, 0)
        if entries <= 32 * s + 1024 and nx * ny <= 16 * s + 1024:
            break
        h *= 2.0
    kstart = np.zeros(s + 1, np.int64)
    cells = np.empty(entries, np.int64)
    m = 0
    for k in range(s):
        m += _segment_cells(xy, seg, k, x0, y0, h, nx, ny, cells, m)
        kstart[k + 1] = m
    cstart = np.zeros(nx * ny + 1, np.int64)
    for e in range(entries):
        cstart[cells[e] + 1] += 1
    for c in range(nx * ny):
        cstart[c + 1] += cstart[c]
    fill = cstart[:-1].copy()
    ids = np.empty(entries, np.int64)
    for k in range(s):
        for e in range(kstart[k], kstart[k + 1]):
            c = cells[e]
            ids[fill[c]] = k
            fill[c] += 1
    stamp = np.full(s, -1, np.int64)
    for i in range(s):
        for e in range(kstart[i], kstart[i + 1]):
            c = cells[e]
            for q in range(cstart[c], cstart[c + 1]):
                j = ids[q]
                if j <= i or stamp[j] == i:
                    continue
                stamp[j] = i
                if minx[j] > maxx[i] or maxx[j] < minx[i] or \
                        miny[j] > maxy[i] or maxy[j] < miny[i]:
                    continue
                a = seg[i, 0]
                b = seg[i, 1]
                cc = seg[j, 0]
                d = seg[j, 1]
                if cc == a or cc == b or d == a or d == b:
                    continue
                o1 = orient2d(xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[cc, 0], xy[cc, 1])
                o2 = orient2d(xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[d, 0], xy[d, 1])
                if not ((o1 > 0.0 and o2 < 0.0) or (o1 < 0.0 and o2 > 0.0)):
                    continue
                o3 = orient2d(xy[cc, 0], xy[cc, 1], xy[d, 0], xy[d, 1], xy[a, 0], xy[a, 1])
                o4 = orient2d(xy[cc, 0], xy[cc, 1], xy[d, 0], xy[d, 1], xy[b, 0], xy[b, 1])
                if not ((o3 > 0.0 and o4 < 0.0) or (o3 < 0.0 and o4 > 0.0)):
                    continue
                ti = o3 / (o3 - o4)
                tj = o1 / (o1 - o2)
                px, py = crossing_point(xy, a, b, cc, d)
                if n == cap:
                    cap *= 2
                    oi2 = np.empty(cap, np.int64)
                    oj2 = np.empty(cap, np.int64)
                    ox2 = np.empty(cap)
                    oy2 = np.empty(cap)
                    oti2 = np.empty(cap)
                    otj2 = np.empty(cap)
                    oi2[:n] = oi
                    oj2[:n] = oj
                    ox2[:n] = ox
                    oy2[:n] = oy
                    oti2[:n] = oti
                    otj2[:n] = otj
                    oi, oj, ox, oy, oti, otj = oi2, oj2, ox2, oy2, oti2, otj2
                oi[n] = i
                oj[n] = j
                ox[n] = px
                oy[n] = py
                oti[n] = ti
                otj[n] = tj
                n += 1
    # a fixed order (by segment pair), independent of the grid
    order = np.argsort(oi[:n] * s + oj[:n])
    return oi[order], oj[order], ox[order], oy[order], oti[order], otj[order]


@njit
def _segment_cells(xy, seg, k, x0, y0, h, nx, ny, out, m):
    """The grid cells segment k passes through (conservatively), written to out[m:] if
    out is large enough; returns their count."""
    ax = xy[seg[k, 0], 0]
    ay = xy[seg[k, 0], 1]
    bx = xy[seg[k, 1], 0]
    by = xy[seg[k, 1], 1]
    if bx < ax:
        ax, ay, bx, by = bx, by, ax, ay
    gx0 = min(int((ax - x0) / h), nx - 1)
    gx1 = min(int((bx - x0) / h), nx - 1)
    slope_ok = bx > ax
    n = 0
    for gx in range(gx0, gx1 + 1):
        if slope_ok:
            xl = max(ax, x0 + gx * h)
            xr = min(bx, x0 + (gx + 1) * h)
            yl = ay + (by - ay) * ((xl - ax) / (bx - ax))
            yr = ay + (by - ay) * ((xr - ax) / (bx - ax))
            ylo = min(yl, yr)
            yhi = max(yl, yr)
            ylo = max(ylo, min(ay, by))
            yhi = min(yhi, max(ay, by))
        else:
            ylo = min(ay, by)
            yhi = max(ay, by)
        # rounding of the y values: far below a cell, but relative to the coordinates
        pad = 1e-9 * h + 1e-14 * (abs(ylo) + abs(yhi))
        gy0 = max(int((ylo - pad - y0) / h), 0)
        gy1 = min(int((yhi + pad - y0) / h), ny - 1)
        for gy in range(gy0, gy1 + 1):
            if m + n < out.shape[0]:
                out[m + n] = gy * nx + gx
            n += 1
    return n


@njit
def _walk_on_segment(P, V, TW, VE, a, b, out, m):
    """Write the vertices lying exactly on the open segment a-b to out[m:], in order from
    a, by walking the (unconstrained) triangulation from a to b through the triangles the
    segment crosses.  Returns the new m; -1 if the walk failed, -2 if `out` is full."""
    guard = 0
    while a != b:
        ax = P[a, 0]
        ay = P[a, 1]
        bx = P[b, 0]
        by = P[b, 1]
        start = VE[a]
        if start < 0:
            return -1
        e = start
        wedge = NONE
        nxt_a = NONE
        while True:
            guard += 1
            if guard > V.shape[0]:
                return -1
            x = V[nxt(e)]
            y = V[prv(e)]
            if x == b:
                nxt_a = b
                break
            ox = orient2d(ax, ay, P[x, 0], P[x, 1], bx, by)
            if ox == 0.0 and (P[x, 0] - ax) * (bx - ax) + (P[x, 1] - ay) * (by - ay) > 0.0:
                nxt_a = x
                break
            if ox > 0.0:
                if orient2d(ax, ay, P[y, 0], P[y, 1], bx, by) < 0.0:
                    wedge = e
                    break
            f = TW[prv(e)]
            if f < 0:
                return -1
            e = f
            if e == start:
                return -1
        if nxt_a == NONE:
            cur = nxt(wedge)
            while True:
                guard += 1
                if guard > V.shape[0]:
                    return -1
                g = TW[cur]
                if g < 0:
                    return -1
                z = V[prv(g)]
                if z == b:
                    nxt_a = b
                    break
                o = orient2d(ax, ay, bx, by, P[z, 0], P[z, 1])
                if o == 0.0:
                    nxt_a = z
                    break
                cur = nxt(g) if o > 0.0 else prv(g)
        if nxt_a != b:
            if m >= out.shape[0]:
                return -2
            out[m] = nxt_a
            m += 1
        a = nxt_a
    return m


@njit
def vertices_on_segments(P, V, TW, VE, seg, rows, n_super):
    """The vertices lying exactly on the interior of the segments seg[rows] (vertex ids
    without the n_super offset), found by walks in the triangulation before any segment
    is inserted: cost proportional to the triangles the segments cross.

    Returns (count, flat): count[k] vertices for seg[rows[k]], in order from its first
    endpoint, stored consecutively in flat (count -1 where the walk failed: no split).
    """
    r = rows.shape[0]
    count = np.zeros(r, np.int64)
    out = np.empty(max(16, r), np.int64)
    m = 0
    for k in range(r):
        a = seg[rows[k], 0] + n_super
        b = seg[rows[k], 1] + n_super
        while True:
            m2 = _walk_on_segment(P, V, TW, VE, a, b, out, m)
            if m2 != -2:
                break
            grown = np.empty(2 * out.shape[0], np.int64)
            grown[:m] = out[:m]
            out = grown
        if m2 < 0:
            count[k] = -1
            continue
        count[k] = m2 - m
        m = m2
    for i in range(m):
        out[i] -= n_super
    return count, out[:m]


@njit
def find_vertices(P, V, TW, ALIVE, qx, qy, starts, n_tri):
    """For each point (qx[k], qy[k]): the vertex at exactly that position, or NONE
    (point location walking from half-edge starts[k])."""
    n = qx.shape[0]
    out = np.full(n, NONE, np.int64)
    for k in range(n):
        e, where = locate(P, V, TW, ALIVE, qx[k], qy[k], starts[k], n_tri)
        if where == -2:
            e, where = locate_scan(P, V, ALIVE, qx[k], qy[k], n_tri)
        if where == 2:
            out[k] = V[e]
    return out


# ---------------------------------------------------------------------------- ordering
@njit
def _orient_exact(px, py, qx, qy, rx, ry, h):
    """orient2d(p, q, r) as an exact expansion in h (12 components); returns its length."""
    return minor_xy1_into(px, py, qx, qy, rx, ry, h)


@njit
def _product(elen, e, flen, f, h, t1, t2):
    """h = e * f exactly for expansions (h, t2 need 2 * elen * flen components, t1
    2 * elen); returns the length of h."""
    hlen = scale_expansion_zeroelim(elen, e, f[0], h)
    for k in range(1, flen):
        tlen = scale_expansion_zeroelim(elen, e, f[k], t1)
        nlen = fast_expansion_sum_zeroelim(hlen, h, tlen, t1, t2)
        h[:nlen] = t2[:nlen]
        hlen = nlen
    return hlen


@njit
def _order_exact(xy, a, b, c1, d1, c2, d2):
    """Sign of t1 - t2, where t1, t2 are the exact parameters along a -> b of its proper
    crossings with the lines c1-d1 and c2-d2; 0 when both cross a-b at the same point.

    With u = orient(c, d, a), w = orient(c, d, b) (opposite signs), t = u / (u - w), so
    sign(t1 - t2) = sign(u2 w1 - u1 w2) sign(u1) sign(u2): a degree-4 polynomial
    evaluated with exact expansions.
    """
    u1 = np.empty(12)
    w1 = np.empty(12)
    u2 = np.empty(12)
    w2 = np.empty(12)
    ax, ay, bx, by = xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1]
    lu1 = _orient_exact(xy[c1, 0], xy[c1, 1], xy[d1, 0], xy[d1, 1], ax, ay, u1)
    lw1 = _orient_exact(xy[c1, 0], xy[c1, 1], xy[d1, 0], xy[d1, 1], bx, by, w1)
    lu2 = _orient_exact(xy[c2, 0], xy[c2, 1], xy[d2, 0], xy[d2, 1], ax, ay, u2)
    lw2 = _orient_exact(xy[c2, 0], xy[c2, 1], xy[d2, 0], xy[d2, 1], bx, by, w2)
    t1 = np.empty(24)
    t2 = np.empty(288)
    p = np.empty(288)
    q = np.empty(288)
    lp = _product(lu2, u2, lw1, w1, p, t1, t2)
    lq = _product(lu1, u1, lw2, w2, q, t1, t2)
    for k in range(lq):
        q[k] = -q[k]
    diff = np.empty(576)
    ld = fast_expansion_sum_zeroelim(lp, p, lq, q, diff)
    top = diff[ld - 1]
    if top == 0.0:
        return 0
    sgn = 1 if top > 0.0 else -1
    if u1[lu1 - 1] < 0.0:
        sgn = -sgn
    if u2[lu2 - 1] < 0.0:
        sgn = -sgn
    return sgn


@njit
def _t_bounds(xy, a, b, c, d):
    """An interval holding the exact parameter along a -> b of its proper crossing with
    the line c-d (float evaluation with the orient2d error bound)."""
    u = (xy[c, 0] - xy[a, 0]) * (xy[d, 1] - xy[a, 1])
    v = (xy[c, 1] - xy[a, 1]) * (xy[d, 0] - xy[a, 0])
    U = abs(u - v)
    eu = 2.0 * CCWERRBOUND_A * (abs(u) + abs(v))
    u = (xy[c, 0] - xy[b, 0]) * (xy[d, 1] - xy[b, 1])
    v = (xy[c, 1] - xy[b, 1]) * (xy[d, 0] - xy[b, 0])
    W = abs(u - v)
    ew = 2.0 * CCWERRBOUND_A * (abs(u) + abs(v))
    ulo = max(U - eu, 0.0)
    wlo = max(W - ew, 0.0)
    lo = ulo / (ulo + W + ew) if ulo > 0.0 else 0.0
    hi = (U + eu) / (U + eu + wlo) if U + eu + wlo > 0.0 else 1.0
    return lo - 1e-15, hi + 1e-15


@njit
def _find(parent, k):
    r = k
    while parent[r] != r:
        r = parent[r]
    while parent[k] != r:
        nk = parent[k]
        parent[k] = r
        k = nk
    return r


@njit
def order_crossings(xy, seg, ci, cj, ti, tj, px, py):
    """Order the crossings along every segment exactly and merge the crossings that are
    one point (several segments through one point).

    Crossing k is between segments ci[k] and cj[k], at parameters ti[k], tj[k] (float,
    only a first guess of the order) and rounded point (px[k], py[k]).  Returns
    (piece, event, root, gx, gy): the entries (segment piece[e], crossing event[e])
    sorted by segment and then exactly along it (equal points adjacent); root[k] the
    crossing that stands for the point of crossing k (the smallest index of its group)
    and (gx[k], gy[k]) the point of the group, the (x, y)-smallest of its rounded
    points, so that the choice does not depend on the input order.
    """
    m = ci.shape[0]
    ent_piece = np.empty(2 * m, np.int64)
    ent_event = np.empty(2 * m, np.int64)
    ent_other = np.empty(2 * m, np.int64)
    ent_t = np.empty(2 * m)
    for k in range(m):
        ent_piece[2 * k] = ci[k]
        ent_event[2 * k] = k
        ent_other[2 * k] = cj[k]
        ent_t[2 * k] = ti[k]
        ent_piece[2 * k + 1] = cj[k]
        ent_event[2 * k + 1] = k
        ent_other[2 * k + 1] = ci[k]
        ent_t[2 * k + 1] = tj[k]
    o1 = np.argsort(ent_t, kind="mergesort")
    o2 = np.argsort(ent_piece[o1], kind="mergesort")
    order = o1[o2]
    lo = np.empty(2 * m)
    hi = np.empty(2 * m)
    for e in range(2 * m):
        s = ent_piece[e]
        o = ent_other[e]
        lo[e], hi[e] = _t_bounds(xy, seg[s, 0], seg[s, 1], seg[o, 0], seg[o, 1])
    parent = np.arange(m)
    start = 0
    while start < 2 * m:
        s = ent_piece[order[start]]
        end = start + 1
        while end < 2 * m and ent_piece[order[end]] == s:
            end += 1
        a = seg[s, 0]
        b = seg[s, 1]
        # insertion sort with the exact comparison (the float order is nearly right)
        for i in range(start + 1, end):
            x = order[i]
            j = i - 1
            while j >= start:
                y = order[j]
                if hi[y] < lo[x]:
                    break
                if hi[x] < lo[y]:
                    c = -1
                else:
                    ox = ent_other[x]
                    oy = ent_other[y]
                    c = _order_exact(xy, a, b, seg[ox, 0], seg[ox, 1], seg[oy, 0], seg[oy, 1])
                if c >= 0:
                    break
                order[j + 1] = y
                j -= 1
            order[j + 1] = x
        for i in range(start + 1, end):
            x = order[i]
            y = order[i - 1]
            if hi[y] < lo[x] or hi[x] < lo[y]:
                continue
            ox = ent_other[x]
            oy = ent_other[y]
            if _order_exact(xy, a, b, seg[ox, 0], seg[ox, 1], seg[oy, 0], seg[oy, 1]) == 0:
                rx = _find(parent, ent_event[x])
                ry = _find(parent, ent_event[y])
                if rx < ry:
                    parent[ry] = rx
                elif ry < rx:
                    parent[rx] = ry
        start = end
    root = np.empty(m, np.int64)
    gx = np.empty(m)
    gy = np.empty(m)
    for k in range(m):
        root[k] = _find(parent, k)
    for k in range(m):
        r = root[k]
        if r == k:
            gx[k] = px[k]
            gy[k] = py[k]
    for k in range(m):
        r = root[k]
        if px[k] < gx[r] or (px[k] == gx[r] and py[k] < gy[r]):
            gx[r] = px[k]
            gy[r] = py[k]
    for k in range(m):
        gx[k] = gx[root[k]]
        gy[k] = gy[root[k]]
    return ent_piece[order], ent_event[order], root, gx, gy


@njit
def legalize_all(P, V, TW, C, VE, ALIVE, n_tri):
    """Sweep every free interior edge with constrained Lawson flips until none flips.

    The fallback that makes any triangulation constrained Delaunay; the incremental
    routines normally leave nothing for it to do.  Returns the number of flips.
    """
    total = 0
    while True:
        flips = 0
        for e in range(3 * n_tri):
            f = TW[e]
            if f < e or C[e] != 0 or ALIVE[e // 3] == 0:
                continue
            a = V[e]
            b = V[nxt(e)]
            c = V[prv(e)]
            d = V[prv(f)]
            if incircle(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1],
                        P[d, 0], P[d, 1]) > 0.0:
                flip(V, TW, C, VE, e)
                flips += 1
        total += flips
        if flips == 0:
            return total
