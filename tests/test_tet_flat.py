"""No flat tetrahedra left inside by boundary recovery on PLCs whose facets are planar
only within rounding (rotated copies, curved triangulated surfaces): issue 14.

A tetrahedron whose four vertices lie on one facet has zero volume in exact geometry;
rounding gives it a positive one and the Delaunay tetrahedralization keeps it between two
triangulations of the facet.  Recovery (tet/recover.carve_flat) takes it out of the
domain.  The test below finds such tetrahedra by geometry alone (within 1e-9 of the
PLC's diameter of a facet's plane and of its polygon), independently of lepp.

Measured on main before the change (q: 6 sqrt(2) V / L_max^3): rotated L-block 4
tetrahedra with q ~ 1e-16 (3 on a facet, 1 on the plane x = y through the reflex edge),
rotated tunnel 2 (q_min 0, one with a floating volume <= 0), bumpy sphere 1 (q 2.7e-17).
"""
import numpy as np
import pytest

import lepp
from lepp.quality import tet_q, tet_volumes
from lepp.tet.check import check_plc_tetmesh

import plc3d_shapes as Z


def _rings(f):
    if isinstance(f, dict):
        return [list(r) for r in f["polygons"]]
    return [list(f)]


def _on_polygon(Q, R2, tol):
    """Q (m, 2) inside (even-odd) or within tol of the rings R2 (list of (k, 2))."""
    inside = np.zeros(len(Q), bool)
    near = np.zeros(len(Q), bool)
    for R in R2:
        A, B = R, np.roll(R, -1, axis=0)
        for a, b in zip(A, B):
            cross = ((a[1] > Q[:, 1]) != (b[1] > Q[:, 1]))
            with np.errstate(divide="ignore", invalid="ignore"):
                x = a[0] + (Q[:, 1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
            inside ^= cross & (Q[:, 0] < x)
            d = b - a
            t = np.clip(((Q - a) @ d) / max(d @ d, 1e-300), 0.0, 1.0)
            near |= np.linalg.norm(Q - (a + t[:, None] * d), axis=1) <= tol
    return inside | near


def flat_on_facet(points, tets, vertices, facets, rel=1e-9):
    """Indices of the tetrahedra whose four vertices lie on one facet (geometry only)."""
    V = np.asarray(vertices, float)
    P = np.asarray(points, float)
    T = np.asarray(tets)
    diam = float(np.linalg.norm(V.max(0) - V.min(0)))
    tol = rel * diam
    out = set()
    for f in (facets.tolist() if isinstance(facets, np.ndarray) else facets):
        rings = _rings(f)
        R = [V[r] for r in rings]
        X = np.concatenate(R)
        n = np.zeros(3)
        for Q in R[:1]:
            n = np.sum(np.cross(Q, np.roll(Q, -1, axis=0)), axis=0)    # Newell
        n /= np.linalg.norm(n)
        d = np.abs((P - X[0]) @ n)
        near = d <= tol
        cand = np.flatnonzero(np.all(near[T], axis=1))
        if not len(cand):
            continue
        k = int(np.argmax(np.abs(n)))
        ij = [(k + 1) % 3, (k + 2) % 3]
        on = np.zeros(len(P), bool)
        used = np.unique(T[cand])
        on[used] = _on_polygon(P[used][:, ij], [Q[:, ij] for Q in R], tol)
        out.update(cand[np.all(on[T[cand]], axis=1)].tolist())
    return np.array(sorted(out), np.int64)


def rotated(name, seed):
    """A PLC of plc3d_shapes turned by a random rotation (its holes and seeds too)."""
    kw0, vol = Z.ALL[name]()
    R = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))[0]
    kw = dict(kw0, vertices=np.asarray(kw0["vertices"], float) @ R.T)
    if kw0.get("holes") is not None:
        kw["holes"] = (np.asarray(kw0["holes"], float) @ R.T).tolist()
    if kw0.get("regions") is not None:
        # seeds and attributes only: a region's volume bound would start the improvement
        rg = np.asarray(kw0["regions"], float)[:, :4].copy()
        rg[:, :3] = rg[:, :3] @ R.T
        kw["regions"] = rg.tolist()
    kw["facets"] = [dict(f, holes=(np.asarray(f["holes"], float) @ R.T).tolist())
                    if isinstance(f, dict) else f for f in kw0["facets"]]
    return kw, vol


def _mesh(kw, vol):
    m = lepp.tetrahedralize(**kw)
    assert m.complete, m.report.get("reason")
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, holes=kw.get("holes"), merged=m.report.get("duplicates"))
    return m


# q_min of the recovered mesh, measured: rotated_tunnel 0.0224, bumpy_sphere 4.03e-4,
# rotated_box_on_box 0.0447 (main: 0, 2.7e-17, 0.0447)
@pytest.mark.parametrize("name", ["rotated_tunnel", "bumpy_sphere", "rotated_box_on_box"])
def test_no_flat_tet_inside(name):
    kw, vol = Z.ALL[name]()
    m = _mesh(kw, vol)
    assert len(flat_on_facet(m.points, m.tets, kw["vertices"], kw["facets"])) == 0
    assert tet_q(m.points, m.tets).min() > 1e-6
    fl = m.report["flat_tets"]
    assert fl["internal"] == fl["kept"] == 0
    if name != "rotated_box_on_box":
        assert fl["removed"] >= 1      # main kept them inside


def test_rotated_lblock():
    # main: 4 tetrahedra of q ~ 1e-16 inside; 3 on facets, now outside.  The fourth has
    # the input vertices (0,0,0), (0,0,.7), (1,1,0), (1,1,.7) (rotated): coplanar in exact
    # geometry but on no facet (the plane x = y through the reflex edge), a Delaunay
    # sliver of the rounded input; an interior point in its circumsphere removes it
    kw, vol = Z.rotated_lblock()
    m = _mesh(kw, vol)
    assert len(flat_on_facet(m.points, m.tets, kw["vertices"], kw["facets"])) == 0
    assert m.report["flat_tets"]["removed"] == 3
    assert m.report["steiner"]["interior"] == 1
    assert tet_q(m.points, m.tets).min() > 1e-6          # measured 0.046


# rotated copies: (shape, seed) -> flat tetrahedra taken out, measured
ROTATED = [("extruded_nonconvex_with_hole", 100), ("box_with_cavity", 102),
           ("tunnel_block", 101), ("hex_prism", 100), ("hex_prism", 104),
           ("two_regions", 100)]


@pytest.mark.parametrize("name,seed", ROTATED)
def test_rotated_copies(name, seed):
    kw, vol = rotated(name, seed)
    m = _mesh(kw, vol)
    flat = flat_on_facet(m.points, m.tets, kw["vertices"], kw["facets"])
    assert len(flat) == 0, m.tets[flat]
    assert m.report["flat_tets"]["removed"] >= 1
    # and none nearly flat: four points coplanar in exact geometry inside the domain (a
    # diagonal rectangle of a box; a vertical edge of the extrusion and the split points
    # of the edges above it) gave Delaunay slivers of the rounded points, q ~ 1e-16 (29
    # over 6 rotations of 7 shapes, 28 of four input vertices): interior points now
    assert tet_q(m.points, m.tets).min() > 1e-6


def test_no_near_duplicate_steiner_points():
    # rotated hex prism: the circumcentres of cocircular triangles of the top hexagon
    # were three points a few ulps apart, a tetrahedron of q 1.1e-34 inside
    kw, vol = rotated("hex_prism", 104)
    m = _mesh(kw, vol)
    P = m.points
    diam = float(np.linalg.norm(P.max(0) - P.min(0)))
    d = np.linalg.norm(P[:, None, :] - P[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    assert d.min() > 1e-9 * diam
    assert tet_q(m.points, m.tets).min() > 1e-6


def test_flat_tet_on_an_internal_facet_gets_an_interior_point():
    # rotated two regions: a flat tetrahedron on the internal facet (x = 1 before the
    # rotation, its four corners) with tetrahedra of both regions across its faces
    # cannot be taken out (both regions would see their own triangulation of the facet,
    # which then has twice its area in mesh faces: the checker's facets test failed on
    # main); an interior point in its circumsphere removes it
    kw, vol = rotated("two_regions", 102)
    m = _mesh(kw, vol)
    fl = m.report["flat_tets"]
    assert fl["internal"] == fl["kept"] == 0
    assert m.report["steiner"]["interior"] >= 1
    assert len(flat_on_facet(m.points, m.tets, kw["vertices"], kw["facets"])) == 0
    assert tet_q(m.points, m.tets).min() > 1e-6          # measured 0.201
    V = tet_volumes(m.points, m.tets)
    for a in (10.0, 20.0):
        assert V[m.tet_attributes == a].sum() == pytest.approx(1.0)
