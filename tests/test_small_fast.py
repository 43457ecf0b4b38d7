"""The faster small-input quality path (issue 11, item 2, session 10) computes what the
code before it computed: small_quality (the CDT and its refinement in one compiled call)
against small_cdt + small_refine, the early exits of criteria.exempt_shape and
criteria.shortest_edge_across_apex against the loops they skip, lepp_terminal against
the walk that measured each triangle's longest edge twice, and thin.scratch's arrays cut
from one allocation."""
import math

import numpy as np
import pytest

import lepp
from lepp.refine2d import shape_bounds
from lepp.tri import small, thin, criteria, lepp as L
from lepp.tri.mesh import prv
from lepp.tri.state import Mesh, Marks


def _ring(n, jitter, seed):
    rng = np.random.default_rng(seed)
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = 1.0 + jitter * rng.uniform(-1.0, 1.0, n)
    return np.c_[r * np.cos(a), r * np.sin(a)], np.c_[np.arange(n), (np.arange(n) + 1) % n]


def _star(k, seed, inner=0.25):
    """A star polygon with spikes: small input angles (apexes) on every tip."""
    rng = np.random.default_rng(seed)
    a = np.linspace(0.0, 2.0 * np.pi, 2 * k, endpoint=False)
    r = np.where(np.arange(2 * k) % 2 == 0, 1.0, inner + 0.1 * rng.random(2 * k))
    n = 2 * k
    return np.c_[r * np.cos(a), r * np.sin(a)], np.c_[np.arange(n), (np.arange(n) + 1) % n]


def _inputs():
    no = np.zeros((0, 2))
    out = [(*_ring(n, j, s), no) for n in (5, 12, 40, 100) for j in (0.0, 0.1, 0.35)
           for s in (0, 1)]
    out += [(*_star(k, s), no) for k in (5, 9, 17) for s in (0, 1)]
    # a rectangle with a square hole (a seed point) and an interior segment
    xy = np.array([[0, 0], [4, 0], [4, 3], [0, 3], [1, 1], [2, 1], [2, 2], [1, 2],
                   [3.0, 0.5], [3.5, 2.5]], float)
    seg = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [8, 9]])
    out.append((xy, seg, np.array([[1.5, 1.5]])))
    return out


_OPTS = [dict(min_angle=30.0), dict(min_angle=25.0, point=2), dict(min_angle=30.0, point=2),
         dict(min_angle=28.0, point=1, var=1), dict(min_angle=20.0, cleanup=0),
         dict(min_angle=30.0, keep=1), dict(min_angle=30.0, max_area=0.01)]


def _args(o):
    s2b, aspb, ex_rad, e_deg = shape_bounds(o["min_angle"], "angle", None)
    pt = o.get("point", 0)
    var = o.get("var", 0)
    if var == 0 and pt == 2:
        var = 3
    centroid = float(pt) + (ex_rad if pt == 2 else 0.0)
    return (float(s2b), float(aspb), float(ex_rad), o.get("keep", 0), var, centroid,
            float(e_deg), o.get("max_area", -1.0), 50_000_003, 2 ** 63 - 1,
            math.radians(60.0), o.get("cleanup", 1))


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        if x is None or y is None:
            assert x is None and y is None
        elif isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y)
        else:
            assert x == y or (x != x and y != y)


@pytest.mark.parametrize("o", _OPTS, ids=str)
def test_small_quality_equals_cdt_then_refine(o):
    n_fused = 0
    for xy, seg, holes in _inputs():
        seg = seg.astype(np.int64)
        mk = np.ones(len(seg), np.int32)
        ref = small.small_cdt(xy, seg, holes, mk, 0, False)
        got = small.small_quality(xy, seg, holes, mk, *_args(o))
        if ref[0] != 0:
            assert got[0] != 0
            continue
        want = small.small_refine(ref[2], ref[3], ref[4], ref[5], xy, ref[1], *_args(o))
        _same(got, want)
        if got[0] == 0:
            n_fused += 1
            # the empty outputs are None, the others hold something
            assert got[6] is None or len(got[6]) > 0
            assert (got[10] is None) == (got[7][1] == 0)
            assert (got[11] is None) == (got[7][2] == 0) == (got[12] is None)
            assert all(type(v) is int for v in got[7])
    assert n_fused >= len(_inputs()) - 2


def test_triangulate_report_from_the_fused_call():
    xy, seg = _star(9, 0)
    m = lepp.triangulate(xy, seg, min_angle=30)
    assert m.report["stopped"] in ("done", "stalled: some targets could not be improved")
    ex = m.report["exempt_triangles"]
    assert sorted(ex) == sorted(criteria.EXEMPT_CAUSES.values())
    assert m.report["exempt"] == {k: len(v) for k, v in ex.items()}
    assert sorted(m.report["small_input_angle_triangles"]) == sorted(sum(ex.values(), []))
    assert m.report["exempt"]["input_angle"] > 0        # the star's tips
    assert all(type(m.report[k]) is int for k in ("inserted", "still_bad", "removed",
                                                   "targets_given_up", "final_flips"))
    assert "vertices_outside_domain" not in m.report
    # an input vertex in no triangle (inside the hole) is reported
    sq = np.array([[0, 0], [3, 0], [3, 3], [0, 3], [1, 1], [2, 1], [2, 2], [1, 2], [1.5, 1.5]])
    s = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]]
    m = lepp.triangulate(sq, s, [[1.2, 1.2]], min_angle=30)
    assert m.report["vertices_outside_domain"] == [8]


# ------------------------------------------------------- references: the code before
def _exempt_shape_ref(P, V, APEX, t, ex_rad, wedge):
    nsmall = 0
    sb = math.sin(ex_rad) ** 2
    for k in range(3):
        o = V[3 * t + k]
        u = V[3 * t + (k + 1) % 3]
        w = V[3 * t + (k + 2) % 3]
        ux, uy = P[u] - P[o]
        wx, wy = P[w] - P[o]
        dot = ux * wx + uy * wy
        cr = ux * wy - uy * wx
        if dot > 0.0 and cr * cr < sb * (ux * ux + uy * uy) * (wx * wx + wy * wy):
            nsmall += 1
            if APEX[o] != 2 or wedge(t, k) >= ex_rad:
                return False
    return nsmall > 0


def _across_apex_ref(P, V, APEX, VSEG, SEGEND, t):
    e = 3 * t
    best, bl = 0, math.inf
    for k in range(3):
        u, w = V[e + k], V[e + (k + 1) % 3]
        d = (P[w, 0] - P[u, 0]) ** 2 + (P[w, 1] - P[u, 1]) ** 2
        if d < bl:
            bl, best = d, k
    su, sw = VSEG[V[e + best]], VSEG[V[e + (best + 1) % 3]]
    if su <= 0 or sw <= 0 or su == sw:
        return False
    for i in range(2):
        a = SEGEND[su, i]
        if APEX[a] == 0:
            continue
        if a == SEGEND[sw, 0]:
            bw = SEGEND[sw, 1]
        elif a == SEGEND[sw, 1]:
            bw = SEGEND[sw, 0]
        else:
            continue
        bu = SEGEND[su, 1 - i]
        ux, uy = P[bu] - P[a]
        wx, wy = P[bw] - P[a]
        cr = ux * wy - uy * wx
        if ux * wx + uy * wy > 0.0 and cr * cr < 0.75 * (ux * ux + uy * uy) * (wx * wx + wy * wy):
            return True
    return False


def _lepp_terminal_ref(M, t):
    V, TW, C = M.V, M.TW, M.C
    s = L.shortest_edge(M, t)
    apex = V[prv(s)]
    around, steps, cur, guard = True, 0, t, 0
    while True:
        guard += 1
        e = L.longest_edge(M, cur)
        f = TW[e]
        if C[e] != 0 or f < 0 or guard > V.shape[0]:
            return cur, e, False, around and steps > 0
        nb = f // 3
        if apex not in (V[3 * nb], V[3 * nb + 1], V[3 * nb + 2]):
            around = False
        steps += 1
        g = L.longest_edge(M, nb)
        if g == f:
            return nb, f, True, around and steps > 1
        cur = nb


def test_early_exits_and_lepp_walk_match_the_loops():
    """On refined meshes with small input angles (Steiner points on segments next to
    apexes): exempt_shape, shortest_edge_across_apex and lepp_terminal (compiled) give
    what the code before them gave, on every alive triangle."""
    tot = np.zeros(3, np.int64)
    for case in range(8):
        tot += _compare_on(case)
    # the comparisons saw triangles that the early exits let through, and True answers
    assert tot[0] > 0 and tot[1] > 0 and tot[2] > 0, tot


def _compare_on(case):
    # sharp spikes (below e: exempt corners), spikes of 30 to 60 degrees (concentric
    # shells, apex_shell triangles), a jittered ring; an area bound for Steiner points
    # on the segments near the tips
    xy, seg = (_star(5 + 2 * case, case) if case < 3 else
               _star(5 + case, case, 0.6) if case < 6 else _ring(30, 0.3, case))
    seg = seg.astype(np.int64)
    mk = np.ones(len(seg), np.int32)
    e = 30.0 if case % 2 == 0 else 20.0
    s2b, aspb, ex_rad, e_deg = shape_bounds(e, "angle", None)
    # the fused CDT's state, refined by the kernels small_refine calls, in arrays kept
    # here (as bench_small.py --phases does)
    code, s, M0, n_tri, seg_ends, seg_marker = small.small_cdt(xy, seg, np.zeros((0, 2)),
                                                               mk, 0, False)[:6]
    assert code == 0
    from lepp.tri import refine as K
    from lepp.tri.state import Queues, Trace, Bounds
    from lepp._codes import NONE
    P, V, TW, C, VE, ALIVE = M0
    n_v0 = P.shape[0]
    t_cap, v_cap = n_tri + 40 * n_v0 + 64, 30 * n_v0 + 32

    def grown(a, n, fill):
        out = np.full(n, fill, a.dtype)
        out[:len(a)] = a
        return out
    Pn = np.zeros((v_cap, 2))
    Pn[:n_v0] = P
    Mm = Mesh(Pn, grown(V, 3 * t_cap, -1), grown(TW, 3 * t_cap, -1), grown(C, 3 * t_cap, 0),
              grown(VE, v_cap, -1), grown(ALIVE, t_cap, 0))
    x, y = xy[:, 0], xy[:, 1]
    area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    amax = math.ldexp(area, 2 * s) / 150.0           # (in the engine's scaled units)
    Km = Marks(np.full(t_cap, amax), np.full(t_cap, -1, np.int8), np.zeros(v_cap, np.uint8),
               np.zeros(v_cap, np.int32), seg_ends)
    q = 4 * t_cap
    Q = Queues(np.empty(q), np.empty(q, np.int32), np.empty(q, np.int64),
               np.empty(q, np.int32), np.empty(q, np.int64))
    CT = np.zeros(K.N_CT, np.int64)
    CT[K.CUR_T] = NONE
    CT[K.N_TRI] = n_tri
    CT[K.N_V] = n_v0
    CT[K.N_ALIVE] = int(np.count_nonzero(ALIVE[:n_tri]))
    T = Trace(np.empty((1, 5)), np.empty(1), np.empty(1, np.int32), np.empty(1, np.int64),
              np.zeros(4, np.int64))
    B = Bounds(s2b, aspb, ex_rad, 0)
    p = P[3:n_v0]
    ext = max(np.ptp(p[:, 0]), np.ptp(p[:, 1]))
    mag = max(-p[:, 0].min(), p[:, 0].max(), -p[:, 1].min(), p[:, 1].max())
    min_len2 = max(ext * 2.0 ** -36, mag * 2.0 ** -40) ** 2
    K.find_apexes(Mm, n_tri, math.radians(60.0), ex_rad, Km.APEX)
    K.fill_queue(Mm, Km, Q, CT, 1, n_tri, B)
    code = K.refine_kernel(Mm, Km, Q, T, CT, B, 0, 0.0, 50_000_003, 2 ** 63 - 1, 200,
                           20000, np.empty(v_cap + 16, np.int32), np.empty(256, np.int32),
                           False, min_len2, e_deg)
    assert code == 0, code
    n_tri = int(CT[K.N_TRI])
    assert (Km.APEX == 2).any() or case >= 3
    Pp, Vv = Mm.P, Mm.V
    wedge = lambda t, k: criteria.wedge_angle(Mm, t, k)      # noqa: E731
    n_ex = n_ap = 0
    for t in range(n_tri):
        if Mm.ALIVE[t] == 0:
            continue
        for rad in (ex_rad, math.radians(35.0)):
            got = criteria.exempt_shape(Mm, Km, t, rad)
            assert got == _exempt_shape_ref(Pp, Vv, Km.APEX, t, rad, wedge)
            n_ex += got
        got = criteria.shortest_edge_across_apex(Mm, Km, t)
        assert got == _across_apex_ref(Pp, Vv, Km.APEX, Km.VSEG, Km.SEGEND, t)
        n_ap += got
        assert L.lepp_terminal(Mm, t) == _lepp_terminal_ref(Mm, t)
    return n_ex, n_ap, int((Km.VSEG > 0).sum())


def test_scratch_pieces():
    """thin.scratch: every piece of its size, none overlapping another (they are cut from
    one allocation), MARK ones and NEXT zeros."""
    n_v = 37
    S = thin.scratch(n_v)
    L2 = thin.MAX_DEG + 2
    sizes = dict(W=L2, E=L2, Q=2 * L2, QH=2 * L2, QC=2 * L2, QS=L2, IX=L2, SR=L2, NT=3 * L2,
                 NS=3 * L2, SV=3 * L2, STW=3 * L2, SC=3 * L2, SA=L2, MARK=n_v, NEXT=n_v)
    for name, size in sizes.items():
        a = getattr(S, name)
        assert a.shape == (size,) and a.flags.c_contiguous, name
    ints = [getattr(S, k) for k in sizes if getattr(S, k).dtype == np.int32]
    assert len(ints) == 13
    for a in ints:            # writing one piece leaves every other unchanged
        for b in ints:
            b[:] = 7
        a[:] = -1
        for b in ints:
            assert (b == -1).all() if b is a else (b == 7).all()
    assert (S.MARK == 1).all() and (S.NEXT == 0).all()
    S.NEXT[:] = 1
    assert (S.MARK == 1).all()
