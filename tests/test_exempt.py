"""The exemption contract (lepp/tri/criteria.py), on inputs with small input angles.

A triangle is exempt from the shape criteria only at a small input angle: every corner
below theta at a PSLG vertex inside a wedge narrower than theta ("input_angle"), or its
shortest edge across the apex of such a wedge ("apex_shell").  ``complete`` means every
non-exempt triangle meets every criterion.  Judged by the independent checker
(lepp.tri.check.check_shape) against the input PSLG.
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import lepp
from lepp import examples
from lepp.examples import synthetic_coastline
from lepp.tri.check import MeshCheckError, check_shape

from conftest import assert_exemptions, assert_valid, effective_pslg, pslg_of

VARIANTS = ("ordered", "non-ordered", "all-triangles")


def _pslg(d):
    return {k: d[k] for k in ("vertices", "segments", "holes") if d.get(k) is not None}


def _contract(pslg, **opts):
    m = lepp.triangulate(**pslg, **opts)
    V, S, _ = effective_pslg(pslg)
    st_ = assert_exemptions(m, V, S, min_angle=opts.get("min_angle"),
                            max_aspect=opts.get("max_aspect"))
    assert m.complete, m.report["stopped"]
    assert m.report["still_bad"] == 0
    return m, st_


def star(angles_deg, r=1.0):
    """A square [-2, 2]^2 with rays from the centre at the given angles (a star of small
    input angles at an interior vertex)."""
    V = [[-2, -2], [2, -2], [2, 2], [-2, 2], [0, 0]]
    S = [[0, 1], [1, 2], [2, 3], [3, 0]]
    for a in angles_deg:
        V.append([r * math.cos(math.radians(a)), r * math.sin(math.radians(a))])
        S.append([4, len(V) - 1])
    return {"vertices": V, "segments": S}


def wedge(angle_deg, apex_on_boundary=True):
    """The square [0, 4]^2 with a segment from a corner (or from inside) at a small angle
    to the bottom side (or to another interior segment)."""
    a = math.radians(angle_deg)
    if apex_on_boundary:
        V = [[0, 0], [4, 0], [4, 4], [0, 4], [2 * math.cos(a), 2 * math.sin(a)]]
        S = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 4]]
    else:
        V = [[0, 0], [4, 0], [4, 4], [0, 4], [1, 1], [3, 1],
             [1 + 2 * math.cos(a), 1 + 2 * math.sin(a)]]
        S = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [4, 6]]
    return {"vertices": V, "segments": S}


@pytest.mark.parametrize("level", [6, 8])
@pytest.mark.parametrize("variant", VARIANTS)
def test_fractal_coastline(level, variant):
    m, st_ = _contract(_pslg(synthetic_coastline(level)), min_angle=30, variant=variant)
    # the coastline has small input angles: exemptions happen, every one at such an angle
    assert sum(m.report["exempt"].values()) > 0
    assert st_["min_angle_non_exempt"] >= 30 * (1 - 1e-9)


@pytest.mark.parametrize("e", [20, 25, 30])
@pytest.mark.parametrize("angles", [(0, 7, 15, 40, 100, 101.5, 250),
                                    (0, 3, 6, 9, 12, 15, 18),
                                    (10, 40, 70, 100)])
def test_star(angles, e):
    m, _ = _contract(star(angles), min_angle=e)
    assert_valid(m, star(angles), refined=True, min_angle=e)
    # a wedge at least as wide as e exempts nothing at its apex
    if min(np.diff(sorted(angles))) >= e:
        assert m.report["exempt"]["input_angle"] == 0


@pytest.mark.parametrize("angle", [1, 5, 12, 20, 29, 31, 45])
@pytest.mark.parametrize("inside", [True, False])
@pytest.mark.parametrize("variant", VARIANTS)
def test_wedge(angle, inside, variant):
    m, _ = _contract(wedge(angle, not inside), min_angle=30, variant=variant)
    if angle > 30:
        assert sum(m.report["exempt"].values()) == 0
        assert m.report["min_angle"] >= 30 - 1e-9
    else:
        assert m.report["exempt"]["input_angle"] >= 1


@pytest.mark.parametrize("e", [20, 30])
def test_comb(e):
    ex = examples.get("comb")
    m, _ = _contract(_pslg(ex), min_angle=e)
    assert_valid(m, pslg_of(ex), refined=True, min_angle=e)


@pytest.mark.parametrize("opts", [dict(min_angle=30, max_aspect=10), dict(max_aspect=3),
                                  dict(min_angle=20, max_aspect=2.5),
                                  dict(min_angle=25, criterion="aspect")])
@pytest.mark.parametrize("name", ["A", "comb", "plate"])
def test_both_shape_criteria(name, opts):
    """max_aspect adds to min_angle: a triangle is bad if it fails either."""
    m = lepp.triangulate(**_pslg(examples.get(name)), **opts)
    V, S, _ = effective_pslg(_pslg(examples.get(name)))
    max_aspect = opts.get("max_aspect")
    min_angle = opts.get("min_angle")
    if opts.get("criterion") == "aspect":
        max_aspect, min_angle = 2 / math.tan(math.radians(opts["min_angle"])), None
    assert_exemptions(m, V, S, min_angle=min_angle, max_aspect=max_aspect)
    assert m.complete


def test_both_criteria_on_small_angles():
    m, st_ = _contract(star((0, 7, 15, 40, 100)), min_angle=30, max_aspect=4)
    assert st_["max_aspect_non_exempt"] <= 4 * (1 + 1e-9)
    assert st_["min_angle_non_exempt"] >= 30 * (1 - 1e-9)


def test_aspect_and_aspect_conflict():
    with pytest.raises(lepp.InputError, match="max_aspect"):
        lepp.triangulate(**wedge(20), min_angle=25, criterion="aspect", max_aspect=4)


def test_checker_catches_a_false_exemption():
    """The checker is not a rubber stamp: an exemption away from any small input angle,
    a good triangle listed as exempt, and a bad one not listed all fail."""
    sq = {"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]], "segments": [[0, 1], [1, 2], [2, 3], [3, 0]]}
    m = lepp.triangulate(**sq, min_angle=30)
    V, S, _ = effective_pslg(sq)
    with pytest.raises(MeshCheckError, match="exempt"):
        check_shape(m.points, m.triangles, V, S, {"input_angle": [0], "apex_shell": []},
                    min_angle=30)
    # a skinny triangle in a square (no small input angle) is bad and not exempt
    P = np.array([[0, 0], [1, 0], [1, 0.1], [0, 1]], float)
    T = np.array([[0, 1, 2], [0, 2, 3]])
    with pytest.raises(MeshCheckError, match="not exempt"):
        check_shape(P, T, P, [[0, 1], [1, 2], [2, 3], [3, 0]], {}, min_angle=30)
    with pytest.raises(MeshCheckError, match="not at a small input angle"):
        check_shape(P, T, P, [[0, 1], [1, 2], [2, 3], [3, 0]],
                    {"input_angle": [0]}, min_angle=30)
    # the same skinny corner at a genuinely small input angle is accepted
    P2 = np.array([[0, 0], [1, 0], [1, 0.1]], float)
    st_ = check_shape(P2, np.array([[0, 1, 2]]), P2, [[0, 1], [1, 2], [2, 0]],
                      {"input_angle": [0]}, min_angle=30)
    assert st_["n_exempt"] == {"input_angle": 1}


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(angles=st.lists(st.floats(0.5, 80.0), min_size=1, max_size=5),
       e=st.sampled_from([20.0, 25.0, 28.0, 30.0]),
       variant=st.sampled_from(VARIANTS), point=st.sampled_from(["midpoint", "centroid"]),
       r=st.floats(0.3, 1.8))
def test_hypothesis_small_angle_stars(angles, e, variant, point, r):
    """Rays from an interior vertex at random gaps (0.5 to 80 degrees): the run finishes,
    and every triangle below the bound is exempt at a small input angle."""
    rays = np.cumsum(angles)
    if rays[-1] >= 359.0:
        rays = rays * (359.0 / rays[-1])
    _contract(star(list(rays), r), min_angle=e, variant=variant, point=point)
