"""Sliver removal after the LEPP-Delaunay improvement: flips (tet/flip.py), vertex
smoothing and random perturbation, scored by one quality measure (the smallest dihedral
angle of the tetrahedra an operation touches).

Schedule (``optimize``): a list of the tetrahedra below the target angle (one scan of
the mesh); per pass, flips on them first (edge removal, 2-3; cheap, and they change the
topology where no vertex move can help), then smoothing of the free vertices of those
still bad; the next pass looks at the ones still bad, the new tetrahedra of the flips
and the stars of the moved vertices (no rescan).  Flips keep every subface and
subsegment; so do the moves below.

A free vertex (no subface has it, every tetrahedron around it is inside) moves to the
best of a few candidate positions -- the centroid of its link (Laplacian smoothing)
and random points in a ball of a fraction of its shortest edge, shrinking -- if that
raises the smallest dihedral angle of its star.  A move is kept only if every
tetrahedron of the star keeps a strictly positive volume by the exact orient3d, so no
tetrahedron is ever flat or inverted; a move does not change the topology.  Then the
boundary Steiner points of the tetrahedra still bad move the same way but within their
facet's plane or along their input edge (tet/bsmooth.py; not with boundary=False, the
driver's surface="keep").  Input vertices stay where they are (so every input vertex is
a vertex at its place, and the facets and input edges are covered as before).  Last,
each tetrahedron still bad may get a new vertex inside the domain (flip.insert_pass:
the star of a point in a small cavity around it, subfaces kept, taken only if it raises
the cavity's smallest dihedral angle by insert_gain degrees; within the vertex budget).
That is what parts a tetrahedron with two subfaces on the two facets of a ridge (the
2,400-facet torus: four surface vertices, 162 degrees at the ridge), which no flip
(every subface stays) and no move (its input vertices are fixed, its other two slide
along input edges) can.  After a flip, a move or an insertion the mesh is a valid
tetrahedralization but in general no longer Delaunay.

    star of v: the tetrahedra with vertex v, found by a search across the faces that
    contain v, from VT[v]
"""
import numpy as np

from .._jit import njit
from .geometry import vol6
from .mesh import INF
from .improve import tet_measures


@njit(refcount=False)
def vertex_star(T, NB, VT, VIS, stamp, STAR, v):
    """The tetrahedra around vertex v into STAR; returns their number or -1 (STAR too
    small).  VIS stamps visited tetrahedra (the stamp must be new)."""
    t = VT[v]
    STAR[0] = t
    VIS[t] = stamp
    n = 1
    i = 0
    while i < n:
        t = STAR[i]
        i += 1
        b = 4 * t
        for k in range(4):
            if T[b + k] == v:
                continue
            u = NB[b + k] >> 2
            if VIS[u] != stamp:
                if n == STAR.shape[0]:
                    return -1
                VIS[u] = stamp
                STAR[n] = u
                n += 1
    return n


@njit(refcount=False)
def _star_score(P, T, STAR, n):
    """(smallest dihedral angle in degrees, smallest q, largest volume) over the star;
    (-1, -1, 0) if a tetrahedron is not strictly positive (exact)."""
    s = 180.0
    sq = 1.0
    sv = 0.0
    for i in range(n):
        b = 4 * STAR[i]
        a0 = T[b]
        a1 = T[b + 1]
        a2 = T[b + 2]
        a3 = T[b + 3]
        if vol6(P, a0, a1, a2, a3) <= 0.0:
            return -1.0, -1.0, 0.0
        q, dmin, dmax, rho, vol = tet_measures(P, a0, a1, a2, a3)
        s = min(s, dmin)
        sq = min(sq, q)
        sv = max(sv, vol)
    return s, sq, sv


@njit(refcount=False)
def smooth_vertex(P, T, NB, VT, IN, FM, VIS, stamp, STAR, v, n_random, seed, FIXED, qfloor,
                  vmax):
    """Try to move vertex v (see the module docstring); a move may not bring the star's
    smallest q below min(qfloor, its value before) nor, if vmax > 0, its largest volume
    above max(vmax, its value before).  Returns (gain in degrees of the
    star's smallest dihedral angle, 0 if not moved; new seed)."""
    if FIXED[v] != 0:
        return 0.0, seed
    n = vertex_star(T, NB, VT, VIS, stamp, STAR, v)
    if n < 0:
        return 0.0, seed
    cx = 0.0
    cy = 0.0
    cz = 0.0
    cnt = 0
    lmin = np.inf
    for i in range(n):
        t = STAR[i]
        if IN[t] == 0:
            return 0.0, seed
        b = 4 * t
        for k in range(4):
            u = T[b + k]
            if u == INF:
                return 0.0, seed
            if FM[b + k] != 0:
                # a subface with v on it is a face opposite a vertex other than v
                if T[b + k] != v:
                    return 0.0, seed
            if u != v:
                cx += P[u, 0]
                cy += P[u, 1]
                cz += P[u, 2]
                cnt += 1
                d = (P[u, 0] - P[v, 0]) ** 2 + (P[u, 1] - P[v, 1]) ** 2 + \
                    (P[u, 2] - P[v, 2]) ** 2
                lmin = min(lmin, d)
    x0 = P[v, 0]
    y0 = P[v, 1]
    z0 = P[v, 2]
    best, q0, v0 = _star_score(P, T, STAR, n)
    start = best
    qmin = min(qfloor, q0)
    vlim = max(vmax, v0) if vmax > 0.0 else np.inf
    bx = x0
    by = y0
    bz = z0
    r = 0.2 * np.sqrt(lmin)
    for j in range(n_random + 1):
        if j == 0:
            P[v, 0] = cx / cnt
            P[v, 1] = cy / cnt
            P[v, 2] = cz / cnt
        else:
            for c in range(3):
                seed ^= (seed << 13) & 0xFFFFFFFF
                seed ^= seed >> 17
                seed ^= (seed << 5) & 0xFFFFFFFF
                w = (seed & 0xFFFF) / 32768.0 - 1.0
                base = bx if c == 0 else by if c == 1 else bz
                P[v, c] = base + r * w
            if j % 4 == 0:
                r *= 0.5
        s, sq, sv = _star_score(P, T, STAR, n)
        if s > best and sq >= qmin and sv <= vlim:
            best = s
            bx = P[v, 0]
            by = P[v, 1]
            bz = P[v, 2]
    P[v, 0] = bx
    P[v, 1] = by
    P[v, 2] = bz
    return best - start, seed


@njit(refcount=False)
def smooth_pass(P, T, NB, VT, IN, FM, VIS, stamp0, STAR, verts, n_random, seed, FIXED,
                qfloor, vmax, MOVED):
    """smooth_vertex on each of verts; the moved ones into MOVED.  Returns (vertices
    moved, last stamp, seed)."""
    moved = 0
    stamp = stamp0
    for i in range(verts.shape[0]):
        stamp += 1
        g, seed = smooth_vertex(P, T, NB, VT, IN, FM, VIS, stamp, STAR, verts[i],
                                n_random, seed, FIXED, qfloor, vmax)
        if g > 0.0:
            MOVED[moved] = verts[i]
            moved += 1
    return moved, stamp, seed


@njit(refcount=False)
def list_bad(P, T, IN, ALIVE, n_slots, target, LIST):
    """The inside tetrahedra whose smallest dihedral angle is below target (degrees)
    into LIST (room for n_slots); returns their number."""
    n = 0
    for t in range(n_slots):
        if ALIVE[t] == 0 or IN[t] == 0:
            continue
        b = 4 * t
        q, dmin, dmax, rho, vol = tet_measures(P, T[b], T[b + 1], T[b + 2], T[b + 3])
        if dmin < target:
            LIST[n] = t
            n += 1
    return n


@njit(refcount=False)
def mark_list(P, T, IN, ALIVE, LIST, n, target, MARK):
    """MARK[v] = 1 for the vertices of the tetrahedra LIST[:n] (alive, inside) whose
    smallest dihedral angle is below target; returns the number of such tetrahedra."""
    nb = 0
    for i in range(n):
        t = LIST[i]
        if ALIVE[t] == 0 or IN[t] == 0:
            continue
        b = 4 * t
        q, dmin, dmax, rho, vol = tet_measures(P, T[b], T[b + 1], T[b + 2], T[b + 3])
        if dmin < target:
            nb += 1
            for k in range(4):
                MARK[T[b + k]] = 1
    return nb


@njit(refcount=False)
def next_list(P, T, NB, VT, IN, ALIVE, VIS, stamp, STAR, MK, LIST, n, MOVED, nmoved,
              target, OUT):
    """The tetrahedra below target among LIST[:n] and the stars of MOVED[:nmoved], once
    each, into OUT; returns their number, -1 if OUT was too small (the caller scans the
    mesh instead).  MK (all 0, W.MK) marks the ones taken and is cleared again; the
    stars stamp VIS with stamp, stamp + 1, ... (new)."""
    m = 0
    cap = OUT.shape[0]
    full = False
    for i in range(n):
        t = LIST[i]
        if ALIVE[t] == 0 or IN[t] == 0 or MK[t] != 0:
            continue
        b = 4 * t
        q, dmin, dmax, rho, vol = tet_measures(P, T[b], T[b + 1], T[b + 2], T[b + 3])
        if dmin < target:
            if m == cap:
                full = True
                break
            MK[t] = 1
            OUT[m] = t
            m += 1
    for i in range(nmoved):
        if full:
            break
        ns = vertex_star(T, NB, VT, VIS, stamp + i, STAR, MOVED[i])
        if ns < 0:
            full = True
            break
        for j in range(ns):
            t = STAR[j]
            if IN[t] == 0 or MK[t] != 0:
                continue
            b = 4 * t
            q, dmin, dmax, rho, vol = tet_measures(P, T[b], T[b + 1], T[b + 2], T[b + 3])
            if dmin < target:
                if m == cap:
                    full = True
                    break
                MK[t] = 1
                OUT[m] = t
                m += 1
    for i in range(m):
        MK[OUT[i]] = 0
    return -1 if full else m


def optimize(eng, imp, target=18.0, passes=32, n_random=16, qfloor=0.0, vmax=0.0,
             flips=True, before=None, boundary=True, work_factor=3.0, insert=True,
             insert_gain=0.5, max_vertices=None):
    """Sliver removal on the tetrahedra whose smallest dihedral angle is below `target`
    (degrees), for at most `passes` passes or until a pass changes nothing (module
    docstring; after the first pass the list is short, so later passes are cheap: on
    the 2,400-facet torus of benchmarks/bench_tet_targets.py boundary moves kept
    raising the smallest angle until pass 14, from 1.5 after 6 passes to 11.4); and
    no pass starts once the passes after the first have looked at more than
    work_factor times as many tetrahedra as the first (where most bad tetrahedra
    cannot be helped, as at the small input angles of bumpy_sphere, every pass would
    try them all again for little gain).  eng: refine3d.Engine3; imp: the improver
    (its scan, trace and visit stamp); qfloor: no operation brings the smallest q of
    what it touches below min(qfloor, its value before), nor, if vmax > 0, its
    largest volume above max(vmax, its value before) (the driver passes min_quality
    and max_volume);
    flips=False: smoothing and perturbation only (no topology change); before: the
    quality scan of the mesh, if the caller has it; boundary: also move the boundary
    Steiner points of the tetrahedra still bad after the interior smoothing, within
    their facet or along their input edge (tet/bsmooth.py; False: surface="keep", no
    boundary point moves); insert: a new vertex for each tetrahedron still bad after the
    moves (flip.insert_pass, not with flips=False) if that raises the smallest dihedral
    angle of its cavity by more than insert_gain degrees, while the vertices stay
    within max_vertices (the improvement's budget; None: no bound).

    Returns a report: per pass ("passes", a list of dicts) the tetrahedra below target
    at its start ("bad"), the flips by kind ("flip23", "flip32", "flip44",
    "edge_removal": 5 to flip.MAX_RING tetrahedra around the edge) and the vertices
    moved ("moves": interior; "moved_boundary": facet and segment points,
    "moved_facet", "moved_segment", "tried_boundary": the movable boundary points
    tried), the vertices inserted ("inserted"); "moves" (per pass, interior, boundary
    and inserted), "inserted" (in all), the target, and the quality before and
    after."""
    from .flip import flip_pass, insert_pass, new_flip_work, C_23, C_32, C_44, C_EDGE, C_INSERT
    from .mesh import FIRST
    from .._codes import FULL
    from .mesh import CT_SLOTS, CT_FREE
    from . import bsmooth as BS
    if before is None:
        before = imp.scan()
    FIXED = np.zeros(len(eng.S.P), np.uint8)
    FIXED[: 1 + eng.n_input] = 1          # the infinite vertex and the input vertices
    moves = []
    passes_rep = []
    seed = np.int64(88172645)
    STAR = np.zeros(4096, np.int32)
    MARK = np.zeros(len(eng.S.P), np.uint8)
    MOVED = np.zeros(len(eng.S.P), np.int32)
    FW = new_flip_work()
    COUNTS = np.zeros(8, np.int64)
    BCOUNTS = np.zeros(4, np.int64)
    PL = None                              # facet planes, on first use
    target = float(target)
    n = -1
    LIST = np.zeros(0, np.int32)
    work = 0
    inserted = 0
    for _ in range(passes):
        S, B = eng.S, eng.B
        if imp.stamp > 2 ** 31 - 2 ** 24:
            B.VIS[:] = 0
            imp.stamp = 0
        if n < 0:                              # a scan of the whole mesh
            ns = int(eng.CT[CT_SLOTS])
            LIST = np.zeros(ns + 1024, np.int32)
            n = int(list_bad(S.P, S.T, B.IN, S.ALIVE, ns, target, LIST))
        if n == 0:
            break
        if passes_rep and work > work_factor * passes_rep[0]["bad"]:
            break                              # the work bound (docstring)
        if passes_rep:
            work += n
        rep = {"bad": n}
        COUNTS[:] = 0
        if flips:
            if len(LIST) < 4 * n + 1024:
                LIST = np.concatenate([LIST[:n], np.zeros(4 * n + 1024, np.int32)])
            start = 0
            while True:
                code, start, n = flip_pass(eng.S, eng.W, eng.CT, eng.B, FW, LIST, n, start,
                                           target, float(qfloor), float(vmax), 0.0,
                                           COUNTS)
                if code != FULL:
                    break
                eng._grow_tets(int(eng.CT[CT_SLOTS]) + 64)
        rep.update(flip23=int(COUNTS[C_23]), flip32=int(COUNTS[C_32]),
                   flip44=int(COUNTS[C_44]), edge_removal=int(COUNTS[C_EDGE]))
        nflips = int(COUNTS[:4].sum())
        S, B = eng.S, eng.B
        MARK[:] = 0
        nb = mark_list(S.P, S.T, B.IN, S.ALIVE, LIST, n, target, MARK)
        m = 0
        if nb:
            verts = np.flatnonzero(MARK).astype(np.int32)
            m, imp.stamp, seed = smooth_pass(S.P, S.T, S.NB, S.VT, B.IN, B.FM, B.VIS,
                                             imp.stamp, STAR, verts, n_random, seed, FIXED,
                                             qfloor, vmax, MOVED)
            m = int(m)
        mi = m
        if boundary and nb:
            # the boundary Steiner points of the tetrahedra still bad
            MARK[:] = 0
            if mark_list(S.P, S.T, B.IN, S.ALIVE, LIST, n, target, MARK):
                MARK[FIXED != 0] = 0
                verts = np.flatnonzero(MARK).astype(np.int32)
                if PL is None:
                    PL, PLOK = BS.facet_planes(eng)
                    BW = BS.new_bwork()
                BCOUNTS[:] = 0
                m, imp.stamp, seed = BS.bsmooth_pass(S.P, S.T, S.NB, S.VT, B.IN, B.FM,
                                                     B.VIS, imp.stamp, STAR, BW, PL, PLOK,
                                                     verts, n_random, seed, FIXED, qfloor,
                                                     vmax, MOVED, m, BCOUNTS)
                m = int(m)
                rep.update(moved_facet=int(BCOUNTS[0]), moved_segment=int(BCOUNTS[1]),
                           tried_boundary=int(BCOUNTS[2]))
        rep["moves"] = mi
        rep["moved_boundary"] = m - mi
        ni = 0
        if insert and flips and nb:
            # a new vertex in the cavity of each tetrahedron still bad (flip.insert_pass)
            max_nv = FIRST + max_vertices if max_vertices is not None else 2 ** 31 - 2
            start = 0
            k = m
            while True:
                S, B = eng.S, eng.B
                COUNTS[C_INSERT] = 0
                code, start, nv, seed, k = insert_pass(S, eng.W, eng.CT, B, FW, LIST, n, start,
                                                       target, float(qfloor), float(vmax),
                                                       float(insert_gain), eng.nv, max_nv,
                                                       len(S.P), n_random, seed, COUNTS,
                                                       MOVED, k)
                ni += int(COUNTS[C_INSERT])
                eng.nv = int(nv)
                if code != FULL:
                    break
                if eng.nv >= len(eng.S.P):
                    eng.grow_vertices()
                    nvc = len(eng.S.P)
                    FIXED = np.concatenate([FIXED, np.zeros(nvc - len(FIXED), np.uint8)])
                    MARK = np.zeros(nvc, np.uint8)
                    MOVED = np.concatenate([MOVED, np.zeros(nvc - len(MOVED), np.int32)])
                else:
                    eng._grow_tets(int(eng.CT[CT_SLOTS]) + 64)
            m = int(k)
            inserted += ni
        rep["inserted"] = ni
        moves.append(m)
        passes_rep.append(rep)
        imp.record("optimize")
        if m == 0 and nflips == 0:
            break
        imp.stamp += 1
        OUT = np.zeros(max(2 * n + 16 * m, 1024), np.int32)
        n = int(next_list(S.P, S.T, S.NB, S.VT, B.IN, S.ALIVE, B.VIS, imp.stamp, STAR,
                          eng.W.MK, LIST, n, MOVED, m, target, OUT))
        imp.stamp += m
        LIST = OUT
    after = imp.scan()
    return {"target": target, "moves": moves, "passes": passes_rep, "before": before,
            "after": after, "inserted": inserted}
