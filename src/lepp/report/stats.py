"""Statistics shared by the reports and the benchmarks (``benchmarks/_harness.py``).

One place for the numbers both publish, so a report and a benchmark table computed from
the same meshes and timings agree: medians of timings, geometric means of ratios, the
smallest angle, the smallest-angle classes of the paper's figure 8, aspect ratios, and
the per-mesh counts the report tabulates.

Exemption is not decided here: a triangle is exempt (not held to the angle bound) only
when the mesh's own report says so (``report["small_input_angle_triangles"]``, the
kernel's one definition); :func:`mesh_stats` takes that list, and a mesh without one
(Triangle's output) has no exempt triangle.
"""
from __future__ import annotations

import math
import statistics

import numpy as np

from lepp.quality import triangle_angles

__all__ = ["ANGLE_TOL", "median", "geometric_mean", "min_angle", "angle_class_counts",
           "aspect_ratios", "mesh_stats"]

ANGLE_TOL = 1e-6               # degrees, for "angle >= e" tests on floating output


def median(values):
    """Median of a non-empty sequence of numbers (timings: the median of warm runs)."""
    return statistics.median(values)


def geometric_mean(values, empty=None):
    """Geometric mean of the finite positive values (None, non-finite and non-positive
    entries are left out); ``empty`` when none is left."""
    vals = [float(v) for v in values if v is not None and math.isfinite(v) and v > 0]
    if not vals:
        return empty
    return math.exp(sum(math.log(v) for v in vals) / len(vals))


def min_angle(points, triangles):
    """Smallest angle (degrees) over all triangles, None for an empty mesh."""
    if len(triangles) == 0:
        return None
    return float(triangle_angles(points, triangles).min())


def angle_class_counts(min_angles, e):
    """Counts of triangles whose smallest angle lies in [0,10), [10,20), [20,e) degrees
    (the classes of the paper's figure 8 and of lepp's trace), int array of shape (3,)."""
    return np.histogram(np.asarray(min_angles, float), [0.0, 10.0, 20.0, e - ANGLE_TOL])[0]


def aspect_ratios(points, triangles):
    """Longest edge over smallest height of each triangle, float64 shape (t,)."""
    P = np.asarray(points, np.float64)[np.asarray(triangles)]
    l2 = np.stack([((P[:, (k + 1) % 3] - P[:, k]) ** 2).sum(axis=1) for k in range(3)], axis=1)
    d1 = P[:, 1] - P[:, 0]
    d2 = P[:, 2] - P[:, 0]
    a2 = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    return l2.max(axis=1) / a2


def mesh_stats(points, triangles, segments, n_input, e, exempt=None):
    """Counts and angles of a mesh (lepp's or Triangle's), judged the same way.

    ``exempt``: indices of the triangles the mesh's producer exempts from the bound
    ``e`` (lepp: ``report["small_input_angle_triangles"]``); None or empty: none.
    ``min_free`` is the smallest angle over the other triangles, ``bad`` the number of
    other triangles with an angle below ``e``.  Vertices with index >= ``n_input`` are
    inserted; on a segment when an edge of ``segments`` ends there.
    """
    points = np.asarray(points, np.float64)
    T = np.asarray(triangles, np.int64).reshape(-1, 3)
    segments = np.asarray(segments, np.int64).reshape(-1, 2)
    nt = len(T)
    ang = triangle_angles(points, T).min(axis=1) if nt else np.zeros(0)
    ex = np.zeros(nt, bool)
    if exempt is not None and len(exempt):
        ex[np.asarray(exempt, np.int64)] = True
    used = np.unique(T)
    inserted = used[used >= n_input]
    on_seg = np.zeros(len(points), bool)
    on_seg[segments.ravel()] = True
    bad = (ang < e - ANGLE_TOL) & ~ex
    return {
        "vertices": int(len(used)),
        "triangles": int(nt),
        "min_angle": float(ang.min()) if nt else float("nan"),
        "min_free": float(ang[~ex].min()) if (~ex).any() else float("inf"),
        "bad": int(bad.sum()),
        "bad_frac": float(bad.mean()) if nt else 0.0,
        "exempt": int(ex.sum()),
        "inserted": int(len(inserted)),
        "inserted_boundary": int(on_seg[inserted].sum()),
        "inserted_interior": int((~on_seg[inserted]).sum()),
    }
