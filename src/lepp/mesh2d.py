"""lepp.triangulate: validate and clean the input, drive the 2D kernels, build the TriMesh.

The Python driver owns capacities; the kernels (lepp.tri) work in place on flat arrays
and return result codes.
"""
import numpy as np

from ._codes import (OK, CROSSING, FULL, SUPER, HULL, NONE, IN_TRIANGLE, ON_EDGE,
                     ON_VERTEX, OUTSIDE)
from .errors import InputError
from .trimesh import TriMesh
from .tri.mesh import new_state, grow
from .tri.delaunay import (init_bounding, insert_vertices, insertion_order, locate,
                           locate_scan, count_inverted)
from .tri.hull import convex_hull, hull_candidates
from .tri.crossings import (segment_crossings, vertices_on_segments, order_crossings,
                            find_vertices)
from .tri.recover import insert_segments
from .tri.carve import flood, edge_toward, outer_triangles, finish_carving, compact

# Private hook for the tests (tests/test_kernels.py): when set, every array and scratch
# buffer of the drivers starts at most this large, so that every FULL path (grow and
# resume) runs; the meshes must not change.
INITIAL_CAPACITY = None


def initial_capacity(n):
    """The initial capacity of a buffer that would normally get n entries."""
    return n if INITIAL_CAPACITY is None else max(1, min(int(n), int(INITIAL_CAPACITY)))


def internal_error(what, code):
    """The exception for a kernel outcome that cannot happen on a consistent mesh."""
    return RuntimeError(f"lepp internal error: {what} (kernel code {int(code)})")


_EXTERIOR = 1
_HOLE = 2
# Exactness range of the predicates: in-circle determinants multiply four coordinate
# differences, which must neither overflow nor underflow float64.
MAX_COORD = 1e60
MIN_EXTENT = 1e-60


# --------------------------------------------------------------------------- validation
def _as_points(vertices):
    try:
        xy = np.array(vertices, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"vertices must be an (n, 2) array of numbers: {exc}") from None
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise InputError(f"vertices must have shape (n, 2), got {xy.shape}")
    bad = np.flatnonzero(~np.isfinite(xy).all(axis=1))
    if bad.size:
        raise InputError(f"vertices {_few(bad)} are not finite (NaN or inf)", bad)
    if len(xy) < 3:
        raise InputError(f"need at least 3 distinct vertices, got {len(xy)} vertices")
    big = np.abs(xy).max()
    if big > MAX_COORD:
        raise InputError(f"coordinates up to {big:.3g} are too large to be meshed exactly "
                         f"(the exact predicates need |x| <= {MAX_COORD:g}); rescale the input")
    return xy


def _as_segments(segments, n):
    if segments is None:
        return np.zeros((0, 2), np.int64)
    try:
        raw = np.array(segments)
    except (TypeError, ValueError) as exc:
        raise InputError(f"segments must be an (s, 2) array of vertex indices: {exc}") from None
    if raw.size == 0:
        return np.zeros((0, 2), np.int64)
    if raw.ndim != 2 or raw.shape[1] != 2:
        raise InputError(f"segments must have shape (s, 2), got {raw.shape}")
    if not np.issubdtype(raw.dtype, np.integer):
        if not np.issubdtype(raw.dtype, np.number) or not np.all(np.isfinite(raw)) or \
                np.any(raw != np.round(raw)):
            raise InputError("segments must hold integer vertex indices")
    seg = raw.astype(np.int64)
    bad = np.flatnonzero(((seg < 0) | (seg >= n)).any(axis=1))
    if bad.size:
        raise InputError(f"segments {_few(bad)} refer to vertices outside 0..{n - 1}", bad)
    return seg


def _parse_holes(holes):
    """Split `holes` into seed points (h, 2) and rings (list of (k, 2) arrays)."""
    if holes is None:
        return np.zeros((0, 2)), []
    if isinstance(holes, np.ndarray) and holes.dtype != object and holes.ndim == 2:
        arr = holes.astype(np.float64)
        if arr.size == 0:
            return np.zeros((0, 2)), []
        if arr.shape[1] != 2:
            raise InputError(f"holes must be (h, 2) seed points, got shape {arr.shape}")
        bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
        if bad.size:
            raise InputError(f"holes {_few(bad)} are not finite", bad)
        return arr, []
    seeds, rings = [], []
    for i, h in enumerate(holes):
        try:
            a = np.array(h, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"hole {i} is neither a point (x, y) nor a ring of points") from None
        if not np.all(np.isfinite(a)):
            raise InputError(f"hole {i} is not finite", [i])
        if a.shape == (2,):
            seeds.append(a)
        elif a.ndim == 2 and a.shape[1] == 2 and a.shape[0] >= 3:
            if np.all(a[0] == a[-1]):
                a = a[:-1]
            rings.append(a)
        else:
            raise InputError(f"hole {i} has shape {a.shape}: give a seed point (x, y) or a "
                             "ring of at least 3 points")
    return (np.array(seeds).reshape(-1, 2), rings)


def _few(idx, k=8):
    idx = list(np.asarray(idx).ravel()[:k + 1])
    s = ", ".join(str(int(i)) for i in idx[:k])
    return s + (", ..." if len(idx) > k else "")


# --------------------------------------------------------------------------- cleaning
def _clean_segments(seg, seg_id, rep):
    seg = rep[seg]
    keep = seg[:, 0] != seg[:, 1]
    zero = seg_id[~keep]
    seg, seg_id = seg[keep], seg_id[keep]
    if len(seg):
        key = np.sort(seg, axis=1)
        _, first = np.unique(key, axis=0, return_index=True)
        first = np.sort(first)
        repeated = np.setdiff1d(np.arange(len(seg)), first)
        repeated_ids = seg_id[repeated]
        seg, seg_id = seg[first], seg_id[first]
    else:
        repeated_ids = np.zeros(0, np.int64)
    return seg, seg_id, zero, repeated_ids


def _dedup(seg, seg_id):
    """Drop repeated segments (either orientation), keeping the first of each."""
    key = np.sort(seg, axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    if len(first) == len(seg):
        return seg, seg_id
    first = np.sort(first)
    return seg[first], seg_id[first]


def _dedup_rows(seg, seg_id, rows):
    """Drop the repeats among seg[rows] (the rows that may repeat each other), keeping
    the first; returns (seg, seg_id, rows) with `rows` renumbered."""
    if len(rows) < 2:
        return seg, seg_id, rows
    key = np.sort(seg[rows], axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    if len(first) == len(rows):
        return seg, seg_id, rows
    keep = np.ones(len(seg), bool)
    keep[rows] = False
    keep[rows[first]] = True
    newi = np.cumsum(keep) - 1
    return seg[keep], seg_id[keep], newi[rows[np.sort(first)]]


def _replace_rows(seg, seg_id, rows, chains):
    """Replace each segment seg[rows[k]] by the pieces of the vertex chain chains[k]
    (which runs from its first endpoint to its second; repeats dropped), in place so
    that the segment order is kept.  Returns (seg, seg_id, off): old row r became the
    new rows off[r]:off[r + 1]."""
    cnt = np.ones(len(seg), np.int64)
    pieces = []
    for r, chain in zip(rows, chains):
        pc = [(u, w) for u, w in zip(chain[:-1], chain[1:]) if u != w]
        cnt[r] = len(pc)
        pieces.append(pc)
    off = np.zeros(len(seg) + 1, np.int64)
    np.cumsum(cnt, out=off[1:])
    out = np.empty((int(off[-1]), 2), np.int64)
    out_id = np.empty(int(off[-1]), np.int64)
    plain = np.ones(len(seg), bool)
    plain[rows] = False
    out[off[:-1][plain]] = seg[plain]
    out_id[off[:-1][plain]] = seg_id[plain]
    for r, pc in zip(rows, pieces):
        if pc:
            out[off[r]:off[r + 1]] = pc
            out_id[off[r]:off[r + 1]] = seg_id[r]
    return out, out_id, off


def _new_rows(off, rows):
    """The new rows of the old rows `rows` after _replace_rows (sorted)."""
    rows = np.sort(rows)
    start = off[rows]
    length = off[rows + 1] - start
    before = np.cumsum(length) - length
    return np.repeat(start - before, length) + np.arange(int(length.sum()), dtype=np.int64)


class _Engine:
    """The engine arrays while the triangulation is unconstrained (vertices still come)."""

    def __init__(self, P, V, TW, C, VE, ALIVE, dup, n_tri):
        self.P, self.V, self.TW, self.C, self.VE, self.ALIVE = P, V, TW, C, VE, ALIVE
        self.dup, self.n_tri = dup, n_tri

    def add_vertices(self, pts):
        """Insert new vertices (none coincides with a vertex of the mesh)."""
        k = len(pts)
        n_v = len(self.P)
        extra_t = 2 * k + 8
        self.grow_triangles(initial_capacity(self.n_tri + extra_t))
        self.VE = grow(self.VE, n_v + k, -1)
        self.P = grow(self.P, n_v + k, 0.0)
        self.P[n_v:] = pts
        self.dup = grow(self.dup, n_v + k, -1)
        new_ids = np.arange(n_v, n_v + k, dtype=np.int32)
        self.insert(new_ids, 0)
        if np.any(self.dup[n_v:] >= 0):
            raise RuntimeError("lepp internal error: a crossing vertex duplicates a vertex")

    def grow_triangles(self, need):
        """Room for at least `need` triangle slots."""
        if need > len(self.ALIVE):
            cap = max(need, 2 * len(self.ALIVE))
            self.V = grow(self.V, 3 * cap, -1)
            self.TW = grow(self.TW, 3 * cap, -1)
            self.C = grow(self.C, 3 * cap, 0)
            self.ALIVE = grow(self.ALIVE, cap, 0)

    def insert(self, ids, start):
        """Insert the vertices `ids` (walks from half-edge `start`), growing the triangle
        arrays and resuming where insert_vertices stopped."""
        i = 0
        while True:
            self.n_tri, code, i, start = insert_vertices(self.P, self.V, self.TW, self.C,
                                                         self.VE, self.ALIVE, ids, self.dup,
                                                         self.n_tri, start, i)
            if code == OK:
                return
            if code != FULL:
                raise internal_error("vertex insertion failed", code)
            self.grow_triangles(self.n_tri + 2 + (len(ids) - i) * 2)


def _split_on_vertices(seg, seg_id, rows, eng):
    """Split the segments seg[rows] at the vertices lying exactly on their interiors.

    Collinear overlapping segments among them so become repeats of the same pieces
    (dropped: an overlap is bounded by endpoints, which lie on the other segment), and a
    segment that is then cut at a rounded crossing keeps the vertices on it in its chain.
    Returns (seg, seg_id, the rows of the pieces of seg[rows], whether anything changed).
    """
    code, count, flat = vertices_on_segments(eng.P, eng.V, eng.TW, eng.VE, seg, rows, SUPER)
    if code != OK:
        raise internal_error("walk along a segment failed", code)
    if not np.any(count > 0):
        return seg, seg_id, rows, False
    off = np.zeros(len(count) + 1, np.int64)
    np.cumsum(count, out=off[1:])
    cut = np.flatnonzero(count > 0)
    chains = [[int(seg[rows[k], 0])] + flat[off[k]:off[k + 1]].tolist() +
              [int(seg[rows[k], 1])] for k in cut]
    seg, seg_id, roff = _replace_rows(seg, seg_id, rows[cut], chains)
    seg, seg_id, sub = _dedup_rows(seg, seg_id, _new_rows(roff, rows))
    return seg, seg_id, sub, True


def _snap_to_ends(xy, seg, ci, cj, root, gx, gy):
    """For each crossing group (indexed by its root): the endpoint of one of its segments
    within 2 ulps (of the coordinates at hand) of the group's rounded point, or -1.

    Such a crossing is the endpoint itself up to rounding; a new vertex there would make
    a sliver far below the input's resolution, and the pieces ending a hair apart would
    cross again round after round.  The nearest endpoint wins, ties by (x, y), so the
    choice does not depend on the input order."""
    m = len(ci)
    ends = np.concatenate([seg[ci], seg[cj]], axis=1).ravel()          # 4 per crossing
    ex, ey = xy[ends, 0], xy[ends, 1]
    g = np.repeat(root, 4)
    scale = np.maximum(np.abs(ex), np.abs(ey)).reshape(m, 4).max(axis=1)
    scale = np.maximum(scale, np.maximum(np.abs(gx), np.abs(gy)))
    d = np.maximum(np.abs(ex - gx[g]), np.abs(ey - gy[g]))
    ok = np.flatnonzero(d <= 2 * np.spacing(np.repeat(scale, 4)))
    out = np.full(m, -1, np.int64)
    if len(ok):
        order = ok[np.lexsort((ey[ok], ex[ok], d[ok], g[ok]))]
        first = np.concatenate([[True], g[order][1:] != g[order][:-1]])
        out[g[order][first]] = ends[order][first]
    return out


def _split_crossings(xy, seg, seg_id, eng, rounds=8):
    """Split segments at their proper crossings; new vertices are appended to xy and
    inserted in the triangulation of `eng` (an _Engine).

    Each round: the segments that cross another one are first split at the vertices
    exactly on them (walks in the triangulation), so that collinear overlapping segments
    crossing a third one become the same pieces and a segment cut at a rounded crossing
    keeps the vertices on it; then the crossings are ordered exactly along each segment,
    the crossings that are one point (overlapping or concurrent segments) get one
    vertex, at the canonical rounded point, and the segments are replaced by their
    chains through the crossing vertices.  A rounded point may make new crossings: the
    next round splits those.  Overlaps that cross nothing are left to segment recovery."""
    added = 0
    for _ in range(rounds):
        if len(seg) < 2:
            return xy, seg, seg_id, added
        ci, cj, px, py, ti, tj = segment_crossings(xy, seg)
        if len(ci) == 0:
            return xy, seg, seg_id, added
        rows = np.unique(np.concatenate([ci, cj]))
        seg, seg_id, rows, changed = _split_on_vertices(seg, seg_id, rows, eng)
        if changed:
            # the pieces cross only what their segments crossed: look among them only
            ci, cj, px, py, ti, tj = segment_crossings(xy, seg[rows])
            ci, cj = rows[ci], rows[cj]
        if len(ci) == 0:
            return xy, seg, seg_id, added
        piece, event, root, gx, gy = order_crossings(xy, seg, ci, cj, ti, tj, px, py)
        # one vertex per crossing point: an existing vertex there, or a new one
        groups = np.flatnonzero(root == np.arange(len(root)))
        starts = eng.VE[seg[ci[groups], 0] + SUPER].astype(np.int64)
        found = find_vertices(eng.P, eng.V, eng.TW, eng.ALIVE, gx[groups], gy[groups],
                              starts, eng.n_tri)
        near = _snap_to_ends(xy, seg, ci, cj, root, gx, gy)
        found = np.where(found >= 0, found, np.where(near >= 0, near + SUPER, -1)[groups])
        vid = np.empty(len(root), np.int64)
        new_pts = []
        fresh = {}
        n_xy = len(xy)
        for g, f in zip(groups.tolist(), found.tolist()):
            if f >= 0:
                vid[g] = f - SUPER
                continue
            key = (float(gx[g]), float(gy[g]))
            v = fresh.get(key)
            if v is None:
                v = n_xy + len(new_pts)
                fresh[key] = v
                new_pts.append(key)
            vid[g] = v
        vid = vid[root]
        if new_pts:
            pts = np.array(new_pts, np.float64)
            xy = np.vstack([xy, pts])
            eng.add_vertices(pts)
            added += len(new_pts)
        # chains along the segments, in the exact order of their crossings
        bounds = np.flatnonzero(np.diff(piece)) + 1
        cut_rows = piece[np.concatenate([[0], bounds])]
        chains = [[int(seg[r, 0])] + vid[ev].tolist() + [int(seg[r, 1])]
                  for r, ev in zip(cut_rows.tolist(), np.split(event, bounds))]
        seg, seg_id, roff = _replace_rows(seg, seg_id, cut_rows, chains)
        if np.any(found >= 0):
            seg, seg_id = _dedup(seg, seg_id)
        else:
            # pieces through new vertices can only repeat each other
            seg, seg_id, _ = _dedup_rows(seg, seg_id, _new_rows(roff, cut_rows))
    ci = segment_crossings(xy, seg)[0]
    if len(ci):
        raise InputError("segments cross and could not be split exactly after "
                         f"{rounds} rounds (segments {_few(np.unique(seg_id[ci]))})")
    return xy, seg, seg_id, added


# --------------------------------------------------------------------------- the engine run
class _State:
    """Engine arrays and bookkeeping handed from the CDT build to refinement."""


def build_cdt(vertices, segments=None, holes=None, regions=None, segment_markers=None):
    """Constrained Delaunay triangulation; returns the engine state (see _State)."""
    xy_in = _as_points(vertices)
    n_in = len(xy_in)
    seg = _as_segments(segments, n_in)
    if segment_markers is None:
        markers = np.ones(len(seg), np.int32)
    else:
        markers = np.asarray(segment_markers).reshape(-1).astype(np.int32)
        if len(markers) != len(seg):
            raise InputError(f"segment_markers has {len(markers)} entries for {len(seg)} "
                             "segments")
    seeds, rings = _parse_holes(holes)
    if regions is not None:
        regions = np.array(regions, dtype=np.float64)
        if regions.size == 0:
            regions = None
        elif regions.ndim != 2 or regions.shape[1] not in (3, 4):
            raise InputError("regions must be rows (x, y, attribute[, max_area])")
        elif not np.all(np.isfinite(regions[:, :3])):
            raise InputError("regions must have finite x, y and attribute")
    report = {}

    # hole rings become segments of their own (vertices appended after the input ones)
    xy = xy_in + 0.0  # -0.0 -> 0.0 so that coordinates compare by value
    ring_ids = []
    if rings:
        extra, extra_seg = [], []
        base = n_in
        for r in rings:
            k = len(r)
            ids = np.arange(base, base + k)
            extra.append(r)
            extra_seg.append(np.stack([ids, np.roll(ids, -1)], axis=1))
            ring_ids.append(ids)
            base += k
        xy = np.vstack([xy] + [r + 0.0 for r in extra])
        seg = np.vstack([seg] + extra_seg)
        markers = np.concatenate([markers, np.ones(len(seg) - len(markers), np.int32)])
    n_given = len(xy)
    # engine arrays: bounding triangle, then every vertex (duplicates stay unused)
    lo = xy.min(axis=0)
    hi = xy.max(axis=0)
    cx, cy = (lo + hi) / 2.0
    r = max(hi[0] - lo[0], hi[1] - lo[1])
    if not r > 0.0:
        raise InputError("all vertices coincide: nothing to triangulate")
    if r < MIN_EXTENT:
        raise InputError(f"the vertices span only {r:.3g}: too small to be meshed exactly "
                         f"(the exact predicates need an extent >= {MIN_EXTENT:g}); rescale "
                         "the input")
    K = 32.0 * r
    corners = np.array([(cx - K, cy - K), (cx + K, cy - K), (cx, cy + K)])
    if not np.all(np.isfinite(corners)) or not np.isfinite(r):
        raise InputError("coordinates too large to be meshed (the bounding triangle "
                         "overflows); rescale the input")
    P, V, TW, C, VE, ALIVE = new_state(n_given + SUPER, initial_capacity(2 * n_given + 8))
    P[:SUPER] = corners
    P[SUPER:] = xy
    inner = np.arange(SUPER, n_given + SUPER, dtype=np.int32)
    order = inner[insertion_order(xy)]
    dup = np.full(n_given + SUPER, -1, np.int32)
    eng = _Engine(P, V, TW, C, VE, ALIVE, dup, int(init_bounding(V, TW, ALIVE, VE)))
    eng.insert(order, 0)
    # duplicates were found by point location: rep[i] is the vertex kept for vertex i
    rep = np.arange(n_given, dtype=np.int64)
    dmask = dup[SUPER:] >= 0
    rep[dmask] = dup[SUPER:][dmask] - SUPER
    if dmask.any():
        report["duplicates"] = {int(i): int(rep[i]) for i in np.flatnonzero(dmask)}
    kept = np.flatnonzero(~dmask) + SUPER
    if len(kept) < 3:
        raise InputError(f"need at least 3 distinct vertices, got {len(kept)}")
    cand = hull_candidates(P, kept.astype(np.int64))
    lex = cand[np.lexsort((P[cand, 1], P[cand, 0]))].astype(np.int32)
    hull = convex_hull(P, lex)
    if len(hull) < 3:
        raise InputError("all vertices are collinear: nothing to triangulate")

    seg_id = np.arange(len(seg), dtype=np.int64)
    seg, seg_id, zero, repeated = _clean_segments(seg, seg_id, rep)
    if zero.size:
        report["zero_length_segments"] = [int(i) for i in zero]
    if repeated.size:
        report["repeated_segments"] = [int(i) for i in repeated]
    xy, seg, seg_id, added = _split_crossings(xy, seg, seg_id, eng)
    P, V, TW, C, VE, ALIVE, dup, n_tri = (eng.P, eng.V, eng.TW, eng.C, eng.VE, eng.ALIVE,
                                          eng.dup, eng.n_tri)
    n_all = len(xy)
    if added:
        report["crossing_vertices"] = int(added)

    # constraints: the convex hull first (to undo the bounding triangle), then segments
    no_segments = len(seg) == 0
    if no_segments:
        hseg = np.stack([hull, np.roll(hull, -1)], axis=1).astype(np.int64) - SUPER
        seg = hseg
        seg_id = np.arange(len(hseg), dtype=np.int64)
        markers = np.ones(len(hseg), np.int32)
    qbuf = np.empty(2 * initial_capacity(1024), np.int32)
    lbuf = np.empty(8 * len(qbuf), np.int32)

    def _insert_all(ends, marks, offset):
        """Insert segments ends[k] (+ offset) with markers marks[k]; returns (code, k,
        info): OK, or the code of segment k (CROSSING, info the marker crossed)."""
        nonlocal qbuf, lbuf
        ST = np.array([0, 0, NONE], np.int64)
        while True:
            code, info = insert_segments(P, V, TW, C, VE, ends, marks, offset, qbuf, lbuf, ST)
            if code != FULL:
                return code, int(ST[0]), info
            if ST[1] > 0:   # a legalisation left on lbuf[:ST[1]]
                lbuf = grow(lbuf, 2 * len(lbuf), 0)
            else:           # a piece crosses more edges than qbuf holds
                qbuf = np.empty(2 * len(qbuf), np.int32)
                lbuf = grow(lbuf, max(len(lbuf), 8 * len(qbuf)), 0)

    if not no_segments:
        hull_ends = np.stack([hull, np.roll(hull, -1)], axis=1).astype(np.int64)
        code, k, info = _insert_all(hull_ends, np.full(len(hull), HULL, np.int32), 0)
        if code != OK:
            raise internal_error("hull recovery failed", code)
    code, k, info = _insert_all(np.ascontiguousarray(seg, dtype=np.int64),
                                np.arange(1, len(seg) + 1, dtype=np.int32), SUPER)
    if code == CROSSING:
        j = int(info) - 1
        raise InputError(f"segment {int(seg_id[k])} crosses segment "
                         f"{int(seg_id[j]) if j >= 0 else '(hull)'} and could not be "
                         "split", [int(seg_id[k])])
    if code != OK:
        raise internal_error("segment recovery failed", code)
    if count_inverted(P, V, ALIVE, n_tri):
        raise internal_error("the triangulation has inverted triangles", 0)

    # carve: the exterior from the bounding triangle, then holes
    label = np.zeros(n_tri, np.int8)
    stack = np.empty(n_tri + 1, np.int32)
    outer = outer_triangles(V, n_tri, SUPER)
    flood(V, TW, C, label, outer, _EXTERIOR, stack)
    hole_tris = []
    for i, (hx, hy) in enumerate(seeds):
        e, where = _locate(P, V, TW, ALIVE, hx, hy, n_tri)
        if where not in (IN_TRIANGLE, ON_EDGE, ON_VERTEX):
            raise InputError(f"hole {i} at ({hx:g}, {hy:g}) lies outside the domain", [i])
        if where == ON_VERTEX or (where == ON_EDGE and C[e] > 0):
            raise InputError(f"hole {i} at ({hx:g}, {hy:g}) lies on a segment or vertex; "
                             "move it inside the hole", [i])
        t = e // 3
        if label[t] == _EXTERIOR:
            raise InputError(f"hole {i} at ({hx:g}, {hy:g}) lies outside the domain", [i])
        hole_tris.append(t)
    for j, ids in enumerate(ring_ids):
        t = _ring_inside(P, V, TW, VE, xy, rep, ids)
        if t < 0:
            raise InputError(f"hole ring {j} is degenerate (zero area)", [j])
        if label[t] != _EXTERIOR:
            hole_tris.append(t)
    if hole_tris:
        flood(V, TW, C, label, np.array(hole_tris, np.int32), _HOLE, stack)
    finish_carving(TW, C, ALIVE, label, n_tri)
    alive = ALIVE[:n_tri].astype(bool)
    if not alive.any():
        if label.max() == _HOLE:
            raise InputError("the holes cover the whole domain: nothing is left to mesh")
        raise InputError("the segments enclose no region: nothing is left to mesh (close "
                         "the boundary, or give no segments to mesh the convex hull)")

    st = _State()
    st.P, st.V, st.TW, st.C, st.VE, st.ALIVE = P, V, TW, C, VE, ALIVE
    st.n_tri = n_tri
    st.n_v = n_all + SUPER
    st.n_input = n_in
    st.xy_out = np.vstack([xy_in, xy[n_in:]])
    st.seg_marker = markers[seg_id].astype(np.int32) if len(seg) else np.zeros(0, np.int32)
    # end vertices (engine ids) of the segment with engine marker k = row k (row 0 unused)
    st.seg_ends = np.zeros((len(seg) + 1, 2), np.int32)
    if len(seg):
        st.seg_ends[1:] = seg + SUPER
    st.regions = regions
    st.region = _label_regions(st) if regions is not None else None
    st.report = report
    st.no_segments = no_segments
    return st


def _label_regions(st):
    """Region index of every triangle slot (-1 outside any region): each seed floods the
    area around it bounded by segments; the first seed to reach a triangle wins."""
    n_tri = st.n_tri
    region = np.full(n_tri, -1, np.int32)
    rlabel = np.full(n_tri, -1, np.int32)
    stack = np.empty(n_tri + 1, np.int32)
    alive = st.ALIVE[:n_tri] != 0
    for i in range(len(st.regions)):
        e, where = _locate(st.P, st.V, st.TW, st.ALIVE, st.regions[i, 0], st.regions[i, 1],
                           n_tri)
        if where not in (IN_TRIANGLE, ON_EDGE, ON_VERTEX) or not alive[e // 3]:
            raise InputError(f"region {i} seed ({st.regions[i, 0]:g}, {st.regions[i, 1]:g}) "
                             "lies outside the domain", [i])
        rlabel[:] = -1
        flood(st.V, st.TW, st.C, rlabel, np.array([e // 3], np.int32), i, stack)
        region[(rlabel == i) & (region < 0)] = i
    return region


def _locate(P, V, TW, ALIVE, x, y, n_tri):
    start = 3 * int(np.argmax(ALIVE[:n_tri] != 0))
    e, where = locate(P, V, TW, ALIVE, float(x), float(y), start, n_tri)
    if where not in (IN_TRIANGLE, ON_EDGE, ON_VERTEX):
        # the walk failed, or met a boundary (holes make the domain non-convex)
        e, where = locate_scan(P, V, ALIVE, float(x), float(y), n_tri)
    return e, where


def _ring_inside(P, V, TW, VE, xy, rep, ids):
    """A triangle just inside a hole ring, found from one of the ring's edges."""
    pts = xy[ids]
    area2 = np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1])
    if area2 == 0.0:
        return -1
    for k in range(len(ids)):
        a = int(rep[ids[k]]) + SUPER
        b = int(rep[ids[(k + 1) % len(ids)]]) + SUPER
        if a == b:
            continue
        if area2 < 0:
            a, b = b, a
        e = edge_toward(P, V, TW, VE, a, b)
        if e >= 0:
            return e // 3
    return -1


def to_trimesh(st, complete=True, extra_report=None, trace=None):
    """Compact the engine state into a TriMesh (input vertices first, in input order)."""
    n_tri = st.n_tri
    triangles, neighbors, segments, segc = compact(st.V, st.TW, st.C, st.ALIVE, n_tri, SUPER)
    segment_markers = st.seg_marker[segc - 1] if len(segc) else np.zeros(0, np.int32)
    n_out = st.n_v - SUPER
    points = st.P[SUPER: st.n_v].copy()
    points[: len(st.xy_out)] = st.xy_out
    attrs = None
    if st.regions is not None:
        reg = _label_regions(st)[st.ALIVE[:n_tri] != 0]
        attrs = np.where(reg >= 0, st.regions[np.maximum(reg, 0), 2], 0.0)
    report = dict(st.report)
    if extra_report:
        report.update(extra_report)
    used = np.zeros(n_out, bool)
    used[triangles.ravel()] = True
    unused = np.flatnonzero(~used[: st.n_input])
    if "duplicates" in report:
        unused = np.setdiff1d(unused, np.array(list(report["duplicates"].keys())))
    if unused.size:
        report["vertices_outside_domain"] = [int(i) for i in unused]
    return TriMesh(points=points, triangles=triangles, segments=segments,
                   segment_markers=segment_markers.astype(np.int32), neighbors=neighbors,
                   triangle_attributes=attrs, complete=complete, report=report, trace=trace)


def triangulate(vertices, segments=None, holes=None, *, regions=None, segment_markers=None,
                min_angle=None, max_area=None, size=None, max_vertices=None,
                max_triangles=None, variant="ordered", point="midpoint", criterion="angle",
                max_aspect=None, trace=False, progress=False, callback=None):
    """Constrained Delaunay triangulation of a planar straight-line graph.

    Parameters
    ----------
    vertices : array_like, float, shape (n, 2)
    segments : array_like, int, shape (s, 2), optional
        Input segments (boundary and interior constrained edges) as vertex index pairs.
        Without segments the convex hull of the vertices is meshed.
    holes : array_like, optional
        Seed points (h, 2) inside holes, or a list whose items are seed points (x, y) or
        rings (k, 2) bounding holes.
    regions : array_like, shape (r, 3) or (r, 4), optional
        Rows (x, y, attribute[, max_area]): a seed point and the attribute given to every
        triangle of the region around it (bounded by segments).
    segment_markers : array_like, int, shape (s,), optional
        Carried onto every mesh edge on the segment (default 1).

    Returns
    -------
    TriMesh
        With ``min_angle=None`` the constrained Delaunay triangulation itself.

    Raises
    ------
    lepp.InputError
        Input that cannot be meshed; the message names the offending items.
    """
    from .refine2d import check_options
    check_options(min_angle, max_area, variant, point, criterion, max_vertices,
                  max_triangles, max_aspect, size)
    st = build_cdt(vertices, segments, holes, regions, segment_markers)
    refine_asked = (min_angle is not None or max_area is not None or size is not None
                    or max_aspect is not None
                    or (regions is not None and np.asarray(regions).ndim == 2
                        and np.asarray(regions).shape[1] == 4))
    if refine_asked:
        from .refine2d import refine_state
        return refine_state(st, min_angle=min_angle, max_area=max_area, size=size,
                            max_vertices=max_vertices, max_triangles=max_triangles,
                            variant=variant, point=point, criterion=criterion,
                            max_aspect=max_aspect, trace=trace, progress=progress,
                            callback=callback)
    return to_trimesh(st)
