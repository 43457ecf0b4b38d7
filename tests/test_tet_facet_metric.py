"""One metric per facet (issue 14): a facet point's 2D cavity is grown by the in-circle
test in the facet's own frame (an orthonormal frame of its plane), and the circumcentre
_place inserts is computed in that same frame (tet/improve.py facet_frames,
in_circle_facet, facet_circumcenter).  The axis projection exact_cavity used before is
an affine map on a tilted facet, not a similarity: its circles are not the facet's.

Measured on main before the change (optimize=False, min_dihedral 15): Schoenhardt at
volume/300 left 44 facet edges whose two subfaces are not Delaunay in their plane (0
after), at volume/3000 646 of 6,559 (10 of 2,863 after) and it ended at the vertex
budget, incomplete (6,576 vertices); after, it completes with 1,872."""
import numpy as np

import lepp
from lepp.tet import improve as K
import plc3d_shapes as Z


def _rotation(seed):
    R = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))[0]
    return R if np.linalg.det(R) > 0 else -R


def _circumcentre(A, B, C):
    a, b = A - C, B - C
    n = np.cross(a, b)
    return C + np.cross(a @ a * b - b @ b * a, n) / (2 * n @ n)


def non_delaunay_facet_edges(P, F, fid, rel=1e-9):
    """Edges inside a facet (two subfaces of that facet) where the vertex of one subface
    opposite the edge is strictly inside the other's circumcircle (in their plane, by
    more than rel of its radius); each such edge counts once per side."""
    P = np.asarray(P, float)
    F = np.asarray(F, np.int64)
    fid = np.asarray(fid, np.int64)
    n = len(P)
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    opp = np.concatenate([F[:, 2], F[:, 0], F[:, 1]])
    tri = np.tile(np.arange(len(F)), 3)
    key = ((np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])) *
           (fid.max() + 1) + fid[tri])
    order = np.argsort(key, kind="stable")
    ks = key[order]
    u, start, cnt = np.unique(ks, return_index=True, return_counts=True)
    two = start[cnt == 2]
    i, j = order[two], order[two + 1]
    bad = 0
    for x, y in ((i, j), (j, i)):
        q = F[tri[x]]
        A, B, C = P[q[:, 0]], P[q[:, 1]], P[q[:, 2]]
        a, b = A - C, B - C
        axb = np.cross(a, b)
        cc = C + np.cross((a * a).sum(1)[:, None] * b - (b * b).sum(1)[:, None] * a,
                          axb) / (2 * (axb * axb).sum(1))[:, None]
        R = np.linalg.norm(A - cc, axis=1)
        d = np.linalg.norm(P[opp[y]] - cc, axis=1)
        bad += int(np.count_nonzero(d < R * (1 - rel)))
    return bad, len(two)


def test_frames_axis_parallel_and_tilted():
    R = _rotation(5)
    T = np.array([[0.0, 0, 0], [2.0, 0.3, 0], [0.4, 1.7, 0]]) @ R.T + [0.3, -1.7, 2.1]
    X = np.vstack([[[0.0, 0, 1], [2, 0, 1], [0, 3, 1]], T])
    FR = K.facet_frames(X, [[0, 1, 2], [3, 4, 5]], [0, 1], 2)
    # z = 1: the axis projection itself (drop z: u = e_x, v = +-e_y, exactly)
    assert FR[0, 12] == 1.0
    assert list(FR[0, 3:6]) == [1.0, 0.0, 0.0]
    assert abs(FR[0, 7]) == 1.0 and FR[0, 6] == 0.0 and FR[0, 8] == 0.0
    # tilted: orthonormal, in the plane, and distances kept
    assert FR[1, 12] == 0.0
    U = FR[1, 3:12].reshape(3, 3)
    assert np.allclose(U @ U.T, np.eye(3), atol=1e-15)
    assert np.allclose((T - T[0]) @ FR[1, 9:12], 0.0, atol=1e-15)
    Y = np.column_stack([(T - FR[1, :3]) @ FR[1, 3:6], (T - FR[1, :3]) @ FR[1, 6:9]])
    for a, b in ((0, 1), (1, 2), (2, 0)):
        assert np.isclose(np.linalg.norm(Y[a] - Y[b]), np.linalg.norm(T[a] - T[b]),
                          rtol=1e-14)


def test_circle_of_the_frame_is_the_true_circle():
    """On a tilted facet the frame's circle is the true one (the projection's is not),
    and facet_circumcenter is the true circumcentre."""
    R = _rotation(11)
    tri = np.array([[0.0, 0, 0], [1.0, 0, 0], [0.3, 0.8, 0]])
    cc2 = _circumcentre(*tri)
    r = np.linalg.norm(tri[0] - cc2)
    ang = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    probe = np.concatenate([
        cc2 + np.column_stack([np.cos(ang), np.sin(ang), 0 * ang]) * r * 0.98,
        cc2 + np.column_stack([np.cos(ang), np.sin(ang), 0 * ang]) * r * 1.02])
    inside = np.r_[np.ones(48, bool), np.zeros(48, bool)]
    P = np.vstack([tri, probe]) @ R.T + [0.3, -1.7, 2.1]
    FR = K.facet_frames(P, [[0, 1, 2]], [0], 1)
    assert FR[0, 12] == 0.0
    ax = K.normal_axis(P, 0, 1, 2)
    frame = np.array([K.in_circle_facet(P, FR, 0, ax, 0, 1, 2, 3 + i) for i in range(96)])
    proj = np.array([K.in_circle_proj(P, ax, 0, 1, 2, 3 + i) for i in range(96)])
    assert (frame == inside).all()
    assert (proj != inside).any()        # the projection's circle is another one
    out = np.zeros(3)
    r2 = K.facet_circumcenter(P, FR, 0, 0, 1, 2, out)
    assert np.allclose(out, _circumcentre(P[0], P[1], P[2]), atol=1e-14)
    assert np.isclose(r2, r * r, rtol=1e-12)


def test_schoenhardt_facets_stay_delaunay():
    kw, vol = Z.schoenhardt()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300, optimize=False)
    bad, n = non_delaunay_facet_edges(m.points, m.faces, m.report["face_facets"])
    assert n > 300
    assert bad == 0          # main: 44 (of 701 facet edges)


def test_schoenhardt_completes_at_the_default_budget():
    kw, vol = Z.schoenhardt()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 3000)
    assert m.complete, m.report.get("reason")
    assert lepp.quality.tet_summary(m.points, m.tets)["min_dihedral"] >= 18.0
    # measured 1,872 (main: the budget, 6,576, incomplete)
    assert len(m.points) < 2600
