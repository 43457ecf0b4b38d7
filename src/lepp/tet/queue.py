"""The queue of bad tetrahedra of the 3D improvement (refine3d._Improver) in arrays: a
binary min-heap ordered by (key, sequence number), each entry the slot and the four
vertices the tetrahedron had when it was pushed (an entry is stale once the slot holds
other vertices: lazy deletion).  The same order as heapq on (key, seq, slot, verts)
tuples, without a Python object per entry.

    HK  float64 (cap)     key (q for the ordered variant, the sequence number else)
    HS  int64 (cap)       sequence number (ties of key: first pushed first)
    HT  int32 (cap)       slot
    HV  int32 (4 cap)     the slot's vertices at push time
    HN  int64 (2)         HN[0] entries, HN[1] sequence numbers given out

The driver owns the capacity: ``push_bad`` answers FULL (nothing pushed) when the
entries might not fit.
"""
from typing import NamedTuple

import numpy as np

from .._jit import njit
from .._codes import OK, FULL
from .improve import badness


class Heap(NamedTuple):
    HK: np.ndarray
    HS: np.ndarray
    HT: np.ndarray
    HV: np.ndarray
    HN: np.ndarray


def new_heap(cap):
    return Heap(HK=np.zeros(cap), HS=np.zeros(cap, np.int64), HT=np.zeros(cap, np.int32),
                HV=np.zeros(4 * cap, np.int32), HN=np.zeros(2, np.int64))


def grow_heap(H, need):
    cap = max(len(H.HK) + len(H.HK) // 2 + 16, int(need))   # 1.5x: see tet/mesh.grow_tets
    n = int(H.HN[0])
    out = new_heap(cap)
    out.HK[:n] = H.HK[:n]
    out.HS[:n] = H.HS[:n]
    out.HT[:n] = H.HT[:n]
    out.HV[:4 * n] = H.HV[:4 * n]
    out.HN[:] = H.HN
    return out


@njit(refcount=False, inline="always")
def _less(H, i, j):
    return H.HK[i] < H.HK[j] or (H.HK[i] == H.HK[j] and H.HS[i] < H.HS[j])


@njit(refcount=False)
def _swap(H, i, j):
    H.HK[i], H.HK[j] = H.HK[j], H.HK[i]
    H.HS[i], H.HS[j] = H.HS[j], H.HS[i]
    H.HT[i], H.HT[j] = H.HT[j], H.HT[i]
    for c in range(4):
        H.HV[4 * i + c], H.HV[4 * j + c] = H.HV[4 * j + c], H.HV[4 * i + c]


@njit(refcount=False)
def _push(H, key, t, T):
    n = H.HN[0]
    H.HN[1] += 1
    H.HK[n] = key
    H.HS[n] = H.HN[1]
    H.HT[n] = t
    for c in range(4):
        H.HV[4 * n + c] = T[4 * t + c]
    H.HN[0] = n + 1
    i = n
    while i > 0:
        p = (i - 1) >> 1
        if not _less(H, i, p):
            break
        _swap(H, i, p)
        i = p


@njit(refcount=False)
def push_bad(H, T, slots, key, n, ordered):
    """Push slots[i] for the i < n with key[i] >= 0 (key: its priority if ordered,
    else the sequence number).  Returns OK, or FULL when the heap may be too small
    (nothing pushed)."""
    if H.HN[0] + n > H.HK.shape[0]:
        return FULL
    for i in range(n):
        k = key[i]
        if k >= 0.0:
            if ordered:
                _push(H, k, slots[i], T)
            else:
                _push(H, float(H.HN[1] + 1), slots[i], T)
    return OK


@njit(refcount=False)
def pop_alive(H, T, ALIVE, OUTV):
    """Pop entries until one whose slot still holds its vertices; returns that slot
    (its vertices in OUTV[0:4]) or -1 when the heap is empty."""
    while H.HN[0] > 0:
        t = H.HT[0]
        live = ALIVE[t] == 1
        for c in range(4):
            OUTV[c] = H.HV[c]
            if T[4 * t + c] != OUTV[c]:
                live = False
        n = H.HN[0] - 1
        H.HN[0] = n
        if n > 0:
            H.HK[0] = H.HK[n]
            H.HS[0] = H.HS[n]
            H.HT[0] = H.HT[n]
            for c in range(4):
                H.HV[c] = H.HV[4 * n + c]
            i = 0
            while True:
                l = 2 * i + 1
                if l >= n:
                    break
                m = l
                r = l + 1
                if r < n and _less(H, r, l):
                    m = r
                if not _less(H, m, i):
                    break
                _swap(H, i, m)
                i = m
        if live:
            return t
    return -1


@njit(refcount=False)
def push_bad_tets(H, P, T, IN, slots, n, min_q, min_dih, max_rho, max_vol, KEY, ordered):
    """improve.badness of slots[:n] (KEY: room for n keys) and push_bad of the bad
    ones, in one call (the driver's step after each target when no size function is
    given).  Returns OK or FULL (nothing pushed: grow the heap, call again)."""
    if H.HN[0] + n > H.HK.shape[0]:
        return FULL
    badness(P, T, IN, slots, n, min_q, min_dih, max_rho, max_vol, KEY)
    return push_bad(H, T, slots, KEY, n, ordered)
