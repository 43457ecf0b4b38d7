"""The paper's quality algorithms: Backward-LE-Delaunay-Improvement of bad triangles.

Variants (paper sections 5-7): ordered (worst first, binary heap with lazy deletion),
non-ordered (FIFO), all-triangles (rounds: the LEPP points of every bad triangle, then
insert that set).  The kernel is resumable: it returns to the Python driver when arrays
are nearly full, on a budget, or every `chunk` insertions (progress, trace, Ctrl-C).

Counters (int64 array CT), shared with the driver:
    CT[0] n_tri slots   CT[1] n_vertices   CT[2] queue head   CT[3] queue size
    CT[4] insertions    CT[5] alive triangles   CT[6] targets given up (per-target cap)
    CT[7] queue overflow flag   CT[8] trace rows   CT[9] trace heap size
    CT[10] area queue head   CT[11] area queue size   CT[12] insertions since the last pause
    CT[13] the last insertion flipped edges at its vertex (a bent constraint)
"""
import math

import numpy as np

from .._jit import njit
from ..predicates import orient2d
from .._codes import OK, FULL
from .mesh import nxt, prv, find_edge, star_of
from .topology import split_edge, split_triangle
from .delaunay import legalize_around, legalize_star
from .lepp import choose_point
from .placement import size_key
from .criteria import tri_quality, wedge_angle, badness, EXEMPT_NONE

DONE = 0
NEED_ROOM = 1
BUDGET = 2
PAUSE = 3


@njit(refcount=False)
def _heap_push(HK, HT, HS, size, key, t, sig):
    i = size
    HK[i] = key
    HT[i] = t
    HS[i] = sig
    while i > 0:
        p = (i - 1) >> 1
        if HK[p] < HK[i] or (HK[p] == HK[i] and HT[p] <= HT[i]):
            break
        HK[p], HK[i] = HK[i], HK[p]
        HT[p], HT[i] = HT[i], HT[p]
        HS[p], HS[i] = HS[i], HS[p]
        i = p
    return size + 1


@njit(refcount=False)
def _heap_pop(HK, HT, HS, size):
    t = HT[0]
    sig = HS[0]
    key = HK[0]
    size -= 1
    HK[0] = HK[size]
    HT[0] = HT[size]
    HS[0] = HS[size]
    i = 0
    while True:
        l = 2 * i + 1
        r = l + 1
        m = i
        if l < size and (HK[l] < HK[m] or (HK[l] == HK[m] and HT[l] < HT[m])):
            m = l
        if r < size and (HK[r] < HK[m] or (HK[r] == HK[m] and HT[r] < HT[m])):
            m = r
        if m == i:
            break
        HK[m], HK[i] = HK[i], HK[m]
        HT[m], HT[i] = HT[i], HT[m]
        HS[m], HS[i] = HS[i], HS[m]
        i = m
    return t, sig, key, size


@njit(refcount=False)
def signature(V, t):
    """A key of the vertex triple of slot t (slot reuse: 't still exists' check)."""
    a = np.int64(V[3 * t])
    b = np.int64(V[3 * t + 1])
    c = np.int64(V[3 * t + 2])
    lo = min(a, min(b, c))
    hi = max(a, max(b, c))
    mid = a + b + c - lo - hi
    return (lo * 2654435761 + mid) * 40503 + hi * 97 + lo


@njit(refcount=False)
def enqueue(P, V, TW, C, APEX, VSEG, SEGEND, AMAX, HK, HT, HS, AT, AS, CT, ordered, t, s2b, aspb, ex_rad):
    """Queue triangle t if it is bad.  Shape-bad triangles go to the primary queue (a heap
    keyed by quality for the ordered variant, a FIFO ring otherwise); triangles bad only
    by their area go to a stack of their own, served when the primary one is empty
    (their order carries no quality meaning, and a heap of a million of them is slow)."""
    bad, key, ex = badness(P, V, TW, C, APEX, VSEG, SEGEND, AMAX, t, s2b, aspb, ex_rad)
    if not bad:
        return
    if key >= 2.0:
        size = CT[11]
        cap = AT.shape[0]
        if size >= cap:
            CT[7] = 1
            return
        slot = (CT[10] + size) % cap
        AT[slot] = t
        AS[slot] = signature(V, t)
        CT[11] = size + 1
        return
    if ordered == 2:
        key = size_key(P, V, t)  # smallest first (the off-centre rule: tri/placement.py)
    head = CT[2]
    size = CT[3]
    cap = HK.shape[0]
    if size >= cap:
        CT[7] = 1
        return
    if ordered:
        CT[3] = _heap_push(HK, HT, HS, size, key, t, signature(V, t))
    else:
        slot = (head + size) % cap
        HK[slot] = key
        HT[slot] = t
        HS[slot] = signature(V, t)
        CT[3] = size + 1


@njit(refcount=False)
def _ccw(P, a, b, px, py):
    return orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], px, py) > 0.0


@njit(refcount=False)
def insertion_valid(P, V, TW, mode, e, px, py):
    """Every triangle the insertion makes is strictly counter-clockwise (exact test).

    A rounded midpoint of a nearly flat triangle's edge can fall on the wrong side of
    another edge; inserting it would fold the mesh, so such a point is refused."""
    if mode == 1:
        t = e // 3
        a = V[3 * t]
        b = V[3 * t + 1]
        c = V[3 * t + 2]
        return _ccw(P, a, b, px, py) and _ccw(P, b, c, px, py) and _ccw(P, c, a, px, py)
    a = V[e]
    b = V[nxt(e)]
    c = V[prv(e)]
    # t0 = (c, a, p), t2 = (b, c, p)
    if not (_ccw(P, c, a, px, py) and _ccw(P, b, c, px, py)):
        return False
    f = TW[e]
    if f >= 0:
        d = V[prv(f)]
        # t1 = (a, d, p), t3 = (d, b, p)
        if not (_ccw(P, a, d, px, py) and _ccw(P, d, b, px, py)):
            return False
    return True


@njit(refcount=False)
def insert_steiner(P, V, TW, C, VE, ALIVE, AMAX, VSEG, CT, mode, e, px, py, stack):
    """Insert (px, py) by splitting edge e (mode 0) or triangle e // 3 (mode 1)."""
    n_tri = CT[0]
    p = CT[1]
    P[p, 0] = px
    P[p, 1] = py
    CT[1] = p + 1
    if mode == 1:
        t = e // 3
        split_triangle(V, TW, C, VE, ALIVE, t, n_tri, n_tri + 1, p)
        AMAX[n_tri] = AMAX[t]
        AMAX[n_tri + 1] = AMAX[t]
        stack[0] = 3 * t
        stack[1] = 3 * n_tri
        stack[2] = 3 * (n_tri + 1)
        legalize_around(P, V, TW, C, VE, p, stack, 3)
        CT[0] = n_tri + 2
        CT[5] += 2
    else:
        t0 = e // 3
        f = TW[e]
        VSEG[p] = C[e] if C[e] > 0 else 0  # the input segment p lies on, if any
        # a rounded point off a constrained or boundary edge's line bends the constraint
        a = V[e]
        b = V[nxt(e)]
        bent = (C[e] != 0 or f < 0) and \
            orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], px, py) != 0.0
        split_edge(V, TW, C, VE, ALIVE, e, n_tri, n_tri + 1, p)
        AMAX[n_tri] = AMAX[t0]
        stack[0] = 3 * t0
        stack[1] = 3 * n_tri
        ns = 2
        if f >= 0:
            AMAX[n_tri + 1] = AMAX[f // 3]
            stack[2] = 3 * (f // 3)
            stack[3] = 3 * (n_tri + 1)
            ns = 4
            CT[0] = n_tri + 2
            CT[5] += 2
        else:
            CT[0] = n_tri + 1
            CT[5] += 1
        legalize_around(P, V, TW, C, VE, p, stack, ns)
        if bent:
            # edges at p may be illegal too; the triangles these flips make reach one
            # triangle beyond p's star, so the kernel queues those as well (CT[13])
            if legalize_star(P, V, TW, C, VE, p, stack) > 0:
                CT[13] = 1
    CT[4] += 1
    return p


@njit(refcount=False)
def angle_bin(P, V, t, e_deg):
    """(smallest angle of t in degrees, its trace bin: 0 [0,10), 1 [10,20), 2 [20,e), 3)."""
    s2 = tri_quality(P, V, t)[0]
    ang = math.degrees(math.asin(min(1.0, math.sqrt(s2))))
    if ang < 10.0:
        return ang, 0
    if ang < 20.0:
        return ang, 1
    if ang < e_deg:
        return ang, 2
    return ang, 3


@njit(refcount=False)
def _after_insert(P, V, TW, C, VE, APEX, VSEG, SEGEND, AMAX, HK, HT, HS, AT, AS, CT, ordered, s2b, aspb,
                  ex_rad, p, starbuf, BIN, hist, e_deg, TK, TT, TS, tracing):
    ns = star_of(V, TW, VE, p, starbuf)
    if CT[13] != 0:
        # the insertion bent a constraint and flipped edges at p: the triangles across
        # the star's outer edges may be new as well
        CT[13] = 0
        m = ns
        for i in range(m):
            t = starbuf[i]
            for k in range(3):
                if V[3 * t + k] == p:
                    g = TW[3 * t + (k + 1) % 3]
                    if g >= 0 and ns < starbuf.shape[0]:
                        starbuf[ns] = g // 3
                        ns += 1
    for i in range(ns):
        t = starbuf[i]
        enqueue(P, V, TW, C, APEX, VSEG, SEGEND, AMAX, HK, HT, HS, AT, AS, CT, ordered, t, s2b, aspb,
                ex_rad)
        if tracing:
            ang, nb = angle_bin(P, V, t, e_deg)
            b = BIN[t]
            if b >= 0:
                hist[b] -= 1
            BIN[t] = nb
            hist[nb] += 1
            if CT[9] < TK.shape[0]:
                CT[9] = _heap_push(TK, TT, TS, CT[9], ang, t, signature(V, t))
            else:
                CT[7] = 1


@njit(refcount=False)
def trace_min(V, ALIVE, TK, TT, TS, CT):
    """Current smallest angle: the top of the trace heap after dropping stale entries."""
    while CT[9] > 0:
        t = TT[0]
        if ALIVE[t] != 0 and TS[0] == signature(V, t):
            return TK[0]
        _, _, _, CT[9] = _heap_pop(TK, TT, TS, CT[9])
    return 90.0


@njit(refcount=False)
def _too_short(P, V, e, min_len2):
    a = V[e]
    b = V[nxt(e)]
    dx = P[b, 0] - P[a, 0]
    dy = P[b, 1] - P[a, 1]
    return dx * dx + dy * dy < min_len2


@njit(refcount=False)
def refine_kernel(P, V, TW, C, VE, ALIVE, APEX, VSEG, SEGEND, AMAX, HK, HT, HS, AT, AS, CT, variant,
                  centroid,
                  s2b, aspb, ex_rad, max_v, max_t, per_target, chunk, stack, starbuf,
                  BIN, hist, TK, TT, TS, TR, tracing, min_len2, e_deg):
    """Run the ordered (variant 0) or non-ordered (variant 1) algorithm until done.

    Variant 3: the ordered heap keyed by placement.size_key (smallest triangle first).
    Returns DONE, NEED_ROOM (grow arrays, then call again), BUDGET or PAUSE.
    """
    ordered = 1 if variant == 0 else (2 if variant == 3 else 0)
    cap_t = ALIVE.shape[0]
    cap_v = P.shape[0]
    while CT[3] > 0 or CT[11] > 0:
        if CT[7] != 0:
            return NEED_ROOM
        if CT[1] >= max_v or CT[5] + 2 > max_t:
            return BUDGET
        if CT[12] >= chunk:
            CT[12] = 0
            return PAUSE
        # pop the next target: the shape queue first, then the area queue
        from_area = CT[3] == 0
        if from_area:
            # last in, first out: the triangles just made, next to the last insertion
            # (memory locality: a FIFO here walks the whole mesh and misses the cache)
            CT[11] -= 1
            last = (CT[10] + CT[11]) % AT.shape[0]
            t = AT[last]
            sig = AS[last]
        elif ordered:
            t, sig, key, CT[3] = _heap_pop(HK, HT, HS, CT[3])
        else:
            head = CT[2]
            t = HT[head]
            sig = HS[head]
            key = HK[head]
            CT[2] = (head + 1) % HK.shape[0]
            CT[3] -= 1
        if ALIVE[t] == 0 or signature(V, t) != sig:
            continue
        bad, key2, ex = badness(P, V, TW, C, APEX, VSEG, SEGEND, AMAX, t, s2b, aspb, ex_rad)
        if not bad:
            continue
        if ordered == 2 and key2 < 2.0:
            key2 = size_key(P, V, t)
        # Backward-LE-Delaunay-Improvement(t)
        tries = 0
        while True:
            if CT[0] + 2 > cap_t or CT[1] + 1 > cap_v or CT[3] + 64 > HK.shape[0] or \
                    CT[11] + 64 > AT.shape[0] or \
                    (tracing and (CT[8] + 1 > TR.shape[0] or CT[9] + 64 > TK.shape[0])):
                # put the target back and ask for room
                if from_area:
                    last = (CT[10] + CT[11]) % AT.shape[0]
                    AT[last] = t
                    AS[last] = sig
                    CT[11] += 1
                elif ordered:
                    CT[3] = _heap_push(HK, HT, HS, CT[3], key2, t, sig)
                else:
                    head = (CT[2] - 1) % HK.shape[0]
                    CT[2] = head
                    HK[head] = key2
                    HT[head] = t
                    HS[head] = sig
                    CT[3] += 1
                return NEED_ROOM
            mode, e, px, py = choose_point(P, V, TW, C, APEX, t, centroid)
            if _too_short(P, V, e, min_len2) or not insertion_valid(P, V, TW, mode, e, px, py):
                # the cascade reached the resolution floor, or the rounded point would
                # fold the mesh: give this target up (reported)
                CT[6] += 1
                break
            p = insert_steiner(P, V, TW, C, VE, ALIVE, AMAX, VSEG, CT, mode, e, px, py, stack)
            _after_insert(P, V, TW, C, VE, APEX, VSEG, SEGEND, AMAX, HK, HT, HS, AT, AS, CT, ordered,
                          s2b, aspb, ex_rad, p, starbuf, BIN, hist, e_deg, TK, TT, TS,
                          tracing)
            if tracing:
                r = CT[8]
                TR[r, 0] = CT[1]
                TR[r, 1] = trace_min(V, ALIVE, TK, TT, TS, CT)
                TR[r, 2] = hist[0]
                TR[r, 3] = hist[1]
                TR[r, 4] = hist[2]
                CT[8] = r + 1
            CT[12] += 1
            tries += 1
            if signature(V, t) != sig:
                break
            if tries >= per_target:
                CT[6] += 1
                break
            if CT[1] >= max_v or CT[5] + 2 > max_t:
                break
    return DONE


@njit(refcount=False)
def scan_bad(P, V, TW, C, ALIVE, APEX, VSEG, SEGEND, AMAX, n_tri, s2b, aspb, ex_rad, out,
             exempt_out, cause_out):
    """Slots of the bad triangles (into `out`) and of the exempt ones (into exempt_out,
    their cause, a criteria.EXEMPT_* code, into cause_out); returns both counts."""
    n = 0
    m = 0
    for t in range(n_tri):
        if ALIVE[t] == 0:
            continue
        bad, key, ex = badness(P, V, TW, C, APEX, VSEG, SEGEND, AMAX, t, s2b, aspb, ex_rad)
        if bad:
            out[n] = t
            n += 1
        if ex != EXEMPT_NONE:
            exempt_out[m] = t
            cause_out[m] = ex
            m += 1
    return n, m


@njit(refcount=False)
def all_triangles_round(P, V, TW, C, VE, ALIVE, APEX, VSEG, SEGEND, AMAX, CT, bad, nbad, centroid,
                        max_v, max_t, stack, MODE, PX, PY, EU, EW, EZ, min_len2):
    """All-triangles variant (paper sec. 7), one round: the LEPP point of every bad
    triangle first, then their insertion (a point whose edge or triangle is gone already
    -- the same terminal edge found twice -- is skipped).  Returns the points inserted."""
    for i in range(nbad):
        t = bad[i]
        mode, e, px, py = choose_point(P, V, TW, C, APEX, t, centroid)
        MODE[i] = mode
        PX[i] = px
        PY[i] = py
        EU[i] = V[e]
        EW[i] = V[nxt(e)]
        EZ[i] = V[prv(e)]
    done = 0
    for i in range(nbad):
        if CT[1] >= max_v or CT[5] + 2 > max_t:
            break
        h = find_edge(V, TW, VE, EU[i], EW[i])
        if h < 0 or ALIVE[h // 3] == 0:
            continue
        if MODE[i] == 1 and V[prv(h)] != EZ[i]:
            continue
        if _too_short(P, V, h, min_len2) or \
                not insertion_valid(P, V, TW, MODE[i], h, PX[i], PY[i]):
            CT[6] += 1
            continue
        insert_steiner(P, V, TW, C, VE, ALIVE, AMAX, VSEG, CT, MODE[i], h, PX[i], PY[i], stack)
        done += 1
    return done


@njit(refcount=False)
def fill_queue(P, V, TW, C, ALIVE, APEX, VSEG, SEGEND, AMAX, HK, HT, HS, AT, AS, CT, ordered, n_tri, s2b,
               aspb, ex_rad):
    """(Re)build the queues of bad triangles from scratch."""
    CT[2] = 0
    CT[3] = 0
    CT[7] = 0
    CT[10] = 0
    CT[11] = 0
    for t in range(n_tri):
        if ALIVE[t] != 0:
            enqueue(P, V, TW, C, APEX, VSEG, SEGEND, AMAX, HK, HT, HS, AT, AS, CT, ordered, t, s2b, aspb,
                ex_rad)


@njit(refcount=False)
def init_trace(P, V, ALIVE, n_tri, e_deg, BIN, hist, TK, TT, TS, CT):
    """Angle bins of every triangle and the heap of smallest angles (trace=True)."""
    hist[:] = 0
    CT[9] = 0
    for t in range(n_tri):
        if ALIVE[t] == 0:
            BIN[t] = -1
            continue
        ang, nb = angle_bin(P, V, t, e_deg)
        BIN[t] = nb
        hist[nb] += 1
        if CT[9] < TK.shape[0]:
            CT[9] = _heap_push(TK, TT, TS, CT[9], ang, t, signature(V, t))


@njit(refcount=False)
def quality_summary(P, V, ALIVE, n_tri, e_deg):
    """(smallest angle in degrees, counts in [0,10), [10,20), [20,e)) over alive triangles.

    Compares sin^2 of each triangle's smallest angle with those of the bin edges: one
    arcsine in all, not one per triangle."""
    s10 = math.sin(math.radians(10.0)) ** 2
    s20 = math.sin(math.radians(20.0)) ** 2
    se = math.sin(math.radians(e_deg)) ** 2
    smin = 1.0
    h0 = 0
    h1 = 0
    h2 = 0
    for t in range(n_tri):
        if ALIVE[t] == 0:
            continue
        s2 = tri_quality(P, V, t)[0]
        if s2 < smin:
            smin = s2
        if s2 < s10:
            h0 += 1
        elif s2 < s20:
            h1 += 1
        elif s2 < se:
            h2 += 1
    amin = math.degrees(math.asin(math.sqrt(min(1.0, max(0.0, smin)))))
    return amin, h0, h1, h2


@njit
def find_apexes(P, V, TW, C, ALIVE, n_tri, shell_rad, small_rad, APEX):
    """APEX[v] = 1 where two constrained edges meet at a domain angle below shell_rad
    (concentric-shell splits), 2 where one such wedge is below small_rad as well (a small
    input angle: tri/criteria.py)."""
    onseg = np.zeros(APEX.shape[0], np.bool_)
    for e in range(3 * n_tri):
        if ALIVE[e // 3] != 0 and (C[e] != 0 or TW[e] < 0):
            onseg[V[e]] = True
            onseg[V[nxt(e)]] = True
    for t in range(n_tri):
        if ALIVE[t] == 0:
            continue
        for k in range(3):
            v = V[3 * t + k]
            if onseg[v] and APEX[v] != 2:
                w = wedge_angle(P, V, TW, C, t, k)
                if w < small_rad:
                    APEX[v] = 2
                elif w < shell_rad:
                    APEX[v] = 1


@njit(refcount=False)
def progress_measure(P, V, TW, C, ALIVE, APEX, VSEG, SEGEND, AMAX, n_tri, s2b, aspb, ex_rad):
    """Work still to do, for stall detection: (shape-bad triangles, the largest area over
    its bound, the summed area over bound of the triangles above their bound).  The run
    progresses while any of the three reaches a new minimum."""
    nshape = 0.0
    worst = 0.0
    total = 0.0
    for t in range(n_tri):
        if ALIVE[t] == 0:
            continue
        s2, lmax, area2, corner = tri_quality(P, V, t)
        r = 0.5 * area2 / AMAX[t]
        if r > 1.0:
            total += r
            if r > worst:
                worst = r
        else:
            bad, key, ex = badness(P, V, TW, C, APEX, VSEG, SEGEND, AMAX, t, s2b, aspb, ex_rad)
            if bad:
                nshape += 1.0
    return nshape, worst, total
