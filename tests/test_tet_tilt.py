"""Boundary insertion on tilted flat facets (issue 14): the refusal histogram of the
improvement (report["improvement"]["refused"], refine3d._refusals, counted by
tet/improve.py _count_refusal per kind of point and exact_cavity reason).

A part under a rotation has its facet Steiner points rounded off the facets' planes
and flat tetrahedra next to the facets (outside the domain, between subfaces that are
not exactly coplanar) thinner than that rounding; its boundary insertions are refused
where the axis-parallel part's never are.  Measured on the cube of quads below at
min_dihedral 15, max_volume 1/3000: axis-parallel 0 refusals (1,457 vertices,
complete); rotated (seed 5) 1,404 refusals, 1,320 of them subface circumcentres whose
cavity had to shed a required tetrahedron (incomplete, 15.61 degrees)."""
import numpy as np

import lepp

CUBE = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)
QUADS = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]


def _rotation(seed):
    R = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))[0]
    if np.linalg.det(R) < 0:
        R[:, 0] = -R[:, 0]
    return R


def _improve(X):
    m = lepp.tetrahedralize(X, QUADS, min_dihedral=15, max_volume=1 / 3000)
    return m, m.report["improvement"]


def test_axis_parallel_cube_refuses_nothing():
    m, imp = _improve(CUBE)
    assert m.complete
    assert imp["refused"] == {}
    assert imp["failed_insertions"] == 0


def test_rotated_cube_refusals_add_up():
    m, imp = _improve(CUBE @ _rotation(5).T + [0.3, -1.7, 2.1])
    ref = imp["refused"]
    assert ref, "the rotated cube's boundary insertions are refused (issue 14)"
    assert set(ref) <= {"interior", "facet_midpoint", "facet_circumcentre", "segment"}
    # a boundary point has no second, unforced attempt: each refusal is a failed insertion
    boundary = sum(sum(row.values()) for k, row in ref.items() if k != "interior")
    assert boundary > 0
    assert boundary <= imp["failed_insertions"] - imp["resolution_floor"]
    if "interior" not in ref:
        assert boundary == imp["failed_insertions"] - imp["resolution_floor"]
