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

The replacement itself (``_replace``) is one routine for every flip: it collects the
boundary faces of the old set with their outside twins and face marks, matches every
face of the new tetrahedra to one of them or to another new face (a dry run first, so a
mismatch changes nothing), reuses the old slots, then free slots, then fresh ones, frees
the leftover ones onto W.FREE and sets VT for every vertex.  Kernels return codes.
"""
from typing import NamedTuple

import numpy as np

from .._jit import njit
from .._codes import OK, FULL, FAILED
from .mesh import CT_SLOTS, CT_FREE
from .geometry import vol6
from .improve import tet_measures
from .lepp import edge_ring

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


def new_flip_work():
    return FlipWork(RING=np.zeros(16, np.int32), R=np.zeros(16, np.int32),
                    OLD=np.zeros(16, np.int32), NEWV=np.zeros(64, np.int32),
                    SL=np.zeros(16, np.int32), BFK=np.zeros(192, np.int32),
                    BFO=np.zeros(64, np.int32), BFM=np.zeros(64, np.int32),
                    USE=np.zeros(64, np.int32), LNK=np.zeros(64, np.int32),
                    QDP=np.zeros(256, np.float64), KDP=np.zeros(256, np.int32),
                    STK=np.zeros(64, np.int32))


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
