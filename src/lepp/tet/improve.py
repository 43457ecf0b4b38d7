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
              rejected if it encroaches a subsegment touching its cavity; its cavity
              is the exact one (exact_cavity, below), which never crosses a subface
    SEGMENT   the midpoint of edge (ea, eb) (a subsegment or a facet edge): the facets
              around the edge are allowed; exact cavity, no diametral tests

Both boundary kinds may also answer ENCROACHED for a subface p cannot see from a
tetrahedron it must take (p on or beyond its plane): that subface is split first.  An
interior point takes the Delaunay cavity, or the exact one when that would give a
tetrahedron without positive volume (the mesh is not exactly Delaunay near boundary
points any more: valid, positive and conforming).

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
from ..predicates import orient2d, incircle, orient3d
from .geometry import conflict, vol6
from .topology import fill_cavity
from .lepp import edge_ring, ring_face, lepp_terminal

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
    FR    float64 (f, 10)   per facet id m: FR[m, 0] == 1: the facet's own 2D frame
                            (origin FR[m, 1:4], orthonormal axes FR[m, 4:7] and
                            FR[m, 7:10]) decides its 2D cavities (facet_ax: a facet
                            planar only within rounding); 0 (or m beyond the table):
                            the projection along an axis (facet_frames)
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
    FR: np.ndarray


def new_boundary(t_cap, cav_cap, frames=None):
    return BoundaryState(IN=np.zeros(t_cap, np.uint8), FM=np.zeros(4 * t_cap, np.int32),
                         VIS=np.zeros(t_cap, np.int32), STK=np.zeros(1 << 16, np.int32),
                         RING=np.zeros(1024, np.int32), OWN=np.zeros(cav_cap, np.uint8),
                         BM=np.zeros(cav_cap, np.int32), NEWT=np.zeros(cav_cap, np.int32),
                         RX=np.zeros(3 * 8 * cav_cap, np.int32), AL=np.zeros(16, np.int32),
                         AL2=np.zeros(16, np.int32), ENC=np.zeros(8, np.int32),
                         CC=np.zeros(3, np.float64),
                         FR=(np.zeros((0, 10), np.float64) if frames is None else
                             np.ascontiguousarray(frames, np.float64)))


@njit(refcount=False)
def _coplanar(A, X):
    """Every point X[i] exactly in the plane of the triangle A[0:3] (orient3d)."""
    for i in range(X.shape[0]):
        if orient3d(A[0, 0], A[0, 1], A[0, 2], A[1, 0], A[1, 1], A[1, 2],
                    A[2, 0], A[2, 1], A[2, 2], X[i, 0], X[i, 1], X[i, 2]) != 0.0:
            return False
    return True


def facet_frames(P, T, FM, n_slots):
    """The FR table of BoundaryState from the subfaces of the tetrahedra T[:4 n_slots]
    (face marks FM): per facet id, 0 if its subfaces' vertices are exactly coplanar
    (exact orient3d against its largest subface; among them a facet in a coordinate
    plane, whose axis projection is exact and undistorted: an exactly planar facet keeps
    the axis projection, which works there), else (a facet planar only within rounding)
    1, the first vertex met as origin, and an orthonormal frame of the plane of the
    summed normal (each subface normal turned to agree with the largest one).  A
    vertex's frame coordinates are a fixed function of its coordinates (frame_uv), so
    orient2d / incircle on them are exact predicates of one planar point set: the
    facet's 2D cavities are Delaunay in the facet's own metric, where an axis
    projection of a tilted facet turns circles into ellipses."""
    FM = np.asarray(FM[: 4 * n_slots])
    faces = np.flatnonzero(FM)
    nf = int(FM.max(initial=0))
    FR = np.zeros((nf, 10), np.float64)
    if not len(faces):
        return FR
    t = faces >> 2
    k = faces & 3
    T4 = np.asarray(T[: 4 * n_slots]).reshape(-1, 4)
    V = np.stack([T4[t, (k + 1) % 4], T4[t, (k + 2) % 4], T4[t, (k + 3) % 4]], axis=1)
    m = FM[faces] - 1
    A, Bv, C = P[V[:, 0]], P[V[:, 1]], P[V[:, 2]]
    N = np.cross(Bv - A, C - A)
    order = np.argsort(m, kind="stable")
    cuts = np.searchsorted(m[order], np.arange(nf + 1))
    for fid in range(nf):
        sel = order[cuts[fid]:cuts[fid + 1]]
        if not len(sel):
            continue
        X = P[np.unique(V[sel])]
        if np.any(np.all(X == X[0], axis=0)):
            continue
        n = N[sel]
        big = int(np.argmax(np.einsum("ij,ij->i", n, n)))
        ref = n[big]
        if _coplanar(P[V[sel[big]]], X):
            continue
        n = n * np.where(n @ ref < 0.0, -1.0, 1.0)[:, None]
        n = n.sum(axis=0)
        nn = np.sqrt(n @ n)
        if not nn > 0.0:
            continue
        n = n / nn
        ax = np.zeros(3)
        ax[int(np.argmin(np.abs(n)))] = 1.0
        e1 = np.cross(n, ax)
        e1 /= np.sqrt(e1 @ e1)
        e2 = np.cross(n, e1)
        e2 /= np.sqrt(e2 @ e2)
        FR[fid, 0] = 1.0
        FR[fid, 1:4] = X[0]
        FR[fid, 4:7] = e1
        FR[fid, 7:10] = e2
    return FR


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
        f = ring_face(T, NB, RING, n, i, a, b)
        if f < 0 or FM[f] == 0:
            continue
        m = FM[f]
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


# --------------------------------------------------------------------------- exact facet cavity
# A boundary point (kinds FACET, SEGMENT) is rounded off its facet or edge, so its
# cavity is decided combinatorially instead of by the floating diametral tests: the 2D
# cavity C2 in each facet around p grows by the exact incircle test in the facet's 2D
# view (facet_ax): for a facet in a coordinate plane the projection along that axis (the
# projected coordinates are the floats themselves), for any other facet its own fixed
# orthonormal frame (B.FR, facet_frames: an axis projection of a tilted plane turns
# circles into ellipses, and the facet's triangulation would be Delaunay in a stretched
# metric); orient2d / incircle on those coordinates are exact either way; the
# 3D cavity holds the tetrahedra on both sides of C2 and grows by the conflict test
# without ever crossing a subface, and a cavity that would give a new tetrahedron without
# positive volume (exact orient3d) or a new tetrahedron on a subface of p's own facet is
# shrunk, never refused, until it is star-shaped from p; only when a tetrahedron p must
# be in (around the edge p splits, or of the subface p is put in) has to go is the point
# refused (DEGENERATE).  C2 entries, in B.RX while the cavity is decided (4 ints each):
# face index (one side), facet id, 2D view (facet_ax), flags (1: in C2, 2: required).
C2_ALIVE = 1
C2_REQ = 2
# W.MK values while the exact cavity is decided
MK_IN = 1          # in the cavity
MK_REQ = 3         # in the cavity, required
MK_OUT = 4         # was in the cavity, removed again
MK_SEEN = 5        # reached (connectivity search), MK_IN before
MK_SEEN_REQ = 6    # reached, MK_REQ before


@njit(refcount=False)
def normal_axis(P, a, b, c):
    """The axis of the largest component of the normal of triangle (a, b, c)."""
    ux = P[b, 0] - P[a, 0]
    uy = P[b, 1] - P[a, 1]
    uz = P[b, 2] - P[a, 2]
    vx = P[c, 0] - P[a, 0]
    vy = P[c, 1] - P[a, 1]
    vz = P[c, 2] - P[a, 2]
    nx = abs(uy * vz - uz * vy)
    ny = abs(uz * vx - ux * vz)
    nz = abs(ux * vy - uy * vx)
    if nx >= ny and nx >= nz:
        return 0
    if ny >= nz:
        return 1
    return 2


@njit(refcount=False, inline="always")
def orient_proj(P, ax, a, b, c):
    """Exact orient2d of vertices a, b, c projected along axis ax."""
    i = 1 if ax == 0 else 0
    j = 1 if ax == 2 else 2
    return orient2d(P[a, i], P[a, j], P[b, i], P[b, j], P[c, i], P[c, j])


@njit(refcount=False)
def facet_ax(FR, m, P, a, b, c):
    """How the 2D cavity of facet m is decided, for its subface (a, b, c): 3 + m (the
    facet's own frame, B.FR) if the facet has one, else the axis of the subface's
    largest normal component (normal_axis: exact for a facet in a coordinate plane)."""
    if m >= 0 and m < FR.shape[0] and FR[m, 0] == 1.0:
        return 3 + m
    return normal_axis(P, a, b, c)


@njit(refcount=False)
def frame_uv(P, FR, m, a):
    """Coordinates of vertex a in the 2D frame of facet m (a fixed rounding of its
    projection: the same floats every time)."""
    x = P[a, 0] - FR[m, 1]
    y = P[a, 1] - FR[m, 2]
    z = P[a, 2] - FR[m, 3]
    u = x * FR[m, 4] + y * FR[m, 5] + z * FR[m, 6]
    v = x * FR[m, 7] + y * FR[m, 8] + z * FR[m, 9]
    return u, v


@njit(refcount=False, inline="always")
def view_uv(P, FR, ax, a):
    """Coordinates of vertex a in the 2D view ax of facet_ax: for ax < 3 the projection
    along axis ax (the floats themselves), else the frame of facet ax - 3 (frame_uv)."""
    if ax < 3:
        i = 1 if ax == 0 else 0
        j = 1 if ax == 2 else 2
        return P[a, i], P[a, j]
    return frame_uv(P, FR, ax - 3, a)


@njit(refcount=False)
def orient_f(P, FR, ax, a, b, c):
    """Exact orient2d of a, b, c in the 2D view ax (view_uv)."""
    au, av = view_uv(P, FR, ax, a)
    bu, bv = view_uv(P, FR, ax, b)
    cu, cv = view_uv(P, FR, ax, c)
    return orient2d(au, av, bu, bv, cu, cv)


@njit(refcount=False)
def in_circle_f(P, FR, ax, a, b, c, d):
    """d strictly inside the circle through a, b, c (any orientation) in the 2D view ax
    (view_uv; exact)."""
    au, av = view_uv(P, FR, ax, a)
    bu, bv = view_uv(P, FR, ax, b)
    cu, cv = view_uv(P, FR, ax, c)
    du, dv = view_uv(P, FR, ax, d)
    o = orient2d(au, av, bu, bv, cu, cv)
    s = incircle(au, av, bu, bv, cu, cv, du, dv)
    return (o > 0.0 and s > 0.0) or (o < 0.0 and s < 0.0)


@njit(refcount=False)
def in_triangle_f(P, FR, ax, a, b, c, d):
    """d strictly inside triangle (a, b, c) in the 2D view ax (view_uv; exact)."""
    o = orient_f(P, FR, ax, a, b, c)
    if o == 0.0:
        return False
    o1 = orient_f(P, FR, ax, a, b, d)
    o2 = orient_f(P, FR, ax, b, c, d)
    o3 = orient_f(P, FR, ax, c, a, d)
    if o > 0.0:
        return o1 > 0.0 and o2 > 0.0 and o3 > 0.0
    return o1 < 0.0 and o2 < 0.0 and o3 < 0.0


@njit(refcount=False, inline="always")
def _fv(T, f, i):
    """Vertex i (0..2) of face f."""
    return T[4 * (f >> 2) + ((f & 3) + 1 + i) % 4]


@njit(refcount=False)
def _facet_nbr(T, NB, FM, RING, c, u, v, m, f):
    """The other subface around edge (u, v) of tetrahedron c when the edge lies inside
    facet m (exactly two subfaces around it, both of m, one of them face f): its face
    index; -1 when the edge is a subsegment; -2 when RING is too small."""
    n = edge_ring(T, NB, c, u, v, RING)
    if n < 0:
        return -2
    ns = 0
    other = -1
    for i in range(n):
        g = ring_face(T, NB, RING, n, i, u, v)
        if g < 0 or FM[g] == 0:
            continue
        ns += 1
        if FM[g] != m + 1:
            return -1
        if g != f and NB[g] != f:
            other = g
    if ns != 2:
        return -1
    return other


@njit(refcount=False)
def _c2_find(C2, nc2, f, g):
    """The live C2 entry of face f (or its twin g), or -1."""
    for j in range(nc2):
        if C2[4 * j + 3] & C2_ALIVE and (C2[4 * j] == f or C2[4 * j] == g):
            return j
    return -1


@njit(refcount=False)
def _c2_has_edge(T, C2, nc2, j0, m, u, v):
    """A live C2 entry other than j0, of facet m, has the edge (u, v)."""
    for j in range(nc2):
        if j == j0 or C2[4 * j + 1] != m or not (C2[4 * j + 3] & C2_ALIVE):
            continue
        f = C2[4 * j]
        hu = False
        hv = False
        for i in range(3):
            x = _fv(T, f, i)
            if x == u:
                hu = True
            elif x == v:
                hv = True
        if hu and hv:
            return True
    return False


@njit(refcount=False)
def _remove_tet(T, NB, FM, MK, C2, nc2, STK, c):
    """Take tetrahedron c out of the exact cavity, with every C2 subface it is behind and
    the tetrahedron on the other side of those.  False if a required tetrahedron or
    subface would have to go."""
    top = 0
    STK[top] = c
    top += 1
    while top > 0:
        top -= 1
        t = STK[top]
        mt = MK[t]
        if mt == MK_REQ:
            return False
        if mt != MK_IN:
            continue
        MK[t] = MK_OUT
        for k in range(4):
            f = 4 * t + k
            if FM[f] == 0:
                continue
            j = _c2_find(C2, nc2, f, NB[f])
            if j < 0:
                continue
            if C2[4 * j + 3] & C2_REQ:
                return False
            C2[4 * j + 3] = 0
            if top == STK.shape[0]:
                return False
            STK[top] = NB[f] >> 2
            top += 1
    return True


@njit(refcount=False)
def _not_solid(P, a, b, c, d):
    """Tetrahedron (a, b, c, d) not positive (exact), or positive by less than 1e-9 of
    its longest edge cubed (a flat tetrahedron only rounding keeps positive)."""
    v = vol6(P, a, b, c, d)
    if v <= 0.0:
        return True
    lm = 0.0
    for (x, y) in ((a, b), (a, c), (a, d), (b, c), (b, d), (c, d)):
        lm = max(lm, (P[x, 0] - P[y, 0]) ** 2 + (P[x, 1] - P[y, 1]) ** 2 +
                 (P[x, 2] - P[y, 2]) ** 2)
    return v <= 1e-9 * lm * np.sqrt(lm)


@njit(refcount=False)
def _flat_outside(P, T, IN, c):
    """Tetrahedron c outside the domain, finite and flat (_not_solid)."""
    if IN[c] != 0:
        return False
    b = 4 * c
    for j in range(4):
        if T[b + j] == INF:
            return False
    return _not_solid(P, T[b], T[b + 1], T[b + 2], T[b + 3])


@njit(refcount=False, inline="always")
def _incav(m):
    return m == MK_IN or m == MK_REQ


@njit(refcount=False)
def _hadd(HK, HV, HS, stamp, key):
    """Count key in the hash (stamped entries); returns the new count, -1 if full."""
    mask = HK.shape[0] - 1
    h = (key * 2654435761) & mask
    for _ in range(HK.shape[0]):
        if HS[h] != stamp:
            HS[h] = stamp
            HK[h] = key
            HV[h] = 1
            return 1
        if HK[h] == key:
            HV[h] += 1
            return HV[h]
        h = (h + 1) & mask
    return -1


@njit(refcount=False)
def _hget(HK, HV, HS, stamp, key):
    mask = HK.shape[0] - 1
    h = (key * 2654435761) & mask
    for _ in range(HK.shape[0]):
        if HS[h] != stamp:
            return 0
        if HK[h] == key:
            return HV[h]
        h = (h + 1) & mask
    return 0


@njit(refcount=False, inline="always")
def _ekey(u, v):
    return (np.int64(min(u, v)) << 31) | np.int64(max(u, v))


@njit(refcount=False)
def _unmark_all(MK, CAV, ncav):
    for i in range(ncav):
        MK[CAV[i]] = 0


@njit(refcount=False)
def exact_cavity(S, W, CT, B, p, nreq, t_edge, ea, eb, fface, nal):
    """The cavity of boundary point p decided exactly and combinatorially (see above):
    required tetrahedra B.STK[:nreq] (all taken), the 2D cavity in the allowed facets
    B.AL[:nal] from the subfaces around edge (ea, eb) of tetrahedron t_edge (if ea >= 0)
    or from subface fface (if >= 0), shrunk until every new tetrahedron is positive.
    Into W.CAV[:ncav] and the boundary faces W.BV / BK / BO[:nbf] as dig_forced; marks
    cleared on return.  Returns (ncav, nbf, code): OK, NEED_WORK, DEGENERATE (a required
    tetrahedron or subface would go, a vertex would be swallowed or the cavity's
    boundary is not a surface) or FAILED."""
    P = S.P
    ID = S.ID
    T = S.T
    NB = S.NB
    MK = W.MK
    CAV = W.CAV
    BV = W.BV
    BK = W.BK
    BO = W.BO
    FM = B.FM
    AL = B.AL
    C2 = B.RX
    STK = B.STK
    RING = B.RING
    capc = CAV.shape[0]
    capq = C2.shape[0] // 4
    # the required tetrahedra
    ncav = 0
    for i in range(nreq):
        u = STK[i]
        if MK[u] != 0:
            continue
        if ncav == capc:
            CT[CT_NEED] = 2 * capc
            _unmark_all(MK, CAV, ncav)
            return ncav, 0, NEED_WORK
        MK[u] = MK_REQ
        CAV[ncav] = u
        ncav += 1
    # the seed subfaces of C2: around the edge, or the subface
    nc2 = 0
    if nal > 0 and ea >= 0:
        n = edge_ring(T, NB, t_edge, ea, eb, RING)
        if n < 0:
            _unmark_all(MK, CAV, ncav)
            return ncav, 0, FAILED
        for i in range(n):
            g = ring_face(T, NB, RING, n, i, ea, eb)
            if g < 0 or FM[g] == 0 or not _allowed(AL, nal, FM[g] - 1):
                continue
            if nc2 == capq:
                CT[CT_NEED] = 2 * capc
                _unmark_all(MK, CAV, ncav)
                return ncav, 0, NEED_WORK
            C2[4 * nc2] = g
            C2[4 * nc2 + 1] = FM[g] - 1
            C2[4 * nc2 + 2] = facet_ax(B.FR, FM[g] - 1, P, _fv(T, g, 0), _fv(T, g, 1),
                                        _fv(T, g, 2))
            C2[4 * nc2 + 3] = C2_ALIVE | C2_REQ
            nc2 += 1
    if nal > 0 and fface >= 0:
        C2[0] = fface
        C2[1] = FM[fface] - 1
        C2[2] = facet_ax(B.FR, FM[fface] - 1, P, _fv(T, fface, 0), _fv(T, fface, 1),
                         _fv(T, fface, 2))
        C2[3] = C2_ALIVE | C2_REQ
        nc2 = 1
    # C2 grows across facet edges (not subsegments, not the edge p splits) to the
    # subfaces whose circumcircle holds p, exactly in the facet's projection
    i = 0
    while i < nc2:
        f = C2[4 * i]
        m = C2[4 * i + 1]
        ax = C2[4 * i + 2]
        i += 1
        c = f >> 2
        for e in range(3):
            u = _fv(T, f, e)
            v = _fv(T, f, (e + 1) % 3)
            if (u == ea and v == eb) or (u == eb and v == ea):
                continue
            g = _facet_nbr(T, NB, FM, RING, c, u, v, m, f)
            if g == -2:
                _unmark_all(MK, CAV, ncav)
                return ncav, 0, FAILED
            if g < 0 or _c2_find(C2, nc2, g, NB[g]) >= 0:
                continue
            if not in_circle_f(P, B.FR, ax, _fv(T, g, 0), _fv(T, g, 1), _fv(T, g, 2), p):
                continue
            if nc2 == capq:
                CT[CT_NEED] = 2 * capc
                _unmark_all(MK, CAV, ncav)
                return ncav, 0, NEED_WORK
            C2[4 * nc2] = g
            C2[4 * nc2 + 1] = m
            C2[4 * nc2 + 2] = ax
            C2[4 * nc2 + 3] = C2_ALIVE
            nc2 += 1
    # the tetrahedra on both sides of C2, then the conflict growth never crossing a subface
    for j in range(nc2):
        f = C2[4 * j]
        for s in range(2):
            u = (f >> 2) if s == 0 else (NB[f] >> 2)
            if MK[u] != 0:
                continue
            if ncav == capc:
                CT[CT_NEED] = 2 * capc
                _unmark_all(MK, CAV, ncav)
                return ncav, 0, NEED_WORK
            MK[u] = MK_IN
            CAV[ncav] = u
            ncav += 1
    i = 0
    while i < ncav:
        t = CAV[i]
        i += 1
        for k in range(4):
            f = 4 * t + k
            if FM[f] != 0:
                continue
            u = NB[f] >> 2
            if MK[u] != 0:
                continue
            if conflict(P, ID, T, NB, u, p):
                if ncav == capc:
                    CT[CT_NEED] = 2 * capc
                    _unmark_all(MK, CAV, ncav)
                    return ncav, 0, NEED_WORK
                MK[u] = MK_IN
                CAV[ncav] = u
                ncav += 1
    if ncav > STK.shape[0]:
        _unmark_all(MK, CAV, ncav)
        return ncav, 0, FAILED
    # repair to a fixed point.  Each round removes a tetrahedron that is not required,
    # or adds a required one (a required tetrahedron with a bad face takes its
    # neighbour across that face: the cavity must grow there), so it ends.
    degenerate = 0
    for _ in range(4 * capc + 16):
        changed = False
        for i in range(ncav):
            c = CAV[i]
            if not _incav(MK[c]):
                continue
            bc = 4 * c
            for k in range(4):
                f = bc + k
                g = NB[f]
                u = g >> 2
                m = FM[f]
                bad = 0
                if m != 0:
                    inc2 = _c2_find(C2, nc2, f, g) >= 0
                    if _incav(MK[u]):
                        if inc2:
                            continue
                        bad = 1       # a subface not in C2 with the cavity on both sides
                    elif _allowed(AL, nal, m - 1) and not _flat_outside(P, T, B.IN, c):
                        bad = 2       # a new tetrahedron on a subface of p's own facet
                elif _incav(MK[u]):
                    continue
                if bad == 0:
                    x0 = p if k == 0 else T[bc]
                    x1 = p if k == 1 else T[bc + 1]
                    x2 = p if k == 2 else T[bc + 2]
                    x3 = p if k == 3 else T[bc + 3]
                    if x0 != INF and x1 != INF and x2 != INF and x3 != INF:
                        # a flat tetrahedron outside the domain (a facet that is not
                        # axis-parallel has them between its subfaces and the hull):
                        # its pieces need only be positive; elsewhere a flat new
                        # tetrahedron is refused (the cavity shrinks)
                        if _flat_outside(P, T, B.IN, c):
                            if vol6(P, x0, x1, x2, x3) <= 0.0:
                                bad = 3
                        elif _not_solid(P, x0, x1, x2, x3):
                            bad = 3
                if bad == 0:
                    continue
                changed = True
                victim = c
                if bad == 1 and MK[c] == MK_REQ:
                    victim = u
                if MK[victim] != MK_REQ:
                    if not _remove_tet(T, NB, FM, MK, C2, nc2, STK, victim):
                        degenerate = 1
                elif m != 0 and _allowed(AL, nal, m - 1) and (
                        bad != 3 or (fface >= 0 and _flat_outside(P, T, B.IN, c))):
                    # a required tetrahedron on a subface of a facet p splits (a flat
                    # tetrahedron between two subfaces of one facet, on a facet that is
                    # not axis-parallel): that subface is split by p too, so it joins
                    # C2 and the tetrahedron across it the cavity (instead of answering
                    # ENCROACHED, whose split met the same flat tetrahedron: a cycle);
                    # also when the new tetrahedron on it would not be positive, if p
                    # is put inside a subface (fface) and the required tetrahedron is
                    # such a flat one outside the domain: p lies on the other subface's
                    # plane within rounding (answering ENCROACHED there made the split
                    # of that subface meet p's subface the same way: a cycle of 32
                    # redirections)
                    if _c2_find(C2, nc2, f, g) < 0:
                        if nc2 == capq:
                            CT[CT_NEED] = 2 * capc
                            _unmark_all(MK, CAV, ncav)
                            return ncav, 0, NEED_WORK
                        C2[4 * nc2] = f
                        C2[4 * nc2 + 1] = m - 1
                        C2[4 * nc2 + 2] = facet_ax(B.FR, m - 1, P, _fv(T, f, 0),
                                                   _fv(T, f, 1), _fv(T, f, 2))
                        C2[4 * nc2 + 3] = C2_ALIVE | C2_REQ
                        nc2 += 1
                    if not _incav(MK[u]):
                        if MK[u] == 0:
                            if ncav == capc:
                                CT[CT_NEED] = 2 * capc
                                _unmark_all(MK, CAV, ncav)
                                return ncav, 0, NEED_WORK
                            CAV[ncav] = u
                            ncav += 1
                        MK[u] = MK_IN
                elif m != 0:
                    # a required tetrahedron on a subface that p cannot see (p is on
                    # its plane, or beyond it): p encroaches that subface, which is
                    # split instead
                    B.ENC[0] = 1
                    B.ENC[1] = _fv(T, f, 0)
                    B.ENC[2] = _fv(T, f, 1)
                    B.ENC[3] = _fv(T, f, 2)
                    B.ENC[4] = f
                    _unmark_all(MK, CAV, ncav)
                    return ncav, 0, ENCROACHED
                else:
                    # grow: the neighbour across the face becomes required
                    if ncav == capc:
                        CT[CT_NEED] = 2 * capc
                        _unmark_all(MK, CAV, ncav)
                        return ncav, 0, NEED_WORK
                    if MK[u] == 0:
                        CAV[ncav] = u
                        ncav += 1
                    MK[u] = MK_REQ
                break
            if degenerate:
                break
        if degenerate:
            break
        # C2 star-shaped from p in 2D: p strictly inside every boundary edge of C2
        for j in range(nc2):
            if not (C2[4 * j + 3] & C2_ALIVE):
                continue
            f = C2[4 * j]
            m = C2[4 * j + 1]
            ax = C2[4 * j + 2]
            for e in range(3):
                u = _fv(T, f, e)
                v = _fv(T, f, (e + 1) % 3)
                w = _fv(T, f, (e + 2) % 3)
                if (u == ea and v == eb) or (u == eb and v == ea):
                    continue
                if _c2_has_edge(T, C2, nc2, j, m, u, v):
                    continue
                o1 = orient_f(P, B.FR, ax, u, v, w)
                o2 = orient_f(P, B.FR, ax, u, v, p)
                if (o1 > 0.0 and o2 > 0.0) or (o1 < 0.0 and o2 < 0.0):
                    continue
                changed = True
                if C2[4 * j + 3] & C2_REQ:
                    degenerate = 3
                    break
                C2[4 * j + 3] = 0
                if not (_remove_tet(T, NB, FM, MK, C2, nc2, STK, f >> 2) and
                        _remove_tet(T, NB, FM, MK, C2, nc2, STK, NB[f] >> 2)):
                    degenerate = 4
                break
            if degenerate:
                break
        if degenerate:
            break
        if changed:
            # keep the part connected to the first required tetrahedron (across faces
            # that are not subfaces, or are subfaces of C2)
            s0 = CAV[0]
            MK[s0] = MK_SEEN_REQ
            STK[0] = s0
            qh = 0
            qt = 1
            while qh < qt:
                t = STK[qh]
                qh += 1
                for k in range(4):
                    f = 4 * t + k
                    u = NB[f] >> 2
                    mu = MK[u]
                    if not _incav(mu):
                        continue
                    if FM[f] != 0 and _c2_find(C2, nc2, f, NB[f]) < 0:
                        continue
                    MK[u] = MK_SEEN if mu == MK_IN else MK_SEEN_REQ
                    if qt == STK.shape[0]:
                        degenerate = 5
                        break
                    STK[qt] = u
                    qt += 1
            for i in range(ncav):
                c = CAV[i]
                mc = MK[c]
                if mc == MK_SEEN:
                    MK[c] = MK_IN
                elif mc == MK_SEEN_REQ:
                    MK[c] = MK_REQ
                elif mc == MK_IN:
                    MK[c] = MK_OUT
                elif mc == MK_REQ:
                    degenerate = 5
            for j in range(nc2):
                if C2[4 * j + 3] & C2_ALIVE:
                    f = C2[4 * j]
                    if not (_incav(MK[f >> 2]) and _incav(MK[NB[f] >> 2])):
                        if C2[4 * j + 3] & C2_REQ:
                            degenerate = 5
                        C2[4 * j + 3] = 0
            if degenerate:
                break
            continue
        # no vertex swallowed: every vertex of the cavity on its boundary
        nbf = 0
        for i in range(ncav):
            c = CAV[i]
            if not _incav(MK[c]):
                continue
            for k in range(4):
                if not _incav(MK[NB[4 * c + k] >> 2]):
                    nbf += 1
        if 6 * nbf + 64 > W.HK.shape[0]:
            CT[CT_NEED_HASH] = 6 * nbf + 64
            _unmark_all(MK, CAV, ncav)
            return ncav, nbf, NEED_WORK
        CT[CT_STAMP] += 1
        st = CT[CT_STAMP]
        for i in range(ncav):
            c = CAV[i]
            if not _incav(MK[c]):
                continue
            bc = 4 * c
            for k in range(4):
                if _incav(MK[NB[bc + k] >> 2]):
                    continue
                for q in range(4):
                    if q != k:
                        _hadd(W.HK, W.HV, W.HS, st, np.int64(T[bc + q]))
        swallowed = -1
        for i in range(ncav):
            c = CAV[i]
            if not _incav(MK[c]):
                continue
            for q in range(4):
                v = T[4 * c + q]
                if v != INF and _hget(W.HK, W.HV, W.HS, st, np.int64(v)) == 0:
                    swallowed = v
        if swallowed >= 0:
            took = False
            for i in range(ncav):
                c = CAV[i]
                if MK[c] != MK_IN:
                    continue
                for q in range(4):
                    if T[4 * c + q] == swallowed:
                        if not _remove_tet(T, NB, FM, MK, C2, nc2, STK, c):
                            degenerate = 6
                        took = True
                        break
                if degenerate:
                    break
            if not took:
                degenerate = 6
            if degenerate:
                break
            continue
        # the boundary a closed surface: every boundary edge in exactly two faces
        CT[CT_STAMP] += 1
        st = CT[CT_STAMP]
        for i in range(ncav):
            c = CAV[i]
            if not _incav(MK[c]):
                continue
            bc = 4 * c
            for k in range(4):
                if _incav(MK[NB[bc + k] >> 2]):
                    continue
                for q in range(4):
                    for r in range(q + 1, 4):
                        if q != k and r != k:
                            _hadd(W.HK, W.HV, W.HS, st, _ekey(T[bc + q], T[bc + r]))
        bx = -1
        by = -1
        for i in range(ncav):
            c = CAV[i]
            if not _incav(MK[c]) or bx >= 0:
                continue
            bc = 4 * c
            for k in range(4):
                if _incav(MK[NB[bc + k] >> 2]):
                    continue
                for q in range(4):
                    for r in range(q + 1, 4):
                        if q != k and r != k and bx < 0:
                            if _hget(W.HK, W.HV, W.HS, st, _ekey(T[bc + q], T[bc + r])) != 2:
                                bx = T[bc + q]
                                by = T[bc + r]
        if bx < 0:
            break
        # a pinched edge: the removable tetrahedra around it go
        took = False
        for i in range(ncav):
            c = CAV[i]
            if MK[c] != MK_IN:
                continue
            hx = False
            hy = False
            for q in range(4):
                if T[4 * c + q] == bx:
                    hx = True
                elif T[4 * c + q] == by:
                    hy = True
            if hx and hy:
                if not _remove_tet(T, NB, FM, MK, C2, nc2, STK, c):
                    degenerate = 7
                    break
                took = True
        if not took:
            degenerate = 7
        if degenerate:
            break
    else:
        degenerate = 8
    if degenerate:
        B.ENC[7] = degenerate
        _unmark_all(MK, CAV, ncav)
        return ncav, 0, DEGENERATE
    # compact the cavity, boundary faces as dig_forced
    j = 0
    for i in range(ncav):
        c = CAV[i]
        if _incav(MK[c]):
            CAV[j] = c
            j += 1
        else:
            MK[c] = 0
    ncav = j
    capb = BK.shape[0]
    nbf = 0
    for i in range(ncav):
        c = CAV[i]
        bc = 4 * c
        for k in range(4):
            f = NB[bc + k]
            if _incav(MK[f >> 2]):
                continue
            if nbf == capb:
                CT[CT_NEED] = 2 * capb
                _unmark_all(MK, CAV, ncav)
                return ncav, nbf, NEED_WORK
            q = 4 * nbf
            for x in range(4):
                BV[q + x] = T[bc + x]
            BV[q + k] = p
            BK[nbf] = k
            BO[nbf] = f
            nbf += 1
    _unmark_all(MK, CAV, ncav)
    # a fresh stamp for fill_cavity's edge hash (the checks above used the table)
    CT[CT_STAMP] += 1
    if 3 * nbf > W.HK.shape[0]:
        CT[CT_NEED_HASH] = 3 * nbf
        return ncav, nbf, NEED_WORK
    return ncav, nbf, OK


@njit(refcount=False)
def insert_vertex(S, W, CT, B, p, t_start, kind, ea, eb, fac, fface, check_encroach, force):
    """Insert vertex p (coordinates in S.P[p], S.ID[p] set) by Bowyer-Watson, keeping the
    subfaces (see the module docstring).  t_start: a live tetrahedron near p; if ea >= 0
    it has the edge (ea, eb) and p is put on that edge (its midpoint): the tetrahedra
    around it are taken into the cavity; if fface >= 0 p is put inside that subface and
    both tetrahedra of it are taken (rounding cannot leave a flat tetrahedron on the
    boundary); force = 0 takes neither (the plain conflict cavity).  check_encroach: 0
    skips the diametral tests.  Boundary points (and interior ones whose Delaunay cavity
    would give a tetrahedron without positive volume) take exact_cavity, which shrinks
    the cavity instead of refusing it: DEGENERATE only when a required tetrahedron or
    subface would have to go (B.ENC[7] says why, 1..8).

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
    nseed = 0
    if kind == INTERIOR:
        SEED[0] = t
        nseed = 1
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
    if kind == INTERIOR:
        # the Delaunay cavity (it may cross subfaces: then p encroaches, below); if it
        # would give a tetrahedron without positive volume (the mesh is no longer
        # Delaunay near earlier boundary points), the exact cavity instead
        ncav, nbf, code = dig_forced(S, W, CT, p, SEED, nseed)
        if code != OK:
            return code
        flat = False
        for i in range(nbf):
            q = 4 * i
            if (BV[q] != INF and BV[q + 1] != INF and BV[q + 2] != INF and
                    BV[q + 3] != INF and vol6(P, BV[q], BV[q + 1], BV[q + 2], BV[q + 3]) <= 0.0):
                flat = True
                break
        if flat:
            ncav, nbf, code = exact_cavity(S, W, CT, B, p, nseed, t_start, -1, -1, -1, 0)
            if code != OK:
                return code
    else:
        if nseed == 0:
            return FAILED
        ncav, nbf, code = exact_cavity(S, W, CT, B, p, nseed, t_start, ea, eb, fface, nal)
        if code != OK:
            return code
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
    return _commit(S, W, CT, B, p, ncav, nbf, nrx)


@njit(refcount=False)
def _commit(S, W, CT, B, p, ncav, nbf, nrx):
    """Replace the checked cavity W.CAV[:ncav] (boundary faces W.BV / BK / BO[:nbf]) by
    the tetrahedra joining p to its boundary, carrying IN and the face marks over; the
    removed subfaces' edges are B.RX[:nrx] (triples facet, u, v).  Returns OK or FULL."""
    T = S.T
    NB = S.NB
    CAV = W.CAV
    BO = W.BO
    BK = W.BK
    FM = B.FM
    IN = B.IN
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


# --------------------------------------------------------------------------- volume fallback
@njit(refcount=False, inline="always")
def _vol_with(P, T, b, k, p):
    """vol6 of tetrahedron (T[b:b+4]) with its slot k replaced by p (exact sign)."""
    v0 = p if k == 0 else T[b]
    v1 = p if k == 1 else T[b + 1]
    v2 = p if k == 2 else T[b + 2]
    v3 = p if k == 3 else T[b + 3]
    return vol6(P, v0, v1, v2, v3)


@njit(refcount=False)
def _cavity_faces(T, NB, MK, CAV, ncav, BV, BK, BO, p):
    """The boundary faces of the marked cavity CAV[:ncav] into BV / BK / BO (as
    dig_forced); returns their number, or -1 if BK is too short."""
    nbf = 0
    for i in range(ncav):
        c = CAV[i]
        bc = 4 * c
        for k in range(4):
            f = NB[bc + k]
            if MK[f >> 2] == 1:
                continue
            if nbf == BK.shape[0]:
                return -1
            q = 4 * nbf
            for j in range(4):
                BV[q + j] = T[bc + j]
            BV[q + k] = p
            BK[nbf] = k
            BO[nbf] = f
            nbf += 1
    return nbf


@njit(refcount=False)
def _grow_inside(S, W, B, p, t, lim):
    """The cavity of insert_inside for p strictly inside t: into W.CAV[:ncav], its
    boundary faces into W.BV / BK / BO[:nbf] (nbf -1: BK too short).  Marks cleared on
    return.  Returns (ncav, nbf)."""
    P = S.P
    T = S.T
    NB = S.NB
    MK = W.MK
    CAV = W.CAV
    FM = B.FM
    IN = B.IN
    MK[t] = 1
    CAV[0] = t
    ncav = 1
    i = 0
    while i < ncav and ncav < lim:
        c = CAV[i]
        i += 1
        bc = 4 * c
        for k in range(4):
            if ncav == lim:
                break
            f = bc + k
            if FM[f] != 0:
                continue
            u = NB[f] >> 2
            if MK[u] != 0 or IN[u] == 0 or inf_slot(T, u) >= 0:
                continue
            if not conflict(P, S.ID, T, NB, u, p):
                continue
            bu = 4 * u
            ok = True
            for j in range(4):
                if MK[NB[bu + j] >> 2] == 1:
                    if FM[bu + j] != 0:
                        ok = False        # a subface between two cavity tetrahedra
                        break
                elif _vol_with(P, T, bu, j, p) <= 0.0:
                    ok = False            # a new boundary face p does not see
                    break
            if ok:
                MK[u] = 1
                CAV[ncav] = u
                ncav += 1
    nbf = _cavity_faces(T, NB, MK, CAV, ncav, W.BV, W.BK, W.BO, p)
    if nbf > 0:
        # every vertex of the cavity on its boundary, else t alone
        enclosed = False
        for i in range(ncav):
            bc = 4 * CAV[i]
            for j in range(4):
                v = T[bc + j]
                seen = False
                for r in range(4 * nbf):
                    if W.BV[r] == v:
                        seen = True
                        break
                if not seen:
                    enclosed = True
                    break
            if enclosed:
                break
        if enclosed:
            _unmark_cav(MK, CAV, ncav)
            MK[t] = 1
            ncav = 1
            nbf = _cavity_faces(T, NB, MK, CAV, ncav, W.BV, W.BK, W.BO, p)
    _unmark_cav(MK, CAV, ncav)
    return ncav, nbf


@njit(refcount=False)
def insert_inside(S, W, CT, B, p, t, max_cav, min_dih):
    """The fallback of a volume target whose insertions were given up (issue 14): insert
    vertex p (S.ID[p] set) at a point strictly inside the inside tetrahedron t (of the
    centroid, points from it towards the circumcentre and towards each vertex, points of
    barycentric weights in {1, 2, 4}, each with the cavity below or t alone: of those whose new tetrahedra are all smaller than t, the
    one whose new tetrahedra have the largest smallest dihedral angle).  The cavity is t and,
    grown across faces that are no subface, tetrahedra of the domain in conflict with p
    whose taking leaves every boundary face positive seen from p (exact orient3d) and no
    subface between two cavity tetrahedra, at most max_cav of them; if it would enclose a
    vertex, t alone.  It never removes a subface (no diametral tests), so t is always
    split.  Returns OK (the new tetrahedra B.NEWT[:CT[CT_NEED]]), FULL / NEED_WORK (grow
    and call again; nothing changed) or DEGENERATE (no candidate strictly inside t
    whose new tetrahedra all have dihedral angles of at least min_dih; nothing
    changed)."""
    P = S.P
    T = S.T
    b = 4 * t
    a0 = T[b]
    gx = 0.25 * (P[T[b], 0] + P[T[b + 1], 0] + P[T[b + 2], 0] + P[T[b + 3], 0])
    gy = 0.25 * (P[T[b], 1] + P[T[b + 1], 1] + P[T[b + 2], 1] + P[T[b + 3], 1])
    gz = 0.25 * (P[T[b], 2] + P[T[b + 1], 2] + P[T[b + 2], 2] + P[T[b + 3], 2])
    # the circumcentre
    ux = P[T[b + 1], 0] - P[a0, 0]
    uy = P[T[b + 1], 1] - P[a0, 1]
    uz = P[T[b + 1], 2] - P[a0, 2]
    vx = P[T[b + 2], 0] - P[a0, 0]
    vy = P[T[b + 2], 1] - P[a0, 1]
    vz = P[T[b + 2], 2] - P[a0, 2]
    wx = P[T[b + 3], 0] - P[a0, 0]
    wy = P[T[b + 3], 1] - P[a0, 1]
    wz = P[T[b + 3], 2] - P[a0, 2]
    lu = ux * ux + uy * uy + uz * uz
    lv = vx * vx + vy * vy + vz * vz
    lw = wx * wx + wy * wy + wz * wz
    c1x = vy * wz - vz * wy
    c1y = vz * wx - vx * wz
    c1z = vx * wy - vy * wx
    c2x = wy * uz - wz * uy
    c2y = wz * ux - wx * uz
    c2z = wx * uy - wy * ux
    c3x = uy * vz - uz * vy
    c3y = uz * vx - ux * vz
    c3z = ux * vy - uy * vx
    den = 2.0 * (ux * c1x + uy * c1y + uz * c1z)
    has_cc = den > 0.0
    if has_cc:
        ccx = P[a0, 0] + (lu * c1x + lv * c2x + lw * c3x) / den
        ccy = P[a0, 1] + (lu * c1y + lv * c2y + lw * c3y) / den
        ccz = P[a0, 2] + (lu * c1z + lv * c2z + lw * c3z) / den
    else:
        ccx = gx
        ccy = gy
        ccz = gz
    vt = tet_measures(P, T[b], T[b + 1], T[b + 2], T[b + 3])[4]
    lim = min(max_cav, W.CAV.shape[0])
    best = -1.0
    bx = gx
    by = gy
    bz = gz
    blim = 1
    NC = 9 + 81
    for cand2 in range(2 * NC):
        cl = lim if cand2 < NC else 1
        cand = cand2 if cand2 < NC else cand2 - NC
        if cand < 5:
            lam = 0.25 * cand
            x = gx + lam * (ccx - gx)
            y = gy + lam * (ccy - gy)
            z = gz + lam * (ccz - gz)
            if cand > 0 and not has_cc:
                continue
        elif cand < 9:
            v = T[b + cand - 5]
            x = gx + 0.25 * (P[v, 0] - gx)
            y = gy + 0.25 * (P[v, 1] - gy)
            z = gz + 0.25 * (P[v, 2] - gz)
        else:
            # barycentric weights in {1, 2, 4}
            g = cand - 9
            w0 = 1 << (g % 3)
            w1 = 1 << ((g // 3) % 3)
            w2 = 1 << ((g // 9) % 3)
            w3 = 1 << (g // 27)
            ws = float(w0 + w1 + w2 + w3)
            x = (w0 * P[T[b], 0] + w1 * P[T[b + 1], 0] + w2 * P[T[b + 2], 0] +
                 w3 * P[T[b + 3], 0]) / ws
            y = (w0 * P[T[b], 1] + w1 * P[T[b + 1], 1] + w2 * P[T[b + 2], 1] +
                 w3 * P[T[b + 3], 1]) / ws
            z = (w0 * P[T[b], 2] + w1 * P[T[b + 1], 2] + w2 * P[T[b + 2], 2] +
                 w3 * P[T[b + 3], 2]) / ws
        P[p, 0] = x
        P[p, 1] = y
        P[p, 2] = z
        inside = True
        for k in range(4):
            if _vol_with(P, T, b, k, p) <= 0.0:
                inside = False
                break
        if not inside:
            continue
        ncav, nbf = _grow_inside(S, W, B, p, t, cl)
        if nbf < 0:
            CT[CT_NEED] = 2 * W.BK.shape[0]
            return NEED_WORK
        # every new tetrahedron smaller than t (so that the fallbacks end), the one
        # with the largest smallest dihedral angle
        score = 180.0
        for i in range(nbf):
            q = 4 * i
            r = tet_measures(P, W.BV[q], W.BV[q + 1], W.BV[q + 2], W.BV[q + 3])
            if not r[4] < vt:
                score = -1.0
                break
            score = min(score, r[1])
        if score > best:
            best = score
            bx = x
            by = y
            bz = z
            blim = cl
    if best < 0.0 or best < min_dih:
        return DEGENERATE
    P[p, 0] = bx
    P[p, 1] = by
    P[p, 2] = bz
    ncav, nbf = _grow_inside(S, W, B, p, t, blim)
    if nbf < 0 or nbf > B.NEWT.shape[0]:
        CT[CT_NEED] = 2 * W.BK.shape[0]
        return NEED_WORK
    if 3 * nbf > W.HK.shape[0]:
        CT[CT_NEED_HASH] = 3 * nbf
        return NEED_WORK
    CT[CT_STAMP] += 1
    return _commit(S, W, CT, B, p, ncav, nbf, 0)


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
def _too_short(P, a, b, floor2, boundary):
    """Edge (a, b) not to be split: shorter than the resolution floor sqrt(floor2) (an
    absolute length, refine3d: 1e-12 of the domain's diameter), or, with `boundary`,
    than 1e-6 of its largest coordinate (or 1e-300).  The second rule is relative to
    the coordinates, so it never binds near the origin; the floor stops the cascade
    towards a small input angle there too."""
    sc = 1e-300
    l2 = 0.0
    for i in range(3):
        sc = max(sc, abs(P[a, i]), abs(P[b, i]))
        l2 += (P[a, i] - P[b, i]) ** 2
    return l2 < floor2 or (boundary and l2 < (1e-6 * sc) ** 2)


@njit(refcount=False)
def _place(S, W, CT, B, v, x, y, z, t, kind, ea, eb, fac, midpoint_faces, STATS, floor2):
    """Insert vertex v at (x, y, z), splitting what it encroaches instead (at most 32
    redirections; the vertex slot v is reused).  Returns the code of the last attempt
    (OK: inserted; FULL / NEED_WORK: grow and retry the step; ENCROACHED: bit 2 of
    midpoint_faces keeps the surface, and p would split or encroach it; FAILED with
    STATS[8] counted: the resolution floor, _too_short)."""
    P = S.P
    fface = -1
    for _ in range(32):
        if ea >= 0 and _too_short(P, ea, eb, floor2, kind != INTERIOR):
            # the edge to split is below the resolution floor, or a boundary edge a
            # millionth of its coordinates long (rounding would put its midpoint
            # visibly off the edge): the refinement goes on near an input angle below
            # the criteria; give up instead
            STATS[5] += 1
            STATS[8] += 1
            return FAILED
        P[v, 0] = x
        P[v, 1] = y
        P[v, 2] = z
        B.ENC[7] = 0
        code = insert_vertex(S, W, CT, B, v, t, kind, ea, eb, fac, fface, 1, 1)
        _count_refusal(STATS, B, code, kind, fface)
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
        if _too_short(P, a, b, floor2, False) and _too_short(P, b, c, floor2, False) and \
                _too_short(P, c, a, floor2, False):
            # every edge of the subface below the floor: its circumcentre and its
            # midpoints would be closer than half the floor to its vertices
            STATS[5] += 1
            STATS[8] += 1
            return FAILED
        if (midpoint_faces & 1) == 0:
            tri_circumcenter(P, a, b, c, B.CC)
            # the rounded circumcentre strictly inside the subface in the facet's
            # projection (exact), else the longest edge is split
            P[v, 0] = B.CC[0]
            P[v, 1] = B.CC[1]
            P[v, 2] = B.CC[2]
            if (_in_tri(P, a, b, c, B.CC) and
                    in_triangle_f(P, B.FR, facet_ax(B.FR, fac, P, a, b, c), a, b, c, v)):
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


REFUSAL_BASE = 9     # STATS[REFUSAL_BASE + 12 j + r]: refusals, see _count_refusal


@njit(refcount=False)
def _count_refusal(STATS, B, code, kind, fface):
    """Count a refused first attempt of _place (not ENCROACHED, not FULL / NEED_WORK)
    in STATS[REFUSAL_BASE + 12 j + r], if STATS is that long: j = 0 interior, 1 facet
    edge midpoint, 2 subface circumcentre, 3 segment point; r = 0 FAILED, 1..8
    DEGENERATE with exact_cavity's reason B.ENC[7], 9 DEGENERATE after it (a new
    tetrahedron not positive), 10 DUPLICATE, 11 other."""
    if code == OK or code == ENCROACHED or code == FULL or code == NEED_WORK:
        return
    if STATS.shape[0] < REFUSAL_BASE + 48:
        return
    if code == FAILED:
        r = 0
    elif code == DEGENERATE:
        r = B.ENC[7] if B.ENC[7] > 0 else 9
    elif code == DUPLICATE:
        r = 10
    else:
        r = 11
    j = 0 if kind == INTERIOR else 3 if kind == SEGMENT else 2 if fface >= 0 else 1
    STATS[REFUSAL_BASE + 12 * j + r] += 1


@njit(refcount=False)
def improve_target(S, W, CT, B, s, w0, w1, w2, w3, nv, max_v, tries_left, stamp,
                   midpoint_faces, OUTT, STATS, floor2):
    """The Backward-LE-Delaunay-Improvement of target slot s (vertices w0..w3): while
    it exists, insert the midpoint of the greatest terminal edge of 3D-LEPP(s)
    (lepp.lepp_terminal, boundary treatment by _place), at most `tries_left`
    insertions and up to vertex count max_v.  New vertices are nv, nv + 1, ...  The
    new tetrahedra of every insertion are appended to OUTT (OUTT[0] holds the count).
    No edge shorter than sqrt(floor2) is split (the resolution floor, _too_short).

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
                      a, c, fac, midpoint_faces, STATS, floor2)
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
