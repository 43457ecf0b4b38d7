"""Incremental Delaunay tetrahedralization: BRIO + Hilbert order, walking point location,
Bowyer-Watson cavities.

Each vertex p is located by a remembering stochastic visibility walk from the last
tetrahedron created (Devillers, Pion and Teillaud, "Walking in a triangulation"), which
ends in a tetrahedron whose closure holds p or in an infinite tetrahedron whose hull
triangle p sees strictly.  Either is in conflict with p (a point of a closed
tetrahedron other than its vertices is strictly inside its circumsphere), so the cavity
(every tetrahedron in conflict, by the perturbed insphere of tet/geometry.py: a
connected set, star-shaped from p) is grown from it by a breadth-first search and
replaced by the tetrahedra joining p to its boundary faces (tet/topology.py).

Kernels return result codes (lepp._codes) and never raise; the driver (lepp.mesh3d)
grows the arrays on FULL / NEED_WORK and calls again, and the kernel resumes at
CT[CT_POS].
"""
import numpy as np

from .._jit import njit
from .._codes import OK, FULL, FAILED, NEED_WORK, DEGENERATE
from ..predicates import orient2d, orient3d
from .mesh import (INF, CT_SLOTS, CT_FREE, CT_STAMP, CT_LAST, CT_POS, CT_INSERTED,
                   CT_DUPLICATES, CT_WALK, CT_CAVITY, CT_SCANS, CT_NEED, CT_NEED_HASH,
                   inf_slot)
from .geometry import vol6, conflict
from .topology import fill_cavity


# --------------------------------------------------------------------------- order
@njit
def hilbert_keys(X, bits):
    """Index along a 3D Hilbert curve of each point of X (float64, (n, 3)), quantised on a
    2^bits grid over the bounding cube (bits <= 21).

    Skilling's transform ("Programming the Hilbert curve", AIP Conf. Proc. 707, 2004):
    the axes are turned into the "transposed" Hilbert index by undoing the excess work of
    the Gray code level by level, then the bits are interleaved, x first.
    """
    n = X.shape[0]
    keys = np.empty(n, np.int64)
    if n == 0:
        return keys
    lo0 = X[:, 0].min()
    lo1 = X[:, 1].min()
    lo2 = X[:, 2].min()
    w = max(X[:, 0].max() - lo0, X[:, 1].max() - lo1, X[:, 2].max() - lo2)
    if not w > 0.0:
        w = 1.0
    side = (np.int64(1) << bits) - 1
    s = side / w
    M = np.int64(1) << (bits - 1)
    for i in range(n):
        x0 = min(side, max(np.int64(0), np.int64((X[i, 0] - lo0) * s)))
        x1 = min(side, max(np.int64(0), np.int64((X[i, 1] - lo1) * s)))
        x2 = min(side, max(np.int64(0), np.int64((X[i, 2] - lo2) * s)))
        q = M
        while q > 1:
            pm = q - 1
            if x0 & q:
                x0 ^= pm
            if x1 & q:
                x0 ^= pm
            else:
                t = (x0 ^ x1) & pm
                x0 ^= t
                x1 ^= t
            if x2 & q:
                x0 ^= pm
            else:
                t = (x0 ^ x2) & pm
                x0 ^= t
                x2 ^= t
            q >>= 1
        x1 ^= x0
        x2 ^= x1
        t = np.int64(0)
        q = M
        while q > 1:
            if x2 & q:
                t ^= q - 1
            q >>= 1
        x0 ^= t
        x1 ^= t
        x2 ^= t
        key = np.int64(0)
        for b in range(bits - 1, -1, -1):
            key = (key << 3) | (((x0 >> b) & 1) << 2) | (((x1 >> b) & 1) << 1) | ((x2 >> b) & 1)
        keys[i] = key
    return keys


def insertion_order(X, seed=0, first_round=64):
    """Indices of X ((n, 3)) in BRIO order (Amenta, Choi and Rote: biased randomized
    insertion order): a fixed-seed random permutation cut into rounds whose sizes double
    up to the last round of n/2 points, each round sorted along a Hilbert curve (a stable
    sort: the order is a function of X alone)."""
    n = len(X)
    if n == 0:
        return np.zeros(0, np.int64)
    bits = int(min(21, max(4, np.ceil(np.log2(max(n, 2)) / 3.0) + 2)))
    keys = hilbert_keys(np.ascontiguousarray(X, dtype=np.float64), bits)
    perm = np.random.default_rng(seed).permutation(n)
    ends = [n]
    while ends[-1] > first_round:
        ends.append(ends[-1] // 2)
    ends = [0] + ends[::-1]
    out = np.empty(n, np.int64)
    for a, b in zip(ends[:-1], ends[1:]):
        seg = perm[a:b]
        out[a:b] = seg[np.argsort(keys[seg], kind="stable")]
    return out


@njit(refcount=False)
def _collinear(P, a, b, c):
    """Exactly: a, b, c on one line (every coordinate projection is degenerate)."""
    return (orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1]) == 0.0 and
            orient2d(P[a, 1], P[a, 2], P[b, 1], P[b, 2], P[c, 1], P[c, 2]) == 0.0 and
            orient2d(P[a, 0], P[a, 2], P[b, 0], P[b, 2], P[c, 0], P[c, 2]) == 0.0)


@njit(refcount=False)
def first_simplex(P, order, out):
    """Positions in `order` of the first four affinely independent vertices: the first
    vertex, the next one elsewhere, the next off their line, the next off their plane.
    Written to out[0:4]; returns OK, or DEGENERATE if all vertices are coplanar."""
    n = order.shape[0]
    if n < 4:
        return DEGENERATE
    a = order[0]
    out[0] = 0
    i = 1
    while i < n:
        b = order[i]
        if P[b, 0] != P[a, 0] or P[b, 1] != P[a, 1] or P[b, 2] != P[a, 2]:
            break
        i += 1
    if i >= n:
        return DEGENERATE
    out[1] = i
    b = order[i]
    i += 1
    while i < n and _collinear(P, a, b, order[i]):
        i += 1
    if i >= n:
        return DEGENERATE
    out[2] = i
    c = order[i]
    i += 1
    while i < n and vol6(P, a, b, c, order[i]) == 0.0:
        i += 1
    if i >= n:
        return DEGENERATE
    out[3] = i
    return OK


# --------------------------------------------------------------------------- location
@njit(refcount=False)
def locate(P, T, NB, p, start, limit):
    """Walk from tetrahedron `start` towards vertex p.

    Returns (t, steps): t a finite tetrahedron whose closure holds p, or an infinite
    one whose hull triangle p sees strictly, or -1 if the walk took `limit` steps (the
    caller then scans).  Remembering stochastic walk: the faces are tried from a random
    one (xorshift, fixed seed: deterministic), never back through the face just crossed.
    """
    t = start
    k = inf_slot(T, t)
    if k >= 0:
        t = NB[4 * t + k] >> 2
    px = P[p, 0]
    py = P[p, 1]
    pz = P[p, 2]
    prev = -1
    seed = np.int64(2463534242)   # 32-bit xorshift kept in an int64 (the same in Python)
    steps = 0
    while steps < limit:
        steps += 1
        b = 4 * t
        v0 = T[b]
        v1 = T[b + 1]
        v2 = T[b + 2]
        v3 = T[b + 3]
        seed ^= (seed << 13) & 0xFFFFFFFF
        seed ^= seed >> 17
        seed ^= (seed << 5) & 0xFFFFFFFF
        r = seed & 3
        nxt = -1
        for kk in range(4):
            k = (r + kk) & 3
            f = NB[b + k]
            u = f >> 2
            if u == prev:
                continue
            # vol6 with slot k replaced by p, i.e. orient3d(slot 1, slot 0, slot 2, slot 3)
            if k == 0:
                o = orient3d(P[v1, 0], P[v1, 1], P[v1, 2], px, py, pz,
                             P[v2, 0], P[v2, 1], P[v2, 2], P[v3, 0], P[v3, 1], P[v3, 2])
            elif k == 1:
                o = orient3d(px, py, pz, P[v0, 0], P[v0, 1], P[v0, 2],
                             P[v2, 0], P[v2, 1], P[v2, 2], P[v3, 0], P[v3, 1], P[v3, 2])
            elif k == 2:
                o = orient3d(P[v1, 0], P[v1, 1], P[v1, 2], P[v0, 0], P[v0, 1], P[v0, 2],
                             px, py, pz, P[v3, 0], P[v3, 1], P[v3, 2])
            else:
                o = orient3d(P[v1, 0], P[v1, 1], P[v1, 2], P[v0, 0], P[v0, 1], P[v0, 2],
                             P[v2, 0], P[v2, 1], P[v2, 2], px, py, pz)
            if o < 0.0:
                nxt = u
                break
        if nxt < 0:
            return t, steps
        prev = t
        t = nxt
        if inf_slot(T, t) >= 0:
            return t, steps
    return -1, steps


@njit(refcount=False)
def locate_scan(P, ID, T, NB, ALIVE, p, n_slots):
    """Brute-force location (the fallback of locate); same result."""
    for t in range(n_slots):
        if ALIVE[t] == 0 or inf_slot(T, t) >= 0:
            continue
        b = 4 * t
        v0 = T[b]
        v1 = T[b + 1]
        v2 = T[b + 2]
        v3 = T[b + 3]
        if (vol6(P, p, v1, v2, v3) >= 0.0 and vol6(P, v0, p, v2, v3) >= 0.0 and
                vol6(P, v0, v1, p, v3) >= 0.0 and vol6(P, v0, v1, v2, p) >= 0.0):
            return t
    for t in range(n_slots):
        if ALIVE[t] == 1 and inf_slot(T, t) >= 0 and conflict(P, ID, T, NB, t, p):
            return t
    return -1


# --------------------------------------------------------------------------- cavity
@njit(refcount=False)
def dig_cavity(S, W, CT, p, t0):
    """The cavity of p grown from t0 (in conflict with p) into W.CAV, its boundary faces
    into W.BV / BK / BO.  Returns (ncav, nbf, code): code NEED_WORK if a work array is
    too small (CT[CT_NEED] / CT[CT_NEED_HASH] the sizes asked for; nothing was changed:
    the marks are cleared on every return)."""
    P = S.P
    ID = S.ID
    T = S.T
    NB = S.NB
    MK = W.MK
    CAV = W.CAV
    BV = W.BV
    BK = W.BK
    BO = W.BO
    stamp = CT[CT_STAMP] + 1
    CT[CT_STAMP] = stamp
    IN = 1
    NOT = 2
    capc = CAV.shape[0]
    capb = BK.shape[0]
    MK[t0] = IN
    CAV[0] = t0
    ncav = 1
    nbf = 0
    i = 0
    while i < ncav:
        t = CAV[i]
        i += 1
        b = 4 * t
        for k in range(4):
            f = NB[b + k]
            u = f >> 2
            m = MK[u]
            if m == IN:
                continue
            if m != NOT:
                if conflict(P, ID, T, NB, u, p):
                    if ncav == capc:
                        CT[CT_NEED] = 2 * capc
                        _unmark(MK, CAV, ncav, BO, nbf, u)
                        return ncav, nbf, NEED_WORK
                    MK[u] = IN
                    CAV[ncav] = u
                    ncav += 1
                    continue
                MK[u] = NOT
            if nbf == capb:
                CT[CT_NEED] = 2 * capb
                _unmark(MK, CAV, ncav, BO, nbf, u)
                return ncav, nbf, NEED_WORK
            q = 4 * nbf
            BV[q] = T[b]
            BV[q + 1] = T[b + 1]
            BV[q + 2] = T[b + 2]
            BV[q + 3] = T[b + 3]
            BV[q + k] = p
            BK[nbf] = k
            BO[nbf] = f
            nbf += 1
    _unmark(MK, CAV, ncav, BO, nbf, -1)
    if 3 * nbf > W.HK.shape[0]:
        CT[CT_NEED_HASH] = 3 * nbf
        return ncav, nbf, NEED_WORK
    return ncav, nbf, OK


@njit(refcount=False)
def _unmark(MK, CAV, ncav, BO, nbf, extra):
    """Clear the marks of a cavity search: its tetrahedra, those across its boundary
    faces and `extra` (a tetrahedron marked but not listed, or -1)."""
    for i in range(ncav):
        MK[CAV[i]] = 0
    for i in range(nbf):
        MK[BO[i] >> 2] = 0
    if extra >= 0:
        MK[extra] = 0


# --------------------------------------------------------------------------- insertion
@njit(refcount=False)
def insert_points(S, W, CT, order):
    """Insert the vertices order[CT[CT_POS]:] one by one (Bowyer-Watson).

    A vertex equal to one in the mesh is not inserted: DUP[p] receives that vertex.
    Returns OK when done; FULL (no room for the next cavity's tetrahedra) or NEED_WORK
    (a work array too small) with CT[CT_POS] at the vertex to insert next, so the driver
    grows the arrays and calls again; FAILED if a vertex could not be located.
    """
    P = S.P
    T = S.T
    NB = S.NB
    n = order.shape[0]
    t_cap = S.ALIVE.shape[0]
    i = CT[CT_POS]
    while i < n:
        p = order[i]
        t, steps = locate(P, T, NB, p, CT[CT_LAST], 4 * CT[CT_SLOTS] + 64)
        CT[CT_WALK] += steps
        if t < 0:
            CT[CT_SCANS] += 1
            t = locate_scan(P, S.ID, T, NB, S.ALIVE, p, CT[CT_SLOTS])
            if t < 0:
                CT[CT_POS] = i
                return FAILED
        if inf_slot(T, t) < 0:
            b = 4 * t
            dup = -1
            for j in range(4):
                v = T[b + j]
                if P[v, 0] == P[p, 0] and P[v, 1] == P[p, 1] and P[v, 2] == P[p, 2]:
                    dup = v
            if dup >= 0:
                S.DUP[p] = dup
                CT[CT_DUPLICATES] += 1
                i += 1
                continue
        ncav, nbf, code = dig_cavity(S, W, CT, p, t)
        if code != OK:
            CT[CT_POS] = i
            return code
        extra = nbf - ncav - CT[CT_FREE]
        if extra > 0 and CT[CT_SLOTS] + extra > t_cap:
            CT[CT_NEED] = CT[CT_SLOTS] + extra
            CT[CT_POS] = i
            return FULL
        CT[CT_LAST] = fill_cavity(S, W, CT, p, ncav, nbf)
        CT[CT_CAVITY] += ncav
        CT[CT_INSERTED] += 1
        i += 1
    CT[CT_POS] = i
    return OK


# --------------------------------------------------------------------------- output
@njit
def compact(T, NB, ALIVE, n_slots, vmap):
    """The live finite tetrahedra in slot order as (tets (m, 4), neighbors (m, 4)):
    vertex ids mapped through vmap, a neighbour across a hull triangle -1."""
    newid = np.full(n_slots, -1, np.int64)
    m = 0
    for t in range(n_slots):
        if ALIVE[t] == 1 and inf_slot(T, t) < 0:
            newid[t] = m
            m += 1
    tets = np.empty((m, 4), np.int32)
    nbr = np.empty((m, 4), np.int32)
    for t in range(n_slots):
        i = newid[t]
        if i < 0:
            continue
        for k in range(4):
            tets[i, k] = vmap[T[4 * t + k]]
            nbr[i, k] = newid[NB[4 * t + k] >> 2]
    return tets, nbr
