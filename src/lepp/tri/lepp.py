"""LEPP search, terminal edges, the boundary treatment and the point rules (paper sec. 2-5).

Lengths are compared as squared lengths; ties are broken by the sorted vertex ids of the
edges, so every comparison is strict and the path is finite and reproducible.
"""
import math

from .._jit import njit
from ..predicates import orient2d
from .placement import offcenter_point, encroached_near, longest_half_edge
from .criteria import (protected, circumcentre_walk, circumcentre, encroaches_protected,
                       KEEP_NONE, WALK_INSIDE, WALK_ON_EDGE, WALK_SPLIT, WALK_BLOCKED)
from .mesh import nxt, prv


@njit(refcount=False, inline="always")
def _len2(P, a, b):
    dx = P[b, 0] - P[a, 0]
    dy = P[b, 1] - P[a, 1]
    return dx * dx + dy * dy


@njit(refcount=False, inline="always")
def _longer(l1, a1, b1, l2, a2, b2):
    """Edge 1 strictly longer than edge 2 in the fixed total order (length, ids)."""
    if l1 != l2:
        return l1 > l2
    lo1 = min(a1, b1)
    hi1 = max(a1, b1)
    lo2 = min(a2, b2)
    hi2 = max(a2, b2)
    if lo1 != lo2:
        return lo1 > lo2
    return hi1 > hi2


@njit(refcount=False, inline="always")
def _extreme_edge(M, t, longest):
    """Half-edge of the longest (or shortest) edge of triangle t in the total order."""
    P = M.P
    V = M.V
    e = 3 * t
    best = e
    ba = V[e]
    bb = V[e + 1]
    bl = _len2(P, ba, bb)
    for k in range(1, 3):
        f = e + k
        u = V[f]
        w = V[nxt(f)]
        lf = _len2(P, u, w)
        if (_longer(lf, u, w, bl, ba, bb) if longest else _longer(bl, ba, bb, lf, u, w)):
            best = f
            bl = lf
            ba = u
            bb = w
    return best


@njit(refcount=False, inline="always")
def longest_edge(M, t):
    """Half-edge of the longest edge of triangle t (total order)."""
    return _extreme_edge(M, t, True)


@njit(refcount=False, inline="always")
def shortest_edge(M, t):
    """Half-edge of the shortest edge of triangle t (total order)."""
    return _extreme_edge(M, t, False)


@njit(refcount=False)
def lepp_terminal(M, t):
    """Follow LEPP(t).  Returns (t_star, e_term, pair, around):

    e_term is the longest half-edge of t_star; pair is True for a terminal pair (e_term
    shared as the longest edge of both triangles), False for a terminal boundary triangle
    (its longest edge is constrained or on the boundary).  `around` is True when the path
    has more than one triangle and every one of them has the vertex of t's smallest angle
    (the path circles that vertex).
    """
    V = M.V
    TW = M.TW
    C = M.C
    s = shortest_edge(M, t)
    apex = V[prv(s)]
    around = True
    steps = 0
    cur = t
    guard = 0
    e = longest_edge(M, cur)
    while True:
        guard += 1
        f = TW[e]
        if C[e] != 0 or f < 0 or guard > V.shape[0]:
            return cur, e, False, around and steps > 0
        nb = f // 3
        if V[3 * nb] != apex and V[3 * nb + 1] != apex and V[3 * nb + 2] != apex:
            around = False
        steps += 1
        g = longest_edge(M, nb)
        if g == f:
            return nb, f, True, around and steps > 1
        cur = nb
        e = g              # the longest edge of the next triangle: found already


@njit(refcount=False)
def _max_angle_cos_ok(P, a, b, c):
    """True when every angle of (a, b, c) is <= 120 degrees (cos >= -1/2)."""
    for k in range(3):
        if k == 0:
            o, u, w = a, b, c
        elif k == 1:
            o, u, w = b, c, a
        else:
            o, u, w = c, a, b
        ux = P[u, 0] - P[o, 0]
        uy = P[u, 1] - P[o, 1]
        wx = P[w, 0] - P[o, 0]
        wy = P[w, 1] - P[o, 1]
        dot = ux * wx + uy * wy
        if dot < 0.0 and 4.0 * dot * dot > (ux * ux + uy * uy) * (wx * wx + wy * wy):
            return False
    return True


@njit(refcount=False)
def split_position(P, APEX, a, b):
    """Where to split edge a-b: its midpoint, or a concentric-shell point when exactly one
    end is the apex of a small input angle (power-of-two distance from the apex, as
    Ruppert's and Shewchuk's refinement do, so refinement near the apex cannot cascade)."""
    ax = P[a, 0]
    ay = P[a, 1]
    bx = P[b, 0]
    by = P[b, 1]
    if (APEX[a] != 0) == (APEX[b] != 0):
        return 0.5 * (ax + bx), 0.5 * (ay + by)
    if APEX[b] != 0:
        ax, ay, bx, by = bx, by, ax, ay
    d = math.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
    s = 2.0 ** round(math.log2(0.5 * d))
    r = s / d
    if r <= 0.25 or r >= 0.75:
        r = 0.5
    return ax + r * (bx - ax), ay + r * (by - ay)


@njit(refcount=False)
def keep_fallback(M, APEX, t, keep):
    """The point for target t where its LEPP point would split a protected segment
    (split_segments; criteria.protected): Delaunay refinement's point, t's circumcentre O
    (criteria.circumcentre_walk from t's centroid).  O inside the domain: inserted, unless
    it encroaches a splittable constrained edge near it (then that edge is split, as
    Ruppert's algorithm does); the walk meets a splittable constrained edge first: that
    edge is split; a protected one, or O encroaches a protected edge: t is exempt by its
    shape (criteria.fixed_by_segment), so it is a target only by its area, and its
    centroid is inserted.  Returns (mode, e, px, py)
    as choose_point, mode -1 when there is no point (degenerate t)."""
    P = M.P
    V = M.V
    TW = M.TW
    code, h, ox, oy = circumcentre_walk(M, t, keep)
    if code == WALK_INSIDE or code == WALK_ON_EDGE:
        enc = encroached_near(M, h // 3, ox, oy, keep, False)
        if enc < 0 and code == WALK_ON_EDGE and TW[h] >= 0:
            enc = encroached_near(M, TW[h] // 3, ox, oy, keep, False)
        if enc >= 0:
            px, py = split_position(P, APEX, V[enc], V[nxt(enc)])
            return 0, enc, px, py
        if not encroaches_protected(M, h, code == WALK_ON_EDGE, ox, oy, keep):
            if code == WALK_ON_EDGE:
                return 0, h, ox, oy
            return 1, longest_half_edge(P, V, h // 3), ox, oy
    elif code == WALK_SPLIT:
        px, py = split_position(P, APEX, V[h], V[nxt(h)])
        return 0, h, px, py
    elif code != WALK_BLOCKED:
        return -1, -1, 0.0, 0.0   # degenerate: no circumcentre, or G not inside t
    # O is behind a protected edge or encroaches one: t is exempt by its shape
    # (criteria.fixed_by_segment), a target by its area only: its centroid
    a = V[3 * t]
    b = V[3 * t + 1]
    c = V[3 * t + 2]
    ox, oy, gx, gy, ok = circumcentre(P, a, b, c)
    return 1, longest_half_edge(P, V, t), gx, gy


@njit(refcount=False)
def choose_point(M, APEX, t, centroid, keep):
    """The point the Backward-LE-Delaunay improvement of t inserts next.

    Returns (mode, e, px, py): mode 0 splits the edge of half-edge e at (px, py); mode 1
    inserts (px, py) strictly inside triangle e // 3; mode -1: no point (a degenerate
    target under split_segments, given up).

    Protected segments (`keep`, criteria.protected: split_segments "interior" or
    "none") are never split: the boundary treatment skips them, a point that encroaches
    one is not inserted (as Triangle's -Y rejects it: it would make a sliver against a
    segment that may not be split), and where the terminal edge itself is protected or
    the point encroaches a protected edge, the point is keep_fallback's (t's
    circumcentre).  With keep 0 (the default "all") nothing changes.

    Boundary treatment (paper sec. 4): if t* has a constrained edge l that is not its
    shortest edge, split l; else split the longest edge of t*, unless its midpoint
    encroaches a constrained edge of the terminal triangles (then that edge is split).
    With `centroid` -- and, for the midpoint rule, when the path only circles the vertex
    of t's smallest angle -- a terminal pair whose quadrilateral is convex and whose
    triangles have no angle above 120 degrees gets the centroid of its four vertices
    instead (if it lies strictly inside the pair).

    `centroid` is the point rule code: 0 midpoint, 1 centroid, 2 + theta the off-centre
    rule with corner bound theta in radians (tri/placement.py; falls back to this rule).
    """
    P = M.P
    V = M.V
    TW = M.TW
    C = M.C
    if centroid >= 2.0:
        mode, h, px, py = offcenter_point(M, t, centroid - 2.0, keep)
        if mode == 2:
            px, py = split_position(P, APEX, V[h], V[nxt(h)])
            return 0, h, px, py
        if mode >= 0:
            return mode, h, px, py
    ts, e, pair, around = lepp_terminal(M, t)
    # boundary treatment on t*
    short = shortest_edge(M, ts)
    best = -1
    bl = -1.0
    for k in range(3):
        g = 3 * ts + k
        if C[g] != 0 and g != short and not protected(M, g, keep):
            lg = _len2(P, V[g], V[nxt(g)])
            if lg > bl:
                bl = lg
                best = g
    if best >= 0:
        px, py = split_position(P, APEX, V[best], V[nxt(best)])
        return 0, best, px, py
    # an interior point must not encroach a constrained edge of the terminal triangles
    # (lie inside its diametral circle): split that edge instead, which keeps interior
    # points away from the boundary (otherwise boundary splits can cascade).
    if keep != KEEP_NONE and not pair and protected(M, e, keep):
        return keep_fallback(M, APEX, t, keep)
    px, py = split_position(P, APEX, V[e], V[nxt(e)])
    enc = _encroached(M, e, px, py, keep)
    if enc >= 0:
        qx, qy = split_position(P, APEX, V[enc], V[nxt(enc)])
        return 0, enc, qx, qy
    # A path that only circles the vertex of t's smallest angle ends on one of its
    # spokes, whose midpoint keeps every angle at that vertex: the midpoint rule then
    # rebuilds the same bad star at half the scale, forever.  There the centroid of the
    # terminal pair is used instead (a safeguard of the midpoint rule).
    if pair and (centroid != 0.0 or around):
        f = TW[e]
        a = V[e]
        b = V[nxt(e)]
        c = V[prv(e)]
        d = V[prv(f)]
        if _max_angle_cos_ok(P, a, b, c) and _max_angle_cos_ok(P, b, a, d):
            o1 = orient2d(P[c, 0], P[c, 1], P[d, 0], P[d, 1], P[a, 0], P[a, 1])
            o2 = orient2d(P[c, 0], P[c, 1], P[d, 0], P[d, 1], P[b, 0], P[b, 1])
            if (o1 > 0.0 and o2 < 0.0) or (o1 < 0.0 and o2 > 0.0):
                px = 0.25 * (P[a, 0] + P[b, 0] + P[c, 0] + P[d, 0])
                py = 0.25 * (P[a, 1] + P[b, 1] + P[c, 1] + P[d, 1])
                # which triangle of the pair holds it, strictly?
                s = orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], px, py)
                if s > 0.0:
                    tt = e
                    u, w, z = a, b, c
                elif s < 0.0:
                    tt = f
                    u, w, z = b, a, d
                else:
                    return 0, e, px, py
                if orient2d(P[w, 0], P[w, 1], P[z, 0], P[z, 1], px, py) > 0.0 and \
                        orient2d(P[z, 0], P[z, 1], P[u, 0], P[u, 1], px, py) > 0.0:
                    if keep != KEEP_NONE and encroaches_protected(M, tt, False, px, py, keep):
                        return keep_fallback(M, APEX, t, keep)
                    return 1, tt, px, py
    if keep != KEEP_NONE and C[e] == 0 and TW[e] >= 0 and \
            encroaches_protected(M, e, True, px, py, keep):
        return keep_fallback(M, APEX, t, keep)
    return 0, e, px, py


@njit(refcount=False)
def _encroached(M, e, px, py, keep):
    """The longest constrained edge of the triangles of e and of its twin whose diametral
    circle holds (px, py) strictly, or -1 (protected edges are not candidates)."""
    P = M.P
    V = M.V
    C = M.C
    best = -1
    bl = -1.0
    f = M.TW[e]
    for side in range(2):
        h = e if side == 0 else f
        if h < 0:
            continue
        t = h // 3
        for k in range(3):
            g = 3 * t + k
            if C[g] == 0 or protected(M, g, keep):
                continue
            u = V[g]
            w = V[nxt(g)]
            dot = (P[u, 0] - px) * (P[w, 0] - px) + (P[u, 1] - py) * (P[w, 1] - py)
            if dot < 0.0:
                lg = _len2(P, u, w)
                if lg > bl:
                    bl = lg
                    best = g
    return best
