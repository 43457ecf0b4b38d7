"""3D-LEPP: the longest-edge propagation path of a tetrahedron and its terminal sets
(Rivara and Levin 1992; the paper's section 9, definitions 3 and 4; DESIGN.md 2b).

Edges are ordered by a strict total order: squared length first, then the larger and
the smaller internal vertex id (``edge_less``), so every comparison is strict and the
path is reproducible.  The only geometry read here is squared edge lengths.

3D-LEPP(t): from t follow every tetrahedron that shares the current tetrahedron's
longest edge e and has a longer longest edge (as e is one of its edges, "not e" means
"longer"); an edge that is the longest edge of every tetrahedron around it is a
*terminal edge* and the tetrahedra around it a *terminal-tetrahedra-set*.  The path has
in general several terminal sets; ``lepp_terminal`` returns the greatest terminal edge.
Only tetrahedra marked inside (IN[u] == 1) are followed and counted around an edge, so
an edge on the boundary is terminal when it is the longest edge of the inside
tetrahedra around it (the paper's boundary treatment then splits the boundary there).

The edge ring around edge (a, b) of tetrahedron t::

         d                  from t = (a, b, c, d): cross the face (a, b, d)
        /|\\                 (opposite c) into u = (a, b, d, e), then the face of
       / | \\                u opposite d, and so on until back at t: the ring of
      a--+--b  ...          a closed mesh (the infinite vertex closes the hull)
       \\ | /
        \\|/
         c
"""
from .._jit import njit


@njit(refcount=False, inline="always")
def edge_less(l1, a1, b1, l2, a2, b2):
    """Edge (a1, b1) of squared length l1 before edge (a2, b2): by length, then by the
    larger vertex id, then by the smaller (the sorted vertex ids)."""
    if l1 != l2:
        return l1 < l2
    h1 = max(a1, b1)
    h2 = max(a2, b2)
    if h1 != h2:
        return h1 < h2
    return min(a1, b1) < min(a2, b2)


@njit(refcount=False, inline="always")
def len2(P, a, b):
    """Squared length of edge (a, b)."""
    x = P[a, 0] - P[b, 0]
    y = P[a, 1] - P[b, 1]
    z = P[a, 2] - P[b, 2]
    return x * x + y * y + z * z


@njit(refcount=False)
def longest_edge(P, T, t):
    """The longest edge (a, b, squared length) of finite tetrahedron t, a < b."""
    b0 = 4 * t
    ba = -1
    bb = -1
    bl = -1.0
    for i in range(3):
        for j in range(i + 1, 4):
            u = T[b0 + i]
            v = T[b0 + j]
            ln = len2(P, u, v)
            if ba < 0 or edge_less(bl, ba, bb, ln, u, v):
                ba = u
                bb = v
                bl = ln
    return min(ba, bb), max(ba, bb), bl


@njit(refcount=False)
def edge_ring(T, NB, t, a, b, RING):
    """The tetrahedra around edge (a, b) of tetrahedron t, in rotation order from t, into
    RING; returns their number, or -1 if RING is too small or the edge is not in t."""
    base = 4 * t
    ia = -1
    ib = -1
    for k in range(4):
        if T[base + k] == a:
            ia = k
        elif T[base + k] == b:
            ib = k
    if ia < 0 or ib < 0:
        return -1
    # c: the vertex whose opposite face we cross next; d: the other one
    kc = -1
    for k in range(4):
        if k != ia and k != ib:
            kc = k
            break
    cur = t
    c = T[base + kc]
    n = 0
    cap = RING.shape[0]
    while True:
        if n == cap:
            return -1
        RING[n] = cur
        n += 1
        cb = 4 * cur
        kk = -1
        for k in range(4):
            if T[cb + k] == c:
                kk = k
                break
        if kk < 0:
            return -1
        # the vertex of cur other than a, b, c becomes the next c
        d = -1
        for k in range(4):
            v = T[cb + k]
            if v != a and v != b and v != c:
                d = v
        nxt = NB[cb + kk] >> 2
        c = d
        cur = nxt
        if cur == t:
            return n


@njit(refcount=False, inline="always")
def ring_face(T, NB, RING, n, i, a, b):
    """The face (index 4t + k) of RING[i] shared with the next tetrahedron of the ring
    RING[:n] of edge (a, b) (edge_ring): going once round the ring visits each face
    around the edge once.  -1 if there is none (not a ring of that edge)."""
    t = RING[i]
    bt = 4 * t
    w = RING[(i + 1) % n]
    for k in range(4):
        x = T[bt + k]
        if x == a or x == b:
            continue
        if (NB[bt + k] >> 2) == w:
            return bt + k
    return -1


@njit(refcount=False)
def lepp_terminal(P, T, NB, IN, VIS, stamp, STK, RING, t0):
    """The greatest terminal edge of 3D-LEPP(t0) among inside tetrahedra.

    VIS (int32, per slot) holds visit stamps (`stamp` must be new: the caller counts);
    STK and RING (int32) are work arrays.  Returns (a, b, t, n_sets, visited, code):
    the terminal edge (a < b), a tetrahedron around it, the number of terminal sets
    found, the tetrahedra visited, code 0 (OK) or 1 (a work array was too small: the
    result is the best edge found so far, still terminal, or a = -1 if none).
    """
    top = 0
    STK[top] = t0
    top += 1
    VIS[t0] = stamp
    ba = -1
    bb = -1
    bl = -1.0
    bt = -1
    nsets = 0
    visited = 0
    code = 0
    while top > 0:
        top -= 1
        t = STK[top]
        visited += 1
        a, b, l = longest_edge(P, T, t)
        n = edge_ring(T, NB, t, a, b, RING)
        if n < 0:
            code = 1
            continue
        terminal = True
        for i in range(n):
            u = RING[i]
            if IN[u] == 0:
                continue
            a2, b2, l2 = longest_edge(P, T, u)
            if a2 == a and b2 == b:
                continue
            terminal = False
            if VIS[u] != stamp:
                VIS[u] = stamp
                if top < STK.shape[0]:
                    STK[top] = u
                    top += 1
                else:
                    code = 1
        if terminal:
            nsets += 1
            if ba < 0 or edge_less(bl, ba, bb, l, a, b):
                ba = a
                bb = b
                bl = l
                bt = t
    return ba, bb, bt, nsets, visited, code
