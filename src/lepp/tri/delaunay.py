"""Incremental Delaunay insertion: spatial sort, walking point location, Lawson legalisation.

All orientation and in-circle decisions go through the exact adaptive predicates.
Kernels return result codes (lepp._codes) and never raise.
"""
import numpy as np

from .._jit import njit
from .._codes import NONE, OK, DUPLICATE, FAILED, FULL
from ..predicates import orient2d, incircle
from .mesh import nxt, prv, star_of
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
def _settle(P, V, e0, nzero, zedge, px, py):
    """Where (px, py) is in the triangle of e0, given that no edge has it strictly on the
    right and `nzero` edges (the last one `zedge`) have it on their line."""
    if nzero == 0:
        return e0, 0
    if nzero == 1:
        return zedge, 1
    # two zero edges: on the vertex they share
    for k in range(3):
        e = e0 + k
        a = V[e]
        if P[a, 0] == px and P[a, 1] == py:
            return e, 2
    return zedge, 1


@njit(refcount=False)
def locate(P, V, TW, ALIVE, px, py, start, n_tri):
    """Walk from half-edge `start` to the triangle containing (px, py).

    Returns (e, code): code 0 strictly inside triangle e // 3; 1 on the edge of half-edge e;
    2 on vertex V[e]; -1 outside the triangulated region (e is the boundary half-edge
    seen last); -2 if the walk failed (then the caller falls back to a scan).
    A remembering stochastic walk (xorshift with a fixed seed: deterministic) that
    terminates in any triangulation, Delaunay or not.
    """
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
                    return e, -1
                if f // 3 == prev_t:
                    # already came from there: try the other edges first
                    continue
                prev_t = t
                t = f // 3
                moved = True
                break
            elif o == 0.0:
                nzero += 1
                zedge = e
        if not moved:
            # maybe the only negative edge was the one we came from
            for k in range(3):
                e = e0 + k
                a = V[e]
                b = V[nxt(e)]
                if orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], px, py) < 0.0:
                    f = TW[e]
                    if f < 0:
                        return e, -1
                    prev_t = t
                    t = f // 3
                    moved = True
                    break
        if not moved:
            return _settle(P, V, e0, nzero, zedge, px, py)
    return start, -2


@njit(refcount=False)
def locate_scan(P, V, ALIVE, px, py, n_tri):
    """Brute-force location (fallback); same result codes as locate."""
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
        return _settle(P, V, e0, nzero, zedge, px, py)
    return NONE, -1


# --------------------------------------------------------------------------- legalise
@njit(refcount=False)
def _lawson(P, V, TW, C, VE, stack, ns, outer4):
    """Constrained Lawson flips over the half-edges stack[:ns]: a free edge whose
    opposite vertex d lies strictly inside the circumcircle of its triangle (a, b, c)
    flips (its quadrilateral is then convex).  After a flip the outer edges of the new
    pair are pushed: those opposite c (a -> d, d -> b), and with `outer4` also c -> a
    and b -> c.  Returns the number of flips, or -1 if the stack overflowed."""
    flips = 0
    while ns > 0:
        ns -= 1
        e = stack[ns]
        f = TW[e]
        if f < 0 or C[e] != 0:
            continue
        a = V[e]
        b = V[nxt(e)]
        c = V[prv(e)]
        d = V[prv(f)]
        if incircle(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1],
                    P[d, 0], P[d, 1]) > 0.0:
            t0 = e // 3
            t1 = f // 3
            flip(V, TW, C, VE, e)
            flips += 1
            # t0 = (c, a, d): 3*t0 is c -> a, 3*t0 + 1 is a -> d;
            # t1 = (d, b, c): 3*t1 is d -> b, 3*t1 + 1 is b -> c
            if ns + (4 if outer4 else 2) > stack.shape[0]:
                return -1
            stack[ns] = 3 * t0 + 1
            stack[ns + 1] = 3 * t1
            ns += 2
            if outer4:
                stack[ns] = 3 * t0
                stack[ns + 1] = 3 * t1 + 1
                ns += 2
    return flips


@njit(refcount=False)
def legalize_around(P, V, TW, C, VE, p, stack, nstack):
    """Lawson flips after inserting vertex p.

    `stack[:nstack]` holds half-edges whose opposite vertex is p.  An edge is flipped when
    it is not constrained and the vertex across it lies strictly inside the circumcircle
    of (a, b, p): the one legalisation routine for Delaunay and constrained Delaunay, the
    constraint marker being its only hook (p is the vertex opposite every stacked edge,
    so the edges at p, Delaunay by construction, are never pushed).  Returns the number
    of flips, or -1 if the stack overflowed.
    """
    return _lawson(P, V, TW, C, VE, stack, nstack, False)


@njit(refcount=False)
def legalize_star(P, V, TW, C, VE, p, stack):
    """Constrained Lawson flips over every edge of the star of p and what they expose.

    `legalize_around` checks only the edges opposite p, which suffices when p lies in the
    triangles it splits.  A rounded midpoint of a constrained or boundary edge that falls
    off the edge's line bends the constraint instead; an edge at p can then be illegal
    (found by fuzzing: tests/regressions/refine_not_cdt_after_stall_scale_1e-11.json).
    Here every free edge with an opposite vertex strictly inside its circumcircle flips (its
    quadrilateral is then convex), and the four outer edges are checked again.  Returns
    the number of flips, or -1 if the stack overflowed."""
    m = star_of(V, TW, VE, p, stack)
    if m == stack.shape[0] or 3 * m > stack.shape[0]:
        return -1
    # the triangles of the star -> their three half-edges, in place from the end
    for i in range(m - 1, -1, -1):
        t = stack[i]
        stack[3 * i] = 3 * t
        stack[3 * i + 1] = 3 * t + 1
        stack[3 * i + 2] = 3 * t + 2
    return _lawson(P, V, TW, C, VE, stack, 3 * m, True)


@njit(refcount=False)
def insert_point(P, V, TW, C, VE, ALIVE, p, e, where, n_tri, stack):
    """Insert vertex p located at (e, where) as returned by locate; return new n_tri.

    where 0: inside triangle e // 3 (1 -> 3); where 1: on the edge of e (2 -> 4, or 1 -> 2
    on a boundary edge).  The caller guarantees room for two more triangles.
    """
    if where == 0:
        t = e // 3
        split_triangle(V, TW, C, VE, ALIVE, t, n_tri, n_tri + 1, p)
        stack[0] = 3 * t
        stack[1] = 3 * n_tri
        stack[2] = 3 * (n_tri + 1)
        legalize_around(P, V, TW, C, VE, p, stack, 3)
        return n_tri + 2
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
    legalize_around(P, V, TW, C, VE, p, stack, ns)
    return n_tri + used


@njit(refcount=False)
def init_bounding(V, TW, ALIVE, VE):
    """The bounding triangle (vertices 0, 1, 2, counter-clockwise) as the whole mesh."""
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
def insert_vertices(P, V, TW, C, VE, ALIVE, order, dup, n_tri, start):
    """Insert the vertices `order` (internal ids) one by one, walking from `start`.

    A vertex that coincides with an existing one is not inserted: dup[v] receives the
    vertex it duplicates.  A vertex on a constrained edge splits it (both halves keep the
    marker).  Returns (n_tri, code); FAILED if a vertex lies outside the mesh.
    """
    stack = np.empty(P.shape[0] + 16, np.int32)  # the link of p bounds the stack
    last = start
    for i in range(order.shape[0]):
        p = order[i]
        px = P[p, 0]
        py = P[p, 1]
        e, where = locate(P, V, TW, ALIVE, px, py, last, n_tri)
        if where == -2:
            e, where = locate_scan(P, V, ALIVE, px, py, n_tri)
        if where == 2:
            dup[p] = V[e]
            continue
        if where < 0:
            return n_tri, FAILED
        if 3 * (n_tri + 2) > V.shape[0]:
            return n_tri, FULL
        n_tri = insert_point(P, V, TW, C, VE, ALIVE, p, e, where, n_tri, stack)
        last = VE[p]
    return n_tri, OK


def build_delaunay(P, V, TW, C, VE, ALIVE, order, dup):
    """Delaunay triangulation of the vertices `order` inside the bounding triangle P[0:3].

    Returns (n_tri, code); see insert_vertices.  Plain Python: two calls, nothing to
    compile.
    """
    n_tri = init_bounding(V, TW, ALIVE, VE)
    return insert_vertices(P, V, TW, C, VE, ALIVE, order, dup, int(n_tri), 0)
