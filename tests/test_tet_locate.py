"""tet/recover.locate_points (issue 14): the candidate search gives exactly the brute
force's answer (kept here as the reference: every point against every tetrahedron),
on the meshes of real recoveries, for points on vertices, edges and faces (ties), on
the planes of flat tetrahedra, inside and outside; and recovery is unchanged by it."""
import numpy as np

import lepp
from lepp.tet import recover
from plc3d_shapes import box_with_cavity, two_regions, rotated_tunnel
from test_tet_plc_large import torus


def brute_force(P, tets, Q):
    """The former locate_points, verbatim: every tetrahedron for each point."""
    out = np.full(len(Q), -1, np.int64)
    if len(tets) == 0:
        return out
    X = [P[tets[:, k]] for k in range(4)]

    def vol(a, b, c, d):
        return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a)
    D = vol(*X)
    ok = D != 0.0
    for i, q in enumerate(np.asarray(Q, np.float64)):
        qq = np.broadcast_to(q, X[0].shape)
        lam = np.stack([vol(*[qq if j == k else X[j] for j in range(4)]) for k in range(4)],
                       axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            worst = np.where(ok, (lam / np.where(ok, D, 1.0)[:, None]).min(axis=1), -np.inf)
        t = int(np.argmax(worst))
        if worst[t] >= -1e-12:
            out[i] = t
    return out


def _recorded_calls(runs):
    """(P, tets, Q) of every locate_points call made by the runs (callables)."""
    calls = []
    fast = recover.locate_points

    def spy(P, tets, Q):
        calls.append((P.copy(), np.array(tets), np.array(Q, np.float64).reshape(-1, 3)))
        return fast(P, tets, Q)
    recover.locate_points = spy
    try:
        for run in runs:
            assert run().complete
    finally:
        recover.locate_points = fast
    return calls


def _probes(P, T, Q, rng, k=120):
    """The recorded points, tetrahedron vertices, edge midpoints, face centroids, points
    on faces and edges (a zero coordinate), inside, in and around the box, and points on
    the planes of flat tetrahedra far from them."""
    X = P[T]
    t = rng.integers(0, len(T), k)
    w = rng.random((k, 4))
    w[: k // 3, 0] = 0.0                       # on a face
    w[k // 3: 2 * k // 3, :2] = 0.0            # on an edge
    w /= w.sum(1, keepdims=True)
    lo, hi = P.min(0), P.max(0)
    pts = [Q, X[t[:20]].reshape(-1, 3), X[t, :2].mean(1), X[t, 1:].mean(1),
           (w[:, :, None] * X[t]).sum(1), rng.uniform(lo - 0.2 * (hi - lo),
                                                      hi + 0.2 * (hi - lo), (k, 3))]
    D = np.abs(recover._vol(*[X[:, j] for j in range(4)]))
    flat = np.flatnonzero((D > 0) & (D < 1e-12))[:20]
    for f in flat:        # in the plane of a flat tetrahedron, a few of its sizes away
        a, b, c = X[f, 0], X[f, 1], X[f, 2]
        pts.append(a + np.outer([-3.0, 2.0, 5.0], b - a) + np.outer([4.0, -2.0, 1.0], c - a))
    return np.concatenate(pts)


def _torus():
    return lepp.tetrahedralize(*torus(40, 12)[:2], optimize=False)


def test_locate_points_matches_brute_force():
    runs = [_torus] + [lambda f=f: lepp.tetrahedralize(**f()[0], optimize=False)
                       for f in (box_with_cavity, two_regions, rotated_tunnel)]
    calls = _recorded_calls(runs)
    assert len(calls) >= 5 and max(len(c[1]) for c in calls) > 2000
    rng = np.random.default_rng(14)
    found = ties = 0
    for P, T, Q in calls:
        Z = _probes(P, T, Q, rng)
        ref = brute_force(P, T, Z)
        got = recover.locate_points(P, T, Z)
        assert got.dtype == np.int64 and np.array_equal(got, ref)
        found += int(np.sum(ref >= 0))
        ties += len(Z)
    assert found > 2000 and ties - found > 200     # both inside and outside exercised
    # the flat-tetrahedron path was taken (the torus's planar quadrilaterals)
    P, T, _ = calls[0]
    D = np.abs(recover._vol(*[P[T[:, j]] for j in range(4)]))
    assert np.sum((D > 0) & (D < 1e-12)) > 100
    # empty inputs
    assert len(recover.locate_points(P, T, np.zeros((0, 3)))) == 0
    assert np.array_equal(recover.locate_points(P, T[:0], Z[:3]), [-1, -1, -1])


def test_recovery_unchanged_with_brute_force_location():
    """The torus with coplanar merging (its interior Steiner points are placed by
    locate_points, hundreds of trial points in one call): the same mesh with the
    brute force."""
    out = []
    calls = _recorded_calls([lambda: out.append(_torus()) or out[-1]])
    assert len(calls[0][2]) > 100
    fast = recover.locate_points
    recover.locate_points = brute_force
    try:
        m2 = _torus()
    finally:
        recover.locate_points = fast
    m = out[0]
    assert np.array_equal(m.points, m2.points) and np.array_equal(m.tets, m2.tets)
