"""Array state of the 2D engine and the half-edge index algebra.

The triangulation lives in flat arrays (delaunator-style half-edges)::

    triangle t owns half-edges 3t, 3t+1, 3t+2 (counter-clockwise)

                  V[3t+2]
                   /  ^
          3t+2    /    \\   3t+1
                 v      \\
            V[3t] -----> V[3t+1]
                   3t

    V[e]   int32  start vertex of half-edge e; e runs V[e] -> V[nxt(e)]
    TW[e]  int32  twin: the opposite half-edge in the neighbouring triangle, or NONE (-1)
    C[e]   int32  constraint: 0 free; > 0 on input segment C[e]-1; HULL (-2) a convex-hull
                  edge constrained only to build the triangulation (not an input segment)
    VE[v]  int32  some half-edge that starts at vertex v (NONE while v is not in the mesh)
    P[v]   float64 (., 2) coordinates
    ALIVE[t] uint8 1 while triangle t belongs to the mesh

The vertex opposite half-edge e is V[prv(e)].  Both half-edges of an edge carry the same C.
Internally vertices 0, 1, 2 are the corners of a bounding triangle; input vertex i is 3 + i.
Only this module and topology.py know the slot layout; geometry enters through predicates.
"""
import numpy as np

from .._jit import njit
from .._codes import NONE, HULL, SUPER  # noqa: F401  (HULL, SUPER: named here for the layout)
from .state import Mesh


@njit(refcount=False)
def nxt(e):
    """The next half-edge of e's triangle (counter-clockwise)."""
    return e - 2 if e % 3 == 2 else e + 1


@njit(refcount=False)
def prv(e):
    """The previous half-edge of e's triangle."""
    return e + 2 if e % 3 == 0 else e - 1


@njit(refcount=False, inline="always")
def turn_ccw(TW, e):
    r"""The one rotation around a vertex, counter-clockwise: the half-edge leaving V[e]
    next after e (the twin of the edge entering V[e] in e's triangle), or NONE at a
    boundary.  ``turn_cw`` is its inverse.  Every walk around a vertex steps with these
    two: find_edge and star_of here (and through them the Lawson loop's vertex pairs,
    legalize_star and the refinement's queue step), recover.wedge_toward (and through it
    the walks of crossings.vertices_on_segments), carve.edge_toward and
    criteria.wedge_angle::

                 \  turn_ccw(e) = TW[prv(e)]
                  \
            prv(e) ^   triangle of e
                    \
                     v ---- e ----> V[nxt(e)]
                    /
           TW[e]   / turn_cw(e) = nxt(TW[e])
    """
    return TW[prv(e)]


@njit(refcount=False, inline="always")
def turn_cw(TW, e):
    """The half-edge leaving V[e] next after e clockwise (nxt of its twin), or NONE."""
    f = TW[e]
    return NONE if f < 0 else nxt(f)


@njit(refcount=False)
def find_edge(M, u, v):
    """Half-edge u -> v, or NONE.  Rotates around u (both ways past boundaries)."""
    V = M.V
    TW = M.TW
    start = M.VE[u]
    if start < 0:
        return NONE
    e = start
    while True:
        if V[nxt(e)] == v:
            return e
        e = turn_ccw(TW, e)
        if e < 0:
            break
        if e == start:
            return NONE
    # hit a boundary: rotate clockwise from start
    e = start
    while True:
        e = turn_cw(TW, e)
        if e < 0:
            return NONE
        if V[nxt(e)] == v:
            return e
        if e == start:
            return NONE


def new_state(n_vertices_cap, n_triangles_cap):
    """Allocate an empty Mesh (tri/state.py; the Python driver owns capacity)."""
    ne = 3 * n_triangles_cap
    V = np.full(ne, NONE, np.int32)
    TW = np.full(ne, NONE, np.int32)
    C = np.zeros(ne, np.int32)
    ALIVE = np.zeros(n_triangles_cap, np.uint8)
    VE = np.full(n_vertices_cap, NONE, np.int32)
    P = np.zeros((n_vertices_cap, 2), np.float64)
    return Mesh(P, V, TW, C, VE, ALIVE)


def grow(arr, new_len, fill):
    out = np.empty((new_len,) + arr.shape[1:], arr.dtype)
    out[: len(arr)] = arr
    out[len(arr):] = fill
    return out


@njit(refcount=False)
def star_of(M, p, out):
    """Triangles around vertex p into `out` (at most its length); returns their count.
    Order: counter-clockwise from VE[p], then (past a boundary) clockwise from it."""
    TW = M.TW
    start = M.VE[p]
    e = start
    n = 0
    boundary = False
    while True:
        if n < out.shape[0]:
            out[n] = e // 3
        n += 1
        e = turn_ccw(TW, e)
        if e < 0:
            boundary = True
            break
        if e == start:
            break
    if boundary:
        e = start
        while True:
            e = turn_cw(TW, e)
            if e < 0:
                break
            if n < out.shape[0]:
                out[n] = e // 3
            n += 1
    return min(n, out.shape[0])
