"""Convex hull of the input vertices (exact orientation): the hull edges are recovered
first, which undoes the bounding triangle.  Akl-Toussaint filter, then monotone chain."""
import numpy as np

from .._jit import njit
from ..predicates import orient2d


@njit
def convex_hull(P, idx):
    """Strictly convex hull vertices (counter-clockwise) of P[idx] by the monotone chain.

    `idx` must be sorted lexicographically by (x, y) and free of duplicates.  Exact
    orientation; collinear points are dropped.  Returns the hull as an int32 array (empty
    if all points are collinear).
    """
    n = idx.shape[0]
    H = np.empty(2 * n + 1, np.int32)
    k = 0
    for i in range(n):
        p = idx[i]
        while k >= 2 and orient2d(P[H[k - 2], 0], P[H[k - 2], 1], P[H[k - 1], 0],
                                  P[H[k - 1], 1], P[p, 0], P[p, 1]) <= 0.0:
            k -= 1
        H[k] = p
        k += 1
    lower = k + 1
    for i in range(n - 2, -1, -1):
        p = idx[i]
        while k >= lower and orient2d(P[H[k - 2], 0], P[H[k - 2], 1], P[H[k - 1], 0],
                                      P[H[k - 1], 1], P[p, 0], P[p, 1]) <= 0.0:
            k -= 1
        H[k] = p
        k += 1
    k -= 1  # the last point repeats the first
    if k < 3:
        return H[:0].copy()
    return H[:k].copy()


@njit
def hull_candidates(P, idx):
    """Drop the points of P[idx] strictly inside the octagon of their extreme points
    (Akl-Toussaint): none of them can be a hull vertex.  Exact orientation."""
    n = idx.shape[0]
    ext = np.empty(8, np.int64)
    best = np.empty(8)
    for k in range(8):
        ext[k] = idx[0]
    px = P[idx[0], 0]
    py = P[idx[0], 1]
    # directions, counter-clockwise: -x, -(x+y), -y, x-y, x, x+y, y, y-x
    best[0] = -px
    best[1] = -(px + py)
    best[2] = -py
    best[3] = px - py
    best[4] = px
    best[5] = px + py
    best[6] = py
    best[7] = py - px
    for i in range(1, n):
        v = idx[i]
        x = P[v, 0]
        y = P[v, 1]
        vals = (-x, -(x + y), -y, x - y, x, x + y, y, y - x)
        for k in range(8):
            if vals[k] > best[k]:
                best[k] = vals[k]
                ext[k] = v
    poly = np.empty(8, np.int64)
    m = 0
    for k in range(8):
        if m == 0 or ext[k] != poly[m - 1]:
            poly[m] = ext[k]
            m += 1
    if m > 1 and poly[m - 1] == poly[0]:
        m -= 1
    keep = np.ones(n, np.bool_)
    if m >= 3:
        for i in range(n):
            v = idx[i]
            inside = True
            for k in range(m):
                a = poly[k]
                b = poly[(k + 1) % m]
                if orient2d(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[v, 0], P[v, 1]) <= 0.0:
                    inside = False
                    break
            if inside:
                keep[i] = False
    return idx[keep]
