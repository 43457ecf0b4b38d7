"""Small inputs in one compiled call (issue 11, item 2): the fused entries.

On an input of a few dozen vertices lepp.triangulate used to spend most of its time
between the kernels (small numpy operations, some twenty kernel dispatches, named tuples
made afresh for each): some 150 us per CDT against Triangle's 20 to 45.  The two entries
here run the whole pipeline of mesh2d.build_cdt (and of refine2d.refine_state) in one
dispatch each, by calling the SAME kernels in the same order with the same arguments,
so the meshes are bit-identical (tests/test_small.py compares them on random inputs;
the frozen hashes of tests/test_kernels.py hold):

    small_cdt(xy, seg, seeds, markers, spare, finish)  the CDT (and its output)
    small_refine(state of small_cdt, xy, s, ...)       the queue variants, the output

(two entries, not one, so that the refinement compiles in the helper process of
lepp._jit.HELPER_GROUPS beside the CDT, and the code of the CDT kernels is not
compiled again into the refinement's entry)

      input range (options.input_scale) and the power-of-two scaling
      hole seeds (options.check_seeds)
      bounding triangle, Hilbert order (delaunay.insertion_order), insert_vertices
      convex hull (convex_hull over every vertex: no Akl-Toussaint filter)
      segment checks: indices, zero length, repeats (linked lists, no sort)
      insert_segments (hull edges, then the segments); crossings: CROSSING from
        insert_segments, else, only when some segment is not one mesh edge, the test
        of crossings.segment_crossings (by a sweep); count_inverted
      carving (outer_triangles, flood, hole seeds, finish_carving)
      [refinement: start_refinement's arrays, the area bound, find_apexes, presizing,
       fill_queue, refine_kernel (growing its buffers in place on FULL), the cleanup,
       the final Lawson pass (only if an edge needs it: _needs_sweep), scan_bad and
       quality_summary (in one pass: refine.final_scan)]
      compact, points back in input units, vertices outside the domain

Only the clean case is covered: anything the general drivers would report or repair
(duplicate vertices, zero-length or repeated segments, crossing segments, input outside
the exact range, a hole seed outside the domain, an error of any kind), and a
refinement that reaches a pause (20,000 insertions: the stall check) returns FALLBACK
before anything is returned, and mesh2d.triangulate then runs the general path on the
same input, which reports, repairs or raises exactly as before.  Which options are
covered is decided in mesh2d._small_path.

Both entries allocate; they return plain arrays and scalars, no kernel state.
"""
import math

import numpy as np

from .._jit import njit
from .._codes import (OK, FULL, NONE, SUPER, HULL, BUDGET, PAUSE, IN_TRIANGLE, ON_EDGE,
                      ON_VERTEX, LAWSON_STAR)
from .state import Mesh, Marks, Queues, Trace, Bounds
from .mesh import find_edge
from .delaunay import (hilbert_keys, init_bounding, insert_vertices, locate, locate_scan,
                       count_inverted, legalize_all, lawson)
from .hull import convex_hull
from ..predicates import orient2d
from .recover import insert_segments, N_ST, ST_FROM, ST_LAWSON, ST_WALKED
from .carve import flood, outer_triangles, finish_carving, compact
from . import refine as K
from . import thin
from .delaunay import incircle_inline
from .mesh import nxt, prv

FALLBACK = 1          # the general path must run (it reports, repairs or raises)
MAX_SMALL = 256       # vertices and segments at most (mesh2d._small_path)
_EXTERIOR = 1         # carving labels, as mesh2d
_HOLE = 2
_RANGE_BITS = 172     # options.RANGE_BITS
_PREDICATE_BITS = 255  # options.PREDICATE_BITS
_SEED_BITS = 500      # options.SEED_BITS
_MIN_EXTENT = 1e-60   # mesh2d.MIN_EXTENT
_PER_TARGET = 200     # refine2d.PER_TARGET
_CHUNK = 20000        # refine2d: the pause interval of a run without progress reports
_KEEP_REFILLS = 100   # refine2d.KEEP_REFILLS
_RUN = 8              # _argsort2: runs sorted by insertion before merging


# --------------------------------------------------------------------------- helpers
@njit
def _grow1(a, n, fill):
    """a copied into a new array of n entries (1-D), the rest `fill` (tri/mesh.grow).
    Loops, not slice assignments: numba compiles those in seconds (cold start)."""
    out = np.empty(n, a.dtype)
    m = a.shape[0]
    for i in range(m):
        out[i] = a[i]
    for i in range(m, n):
        out[i] = fill
    return out


@njit
def _grow2(a, n, fill):
    out = np.empty((n, a.shape[1]), a.dtype)
    m = a.shape[0]
    for i in range(n):
        for k in range(a.shape[1]):
            out[i, k] = a[i, k] if i < m else fill
    return out


@njit
def _argsort2(k1, k2):
    """Indices ordering the int64 keys (k1, k2) lexicographically, stable (a bottom-up
    merge sort: the one sort of this module; numba's np.argsort and ndarray.sort cost
    about a second of compilation each)."""
    n = k1.shape[0]
    idx = np.arange(n)
    tmp = np.empty(n, np.int64)
    # runs of _RUN sorted by a stable insertion sort, then merged: a stable sort's
    # result is unique, so this is the order the merge from width 1 gave, in fewer steps
    for lo in range(0, n, _RUN):
        hi = min(lo + _RUN, n)
        for i in range(lo + 1, hi):
            a = idx[i]
            j = i - 1
            while j >= lo:
                b = idx[j]
                if k1[a] < k1[b] or (k1[a] == k1[b] and k2[a] < k2[b]):
                    idx[j + 1] = b
                    j -= 1
                else:
                    break
            idx[j + 1] = a
    width = _RUN
    while width < n:
        for lo in range(0, n, 2 * width):
            mid = min(lo + width, n)
            hi = min(lo + 2 * width, n)
            i = lo
            j = mid
            k = lo
            while i < mid and j < hi:
                a = idx[i]
                b = idx[j]
                if k1[b] < k1[a] or (k1[b] == k1[a] and k2[b] < k2[a]):
                    tmp[k] = b
                    j += 1
                else:
                    tmp[k] = a
                    i += 1
                k += 1
            while i < mid:
                tmp[k] = idx[i]
                i += 1
                k += 1
            while j < hi:
                tmp[k] = idx[j]
                j += 1
                k += 1
        idx, tmp = tmp, idx
        width *= 2
    return idx


@njit
def _float_keys(x):
    """int64 keys in the order of the float64 values x (no NaN; -0.0 before 0.0)."""
    b = x.copy().view(np.int64)
    for i in range(b.shape[0]):
        if b[i] < 0:
            b[i] ^= 0x7FFFFFFFFFFFFFFF
    return b


@njit
def _empty_mesh():
    return Mesh(np.zeros((0, 2)), np.zeros(0, np.int32), np.zeros(0, np.int32),
                np.zeros(0, np.int32), np.zeros(0, np.int32), np.zeros(0, np.uint8))


@njit
def _any_crossing(xy, seg):
    """Whether crossings.segment_crossings(xy, seg) finds a proper crossing: the same
    exact test (bounding boxes, no shared endpoint, strict orientations on both
    segments) over the pairs of a sweep in x, which on a few hundred segments costs less
    than segment_crossings' grid; stops at the first crossing."""
    s = seg.shape[0]
    minx = np.empty(s)
    maxx = np.empty(s)
    for k in range(s):
        minx[k] = min(xy[seg[k, 0], 0], xy[seg[k, 1], 0])
        maxx[k] = max(xy[seg[k, 0], 0], xy[seg[k, 1], 0])
    order = _argsort2(_float_keys(minx), np.zeros(s, np.int64))
    for ii in range(s):
        i = order[ii]
        a = seg[i, 0]
        b = seg[i, 1]
        lo_y = min(xy[a, 1], xy[b, 1])
        hi_y = max(xy[a, 1], xy[b, 1])
        for jj in range(ii + 1, s):
            j = order[jj]
            if minx[j] > maxx[i]:
                break
            cc = seg[j, 0]
            d = seg[j, 1]
            if min(xy[cc, 1], xy[d, 1]) > hi_y or max(xy[cc, 1], xy[d, 1]) < lo_y:
                continue
            if cc == a or cc == b or d == a or d == b:
                continue
            o1 = orient2d(xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[cc, 0], xy[cc, 1])
            o2 = orient2d(xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1], xy[d, 0], xy[d, 1])
            if not ((o1 > 0.0 and o2 < 0.0) or (o1 < 0.0 and o2 > 0.0)):
                continue
            o3 = orient2d(xy[cc, 0], xy[cc, 1], xy[d, 0], xy[d, 1], xy[a, 0], xy[a, 1])
            o4 = orient2d(xy[cc, 0], xy[cc, 1], xy[d, 0], xy[d, 1], xy[b, 0], xy[b, 1])
            if (o3 > 0.0 and o4 < 0.0) or (o3 < 0.0 and o4 > 0.0):
                return True
    return False


@njit
def _repeated_segment(seg, n):
    """Whether two rows of seg (int64, endpoints in [0, n), none of zero length) are
    the same segment in either orientation: the segments by their smaller endpoint in
    linked lists, each compared with those before it (no sort)."""
    ns = seg.shape[0]
    head = np.full(n, -1, np.int64)
    link = np.empty(ns, np.int64)
    for j in range(ns):
        u = min(seg[j, 0], seg[j, 1])
        w = max(seg[j, 0], seg[j, 1])
        k = head[u]
        while k >= 0:
            if max(seg[k, 0], seg[k, 1]) == w:
                return True
            k = link[k]
        link[j] = head[u]
        head[u] = j
    return False


@njit
def _input_scale(xy):
    """options.input_scale of clean input: (ok, s).  Not ok where input_scale would
    raise or look closer (a nonzero coordinate small enough to need the low-bit test)."""
    n = xy.shape[0]
    lo0 = xy[0, 0]
    lo1 = xy[0, 1]
    hi0 = lo0
    hi1 = lo1
    for i in range(n):
        x = xy[i, 0]
        y = xy[i, 1]
        if not (math.isfinite(x) and math.isfinite(y)):
            return False, 0
        lo0 = min(lo0, x)
        hi0 = max(hi0, x)
        lo1 = min(lo1, y)
        hi1 = max(hi1, y)
    big = max(abs(lo0), abs(lo1), abs(hi0), abs(hi1))
    if big == 0.0:
        return False, 0
    emax = math.frexp(big)[1]
    xr = math.ldexp(hi0, -emax) - math.ldexp(lo0, -emax)
    yr = math.ldexp(hi1, -emax) - math.ldexp(lo1, -emax)
    ext = max(xr, yr)
    if ext == 0.0 or xr == 0.0 or yr == 0.0:
        return False, 0
    s = 1 - math.frexp(ext)[1] - emax
    lim = math.ldexp(1.0, 53 - _RANGE_BITS - s) if 53 - _RANGE_BITS - s > -1100 else 0.0
    for i in range(n):
        for k in range(2):
            a = xy[i, k]
            if a != 0.0 and abs(a) < lim:
                return False, 0
    return True, s


@njit(inline="always")
def _cdt(xy_in, seg_in, seeds_in, markers, spare):
    """mesh2d.build_cdt (with triangulate's scaling) on clean input.

    Returns (code, s, M, n_tri, seg_ends, seg_marker): the scale exponent, the mesh
    (tri/state.Mesh) and its triangle slots, the engine's segment ends (row k: the
    segment with marker k) and the user marker of each engine marker k + 1."""
    n = xy_in.shape[0]
    ns = seg_in.shape[0]
    nothing = (FALLBACK, 0, _empty_mesh(), 0, np.zeros((0, 2), np.int32),
               np.zeros(0, np.int32))
    if n < 3:
        return nothing
    ok, s = _input_scale(xy_in)
    if not ok:
        return nothing
    # hole seeds (options.check_seeds): outside beyond 2^60 extents, else rounded
    nh = seeds_in.shape[0]
    seeds = np.empty((nh, 2))
    far = math.ldexp(1.0, 60 - s) if s > -900 else np.inf
    for i in range(nh):
        for k in range(2):
            a = seeds_in[i, k]
            if not math.isfinite(a) or abs(a) > far:
                return nothing
            seeds[i, k] = math.ldexp(np.rint(math.ldexp(math.ldexp(a, s), _SEED_BITS)),
                                     -_SEED_BITS)
    # the scaled vertices (+ 0.0: -0.0 becomes 0.0), their extent, the bounding triangle
    xy = np.empty((n, 2))
    for i in range(n):
        xy[i, 0] = math.ldexp(xy_in[i, 0], s) + 0.0
        xy[i, 1] = math.ldexp(xy_in[i, 1], s) + 0.0
    lo0 = xy[0, 0]
    lo1 = xy[0, 1]
    hi0 = lo0
    hi1 = lo1
    for i in range(n):
        lo0 = min(lo0, xy[i, 0])
        hi0 = max(hi0, xy[i, 0])
        lo1 = min(lo1, xy[i, 1])
        hi1 = max(hi1, xy[i, 1])
    cx = (lo0 + hi0) / 2.0
    cy = (lo1 + hi1) / 2.0
    r = max(hi0 - lo0, hi1 - lo1)
    if not r > 0.0 or r < _MIN_EXTENT:
        return nothing
    Kb = 32.0 * r
    c0x, c0y, c1x, c1y, c2x, c2y = cx - Kb, cy - Kb, cx + Kb, cy - Kb, cx, cy + Kb
    if not (math.isfinite(r) and math.isfinite(c0x) and math.isfinite(c0y) and
            math.isfinite(c1x) and math.isfinite(c1y) and math.isfinite(c2x) and
            math.isfinite(c2y)):
        return nothing
    # segments: indices in range, no zero-length or repeated segment (either orientation)
    seg = np.empty((ns, 2), np.int64)
    mx = 0
    for j in range(ns):
        a = seg_in[j, 0]
        b = seg_in[j, 1]
        if a < 0 or a >= n or b < 0 or b >= n or a == b:
            return nothing
        seg[j, 0] = a
        seg[j, 1] = b
        mx = max(mx, max(a, b))
    if ns > 1 and _repeated_segment(seg, n):
        return nothing
    # the engine (_driver.Engine, tri/mesh.new_state)
    nv = n + SUPER
    cap = 2 * n + 8 + spare
    M = Mesh(np.zeros((nv, 2)), np.full(3 * cap, NONE, np.int32),
             np.full(3 * cap, NONE, np.int32), np.zeros(3 * cap, np.int32),
             np.full(nv, NONE, np.int32), np.zeros(cap, np.uint8))
    P, V, TW, C, VE, ALIVE = M
    n_tri = init_bounding(M)
    P[0, 0] = c0x
    P[0, 1] = c0y
    P[1, 0] = c1x
    P[1, 1] = c1y
    P[2, 0] = c2x
    P[2, 1] = c2y
    for i in range(n):
        P[SUPER + i, 0] = xy[i, 0]
        P[SUPER + i, 1] = xy[i, 1]
    # delaunay.insertion_order: Hilbert keys made unique by the index
    bits = int(min(24, max(4, np.ceil(np.log2(max(n, 2)) / 2) + 2)))
    xs = np.empty(n)
    ys = np.empty(n)
    for i in range(n):
        xs[i] = xy[i, 0]
        ys[i] = xy[i, 1]
    keys = hilbert_keys(xs, ys, bits)
    for i in range(n):
        keys[i] = keys[i] * n + i      # unique: every sort gives np.argsort's order
    idx = _argsort2(keys, np.zeros(n, np.int64))
    order = np.empty(n, np.int32)
    for i in range(n):
        order[i] = idx[i] + SUPER
    dup = np.full(nv, NONE, np.int32)
    n_tri, code, i, last = insert_vertices(M, order, dup, n_tri, 0, 0)
    if code != OK:
        return nothing
    for v in range(nv):
        if dup[v] >= 0:
            return nothing       # duplicates: reported by the general path
    # the convex hull by the monotone chain over every vertex: on a few hundred
    # vertices the Akl-Toussaint filter (hull_candidates) of the general path costs
    # more than it saves (on a ring it drops none); the hull is the same, as the chain
    # gives the one strictly convex hull from the lexicographically smallest vertex
    cand = np.arange(SUPER, nv)
    # lexicographic (x, y) order, as np.lexsort (no two candidates coincide)
    m = cand.shape[0]
    cx_ = np.empty(m)
    cy_ = np.empty(m)
    for j in range(m):
        cx_[j] = P[cand[j], 0]
        cy_[j] = P[cand[j], 1]
    o = _argsort2(_float_keys(cx_), _float_keys(cy_))
    lex = np.empty(m, np.int32)
    for j in range(m):
        lex[j] = cand[o[j]]
    hull = convex_hull(P, lex)
    if hull.shape[0] < 3:
        return nothing
    no_segments = ns == 0
    k_h = hull.shape[0]
    if no_segments:
        seg = np.empty((k_h, 2), np.int64)
        for j in range(k_h):
            seg[j, 0] = hull[j] - SUPER
            seg[j, 1] = hull[(j + 1) % k_h] - SUPER
        seg_marker = np.ones(k_h, np.int32)
    else:
        seg_marker = markers[:ns].copy()
    ns = seg.shape[0]
    nhull = 0 if no_segments else k_h
    ends = np.empty((nhull + ns, 2), np.int64)
    marks = np.empty(nhull + ns, np.int32)
    for j in range(nhull):
        ends[j, 0] = hull[j] - SUPER
        ends[j, 1] = hull[(j + 1) % k_h] - SUPER
        marks[j] = HULL
    for j in range(ns):
        ends[nhull + j, 0] = seg[j, 0]
        ends[nhull + j, 1] = seg[j, 1]
        marks[nhull + j] = j + 1
    qbuf = np.empty(2 * 1024, np.int32)
    lbuf = np.empty(8 * qbuf.shape[0], np.int32)
    ST = np.zeros(N_ST, np.int64)
    ST[ST_FROM] = NONE
    while True:
        code, info = insert_segments(M, ends, marks, SUPER, qbuf, lbuf, ST)
        if code != FULL:
            break
        if ST[ST_LAWSON] > 0:
            lbuf = _grow1(lbuf, 2 * lbuf.shape[0], 0)
        else:
            qbuf = np.empty(2 * qbuf.shape[0], np.int32)
            lbuf = _grow1(lbuf, max(lbuf.shape[0], 8 * qbuf.shape[0]), 0)
    if code != OK:
        return nothing           # CROSSING (split by the general path) or a failure
    # crossing segments (split at the crossings by the general path): a segment that
    # crosses another at a point that is no vertex meets its constrained edges, and
    # insert_segments returned CROSSING above; a crossing at a vertex lying inside both
    # segments leaves neither as one mesh edge.  So if every segment is one edge of the
    # mesh, no two cross (certainly so when each was one already: ST_WALKED = 0);
    # else the exact test of crossings.segment_crossings decides
    for j in range(ns if ST[ST_WALKED] > 0 else 0):
        if find_edge(M, seg[j, 0] + SUPER, seg[j, 1] + SUPER) < 0:
            if _any_crossing(xy, seg):
                return nothing
            break
    if count_inverted(M, n_tri):
        return nothing
    # carving: the exterior, then the holes (mesh2d._locate for the seeds)
    label = np.zeros(n_tri, np.int8)
    stack = np.empty(n_tri + 1, np.int32)
    outer = outer_triangles(V, n_tri, SUPER)
    flood(V, TW, C, label, outer, _EXTERIOR, stack)
    if nh:
        first = 0
        while first < n_tri and ALIVE[first] == 0:
            first += 1
        first = first if first < n_tri else 0
        hole_tris = np.empty(nh, np.int32)
        for i in range(nh):
            hx = seeds[i, 0]
            hy = seeds[i, 1]
            e, where = locate(M, hx, hy, 3 * first, n_tri)
            if where != IN_TRIANGLE and where != ON_EDGE and where != ON_VERTEX:
                e, where = locate_scan(M, hx, hy, n_tri)
            if where != IN_TRIANGLE and where != ON_EDGE and where != ON_VERTEX:
                return nothing
            if where == ON_VERTEX or (where == ON_EDGE and C[e] > 0):
                return nothing
            t = e // 3
            if label[t] == _EXTERIOR:
                return nothing
            hole_tris[i] = t
        flood(V, TW, C, label, hole_tris, _HOLE, stack)
    finish_carving(TW, C, ALIVE, label, n_tri)
    alive = False
    for t in range(n_tri):
        if ALIVE[t] != 0:
            alive = True
            break
    if not alive:
        return nothing
    seg_ends = np.zeros((ns + 1, 2), np.int32)
    for j in range(ns):
        seg_ends[j + 1, 0] = seg[j, 0] + SUPER
        seg_ends[j + 1, 1] = seg[j, 1] + SUPER
    return OK, s, M, n_tri, seg_ends, seg_marker


@njit
def _finish(M, n_tri, n_v, xy_in, s, seg_marker):
    """mesh2d.to_trimesh and _in_input_units: (code, points, triangles, neighbors,
    segments, segment_markers, input vertices used by no triangle).  FALLBACK where
    _in_input_units would look closer (a vertex that may be finer than the exact range,
    or one that may not be representable at the input's scale)."""
    n_in = xy_in.shape[0]
    tri, nb, segs, segc = compact(M.V, M.TW, M.C, M.ALIVE, n_tri, SUPER)
    segm = np.empty(segc.shape[0], np.int32)
    for j in range(segc.shape[0]):
        segm[j] = seg_marker[segc[j] - 1]
    n_out = n_v - SUPER
    pts = np.empty((n_out, 2))
    for i in range(n_in):
        pts[i, 0] = xy_in[i, 0]
        pts[i, 1] = xy_in[i, 1]
    fine = math.ldexp(1.0, 53 - _PREDICATE_BITS)
    code = OK
    if n_out > n_in and s > 1022 - _PREDICATE_BITS:
        code = FALLBACK
    P = M.P
    for i in range(n_in, n_out):
        for k in range(2):
            a = P[SUPER + i, k]
            if a != 0.0 and abs(a) < fine:
                code = FALLBACK
            pts[i, k] = math.ldexp(a, -s)
    used = np.zeros(n_out, np.bool_)
    for t in range(tri.shape[0]):
        for k in range(3):
            used[tri[t, k]] = True
    m = 0
    for i in range(n_in):
        if not used[i]:
            m += 1
    unused = np.empty(m, np.int64)
    m = 0
    for i in range(n_in):
        if not used[i]:
            unused[m] = i
            m += 1
    return code, pts, tri, nb, segs, segm, unused


@njit
def small_cdt(xy_in, seg_in, seeds_in, markers, spare, finish):
    """The constrained Delaunay triangulation of a small clean input in one call:
    (code, s, M, n_tri, seg_ends, seg_marker, points, triangles, neighbors, segments,
    segment_markers, unused input vertices).  The first six are the state that
    small_refine takes (see _cdt), without ``finish``; the rest, with ``finish``, the
    output (unused: None when there is none); the slots not filled hold None (all but
    code, s and n_tri on FALLBACK).
    ``markers``: at least one per segment, the first len(seg_in) are used (mesh2d
    passes one shared array of ones).  code FALLBACK: run the general path
    (mesh2d.build_cdt).

    _cdt is inlined (numba re-optimises the code of every compiled callee in each
    caller: one level less is some seconds less of the cold start)."""
    code, s, M, n_tri, seg_ends, seg_marker = _cdt(xy_in, seg_in, seeds_in, markers, spare)
    # the slots a caller does not read hold None (numba: optional types), not arrays:
    # each array returned is a Python object made (some 0.3 us)
    if code != OK:
        return (code, s, None, n_tri, None, None, None, None, None, None, None, None)
    if not finish:
        return (code, s, M, n_tri, seg_ends, seg_marker, None, None, None, None, None,
                None)
    code, pts, tri, nb, segs, segm, unused = _finish(M, n_tri, M.P.shape[0], xy_in, s,
                                                      seg_marker)
    if unused.shape[0] == 0:           # the common case: every input vertex is used
        return code, s, None, n_tri, None, None, pts, tri, nb, segs, segm, None
    return code, s, None, n_tri, None, None, pts, tri, nb, segs, segm, unused


# --------------------------------------------------------------------------- refinement
@njit
def small_quality(xy_in, seg_in, seeds_in, markers, s2b, aspb, ex_rad, keep, var,
                  centroid, e_deg, max_area, max_v, max_t, shell_rad, cleanup):
    """small_cdt(xy_in, seg_in, seeds_in, markers, 0, False) and small_refine on its
    state, in one call (mesh2d._small_path's quality meshes): the same kernels on the
    same arrays, so the same mesh, without handing the CDT's state to Python and back
    (numba boxes each array returned to Python, some 0.3 us each, and unboxes it again
    on the next call: with the second dispatch some 4 us of a 25 us call on a ring of
    10 vertices).  Returns what small_refine returns."""
    code, s, M, n_tri, seg_ends, seg_marker = _cdt(xy_in, seg_in, seeds_in, markers, 0)
    if code != OK:
        return _refine_nothing()
    return _refine(M, n_tri, seg_ends, seg_marker, xy_in, s, s2b, aspb, ex_rad, keep, var,
                   centroid, e_deg, max_area, max_v, max_t, shell_rad, cleanup)


@njit
def small_refine(M, n_tri, seg_ends, seg_marker, xy_in, s, s2b, aspb, ex_rad, keep, var,
                 centroid, e_deg, max_area, max_v, max_t, shell_rad, cleanup):
    """LEPP-Delaunay refinement (the queue variants: refine2d._run_queue) of the CDT
    that small_cdt(..., finish=False) made (its state: M, n_tri, seg_ends, seg_marker,
    and the scale exponent s of the input xy_in), in one call.  `max_area` is the area bound in the input's units
    (scaled here as mesh2d._scale_area does), negative for none; the other scalars are
    refine2d.refine_state's.  Returns (code, points, triangles, neighbors, segments,
    segment_markers, unused, stats, amin, amin_ok, bad, exempt, cause): stats a tuple of
    7 ints (inserted, still bad, exempt, given up, final flips, budget reached, vertices
    removed by the cleanup: refine2d._cleanup, when cleanup != 0), amin and
    amin_ok the smallest angle with and without the exempt triangles, bad the output
    ids of the first 1000 bad triangles, exempt the output ids of the exempt ones and
    cause their criteria.EXEMPT_* codes; unused (the input vertices in no triangle), bad,
    exempt and cause are None when empty (each array returned is a Python object made).
    code FALLBACK: run the general path (the arrays are then empty or None).
    (The body is _refine, which small_quality calls after the CDT.)"""
    return _refine(M, n_tri, seg_ends, seg_marker, xy_in, s, s2b, aspb, ex_rad, keep, var,
                   centroid, e_deg, max_area, max_v, max_t, shell_rad, cleanup)


@njit
def _refine_nothing():
    """small_refine's FALLBACK result."""
    e3 = np.zeros((0, 3), np.int32)
    z = int(0)
    return (FALLBACK, np.zeros((0, 2)), e3, e3, np.zeros((0, 2), np.int32),
            np.zeros(0, np.int32), None, (z, z, z, z, z, z, z), 0.0, 0.0, None, None, None)


@njit
def _refine(M, n_tri, seg_ends, seg_marker, xy_in, s, s2b, aspb, ex_rad, keep, var,
            centroid, e_deg, max_area, max_v, max_t, shell_rad, cleanup):
    """small_refine (its docstring)."""
    P, V, TW, C, VE, ALIVE = M
    n_v = P.shape[0]
    if max_area >= 0.0 and s != 0:       # mesh2d._scale_area
        max_area = min(max(math.ldexp(max_area, 2 * s), 2.0 ** -1000), 1.7976931348623157e308)
    # _driver.Engine.start_refinement's arrays, sized for a small refinement (room for
    # about twice the input's vertices: a quality mesh of a small input rarely needs
    # more; the kernel asks for more with FULL, grown below; the capacity changes no
    # mesh, tests/test_kernels.py)
    t_cap = max(ALIVE.shape[0], n_tri + 4 * n_v + 64)
    v_cap = 3 * n_v + 32
    if t_cap > ALIVE.shape[0]:
        V = _grow1(V, 3 * t_cap, -1)
        TW = _grow1(TW, 3 * t_cap, -1)
        C = _grow1(C, 3 * t_cap, 0)
        ALIVE = _grow1(ALIVE, t_cap, 0)
    P = _grow2(P, v_cap, 0.0)
    VE = _grow1(VE, v_cap, -1)
    AMAX = np.full(t_cap, np.inf)
    BIN = np.full(t_cap, -1, np.int8)
    APEX = np.zeros(v_cap, np.uint8)
    VSEG = np.zeros(v_cap, np.int32)
    qcap = 2 * n_tri + 64
    HK = np.empty(qcap)
    HT = np.empty(qcap, np.int32)
    HS = np.empty(qcap, np.int64)
    AT = np.empty(qcap, np.int32)
    AS = np.empty(qcap, np.int64)
    CT = np.zeros(K.N_CT, np.int64)
    CT[K.CUR_T] = NONE
    CT[K.N_TRI] = n_tri
    CT[K.N_V] = n_v
    n_v0 = n_v             # vertices before refinement: never removed by the cleanup
    n_alive = 0
    for t in range(n_tri):
        if ALIVE[t] != 0:       # not += ALIVE[t]: uncompiled, that sum is a uint8
            n_alive += 1
    CT[K.N_ALIVE] = n_alive
    T = Trace(np.empty((1, 5)), np.empty(1), np.empty(1, np.int32), np.empty(1, np.int64),
              np.zeros(4, np.int64))
    stack = np.empty(v_cap + 16, np.int32)
    starbuf = np.empty(256, np.int32)
    x0 = P[SUPER, 0]
    y0 = P[SUPER, 1]
    x1 = x0
    y1 = y0
    for v in range(SUPER, n_v):
        x0 = min(x0, P[v, 0])
        x1 = max(x1, P[v, 0])
        y0 = min(y0, P[v, 1])
        y1 = max(y1, P[v, 1])
    ext = max(x1 - x0, y1 - y0)
    mag = max(-x0, x1, -y0, y1)
    min_len2 = max(ext * 2.0 ** -36, mag * 2.0 ** -40) ** 2
    B = Bounds(s2b, aspb, ex_rad, keep)
    M = Mesh(P, V, TW, C, VE, ALIVE)
    Km = Marks(AMAX, BIN, APEX, VSEG, seg_ends)
    Q = Queues(HK, HT, HS, AT, AS)
    # refine2d._region_areas (max_area only), find_apexes, _presize
    areas = max_area >= 0.0
    if areas:
        for t in range(n_tri):
            AMAX[t] = max_area
    K.find_apexes(M, n_tri, shell_rad, ex_rad, APEX)
    if areas:
        est = 0.0
        for t in range(n_tri):
            if ALIVE[t] != 0 and math.isfinite(AMAX[t]) and AMAX[t] > 0.0:
                a = V[3 * t]
                b = V[3 * t + 1]
                c = V[3 * t + 2]
                d1x = P[b, 0] - P[a, 0]
                d1y = P[b, 1] - P[a, 1]
                d2x = P[c, 0] - P[a, 0]
                d2y = P[c, 1] - P[a, 1]
                est += 0.5 * (d1x * d2y - d1y * d2x) / AMAX[t]
        est = 1.6 * est + CT[K.N_ALIVE]
        est = min(est, 2.0 * (max_v - CT[K.N_V]) + CT[K.N_ALIVE], float(max_t), 5e7)
        more_t = int(est) - CT[K.N_TRI]
        if more_t > 1024:
            # _driver.Engine.room(more_t, more_t // 2) and grow_queue(more_t // 8)
            # (the queues are empty here)
            need_t = CT[K.N_TRI] + more_t
            if need_t > ALIVE.shape[0]:
                cap = max(need_t, int(1.5 * ALIVE.shape[0]) + 64)
                V = _grow1(V, 3 * cap, -1)
                TW = _grow1(TW, 3 * cap, -1)
                C = _grow1(C, 3 * cap, 0)
                ALIVE = _grow1(ALIVE, cap, 0)
                AMAX = _grow1(AMAX, cap, np.inf)
                BIN = _grow1(BIN, cap, -1)
            need_v = CT[K.N_V] + more_t // 2
            if need_v > P.shape[0]:
                cap = max(need_v, int(1.5 * P.shape[0]) + 64)
                P = _grow2(P, cap, 0.0)
                VE = _grow1(VE, cap, -1)
                APEX = _grow1(APEX, cap, 0)
                VSEG = _grow1(VSEG, cap, 0)
            if stack.shape[0] < need_v + 16:
                stack = np.empty(max(need_v, P.shape[0]) + 16, np.int32)
            if more_t // 8 > HK.shape[0]:
                cap = max(2 * HK.shape[0], more_t // 8)
                HK = np.empty(cap)
                HT = np.empty(cap, np.int32)
                HS = np.empty(cap, np.int64)
            if more_t // 8 > AT.shape[0]:
                cap = max(2 * AT.shape[0], more_t // 8)
                AT = np.empty(cap, np.int32)
                AS = np.empty(cap, np.int64)
            M = Mesh(P, V, TW, C, VE, ALIVE)
            Km = Marks(AMAX, BIN, APEX, VSEG, seg_ends)
            Q = Queues(HK, HT, HS, AT, AS)
    # refine2d._run_queue
    ordered = 1 if var == 0 else (2 if var == 3 else 0)
    refill = True
    refills = 0
    budget = 0
    every = max(_CHUNK, CT[K.N_ALIVE])
    while True:
        if refill:                          # refine2d._fill_queue
            refill = False
            K.fill_queue(M, Km, Q, CT, ordered, CT[K.N_TRI], B)
            while CT[K.Q_OVERFLOW]:
                HK, HT, HS, AT, AS = _grow_queues(HK, HT, HS, AT, AS, CT,
                                                  max(HK.shape[0], AT.shape[0]) + 1)
                Q = Queues(HK, HT, HS, AT, AS)
                K.fill_queue(M, Km, Q, CT, ordered, CT[K.N_TRI], B)
        code = K.refine_kernel(M, Km, Q, T, CT, B, var, centroid, max_v, max_t, _PER_TARGET,
                               every, stack, starbuf, False, min_len2, e_deg)
        if code == OK and keep != 0 and refills < _KEEP_REFILLS:
            refills += 1
            K.fill_queue(M, Km, Q, CT, ordered, CT[K.N_TRI], B)
            while CT[K.Q_OVERFLOW]:
                HK, HT, HS, AT, AS = _grow_queues(HK, HT, HS, AT, AS, CT,
                                                  max(HK.shape[0], AT.shape[0]) + 1)
                Q = Queues(HK, HT, HS, AT, AS)
                K.fill_queue(M, Km, Q, CT, ordered, CT[K.N_TRI], B)
            if CT[K.Q_SIZE] or CT[K.A_SIZE]:
                continue
        if code == OK:
            break
        if code == BUDGET:
            budget = 1
            break
        if code != FULL:
            return _refine_nothing()   # PAUSE (the stall check) or a failure: general path
        # _driver.Engine.grow_for
        kind = CT[K.WANT]
        want = CT[K.WANT_N]
        if kind == K.W_ROOM:
            need_t = CT[K.N_TRI] + max(want, 1024)
            if need_t > ALIVE.shape[0]:
                cap = max(need_t, int(1.5 * ALIVE.shape[0]) + 64)
                V = _grow1(V, 3 * cap, -1)
                TW = _grow1(TW, 3 * cap, -1)
                C = _grow1(C, 3 * cap, 0)
                ALIVE = _grow1(ALIVE, cap, 0)
                AMAX = _grow1(AMAX, cap, np.inf)
                BIN = _grow1(BIN, cap, -1)
            need_v = CT[K.N_V] + max(want, 512)
            if need_v > P.shape[0]:
                cap = max(need_v, int(1.5 * P.shape[0]) + 64)
                P = _grow2(P, cap, 0.0)
                VE = _grow1(VE, cap, -1)
                APEX = _grow1(APEX, cap, 0)
                VSEG = _grow1(VSEG, cap, 0)
            if stack.shape[0] < need_v + 16:
                stack = np.empty(max(need_v, P.shape[0]) + 16, np.int32)
            M = Mesh(P, V, TW, C, VE, ALIVE)
            Km = Marks(AMAX, BIN, APEX, VSEG, seg_ends)
        elif kind == K.W_STACK:
            stack = _grow1(stack, max(want, 2 * stack.shape[0]), 0)
        elif kind == K.W_STAR:
            starbuf = np.empty(max(want, 2 * starbuf.shape[0]), np.int32)
        elif kind == K.W_QUEUE:
            HK, HT, HS, AT, AS = _grow_queues(HK, HT, HS, AT, AS, CT, want)
            Q = Queues(HK, HT, HS, AT, AS)
        else:
            return _refine_nothing()
    n_tri = CT[K.N_TRI]
    n_v = CT[K.N_V]
    # refine2d._cleanup (tri/thin.py): not after a budget stop nor under split_segments
    removed = 0
    if cleanup != 0 and keep == 0 and budget == 0 and n_v > n_v0:
        S = thin.scratch(n_v)
        removed, lost = thin.thin(M, Km, B, S, n_v0, n_v, thin.MAX_PASSES)
        if removed:
            n_v = thin.compact_vertices(M, Km, n_v0, n_v, n_tri, np.empty(n_v, np.int32))
            CT[K.N_V] = n_v
            CT[K.N_ALIVE] -= lost
    # refine2d._legalize_all: the closing constrained Lawson sweep, which normally has
    # nothing to flip: it runs only if an edge it would take fails the in-circle test
    # (_needs_sweep; the same test, so the mesh and final_flips are what it gives)
    code = OK
    total = 0
    if _needs_sweep(M, n_tri):
        lst = np.empty(3 * n_tri + 16, np.int32)
        code, nls, flips = legalize_all(M, n_tri, lst)
        total = flips
        while code == FULL:
            lst = _grow1(lst, 2 * lst.shape[0], 0)
            if nls == 0:
                code, nls, flips = legalize_all(M, n_tri, lst)
            else:
                code, nls, flips = lawson(M, lst, nls, LAWSON_STAR)
            total += flips
    if code != OK or count_inverted(M, n_tri):
        return _refine_nothing()
    out = np.empty(n_tri, np.int32)
    exo = np.empty(n_tri, np.int32)
    cause = np.empty(n_tri, np.int8)
    # refine2d: scan_bad and quality_summary (with and without the exempt triangles),
    # here in one pass (refine.final_scan: the same numbers)
    nbad, nex, s2min, s2min_ok = K.final_scan(M, Km, n_tri, B, out, exo, cause)
    amin = K.min_angle(s2min)
    amin_ok = K.min_angle(s2min_ok) if nex else amin
    alive_ids = np.empty(n_tri if nbad or nex else 0, np.int64)
    if nbad or nex:
        c = -1
        for t in range(n_tri):
            if ALIVE[t] != 0:
                c += 1
            alive_ids[t] = c
    nb_out = min(nbad, 1000)
    bad = np.empty(nb_out, np.int64)
    for j in range(nb_out):
        bad[j] = alive_ids[out[j]]
    ex_ids = np.empty(nex, np.int64)
    ex_cause = np.empty(nex, np.int8)
    for j in range(nex):
        ex_ids[j] = alive_ids[exo[j]]
        ex_cause[j] = cause[j]
    # int(): Python ints uncompiled too (CT's entries are numpy integers there)
    stats = (int(CT[K.N_INSERTED]), int(nbad), int(nex), int(CT[K.N_GIVEN_UP]),
             int(total), int(budget), int(removed))
    code, pts, tri, nbr, segs, segm, unused = _finish(M, n_tri, n_v, xy_in, s, seg_marker)
    if code != OK:
        return _refine_nothing()
    # empty arrays as None (the common case: every input vertex used, nothing bad or
    # exempt), so that they are not made into Python objects
    return (OK, pts, tri, nbr, segs, segm, unused if unused.shape[0] else None, stats,
            amin, amin_ok, bad if nb_out else None, ex_ids if nex else None,
            ex_cause if nex else None)


@njit(refcount=False)
def _needs_sweep(M, n_tri):
    """Whether delaunay.legalize_all(M, n_tri, ...) would flip anything: some free
    interior edge of the alive triangles (each once, as it stacks them) whose opposite
    vertex lies strictly inside the circle of its triangle (lawson's flip test, the
    same exact sign: delaunay.incircle_inline)."""
    P, V, TW, C, VE, ALIVE = M
    for e in range(3 * n_tri):
        f = TW[e]
        if f < e or C[e] != 0 or ALIVE[e // 3] == 0:
            continue
        a = V[e]
        b = V[nxt(e)]
        c = V[prv(e)]
        d = V[prv(f)]
        if incircle_inline(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1],
                           P[d, 0], P[d, 1]) > 0.0:
            return True
    return False


@njit
def _grow_queues(HK, HT, HS, AT, AS, CT, min_free):
    """_driver.Engine.grow_queue: room for min_free more entries in both queues (FIFO
    rings unrolled)."""
    if CT[K.Q_SIZE] + min_free > HK.shape[0]:
        cap = max(2 * HK.shape[0], CT[K.Q_SIZE] + min_free)
        n = CT[K.Q_SIZE]
        h = CT[K.Q_HEAD]
        L = HK.shape[0]
        nk = np.zeros(cap)
        nt = np.zeros(cap, np.int32)
        nsg = np.zeros(cap, np.int64)
        for j in range(n):
            i = (h + j) % L
            nk[j] = HK[i]
            nt[j] = HT[i]
            nsg[j] = HS[i]
        HK, HT, HS = nk, nt, nsg
        CT[K.Q_HEAD] = 0
    if CT[K.A_SIZE] + min_free > AT.shape[0]:
        cap = max(2 * AT.shape[0], CT[K.A_SIZE] + min_free)
        n = CT[K.A_SIZE]
        h = CT[K.A_HEAD]
        L = AT.shape[0]
        nt = np.zeros(cap, np.int32)
        nsg = np.zeros(cap, np.int64)
        for j in range(n):
            i = (h + j) % L
            nt[j] = AT[i]
            nsg[j] = AS[i]
        AT, AS = nt, nsg
        CT[K.A_HEAD] = 0
    return HK, HT, HS, AT, AS
