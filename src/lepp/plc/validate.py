"""lepp.plc.validate: check and clean a PLC; the input of the surface and volume meshers.

What is checked, in order (each failure is a :class:`lepp.InputError` naming the
vertices, facets or edges; ``items`` holds their indices):

1. vertices: shape (n, 3), finite, |x| <= 1e60 (the exact predicates multiply three
   coordinate differences); exact duplicates are merged (``report["duplicates"]``:
   dropped -> kept input index).
2. facets: indices integral and in range; consecutive repeats in a ring (after the
   merge) dropped; a facet needs a ring of three or more distinct vertices and must not
   be collinear (exact orient2d on the three axis planes: "zero area").
3. planarity: every vertex of a facet within ``planar_tol`` x (the diagonal of the
   facet's bounding box) of the plane through its reference ring's first vertex with
   the unit Newell normal of that ring (the ring of largest vector area).  Default
   1e-8 (relative, as TetGen's -T); a triangle is planar.
4. each facet is triangulated in its frame (lepp.plc.facets.frame) by lepp.triangulate
   (constrained Delaunay, no point added; strictly convex single rings by a fan): rings
   that cross each other or vertices that coincide in the facet's plane are errors.
5. closed: every edge on the boundary of a facet's region is used by another facet
   (else "open boundary", naming the edges); an edge that crosses the interior of a facet
   (a diagonal of its triangulation, not one of its rings' edges) must not be an edge of
   another facet.
6. volume: facets joined across edges of exactly two facet sides form sheets; at edges
   with three or more sides a sheet can only bound a volume if it belongs to a closed
   2-cycle (mod 2) of sheets.  Sheets in no cycle (Bing's house, the dunce hat, a fin
   inside a cycle of walls) bound no volume: error.  (A facet whose two sides lie in
   different components of the complement of the surface belongs to the boundary of one
   of them, which is a 2-cycle; a loop crossing a facet of a 2-cycle once cannot close
   in the complement.  So "in some 2-cycle" is exactly "bounds a volume".)
7. crossings and overlaps: every pair of triangles of different facets whose boxes touch
   (uniform grid) is tested exactly (lepp.plc.intersect).

``merge_coplanar`` (False | True | a relative tolerance) first joins neighbouring facets
(single rings, no holes, the same marker, sharing an edge of exactly two facets in
opposite directions) into one facet when all their vertices lie within the tolerance
(``planar_tol`` for True) x the merged facet's diagonal of the first facet's plane;
the merged facet's rings are the loops of its boundary edges (and its vertices on no
boundary edge, as one-vertex rings), and regions enclosed by them but not covered by
the facets are facet holes (``report["merged_facets"]``).
"""
import time
from typing import NamedTuple

import numpy as np

from ..errors import InputError
from ..options import point_array
from .._jit import njit, entry
from ..predicates import orient2d
from .facets import few, parse_facets, newell, newell_many, collinear, frame, lift
from .intersect import bad_pairs, CROSS

MAX_COORD = 1e60
MIN_EXTENT = 1e-60


class PLC(NamedTuple):
    """A validated piecewise linear complex (all index arrays int64).

    points            float64 (n, 3): the vertices, exact duplicates merged (the first of
                      each set kept, in input order)
    vertex_map        (n_input,): index in ``points`` of every input vertex
    ring_offsets      (r + 1,): ring q is ``ring_vertices[ring_offsets[q]:ring_offsets[q+1]]``
    ring_vertices     the rings (closed when of 3+ vertices; 2: a segment; 1: a point)
    facet_rings       (f + 1,): facet i owns rings ``facet_rings[i]:facet_rings[i+1]``
    facet_holes       float64 (h, 3) facet hole points; ``facet_hole_offsets`` (f + 1,)
    facet_markers     (f,)
    normals           float64 (f, 3): unit normal of each facet (its orientation)
    axes              (f,): the dropped axis of each facet's frame
    origins           (f,): a vertex of each facet on its reference plane
    flat              float64 (f,): the common ``axes`` coordinate of an axis-aligned
                      facet, NaN otherwise
    segments          (s, 2): the constrained edges of every facet (ring edges, split at
                      vertices lying on them); ``segment_facets`` (s,) the facet of each
    triangles         (t, 3): a triangulation of every facet, no point added, oriented
                      like the facet; ``triangle_facets`` (t,)
    input_facets      (f_input,): the facet of ``PLC`` each input facet became
    holes             float64 (k, 3): volume hole seed points
    regions           float64 (g, 5): x, y, z, attribute, max volume (NaN: none)
    report            dict: duplicates, merged facets, non-manifold edges, timings
    """

    points: np.ndarray
    vertex_map: np.ndarray
    ring_offsets: np.ndarray
    ring_vertices: np.ndarray
    facet_rings: np.ndarray
    facet_holes: np.ndarray
    facet_hole_offsets: np.ndarray
    facet_markers: np.ndarray
    normals: np.ndarray
    axes: np.ndarray
    origins: np.ndarray
    flat: np.ndarray
    segments: np.ndarray
    segment_facets: np.ndarray
    triangles: np.ndarray
    triangle_facets: np.ndarray
    input_facets: np.ndarray
    holes: np.ndarray
    regions: np.ndarray
    report: dict

    @property
    def n_facets(self):
        return len(self.facet_markers)

    def rings(self, f):
        """The rings of facet f, as a list of index arrays."""
        return [self.ring_vertices[self.ring_offsets[q]:self.ring_offsets[q + 1]]
                for q in range(self.facet_rings[f], self.facet_rings[f + 1])]

    def hole_points(self, f):
        return self.facet_holes[self.facet_hole_offsets[f]:self.facet_hole_offsets[f + 1]]


# --------------------------------------------------------------------------- helpers
def _as_points(vertices):
    P = point_array(vertices, 3)
    if len(P) < 4:
        raise InputError(f"a polyhedron needs at least 4 vertices, got {len(P)}")
    big = np.abs(P).max()
    if big > MAX_COORD:
        raise InputError(f"coordinates up to {big:.3g} are too large to be meshed exactly "
                         f"(|x| <= {MAX_COORD:g}); rescale the input")
    ext = float(np.max(np.ptp(P, axis=0)))
    if not ext > 0:
        raise InputError("all vertices coincide")
    if ext < MIN_EXTENT:
        raise InputError(f"the vertices span only {ext:.3g} (need >= {MIN_EXTENT:g}); "
                         "rescale the input")
    return P


def _merge_duplicates(P):
    """(points, rep (n,) input -> merged, {dropped input index: kept input index})."""
    _, first, inv = np.unique(P, axis=0, return_index=True, return_inverse=True)
    inv = inv.reshape(-1)
    keep_in = first[inv]                       # the first input index of each vertex's set
    kept = np.sort(first)
    newidx = np.empty(len(P), np.int64)
    newidx[kept] = np.arange(len(kept))
    rep = newidx[keep_in]
    dup = np.flatnonzero(keep_in != np.arange(len(P)))
    return P[kept], rep, {int(i): int(keep_in[i]) for i in dup}


def _clean_ring(r):
    """Drop consecutive repeats (cyclically for closed rings)."""
    if len(r) > 1:
        keep = np.ones(len(r), bool)
        keep[1:] = r[1:] != r[:-1]
        r = r[keep]
        if len(r) > 2 and r[0] == r[-1]:
            r = r[:-1]
        if len(r) == 2 and r[0] == r[1]:
            r = r[:1]
    return r


def ring_edges(r):
    """(k, 2) edges of a ring: closed for 3+ vertices, one edge for 2, none for 1."""
    if len(r) >= 3:
        return np.stack([r, np.roll(r, -1)], axis=1)
    if len(r) == 2:
        return r.reshape(1, 2)
    return np.zeros((0, 2), np.int64)


@njit
def _tri_collinear(P, T):
    out = np.zeros(T.shape[0], np.bool_)
    for s in range(T.shape[0]):
        a = T[s, 0]
        b = T[s, 1]
        c = T[s, 2]
        flat = True
        for k in range(3):
            i = (k + 1) % 3
            j = (k + 2) % 3
            if orient2d(P[a, i], P[a, j], P[b, i], P[b, j], P[c, i], P[c, j]) != 0.0:
                flat = False
                break
        out[s] = flat
    return out


@njit(refcount=False)
def _convex(U, sgn):
    """The 2D ring U (k, 2) is strictly convex with orientation sgn (exact)."""
    k = U.shape[0]
    for t in range(k):
        a = t
        b = (t + 1) % k
        c = (t + 2) % k
        o = orient2d(U[a, 0], U[a, 1], U[b, 0], U[b, 1], U[c, 0], U[c, 1])
        if o * sgn <= 0.0:
            return False
    # strictly convex turns that wind more than once are not a simple polygon
    wind = 0.0
    for t in range(k):
        a = t
        b = (t + 1) % k
        wind += U[a, 0] * U[b, 1] - U[b, 0] * U[a, 1]
    return wind * sgn > 0.0


@njit
def _union_find(n, A, B):
    parent = np.arange(n)
    for e in range(A.shape[0]):
        a = A[e]
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        b = B[e]
        while parent[b] != b:
            parent[b] = parent[parent[b]]
            b = parent[b]
        if a != b:
            if a < b:
                parent[b] = a
            else:
                parent[a] = b
    for i in range(n):
        r = i
        while parent[r] != r:
            r = parent[r]
        parent[i] = r
    return parent


class _Facet:
    """One facet while validating: rings (merged indices), hole points, frame."""
    __slots__ = ("rings", "holes", "normal", "k", "sgn", "origin", "flat", "auto_holes")

    def __init__(self, rings, holes):
        self.rings = rings
        self.holes = holes
        self.auto_holes = False


def _plane_of(P, f, fc, tol):
    """Normal, frame and planarity of facet object fc (index f), or InputError."""
    closed = [r for r in fc.rings if len(r) >= 3]
    allv = np.unique(np.concatenate(fc.rings))
    if not closed or collinear(P, allv):
        raise InputError(f"facet {f} has zero area (its vertices are collinear or "
                         "it has no polygon of three distinct vertices)", [f])
    norms = [newell(P, r) for r in closed]
    q = int(np.argmax([np.linalg.norm(nv) for nv in norms]))
    N = norms[q]
    ln = np.linalg.norm(N)
    if not ln > 0:
        raise InputError(f"facet {f} has zero area", [f])
    n = N / ln
    o = int(closed[q][0])
    d = np.abs((P[allv] - P[o]) @ n)
    diam = float(np.linalg.norm(np.ptp(P[allv], axis=0)))
    worst = float(d.max())
    if worst > tol * diam:
        v = int(allv[np.argmax(d)])
        raise InputError(f"facet {f} is not planar: vertex {v} lies {worst:.3g} from its "
                         f"plane (more than planar_tol={tol:g} x its size {diam:.3g})", [f])
    k, i, j, sgn = frame(n)
    fc.normal, fc.k, fc.sgn, fc.origin = n, k, sgn, o
    col = P[allv, k]
    fc.flat = float(col[0]) if np.all(col == col[0]) else None
    return allv


def _triangulate_facet(P, f, fc, allv):
    """(triangles (t, 3), segments (s, 2)) of one facet, global indices."""
    from ..mesh2d import triangulate

    edges = np.concatenate([ring_edges(r) for r in fc.rings])
    k = fc.k
    i, j = (k + 1) % 3, (k + 2) % 3
    if len(fc.rings) == 1 and len(fc.rings[0]) >= 3 and fc.holes is None:
        r = fc.rings[0]
        if len(np.unique(r)) == len(r):
            U = np.ascontiguousarray(P[r][:, [i, j]])
            if len(r) == 3 or _convex(U, float(fc.sgn)):
                T = np.stack([np.full(len(r) - 2, r[0]), r[1:-1], r[2:]], axis=1)
                return T, edges
    loc = np.full(len(P), -1, np.int64)
    loc[allv] = np.arange(len(allv))
    uv = P[allv][:, [i, j]]
    seeds = None
    if fc.holes is not None and len(fc.holes):
        seeds = np.ascontiguousarray(fc.holes[:, [i, j]])
    seg_loc = loc[edges]
    try:
        m = triangulate(uv, seg_loc, holes=seeds,
                        segment_markers=np.arange(1, len(edges) + 1))
    except InputError as exc:
        raise InputError(f"facet {f}: {exc}", [f]) from None
    rep = m.report
    if "duplicates" in rep:
        a, b = next(iter(rep["duplicates"].items()))
        raise InputError(f"facet {f}: vertices {int(allv[a])} and {int(allv[b])} coincide "
                         "in the facet's plane", [f])
    if len(m.points) > len(allv):
        raise InputError(f"facet {f}: its polygons cross each other (or themselves)", [f])
    if fc.auto_holes:
        m = _carve_merged(P, f, fc, allv, uv, edges, seg_loc, m, triangulate)
    if len(m.triangles) == 0:
        raise InputError(f"facet {f} has zero area (its polygons enclose nothing)", [f])
    T = allv[m.triangles.astype(np.int64)]
    if fc.sgn < 0:
        T = T[:, [0, 2, 1]]
    return T, allv[m.segments.astype(np.int64)]


def _carve_merged(P, f, fc, allv, uv, edges, seg_loc, m, triangulate):
    """A merged facet: its boundary edges are oriented (the facets' region on their left
    in the facet's orientation); triangles on their other side, and all triangles
    connected to those without crossing a segment, are outside: give one seed in each
    such component as a facet hole and triangulate again."""
    T = m.triangles.astype(np.int64)
    nt = len(T)
    side = np.zeros(nt, np.int8)    # +1 inside, -1 outside, 0 unknown
    dirs = {}
    for q, (a, b) in enumerate(seg_loc):
        dirs[(int(a), int(b))] = 1
    S = m.segments.astype(np.int64)
    mk = m.segment_markers.astype(np.int64) - 1
    seg_dir = {}
    for (a, b), e in zip(S, mk):
        p, q = seg_loc[e]
        d = np.dot(uv[b] - uv[a], uv[q] - uv[p])
        seg_dir[(int(a), int(b))] = 1 if d > 0 else -1
        seg_dir[(int(b), int(a))] = -seg_dir[(int(a), int(b))]
    for t in range(nt):
        for c in range(3):
            a, b = int(T[t, c]), int(T[t, (c + 1) % 3])
            s = seg_dir.get((a, b))
            if s is not None:
                side[t] = s * fc.sgn
    nb = m.neighbors.astype(np.int64)
    segset = set(seg_dir)
    stack = [t for t in range(nt) if side[t] != 0]
    while stack:
        t = stack.pop()
        for c in range(3):
            u = nb[t, c]
            if u < 0 or side[u] != 0:
                continue
            a, b = int(T[t, (c + 1) % 3]), int(T[t, (c + 2) % 3])
            if (a, b) in segset:
                continue
            side[u] = side[t]
            stack.append(u)
    out = np.flatnonzero(side < 0)
    if not len(out):
        return m
    seeds = uv[T[out]].mean(axis=1)
    fc.holes = lift(seeds, fc.k, fc.normal, P[fc.origin], fc.flat)
    return triangulate(uv, seg_loc, holes=seeds,
                       segment_markers=np.arange(1, len(edges) + 1))


# --------------------------------------------------------------------------- merge
def _merge_coplanar(P, facets, markers, tol):
    """Join neighbouring coplanar facets (see the module docstring).  Returns (facets,
    markers, input_facets, merged groups {new facet: [input facets]})."""
    nf = len(facets)
    simple = np.array([len(r) == 1 and len(r[0]) >= 3 and h is None for r, h in facets])
    rows_e, rows_f = [], []
    for f, (rings, _) in enumerate(facets):
        if simple[f]:
            e = ring_edges(rings[0])
            rows_e.append(e)
            rows_f.append(np.full(len(e), f))
    if not rows_e:
        return facets, markers, np.arange(nf), {}
    E = np.concatenate(rows_e)
    EF = np.concatenate(rows_f)
    # every edge of any facet counts (a non-simple facet's edge blocks merging across it)
    allE = np.concatenate([ring_edges(r) for rings, _ in facets for r in rings])
    n = len(P)
    key_all = np.minimum(allE[:, 0], allE[:, 1]) * n + np.maximum(allE[:, 0], allE[:, 1])
    uk, cnt = np.unique(key_all, return_counts=True)
    key = np.minimum(E[:, 0], E[:, 1]) * n + np.maximum(E[:, 0], E[:, 1])
    two = np.isin(key, uk[cnt == 2])
    order = np.argsort(key[two], kind="stable")
    k2 = key[two][order]
    f2 = EF[two][order]
    d2 = (E[two][order][:, 0] < E[two][order][:, 1])
    adj = [[] for _ in range(nf)]
    for p in range(0, len(k2) - 1):
        if k2[p] == k2[p + 1] and f2[p] != f2[p + 1] and d2[p] != d2[p + 1] \
                and markers[f2[p]] == markers[f2[p + 1]]:
            adj[f2[p]].append(int(f2[p + 1]))
            adj[f2[p + 1]].append(int(f2[p]))
    group = np.full(nf, -1)
    groups = []
    for s in range(nf):
        if group[s] >= 0:
            continue
        g = len(groups)
        group[s] = g
        members = [s]
        if simple[s] and adj[s]:
            r0 = facets[s][0][0]
            N = newell(P, r0)
            ln = np.linalg.norm(N)
            if ln > 0:
                nrm = N / ln
                o = P[r0[0]]
                lo = P[r0].min(axis=0)
                hi = P[r0].max(axis=0)
                maxd = 0.0
                queue = [s]
                while queue:
                    f = queue.pop()
                    for h in adj[f]:
                        if group[h] >= 0:
                            continue
                        q = P[facets[h][0][0]]
                        d = float(np.abs((q - o) @ nrm).max())
                        nlo = np.minimum(lo, q.min(axis=0))
                        nhi = np.maximum(hi, q.max(axis=0))
                        if max(d, maxd) <= tol * float(np.linalg.norm(nhi - nlo)):
                            group[h] = g
                            members.append(h)
                            queue.append(h)
                            lo, hi, maxd = nlo, nhi, max(d, maxd)
        groups.append(members)
    out, mk, merged = [], [], {}
    for g, members in enumerate(groups):
        if len(members) == 1:
            out.append(facets[members[0]])
            mk.append(markers[members[0]])
            continue
        merged[g] = sorted(int(x) for x in members)
        de = np.concatenate([ring_edges(facets[x][0][0]) for x in members])
        fwd = set(map(tuple, de.tolist()))
        bnd = [e for e in map(tuple, de.tolist()) if (e[1], e[0]) not in fwd]
        # vertices inside the merged facet (on none of its boundary edges) stay, as
        # one-vertex rings (points of the facet)
        on_b = {v for e in bnd for v in e}
        inner = sorted(set(de.reshape(-1).tolist()) - on_b)
        out.append((_loops(bnd) + [np.array([v], np.int64) for v in inner], "auto"))
        mk.append(markers[members[0]])
    return out, np.array(mk, np.int64), group, merged


def _loops(edges):
    """Chain directed edges into closed loops (at a vertex with several outgoing edges,
    any: the loops serve as segments and as the facet's rings)."""
    nxt = {}
    for a, b in edges:
        nxt.setdefault(a, []).append(b)
    loops = []
    for a0, _ in edges:
        while nxt.get(a0):
            loop = [a0]
            a = a0
            while True:
                b = nxt[a].pop()
                if b == a0:
                    break
                loop.append(b)
                a = b
                if not nxt.get(a):
                    break
            loops.append(np.array(loop, np.int64))
    return loops


# --------------------------------------------------------------------------- validate
@entry("surface")   # compiled, or uncompiled on a cold cache (lepp/_jit.py)
def validate(vertices, facets, *, facet_markers=None, holes=None, regions=None,
             planar_tol=1e-8, merge_coplanar=False, check=True):
    """Validate and clean a PLC; returns a :class:`PLC` or raises InputError.

    Parameters follow lepp.tetrahedralize / lepp.triangulate_surface (DESIGN.md 2b).
    ``check=False`` skips steps 5-7 (closedness, volume, crossings).  The module
    docstring lists the checks; ``report["seconds"]`` times each phase.
    """
    t0 = time.perf_counter()
    secs = {}
    report = {}
    P_in = _as_points(vertices)
    n_in = len(P_in)
    P, rep, dups = _merge_duplicates(P_in)
    if dups:
        report["duplicates"] = dups
    n = len(P)
    listed, arr = parse_facets(facets, n_in)
    nf_in = len(arr) if arr is not None else len(listed)
    if nf_in == 0:
        raise InputError("no facets given")
    if facet_markers is None:
        markers = np.ones(nf_in, np.int64)
    else:
        markers = np.asarray(facet_markers).reshape(-1)
        if len(markers) != nf_in or not np.issubdtype(markers.dtype, np.number) or \
                not np.all(np.isfinite(markers)) or np.any(markers != np.round(markers)):
            raise InputError(f"facet_markers must be {nf_in} integers, one per facet")
        markers = markers.astype(np.int64)
    hole_pts = _points3(holes, "holes", 3)
    reg = _points3(regions, "regions", None)
    secs["parse"] = time.perf_counter() - t0

    if merge_coplanar:
        tol = planar_tol if merge_coplanar is True else float(merge_coplanar)
        if listed is None:
            listed = [([row], None) for row in arr]
            arr = None
        listed = [([_clean_ring(rep[r]) for r in rings], h) for rings, h in listed]
        t = time.perf_counter()
        listed, markers, input_facets, merged = _merge_coplanar(P, listed, markers, tol)
        secs["merge"] = time.perf_counter() - t
        if merged:
            report["merged_facets"] = merged
    else:
        input_facets = np.arange(nf_in)

    t = time.perf_counter()
    if listed is None and arr.shape[1] == 3:
        out = _triangle_facets(P, rep[arr])
    else:
        if listed is None:
            listed = [([row], None) for row in arr]
        out = _general_facets(P, listed, rep, planar_tol, already=bool(merge_coplanar))
    secs["facets"] = time.perf_counter() - t
    (roff, rv, frings, fh, fhoff, normals, axes, origins, flat, S, SF, T, TF) = out
    nf = len(normals)

    if check:
        t = time.perf_counter()
        _check_edges(P, T, TF, S, SF, report)
        secs["edges"] = time.perf_counter() - t
        t = time.perf_counter()
        pairs, nbad, tested = bad_pairs(P, T, TF)
        secs["intersections"] = time.perf_counter() - t
        report["pairs_tested"] = tested
        if nbad:
            msgs = []
            items = []
            for s, u, st in pairs[:8]:
                fa, fb = int(TF[s]), int(TF[u])
                how = "cross" if st == CROSS else "overlap"
                msgs.append(f"facets {fa} and {fb} {how} (triangles {tuple(T[s])} and "
                            f"{tuple(T[u])})")
                items.extend([fa, fb])
            raise InputError(f"{nbad} pairs of facet triangles cross or overlap: "
                             + "; ".join(msgs) + (", ..." if nbad > 8 else ""),
                             sorted(set(items)))
    secs["total"] = time.perf_counter() - t0
    report["seconds"] = secs
    return PLC(points=P, vertex_map=rep, ring_offsets=roff, ring_vertices=rv,
               facet_rings=frings, facet_holes=fh, facet_hole_offsets=fhoff,
               facet_markers=np.asarray(markers, np.int64), normals=normals, axes=axes,
               origins=origins, flat=flat, segments=S, segment_facets=SF, triangles=T,
               triangle_facets=TF, input_facets=np.asarray(input_facets, np.int64),
               holes=hole_pts, regions=reg, report=report)


def _points3(x, what, width):
    if x is None:
        return np.zeros((0, 3 if width else 5))
    try:
        a = np.array(x, np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be an array of numbers") from None
    if a.size == 0:
        return np.zeros((0, 3 if width else 5))
    if width:
        if a.ndim != 2 or a.shape[1] != 3:
            raise InputError(f"{what} must have shape (k, 3), got {a.shape}")
    else:
        if a.ndim != 2 or a.shape[1] not in (4, 5):
            raise InputError(f"regions must have shape (k, 4) or (k, 5): x, y, z, "
                             f"attribute[, max_volume]; got {a.shape}")
        if a.shape[1] == 4:
            a = np.column_stack([a, np.full(len(a), np.nan)])
    bad = np.flatnonzero(~np.isfinite(a[:, :4]).all(axis=1))
    if bad.size:
        raise InputError(f"{what} {few(bad)} are not finite", bad.tolist())
    return a


def _triangle_facets(P, T):
    """The vectorised path: every facet one triangle."""
    nf = len(T)
    deg = (T[:, 0] == T[:, 1]) | (T[:, 1] == T[:, 2]) | (T[:, 2] == T[:, 0])
    deg |= _tri_collinear(P, np.ascontiguousarray(T))
    if deg.any():
        bad = np.flatnonzero(deg)
        raise InputError(f"facets {few(bad)} have zero area (collinear or repeated "
                         "vertices)", bad.tolist())
    N = newell_many(P, T)
    nrm = N / np.linalg.norm(N, axis=1)[:, None]
    axes = np.argmax(np.abs(nrm), axis=1).astype(np.int64)
    col = P[T, axes[:, None]]
    flat = np.where((col == col[:, :1]).all(axis=1), col[:, 0], np.nan)
    roff = np.arange(0, 3 * nf + 1, 3, dtype=np.int64)
    S = np.stack([T, np.roll(T, -1, axis=1)], axis=2).reshape(-1, 2)
    SF = np.repeat(np.arange(nf), 3)
    return (roff, T.reshape(-1).copy(), np.arange(nf + 1, dtype=np.int64), np.zeros((0, 3)),
            np.zeros(nf + 1, np.int64), nrm, axes, T[:, 0].copy(), flat, S, SF, T.copy(),
            np.arange(nf, dtype=np.int64))


def _general_facets(P, listed, rep, tol, already=False):
    rings_all, frings, holes_all, fhoff = [], [0], [], [0]
    normals, axes, origins, flat = [], [], [], []
    Ts, TFs, Ss, SFs = [], [], [], []
    for f, (rings, h) in enumerate(listed):
        auto = isinstance(h, str)
        if not already:
            rings = [_clean_ring(rep[r]) for r in rings]
        fc = _Facet(rings, None if auto else h)
        fc.auto_holes = auto
        # a merged facet is as planar as _merge_coplanar's tolerance asked (its own
        # test, against the first facet's plane): not tested again here
        allv = _plane_of(P, f, fc, np.inf if auto else tol)
        T, S = _triangulate_facet(P, f, fc, allv)
        rings_all.extend(fc.rings)
        frings.append(len(rings_all))
        if fc.holes is not None and len(fc.holes):
            holes_all.append(fc.holes)
        fhoff.append(fhoff[-1] + (0 if fc.holes is None else len(fc.holes)))
        normals.append(fc.normal)
        axes.append(fc.k)
        origins.append(fc.origin)
        flat.append(np.nan if fc.flat is None else fc.flat)
        Ts.append(T)
        TFs.append(np.full(len(T), f))
        Ss.append(S)
        SFs.append(np.full(len(S), f))
    roff = np.concatenate([[0], np.cumsum([len(r) for r in rings_all])]).astype(np.int64)
    return (roff, np.concatenate(rings_all).astype(np.int64),
            np.array(frings, np.int64),
            np.concatenate(holes_all) if holes_all else np.zeros((0, 3)),
            np.array(fhoff, np.int64), np.array(normals), np.array(axes, np.int64),
            np.array(origins, np.int64), np.array(flat, np.float64),
            np.concatenate(Ss).astype(np.int64), np.concatenate(SFs).astype(np.int64),
            np.concatenate(Ts).astype(np.int64), np.concatenate(TFs).astype(np.int64))


def _check_edges(P, T, TF, S, SF, report):
    """Steps 5 and 6 of the module docstring."""
    n = len(P)
    nf = int(TF.max()) + 1 if len(TF) else 0
    H = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    HF = np.concatenate([TF, TF, TF])
    key = np.minimum(H[:, 0], H[:, 1]) * n + np.maximum(H[:, 0], H[:, 1])
    skey = np.minimum(S[:, 0], S[:, 1]) * n + np.maximum(S[:, 0], S[:, 1])
    # is each half-edge on a constrained edge of its own facet?
    is_seg = _pairs_in(key, HF, skey, SF, nf)
    uk, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    inv = inv.reshape(-1)
    # distinct facets per key
    fpairs = np.unique(np.stack([inv, HF], axis=1), axis=0)
    nfac = np.bincount(fpairs[:, 0], minlength=len(uk))
    diag = ~is_seg
    shared_diag = diag & (nfac[inv] >= 2)
    if shared_diag.any():
        h = np.flatnonzero(shared_diag)[0]
        k = inv[h]
        others = sorted(set(fpairs[fpairs[:, 0] == k, 1].tolist()) - {int(HF[h])})
        a, b = int(uk[k] // n), int(uk[k] % n)
        raise InputError(f"facet {others[0]} meets facet {int(HF[h])} along edge ({a}, {b}),"
                         f" which crosses the interior of facet {int(HF[h])} (add the edge "
                         "to that facet as a segment, or split it there)",
                         [int(HF[h])] + others)
    open_k = np.flatnonzero(cnt == 1)
    if len(open_k):
        h = np.flatnonzero(np.isin(inv, open_k))
        edges = [(int(uk[inv[x]] // n), int(uk[inv[x]] % n), int(HF[x])) for x in h[:8]]
        txt = ", ".join(f"({a}, {b}) of facet {f}" for a, b, f in edges)
        raise InputError(f"the surface is open: {len(open_k)} edges belong to one facet "
                         f"only: {txt}" + (", ..." if len(open_k) > 8 else ""),
                         sorted({f for _, _, f in edges}))
    # sheets: facets joined across edges with exactly two sides
    two = np.flatnonzero((cnt == 2) & (nfac == 2))
    if len(two):
        sel = np.isin(inv, two)
        hk = inv[sel]
        hf = HF[sel]
        o = np.argsort(hk, kind="stable")
        A = hf[o][0::2]
        B = hf[o][1::2]
    else:
        A = B = np.zeros(0, np.int64)
    sheet = _union_find(nf, A.astype(np.int64), B.astype(np.int64))
    nm = np.flatnonzero(cnt >= 3)
    report["nonmanifold_edges"] = int(len(nm))
    if len(nm):
        sel = np.isin(inv, nm)
        rows = {}
        for k, f in zip(inv[sel].tolist(), HF[sel].tolist()):
            rows.setdefault(k, {})
            s = int(sheet[f])
            rows[k][s] = rows[k].get(s, 0) ^ 1
        bad = _sheets_in_no_cycle(rows)
        if bad:
            facets_bad = np.flatnonzero(np.isin(sheet, list(bad)))
            raise InputError(f"facets {few(facets_bad)} bound no volume (a non-manifold "
                             "configuration: they belong to no closed surface)",
                             facets_bad.tolist())


def _pairs_in(key, fac, skey, sfac, nf):
    """For each (key, facet): whether it is among the (skey, sfac) pairs."""
    if len(skey) == 0:
        return np.zeros(len(key), bool)
    top = int(max(key.max(initial=0), skey.max())) + 1
    if top * max(nf, 1) < 2 ** 62:
        a = np.unique(skey * nf + sfac)
        b = key * nf + fac
    else:
        a = np.unique(skey.astype(object) * nf + sfac.astype(object))
        b = key.astype(object) * nf + fac.astype(object)
    pos = np.minimum(np.searchsorted(a, b), len(a) - 1)
    return a[pos] == b


def _sheets_in_no_cycle(rows):
    """Sheets that belong to no mod-2 cycle of the incidence {edge: {sheet: parity}}: in
    the reduced row echelon form of the edge x sheet matrix over GF(2), a sheet is in no
    null vector exactly when it is a pivot whose row has no other entry."""
    sheets = sorted({s for r in rows.values() for s in r})
    col = {s: i for i, s in enumerate(sheets)}
    mat = []
    for r in rows.values():
        v = 0
        for s, p in r.items():
            if p:
                v |= 1 << col[s]
        if v:
            mat.append(v)
    pivots = {}          # pivot column -> row
    for v in mat:
        for c, row in pivots.items():
            if v >> c & 1:
                v ^= row
        if v:
            c = (v & -v).bit_length() - 1
            for c2 in list(pivots):
                if pivots[c2] >> c & 1:
                    pivots[c2] ^= v
            pivots[c] = v
    return {sheets[c] for c, row in pivots.items() if row == (1 << c)}
