"""Sliver removal on perturbed copies of the issue-14 inputs (benchmarks/bench_tet_ensemble.py).

- Boundary recovery's Steiner points move (tet/optimize.py fixed_points, passed by
  mesh3d): its interior ones freely, those on a facet or an input edge within it.  Before,
  every point boundary recovery returned was frozen like an input vertex, and a
  tetrahedron with a subface whose fourth vertex is an interior recovery point 0.021 edge
  lengths above the surface stayed at 2.91 degrees (spheroid_2400 copies 0, 1, 3).
- Boundary smoothing (tet/bsmooth.py) tests the positivity of the inside tetrahedra of a
  star only.  The flat outside tetrahedra on a facet of a rotated input (all four
  vertices in its plane, volume 1e-20 by rounding) took either sign whenever a facet
  point moved in the plane, and refused every such move: tunnel copy 0 stayed at 14.79
  (12.16 with the first change alone) where a move in the plane reaches 17.8.

- Where a star's smallest dihedral angle is below the caller's min_dihedral, its vertex
  moves without the max_volume bound (optimize's volume_yields_below, passed by
  mesh3d): the bound refused every move that raised hex_prism copy 1's worst
  tetrahedron (15.66 degrees left; 17.95 without the bound there).

Figures measured at the ensemble's settings (seed 0, min_dihedral 15, max_volume =
volume / 3000 x s^3 x factor).
"""
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "benchmarks"))
import bench_tet_ensemble as E  # noqa: E402


def _copy(name, k):
    kw0, vol0 = E.base_input(name)
    kw, vol, info = E.perturb(kw0, vol0, E.copy_rng(0, name, k))
    # run_copy checks the mesh against the PLC (check_plc_tetmesh) and reports it
    return E.run_copy(name, kw, vol, info["factor"], 15.0)


def test_spheroid_copy_recovery_points_move():
    r = _copy("spheroid_2400", 3)
    assert r["check"] == "pass"
    # measured 18.00 and complete (2.91, incomplete, with recovery's points frozen)
    assert r["min_dihedral"] >= 15.0
    assert r["complete"]


def test_tunnel_copy_facet_points_move_next_to_flat_outside_tets():
    r = _copy("tunnel", 0)
    assert r["check"] == "pass"
    # measured 18.00 (14.79 before both changes, 12.16 with recovery's points freed alone)
    assert r["min_dihedral"] >= 17.0



def test_hex_prism_copy_volume_bound_yields_below_min_dihedral():
    r = _copy("hex_prism", 1)
    assert r["check"] == "pass"
    # measured 17.95 (15.81 on main, 15.66 with the two changes above alone)
    assert r["min_dihedral"] >= 17.0


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
