"""Smoothing of boundary Steiner points in the sliver removal (tet/optimize.py): a point
the improvement put on a facet moves within the facet's plane, a point it put on an
input edge moves along the edge; input vertices never move (nor boundary recovery's
points, which the engine counts as input, unless the caller frees them:
optimize(fixed_points=...), as mesh3d does).

Which points move (``smooth_boundary_vertex`` classifies from the subfaces around v)::

        facet point                      segment point
         l2 ---- l1                    x ------- y          a, b: the neighbours of v
        /  \\    /  \\                  | \\     / |          on its input edge (the two
      l3 --- v --- l0               a ====== v ====== b     subsegment edges at v);
        \\  /    \\  /                 | /     \\ |          x, y, ...: other subface
         l4 ---- l5                    z ------- w           vertices (any facets)

    every subface around v belongs to       exactly two edges at v are subsegments
    one facet F, and they form one disc     (subfaces of several facets, or not exactly
    l0 .. l(m-1) around v (no edge at v     two of one facet, around them), v lies on
    is a subsegment)                        the line a b strictly between a and b

Anything else (a corner where facets meet other than along one input edge, a broken
fan, a facet planar only within more than 1e-11 of its extent, an inside tetrahedron of
the star that is not strictly positive already) stays where it is.

Candidates.  Facet point: the centroid of its link vertices l0 .. l(m-1) projected to
F's plane, then random points in a disc of that plane around the best so far (radius a
fifth of v's shortest edge, halved every fourth try), each projected to the plane.  F's
plane is the least-squares plane of F's input vertices (``facet_planes``): for a rotated
facet, planar within rounding, every candidate is then within rounding of the plane the
checker (tet/check.py) takes.  Segment point: a + s (b - a) for s = 1/2 (the midpoint of
its neighbours), then random s around the best so far, in [0.05, 0.95].

A candidate is kept only if it raises the smallest dihedral angle of the inside
tetrahedra of v's star (by more than MIN_GAIN: sliding a segment point along its edge
keeps the dihedral angle at that edge, whose rounding must not count as a gain) and
- every inside tetrahedron of the star has strictly positive volume by the exact
  orient3d.  The outside ones (the engine keeps the whole tetrahedralization) are not
  tested: they are not part of the result, nothing after sliver removal looks at their
  shape, and among them are the flat ones on a facet that boundary recovery carved out
  (recover.carve_flat), whose vertices all lie in the facet's plane, so that their
  volume (1e-20 where the edges are 1e-2) takes either sign by rounding whenever v
  moves within that plane: testing them refused every move of a facet point next to
  them on a rotated input (bench_tet_ensemble.py, tunnel copy 0: 12.16 degrees left
  where a move in the plane reaches 17.8).  With keep_surface no boundary point moves,
  so the improvement run again after sliver removal finds the outside as it was.  The
  orient2d test below keeps the surface a valid triangulation of each facet;
- every subface around v keeps the sign of its exact orient2d in the projection along
  the largest normal component (F's normal for a facet point, each subface's own for a
  segment point); for a facet point the fan is consistently oriented, so this is the
  star-shaped test: v stays inside the polygon l0 .. l(m-1), i.e. in the union of its old
  subfaces, inside F;
- the quality floor and volume bound of the interior smoothing hold (qfloor, vmax; the
  volume bound not where the star's smallest angle is below vfree, as there:
  optimize's volume_yields_below);
- v comes no closer than the resolution floor to another vertex through the domain:
  its distance to every face opposite it in the inside tetrahedra of its star stays at
  least the floor, and its shortest edge (in the finite ones) too, or at least what it
  was (optimize.star_far, as in the interior smoothing; not the outside tetrahedra's
  faces, star_near2: through the outside only the edges at v are bounded).
A move changes no topology: every subface keeps its facet mark, every subsegment stays
a chain of mesh edges on its input edge.
"""
from typing import NamedTuple

import numpy as np

from .._jit import njit
from .geometry import vol6
from .mesh import INF, OUT, FIRST, CT_SLOTS
from .improve import tet_measures, orient_proj, normal_axis
from .optimize import vertex_star, floor_limits, star_far

NOT_MOVABLE = 0
ON_FACET = 1
ON_SEGMENT = 2

MIN_GAIN = 1e-6          # degrees: a smaller rise is rounding (an angle the move keeps)
SUB_CAP = 512            # subfaces around one vertex (each seen from both sides)


class BWork(NamedTuple):
    """Scratch arrays of smooth_boundary_vertex (one vertex at a time).

    SX, SY  int32 (SUB_CAP)   the subfaces around v as (v, SX[i], SY[i]), counter-
                              clockwise seen from outside the star tetrahedron they
                              were read from (so each subface twice, both ways)
    SF      int32 (SUB_CAP)   their facet
    SA      int32 (SUB_CAP)   projection axis of each
    SC      uint8 (SUB_CAP)   1: tested (the facet point's fan, one orientation)
    SG      float64 (SUB_CAP) orient2d sign before the move
    LV      int32 (SUB_CAP)   the link vertices of the subfaces
    LC      int32 (SUB_CAP)   ... how often each occurs in SX, SY (4 inside one facet)
    LF      int32 (SUB_CAP)   ... the facet of the first subface seen with it
    LM      int32 (SUB_CAP)   ... 1 if subfaces of another facet have it too
    """
    SX: np.ndarray
    SY: np.ndarray
    SF: np.ndarray
    SA: np.ndarray
    SC: np.ndarray
    SG: np.ndarray
    LV: np.ndarray
    LC: np.ndarray
    LF: np.ndarray
    LM: np.ndarray


def new_bwork():
    z = lambda dt: np.zeros(SUB_CAP, dt)  # noqa: E731
    return BWork(SX=z(np.int32), SY=z(np.int32), SF=z(np.int32), SA=z(np.int32),
                 SC=z(np.uint8), SG=z(np.float64), LV=z(np.int32), LC=z(np.int32),
                 LF=z(np.int32), LM=z(np.int32))


# --------------------------------------------------------------------------- planes
def facet_planes(eng, rel=1e-11):
    """The least-squares plane of each facet's input vertices (engine vertices below
    FIRST + n_input on the facet's subfaces): float64 (number of facets, 12) rows
    (centroid, unit normal, two unit in-plane axes e1, e2) and uint8 (number of
    facets,) 1 where the facet has three input vertices or more and all lie within
    rel times its extent of the plane (the others' points are not moved)."""
    S, B = eng.S, eng.B
    ns = int(eng.CT[CT_SLOTS])
    FM = B.FM[:4 * ns].reshape(-1, 4)
    nf = int(FM.max()) if FM.size else 0
    PL = np.zeros((max(nf, 1), 12))
    OK = np.zeros(max(nf, 1), np.uint8)
    if nf == 0:
        return PL, OK
    T = S.T[:4 * ns].reshape(-1, 4)
    t, k = np.nonzero((FM > 0) & (S.ALIVE[:ns, None] == 1))
    fac = np.repeat(FM[t, k].astype(np.int64) - 1, 3)
    ver = T[t[:, None], OUT[k]].ravel().astype(np.int64)
    keep = (ver >= FIRST) & (ver < FIRST + eng.n_input)
    nv = np.int64(len(S.P))
    pair = np.unique(fac[keep] * nv + ver[keep])
    f, v = pair // nv, pair % nv
    X = S.P[v]
    cnt = np.bincount(f, minlength=nf)
    c = np.zeros((nf, 3))
    for i in range(3):
        c[:, i] = np.bincount(f, weights=X[:, i], minlength=nf) / np.maximum(cnt, 1)
    D = X - c[f]
    C = np.zeros((nf, 3, 3))
    np.add.at(C, f, D[:, :, None] * D[:, None, :])
    w, U = np.linalg.eigh(C)
    n = U[:, :, 0]
    n /= np.linalg.norm(n, axis=1)[:, None]
    dev = np.zeros(nf)
    np.maximum.at(dev, f, np.abs((D * n[f]).sum(1)))
    ext = np.zeros(nf)
    np.maximum.at(ext, f, np.linalg.norm(D, axis=1))
    ax = np.argmin(np.abs(n), axis=1)
    E = np.zeros((nf, 3))
    E[np.arange(nf), ax] = 1.0
    e1 = np.cross(n, E)
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 = np.cross(n, e1)
    PL[:nf] = np.hstack([c, n, e1, e2])
    OK[:nf] = (cnt >= 3) & (ext > 0) & (dev <= rel * ext)
    return PL, OK


# --------------------------------------------------------------------------- kernel
@njit(refcount=False, inline="always")
def _out(k, j):
    """Local vertex j (0..2) of face k seen from outside (tet/mesh.OUT)."""
    if k == 0:
        return 1 + j
    if k == 1:
        return 0 if j == 0 else 3 if j == 1 else 2
    if k == 2:
        return 0 if j == 0 else 1 if j == 1 else 3
    return 0 if j == 0 else 2 if j == 1 else 1


@njit(refcount=False)
def _collect(P, T, FM, STAR, n, v, BW):
    """The subfaces around v into BW.SX, SY, SF and the link vertices into LV, LC, LF,
    LM.  Returns (number of subface sides, number of link vertices), (-1, 0) if the
    scratch arrays are too small."""
    ns = 0
    nl = 0
    for i in range(n):
        b = 4 * STAR[i]
        for k in range(4):
            if FM[b + k] == 0 or T[b + k] == v:
                continue
            x = -1
            y = -1
            for j in range(3):
                if T[b + _out(k, j)] == v:
                    x = T[b + _out(k, (j + 1) % 3)]
                    y = T[b + _out(k, (j + 2) % 3)]
            if x < 0 or ns == SUB_CAP:
                return -1, 0
            f = FM[b + k] - 1
            BW.SX[ns] = x
            BW.SY[ns] = y
            BW.SF[ns] = f
            BW.SC[ns] = 0
            ns += 1
            for w in (x, y):
                h = -1
                for j in range(nl):
                    if BW.LV[j] == w:
                        h = j
                        break
                if h < 0:
                    if nl == SUB_CAP:
                        return -1, 0
                    h = nl
                    nl += 1
                    BW.LV[h] = w
                    BW.LC[h] = 0
                    BW.LF[h] = f
                    BW.LM[h] = 0
                BW.LC[h] += 1
                if BW.LF[h] != f:
                    BW.LM[h] = 1
    return ns, nl


@njit(refcount=False)
def _fan(BW, ns):
    """Walk the fan of subfaces around v in one orientation from (v, SX[0], SY[0]),
    marking SC; True if it closes after exactly ns / 2 subfaces (one disc)."""
    x0 = BW.SX[0]
    prev = x0
    cur = BW.SY[0]
    BW.SC[0] = 1
    steps = 1
    while cur != x0:
        nxt = -1
        for j in range(ns):
            if BW.SX[j] == cur and BW.SY[j] != prev:
                if nxt >= 0:
                    return False       # two ways on: not a disc
                nxt = j
        if nxt < 0 or BW.SC[nxt] != 0:
            return False
        BW.SC[nxt] = 1
        steps += 1
        if 2 * steps > ns:
            return False
        prev = cur
        cur = BW.SY[nxt]
    return 2 * steps == ns


@njit(refcount=False)
def _evaluate(P, T, IN, STAR, n, v, BW, ns, qmin, vlim):
    """Smallest dihedral angle of the inside tetrahedra of the star with v where it is
    now, or -1 if a test of the module docstring fails."""
    for i in range(ns):
        if BW.SC[i] == 0:
            continue
        o = orient_proj(P, BW.SA[i], v, BW.SX[i], BW.SY[i])
        if o * BW.SG[i] <= 0.0:
            return -1.0
    s = 180.0
    for i in range(n):
        t = STAR[i]
        b = 4 * t
        a0 = T[b]
        a1 = T[b + 1]
        a2 = T[b + 2]
        a3 = T[b + 3]
        if a0 == INF or a1 == INF or a2 == INF or a3 == INF or IN[t] == 0:
            continue
        if vol6(P, a0, a1, a2, a3) <= 0.0:
            return -1.0
        q, dmin, dmax, rho, vol = tet_measures(P, a0, a1, a2, a3)
        if q < qmin or vol > vlim:
            return -1.0
        s = min(s, dmin)
    return s


@njit(refcount=False, inline="always")
def _rand(seed):
    seed ^= (seed << 13) & 0xFFFFFFFF
    seed ^= seed >> 17
    seed ^= (seed << 5) & 0xFFFFFFFF
    return seed, (seed & 0xFFFF) / 32768.0 - 1.0


@njit(refcount=False)
def smooth_boundary_vertex(P, T, NB, VT, IN, FM, VIS, stamp, STAR, BW, PL, PLOK, v,
                           n_random, seed, FIXED, qfloor, vmax, floor2, vfree=0.0):
    """Try to move boundary vertex v within its facet or along its input edge (module
    docstring; floor2: the resolution floor, squared, 0 for none).  Returns (gain in
    degrees of the smallest dihedral angle of the inside tetrahedra of its star, 0 if
    not moved; new seed; NOT_MOVABLE, ON_FACET or ON_SEGMENT)."""
    if FIXED[v] != 0:
        return 0.0, seed, NOT_MOVABLE
    n = vertex_star(T, NB, VT, VIS, stamp, STAR, v)
    if n < 0:
        return 0.0, seed, NOT_MOVABLE
    ns, nl = _collect(P, T, FM, STAR, n, v, BW)
    if ns <= 0:
        return 0.0, seed, NOT_MOVABLE
    # the star before: finite tetrahedra strictly positive, measures of the inside ones
    s0 = 180.0
    q0 = 1.0
    v0 = 0.0
    nin = 0
    lmin = np.inf
    for i in range(n):
        t = STAR[i]
        b = 4 * t
        fin = True
        for k in range(4):
            u = T[b + k]
            if u == INF:
                fin = False
            elif u != v:
                d = (P[u, 0] - P[v, 0]) ** 2 + (P[u, 1] - P[v, 1]) ** 2 + \
                    (P[u, 2] - P[v, 2]) ** 2
                lmin = min(lmin, d)
        if not fin or IN[t] == 0:
            continue
        if vol6(P, T[b], T[b + 1], T[b + 2], T[b + 3]) <= 0.0:
            return 0.0, seed, NOT_MOVABLE
        q, dmin, dmax, rho, vol = tet_measures(P, T[b], T[b + 1], T[b + 2], T[b + 3])
        s0 = min(s0, dmin)
        q0 = min(q0, q)
        v0 = max(v0, vol)
        nin += 1
    if nin == 0:
        return 0.0, seed, NOT_MOVABLE
    # classify
    nseg = 0
    ea = -1
    eb = -1
    for j in range(nl):
        if BW.LC[j] != 4 or BW.LM[j] != 0:
            nseg += 1
            if ea < 0:
                ea = BW.LV[j]
            else:
                eb = BW.LV[j]
    kind = NOT_MOVABLE
    F = BW.SF[0]
    if nseg == 0:
        for i in range(ns):
            if BW.SF[i] != F:
                return 0.0, seed, NOT_MOVABLE
        if PLOK[F] == 0 or not _fan(BW, ns):
            return 0.0, seed, NOT_MOVABLE
        nx = PL[F, 3]
        ny = PL[F, 4]
        nz = PL[F, 5]
        ax = 0
        if abs(ny) > abs(nx) and abs(ny) >= abs(nz):
            ax = 1
        elif abs(nz) > abs(nx) and abs(nz) > abs(ny):
            ax = 2
        sg = 0.0
        for i in range(ns):
            if BW.SC[i] == 0:
                continue
            BW.SA[i] = ax
            o = orient_proj(P, ax, v, BW.SX[i], BW.SY[i])
            o = 1.0 if o > 0.0 else -1.0 if o < 0.0 else 0.0
            if o == 0.0 or (sg != 0.0 and o != sg):
                return 0.0, seed, NOT_MOVABLE      # not a flat disc in the projection
            sg = o
            BW.SG[i] = o
        kind = ON_FACET
    elif nseg == 2:
        # v strictly between a and b, on the line within 1e-8 of |ab|
        l2 = 0.0
        dot = 0.0
        for c in range(3):
            l2 += (P[eb, c] - P[ea, c]) ** 2
            dot += (P[v, c] - P[ea, c]) * (P[eb, c] - P[ea, c])
        if not l2 > 0.0:
            return 0.0, seed, NOT_MOVABLE
        sv = dot / l2
        off = 0.0
        for c in range(3):
            off += (P[v, c] - P[ea, c] - sv * (P[eb, c] - P[ea, c])) ** 2
        if not (sv > 0.0 and sv < 1.0 and off <= 1e-16 * l2):
            return 0.0, seed, NOT_MOVABLE
        for i in range(ns):
            x = BW.SX[i]
            y = BW.SY[i]
            ax = normal_axis(P, v, x, y)
            o = orient_proj(P, ax, v, x, y)
            if o == 0.0:
                return 0.0, seed, NOT_MOVABLE
            BW.SA[i] = ax
            BW.SG[i] = 1.0 if o > 0.0 else -1.0
            BW.SC[i] = 1
        kind = ON_SEGMENT
    else:
        return 0.0, seed, NOT_MOVABLE
    qmin = min(qfloor, q0)
    # the volume bound yields where the star's smallest angle is below vfree (optimize)
    vlim = max(vmax, v0) if vmax > 0.0 and s0 >= vfree else np.inf
    elim, hlim = floor_limits(P, T, IN, STAR, n, v, floor2)
    x0 = P[v, 0]
    y0 = P[v, 1]
    z0 = P[v, 2]
    best = s0
    bx = x0
    by = y0
    bz = z0
    r = 0.2 * np.sqrt(lmin)
    if kind == ON_FACET:
        cx = 0.0
        cy = 0.0
        cz = 0.0
        for j in range(nl):
            u = BW.LV[j]
            cx += P[u, 0]
            cy += P[u, 1]
            cz += P[u, 2]
        cx /= nl
        cy /= nl
        cz /= nl
        ox = PL[F, 0]
        oy = PL[F, 1]
        oz = PL[F, 2]
        for j in range(n_random + 1):
            if j > 0:
                seed, w1 = _rand(seed)
                seed, w2 = _rand(seed)
                cx = bx + r * (w1 * PL[F, 6] + w2 * PL[F, 9])
                cy = by + r * (w1 * PL[F, 7] + w2 * PL[F, 10])
                cz = bz + r * (w1 * PL[F, 8] + w2 * PL[F, 11])
                if j % 4 == 0:
                    r *= 0.5
            h = (cx - ox) * nx + (cy - oy) * ny + (cz - oz) * nz
            P[v, 0] = cx - h * nx
            P[v, 1] = cy - h * ny
            P[v, 2] = cz - h * nz
            s = _evaluate(P, T, IN, STAR, n, v, BW, ns, qmin, vlim)
            if s > best + MIN_GAIN and star_far(P, T, IN, STAR, n, v, elim, hlim):
                best = s
                bx = P[v, 0]
                by = P[v, 1]
                bz = P[v, 2]
    else:
        L = np.sqrt(l2)
        sb = sv
        dr = r / L
        for j in range(n_random + 1):
            if j == 0:
                s_ = 0.5
            else:
                seed, w = _rand(seed)
                s_ = min(0.95, max(0.05, sb + dr * w))
                if j % 4 == 0:
                    dr *= 0.5
            for c in range(3):
                P[v, c] = P[ea, c] + s_ * (P[eb, c] - P[ea, c])
            s = _evaluate(P, T, IN, STAR, n, v, BW, ns, qmin, vlim)
            if s > best + MIN_GAIN and star_far(P, T, IN, STAR, n, v, elim, hlim):
                best = s
                sb = s_
                bx = P[v, 0]
                by = P[v, 1]
                bz = P[v, 2]
    P[v, 0] = bx
    P[v, 1] = by
    P[v, 2] = bz
    return best - s0, seed, kind


@njit(refcount=False)
def bsmooth_pass(P, T, NB, VT, IN, FM, VIS, stamp0, STAR, BW, PL, PLOK, verts, n_random,
                 seed, FIXED, qfloor, vmax, floor2, vfree, MOVED, nmoved, COUNTS):
    """smooth_boundary_vertex on each of verts; the moved ones appended to MOVED from
    nmoved.  COUNTS[0] += facet points moved, COUNTS[1] += segment points moved,
    COUNTS[2] += boundary points tried (movable ones).  Returns (new nmoved, last stamp,
    seed)."""
    stamp = stamp0
    m = nmoved
    for i in range(verts.shape[0]):
        stamp += 1
        g, seed, kind = smooth_boundary_vertex(P, T, NB, VT, IN, FM, VIS, stamp, STAR, BW,
                                               PL, PLOK, verts[i], n_random, seed, FIXED,
                                               qfloor, vmax, floor2, vfree)
        if kind != NOT_MOVABLE:
            COUNTS[2] += 1
        if g > 0.0:
            MOVED[m] = verts[i]
            m += 1
            COUNTS[0 if kind == ON_FACET else 1] += 1
    return m, stamp, seed
