"""The cleanup after refinement (lepp.tri.thin): every single removal keeps the mesh a
valid constrained Delaunay triangulation that meets the criteria (checked by brute force,
removal by removal), a vertex that stays leaves the mesh exactly as it was, and the
option behaves as documented."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st, HealthCheck

import lepp
import lepp.mesh2d as M2
from lepp import InputError, examples
from lepp.options import input_scale
from lepp.refine2d import refine_state, shape_bounds
from lepp.tri import check, thin
from lepp.tri.state import Bounds

from conftest import assert_valid, pslg_of


def _refined_state(d, e, variant="ordered", point="midpoint", max_area=None):
    """The engine state after the paper's refinement alone (no cleanup), in the
    engine's scaled units, with the vertex count before refinement."""
    xy = np.asarray(d["vertices"], np.float64)
    s = input_scale(xy)
    st = M2.build_cdt(np.ldexp(xy, s), d.get("segments"),
                      None if d.get("holes") is None else np.ldexp(np.asarray(d["holes"],
                                                                             float), s))
    n_v0 = st.n_v
    ma = None if max_area is None else math.ldexp(max_area, 2 * s)
    m = refine_state(st, min_angle=e, variant=variant, point=point, max_area=ma,
                     cleanup=False)
    assert m.report["stopped"] == "done"
    s2b, aspb, theta, _ = shape_bounds(e, "angle", None)
    return st, n_v0, Bounds(s2b, aspb, theta, 0)


def _alive(st):
    alive = np.flatnonzero(st.ALIVE[:st.n_tri])
    tris = st.V.reshape(-1, 3)[alive].astype(np.int64)
    he = (3 * alive[:, None] + np.arange(3)).ravel()
    con = he[(st.C[he] > 0) | (st.TW[he] < 0)]
    seg = np.c_[st.V[con], st.V[con - 2 * (con % 3 == 2) + (con % 3 != 2)]]
    return tris, seg


def _min_angles(P, T):
    """Smallest angle (degrees) of each triangle, by plain trigonometry (independent of
    the engine's sin^2 test)."""
    out = np.full(len(T), 180.0)
    for k in range(3):
        a, b, c = P[T[:, k]], P[T[:, (k + 1) % 3]], P[T[:, (k + 2) % 3]]
        u, w = b - a, c - a
        cosv = (u * w).sum(1) / np.sqrt((u * u).sum(1) * (w * w).sum(1))
        out = np.minimum(out, np.degrees(np.arccos(np.clip(cosv, -1, 1))))
    return out


def _areas(P, T):
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    return 0.5 * ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])


def _remove_one_by_one(st, n_v0, B, e, convex, area_bound=None):
    """Try every Steiner vertex once (most recent first) and check the mesh after each
    attempt: unchanged when the vertex stays; after a removal, a valid constrained
    Delaunay triangulation (brute force, exact, for convex domains without interior
    segments: plain Delaunay), of the same area, with no new triangle below the angle
    bound except at an apex of a small input angle, none above the area bound.
    Returns the number removed."""
    S = thin.scratch(st.n_v)
    P = st.P
    tris0, _ = _alive(st)
    area0 = _areas(P, tris0).sum()
    removed = 0
    for v in range(st.n_v - 1, n_v0 - 1, -1):
        before = [a[: 3 * st.n_tri].copy() for a in (st.V, st.TW, st.C)] + \
            [st.ALIVE[:st.n_tri].copy(), st.AMAX[:st.n_tri].copy()]
        old_tris = {tuple(sorted(t)) for t in _alive(st)[0].tolist()}
        lost = thin.try_remove(st.mesh, st.marks, B, S, v)
        after = [a[: 3 * st.n_tri] for a in (st.V, st.TW, st.C)] + \
            [st.ALIVE[:st.n_tri], st.AMAX[:st.n_tri]]
        if lost == 0:
            for x, y in zip(before, after):
                assert np.array_equal(x, y), f"vertex {v} stayed but the mesh changed"
            continue
        removed += 1
        assert st.VE[v] < 0
        tris, seg = _alive(st)
        assert not np.any(tris == v)
        assert len(tris) == len(old_tris) - lost
        check.check_orientation(P, tris)
        check.check_conformity(P, tris)
        check.check_constrained_delaunay(P, tris, seg)
        if convex:
            assert check.brute_force_delaunay_ok(P, tris) == []
        assert _areas(P, tris).sum() == pytest.approx(area0, rel=1e-12)
        new = np.array([t for t in tris.tolist() if tuple(sorted(t)) not in old_tris])
        assert len(new) > 0
        ang = _min_angles(P, new)
        low = ang < e - 1e-9
        if low.any():   # only at the apex of a small input angle (criteria.exempt_shape)
            assert all(np.any(st.APEX[t] == 2) for t in new[low]), (v, ang[low])
        if area_bound is not None:
            assert _areas(P, new).max() <= area_bound * (1 + 1e-12)
        for w in np.unique(new):
            assert st.VE[w] >= 0 and st.V[st.VE[w]] == w
    return removed


@pytest.mark.parametrize("e", [20, 25, 30])
@pytest.mark.parametrize("variant", ["ordered", "non-ordered", "all-triangles"])
def test_each_removal_square_brute_force(e, variant):
    """square40 is convex without interior segments: its CDT is Delaunay, checked with
    exact rational arithmetic against every vertex after each removal."""
    st, n_v0, B = _refined_state(examples.get("square40"), e, variant)
    assert _remove_one_by_one(st, n_v0, B, e, convex=True) > 0


@pytest.mark.parametrize("name", ["A", "comb", "plate", "interior_edge", "l_shape"])
@pytest.mark.parametrize("point", ["midpoint", "centroid", "offcenter"])
def test_each_removal_examples(name, point):
    """Holes, interior segments, small input angles: constrained Delaunay and the angle
    bound after each removal; segment vertices go as well as interior ones."""
    d = examples.get(name)
    st, n_v0, B = _refined_state(d, 28, point=point)
    _remove_one_by_one(st, n_v0, B, 28, convex=False)


def _polygons(st, S, v):
    """The hole polygons (offset, vertex count, area bound) of Steiner vertex v as
    thin.try_remove loads them before its ear searches: the whole link (inside the
    domain), the link closed by the merged boundary edge, or the two sides of an interior
    segment; [] where try_remove gives up before any search."""
    k, closed = thin._collect(st.mesh, v, S.W, S.E)
    if k < 0:
        return []
    spoke = [(st.C[S.E[i]] != 0 or st.TW[S.E[i]] < 0) and (closed or i > 0) for i in range(k)]
    con = [i for i in range(k) if spoke[i]]
    amax = lambda s, n: float(min(st.AMAX[S.QS[s:s + n]]))      # noqa: E731
    if closed and not con and k >= 3:
        return [(0, thin._load(st.mesh, S, 0, k, k, -1, 0, 0), amax(0, k))]
    if not closed and not con and k >= 2:
        c = int(st.C[S.E[0]])
        return [(0, thin._load(st.mesh, S, 0, k, k, max(c, 0), 0, 0), amax(0, k))]
    if closed and len(con) == 2 and st.C[S.E[con[0]]] > 0:
        i1, i2 = con
        c = int(st.C[S.E[i1]])
        if i2 - i1 < 2 or k - (i2 - i1) < 2:
            return []
        L = thin.MAX_DEG + 2
        m1 = thin._load(st.mesh, S, i1, i2, k, c, 0, 0)
        m2 = thin._load(st.mesh, S, i2, i1 + k, k, c, L, m1 - 1)
        return [(0, m1, amax(0, m1 - 1)), (L, m2, amax(m1 - 1, m2 - 1))]
    return []


@pytest.mark.parametrize("name,e,point", [("square40", 30, "midpoint"),
                                          ("A", 30, "midpoint"), ("comb", 25, "midpoint"),
                                          ("plate", 30, "centroid"),
                                          ("interior_edge", 28, "offcenter"),
                                          ("l_shape", 30, "midpoint")])
def test_cannot_clear_only_where_the_ears_fail(name, e, point):
    """thin._cannot_clear, the quick test before the ear search, says True only for a
    polygon whose ear search (thin._ears) fails, on every hole polygon of every Steiner
    vertex of refined meshes (with and without an area bound); and it does take most of
    the failures (else it would save nothing)."""
    d = examples.get(name)
    fails = caught = 0
    for max_area in (None, 0.002):
        st, n_v0, B = _refined_state(d, e, point=point, max_area=max_area)
        S = thin.scratch(st.n_v)
        for v in range(n_v0, st.n_v):
            for o, m, amax in _polygons(st, S, v):
                if m <= 3:
                    continue
                cut = thin._cannot_clear(st.P, S.Q, o, m, st.APEX, B, amax)
                ok = thin._ears(st.P, S, o, m, 0, st.APEX, B, amax)
                assert not (cut and ok), (name, v)
                fails += not ok
                caught += bool(cut)
    assert fails > 0 and caught >= 0.5 * fails, (name, fails, caught)


def test_area_bound_kept():
    d = examples.get("square40")
    assert input_scale(np.asarray(d["vertices"], float)) == 0   # engine units = input's
    st, n_v0, B = _refined_state(d, 20, max_area=0.01)
    # (the exact local test of every edge: Delaunay too, the domain being convex)
    assert _remove_one_by_one(st, n_v0, B, 20, convex=False, area_bound=0.01) > 0


def test_segment_vertices_are_removed():
    """On "plate" (holes) and "interior_edge" the paper's rule splits segments that
    the criteria do not need split: some of those points go, and the segments stay the
    input's (every input vertex kept, every segment covered)."""
    for name in ("plate", "interior_edge"):
        _segment_vertices_removed(examples.get(name), 30)


def _segment_vertices_removed(d, e):
    plain = lepp.triangulate(d["vertices"], d["segments"], d.get("holes"), min_angle=e,
                             cleanup=False)
    m = lepp.triangulate(d["vertices"], d["segments"], d.get("holes"), min_angle=e)
    assert len(m.segments) < len(plain.segments)
    assert m.report["removed"] == len(plain.points) - len(m.points) > 0
    assert_valid(m, pslg_of(d), refined=True, min_angle=e)


@pytest.mark.parametrize("name", examples.benchmark_set())
def test_cleanup_meets_criteria_and_saves_vertices(name):
    d = examples.get(name)
    for e in (20, 30):
        plain = lepp.triangulate(d["vertices"], d.get("segments"), d.get("holes"),
                                 min_angle=e, cleanup=False)
        m = lepp.triangulate(d["vertices"], d.get("segments"), d.get("holes"), min_angle=e)
        rep = m.report
        assert rep["stopped"] == "done" and m.complete
        assert rep["removed"] == len(plain.points) - len(m.points) >= 0
        assert not rep["cleanup_seconds"] < 0     # NaN on the fused small path
        # no unused Steiner point is left behind by the compaction
        used = np.zeros(len(m.points), bool)
        used[m.triangles] = True
        assert used[len(d["vertices"]):].all()
        assert_valid(m, pslg_of(d), refined=True, min_angle=e)


def test_coastline_fewer_vertices():
    d = examples.synthetic_coastline(8)
    plain = lepp.triangulate(d["vertices"], d["segments"], min_angle=30, cleanup=False)
    m = lepp.triangulate(d["vertices"], d["segments"], min_angle=30)
    assert len(m.points) < 0.95 * len(plain.points)
    assert_valid(m, pslg_of(d), refined=True, min_angle=30)


# --------------------------------------------------------------------------- option
def test_option_values():
    d = examples.get("square40")
    with pytest.raises(InputError, match="cleanup must be True or False"):
        lepp.triangulate(d["vertices"], d["segments"], min_angle=25, cleanup="yes")
    # False asks for nothing: accepted without a criterion; True does nothing there
    lepp.triangulate(d["vertices"], d["segments"], cleanup=False)
    with pytest.raises(InputError, match="^cleanup does nothing"):
        lepp.triangulate(d["vertices"], d["segments"], cleanup=True)


def test_not_after_budget_nor_under_split_segments():
    d = examples.get("plate")
    m = lepp.triangulate(d["vertices"], d["segments"], d.get("holes"), min_angle=30,
                         max_vertices=150)
    assert m.report["stopped"] == "budget" and m.report["removed"] == 0
    m = lepp.triangulate(d["vertices"], d["segments"], d.get("holes"), min_angle=25,
                         split_segments="interior")
    assert m.report["removed"] == 0


def test_trace_last_row_is_the_cleanup():
    d = examples.get("square400")
    m = lepp.triangulate(d["vertices"], d["segments"], min_angle=25, trace=True)
    v = m.trace["vertices"]
    assert m.report["removed"] > 0
    assert v[-1] == len(m.points) == v[-2] - m.report["removed"]
    assert m.trace["min_angle"][-1] == pytest.approx(m.report["min_angle"], abs=1e-9)


# --------------------------------------------------------------------------- hypothesis
@st.composite
def boxes_with_points(draw):
    """A rectangle (its sides split at a few points) with interior points on a dyadic
    grid and perhaps one interior segment: convex, so the result is Delaunay."""
    w = draw(st.integers(4, 16)) / 8.0
    h = draw(st.integers(4, 16)) / 8.0
    ring = [(0.0, 0.0)]
    for x in sorted(set(draw(st.lists(st.integers(1, 15), max_size=3)))):
        ring.append((w * x / 16, 0.0))
    ring += [(w, 0.0), (w, h), (0.0, h)]
    n = len(ring)
    pts = draw(st.lists(st.tuples(st.integers(1, 15), st.integers(1, 15)), max_size=8,
                        unique=True))
    inner = [(w * x / 16, h * y / 16) for x, y in pts]
    V = np.array(ring + inner, np.float64)
    S = [[i, (i + 1) % n] for i in range(n)]
    if len(inner) >= 2 and draw(st.booleans()):
        S.append([n, n + 1])
    return {"vertices": V, "segments": np.array(S)}, len(S) == n


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(boxes_with_points(), st.sampled_from([20.0, 25.0, 28.0, 30.0]),
       st.sampled_from(["ordered", "non-ordered", "all-triangles"]),
       st.sampled_from(["midpoint", "centroid"]))
def test_hypothesis_each_removal(box, e, variant, point):
    d, convex = box
    st_, n_v0, B = _refined_state(d, e, variant, point)
    _remove_one_by_one(st_, n_v0, B, e, convex=convex)


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(boxes_with_points(), st.sampled_from([20.0, 25.0, 30.0]),
       st.sampled_from(["ordered", "non-ordered", "all-triangles"]),
       st.sampled_from(["midpoint", "centroid", "offcenter"]))
def test_hypothesis_cleanup_result(box, e, variant, point):
    d, _ = box
    plain = lepp.triangulate(d["vertices"], d["segments"], min_angle=e, variant=variant,
                             point=point, cleanup=False)
    m = lepp.triangulate(d["vertices"], d["segments"], min_angle=e, variant=variant,
                         point=point)
    assert m.report["stopped"] == "done" and m.complete
    assert len(m.points) == len(plain.points) - m.report["removed"]
    assert_valid(m, d, refined=True, min_angle=e)
