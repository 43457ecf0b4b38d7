"""Boundary recovery of rotated CAD parts (issue 14): a merged flat facet of a rotated
STL part is planar only within rounding, and the Delaunay tetrahedralization can carry
stacks of flat tetrahedra over it (several triangulations of its points, the stack
spanning the facet's convex hull).  Recovery must find the layer of mesh faces that
tiles the facet (tet/recover.Conformer._front_tiling) instead of inserting circumcentres.

Measured on main f9ec4f2 for stl_block_hole under the rotations of seeds 5, 6 (tested here)
and 8:
270, 131 and 1,260 Steiner points (191, 61 and 815 on facets) where the part as given
needs none; with the fix 1, 1 and 2 (interior points against flat tetrahedra), no
segment or facet point.

The bracket: bench_tet_ensemble.py's copies of stl_bracket (281 merged facets; as given
17 segment points, no facet point).  On main copy 0 took 12,955 points (over 160 s) and
copies 3 and 4 raised InputError; with the fix copies 0 to 4 take 17, 22, 22, 17 and
21.  Copy 3 runs here with a budget of 600 Steiner points (main: incomplete).
"""
import os
import sys

import numpy as np
import pytest

import lepp
from lepp.tet.check import check_plc_tetmesh

import plc3d_shapes as Z

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "benchmarks"))
import bench_tet_ensemble as E  # noqa: E402


def _rotated(kw, seed):
    R = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))[0]
    if np.linalg.det(R) < 0:
        R[:, 0] = -R[:, 0]
    kw = dict(kw)
    kw["vertices"] = np.asarray(kw["vertices"], float) @ R.T + [0.3, -1.7, 2.1]
    return kw


@pytest.mark.parametrize("seed", [5, 6])
def test_rotated_block_hole_recovers_without_facet_points(seed):
    kw, vol = Z.stl_block_hole()
    base = lepp.tetrahedralize(**kw)
    assert base.complete
    assert sum(base.report["steiner"].values()) == 0
    kw = _rotated(kw, seed)
    m = lepp.tetrahedralize(**kw)
    assert m.complete, m.report.get("reason")
    st = m.report["steiner"]
    # the merged top and bottom faces (52 vertices each, a 48-gon hole) carry flat
    # stacks: on main they took 61 to 191 circumcentres (and segment splits after them)
    assert st["facets"] == 0 and st["segments"] == 0, st
    assert st["interior"] <= 4, st
    groups = m.report["merged_facets"]["groups"]
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False, coplanar=groups)


def test_rotated_bracket_copy_recovers_near_the_unrotated_count():
    kw0, vol0 = E.base_input("stl_bracket")
    kw, vol, _ = E.perturb(kw0, vol0, E.copy_rng(0, "stl_bracket", 3))
    m = lepp.tetrahedralize(**kw, max_steiner=600)
    assert m.complete, m.report.get("reason")
    st = m.report["steiner"]
    assert st["facets"] == 0 and sum(st.values()) <= 40, st
    groups = m.report["merged_facets"]["groups"]
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False, coplanar=groups)
