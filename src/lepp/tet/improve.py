"""Kernels of the 3D LEPP-Delaunay improvement: Bowyer-Watson insertion in the full
Delaunay tetrahedralization that keeps the boundary subfaces (DESIGN.md 2b).

The mesh model (shared with boundary recovery, the conforming Delaunay of a PLC): the
whole Delaunay tetrahedralization of the points is kept (closed by the infinite vertex,
tet/mesh.py), every slot t has an ``inside`` mark ``B.IN[t]`` (1: a tetrahedron of the
domain, 0: outside or infinite), and the boundary *subfaces* are mesh faces marked on
both sides: ``B.FM[4t + k]`` = facet id + 1 (0: not a subface).  A subface stays a face
as long as no vertex lies inside its circumsphere from both sides; so a point is
inserted only when its cavity removes no subface, except the subfaces of the facets
it is put on (``allowed`` facets), which the new vertex splits: the removed subfaces of
one facet form a 2D cavity in the facet, and the new faces (p, x, y) over the boundary
edges (x, y) of that 2D cavity are marked with the facet.  A *subsegment* is an edge of
subfaces that is not inside one facet (the subfaces around it belong to several facets,
or to one facet but not exactly two subfaces).

``insert_vertex`` kinds::

    INTERIOR  a point inside the domain: rejected (ENCROACHED) if its cavity would remove
              a subface, if it lies inside the diametral sphere of a subface or inside
              the diametral ball of a subsegment touching its cavity
    FACET     a point on facet `fac` (a subface's circumcentre or an edge midpoint):
              rejected if it encroaches a subsegment touching its cavity or its cavity
              would remove a subface of another facet
    SEGMENT   the midpoint of edge (ea, eb) (a subsegment or a facet edge): the facets
              around the edge are allowed; rejected only if its cavity would remove a
              subface of another facet

On ENCROACHED, ``B.ENC[0]`` is 1 for a subface (ENC[1:4] its vertices, ENC[4] its face
index) or 2 for a subsegment (ENC[1:3]) and nothing was changed: the driver splits that
instead.  Kernels return codes (lepp._codes) and never raise.
"""
import numpy as np
from typing import NamedTuple

from .._jit import njit
from .._codes import (OK, FULL, FAILED, NEED_WORK, DUPLICATE, ENCROACHED, DEGENERATE,
                      BUDGET, PAUSE)
from .mesh import (INF, CT_SLOTS, CT_FREE, CT_LAST, CT_INSERTED, CT_CAVITY, CT_NEED,
                   CT_NEED_HASH, CT_STAMP, inf_slot)
from .delaunay import locate, locate_scan
from .geometry import conflict, vol6
from .topology import fill_cavity
from .lepp import edge_ring, lepp_terminal

INTERIOR = 0
FACET = 1
SEGMENT = 2


class BoundaryState(NamedTuple):
    """Marks and work arrays of the improvement, owned (and grown) by the driver.

    IN    uint8 (t_cap)     != 0: a tetrahedron of the domain (refine3d: 1 + its volume
                            class; new tetrahedra copy IN from the cavity's)
    FM    int32 (4 t_cap)   face mark: facet id + 1 on a subface (both sides), else 0
    VIS   int32 (t_cap)     visit stamps of the LEPP search
    STK   int32 (s)         LEPP stack
    RING  int32 (r)         tetrahedra around one edge
    OWN   uint8 (c)         per cavity boundary face: IN of the cavity tetrahedron
    BM    int32 (c)         per cavity boundary face: its mark
    NEWT  int32 (c)         the slot of each new tetrahedron (output of insert_vertex)
    RX    int32 (3 x)       (facet, u, v) edges of the removed subfaces
    AL    int32 (16)        allowed facets
    AL2   int32 (16)        facets around an edge (scratch)
    ENC   int32 (8)         what was encroached (see the module docstring)
    CC    float64 (3)       a circumcentre (scratch)
    """
    IN: np.ndarray
    FM: np.ndarray
    VIS: np.ndarray
    STK: np.ndarray
    RING: np.ndarray
    OWN: np.ndarray
    BM: np.ndarray
    NEWT: np.ndarray
    RX: np.ndarray
    AL: np.ndarray
    AL2: np.ndarray
    ENC: np.ndarray
    CC: np.ndarray


def new_boundary(t_cap, cav_cap):
    return BoundaryState(IN=np.zeros(t_cap, np.uint8), FM=np.zeros(4 * t_cap, np.int32),
                         VIS=np.zeros(t_cap, np.int32), STK=np.zeros(1 << 16, np.int32),
                         RING=np.zeros(1024, np.int32), OWN=np.zeros(cav_cap, np.uint8),
                         BM=np.zeros(cav_cap, np.int32), NEWT=np.zeros(cav_cap, np.int32),
                         RX=np.zeros(3 * 8 * cav_cap, np.int32), AL=np.zeros(16, np.int32),
                         AL2=np.zeros(16, np.int32), ENC=np.zeros(8, np.int32),
                         CC=np.zeros(3, np.float64))


# --------------------------------------------------------------------------- geometry
@njit(refcount=False)
def in_diametral_ball(P, p, x, y):
    """p strictly inside the ball with diameter (x, y) (floating point)."""
    s = 0.0
    for i in range(3):
        s += (P[x, i] - P[p, i]) * (P[y, i] - P[p, i])
    return s < 0.0


@njit(refcount=False)
def tri_circumcenter(P, a, b, c, out):
    """Circumcentre of triangle (a, b, c) into out[0:3]; returns its squared radius
    (inf for a degenerate triangle)."""
    ux = P[b, 0] - P[a, 0]
    uy = P[b, 1] - P[a, 1]
    uz = P[b, 2] - P[a, 2]
    vx = P[c, 0] - P[a, 0]
    vy = P[c, 1] - P[a, 1]
    vz = P[c, 2] - P[a, 2]
    nx = uy * vz - uz * vy
    ny = uz * vx - ux * vz
    nz = ux * vy - uy * vx
    n2 = nx * nx + ny * ny + nz * nz
    if not n2 > 0.0:
        return np.inf
    u2 = ux * ux + uy * uy + uz * uz
    v2 = vx * vx + vy * vy + vz * vz
    # c - a = (u2 (v x n) + v2 (n x u)) / (2 |n|^2)
    wx = u2 * (vy * nz - vz * ny) + v2 * (ny * uz - nz * uy)
    wy = u2 * (vz * nx - vx * nz) + v2 * (nz * ux - nx * uz)
    wz = u2 * (vx * ny - vy * nx) + v2 * (nx * uy - ny * ux)
    d = 0.5 / n2
    out[0] = P[a, 0] + wx * d
    out[1] = P[a, 1] + wy * d
    out[2] = P[a, 2] + wz * d
    return (wx * wx + wy * wy + wz * wz) * d * d


@njit(refcount=False)
def in_diametral_sphere(P, p, a, b, c, cc):
    """p strictly inside the smallest sphere through triangle (a, b, c) (float)."""
    r2 = tri_circumcenter(P, a, b, c, cc)
    s = 0.0
    for i in range(3):
        s += (P[p, i] - cc[i]) ** 2
    return s < r2


# --------------------------------------------------------------------------- subsegments
@njit(refcount=False)
def edge_facets(T, NB, FM, RING, t, a, b, AL):
    """The facets of the subfaces around edge (a, b) of tetrahedron t into AL (distinct,
    at most AL.shape[0]); returns (number of facets, number of subfaces), or (-1, 0)."""
    n = edge_ring(T, NB, t, a, b, RING)
    if n < 0:
        return -1, 0
    nf = 0
    ns = 0
    for i in range(n):
        u = RING[i]
        bu = 4 * u
        # the face of u shared with the next tetrahedron of the ring: count each once
        w = RING[(i + 1) % n]
        for k in range(4):
            v = T[bu + k]
            if v == a or v == b:
                continue
            f = bu + k
            if (NB[f] >> 2) != w:
                continue
            m = FM[f]
            if m == 0:
                continue
            ns += 1
            seen = False
            for j in range(nf):
                if AL[j] == m - 1:
                    seen = True
            if not seen and nf < AL.shape[0]:
                AL[nf] = m - 1
                nf += 1
    return nf, ns


@njit(refcount=False)
def is_subsegment(T, NB, FM, RING, t, a, b, AL):
    """Edge (a, b) of tetrahedron t is a subsegment: it has subfaces around it, and they
    are not exactly two of one facet.  Overwrites AL."""
    nf, ns = edge_facets(T, NB, FM, RING, t, a, b, AL)
    if ns == 0:
        return False
    return not (nf == 1 and ns == 2)


# --------------------------------------------------------------------------- insertion
@njit(refcount=False)
def dig_forced(S, W, CT, p, SEED, nseed):
    """The cavity of p grown from the tetrahedra SEED[:nseed] (all taken, in conflict or
    not: the tetrahedra around the edge or subface a boundary point is put on, which
    rounding may leave a hair outside their spheres) by the conflict test, into W.CAV
    and its boundary faces into W.BV / BK / BO, as delaunay.dig_cavity.  Marks are
    cleared on return.  Returns (ncav, nbf, code)."""
    P = S.P
    ID = S.ID
    T = S.T
    NB = S.NB
    MK = W.MK
    CAV = W.CAV
    BV = W.BV
    BK = W.BK
    BO = W.BO
    CT[CT_STAMP] += 1
    capc = CAV.shape[0]
    capb = BK.shape[0]
    ncav = 0
    for i in range(nseed):
        u = SEED[i]
        if MK[u] == 1:
            continue
        if ncav == capc:
            CT[CT_NEED] = 2 * capc
            _clear(MK, CAV, ncav, BO, 0)
            return ncav, 0, NEED_WORK
        MK[u] = 1
        CAV[ncav] = u
        ncav += 1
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
            if m == 1:
                continue
            if m != 2:
                if conflict(P, ID, T, NB, u, p):
                    if ncav == capc:
                        CT[CT_NEED] = 2 * capc
                        _clear(MK, CAV, ncav, BO, nbf)
                        return ncav, nbf, NEED_WORK
                    MK[u] = 1
                    CAV[ncav] = u
                    ncav += 1
                    continue
                MK[u] = 2
            if nbf == capb:
                CT[CT_NEED] = 2 * capb
                _clear(MK, CAV, ncav, BO, nbf)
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
    _clear(MK, CAV, ncav, BO, nbf)
    # a boundary face seen from the cavity's side twice (two cavity tetrahedra on both
    # sides of one outside one) is fine; a face whose outside tetrahedron got into the
    # cavity later is not a boundary face: drop those
    j = 0
    for i in range(ncav):
        MK[CAV[i]] = 1
    for i in range(nbf):
        if MK[BO[i] >> 2] == 1:
            continue
        if j != i:
            for c in range(4):
                BV[4 * j + c] = BV[4 * i + c]
            BK[j] = BK[i]
            BO[j] = BO[i]
        j += 1
    nbf = j
    for i in range(ncav):
        MK[CAV[i]] = 0
    if 3 * nbf > W.HK.shape[0]:
        CT[CT_NEED_HASH] = 3 * nbf
        return ncav, nbf, NEED_WORK
    return ncav, nbf, OK


@njit(refcount=False)
def _clear(MK, CAV, ncav, BO, nbf):
    for i in range(ncav):
        MK[CAV[i]] = 0
    for i in range(nbf):
        MK[BO[i] >> 2] = 0


@njit(refcount=False)
def _allowed(AL, nal, m):
    for j in range(nal):
        if AL[j] == m:
            return True
    return False


@njit(refcount=False)
def _unmark_cav(MK, CAV, ncav):
    for i in range(ncav):
        MK[CAV[i]] = 0


@njit(refcount=False)
def insert_vertex(S, W, CT, B, p, t_start, kind, ea, eb, fac, fface, check_encroach, force):
    """Insert vertex p (coordinates in S.P[p], S.ID[p] set) by Bowyer-Watson, keeping the
    subfaces (see the module docstring).  t_start: a live tetrahedron near p; if ea >= 0
    it has the edge (ea, eb) and p is put on that edge (its midpoint): the tetrahedra
    around it are taken into the cavity; if fface >= 0 p is put inside that subface and
    both tetrahedra of it are taken (rounding cannot leave a flat tetrahedron on the
    boundary); force = 0 takes neither (the plain conflict cavity).  check_encroach: 0
    skips the diametral tests.  A cavity that would give a
    new finite tetrahedron without positive volume (exact) is refused: DEGENERATE.

    Returns OK (B.NEWT[:CT_NEED] ... see below), ENCROACHED (B.ENC says what; nothing
    changed), DUPLICATE (p equals a vertex), FULL / NEED_WORK (grow and call again;
    nothing changed) or FAILED.  On OK, the new tetrahedra are B.NEWT[:n], n returned in
    CT[CT_NEED]."""
    P = S.P
    T = S.T
    NB = S.NB
    MK = W.MK
    CAV = W.CAV
    BO = W.BO
    BK = W.BK
    BV = W.BV
    FM = B.FM
    IN = B.IN
    AL = B.AL
    cc = B.CC
    # the allowed facets
    nal = 0
    if kind == FACET:
        AL[0] = fac
        nal = 1
    elif kind == SEGMENT:
        nal, ns = edge_facets(T, NB, FM, B.RING, t_start, ea, eb, AL)
        if nal < 0:
            return FAILED
    t, steps = locate(P, T, NB, p, t_start, 4 * CT[CT_SLOTS] + 64)
    if t < 0:
        t = locate_scan(P, S.ID, T, NB, S.ALIVE, p, CT[CT_SLOTS])
        if t < 0:
            return FAILED
    if inf_slot(T, t) < 0:
        b = 4 * t
        for j in range(4):
            v = T[b + j]
            if P[v, 0] == P[p, 0] and P[v, 1] == P[p, 1] and P[v, 2] == P[p, 2]:
                B.ENC[1] = v
                return DUPLICATE
    SEED = B.STK
    nseed = 1
    SEED[0] = t
    if ea >= 0 and force != 0:
        n = edge_ring(T, NB, t_start, ea, eb, B.RING)
        if n < 0:
            return FAILED
        for i in range(n):
            SEED[nseed] = B.RING[i]
            nseed += 1
    if fface >= 0 and force != 0:
        SEED[nseed] = fface >> 2
        SEED[nseed + 1] = NB[fface] >> 2
        nseed += 2
    # the 2D cavity in the allowed facets: a subface of such a facet on the cavity's
    # boundary whose circumcircle holds p (p is in its plane up to rounding) goes too,
    # with the tetrahedron behind it
    for _ in range(64):
        ncav, nbf, code = dig_forced(S, W, CT, p, SEED, nseed)
        if code != OK:
            return code
        added = 0
        if nal > 0:
            for i in range(nbf):
                o = BO[i]
                m = FM[o]
                if m == 0 or not _allowed(AL, nal, m - 1):
                    continue
                u = o >> 2
                bu = 4 * u
                k = o & 3
                x = T[bu + (k + 1) % 4]
                y = T[bu + (k + 2) % 4]
                z = T[bu + (k + 3) % 4]
                if in_diametral_sphere(P, p, x, y, z, B.CC) and nseed < SEED.shape[0]:
                    SEED[nseed] = u
                    nseed += 1
                    added += 1
        if added == 0:
            break
    if added:
        return FAILED
    for i in range(nbf):
        q = 4 * i
        if (BV[q] != INF and BV[q + 1] != INF and BV[q + 2] != INF and BV[q + 3] != INF and
                vol6(P, BV[q], BV[q + 1], BV[q + 2], BV[q + 3]) <= 0.0):
            return DEGENERATE
    if nbf > B.NEWT.shape[0] or 24 * ncav > B.RX.shape[0]:
        CT[CT_NEED] = max(nbf, ncav)
        return NEED_WORK
    for i in range(ncav):
        MK[CAV[i]] = 1
    # subfaces touching the cavity: removed ones must be allowed; others not encroached
    nrx = 0
    for i in range(ncav):
        c = CAV[i]
        bc = 4 * c
        for k in range(4):
            f = bc + k
            m = FM[f]
            if m == 0:
                continue
            g = NB[f]
            interior = MK[g >> 2] == 1
            x = T[bc + (k + 1) % 4]
            y = T[bc + (k + 2) % 4]
            z = T[bc + (k + 3) % 4]
            if interior and not _allowed(AL, nal, m - 1):
                B.ENC[0] = 1
                B.ENC[1] = x
                B.ENC[2] = y
                B.ENC[3] = z
                B.ENC[4] = f
                _unmark_cav(MK, CAV, ncav)
                return ENCROACHED
            if check_encroach != 0 and kind != SEGMENT:
                # subsegments among the edges of this subface
                for e in range(3):
                    u = x if e == 0 else y if e == 1 else z
                    v = y if e == 0 else z if e == 1 else x
                    if in_diametral_ball(P, p, u, v):
                        if is_subsegment(T, NB, FM, B.RING, c, u, v, B.AL2):
                            B.ENC[0] = 2
                            B.ENC[1] = u
                            B.ENC[2] = v
                            B.ENC[5] = c
                            _unmark_cav(MK, CAV, ncav)
                            return ENCROACHED
                if kind == INTERIOR and not interior:
                    if in_diametral_sphere(P, p, x, y, z, cc):
                        B.ENC[0] = 1
                        B.ENC[1] = x
                        B.ENC[2] = y
                        B.ENC[3] = z
                        B.ENC[4] = f
                        _unmark_cav(MK, CAV, ncav)
                        return ENCROACHED
            if interior and f < g:
                B.RX[nrx] = m - 1
                B.RX[nrx + 1] = min(x, y)
                B.RX[nrx + 2] = max(x, y)
                B.RX[nrx + 3] = m - 1
                B.RX[nrx + 4] = min(y, z)
                B.RX[nrx + 5] = max(y, z)
                B.RX[nrx + 6] = m - 1
                B.RX[nrx + 7] = min(z, x)
                B.RX[nrx + 8] = max(z, x)
                nrx += 9
    _unmark_cav(MK, CAV, ncav)
    t_cap = S.ALIVE.shape[0]
    extra = nbf - ncav - CT[CT_FREE]
    if extra > 0 and CT[CT_SLOTS] + extra > t_cap:
        CT[CT_NEED] = CT[CT_SLOTS] + extra
        return FULL
    # the slots fill_cavity will use, and what each new tetrahedron inherits
    nfree = CT[CT_FREE]
    fresh = CT[CT_SLOTS]
    for i in range(nbf):
        if i < ncav:
            s = CAV[i]
        elif nfree > 0:
            nfree -= 1
            s = W.FREE[nfree]
        else:
            s = fresh
            fresh += 1
        B.NEWT[i] = s
        o = BO[i]
        B.OWN[i] = IN[NB[o] >> 2]
        B.BM[i] = FM[o]
    CT[CT_LAST] = fill_cavity(S, W, CT, p, ncav, nbf)
    CT[CT_CAVITY] += ncav
    CT[CT_INSERTED] += 1
    # boundary edges of each facet's removed subfaces: entries that occur once
    for i in range(nbf):
        s = B.NEWT[i]
        bs = 4 * s
        IN[s] = B.OWN[i]
        k = BK[i]
        for j in range(4):
            FM[bs + j] = 0
        FM[bs + k] = B.BM[i]
        if nrx == 0:
            continue
        for j in range(4):
            if j == k:
                continue
            u = -1
            v = -1
            for q in range(4):
                if q != j and q != k:
                    if u < 0:
                        u = T[bs + q]
                    else:
                        v = T[bs + q]
            lo = min(u, v)
            hi = max(u, v)
            for r in range(0, nrx, 3):
                if B.RX[r + 1] != lo or B.RX[r + 2] != hi:
                    continue
                m = B.RX[r]
                cnt = 0
                for r2 in range(0, nrx, 3):
                    if B.RX[r2] == m and B.RX[r2 + 1] == lo and B.RX[r2 + 2] == hi:
                        cnt += 1
                if cnt == 1:
                    FM[bs + j] = m + 1
                    break
    CT[CT_NEED] = nbf
    return OK


# --------------------------------------------------------------------------- quality
@njit(refcount=False, inline="always")
def _dihedral(P, i, j, k, l):
    """Dihedral angle (radians) at edge (i, j) of tetrahedron (i, j, k, l)."""
    ex = P[j, 0] - P[i, 0]
    ey = P[j, 1] - P[i, 1]
    ez = P[j, 2] - P[i, 2]
    ee = ex * ex + ey * ey + ez * ez
    ux = P[k, 0] - P[i, 0]
    uy = P[k, 1] - P[i, 1]
    uz = P[k, 2] - P[i, 2]
    wx = P[l, 0] - P[i, 0]
    wy = P[l, 1] - P[i, 1]
    wz = P[l, 2] - P[i, 2]
    su = (ux * ex + uy * ey + uz * ez) / ee
    sw = (wx * ex + wy * ey + wz * ez) / ee
    ux -= su * ex
    uy -= su * ey
    uz -= su * ez
    wx -= sw * ex
    wy -= sw * ey
    wz -= sw * ez
    cx = uy * wz - uz * wy
    cy = uz * wx - ux * wz
    cz = ux * wy - uy * wx
    return np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), ux * wx + uy * wy + uz * wz)


@njit(refcount=False)
def tet_measures(P, a, b, c, d):
    """(q, smallest and largest dihedral angle in degrees, radius-edge ratio, volume)
    of tetrahedron (a, b, c, d) (positive volume); q = 6 sqrt(2) V / L_max^3 as in
    lepp.quality.tet_q."""
    ux = P[b, 0] - P[a, 0]
    uy = P[b, 1] - P[a, 1]
    uz = P[b, 2] - P[a, 2]
    vx = P[c, 0] - P[a, 0]
    vy = P[c, 1] - P[a, 1]
    vz = P[c, 2] - P[a, 2]
    wx = P[d, 0] - P[a, 0]
    wy = P[d, 1] - P[a, 1]
    wz = P[d, 2] - P[a, 2]
    # v x w, w x u, u x v
    c1x = vy * wz - vz * wy
    c1y = vz * wx - vx * wz
    c1z = vx * wy - vy * wx
    c2x = wy * uz - wz * uy
    c2y = wz * ux - wx * uz
    c2z = wx * uy - wy * ux
    c3x = uy * vz - uz * vy
    c3y = uz * vx - ux * vz
    c3z = ux * vy - uy * vx
    det = ux * c1x + uy * c1y + uz * c1z
    vol = det / 6.0
    u2 = ux * ux + uy * uy + uz * uz
    v2 = vx * vx + vy * vy + vz * vz
    w2 = wx * wx + wy * wy + wz * wz
    nx = u2 * c1x + v2 * c2x + w2 * c3x
    ny = u2 * c1y + v2 * c2y + w2 * c3y
    nz = u2 * c1z + v2 * c2z + w2 * c3z
    lmax = max(u2, v2, w2)
    lmin = min(u2, v2, w2)
    for (x, y) in ((b, c), (b, d), (c, d)):
        ln = ((P[x, 0] - P[y, 0]) ** 2 + (P[x, 1] - P[y, 1]) ** 2 +
              (P[x, 2] - P[y, 2]) ** 2)
        lmax = max(lmax, ln)
        lmin = min(lmin, ln)
    if det > 0.0:
        R = np.sqrt(nx * nx + ny * ny + nz * nz) / (2.0 * det)
        rho = R / np.sqrt(lmin)
    else:
        rho = np.inf
    q = 6.0 * np.sqrt(2.0) * abs(vol) / (lmax * np.sqrt(lmax))
    dmin = np.pi
    dmax = 0.0
    for e in range(6):
        if e == 0:
            t = _dihedral(P, a, b, c, d)
        elif e == 1:
            t = _dihedral(P, a, c, b, d)
        elif e == 2:
            t = _dihedral(P, a, d, b, c)
        elif e == 3:
            t = _dihedral(P, b, c, a, d)
        elif e == 4:
            t = _dihedral(P, b, d, a, c)
        else:
            t = _dihedral(P, c, d, a, b)
        dmin = min(dmin, t)
        dmax = max(dmax, t)
    return q, dmin * (180.0 / np.pi), dmax * (180.0 / np.pi), rho, vol


@njit(refcount=False)
def badness(P, T, IN, slots, n, min_q, min_dih, max_rho, max_vol, out_key):
    """For the slots[:n]: out_key[i] = the tetrahedron's q if it is inside and bad (q <
    min_q, smallest dihedral < min_dih, radius-edge > max_rho or volume > max_vol; a
    criterion <= 0 is off), else -1.  Returns the number of bad ones."""
    nb = 0
    for i in range(n):
        t = slots[i]
        out_key[i] = -1.0
        if IN[t] == 0:
            continue
        b = 4 * t
        q, dmin, dmax, rho, vol = tet_measures(P, T[b], T[b + 1], T[b + 2], T[b + 3])
        if ((min_q > 0.0 and q < min_q) or (min_dih > 0.0 and dmin < min_dih) or
                (max_rho > 0.0 and rho > max_rho) or (max_vol > 0.0 and vol > max_vol)):
            out_key[i] = q
            nb += 1
    return nb


@njit(refcount=False)
def scan_quality(P, T, IN, ALIVE, n_slots, qedges, dedges, out):
    """Over the inside tetrahedra: out[0] q_min, out[1] smallest dihedral, out[2] largest
    dihedral, out[3] number of tetrahedra, out[4 : 4 + len(qedges) + 1] the number with q
    in each class [.., qedges[0]), [qedges[0], qedges[1]), ..., out[...] then the number
    with smallest dihedral in each class of dedges the same way."""
    nq = qedges.shape[0] + 1
    nd = dedges.shape[0] + 1
    for i in range(4 + nq + nd):
        out[i] = 0.0
    out[0] = np.inf
    out[1] = np.inf
    for t in range(n_slots):
        if ALIVE[t] == 0 or IN[t] == 0:
            continue
        b = 4 * t
        q, dmin, dmax, rho, vol = tet_measures(P, T[b], T[b + 1], T[b + 2], T[b + 3])
        out[0] = min(out[0], q)
        out[1] = min(out[1], dmin)
        out[2] = max(out[2], dmax)
        out[3] += 1
        k = 0
        while k < nq - 1 and q >= qedges[k]:
            k += 1
        out[4 + k] += 1
        k = 0
        while k < nd - 1 and dmin >= dedges[k]:
            k += 1
        out[4 + nq + k] += 1
    return 0


# --------------------------------------------------------------------------- the target loop
@njit(refcount=False)
def _in_tri(P, a, b, c, cc):
    """cc (in the plane of a, b, c) strictly inside the triangle, barycentric in float
    with a margin of 1e-9 (as refine3d._in_triangle)."""
    v0x = P[b, 0] - P[a, 0]
    v0y = P[b, 1] - P[a, 1]
    v0z = P[b, 2] - P[a, 2]
    v1x = P[c, 0] - P[a, 0]
    v1y = P[c, 1] - P[a, 1]
    v1z = P[c, 2] - P[a, 2]
    v2x = cc[0] - P[a, 0]
    v2y = cc[1] - P[a, 1]
    v2z = cc[2] - P[a, 2]
    d00 = v0x * v0x + v0y * v0y + v0z * v0z
    d01 = v0x * v1x + v0y * v1y + v0z * v1z
    d11 = v1x * v1x + v1y * v1y + v1z * v1z
    d20 = v2x * v0x + v2y * v0y + v2z * v0z
    d21 = v2x * v1x + v2y * v1y + v2z * v1z
    den = d00 * d11 - d01 * d01
    if not den > 0.0:
        return False
    v = (d11 * d20 - d01 * d21) / den
    w = (d00 * d21 - d01 * d20) / den
    return v > 1e-9 and w > 1e-9 and v + w < 1.0 - 1e-9


@njit(refcount=False)
def _place(S, W, CT, B, v, x, y, z, t, kind, ea, eb, fac, midpoint_faces, STATS):
    """Insert vertex v at (x, y, z), splitting what it encroaches instead (at most 32
    redirections; the vertex slot v is reused).  Returns the code of the last attempt
    (OK: inserted; FULL / NEED_WORK: grow and retry the step; ENCROACHED: bit 2 of
    midpoint_faces keeps the surface, and p would split or encroach it)."""
    P = S.P
    fface = -1
    for _ in range(32):
        P[v, 0] = x
        P[v, 1] = y
        P[v, 2] = z
        code = insert_vertex(S, W, CT, B, v, t, kind, ea, eb, fac, fface, 1, 1)
        if code == DEGENERATE and kind == INTERIOR:
            # a boundary point's cavity must hold its edge ring or subface, else the
            # subsegment or subfaces it is put on are split on one side only and the
            # facet marks no longer close the domain: never unforced
            STATS[3] += 1
            code = insert_vertex(S, W, CT, B, v, t, kind, ea, eb, fac, fface, 1, 0)
        if code == OK:
            STATS[kind] += 1
            return OK
        if code != ENCROACHED:
            if code != FULL and code != NEED_WORK:
                STATS[5] += 1
            return code
        STATS[4] += 1
        if midpoint_faces & 2:
            return ENCROACHED        # the surface is kept: never split it
        E = B.ENC
        if E[0] == 2:
            u = E[1]
            w = E[2]
            x = 0.5 * (P[u, 0] + P[w, 0])
            y = 0.5 * (P[u, 1] + P[w, 1])
            z = 0.5 * (P[u, 2] + P[w, 2])
            t = E[5]
            kind = SEGMENT
            ea = u
            eb = w
            fac = -1
            fface = -1
            continue
        a = E[1]
        b = E[2]
        c = E[3]
        f = E[4]
        fac = B.FM[f] - 1
        t = f >> 2
        done = False
        if (midpoint_faces & 1) == 0:
            tri_circumcenter(P, a, b, c, B.CC)
            if _in_tri(P, a, b, c, B.CC):
                x = B.CC[0]
                y = B.CC[1]
                z = B.CC[2]
                kind = FACET
                ea = -1
                eb = -1
                fface = f
                done = True
        if not done:
            lab = (P[a, 0] - P[b, 0]) ** 2 + (P[a, 1] - P[b, 1]) ** 2 + (P[a, 2] - P[b, 2]) ** 2
            lbc = (P[b, 0] - P[c, 0]) ** 2 + (P[b, 1] - P[c, 1]) ** 2 + (P[b, 2] - P[c, 2]) ** 2
            lca = (P[c, 0] - P[a, 0]) ** 2 + (P[c, 1] - P[a, 1]) ** 2 + (P[c, 2] - P[a, 2]) ** 2
            if lab >= lbc and lab >= lca:
                ea = a
                eb = b
            elif lbc >= lca:
                ea = b
                eb = c
            else:
                ea = c
                eb = a
            x = 0.5 * (P[ea, 0] + P[eb, 0])
            y = 0.5 * (P[ea, 1] + P[eb, 1])
            z = 0.5 * (P[ea, 2] + P[eb, 2])
            nf, ns = edge_facets(S.T, S.NB, B.FM, B.RING, t, ea, eb, B.AL2)
            kind = FACET if (nf == 1 and ns == 2) else SEGMENT
            fface = -1
    STATS[6] += 1
    return FAILED


@njit(refcount=False)
def improve_target(S, W, CT, B, s, w0, w1, w2, w3, nv, max_v, tries_left, stamp,
                   midpoint_faces, OUTT, STATS):
    """The Backward-LE-Delaunay-Improvement of target slot s (vertices w0..w3): while
    it exists, insert the midpoint of the greatest terminal edge of 3D-LEPP(s)
    (lepp.lepp_terminal, boundary treatment by _place), at most `tries_left`
    insertions and up to vertex count max_v.  New vertices are nv, nv + 1, ...  The
    new tetrahedra of every insertion are appended to OUTT (OUTT[0] holds the count).

    Returns (code, nv, tries used, stamp): code OK (t is gone), BUDGET (max_v reached),
    PAUSE (tries used up or OUTT nearly full: the caller drains it and may call again),
    FAILED (nothing could be inserted: the caller gives the target up), ENCROACHED
    (midpoint_faces & 2, surface="keep": the terminal edge is on the surface, or its
    midpoint would split or encroach it; the caller gives the target up), FULL /
    NEED_WORK (grow the arrays, vertex arrays included when nv == len(P), and call
    again)."""
    T = S.T
    tries = 0
    while True:
        b = 4 * s
        if S.ALIVE[s] == 0 or T[b] != w0 or T[b + 1] != w1 or T[b + 2] != w2 or \
                T[b + 3] != w3:
            return OK, nv, tries, stamp
        if tries >= tries_left:
            return PAUSE, nv, tries, stamp
        if nv >= max_v:
            return BUDGET, nv, tries, stamp
        if nv >= S.P.shape[0]:
            return FULL, nv, tries, stamp
        if OUTT[0] + 2 * W.CAV.shape[0] + 2 >= OUTT.shape[0]:
            return PAUSE, nv, tries, stamp
        stamp += 1
        a, c, t, nsets, visited, code = lepp_terminal(S.P, T, S.NB, B.IN, B.VIS, stamp,
                                                      B.STK, B.RING, s)
        if a < 0:
            return FAILED, nv, tries, stamp
        nf, ns = edge_facets(T, S.NB, B.FM, B.RING, t, a, c, B.AL2)
        kind = INTERIOR
        fac = -1
        if ns > 0:
            if nf == 1 and ns == 2:
                kind = FACET
                fac = B.AL2[0]
            else:
                kind = SEGMENT
        if kind != INTERIOR and midpoint_faces & 2:
            return ENCROACHED, nv, tries, stamp   # the terminal edge is on the kept surface
        S.ID[nv] = nv - 1
        code = _place(S, W, CT, B, nv, 0.5 * (S.P[a, 0] + S.P[c, 0]),
                      0.5 * (S.P[a, 1] + S.P[c, 1]), 0.5 * (S.P[a, 2] + S.P[c, 2]), t, kind,
                      a, c, fac, midpoint_faces, STATS)
        if code == FULL or code == NEED_WORK or code == ENCROACHED:
            return code, nv, tries, stamp
        if code != OK:
            return FAILED, nv, tries, stamp
        n = CT[CT_NEED]
        k = OUTT[0]
        for i in range(n):
            OUTT[1 + k + i] = B.NEWT[i]
        OUTT[0] = k + n
        nv += 1
        tries += 1
