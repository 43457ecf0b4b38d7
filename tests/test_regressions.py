"""Regressions, each named after the case that found it."""
import math

import numpy as np
import pytest

import lepp
from lepp import examples
from lepp.tri import check

VARIANTS = ["ordered", "non-ordered", "all-triangles"]
POINTS = ["midpoint", "centroid"]


def _valid(m, g, e):
    check.check_mesh(m.points, m.triangles, input_vertices=g["vertices"],
                     input_segments=g["segments"], segments=m.segments, area=g.get("area"),
                     min_angle=e, angle_exempt=m.report["small_input_angle_triangles"],
                     collinear_tol=1e-12)


@pytest.mark.parametrize("variant", VARIANTS)
def test_comb_boundary_cascade(variant):
    """Interior midpoints next to the comb's spine once triggered an endless cascade of
    boundary splits down to 1e-17 (degenerate triangles).  The encroachment guard of the
    point choice stops it."""
    g = examples.get("comb")
    m = lepp.triangulate(g["vertices"], g["segments"], g["holes"], min_angle=30,
                         variant=variant)
    assert m.report["stopped"] == "done" and m.complete
    _valid(m, g, 30)
    assert len(m.points) < 2000


def test_isosceles_spike_not_exempt():
    """A triangle with a small input angle at one corner and an equally small angle at a
    corner that is not an input angle must be refined, not exempted."""
    a = math.radians(5)
    v = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, math.tan(a)]])
    s = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 0]]
    for variant in VARIANTS:
        for point in POINTS:
            m = lepp.triangulate(v, s, min_angle=30, variant=variant, point=point)
            g = {"vertices": v, "segments": s}
            _valid(m, g, 30)
            ex = m.report["small_input_angle_triangles"]
            assert len(ex) >= 1
            # every exempt triangle has its small angle at the input apex (vertex 0)
            for t in ex:
                assert 0 in m.triangles[t]


def test_region_attributes_survive_refinement():
    """New triangles once lost their region attribute (0 instead of the region's)."""
    v = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0], [0.5, 1]], float)
    s = [[0, 4], [4, 1], [1, 2], [2, 5], [5, 3], [3, 0], [4, 5]]
    m = lepp.triangulate(v, s, regions=[[0.25, 0.5, 7, 0.01], [0.75, 0.5, 3, 0.001]])
    att = m.triangle_attributes
    cen = m.points[m.triangles].mean(axis=1)
    assert np.all(att[cen[:, 0] < 0.5] == 7) and np.all(att[cen[:, 0] > 0.5] == 3)
    u = m.points[m.triangles[:, 1]] - m.points[m.triangles[:, 0]]
    w = m.points[m.triangles[:, 2]] - m.points[m.triangles[:, 0]]
    area = 0.5 * np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    assert np.all(area[cen[:, 0] > 0.5] <= 0.001 * (1 + 1e-12))
    assert np.all(area[cen[:, 0] < 0.5] <= 0.01 * (1 + 1e-12))


def test_region_seed_behind_a_hole():
    """The walk towards a region seed stops at hole boundaries; location must fall back."""
    g = examples.get("plate")
    seed = [[9.5, 3.5, 5.0, 0.0]]
    m = lepp.triangulate(g["vertices"], g["segments"], g["holes"], regions=seed)
    assert np.all(m.triangle_attributes == 5.0)


def test_all_triangles_midpoint_30_terminates():
    """The all-triangles rounds with the midpoint rule once stalled near 30 degrees on the
    square with 400 boundary vertices (371k vertices, 29.58 degrees)."""
    g = examples.get("square400")
    m = lepp.triangulate(g["vertices"], g["segments"], min_angle=30, variant="all-triangles")
    _valid(m, g, 30)
    assert m.complete
    assert len(m.points) < 3 * 1279  # Triangle's pq30 count is 1279


def test_midpoint_cascade_around_a_vertex_area_run():
    """With a max area, the midpoint rule rebuilt the same bad star around one interior
    vertex at half the scale, again and again (square400, max_area 5e-6: 6M vertices).
    The LEPP path only circled that vertex; the centroid safeguard breaks the cycle."""
    g = examples.get("square400")
    m = lepp.triangulate(g["vertices"], g["segments"], min_angle=30, max_area=5e-6)
    assert m.complete and m.report["stopped"] == "done"
    assert len(m.triangles) < 400_000
    _valid(m, g, 30)


def test_aspect_criterion_enforced():
    """The aspect criterion was never applied (every aspect-bad triangle was 'exempt')."""
    g = examples.get("square40")
    for bound in (2.4, 3.0):
        m = lepp.triangulate(g["vertices"], g["segments"], max_aspect=bound)
        p, t = m.points, m.triangles
        l2 = np.max([np.sum((p[t[:, (k + 1) % 3]] - p[t[:, k]]) ** 2, axis=1)
                     for k in range(3)], axis=0)
        d1 = p[t[:, 1]] - p[t[:, 0]]
        d2 = p[t[:, 2]] - p[t[:, 0]]
        a2 = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
        assert m.complete
        assert np.all(l2 / a2 <= bound * (1 + 1e-12))
    with pytest.raises(lepp.InputError, match="max_aspect"):
        lepp.triangulate(g["vertices"], g["segments"], max_aspect=2.0)


def test_budget_never_exceeded_and_exact_budget_complete():
    """max_triangles was exceeded by one; a budget equal to the unbounded count was
    reported incomplete."""
    g = examples.get("square400")
    # the budget bounds the refinement: its exact boundary is that of the paper's
    # algorithm alone (the cleanup after it, lepp.tri.thin, would lower the count)
    full = lepp.triangulate(g["vertices"], g["segments"], min_angle=30, cleanup=False)
    for mt in (661, 1000, len(full.triangles) - 1):
        m = lepp.triangulate(g["vertices"], g["segments"], min_angle=30, max_triangles=mt)
        assert len(m.triangles) <= mt and not m.complete and m.report["stopped"] == "budget"
    m = lepp.triangulate(g["vertices"], g["segments"], min_angle=30, cleanup=False,
                         max_triangles=len(full.triangles))
    assert m.complete and len(m.triangles) == len(full.triangles)
