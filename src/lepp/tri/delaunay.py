"""Incremental Delaunay insertion: spatial sort, walking point location, Lawson legalisation.

All orientation and in-circle decisions go through the exact adaptive predicates.
Kernels return result codes (lepp._codes) and never raise.
"""
import numpy as np

from .._jit import njit
from .._codes import (NONE, OK, FAILED, FULL, IN_TRIANGLE, ON_EDGE, ON_VERTEX, OUTSIDE,
                      WALK_FAILED, LAWSON_AROUND, LAWSON_STAR, LAWSON_PAIRS)
from ..predicates import orient2d, incircle
from ..predicates._expansion import ICCERRBOUND_A
from ..predicates._adaptive import incircle_stage_a
from .mesh import nxt, prv, star_of, find_edge
from .topology import flip, split_triangle, split_edge


# --------------------------------------------------------------------------- sorting
@njit
def hilbert_keys(x, y, order):
    """Hilbert-curve index of points quantised on a 2^order grid over their bounding box."""
    n = x.shape[0]
    keys = np.empty(n, np.int64)
    if n == 0:
        return keys
    x0 = x.min()
    y0 = y.min()
    w = max(x.max() - x0, y.max() - y0)
    if w <= 0.0:
        w = 1.0
    side = (1 << order) - 1
    s = side / w
    for i in range(n):
        xi = np.int64((x[i] - x0) * s)
        yi = np.int64((y[i] - y0) * s)
        d = np.int64(0)
        q = np.int64(1) << (order - 1)
        while q > 0:
            rx = 1 if (xi & q) > 0 else 0
            ry = 1 if (yi & q) > 0 else 0
            d += q * q * ((3 * rx) ^ ry)
            # rotate the quadrant
            if ry == 0:
                if rx == 1:
                    xi = side - xi
                    yi = side - yi
                xi, yi = yi, xi
            q >>= 1
        keys[i] = d
    return keys


def insertion_order(xy):
    """Indices of xy in Hilbert order.

    The grid has about 4 cells per point (finer grids only slow the key computation);
    keys are made unique with the index, so any sort gives the same order (determinism).
    """
    n = len(xy)
    order = int(min(24, max(4, np.ceil(np.log2(max(n, 2)) / 2) + 2)))
    keys = hilbert_keys(np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1]), order)
    keys = keys * np.int64(n) + np.arange(n, dtype=np.int64)
    return np.argsort(keys)


# --------------------------------------------------------------------------- location
@njit(refcount=False)
def _settle(M, e0, nzero, zedge, px, py):
    """Where (px, py) is in the triangle of e0, given that no edge has it strictly on the
    right and `nzero` edges (the last one `zedge`) have it on their line."""
    P = M.P
    V = M.V
    if nzero == 0:
        return e0, IN_TRIANGLE
    if nzero == 1:
        return zedge, ON_EDGE
    # two zero edges: on the vertex they share
    for k in range(3):
        e = e0 + k
        a = V[e]
        if P[a, 0] == px and P[a, 1] == py:
            return e, ON_VERTEX
    return zedge, ON_EDGE


@njit(refcount=False)
def locate(M, px, py, start, n_tri):
    """Walk from half-edge `start` to the triangle containing (px, py).

    Returns (e, code): IN_TRIANGLE strictly inside triangle e // 3; ON_EDGE on the edge of
    half-edge e; ON_VERTEX on vertex V[e]; OUTSIDE outside the triangulated region (e is
    the boundary half-edge seen last); WALK_FAILED if the walk gave up (then the caller
    falls back to locate_scan).
    A remembering stochastic walk (xorshift with a fixed seed: deterministic) that
    terminates in any triangulation, Delaunay or not.
    """
    P = M.P
    V = M.V
    TW = M.TW
    t = start // 3
    seed = np.uint32(2463534242)
    prev_t = NONE
    steps = 0
    limit = 4 * n_tri + 64
    while steps < limit:
        steps += 1
        e0 = 3 * t
        seed ^= seed << np.uint32(13)
        seed ^= seed >> np.uint32(17)
        seed ^= seed << np.uint32(5)
        r = np.int64(seed % np.uint32(3))
        moved = False
        back = False
        nzero = 0
        zedge = NONE
        for k in range(3):
            e = e0 + (r + k) % 3
            a = V[e]
            b = V[nxt(e)]
            o = orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], px, py)
            if o < 0.0:
                f = TW[e]
                if f < 0:
                    return e, OUTSIDE
                if f // 3 == prev_t:
                    # already came from there: try the other edges first
                    back = True
                    continue
                prev_t = t
                t = f // 3
                moved = True
                break
            elif o == 0.0:
                nzero += 1
                zedge = e
        if not moved and back:
            # the only negative edge was the one we came from (without one, this
            # second pass would find no negative edge either: skipped)
            for k in range(3):
                e = e0 + k
                a = V[e]
                b = V[nxt(e)]
                if orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], px, py) < 0.0:
                    f = TW[e]
                    if f < 0:
                        return e, OUTSIDE
                    prev_t = t
                    t = f // 3
                    moved = True
                    break
        if not moved:
            return _settle(M, e0, nzero, zedge, px, py)
    return start, WALK_FAILED


@njit(refcount=False)
def locate_scan(M, px, py, n_tri):
    """Brute-force location (fallback); same result codes as locate."""
    P = M.P
    V = M.V
    ALIVE = M.ALIVE
    for t in range(n_tri):
        if ALIVE[t] == 0:
            continue
        e0 = 3 * t
        neg = False
        nzero = 0
        zedge = NONE
        for k in range(3):
            e = e0 + k
            a = V[e]
            b = V[nxt(e)]
            o = orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], px, py)
            if o < 0.0:
                neg = True
                break
            if o == 0.0:
                nzero += 1
                zedge = e
        if neg:
            continue
        return _settle(M, e0, nzero, zedge, px, py)
    return NONE, OUTSIDE


# --------------------------------------------------------------------------- legalise
@njit(refcount=False, inline="always")
def incircle_inline(ax, ay, bx, by, cx, cy, dx, dy):
    """predicates.incircle, the same value, with its first stage
    (_adaptive.incircle_stage_a, the same function) inlined into the caller: most tests
    end there, and the call to the whole predicate is then saved (lawson's flip test;
    tri/thin.py's ear loops; small.small_refine's test before the closing sweep)."""
    det, permanent = incircle_stage_a(ax, ay, bx, by, cx, cy, dx, dy)
    if not (abs(det) <= ICCERRBOUND_A * permanent):
        return det
    return incircle(ax, ay, bx, by, cx, cy, dx, dy)


@njit(refcount=False)
def lawson(M, stack, ns, mode):
    """The one constrained Lawson loop: flip the free edges of stack[:ns] that are not
    locally Delaunay, and what the flips expose, until the stack is empty.

    An edge a -> b of triangle (a, b, c), twin in (b, a, d), flips when it is not
    constrained (C == 0: the only hook that makes it constrained Delaunay) and d lies
    strictly inside the circumcircle of (a, b, c) -- its quadrilateral is then convex,
    given exact predicates.  The stacked entries are, by `mode` (_codes.LAWSON_*):

      LAWSON_AROUND  half-edges opposite a new vertex p (c = p); a flip pushes the two
                     new edges opposite p (a -> d, d -> b).  Each entry is the edge
                     opposite p of a distinct triangle of p's star, so the stack never
                     holds more than deg(p) + 1 entries.
      LAWSON_STAR    half-edges; a flip pushes the four outer edges of the new pair.
      LAWSON_PAIRS   vertex pairs (u, v) stored flat, looked up with find_edge (an edge
                     that no longer exists is skipped); a flip pushes the four outer
                     edges (c, u), (u, d), (d, v), (v, c).

    after a flip of a -> b (t0, t1 reused; see topology.flip)::

              c                 c
            /   \\             / | \\
           a --- b    ==>    a t0| t1 b      t0 = (c, a, d), t1 = (d, b, c)
            \\   /             \\ | /
              d                 d

    Returns (code, ns, flips): OK with ns = 0, or FULL when the stack lacks room for the
    pushes of one more flip -- before the next entry is taken, so stack[:ns] is intact:
    grow the stack (keeping stack[:ns]) and call again with the returned ns; FAILED after
    1e8 steps (an inconsistent mesh).
    """
    P, V, TW, C, VE, ALIVE = M
    flips = 0
    w = 2 if mode == LAWSON_PAIRS else 1
    push = 2 if mode == LAWSON_AROUND else 4
    guard = 0
    while ns > 0:
        if ns + (push - 1) * w > stack.shape[0]:
            return FULL, ns, flips
        guard += 1
        if guard > 100000000:
            return FAILED, ns, flips
        ns -= w
        if mode == LAWSON_PAIRS:
            e = find_edge(M, stack[ns], stack[ns + 1])
            if e < 0:
                continue
        else:
            e = stack[ns]
        f = TW[e]
        if f < 0 or C[e] != 0:
            continue
        a = V[e]
        b = V[nxt(e)]
        c = V[prv(e)]
        d = V[prv(f)]
        if incircle_inline(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1],
                           P[d, 0], P[d, 1]) > 0.0:
            t0 = e // 3
            t1 = f // 3
            flip(V, TW, C, VE, e)
            flips += 1
            if mode == LAWSON_PAIRS:
                stack[ns] = c
                stack[ns + 1] = a
                stack[ns + 2] = a
                stack[ns + 3] = d
                stack[ns + 4] = d
                stack[ns + 5] = b
                stack[ns + 6] = b
                stack[ns + 7] = c
                ns += 8
                continue
            # t0 = (c, a, d): 3*t0 is c -> a, 3*t0 + 1 is a -> d;
            # t1 = (d, b, c): 3*t1 is d -> b, 3*t1 + 1 is b -> c
            stack[ns] = 3 * t0 + 1
            stack[ns + 1] = 3 * t1
            ns += 2
            if mode == LAWSON_STAR:
                stack[ns] = 3 * t0
                stack[ns + 1] = 3 * t1 + 1
                ns += 2
    return OK, ns, flips


@njit(refcount=False)
def legalize_around(M, p, stack, nstack):
    """Lawson flips after inserting vertex p.

    `stack[:nstack]` holds half-edges whose opposite vertex is p.  An edge is flipped when
    it is not constrained and the vertex across it lies strictly inside the circumcircle
    of (a, b, p) (p is the vertex opposite every stacked edge, so the edges at p, Delaunay
    by construction, are never pushed).  The stack never holds more than deg(p) + 1
    entries (see lawson), so a stack of at least n_vertices + 1 entries cannot overflow.
    Returns (code, flips): OK, or FULL if the stack was too small (the mesh is then valid
    but not legal around p: callers size the stack so that this cannot happen and treat
    it as an internal failure).
    """
    code, ns, flips = lawson(M, stack, nstack, LAWSON_AROUND)
    return code, flips


@njit(refcount=False)
def legalize_star(M, p, stack):
    """Start constrained Lawson flips over every edge of the star of p and what they expose.

    `legalize_around` checks only the edges opposite p, which suffices when p lies in the
    triangles it splits.  A rounded midpoint of a constrained or boundary edge that falls
    off the edge's line bends the constraint instead; an edge at p can then be illegal
    (found by fuzzing: tests/regressions/refine_not_cdt_after_stall_scale_1e-11.json).
    The three half-edges of every triangle of the star are stacked and legalised with
    LAWSON_STAR.  Returns (code, ns, flips) as lawson: FULL with ns = 0 when the star
    does not fit the stack (nothing changed: grow it and call again), FULL with ns > 0
    when the flips ran out of room (grow the stack keeping stack[:ns] and continue with
    lawson(..., ns, LAWSON_STAR))."""
    m = star_of(M, p, stack)
    if m == stack.shape[0] or 3 * m > stack.shape[0]:
        return FULL, 0, 0
    # the triangles of the star -> their three half-edges, in place from the end
    for i in range(m - 1, -1, -1):
        t = stack[i]
        stack[3 * i] = 3 * t
        stack[3 * i + 1] = 3 * t + 1
        stack[3 * i + 2] = 3 * t + 2
    return lawson(M, stack, 3 * m, LAWSON_STAR)


@njit(refcount=False)
def insert_point(M, p, e, where, n_tri, stack):
    """Insert vertex p located at (e, where) as returned by locate; return (n_tri, code).

    where IN_TRIANGLE: inside triangle e // 3 (1 -> 3); ON_EDGE: on the edge of e (2 -> 4,
    or 1 -> 2 on a boundary edge).  The caller guarantees room for two more triangles and
    a stack of at least n_vertices + 1 entries (code FAILED otherwise: see
    legalize_around).
    """
    P, V, TW, C, VE, ALIVE = M
    if where == IN_TRIANGLE:
        t = e // 3
        split_triangle(V, TW, C, VE, ALIVE, t, n_tri, n_tri + 1, p)
        stack[0] = 3 * t
        stack[1] = 3 * n_tri
        stack[2] = 3 * (n_tri + 1)
        code, flips = legalize_around(M, p, stack, 3)
        return n_tri + 2, (OK if code == OK else FAILED)
    t0 = e // 3
    f = TW[e]
    split_edge(V, TW, C, VE, ALIVE, e, n_tri, n_tri + 1, p)
    stack[0] = 3 * t0
    stack[1] = 3 * n_tri
    ns = 2
    used = 1
    if f >= 0:
        stack[2] = 3 * (f // 3)
        stack[3] = 3 * (n_tri + 1)
        ns = 4
        used = 2
    code, flips = legalize_around(M, p, stack, ns)
    return n_tri + used, (OK if code == OK else FAILED)


@njit(refcount=False)
def init_bounding(M):
    """The bounding triangle (vertices 0, 1, 2, counter-clockwise) as the whole mesh."""
    V = M.V
    TW = M.TW
    ALIVE = M.ALIVE
    VE = M.VE
    V[0] = 0
    V[1] = 1
    V[2] = 2
    TW[0] = -1
    TW[1] = -1
    TW[2] = -1
    ALIVE[0] = 1
    VE[0] = 0
    VE[1] = 1
    VE[2] = 2
    return 1


@njit
def insert_vertices(M, order, dup, n_tri, start, i0):
    """Insert the vertices order[i0:] (internal ids) one by one, walking from half-edge
    `start` (the vertex inserted last: VE of it).

    A vertex that coincides with an existing one is not inserted: dup[v] receives the
    vertex it duplicates.  A vertex on a constrained edge splits it (both halves keep the
    marker).  Returns (n_tri, code, i, last): OK with i = len(order); FULL when the
    triangle arrays lack room for vertex order[i] (nothing of it was done: grow V, TW, C,
    ALIVE and call again with i0 = i and start = last); FAILED if vertex order[i] lies
    outside the mesh.
    """
    P, V, TW, C, VE, ALIVE = M
    stack = np.empty(P.shape[0] + 16, np.int32)  # the link of p bounds the stack
    last = start
    for i in range(i0, order.shape[0]):
        p = order[i]
        px = P[p, 0]
        py = P[p, 1]
        e, where = locate(M, px, py, last, n_tri)
        if where == WALK_FAILED:
            e, where = locate_scan(M, px, py, n_tri)
        if where == ON_VERTEX:
            dup[p] = V[e]
            continue
        if where != IN_TRIANGLE and where != ON_EDGE:
            return n_tri, FAILED, i, last
        if 3 * (n_tri + 2) > V.shape[0] or n_tri + 2 > ALIVE.shape[0]:
            return n_tri, FULL, i, last
        n_tri, code = insert_point(M, p, e, where, n_tri, stack)
        if code != OK:
            return n_tri, code, i, last
        last = VE[p]
    return n_tri, OK, order.shape[0], last


@njit(refcount=False)
def legalize_all(M, n_tri, stack):
    """Make any triangulation constrained Delaunay: every free interior edge of the alive
    triangles goes on the stack (as LAWSON_STAR half-edges, highest first), then the one
    Lawson loop.  The fallback after refinement; the incremental routines normally
    leave nothing for it to do.  `stack` needs 3 n_tri entries at least.  Returns
    (code, ns, flips) as lawson (FULL: grow the stack keeping stack[:ns], continue with
    lawson(..., ns, LAWSON_STAR))."""
    TW = M.TW
    C = M.C
    ALIVE = M.ALIVE
    ns = 0
    for e in range(3 * n_tri - 1, -1, -1):
        f = TW[e]
        if f < e or C[e] != 0 or ALIVE[e // 3] == 0:
            continue
        if ns >= stack.shape[0]:
            return FULL, 0, 0
        stack[ns] = e
        ns += 1
    return lawson(M, stack, ns, LAWSON_STAR)


@njit(refcount=False)
def count_inverted(M, n_tri):
    """Alive triangles that are not strictly counter-clockwise (exact orient2d).

    Zero in every valid mesh: the drivers check it after the CDT and after refinement,
    so that a mesh broken by an internal failure (for instance inexact predicates on
    coordinates outside their range, which let a flip fold a quadrilateral) is reported
    as an internal error instead of being returned."""
    P = M.P
    V = M.V
    ALIVE = M.ALIVE
    bad = 0
    for t in range(n_tri):
        if ALIVE[t] == 0:
            continue
        a = V[3 * t]
        b = V[3 * t + 1]
        c = V[3 * t + 2]
        if not orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1]) > 0.0:
            bad += 1
    return bad


def build_delaunay(M, order, dup):
    """Delaunay triangulation of the vertices `order` inside the bounding triangle M.P[0:3].

    Returns (n_tri, code, i, last); see insert_vertices.  Plain Python: two calls,
    nothing to compile.
    """
    n_tri = init_bounding(M)
    return insert_vertices(M, order, dup, int(n_tri), 0, 0)
