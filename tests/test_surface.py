"""lepp.triangulate_surface on the test polyhedra, judged by tests/surface_check.py."""
import numpy as np
import pytest

import lepp
import shapes3d
from surface_check import check_surface


def _exempt(s):
    return [i for lst in s.report["exempt_triangles"].values() for i in lst]


@pytest.mark.parametrize("min_angle", [25, 30])
@pytest.mark.parametrize("name", sorted(shapes3d.ALL))
def test_quality_surface(name, min_angle):
    V, F, A = shapes3d.ALL[name]()
    s = lepp.triangulate_surface(V, F, min_angle=min_angle,
                                 max_area=None if name == "icosphere" else 0.05)
    assert s.complete, s.report.get("stopped")
    check_surface(s.points, s.triangles, s.facets, V, F, A,
                  manifold=name in shapes3d.MANIFOLD, min_angle=min_angle, exempt=_exempt(s))
    assert s.report["edge_distance"] < 1e-15 and s.report["plane_distance"] < 1e-15


@pytest.mark.parametrize("name", ["box", "rotated_tunnel", "spheroid"])
def test_non_ordered_variant_at_25(name):
    V, F, A = shapes3d.ALL[name]()
    s = lepp.triangulate_surface(V, F, min_angle=25, max_area=0.05, variant="non-ordered")
    assert s.complete
    check_surface(s.points, s.triangles, s.facets, V, F, A, min_angle=25, exempt=_exempt(s))


def test_out_of_rounds_is_still_conforming():
    """max_rounds=1 stops the edge agreement early: incomplete, but conforming."""
    V, F, A = shapes3d.ALL["rotated_tunnel"]()
    s = lepp.triangulate_surface(V, F, min_angle=30, max_area=0.01, max_rounds=1)
    assert not s.complete and "stopped" in s.report
    check_surface(s.points, s.triangles, s.facets, V, F, A)


def test_axis_aligned_points_exact():
    """Points inserted in an axis-aligned facet carry its coordinate exactly."""
    V, F, A = shapes3d.box((0, 0, 0), (1, 2, 3))
    s = lepp.triangulate_surface(V, F, min_angle=30, max_area=0.02)
    X = s.points
    for f in range(6):
        q = X[np.unique(s.triangles[s.facets == f])]
        assert any(np.all(q[:, k] == q[0, k]) for k in range(3))


def test_size_function_and_markers():
    V, F, A = shapes3d.box()
    s = lepp.triangulate_surface(V, F, min_angle=25, facet_markers=[1, 2, 3, 4, 5, 6],
                                 size=lambda x, y, z: 0.05 + 0.3 * z)
    check_surface(s.points, s.triangles, s.facets, V, F, A, min_angle=25, exempt=_exempt(s))
    assert np.array_equal(s.facet_markers, np.array([1, 2, 3, 4, 5, 6])[s.facets])
    top = s.facets == 1
    bot = s.facets == 0
    assert top.sum() < bot.sum()   # coarser where the size is larger


def test_no_quality_keeps_the_facets_triangulated():
    V, F, A = shapes3d.lblock()
    s = lepp.triangulate_surface(V, F)
    assert len(s.points) == len(V)
    check_surface(s.points, s.triangles, s.facets, V, F, A)


def test_large_triangulated_surface():
    V, F, A = shapes3d.icosphere(4)           # 5120 facets
    V = V * np.array([1.0, 0.8, 0.5])          # a spheroid: facets no longer equilateral
    A = np.array([0.5 * np.linalg.norm(np.cross(V[b] - V[a], V[c] - V[a])) for a, b, c in F])
    s = lepp.triangulate_surface(V, F, min_angle=30)
    assert s.complete
    check_surface(s.points, s.triangles, s.facets, V, F, A, min_angle=30, exempt=_exempt(s))


def test_bad_input_is_an_input_error():
    V, F, _ = shapes3d.box()
    with pytest.raises(lepp.InputError, match="open"):
        lepp.triangulate_surface(V, F[:-1], min_angle=25)
    with pytest.raises(lepp.InputError, match="size"):
        lepp.triangulate_surface(V, F, size=0.1)


@pytest.mark.parametrize("min_angle", [20, 25, 30])
def test_single_triangle_facets_are_kept(min_angle):
    """triangulate_surface keeps a one-triangle facet without calling the 2D engine when
    no area bound asks for more; the engine must agree (corners of a lone triangle are
    input corners, exempt when small)."""
    rng = np.random.default_rng(min_angle)
    for _ in range(300):
        V = rng.random((3, 2))
        if abs(np.cross(np.append(V[1] - V[0], 0), np.append(V[2] - V[0], 0))[2]) < 1e-6:
            continue
        m = lepp.triangulate(V, [[0, 1], [1, 2], [2, 0]], min_angle=min_angle,
                             variant="ordered")
        assert len(m.points) == 3 and len(m.triangles) == 1
        m = lepp.triangulate(V, [[0, 1], [1, 2], [2, 0]], min_angle=min_angle,
                             max_area=1.0, variant="ordered")
        assert len(m.points) == 3 and len(m.triangles) == 1


def test_plot_and_meshio(tmp_path):
    V, F, A = shapes3d.box()
    s = lepp.triangulate_surface(V, F, min_angle=25, max_area=0.2)
    import matplotlib as mpl
    mpl.use("Agg")
    ax = s.plot()
    assert len(ax.collections) == 1
    import meshio
    m = s.to_meshio()
    assert isinstance(m, meshio.Mesh) and np.array_equal(m.cells[0].data, s.triangles)


def test_triangle_soup_fails_fast():
    rng = np.random.default_rng(0)
    V = rng.random((3000, 3))
    with pytest.raises(lepp.InputError, match="open"):
        lepp.triangulate_surface(V, np.arange(3000).reshape(-1, 3), min_angle=25)
