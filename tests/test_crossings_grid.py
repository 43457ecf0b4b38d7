"""segment_crossings' grid broad phase finds exactly the pairs a brute force finds."""
from fractions import Fraction

import numpy as np
import pytest

from lepp.tri.crossings import segment_crossings


def _orient(p, q, r):
    return (Fraction(q[0]) - Fraction(p[0])) * (Fraction(r[1]) - Fraction(p[1])) - \
        (Fraction(q[1]) - Fraction(p[1])) * (Fraction(r[0]) - Fraction(p[0]))


def brute_pairs(xy, seg):
    out = set()
    for i in range(len(seg)):
        a, b = seg[i]
        for j in range(i + 1, len(seg)):
            c, d = seg[j]
            if len({a, b, c, d}) < 4:
                continue
            o1, o2 = _orient(xy[a], xy[b], xy[c]), _orient(xy[a], xy[b], xy[d])
            o3, o4 = _orient(xy[c], xy[d], xy[a]), _orient(xy[c], xy[d], xy[b])
            if o1 * o2 < 0 and o3 * o4 < 0:
                out.add((i, j))
    return out


def _soup(rng, kind, n):
    if kind == "uniform":
        xy = rng.random((2 * n, 2))
    elif kind == "short":  # many short segments, a few long ones
        c = rng.random((n, 2))
        d = c + rng.normal(0, 0.01, (n, 2))
        xy = np.vstack([c, d])
        xy[: 6] = [[0, 0], [0, 1], [1, 0], [1, 1], [0.5, 0], [0.5, 1]]
    elif kind == "axis":  # horizontal and vertical segments on a coarse lattice
        xy = np.round(rng.random((2 * n, 2)) * 8) / 8
        half = n // 2
        xy[n: n + half, 1] = xy[:half, 1]
        xy[n + half:, 0] = xy[half:n, 0]
    elif kind == "far":  # far from the origin
        xy = 1e7 + rng.random((2 * n, 2)) * 1e-3
    else:  # jagged ring: bounding boxes overlap a lot, crossings are few
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = 1 + 0.05 * rng.standard_normal(n)
        xy = np.c_[r * np.cos(a), r * np.sin(a)]
        seg = np.c_[np.arange(n), np.roll(np.arange(n), -1)]
        return xy, seg
    seg = np.c_[np.arange(n), np.arange(n, 2 * n)]
    keep = np.any(xy[seg[:, 0]] != xy[seg[:, 1]], axis=1)
    return xy, seg[keep]


@pytest.mark.parametrize("kind", ["uniform", "short", "axis", "far", "ring"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_grid_finds_the_brute_force_pairs(kind, seed):
    rng = np.random.default_rng(seed)
    xy, seg = _soup(rng, kind, 60)
    ci, cj = segment_crossings(xy, seg.astype(np.int64))[:2]
    got = list(zip(ci.tolist(), cj.tolist()))
    assert len(got) == len(set(got)), "a pair reported twice"
    assert set(got) == brute_pairs(xy, seg.tolist())
