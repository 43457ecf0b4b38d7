"""Cleanup after refinement: remove Steiner vertices whose removal keeps every criterion.

The paper's point rule (the midpoint of the terminal edge) leaves more vertices than the
criteria need, mostly near short boundary segments.  ``thin`` takes the refined mesh and
tries, vertex by vertex, to remove a Steiner vertex v (input vertices, hole-ring and
crossing vertices -- everything that existed before refinement, ids below ``n_v0`` --
are never touched):

- **interior** v (no constrained edge at v): the triangles around v form a polygon, the
  link of v (star-shaped from v, at most MAX_DEG vertices); it is retriangulated by its
  constrained Delaunay triangulation;
- **segment** v: exactly two constrained (or boundary) edges v-a, v-b at v, both on the
  same input segment (the same marker C > 0: the two pieces were split from one segment
  by refinement, so the merged edge a-b is a piece of that segment again), or exactly
  collinear (orient2d(a, v, b) == 0) on a convex-hull boundary (C = 0); the two pieces
  merge into one constrained edge a-b and each side of it (one on the boundary) is
  retriangulated as a polygon closed by a-b::

        interior v                      segment v (two sides; a boundary v: one)

          w3 ---- w2                      w2 ------- w1
          / \\    / \\                      | \\       / |
        w4 - v -- w1     ==>  CDT of      |   \\   /   |      ==>  a ======== b
          \\ /    \\ /       w0..w5        a ==== v ==== b           + CDT of each side
          w5 ---- w0                      |   /   \\   |
                                          u1 ------- u2

**Retriangulation** of a polygon q_0..q_{m-1} (counter-clockwise) by Delaunay ears:
repeatedly cut an ear (q_{i-1}, q_i, q_{i+1}) that is strictly convex (exact orient2d)
and whose circumcircle holds no other vertex of the polygon inside or on it (exact
incircle; on it: see ``_outer_delaunay``).  Such an ear holds no other vertex, so its diagonal lies inside the polygon,
and its diagonal is locally Delaunay; every triangle of the hole's constrained Delaunay
triangulation passes the test, so for the hole of a vertex of a constrained Delaunay
triangulation without four cocircular vertices an ear always exists (with them the
vertex stays: see ``_outer_delaunay``).  A quick necessary test (``_hopeless``) rejects
an ear that the criteria reject for sure before anything is written.  O(m^3) predicates, m <= MAX_DEG + 1.
Before the ear search, a cheaper necessary test without exact predicates
(``_cannot_clear``, O(m^2) float tests, the shortest polygon edge first): every
triangulation has a triangle on each polygon edge, so if some edge has no apex among the
polygon's vertices that could pass ``_hopeless`` (with a margin for rounding), the ear
search would fail and is skipped.  Most tries fail there (on rings and footprints at 30
degrees: all the interior vertices that stay), so the ear search runs mostly for
vertices that go; the result is the same, tests/test_thin.py checks it.  Then the
edges of the hole's polygon are tested against the vertices across them (a free edge
must stay locally Delaunay); if one fails, or no ear is found, v stays.  When every free
edge of the new triangles is locally Delaunay and every other edge is untouched, the mesh
is constrained Delaunay again (every free edge locally Delaunay): no flip is needed.

**Criteria.**  The new triangles are written into the slots of the old ones (the
remaining one or two slots die: ``ALIVE = 0``, as carving leaves dead slots; the output
compaction skips them), each with the smallest area bound ``AMAX`` of the old triangles
of its side, and judged by the engine's own ``criteria.badness``: if any is bad (angle,
aspect, area), except a shape-bad one exempt because of an input angle that no mesh can
fix (``EXEMPT_INPUT_ANGLE``), the old triangles are restored and v stays.  Removal never
changes another triangle, so nothing else can become bad (the apex_shell and
input_angle exemptions depend on the triangle alone, up to the rounding of a merged
segment's direction at its end; the fixed_segment exemption of
``split_segments`` depends on a neighbourhood, so the driver does not clean up under
split_segments).

**Order and work.**  Passes over the Steiner vertices, most recently inserted first (the
finest ones, where the paper's rule over-refines); a vertex is tried again in a later
pass only when a neighbour was removed; at most MAX_PASSES passes.  Finally
``compact_vertices`` renumbers the remaining Steiner vertices so the output has no gap.
"""
from typing import NamedTuple

import numpy as np

from .._jit import njit
from .._codes import NONE
from ..predicates import orient2d
from .mesh import nxt, prv, turn_ccw, turn_cw
from .delaunay import incircle_inline   # (the in-circle test of the ear loops)
from .criteria import badness, maybe_bad, EXEMPT_NONE, EXEMPT_INPUT_ANGLE

MAX_DEG = 16       # vertices of higher degree are not tried (work bound)
MAX_PASSES = 4     # passes over the Steiner vertices


class Scratch(NamedTuple):
    """Work arrays of ``thin`` (int32 unless said otherwise; L = MAX_DEG + 2).

    W  (L)             link vertices w_0 .. w_k around v, counter-clockwise
    E  (L)             E[i]: the half-edge v -> w_i (triangle E[i] // 3 = (v, w_i, w_i+1))
    Q  (2 L)           the hole's polygons (one, or two for a segment vertex inside the
                       domain, the second from offset L): vertices
    QH (2 L)           QH[o + j]: the half-edge across polygon edge Q[o+j] -> Q[o+j+1]
                       (outside the hole), or NONE (boundary, or the merged segment)
    QC (2 L)           C of that polygon edge
    QS (L)             the old slots (the star's triangles, polygon by polygon)
    IX (L), SR (L)     ear clipping: remaining polygon positions, source of each edge
    NT (3 L)           the new triangles: vertices (3 per triangle)
    NS (3 L)           the source of each of their edges: polygon edge j, or -1 (diagonal)
    SV, STW, SC (3 L)  the saved half-edges of the old slots (undo)
    SA float64 (L)     their saved AMAX
    MARK uint8 (n_v)   1: try the vertex in this pass
    NEXT uint8 (n_v)   1: try it in the next pass (a neighbour was removed)
    """
    W: np.ndarray
    E: np.ndarray
    Q: np.ndarray
    QH: np.ndarray
    QC: np.ndarray
    QS: np.ndarray
    IX: np.ndarray
    SR: np.ndarray
    NT: np.ndarray
    NS: np.ndarray
    SV: np.ndarray
    STW: np.ndarray
    SC: np.ndarray
    SA: np.ndarray
    MARK: np.ndarray
    NEXT: np.ndarray


@njit
def scratch(n_v):
    """A Scratch for a mesh of n_v vertices (compiled: the fused small path,
    tri/small.py, makes one inside its call).  The int32 arrays are consecutive pieces
    of one allocation, MARK and NEXT of another (fewer allocations per call: the fused
    small path makes one Scratch per call)."""
    L = MAX_DEG + 2
    buf = np.empty(26 * L, np.int32)
    flags = np.empty(2 * n_v, np.uint8)
    for v in range(n_v):
        flags[v] = 1
        flags[n_v + v] = 0
    return Scratch(buf[0:L], buf[L:2 * L], buf[2 * L:4 * L], buf[4 * L:6 * L],
                   buf[6 * L:8 * L], buf[8 * L:9 * L], buf[9 * L:10 * L],
                   buf[10 * L:11 * L], buf[11 * L:14 * L], buf[14 * L:17 * L],
                   buf[17 * L:20 * L], buf[20 * L:23 * L], buf[23 * L:26 * L],
                   np.empty(L), flags[0:n_v], flags[n_v:2 * n_v])


@njit(refcount=False)
def _collect(M, v, W, E):
    """The star of v: (k, closed) with E[0..k-1] the half-edges leaving v counter-
    clockwise and W the link (W[0..k-1] closed, W[k] = W[0]; W[0..k] open, the star then
    runs from the boundary edge v -> w_0 to the boundary edge w_k -> v).  k = -1 when v
    has more than MAX_DEG triangles.  A closed star starts at VE[v]; one walk
    counter-clockwise finds it (an open one is walked again from its clockwise end)."""
    V = M.V
    TW = M.TW
    start = M.VE[v]
    if start < 0:
        return -1, False
    e = start
    k = 0
    while True:               # counter-clockwise from VE[v]: the whole star if closed
        if k >= MAX_DEG:
            return -1, False
        E[k] = e
        W[k] = V[nxt(e)]
        k += 1
        g = turn_ccw(TW, e)
        if g < 0:
            break
        if g == start:
            W[k] = W[0]
            W[k + 1] = NONE      # the end of the link for the caller
            return k, True
        e = g
    e = start
    while True:               # open: clockwise to the first (boundary) half-edge
        f = turn_cw(TW, e)
        if f < 0:
            break
        e = f
    first = e
    k = 0
    while True:
        if k >= MAX_DEG:
            return -1, False
        E[k] = e
        W[k] = V[nxt(e)]
        k += 1
        g = turn_ccw(TW, e)
        if g < 0:
            W[k] = V[prv(e)]
            break
        e = g
    W[k + 1] = NONE
    return k, False


@njit(refcount=False)
def _load(M, S, lo, hi, k, closing, o, s):
    """Load the polygon of the star triangles lo, lo + 1, ..., hi - 1 (mod k) into
    S.Q/QH/QC from offset o, their slots into S.QS from offset s: the vertices
    W[lo] .. W[hi - 1], then with closing >= 0 (a side of a segment vertex: C of the
    merged segment) W[hi] and the closing edge W[hi] -> W[lo] (no twin yet).  Returns
    the vertex count m (m old triangles for the whole star, m - 1 for a side)."""
    C = M.C
    TW = M.TW
    W = S.W
    m = 0
    for i in range(lo, hi):
        e = S.E[i % k]
        S.Q[o + m] = W[i % k]
        S.QH[o + m] = TW[nxt(e)]
        S.QC[o + m] = C[nxt(e)]
        S.QS[s + m] = e // 3
        m += 1
    if closing >= 0:
        S.Q[o + m] = W[hi - k] if hi > k else W[hi]
        S.QH[o + m] = NONE
        S.QC[o + m] = closing
        m += 1
    return m


@njit(refcount=False, inline="always")
def _hopeless(P, APEX, a, b, c, B, amax):
    """The triangle (a, b, c) fails a criterion for sure: bad by shape with no corner at
    an apex of a small input angle (where alone criteria.exempt_shape can exempt it), or
    above the area bound amax.  The same arithmetic as criteria.tri_quality on the same
    corner order, so it never rejects what badness would accept: a quick test before the
    new triangles are written and judged by badness itself."""
    l0 = (P[b, 0] - P[a, 0]) ** 2 + (P[b, 1] - P[a, 1]) ** 2
    l1 = (P[c, 0] - P[b, 0]) ** 2 + (P[c, 1] - P[b, 1]) ** 2
    l2 = (P[a, 0] - P[c, 0]) ** 2 + (P[a, 1] - P[c, 1]) ** 2
    area2 = (P[b, 0] - P[a, 0]) * (P[c, 1] - P[a, 1]) - (P[b, 1] - P[a, 1]) * (P[c, 0] - P[a, 0])
    if 0.5 * area2 > amax:
        return True
    if APEX[a] == 2 or APEX[b] == 2 or APEX[c] == 2:
        return False
    if l0 <= l1 and l0 <= l2:
        s2 = area2 * area2 / (l1 * l2)
    elif l1 <= l2:
        s2 = area2 * area2 / (l0 * l2)
    else:
        s2 = area2 * area2 / (l0 * l1)
    lmax = max(l0, max(l1, l2))
    return s2 < B.s2b or lmax / area2 > B.aspb


_SURE = 1e-12      # relative margin of _fails_surely (rounding is below 1e-15)
_ROUND = 1e-14     # bound on the rounding of twice an area, relative to l0 + l1 + l2


@njit(refcount=False, inline="always")
def _fails_surely(P, APEX, a, b, c, l0, B, amax):
    """The triangle (a, b, c), with its corners in this cyclic order and l0 = |b - a|^2,
    cannot be a triangle that ``_clip`` accepts, whichever corner it starts from:
    clockwise or flat (exact orient2d <= 0), or ``_hopeless`` in every rotation.  Twice
    the area is taken with a bound on its rounding (any rotation's float value, and the
    exact one, lie within _ROUND (l0 + l1 + l2) of this one: each term of the
    determinant is at most the product of two edge lengths, at most l_i + l_j of their
    squares), shape failures only where every rotation's float area is positive, and
    the comparisons with a relative margin _SURE (products instead of _hopeless's
    quotients: their rounding is far below it), so it never rejects a
    triangle that _clip would accept; it only saves _clip's ear search on a polygon
    that cannot be cleared."""
    l1 = (P[c, 0] - P[b, 0]) ** 2 + (P[c, 1] - P[b, 1]) ** 2
    l2 = (P[a, 0] - P[c, 0]) ** 2 + (P[a, 1] - P[c, 1]) ** 2
    area2 = (P[b, 0] - P[a, 0]) * (P[c, 1] - P[a, 1]) - (P[b, 1] - P[a, 1]) * (P[c, 0] - P[a, 0])
    err = _ROUND * (l0 + l1 + l2)
    hi = area2 + err
    if not hi > 0.0:
        return True              # the exact orientation is <= 0 (or NaN input)
    lo = area2 - err
    if 0.5 * lo > amax * (1.0 + _SURE):
        return True
    if APEX[a] == 2 or APEX[b] == 2 or APEX[c] == 2 or not lo > 0.0:
        # (lo <= 0: some rotation's float area may be <= 0, where _hopeless's aspect
        # quotient is <= 0 and passes; so no shape test is sure then)
        return False
    # s2 = hi^2 / (the product of the two longest edges) < s2b, lmax / hi > aspb
    prod = max(l0 * l1, max(l1 * l2, l0 * l2))
    lmax = max(l0, max(l1, l2))
    return (hi * hi * (1.0 + _SURE) < B.s2b * prod or
            lmax > B.aspb * (1.0 + _SURE) * hi)


@njit(refcount=False)
def _cannot_clear(P, Q, o, m, APEX, B, amax):
    """True when the polygon Q[o .. o + m - 1] (int32 vertex ids) has an edge that no triangle of any
    triangulation of it could take (``_fails_surely`` with every other polygon vertex
    as its apex): every triangulation, the ears of _clip among them, has a triangle on
    each polygon edge, so _clip would return False.  A necessary test, no exact
    predicate: the shortest edge first (measured at 30 degrees on rings and footprints:
    for 93% of the vertices that stay, their removal fails there, and for all of them
    on some edge), then the others.  try_remove calls it on the link S.W before
    loading the hole polygon (it is the polygon of an interior or boundary vertex)."""
    first = 0
    best = np.inf
    for j in range(m):
        a = Q[o + j]
        b = Q[o + j + 1] if j + 1 < m else Q[o]
        d = (P[b, 0] - P[a, 0]) ** 2 + (P[b, 1] - P[a, 1]) ** 2
        if d < best:
            best = d
            first = j
    for jj in range(m):
        j = first + jj
        if j >= m:
            j -= m
        a = Q[o + j]
        b = Q[o + j + 1] if j + 1 < m else Q[o]
        l0 = (P[b, 0] - P[a, 0]) ** 2 + (P[b, 1] - P[a, 1]) ** 2
        some = False
        for ii in range(2, m):
            i = j + ii
            if i >= m:
                i -= m
            if not _fails_surely(P, APEX, a, b, Q[o + i], l0, B, amax):
                some = True
                break
        if not some:
            return True
    return False


@njit(refcount=False)
def _clip(P, S, o, m, r0, APEX, B, amax):
    """Delaunay ears of the polygon S.Q[o .. o + m - 1] into S.NT / S.NS from triangle r0
    on (m - 2 triangles; edge sources: polygon edge j, or -1 for a diagonal).  Returns
    False when no ear is found, or when an ear is ``_hopeless`` (area bound amax); at
    once when ``_cannot_clear`` shows that it would (the same result, no ear search)."""
    if m > 3 and _cannot_clear(P, S.Q, o, m, APEX, B, amax):
        return False
    return _ears(P, S, o, m, r0, APEX, B, amax)


@njit(refcount=False, inline="always")
def _ears(P, S, o, m, r0, APEX, B, amax):
    """_clip's ear search (without its quick necessary test)."""
    Q = S.Q
    IX = S.IX
    SR = S.SR
    NT = S.NT
    NS = S.NS
    for j in range(m):
        IX[j] = o + j
        SR[j] = j
    n = m
    r = r0
    while n > 3:
        found = -1
        for p in range(n):
            a = Q[IX[(p + n - 1) % n]]
            b = Q[IX[p]]
            c = Q[IX[(p + 1) % n]]
            if not (orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1]) > 0.0):
                continue
            ok = True
            # every vertex of the polygon (clipped ones too), starting after c: the
            # vertices next to the ear are the likeliest inside its circle, and the
            # test has no side effect, so the order changes only how soon it fails
            jc = IX[(p + 1) % n] - o
            for jj in range(m):
                j = jc + 1 + jj
                if j >= m:
                    j -= m
                d = Q[o + j]
                if d == a or d == b or d == c:
                    continue
                if not (incircle_inline(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0],
                                        P[c, 1], P[d, 0], P[d, 1]) < 0.0):
                    ok = False     # inside, or on the circle (see _outer_delaunay)
                    break
            if ok:
                found = p
                break
        if found < 0:
            return False
        pm = (found + n - 1) % n
        pp = (found + 1) % n
        if _hopeless(P, APEX, Q[IX[pm]], Q[IX[found]], Q[IX[pp]], B, amax):
            return False
        NT[3 * r] = Q[IX[pm]]
        NT[3 * r + 1] = Q[IX[found]]
        NT[3 * r + 2] = Q[IX[pp]]
        NS[3 * r] = SR[pm]
        NS[3 * r + 1] = SR[found]
        NS[3 * r + 2] = -1
        r += 1
        SR[pm] = -1          # the diagonal Q[IX[pm]] -> Q[IX[pp]] replaces two edges
        for j in range(found, n - 1):
            IX[j] = IX[j + 1]
            SR[j] = SR[j + 1]
        n -= 1
    a = Q[IX[0]]
    b = Q[IX[1]]
    c = Q[IX[2]]
    if not (orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1]) > 0.0) or \
            _hopeless(P, APEX, a, b, c, B, amax):
        return False
    NT[3 * r] = a
    NT[3 * r + 1] = b
    NT[3 * r + 2] = c
    NS[3 * r] = SR[0]
    NS[3 * r + 1] = SR[1]
    NS[3 * r + 2] = SR[2]
    return True


@njit(refcount=False, inline="always")
def _star_amax(K, E, k):
    """The smallest area bound of the star's triangles E[0 .. k - 1] // 3 (what _amax
    gives over the slots that _load puts into S.QS for the whole star)."""
    a = np.inf
    for i in range(k):
        a = min(a, K.AMAX[E[i] // 3])
    return a


@njit(refcount=False, inline="always")
def _amax(K, S, s, n):
    """The smallest area bound of the old slots S.QS[s .. s + n - 1]."""
    a = np.inf
    for i in range(n):
        a = min(a, K.AMAX[S.QS[s + i]])
    return a


@njit(refcount=False)
def _outer_delaunay(M, S, o, m, r0):
    """Every free polygon edge of the new triangles r0 .. r0 + m - 3 is strictly locally
    Delaunay against the vertex across it (the diagonals are: the ears' circles are
    empty).  Strictly, here and in the ears: with four cocircular points the Delaunay
    triangulation is not unique, and a hole retriangulated by another choice than the
    one an incremental build makes would give a mesh that rebuilding its points does not
    reproduce (lepp.compat.triangle's 'r' without a criterion keeps the given mesh only
    when it does); such a vertex stays."""
    P = M.P
    V = M.V
    NT = S.NT
    for r in range(r0, r0 + m - 2):
        for k in range(3):
            j = S.NS[3 * r + k]
            if j < 0:
                continue
            h = S.QH[o + j]
            if h < 0 or S.QC[o + j] != 0:
                continue
            a = NT[3 * r]
            b = NT[3 * r + 1]
            c = NT[3 * r + 2]
            d = V[prv(h)]
            if not (incircle_inline(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1],
                                    P[d, 0], P[d, 1]) < 0.0):
                return False
    return True


@njit(refcount=False)
def _left_of_closing(P, S, o, m):
    """Every vertex of the side polygon S.Q[o .. o + m - 1] but the ends of its closing
    edge Q[o + m - 1] -> Q[o] lies strictly left of it: true when v lies on the line of
    the segment (the side is a fan over a half-plane); for a rounded midpoint slightly
    off the line it makes sure the side closed by the chord is a simple polygon."""
    a = S.Q[o + m - 1]
    b = S.Q[o]
    for j in range(1, m - 1):
        d = S.Q[o + j]
        if not (orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[d, 0], P[d, 1]) > 0.0):
            return False
    return True


@njit(refcount=False)
def _save(M, K, S, n):
    """Keep the old slots S.QS[0 .. n - 1] (undo)."""
    for i in range(n):
        t = S.QS[i]
        S.SA[i] = K.AMAX[t]
        for k in range(3):
            S.SV[3 * i + k] = M.V[3 * t + k]
            S.STW[3 * i + k] = M.TW[3 * t + k]
            S.SC[3 * i + k] = M.C[3 * t + k]


@njit(refcount=False)
def _restore(M, K, S, n):
    """Put the old slots S.QS[0 .. n - 1] back, with the twins across the hole and VE."""
    V = M.V
    TW = M.TW
    for i in range(n):
        t = S.QS[i]
        K.AMAX[t] = S.SA[i]
        M.ALIVE[t] = 1
        for k in range(3):
            V[3 * t + k] = S.SV[3 * i + k]
            TW[3 * t + k] = S.STW[3 * i + k]
            M.C[3 * t + k] = S.SC[3 * i + k]
    for i in range(n):
        t = S.QS[i]
        for k in range(3):
            f = TW[3 * t + k]
            if f >= 0:
                TW[f] = 3 * t + k
            M.VE[V[3 * t + k]] = 3 * t + k


@njit(refcount=False)
def _write(M, K, S, o, m, s, nold, r0, side):
    """Write the new triangles r0 .. r0 + m - 3 of polygon (o, m) into the slots
    S.QS[s ..], each with the smallest AMAX of the polygon's nold old slots (saved in
    S.SA[s ..]); link the polygon edges with the half-edges across them and the
    diagonals with each other, and set VE.  Returns the half-edge of the closing edge
    of a side polygon (its source m - 1), else NONE."""
    V = M.V
    TW = M.TW
    C = M.C
    amax = np.inf
    for i in range(nold):
        amax = min(amax, S.SA[s + i])
    closing = NONE
    n_new = m - 2
    for r in range(n_new):
        t = S.QS[s + r]
        K.AMAX[t] = amax
        for k in range(3):
            h = 3 * t + k
            V[h] = S.NT[3 * (r0 + r) + k]
            j = S.NS[3 * (r0 + r) + k]
            if j >= 0:
                C[h] = S.QC[o + j]
                f = S.QH[o + j]
                TW[h] = f
                if f >= 0:
                    TW[f] = h
                if side and j == m - 1:
                    closing = h
            else:
                C[h] = 0
                TW[h] = NONE
    for r in range(n_new):       # diagonals: pair u -> w with w -> u
        t = S.QS[s + r]
        for k in range(3):
            h = 3 * t + k
            if S.NS[3 * (r0 + r) + k] >= 0 or TW[h] >= 0:
                continue
            u = V[h]
            w = V[nxt(h)]
            for r2 in range(r + 1, n_new):
                t2 = S.QS[s + r2]
                for k2 in range(3):
                    g = 3 * t2 + k2
                    if V[g] == w and V[nxt(g)] == u:
                        TW[h] = g
                        TW[g] = h
    for r in range(n_new):
        t = S.QS[s + r]
        for k in range(3):
            M.VE[V[3 * t + k]] = 3 * t + k
    return closing


@njit(refcount=False)
def _good(M, K, S, s, n_new, B):
    """No new triangle in the slots S.QS[s .. s + n_new - 1] is bad, nor exempt but for a
    shape-bad one at an input angle that no mesh can fix (badness says bad above its area
    bound whatever the exemption; an apex_shell exemption, which another mesh might fix,
    is refused)."""
    for r in range(n_new):
        if not maybe_bad(M, K, S.QS[s + r], B):     # neither bad nor exempt
            continue
        bad, key, ex = badness(M, K, S.QS[s + r], B)
        if bad or (ex != EXEMPT_NONE and ex != EXEMPT_INPUT_ANGLE):
            return False
    return True


@njit(refcount=False)
def try_remove(M, K, B, S, v):
    """Remove Steiner vertex v if it can go (module docstring).  Returns the number of
    triangles the mesh lost (2, or 1 for a vertex on the boundary), 0 when v stays (the
    mesh is then exactly as before)."""
    P = M.P
    TW = M.TW
    C = M.C
    W = S.W
    E = S.E
    L = MAX_DEG + 2
    k, closed = _collect(M, v, W, E)
    if k < 0:
        return 0
    ncon = 0              # constrained spokes v -> w_i (the open star's w_0 not counted)
    i1 = -1
    i2 = -1
    for i in range(k):
        if (C[E[i]] != 0 or TW[E[i]] < 0) and (closed or i > 0):
            ncon += 1
            if i1 < 0:
                i1 = i
            else:
                i2 = i
    if closed and ncon == 0:
        # inside the domain: one polygon, the whole link
        if k < 3:
            return 0
        amax = _star_amax(K, E, k)
        if k > 3 and _cannot_clear(P, W, 0, k, K.APEX, B, amax):   # (the polygon: W)
            return 0
        m = _load(M, S, 0, k, k, -1, 0, 0)
        if not _ears(P, S, 0, m, 0, K.APEX, B, amax) or \
                not _outer_delaunay(M, S, 0, m, 0):
            return 0
        _save(M, K, S, k)
        _write(M, K, S, 0, m, 0, k, 0, False)
        M.ALIVE[S.QS[k - 2]] = 0
        M.ALIVE[S.QS[k - 1]] = 0
        if not _good(M, K, S, 0, k - 2, B):
            _restore(M, K, S, k)
            return 0
        M.VE[v] = NONE
        return 2
    if not closed and ncon == 0:
        # on the boundary: v -> w_0 and w_k -> v are its two boundary edges
        c = C[E[0]]
        if C[prv(E[k - 1])] != c or k < 2:
            return 0
        a = W[k]
        b = W[0]
        if c <= 0 and orient2d(P[a, 0], P[a, 1], P[v, 0], P[v, 1], P[b, 0], P[b, 1]) != 0.0:
            return 0
        amax = _star_amax(K, E, k)
        if k > 2 and _cannot_clear(P, W, 0, k + 1, K.APEX, B, amax):   # (W[0 .. k])
            return 0
        m = _load(M, S, 0, k, k, max(c, 0), 0, 0)
        if not _left_of_closing(P, S, 0, m) or \
                not _ears(P, S, 0, m, 0, K.APEX, B, amax) or \
                not _outer_delaunay(M, S, 0, m, 0):
            return 0
        _save(M, K, S, k)
        _write(M, K, S, 0, m, 0, k, 0, True)
        M.ALIVE[S.QS[k - 1]] = 0
        if not _good(M, K, S, 0, k - 1, B):
            _restore(M, K, S, k)
            return 0
        M.VE[v] = NONE
        return 1
    if closed and ncon == 2:
        # on an interior segment: v -> w_i1 and v -> w_i2 on the same input segment
        c = C[E[i1]]
        if c <= 0 or C[E[i2]] != c or i2 - i1 < 2 or k - (i2 - i1) < 2:
            return 0
        # side 1: triangles i1 .. i2 - 1, closed by w_i2 -> w_i1; side 2: i2 .. i1 - 1
        m1 = _load(M, S, i1, i2, k, c, 0, 0)
        m2 = _load(M, S, i2, i1 + k, k, c, L, m1 - 1)
        if not _left_of_closing(P, S, 0, m1) or not _left_of_closing(P, S, L, m2):
            return 0
        if not _clip(P, S, 0, m1, 0, K.APEX, B, _amax(K, S, 0, m1 - 1)) or \
                not _clip(P, S, L, m2, m1 - 2, K.APEX, B, _amax(K, S, m1 - 1, m2 - 1)):
            return 0
        if not _outer_delaunay(M, S, 0, m1, 0) or not _outer_delaunay(M, S, L, m2, m1 - 2):
            return 0
        _save(M, K, S, k)
        h1 = _write(M, K, S, 0, m1, 0, m1 - 1, 0, True)
        h2 = _write(M, K, S, L, m2, m1 - 1, m2 - 1, m1 - 2, True)
        TW[h1] = h2
        TW[h2] = h1
        M.ALIVE[S.QS[m1 - 2]] = 0
        M.ALIVE[S.QS[m1 - 1 + m2 - 2]] = 0
        if not _good(M, K, S, 0, m1 - 2, B) or not _good(M, K, S, m1 - 1, m2 - 2, B):
            _restore(M, K, S, k)
            return 0
        M.VE[v] = NONE
        return 2
    return 0


@njit(refcount=False)
def thin(M, K, B, S, n_v0, n_v, max_passes):
    """Passes over the Steiner vertices n_v - 1 down to n_v0 (most recent first): try
    to remove each one marked in S.MARK (all in the first pass; afterwards the
    neighbours of removed vertices).  Returns (vertices removed, triangles lost)."""
    removed = 0
    lost = 0
    for ps in range(max_passes):
        got = 0
        for v in range(n_v - 1, n_v0 - 1, -1):
            if S.MARK[v] == 0 or M.VE[v] < 0:
                continue
            S.MARK[v] = 0
            d = try_remove(M, K, B, S, v)
            if d == 0:
                continue
            got += 1
            lost += d
            for i in range(S.IX.shape[0]):     # the link vertices (-1 ends them)
                w = S.W[i]
                if w < 0:
                    break
                if w >= n_v0:
                    S.NEXT[w] = 1
        removed += got
        if got == 0:
            break
        for v in range(n_v0, n_v):
            S.MARK[v] = S.NEXT[v]
            S.NEXT[v] = 0
    return removed, lost


@njit(refcount=False)
def compact_vertices(M, K, n_v0, n_v, n_tri, newid):
    """Renumber the vertices n_v0 .. n_v - 1 still in the mesh (VE >= 0) to n_v0, n_v0 +
    1, ... in order (P, VE, APEX, VSEG move along; V of the alive triangles follows).
    newid: int32 scratch of n_v entries.  Returns the new vertex count."""
    P = M.P
    V = M.V
    VE = M.VE
    m = n_v0
    for v in range(n_v0, n_v):
        if VE[v] < 0:
            newid[v] = NONE
            continue
        newid[v] = m
        if m != v:
            P[m, 0] = P[v, 0]
            P[m, 1] = P[v, 1]
            VE[m] = VE[v]
            K.APEX[m] = K.APEX[v]
            K.VSEG[m] = K.VSEG[v]
        m += 1
    for v in range(m, n_v):
        VE[v] = NONE
    for t in range(n_tri):
        if M.ALIVE[t] == 0:
            continue
        for k in range(3):
            u = V[3 * t + k]
            if u >= n_v0:
                V[3 * t + k] = newid[u]
    return m
