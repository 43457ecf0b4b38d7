"""Topological flips for sliver removal: 2-3, 3-2 and edge removal (4-4, 5-6, 6-8, 7-10).

Each flip replaces a few inside tetrahedra by others with the same union and is taken
only when it raises the smallest dihedral angle of the tetrahedra it touches (the measure
of the smoothing, tet/optimize.py), every new tetrahedron has positive volume by the exact
orient3d, and the volume and q limits of the caller hold.  No flip removes a subface or
an edge with a subface around it (so never a subsegment): the boundary and the internal
facets stay exactly as they are; every tetrahedron involved is inside (B.IN == 1), and so
is every new one, with their IN label (1 + the volume class of refine3d, one region:
no subface lies between them).  A flip strictly raises the smallest dihedral angle of the set it
replaces, so the sorted list of all dihedral minima grows lexicographically with every
flip and no sequence of flips cycles.

2-3 (face flip)::

               e                      e
              /|\\                   /|\\
             / | \\                 / | \\          face (x, y, z), shared by (x, y, z, e)
            x--+--y      ==>      x--d--y           and the tetrahedron below with d,
             \\ | /                 \\ | /            is replaced by (x, y, d, e),
              \\|/                   \\|/             (y, z, d, e), (z, x, d, e) around
               d       (z behind)    d               the new edge (d, e)

edge removal (3-2 is its case n = 3)::

        b                 the n tetrahedra around edge (a, b), whose ring is
       /|\\                R[0], ..., R[n-1] (counter-clockwise seen from b), become
    R[i]-|-R[k]   ==>     two tetrahedra (a, R[i], R[k], R[j]) and (b, R[i], R[j], R[k])
       \\|/                per triangle (i, k, j) of a triangulation of the ring polygon,
        a                 2n - 4 in all: the triangulation that maximises the smallest
                          dihedral angle, by dynamic programming over the polygon's
                          sub-chains (Klingner and Shewchuk, 2007)

vertex insertion (``insert_star``, sliver removal's last resort)::

    a new vertex p strictly inside a cavity of up to CAV_MAX inside tetrahedra around a
    bad one (grown across the faces, not subfaces, whose tetrahedron with p would stay
    bad) is joined to every boundary face of the cavity; subfaces stay faces (with
    their marks), the union is the same (the volumes add up), no old vertex is lost

The replacement itself (``_replace``) is one routine for every flip and the insertion: it collects the
boundary faces of the old set with their outside twins and face marks, matches every
face of the new tetrahedra to one of them or to another new face (a dry run first, so a
mismatch changes nothing), reuses the old slots, then free slots, then fresh ones, frees
the leftover ones onto W.FREE and sets VT for every vertex.  Kernels return codes.
"""
from typing import NamedTuple

import numpy as np

from .._jit import njit
from .._codes import OK, FULL, FAILED, BUDGET
from .mesh import CT_SLOTS, CT_FREE
from .geometry import vol6
from .improve import tet_measures
from .lepp import edge_ring
from .optimize import apex_near2

MAX_RING = 7            # edge removal for rings of 3 .. MAX_RING tetrahedra
NO_FLIP = 16            # a flip kernel's answer: nothing improving was possible

# counters of flip_pass (COUNTS)
C_23 = 0
C_32 = 1
C_44 = 2
C_EDGE = 3              # edge removals with 5 or more tetrahedra
C_TRIED = 4             # bad tetrahedra looked at


class FlipWork(NamedTuple):
    """Scratch arrays of the flip kernels (small, fixed sizes).

    RING  int32 (16)        tetrahedra around an edge
    R     int32 (16)        the ring vertices
    OLD   int32 (16)        the tetrahedra a flip removes
    NEWV  int32 (4 * 16)    the vertices of the new tetrahedra
    SL    int32 (16)        their slots
    BFK   int32 (3 * 64)    boundary faces of the old set: sorted vertex triples
    BFO   int32 (64)        ... the outside face across
    BFM   int32 (64)        ... the face mark
    USE   int32 (64)        ... matched (dry run)
    LNK   int32 (4 * 16)    the face each new face links to (dry run)
    QDP   float64 (16 * 16) best smallest dihedral of each sub-chain (edge removal)
    KDP   int32 (16 * 16)   its apex
    STK   int32 (64)        sub-chain stack
    NBR   int32 (64)        insertion: the tetrahedron behind each new one's old face
                            (-1: a subface or outside, the cavity cannot grow there)
    CAND  float64 (3 * 16)  insertion: the fixed candidate positions
    The insertion cavity (insert_star) holds up to CAV_MAX = 24 old tetrahedra in OLD
    and up to 64 new ones in NEWV, SL, LNK (BF*: 128 boundary faces).
    """
    RING: np.ndarray
    R: np.ndarray
    OLD: np.ndarray
    NEWV: np.ndarray
    SL: np.ndarray
    BFK: np.ndarray
    BFO: np.ndarray
    BFM: np.ndarray
    USE: np.ndarray
    LNK: np.ndarray
    QDP: np.ndarray
    KDP: np.ndarray
    STK: np.ndarray
    NBR: np.ndarray
    CAND: np.ndarray


def new_flip_work():
    return FlipWork(RING=np.zeros(16, np.int32), R=np.zeros(16, np.int32),
                    OLD=np.zeros(32, np.int32), NEWV=np.zeros(4 * 64, np.int32),
                    SL=np.zeros(64, np.int32), BFK=np.zeros(3 * 128, np.int32),
                    BFO=np.zeros(128, np.int32), BFM=np.zeros(128, np.int32),
                    USE=np.zeros(128, np.int32), LNK=np.zeros(4 * 64, np.int32),
                    QDP=np.zeros(256, np.float64), KDP=np.zeros(256, np.int32),
                    STK=np.zeros(64, np.int32), NBR=np.zeros(64, np.int32),
                    CAND=np.zeros(3 * 16, np.float64))


# --------------------------------------------------------------------------- replacement
@njit(refcount=False, inline="always")
def _face3(T, b, k):
    """The vertices of face k of the tetrahedron at T[b:b+4], sorted."""
    x = T[b + ((k + 1) & 3)]
    y = T[b + ((k + 2) & 3)]
    z = T[b + ((k + 3) & 3)]
    if x > y:
        x, y = y, x
    if y > z:
        y, z = z, y
    if x > y:
        x, y = y, x
    return x, y, z


@njit(refcount=False)
def _in_old(OLD, nold, u):
    for i in range(nold):
        if OLD[i] == u:
            return True
    return False


@njit(refcount=False)
def _replace(S, W, CT, B, FW, nold, nnew):
    """Replace the inside tetrahedra FW.OLD[:nold] by the tetrahedra FW.NEWV[:4 nnew]
    (positive, the same union).  Returns OK, FULL (no slot for the new ones: grow the
    tetrahedron arrays; nothing changed) or FAILED (the faces do not match; nothing
    changed)."""
    T = S.T
    NB = S.NB
    FM = B.FM
    OLD = FW.OLD
    NEWV = FW.NEWV
    BFK = FW.BFK
    BFO = FW.BFO
    BFM = FW.BFM
    USE = FW.USE
    LNK = FW.LNK
    # boundary faces of the old set
    nbf = 0
    for i in range(nold):
        t = OLD[i]
        b = 4 * t
        for k in range(4):
            g = NB[b + k]
            if _in_old(OLD, nold, g >> 2):
                continue
            x, y, z = _face3(T, b, k)
            BFK[3 * nbf] = x
            BFK[3 * nbf + 1] = y
            BFK[3 * nbf + 2] = z
            BFO[nbf] = g
            BFM[nbf] = FM[b + k]
            USE[nbf] = 0
            nbf += 1
    # dry run: every new face to a boundary face (LNK = -2 - index) or to another new
    # face (LNK = 4 j + l, both ways)
    for f in range(4 * nnew):
        LNK[f] = -1
    for i in range(nnew):
        b = 4 * i
        for k in range(4):
            f = b + k
            if LNK[f] != -1:
                continue
            x, y, z = _face3(NEWV, b, k)
            hit = -1
            for j in range(nbf):
                if USE[j] == 0 and BFK[3 * j] == x and BFK[3 * j + 1] == y and \
                        BFK[3 * j + 2] == z:
                    hit = j
                    break
            if hit >= 0:
                USE[hit] = 1
                LNK[f] = -2 - hit
                continue
            for j in range(i + 1, nnew):
                bj = 4 * j
                for l in range(4):
                    g = bj + l
                    if LNK[g] != -1:
                        continue
                    x2, y2, z2 = _face3(NEWV, bj, l)
                    if x2 == x and y2 == y and z2 == z:
                        hit = g
                        break
                if hit >= 0:
                    break
            if hit < 0:
                return FAILED
            LNK[f] = hit
            LNK[hit] = f
    for j in range(nbf):
        if USE[j] == 0:
            return FAILED
    # slots
    extra = nnew - nold
    if extra > 0 and extra > CT[CT_FREE] + (S.ALIVE.shape[0] - CT[CT_SLOTS]):
        return FULL
    SL = FW.SL
    for i in range(nnew):
        if i < nold:
            SL[i] = OLD[i]
        elif CT[CT_FREE] > 0:
            CT[CT_FREE] -= 1
            SL[i] = W.FREE[CT[CT_FREE]]
        else:
            SL[i] = CT[CT_SLOTS]
            CT[CT_SLOTS] += 1
    lab = B.IN[OLD[0]]       # the old ones are of one region: no subface between them
    for i in range(nnew, nold):
        t = OLD[i]
        S.ALIVE[t] = 0
        B.IN[t] = 0
        for k in range(4):
            T[4 * t + k] = -1
            NB[4 * t + k] = -1
            FM[4 * t + k] = 0
        W.FREE[CT[CT_FREE]] = t
        CT[CT_FREE] += 1
    for i in range(nnew):
        s = SL[i]
        S.ALIVE[s] = 1
        B.IN[s] = lab
        for k in range(4):
            T[4 * s + k] = NEWV[4 * i + k]
    for i in range(nnew):
        s = SL[i]
        for k in range(4):
            f = 4 * s + k
            h = LNK[4 * i + k]
            if h <= -2:
                j = -2 - h
                o = BFO[j]
                NB[f] = o
                NB[o] = f
                FM[f] = BFM[j]
            else:
                NB[f] = 4 * SL[h >> 2] + (h & 3)
                FM[f] = 0
            S.VT[T[f]] = s
    return OK


# --------------------------------------------------------------------------- measures
@njit(refcount=False)
def _score(P, a, b, c, d, qmin, vlim):
    """Smallest dihedral angle (degrees) of tetrahedron (a, b, c, d), or -1 if it is
    not positive (exact), its q is below qmin or its volume above vlim."""
    if vol6(P, a, b, c, d) <= 0.0:
        return -1.0
    q, dmin, dmax, rho, vol = tet_measures(P, a, b, c, d)
    if q < qmin or vol > vlim:
        return -1.0
    return dmin


@njit(refcount=False)
def _old_measures(P, T, OLD, nold):
    """(smallest dihedral, smallest q, largest volume) of the tetrahedra OLD[:nold]."""
    s = 180.0
    sq = 1.0
    sv = 0.0
    for i in range(nold):
        b = 4 * OLD[i]
        q, dmin, dmax, rho, vol = tet_measures(P, T[b], T[b + 1], T[b + 2], T[b + 3])
        s = min(s, dmin)
        sq = min(sq, q)
        sv = max(sv, vol)
    return s, sq, sv


# --------------------------------------------------------------------------- 2-3
@njit(refcount=False)
def flip23(S, W, CT, B, FW, t, k, qfloor, vmax, gain_min):
    """Flip face k of inside tetrahedron t (the face opposite T[4t + k]) into three
    tetrahedra around the edge joining the two opposite vertices (module docstring).
    Returns (OK, gain in degrees), (NO_FLIP, 0) when the face is a subface, the other
    side is not inside, a new tetrahedron would not be positive or the flip does not
    raise the smallest dihedral angle by more than gain_min degrees (0 in the
    optimisation; -inf takes every valid flip, for the tests), or (FULL, 0)."""
    T = S.T
    b = 4 * t
    f = b + k
    if B.IN[t] == 0 or B.FM[f] != 0:
        return NO_FLIP, 0.0
    g = S.NB[f]
    u = g >> 2
    if B.IN[u] != B.IN[t]:
        return NO_FLIP, 0.0
    d = T[f]
    e = T[g]
    # (x, y, z) counter-clockwise seen from e (the outside of t across face k)
    if k == 0:
        x = T[b + 1]
        y = T[b + 2]
        z = T[b + 3]
    elif k == 1:
        x = T[b]
        y = T[b + 3]
        z = T[b + 2]
    elif k == 2:
        x = T[b]
        y = T[b + 1]
        z = T[b + 3]
    else:
        x = T[b]
        y = T[b + 2]
        z = T[b + 1]
    OLD = FW.OLD
    OLD[0] = t
    OLD[1] = u
    s0, q0, v0 = _old_measures(S.P, T, OLD, 2)
    qmin = min(qfloor, q0)
    vlim = max(vmax, v0) if vmax > 0.0 else np.inf
    s0 = s0 + gain_min
    P = S.P
    s1 = _score(P, x, y, d, e, qmin, vlim)
    if s1 < 0.0 or s1 <= s0:
        return NO_FLIP, 0.0
    s2 = _score(P, y, z, d, e, qmin, vlim)
    if s2 < 0.0 or s2 <= s0:
        return NO_FLIP, 0.0
    s3 = _score(P, z, x, d, e, qmin, vlim)
    if s3 < 0.0 or s3 <= s0:
        return NO_FLIP, 0.0
    NEWV = FW.NEWV
    NEWV[0] = x
    NEWV[1] = y
    NEWV[2] = d
    NEWV[3] = e
    NEWV[4] = y
    NEWV[5] = z
    NEWV[6] = d
    NEWV[7] = e
    NEWV[8] = z
    NEWV[9] = x
    NEWV[10] = d
    NEWV[11] = e
    code = _replace(S, W, CT, B, FW, 2, 3)
    if code != OK:
        return code, 0.0
    return OK, min(s1, s2, s3) - (s0 - gain_min)


# --------------------------------------------------------------------------- edge removal
@njit(refcount=False)
def _ring_of(S, B, FW, t, a, b):
    """The ring of edge (a, b) of tetrahedron t: the tetrahedra into FW.OLD, the ring
    vertices into FW.R, counter-clockwise seen from b after (a, b) may be swapped.
    Returns (n, a, b), n = 0 if the edge cannot be removed (a tetrahedron around it is
    not inside, a face around it is a subface, or more than MAX_RING tetrahedra)."""
    T = S.T
    NB = S.NB
    RING = FW.RING
    n = edge_ring(T, NB, t, a, b, RING)
    if n < 3 or n > MAX_RING:
        return 0, a, b
    R = FW.R
    for i in range(n):
        u = RING[i]
        if B.IN[u] == 0 or B.IN[u] != B.IN[t]:
            return 0, a, b
        FW.OLD[i] = u
        bu = 4 * u
        # the face shared with the next tetrahedron of the ring holds a, b and R[i]
        w = RING[(i + 1) % n]
        r = -1
        for k in range(4):
            v = T[bu + k]
            if v == a or v == b:
                continue
            if (NB[bu + k] >> 2) == w:
                if B.FM[bu + k] != 0:
                    return 0, a, b
            else:
                r = v      # not opposite the shared face: the shared face has r
        if r < 0:
            return 0, a, b
        R[i] = r
    # orientation: (a, b, R[n-1], R[0]) is tetrahedron RING[0]
    if vol6(S.P, a, b, R[n - 1], R[0]) < 0.0:
        a, b = b, a
    return n, a, b


@njit(refcount=False)
def remove_edge(S, W, CT, B, FW, t, a, b, qfloor, vmax, gain_min):
    """Remove edge (a, b) of inside tetrahedron t: the n tetrahedra around it (3 <= n <=
    MAX_RING) become the 2n - 4 of the best triangulation of its ring (module
    docstring) if that raises the smallest dihedral angle by more than gain_min
    degrees.  Returns (OK, n, gain in degrees), (NO_FLIP, n, 0) or (FULL, n, 0)."""
    n, a, b = _ring_of(S, B, FW, t, a, b)
    if n == 0:
        return NO_FLIP, 0, 0.0
    P = S.P
    s0, q0, v0 = _old_measures(P, S.T, FW.OLD, n)
    qmin = min(qfloor, q0)
    vlim = max(vmax, v0) if vmax > 0.0 else np.inf
    gain = s0
    s0 = s0 + gain_min
    R = FW.R
    Q = FW.QDP
    K = FW.KDP
    # Q[i, j]: the best smallest dihedral over triangulations of the chain R[i..j]
    # (with a and b); chains of two vertices are free
    for i in range(n - 1):
        Q[i * 16 + i + 1] = 180.0
    for span in range(2, n):
        for i in range(0, n - span):
            j = i + span
            best = -1.0
            bk = -1
            for k in range(i + 1, j):
                m = min(Q[i * 16 + k], Q[k * 16 + j])
                if m < 0.0 or m <= best or m <= s0:
                    continue
                s = _score(P, a, R[i], R[k], R[j], qmin, vlim)
                if s < 0.0 or s <= best or s <= s0:
                    continue
                s2 = _score(P, b, R[i], R[j], R[k], qmin, vlim)
                if s2 < 0.0:
                    continue
                s = min(s, s2, m)
                if s > best:
                    best = s
                    bk = k
            Q[i * 16 + j] = best
            K[i * 16 + j] = bk
    s1 = Q[n - 1]
    if s1 < 0.0 or s1 <= s0:        # -1: no valid triangulation better than s0
        return NO_FLIP, n, 0.0
    # the triangles, from the chain stack
    STK = FW.STK
    NEWV = FW.NEWV
    top = 0
    STK[0] = 0
    STK[1] = n - 1
    top = 2
    m = 0
    while top > 0:
        j = STK[top - 1]
        i = STK[top - 2]
        top -= 2
        if j - i < 2:
            continue
        k = K[i * 16 + j]
        NEWV[4 * m] = a
        NEWV[4 * m + 1] = R[i]
        NEWV[4 * m + 2] = R[k]
        NEWV[4 * m + 3] = R[j]
        NEWV[4 * m + 4] = b
        NEWV[4 * m + 5] = R[i]
        NEWV[4 * m + 6] = R[j]
        NEWV[4 * m + 7] = R[k]
        m += 2
        STK[top] = i
        STK[top + 1] = k
        STK[top + 2] = k
        STK[top + 3] = j
        top += 4
    code = _replace(S, W, CT, B, FW, n, m)
    if code != OK:
        return code, n, 0.0
    return OK, n, s1 - gain


# --------------------------------------------------------------------------- the pass
@njit(refcount=False)
def _dmin(P, T, t):
    b = 4 * t
    q, dmin, dmax, rho, vol = tet_measures(P, T[b], T[b + 1], T[b + 2], T[b + 3])
    return dmin


@njit(refcount=False)
def flip_pass(S, W, CT, B, FW, LIST, n, start, target, qfloor, vmax, gain_min, COUNTS):
    """Try flips on the tetrahedra LIST[start:n] whose smallest dihedral angle is below
    target (degrees): the removal of each of its six edges, then the 2-3 flip of each
    of its four faces; the first improving one is taken.  The new tetrahedra still
    below target are appended to LIST (while it has room) and tried in turn (slot t
    may hold one of them).  Counts go
    to COUNTS (C_23, C_32, C_44, C_EDGE, C_TRIED).  Returns (OK, n, n) when done or
    (FULL, i, n): grow the tetrahedron arrays and call again from i."""
    P = S.P
    T = S.T
    cap = LIST.shape[0]
    i = start
    while i < n:
        t = LIST[i]
        if S.ALIVE[t] == 0 or B.IN[t] == 0:
            i += 1
            continue
        if _dmin(P, T, t) >= target:
            i += 1
            continue
        COUNTS[C_TRIED] += 1
        done = False
        bt = 4 * t
        for e in range(6):
            ia = 0 if e < 3 else 1 if e < 5 else 2
            ib = (e + 1) if e < 3 else (e - 1) if e < 5 else 3
            a = T[bt + ia]
            b = T[bt + ib]
            code, m, gain = remove_edge(S, W, CT, B, FW, t, a, b, qfloor, vmax, gain_min)
            if code == FULL:
                return FULL, i, n
            if code == OK:
                if m == 3:
                    COUNTS[C_32] += 1
                elif m == 4:
                    COUNTS[C_44] += 1
                else:
                    COUNTS[C_EDGE] += 1
                nn = 2 * m - 4
                for j in range(nn):
                    s = FW.SL[j]
                    if n < cap and _dmin(P, T, s) < target:
                        LIST[n] = s
                        n += 1
                done = True
                break
        if not done:
            for k in range(4):
                code, gain = flip23(S, W, CT, B, FW, t, k, qfloor, vmax, gain_min)
                if code == FULL:
                    return FULL, i, n
                if code == OK:
                    COUNTS[C_23] += 1
                    for j in range(3):
                        s = FW.SL[j]
                        if n < cap and _dmin(P, T, s) < target:
                            LIST[n] = s
                            n += 1
                    done = True
                    break
        i += 1
    return OK, n, n


# --------------------------------------------------------------------------- vertex insertion
C_INSERT = 5            # vertices inserted by insert_pass
CAV_MAX = 24            # tetrahedra in an insertion cavity (FlipWork: OLD, NEWV, BF*)


@njit(refcount=False)
def _cavity_star(S, B, FW, t, nv, need, qmin, vlim):
    """The cavity for vertex nv (at S.P[nv]) seeded with inside tetrahedron t and its
    inside neighbours across faces that are not subfaces, grown across every boundary
    face (not a subface, inside behind it, at most CAV_MAX tetrahedra) whose new
    tetrahedron with nv would score below `need`: the old set in FW.OLD, the new
    tetrahedra (each boundary face with nv in place of the vertex across it) in
    FW.NEWV.  Returns (nold, m, smallest dihedral of the new ones); -1 when one is not
    positive, breaks the limits, the volumes do not add up to the cavity's (a star
    that wraps twice) or an old vertex would be left inside (the star has no edge to
    it)."""
    T = S.T
    NB = S.NB
    P = S.P
    lab = B.IN[t]
    OLD = FW.OLD
    NEWV = FW.NEWV
    NBR = FW.NBR
    OLD[0] = t
    nold = 1
    bt = 4 * t
    for k in range(4):
        if B.FM[bt + k] != 0:
            continue
        u = NB[bt + k] >> 2
        if B.IN[u] != lab or _in_old(OLD, nold, u):
            continue
        OLD[nold] = u
        nold += 1
    while True:
        m = 0
        for i in range(nold):
            bi = 4 * OLD[i]
            for k in range(4):
                u = NB[bi + k] >> 2
                if _in_old(OLD, nold, u):
                    continue
                if m == NBR.shape[0]:
                    return nold, m, -1.0
                for j in range(4):
                    NEWV[4 * m + j] = T[bi + j]
                NEWV[4 * m + k] = nv
                NBR[m] = u if B.FM[bi + k] == 0 and B.IN[u] == lab else -1
                m += 1
        grown = False
        smin = 180.0
        for j in range(m):
            b = 4 * j
            x = _score(P, NEWV[b], NEWV[b + 1], NEWV[b + 2], NEWV[b + 3], qmin, vlim)
            if (x < 0.0 or x < need) and NBR[j] >= 0 and nold < CAV_MAX and \
                    not _in_old(OLD, nold, NBR[j]):
                OLD[nold] = NBR[j]
                nold += 1
                grown = True
            if x < 0.0:
                smin = -1.0
            elif smin >= 0.0:
                smin = min(smin, x)
        if not grown:
            break
    if smin < 0.0:
        return nold, m, -1.0
    # the star wraps the cavity once: the volumes add up (all are positive)
    v_old = 0.0
    for i in range(nold):
        bi = 4 * OLD[i]
        v_old += vol6(P, T[bi], T[bi + 1], T[bi + 2], T[bi + 3])
    v_new = 0.0
    for j in range(m):
        b = 4 * j
        v_new += vol6(P, NEWV[b], NEWV[b + 1], NEWV[b + 2], NEWV[b + 3])
    if abs(v_new - v_old) > 1e-9 * v_old:
        return nold, m, -1.0
    # every old vertex stays a vertex (is on a boundary face)
    for i in range(nold):
        bi = 4 * OLD[i]
        for k in range(4):
            w = T[bi + k]
            found = False
            for j in range(4 * m):
                if NEWV[j] == w:
                    found = True
                    break
            if not found:
                return nold, m, -1.0
    return nold, m, smin


@njit(refcount=False)
def _far_from_all(P, NEWV, m, nv, floor2):
    """The new vertex nv of the new tetrahedra NEWV[:4m] is at least sqrt(floor2) from
    every other vertex: from every vertex and every face opposite it in the new
    tetrahedra (optimize.apex_near2; a vertex outside the cavity is at least the
    distance to such a face away)."""
    if floor2 <= 0.0:
        return True
    for j in range(m):
        b = 4 * j
        k = 0
        while k < 3 and NEWV[b + k] != nv:
            k += 1
        e, h = apex_near2(P, nv, NEWV[b + ((k + 1) & 3)], NEWV[b + ((k + 2) & 3)],
                          NEWV[b + ((k + 3) & 3)])
        if e < floor2 or h < floor2:
            return False
    return True


@njit(refcount=False)
def insert_star(S, W, CT, B, FW, t, nv, qfloor, vmax, gain_min, n_random, seed, floor2):
    """Insert the new vertex nv into a cavity around inside tetrahedron t
    (_cavity_star): every boundary face of the cavity (subfaces among them, which keep
    their marks) is joined to nv (module docstring).  nv goes to the best of a few
    candidates -- the centroid of t with its neighbours, their centroids, the apex of a
    regular tetrahedron on each subface of t and the mean of two such apexes -- and
    random points around the best so far (a quarter of t's mean edge, halved every
    eighth try); a candidate counts only if every new tetrahedron is positive by the
    exact orient3d (so nv lies strictly inside the cavity, off every subface) and within
    the q and volume limits (those of the cavity if weaker).  Taken if the smallest
    dihedral angle of the new tetrahedra exceeds t's by more than gain_min degrees
    (and so every old one's: t is in the cavity), and a candidate within the
    resolution floor sqrt(floor2) of another vertex does not count (_far_from_all;
    floor2 = 0: no floor).  Returns (OK, gain, seed), (NO_FLIP,
    0, seed) or (FULL, 0, seed): no slot (grow the tetrahedron arrays; nothing
    changed).  S.P needs room for nv."""
    T = S.T
    NB = S.NB
    P = S.P
    lab = B.IN[t]
    if lab == 0:
        return NO_FLIP, 0.0, seed
    bt = 4 * t
    q0, s0, dmax0, rho0, v0 = tet_measures(P, T[bt], T[bt + 1], T[bt + 2], T[bt + 3])
    need = s0 + gain_min
    # candidates around t and its neighbours
    OLD = FW.OLD
    OLD[0] = t
    nold = 1
    for k in range(4):
        u = NB[bt + k] >> 2
        if B.FM[bt + k] == 0 and B.IN[u] == lab and not _in_old(OLD, nold, u):
            OLD[nold] = u
            nold += 1
    cx = 0.0
    cy = 0.0
    cz = 0.0
    for i in range(nold):
        bi = 4 * OLD[i]
        for k in range(4):
            cx += 0.25 * P[T[bi + k], 0] / nold
            cy += 0.25 * P[T[bi + k], 1] / nold
            cz += 0.25 * P[T[bi + k], 2] / nold
    base = FW.CAND
    nb = 0
    for i in range(nold):
        bi = 4 * OLD[i]
        for c in range(3):
            base[3 * nb + c] = 0.25 * (P[T[bi], c] + P[T[bi + 1], c] + P[T[bi + 2], c] +
                                       P[T[bi + 3], c])
        nb += 1
    base[3 * nb] = cx
    base[3 * nb + 1] = cy
    base[3 * nb + 2] = cz
    nb += 1
    nap = 0
    ax = 0.0
    ay = 0.0
    az = 0.0
    le = 0.0
    for i in range(3):
        for j in range(i + 1, 4):
            a = T[bt + i]
            c = T[bt + j]
            le += np.sqrt((P[a, 0] - P[c, 0]) ** 2 + (P[a, 1] - P[c, 1]) ** 2 +
                          (P[a, 2] - P[c, 2]) ** 2)
    le /= 6.0
    for k in range(4):
        if B.FM[bt + k] == 0:
            continue
        x = T[bt + ((k + 1) & 3)]
        y = T[bt + ((k + 2) & 3)]
        z = T[bt + ((k + 3) & 3)]
        ux = P[y, 0] - P[x, 0]
        uy = P[y, 1] - P[x, 1]
        uz = P[y, 2] - P[x, 2]
        vx = P[z, 0] - P[x, 0]
        vy = P[z, 1] - P[x, 1]
        vz = P[z, 2] - P[x, 2]
        nx = uy * vz - uz * vy
        ny = uz * vx - ux * vz
        nz = ux * vy - uy * vx
        nn = np.sqrt(nx * nx + ny * ny + nz * nz)
        if not nn > 0.0:
            continue
        gx = (P[x, 0] + P[y, 0] + P[z, 0]) / 3.0
        gy = (P[x, 1] + P[y, 1] + P[z, 1]) / 3.0
        gz = (P[x, 2] + P[y, 2] + P[z, 2]) / 3.0
        w = T[bt + k]
        if nx * (P[w, 0] - gx) + ny * (P[w, 1] - gy) + nz * (P[w, 2] - gz) < 0.0:
            nn = -nn
        e = (np.sqrt(ux * ux + uy * uy + uz * uz) + np.sqrt(vx * vx + vy * vy + vz * vz) +
             np.sqrt((P[z, 0] - P[y, 0]) ** 2 + (P[z, 1] - P[y, 1]) ** 2 +
                     (P[z, 2] - P[y, 2]) ** 2)) / 3.0
        h = 0.8165 * e / nn
        base[3 * nb] = gx + h * nx
        base[3 * nb + 1] = gy + h * ny
        base[3 * nb + 2] = gz + h * nz
        ax += base[3 * nb]
        ay += base[3 * nb + 1]
        az += base[3 * nb + 2]
        nb += 1
        nap += 1
    if nap == 2:
        base[3 * nb] = 0.5 * ax
        base[3 * nb + 1] = 0.5 * ay
        base[3 * nb + 2] = 0.5 * az
        nb += 1
    vlim = max(vmax, v0) if vmax > 0.0 else np.inf
    qmin = min(qfloor, q0)
    best = -1.0
    bx = cx
    by = cy
    bz = cz
    for j in range(nb + n_random):
        if j < nb:
            px = base[3 * j]
            py = base[3 * j + 1]
            pz = base[3 * j + 2]
        else:
            r = 0.25 * le * 0.5 ** ((j - nb) // 8)
            seed ^= (seed << 13) & 0xFFFFFFFF
            seed ^= seed >> 17
            seed ^= (seed << 5) & 0xFFFFFFFF
            px = bx + r * ((seed & 0x3FF) / 512.0 - 1.0)
            py = by + r * (((seed >> 10) & 0x3FF) / 512.0 - 1.0)
            pz = bz + r * (((seed >> 20) & 0x3FF) / 512.0 - 1.0)
        P[nv, 0] = px
        P[nv, 1] = py
        P[nv, 2] = pz
        nold, m, s = _cavity_star(S, B, FW, t, nv, need, qmin, vlim)
        if s > best and _far_from_all(P, FW.NEWV, m, nv, floor2):
            best = s
            bx = px
            by = py
            bz = pz
    if best < 0.0 or best <= need:
        return NO_FLIP, 0.0, seed
    P[nv, 0] = bx
    P[nv, 1] = by
    P[nv, 2] = bz
    nold, m, s = _cavity_star(S, B, FW, t, nv, need, qmin, vlim)
    code = _replace(S, W, CT, B, FW, nold, m)
    if code != OK:
        return code, 0.0, seed
    S.ID[nv] = nv - 1
    return OK, s - s0, seed


@njit(refcount=False)
def insert_pass(S, W, CT, B, FW, LIST, n, start, target, qfloor, vmax, gain_min, nv,
                max_nv, cap_nv, n_random, seed, COUNTS, NEWVS, k0, floor2):
    """insert_star on the tetrahedra LIST[start:n] still below target (degrees), new
    vertices nv, nv + 1, ... up to max_nv (the vertex budget) into NEWVS[k0:].  Returns
    (code, i, nv, seed, k): OK when done, BUDGET at max_nv, FULL at i (grow the vertex
    arrays if nv == cap_nv, else the tetrahedron arrays, and call again from i).
    floor2: the resolution floor, squared (insert_star)."""
    P = S.P
    T = S.T
    k = k0
    i = start
    while i < n:
        t = LIST[i]
        if S.ALIVE[t] == 0 or B.IN[t] == 0 or _dmin(P, T, t) >= target:
            i += 1
            continue
        if nv >= max_nv:
            return BUDGET, i, nv, seed, k
        if nv >= cap_nv:
            return FULL, i, nv, seed, k
        code, gain, seed = insert_star(S, W, CT, B, FW, t, nv, qfloor, vmax, gain_min,
                                       n_random, seed, floor2)
        if code == FULL:
            return FULL, i, nv, seed, k
        if code == OK:
            COUNTS[C_INSERT] += 1
            NEWVS[k] = nv
            k += 1
            nv += 1
        i += 1
    return OK, n, nv, seed, k
