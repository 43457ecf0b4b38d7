"""Crossing segments: find the proper crossings (uniform grid broad phase, exact
orientation), the vertices exactly on crossing segments (walks in the Delaunay
triangulation), the exact order of the crossings along each segment (predicates.
crossing_order) and their canonical rounded points.  The driver (mesh2d._split_crossings)
inserts the crossing points as vertices and replaces the segments by their pieces."""
import math

import numpy as np

from .._jit import njit
from .._codes import NONE, OK, FULL, FAILED, ON_VERTEX, WALK_FAILED
from ..predicates import orient2d
from ..predicates.crossing import crossing_order, crossing_interval, crossing_scratch
from .mesh import nxt
from .delaunay import locate, locate_scan
from .recover import wedge_toward, cross_step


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


@njit(refcount=False)
def _walk_on_segment(M, a, b, out, m):
    """Write the vertices lying exactly on the open segment a-b to out[m:], in order from
    a, by walking the (unconstrained) triangulation from a to b through the triangles the
    segment crosses.  Returns (code, m): OK with the new m; FULL if `out` is full (grow
    it, keeping out[:m], and walk this segment again); FAILED if the walk failed (an
    inconsistent mesh: the bounding triangle holds every segment)."""
    P = M.P
    V = M.V
    TW = M.TW
    guard = 0
    m0 = m
    while a != b:
        ax = P[a, 0]
        ay = P[a, 1]
        bx = P[b, 0]
        by = P[b, 1]
        where, e = wedge_toward(M, a, b)
        if where == FAILED:
            return FAILED, m0
        if where == ON_VERTEX:
            nxt_a = V[nxt(e)]
        else:
            cur = nxt(e)
            while True:
                guard += 1
                if guard > V.shape[0]:
                    return FAILED, m0
                z, cur = cross_step(P, V, TW, cur, ax, ay, bx, by, b)
                if z != NONE:
                    nxt_a = z
                    break
                if cur == NONE:
                    return FAILED, m0
        if nxt_a != b:
            if m >= out.shape[0]:
                return FULL, m0
            out[m] = nxt_a
            m += 1
        a = nxt_a
    return OK, m


@njit
def vertices_on_segments(M, seg, rows, n_super):
    """The vertices lying exactly on the interior of the segments seg[rows] (vertex ids
    without the n_super offset), found by walks in the triangulation before any segment
    is inserted: cost proportional to the triangles the segments cross.

    Returns (code, count, flat): count[k] vertices for seg[rows[k]], in order from its
    first endpoint, stored consecutively in flat; code OK, or FAILED if a walk failed
    (an inconsistent mesh).  Allocates its output (grown here, not by the driver).
    """
    r = rows.shape[0]
    count = np.zeros(r, np.int64)
    out = np.empty(max(16, r), np.int64)
    m = 0
    for k in range(r):
        a = seg[rows[k], 0] + n_super
        b = seg[rows[k], 1] + n_super
        while True:
            code, m2 = _walk_on_segment(M, a, b, out, m)
            if code != FULL:
                break
            grown = np.empty(2 * out.shape[0], np.int64)
            grown[:m] = out[:m]
            out = grown
        if code != OK:
            return code, count, out[:0]
        count[k] = m2 - m
        m = m2
    for i in range(m):
        out[i] -= n_super
    return OK, count, out[:m]


@njit
def find_vertices(M, qx, qy, starts, n_tri):
    """For each point (qx[k], qy[k]): the vertex at exactly that position, or NONE
    (point location walking from half-edge starts[k])."""
    n = qx.shape[0]
    out = np.full(n, NONE, np.int64)
    for k in range(n):
        e, where = locate(M, qx[k], qy[k], starts[k], n_tri)
        if where == WALK_FAILED:
            e, where = locate_scan(M, qx[k], qy[k], n_tri)
        if where == ON_VERTEX:
            out[k] = M.V[e]
    return out


# ---------------------------------------------------------------------------- ordering


@njit(refcount=False)
def _order(xy, a, b, seg, ox, oy, W):
    """crossing_order of the crossings of a -> b with segments ox and oy."""
    c1 = seg[ox, 0]
    d1 = seg[ox, 1]
    c2 = seg[oy, 0]
    d2 = seg[oy, 1]
    return crossing_order(xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[c1, 0], xy[c1, 1],
                          xy[d1, 0], xy[d1, 1], xy[c2, 0], xy[c2, 1], xy[d2, 0], xy[d2, 1], W)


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
        a = seg[s, 0]
        b = seg[s, 1]
        c = seg[o, 0]
        d = seg[o, 1]
        lo[e], hi[e] = crossing_interval(xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1],
                                         xy[c, 0], xy[c, 1], xy[d, 0], xy[d, 1])
    parent = np.arange(m)
    W = crossing_scratch()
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
                    c = _order(xy, a, b, seg, ox, oy, W)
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
            if _order(xy, a, b, seg, ox, oy, W) == 0:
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
