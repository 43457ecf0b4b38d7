"""Exact crossing and overlap tests between the triangles of different facets.

Every facet of a PLC is triangulated (each facet's own constrained triangulation, no
point added); two facets of a valid PLC meet only in vertices and edges they share.
So it suffices to test every pair of triangles of *different* facets whose bounding
boxes touch (found with a uniform grid, below) with the exact predicate
``orient3d`` (and ``orient2d`` on an axis projection for coplanar cases):

=================  ==========================================================
shared vertices    the pair is bad when
=================  ==========================================================
0                  the closed triangles meet at all (an edge of one meets the
                   other: the extreme points of a convex intersection lie on
                   an edge of one triangle and in the other)
1 (v; T1 = v a b,  they meet beyond v, i.e. edge a-b meets T2 or edge c-d meets
T2 = v c d)        T1 (same extreme-point argument: any other extreme point is
                   a vertex in the other triangle or an edge crossing, and
                   edges v-a, v-c can only meet beyond v if one contains an
                   end of the other)
2 (edge v-w)       the triangles are coplanar and lie on the same side of v-w
                   (they overlap); non-coplanar triangles meet in v-w exactly
3                  always (the same triangle twice)
=================  ==========================================================

Closed segment / closed triangle (``_seg_tri``): p, q against the plane of a, b, c;
if the segment crosses or touches the plane at one point, that point is in the
closed triangle iff no two of orient3d(p, q, a, b), (p, q, b, c), (p, q, c, a) have
strictly opposite signs (the line p-q passes the three edges on one side).  A
segment in the plane is tested in 2D on the axis plane where the triangle's
projection has the largest (exactly non-zero) area: a point in the closed triangle
or a closed segment-segment intersection with one of its edges.

Spatial index (``candidate_pairs``): cell size from the mean bounding-box extent and
the volume per triangle; each triangle listed in every cell its box touches (CSR
arrays); a pair is tested only in the cell holding the lower corner of the
intersection of the two boxes, so each pair once.  All box comparisons are between
input coordinates, hence exact.
"""
import numpy as np

from .._jit import njit
from ..predicates import orient2d, orient3d

OK_PAIR = 0
CROSS = 1      # the triangles cross or touch away from their shared vertices
OVERLAP = 2    # coplanar triangles on the same side of their shared edge (or equal)


@njit(refcount=False)
def _s(x):
    if x > 0.0:
        return 1
    if x < 0.0:
        return -1
    return 0


@njit(refcount=False)
def _o3(P, a, b, c, d):
    return _s(orient3d(P[a, 0], P[a, 1], P[a, 2], P[b, 0], P[b, 1], P[b, 2],
                       P[c, 0], P[c, 1], P[c, 2], P[d, 0], P[d, 1], P[d, 2]))


@njit(refcount=False)
def _o2(P, i, j, a, b, c):
    return _s(orient2d(P[a, i], P[a, j], P[b, i], P[b, j], P[c, i], P[c, j]))


@njit(refcount=False)
def _axes(P, a, b, c):
    """(i, j): the axis plane on which triangle a b c projects with the largest area
    (that area is exactly non-zero for a non-degenerate triangle)."""
    best = -1.0
    bi = 0
    bj = 1
    for k in range(3):
        i = (k + 1) % 3
        j = (k + 2) % 3
        v = abs(orient2d(P[a, i], P[a, j], P[b, i], P[b, j], P[c, i], P[c, j]))
        if v > best:
            best = v
            bi = i
            bj = j
    return bi, bj


@njit(refcount=False)
def _on_seg2(P, i, j, p, q, r):
    """r (collinear with p-q) lies on the closed segment p-q."""
    for k in (i, j):
        lo = min(P[p, k], P[q, k])
        hi = max(P[p, k], P[q, k])
        if P[r, k] < lo or P[r, k] > hi:
            return False
    return True


@njit(refcount=False)
def _seg_seg2(P, i, j, p, q, a, b):
    d1 = _o2(P, i, j, p, q, a)
    d2 = _o2(P, i, j, p, q, b)
    d3 = _o2(P, i, j, a, b, p)
    d4 = _o2(P, i, j, a, b, q)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return True
    if d1 == 0 and _on_seg2(P, i, j, p, q, a):
        return True
    if d2 == 0 and _on_seg2(P, i, j, p, q, b):
        return True
    if d3 == 0 and _on_seg2(P, i, j, a, b, p):
        return True
    if d4 == 0 and _on_seg2(P, i, j, a, b, q):
        return True
    return False


@njit(refcount=False)
def _in_tri2(P, i, j, p, a, b, c):
    s1 = _o2(P, i, j, a, b, p)
    s2 = _o2(P, i, j, b, c, p)
    s3 = _o2(P, i, j, c, a, p)
    return not ((s1 > 0 or s2 > 0 or s3 > 0) and (s1 < 0 or s2 < 0 or s3 < 0))


@njit(refcount=False)
def _seg_tri(P, p, q, a, b, c):
    """The closed segment p-q meets the closed (non-degenerate) triangle a b c."""
    sp = _o3(P, a, b, c, p)
    sq = _o3(P, a, b, c, q)
    if sp * sq > 0:
        return False
    if sp == 0 and sq == 0:
        i, j = _axes(P, a, b, c)
        if _in_tri2(P, i, j, p, a, b, c) or _in_tri2(P, i, j, q, a, b, c):
            return True
        return (_seg_seg2(P, i, j, p, q, a, b) or _seg_seg2(P, i, j, p, q, b, c)
                or _seg_seg2(P, i, j, p, q, c, a))
    s1 = _o3(P, p, q, a, b)
    s2 = _o3(P, p, q, b, c)
    s3 = _o3(P, p, q, c, a)
    return not ((s1 > 0 or s2 > 0 or s3 > 0) and (s1 < 0 or s2 < 0 or s3 < 0))


@njit(refcount=False)
def pair_status(P, T, s, t):
    """OK_PAIR, CROSS or OVERLAP for triangles T[s], T[t] of different facets."""
    a0 = T[s, 0]
    a1 = T[s, 1]
    a2 = T[s, 2]
    b0 = T[t, 0]
    b1 = T[t, 1]
    b2 = T[t, 2]
    na = 0
    nb = 0
    shared = 0
    # the vertices of s not in t (ua*) and of t not in s (ub*)
    ua0 = -1
    ua1 = -1
    ua2 = -1
    v0 = -1
    v1 = -1
    for x in (a0, a1, a2):
        if x == b0 or x == b1 or x == b2:
            if shared == 0:
                v0 = x
            else:
                v1 = x
            shared += 1
        else:
            if na == 0:
                ua0 = x
            elif na == 1:
                ua1 = x
            else:
                ua2 = x
            na += 1
    ub0 = -1
    ub1 = -1
    ub2 = -1
    for x in (b0, b1, b2):
        if not (x == a0 or x == a1 or x == a2):
            if nb == 0:
                ub0 = x
            elif nb == 1:
                ub1 = x
            else:
                ub2 = x
            nb += 1
    if shared == 3:
        return OVERLAP
    if shared == 2:
        # a = ua0, c = ub0; overlap iff coplanar and on the same side of v0-v1
        if _o3(P, a0, a1, a2, ub0) != 0:
            return OK_PAIR
        i, j = _axes(P, a0, a1, a2)
        if _o2(P, i, j, v0, v1, ua0) == _o2(P, i, j, v0, v1, ub0):
            return OVERLAP
        return OK_PAIR
    if shared == 1:
        if _seg_tri(P, ua0, ua1, b0, b1, b2) or _seg_tri(P, ub0, ub1, a0, a1, a2):
            return _kind(P, T, s, t)
        return OK_PAIR
    if (_seg_tri(P, a0, a1, b0, b1, b2) or _seg_tri(P, a1, a2, b0, b1, b2)
            or _seg_tri(P, a2, a0, b0, b1, b2) or _seg_tri(P, b0, b1, a0, a1, a2)
            or _seg_tri(P, b1, b2, a0, a1, a2) or _seg_tri(P, b2, b0, a0, a1, a2)):
        return _kind(P, T, s, t)
    return OK_PAIR


@njit(refcount=False)
def _kind(P, T, s, t):
    """CROSS, or OVERLAP when the two (meeting) triangles are coplanar."""
    for k in range(3):
        if _o3(P, T[s, 0], T[s, 1], T[s, 2], T[t, k]) != 0:
            return CROSS
    return OVERLAP


@njit
def candidate_pairs(P, T, TF, out, cap):
    """Test every pair of triangles of different facets (TF: facet of each triangle)
    whose bounding boxes touch.  Writes up to `cap` bad pairs into out (cap, 3) as
    (s, t, status) and returns (number of bad pairs, number of pairs tested)."""
    n = T.shape[0]
    lo = np.empty((n, 3))
    hi = np.empty((n, 3))
    glo = np.full(3, np.inf)
    ghi = np.full(3, -np.inf)
    ext = 0.0
    for s in range(n):
        for k in range(3):
            a = P[T[s, 0], k]
            b = P[T[s, 1], k]
            c = P[T[s, 2], k]
            lo[s, k] = min(a, min(b, c))
            hi[s, k] = max(a, max(b, c))
            glo[k] = min(glo[k], lo[s, k])
            ghi[k] = max(ghi[k], hi[s, k])
            ext += hi[s, k] - lo[s, k]
    if n == 0:
        return 0, 0
    ext /= 3.0 * n
    vol = 1.0
    dims = 0
    for k in range(3):
        w = ghi[k] - glo[k]
        if w > 0.0:
            vol *= w
            dims += 1
    h = ext
    if dims > 0:
        h = max(h, (vol / n) ** (1.0 / dims))
    if not (h > 0.0):
        h = 1.0
    nc = np.empty(3, np.int64)
    while True:  # at most about 4 cells per triangle
        for k in range(3):
            nc[k] = max(1, min(int((ghi[k] - glo[k]) / h) + 1, 1 << 20))
        if nc[0] * nc[1] * nc[2] <= 4 * n + 64:
            break
        h *= 1.25
    # CSR of cells -> triangles
    c0 = np.empty((n, 3), np.int64)
    c1 = np.empty((n, 3), np.int64)
    total = 0
    for s in range(n):
        m = 1
        for k in range(3):
            c0[s, k] = _cell(lo[s, k], glo[k], h, nc[k])
            c1[s, k] = _cell(hi[s, k], glo[k], h, nc[k])
            m *= c1[s, k] - c0[s, k] + 1
        total += m
    ncell = nc[0] * nc[1] * nc[2]
    start = np.zeros(ncell + 1, np.int64)
    for s in range(n):
        for x in range(c0[s, 0], c1[s, 0] + 1):
            for y in range(c0[s, 1], c1[s, 1] + 1):
                for z in range(c0[s, 2], c1[s, 2] + 1):
                    start[(x * nc[1] + y) * nc[2] + z + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    items = np.empty(total, np.int64)
    for s in range(n):
        for x in range(c0[s, 0], c1[s, 0] + 1):
            for y in range(c0[s, 1], c1[s, 1] + 1):
                for z in range(c0[s, 2], c1[s, 2] + 1):
                    c = (x * nc[1] + y) * nc[2] + z
                    items[fill[c]] = s
                    fill[c] += 1
    nbad = 0
    tested = 0
    for x in range(nc[0]):
        for y in range(nc[1]):
            for z in range(nc[2]):
                c = (x * nc[1] + y) * nc[2] + z
                for u in range(start[c], start[c + 1]):
                    s = items[u]
                    for w in range(u + 1, start[c + 1]):
                        t = items[w]
                        if TF[s] == TF[t]:
                            continue
                        touch = True
                        for k in range(3):
                            if lo[s, k] > hi[t, k] or lo[t, k] > hi[s, k]:
                                touch = False
                                break
                        if not touch:
                            continue
                        # test in the cell of the lower corner of the box intersection
                        if (_cell(max(lo[s, 0], lo[t, 0]), glo[0], h, nc[0]) != x
                                or _cell(max(lo[s, 1], lo[t, 1]), glo[1], h, nc[1]) != y
                                or _cell(max(lo[s, 2], lo[t, 2]), glo[2], h, nc[2]) != z):
                            continue
                        tested += 1
                        st = pair_status(P, T, s, t)
                        if st != OK_PAIR:
                            if nbad < cap:
                                out[nbad, 0] = min(s, t)
                                out[nbad, 1] = max(s, t)
                                out[nbad, 2] = st
                            nbad += 1
    return nbad, tested


@njit(refcount=False)
def _cell(x, lo, h, n):
    c = int((x - lo) / h)
    if c < 0:
        return 0
    if c >= n:
        return n - 1
    return c


def bad_pairs(P, T, TF, cap=64):
    """(pairs (k, 3) int64 [s, t, status], total number bad, pairs tested)."""
    P = np.ascontiguousarray(P, np.float64)
    T = np.ascontiguousarray(T, np.int64).reshape(-1, 3)
    TF = np.ascontiguousarray(TF, np.int64)
    out = np.zeros((cap, 3), np.int64)
    nbad, tested = candidate_pairs(P, T, TF, out, cap)
    return out[:min(nbad, cap)], int(nbad), int(tested)
