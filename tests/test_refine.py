"""LEPP-Delaunay quality refinement (lepp.triangulate with min_angle / max_area / size).

Every refined mesh is checked by the independent checker (conftest.assert_valid with
refined=True: Steiner midpoints on slanted segments are rounded, so collinearity on
input segments is tested with a relative tolerance of 1e-12), including the constrained
Delaunay property, the domain area, holes, and the angle bound outside the triangles
lepp exempts (report["small_input_angle_triangles"]).
"""
import math

import numpy as np
import pytest

import lepp
from lepp import InputError, examples
from lepp.tri import check

from conftest import (assert_valid, edge_set, mesh_edges, pslg_of, regression_cases,
                      run_regression_case)

VARIANTS = ["ordered", "non-ordered", "all-triangles"]
POINTS = ["midpoint", "centroid"]
ANGLES = [20, 25, 28, 30]


def load(name):
    return examples.get(name)


def refine(ex, **kw):
    return lepp.triangulate(ex["vertices"], ex["segments"], ex.get("holes"), **kw)


def areas(mesh):
    p = mesh.points[mesh.triangles]
    return 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                  - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))


def min_angles(mesh):
    p = mesh.points[mesh.triangles]
    out = np.full(len(p), np.inf)
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        w = p[:, (k + 2) % 3] - p[:, k]
        ang = np.degrees(np.arctan2(np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]),
                                    (u * w).sum(axis=1)))
        out = np.minimum(out, ang)
    return out


def corner_angles(mesh):
    p = mesh.points[mesh.triangles]
    out = np.empty((len(p), 3))
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        w = p[:, (k + 2) % 3] - p[:, k]
        out[:, k] = np.degrees(np.arctan2(np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]),
                                          (u * w).sum(axis=1)))
    return out


def check_exempt_are_small_input_angles(mesh, e, n_input):
    """Every exempt triangle is bad, and its badness is at a small input angle: each of
    its corners below the bound at an input vertex (cause input_angle), or its shortest
    edge across the apex of one (cause apex_shell)."""
    ex = mesh.report["exempt_triangles"]
    ia = ex["input_angle"]
    assert len(set(ia)) == len(ia)
    if ia:
        ang = corner_angles(mesh)[ia]
        assert np.all(ang.min(axis=1) < e)
        small = ang < e - 1e-9
        verts = mesh.triangles[ia][small]
        assert np.all(verts < n_input), "an exempt small angle is not at an input vertex"
    if ex["apex_shell"]:
        ang = corner_angles(mesh)[ex["apex_shell"]]
        assert np.all(ang.min(axis=1) < e)


# ---------------------------------------------------------------------------
# the benchmark matrix: every angle x variant x point rule on the benchmark set
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("point", POINTS)
@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("e", ANGLES)
@pytest.mark.parametrize("name", examples.benchmark_set())
def test_benchmark_matrix(name, e, variant, point):
    ex = load(name)
    mesh = refine(ex, min_angle=e, variant=variant, point=point)
    rep = mesh.report
    assert rep["stopped"] == "done", rep["stopped"]
    assert mesh.complete is True
    assert rep["still_bad"] == 0
    stats = assert_valid(mesh, pslg_of(ex), refined=True, min_angle=e)
    check_exempt_are_small_input_angles(mesh, e, len(ex["vertices"]))
    # the reported minimum angle is the true one (over all triangles, exempt included)
    assert rep["min_angle"] == pytest.approx(min_angles(mesh).min(), abs=1e-9)
    if not rep["small_input_angle_triangles"]:
        assert rep["min_angle"] >= e - 1e-9
        assert stats["min_angle"] >= e - 1e-9
    # refinement only adds points; the input ones keep their places
    assert len(mesh.points) >= len(ex["vertices"])
    # (the cleanup after refinement removed rep["removed"] of them again)
    assert rep["inserted"] - rep["removed"] == len(mesh.points) - len(ex["vertices"])


def test_known_stall_case_reports_what_happens():
    """square400, 30 degrees, all-triangles + midpoint: either it finishes (possibly by
    the documented fallback, which the report names) or it stops flagged as stalled."""
    ex = examples.get("square400")
    mesh = refine(ex, min_angle=30, variant="all-triangles", point="midpoint")
    rep = mesh.report
    if rep["stopped"] == "done":
        assert mesh.complete
        assert_valid(mesh, pslg_of(ex), refined=True, min_angle=30)
    else:
        assert "stalled" in rep["stopped"] and not mesh.complete
        assert_valid(mesh, pslg_of(ex), refined=True)


@pytest.mark.parametrize("name", ["square_with_hole", "minimal_polygon"])
@pytest.mark.parametrize("variant", VARIANTS)
def test_other_examples_30(name, variant):
    ex = examples.get(name)
    mesh = refine(ex, min_angle=30, variant=variant)
    assert mesh.report["stopped"] == "done" and mesh.complete
    assert_valid(mesh, pslg_of(ex), refined=True, min_angle=30)


def test_refined_segment_markers_and_neighbors():
    ex = examples.get("plate")
    mesh = refine(ex, min_angle=28, segment_markers=ex["segment_markers"])
    assert_valid(mesh, pslg_of(ex), refined=True, min_angle=28)
    # every boundary edge is a segment edge, and markers name the ring it lies on:
    # the outer rectangle (1) or one of the circles (2 + k)
    _, bd = mesh_edges(mesh.triangles)
    assert edge_set(bd) == edge_set(mesh.segments)
    P = mesh.points
    for (a, b), mk in zip(mesh.segments, mesh.segment_markers):
        mid = (P[a] + P[b]) / 2
        on_rect = min(mid[0], 10 - mid[0], mid[1], 4 - mid[1]) < 1e-12
        assert (mk == 1) == on_rect
        if not on_rect:
            cx = 10 / 3 * (mk - 2 + 0.5)
            assert abs(math.hypot(P[a, 0] - cx, P[a, 1] - 2) - 1.0) < 1e-12


def test_refine_point_cloud_hull_and_crossings():
    pts = examples.random_points(300, seed=4)
    mesh = lepp.triangulate(pts["vertices"], min_angle=30)
    assert mesh.complete
    assert_valid(mesh, {"vertices": pts["vertices"], "area": pts["area"]}, refined=True,
                 min_angle=30)
    # crossing segments and duplicates through refinement
    V = [[0, 0], [3, 0], [3, 7], [0, 7], [0, 1], [1, 0], [0, 0], [3, 7]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0], [6, 7], [4, 5]]
    mesh = lepp.triangulate(V, S, min_angle=28)
    assert mesh.complete and mesh.report["duplicates"] == {6: 0, 7: 2}
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 21.0}, refined=True,
                 min_angle=28)


def test_regions_and_holes_through_refinement():
    V = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]], float)
    S = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 4]]
    ring = [[1.25, 0.25], [1.75, 0.25], [1.75, 0.75], [1.25, 0.75]]
    mesh = lepp.triangulate(V, S, holes=[ring], regions=[[0.5, 0.5, 1.0], [1.1, 0.5, 2.0]],
                            min_angle=30)
    assert_valid(mesh, {"vertices": V, "segments": S, "holes": [ring], "area": 1.75},
                 refined=True, min_angle=30)
    cen = mesh.points[mesh.triangles].mean(axis=1)
    assert np.array_equal(mesh.triangle_attributes, np.where(cen[:, 0] < 1, 1.0, 2.0))


# ---------------------------------------------------------------------------
# area and size bounds
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("min_angle", [None, 25])
def test_max_area(variant, min_angle):
    ex = examples.get("plate")
    a_max = 0.01
    mesh = refine(ex, max_area=a_max, min_angle=min_angle, variant=variant)
    assert mesh.complete and mesh.report["stopped"] == "done"
    assert areas(mesh).max() <= a_max
    assert_valid(mesh, pslg_of(ex), refined=True, min_angle=min_angle)
    # the area bound forces roughly area / a_max triangles at least
    assert len(mesh.triangles) >= ex["area"] / a_max


def test_max_area_tiny_domain_and_point_rules():
    ex = examples.get("comb")
    for point in POINTS:
        mesh = refine(ex, max_area=1e-3, point=point, min_angle=20)
        assert mesh.complete
        assert areas(mesh).max() <= 1e-3
        assert_valid(mesh, pslg_of(ex), refined=True, min_angle=20)


@pytest.mark.parametrize("variant", VARIANTS)
def test_size_callable_vectorised(variant):
    ex = examples.get("plate")
    calls = []

    def size(x, y):
        calls.append((np.shape(x), np.shape(y)))
        return 0.04 + 0.03 * x + 0.01 * y

    mesh = refine(ex, size=size, min_angle=20, variant=variant)
    assert calls and all(sx == sy and len(sx) == 1 for sx, sy in calls)
    assert any(sx[0] > 1 for sx, _ in calls)          # called on arrays, not per point
    assert mesh.complete
    assert_valid(mesh, pslg_of(ex), refined=True, min_angle=20)
    cen = mesh.points[mesh.triangles].mean(axis=1)
    h = 0.04 + 0.03 * cen[:, 0] + 0.01 * cen[:, 1]
    assert np.all(areas(mesh) <= math.sqrt(3) / 4 * h * h * (1 + 1e-12))
    # graded: the left end (small h) is finer than the right end
    left = (cen[:, 0] < 1).sum()
    right = (cen[:, 0] > 9).sum()
    assert left > 2 * right


def test_size_scalar_and_bad_size():
    ex = examples.get("l_shape")
    mesh = refine(ex, size=lambda x, y: 0.2)
    assert areas(mesh).max() <= math.sqrt(3) / 4 * 0.04 * (1 + 1e-12)
    assert_valid(mesh, pslg_of(ex), refined=True)
    for bad in (lambda x, y: -np.ones_like(x), lambda x, y: np.full_like(x, np.nan),
                lambda x, y: np.ones(3), lambda x, y: 0.0):
        with pytest.raises(InputError, match="size"):
            refine(ex, size=bad)


def test_per_region_max_area():
    V = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]], float)
    S = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 4]]
    mesh = lepp.triangulate(V, S, regions=[[0.5, 0.5, 1.0, 0.01], [1.5, 0.5, 2.0, 0.001]])
    assert mesh.complete
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 2.0}, refined=True)
    cen = mesh.points[mesh.triangles].mean(axis=1)
    a = areas(mesh)
    left, right = cen[:, 0] < 1, cen[:, 0] > 1
    assert a[left].max() <= 0.01 and a[right].max() <= 0.001
    assert np.all(mesh.triangle_attributes[left] == 1.0)
    assert np.all(mesh.triangle_attributes[right] == 2.0)
    assert right.sum() > 5 * left.sum()
    # a global max_area tighter than a region's wins; 0 / inf region areas mean no bound
    mesh = lepp.triangulate(V, S, regions=[[0.5, 0.5, 1.0, 0.01], [1.5, 0.5, 2.0, 0.0]],
                            max_area=0.005, min_angle=20)
    assert areas(mesh).max() <= 0.005
    assert_valid(mesh, {"vertices": V, "segments": S, "area": 2.0}, refined=True,
                 min_angle=20)


# ---------------------------------------------------------------------------
# budgets
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("variant", VARIANTS)
def test_max_vertices_budget(variant):
    ex = examples.get("plate")
    for budget in (150, 333, 1000):
        mesh = refine(ex, max_area=1e-3, min_angle=25, max_vertices=budget, variant=variant)
        assert len(mesh.points) <= budget
        assert mesh.n_vertices <= budget
        assert mesh.complete is False and mesh.report["stopped"] == "budget"
        assert mesh.report["still_bad"] > 0
        assert_valid(mesh, pslg_of(ex), refined=True)
    # a budget at or below the input size leaves the CDT alone
    mesh = refine(ex, max_area=1e-3, max_vertices=10, variant=variant)
    assert len(mesh.points) == len(ex["vertices"]) and mesh.report["stopped"] == "budget"


@pytest.mark.parametrize("variant", VARIANTS)
def test_max_triangles_budget(variant):
    ex = examples.get("plate")
    for budget in (200, 201, 555, 1000):
        mesh = refine(ex, max_area=1e-3, min_angle=25, max_triangles=budget, variant=variant)
        # one insertion adds up to two triangles: the budget may be passed by one
        assert len(mesh.triangles) <= budget + 1
        assert len(mesh.triangles) >= budget - 2
        assert mesh.complete is False and mesh.report["stopped"] == "budget"
        assert_valid(mesh, pslg_of(ex), refined=True)


@pytest.mark.parametrize("variant", VARIANTS)
def test_max_triangles_budget_exact(variant):
    ex = examples.get("plate")
    for budget in range(200, 206):
        mesh = refine(ex, max_area=1e-3, max_triangles=budget, variant=variant)
        assert len(mesh.triangles) <= budget, (budget, len(mesh.triangles))


def test_budget_not_reached_is_complete():
    ex = examples.get("square40")
    mesh = refine(ex, min_angle=30, max_vertices=10 ** 6, max_triangles=10 ** 6)
    assert mesh.complete and mesh.report["stopped"] == "done"


def test_budget_best_mesh_for_budget_ordered():
    """The ordered variant treats the worst triangles first: with a budget, the
    minimum angle never gets worse than the CDT's, and grows with the budget."""
    ex = examples.get("plate")
    cdt = refine(ex)
    prev = min_angles(cdt).min()
    for budget in (120, 200, 400):
        mesh = refine(ex, min_angle=30, max_vertices=budget, variant="ordered")
        assert mesh.report["min_angle"] >= prev - 1e-12
        prev = mesh.report["min_angle"]


# ---------------------------------------------------------------------------
# trace, callback, criterion
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("kw", [dict(min_angle=30), dict(min_angle=25, max_area=0.05),
                                dict(min_angle=28, max_vertices=300)])
def test_trace_consistent(variant, kw):
    ex = examples.get("plate")
    mesh = refine(ex, variant=variant, trace=True, **kw)
    tr = mesh.trace
    assert set(tr) >= {"vertices", "min_angle", "bins", "bin_edges"}
    v, a, b = tr["vertices"], tr["min_angle"], tr["bins"]
    assert v.ndim == 1 and len(v) >= 2 and a.shape == v.shape
    assert b.shape == (len(v), 3) and b.min() >= 0
    # one row per insertion, then one after the cleanup when it removed vertices
    removed = mesh.report["removed"]
    assert np.all(np.diff(v[:-1] if removed else v) > 0)
    if removed:
        assert v[-1] == v[-2] - removed
    assert v[0] == len(ex["vertices"]) and v[-1] == len(mesh.points)
    assert a[-1] == pytest.approx(mesh.report["min_angle"], abs=1e-9)
    assert a[0] == pytest.approx(min_angles(refine(ex)).min(), abs=1e-9)
    assert np.all(b.sum(axis=1) <= 2 * v + 10)
    assert np.all(np.diff(tr["bin_edges"]) > 0) and tr["bin_edges"][-1] == kw["min_angle"]
    if mesh.complete:
        # nothing is left below the bound, apart from the exempt triangles
        assert b[-1].sum() <= len(mesh.report["small_input_angle_triangles"])
    assert_valid(mesh, pslg_of(ex), refined=True,
                 min_angle=kw["min_angle"] if mesh.complete else None)


def test_trace_off_by_default():
    assert refine(examples.get("l_shape"), min_angle=20).trace is None


def test_trace_fallback_case():
    ex = examples.get("square400")
    mesh = refine(ex, min_angle=30, variant="all-triangles", trace=True)
    v = mesh.trace["vertices"]
    removed = mesh.report["removed"]   # the last row: after the cleanup, if it removed any
    assert np.all(np.diff(v[:-1] if removed else v) > 0) and v[-1] == len(mesh.points)
    assert mesh.trace["min_angle"][-1] == pytest.approx(mesh.report["min_angle"], abs=1e-9)


@pytest.mark.parametrize("variant", VARIANTS)
def test_callback_called(variant):
    ex = examples.get("plate")
    infos = []
    mesh = refine(ex, max_area=1e-3, min_angle=20, callback=infos.append, variant=variant)
    assert infos, "callback never called"
    for info in infos:
        assert {"vertices", "triangles", "queued", "inserted", "seconds"} <= set(info)
        # (the callback reports refinement; the cleanup after it removes vertices)
        assert 0 < info["vertices"] <= len(mesh.points) + mesh.report["removed"]
        assert 0 < info["triangles"] and info["seconds"] >= 0
    vs = [i["vertices"] for i in infos]
    assert vs == sorted(vs)
    assert mesh.complete
    assert areas(mesh).max() <= 1e-3
    # watching the run does not change it
    plain = refine(ex, max_area=1e-3, min_angle=20, variant=variant)
    assert plain.triangles.tobytes() == mesh.triangles.tobytes()
    assert plain.points.tobytes() == mesh.points.tobytes()


@pytest.mark.parametrize("variant", VARIANTS)
def test_callback_does_not_stall_area_refinement(variant):
    ex = examples.get("plate")
    mesh = refine(ex, max_area=1e-4, callback=lambda info: None, variant=variant)
    assert mesh.report["stopped"] == "done", mesh.report["stopped"]
    assert mesh.complete
    assert areas(mesh).max() <= 1e-4


def test_all_triangles_area_refinement_needs_no_fallback():
    ex = examples.get("l_shape")
    mesh = refine(ex, max_area=1e-3, variant="all-triangles")
    assert mesh.complete
    assert "fallback" not in mesh.report, mesh.report.get("fallback")


def test_callback_all_triangles_per_round():
    infos = []
    mesh = refine(examples.get("comb"), min_angle=30, variant="all-triangles",
                  callback=infos.append)
    assert len(infos) >= 2 and mesh.complete
    assert infos[-1]["vertices"] <= len(mesh.points) + mesh.report["removed"]


def test_progress_does_not_break(capsys):
    mesh = refine(examples.get("l_shape"), min_angle=25, progress=True)
    assert mesh.complete


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("e", [20, 28])
def test_criterion_aspect(variant, e):
    """criterion="aspect" with min_angle=e bounds longest edge / smallest height by
    2 cot(e), the worst ratio among triangles whose smallest angle is e."""
    ex = examples.get("plate")
    mesh = refine(ex, min_angle=e, criterion="aspect", variant=variant)
    assert mesh.complete and mesh.report["stopped"] == "done"
    assert_valid(mesh, pslg_of(ex), refined=True)
    p = mesh.points[mesh.triangles]
    l2 = np.max([((p[:, (k + 1) % 3] - p[:, k]) ** 2).sum(axis=1) for k in range(3)], axis=0)
    aspect = l2 / (2 * areas(mesh))
    keep = np.ones(len(p), bool)
    keep[mesh.report["small_input_angle_triangles"]] = False
    assert np.all(aspect[keep] <= 2 / math.tan(math.radians(e)) * (1 + 1e-9))


def test_centroid_vs_midpoint_differ_but_both_valid():
    ex = examples.get("A")
    a = refine(ex, min_angle=28, point="midpoint")
    b = refine(ex, min_angle=28, point="centroid")
    assert a.complete and b.complete
    assert not (len(a.points) == len(b.points) and np.array_equal(a.points, b.points))


def test_refinement_deterministic():
    ex = examples.get("plate")
    for variant in VARIANTS:
        a = refine(ex, min_angle=30, max_area=0.05, variant=variant)
        b = refine(ex, min_angle=30, max_area=0.05, variant=variant)
        assert a.points.tobytes() == b.points.tobytes()
        assert a.triangles.tobytes() == b.triangles.tobytes()
        assert a.segments.tobytes() == b.segments.tobytes()


def test_refine_scaled_input():
    ex = examples.get("comb")
    for s in (1e-6, 2.0 ** 20, 1e9):
        scaled = dict(pslg_of(ex), vertices=ex["vertices"] * s, area=ex["area"] * s * s)
        mesh = lepp.triangulate(scaled["vertices"], ex["segments"], min_angle=28)
        assert mesh.complete
        assert_valid(mesh, scaled, refined=True, min_angle=28)


# ---------------------------------------------------------------------------
# invalid options
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("kw, pattern", [
    (dict(min_angle=0), "min_angle"),
    (dict(min_angle=-5), "min_angle"),
    (dict(min_angle=35), "min_angle"),
    (dict(min_angle=90), "min_angle"),
    (dict(min_angle=np.nan), "min_angle"),
    (dict(max_area=0), "max_area"),
    (dict(max_area=-1.0), "max_area"),
    (dict(max_area=np.inf), "max_area"),
    (dict(max_area=np.nan), "max_area"),
    (dict(min_angle=20, variant="fast"), "variant"),
    (dict(min_angle=20, point="circumcenter"), "point"),
    (dict(min_angle=20, criterion="radius-edge"), "criterion"),
    (dict(min_angle=20, max_vertices=0), "max_vertices"),
    (dict(min_angle=20, max_vertices=2.5), "max_vertices"),
    (dict(min_angle=20, max_triangles=-1), "max_triangles"),
    (dict(max_area=0.1, max_triangles=0), "max_triangles"),
])
def test_invalid_options(kw, pattern):
    ex = examples.get("l_shape")
    with pytest.raises(InputError, match=pattern):
        refine(ex, **kw)


@pytest.mark.parametrize("kw", [dict(min_angle="abc"), dict(max_area="big")])
def test_invalid_option_types(kw):
    with pytest.raises(InputError):
        refine(examples.get("l_shape"), **kw)


@pytest.mark.parametrize("kw", [dict(variant="bogus"), dict(point="bogus"),
                                dict(criterion="bogus")])
def test_invalid_options_without_refinement(kw):
    with pytest.raises(InputError):
        refine(examples.get("l_shape"), **kw)


def test_max_angle_34_accepted_small_case():
    mesh = refine(examples.get("l_shape"), min_angle=33, max_vertices=2000)
    assert_valid(mesh, pslg_of(examples.get("l_shape")), refined=True,
                 min_angle=33 if mesh.complete else None)


def test_check_independence_sanity():
    """The checker does reject a refined mesh with a triangle removed."""
    ex = examples.get("l_shape")
    mesh = refine(ex, min_angle=25)
    with pytest.raises(check.MeshCheckError):
        check.check_mesh(mesh.points, mesh.triangles[1:], input_vertices=ex["vertices"],
                         input_segments=ex["segments"], area=ex["area"], collinear_tol=1e-12)


# ---------------------------------------------------------------------------
# regression fixtures (tests/regressions/*.json, kind "refine")
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("case, combo", regression_cases("refine"))
def test_regression_fixture(case, combo):
    run_regression_case(case, combo)
