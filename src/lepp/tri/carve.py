"""Carving: exterior and hole removal by flooding across free edges, regions, and the
final compaction of the alive triangles into output arrays."""
import numpy as np

from .._jit import njit
from .._codes import NONE, HULL
from ..predicates import orient2d
from .mesh import nxt, turn_ccw, turn_cw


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
def edge_toward(M, a, b):
    """The half-edge leaving a along the ray a -> b (first piece of segment a-b), or NONE."""
    P = M.P
    V = M.V
    start = M.VE[a]
    if start < 0:
        return NONE
    e = start
    guard = 0
    while guard < V.shape[0]:
        guard += 1
        if _on_ray(P, a, b, V[nxt(e)]):
            return e
        e = turn_ccw(M.TW, e)
        if e < 0:
            break
        if e == start:
            return NONE
    # boundary reached: go clockwise
    e = start
    guard = 0
    while guard < V.shape[0]:
        guard += 1
        e = turn_cw(M.TW, e)
        if e < 0:
            return NONE
        if e == start:
            return NONE
        if _on_ray(P, a, b, V[nxt(e)]):
            return e
    return NONE
