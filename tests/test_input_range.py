"""The input range of lepp.triangulate (issue 10, item 2).

Every finite input in the documented range meshes correctly or raises InputError; the
input is scaled by a power of two so that its extent is in [1, 2), which is exact, so
the mesh at scale 2^k is the unit-scale mesh times 2^k, bit for bit.  Outside the range
(coordinates finer than 2^-172 of the extent) InputError names the vertices.
"""
import math
from fractions import Fraction

import numpy as np
import pytest

import lepp
from lepp import InputError, TriMesh
from lepp import options
from lepp.quality import min_angles

from conftest import assert_valid


def _pslg():
    """A square with a square hole ring, an interior segment and interior vertices, all
    on a 2^-10 grid (so every scaled copy down to 2^-1000 is exact)."""
    rng = np.random.default_rng(7)
    V = np.array([[0, 0], [4, 0], [4, 4], [0, 4], [0.5, 3.25], [1.75, 3.5]], float)
    inner = np.round(rng.uniform(0.2, 3.8, size=(12, 2)) * 1024) / 1024
    inner = inner[~((inner > 1.4) & (inner < 2.6)).all(axis=1)]
    V = np.vstack([V, inner])
    S = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5]])
    ring = np.array([[1.5, 1.5], [2.5, 1.5], [2.5, 2.5], [1.5, 2.5]])
    return V, S, [ring]


def _same_mesh(a, b, k):
    """b is a with points scaled by 2^k, exactly."""
    assert np.array_equal(np.ldexp(a.points, k), b.points)
    assert np.array_equal(a.triangles, b.triangles)
    assert np.array_equal(a.segments, b.segments)
    assert np.array_equal(a.neighbors, b.neighbors)
    assert a.complete == b.complete


def _check_scaled(mesh, k, V, S, holes, **kw):
    """Validate a mesh made at scale 2^k on a copy scaled back to unit size (exact)."""
    unit = TriMesh(points=np.ldexp(mesh.points, -k), triangles=mesh.triangles,
                   segments=mesh.segments, segment_markers=mesh.segment_markers,
                   neighbors=mesh.neighbors, report=mesh.report)
    assert_valid(unit, {"vertices": V, "segments": S, "holes": holes}, **kw)


# --------------------------------------------------------------------------- outside
def test_cluster_at_1e_170_beside_unit_points_names_the_vertices():
    V = [[0, 0], [1, 0], [0, 1], [1e-170, 1e-170], [2e-170, 1e-170], [1e-170, 3e-170],
         [1, 1]]
    with pytest.raises(InputError, match=r"vertices 3, 4, 5 .*2\^-172") as exc:
        lepp.triangulate(V)
    assert list(exc.value.items) == [3, 4, 5]
    with pytest.raises(InputError, match="vertices 3, 4, 5"):
        lepp.triangulate(V, min_angle=30)


def test_why_coordinates_count_not_only_differences():
    """Every coordinate difference of these points is at least 10, yet the incircle
    determinant is about 1e-337 (the fourth point is 1e-170 off a circle that is tangent
    to the y axis there): below the smallest subnormal, so no evaluation in doubles can
    hold it.  Hence the range is stated for the coordinates (their distance to the axes
    counts), and such an input is an InputError, not a wrong mesh."""
    a, b, c = (40.0, -20.0), (40.0, 20.0), (10.0, 20.0)   # on (x - 25)^2 + y^2 = 25^2
    d = (0.0, 1e-170)
    F = [tuple(Fraction(v) for v in p) for p in (a, b, c, d)]
    rows = [[p[0] - F[3][0], p[1] - F[3][1]] for p in F[:3]]
    rows = [r + [r[0] ** 2 + r[1] ** 2] for r in rows]
    det = (rows[0][0] * (rows[1][1] * rows[2][2] - rows[1][2] * rows[2][1])
           - rows[0][1] * (rows[1][0] * rows[2][2] - rows[1][2] * rows[2][0])
           + rows[0][2] * (rows[1][0] * rows[2][1] - rows[1][1] * rows[2][0]))
    assert det != 0 and abs(det) < Fraction(2) ** -1074
    xs = sorted({p[0] for p in (a, b, c)} | {0.0})
    assert min(np.diff(xs)) >= 10
    with pytest.raises(InputError, match="vertices 3"):
        lepp.triangulate([a, b, c, d, (50.0, 1.0)])


@pytest.mark.parametrize("tiny", [5e-324, 2.0 ** -1022, 1e-200])
def test_subnormal_or_tiny_coordinate_beside_unit_points(tiny):
    with pytest.raises(InputError, match="vertices 3 ") as exc:
        lepp.triangulate([[0, 0], [1, 0], [0, 1], [tiny, 0.5]])
    assert list(exc.value.items) == [3]


# --------------------------------------------------------------------------- the edge
def _cluster(scale_exp, mantissa_bits):
    rng = np.random.default_rng(3)
    frac = np.round(rng.uniform(1, 2, size=(6, 2)) * 2.0 ** mantissa_bits) / \
        2.0 ** mantissa_bits
    return np.vstack([[[0, 0], [1, 0], [0, 1], [1, 1]], np.ldexp(frac, scale_exp)])


def test_cluster_at_the_edge_of_the_range_meshes():
    # coordinates 2^-120 (1 + 52 random bits): their lowest bit is 2^-172, the limit
    V = _cluster(-options.EXTENT_BITS, 52)
    assert options.low_bit_exponent(V[4:]).min() == -options.RANGE_BITS
    mesh = lepp.triangulate(V)
    assert "below_precision" not in mesh.report
    assert_valid(mesh, {"vertices": V})
    ref = lepp.triangulate(V, min_angle=30, max_vertices=3000)
    assert "below_precision" not in ref.report
    assert_valid(ref, {"vertices": V}, refined=True)
    # one bit finer is outside: the error names the cluster
    W = _cluster(-options.EXTENT_BITS - 1, 52)
    with pytest.raises(InputError, match="vertices 4") as exc:
        lepp.triangulate(W)
    fine = np.flatnonzero(options.low_bit_exponent(W).min(axis=1) < -options.RANGE_BITS)
    assert list(exc.value.items) == fine.tolist() and len(fine)
    # the sufficient rule: nonzero coordinates >= 2^-120 of the extent, any bits
    lepp.triangulate(_cluster(-options.EXTENT_BITS, 60))


# --------------------------------------------------------------------------- scales
@pytest.mark.parametrize("k", [997, 200, -60, -997])
def test_power_of_two_scales_give_the_unit_mesh(k):
    V, S, holes = _pslg()
    for kw in ({}, {"min_angle": 30}, {"min_angle": 25, "max_area": 0.05}):
        unit = lepp.triangulate(V, S, holes, **kw)
        area = kw.get("max_area")
        with np.errstate(over="ignore", under="ignore"):
            scaled_area = np.ldexp(area, 2 * k) if area else None
        if area and not 0 < scaled_area < np.inf:
            continue                      # the area bound itself is not a double
        kws = dict(kw, max_area=math.ldexp(area, 2 * k)) if area else kw
        big = lepp.triangulate(np.ldexp(V, k), S, [np.ldexp(h, k) for h in holes], **kws)
        _same_mesh(unit, big, k)
        assert big.report.get("min_angle") == unit.report.get("min_angle")


def test_size_function_and_regions_scale_with_the_input():
    V, S, _ = _pslg()
    k = -400
    size = lambda x, y: 0.1 + 0.1 * x  # noqa: E731
    regions = [[3.0, 3.0, 7.0, 0.02]]
    unit = lepp.triangulate(V, S, size=size, regions=regions)
    tiny = lepp.triangulate(np.ldexp(V, k), S, regions=[[math.ldexp(3.0, k),
                                                         math.ldexp(3.0, k), 7.0,
                                                         math.ldexp(0.02, 2 * k)]],
                            size=lambda x, y: np.ldexp(size(np.ldexp(x, -k),
                                                            np.ldexp(y, -k)), k))
    _same_mesh(unit, tiny, k)
    assert np.array_equal(unit.triangle_attributes, tiny.triangle_attributes)


@pytest.mark.parametrize("factor", [1e300, 1e-300])
def test_decimal_huge_and_tiny_scales(factor):
    """x 1e300 and x 1e-300 (not powers of two: the coordinates round) still mesh, CDT
    and min_angle=30, valid and constrained Delaunay."""
    V, S, holes = _pslg()
    Vs, hs = V * factor, [h * factor for h in holes]
    k = -int(round(math.log2(factor)))
    for kw in ({}, {"min_angle": 30}):
        mesh = lepp.triangulate(Vs, S, hs, **kw)
        assert np.array_equal(mesh.points[:len(V)], Vs)
        _check_scaled(mesh, -k, np.ldexp(Vs, k), S, [np.ldexp(h, k) for h in hs],
                      refined=bool(kw), min_angle=kw.get("min_angle"))
        if kw:
            assert mesh.complete


def test_extent_overflows_minus_to_plus_1e308():
    V = np.array([[-1e308, -1e308], [1e308, -1e308], [1e308, 1e308], [-1e308, 1e308],
                  [0.0, 0.0], [3e307, -2e307]])
    S = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    with np.errstate(over="ignore"):
        assert not np.isfinite(V[1, 0] - V[0, 0])
    for kw in ({}, {"min_angle": 30}):
        mesh = lepp.triangulate(V, S, **kw)
        assert np.array_equal(mesh.points[:len(V)], V)
        assert np.all(np.isfinite(mesh.points))
        _check_scaled(mesh, 1000, np.ldexp(V, -1000), S, None, refined=bool(kw),
                      min_angle=kw.get("min_angle"))


def test_offset_1e15_plus_unit_differences():
    V, S, holes = _pslg()
    off = 1e15                      # ulp 0.125: the 2^-10 grid rounds to 1/8
    Vo = np.round((V * 4 + off) * 8) / 8
    ho = [np.round((h * 4 + off) * 8) / 8 for h in holes]
    cdt = lepp.triangulate(Vo, S, ho)
    assert_valid(cdt, {"vertices": Vo, "segments": S, "holes": ho})
    ref = lepp.triangulate(Vo, S, ho, min_angle=30)
    assert ref.complete
    assert np.array_equal(ref.points[:len(Vo)], Vo)
    # the angles from coordinates relative to the offset (an exact subtraction)
    assert min_angles(ref.points - off, ref.triangles).min() >= 30 - 1e-9
    assert_valid(ref, {"vertices": Vo, "segments": S, "holes": ho}, refined=True,
                 min_angle=30)


@pytest.mark.parametrize("k", [0, -997, 997, -1070])
@pytest.mark.parametrize("line", ["diagonal", "horizontal", "vertical"])
def test_every_vertex_collinear(k, line):
    t = np.arange(6.0)
    P = np.ldexp({"diagonal": np.c_[t, 2 * t], "horizontal": np.c_[t, 0 * t + 3],
                  "vertical": np.c_[0 * t - 5, t]}[line], k)
    with np.errstate(over="ignore", under="ignore"):
        variants = (P, P + math.ldexp(1.0, 20 + k), P * 1e300, P * 1e-300)
    for Q in variants:
        if not np.all(np.isfinite(Q)) or len(np.unique(Q, axis=0)) < 6:
            continue                    # overflowed, or rounded onto fewer points
        if Q is P or line != "diagonal":  # x 1e300 rounds a slanted line off itself
            with pytest.raises(InputError, match="collinear"):
                lepp.triangulate(Q)


def test_subnormal_input_meshes_and_scales_back_exactly():
    V, S, holes = _pslg()
    W = np.round(V * 4)                              # integers 0..16
    k = -1070                                        # multiples of 2^-1070: subnormal
    tiny = np.ldexp(W, k)
    assert np.all(tiny[tiny != 0] < 2.0 ** -1022)
    _same_mesh(lepp.triangulate(W, S), lepp.triangulate(tiny, S), k)
    # refinement would need bits below the smallest subnormal: an InputError, not a
    # silently rounded mesh
    with pytest.raises(InputError, match="subnormal"):
        lepp.triangulate(tiny, S, min_angle=30)


def test_input_vertices_come_back_bit_identical():
    V = np.array([[-0.0, 0.0], [3.0, -0.0], [0.0, 3.0], [1.1, 0.7], [0.3, 2.2]]) * 1e-5
    for kw in ({}, {"min_angle": 30}):
        mesh = lepp.triangulate(V, **kw)
        assert mesh.points[:len(V)].tobytes() == V.tobytes()   # -0.0 kept


# --------------------------------------------------------------------------- helpers
def test_low_bit_exponent_exact():
    vals = np.array([1.0, 3.0, 0.75, 2.0 ** -1074, 2.0 ** 1023, 0.1, -6.0, 0.0])
    got = options.low_bit_exponent(vals)
    assert got[:7].tolist() == [0, 0, -2, -1074, 1023, -55, 1]
    assert got[7] > 10 ** 6
    for v, e in zip(vals[:7], got[:7]):     # v / 2^e is an odd integer
        f = Fraction(float(v)) / Fraction(2) ** int(e)
        assert f.denominator == 1 and f.numerator % 2 == 1


@pytest.mark.parametrize("k", [-1070, -300, -1, 0, 1, 300, 1000])
def test_input_scale_brings_the_extent_into_1_2(k):
    rng = np.random.default_rng(k + 2000)
    P = np.ldexp(rng.uniform(-1, 1, size=(20, 2)) + rng.uniform(-5, 5), k)
    s = options.input_scale(P)
    Q = np.ldexp(P, s)
    assert np.array_equal(np.ldexp(Q, -s), P)
    ext = max(np.ptp(Q[:, 0]), np.ptp(Q[:, 1]))
    assert 1.0 <= ext < 2.0


def test_below_precision_flags_fine_vertices():
    P = np.array([[0.0, 1.0], [2.0 ** -255, 0.5], [2.0 ** -256, 0.0], [3 * 2.0 ** -200, 0]])
    assert options.below_precision(P).tolist() == [2]
