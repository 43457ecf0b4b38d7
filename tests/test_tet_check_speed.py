"""check_plc_tetmesh's facet coverage (9) on long thin triangle facets (issue 14): its
grid fast path (lepp.tet.check._triangle_facets) takes every triangle facet, whatever
its extent, and enumerates only the grid cells the facet meets.  On strip_plate's fans
of 1 x 1/30 triangles, rotated so that no facet is axis-aligned: the fast path passes
every facet of a good mesh (none is left to the one-by-one loop) with the faces a brute
force over all boundary faces gives, and a face missing from a long thin facet or one
added on it is still caught, with the loop's verdict."""
import numpy as np
import pytest

import lepp
import lepp.tet.check as C
from lepp.tet.check import TetCheckError, check_plc_tetmesh

from test_tet_floor import strip_plate

N = 30


def _rotation(a, b, c):
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
    return rz @ ry @ rx


@pytest.fixture(scope="module")
def plate():
    kw, vol = strip_plate(N)
    kw["vertices"] = kw["vertices"] @ _rotation(0.3, 0.7, 1.1).T
    m = lepp.tetrahedralize(**kw, max_volume=vol / 1000, optimize=False,
                            merge_coplanar=False)
    assert m.complete, m.report.get("reason")
    return m, kw, vol


def _verdict(*args, **kw):
    try:
        check_plc_tetmesh(*args, **kw)
        return "pass", None
    except TetCheckError as e:
        return e.check, e.items


def _both(monkeypatch, *args, **kw):
    """(verdict with the fast path, the facets it passed), (verdict of the loop alone)."""
    got = {}
    orig = C._triangle_facets

    def spy(*a):
        got["ok"] = set(orig(*a))
        return got["ok"]
    monkeypatch.setattr(C, "_triangle_facets", spy)
    fast = _verdict(*args, **kw)
    monkeypatch.setattr(C, "_triangle_facets", lambda *a: set())
    slow = _verdict(*args, **kw)
    monkeypatch.setattr(C, "_triangle_facets", orig)
    return fast, got.get("ok"), slow


def _brute_faces(P, T, V, F, tol):
    """For every triangle facet, the boundary faces (as sorted vertex triples) that pass
    the fast path's tests (in the widened box, vertices within tol of the plane,
    centroid inside within 1e-9 of the heights), each face tested against every facet."""
    S = np.sort(np.concatenate([T[:, [1, 2, 3]], T[:, [0, 2, 3]], T[:, [0, 1, 3]],
                                T[:, [0, 1, 2]]]), axis=1)
    u, c = np.unique(S, axis=0, return_counts=True)
    B = u[c == 1]
    A_, B_, C_ = P[B[:, 0]], P[B[:, 1]], P[B[:, 2]]
    cen = (A_ + B_ + C_) / 3
    out = []
    for f in F:
        X = V[f]
        lo, hi = X.min(axis=0) - tol, X.max(axis=0) + tol
        nrm = np.cross(X[1] - X[0], X[2] - X[0])
        a2 = np.linalg.norm(nrm)
        nrm = nrm / a2
        ok = np.ones(len(B), bool)
        for Y in (A_, B_, C_):
            ok &= np.all(Y >= lo, axis=1) & np.all(Y <= hi, axis=1)
            ok &= np.abs((Y - X[0]) @ nrm) <= tol
        for p, q in ((0, 1), (1, 2), (2, 0)):
            ok &= np.cross(X[q] - X[p], cen - X[p]) @ nrm >= -1e-9 * a2
        out.append({tuple(x) for x in B[ok].tolist()})
    return out


def test_long_thin_facets_take_the_fast_path(monkeypatch, plate):
    m, kw, vol = plate
    V, F = kw["vertices"], kw["facets"]
    assert len(F) == 8 * N + 4
    X = V[np.array(F)]
    L2 = np.max([((X[:, i] - X[:, i - 1]) ** 2).sum(1) for i in range(3)], axis=0)
    a2 = np.linalg.norm(np.cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]), axis=1)
    thin = L2 / a2 >= 20                      # longest edge / smallest height >= 20
    ext = np.sort(np.ptp(X, axis=1), axis=1)
    assert thin.sum() >= 4 * N and (ext[thin, 1] > 5 * a2[thin] / np.sqrt(L2[thin])).all()
    fast, ok, slow = _both(monkeypatch, m.points, m.tets, m.neighbors, V, F, volume=vol,
                           delaunay=False)
    assert fast == slow == ("pass", None)
    assert ok == set(range(len(F)))          # none left to the loop
    # the fast path's faces are the brute force's (a face the grid missed would leave
    # its facet short: not passed)
    tol = 1e-9 * float(np.linalg.norm(np.ptp(V, axis=0)))
    P, T = m.points, m.tets.astype(np.int64)
    S = np.sort(np.concatenate([T[:, [1, 2, 3]], T[:, [0, 2, 3]], T[:, [0, 1, 3]],
                                T[:, [0, 1, 2]]]), axis=1)
    faces, cnt = np.unique(S, axis=0, return_counts=True)
    A, B, Cc = P[faces[:, 0]], P[faces[:, 1]], P[faces[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(B - A, Cc - A), axis=1)
    covered = np.zeros(len(faces), bool)
    got = C._triangle_facets(V, np.array(F, np.int64), np.arange(len(F)), faces, A, B, Cc,
                             (A + B + Cc) / 3, area, cnt == 1, covered, tol, tol * 1e9)
    assert got == set(range(len(F)))
    ref = _brute_faces(P, T, V, F, tol)
    assert all(len(r) >= 2 for r in ref[2 * N:4 * N])      # the top's facets are split
    face_area = dict(zip(map(tuple, faces.tolist()), area))
    for f, r in zip(F, ref):
        X = V[f]
        fa = 0.5 * np.linalg.norm(np.cross(X[1] - X[0], X[2] - X[0]))
        assert abs(sum(face_area[x] for x in r) - fa) <= 1e-9 * fa
    bnd = {tuple(x) for x in faces[cnt == 1].tolist()}
    assert {tuple(x) for x in faces[covered].tolist()} == set().union(*ref) == bnd


def _facet_face(m, kw, k):
    """A boundary face of facet k and the tet that owns it."""
    P, T = m.points, m.tets.astype(np.int64)
    X = kw["vertices"][kw["facets"][k]]
    nrm = np.cross(X[1] - X[0], X[2] - X[0])
    nrm /= np.linalg.norm(nrm)
    for t in np.flatnonzero((m.neighbors < 0).any(axis=1)):
        for j in np.flatnonzero(m.neighbors[t] < 0):
            f = np.delete(T[t], j)
            Y = P[f]
            if np.abs((Y - X[0]) @ nrm).max() > 1e-12:
                continue
            q = Y.mean(axis=0)
            if all(np.cross(X[(i + 1) % 3] - X[i], q - X[i]) @ nrm > 0 for i in range(3)):
                return t, f
    raise AssertionError(f"no boundary face on facet {k}")


def test_missing_face_on_a_long_thin_facet(monkeypatch, plate):
    m, kw, vol = plate
    k = 3 * N                                # a thin top facet, in the middle
    t, _ = _facet_face(m, kw, k)
    T = np.delete(m.tets, t, axis=0)
    fast, ok, slow = _both(monkeypatch, m.points, T, None, kw["vertices"], kw["facets"],
                           volume=vol, delaunay=False)
    assert fast[0] == slow[0] == "facets" and fast == slow
    assert k in {x[0] for x in fast[1]} and k not in ok


def test_extra_face_on_a_long_thin_facet(monkeypatch, plate):
    # a tet (a, b, q, d) over a boundary face (a, b, c) of the facet, q its centroid (on
    # the facet), d inside the tet below: its face (a, b, q) lies on the facet, a second
    # cover of part of it; the boundary still closes up (the tet's own four faces)
    m, kw, vol = plate
    k = 3 * N + 1
    t, (a, b, _) = _facet_face(m, kw, k)
    P = m.points
    q = P[np.delete(m.tets[t], np.flatnonzero(m.neighbors[t] < 0)[0])].mean(axis=0)
    d = P[m.tets[t]].mean(axis=0)
    P2 = np.vstack([P, q, d])
    new = np.array([a, b, len(P), len(P) + 1])
    if np.linalg.det(P2[new[1:]] - P2[new[0]]) < 0:
        new = new[[1, 0, 2, 3]]
    T = np.vstack([m.tets, new])
    fast, ok, slow = _both(monkeypatch, P2, T, None, kw["vertices"], kw["facets"],
                           volume=None, delaunay=False)
    assert fast[0] == slow[0] == "facets" and fast == slow
    assert k in {x[0] for x in fast[1]} and k not in ok


def test_grid_cells_of_a_long_thin_facet():
    # a triangle 1 long, 1e-3 wide, along a diagonal: its box meets (1 / h)^3 cells of
    # the grid (h = 0.01), the enumeration about 1 / h; every point within tol of the
    # triangle (and within 1e-9 of its heights) lies in an enumerated cell
    rng = np.random.default_rng(14)
    d = np.array([1.0, 0.8, 0.6])
    d /= np.linalg.norm(d)
    w = np.cross(d, [0.0, 0.0, 1.0])
    w /= np.linalg.norm(w)
    nrm = np.cross(d, w)
    X = np.array([[[0.1, 0.2, 0.3], [0.1, 0.2, 0.3] + d, [0.1, 0.2, 0.3] + 0.5 * d + 1e-3 * w]])
    tol, h = 1e-9, 0.01
    lo, hi = X.min(axis=1) - tol, X.max(axis=1) + tol
    base = lo[0] - 0.05
    dims = np.floor((hi[0] + 0.05 - base) / h).astype(np.int64) + 1
    pad = 2 * tol + 2e-9 + 64 * np.finfo(float).eps * 2
    k = int(np.argmax(np.abs(nrm)))
    j = (k + 2) % 3
    r = np.arange(dims[j])
    f, r, c0, nc = C._facet_columns(X, lo, hi, k, np.zeros(len(r), np.int64), r, base,
                                    dims, h, pad)
    _, key = C._facet_cells(X, nrm[None], lo, hi, k, f, r, c0, nc, base, dims, h, pad, tol)
    assert len(np.unique(key)) == len(key)
    assert len(key) <= 12 * (1 / h + 2)
    box = np.prod(np.floor((hi[0] - base) / h) - np.floor((lo[0] - base) / h) + 1)
    assert box > 50 * len(key)
    b = rng.random((200000, 2))
    b[b.sum(1) > 1] = 1 - b[b.sum(1) > 1]
    p = X[0, 0] + b[:, :1] * (X[0, 1] - X[0, 0]) + b[:, 1:] * (X[0, 2] - X[0, 0])
    p = np.r_[p, X[0]]
    p += rng.uniform(-tol, tol, (len(p), 1)) * nrm
    cell = np.floor((p - base) / h).astype(np.int64)
    pk = (cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]
    assert np.isin(pk, key).all()
    assert len(np.unique(pk)) > 0.5 * len(key)           # and not many more cells
