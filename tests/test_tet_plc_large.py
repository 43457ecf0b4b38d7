"""Boundary recovery of a non-convex triangulated surface of tens of thousands of facets
(a torus, genus 1), checked by the independent PLC checker; deterministic."""
import numpy as np

import lepp
from lepp.tet.check import check_plc_tetmesh


def torus(nu, nv, R=1.0, r=0.35):
    u = np.arange(nu) * 2 * np.pi / nu
    v = np.arange(nv) * 2 * np.pi / nv
    U, W = np.meshgrid(u, v, indexing="ij")
    P = np.stack([(R + r * np.cos(W)) * np.cos(U), (R + r * np.cos(W)) * np.sin(U),
                  r * np.sin(W)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = (i * nv + j).ravel()
    b = (((i + 1) % nu) * nv + j).ravel()
    c = (((i + 1) % nu) * nv + (j + 1) % nv).ravel()
    d = (i * nv + (j + 1) % nv).ravel()
    F = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    p = P[F]
    vol = abs(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6)
    return P, F, vol


def test_torus_24000_facets():
    P, F, vol = torus(200, 60)
    assert len(F) == 24000
    # the triangles as given (merged into 12,000 quads the run takes 20 s, not 5:
    # validation and recovery's interior points, measured)
    m = lepp.tetrahedralize(P, F, merge_coplanar=False)
    assert m.complete, m.report.get("reason")
    check_plc_tetmesh(m.points, m.tets, m.neighbors, P, F, volume=vol)
    assert len(m.faces) >= len(F)
    m2 = lepp.tetrahedralize(P, F, merge_coplanar=False)
    assert np.array_equal(m.points, m2.points) and np.array_equal(m.tets, m2.tets)
