"""Topology of the 3D engine: the first tetrahedron and cavity retriangulation.

This module only cares about topology: it never reads a coordinate.  The callers
(tet/delaunay.py) decide with predicates which tetrahedra form a cavity and hand over
its boundary faces.
"""
import numpy as np

from .._jit import njit
from .._codes import NONE
from .mesh import INF, CT_SLOTS, CT_FREE, CT_LAST, CT_STAMP


@njit(refcount=False)
def _link_by_edge(NB, HK, HV, HS, stamp, u, v, f):
    """Face f of a new tetrahedron contains the new vertex and the edge (u, v); its twin
    is the other new face with that edge.  The first of the two is parked in the hash
    table, the second links both.  Returns False if the table is full (cannot happen
    when the caller sized it to at least twice the number of edges)."""
    a = np.int64(min(u, v))
    b = np.int64(max(u, v))
    key = (a << 31) | b                      # vertex ids < 2^31: no overflow
    mask = HK.shape[0] - 1
    h = ((a * 73856093) ^ (b * 19349663)) & mask
    for _ in range(HK.shape[0]):
        if HS[h] != stamp:
            HS[h] = stamp
            HK[h] = key
            HV[h] = f
            return True
        if HK[h] == key:
            g = HV[h]
            NB[f] = g
            NB[g] = f
            HK[h] = -1  # used up (the edge has exactly two such faces)
            return True
        h = (h + 1) & mask
    return False


@njit(refcount=False)
def init_simplex(S, W, CT, a, b, c, d):
    """The tetrahedron (a, b, c, d), which the caller knows has positive volume, closed by
    four infinite tetrahedra: slots 0..4.

    Infinite tetrahedron 1 + k replaces vertex k of (a, b, c, d) by INF and swaps two
    others, so that INF replaced by a point beyond face k gives positive volume.
    """
    T = S.T
    NB = S.NB
    T[0] = a
    T[1] = b
    T[2] = c
    T[3] = d
    for k in range(4):
        s = 1 + k
        for j in range(4):
            T[4 * s + j] = T[j]
        T[4 * s + k] = INF
        # swap the two slots after k (cyclically) other than k itself
        i1 = (k + 1) % 4
        i2 = (k + 2) % 4
        tmp = T[4 * s + i1]
        T[4 * s + i1] = T[4 * s + i2]
        T[4 * s + i2] = tmp
    # twins by brute force over the 20 faces (a face is its vertex set)
    for f in range(20):
        NB[f] = NONE
    for f in range(20):
        if NB[f] != NONE:
            continue
        t = f >> 2
        k = f & 3
        for g in range(f + 1, 20):
            u = g >> 2
            if u == t or NB[g] != NONE:
                continue
            j = g & 3
            same = 0
            for x in range(4):
                if x == k:
                    continue
                w = T[4 * t + x]
                for y in range(4):
                    if y != j and T[4 * u + y] == w:
                        same += 1
            if same == 3:
                NB[f] = g
                NB[g] = f
                break
    for s in range(5):
        S.ALIVE[s] = 1
        for j in range(4):
            S.VT[T[4 * s + j]] = s
    CT[CT_SLOTS] = 5
    CT[CT_FREE] = 0
    CT[CT_LAST] = 0
    return 0


@njit(refcount=False)
def fill_cavity(S, W, CT, p, ncav, nbf):
    """Replace the cavity W.CAV[:ncav] by the tetrahedra joining p to its boundary faces.

    Boundary face i of the cavity was face W.BK[i] of a cavity tetrahedron whose vertices,
    with that slot set to p, are W.BV[4i:4i+4] (so the new tetrahedron keeps its
    orientation); W.BO[i] is the face outside across it.  The new tetrahedra take the
    cavity's slots first, then free slots, then fresh ones; leftover cavity slots are
    freed.  The faces through p are linked pairwise through the edge they share with the
    boundary (the edge hash W.HK/HV/HS, stamped with CT[CT_STAMP]).  The caller has
    checked that the slots and the hash suffice.  Returns the last new tetrahedron.
    """
    T = S.T
    NB = S.NB
    VT = S.VT
    ALIVE = S.ALIVE
    CAV = W.CAV
    BV = W.BV
    BK = W.BK
    BO = W.BO
    FREE = W.FREE
    stamp = CT[CT_STAMP]
    s = NONE
    for i in range(nbf):
        if i < ncav:
            s = CAV[i]
        elif CT[CT_FREE] > 0:
            CT[CT_FREE] -= 1
            s = FREE[CT[CT_FREE]]
        else:
            s = CT[CT_SLOTS]
            CT[CT_SLOTS] += 1
        base = 4 * s
        k = BK[i]
        for j in range(4):
            T[base + j] = BV[4 * i + j]
        ALIVE[s] = 1
        o = BO[i]
        NB[base + k] = o
        NB[o] = base + k
        for j in range(4):
            VT[T[base + j]] = s
            if j == k:
                continue
            # face j holds p and the edge of the two slots other than j and k
            x = (j + 1) & 3
            if x == k:
                x = (x + 1) & 3
            y = (x + 1) & 3
            while y == k or y == j:
                y = (y + 1) & 3
            _link_by_edge(NB, W.HK, W.HV, W.HS, stamp, T[base + x], T[base + y], base + j)
    for i in range(nbf, ncav):
        t = CAV[i]
        ALIVE[t] = 0
        FREE[CT[CT_FREE]] = t
        CT[CT_FREE] += 1
    return s
