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
tetrahedron is ever flat or inverted; a move does not change the topology.  Nor may a
move bring the vertex within the resolution floor of another vertex
(refine3d.resolution_floor, the improvement's imp.floor2: 1e-12 of the diameter;
star_far): its distance to every face of its star opposite it stays at least the
floor, and its shortest edge too (or, if already below it, at least what it was).  A
vertex outside the star is at least such a distance away (the segment to it leaves
the star through a face opposite v), so after a move v is at least min(floor, its
distance to the nearest vertex before) from every vertex, and the smallest distance
between two vertices never drops below min(floor, what it was) (for the boundary
points below: through the domain, tet/bsmooth.py).  Where the floor does not bind,
the moves are those without it.  Then the
boundary Steiner points of the tetrahedra still bad move the same way but within their
facet's plane or along their input edge (tet/bsmooth.py; not with boundary=False, the
driver's surface="keep").  Input vertices stay where they are (so every input vertex is
a vertex at its place, and the facets and input edges are covered as before).  The
engine counts every point it was given as input; with fixed_points (mesh3d passes the
PLC's vertex count) only the first fixed_points of them, so that boundary recovery's
Steiner points move like the improvement's: an interior one freely, one on a facet or
an input edge within it.  Frozen, an interior recovery point just above a subface left
its tetrahedron at 2.91 degrees (spheroid_2400 copies 0, 1 and 3 of
benchmarks/bench_tet_ensemble.py; 18.00 with it free).  Last,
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
def apex_near2(P, v, a, b, c):
    """(smallest squared distance from v to a, b and c; squared distance from v to the
    triangle (a, b, c)), in float64.  The closest point of the triangle: by the region
    of its plane the projection of v falls in (a vertex, an edge, the inside), from the
    dot products of v - a, v - b, v - c with the edge vectors.

        v           the distance from v to the triangle bounds the distance to any
       /|\\          point beyond it seen from v (a flat tetrahedron whose v lies in
      a-+-c          the plane of (a, b, c) but outside the triangle is not close)
       \\|/
        b
    """
    e = np.inf
    for u in (a, b, c):
        e = min(e, (P[u, 0] - P[v, 0]) ** 2 + (P[u, 1] - P[v, 1]) ** 2 +
                (P[u, 2] - P[v, 2]) ** 2)
    ab0 = P[b, 0] - P[a, 0]
    ab1 = P[b, 1] - P[a, 1]
    ab2 = P[b, 2] - P[a, 2]
    ac0 = P[c, 0] - P[a, 0]
    ac1 = P[c, 1] - P[a, 1]
    ac2 = P[c, 2] - P[a, 2]
    ap0 = P[v, 0] - P[a, 0]
    ap1 = P[v, 1] - P[a, 1]
    ap2 = P[v, 2] - P[a, 2]
    d1 = ab0 * ap0 + ab1 * ap1 + ab2 * ap2
    d2 = ac0 * ap0 + ac1 * ap1 + ac2 * ap2
    if d1 <= 0.0 and d2 <= 0.0:                   # region of a
        return e, ap0 * ap0 + ap1 * ap1 + ap2 * ap2
    bp0 = P[v, 0] - P[b, 0]
    bp1 = P[v, 1] - P[b, 1]
    bp2 = P[v, 2] - P[b, 2]
    d3 = ab0 * bp0 + ab1 * bp1 + ab2 * bp2
    d4 = ac0 * bp0 + ac1 * bp1 + ac2 * bp2
    if d3 >= 0.0 and d4 <= d3:                    # region of b
        return e, bp0 * bp0 + bp1 * bp1 + bp2 * bp2
    cp0 = P[v, 0] - P[c, 0]
    cp1 = P[v, 1] - P[c, 1]
    cp2 = P[v, 2] - P[c, 2]
    d5 = ab0 * cp0 + ab1 * cp1 + ab2 * cp2
    d6 = ac0 * cp0 + ac1 * cp1 + ac2 * cp2
    if d6 >= 0.0 and d5 <= d6:                    # region of c
        return e, cp0 * cp0 + cp1 * cp1 + cp2 * cp2
    s = -1.0
    t = -1.0
    vc = d1 * d4 - d3 * d2
    vb = d5 * d2 - d1 * d6
    va = d3 * d6 - d5 * d4
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:     # edge ab
        s = d1 / (d1 - d3)
        t = 0.0
    elif vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:   # edge ac
        s = 0.0
        t = d2 / (d2 - d6)
    elif va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0:   # edge bc
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        s = 1.0 - w
        t = w
    else:                                         # inside
        den = va + vb + vc
        if not den > 0.0:
            return e, 0.0
        s = vb / den
        t = vc / den
    q0 = ap0 - s * ab0 - t * ac0
    q1 = ap1 - s * ab1 - t * ac1
    q2 = ap2 - s * ab2 - t * ac2
    return e, q0 * q0 + q1 * q1 + q2 * q2


@njit(refcount=False)
def star_near2(P, T, IN, STAR, n, v):
    """(shortest squared edge at v over the finite tetrahedra STAR[:n] around v,
    smallest squared distance from v to a face opposite it in the inside ones)
    (apex_near2); inf where there are none.  Only the inside tetrahedra's faces: the
    engine keeps the whole tetrahedralization, and outside the domain it holds flat
    tetrahedra between a facet and the hull whose face opposite a facet point lies in
    the facet's plane, within rounding of the point, which moves in that plane (the
    2,400-facet torus: 1e-16 away, the edges 0.04 long)."""
    e = np.inf
    hmin = np.inf
    for i in range(n):
        t = STAR[i]
        b = 4 * t
        fin = True
        for k in range(4):
            if T[b + k] == INF:
                fin = False
        if not fin:
            continue
        k = 0
        while T[b + k] != v:
            k += 1
        ei, hi = apex_near2(P, v, T[b + ((k + 1) & 3)], T[b + ((k + 2) & 3)],
                            T[b + ((k + 3) & 3)])
        e = min(e, ei)
        if IN[t] != 0:
            hmin = min(hmin, hi)
    return e, hmin


@njit(refcount=False)
def floor_limits(P, T, IN, STAR, n, v, floor2):
    """The resolution floor's limits for moving v (its star STAR[:n]): (shortest squared
    edge allowed: min(floor2, the shortest now), smallest squared distance allowed to a
    face opposite v in an inside tetrahedron: floor2); (0, 0), no limit, when floor2 is 0."""
    if floor2 <= 0.0:
        return 0.0, 0.0
    e0, h0 = star_near2(P, T, IN, STAR, n, v)
    return min(floor2, e0), floor2


@njit(refcount=False)
def star_far(P, T, IN, STAR, n, v, elim, hlim):
    """v where it is now keeps its shortest edge at least sqrt(elim) and its distance to
    the faces opposite it in the inside tetrahedra at least sqrt(hlim) (star_near2;
    elim = hlim = 0 always passes).  The callers take elim = min(floor2, the value
    before the move), hlim = floor2."""
    if elim <= 0.0 and hlim <= 0.0:
        return True
    e, h = star_near2(P, T, IN, STAR, n, v)
    return e >= elim and h >= hlim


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
                  vmax, floor2, vfree=0.0):
    """Try to move vertex v (see the module docstring); a move may not bring the star's
    smallest q below min(qfloor, its value before) nor, if vmax > 0, its largest volume
    above max(vmax, its value before), nor v's shortest edge below min(sqrt(floor2),
    its value before), nor its distance to a face of the star opposite it below
    sqrt(floor2) (star_far; floor2 = 0: no floor); no volume bound where the star's
    smallest dihedral angle is below vfree degrees (optimize's volume_yields_below).
    Returns (gain in degrees of the star's smallest dihedral angle, 0 if not moved; new
    seed)."""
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
    # the volume bound yields where the star's smallest angle is below vfree (optimize)
    vlim = max(vmax, v0) if vmax > 0.0 and start >= vfree else np.inf
    elim, hlim = floor_limits(P, T, IN, STAR, n, v, floor2)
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
        if s > best and sq >= qmin and sv <= vlim and \
                star_far(P, T, IN, STAR, n, v, elim, hlim):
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
                qfloor, vmax, floor2, MOVED, vfree=0.0):
    """smooth_vertex on each of verts (floor2: the resolution floor, squared); the moved
    ones into MOVED.  Returns (vertices moved, last stamp, seed)."""
    moved = 0
    stamp = stamp0
    for i in range(verts.shape[0]):
        stamp += 1
        g, seed = smooth_vertex(P, T, NB, VT, IN, FM, VIS, stamp, STAR, verts[i],
                                n_random, seed, FIXED, qfloor, vmax, floor2, vfree)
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
             insert_gain=0.5, max_vertices=None, fixed_points=None,
             volume_yields_below=0.0):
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
    within max_vertices (the improvement's budget; None: no bound).  fixed_points: no
    operation moves the first fixed_points of the engine's given points (None: all of
    them, eng.n_input); mesh3d passes the PLC's vertex count, so boundary recovery's
    Steiner points move like the improvement's: the interior ones freely, those on a
    facet or an input edge within it (tet/bsmooth.py).  volume_yields_below (degrees,
    0: never): a vertex whose star's smallest dihedral angle is below it moves without
    the volume bound vmax (its smoothing and boundary smoothing; flips and insertions
    keep it); mesh3d passes the caller's min_dihedral.  There the bound was what
    refused the moves of the stars still below 15 degrees that the ensemble of
    benchmarks/bench_tet_ensemble.py leaves (tunnel copy 4: 9.11 degrees, 17.60 with
    it; the six inputs spheroid_2400, tunnel, stl_block_hole, hex_prism, torus_2400,
    rotated_tunnel, five copies each: copies below 15 degrees 3 -> 1, below 17 6 -> 1,
    complete 10 -> 9, spheroid_2400 copy 0 left with 2 tetrahedra over max_volume):
    a tetrahedron over the volume bound is a lesser fault than one below the angle.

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
    if fixed_points is not None:          # ... but only the first fixed_points of them
        FIXED[1 + min(max(int(fixed_points), 0), eng.n_input): 1 + eng.n_input] = 0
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
    vfree = float(volume_yields_below)
    floor2 = float(imp.floor2)             # the resolution floor, squared (refine3d)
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
                                             qfloor, vmax, floor2, MOVED, vfree)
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
                                                     vmax, floor2, vfree, MOVED, m, BCOUNTS)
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
                                                       MOVED, k, floor2)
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
