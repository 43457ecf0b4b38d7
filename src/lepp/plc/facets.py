"""Facets of a PLC: parsing of the input forms, planes, frames and facet triangulations.

Input forms of ``facets`` (DESIGN.md 2b):

* an (m, k) integer array: m facets, each one polygon of k vertices (k = 3: triangles);
* a list whose items are a polygon (a sequence of vertex indices), a list of polygons,
  or a dict ``{"polygons": [ring, ...], "holes": [[x, y, z], ...]}``.

A polygon of three or more vertices is a closed ring; one of two vertices is a segment
and one of one vertex an isolated point inside the facet (TetGen's convention).  Rings
bound the facet, cut it (a ring inside it, a constraint) or bound a hole of it (a ring
around a facet hole point).

The frame of a facet (``frame``): the coordinate axis k on which its Newell normal is
largest is dropped, and the facet is meshed in the (k + 1, k + 2) axis plane, so the 2D
coordinates are *copies* of two 3D coordinates (nothing is rotated) and the projection
is counter-clockwise exactly when the normal's k component is positive.  A point of the
2D mesh is lifted back by keeping those two coordinates and computing the dropped one
from the facet plane (``lift``): exactly the facet's common coordinate when the facet
is axis-aligned, else w = w0 - (n_u (u - u0) + n_v (v - v0)) / n_w with |n_w| >=
|n| / sqrt(3), a well-conditioned division.
"""
import numpy as np

from ..errors import InputError
from ..options import few  # noqa: F401  (re-exported for plc/)
from .._jit import njit
from ..predicates import orient2d


def _int_ring(r, f, p, n):
    try:
        a = np.asarray(r)
    except (TypeError, ValueError):
        raise InputError(f"facet {f}, polygon {p}: not a sequence of vertex indices") from None
    if a.dtype == object or a.ndim != 1:
        raise InputError(f"facet {f}, polygon {p}: not a flat sequence of vertex indices "
                         f"(shape {a.shape})")
    if a.size == 0:
        raise InputError(f"facet {f}, polygon {p} is empty")
    if not np.issubdtype(a.dtype, np.integer):
        if not np.issubdtype(a.dtype, np.number) or not np.all(np.isfinite(a)) \
                or np.any(a != np.round(a)):
            raise InputError(f"facet {f}, polygon {p}: vertex indices must be integers")
    a = a.astype(np.int64)
    bad = a[(a < 0) | (a >= n)]
    if bad.size:
        raise InputError(f"facet {f}, polygon {p} refers to vertices {few(bad)} outside "
                         f"0..{n - 1}", [f])
    return a


def parse_facets(facets, n):
    """(list, None) with [(rings, holes (h, 3) or None)] for every facet (rings: int64
    arrays of input indices), or (None, array (m, k)) for the array form and for a list
    of plain triangles."""
    if facets is None:
        raise InputError("facets are required")
    if isinstance(facets, np.ndarray) and facets.dtype != object:
        if facets.ndim != 2 or facets.shape[1] < 3:
            raise InputError(f"a facet array must have shape (m, k >= 3), got {facets.shape}")
        a = facets
        if not np.issubdtype(a.dtype, np.integer):
            if not np.issubdtype(a.dtype, np.number) or not np.all(np.isfinite(a)) \
                    or np.any(a != np.round(a)):
                raise InputError("facets must hold integer vertex indices")
        a = a.astype(np.int64)
        bad = np.flatnonzero(((a < 0) | (a >= n)).any(axis=1))
        if bad.size:
            raise InputError(f"facets {few(bad)} refer to vertices outside 0..{n - 1}",
                             bad.tolist())
        return None, a
    out = []
    try:
        items = list(facets)
    except TypeError:
        raise InputError("facets must be an (m, k) array or a list of facets") from None
    for f, item in enumerate(items):
        holes = None
        if isinstance(item, dict):
            extra = set(item) - {"polygons", "holes"}
            if extra:
                raise InputError(f"facet {f}: unknown keys {sorted(extra)} (use 'polygons' "
                                 "and 'holes')")
            if "polygons" not in item:
                raise InputError(f"facet {f}: a dict facet needs 'polygons'")
            rings = item["polygons"]
            if isinstance(rings, np.ndarray) and rings.dtype != object and rings.ndim == 1:
                rings = [rings]
            rings = [_int_ring(r, f, p, n) for p, r in enumerate(rings)]
            if item.get("holes") is not None and len(item["holes"]):
                try:
                    holes = np.array(item["holes"], np.float64).reshape(-1, 3)
                except (TypeError, ValueError):
                    raise InputError(f"facet {f}: holes must be (h, 3) points") from None
                if not np.all(np.isfinite(holes)):
                    raise InputError(f"facet {f}: hole points are not finite", [f])
        else:
            seq = item
            nested = False
            try:
                nested = len(seq) > 0 and all(
                    isinstance(r, (list, tuple, np.ndarray)) for r in seq)
            except TypeError:
                raise InputError(f"facet {f}: not a polygon, a list of polygons or a dict"
                                 ) from None
            if isinstance(seq, np.ndarray) and seq.ndim == 1 and seq.dtype != object:
                nested = False
            rings = ([_int_ring(r, f, p, n) for p, r in enumerate(seq)] if nested
                     else [_int_ring(seq, f, 0, n)])
        if not rings:
            raise InputError(f"facet {f} has no polygon", [f])
        out.append((rings, holes))
    if out and all(len(r) == 1 and len(r[0]) == 3 and h is None for r, h in out):
        return None, np.array([r[0] for r, _ in out], np.int64).reshape(-1, 3)
    return out, None


# --------------------------------------------------------------------------- geometry
def newell(P, ring):
    """Newell's normal of a closed ring (twice its vector area), float64 (3,)."""
    q = P[ring]
    r = np.roll(q, -1, axis=0)
    return np.array([np.sum((q[:, 1] - r[:, 1]) * (q[:, 2] + r[:, 2])),
                     np.sum((q[:, 2] - r[:, 2]) * (q[:, 0] + r[:, 0])),
                     np.sum((q[:, 0] - r[:, 0]) * (q[:, 1] + r[:, 1]))])


def newell_many(P, T):
    """Newell normals of the polygons of an (m, k) index array (vectorised)."""
    q = P[T]                       # (m, k, 3)
    r = np.roll(q, -1, axis=1)
    return np.stack([np.sum((q[..., 1] - r[..., 1]) * (q[..., 2] + r[..., 2]), axis=1),
                     np.sum((q[..., 2] - r[..., 2]) * (q[..., 0] + r[..., 0]), axis=1),
                     np.sum((q[..., 0] - r[..., 0]) * (q[..., 1] + r[..., 1]), axis=1)],
                    axis=1)


@njit(refcount=False)
def collinear(P, idx):
    """All points P[idx] lie on one line (or coincide), exactly (orient2d on the three
    axis planes: three 3D points are collinear iff all three projections are)."""
    n = idx.shape[0]
    a = idx[0]
    b = -1
    for t in range(1, n):
        c = idx[t]
        if P[c, 0] != P[a, 0] or P[c, 1] != P[a, 1] or P[c, 2] != P[a, 2]:
            b = c
            break
    if b < 0:
        return True
    for t in range(n):
        c = idx[t]
        for k in range(3):
            i = (k + 1) % 3
            j = (k + 2) % 3
            if orient2d(P[a, i], P[a, j], P[b, i], P[b, j], P[c, i], P[c, j]) != 0.0:
                return False
    return True


def frame(normal):
    """(k, i, j, sign): dropped axis k, kept axes i = k+1, j = k+2 (mod 3), and +1 when
    the facet is counter-clockwise in the (i, j) plane."""
    k = int(np.argmax(np.abs(normal)))
    return k, (k + 1) % 3, (k + 2) % 3, (1 if normal[k] > 0 else -1)


def lift(uv, k, normal, origin, flat):
    """3D points of the facet plane from their kept coordinates uv (m, 2) (see the module
    docstring); `flat` is the facet's common k coordinate when it is axis-aligned."""
    i, j = (k + 1) % 3, (k + 2) % 3
    out = np.empty((len(uv), 3))
    out[:, i] = uv[:, 0]
    out[:, j] = uv[:, 1]
    if flat is not None:
        out[:, k] = flat
    else:
        out[:, k] = origin[k] - (normal[i] * (uv[:, 0] - origin[i])
                                 + normal[j] * (uv[:, 1] - origin[j])) / normal[k]
    return out
