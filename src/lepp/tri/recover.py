"""Segment recovery: make each segment a chain of constrained mesh edges.

Sloan's flip method (queue of the edges the segment crosses, flip those whose
quadrilateral is strictly convex), then constrained Lawson legalisation of the new edges
(delaunay.lawson, LAWSON_PAIRS); a vertex lying exactly on a segment splits it.
"""
from .._jit import njit
from .._codes import (NONE, OK, FAILED, CROSSING, FULL, HULL, LAWSON_PAIRS, ON_VERTEX,
                      IN_TRIANGLE)
from ..predicates import orient2d
from .mesh import nxt, prv, find_edge, turn_ccw
from .delaunay import lawson
from .topology import flip

# slots of the resumable state ST of insert_segments (int64, N_ST)
ST_SEG = 0         # the segment at hand
ST_LAWSON = 1      # entries of its legalisation left on lbuf (0: none)
ST_FROM = 2        # the vertex of segment ST[ST_SEG] to continue from (NONE: its start)
ST_WALKED = 3      # calls of insert_segment for input segments (marker > 0): a count of
                   # 0 means every one was already a mesh edge (small._cdt's crossing test)
N_ST = 4


@njit(refcount=False)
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


@njit(refcount=False)
def wedge_toward(M, a, b):
    r"""The one wedge walk: rotate around vertex a (counter-clockwise) to where the ray
    a -> b leaves it.

    Returns (code, e): ON_VERTEX when the edge e = a -> x reaches b or a vertex x lying
    exactly on the ray (x = V[nxt(e)]); IN_TRIANGLE when the ray passes strictly between
    the two other corners of triangle e // 3 (x = V[nxt(e)] left of it, y = V[prv(e)]
    right: it crosses the edge nxt(e)); FAILED when no wedge holds it (a boundary was
    reached, or an inconsistent mesh)::

                 y
                / \           the ray a -> b leaves a through triangle (a, x, y)
               /   \  --> b   crossing the edge x -> y (nxt(e))
              a --e-- x
    """
    P = M.P
    V = M.V
    ax = P[a, 0]
    ay = P[a, 1]
    bx = P[b, 0]
    by = P[b, 1]
    start = M.VE[a]
    if start < 0:
        return FAILED, NONE
    e = start
    guard = 0
    while True:
        guard += 1
        if guard > V.shape[0]:
            return FAILED, NONE
        x = V[nxt(e)]
        y = V[prv(e)]
        if x == b:
            return ON_VERTEX, e
        ox = orient2d(ax, ay, P[x, 0], P[x, 1], bx, by)
        if ox == 0.0 and (P[x, 0] - ax) * (bx - ax) + (P[x, 1] - ay) * (by - ay) > 0.0:
            return ON_VERTEX, e
        if ox > 0.0:
            oy = orient2d(ax, ay, P[y, 0], P[y, 1], bx, by)
            if oy < 0.0:
                return IN_TRIANGLE, e
        e = turn_ccw(M.TW, e)
        if e < 0:
            return FAILED, NONE
        if e == start:
            return FAILED, NONE


@njit(refcount=False)
def insert_segments(M, ends, marks, offset, qbuf, lbuf, ST):
    """insert_segment for every segment ends[k] + offset with marker marks[k], resumable.

    One call for all the segments (a Python loop over a million segments cost more than
    the insertions).  ST (int64, N_ST) is the resumable state, (0, 0, NONE, 0) on the
    first call, by the slots ST_SEG (the segment at hand), ST_LAWSON (the entries of a
    legalisation left on lbuf), ST_FROM (the vertex of that segment to continue
    from; NONE: its first endpoint) and ST_WALKED (a count: input segments that were
    not already one mesh edge).  Returns (code, info): OK when all are in; FULL when
    a buffer is too small (ST[ST_LAWSON] > 0: grow lbuf keeping lbuf[:ST[ST_LAWSON]];
    else grow qbuf and lbuf), then call again with the same ST -- the result is the same
    as with large buffers; CROSSING (info: the marker of the crossed constrained edge)
    or FAILED for segment ST[ST_SEG].
    """
    k = ST[ST_SEG]
    while k < ends.shape[0]:
        b = ends[k, 1] + offset
        if ST[ST_LAWSON] > 0:
            code, ns, flips = lawson(M, lbuf, ST[ST_LAWSON], LAWSON_PAIRS)
            if code != OK:
                ST[ST_LAWSON] = ns
                return code, 0
            ST[ST_LAWSON] = 0
        a = ends[k, 0] + offset if ST[ST_FROM] == NONE else ST[ST_FROM]
        h = find_edge(M, a, b)
        if h >= 0:
            # already an edge: what insert_segment does first, without the call (its
            # arguments cost more than the look-up on a Delaunay-like input)
            _mark(M.C, M.TW, h, marks[k])
            ST[ST_FROM] = NONE
            k += 1
            ST[ST_SEG] = k
            continue
        if marks[k] > 0:
            ST[ST_WALKED] += 1
        code, info, a, ns = insert_segment(M, a, b, marks[k], qbuf, lbuf)
        if code != OK:
            ST[ST_SEG] = k
            ST[ST_LAWSON] = ns
            ST[ST_FROM] = a
            return code, info
        ST[ST_FROM] = NONE
        k += 1
        ST[ST_SEG] = k
    return OK, 0


@njit(refcount=False, inline="always")
def cross_step(P, V, TW, cur, ax, ay, bx, by, b):
    """One step of the walk along a -> b (the one walk across the triangles a segment
    crosses, shared by segment recovery and the on-segment vertex search): half-edge
    cur is crossed by the segment; look at the vertex z opposite it in the next triangle.

    Returns (z, nxt): z the vertex where the walk stops (b, or a vertex exactly on the
    line a-b), nxt its half-edge g = TW[cur]; or z = NONE and nxt the next crossed
    half-edge; or (NONE, NONE) when cur is a boundary edge (an inconsistent walk)."""
    g = TW[cur]
    if g < 0:
        return NONE, NONE
    z = V[prv(g)]
    if z == b:
        return z, g
    o = orient2d(ax, ay, bx, by, P[z, 0], P[z, 1])
    if o == 0.0:
        return z, g
    return NONE, (nxt(g) if o > 0.0 else prv(g))


@njit(refcount=False)
def insert_segment(M, a, b, mark, qbuf, lbuf):
    """Make a -> b a chain of constrained mesh edges carrying `mark`.

    Returns (code, info, a, ns): OK; CROSSING with info = the marker of a constrained
    edge that crosses a -> b; FULL when a scratch buffer is too small, with `a` the vertex
    to continue from and ns > 0 when the legalisation of the piece ending at `a` is left
    on lbuf[:ns] (see insert_segments); FAILED on an internal inconsistency.
    qbuf and lbuf are scratch int32 buffers (vertex pairs, flat); lbuf must hold at least
    as many pairs as qbuf (the new edges of a piece are at most the edges it crossed).
    """
    P, V, TW, C, VE, ALIVE = M
    qcap = qbuf.shape[0] // 2
    while a != b:
        # the edge a -> b already in the mesh (most segments of a Delaunay-like input):
        # found by topology alone.  wedge_toward would return the same half-edge (no
        # vertex other than b can lie on the ray a -> b before b or along the edge), at
        # the cost of two orientations per edge around a (or fail where a boundary
        # stopped its rotation first: none while the bounding triangle is there)
        h = find_edge(M, a, b)
        if h >= 0:
            _mark(C, TW, h, mark)
            break
        ax = P[a, 0]
        ay = P[a, 1]
        bx = P[b, 0]
        by = P[b, 1]
        where, e = wedge_toward(M, a, b)
        if where == FAILED:
            return FAILED, -1, a, 0
        if where == ON_VERTEX:
            _mark(C, TW, e, mark)
            a = V[nxt(e)]
            continue
        # walk along a -> b collecting the crossed edges as vertex pairs
        cur = nxt(e)
        head = 0
        count = 0
        endpoint = NONE
        while True:
            if C[cur] != 0:
                return CROSSING, C[cur], a, 0
            if count >= qcap or 2 * count + 2 > lbuf.shape[0]:
                return FULL, 0, a, 0  # nothing changed for this piece yet
            slot = (head + count) % qcap
            qbuf[2 * slot] = V[cur]
            qbuf[2 * slot + 1] = V[nxt(cur)]
            count += 1
            z, cur = cross_step(P, V, TW, cur, ax, ay, bx, by, b)
            if z != NONE:
                endpoint = z
                break
            if cur == NONE:
                return FAILED, -1, a, 0
        # Sloan: flip crossing edges whose quadrilateral is strictly convex
        nl = 0
        guard = 0
        while count > 0:
            guard += 1
            if guard > 100000000:
                return FAILED, -1, a, 0
            u = qbuf[2 * head]
            v = qbuf[2 * head + 1]
            head = (head + 1) % qcap
            count -= 1
            h = find_edge(M, u, v)
            if h < 0:
                return FAILED, -1, a, 0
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
                        return FAILED, -1, a, 0  # cannot happen: see the docstring
                    lbuf[2 * nl] = c
                    lbuf[2 * nl + 1] = d
                    nl += 1
            else:
                slot = (head + count) % qcap
                qbuf[2 * slot] = u
                qbuf[2 * slot + 1] = v
                count += 1
        h = find_edge(M, a, endpoint)
        if h < 0:
            return FAILED, -1, a, 0
        _mark(C, TW, h, mark)
        a = endpoint
        code, ns, flips = lawson(M, lbuf, 2 * nl, LAWSON_PAIRS)
        if code != OK:
            return code, 0, a, ns
    return OK, 0, a, 0
