"""Boundary recovery of a PLC by conforming Delaunay tetrahedralization (issue 13).

The whole Delaunay tetrahedralization of all points (the PLC's vertices and every
Steiner point) is kept at every step, so that refinement can go on inserting by plain
Bowyer-Watson (tet/delaunay.insert_points).  The driver (:class:`Conformer`) works in
rounds; each round reads the current mesh (its edges and faces as sorted integer keys)
and inserts a batch of points:

1. Segments.  Every input edge (the facets' ring edges, one per distinct pair) is a
   chain of subsegments.  A subsegment that is not a mesh edge is split: at its midpoint
   when both or neither of its ends are PLC vertices, else at the distance 2^k from the
   PLC vertex end that lies in (L/3, 2L/3] (Shewchuk's concentric shells: subsegments of
   two segments that meet at a vertex, cut at the same distances, do not encroach on
   each other whatever the angle).  The point is ``A + t (B - A)`` in float64: exactly
   on the segment when it is parallel to an axis (the other coordinates are copied),
   otherwise within a few units in the last place of |AB| of it.
2. Facets, once no subsegment is missing.  A facet is *recovered* when the mesh faces
   whose three vertices belong to it (its PLC vertices, the split points of its
   segments, its own Steiner points) and whose centroid lies in its region cover it:
   each of its boundary subsegments is an edge of exactly one such face and every other
   edge of those faces is an edge of two.  This rule does not depend on how ties among
   cocircular points were broken in 3D.  For a facet not recovered, the constrained
   Delaunay triangulation of its points (in its frame, lepp.triangulate) gives the
   triangles; those that are not mesh faces and whose centroid is not covered by the
   facet's mesh faces get their circumcentre inserted (computed in 3D, on the plane of
   the triangle; the dropped coordinate is copied exactly on an axis-aligned facet),
   unless it lies in the closed diametral ball of one of the facet's subsegments, which
   is then split instead (Ruppert's rule).
3. Carving (:func:`carve`): tetrahedra are flooded across faces that are not subfaces,
   from the hull (the exterior) and from the hole seeds; region seeds give attributes.
4. Flat tetrahedra (:func:`carve_flat`, once every facet is recovered).  A tetrahedron
   whose four vertices are on one facet (its PLC vertices, its segments' split points,
   its Steiner points) has zero volume in exact geometry; rounding (a facet that is not
   axis-parallel) gives it a positive one.  Inside the domain on a boundary facet, its
   face marks are swapped (the other triangulation of the same planar piece becomes the
   facet's subfaces) and it is carved away.  On an internal facet, and for four points
   coplanar in exact geometry on no facet (q < FLAT_Q, no face on a facet), an interior
   Steiner point inside its circumsphere removes it (``_internal_flat_points``).
   Facet Steiner points closer than 1e-11 of the PLC's diameter are merged
   (``_merge_points``: circumcentres of cocircular triangles differ by rounding).

A facet found covered keeps its faces (``cache``) while it gets no new point and they
all stay in the mesh, so later rounds skip it.  A facet planar only within the
validation's tolerance (rotated input, or Steiner points rounded off its plane) can
carry flat tetrahedra (all four vertices on it) between two triangulations of itself:
the faces below such a tetrahedron are not counted (``_top_layer``).  Over a non-convex
facet such a stack spans the facet's convex hull (a rotated CAD face with a round hole:
before this rule, 12,955 Steiner points for a rotated 1,120-facet bracket that needs 17
as given), so no single envelope of it follows the facet's boundary; then an advancing
front from the boundary subsegments picks one layer of the mesh faces that tiles the
facet (``_front_tiling``: checked edge-manifold, every point of the facet used, area
equal).
The facet is also accepted when all its CDT triangles are mesh faces (they become its
subfaces).

Budgets: at most ``max_steiner`` points and MAX_ROUNDS rounds; a round that would exceed
the budget, or that adds no vertex, stops with ``complete = False`` and the missing
segments and facets reported.  There is no termination proof: small angles between
facets and segments can cascade splits until the budget ends (that is then reported).
``surface="keep"`` adds no point: the Delaunay tetrahedralization of the vertices is
accepted when it already conforms, otherwise the result is incomplete and names what
is missing (no flips and no interior Steiner points are tried).

Vertex numbers inside this module ("ids") are PLC point indices (0 .. n-1) and then
Steiner points (n, n+1, ... in creation order); they are also the engine's ID (the order
of the symbolic perturbation).  Keys: an edge (a < b) is ``a << 32 | b``, a face
(a < b < c) ``a << 42 | b << 21 | c`` (ids below 2^21).
"""
import numpy as np

from .._jit import njit
from .._codes import NONE
from .mesh import FIRST, OUT, CT_SLOTS, grow
from .delaunay import insertion_order, compact

MAX_IDS = 1 << 21
MAX_INTERIOR_ROUNDS = 8   # rounds of interior points against flat tetrahedra inside
FLAT_Q = 1e-12            # q below this: a flat tetrahedron (coplanar points, rounded)
MAX_ROUNDS = 2000   # each round inserts at least one point; this bounds the time too

_EDGES = np.array([[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]], np.int64)


def edge_keys(E):
    E = np.sort(np.asarray(E, np.int64).reshape(-1, 2), axis=1)
    return (E[:, 0] << 32) | E[:, 1]


def face_keys(F):
    F = np.sort(np.asarray(F, np.int64).reshape(-1, 3), axis=1)
    return (F[:, 0] << 42) | (F[:, 1] << 21) | F[:, 2]


def _member(sorted_keys, keys):
    """keys (any shape) present in the sorted array sorted_keys."""
    if len(sorted_keys) == 0:
        return np.zeros(np.shape(keys), bool)
    i = np.searchsorted(sorted_keys, keys)
    i = np.minimum(i, len(sorted_keys) - 1)
    return sorted_keys[i] == keys


def _in_triangles(Q, A, B, C, rel=1e-9, strict=False):
    """Q (m, 2) in the closed union of the 2D triangles (A, B, C) (each (k, 2)), in
    floating point with a relative margin (a point on a shared edge is in), either
    orientation; with `strict`, strictly inside one of them by that margin; chunked."""
    out = np.zeros(len(Q), bool)
    if len(A) == 0 or len(Q) == 0:
        return out
    step = max(1, 2_000_000 // max(1, len(A)))
    area2 = np.abs((B[:, 0] - A[:, 0]) * (C[:, 1] - A[:, 1]) -
                   (B[:, 1] - A[:, 1]) * (C[:, 0] - A[:, 0]))
    for s in range(0, len(Q), step):
        q = Q[s:s + step, None, :]

        def cr(a, b):
            return (b[None, :, 0] - a[None, :, 0]) * (q[..., 1] - a[None, :, 1]) - \
                   (b[None, :, 1] - a[None, :, 1]) * (q[..., 0] - a[None, :, 0])
        d1, d2, d3 = cr(A, B), cr(B, C), cr(C, A)
        m = rel * area2[None, :]
        if strict:
            pos = (d1 > m) & (d2 > m) & (d3 > m)
            neg = (d1 < -m) & (d2 < -m) & (d3 < -m)
        else:
            pos = (d1 >= -m) & (d2 >= -m) & (d3 >= -m)
            neg = (d1 <= m) & (d2 <= m) & (d3 <= m)
        out[s:s + step] = np.any(pos | neg, axis=1)
    return out


def _edge_cover(G, bk):
    """The faces G (rows of ids) have every boundary edge (keys bk) once and every other
    edge twice."""
    ek = edge_keys(G[:, [0, 1, 1, 2, 2, 0]])
    uk, cnt = np.unique(ek, return_counts=True)
    if not np.all(_member(uk, bk)):
        return False
    inb = _member(bk, uk)
    return bool(np.all(cnt[inb] == 1) and np.all(cnt[~inb] == 2))


def circumcentres(A, B, C):
    """3D circumcentres of the triangles (A, B, C) ((m, 3) each), in their planes."""
    u = B - A
    v = C - A
    w = np.cross(u, v)
    num = np.cross((u * u).sum(1)[:, None] * v - (v * v).sum(1)[:, None] * u, w)
    return A + num / (2.0 * (w * w).sum(1))[:, None]


# --------------------------------------------------------------------------- flood fill
@njit
def flood(nbr, blocked, label, seeds, value, stack):
    """Give `value` to every tetrahedron reachable from `seeds` across faces that are not
    blocked (blocked[t, k]: face k of t is a subface) and whose label is still -1.
    Returns the number of tetrahedra labelled."""
    top = 0
    count = 0
    for s in seeds:
        if s >= 0 and label[s] == -1:
            label[s] = value
            count += 1
            stack[top] = s
            top += 1
    while top > 0:
        top -= 1
        t = stack[top]
        for k in range(4):
            if blocked[t, k]:
                continue
            u = nbr[t, k]
            if u >= 0 and label[u] == -1:
                label[u] = value
                count += 1
                stack[top] = u
                top += 1
    return count


def _vol(a, b, c, d):
    """Six times the signed volumes of the tetrahedra (a, b, c, d) ((m, 3) each), floating point."""
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a)


def _worst(X, D, ok, Q):
    """Smallest barycentric coordinate of the points Q (m, 3) in the tetrahedra whose
    vertices are X (4 arrays (m, 3)) and six times volumes D (m,) (-inf where not ok: the
    volume rounds to zero).  The arithmetic of locate_points' contract."""
    lam = np.stack([_vol(*[Q if j == k else X[j] for j in range(4)]) for k in range(4)],
                   axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ok, (lam / np.where(ok, D, 1.0)[:, None]).min(axis=1), -np.inf)


LOCATE_TOL = 1e-12        # a point is in a tetrahedron: smallest barycentric >= -this
_BOX_MARGIN = 1e-3        # boxes grow by this share of their extent (see locate_points)


@njit
def _box_pairs(lo, hi, Q, qstart, qorder, origin, inv_h, dims, out_q, out_t, fill):
    """Pairs (point, tetrahedron) with the point in the tetrahedron's box [lo, hi]
    (each (t, 3)); the points Q (m, 3) are bucketed in a uniform grid (origin, cell
    size 1 / inv_h, dims cells per axis; the points of cell c are
    qorder[qstart[c]:qstart[c + 1]]).  Cell indices are monotone in the coordinate,
    so a point in a box is in one of the cells the box spans.  Counts the pairs, and
    writes them into out_q, out_t when `fill` (sized by a counting call)."""
    n = 0
    idx0 = np.empty(3, np.int64)
    idx1 = np.empty(3, np.int64)
    for t in range(lo.shape[0]):
        skip = False
        for a in range(3):
            i0 = int(np.floor((lo[t, a] - origin[a]) * inv_h))
            i1 = int(np.floor((hi[t, a] - origin[a]) * inv_h))
            if i1 < 0 or i0 >= dims[a]:
                skip = True
                break
            idx0[a] = max(i0, 0)
            idx1[a] = min(i1, dims[a] - 1)
        if skip:
            continue
        for i in range(idx0[0], idx1[0] + 1):
            for j in range(idx0[1], idx1[1] + 1):
                for k in range(idx0[2], idx1[2] + 1):
                    c = (i * dims[1] + j) * dims[2] + k
                    for s in range(qstart[c], qstart[c + 1]):
                        q = qorder[s]
                        if (lo[t, 0] <= Q[q, 0] <= hi[t, 0] and lo[t, 1] <= Q[q, 1] <= hi[t, 1]
                                and lo[t, 2] <= Q[q, 2] <= hi[t, 2]):
                            if fill:
                                out_q[n] = q
                                out_t[n] = t
                            n += 1
    return n


@njit
def _slab_pairs(Q, nrm, off, thr, out_q, out_t):
    """Pairs (point, plane) with |Q[point] . nrm[plane] - off[plane]| <= thr[plane]
    (Q (m, 3), nrm (k, 3)), written while they fit in out_q, out_t; returns how many
    there are (the caller grows the arrays and calls again when more)."""
    n = 0
    cap = out_q.shape[0]
    for q in range(Q.shape[0]):
        x, y, z = Q[q, 0], Q[q, 1], Q[q, 2]
        for t in range(nrm.shape[0]):
            if abs(x * nrm[t, 0] + y * nrm[t, 1] + z * nrm[t, 2] - off[t]) <= thr[t]:
                if n < cap:
                    out_q[n] = q
                    out_t[n] = t
                n += 1
    return n


def _grid_pairs(lo, hi, Q):
    """All (point, tetrahedron) pairs with Q[point] in the box [lo[t], hi[t]]."""
    qlo, qhi = Q.min(axis=0), Q.max(axis=0)
    span = float(np.max(qhi - qlo))
    # keep the boxes that meet the points' box; cells about the median box size
    meet = np.all((hi >= qlo) & (lo <= qhi), axis=1)
    sel = np.flatnonzero(meet)
    if len(sel) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lo, hi = lo[sel], hi[sel]
    h = max(float(np.median(np.max(hi - lo, axis=1))), span / 256.0, 1e-300)
    origin = qlo.copy()
    while True:
        inv_h = 1.0 / h
        dims = np.maximum(np.floor((qhi - qlo) * inv_h).astype(np.int64) + 1, 1)
        # entries the boxes make (cells spanned, clipped to the grid): bounded work
        i0 = np.clip(np.floor((lo - origin) * inv_h), 0, dims - 1)
        i1 = np.clip(np.floor((hi - origin) * inv_h), 0, dims - 1)
        work = float(np.prod(i1 - i0 + 1, axis=1).sum())
        if work <= 16.0 * len(sel) + len(Q) and np.prod(dims) <= 4 * (len(sel) + len(Q)):
            break
        h *= 2.0
    qc = np.clip(np.floor((Q - origin) * inv_h).astype(np.int64), 0, dims - 1)
    cell = (qc[:, 0] * dims[1] + qc[:, 1]) * dims[2] + qc[:, 2]
    qorder = np.argsort(cell, kind="stable")
    qstart = np.zeros(int(np.prod(dims)) + 1, np.int64)
    np.cumsum(np.bincount(cell, minlength=int(np.prod(dims))), out=qstart[1:])
    args = (lo, hi, Q, qstart, qorder, origin, inv_h, dims)
    e = np.zeros(0, np.int64)
    n = _box_pairs(*args, e, e, False)
    pq, pt = np.empty(n, np.int64), np.empty(n, np.int64)
    _box_pairs(*args, pq, pt, True)
    return pq, sel[pt]


def locate_points(P, tets, Q):
    """For each point of Q (m, 3) the tetrahedron (row of tets) containing it, best by
    the smallest barycentric coordinate, ties to the smallest row (floating point,
    Cramer's rule: a tetrahedron whose volume rounds to zero is skipped; a point is in
    one when that coordinate is >= -LOCATE_TOL; -1 if the point is in none).  int64 (m,).

    The result is that of computing the coordinates of every point in every
    tetrahedron (the brute force, tests/test_tet_locate.py), at the cost of a few
    candidates per point:

    * a tetrahedron (largest edge L, six times its volume |D| >= 1e-9 L^3 +
      1e-12 L (G + L)^3 / G, G the diameter of the tetrahedra's and the points' box)
      is a candidate of the points in its box grown by 1e-3 of its extent.  A point q at distance d >= that
      margin from it has an exact coordinate <= -d / (3 L) (q = (1 + N) A - N B with A,
      B in the tetrahedron, N the sum of the negative coordinates, so d <= N L), and the
      rounding error of each cofactor (below about 50 units of 2^-53 times
      (d + L)^3, as for orient3d, over |D|) stays 20 times below that for such a
      volume: the coordinate cannot reach -LOCATE_TOL;
    * a thinner one (flat tetrahedra: four points coplanar up to rounding) is a
      candidate of the points within 2 h + 1e-12 (G + L)^3 / A of the plane of its
      largest face (area A; h = |D| / 2A, its height over that face): farther off,
      the cofactors of faces on both sides exceed their rounding errors (the same
      bound, d + L <= G + L), so both signs occur: a coordinate far below zero.

    Among the candidates the coordinates are computed exactly as the brute force does
    (the same numpy operations), so the same maximum and the same smallest row win.
    A point no candidate contains is in no tetrahedron by the same bounds (-1): it is
    not scanned again (that scan cost 30 ms a point on 64,000 tetrahedra)."""
    Q = np.asarray(Q, np.float64).reshape(-1, 3)
    out = np.full(len(Q), -1, np.int64)
    if len(tets) == 0 or len(Q) == 0:
        return out
    X = [P[tets[:, k]] for k in range(4)]
    D = _vol(*X)
    ok = D != 0.0
    lo = np.minimum(np.minimum(X[0], X[1]), np.minimum(X[2], X[3]))
    hi = np.maximum(np.maximum(X[0], X[1]), np.maximum(X[2], X[3]))
    ext = np.max(hi - lo, axis=1)
    L = np.sqrt(np.max([((X[a] - X[b]) ** 2).sum(1) for a, b in _EDGES], axis=0))
    G = float(np.linalg.norm(np.maximum(hi.max(0), Q.max(0)) -
                             np.minimum(lo.min(0), Q.min(0))))
    G = max(G, 1e-300)
    thin = ok & (np.abs(D) < 1e-9 * L ** 3 + 1e-12 * L * (G + L) ** 3 / G)
    m = (_BOX_MARGIN * ext)[:, None]
    pq, pt = _grid_pairs(lo - m, hi + m, Q)
    keep = ~thin[pt]
    pq, pt = [pq[keep]], [pt[keep]]
    # thin tetrahedra: distance to the plane of the largest face
    th = np.flatnonzero(thin)
    if len(th):
        Y = [x[th] for x in X]
        Nf = [np.cross(Y[f[1]] - Y[f[0]], Y[f[2]] - Y[f[0]]) for f in OUT]
        A2 = np.stack([(n * n).sum(1) for n in Nf], axis=1)
        big = np.argmax(A2, axis=1)
        nrm = np.stack(Nf, axis=1)[np.arange(len(th)), big]
        base = np.stack([Y[f[0]] for f in OUT], axis=1)[np.arange(len(th)), big]
        a2 = np.sqrt(A2[np.arange(len(th)), big])            # twice the area
        nrm = nrm / np.where(a2 > 0, a2, 1.0)[:, None]
        hgt = np.abs(D[th]) / np.where(a2 > 0, a2, 1.0)      # h (|D| = 2 A h)
        # d + L <= G + L for every point: one slab per tetrahedron
        thr = 2.0 * hgt + 1e-12 * (G + L[th]) ** 3 / np.where(a2 > 0, 0.5 * a2, 1.0)
        thr[a2 == 0] = np.inf
        c0 = 0.5 * (lo.min(0) + hi.max(0))      # rounding of the products: eps G
        off = ((base - c0) * nrm).sum(1)
        Qc = Q - c0
        cap = 4 * len(Q) + 1024
        while True:
            sq, st = np.empty(cap, np.int64), np.empty(cap, np.int64)
            n = _slab_pairs(Qc, nrm, off, thr, sq, st)
            if n <= cap:
                break
            cap = n
        pq.append(sq[:n])
        pt.append(th[st[:n]])
    pq = np.concatenate(pq)
    pt = np.concatenate(pt)
    if len(pq):
        w = np.empty(len(pq))
        step = 1 << 18
        for s in range(0, len(pq), step):
            t = pt[s:s + step]
            w[s:s + step] = _worst([x[t] for x in X], D[t], ok[t], Q[pq[s:s + step]])
        # per point: largest smallest-coordinate, then the smallest row
        o = np.lexsort((pt, -w, pq))
        pq, pt, w = pq[o], pt[o], w[o]
        first = np.r_[True, pq[1:] != pq[:-1]]
        hit = first & (w >= -LOCATE_TOL)
        out[pq[hit]] = pt[hit]
    return out


# --------------------------------------------------------------------------- the driver
class Conformer:
    """Conforming Delaunay tetrahedralization of a validated PLC (see the module doc).

    plc: a lepp.plc.PLC; engine: a mesh3d._Delaunay3 holding the Delaunay
    tetrahedralization of plc.points, with ID = PLC point index; cdt: lepp.triangulate
    (the facets' constrained Delaunay triangulations).
    """

    def __init__(self, plc, engine, max_steiner, cdt, keep=False):
        self.plc = plc
        self.cdt = cdt           # lepp.triangulate (the layers keep tet/ below mesh2d)
        self.eng = engine
        self.keep = keep
        self.max_steiner = int(max_steiner)
        P = plc.points
        self.n = len(P)
        if self.n + self.max_steiner >= MAX_IDS:
            self.max_steiner = MAX_IDS - 1 - self.n
        self.coords = [P]               # blocks of coordinates: ids in order
        self.steiner_kind = []          # per Steiner point: 0 segment, 1 facet, 2 interior
        self.n_ids = self.n
        # internal engine vertex of every id (engine numbering is insertion order)
        self.vint = np.empty(self.n, np.int64)
        ID = engine.S.ID
        live = np.flatnonzero(ID[FIRST:FIRST + self.n] >= 0) + FIRST
        self.vint[ID[live]] = live
        self.n_int = FIRST + self.n
        # unique segments and their chains
        S = np.sort(plc.segments.astype(np.int64), axis=1)
        key = (S[:, 0] << 32) | S[:, 1]
        uk, first, inv = np.unique(key, return_index=True, return_inverse=True)
        self.seg = S[first]
        self.seg_facets = [[] for _ in range(len(uk))]
        for s, f in zip(inv.tolist(), plc.segment_facets.tolist()):
            self.seg_facets[s].append(f)
        nf = plc.n_facets
        self.facet_segs = [[] for _ in range(nf)]
        for s, fs in enumerate(self.seg_facets):
            for f in set(fs):
                self.facet_segs[f].append(s)
        # which segments bound a facet's region (edge of one facet triangle)
        TF = plc.triangle_facets.astype(np.int64)
        TE = plc.triangles.astype(np.int64)[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
        tk = edge_keys(TE)
        tf = np.repeat(TF, 3)
        isseg = _member(uk, tk)
        pair = tf[isseg] * (np.int64(1) << 42) + np.searchsorted(uk, tk[isseg])
        pu, pc = np.unique(pair, return_counts=True)
        self.boundary = {}
        for p, c in zip(pu.tolist(), pc.tolist()):
            if c == 1:
                self.boundary[(p >> 42, p & ((1 << 42) - 1))] = True
        self.chains = [[(0.0, int(a)), (1.0, int(b))] for a, b in self.seg]
        self.facet_points = [[] for _ in range(nf)]
        self.facet_verts = []
        for f in range(nf):
            r = plc.rings(f)
            self.facet_verts.append(np.unique(np.concatenate(r)).astype(np.int64)
                                    if r else np.zeros(0, np.int64))
        self.tri_of_facet = np.split(np.argsort(TF, kind="stable"),
                                     np.cumsum(np.bincount(TF, minlength=nf))[:-1])
        self.dirty = np.zeros(nf, bool)   # has points beyond its PLC vertices
        self.version = np.zeros(nf, np.int64)   # bumped when a point joins the facet
        self.cache = {}                   # facet -> (version, its subfaces when covered)
        self.rounds = 0
        self.interior_rounds = 0   # rounds that put points off flat tetrahedra (below)
        self.carved = None         # carve_flat of the final mesh, when run() made it
        self.reason = None
        self.missing_segments = []
        self.missing_facets = []
        self.subfaces = None
        self.split_segs = set()
        self.flat_facets = set()   # facets seen with flat tetrahedra on them
        # points closer than this are one point (Steiner points of a facet)
        self.tol = 1e-11 * float(np.linalg.norm(P.max(axis=0) - P.min(axis=0)))

    # ---------------------------------------------------------------- coordinates
    def points(self):
        return np.concatenate(self.coords) if len(self.coords) > 1 else self.coords[0]

    def _add(self, X):
        """Insert the points X (m, 3) as new ids; returns their ids (an id of an exact
        duplicate of a vertex is replaced by that vertex's id)."""
        eng = self.eng
        m = len(X)
        ids = np.arange(self.n_ids, self.n_ids + m, dtype=np.int64)
        S = eng.S
        need = self.n_int + m
        if need > len(S.P):
            cap = max(need, len(S.P) + len(S.P) // 2 + 16)
            eng.S = S = S._replace(P=grow(S.P, cap, 0.0), VT=grow(S.VT, cap, NONE),
                                   DUP=grow(S.DUP, cap, NONE), ID=grow(S.ID, cap, NONE))
        vi = np.arange(self.n_int, self.n_int + m, dtype=np.int64)
        S.P[vi] = X
        S.ID[vi] = ids
        order = vi[insertion_order(X)] if m > 1 else vi
        eng.insert(order)
        self.n_int += m
        self.n_ids += m
        self.vint = np.concatenate([self.vint, vi])
        self.coords.append(np.array(X, np.float64))
        dup = S.DUP[vi]
        out = ids.copy()
        d = dup >= 0
        if d.any():
            out[d] = S.ID[dup[d]]
        return out

    # ---------------------------------------------------------------- mesh keys
    def _mesh(self):
        S, CT = self.eng.S, self.eng.CT
        tets, nbr = compact(S.T, S.NB, S.ALIVE, int(CT[CT_SLOTS]), S.ID)
        tets = tets.astype(np.int64)
        ek = np.unique(edge_keys(tets[:, _EDGES]))
        fk = np.unique(face_keys(tets[:, OUT]))
        return tets, nbr, ek, fk

    # ---------------------------------------------------------------- segments
    def _subsegments(self):
        """(seg id, position, a, b) arrays of every subsegment."""
        whole = np.ones(len(self.seg), bool)
        whole[list(self.split_segs)] = False
        w = np.flatnonzero(whole)
        sid, pos, a, b = [w], [np.zeros(len(w), np.int64)], [self.seg[w, 0]], [self.seg[w, 1]]
        for s in sorted(self.split_segs):
            ch = self.chains[s]
            k = len(ch) - 1
            v = np.array([x for _, x in ch], np.int64)
            sid.append(np.full(k, s, np.int64))
            pos.append(np.arange(k, dtype=np.int64))
            a.append(v[:-1])
            b.append(v[1:])
        return tuple(np.concatenate(x).astype(np.int64) for x in (sid, pos, a, b))

    def _split_point(self, s, i):
        """(t, x) of the split of subsegment i of segment s."""
        ch = self.chains[s]
        (ta, a), (tb, b) = ch[i], ch[i + 1]
        A = self.plc.points[self.seg[s, 0]]
        B = self.plc.points[self.seg[s, 1]]
        L = float(np.linalg.norm(B - A))
        ia, ib = a < self.n, b < self.n
        if ia != ib:
            d = (tb - ta) * L
            k = 2.0 ** np.floor(np.log2(2.0 * d / 3.0))
            if ia:
                t = ta + k / L
                return t, A + t * (B - A)
            t = tb - k / L
            return t, B + (1.0 - t) * (A - B)
        t = 0.5 * (ta + tb)
        return t, A + t * (B - A)

    def _plan_splits(self, wanted, plan):
        """wanted: iterable of (s, i); plan: dict (s, i) -> (t, x)."""
        for s, i in wanted:
            if (s, i) not in plan:
                plan[(s, i)] = self._split_point(s, i)

    def _apply_splits(self, plan):
        if not plan:
            return 0
        keys = sorted(plan)
        X = np.array([plan[k][1] for k in keys])
        before = self.n_ids
        ids = self._add(X)
        self.steiner_kind += [0] * len(keys)
        if not np.any(ids >= before):
            return 0     # every split point exists already: no progress
        # insert into the chains from the back so positions stay valid
        for (s, i), v in sorted(zip(keys, ids.tolist()), reverse=True):
            self.chains[s].insert(i + 1, (plan[(s, i)][0], int(v)))
            self.split_segs.add(s)
            for f in self.seg_facets[s]:
                self.dirty[f] = True
                self.version[f] += 1
        return len(keys)

    # ---------------------------------------------------------------- facets
    def _facet_ids(self, f):
        """All ids on facet f and its subsegments (local list of keys of subsegments,
        and which of them bound the region)."""
        vs = [self.facet_verts[f]]
        sub, bnd = [], []
        for s in self.facet_segs[f]:
            ch = self.chains[s]
            if len(ch) > 2:
                vs.append(np.array([v for _, v in ch[1:-1]], np.int64))
            isb = (f, s) in self.boundary
            for i in range(len(ch) - 1):
                sub.append((ch[i][1], ch[i + 1][1]))
                bnd.append(isb)
        if self.facet_points[f]:
            vs.append(np.array(self.facet_points[f], np.int64))
        return (np.unique(np.concatenate(vs)), np.array(sub, np.int64).reshape(-1, 2),
                np.array(bnd, bool))

    def _uv(self, X, f):
        k = int(self.plc.axes[f])
        return X[:, [(k + 1) % 3, (k + 2) % 3]]

    def _region_contains(self, f, Q2, P):
        T = self.plc.triangles[self.tri_of_facet[f]]
        U = self._uv(self.plc.points, f)
        return _in_triangles(Q2, U[T[:, 0]], U[T[:, 1]], U[T[:, 2]])

    def _facet_faces(self, f, V, sub, bnd, faces_by_min, P):
        """The mesh faces on facet f (rows of sorted ids) and whether they cover it."""
        starts, ends, F = faces_by_min
        idx = [np.arange(starts[v], ends[v]) for v in V.tolist() if v < len(starts)]
        if not idx:
            return np.zeros((0, 3), np.int64), False
        cand = F[np.concatenate(idx)]
        ok = np.isin(cand[:, 1], V) & np.isin(cand[:, 2], V)
        cand = cand[ok]
        if len(cand):
            cen = (P[cand[:, 0]] + P[cand[:, 1]] + P[cand[:, 2]]) / 3.0
            cand = cand[self._region_contains(f, self._uv(cen, f), P)]
        every = cand
        if len(cand):
            cand = self._top_layer(f, cand, V, P)
        bk = np.unique(edge_keys(sub[bnd])) if bnd.any() else np.zeros(0, np.int64)
        covered = _edge_cover(cand, bk)
        if not covered and len(every) > len(cand):
            # several layers (flat tetrahedra): one of them may still tile the facet
            G = self._front_tiling(f, every, V, P)
            if G is not None:
                return G, True
        return cand, covered

    def _front_tiling(self, f, G, V, P):
        """A subset of the faces G (rows of ids, all on facet f) that tiles the facet,
        found by an advancing front from its boundary subsegments, or None.

        A facet planar only within rounding can carry stacks of flat tetrahedra between
        several triangulations of (parts of) itself; over a non-convex facet a stack
        spans its convex hull, so that no single layer (``_top_layer``) follows its
        boundary.  The front starts with the boundary subsegments, oriented with the
        facet's region on their left (in the facet's frame), and closes a front edge
        (a, b) at a time with a face of G on its left (a, b, c counter-clockwise) whose
        other edges are front edges to close or new edges (not boundary subsegments,
        not used yet) and which overlaps no face behind the front (``_front_free``);
        among several, faces on an envelope of the stack (not between two flat
        tetrahedra) first, then the one whose c sees ab under the largest angle (no
        other candidate's third vertex lies inside it).  Accepted when the front
        closes, every id of V is a vertex of the tiling and the faces' areas sum to the
        facet's (1e-9 relative): the faces, each counter-clockwise, then form an
        edge-manifold with the facet's boundary, covering it once."""
        if len(G) == 0:
            return None
        U = self._uv(P, f)
        A, B, C = U[G[:, 0]], U[G[:, 1]], U[G[:, 2]]
        ar = (B[:, 0] - A[:, 0]) * (C[:, 1] - A[:, 1]) - (B[:, 1] - A[:, 1]) * (C[:, 0] - A[:, 0])
        G = np.where((ar < 0.0)[:, None], G[:, [0, 2, 1]], G)   # counter-clockwise
        G = G[ar != 0.0]
        # boundary subsegments with the region on their left: a chain runs from its
        # segment's first end to its second, and the region lies on the side of the
        # third vertex of the facet's PLC triangle on the segment
        third = {}
        for x, y, z in self.plc.triangles[self.tri_of_facet[f]].tolist():
            for u, v, w in ((x, y, z), (y, z, x), (z, x, y)):
                third[(min(u, v), max(u, v))] = w
        Up = self._uv(self.plc.points, f)
        out = []
        for s in self.facet_segs[f]:
            if (f, s) not in self.boundary:
                continue
            sa, sb = int(self.seg[s, 0]), int(self.seg[s, 1])
            w = third[(min(sa, sb), max(sa, sb))]
            d, e = Up[sb] - Up[sa], Up[w] - Up[sa]
            lft = d[0] * e[1] - d[1] * e[0] > 0.0
            ch = [v for _, v in self.chains[s]]
            for u, v in zip(ch[:-1], ch[1:]):
                out.append((u, v) if lft else (v, u))
        bsub = np.array(out, np.int64).reshape(-1, 2)
        if len(bsub) == 0:
            return None
        Gl = G.tolist()
        # faces between two flat tetrahedra (inside a stack) come last
        TKs, TKo, tets = self.tet_faces
        k = face_keys(G)
        i = np.searchsorted(TKs, k)
        j = np.minimum(i + 1, len(TKs) - 1)
        t1, k1 = TKo[i] >> 2, TKo[i] & 3
        t2, k2 = TKo[j] >> 2, TKo[j] & 3
        inner = np.isin(tets[t1, k1], V) & (TKs[j] == k) & np.isin(tets[t2, k2], V)
        by_edge = {}
        for i, (x, y, z) in enumerate(Gl):
            for u, v, w in ((x, y, z), (y, z, x), (z, x, y)):
                by_edge.setdefault((u, v), []).append((i, w))
        bset = {(min(u, v), max(u, v)) for u, v in bsub.tolist()}
        used = set()
        front = [tuple(e) for e in bsub.tolist()]
        open_ = set(front)
        chosen = []
        head = 0
        while head < len(front):
            e = front[head]
            head += 1
            if e not in open_:
                continue
            x, y = e
            best, best_cos = -1, (2, 2.0)
            for i, z in by_edge.get(e, ()):
                ok = True
                for u, v in ((y, z), (z, x)):
                    if (u, v) in open_:
                        continue
                    k = (min(u, v), max(u, v))
                    if k in bset or k in used or (v, u) in open_:
                        ok = False
                        break
                if not ok or not self._front_free(U, x, y, z, open_):
                    continue
                p, q = U[x] - U[z], U[y] - U[z]
                cs = (int(inner[i]), float(p @ q) / float(np.sqrt((p @ p) * (q @ q))))
                if cs < best_cos:
                    best, best_cos = i, cs
            if best < 0:
                return None
            x, y, z = Gl[best]
            chosen.append(best)
            for u, v in ((x, y), (y, z), (z, x)):
                used.add((min(u, v), max(u, v)))
                if (u, v) in open_:
                    open_.discard((u, v))
                else:
                    open_.add((v, u))
                    front.append((v, u))
        if open_:
            return None
        T = np.sort(G[chosen], axis=1)
        if not np.all(np.isin(V, T)):
            return None
        TT = self.plc.triangles[self.tri_of_facet[f]]
        if abs(_area2(U, T).sum() - _area2(Up, TT).sum()) > 1e-9 * _area2(Up, TT).sum():
            return None
        if not _edge_cover(T, np.unique(edge_keys(bsub))):
            return None
        return T

    @staticmethod
    def _front_free(U, x, y, z, open_):
        """The triangle (x, y, z) (counter-clockwise in U, on the left of the front edge
        (x, y)) overlaps no face behind the front: no front vertex strictly inside it
        and none of its edges crosses a front edge."""
        E = np.array(list(open_), np.int64)
        A, B = U[E[:, 0]], U[E[:, 1]]

        def orient(p, q, R):
            return (q[0] - p[0]) * (R[:, 1] - p[1]) - (q[1] - p[1]) * (R[:, 0] - p[0])
        X, Y, Z = U[x], U[y], U[z]
        W = np.concatenate([A, B])
        if np.any((orient(X, Y, W) > 0) & (orient(Y, Z, W) > 0) & (orient(Z, X, W) > 0)):
            return False
        for p, q in ((Y, Z), (Z, X)):
            s1, s2 = orient(p, q, A), orient(p, q, B)
            s3 = (B[:, 0] - A[:, 0]) * (p[1] - A[:, 1]) - (B[:, 1] - A[:, 1]) * (p[0] - A[:, 0])
            s4 = (B[:, 0] - A[:, 0]) * (q[1] - A[:, 1]) - (B[:, 1] - A[:, 1]) * (q[0] - A[:, 0])
            if np.any((s1 * s2 < 0) & (s3 * s4 < 0)):
                return False
        return True

    def _top_layer(self, f, G, V, P):
        """The faces of G not below a flat tetrahedron of facet f (one whose four
        vertices are on f: a facet planar only within rounding can carry them, between
        two triangulations of itself); G itself when there is none."""
        TKs, TKo, tets = self.tet_faces
        k = face_keys(G)
        i = np.searchsorted(TKs, k)
        j = np.minimum(i + 1, len(TKs) - 1)
        two = TKs[j] == k
        t1, k1 = TKo[i] >> 2, TKo[i] & 3
        t2, k2 = TKo[j] >> 2, TKo[j] & 3
        flat1 = np.isin(tets[t1, k1], V)
        flat2 = two & np.isin(tets[t2, k2], V)
        if not (flat1.any() or flat2.any()):
            return G
        self.flat_facets.add(f)
        F1 = tets[t1[:, None], OUT[k1]]
        n1 = np.cross(P[F1[:, 1]] - P[F1[:, 0]], P[F1[:, 2]] - P[F1[:, 0]])
        above1 = n1 @ self.plc.normals[f] < 0.0       # t1 lies on the normal's side
        flat_above = np.where(above1, flat1, flat2)
        return G[~flat_above]

    def _plan_facet(self, f, V, sub, G, fk, P, splits, points, plan=True):
        """Facet f is not covered by a layer of mesh faces.  Returns its constrained
        Delaunay triangles (in its frame) if they are all mesh faces (then they are its
        subfaces: this accepts a facet planar only within rounding whose flat
        tetrahedra hide every layer); else None, with (when `plan`) the circumcentres
        of the missing ones, or the subsegment splits they encroach on, added to
        `points` / `splits`."""
        triangulate = self.cdt
        loc = {v: i for i, v in enumerate(V.tolist())}
        U = self._uv(P[V], f)
        segs = np.array([[loc[a], loc[b]] for a, b in sub.tolist()], np.int64)
        try:
            m = triangulate(U, segments=segs)
            T = np.asarray(m.triangles, np.int64)
        except Exception:
            T = np.zeros((0, 3), np.int64)
        if len(T) == 0:
            return None
        T = T[np.all(T < len(V), axis=1)]
        cen2 = (U[T[:, 0]] + U[T[:, 1]] + U[T[:, 2]]) / 3.0
        inr = self._region_contains(f, cen2, P)
        T, cen2 = T[inr], cen2[inr]
        Tg = V[T]
        keep = ~_member(fk, face_keys(Tg))
        if len(Tg) and not keep.any():
            return np.sort(Tg, axis=1)
        if not plan:
            return None
        if len(G) and keep.any() and f not in self.flat_facets:
            GU = [self._uv(P[G[:, j]], f) for j in range(3)]
            out = keep.copy()
            out[keep] = ~_in_triangles(cen2[keep], *GU, strict=True)
            if out.any():
                keep = out
            # else the uncovered part of f is no CDT triangle (the mesh's faces on f
            # are another triangulation): every missing CDT triangle is split
        Tg = Tg[keep]
        if len(Tg) == 0:
            return None
        C = circumcentres(P[Tg[:, 0]], P[Tg[:, 1]], P[Tg[:, 2]])
        flat = self.plc.flat[f]
        if np.isfinite(flat):
            C[:, int(self.plc.axes[f])] = flat
        # encroachment of the facet's subsegments (closed diametral balls)
        SA, SB = P[sub[:, 0]], P[sub[:, 1]]
        sub_pos = self._sub_index(f)
        for c, tri in zip(C, Tg):
            d = ((c[None, :] - SA) * (c[None, :] - SB)).sum(1)
            enc = np.flatnonzero(d <= 0.0)
            if len(enc):
                for j in enc.tolist():
                    splits.add(sub_pos[j])
            elif self._region_contains(f, self._uv(c[None, :], f), P)[0]:
                points.append((f, c))
            else:
                points.append((f, P[tri].mean(axis=0)))
        return None

    def _sub_index(self, f):
        out = []
        for s in self.facet_segs[f]:
            for i in range(len(self.chains[s]) - 1):
                out.append((s, i))
        return out

    # ---------------------------------------------------------------- rounds
    def run(self):
        """Rounds until every segment and facet is recovered, or the budget ends."""
        plc = self.plc
        nf = plc.n_facets
        tri_keys = face_keys(plc.triangles)
        while True:
            tets, nbr, ek, fk = self._mesh()
            self.rounds += 1
            if self.rounds > MAX_ROUNDS:
                self._fail_missing(f"round limit of {MAX_ROUNDS} reached", [], None, tets,
                                   nbr, fk)
                return tets, nbr
            sid, pos, a, b = self._subsegments()
            miss = ~_member(ek, edge_keys(np.column_stack([a, b])))
            if miss.any():
                if self.keep:
                    self._fail_missing("surface='keep': the Delaunay tetrahedralization of "
                                       "the vertices does not conform", sid[miss], None,
                                       tets, nbr, fk)
                    return tets, nbr
                plan = {}
                self._plan_splits(zip(sid[miss].tolist(), pos[miss].tolist()), plan)
                if not self._budget(len(plan), tets, nbr, fk, sid[miss]):
                    return tets, nbr
                if not self._apply_splits(plan):
                    self._fail_missing("segment recovery made no progress (split points "
                                       "round to existing vertices)", sid[miss], None,
                                       tets, nbr, fk)
                    return tets, nbr
                continue
            # facets
            P = self.points()
            have = _member(fk, tri_keys)
            ok_tri = np.bincount(plc.triangle_facets, weights=~have, minlength=nf) == 0
            todo = np.flatnonzero(~(ok_tri & ~self.dirty))
            F = np.sort(tets[:, OUT].reshape(-1, 3), axis=1)
            F = F[np.unique(face_keys(F), return_index=True)[1]]
            o = np.argsort(F[:, 0], kind="stable")
            F = F[o]
            nid = self.n_ids
            starts = np.searchsorted(F[:, 0], np.arange(nid))
            ends = np.searchsorted(F[:, 0], np.arange(nid), side="right")
            by_min = (starts, ends, F)
            TK = face_keys(tets[:, OUT])
            TKo = np.argsort(TK, kind="stable")
            self.tet_faces = (TK[TKo], TKo, tets)
            sub_faces = {}
            for f in np.flatnonzero(ok_tri & ~self.dirty).tolist():
                sub_faces[f] = plc.triangles[self.tri_of_facet[f]].astype(np.int64)
            splits, points, uncovered = set(), [], []
            # facets covered in an earlier round, with the same points, whose faces are
            # all still in the mesh, are still covered
            same = [f for f in todo.tolist()
                    if f in self.cache and self.cache[f][0] == self.version[f]]
            if same:
                keys = [face_keys(self.cache[f][1]) for f in same]
                lens = np.array([len(k) for k in keys])
                hit = _member(fk, np.concatenate(keys))
                okf = np.add.reduceat(hit.astype(np.int64), np.r_[0, np.cumsum(lens)[:-1]]) == lens
                for f, ok in zip(same, okf.tolist()):
                    if ok:
                        sub_faces[f] = self.cache[f][1]
            for f in todo.tolist():
                if f in sub_faces:
                    continue
                V, sub, bnd = self._facet_ids(f)
                G, covered = self._facet_faces(f, V, sub, bnd, by_min, P)
                sub_faces[f] = G
                if covered:
                    self.cache[f] = (self.version[f], G)
                    continue
                cdt = self._plan_facet(f, V, sub, G, fk, P, splits, points,
                                       plan=not self.keep)
                if cdt is not None:
                    sub_faces[f] = cdt
                    self.cache[f] = (self.version[f], cdt)
                    continue
                uncovered.append(f)
            if not uncovered:
                self.subfaces = sub_faces
                X = [] if self.keep else self._internal_flat_points(P, tets, nbr)
                if not len(X) or self.n_ids - self.n + len(X) > self.max_steiner:
                    return tets, nbr      # conforms (flat tetrahedra left are reported)
                self.carved = None
                self._add(np.asarray(X))
                self.steiner_kind += [2] * len(X)
                self.interior_rounds += 1
                continue
            if self.keep:
                self._fail_missing("surface='keep': the Delaunay tetrahedralization of the "
                                   "vertices does not conform", [], uncovered, tets, nbr, fk,
                                   sub_faces)
                return tets, nbr
            if splits:
                plan = {}
                self._plan_splits(sorted(splits), plan)
                if not self._budget(len(plan), tets, nbr, fk, [], uncovered, sub_faces):
                    return tets, nbr
                if not self._apply_splits(plan):
                    self._fail_missing("facet recovery made no progress (split points round "
                                       "to existing vertices)", [], uncovered, tets, nbr, fk,
                                       sub_faces)
                    return tets, nbr
                continue
            if not points:
                self._fail_missing("no point found to recover the facets", [], uncovered,
                                   tets, nbr, fk, sub_faces)
                return tets, nbr
            # one point per position: circumcentres of cocircular triangles coincide up
            # to rounding, and points a few units in the last place apart would make
            # flat tetrahedra (merged within self.tol; one that close to a vertex of
            # its facet is dropped)
            X, fs, first, rep = self._merge_points(points, P)
            if not self._budget(len(first), tets, nbr, fk, [], uncovered, sub_faces):
                return tets, nbr
            before = self.n_ids
            ids = self._add(X[first]) if len(first) else np.zeros(0, np.int64)
            self.steiner_kind += [1] * len(first)
            id_of = dict(zip(first.tolist(), ids.tolist()))
            new = int(np.sum(ids >= before))
            for j, r in enumerate(rep.tolist()):
                if r < 0:
                    continue
                f, v = fs[j], id_of[r]
                if v not in self.facet_points[f] and v not in set(self.facet_verts[f].tolist()):
                    self.facet_points[f].append(int(v))
                self.dirty[f] = True
                self.version[f] += 1
            if new == 0:
                self._fail_missing("facet recovery made no progress (the points it chose "
                                   "exist already)", [], uncovered, tets, nbr, fk, sub_faces)
                return tets, nbr

    def _internal_flat_points(self, P, tets, nbr):
        """Interior Steiner points that break the flat tetrahedra left inside the domain.

        carve_flat takes out the flat tetrahedra on boundary facets.  One on an internal
        facet (the domain on both sides) cannot go: the regions would see two
        triangulations of the facet.  Four points coplanar in exact geometry inside the
        domain (a diagonal rectangle of a rotated box) give one too: q < FLAT_Q.  A
        point x off its plane on the side of its circumcentre, at a quarter of its
        longest edge from its centroid (or closer, down to 1 %, until x is inside the
        domain), lies in its huge circumsphere, so inserting x removes it.  Nothing is
        done when a flat tetrahedron with a face on a facet is left (two coplanar facets
        sharing an edge, the planar quadrilaterals of a triangulated torus: the facets
        need both triangles): points would not make the mesh free of them (measured on
        the 24,000-facet torus: 31 points, 5,545 of 5,696 left, recovery 2.8 times
        slower); carve_flat counts them ("other").  At most
        MAX_INTERIOR_ROUNDS rounds; returns the points (list of (3,) arrays)."""
        if self.interior_rounds >= MAX_INTERIOR_ROUNDS:
            return []
        self.carved = carved = carve_flat(self, P, tets, nbr)
        label, face_facet, _, rep = carved
        inside = np.flatnonzero(label != -1)
        flat = inside[_q(P, tets[inside]) < FLAT_Q]
        internal = [t for t, _ in rep["internal_tets"]]
        on_facet = np.any(face_facet[flat] >= 0, axis=1) & ~np.isin(flat, internal)
        if on_facet.any():
            return []
        bad = set(flat.tolist()) | set(internal)
        # every tetrahedron's trial points in order (located in one call), then the
        # first of each that lies inside the domain
        trials = []
        for t in sorted(bad):
            X = P[tets[t]]
            c = X.mean(axis=0)
            cc, r2 = _circumsphere(X)
            F = X[OUT]
            nf = np.cross(F[:, 1] - F[:, 0], F[:, 2] - F[:, 0])
            nrm = nf[np.argmax((nf * nf).sum(1))]
            nrm = nrm / np.linalg.norm(nrm)
            side = 1.0 if (cc - c) @ nrm >= 0.0 else -1.0
            L = float(np.sqrt(max(((X[i] - X[j]) ** 2).sum() for i in range(4)
                                  for j in range(i))))
            xs = []
            for d in (0.25, 0.1, 0.03, 0.01):
                x = c + side * d * L * nrm
                if ((x - cc) ** 2).sum() >= r2 * (1.0 - 1e-9):
                    continue
                xs.append(x)
            trials.append(xs)
        flat_x = [x for xs in trials for x in xs]
        u = locate_points(P, tets, np.array(flat_x).reshape(-1, 3)).tolist()
        out = []
        i = 0
        for xs in trials:
            for j, x in enumerate(xs):
                if u[i + j] >= 0 and label[u[i + j]] != -1:
                    out.append(x)
                    break
            i += len(xs)
        if out:
            out = list(np.unique(np.array(out), axis=0))
        return out

    def _merge_points(self, points, P):
        """points: [(facet, x)].  Returns X (m, 3), their facets, the indices of the
        points to insert (in order) and for each point the index of the one that stands
        for it (-1: dropped, within self.tol of a vertex already on its facet)."""
        X = np.array([c for _, c in points], np.float64)
        fs = [int(f) for f, _ in points]
        rep = np.arange(len(X))
        tol2 = self.tol * self.tol
        for f in sorted(set(fs)):
            idx = [j for j in range(len(X)) if fs[j] == f]
            V = self._facet_ids(f)[0]
            Q = P[V]
            for j in idx:
                if len(Q) and np.min(((Q - X[j]) ** 2).sum(1)) <= tol2:
                    rep[j] = -1
            kept = []
            for j in idx:
                if rep[j] < 0:
                    continue
                for i in kept:
                    if ((X[i] - X[j]) ** 2).sum() <= tol2:
                        rep[j] = i
                        break
                else:
                    kept.append(j)
        # the same position on several facets: one point
        own = np.flatnonzero(rep == np.arange(len(X)))
        if len(own):
            _, fi, inv = np.unique(X[own], axis=0, return_index=True, return_inverse=True)
            to = own[fi][inv.reshape(-1)]
            m = np.full(len(X), -1, np.int64)
            m[own] = to
            rep = np.where(rep >= 0, m[np.maximum(rep, 0)], -1)
        first = np.unique(rep[rep >= 0])
        return X, fs, first, rep

    def _budget(self, m, tets, nbr, fk, segs, facets=(), sub_faces=None):
        if self.n_ids - self.n + m <= self.max_steiner:
            return True
        self._fail_missing(f"Steiner point budget of {self.max_steiner} points exhausted",
                           segs, facets, tets, nbr, fk, sub_faces)
        return False

    def _fail_missing(self, reason, segs, facets, tets, nbr, fk, sub_faces=None):
        self.reason = reason
        segs = sorted(set(int(s) for s in segs))
        self.missing_segments = [tuple(int(x) for x in self.seg[s]) for s in segs]
        if facets is None or (len(segs) and not len(facets)):
            facets = sorted({f for s in segs for f in self.seg_facets[s]})
        self.missing_facets = sorted(int(f) for f in facets)
        # subfaces known so far: every facet's mesh faces (best effort, for carving)
        if sub_faces is None:
            sub_faces = {}
        P = self.points()
        F = np.sort(tets[:, OUT].reshape(-1, 3), axis=1)
        F = F[np.unique(face_keys(F), return_index=True)[1]]
        o = np.argsort(F[:, 0], kind="stable")
        F = F[o]
        starts = np.searchsorted(F[:, 0], np.arange(self.n_ids))
        ends = np.searchsorted(F[:, 0], np.arange(self.n_ids), side="right")
        TK = face_keys(tets[:, OUT])
        TKo = np.argsort(TK, kind="stable")
        self.tet_faces = (TK[TKo], TKo, tets)
        for f in range(self.plc.n_facets):
            if f not in sub_faces:
                V, sub, bnd = self._facet_ids(f)
                sub_faces[f] = self._facet_faces(f, V, sub, bnd, (starts, ends, F), P)[0]
        self.subfaces = sub_faces


def carve(plc, P, tets, nbr, subfaces):
    """Labels of the tetrahedra: -1 removed (exterior or hole), else the region index
    (row of plc.regions) or -2 (in no region); the subface of each tet face (facet
    index, -1 none; int32 (t, 4))."""
    t = len(tets)
    fid_keys, fid = [], []
    for f, G in subfaces.items():
        if len(G):
            fid_keys.append(face_keys(G))
            fid.append(np.full(len(G), f, np.int32))
    if fid_keys:
        K = np.concatenate(fid_keys)
        Fi = np.concatenate(fid)
        o = np.argsort(K, kind="stable")
        K, Fi = K[o], Fi[o]
    else:
        K = np.zeros(0, np.int64)
        Fi = np.zeros(0, np.int32)
    # the keys of the tetrahedra's faces (face_keys without its copies: a fresh (4t, 3)
    # int64 array sorted in place, then packed into its first column)
    F = np.asarray(tets, np.int64)[:, OUT].reshape(-1, 3)
    F.sort(axis=1)
    tk = F[:, 0]
    tk <<= 42
    tk |= F[:, 1] << 21
    tk |= F[:, 2]
    tk = tk.copy()
    del F
    face_facet = np.full(len(tk), -1, np.int32)
    if len(K):
        i = np.minimum(np.searchsorted(K, tk), len(K) - 1)
        hit = K[i] == tk
        face_facet[hit] = Fi[i[hit]]
        del i, hit
    del tk
    face_facet = face_facet.reshape(t, 4)
    return label_tets(plc, P, tets, nbr, face_facet), face_facet


def label_tets(plc, P, tets, nbr, face_facet):
    """carve's labels from the facet of each tet face (face_facet (t, 4), -1 none): the
    tetrahedra reached from the hull, or from a hole seed, without crossing a facet face
    are removed (-1), those reached from a region seed get its index, the rest -2."""
    t = len(tets)
    blocked = face_facet >= 0
    nbr = np.asarray(nbr, np.int64)
    label = np.full(t, -1, np.int64)
    stack = np.zeros(t + 1, np.int64)
    REMOVED = 1 << 40   # temporary label of removed tets
    ext = np.flatnonzero(np.any((nbr < 0) & ~blocked, axis=1))
    flood(nbr, blocked, label, ext, REMOVED, stack)
    if len(plc.holes):
        seeds = locate_points(P, tets, plc.holes)
        flood(nbr, blocked, label, seeds, REMOVED, stack)
    if len(plc.regions):
        seeds = locate_points(P, tets, plc.regions[:, :3])
        for r, s in enumerate(seeds.tolist()):
            flood(nbr, blocked, label, np.array([s], np.int64), r, stack)
    label[label == -1] = -2
    label[label == REMOVED] = -1
    return label


# --------------------------------------------------------------------------- flat tets
def _decode_faces(K):
    """Rows (a < b < c) of face keys."""
    K = np.asarray(K, np.int64)
    m = (np.int64(1) << 21) - 1
    return np.column_stack([K >> 42, (K >> 21) & m, K & m])


def vertex_facet_keys(con):
    """Sorted keys ``v * nf + f`` of every (id v, facet f) with v on f: the facet's PLC
    vertices (its rings), the split points of its segments, its own Steiner points."""
    plc = con.plc
    nf = plc.n_facets
    ro = np.asarray(plc.ring_offsets, np.int64)
    fr = np.asarray(plc.facet_rings, np.int64)
    ring_of = np.repeat(np.arange(len(ro) - 1), np.diff(ro))
    facet_of_ring = np.repeat(np.arange(nf), np.diff(fr))
    parts = [np.asarray(plc.ring_vertices, np.int64) * nf + facet_of_ring[ring_of]]
    for s in sorted(con.split_segs):
        ids = np.array([v for _, v in con.chains[s][1:-1]], np.int64)
        for f in set(con.seg_facets[s]):
            parts.append(ids * nf + f)
    for f, pts in enumerate(con.facet_points):
        if pts:
            parts.append(np.array(pts, np.int64) * nf + f)
    return np.unique(np.concatenate(parts))


def flat_tets(K, nf, tets, which):
    """(tet, facet) pairs among the tetrahedra `which` (indices) whose four vertices are
    all on one facet (K: vertex_facet_keys); a tetrahedron on several (coplanar)
    facets appears once per facet."""
    which = np.asarray(which, np.int64)
    if len(which) == 0 or len(K) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    v0 = tets[which, 0].astype(np.int64)
    lo = np.searchsorted(K, v0 * nf)
    hi = np.searchsorted(K, (v0 + 1) * nf)
    cnt = hi - lo
    rep = np.repeat(np.arange(len(which)), cnt)
    pos = np.repeat(lo - np.cumsum(cnt) + cnt, cnt) + np.arange(int(cnt.sum()))
    f = K[pos] - v0[rep] * nf
    t = which[rep]
    ok = np.ones(len(t), bool)
    for j in (1, 2, 3):
        ok &= _member(K, tets[t, j].astype(np.int64) * nf + f)
    return t[ok], f[ok]


def _q(P, T):
    """The paper's q = 6 sqrt(2) V / L_max^3 of the tetrahedra T (m, 4), floating point
    (lepp.quality's measure; the tet layer does not import it)."""
    X = P[np.asarray(T, np.int64)]
    V = np.abs(np.einsum("ij,ij->i", np.cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]),
                         X[:, 3] - X[:, 0])) / 6.0
    L2 = np.max(np.stack([((X[:, i] - X[:, j]) ** 2).sum(1) for i, j in _EDGES.tolist()]),
                axis=0)
    return 6.0 * np.sqrt(2.0) * V / np.maximum(L2, 1e-300) ** 1.5


def _circumsphere(X):
    """Centre and squared radius of the sphere through the four points X (4, 3)."""
    A = 2.0 * (X[1:] - X[0])
    b = (X[1:] ** 2).sum(1) - (X[0] ** 2).sum()
    try:
        c = np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        return X.mean(axis=0), np.inf
    return c, float(((c - X[0]) ** 2).sum())


def _area2(U, F):
    """Twice the unsigned areas of the 2D triangles F (rows of indices into U)."""
    a, b, c = U[F[:, 0]], U[F[:, 1]], U[F[:, 2]]
    return np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) -
                  (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def carve_flat(con, P, tets, nbr, max_passes=64):
    """carve(), then take out of the domain every tetrahedron whose four vertices lie on
    one facet F (zero volume in exact geometry: between two triangulations of a piece
    of F, which a facet planar only within rounding can carry; it is positive in the
    computed coordinates, so the Delaunay tetrahedralization keeps it).

    Such a tetrahedron t inside the domain, with faces marked as F's subfaces and only
    removed tetrahedra (or the hull) across them, is the boundary's business: its faces
    on F are two triangulations of the same planar piece (of equal area)::

            above (removed)                      above (removed)
        ===a=========c===  F's subfaces       ---a---------c---
            \\  t   /         (marked)            \\  t   /       t removed
             \\    /                               \\    /
        ------b--d-------  t's other faces    ====b==d=======  now F's subfaces
            below (inside)                      below (inside)

    so its marked faces are unmarked and its other faces become F's subfaces (the area
    of F covered does not change), and the next carve floods it from outside.  A stack
    of them goes one per pass.  A flat tetrahedron with inside tetrahedra across its
    marked faces sits on an internal facet (the domain on both sides) and stays; one
    whose two triangulations do not cover the same area (in the facet's frame, to
    1e-9 relative) stays too.  Both are counted in the report.

    Returns label, face_facet (as carve), the subfaces after the swaps and a report
    {"removed", "internal", "kept", "other": tetrahedra left inside with q < FLAT_Q on
    no single facet, "passes", "internal_tets": [(tet, facet)]}.
    """
    plc = con.plc
    nf = plc.n_facets
    sub = {f: np.asarray(G, np.int64) for f, G in con.subfaces.items()}
    K = vertex_facet_keys(con)
    removed, status = set(), {}
    passes = 0
    label, face_facet = carve(plc, P, tets, nbr, sub)
    nbr = np.asarray(nbr, np.int64)
    while passes < max_passes:
        inside = np.flatnonzero(label != -1)
        T, Fa = flat_tets(K, nf, tets, inside)
        if len(T) == 0:
            break
        passes += 1
        keys = {}
        changed = False
        for t, f in zip(T.tolist(), Fa.tolist()):
            if t in removed:
                continue
            if f not in keys:
                keys[f] = set(face_keys(sub.get(f, np.zeros((0, 3), np.int64))).tolist())
            S = keys[f]
            fk = face_keys(tets[t][OUT]).tolist()
            marked = np.array([k in S for k in fk])
            if not marked.any():
                continue            # below another flat tetrahedron: a later pass
            across = nbr[t][marked]
            if np.any((across >= 0) & (label[np.maximum(across, 0)] != -1)):
                status[t] = ("internal", f)
                continue
            U = con._uv(P[tets[t]], f)
            A = _area2(U, OUT)
            if abs(A[marked].sum() - A[~marked].sum()) > 1e-9 * A.sum():
                status[t] = ("kept", f)
                continue
            S.symmetric_difference_update(fk)
            removed.add(t)
            changed = True
        if not changed:
            break
        for f, S in keys.items():
            sub[f] = _decode_faces(sorted(S)) if S else np.zeros((0, 3), np.int64)
        label, face_facet = carve(plc, P, tets, nbr, sub)
    T, Fa = flat_tets(K, nf, tets, np.flatnonzero(label != -1))
    left = {}
    for t, f in zip(T.tolist(), Fa.tolist()):
        left[t] = status.get(t, ("kept", f))
    internal = [(t, f) for t, (s, f) in sorted(left.items()) if s == "internal"]
    ins = np.flatnonzero(label != -1)
    other = int(np.sum(_q(P, tets[ins]) < FLAT_Q)) - len(left)
    rep = {"removed": len(removed), "internal": len(internal),
           "kept": len(left) - len(internal), "other": other, "passes": passes,
           "internal_tets": internal}
    return label, face_facet, sub, rep
