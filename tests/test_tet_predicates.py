"""The 3D engine's geometric decisions against explicit references.

* the symbolic perturbation of tet/geometry.py (``in_sphere``) equals the sign of the
  5 x 5 lifted determinant with each vertex v lifted by an explicit eps^(N - v), computed
  in rational arithmetic, on cospherical and coplanar configurations where the unperturbed
  determinant is zero;
* ``vol6`` is det(b - a, c - a, d - a), exactly;
* the Hilbert keys of tet/delaunay.py visit a full grid cell by cell (consecutive cells
  are face neighbours) and are a bijection.
"""
import itertools
from fractions import Fraction

import numpy as np
import pytest

from lepp.tet.geometry import in_sphere, vol6
from lepp.tet.delaunay import hilbert_keys


def _det(M):
    """Exact determinant (Fractions / ints) by elimination."""
    M = [list(map(Fraction, row)) for row in M]
    n = len(M)
    det = Fraction(1)
    for c in range(n):
        piv = next((r for r in range(c, n) if M[r][c] != 0), None)
        if piv is None:
            return Fraction(0)
        if piv != c:
            M[c], M[piv] = M[piv], M[c]
            det = -det
        det *= M[c][c]
        for r in range(c + 1, n):
            f = M[r][c] / M[c][c]
            for k in range(c, n):
                M[r][k] -= f * M[c][k]
    return det


def _lifted_sign(P, ids, eps):
    """Sign of det of rows (x, y, z, |p|^2 + eps^(N - id), 1), rows in `ids` order."""
    N = 64
    rows = []
    for v in ids:
        x, y, z = (Fraction(float(c)) for c in P[v])
        w = x * x + y * y + z * z + (eps ** (N - v) if eps else 0)
        rows.append([x, y, z, w, 1])
    d = _det(rows)
    return (d > 0) - (d < 0)


ID = np.arange(64, dtype=np.int32)   # the perturbation order: by vertex number here


def _positive(P, a, b, c, d):
    return (b, a, c, d) if vol6(P, a, b, c, d) < 0 else (a, b, c, d)


def _sphere_points():
    # all integer points on the sphere x^2 + y^2 + z^2 = 9 (cospherical, many coplanar)
    pts = [p for p in itertools.product(range(-3, 4), repeat=3) if sum(x * x for x in p) == 9]
    return np.array(pts, np.float64)


def test_vol6_sign_convention():
    P = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float64)
    assert vol6(P, 0, 1, 2, 3) == 1.0
    assert vol6(P, 1, 0, 2, 3) == -1.0
    assert vol6(P, 0, 1, 2, 0) == 0.0


def test_unperturbed_sign_is_the_lifted_determinant():
    rng = np.random.default_rng(3)
    P = rng.integers(-5, 6, size=(40, 3)).astype(np.float64)
    checked = 0
    for _ in range(300):
        a, b, c, d, e = rng.choice(40, 5, replace=False)
        if vol6(P, a, b, c, d) == 0:
            continue
        a, b, c, d = _positive(P, a, b, c, d)
        s0 = _lifted_sign(P, (b, a, c, d, e), 0)
        if s0 != 0:
            assert in_sphere(P, ID, a, b, c, d, e) == s0
            checked += 1
    assert checked > 100


@pytest.mark.parametrize("seed", range(4))
def test_perturbation_matches_explicit_eps(seed):
    """On cospherical 5-tuples (exact zero), in_sphere is the sign of the perturbed
    determinant for a small explicit eps, for any assignment of ids."""
    S = _sphere_points()
    rng = np.random.default_rng(seed)
    eps = Fraction(1, 2 ** 60)
    checked = 0
    for _ in range(60):
        m = 5
        pick = rng.choice(len(S), m, replace=False)
        ids = rng.choice(40, m, replace=False)      # arbitrary vertex ids
        P = np.zeros((40, 3))
        P[ids] = S[pick]
        a, b, c, d, e = (int(i) for i in ids)
        if vol6(P, a, b, c, d) == 0:
            continue
        a, b, c, d = _positive(P, a, b, c, d)
        assert _lifted_sign(P, (b, a, c, d, e), 0) == 0     # cospherical
        expect = _lifted_sign(P, (b, a, c, d, e), eps)
        assert expect != 0
        assert in_sphere(P, ID, a, b, c, d, e) == expect
        checked += 1
    assert checked > 20


def test_perturbation_with_coplanar_fifth_point():
    """e in the plane of a face and on the circle of that face: the cofactor of the
    vertex off the plane is zero, so the next id decides."""
    P = np.zeros((10, 3))
    # a square in the plane z = 0 (cocircular) and a vertex above it
    P[[2, 5, 7, 9]] = [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    P[[3, 8]] = [[0, 0, 1], [0, 0, -1]]
    eps = Fraction(1, 2 ** 60)
    for top in (3, 8):
        for e in (2, 5, 7, 9):
            face = [v for v in (2, 5, 7, 9) if v != e][:3]
            a, b, c, d = _positive(P, face[0], face[1], face[2], top)
            expect = _lifted_sign(P, (b, a, c, d, e), eps)
            assert expect != 0
            assert in_sphere(P, ID, a, b, c, d, e) == expect


def test_perturbation_is_consistent_across_a_face():
    """For e in the plane of a shared face (a, b, c) and on its circle, the two
    tetrahedra on either side decide alike (the property that keeps cavities free of
    flat tetrahedra)."""
    P = np.zeros((12, 3))
    P[[1, 4, 6, 10]] = [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    P[[3, 11]] = [[0.25, 0.5, 2], [-0.5, 0.125, -3]]
    for e in (1, 4, 6, 10):
        face = [v for v in (1, 4, 6, 10) if v != e]
        up = in_sphere(P, ID, *_positive(P, *face, 3), e)
        down = in_sphere(P, ID, *_positive(P, *face, 11), e)
        assert up == down


@pytest.mark.parametrize("bits", [1, 2, 3])
def test_hilbert_keys_walk_the_grid(bits):
    side = 1 << bits
    g = np.arange(side, dtype=np.float64)
    X = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    keys = hilbert_keys(X, bits)
    assert sorted(keys.tolist()) == list(range(side ** 3))
    path = X[np.argsort(keys)]
    steps = np.abs(np.diff(path, axis=0)).sum(axis=1)
    assert np.all(steps == 1.0)
