"""lepp.triangulate: validate and clean the input, drive the 2D kernels, build the TriMesh.

The Python driver owns capacities; the kernels (lepp.tri) work in place on flat arrays
and return result codes.
"""
import math
import time as _time

import numpy as np

from ._codes import (OK, CROSSING, FULL, SUPER, HULL, NONE, IN_TRIANGLE, ON_EDGE,
                     ON_VERTEX, OUTSIDE)
from .errors import InputError
from ._jit import entry
from . import _jit
from .options import (_as_points, _as_segments, _parse_holes, few, resolve_options,
                      input_scale, check_seeds, below_precision, PREDICATE_BITS)
from .trimesh import TriMesh
from ._driver import Engine, initial_capacity, internal_error
from . import _driver as _drv
from .tri.mesh import grow
from .tri.delaunay import insertion_order, locate, locate_scan, count_inverted
from .tri.hull import convex_hull, hull_candidates
from .tri.crossings import (segment_crossings, vertices_on_segments, order_crossings,
                            find_vertices)
from .tri.recover import insert_segments, N_ST, ST_SEG, ST_LAWSON, ST_FROM
from .tri.carve import flood, edge_toward, outer_triangles, finish_carving, compact

_EXTERIOR = 1
_HOLE = 2
# build_cdt's own floor on the extent; triangulate() first scales the input by a power of
# two (options.input_scale), which brings the extent into [1, 2)
MIN_EXTENT = 1e-60
# the ufunc reductions themselves: ndarray.min/max add a Python layer that shows on
# small inputs
_MIN = np.minimum.reduce
_MAX = np.maximum.reduce
_INT64_MAX = int(np.iinfo(np.int64).max)


# --------------------------------------------------------------------------- cleaning
def _first_rows(seg):
    """Rows of the first occurrence of each segment (either orientation), ascending: what
    np.unique(np.sort(seg, axis=1), axis=0, return_index=True) gives, sorted, at a
    fraction of its cost (one int64 key per row, one stable argsort)."""
    k = len(seg)
    if k < 2:
        return np.arange(k, dtype=np.int64)
    lohi = np.sort(seg, axis=1).astype(np.int64, copy=False)
    key = lohi[:, 0] * (int(_MAX(lohi[:, 1])) + 1)   # vertex ids < 2^31: no overflow
    key += lohi[:, 1]
    sk = np.sort(key)
    if not (sk[1:] == sk[:-1]).any():
        return np.arange(k, dtype=np.int64)       # no repeat (the common case)
    order = np.argsort(key, kind="stable")
    sk = key[order]
    first = np.empty(k, bool)
    first[0] = True
    np.not_equal(sk[1:], sk[:-1], out=first[1:])
    return np.sort(order[first])


def _clean_segments(seg, seg_id, rep):
    seg = rep[seg]
    keep = seg[:, 0] != seg[:, 1]
    if keep.all():
        zero = seg_id[:0]
    else:
        zero = seg_id[~keep]
        seg, seg_id = seg[keep], seg_id[keep]
    first = _first_rows(seg)
    if len(first) == len(seg):
        return seg, seg_id, zero, seg_id[:0]
    rest = np.ones(len(seg), bool)
    rest[first] = False
    return seg[first], seg_id[first], zero, seg_id[rest]


def _dedup(seg, seg_id):
    """Drop repeated segments (either orientation), keeping the first of each."""
    first = _first_rows(seg)
    if len(first) == len(seg):
        return seg, seg_id
    return seg[first], seg_id[first]


def _dedup_rows(seg, seg_id, rows):
    """Drop the repeats among seg[rows] (the rows that may repeat each other), keeping
    the first; returns (seg, seg_id, rows) with `rows` renumbered."""
    if len(rows) < 2:
        return seg, seg_id, rows
    first = _first_rows(seg[rows])
    if len(first) == len(rows):
        return seg, seg_id, rows
    keep = np.ones(len(seg), bool)
    keep[rows] = False
    keep[rows[first]] = True
    newi = np.cumsum(keep) - 1
    return seg[keep], seg_id[keep], newi[rows[first]]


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


def _split_on_vertices(seg, seg_id, rows, eng):
    """Split the segments seg[rows] at the vertices lying exactly on their interiors.

    Collinear overlapping segments among them so become repeats of the same pieces
    (dropped: an overlap is bounded by endpoints, which lie on the other segment), and a
    segment that is then cut at a rounded crossing keeps the vertices on it in its chain.
    Returns (seg, seg_id, the rows of the pieces of seg[rows], whether anything changed).
    """
    code, count, flat = vertices_on_segments(eng.mesh, seg, rows, SUPER)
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
    inserted in the triangulation of `eng` (the _driver.Engine).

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
        found = find_vertices(eng.mesh, gx[groups], gy[groups], starts, eng.n_tri)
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
                         f"{rounds} rounds (segments {few(np.unique(seg_id[ci]))})")
    return xy, seg, seg_id, added


# --------------------------------------------------------------------------- the engine run
def _ring_pairs(ids):
    """(k, 2) int64: the edges ids[i] -> ids[i + 1] of the closed ring `ids`."""
    k = len(ids)
    out = np.empty((k, 2), np.int64)
    out[:, 0] = ids
    out[:k - 1, 1] = ids[1:]
    out[k - 1, 1] = ids[0]
    return out


def build_cdt(vertices, segments=None, holes=None, regions=None, segment_markers=None,
              *, checked=False, spare=0):
    """Constrained Delaunay triangulation; returns the driver state (_driver.Engine) with
    the CDT's bookkeeping: n_input, xy_out (output coordinates of the vertices so far),
    seg_marker (the user marker of engine marker k + 1), seg_ends (the end vertices of
    the segment with engine marker k, row 0 unused), regions, region (the region of each
    slot), report, no_segments.  ``checked=True``: `vertices` is already a float64
    (n, 2) array of finite numbers (triangulate checked it), used as given, not copied.
    ``spare``: triangle slots to allocate beyond what the CDT needs (refinement follows:
    triangulate asks for the room that _driver.Engine.start_refinement would add)."""
    xy_in = vertices if checked else _as_points(vertices)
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
            extra_seg.append(_ring_pairs(ids))
            ring_ids.append(ids)
            base += k
        xy = np.vstack([xy] + [r + 0.0 for r in extra])
        seg = np.vstack([seg] + extra_seg)
        markers = np.concatenate([markers, np.ones(len(seg) - len(markers), np.int32)])
    n_given = len(xy)
    # engine arrays: bounding triangle, then every vertex (duplicates stay unused)
    # per column, as Python floats: cheaper than xy.min(axis=0) on small inputs, and
    # the same IEEE operations
    lo0, lo1 = _MIN(xy, axis=0).tolist()
    hi0, hi1 = _MAX(xy, axis=0).tolist()
    cx, cy = (lo0 + hi0) / 2.0, (lo1 + hi1) / 2.0
    r = max(hi0 - lo0, hi1 - lo1)
    if not r > 0.0:
        raise InputError("all vertices coincide: nothing to triangulate")
    if r < MIN_EXTENT:
        raise InputError(f"the vertices span only {r:.3g}: too small to be meshed exactly "
                         f"(the exact predicates need an extent >= {MIN_EXTENT:g}); rescale "
                         "the input")
    K = 32.0 * r
    corners = ((cx - K, cy - K), (cx + K, cy - K), (cx, cy + K))
    if not (math.isfinite(r) and all(math.isfinite(c) for xy_c in corners for c in xy_c)):
        raise InputError("coordinates too large to be meshed (the bounding triangle "
                         "overflows); rescale the input")
    eng = Engine(n_given + SUPER, initial_capacity(2 * n_given + 8 + spare))
    P = eng.P
    P[:SUPER] = corners
    P[SUPER:] = xy
    inner = np.arange(SUPER, n_given + SUPER, dtype=np.int32)
    order = inner[insertion_order(xy)]
    eng.insert(order, 0)
    dup = eng.dup
    # duplicates were found by point location: rep[i] is the vertex kept for vertex i
    rep = np.arange(n_given, dtype=np.int64)
    dmask = dup[SUPER:] >= 0
    if dmask.any():
        rep[dmask] = dup[SUPER:][dmask] - SUPER
        report["duplicates"] = {int(i): int(rep[i]) for i in np.flatnonzero(dmask)}
        kept = np.flatnonzero(~dmask) + SUPER
    else:
        kept = rep + SUPER
    if len(kept) < 3:
        raise InputError(f"need at least 3 distinct vertices, got {len(kept)}")
    cand = hull_candidates(P, kept)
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
    eng.dup = None  # no vertex comes after the crossings: let the duplicate map go
    # the arrays are final now (segment recovery and carving add no vertex or triangle)
    M = eng.mesh
    P, V, TW, C, VE, ALIVE = M
    n_tri = eng.n_tri
    if added:
        report["crossing_vertices"] = int(added)

    # constraints: the convex hull first (to undo the bounding triangle), then segments
    no_segments = len(seg) == 0
    if no_segments:
        hseg = _ring_pairs(hull) - SUPER
        seg = hseg
        seg_id = np.arange(len(hseg), dtype=np.int64)
        markers = np.ones(len(hseg), np.int32)
    qbuf = np.empty(2 * initial_capacity(1024), np.int32)
    lbuf = np.empty(8 * len(qbuf), np.int32)

    def _insert_all(ends, marks, offset):
        """Insert segments ends[k] (+ offset) with markers marks[k]; returns (code, k,
        info): OK, or the code of segment k (CROSSING, info the marker crossed)."""
        nonlocal qbuf, lbuf
        ST = np.zeros(N_ST, np.int64)
        ST[ST_FROM] = NONE
        while True:
            code, info = insert_segments(M, ends, marks, offset, qbuf, lbuf, ST)
            if code != FULL:
                return code, int(ST[ST_SEG]), info
            if ST[ST_LAWSON] > 0:   # a legalisation left on lbuf[:ST[ST_LAWSON]]
                lbuf = grow(lbuf, 2 * len(lbuf), 0)
            else:           # a piece crosses more edges than qbuf holds
                qbuf = np.empty(2 * len(qbuf), np.int32)
                lbuf = grow(lbuf, max(len(lbuf), 8 * len(qbuf)), 0)

    # one kernel call for both: the hull edges (marker HULL) and then the segments
    # (markers 1..s), in this order; insert_segments treats each on its own
    nh = 0 if no_segments else len(hull)
    ends = np.empty((nh + len(seg), 2), np.int64)
    marks = np.empty(nh + len(seg), np.int32)
    if nh:
        ends[:nh] = _ring_pairs(hull) - SUPER
        marks[:nh] = HULL
    ends[nh:] = seg
    marks[nh:] = np.arange(1, len(seg) + 1, dtype=np.int32)
    code, k, info = _insert_all(ends, marks, SUPER)
    if code != OK and k < nh:
        raise internal_error("hull recovery failed", code)
    k -= nh
    if code == CROSSING:
        j = int(info) - 1
        raise InputError(f"segment {int(seg_id[k])} crosses segment "
                         f"{int(seg_id[j]) if j >= 0 else '(hull)'} and could not be "
                         "split", [int(seg_id[k])])
    if code != OK:
        raise internal_error("segment recovery failed", code)
    if count_inverted(M, n_tri):
        raise internal_error("the triangulation has inverted triangles", 0)

    # carve: the exterior from the bounding triangle, then holes
    label = np.zeros(n_tri, np.int8)
    stack = np.empty(n_tri + 1, np.int32)
    outer = outer_triangles(V, n_tri, SUPER)
    flood(V, TW, C, label, outer, _EXTERIOR, stack)
    hole_tris = []
    for i, (hx, hy) in enumerate(seeds):
        e, where = _locate(M, hx, hy, n_tri)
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
        t = _ring_inside(M, xy, rep, ids)
        if t < 0:
            raise InputError(f"hole ring {j} is degenerate (zero area)", [j])
        if label[t] != _EXTERIOR:
            hole_tris.append(t)
    if hole_tris:
        flood(V, TW, C, label, np.array(hole_tris, np.int32), _HOLE, stack)
    finish_carving(TW, C, ALIVE, label, n_tri)
    if not ALIVE[:n_tri].any():
        if label.max() == _HOLE:
            raise InputError("the holes cover the whole domain: nothing is left to mesh")
        raise InputError("the segments enclose no region: nothing is left to mesh (close "
                         "the boundary, or give no segments to mesh the convex hull)")

    st = eng
    st.n_input = n_in
    st.xy_out = np.vstack([xy_in, xy[n_in:]]) if len(xy) > n_in else xy_in
    st.seg_marker = markers[seg_id] if len(seg) else np.zeros(0, np.int32)   # int32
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
        e, where = _locate(st.mesh, st.regions[i, 0], st.regions[i, 1], n_tri)
        if where not in (IN_TRIANGLE, ON_EDGE, ON_VERTEX) or not alive[e // 3]:
            raise InputError(f"region {i} seed ({st.regions[i, 0]:g}, {st.regions[i, 1]:g}) "
                             "lies outside the domain", [i])
        rlabel[:] = -1
        flood(st.V, st.TW, st.C, rlabel, np.array([e // 3], np.int32), i, stack)
        region[(rlabel == i) & (region < 0)] = i
    return region


def _locate(M, x, y, n_tri):
    start = 3 * int(np.argmax(M.ALIVE[:n_tri] != 0))
    e, where = locate(M, float(x), float(y), start, n_tri)
    if where not in (IN_TRIANGLE, ON_EDGE, ON_VERTEX):
        # the walk failed, or met a boundary (holes make the domain non-convex)
        e, where = locate_scan(M, float(x), float(y), n_tri)
    return e, where


def _ring_inside(M, xy, rep, ids):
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
        e = edge_toward(M, a, b)
        if e >= 0:
            return e // 3
    return -1


def to_trimesh(st, complete=True, extra_report=None, trace=None):
    """Compact the driver state (an Engine from build_cdt) into a TriMesh (input vertices
    first, in input order)."""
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
    report = st.report.copy()
    if extra_report:
        report.update(extra_report)
    used = np.zeros(n_out, bool)
    used[triangles] = True
    unused = () if used[: st.n_input].all() else np.flatnonzero(~used[: st.n_input])
    if len(unused) and "duplicates" in report:
        unused = np.setdiff1d(unused, np.array(list(report["duplicates"].keys())))
    if len(unused):
        report["vertices_outside_domain"] = [int(i) for i in unused]
    return TriMesh(points=points, triangles=triangles, segments=segments,
                   segment_markers=segment_markers.astype(np.int32, copy=False),
                   neighbors=neighbors,
                   triangle_attributes=attrs, complete=complete, report=report, trace=trace)


@entry("2d")   # compiled, or uncompiled on a cold cache (lepp/_jit.py)
def triangulate(vertices, segments=None, holes=None, *, regions=None, segment_markers=None,
                min_angle=None, max_area=None, size=None, max_aspect=None,
                max_vertices=None, max_triangles=None, variant=None, point=None,
                criterion=None, trace=None, progress=None, callback=None,
                split_segments="all", cleanup=None):
    """Constrained Delaunay triangulation of a planar straight-line graph, and its
    LEPP-Delaunay quality refinement (Rivara's algorithms) when a criterion is given.

    Without a criterion the result is the constrained Delaunay triangulation (CDT) of
    the input.  With one (`min_angle`, `max_aspect`, `max_area`, `size`, or a regional
    area bound in `regions`) the CDT is refined by Backward-LE-Delaunay improvement:
    for each bad triangle t, the point chosen at the end of the longest-edge propagation
    path LEPP(t) is inserted (midpoint of the terminal edge, with boundary treatment, or
    the centroid of the terminal pair) until t is gone.  A triangle is *bad* if it fails
    any of the criteria given.

    Parameters
    ----------
    vertices : array_like of float, shape (n, 2)
        The input vertices.  They come first in the result, in this order (duplicates
        are kept there but unreferenced, see ``report["duplicates"]``).
    segments : array_like of int, shape (s, 2), optional
        Input segments (boundary and interior constrained edges) as pairs of vertex
        rows.  Default None: the convex hull of the vertices is meshed.  Segments may
        cross (they are split at their crossings) and may repeat (dropped, reported).
    holes : array_like, optional
        Seed points, shape (h, 2), each inside a hole (the region around it bounded by
        segments is removed); or a list whose items are seed points (x, y) or rings,
        shape (k, 2) with k >= 3, each bounding a hole (its edges become segments).
        Default None: no holes.
    regions : array_like of float, shape (r, 3) or (r, 4), optional
        Rows (x, y, attribute[, max_area]): a seed point, the attribute given to every
        triangle of the region around it (bounded by segments; the first seed to reach a
        triangle wins; 0 outside every region), and an area bound for the region's
        triangles (a regional area bound; 0, negative or inf: none).  Default None.
    segment_markers : array_like of int, shape (s,), optional
        A marker per segment, carried onto every mesh edge on it (default 1 for every
        segment; hole rings get 1).
    min_angle : float, optional
        Smallest angle, in degrees, that refinement aims at: a triangle whose smallest
        angle is below it is bad.  In (0, 34]: up to 30 is the paper's range and is
        expected to finish (``complete=True``); (30, 34] is allowed but may stop
        incomplete; above 34 is rejected.  Default None: no angle criterion.
    max_area : float, optional
        A triangle with a larger area is bad.  Positive.  Default None.
    size : callable, optional
        ``size(x, y) -> h`` with x, y float arrays (triangle centroids): the wanted edge
        length there; a triangle larger than the equilateral triangle of side h is bad.
        Re-evaluated on the new triangles until none is too large (up to 30 rounds).
        Must return positive finite lengths (one per point, or one scalar).
    max_aspect : float, optional
        A triangle whose aspect ratio (longest edge / smallest height) is above it is
        bad.  At least 4/sqrt(3) = 2.309 (the ratio of the 30-60-90 triangle that
        longest-edge bisection makes).  Together with `min_angle` both apply: a triangle
        is bad if it fails either.  Default None.
    max_vertices, max_triangles : int, optional
        Budgets: refinement stops when the mesh would exceed them and returns the mesh
        reached, ``complete=False`` with ``report["stopped"] == "budget"`` (the ordered
        variant then has spent the budget on the worst triangles first).  Default None:
        no budget (a safety cap of 50 million vertices still applies).
    variant : {"ordered", "non-ordered", "all-triangles"}, optional
        The order of the bad triangles (paper sections 6, 5 and 7): worst (smallest
        angle) first from a priority queue; first in, first out; or in rounds, each
        inserting the LEPP points of all bad triangles at once.  Default "ordered".
    point : {"midpoint", "centroid", "offcenter"}, optional
        The point inserted for a bad triangle: the midpoint of the terminal edge of its
        LEPP (the paper); the centroid of the terminal pair's four vertices when their
        quadrilateral is convex and no angle of the pair exceeds 120 degrees (the
        terminal-centroid variant); or the bad triangle's own off-centre with Delaunay
        refinement's treatment of constrained edges, and the LEPP midpoint rule where
        no off-centre applies (lepp/tri/placement.py); it needs the fewest vertices
        (docs/benchmarks.md, issue 11).  Default "midpoint".  When the midpoint rule
        stalls the run finishes with the centroid rule (``report["fallback"]``).
    criterion : {"angle", "aspect"}, optional
        How `min_angle` is measured: the smallest angle itself ("angle", default), or
        the aspect ratio bound 2 cot(min_angle) that it implies ("aspect": the ratio of
        the (e, e, 180 - 2e) triangle, the paper's figure 6).  "aspect" together with
        `max_aspect` is an InputError (two aspect bounds).
    trace : bool, optional
        Record the history of the run in ``mesh.trace`` (see Returns).  Default False.
    progress : bool, optional
        A progress bar on stderr (tqdm when installed, else one plain line).  Default
        False.
    callback : callable, optional
        ``callback(info)`` called now and then during refinement with a dict of counts
        (``vertices``, ``triangles``, ``queued``, ``inserted``, ``seconds``).
    split_segments : {"all", "interior", "none"}, optional
        Where refinement may insert points on segments: on every segment ("all",
        default); not on the boundary of the domain ("interior": no point on any mesh
        edge with a triangle on one side only -- the outer boundary and hole boundaries,
        as Triangle's -Y); on no segment ("none", Triangle's -YY).  A protected segment
        of the constrained Delaunay triangulation stays one mesh edge (points where
        input segments cross or input vertices on a segment are the CDT's, not
        refinement's).  Quality is pursued inside as far as the rule allows; a bad
        triangle whose circumcentre lies behind a protected segment, or encroaches one
        (lies inside its diametral circle), is exempt (``report["exempt"]
        ["fixed_segment"]``, lepp.tri.criteria).  The area bound has no exemption.

    cleanup : bool, optional
        After refinement, remove the Steiner points whose removal keeps every criterion
        (the hole of each is retriangulated by its constrained Delaunay triangulation;
        input vertices, hole-ring and crossing points are never removed): fewer
        vertices for the same guarantees (lepp.tri.thin; ``report["removed"]``,
        ``report["cleanup_seconds"]``: NaN on the fused path of small inputs, where the
        cleanup runs inside the one compiled call and is not timed apart).  Default
        True; False gives the paper's algorithms alone.  Not applied with
        `split_segments` other than "all".

    The options `max_vertices`, `max_triangles`, `variant`, `point`, `criterion`, `trace`
    (True), `progress` (True), `callback` and `cleanup` (True) steer the refinement only: given without a
    criterion they would do nothing, so that is an InputError naming them.

    Returns
    -------
    TriMesh
        ``points`` float64 (n', 2): the input vertices first, bit-identical and in input
        order, then the hole-ring points, crossing points and inserted points.
        ``triangles`` int32 (t, 3), counter-clockwise.  ``neighbors`` int32 (t, 3): the
        triangle opposite each corner, -1 on the boundary.  ``segments`` int32 (k, 2):
        the mesh edges on input segments (on the convex hull without segments), with
        ``segment_markers`` int32 (k,).  ``triangle_attributes`` float64 (t,) with
        `regions`, else None.  ``complete``: True when every non-exempt triangle meets
        every criterion (exempt: at a small input angle, ``report["exempt"]``) and the
        run was not stopped; always True for a CDT unless precision was lost
        (``report["below_precision"]``).

        ``report`` (dict).  From cleaning the input, present when non-empty:
        ``duplicates`` {row: row kept} (exact duplicates merged),
        ``zero_length_segments`` and ``repeated_segments`` [segment rows] (dropped),
        ``crossing_vertices`` int (vertices added where segments cross),
        ``vertices_outside_domain`` [rows] (input vertices left outside, e.g. in holes),
        ``below_precision`` [vertex ids] (vertices finer than the exact range allows,
        see Input range: never seen on valid input; ``complete`` is then False).
        After refinement, always: ``min_angle`` (smallest angle of the mesh, degrees),
        ``min_angle_non_exempt`` (the same without the exempt triangles),
        ``inserted`` (points inserted), ``still_bad`` (non-exempt triangles failing a
        criterion), ``small_input_angle_triangles`` [triangle ids] (all exempt
        triangles), ``exempt`` {cause: count} and ``exempt_triangles`` {cause:
        [triangle ids]} by cause: ``"input_angle"`` (a corner inside an input wedge
        narrower than the criterion allows: no mesh can fix it), ``"apex_shell"``
        (across a wedge below 60 degrees near its apex, Shewchuk's rule) and
        ``"fixed_segment"`` (with `split_segments`: the point Delaunay refinement would
        insert for it lies behind or encroaches a segment that takes no point; see
        lepp.tri.criteria, the one definition), ``targets_given_up``
        (bad triangles abandoned after 200 insertions or at the resolution floor),
        ``final_flips`` (flips the closing constrained Lawson sweep needed, normally 0),
        ``seconds``, ``stopped`` ("done", "budget", "interrupted" (Ctrl-C), or
        "stalled: ..." with the cause); and when relevant ``fallback`` (the rule that
        finished a stalled run) and ``bad_triangles`` [triangle ids] (the first 1000
        still bad).

        ``trace`` (with ``trace=True``), a dict of arrays with one row for the mesh
        before refinement and then one per insertion (per round for "all-triangles"):
        ``vertices`` int64 (k,) the number of vertices; ``min_angle`` float64 (k,) the
        smallest angle (degrees); ``bins`` int64 (k, 3) the number of triangles whose
        smallest angle lies in [0, 10), [10, 20) and [20, e) degrees, e = min_angle;
        ``bin_edges`` float64 (4,) = [0, 10, 20, e] (the paper's figures 7 and 8).
        None without ``trace=True``.

    Raises
    ------
    lepp.InputError
        (a ValueError) for input that cannot be meshed or options that conflict; the
        message names what is wrong and where (``exc.items``: the rows concerned):
        shapes, NaN or inf, indices out of range, fewer than 3 distinct vertices, all
        vertices collinear, input outside the range below, segments that cannot be
        split, hole or region seeds outside the domain or on a segment, holes covering
        everything, options out of range or given without a criterion.
    Guarantees
    ----------
    The result is a valid triangulation of the domain (every triangle counter-clockwise,
    the neighbours consistent), every input segment is a union of mesh edges, and the
    mesh is constrained Delaunay.  Every predicate is evaluated exactly (Shewchuk's
    adaptive orient2d and incircle).  Refinement always terminates (per-target caps,
    stall detection, a resolution floor: no edge shorter than 2^-36 of the extent is
    split, and budgets) and never loses the mesh: when it stops early the result is
    marked ``complete=False`` with the reason in ``report["stopped"]``.

    Input range
    -----------
    Every finite input in this range meshes correctly or raises InputError; outside it
    InputError names the vertices.  The input is first scaled by a power of two 2^s so
    that its extent E = max(x range, y range) lies in [1, 2) (exact: a power-of-two
    scale changes no predicate's sign and loses no bit); the result is scaled back
    exactly.  Scaled, every coordinate must be an integer multiple of 2^-172.  This
    holds whenever every nonzero coordinate is at least 2^-120 E (7.5e-37 E) in
    magnitude; nonzero coordinate differences are then at least 2^-172 (scaled).  So
    huge (1e300) and tiny (1e-300) scales, offsets (1e15 plus unit differences) and
    extents whose difference overflows (x from -1e308 to 1e308) all mesh.  Why: the
    exact stages multiply up to four coordinates (incircle is of degree 4 in the
    coordinate differences, and its last stage works on the raw coordinates, so the
    distance of a vertex to the coordinate axes counts as a difference).  With every
    coordinate a multiple of q = 2^-255, every such product is a multiple of q^4 =
    2^-1020, hence zero or a normal double: nothing underflows and the error-free
    products are exact; nothing overflows either, since a coordinate is at most 2^54 E.
    A cluster at 1e-170 beside unit-scale vertices is outside: its products (1e-680)
    cannot be represented.  The 83 bits between 2^-172 and 2^-255 are left for the
    inserted points (a midpoint has one bit more than its ends, a centroid of four two;
    the resolution floor limits the cascade); the mesh is checked at the end, and a
    vertex that ended finer than 2^-255 is reported in ``report["below_precision"]``
    with ``complete=False``.  An inserted point whose coordinates, scaled back, would
    fall into the subnormal range (below 2.2e-308) and lose bits is an InputError
    (scale such an input up by a power of two).  `max_area`, `size` and regional area
    bounds are scaled with the input.
    """
    # small clean inputs: one compiled call (tri/small.py); not while the kernels run
    # uncompiled (LEPP_JIT=auto on a cold cache: the general drivers' numpy glue is
    # faster uncompiled than the fused entries' loops)
    # cleanup: None or a bool (True without a criterion: the general path's InputError)
    refining = min_angle is not None or max_area is not None or max_aspect is not None
    if (size is None and regions is None and callback is None and not progress and
            not trace and _jit._run["active"] and not _drv.tiny_buffers() and
            (cleanup is None or cleanup is False or (cleanup is True and refining))):
        mesh = _small_path(vertices, segments, holes, segment_markers, min_angle, max_area,
                           max_aspect, max_vertices, max_triangles, variant, point,
                           criterion, split_segments, cleanup is not False)
        if mesh is not None:
            return mesh
    refine, opts = resolve_options(min_angle=min_angle, max_area=max_area, size=size,
                                   max_aspect=max_aspect, regions=regions,
                                   variant=variant, point=point, criterion=criterion,
                                   max_vertices=max_vertices, max_triangles=max_triangles,
                                   trace=trace, progress=progress, callback=callback,
                                   cleanup=cleanup)
    xy = _as_points(vertices)
    seeds, rings = _parse_holes(holes)
    s = input_scale(xy, rings)
    seeds_s = check_seeds(seeds, s, "hole")
    if regions is not None:
        regions = _scale_regions(regions, s)
    if s:
        xy_s = np.ldexp(xy, s)
        if holes is not None:
            holes = [*seeds_s, *(np.ldexp(r, s) for r in rings)]
        if max_area is not None:
            max_area = _scale_area(float(max_area), s)
        if size is not None:
            size = _scaled_size(size, s)
    else:
        xy_s = xy
    if split_segments != "all":
        from .refine2d import check_split_segments
        check_split_segments(split_segments)
    st = build_cdt(xy_s, segments, holes, regions, segment_markers, checked=True,
                   spare=_drv.SMALL_SPARE if refine and len(xy) <= _drv.SMALL_INPUT else 0)
    if refine:
        from .refine2d import refine_state
        mesh = refine_state(st, min_angle=min_angle, max_area=max_area, size=size,
                            max_aspect=max_aspect, split_segments=split_segments,
                            checked=True, **opts)
    else:
        mesh = to_trimesh(st)
    return _in_input_units(mesh, xy, s)


# --------------------------------------------------------------------------- small inputs
_VARIANT_CODES = {None: 0, "ordered": 0, "non-ordered": 1}   # all-triangles: general path
_POINT_CODES = {None: 0, "midpoint": 0, "centroid": 1, "offcenter": 2}
_CRITERIA_OK = (None, "angle", "aspect")
_SPLIT_CODES = {"all": 0, "interior": 1, "none": 2}
_MIN_ASPECT = 4.0 / math.sqrt(3.0)
_REFINE_NAMES = []
_SMALL = []               # the module tri/small, imported on first use
_NO_SEEDS = np.zeros((0, 2))
_NO_SEGMENTS = np.zeros((0, 2), np.int64)
_INT64 = np.dtype(np.int64)
_ONES = []                # default markers (the first len(segments) are read, never written)


def _real(v):
    """v as a float if it is a plain real number (int or float, not bool), else None."""
    t = type(v)
    if t is float or t is int or isinstance(v, float):
        return float(v)
    return None


def _small_path(vertices, segments, holes, segment_markers, min_angle, max_area,
                max_aspect, max_vertices, max_triangles, variant, point, criterion,
                split_segments, cleanup=True):
    """The mesh of a small clean input by one compiled call (tri/small.py), or None:
    then the general path runs on the same arguments (so that whatever it reports,
    repairs or raises stays as it was).  Covered: up to tri/small.MAX_SMALL vertices and
    segments given as arrays (or nested lists) of numbers, hole seed points, segment
    markers, min_angle, max_area, max_aspect, the budgets, the ordered and non-ordered
    variants, every point rule and criterion, split_segments.  Not covered (general
    path): regions, size, trace, progress, callback, hole rings, the all-triangles
    variant, and every input the general path would repair or reject."""
    if not _SMALL:
        from .tri import small
        _SMALL.append(small)
        _ONES.append(np.ones(small.MAX_SMALL, np.int32))
    small = _SMALL[0]
    # the options, checked as options.check_options would accept them
    var = _VARIANT_CODES.get(variant, -1) if variant is None or type(variant) is str else -1
    pt = _POINT_CODES.get(point, -1) if point is None or type(point) is str else -1
    keep = _SPLIT_CODES.get(split_segments, -1) if type(split_segments) is str else -1
    if var < 0 or pt < 0 or keep < 0 or not (criterion is None or
                                              (type(criterion) is str and
                                               criterion in _CRITERIA_OK)):
        return None
    refine = min_angle is not None or max_area is not None or max_aspect is not None
    if not refine and (variant is not None or point is not None or criterion is not None or
                       max_vertices is not None or max_triangles is not None):
        return None               # an InputError of the general path
    if min_angle is not None:
        e = _real(min_angle)
        if e is None or not 0.0 < e <= 34.0:
            return None
    if max_area is not None:
        a = _real(max_area)
        if a is None or not (a > 0.0 and math.isfinite(a)):
            return None
    if max_aspect is not None:
        r = _real(max_aspect)
        if r is None or not (r >= _MIN_ASPECT and math.isfinite(r)) or criterion == "aspect":
            return None
    for b in (max_vertices, max_triangles):
        if b is not None and not (type(b) is int and b >= 1):
            return None
    # the arrays
    try:
        xy = np.asarray(vertices, dtype=np.float64)
        if segments is None:
            seg = _NO_SEGMENTS
        else:
            seg = np.asarray(segments)
            if seg.size == 0:
                seg = _NO_SEGMENTS
            elif seg.dtype.kind not in "iu" or seg.ndim != 2 or seg.shape[1] != 2:
                return None
            elif (seg.dtype != _INT64 or not seg.flags.c_contiguous or
                  not seg.flags.writeable):
                # C order, int64, writeable (numba types a read-only array apart: another
                # compilation); else passed as it is (the kernels only read it)
                seg = seg.astype(np.int64)
        if holes is None:
            seeds = _NO_SEEDS
        else:
            seeds = holes if isinstance(holes, np.ndarray) else np.asarray(holes)
            if seeds.dtype.kind not in "iuf" or seeds.ndim != 2 or seeds.shape[1] != 2:
                return None
            seeds = np.ascontiguousarray(seeds, dtype=np.float64)
        if segment_markers is None:
            markers = _ONES[0]
        else:
            markers = np.ascontiguousarray(
                np.asarray(segment_markers).reshape(-1).astype(np.int32))
            if len(markers) != len(seg):
                return None
    except (TypeError, ValueError, OverflowError):
        return None
    if xy.ndim != 2 or xy.shape[1] != 2:
        return None
    n = len(xy)
    if not 3 <= n <= small.MAX_SMALL or len(seg) > small.MAX_SMALL:
        return None
    if not xy.flags.c_contiguous:
        xy = np.ascontiguousarray(xy)
    if not refine:
        code, _, _, _, _, _, pts, tri, nb, sg, sm, unused = small.small_cdt(
            xy, seg, seeds, markers, 0, True)
        if code != OK:
            return None
        report = {}
        if unused is not None:        # None: every input vertex is in a triangle
            report["vertices_outside_domain"] = unused.tolist()
        return TriMesh(pts, tri, sg, sm, nb, None, True, report, None)
    if not _REFINE_NAMES:     # imported on first use (refine2d imports this module)
        from .refine2d import shape_bounds, SAFETY_VERTICES
        from .tri.criteria import EXEMPT_CAUSES, SHELL_ANGLE
        _REFINE_NAMES.extend([shape_bounds, SAFETY_VERTICES + SUPER, EXEMPT_CAUSES,
                              math.radians(SHELL_ANGLE)])
    shape_bounds, safety_v, EXEMPT_CAUSES, shell_rad = _REFINE_NAMES
    crit = "angle" if criterion is None else criterion
    s2b, aspb, ex_rad, e_deg = shape_bounds(min_angle, crit, max_aspect)
    if var == 0 and pt == 2:
        var = 3
    centroid = float(pt) + (ex_rad if pt == 2 else 0.0)
    max_v = safety_v if max_vertices is None else max_vertices + SUPER
    max_t = _INT64_MAX if max_triangles is None else max_triangles
    t0 = _time.perf_counter()
    # the CDT and its refinement in one call (small.small_quality)
    (code, pts, tri, nb, sg, sm, unused, stats, amin, amin_ok, bad, exo,
     cause) = small.small_quality(xy, seg, seeds, markers, float(s2b), float(aspb),
                                  float(ex_rad), keep, var, centroid, float(e_deg),
                                  -1.0 if max_area is None else float(max_area),
                                  max_v, max_t, shell_rad, 1 if cleanup else 0)
    if code != OK:
        return None
    seconds = _time.perf_counter() - t0
    inserted, nbad, nex, given_up, flips, budget, removed = stats
    if nex:
        exo_l = exo.tolist()
        causes = cause.tolist()
        by = {name: [i for i, c in zip(exo_l, causes) if c == code_]
              for code_, name in EXEMPT_CAUSES.items()}
    else:
        exo_l = []
        by = {name: [] for name in EXEMPT_CAUSES.values()}
    report = {
        "min_angle": float(amin),
        "min_angle_non_exempt": float(amin_ok),
        "inserted": inserted,
        "still_bad": nbad,
        "small_input_angle_triangles": exo_l,
        "exempt": {name: len(ids) for name, ids in by.items()},
        "exempt_triangles": by,
        "targets_given_up": given_up,
        "final_flips": flips,
        "removed": removed,
        # the cleanup runs inside the one compiled call: its own time is not measured
        # apart (it is part of "seconds")
        "cleanup_seconds": float("nan") if removed else 0.0,
        "seconds": seconds,
    }
    reason = "budget" if budget else None
    if nbad == 0 and reason in ("budget", None):
        reason = None
    if reason is None and nbad:
        reason = "stalled: some targets could not be improved"
    report["stopped"] = reason or "done"
    if nbad:
        report["bad_triangles"] = bad.tolist()
    if unused is not None:        # None: every input vertex is in a triangle
        report["vertices_outside_domain"] = unused.tolist()
    return TriMesh(pts, tri, sg, sm, nb, None, nbad == 0 and reason is None, report, None)


def _scale_area(a, s):
    """An area bound in the scaled units (clamped to finite positive doubles: below
    2^-1000 the resolution floor stops refinement first; above the largest double no
    triangle is bad by its area anyway)."""
    return float(min(max(math.ldexp(a, 2 * s), 2.0 ** -1000), np.finfo(np.float64).max))


def _scaled_size(size, s):
    def scaled(x, y):
        h = np.asarray(size(np.ldexp(x, -s), np.ldexp(y, -s)), dtype=np.float64)
        return np.ldexp(h, s)
    return scaled


def _scale_regions(regions, s):
    """Region rows with seeds (checked) and area bounds scaled; anything malformed is
    passed through for build_cdt to name."""
    try:
        r = np.array(regions, dtype=np.float64)
    except (TypeError, ValueError):
        return regions
    if r.ndim != 2 or r.shape[1] not in (3, 4) or not len(r) or \
            not np.all(np.isfinite(r[:, :2])):
        return regions
    r[:, :2] = check_seeds(r[:, :2], s, "region")
    if r.shape[1] == 4 and s:
        a = r[:, 3]
        use = np.isfinite(a) & (a > 0)
        r[use, 3] = [_scale_area(float(v), s) for v in a[use]]
    return r


def _in_input_units(mesh, xy, s):
    """Scale the mesh back by 2^-s (exact) and put the caller's vertices first,
    bit-identical; check that every vertex stayed in the exact range (only vertices
    lepp added can fail: input_scale held the input to a coarser grid)."""
    fine = below_precision(mesh.points) if len(mesh.points) > len(xy) else ()
    if len(fine):
        mesh.complete = False
        mesh.report["below_precision"] = [int(i) for i in fine]
    if s:
        pts = np.ldexp(mesh.points, -s)
        # a vertex at least 2^-255 (scaled; else it is below_precision) stays normal
        # when scaled back unless s > 1022 - 255: only then can a coordinate lose bits
        lost = (np.flatnonzero((np.ldexp(pts, s) != mesh.points).any(axis=1))
                if s > 1022 - PREDICATE_BITS else np.zeros(0, np.int64))
        if lost.size:
            raise InputError(
                f"the mesh has {lost.size} vertices (e.g. {few(lost)}) whose coordinates "
                "cannot be represented at the scale of the input: they fall into the "
                "subnormal range (below 2.2e-308) and would lose bits; scale the input up "
                "by a power of two", lost)
        mesh.points = pts
    mesh.points[:len(xy)] = xy
    return mesh
