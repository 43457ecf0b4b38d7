"""Per-region volume bounds in 3D: regions=[(x, y, z, attribute, max_volume), ...] (TetGen's
region list with volume constraints).  Each tetrahedron is held to its region's bound (the
smaller of it and max_volume where both are given), checked per region with the final
region labels (tet_attributes) and through the PLC checker."""
import numpy as np
import pytest

import lepp
from lepp.quality import tet_volumes
from lepp.tet.check import check_plc_tetmesh

import plc3d_shapes as Z


def _two(b10, b20):
    kw, vol = Z.two_regions()
    kw["regions"] = [[0.5, 0.5, 0.5, 10.0, b10], [1.5, 0.5, 0.5, 20.0, b20]]
    return kw, vol


def _per_region(m):
    V = tet_volumes(m.points, m.tets)
    return {a: V[m.tet_attributes == a] for a in (10.0, 20.0)}


def _check(m, kw, vol):
    assert m.complete, m.report.get("reason")
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False)
    V = _per_region(m)
    assert V[10.0].sum() == pytest.approx(1.0) and V[20.0].sum() == pytest.approx(1.0)
    return V


def test_two_regions_two_bounds():
    kw, vol = _two(0.001, 0.004)
    m = lepp.tetrahedralize(**kw)
    V = _check(m, kw, vol)
    assert V[10.0].max() <= 0.001 * (1 + 1e-9)
    assert V[20.0].max() <= 0.004 * (1 + 1e-9)
    # the bounds differ, and so do the meshes of the two cubes: the coarser region is
    # not held to the finer bound
    assert V[20.0].max() > 0.001
    assert len(V[10.0]) > 2 * len(V[20.0])
    r = m.report["regions"]
    assert [x["max_volume"] for x in r] == [0.001, 0.004]


def test_global_bound_and_regional_bound_the_smaller_holds():
    kw, vol = _two(0.001, 0.004)
    m = lepp.tetrahedralize(**kw, max_volume=0.002, min_dihedral=15)
    V = _check(m, kw, vol)
    assert V[10.0].max() <= 0.001 * (1 + 1e-9)
    assert V[20.0].max() <= 0.002 * (1 + 1e-9)
    assert V[20.0].max() > 0.001


def test_region_without_bound_is_left_coarse():
    kw, vol = _two(0.001, np.nan)
    m = lepp.tetrahedralize(**kw)
    V = _check(m, kw, vol)
    assert V[10.0].max() <= 0.001 * (1 + 1e-9)
    # region 20 has no bound and no criterion: its tetrahedra are those of the conforming
    # mesh (the cube of 8 corners and what the internal facet's refinement put on x = 1)
    assert V[20.0].max() > 0.01
    m0 = lepp.tetrahedralize(**_two(np.nan, np.nan)[0])
    assert _per_region(m0)[20.0].max() >= V[20.0].max()


def test_regional_bounds_with_the_paper_algorithm_alone():
    kw, vol = _two(0.002, 0.02)
    m = lepp.tetrahedralize(**kw, min_quality=0.1, optimize=False)
    V = _check(m, kw, vol)
    assert V[10.0].max() <= 0.002 * (1 + 1e-9)
    assert V[20.0].max() <= 0.02 * (1 + 1e-9)
