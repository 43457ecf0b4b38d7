"""Array coercion, point location and mesh helpers of the ``triangle`` drop-in (numpy)."""
import math

import numpy as np

from ...errors import InputError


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




def _neighbors(triangles):
    """neighbors[t, k]: the triangle across the edge opposite corner k of t, -1 on the
    boundary (an edge used by more than two triangles pairs the first two)."""
    T = np.asarray(triangles, np.int64).reshape(-1, 3)
    t = len(T)
    nb = np.full((t, 3), -1, np.int64)
    if t == 0:
        return nb
    k = np.tile(np.arange(3), t)
    tri = np.repeat(np.arange(t), 3)
    a = T[tri, (k + 1) % 3]
    b = T[tri, (k + 2) % 3]
    key = np.minimum(a, b) * (int(T.max()) + 1) + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    sk = key[order]
    pair = np.flatnonzero(sk[1:] == sk[:-1])
    pair = pair[np.concatenate([[True], pair[1:] != pair[:-1] + 1])] if len(pair) else pair
    i, j = order[pair], order[pair + 1]
    nb[tri[i], k[i]] = tri[j]
    nb[tri[j], k[j]] = tri[i]
    return nb
