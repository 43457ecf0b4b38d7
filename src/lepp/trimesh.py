"""The result object of lepp.triangulate."""
from dataclasses import dataclass, field

import numpy as np

from .options import few


@dataclass
class TriMesh:
    """A triangle mesh.

    points            float64, shape (n, 2): the input vertices first, in input order
                      (duplicates kept, unreferenced), then the vertices lepp added
    triangles         int32, shape (t, 3): counter-clockwise vertex indices
    segments          int32, shape (s, 2): mesh edges lying on input segments (or on the
                      convex hull when no segments were given)
    segment_markers   int32, shape (s,): the marker of the input segment each edge lies on
    neighbors         int32, shape (t, 3): neighbors[t, k] is the triangle opposite corner
                      k of triangle t, -1 on the boundary
    triangle_attributes  float64, shape (t,) regional attribute (0 where no region), or None
    complete          bool: every requested criterion was met
    report            dict: what the cleaning did and, after refinement, what is still bad
    trace             dict of arrays (with trace=True), else None
    """

    points: np.ndarray
    triangles: np.ndarray
    segments: np.ndarray
    segment_markers: np.ndarray
    neighbors: np.ndarray
    triangle_attributes: np.ndarray = None
    complete: bool = True
    report: dict = field(default_factory=dict)
    trace: dict = None

    @property
    def n_vertices(self):
        """Number of vertices used by triangles."""
        return int(np.unique(self.triangles).size) if len(self.triangles) else 0

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_arrays(cls, points, triangles, segments=None, segment_markers=None,
                    triangle_attributes=None, report=None, neighbors=None, *,
                    orient="check"):
        """A TriMesh from plain arrays (e.g. a mesh read from a file), validated.

        Parameters
        ----------
        points : array_like of float, shape (n, 2) or (n, 3)
            Finite coordinates; a third column (z) is dropped.
        triangles : array_like of int, shape (t, 3)
            Vertex indices in 0..n-1 (integral floats are accepted), three distinct per
            triangle, counter-clockwise (tested exactly); no two triangles may share an
            edge in the same direction (that is an overlap or a duplicate).
        segments : array_like of int, shape (s, 2), optional
            Vertex indices in 0..n-1, two distinct per segment.
        segment_markers : array_like of int, shape (s,), optional (default 1)
        triangle_attributes : array_like of float, shape (t,), optional
        report : dict, optional
        neighbors : array_like of int, shape (t, 3), optional
            If given it must equal the neighbours computed from the triangles
            (neighbors[t, k] opposite corner k, -1 on the boundary); they are always
            computed.
        orient : {"check", "fix"}
            "check" (default): a clockwise triangle is an error; "fix": clockwise
            triangles are turned counter-clockwise (their corners 1 and 2 swapped).

        Raises
        ------
        lepp.InputError
            Naming what is wrong (the rows in ``exc.items``): shapes, dtypes, non-finite
            points, indices out of range, repeated corners, clockwise or degenerate
            (zero-area) triangles, edges used twice in the same direction, neighbours
            that do not match, marker or attribute counts.
        """
        from .errors import InputError

        if orient not in ("check", "fix"):
            raise InputError(f"orient must be 'check' or 'fix', got {orient!r}")
        pts = _numbers("points", points)
        if pts.ndim != 2 or pts.shape[1] not in (2, 3):
            raise InputError(f"points must have shape (n, 2) or (n, 3), got {pts.shape}")
        pts = np.ascontiguousarray(pts[:, :2])
        bad = np.flatnonzero(~np.isfinite(pts).all(axis=1))
        if bad.size:
            raise InputError(f"points {few(bad)} are not finite (NaN or inf)", bad)
        n = len(pts)
        tri = _indices("triangles", triangles, 3, n)
        rep = np.flatnonzero((tri[:, 0] == tri[:, 1]) | (tri[:, 1] == tri[:, 2]) |
                             (tri[:, 2] == tri[:, 0]))
        if rep.size:
            raise InputError(f"triangles {few(rep)} repeat a vertex", rep)
        sign = _orientation(pts, tri)
        flat = np.flatnonzero(sign == 0)
        if flat.size:
            raise InputError(f"triangles {few(flat)} are degenerate (zero area: their "
                             "corners are collinear)", flat)
        cw = np.flatnonzero(sign < 0)
        if cw.size and orient == "check":
            raise InputError(f"triangles {few(cw)} are clockwise (triangles must be "
                             "counter-clockwise; orient='fix' turns them)", cw)
        if cw.size:
            tri[cw] = tri[cw][:, [0, 2, 1]]
        _check_edges_once(tri)
        nb = triangle_neighbors(tri)
        if neighbors is not None:
            given = _indices("neighbors", neighbors, 3, len(tri), allow_minus_one=True)
            if given.shape != nb.shape:
                raise InputError(f"neighbors must have shape {nb.shape}, got {given.shape}")
            wrong = np.flatnonzero((given != nb).any(axis=1))
            if wrong.size:
                raise InputError(f"neighbors of triangles {few(wrong)} do not match the "
                                 "triangles (neighbors[t, k] is the triangle opposite corner "
                                 "k of t, -1 on the boundary); leave neighbors out to have "
                                 "them computed", wrong)
        seg = (np.zeros((0, 2), np.int32) if segments is None
               else _indices("segments", segments, 2, n))
        zero = np.flatnonzero(seg[:, 0] == seg[:, 1]) if len(seg) else np.zeros(0, int)
        if zero.size:
            raise InputError(f"segments {few(zero)} have zero length (both ends the same "
                             "vertex)", zero)
        if segment_markers is None:
            mk = np.ones(len(seg), np.int32)
        else:
            mk = _numbers("segment_markers", segment_markers).reshape(-1)
            if len(mk) != len(seg):
                raise InputError(f"{len(mk)} segment markers for {len(seg)} segments")
            if not np.all(np.isfinite(mk)) or np.any(mk != np.round(mk)):
                raise InputError("segment_markers must be integers")
            mk = mk.astype(np.int32)
        attrs = None
        if triangle_attributes is not None:
            attrs = _numbers("triangle_attributes", triangle_attributes).reshape(-1)
            if len(attrs) != len(tri):
                raise InputError(f"{len(attrs)} triangle attributes for {len(tri)} "
                                 "triangles")
        return cls(points=pts, triangles=tri, segments=seg, segment_markers=mk,
                   neighbors=nb, triangle_attributes=attrs, report=dict(report or {}))

    # ------------------------------------------------------------------ output
    def to_quadratic(self):
        """6-node (quadratic) triangles: ``(points6, triangles6)``.

        points6: float64 (n + e, 2), this mesh's points followed by one node at the midpoint
        of every edge (shared by the two triangles on it); triangles6: int32 (t, 6), corners
        then the midpoints of the edges opposite corners 0, 1, 2 (the node order of
        Triangle's ``-o2``).  See :func:`lepp.quadratic.to_quadratic`."""
        from .quadratic import to_quadratic
        return to_quadratic(self.points, self.triangles)

    def to_meshio(self):
        """This mesh as a ``meshio.Mesh`` (see :func:`lepp.io.to_meshio`; needs meshio)."""
        from .io.meshio_io import to_meshio
        return to_meshio(self)

    def write(self, path, **kwargs):
        """Write the mesh; the format follows the extension (see :func:`lepp.io.write`)."""
        from .io.meshio_io import write
        return write(self, path, **kwargs)

    def plot(self, ax=None, **kwargs):
        """Draw the mesh with matplotlib (see :func:`lepp.plot.plot`); returns the axes."""
        from .plot import plot
        return plot(self, ax=ax, **kwargs)

    def __repr__(self):
        return (f"TriMesh({len(self.points)} points, {len(self.triangles)} triangles, "
                f"{len(self.segments)} segment edges, complete={self.complete})")


def triangle_neighbors(triangles):
    """neighbors[t, k]: the triangle sharing the edge opposite corner k of triangle t, or
    -1 when that edge is on the boundary (or is not shared consistently)."""
    T = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    t = len(T)
    if t == 0:
        return np.zeros((0, 3), np.int32)
    a = T[:, [1, 2, 0]].ravel()
    b = T[:, [2, 0, 1]].ravel()
    m = int(T.max()) + 1
    fwd = a * m + b
    order = np.argsort(fwd, kind="stable")
    sk = fwd[order]
    rev = b * m + a
    pos = np.minimum(np.searchsorted(sk, rev), len(sk) - 1)
    found = sk[pos] == rev
    return np.where(found, order[pos] // 3, -1).reshape(-1, 3).astype(np.int32)


def _numbers(name, a):
    """a as float64, or InputError if it is not an array of real numbers."""
    from .errors import InputError
    try:
        arr = np.asarray(a)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of numbers: {exc}") from None
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.integer) or
                                   np.issubdtype(arr.dtype, np.floating) or
                                   arr.dtype == bool):
        raise InputError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    return arr.astype(np.float64)


def _indices(name, a, width, n, allow_minus_one=False):
    """a as an int32 (k, width) array of indices in 0..n-1 (or -1), else InputError."""
    from .errors import InputError
    arr = _numbers(name, a)
    if arr.size == 0:
        return np.zeros((0, width), np.int32)
    if arr.ndim != 2 or arr.shape[1] != width:
        raise InputError(f"{name} must have shape (k, {width}), got {arr.shape}")
    bad = np.flatnonzero(~(np.isfinite(arr) & (arr == np.round(arr))).all(axis=1))
    if bad.size:
        raise InputError(f"{name} {few(bad)} are not integers", bad)
    lo = -1 if allow_minus_one else 0
    bad = np.flatnonzero(((arr < lo) | (arr >= n)).any(axis=1))
    if bad.size:
        raise InputError(f"{name} {few(bad)} refer to indices outside {lo}..{n - 1}", bad)
    return arr.astype(np.int32)


def _orientation(pts, tri):
    """Exact sign (+1 counter-clockwise, -1 clockwise, 0 degenerate) of each triangle:
    a float filter (Shewchuk's error bound), the exact predicate where it is unsure.
    The points are scaled by a power of two first (exact) so nothing overflows."""
    if not len(tri):
        return np.zeros(0, np.int8)
    big = float(np.abs(pts).max())
    P = np.ldexp(pts, -int(np.frexp(big)[1])) if big > 0 else pts
    a, b, c = P[tri[:, 0]], P[tri[:, 1]], P[tri[:, 2]]
    left = (a[:, 0] - c[:, 0]) * (b[:, 1] - c[:, 1])
    right = (a[:, 1] - c[:, 1]) * (b[:, 0] - c[:, 0])
    det = left - right
    eps = 2.0 ** -53
    sure = np.abs(det) > (3.0 + 16.0 * eps) * eps * (np.abs(left) + np.abs(right))
    sign = np.where(sure, np.sign(det), 0).astype(np.int8)
    unsure = np.flatnonzero(~sure)
    if unsure.size:
        from .predicates import orient2d
        for t in unsure.tolist():
            d = orient2d(a[t, 0], a[t, 1], b[t, 0], b[t, 1], c[t, 0], c[t, 1])
            sign[t] = 1 if d > 0 else (-1 if d < 0 else 0)
    return sign


def _check_edges_once(tri):
    """InputError if two triangles have the same directed edge (they overlap, or one is
    a duplicate): in a consistently oriented mesh each edge runs once each way."""
    from .errors import InputError
    if not len(tri):
        return
    a = tri[:, [0, 1, 2]].ravel().astype(np.int64)
    b = tri[:, [1, 2, 0]].ravel().astype(np.int64)
    key = a * (int(tri.max()) + 1) + b
    order = np.argsort(key, kind="stable")
    sk = key[order]
    dup = np.flatnonzero(sk[1:] == sk[:-1])
    if dup.size:
        t0, t1 = int(order[dup[0]] // 3), int(order[dup[0] + 1] // 3)
        e = int(order[dup[0]])
        raise InputError(f"triangles {t0} and {t1} both have the edge {int(a[e])} -> "
                         f"{int(b[e])} (they overlap, or one repeats the other)", [t0, t1])
