"""Boundary insertion on facets planar only within rounding (issue 14).

A rotated flat facet is planar only within rounding.  Its 2D cavities were decided by an
exact incircle in the projection along the axis of the facet normal's largest component,
which on a tilted plane is an ellipse test: the facet's triangulation was Delaunay in a
stretched metric, and the 3D cavities (decided by the insphere test) disagreed with it,
so thousands of boundary insertions were refused.  Now each such facet has one fixed
orthonormal frame (improve.facet_frames) and its 2D decisions are exact predicates on
the frame coordinates (improve.in_circle_f, orient_f, in_triangle_f).

Measured with bench_tet_ensemble.py --inputs lblock,hex_prism,stl_block_hole,
rotated_lblock,two_regions --n 5 --seed 0 (25 rotated copies): complete 0 -> 3, median
smallest dihedral 15.81 -> 17.63, failed insertions (median) 490 -> 398, redirections
exhausted 521 -> 278, vertex budget hit 2 -> 0.  The L-block copy 3: main gave up 1,113
insertions (incomplete, 6,771 vertices); with the frames alone it completed, and with
session 10's sliver removal it ends with one tetrahedron still bad.
"""
import os
import sys
from fractions import Fraction

import numpy as np

import lepp
from lepp.tet import improve as K
from lepp.quality import tet_summary
from lepp.tet.check import check_plc_tetmesh

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "benchmarks"))
import bench_tet_ensemble as E  # noqa: E402


def _copy(name, k):
    kw0, vol0 = E.base_input(name)
    kw, vol, info = E.perturb(kw0, vol0, E.copy_rng(0, name, k), rotate=True)
    return kw, vol, vol / E.VOLUME_DIVISOR * info["factor"]


def _refused(m):
    ref = m.report["improvement"]["refused"]
    return sum(sum(r.values()) for r in ref.values())


def _axis_frames(P, T, FM, n_slots):
    # main's rule: every facet decided in an axis projection
    return np.zeros((0, 10))


def test_rotated_cavity_completes_with_facet_frames(monkeypatch):
    # measured (session 10, with sliver removal's volume rule): the box with a cavity,
    # copy 3, completes with 51 failed insertions; the axis rule leaves 882 and an
    # incomplete mesh.  (The L-block copy 3 of the docstring now ends with one
    # tetrahedron still bad.)
    kw, vol, vmax = _copy("cavity", 3)
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vmax)
    imp = m.report["improvement"]
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, delaunay=False, holes=kw.get("holes"),
                      coplanar=(m.report.get("merged_facets") or {}).get("groups"))
    assert m.complete
    assert float(tet_summary(m.points, m.tets)["min_dihedral"]) >= 15.0
    n_new = imp["failed_insertions"]
    r_new = _refused(m)
    # the same input with every facet in an axis projection (the rule before)
    monkeypatch.setattr(K, "facet_frames", _axis_frames)
    m0 = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vmax)
    imp0 = m0.report["improvement"]
    assert not m0.complete
    assert imp0["failed_insertions"] > 5 * max(n_new, 1)
    assert _refused(m0) > 3 * max(r_new, 1)


def _uv(P, FR, m, a):
    # frame_uv in Python floats: the same IEEE operations in the same order
    x = P[a, 0] - FR[m, 1]
    y = P[a, 1] - FR[m, 2]
    z = P[a, 2] - FR[m, 3]
    return (x * FR[m, 4] + y * FR[m, 5] + z * FR[m, 6],
            x * FR[m, 7] + y * FR[m, 8] + z * FR[m, 9])


def _incircle_exact(pts):
    (ax, ay), (bx, by), (cx, cy), (dx, dy) = [(Fraction(u), Fraction(v)) for u, v in pts]
    o = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    rows = [(x - dx, y - dy) for x, y in ((ax, ay), (bx, by), (cx, cy))]
    r = [(u, v, u * u + v * v) for u, v in rows]
    det = (r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) -
           r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
           r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]))
    return (o > 0 and det > 0) or (o < 0 and det < 0)


def _plane_points(rng, n, R, shift, scale=1.0):
    """n points of a tilted plane (z = 0 rotated by R and shifted), rounded."""
    Q = np.column_stack([rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), np.zeros(n)])
    return (Q * scale) @ R.T + shift


def test_frame_incircle_matches_brute_force_and_the_true_circle():
    rng = np.random.default_rng(7)
    R = E.random_rotation(rng)
    P = _plane_points(rng, 400, R, np.array([0.3, -1.7, 2.1]))
    # a facet of triangles over these points (face 3 of tetrahedra (3i, 3i + 1, 3i + 2,
    # 399)): the frame from its subfaces
    nt = 133
    T = np.column_stack([3 * np.arange(nt), 3 * np.arange(nt) + 1, 3 * np.arange(nt) + 2,
                         np.full(nt, 399)]).astype(np.int32).ravel()
    FM = np.zeros(4 * nt, np.int32)
    FM[3::4] = 1
    FR = K.facet_frames(P, T, FM, nt)
    assert FR.shape == (1, 10) and FR[0, 0] == 1.0
    n = np.cross(FR[0, 4:7], FR[0, 7:10])
    assert abs(abs(n @ R[:, 2]) - 1.0) < 1e-12       # the frame spans the plane
    ax = K.facet_ax(FR, 0, P, 0, 1, 2)
    assert ax == 3
    disagree_axis = 0
    for _ in range(3000):
        a, b, c, d = rng.choice(len(P), 4, replace=False)
        got = K.in_circle_f(P, FR, ax, a, b, c, d)
        assert got == _incircle_exact([_uv(P, FR, 0, v) for v in (a, b, c, d)])
        # the true 3D circle: distance to the circumcentre (float; skip near ties)
        cc = np.zeros(3)
        r2 = K.tri_circumcenter(P, a, b, c, cc)
        d2 = float(np.sum((P[d] - cc) ** 2))
        if abs(d2 - r2) > 1e-9 * max(r2, 1.0):
            assert got == (d2 < r2)
            if K.in_circle_f(P, np.zeros((0, 10)), K.normal_axis(P, a, b, c), a, b, c, d) != (d2 < r2):
                disagree_axis += 1
    # the axis projection of a tilted plane is an ellipse test: it is wrong on some
    assert disagree_axis > 0


def test_frames_only_for_facets_planar_within_rounding():
    # an axis-parallel facet and an exactly planar tilted triangle keep the axis
    # projection (bit-for-bit the meshes before); a rounded tilted quad gets a frame
    P = np.array([[0, 0, 1], [1, 0, 1], [0, 1, 1], [1, 1, 1],
                  [0, 0, 0], [1, 0, 1], [0, 1, 2], [7, 7, 7]], float)
    rng = np.random.default_rng(3)
    R = E.random_rotation(rng)
    Q = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float) @ R.T + 0.1
    P = np.vstack([P, Q])
    T = np.array([0, 1, 2, 7, 1, 3, 2, 7, 4, 5, 6, 7, 8, 9, 10, 7, 9, 11, 10, 7], np.int32)
    FM = np.zeros(20, np.int32)
    FM[[3, 7]] = 1        # face 3 of tets 0, 1: (0, 1, 2), (1, 3, 2): z = 1
    FM[11] = 2            # (4, 5, 6): a tilted triangle, exact
    FM[[15, 19]] = 3      # the rotated unit square, two triangles
    assert not K._coplanar(P[[8, 9, 10]], P[[11]])   # rounding: 11 is off the plane
    FR = K.facet_frames(P, T, FM, 5)
    assert FR[0, 0] == 0.0 and FR[1, 0] == 0.0
    assert FR[2, 0] == 1.0
