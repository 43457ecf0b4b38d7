"""Property-based tests of lepp.tetrahedralize: random and degenerate point sets.

Points on a small integer lattice (so that coplanar, collinear, cospherical and
duplicate points are the rule, not the exception), scaled and shifted, and judged by the
independent checker (brute force on the smallest).  A set that is all coplanar must
raise InputError, and nothing else may fail.
"""
import numpy as np
import pytest

from hypothesis import given, strategies as st

import lepp  # noqa: E402
from lepp.tet.check import check_tetmesh, orient3d_sign  # noqa: E402


def _all_coplanar(X):
    """Exactly: no four of the points span a volume (then no three do with the first)."""
    U = np.unique(X, axis=0)
    if len(U) < 4:
        return True
    a, rest = U[0], U[1:]
    n = len(rest)
    A = np.repeat(a[None], n, 0)
    for j in range(n):
        for k in range(j + 1, n):
            s, _ = orient3d_sign(A, np.repeat(rest[j][None], n, 0),
                                 np.repeat(rest[k][None], n, 0), rest)
            if np.any(s != 0):
                return False
    return True


lattice = st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4), st.integers(0, 4)),
                   min_size=4, max_size=60)


@given(pts=lattice, scale=st.sampled_from([1e-9, 1e-3, 1.0, 3.0, 1e9]),
       offset=st.sampled_from([0.0, 0.5, 1e4]))
def test_lattice_points(pts, scale, offset):
    X = (np.array(pts, np.float64) + offset) * scale
    if _all_coplanar(X):
        with pytest.raises(lepp.InputError, match="coplanar"):
            lepp.tetrahedralize(X)
        return
    m = lepp.tetrahedralize(X)
    check_tetmesh(m.points, m.tets, m.neighbors, m.faces, input_points=X,
                  merged=m.report.get("duplicates"), brute_force=len(np.unique(X, axis=0)) <= 16)


@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(4, 400),
       flat=st.sampled_from([0, 1, 2]))
def test_random_points(seed, n, flat):
    """Uniform points, some snapped to a few planes (flat=1) or to a coarse grid (2)."""
    rng = np.random.default_rng(seed)
    X = rng.random((n, 3))
    if flat == 1:
        X[rng.random(n) < 0.5, 2] = 0.0
        X[rng.random(n) < 0.3, 0] = 1.0
    elif flat == 2:
        X = np.round(X * 3) / 3
    if _all_coplanar(X):
        with pytest.raises(lepp.InputError):
            lepp.tetrahedralize(X)
        return
    m = lepp.tetrahedralize(X)
    check_tetmesh(m.points, m.tets, m.neighbors, m.faces, input_points=X,
                  merged=m.report.get("duplicates"), brute_force=False)
