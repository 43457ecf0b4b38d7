"""The paper's quality algorithms: Backward-LE-Delaunay-Improvement of bad triangles.

Variants (paper sections 5-7): ordered (worst first, binary heap with lazy deletion),
non-ordered (FIFO), all-triangles (rounds: the LEPP points of every bad triangle, then
insert that set).  The kernel is resumable: it returns to the Python driver when arrays
are nearly full, on a budget, or every `chunk` insertions (progress, trace, Ctrl-C).

The kernels take the state as the named tuples of tri/state.py: M (Mesh), K (Marks:
AMAX, BIN, APEX, VSEG, SEGEND), Q (Queues), T (Trace), B (Bounds, the criteria), RP
(RoundPoints).  Counters and the resumable state live in the int64 array CT, by the named slots below
(CT[N_TRI], ...).  The kernel returns FULL when an array or buffer is too small, with
CT[WANT] saying which (W_*) and CT[WANT_N] how many entries it needs; the state of the
target at hand (CT[CUR_T], CT[CUR_SIG], CT[CUR_TRIES]) and of an unfinished insertion
(CT[PHASE], CT[PEND_P], CT[PEND_NS]: a legalisation left on `stack`) is kept, so the
call after the driver grew the buffer goes on exactly where it stopped: the mesh does
not depend on the capacities.
"""
import math

import numpy as np

from .._jit import njit
from ..predicates import orient2d
from .._codes import OK, FULL, FAILED, BUDGET, PAUSE, NONE, LAWSON_STAR
from .mesh import nxt, prv, find_edge, star_of
from .topology import split_edge, split_triangle
from .delaunay import legalize_around, legalize_star, lawson
from .lepp import choose_point
from .placement import size_key
from .criteria import (tri_quality, badness, maybe_bad, maybe_bad_q, wedge_vectors,
                       vectors_angle, angle_at_least, EXEMPT_NONE)

# CT slots
N_TRI = 0          # triangle slots in use
N_V = 1            # vertices in use
Q_HEAD = 2         # shape queue: head (FIFO ring) and size
Q_SIZE = 3
N_INSERTED = 4     # insertions
N_ALIVE = 5        # alive triangles
N_GIVEN_UP = 6     # targets given up (per-target cap, resolution floor, folding point)
Q_OVERFLOW = 7     # a queue overflowed in fill_queue (the driver grows it and refills)
TR_ROWS = 8        # trace rows written
TH_SIZE = 9        # trace heap size
A_HEAD = 10        # area queue: head and size
A_SIZE = 11
SINCE_PAUSE = 12   # insertions since the last PAUSE
BENT = 13          # the last insertion bent a constraint and flipped edges at its vertex
CUR_T = 14         # the target being improved (NONE: pop the next one), its signature,
CUR_SIG = 15       # and the insertions spent on it
CUR_TRIES = 16
PHASE = 17         # PH_*: what is left of the insertion at hand
PEND_P = 18        # the vertex of that insertion
PEND_NS = 19       # entries of its star legalisation left on `stack` (0: not started)
WANT = 20          # after FULL: the buffer to grow (W_*) and the entries it needs
WANT_N = 21
N_CT = 24

PH_TARGET = 0      # choose and insert the next point of target CUR_T
PH_STAR = 1        # legalise the star of PEND_P (a bent constraint)
PH_AFTER = 2       # queue the triangles around PEND_P, trace, end of one insertion

W_ROOM = 1         # triangle / vertex arrays (and the stack, n_vertices + 16)
W_STACK = 2        # the Lawson stack: grow it keeping stack[:CT[PEND_NS]]
W_STAR = 3         # the star buffer
W_QUEUE = 4        # free entries in both queues
W_TRACE = 5        # trace rows and trace heap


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


@njit(refcount=False, inline="always")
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
def enqueue(M, K, Q, CT, ordered, t, B):
    """Queue triangle t if it is bad.  Shape-bad triangles go to the primary queue (a heap
    keyed by quality for the ordered variant, a FIFO ring otherwise); triangles bad only
    by their area go to a stack of their own, served when the primary one is empty
    (their order carries no quality meaning, and a heap of a million of them is slow)."""
    V = M.V
    HK, HT, HS, AT, AS = Q
    bad, key, ex = badness(M, K, t, B)
    if not bad:
        return
    if key >= 2.0:
        size = CT[A_SIZE]
        cap = AT.shape[0]
        if size >= cap:
            CT[Q_OVERFLOW] = 1
            return
        slot = (CT[A_HEAD] + size) % cap
        AT[slot] = t
        AS[slot] = signature(V, t)
        CT[A_SIZE] = size + 1
        return
    if ordered == 2:
        key = size_key(M, t)  # the off-centre rule's order (tri/placement.py)
    head = CT[Q_HEAD]
    size = CT[Q_SIZE]
    cap = HK.shape[0]
    if size >= cap:
        CT[Q_OVERFLOW] = 1
        return
    if ordered:
        CT[Q_SIZE] = _heap_push(HK, HT, HS, size, key, t, signature(V, t))
    else:
        slot = (head + size) % cap
        HK[slot] = key
        HT[slot] = t
        HS[slot] = signature(V, t)
        CT[Q_SIZE] = size + 1


@njit(refcount=False, inline="always")
def _ccw(P, a, b, px, py):
    return orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], px, py) > 0.0


@njit(refcount=False, inline="always")
def insertion_valid(M, mode, e, px, py):
    """Every triangle the insertion makes is strictly counter-clockwise (exact test).

    A rounded midpoint of a nearly flat triangle's edge can fall on the wrong side of
    another edge; inserting it would fold the mesh, so such a point is refused."""
    P = M.P
    V = M.V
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
    f = M.TW[e]
    if f >= 0:
        d = V[prv(f)]
        # t1 = (a, d, p), t3 = (d, b, p)
        if not (_ccw(P, a, d, px, py) and _ccw(P, d, b, px, py)):
            return False
    return True


@njit(refcount=False)
def insert_steiner(M, K, CT, mode, e, px, py, stack):
    """Insert (px, py) by splitting edge e (mode 0) or triangle e // 3 (mode 1), with the
    Lawson flips of the edges opposite it (legalize_around; the caller guarantees room
    for two triangles, one vertex and a stack of n_vertices + 16).

    Returns (p, bent, code): the new vertex; bent when the point is off the line of the
    constrained or boundary edge it splits (its star must then be legalised as well:
    legalize_star); code OK, or FAILED if the stack overflowed (cannot happen with that
    room)."""
    P, V, TW, C, VE, ALIVE = M
    AMAX = K.AMAX
    n_tri = CT[N_TRI]
    p = CT[N_V]
    P[p, 0] = px
    P[p, 1] = py
    CT[N_V] = p + 1
    bent = False
    if mode == 1:
        t = e // 3
        split_triangle(V, TW, C, VE, ALIVE, t, n_tri, n_tri + 1, p)
        AMAX[n_tri] = AMAX[t]
        AMAX[n_tri + 1] = AMAX[t]
        stack[0] = 3 * t
        stack[1] = 3 * n_tri
        stack[2] = 3 * (n_tri + 1)
        code, flips = legalize_around(M, p, stack, 3)
        CT[N_TRI] = n_tri + 2
        CT[N_ALIVE] += 2
    else:
        t0 = e // 3
        f = TW[e]
        K.VSEG[p] = C[e] if C[e] > 0 else 0  # the input segment p lies on, if any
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
            CT[N_TRI] = n_tri + 2
            CT[N_ALIVE] += 2
        else:
            CT[N_TRI] = n_tri + 1
            CT[N_ALIVE] += 1
        code, flips = legalize_around(M, p, stack, ns)
    return p, bent, (OK if code == OK else FAILED)


@njit(refcount=False)
def finish_star(M, CT, stack):
    """Phase PH_STAR: legalise the star of CT[PEND_P] (started, or continued from
    stack[:CT[PEND_NS]]).  Flips set CT[BENT]: the triangles they make reach one
    triangle beyond p's star, which the queue step then visits too.  Returns OK, FULL
    (CT[WANT] = W_STACK: grow the stack keeping stack[:CT[PEND_NS]]) or FAILED."""
    p = CT[PEND_P]
    if CT[PEND_NS] == 0:
        code, ns, flips = legalize_star(M, p, stack)
    else:
        code, ns, flips = lawson(M, stack, CT[PEND_NS], LAWSON_STAR)
    if flips > 0:
        CT[BENT] = 1
    CT[PEND_NS] = ns
    if code == FULL:
        CT[WANT] = W_STACK
        CT[WANT_N] = 2 * stack.shape[0]
    return code


@njit(refcount=False)
def angle_bin(M, t, e_deg):
    """(smallest angle of t in degrees, its trace bin: 0 [0,10), 1 [10,20), 2 [20,e), 3)."""
    s2 = tri_quality(M, t)[0]
    ang = math.degrees(math.asin(min(1.0, math.sqrt(s2))))
    if ang < 10.0:
        return ang, 0
    if ang < 20.0:
        return ang, 1
    if ang < e_deg:
        return ang, 2
    return ang, 3


@njit(refcount=False)
def _star_for_queue(M, CT, p, starbuf):
    """The triangles to queue after inserting p: its star and, after a bent constraint
    (CT[BENT]), the triangles across the star's outer edges.  Returns their count, or
    -1 when starbuf is too small (nothing changed)."""
    V = M.V
    TW = M.TW
    ns = star_of(M, p, starbuf)
    if ns == starbuf.shape[0]:
        return -1
    if CT[BENT] != 0:
        m = ns
        for i in range(m):
            t = starbuf[i]
            for k in range(3):
                if V[3 * t + k] == p:
                    g = TW[3 * t + (k + 1) % 3]
                    if g >= 0:
                        if ns >= starbuf.shape[0]:
                            return -1
                        starbuf[ns] = g // 3
                        ns += 1
    return ns


@njit(refcount=False)
def _after_insert(M, K, Q, T, CT, ordered, B, p, starbuf, e_deg, tracing):
    """Phase PH_AFTER: queue the bad triangles around p and update the trace bins.
    Returns OK, or FULL with CT[WANT] (nothing changed) when starbuf, a queue or the
    trace lacks room for them."""
    V = M.V
    BIN = K.BIN
    TR, TK, TT, TS, hist = T
    ns = _star_for_queue(M, CT, p, starbuf)
    if ns < 0:
        CT[WANT] = W_STAR
        CT[WANT_N] = 2 * starbuf.shape[0]
        return FULL
    if CT[Q_SIZE] + ns > Q.HK.shape[0] or CT[A_SIZE] + ns > Q.AT.shape[0]:
        CT[WANT] = W_QUEUE
        CT[WANT_N] = ns
        return FULL
    if tracing and (CT[TR_ROWS] + 1 > TR.shape[0] or CT[TH_SIZE] + ns > TK.shape[0]):
        CT[WANT] = W_TRACE
        CT[WANT_N] = ns
        return FULL
    CT[BENT] = 0
    for i in range(ns):
        t = starbuf[i]
        if maybe_bad(M, K, t, B):       # enqueue queues bad triangles only
            enqueue(M, K, Q, CT, ordered, t, B)
        if tracing:
            ang, nb = angle_bin(M, t, e_deg)
            b = BIN[t]
            if b >= 0:
                hist[b] -= 1
            BIN[t] = nb
            hist[nb] += 1
            CT[TH_SIZE] = _heap_push(TK, TT, TS, CT[TH_SIZE], ang, t, signature(V, t))
    return OK


@njit(refcount=False)
def trace_min(M, T, CT):
    """Current smallest angle: the top of the trace heap after dropping stale entries."""
    TR, TK, TT, TS, hist = T
    while CT[TH_SIZE] > 0:
        t = TT[0]
        if M.ALIVE[t] != 0 and TS[0] == signature(M.V, t):
            return TK[0]
        _, _, _, CT[TH_SIZE] = _heap_pop(TK, TT, TS, CT[TH_SIZE])
    return 90.0


@njit(refcount=False, inline="always")
def _too_short(M, e, min_len2):
    P = M.P
    V = M.V
    a = V[e]
    b = V[nxt(e)]
    dx = P[b, 0] - P[a, 0]
    dy = P[b, 1] - P[a, 1]
    return dx * dx + dy * dy < min_len2


@njit(refcount=False)
def refine_kernel(M, K, Q, T, CT, B, variant, centroid, max_v, max_t, per_target, chunk,
                  stack, starbuf, tracing, min_len2, e_deg):
    """Run the ordered (variant 0) or non-ordered (variant 1) algorithm until done.

    Returns OK (no target left), FULL (CT[WANT]: grow that buffer, then call again; the
    run goes on exactly where it stopped), BUDGET, PAUSE, or FAILED (an internal
    inconsistency).  Backward-LE-Delaunay-Improvement(t) of target CT[CUR_T]: insert the
    point of LEPP(t) until t is gone, the per-target cap or a budget is reached.
    M, K, Q, T: the mesh, marks, queues and trace (tri/state.py); B the criteria.
    """
    P, V, TW, C, VE, ALIVE = M
    HK, HT, HS, AT, AS = Q
    TR = T.TR
    hist = T.hist
    # queue order: 1 worst first (ordered), 0 FIFO (non-ordered), 2 by placement.size_key
    # (variant 3: ordered with the off-centre rule)
    ordered = 1 if variant == 0 else (2 if variant == 3 else 0)
    while True:
        if CT[CUR_T] == NONE:
            if CT[Q_SIZE] == 0 and CT[A_SIZE] == 0:
                return OK
            if CT[Q_OVERFLOW] != 0:
                return FAILED
            if CT[N_V] >= max_v or CT[N_ALIVE] + 2 > max_t:
                return BUDGET
            if CT[SINCE_PAUSE] >= chunk:
                CT[SINCE_PAUSE] = 0
                return PAUSE
            # pop the next target: the shape queue first, then the area queue
            if CT[Q_SIZE] == 0:
                # last in, first out: the triangles just made, next to the last insertion
                # (memory locality: a FIFO here walks the whole mesh and misses the cache)
                CT[A_SIZE] -= 1
                last = (CT[A_HEAD] + CT[A_SIZE]) % AT.shape[0]
                t = AT[last]
                sig = AS[last]
            elif ordered:
                t, sig, key, CT[Q_SIZE] = _heap_pop(HK, HT, HS, CT[Q_SIZE])
            else:
                head = CT[Q_HEAD]
                t = HT[head]
                sig = HS[head]
                CT[Q_HEAD] = (head + 1) % HK.shape[0]
                CT[Q_SIZE] -= 1
            if ALIVE[t] == 0 or signature(V, t) != sig:
                continue
            bad, key2, ex = badness(M, K, t, B)
            if not bad:
                continue
            if ordered == 2 and key2 < 2.0:
                key2 = size_key(M, t)
            CT[CUR_T] = t
            CT[CUR_SIG] = sig
            CT[CUR_TRIES] = 0
            CT[PHASE] = PH_TARGET
        t = CT[CUR_T]
        if CT[PHASE] == PH_TARGET:
            if CT[N_TRI] + 2 > ALIVE.shape[0] or CT[N_V] + 1 > P.shape[0] or \
                    CT[N_V] + 16 > stack.shape[0]:
                CT[WANT] = W_ROOM
                CT[WANT_N] = 2
                return FULL
            mode, e, px, py = choose_point(M, K.APEX, t, centroid, B.keep)
            if mode < 0 or _too_short(M, e, min_len2) or \
                    not insertion_valid(M, mode, e, px, py):
                # the cascade reached the resolution floor, the rounded point would
                # fold the mesh, or there is no point: give this target up (reported)
                CT[N_GIVEN_UP] += 1
                CT[CUR_T] = NONE
                continue
            p, bent, code = insert_steiner(M, K, CT, mode, e, px, py, stack)
            if code != OK:
                return FAILED
            CT[PEND_P] = p
            CT[PEND_NS] = 0
            CT[PHASE] = PH_STAR if bent else PH_AFTER
        if CT[PHASE] == PH_STAR:
            code = finish_star(M, CT, stack)
            if code != OK:
                return code
            CT[PHASE] = PH_AFTER
        # PH_AFTER
        code = _after_insert(M, K, Q, T, CT, ordered, B, CT[PEND_P], starbuf, e_deg, tracing)
        if code != OK:
            return code
        CT[N_INSERTED] += 1
        if tracing:
            r = CT[TR_ROWS]
            TR[r, 0] = CT[N_V]
            TR[r, 1] = trace_min(M, T, CT)
            TR[r, 2] = hist[0]
            TR[r, 3] = hist[1]
            TR[r, 4] = hist[2]
            CT[TR_ROWS] = r + 1
        CT[SINCE_PAUSE] += 1
        CT[CUR_TRIES] += 1
        CT[PHASE] = PH_TARGET
        if signature(V, t) != CT[CUR_SIG]:
            CT[CUR_T] = NONE
        elif CT[CUR_TRIES] >= per_target:
            CT[N_GIVEN_UP] += 1
            CT[CUR_T] = NONE
        elif CT[N_V] >= max_v or CT[N_ALIVE] + 2 > max_t:
            CT[CUR_T] = NONE


@njit(refcount=False)
def scan_bad(M, K, n_tri, B, out, exempt_out, cause_out):
    """Slots of the bad triangles (into `out`) and of the exempt ones (into exempt_out,
    their cause, a criteria.EXEMPT_* code, into cause_out); returns both counts
    (final_scan without its smallest angles)."""
    n, m, smin, smin_ok = final_scan(M, K, n_tri, B, out, exempt_out, cause_out)
    return n, m


@njit(refcount=False)
def final_scan(M, K, n_tri, B, out, exempt_out, cause_out):
    """scan_bad and the smallest angles of quality_summary in one pass (the fused small
    path, tri/small.py): (bad count, exempt count, s2min, s2min_ok), the slots as
    scan_bad writes them, s2min the smallest sin^2 of an angle over the alive triangles
    and s2min_ok over those that are not exempt (1.0 when there is none), from the same
    tri_quality values as quality_summary and maybe_bad (so min_angle(s2min) is
    quality_summary's first result, bit for bit)."""
    ALIVE = M.ALIVE
    n = 0
    m = 0
    smin = 1.0
    smin_ok = 1.0
    for t in range(n_tri):
        if ALIVE[t] == 0:
            continue
        s2, lmax, area2, corner = tri_quality(M, t)
        if s2 < smin:
            smin = s2
        ex = EXEMPT_NONE
        if maybe_bad_q(K, t, B, s2, lmax, area2):     # else neither bad nor exempt
            bad, key, ex = badness(M, K, t, B)
            if bad:
                out[n] = t
                n += 1
            if ex != EXEMPT_NONE:
                exempt_out[m] = t
                cause_out[m] = ex
                m += 1
        if ex == EXEMPT_NONE and s2 < smin_ok:
            smin_ok = s2
    return n, m, smin, smin_ok


@njit(refcount=False, inline="always")
def min_angle(s2min):
    """quality_summary's smallest angle (degrees) from the smallest sin^2."""
    return math.degrees(math.asin(math.sqrt(min(1.0, max(0.0, s2min)))))


@njit(refcount=False)
def round_points(M, APEX, bad, nbad, centroid, keep, RP):
    """All-triangles variant (paper sec. 7), first half of a round: the LEPP point of
    every bad triangle, remembered by the vertices of its edge (slots change), into the
    RoundPoints RP (tri/state.py); MODE -1 where there is no point (split_segments
    `keep`: a degenerate target)."""
    V = M.V
    MODE, PX, PY, EU, EW, EZ = RP
    for i in range(nbad):
        t = bad[i]
        mode, e, px, py = choose_point(M, APEX, t, centroid, keep)
        MODE[i] = mode
        if mode < 0:
            e = 3 * t
        PX[i] = px
        PY[i] = py
        EU[i] = V[e]
        EW[i] = V[nxt(e)]
        EZ[i] = V[prv(e)]


@njit(refcount=False)
def round_insert(M, K, CT, nbad, max_v, max_t, stack, RP, min_len2, i0):
    """Second half of a round: insert the points i0, i0 + 1, ... (a point whose edge or
    triangle is gone already -- the same terminal edge found twice -- is skipped).  The
    driver makes room for every point first.  Returns (code, i, done): OK with the
    points inserted; FULL (CT[WANT] = W_STACK) when the star legalisation of point i ran
    out of stack (grow it keeping stack[:CT[PEND_NS]], call again with i0 = i: the
    legalisation is finished first); FAILED."""
    V = M.V
    ALIVE = M.ALIVE
    MODE, PX, PY, EU, EW, EZ = RP
    done = 0
    i = i0
    if CT[PHASE] == PH_STAR:
        code = finish_star(M, CT, stack)
        if code != OK:
            return code, i, done
        CT[PHASE] = PH_TARGET
        i += 1
    while i < nbad:
        if CT[N_V] >= max_v or CT[N_ALIVE] + 2 > max_t:
            break
        if MODE[i] < 0:
            CT[N_GIVEN_UP] += 1
            i += 1
            continue
        h = find_edge(M, EU[i], EW[i])
        if h < 0 or ALIVE[h // 3] == 0 or (MODE[i] == 1 and V[prv(h)] != EZ[i]):
            i += 1
            continue
        if _too_short(M, h, min_len2) or not insertion_valid(M, MODE[i], h, PX[i], PY[i]):
            CT[N_GIVEN_UP] += 1
            i += 1
            continue
        p, bent, code = insert_steiner(M, K, CT, MODE[i], h, PX[i], PY[i], stack)
        if code != OK:
            return FAILED, i, done
        CT[N_INSERTED] += 1
        done += 1
        if bent:
            CT[PEND_P] = p
            CT[PEND_NS] = 0
            code = finish_star(M, CT, stack)
            if code != OK:
                CT[PHASE] = PH_STAR
                return code, i, done
        i += 1
    return OK, i, done


@njit(refcount=False)
def fill_queue(M, K, Q, CT, ordered, n_tri, B):
    """(Re)build the queues of bad triangles from scratch."""
    CT[Q_HEAD] = 0
    CT[Q_SIZE] = 0
    CT[Q_OVERFLOW] = 0
    CT[A_HEAD] = 0
    CT[A_SIZE] = 0
    for t in range(n_tri):
        if M.ALIVE[t] != 0 and maybe_bad(M, K, t, B):   # enqueue queues bad ones only
            enqueue(M, K, Q, CT, ordered, t, B)


@njit(refcount=False)
def init_trace(M, K, T, CT, n_tri, e_deg):
    """Angle bins of every triangle and the heap of smallest angles (trace=True)."""
    V = M.V
    ALIVE = M.ALIVE
    BIN = K.BIN
    TR, TK, TT, TS, hist = T
    hist[:] = 0
    CT[TH_SIZE] = 0
    for t in range(n_tri):
        if ALIVE[t] == 0:
            BIN[t] = -1
            continue
        ang, nb = angle_bin(M, t, e_deg)
        BIN[t] = nb
        hist[nb] += 1
        if CT[TH_SIZE] < TK.shape[0]:
            CT[TH_SIZE] = _heap_push(TK, TT, TS, CT[TH_SIZE], ang, t, signature(V, t))


@njit(refcount=False)
def quality_summary(M, n_tri, e_deg):
    """(smallest angle in degrees, counts in [0,10), [10,20), [20,e)) over alive triangles.

    Compares sin^2 of each triangle's smallest angle with those of the bin edges: one
    arcsine in all, not one per triangle."""
    ALIVE = M.ALIVE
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
        s2 = tri_quality(M, t)[0]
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
def find_apexes(M, n_tri, shell_rad, small_rad, APEX):
    """APEX[v] = 1 where two constrained edges meet at a domain angle below shell_rad
    (concentric-shell splits), 2 where one such wedge is below small_rad as well (a small
    input angle: tri/criteria.py).

    Each wedge is measured once, from its first corner: the corner whose leaving edge
    (3 t + k) is constrained or on the boundary, where criteria.wedge_angle's clockwise
    walk stops at once.  Every wedge has exactly one such corner, and every corner of a
    wedge gives the same two bounding edges (the same atan2 of the same numbers), so
    APEX is what measuring every corner gave, for about a third of the walks and
    arctangents (the largest part of this pass on small inputs).  A wedge that is
    surely at least max(shell_rad, small_rad) wide (criteria.angle_at_least: most of
    them, 180 degrees along a segment) needs no arctangent at all; the others are
    measured as criteria.wedge_angle measures them, so APEX is the same."""
    V = M.V
    TW = M.TW
    C = M.C
    ALIVE = M.ALIVE
    lim = max(shell_rad, small_rad)
    tan_lim = math.tan(lim) if lim < 1.5 else -1.0   # -1: always measure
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
            e = 3 * t + k
            if onseg[v] and APEX[v] != 2 and (C[e] != 0 or TW[e] < 0):
                found, ux, uy, wx, wy = wedge_vectors(M, t, k)
                if not found or (tan_lim >= 0.0 and angle_at_least(ux, uy, wx, wy, tan_lim)):
                    continue                        # 2 pi, or surely not below lim
                w = vectors_angle(ux, uy, wx, wy)
                if w < small_rad:
                    APEX[v] = 2
                elif w < shell_rad:
                    APEX[v] = 1


@njit(refcount=False)
def progress_measure(M, K, n_tri, B):
    """Work still to do, for stall detection: (shape-bad triangles, the largest area over
    its bound, the summed area over bound of the triangles above their bound).  The run
    progresses while any of the three reaches a new minimum."""
    ALIVE = M.ALIVE
    AMAX = K.AMAX
    nshape = 0.0
    worst = 0.0
    total = 0.0
    for t in range(n_tri):
        if ALIVE[t] == 0:
            continue
        s2, lmax, area2, corner = tri_quality(M, t)
        r = 0.5 * area2 / AMAX[t]
        if r > 1.0:
            total += r
            if r > worst:
                worst = r
        else:
            bad, key, ex = badness(M, K, t, B)
            if bad:
                nshape += 1.0
    return nshape, worst, total
