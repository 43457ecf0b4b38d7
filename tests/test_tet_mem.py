"""Capacities and memory of the 3D engine (refine3d.Engine3, tet/mesh.py): the mesh does
not depend on the initial capacities, and a large cavity capacity does not stall the
improvement loop."""
import itertools

import numpy as np

import lepp
from lepp.refine3d import improve_tets
from lepp.tet.check import check_tetmesh


def cube_points(k=4, seed=0):
    g = np.linspace(0.0, 1.0, k)
    X = np.array([p for p in itertools.product(g, g, g) if min(p) == 0 or max(p) == 1])
    rng = np.random.default_rng(seed)
    return np.vstack([X, 0.1 + 0.8 * rng.random((10, 3))])


def test_large_cavity_capacity_same_mesh():
    # improve_target pauses while its list of new tetrahedra might not hold one more
    # insertion (twice the cavity capacity); with a cavity capacity of 32768 or more a
    # fixed list of 65536 made it pause before every insertion and the driver spun
    # (Schoenhardt's prism at the 20k-tetrahedra bound with a large budget)
    X = cube_points()
    m0 = lepp.tetrahedralize(X)
    a = improve_tets(m0.points, m0.tets, min_dihedral=15.0, max_volume=0.002,
                     optimize=False)
    b = improve_tets(m0.points, m0.tets, min_dihedral=15.0, max_volume=0.002,
                     optimize=False, _cavity_cap=40000)
    assert a.report["inserted"] > 100
    assert np.array_equal(a.points, b.points) and np.array_equal(a.tets, b.tets)
    assert a.report["targets"] == b.report["targets"]
    check_tetmesh(b.points, b.tets, b.neighbors, b.faces, input_points=X)


def _root_nbytes(a):
    while isinstance(a.base, np.ndarray):
        a = a.base
    return a.nbytes


def _report_arrays(r):
    if isinstance(r, np.ndarray):
        yield r
    elif isinstance(r, dict):
        for v in r.values():
            yield from _report_arrays(v)
    elif isinstance(r, (list, tuple)):
        for v in r:
            yield from _report_arrays(v)


def _lblock():
    V = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0], [1, 2, 0], [0, 2, 0]], float)
    V = np.vstack([V, V + [0, 0, 1]])
    F = [[5, 4, 3, 2, 1, 0], [6, 7, 8, 9, 10, 11]]
    F += [[i, (i + 1) % 6, (i + 1) % 6 + 6, i + 6] for i in range(6)]
    return V, F


def test_returned_arrays_int32_and_exactly_sized():
    # the returned mesh holds no engine capacity (no view into a larger buffer), its
    # index arrays are int32, and the report holds no per-tetrahedron array
    V, F = _lblock()
    X = cube_points()
    for m in (lepp.tetrahedralize(X, min_dihedral=15.0, max_volume=0.002),
              lepp.tetrahedralize(V, F, min_dihedral=15.0, max_volume=0.004)):
        assert m.complete and len(m.tets) > 500
        assert m.points.dtype == np.float64
        for a in (m.tets, m.neighbors, m.faces, m.face_markers):
            assert a.dtype == np.int32
        for a in (m.points, m.tets, m.neighbors, m.faces, m.face_markers):
            assert _root_nbytes(a) == a.nbytes
        big = [a.shape for a in _report_arrays(m.report) if a.nbytes > 4 * len(m.faces) + 64]
        assert big == []
        check_tetmesh(m.points, m.tets, m.neighbors, convex=False, delaunay=False)
