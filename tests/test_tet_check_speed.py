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


# ------------------------------------------------------------------ input edges (11)
# the input-edge check's fast path (_chain_edges, with the grid of _edge_vertices and
# _segment_cells) against the one-by-one reference (_edge_loop)

def _brute_on_edge(P, used, pa, pb, u, tol):
    """(edge row, vertex) for every used vertex in the widened box and on the edge,
    each edge against every vertex."""
    out = set()
    X = P[used]
    for i in range(len(pa)):
        lo, hi = np.minimum(pa[i], pb[i]) - tol, np.maximum(pa[i], pb[i]) + tol
        ok = np.all(X >= lo, axis=1) & np.all(X <= hi, axis=1)
        ok &= C._on_edge(X, pa[i][None], pb[i][None], u[i][None], tol)
        out |= {(i, int(v)) for v in used[ok]}
    return out


def _grid_on_edge(P, used, pa, pb, u, tol, h0):
    got = []
    for si, vi in C._edge_vertices(P, used, pa, pb, u, tol, h0):
        got += list(zip(si.tolist(), vi.tolist()))
    assert len(got) == len(set(got))                   # each pair once
    return set(got)


def _segments(rng, m, sc, off):
    """m segments in random directions, a third of them along an axis (some within
    1e-7 of it), lengths 0.01 to 1 (times sc, shifted by off)."""
    pa = rng.uniform(0, 1, (m, 3))
    d = rng.normal(size=(m, 3))
    ax = rng.random(m) < 0.3
    d[ax] = np.eye(3)[rng.integers(0, 3, ax.sum())]
    d[ax] += rng.normal(0, 1e-7, (ax.sum(), 3)) * (rng.random((ax.sum(), 1)) < 0.5)
    pb = pa + d / np.linalg.norm(d, axis=1)[:, None] * rng.uniform(0.01, 1, (m, 1))
    return pa * sc + off, pb * sc + off


def _near_points(rng, pa, pb, tol, k):
    """k points on random segments, near and beyond their ends, off the line by 0 to 2
    tol (0.99 and 1.01 tol among them: the rounding of the tests)."""
    L = np.linalg.norm(pb - pa, axis=1)
    u = (pb - pa) / L[:, None]
    e = rng.integers(0, len(pa), k)
    t = rng.uniform(0, 1, k)
    near = rng.random(k) < 0.3
    t[near] = np.where(rng.random(near.sum()) < 0.5, 0.0, 1.0)
    s = t * L[e] + near * rng.uniform(-3, 3, k) * tol
    n = rng.normal(size=(k, 3))
    n -= (n * u[e]).sum(1)[:, None] * u[e]
    n /= np.linalg.norm(n, axis=1)[:, None]
    off = rng.choice([0.0, 1e-6, 0.5, 0.99, 1.01, 2.0], k)[:, None] * tol
    return pa[e] + s[:, None] * u[e] + off * n


def test_edge_vertices_are_the_brute_force():
    """The grid's candidates (_edge_vertices) are exactly the vertices in the widened
    box and on the edge that a test of every edge against every vertex finds: random
    segments at scales 1e-6 to 1e6 and offsets up to 1e3 of them, points on them, near
    and beyond their ends and within rounding of tol off their lines, and random points;
    cells from 1e-3 to 10 of the extent (the budget coarsens the small ones); rel_tol
    1e-9 and 1e-4 (then many points within tol of a line lie in a cell it does not
    meet: the cells within 5 tol of the segment must be enumerated).  A
    candidate the grid dropped would fail this test (and could make the fast path pass
    a chain the per-edge check rejects)."""
    rng = np.random.default_rng(11)
    total = 0
    for trial in range(6):
        sc = 10.0 ** rng.uniform(-6, 6)
        off = rng.uniform(-1, 1, 3) * sc * 10.0 ** rng.uniform(0, 3)
        pa, pb = _segments(rng, 120, sc, off)
        # rel_tol 1e-9, and 1e-4 (points within tol of a line often in other cells)
        rel = 1e-9 if trial < 3 else 1e-4
        tol = rel * float(np.linalg.norm(np.ptp(np.r_[pa, pb], axis=0)))
        L = np.linalg.norm(pb - pa, axis=1)
        u = (pb - pa) / L[:, None]
        X = _near_points(rng, pa, pb, tol, 6000)
        P = np.r_[rng.uniform(-0.2, 1.2, (3000, 3)) * sc + off, X, pa, pb]
        used = np.flatnonzero(rng.random(len(P)) < 0.9)
        ref = _brute_on_edge(P, used, pa, pb, u, tol)
        assert len(ref) > 1000
        for h0 in (1e-3 * sc, 0.05 * sc, 10 * sc):
            assert _grid_on_edge(P, used, pa, pb, u, tol, h0) == ref
        total += len(ref)
    assert total > 10000


def test_edge_vertices_of_a_rotated_plate_mesh(plate):
    """On the rotated strip plate's mesh (long input edges in no axis direction) the
    grid's candidates are the brute force's, and the fast path passes every input
    edge (none left to the loop) with the loop's verdict."""
    m, kw, vol = plate
    V, F = kw["vertices"], kw["facets"]
    P = m.points
    T = m.tets.astype(np.int64)
    n = len(P)
    key = np.unique(np.concatenate([np.minimum(T[:, i], T[:, j]) * n + np.maximum(T[:, i], T[:, j])
                                    for i in range(4) for j in range(i + 1, 4)]))
    E = np.stack([key // n, key % n], axis=1)
    pairs = np.unique(np.sort(np.concatenate([np.array(F)[:, [i, (i + 1) % 3]]
                                              for i in range(3)]), axis=1), axis=0)
    diam = float(np.linalg.norm(np.ptp(V, axis=0)))
    tol = 1e-9 * diam
    pa, pb = V[pairs[:, 0]], V[pairs[:, 1]]
    u = (pb - pa) / np.linalg.norm(pb - pa, axis=1)[:, None]
    used = np.unique(E)
    ref = _brute_on_edge(P, used, pa, pb, u, tol)
    assert len(ref) > 3 * len(pairs)
    assert _grid_on_edge(P, used, pa, pb, u, tol, C._median_length(P, E)) == ref
    fast = C._chain_edges(P, V, E, pairs, {}, tol, diam)
    assert fast == set(map(tuple, pairs.tolist()))
    assert C._edge_loop(P, V, E, pairs.tolist(), {}, tol) == []
    # a mesh edge taken away: neither path passes the input edge on it
    onto = [(i, v) for i, v in ref if v >= len(V)]
    i, v = onto[len(onto) // 2]
    row = np.flatnonzero((E[:, 0] == v) | (E[:, 1] == v))
    ends = {int(x) for x in E[row].ravel()} - {v}
    w = next(x for x in sorted(ends) if (i, x) in ref)
    keep = ~(((E[:, 0] == min(v, w)) & (E[:, 1] == max(v, w))))
    E2 = E[keep]
    e = tuple(pairs[i].tolist())
    assert e not in C._chain_edges(P, V, E2, pairs, {}, tol, diam)
    bad = C._edge_loop(P, V, E2, pairs.tolist(), {}, tol)
    assert [b[:2] for b in bad] == [e]


def _synthetic_chains(rng, m, sc, off):
    """Input edges (pairs of input vertices) with chains of mesh vertices on them and
    mesh edges joining them, some of them broken: a link missing, an extra vertex on
    the edge joined to one chain vertex (a branch), a skip edge over a chain vertex, two
    vertices at one place, a vertex off the line by 2 tol (not on the edge) or within
    NEAR_END tol of an end but off it by more than rounding, the edge itself beside its
    chain (a flat triangle), an input vertex that is another mesh vertex at its place
    (`merged`, as check_plc_tetmesh's merged duplicates)."""
    pa, pb = _segments(rng, m, sc, off)
    V = np.r_[pa, pb]
    pairs = np.c_[np.arange(m), m + np.arange(m)]
    tol = 1e-9 * float(np.linalg.norm(np.ptp(V, axis=0)))
    P = [V]
    E = []
    mg = {}
    nxt = len(V)
    kinds = []
    for i in range(m):
        a, b = int(pairs[i, 0]), int(pairs[i, 1])
        k = int(rng.integers(0, 6))
        t = np.sort(rng.uniform(0.02, 0.98, k))
        X = pa[i] + t[:, None] * (pb[i] - pa[i])
        ids = list(range(nxt, nxt + k))
        nxt += k
        P.append(X)
        chain = [a] + ids + [b]
        links = list(zip(chain[:-1], chain[1:]))
        kind = rng.choice(["good", "missing", "branch", "skip", "twin", "off", "near_end",
                           "flat", "merged"])
        d = pb[i] - pa[i]
        nrm = np.cross(d, rng.normal(size=3))
        nrm /= np.linalg.norm(nrm)
        if kind == "missing":
            links.pop(int(rng.integers(0, len(links))))
        elif kind == "branch":
            P.append(pa[i][None] + 0.5 * (t[0] if k else 0.5) * d)
            links.append((chain[int(rng.integers(0, len(chain)))], nxt))
            nxt += 1
        elif kind == "skip" and k:
            links.append((chain[0], chain[2]))
        elif kind == "twin" and k:
            P.append(X[:1].copy())
            links.append((ids[0], nxt))
            nxt += 1
        elif kind == "off":
            P.append(pa[i][None] + 0.5 * d + 2 * tol * nrm)
            links += [(a, nxt), (nxt, b)]
            nxt += 1
        elif kind == "near_end":
            P.append(pa[i][None] + 10 * tol * d / np.linalg.norm(d) + 0.5 * tol * nrm)
            links.append((a, nxt))
            nxt += 1
        elif kind == "flat":
            links.append((a, b))
        elif kind == "merged":
            P.append(pa[i][None].copy())      # input vertex a is mesh vertex nxt
            mg[a] = nxt
            links = [(nxt if x == a else x, y) for x, y in links]
            nxt += 1
        kinds.append(kind)
        E += links
        # a mesh edge from the chain away from the edge
        P.append(pa[i][None] + 0.5 * d + 0.1 * sc * nrm)
        E.append((chain[1], nxt))
        nxt += 1
    P = np.concatenate(P)
    E = np.unique(np.sort(np.array(E, np.int64), axis=1), axis=0)
    return P, V, E, pairs, mg, tol, kinds


def test_chain_edges_never_passes_what_the_loop_rejects():
    """Synthetic chains (good and broken in every way _synthetic_chains makes) at
    several scales: every input edge the fast path passes, the loop passes too, and
    the check's verdict (fast path, then the loop for the rest) is the loop's alone."""
    rng = np.random.default_rng(3)
    n_fast = n_bad = 0
    for trial in range(6):
        sc = 10.0 ** rng.uniform(-5, 5)
        off = rng.uniform(-1, 1, 3) * sc * 10.0 ** rng.uniform(0, 2)
        P, V, E, pairs, mg, tol, kinds = _synthetic_chains(rng, 150, sc, off)
        diam = float(np.linalg.norm(np.ptp(V, axis=0)))
        fast = C._chain_edges(P, V, E, pairs, mg, tol, diam)
        ref = {b[:2] for b in C._edge_loop(P, V, E, pairs.tolist(), mg, tol)}
        keys = {(min(a, b), max(a, b)) for a, b in pairs.tolist()}
        assert not fast & ref                          # never passes a rejected edge
        rest = [(a, b) for a, b in pairs.tolist() if (min(a, b), max(a, b)) not in fast]
        both = {b[:2] for b in C._edge_loop(P, V, E, rest, mg, tol)}
        assert both == ref
        n_fast += len(fast)
        n_bad += len(ref)
        bad_kinds = {kinds[i] for i, (a, b) in enumerate(pairs.tolist()) if (a, b) in ref}
        assert {"missing", "branch", "twin"} <= bad_kinds
        assert not bad_kinds & {"good", "merged", "off", "near_end", "flat", "skip"}
        assert len(fast) < len(keys)
    assert n_fast > 300 and n_bad > 100
