"""Flips of the 3D sliver removal (tet/flip.py, scheduled by tet/optimize.py): each flip
type on a small hand-built configuration (conformity, volume and orientation kept, the
tet checker passes), a brute-force check on PLC meshes that no flip ever removes a
subface or an edge with a subface around it, and a property test: optimisation with
flips never lowers the smallest dihedral angle and keeps every checker passing."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st, HealthCheck

import lepp
from lepp._codes import OK, FULL
from lepp.quality import dihedral_angles, tet_volumes
from lepp.refine3d import Engine3, hull_facets, improve_tets
from lepp.tet import flip as FL
from lepp.tet import optimize as O
from lepp.tet.check import check_tetmesh, check_plc_tetmesh
from lepp.tet.mesh import FIRST, CT_SLOTS, CT_FREE

import plc3d_shapes as Z

ANY = -1e300          # gain_min that takes every valid flip


def _positive(X, T):
    T = np.array(T)
    neg = tet_volumes(X, T) < 0
    T[neg] = T[neg][:, [1, 0, 2, 3]]
    return T


def _engine(X, T):
    T = _positive(X, T)
    H, fid = hull_facets(X, T)
    return Engine3(X, T, np.ones(len(T), bool), H, fid)


def _result(eng):
    """Points, tets, neighbours, faces of the engine's mesh, checked."""
    P, T, nb, faces, _ = eng.result()
    check_tetmesh(P, T, nb, faces, delaunay=False)
    assert np.all(tet_volumes(P, T) > 0)
    return P, T, nb, faces


def _sorted_faces(faces):
    return sorted(map(tuple, np.sort(faces, axis=1).tolist()))


def bipyramid(h):
    """Two tetrahedra on the triangle (0, 1, 2) with apexes 3 (below) and 4 (above)."""
    X = np.array([[1, 0, 0], [-.5, np.sqrt(3) / 2, 0], [-.5, -np.sqrt(3) / 2, 0],
                  [0.1, 0.05, -h], [0, 0, h]], float)
    return X, [[0, 1, 2, 4], [0, 2, 1, 3]]


def edge_ring(n, h):
    """n tetrahedra around the edge (n, n + 1), the ring a regular n-gon."""
    th = 2 * np.pi * np.arange(n) / n
    X = np.vstack([np.c_[np.cos(th), np.sin(th), np.zeros(n)], [[0.05, 0.02, -h], [0, 0, h]]])
    return X, [[n, n + 1, i, (i + 1) % n] for i in range(n)]


def _face_opposite(eng, t, v):
    b = 4 * t
    return [k for k in range(4) if eng.S.T[b + k] == v + FIRST][0]


def test_flip23_on_a_flat_bipyramid():
    X, T = bipyramid(0.1)
    eng = _engine(X, T)
    d0 = dihedral_angles(X, _positive(X, T)).min()
    hull0 = _sorted_faces(_result(eng)[3])
    k = _face_opposite(eng, 0, 4 if 4 in T[0] else 3)
    code, gain = FL.flip23(eng.S, eng.W, eng.CT, eng.B, FL.new_flip_work(), 0, k, 0.0, 0.0,
                           0.0)
    assert code == OK and gain > 0
    P, T2, nb, faces = _result(eng)
    assert len(T2) == 3
    # the three new tetrahedra share the edge (3, 4)
    assert all(3 in t and 4 in t for t in T2.tolist())
    assert np.isclose(tet_volumes(P, T2).sum(), tet_volumes(X, _positive(X, T)).sum())
    assert _sorted_faces(faces) == hull0
    assert dihedral_angles(P, T2).min() > d0


def test_flip23_not_taken_when_it_does_not_improve():
    X, T = bipyramid(1.0)
    eng = _engine(X, T)
    before = eng.S.T.copy()
    k = _face_opposite(eng, 0, 4 if 4 in T[0] else 3)
    code, gain = FL.flip23(eng.S, eng.W, eng.CT, eng.B, FL.new_flip_work(), 0, k, 0.0, 0.0,
                           0.0)
    assert code == FL.NO_FLIP
    assert np.array_equal(eng.S.T, before)


def test_flip23_full_grows_and_retries():
    """With no free slot the kernel answers FULL and changes nothing; after the
    driver's growth the same call succeeds."""
    X, T = bipyramid(0.1)
    eng = _engine(X, T)
    m = int(eng.CT[CT_SLOTS])
    S, W, B = eng.S, eng.W, eng.B
    eng.S = S._replace(T=S.T[:4 * m].copy(), NB=S.NB[:4 * m].copy(), ALIVE=S.ALIVE[:m].copy())
    eng.W = W._replace(MK=W.MK[:m].copy(), FREE=W.FREE[:m].copy())
    eng.B = B._replace(IN=B.IN[:m].copy(), FM=B.FM[:4 * m].copy(), VIS=B.VIS[:m].copy())
    before = eng.S.T.copy()
    k = _face_opposite(eng, 0, 4 if 4 in T[0] else 3)
    FW = FL.new_flip_work()
    code, _ = FL.flip23(eng.S, eng.W, eng.CT, eng.B, FW, 0, k, 0.0, 0.0, 0.0)
    assert code == FULL and np.array_equal(eng.S.T, before)
    eng._grow_tets(m + 1)
    code, _ = FL.flip23(eng.S, eng.W, eng.CT, eng.B, FW, 0, k, 0.0, 0.0, 0.0)
    assert code == OK
    assert len(_result(eng)[1]) == 3


@pytest.mark.parametrize("n, h, gain_min", [(3, 1.5, 0.0), (4, 1.5, 0.0), (5, 1.5, ANY),
                                             (6, 1.5, ANY), (7, 0.7, ANY)])
def test_edge_removal(n, h, gain_min):
    """3-2 (n = 3), 4-4 (n = 4) improving; 5-6, 6-8, 7-10 taken whatever the quality:
    2n - 4 positive tetrahedra, the same boundary and volume, the edge gone."""
    X, T = edge_ring(n, h)
    eng = _engine(X, T)
    d0 = dihedral_angles(X, _positive(X, T)).min()
    hull0 = _sorted_faces(_result(eng)[3])
    FW = FL.new_flip_work()
    code, m, gain = FL.remove_edge(eng.S, eng.W, eng.CT, eng.B, FW, 0, n + FIRST,
                                   n + 1 + FIRST, 0.0, 0.0, gain_min)
    assert code == OK and m == n
    P, T2, nb, faces = _result(eng)
    assert len(T2) == 2 * n - 4
    assert not any(n in t and n + 1 in t for t in T2.tolist())
    assert np.isclose(tet_volumes(P, T2).sum(), tet_volumes(X, _positive(X, T)).sum())
    assert _sorted_faces(faces) == hull0
    if gain_min == 0.0:
        assert gain > 0 and dihedral_angles(P, T2).min() > d0
    # the freed slots are on the free list, not leaked
    alive = int(eng.S.ALIVE[:int(eng.CT[CT_SLOTS])].sum())
    assert alive + int(eng.CT[CT_FREE]) == int(eng.CT[CT_SLOTS])


def test_edge_removal_refused_when_it_does_not_improve():
    X, T = edge_ring(5, 0.7)
    eng = _engine(X, T)
    before = eng.S.T.copy()
    code, m, gain = FL.remove_edge(eng.S, eng.W, eng.CT, eng.B, FL.new_flip_work(), 0,
                                   5 + FIRST, 6 + FIRST, 0.0, 0.0, 0.0)
    assert code == FL.NO_FLIP and np.array_equal(eng.S.T, before)


def test_volume_bound_holds_for_flips():
    """3-2 makes two tetrahedra of three: refused when one would exceed max_volume."""
    X, T = edge_ring(3, 1.5)
    vmax = tet_volumes(X, _positive(X, T)).max() * 1.01
    eng = _engine(X, T)
    code, m, gain = FL.remove_edge(eng.S, eng.W, eng.CT, eng.B, FL.new_flip_work(), 0,
                                   3 + FIRST, 4 + FIRST, 0.0, vmax, 0.0)
    assert code == FL.NO_FLIP


def _engine_with_facet(X, T, tri):
    """The engine with the hull facets and the triangle `tri` as an internal facet."""
    T = _positive(X, T)
    H, fid = hull_facets(X, T)
    return Engine3(X, T, np.ones(len(T), bool), np.vstack([H, [tri]]),
                   np.r_[fid, fid.max() + 1])


def test_no_flip_across_an_internal_facet():
    """The flips that improve above (a 2-3 and a 3-2) are refused, whatever the quality,
    when the face they would remove, or a face around the edge, is a subface."""
    X, T = bipyramid(0.1)
    eng = _engine_with_facet(X, T, [0, 1, 2])
    before = eng.S.T.copy()
    k = _face_opposite(eng, 0, 4 if 4 in T[0] else 3)
    code, _ = FL.flip23(eng.S, eng.W, eng.CT, eng.B, FL.new_flip_work(), 0, k, 0.0, 0.0, ANY)
    assert code == FL.NO_FLIP and np.array_equal(eng.S.T, before)
    X, T = edge_ring(3, 1.5)
    eng = _engine_with_facet(X, T, [3, 4, 0])
    before = eng.S.T.copy()
    code, _, _ = FL.remove_edge(eng.S, eng.W, eng.CT, eng.B, FL.new_flip_work(), 0,
                                3 + FIRST, 4 + FIRST, 0.0, 0.0, ANY)
    assert code == FL.NO_FLIP and np.array_equal(eng.S.T, before)


def test_no_flip_with_an_outside_tetrahedron():
    X, T = edge_ring(3, 1.5)
    T = _positive(X, T)
    H, fid = hull_facets(X, T)
    inside = np.array([True, True, False])
    # the outside tetrahedron's faces inside the hull are then boundary: subfaces
    F = T[2][[[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]]
    inner = [f for f in F.tolist() if sorted(f) not in [sorted(h) for h in H.tolist()]]
    eng = Engine3(X, T, inside, np.vstack([H, inner]), np.r_[fid, fid.max() + 1,
                                                              fid.max() + 2])
    code, _, _ = FL.remove_edge(eng.S, eng.W, eng.CT, eng.B, FL.new_flip_work(), 0,
                                3 + FIRST, 4 + FIRST, 0.0, 0.0, ANY)
    assert code == FL.NO_FLIP


# --------------------------------------------------------------------------- brute force
def _subfaces(eng):
    """{sorted vertex triple: facet mark} over the faces of live slots (both sides)."""
    S, B = eng.S, eng.B
    ns = int(eng.CT[CT_SLOTS])
    T = S.T[:4 * ns].reshape(-1, 4)
    FM = B.FM[:4 * ns].reshape(-1, 4)
    out = {}
    for t in np.flatnonzero(S.ALIVE[:ns]):
        for k in range(4):
            if FM[t, k]:
                key = tuple(sorted(np.delete(T[t], k).tolist()))
                out.setdefault(key, set()).add(int(FM[t, k]))
    return out


def _edge_forbidden(eng, a, b):
    """Brute force: some tetrahedron with edge (a, b) is not inside, or a face with the
    edge is a subface, or the ring is too large for edge removal."""
    S, B = eng.S, eng.B
    ns = int(eng.CT[CT_SLOTS])
    T = S.T[:4 * ns].reshape(-1, 4)
    ring = np.flatnonzero((S.ALIVE[:ns] == 1) & np.any(T == a, axis=1) &
                          np.any(T == b, axis=1))
    if len(ring) > FL.MAX_RING or np.any(B.IN[ring] == 0):
        return True
    for u in ring:
        for k in range(4):
            if T[u, k] != a and T[u, k] != b and B.FM[4 * u + k] != 0:
                return True
    return False


def _brute_force_flips(eng):
    """Try every face flip and every edge removal of every inside tetrahedron, taking
    every valid one (gain_min = -inf); the forbidden ones must be refused without a
    change.  Returns the number of flips taken."""
    FW = FL.new_flip_work()
    taken = 0
    t = 0
    while t < int(eng.CT[CT_SLOTS]):
        for op in range(10):
            S, B = eng.S, eng.B
            if S.ALIVE[t] == 0 or B.IN[t] == 0:
                break
            b = 4 * t
            before = S.T.copy()
            if op < 4:
                u = S.NB[b + op] >> 2
                forbidden = B.FM[b + op] != 0 or B.IN[u] == 0
                while True:
                    code, _ = FL.flip23(eng.S, eng.W, eng.CT, eng.B, FW, t, op, 0.0, 0.0, ANY)
                    if code != FULL:
                        break
                    eng._grow_tets(int(eng.CT[CT_SLOTS]) + 16)
            else:
                e = op - 4
                i, j = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)][e]
                a, c = int(S.T[b + i]), int(S.T[b + j])
                forbidden = _edge_forbidden(eng, a, c)
                while True:
                    code, _, _ = FL.remove_edge(eng.S, eng.W, eng.CT, eng.B, FW, t, a, c,
                                                0.0, 0.0, ANY)
                    if code != FULL:
                        break
                    eng._grow_tets(int(eng.CT[CT_SLOTS]) + 16)
            if forbidden:
                assert code == FL.NO_FLIP
                assert np.array_equal(eng.S.T[:len(before)], before)
            elif code == OK:
                taken += 1
        t += 1
    return taken


@pytest.mark.parametrize("name", ["lblock", "two_regions"])
def test_brute_force_no_flip_touches_a_subface(name, monkeypatch):
    """On PLC meshes (an internal facet in two_regions): every flip the kernels allow,
    good or bad, keeps every subface with its facet, and the mesh passes the PLC
    checker; the forbidden ones (subface, subsegment, outside tetrahedra) are refused."""
    kw, vol = getattr(Z, name)()
    seen = {}
    real = O.optimize

    def wrapped(eng, imp, **kw2):
        sf = _subfaces(eng)
        seen["taken"] = _brute_force_flips(eng)
        assert _subfaces(eng) == sf
        return real(eng, imp, **kw2)
    monkeypatch.setattr(O, "optimize", wrapped)
    m = lepp.tetrahedralize(**kw, min_dihedral=10, max_volume=vol / 200)
    assert seen["taken"] > 0
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, holes=kw.get("holes"), delaunay=False)
    assert np.all(tet_volumes(m.points, m.tets) > 0)


# --------------------------------------------------------------------------- property
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2 ** 31 - 1), n=st.integers(8, 60),
       flat=st.sampled_from([1.0, 0.3, 0.05]))
def test_flips_never_lower_the_smallest_dihedral(seed, n, flat):
    rng = np.random.default_rng(seed)
    X = rng.random((n, 3)) * np.array([1.0, 1.0, flat])
    m0 = lepp.tetrahedralize(X)
    kw = dict(min_dihedral=15, max_vertices=4 * n + 400)
    a = improve_tets(m0.points, m0.tets, optimize=False, **kw)
    b = improve_tets(m0.points, m0.tets, optimize=True, **kw)
    # convex=False: boundary points the improvement puts on a hull facet may be off its
    # plane by rounding, with or without flips
    check_tetmesh(b.points, b.tets, b.neighbors, b.faces, input_points=X, delaunay=False,
                  convex=False)
    assert np.isclose(b.volumes().sum(), a.volumes().sum())
    assert dihedral_angles(b.points, b.tets).min() >= dihedral_angles(a.points, a.tets).min()


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(size=st.tuples(*[st.sampled_from([0.2, 1.0, 3.0])] * 3),
       name=st.sampled_from(["box", "lblock"]))
def test_flips_on_plcs_keep_the_plc_checker_passing(size, name):
    import shapes3d as S3
    if name == "box":
        V, F, _ = S3.box((0, 0, 0), size)
        vol = float(np.prod(size))
    else:
        V, F, _ = S3.lblock()
        V = V * np.array(size)
        vol = 3.0 * 0.7 * float(np.prod(size))
    a = lepp.tetrahedralize(V, F, min_dihedral=15, max_volume=vol / 300, optimize=False)
    b = lepp.tetrahedralize(V, F, min_dihedral=15, max_volume=vol / 300)
    check_plc_tetmesh(b.points, b.tets, b.neighbors, V, F, volume=vol, delaunay=False)
    assert dihedral_angles(b.points, b.tets).min() >= dihedral_angles(a.points, a.tets).min()


def test_insert_star_parts_a_tetrahedron_on_two_facets_of_a_ridge():
    # a flat tetrahedron (0, 1, 2, 3) under a roof: its faces (0, 1, 2) and (0, 1, 3) are
    # hull faces of two facets meeting at the ridge (0, 1) at about 162 degrees (the
    # torus's worst case, tests/test_tet_curved.py); a new vertex inside joins both
    h0 = 0.16
    X = np.array([[-1, 0, 0], [1, 0, 0], [0, 1, h0], [0, -1, h0], [0, 0, 1.5]], float)
    eng = _engine(X, [[0, 1, 2, 3], [0, 2, 3, 4], [1, 2, 3, 4]])
    P0, T0, _, faces0 = _result(eng)
    d0 = dihedral_angles(P0, T0).min()
    t = [s for s in range(3) if sorted(eng.tet_verts(s)) == [FIRST + i for i in range(4)]][0]
    nv = eng.nv
    eng.S.P[nv] = 0.0
    code, gain, seed = FL.insert_star(eng.S, eng.W, eng.CT, eng.B, FL.new_flip_work(), t,
                                      nv, 0.0, 0.0, 0.5, 32, np.int64(88172645), 0.0)
    assert code == OK and gain > 0.5
    eng.nv += 1
    P, T, nb, faces = _result(eng)
    assert len(P) == 6 and np.isin(5, T)                 # the new vertex is used
    assert _sorted_faces(faces) == _sorted_faces(faces0)   # the hull faces stay
    assert tet_volumes(P, T).sum() == pytest.approx(tet_volumes(P0, T0).sum(), rel=1e-12)
    assert dihedral_angles(P, T).min() > d0 + 0.5
    # the vertex is strictly inside: no hull face has it
    assert not np.isin(5, faces)
