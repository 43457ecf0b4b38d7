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
