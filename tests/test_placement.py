"""The off-centre point rule (point="offcenter", lepp/tri/placement.py).

Every mesh goes through the independent checker (conftest.assert_valid: orientation,
conformity, input kept, segments covered, constrained Delaunay, area, holes) and the
exemption contract (conftest.assert_exemptions: every triangle that is not exempt has
all its angles >= e, every exemption is justified by a small input angle).
"""
import math

import numpy as np
import pytest

import lepp
from lepp import InputError, examples
from lepp.examples import synthetic_coastline
from lepp.tri.placement import offcenter_target, OFF_FACTOR

from conftest import assert_exemptions, assert_valid, effective_pslg

VARIANTS = ["ordered", "non-ordered", "all-triangles"]
ANGLES = [20, 25, 28, 30]


def _run(ex, **kw):
    return lepp.triangulate(ex["vertices"], ex["segments"],
                            ex["holes"] if len(ex["holes"]) else None, **kw)


@pytest.mark.parametrize("name", ["square40", "A", "comb", "plate", "interior_edge",
                                  "square_with_hole"])
@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("e", ANGLES)
def test_offcenter_meets_the_bound(name, variant, e):
    ex = examples.get(name)
    m = _run(ex, min_angle=e, variant=variant, point="offcenter")
    assert m.report["stopped"] == "done" and m.complete
    assert_valid(m, ex, refined=True, min_angle=e)
    V, S, _ = effective_pslg(ex)
    assert_exemptions(m, V, S, min_angle=e)


@pytest.mark.parametrize("e", [20, 30])
def test_offcenter_on_a_fractal_coastline(e):
    ex = synthetic_coastline(6)
    m = _run(ex, min_angle=e, point="offcenter")
    assert m.report["stopped"] == "done" and m.complete
    assert_valid(m, ex, refined=True, min_angle=e)
    V, S, _ = effective_pslg(ex)
    assert_exemptions(m, V, S, min_angle=e)


def test_offcenter_with_area_bound():
    ex = examples.get("square40")
    m = _run(ex, min_angle=25, max_area=0.002, point="offcenter")
    assert m.report["stopped"] == "done"
    assert_valid(m, ex, refined=True, min_angle=25)
    p = m.points[m.triangles]
    a = 0.5 * np.abs((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                     - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))
    assert a.max() <= 0.002 * (1 + 1e-12)


def test_offcenter_target_geometry():
    """A skinny triangle: the point is on the bisector of the shortest edge at the
    off-centre distance OFF_FACTOR (l/2) cot(theta/2); a fat one gets its circumcentre."""
    theta = math.radians(30.0)
    P = np.array([[0.0, 0.0], [0.1, 0.0], [0.05, 3.0]])
    V = np.array([0, 1, 2], np.int32)
    mx, my, ux, uy, dist, ok = offcenter_target(P, V, 0, theta)
    assert ok
    assert (mx, my) == (0.05, 0.0)
    assert abs(ux) < 1e-12 and abs(uy - 1.0) < 1e-12
    assert dist == pytest.approx(OFF_FACTOR * 0.05 / math.tan(theta / 2))
    # nearly equilateral: the circumcentre (distance R cos 60 = l / (2 sqrt 3) from m)
    P = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.9]])
    mx, my, ux, uy, dist, ok = offcenter_target(P, V, 0, theta)
    cy = (0.5 ** 2 + 0.9 ** 2 - 1.0 * 0.5) / (2 * 0.9)   # circumcentre (0.5, cy)
    gy = my + dist * uy
    assert ok and gy == pytest.approx(cy)
    # degenerate (collinear): no point
    P = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    assert not offcenter_target(P, V, 0, theta)[-1]


def test_offcenter_fewer_vertices_than_midpoint_at_20_degrees():
    """The reason for the rule (benchmarks/bench_vertices.py has the full table): on a
    fractal coastline at 20 degrees it needs fewer vertices than the paper's rule."""
    ex = synthetic_coastline(6)
    a = len(_run(ex, min_angle=20, point="offcenter").points)
    b = len(_run(ex, min_angle=20, point="midpoint").points)
    assert a < b


def test_unknown_point_rule():
    ex = examples.get("square40")
    with pytest.raises(InputError, match="offcenter"):
        _run(ex, min_angle=20, point="off-centre")
