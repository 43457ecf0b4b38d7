"""A drop-in for ``triangle.triangulate`` (the ``triangle`` package on PyPI), on lepp.

    import lepp.compat.triangle as tr
    t = tr.triangulate({"vertices": v, "segments": s, "holes": h}, "pq30a0.01")

The input and output are dicts with the keys and array conventions of the ``triangle``
package (``vertices`` (n, 2) float64, ``vertex_markers`` (n, 1) int32, ``triangles``
(t, 3) int32, ``segment_markers`` (s, 1) int32, ``triangle_attributes`` (t, k) float64,
...), and ``opts`` is a string of Triangle's command-line switches.  The meshes are made
by lepp (constrained Delaunay triangulation and LEPP-Delaunay quality refinement), so
they satisfy the same constraints as Triangle's but are not the same meshes.

docs/compat.md lists exactly which switches are supported, which are accepted and ignored,
which raise ValueError, and where the behaviour differs from Triangle's.
"""
import math
import sys
import warnings

import numpy as np

from ..errors import InputError

__all__ = ["triangulate", "parse_switches", "SUPPORTED", "IGNORED", "UNSUPPORTED"]

#: switches that are implemented (see docs/compat.md for their exact meaning here)
SUPPORTED = {
    "p": "triangulate a planar straight-line graph (segments, holes, regions)",
    "r": "refine the mesh given by 'triangles'",
    "q": "quality: no angle below 20 degrees, or the number that follows",
    "a": "maximum triangle area: the number that follows, or regional / per-triangle areas",
    "A": "regional attributes in 'triangle_attributes'",
    "c": "enclose the convex hull with segments",
    "D": "conforming Delaunay: split segments until every triangle is Delaunay",
    "j": "jettison vertices that are not in any triangle",
    "e": "output 'edges' and 'edge_markers'",
    "n": "output 'neighbors'",
    "z": "zero-based indices (lepp is always zero-based)",
    "Q": "quiet: no warnings",
    "V": "verbose: print a summary on stdout",
    "S": "maximum number of added Steiner points (the number that follows)",
    "B": "no boundary markers in the output",
    "O": "ignore the holes",
    "P": "no 'segments' in the output",
    "N": "no 'vertices' in the output",
    "E": "no 'triangles' in the output",
    "C": "check the mesh with lepp's independent checker (RuntimeError if it fails)",
}
#: switches accepted and ignored: they choose among algorithms, not what is produced
IGNORED = {
    "i": "incremental Delaunay algorithm",
    "F": "Fortune's sweepline algorithm",
    "l": "vertical cuts only in divide-and-conquer",
    "X": "no exact arithmetic (lepp's predicates are always exact)",
    "I": "no iteration numbers in output file names",
}
#: switches that raise ValueError
UNSUPPORTED = {
    "u": "user-defined triangle constraint (triunsuitable)",
    "v": "Voronoi diagram output",
    "o2": "second-order (6-node) triangles",
    "Y": "no Steiner points on the boundary / on segments",
    "s": "segment recovery by splitting instead of a constrained Delaunay triangulation",
    "g": "OFF (Geomview) output file",
    "h": "help",
}

DEFAULT_MIN_ANGLE = 20.0
D_ROUNDS = 64          # conforming-Delaunay rounds before giving up (with a warning)
_BIG = 1e150           # "no size constraint" for lepp's size function (must be finite)


# --------------------------------------------------------------------------- switches
def parse_switches(opts):
    """Parse a Triangle switch string into a dict of settings; ValueError names every
    unsupported or unknown switch."""
    if opts is None:
        opts = ""
    if not isinstance(opts, str):
        raise TypeError(f"opts must be a string of switches, got {type(opts).__name__}")
    sw = {k: False for k in SUPPORTED}
    sw.update(q=None, a=None, avar=False, S=None)
    bad, unknown = [], []
    i, n = 0, len(opts)
    while i < n:
        ch = opts[i]
        i += 1
        if ch in " -\t":
            continue
        if ch in "qaS":
            j = i
            while j < n and (opts[j].isdigit() or (opts[j] == "." and ch != "S")):
                j += 1
            num = opts[i:j]
            i = j
            if ch == "q":
                sw["q"] = DEFAULT_MIN_ANGLE if num == "" else _number(num, "q")
            elif ch == "a":
                if num == "":
                    sw["avar"] = True
                else:
                    sw["a"] = _number(num, "a")
            else:
                if num == "":
                    raise ValueError("switch 'S' needs a number: the maximum number of "
                                     "Steiner points, e.g. 'S100'")
                sw["S"] = int(num)
            continue
        if ch == "o":
            if i < n and opts[i] == "2":
                i += 1
            bad.append("o2")
            continue
        if ch == "Y":
            while i < n and opts[i] == "Y":
                i += 1
            bad.append("Y")
            continue
        if ch in SUPPORTED:
            sw[ch] = True
        elif ch in IGNORED:
            pass
        elif ch in UNSUPPORTED:
            bad.append(ch)
        elif ch.isdigit() or ch == ".":
            j = i
            while j < n and (opts[j].isdigit() or opts[j] == "."):
                j += 1
            unknown.append(opts[i - 1:j])
            i = j
        else:
            unknown.append(ch)
    if bad or unknown:
        parts = []
        if bad:
            parts.append("unsupported switch" + ("es " if len(bad) > 1 else " ") +
                         ", ".join(f"'{b}' ({UNSUPPORTED[b]})" for b in dict.fromkeys(bad)))
        if unknown:
            parts.append("unknown switch" + ("es " if len(unknown) > 1 else " ") +
                         ", ".join(f"'{u}'" for u in dict.fromkeys(unknown)) +
                         (" (numbers follow only q, a and S, without exponents: write "
                          "a0.001, not a1e-3)" if any(u[0].isdigit() or u[0] == "."
                                                      for u in unknown) else ""))
        raise ValueError(f"lepp.compat.triangle: {'; '.join(parts)} in {opts!r}; see "
                         "docs/compat.md")
    return sw


def _number(text, switch):
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"switch '{switch}' is followed by {text!r}, not a number") from None


# --------------------------------------------------------------------------- input arrays
def _get(tri, key):
    v = tri.get(key)
    if v is None:
        return None
    return v


def _float2(tri, key, cols, required=False):
    v = _get(tri, key)
    if v is None:
        if required:
            raise InputError(f"the input dict needs {key!r}")
        return None
    try:
        a = np.array(v, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{key!r} must be an array of numbers: {exc}") from None
    if a.size == 0:
        return np.zeros((0, cols[0] if isinstance(cols, tuple) else cols))
    if a.ndim == 1 and not isinstance(cols, tuple) and a.size == cols:
        a = a.reshape(1, cols)
    ok = cols if isinstance(cols, tuple) else (cols,)
    if a.ndim != 2 or a.shape[1] not in ok:
        raise InputError(f"{key!r} must have shape (n, {' or '.join(map(str, ok))}), "
                         f"got {a.shape}")
    return a


def _int2(tri, key, cols, n_vertices):
    v = _get(tri, key)
    if v is None:
        return None
    a = np.asarray(v)
    if a.size == 0:
        return np.zeros((0, cols), np.int64)
    if a.ndim != 2 or a.shape[1] < cols:
        raise InputError(f"{key!r} must have shape (k, {cols}), got {a.shape}")
    if not np.issubdtype(a.dtype, np.integer):
        f = a.astype(np.float64)
        if not np.all(np.isfinite(f)) or np.any(f != np.round(f)):
            raise InputError(f"{key!r} must hold integer vertex indices")
    a = a[:, :cols].astype(np.int64)
    bad = np.flatnonzero(((a < 0) | (a >= n_vertices)).any(axis=1))
    if bad.size:
        raise InputError(f"{key!r} rows {bad[:8].tolist()} refer to vertices outside "
                         f"0..{n_vertices - 1}", bad)
    return a


def _column(tri, key, n, dtype, default):
    v = _get(tri, key)
    if v is None:
        return np.full(n, default, dtype)
    a = np.asarray(v)
    if a.ndim == 2 and a.shape[1] >= 1:
        a = a[:, 0]
    a = a.reshape(-1)
    if len(a) != n:
        raise InputError(f"{key!r} has {len(a)} entries, expected {n}")
    return a.astype(dtype)


# --------------------------------------------------------------------------- point location
class _Locator:
    """Which triangle of a fixed mesh contains each query point (uniform grid buckets,
    vectorised barycentric tests).  Points in no triangle get the nearest triangle (by
    barycentric coordinates) when ``nearest``, else -1."""

    def __init__(self, points, triangles):
        P = np.asarray(points, np.float64)
        T = np.asarray(triangles, np.int64).reshape(-1, 3)
        self.A, self.B, self.C = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
        self.area2 = ((self.B[:, 0] - self.A[:, 0]) * (self.C[:, 1] - self.A[:, 1]) -
                      (self.B[:, 1] - self.A[:, 1]) * (self.C[:, 0] - self.A[:, 0]))
        self.area2 = np.where(self.area2 == 0.0, np.nan, self.area2)
        t = len(T)
        lo = np.minimum(np.minimum(self.A, self.B), self.C)
        hi = np.maximum(np.maximum(self.A, self.B), self.C)
        self.lo = lo.min(axis=0) if t else np.zeros(2)
        span = (hi.max(axis=0) - self.lo) if t else np.ones(2)
        span = np.where(span > 0, span, 1.0)
        g = int(min(1024, max(1, math.ceil(math.sqrt(max(t, 1))))))
        while True:
            self.g = g
            self.h = span / g
            i0 = self._cell(lo)
            i1 = self._cell(hi)
            cnt = (i1[:, 0] - i0[:, 0] + 1) * (i1[:, 1] - i0[:, 1] + 1)
            total = int(cnt.sum())
            if total <= 16 * t + 4096 or g == 1:
                break
            g = max(1, g // 2)
        tri_id = np.repeat(np.arange(t), cnt)
        offs = np.arange(total) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        w = np.repeat(i1[:, 0] - i0[:, 0] + 1, cnt)
        cx = np.repeat(i0[:, 0], cnt) + offs % w
        cy = np.repeat(i0[:, 1], cnt) + offs // w
        cell = cy * g + cx
        order = np.argsort(cell, kind="stable")
        self.cand = tri_id[order]
        self.start = np.searchsorted(cell[order], np.arange(g * g + 1))

    def _cell(self, xy):
        ij = np.floor((xy - self.lo) / self.h).astype(np.int64)
        return np.clip(ij, 0, self.g - 1)

    def _bary_min(self, q, t):
        A, B, C, d = self.A[t], self.B[t], self.C[t], self.area2[t]
        l0 = ((B[:, 0] - q[:, 0]) * (C[:, 1] - q[:, 1]) -
              (B[:, 1] - q[:, 1]) * (C[:, 0] - q[:, 0])) / d
        l1 = ((C[:, 0] - q[:, 0]) * (A[:, 1] - q[:, 1]) -
              (C[:, 1] - q[:, 1]) * (A[:, 0] - q[:, 0])) / d
        l2 = 1.0 - l0 - l1
        return np.minimum(np.minimum(l0, l1), l2)

    def find(self, q, nearest=True):
        q = np.asarray(q, np.float64).reshape(-1, 2)
        out = np.full(len(q), -1, np.int64)
        if len(self.A) == 0 or len(q) == 0:
            return out
        ij = self._cell(q)
        cell = ij[:, 1] * self.g + ij[:, 0]
        s0 = self.start[cell]
        cnt = self.start[cell + 1] - s0
        k = 0
        todo = np.flatnonzero(cnt > 0)
        while todo.size:
            t = self.cand[s0[todo] + k]
            inside = self._bary_min(q[todo], t) >= 0.0
            out[todo[inside]] = t[inside]
            k += 1
            todo = todo[~inside]
            todo = todo[cnt[todo] > k]
        if nearest:
            miss = np.flatnonzero(out < 0)
            for s in range(0, len(miss), 256):
                idx = miss[s:s + 256]
                best = np.full(len(idx), -np.inf)
                for c in range(0, len(self.A), 4096):
                    tt = np.arange(c, min(c + 4096, len(self.A)))
                    qq = np.repeat(q[idx], len(tt), axis=0)
                    val = self._bary_min(qq, np.tile(tt, len(idx))).reshape(len(idx), -1)
                    val = np.where(np.isnan(val), -np.inf, val)
                    j = np.argmax(val, axis=1)
                    better = val[np.arange(len(idx)), j] > best
                    best[better] = val[np.arange(len(idx)), j][better]
                    out[idx[better]] = tt[j[better]]
        return out

    def weights(self, q, t):
        """Barycentric weights (clipped to the triangle) of points q in triangles t."""
        q = np.asarray(q, np.float64).reshape(-1, 2)
        A, B, C, d = self.A[t], self.B[t], self.C[t], self.area2[t]
        l0 = ((B[:, 0] - q[:, 0]) * (C[:, 1] - q[:, 1]) -
              (B[:, 1] - q[:, 1]) * (C[:, 0] - q[:, 0])) / d
        l1 = ((C[:, 0] - q[:, 0]) * (A[:, 1] - q[:, 1]) -
              (C[:, 1] - q[:, 1]) * (A[:, 0] - q[:, 0])) / d
        w = np.column_stack([l0, l1, 1.0 - l0 - l1])
        w = np.clip(np.nan_to_num(w, nan=1.0 / 3.0), 0.0, None)
        s = w.sum(axis=1, keepdims=True)
        return w / np.where(s > 0, s, 1.0)


# --------------------------------------------------------------------------- mesh helpers
def _boundary_edges(triangles):
    """Undirected edges used by exactly one triangle, oriented as in that triangle."""
    T = np.asarray(triangles, np.int64).reshape(-1, 3)
    e = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    key = np.sort(e, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    return e[cnt[inv.reshape(-1)] == 1]


def _unique_edges(triangles):
    """Every edge once, in order of first use (triangle, then corner), oriented as there."""
    T = np.asarray(triangles, np.int64).reshape(-1, 3)
    e = np.stack([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]], axis=1).reshape(-1, 2)
    key = np.sort(e, axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    return e[np.sort(first)]


def _edge_lookup(triangles):
    """A function (a, b) arrays -> (triangle, corner) of the directed edge a->b, or -1."""
    T = np.asarray(triangles, np.int64).reshape(-1, 3)
    m = int(T.max()) + 1 if len(T) else 1
    a = T[:, [1, 2, 0]].ravel()
    b = T[:, [2, 0, 1]].ravel()
    key = a * m + b
    order = np.argsort(key)
    sk = key[order]

    def find(u, v):
        u = np.asarray(u, np.int64)
        v = np.asarray(v, np.int64)
        ok = (u < m) & (v < m)
        k = np.where(ok, u * m + v, -1)
        pos = np.minimum(np.searchsorted(sk, k), len(sk) - 1)
        hit = ok & (sk[pos] == k)
        he = np.where(hit, order[pos], -1)
        return np.where(hit, he // 3, -1), np.where(hit, he % 3, -1)
    return find


def _n_loops(edges):
    """Number of connected components of the graph of the given edges."""
    if len(edges) == 0:
        return 0
    verts, inv = np.unique(edges.ravel(), return_inverse=True)
    parent = np.arange(len(verts))

    def root(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x
    inv = inv.reshape(-1, 2)
    for u, v in inv:
        ru, rv = root(u), root(v)
        if ru != rv:
            parent[ru] = rv
    return len({root(x) for x in range(len(verts))})


# --------------------------------------------------------------------------- the lepp runs
class _Problem:
    """What lepp is asked to mesh, kept so that the D rounds can re-mesh it."""

    def __init__(self):
        self.xy = None            # (n, 2) vertices given to lepp
        self.seg = None           # (s, 2) segments given to lepp (None: mesh the hull)
        self.codes = None         # (s,) code of each segment: index into tmarker, plus 1
        self.holes = None         # (h, 2) seeds
        self.regions = None       # (r, 3|4) rows as lepp takes them (last wins reversed)
        self.kw = {}              # min_angle, max_area, size, max_vertices
        self.quiet = False


def _run(pb, xy=None, seg=None, codes=None):
    """lepp.triangulate on the problem, dropping hole and region seeds that lie outside
    the domain (Triangle ignores them) and retrying."""
    from ..mesh2d import triangulate
    from ..options import regional_areas

    xy = pb.xy if xy is None else xy
    seg = pb.seg if seg is None else seg
    codes = pb.codes if codes is None else codes
    holes = pb.holes
    regions = pb.regions
    for _ in range(1 + (0 if holes is None else len(holes)) +
                   (0 if regions is None else len(regions))):
        kw = dict(pb.kw)
        if not (any(kw.get(k) is not None for k in ("min_angle", "max_area", "size"))
                or regional_areas(regions)):
            kw.pop("max_vertices", None)  # S without a criterion: nothing to budget
        try:
            return triangulate(xy, seg, holes if holes is not None and len(holes) else None,
                               regions=regions if regions is not None and len(regions)
                               else None,
                               segment_markers=codes, **kw)
        except InputError as exc:
            msg = str(exc)
            items = exc.items if exc.items is not None else []
            if msg.startswith("hole ") and len(items) == 1 and holes is not None:
                _warn(pb, f"ignoring hole {items[0]}: {msg}")
                holes = np.delete(holes, items[0], axis=0)
                continue
            if msg.startswith("region ") and len(items) == 1 and regions is not None:
                _warn(pb, f"ignoring a region: {msg}")
                regions = np.delete(regions, items[0], axis=0)
                continue
            raise
    raise InputError("could not mesh the input")  # pragma: no cover


def _warn(pb, msg):
    if not pb.quiet:
        warnings.warn(f"lepp.compat.triangle: {msg}", stacklevel=4)


def _nonconforming(mesh, bounded):
    """Rows of mesh.segments that violate conforming Delaunay: an interior segment edge
    that is not locally Delaunay, or a boundary segment edge whose opposite angle is
    obtuse (its circumcentre, a Voronoi vertex, would lie outside the mesh)."""
    from ..predicates import incircle

    S = np.asarray(mesh.segments, np.int64)
    if len(S) == 0:
        return np.zeros(0, np.int64)
    P, T = mesh.points, np.asarray(mesh.triangles, np.int64)
    find = _edge_lookup(T)
    t1, k1 = find(S[:, 0], S[:, 1])
    t2, k2 = find(S[:, 1], S[:, 0])
    bad = []
    for i in range(len(S)):
        a, b = S[i]
        if t1[i] >= 0 and t2[i] >= 0:
            c = T[t1[i], k1[i]]
            d = T[t2[i], k2[i]]
            # t1 is counter-clockwise (a, b, c); d inside its circumcircle: not Delaunay
            if incircle(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1],
                        P[d, 0], P[d, 1]) > 0.0:
                bad.append(i)
        elif bounded:
            t, k = (t1[i], k1[i]) if t1[i] >= 0 else (t2[i], k2[i])
            if t < 0:
                continue
            c = T[t, k]
            u = P[a] - P[c]
            v = P[b] - P[c]
            if u[0] * v[0] + u[1] * v[1] < 0.0:
                bad.append(i)
    return np.array(bad, np.int64)


def _split_point(P, a, b, n_orig):
    """Midpoint, or Ruppert's concentric-shell point (a power-of-two distance from an
    original vertex) when exactly one endpoint is an original vertex."""
    pa, pb = P[a], P[b]
    L = float(np.hypot(*(pb - pa)))
    t = 0.5
    if (a < n_orig) != (b < n_orig) and L > 0:
        d = 2.0 ** round(math.log2(L / 2.0))
        t = min(max(d / L, 0.25), 0.75)
        if b < n_orig:
            t = 1.0 - t
    return pa + t * (pb - pa)


def _conform(pb, mesh, n_orig, bounded):
    """Triangle's -D: split offending segment edges and re-mesh until none is left."""
    budget = pb.kw.get("max_vertices")
    for _ in range(D_ROUNDS):
        bad = _nonconforming(mesh, bounded)
        if bad.size == 0:
            return mesh, True
        P = mesh.points
        S = np.asarray(mesh.segments, np.int64).copy()
        codes = np.asarray(mesh.segment_markers, np.int64).copy()
        new_pts = np.array([_split_point(P, S[i, 0], S[i, 1], n_orig) for i in bad])
        ids = len(P) + np.arange(len(bad))
        if budget is not None and len(P) + len(bad) > budget:
            break
        tail = np.column_stack([ids, S[bad, 1]])
        S[bad, 1] = ids
        S = np.vstack([S, tail])
        codes = np.concatenate([codes, codes[bad]])
        mesh = _run(pb, np.vstack([P, new_pts]), S, codes)
    ok = _nonconforming(mesh, bounded).size == 0
    if not ok:
        _warn(pb, "D: some segment edges are still not conforming Delaunay after "
              f"{D_ROUNDS} rounds of segment splitting")
    return mesh, ok


# --------------------------------------------------------------------------- the drop-in
def triangulate(tri, opts=""):
    """Triangulate ``tri`` (a dict) with Triangle's switches ``opts``; returns a dict.

    Input keys: ``vertices`` (required), ``vertex_markers``, ``vertex_attributes``,
    ``segments``, ``segment_markers``, ``holes``, ``regions`` (rows x, y, attribute,
    max_area), and for ``r``: ``triangles``, ``triangle_attributes``,
    ``triangle_max_area``.  Output keys are those the ``triangle`` package returns for
    the same call.  See docs/compat.md for the switches.
    """
    sw = parse_switches(opts)
    if not hasattr(tri, "get"):
        raise TypeError("tri must be a dict with at least 'vertices'")
    xy = _float2(tri, "vertices", 2, required=True)
    n = len(xy)
    vmark = _column(tri, "vertex_markers", n, np.int64, 0)
    vattr = None
    if tri.get("vertex_attributes") is not None:
        vattr = np.asarray(tri["vertex_attributes"], np.float64)
        if vattr.size == 0:
            vattr = None
        else:
            if vattr.ndim == 1:
                vattr = vattr.reshape(-1, 1)
            if vattr.ndim != 2 or len(vattr) != n:
                raise InputError(f"'vertex_attributes' has shape {vattr.shape} for {n} "
                                 "vertices")

    pb = _Problem()
    pb.quiet = sw["Q"]
    pmode = sw["p"]
    segs_in = _int2(tri, "segments", 2, n) if pmode else None
    if segs_in is None:
        segs_in = np.zeros((0, 2), np.int64)
    smark_in = (_column(tri, "segment_markers", len(segs_in), np.int64, 0)
                if pmode and "segments" in tri and tri["segments"] is not None
                else np.zeros(len(segs_in), np.int64))
    holes_in = _float2(tri, "holes", 2) if pmode else None
    regions_in = _float2(tri, "regions", (3, 4)) if pmode else None

    kw = {}
    if sw["q"] is not None and sw["q"] > 0:
        kw["min_angle"] = sw["q"]
    if sw["a"] is not None:
        kw["max_area"] = sw["a"]

    base = None            # (points, triangles) of the mesh that interpolates attributes
    tattr_src = None       # (locator, attributes) for 'r'
    given_T = None
    if sw["r"]:
        given_T = _int2(tri, "triangles", 3, n)
        if given_T is None or len(given_T) == 0:
            raise InputError("switch 'r' refines the mesh in 'triangles', which is missing")
        loc = _Locator(xy, given_T)
        base = (xy, given_T, loc)
        bnd = _boundary_edges(given_T)
        seg = np.vstack([segs_in, bnd]) if len(segs_in) else bnd
        tmarker = np.concatenate([smark_in, np.ones(len(bnd), np.int64)])
        if "triangle_attributes" in tri and tri["triangle_attributes"] is not None:
            ta = np.asarray(tri["triangle_attributes"], np.float64)
            ta = ta.reshape(len(given_T), -1)
            if ta.shape[1]:
                tattr_src = (loc, ta)
        if sw["avar"] and tri.get("triangle_max_area") is not None:
            tma = _column(tri, "triangle_max_area", len(given_T), np.float64, -1.0)
            if np.any((tma > 0) & np.isfinite(tma)):
                h = np.where((tma > 0) & np.isfinite(tma),
                             np.sqrt(4.0 * np.abs(tma) / math.sqrt(3.0)), _BIG)

                def size(x, y, _loc=loc, _h=h):
                    return _h[_loc.find(np.column_stack([x, y]))]
                kw["size"] = size
        holes = None
        if _n_loops(bnd) > 1:
            # the given mesh has holes: find them as the triangles of a first CDT of the
            # boundary that lie in no given triangle
            pb.xy, pb.seg, pb.codes = xy, seg, np.arange(1, len(seg) + 1)
            first = _run(pb)
            cen = first.points[first.triangles].mean(axis=1)
            out = loc.find(cen, nearest=False) < 0
            holes = cen[out] if out.any() else None
        pb.holes = holes
        pb.regions = None
    else:
        seg = segs_in
        tmarker = smark_in.copy()
        if pmode and sw["c"]:
            from ..mesh2d import triangulate as _lt
            hull = np.asarray(_lt(xy).segments, np.int64)
            seg = np.vstack([seg, hull]) if len(seg) else hull
            tmarker = np.concatenate([tmarker, np.ones(len(hull), np.int64)])
        if pmode and len(seg) == 0:
            return _eaten(tri, sw, xy, vmark, vattr, holes_in, regions_in)
        pb.holes = None if (sw["O"] or holes_in is None or not len(holes_in)) else holes_in
        regions = None
        if regions_in is not None and len(regions_in) and (sw["A"] or sw["avar"]):
            r = np.zeros((len(regions_in), 4))
            r[:, :regions_in.shape[1]] = regions_in
            if regions_in.shape[1] == 3:
                r[:, 3] = -1.0
            if not sw["A"]:
                r[:, 2] = 0.0
            if not sw["avar"]:
                r = r[:, :3]
            regions = r[::-1].copy()  # Triangle: the last region seed wins; lepp: the first
        pb.regions = regions
    if sw["S"] is not None:
        kw["max_vertices"] = len(xy) + sw["S"]
    pb.kw = kw
    pb.xy = xy
    pb.seg = seg if (pmode or sw["r"]) else None
    pb.codes = np.arange(1, len(seg) + 1) if pb.seg is not None else None

    try:
        mesh = _run(pb)
    except InputError as exc:
        if "nothing is left to mesh" in str(exc) and pmode and not sw["r"]:
            return _eaten(tri, sw, xy, vmark, vattr, holes_in, regions_in)
        raise
    bounded = pb.seg is not None
    if sw["D"] and bounded:
        mesh, _ = _conform(pb, mesh, n, bounded)
    if not mesh.complete:
        _warn(pb, f"refinement incomplete ({mesh.report.get('stopped', 'stopped')}): "
              f"{mesh.report.get('still_bad', '?')} triangles miss the bounds")
    T = np.asarray(mesh.triangles, np.int64)

    # 'r' without anything to do: keep the given triangles (and their order)
    refine_asked = bool(kw.get("min_angle") or kw.get("max_area") or kw.get("size")
                        or sw["D"])
    if sw["r"] and not refine_asked and len(T) == len(given_T):
        key_new = {tuple(sorted(t)): i for i, t in enumerate(T.tolist())}
        pos = [key_new.get(tuple(sorted(t))) for t in given_T.tolist()]
        if None not in pos:
            T = T[pos]
            # keep the given orientation only where it is counter-clockwise already
            T = np.where(_ccw(mesh.points, given_T)[:, None], given_T, T)

    return _output(tri, sw, mesh, T, n, vmark, vattr, base, tattr_src, tmarker, pmode,
                   holes_in, regions_in)


def _ccw(P, T):
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    return ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) -
            (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])) > 0


def _eaten(tri, sw, xy, vmark, vattr, holes_in, regions_in):
    """Triangle with -p eats every triangle when no segment bounds a region: the output
    has the vertices and no triangles."""
    out = {}
    if not sw["N"]:
        out["vertices"] = xy.copy()
        if vattr is not None:
            out["vertex_attributes"] = vattr.copy()
        if not sw["B"]:
            out["vertex_markers"] = vmark.astype(np.int32).reshape(-1, 1)
    if holes_in is not None and "holes" in tri:
        out["holes"] = holes_in.copy()
    if regions_in is not None and "regions" in tri:
        out["regions"] = regions_in.copy()
    if sw["j"]:
        out.pop("vertices", None)
        out.pop("vertex_attributes", None)
        out.pop("vertex_markers", None)
    return out


def _output(tri, sw, mesh, T, n, vmark, vattr, base, tattr_src, tmarker, pmode, holes_in,
            regions_in):
    P = np.asarray(mesh.points, np.float64)
    N = len(P)
    nt = len(T)
    nb = np.asarray(mesh.neighbors, np.int64)
    if sw["r"] and nt and not np.array_equal(T, np.asarray(mesh.triangles, np.int64)):
        from ..trimesh import triangle_neighbors
        nb = triangle_neighbors(T).astype(np.int64)
    # boundary edges of the output
    tb, kb = np.nonzero(nb < 0)
    bnd = np.column_stack([T[tb, (kb + 1) % 3], T[tb, (kb + 2) % 3]])
    bkey = set(map(tuple, np.sort(bnd, axis=1).tolist()))
    bounded = pmode or sw["r"]

    S = np.asarray(mesh.segments, np.int64).reshape(-1, 2)
    if bounded and len(S):
        code = np.asarray(mesh.segment_markers, np.int64)
        orig = tmarker[code - 1]
        on_b = np.array([tuple(sorted(e)) in bkey for e in S.tolist()], bool)
        smark = np.where((orig == 0) & on_b, 1, orig)
    else:
        code = np.zeros(len(S), np.int64)
        orig = np.zeros(len(S), np.int64)
        smark = np.ones(len(S), np.int64)

    # vertex markers: the input marker; else the marker of the first input segment (in
    # input order) with a nonzero marker the vertex lies on; else 1 on the boundary
    vm = np.zeros(N, np.int64)
    vm[:n] = vmark
    if bounded and len(S):
        has = orig != 0
        best = np.full(N, np.iinfo(np.int64).max)
        ends = S[has].ravel()
        np.minimum.at(best, ends, np.repeat(code[has], 2))
        take = (vm == 0) & (best < np.iinfo(np.int64).max)
        vm[take] = tmarker[best[take] - 1]
    if len(bnd):
        bv = np.zeros(N, bool)
        bv[bnd.ravel()] = True
        vm[(vm == 0) & bv] = 1

    out = {}
    keep = None
    if sw["j"]:
        keep = np.zeros(N, bool)
        keep[T.ravel()] = True
        remap = np.cumsum(keep) - 1
    else:
        remap = None

    def idx(a):
        a = np.asarray(a, np.int64)
        return (a if remap is None else remap[a]).astype(np.int32)

    if not sw["N"]:
        pts = P if keep is None else P[keep]
        out["vertices"] = pts.copy()
        if vattr is not None:
            va = np.zeros((N, vattr.shape[1]))
            va[:n] = vattr
            if N > n:
                va[n:] = _interpolate(base, xy_in=P[:n], vattr=vattr, q=P[n:])
            out["vertex_attributes"] = va if keep is None else va[keep]
        if not sw["B"]:
            v = vm if keep is None else vm[keep]
            out["vertex_markers"] = v.astype(np.int32).reshape(-1, 1)
    if not sw["E"]:
        out["triangles"] = idx(T).reshape(-1, 3)
        attrs = None
        if sw["r"] and tattr_src is not None:
            loc, ta = tattr_src
            cen = P[T].mean(axis=1) if nt else np.zeros((0, 2))
            attrs = ta[loc.find(cen)] if nt else np.zeros((0, ta.shape[1]))
        elif (not sw["r"] and pmode and sw["A"] and regions_in is not None
              and len(regions_in)):
            ta = mesh.triangle_attributes
            attrs = (np.zeros(nt) if ta is None else np.asarray(ta, np.float64)).reshape(-1, 1)
        if attrs is not None:
            out["triangle_attributes"] = np.asarray(attrs, np.float64).reshape(nt, -1)
        if sw["n"]:
            out["neighbors"] = nb.astype(np.int32).reshape(-1, 3)
    if bounded and pmode and not sw["P"]:
        out["segments"] = idx(S).reshape(-1, 2)
        if not sw["B"]:
            out["segment_markers"] = smark.astype(np.int32).reshape(-1, 1)
    if sw["e"]:
        E = _unique_edges(T)
        em = np.zeros(len(E), np.int64)
        ekey = {}
        for e, b in zip(np.sort(bnd, axis=1).tolist(), [1] * len(bnd)):
            ekey[tuple(e)] = b
        if bounded:
            for e, m in zip(np.sort(S, axis=1).tolist(), smark.tolist()):
                ekey[tuple(e)] = m
        if ekey:
            em = np.array([ekey.get(tuple(e), 0) for e in np.sort(E, axis=1).tolist()],
                          np.int64)
        out["edges"] = idx(E).reshape(-1, 2)
        if not sw["B"]:
            out["edge_markers"] = em.astype(np.int32).reshape(-1, 1)
    if pmode and "holes" in tri and holes_in is not None:
        out["holes"] = holes_in.copy()
    if pmode and "regions" in tri and regions_in is not None:
        out["regions"] = regions_in.copy()

    out = {k: out[k] for k in _ORDER if k in out}
    if sw["V"]:
        from ..quality import summary
        s = summary(P, T) if nt else {"vertices": 0, "triangles": 0, "min_angle": float("nan")}
        print(f"lepp.compat.triangle: {s['vertices']} vertices, {s['triangles']} "
              f"triangles, smallest angle {s['min_angle']:.2f} degrees", file=sys.stdout)
    if sw["C"]:
        _check(out, P, T, S if bounded else None)
    return out


_ORDER = ("vertices", "vertex_attributes", "vertex_markers", "triangles",
          "triangle_attributes", "neighbors", "segments", "segment_markers", "holes",
          "regions", "edges", "edge_markers")


def _interpolate(base, xy_in, vattr, q):
    """Vertex attributes of added vertices: linear over the given mesh ('r') or over the
    Delaunay triangulation of the input vertices."""
    if base is None:
        from ..mesh2d import triangulate as _lt
        d = _lt(xy_in)
        base = (d.points, d.triangles, _Locator(d.points, d.triangles))
        vals = np.zeros((len(d.points), vattr.shape[1]))
        vals[:len(vattr)] = vattr
    else:
        vals = vattr
    pts, tris, loc = base
    tris = np.asarray(tris, np.int64)
    t = loc.find(q)
    w = loc.weights(q, t)
    return np.einsum("ij,ijk->ik", w, vals[tris[t]])


def _check(out, P, T, S):
    from ..tri.check import check_mesh, MeshCheckError

    try:
        check_mesh(P, T, segments=S if S is not None and len(S) else None,
                   constrained_delaunay=True)
    except MeshCheckError as exc:
        raise RuntimeError(f"lepp.compat.triangle: switch 'C': the mesh fails the check: "
                           f"{exc}") from None
