"""Topological operations on the half-edge arrays: flip, split a triangle, split an edge.

Topology only: no coordinate is read here (the callers decide with predicates).  Each
routine rewrites whole triangles, keeps twins, constraint markers and VE consistent, and
puts the edges opposite the new vertex in slot 0 of their triangles, so the caller can
legalise them (see delaunay.legalize_around).
"""
from .._jit import njit
from .mesh import nxt, prv


@njit(refcount=False)
def _link(TW, e, f):
    TW[e] = f
    if f >= 0:
        TW[f] = e


@njit(refcount=False)
def flip(V, TW, C, VE, e):
    """Flip the edge of half-edge e (which must have a twin and a convex quad).

    before::                          after::

              c                                 c
            /   \\                             / | \\
          p1     n1                          /  |  \\
          /  t0   \\                        /   |   \\
         a ---e--> b                       a t0 | t1 b
         a <--f--- b                        \\   |   /
          \\  t1   /                          \\  |  /
          n2     p2                            \\ | /
            \\   /                               d
              d
    t0 = (a, b, c) becomes (c, a, d); t1 = (b, a, d) becomes (d, b, c).
    The new edge is d -> c (3*t0 + 2) and c -> d (3*t1 + 2).
    """
    f = TW[e]
    t0 = e // 3
    t1 = f // 3
    n1 = nxt(e)
    p1 = prv(e)
    n2 = nxt(f)
    p2 = prv(f)
    a = V[e]
    b = V[n1]
    c = V[p1]
    d = V[p2]
    tp1 = TW[p1]
    tn1 = TW[n1]
    tn2 = TW[n2]
    tp2 = TW[p2]
    cp1 = C[p1]
    cn1 = C[n1]
    cn2 = C[n2]
    cp2 = C[p2]
    e0 = 3 * t0
    e1 = 3 * t1
    # t0 = (c, a, d)
    V[e0] = c
    V[e0 + 1] = a
    V[e0 + 2] = d
    # t1 = (d, b, c)
    V[e1] = d
    V[e1 + 1] = b
    V[e1 + 2] = c
    _link(TW, e0, tp1)
    C[e0] = cp1
    _link(TW, e0 + 1, tn2)
    C[e0 + 1] = cn2
    _link(TW, e1, tp2)
    C[e1] = cp2
    _link(TW, e1 + 1, tn1)
    C[e1 + 1] = cn1
    _link(TW, e0 + 2, e1 + 2)
    C[e0 + 2] = 0
    C[e1 + 2] = 0
    VE[c] = e0
    VE[a] = e0 + 1
    VE[d] = e1
    VE[b] = e1 + 1


@njit(refcount=False)
def split_triangle(V, TW, C, VE, ALIVE, t, t1, t2, p):
    """Insert vertex p inside triangle t, using free slots t1 and t2.

    t = (a, b, c) becomes (a, b, p), t1 = (b, c, p), t2 = (c, a, p)::

                 c
               / | \\
              / t2|t1\\
             /  _ p _ \\
            / _/  t  \\_\\
           a ----------- b
    """
    e = 3 * t
    a = V[e]
    b = V[e + 1]
    c = V[e + 2]
    tb = TW[e + 1]
    tc = TW[e + 2]
    cb = C[e + 1]
    cc = C[e + 2]
    f = 3 * t1
    g = 3 * t2
    V[e + 2] = p
    V[f] = b
    V[f + 1] = c
    V[f + 2] = p
    V[g] = c
    V[g + 1] = a
    V[g + 2] = p
    _link(TW, f, tb)
    C[f] = cb
    _link(TW, g, tc)
    C[g] = cc
    _link(TW, e + 1, f + 2)
    _link(TW, f + 1, g + 2)
    _link(TW, g + 1, e + 2)
    C[e + 1] = 0
    C[e + 2] = 0
    C[f + 1] = 0
    C[f + 2] = 0
    C[g + 1] = 0
    C[g + 2] = 0
    ALIVE[t1] = 1
    ALIVE[t2] = 1
    VE[p] = e + 2
    VE[a] = e
    VE[b] = f
    VE[c] = g


@njit(refcount=False)
def split_edge(V, TW, C, VE, ALIVE, e, t2, t3, p):
    """Insert vertex p on the edge of half-edge e, using free slots t2 (and t3).

    The edge a -> b of t0 = (a, b, c), with twin b -> a in t1 = (b, a, d) if any::

                 c                               c
               /   \\                           / | \\
              /  t0  \\                        / t0| t2\\
             a --e--> b        becomes       a -- p -- b
              \\  t1  /                        \\ t1| t3/
               \\   /                           \\ | /
                 d                               d
    t0 = (c, a, p), t2 = (b, c, p), t1 = (a, d, p), t3 = (d, b, p).  A constrained edge
    stays constrained on both halves with the same marker.  Returns nothing; t3 is
    unused when e has no twin (a boundary edge).
    """
    f = TW[e]
    t0 = e // 3
    n1 = nxt(e)
    p1 = prv(e)
    a = V[e]
    b = V[n1]
    c = V[p1]
    m = C[e]
    tn1 = TW[n1]
    tp1 = TW[p1]
    cn1 = C[n1]
    cp1 = C[p1]
    e0 = 3 * t0
    g2 = 3 * t2
    # t0 = (c, a, p)
    V[e0] = c
    V[e0 + 1] = a
    V[e0 + 2] = p
    # t2 = (b, c, p)
    V[g2] = b
    V[g2 + 1] = c
    V[g2 + 2] = p
    _link(TW, e0, tp1)
    C[e0] = cp1
    _link(TW, g2, tn1)
    C[g2] = cn1
    _link(TW, e0 + 2, g2 + 1)
    C[e0 + 2] = 0
    C[g2 + 1] = 0
    C[e0 + 1] = m
    C[g2 + 2] = m
    ALIVE[t2] = 1
    VE[c] = e0
    VE[a] = e0 + 1
    VE[p] = e0 + 2
    VE[b] = g2
    if f < 0:
        TW[e0 + 1] = -1
        TW[g2 + 2] = -1
        return
    t1 = f // 3
    n2 = nxt(f)
    p2 = prv(f)
    d = V[p2]
    tn2 = TW[n2]
    tp2 = TW[p2]
    cn2 = C[n2]
    cp2 = C[p2]
    e1 = 3 * t1
    g3 = 3 * t3
    # t1 = (a, d, p)
    V[e1] = a
    V[e1 + 1] = d
    V[e1 + 2] = p
    # t3 = (d, b, p)
    V[g3] = d
    V[g3 + 1] = b
    V[g3 + 2] = p
    _link(TW, e1, tn2)
    C[e1] = cn2
    _link(TW, g3, tp2)
    C[g3] = cp2
    _link(TW, e1 + 2, e0 + 1)
    C[e1 + 2] = m
    _link(TW, g3 + 1, g2 + 2)
    C[g3 + 1] = m
    _link(TW, g3 + 2, e1 + 1)
    C[g3 + 2] = 0
    C[e1 + 1] = 0
    ALIVE[t3] = 1
    VE[d] = g3
