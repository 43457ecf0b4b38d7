"""PLCs for the boundary-recovery tests (tests/test_tet_plc*.py): each a dict of
tetrahedralize keyword arguments and the exact volume of the domain."""
import numpy as np

import shapes3d as S


def _poly_area(Q):
    x, y = np.asarray(Q, float).T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def schoenhardt(twist=np.pi / 6, h=1.0, r=1.0):
    """Schoenhardt's twisted triangular prism: the top triangle turned by `twist`
    (0 < twist < 60 degrees), each side quadrilateral split by its reflex diagonal so
    that no tetrahedralization without Steiner points exists."""
    a = np.array([0.0, 2 * np.pi / 3, 4 * np.pi / 3])
    bot = np.column_stack([r * np.cos(a), r * np.sin(a), np.zeros(3)])
    top = np.column_stack([r * np.cos(a + twist), r * np.sin(a + twist), np.full(3, h)])
    V = np.concatenate([bot, top])
    F = [[2, 1, 0], [3, 4, 5]]
    for i in range(3):
        j = (i + 1) % 3
        # quad (i, j, 3+j, 3+i) split along the diagonal i - (3+j): the reflex one for a
        # positive (counter-clockwise) twist
        F += [[i, j, 3 + j], [i, 3 + j, 3 + i]]
    # volume: exact by the divergence theorem over the (outward) triangles
    vol = 0.0
    for f in F:
        p = V[f]
        for k in range(1, len(f) - 1):
            vol += np.dot(p[0], np.cross(p[k], p[k + 1])) / 6.0
    return dict(vertices=V, facets=F), abs(vol)


def cube():
    V, F, _ = S.box()
    return dict(vertices=V, facets=F), 1.0


def lblock():
    V, F, _ = S.lblock()
    return dict(vertices=V, facets=F), 3.0 * 0.7


def rotated_lblock():
    V, F, _ = S.rotate(S.lblock())
    return dict(vertices=V, facets=F), 3.0 * 0.7


def box_with_cavity():
    V, F, _ = S.box_with_cavity()
    return dict(vertices=V, facets=F, holes=[[1.5, 1.25, 1.6]]), 27.0 - 1.0 * 0.5 * 1.2


def tunnel_block():
    """Facets with holes (dicts with "polygons" and "holes")."""
    V, F, _ = S.tunnel_block()
    return dict(vertices=V, facets=F), 6.0 - 1.0


def rotated_tunnel():
    V, F, _ = S.rotate(S.tunnel_block(), 7)
    return dict(vertices=V, facets=F), 6.0 - 1.0


def thin_slab():
    V, F, _ = S.box((0, 0, 0), (1, 1, 1e-3))
    return dict(vertices=V, facets=F), 1e-3


def two_regions():
    """Two unit cubes side by side sharing the facet x = 1 (an internal facet), each a
    region with its own attribute and volume bound."""
    V = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1, 2)], float)

    def i(x, y, z):
        return x + 3 * y + 6 * z
    F = [[i(0, 0, 0), i(0, 1, 0), i(0, 1, 1), i(0, 0, 1)],   # x = 0
         [i(2, 0, 0), i(2, 0, 1), i(2, 1, 1), i(2, 1, 0)],   # x = 2
         [i(1, 0, 0), i(1, 1, 0), i(1, 1, 1), i(1, 0, 1)],   # x = 1 internal
         ]
    for x0 in (0, 1):
        F += [[i(x0, 0, 0), i(x0 + 1, 0, 0), i(x0 + 1, 0, 1), i(x0, 0, 1)],
              [i(x0, 1, 0), i(x0, 1, 1), i(x0 + 1, 1, 1), i(x0 + 1, 1, 0)],
              [i(x0, 0, 0), i(x0, 1, 0), i(x0 + 1, 1, 0), i(x0 + 1, 0, 0)],
              [i(x0, 0, 1), i(x0 + 1, 0, 1), i(x0 + 1, 1, 1), i(x0, 1, 1)]]
    markers = list(range(1, len(F) + 1))
    regions = [[0.5, 0.5, 0.5, 10.0, 0.01], [1.5, 0.5, 0.5, 20.0, 0.02]]
    return dict(vertices=V, facets=F, facet_markers=markers, regions=regions), 2.0


def extruded_nonconvex_with_hole():
    """A non-convex (comb) polygon with a polygonal (pentagon) hole, extruded."""
    outer = [(0, 0), (4, 0), (4, 3), (3, 3), (3, 1.2), (2.2, 1.2), (2.2, 3), (0, 3)]
    t = np.linspace(0, 2 * np.pi, 6)[:-1]
    inner = np.column_stack([1.1 + 0.5 * np.cos(-t), 1.5 + 0.5 * np.sin(-t)])
    V, F, _ = S.extrude(outer, 0.0, 0.8, inner=inner)
    return dict(vertices=V, facets=F), 0.8 * (_poly_area(outer) - _poly_area(inner))


def big_surface(nu=100, nv=52):
    """A triangulated spheroid of 2 nu (nv - 1) triangle facets (10,200 by default)."""
    V, F, _ = S.spheroid(nu=nu, nv=nv)
    vol = 0.0
    for f in F:
        p = V[f]
        vol += np.dot(p[0], np.cross(p[1], p[2])) / 6.0
    return dict(vertices=V, facets=F), abs(vol)


def hex_prism():
    V, F, _ = S.hex_prism()
    t = np.linspace(0, 2 * np.pi, 7)[:-1] + 0.1
    return dict(vertices=V, facets=F), 1.2 * _poly_area(np.column_stack([np.cos(t), np.sin(t)]))


def two_boxes_sharing_an_edge():
    V, F, _ = S.two_boxes_sharing_an_edge()
    return dict(vertices=V, facets=F), 2.0


ALL = {"cube": cube, "lblock": lblock, "rotated_lblock": rotated_lblock,
       "box_with_cavity": box_with_cavity, "tunnel_block": tunnel_block,
       "rotated_tunnel": rotated_tunnel, "thin_slab": thin_slab, "two_regions": two_regions,
       "extruded_nonconvex_with_hole": extruded_nonconvex_with_hole,
       "schoenhardt": schoenhardt, "hex_prism": hex_prism,
       "two_boxes_sharing_an_edge": two_boxes_sharing_an_edge}


def bumpy_sphere(level=2, seed=3, amp=0.8):
    """An icosphere with vertex radii scaled at random in [1 - amp, 1 + amp]: a
    non-convex triangulated surface with small dihedral angles (many segment splits)."""
    V, F, _ = S.icosphere(level)
    V = V * np.random.default_rng(seed).uniform(1 - amp, 1 + amp, len(V))[:, None]
    vol = abs(sum(np.dot(V[a], np.cross(V[b], V[c])) for a, b, c in F) / 6.0)
    return dict(vertices=V, facets=F), vol


ALL["bumpy_sphere"] = bumpy_sphere


def box_on_box(rotate=False):
    """A small box standing on a big one: the big box's top facet has the small box's
    footprint as a hole ring (and a hole point), filled by a facet of its own (internal:
    both boxes are one volume, the footprint between them)."""
    V = np.array([(0, 0, 0), (3, 0, 0), (3, 3, 0), (0, 3, 0), (0, 0, 1), (3, 0, 1),
                  (3, 3, 1), (0, 3, 1), (1, 1, 1), (2, 1, 1), (2, 1.7, 1), (1, 1.7, 1),
                  (1, 1, 1.5), (2, 1, 1.5), (2, 1.7, 1.5), (1, 1.7, 1.5)], float)
    hole = np.array([[1.5, 1.3, 1.0]])
    if rotate:
        R = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))[0]
        V, hole = V @ R.T, hole @ R.T
    F = [[0, 3, 2, 1], {"polygons": [[4, 5, 6, 7], [8, 9, 10, 11]], "holes": hole.tolist()},
         [8, 9, 10, 11], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7],
         [12, 13, 14, 15], [8, 9, 13, 12], [9, 10, 14, 13], [10, 11, 15, 14],
         [11, 8, 12, 15]]
    return dict(vertices=V, facets=F), 9.0 + 0.7 * 0.5


ALL["box_on_box"] = box_on_box
ALL["rotated_box_on_box"] = lambda: box_on_box(True)


def stl_block_hole(n=48, r=0.3):
    """An STL-like CAD part: the box [0, 2] x [0, 1] x [0, 1] with a vertical hole, a
    regular n-gon prism of circumradius r about (1, 0.5), every facet a triangle: the
    top and bottom faces a constrained Delaunay triangulation without Steiner points
    (thin fan triangles from the box corners to the polygon: facet angles down to
    0.6 degrees between coplanar facets at the box corners), the wall 2 n thin
    triangles (2.2 degrees at n = 48).  Input dihedral angles 90 and more."""
    import lepp
    box = np.array([[0, 0], [2, 0], [2, 1], [0, 1]], float)
    th = 2 * np.pi * np.arange(n) / n
    xy = np.r_[box, np.c_[1 + r * np.cos(th), 0.5 + r * np.sin(th)]]
    seg = [[0, 1], [1, 2], [2, 3], [3, 0]] + [[4 + i, 4 + (i + 1) % n] for i in range(n)]
    T2 = lepp.triangulate(xy, seg, holes=[[1, 0.5]]).triangles
    m = len(xy)
    V = np.r_[np.c_[xy, np.zeros(m)], np.c_[xy, np.ones(m)]]
    F = [t[::-1] for t in T2] + [t + m for t in T2]
    for i, j in [(0, 1), (1, 2), (2, 3), (3, 0)]:
        F += [[i, j, j + m], [i, j + m, i + m]]
    for k in range(n):
        i, j = 4 + k, 4 + (k + 1) % n
        F += [[j, i, i + m], [j, i + m, j + m]]
    F = np.asarray(F, np.int64).tolist()
    return dict(vertices=V, facets=F), 2.0 - 0.5 * n * r * r * np.sin(2 * np.pi / n)


def _stl_face(V, outer, holes, normal):
    """Triangles of one flat face of an STL-like part: the polygon `outer` (vertex
    indices into V, a ring) with hole rings `holes`, triangulated in its plane by a
    constrained Delaunay triangulation without Steiner points, each triangle oriented
    so that its normal points along `normal` (outward)."""
    import lepp
    normal = np.asarray(normal, float)
    k = int(np.argmax(np.abs(normal)))
    ij = [(k + 1) % 3, (k + 2) % 3]
    rings = [list(outer)] + [list(h) for h in holes]
    ids = np.array([v for r in rings for v in r])
    uv = V[ids][:, ij]
    seg, off = [], 0
    for r in rings:
        seg += [[off + q, off + (q + 1) % len(r)] for q in range(len(r))]
        off += len(r)
    seeds = [V[h][:, ij].mean(axis=0) for h in holes] or None
    m = lepp.triangulate(uv, seg, holes=seeds)
    assert len(m.points) == len(uv), "a face needed Steiner points"
    T = ids[m.triangles.astype(np.int64)]
    nrm = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
    flip = nrm @ normal < 0
    T[flip] = T[flip][:, [0, 2, 1]]
    return T.tolist()


def stl_bracket(n=128, k=16):
    """An STL-like CAD part of 1,120 triangle facets (n = 128, k = 16): an L-bracket
    (profile in the xz-plane extruded along y in [0, 2]: a base plate 4 x 0.4 and a
    flange 0.4 x 3) with a fillet of radius 0.5 in the inner corner (k thin strips, two
    triangles each, 2 long and 0.05 wide; neighbours at 174.4 degrees), a 45 degree
    chamfer of 0.1 on the flange's outer top edge, and two round holes of n sides
    (radius 0.35): a vertical one through the base at (2.5, 1) and a horizontal one
    through the flange at (y, z) = (1, 2).  Every flat face is a constrained Delaunay
    triangulation without Steiner points (thin fan triangles from the corners to the
    holes' polygons), every hole wall 2 n thin triangles.  Input dihedral angles 90
    degrees and more (135 at the chamfer, 174.4 between fillet strips, 180 - 360 / n
    between wall strips).  Returns (tetrahedralize keyword arguments, volume)."""
    r, rad = 0.35, 0.5
    th = np.pi * (1.5 - 0.5 * np.arange(k + 1) / k)        # 270 down to 180 degrees
    arc = np.c_[0.9 + rad * np.cos(th), 0.9 + rad * np.sin(th)]
    prof = np.r_[[(0.0, 0.0), (4.0, 0.0), (4.0, 0.4)], arc,
                 [(0.4, 3.0), (0.1, 3.0), (0.0, 2.9)]]       # counter-clockwise in (x, z)
    m = len(prof)
    V = [np.c_[prof[:, 0], np.zeros(m), prof[:, 1]], np.c_[prof[:, 0], np.full(m, 2.0),
                                                        prof[:, 1]]]
    a = 2 * np.pi * np.arange(n) / n
    c, s = r * np.cos(a), r * np.sin(a)
    hb = 2 * m                                   # base hole: bottom ring, top ring
    V += [np.c_[2.5 + c, 1 + s, np.zeros(n)], np.c_[2.5 + c, 1 + s, np.full(n, 0.4)]]
    hf = hb + 2 * n                              # flange hole: x = 0 ring, x = 0.4 ring
    V += [np.c_[np.zeros(n), 1 + c, 2 + s], np.c_[np.full(n, 0.4), 1 + c, 2 + s]]
    V = np.concatenate(V)
    F = []
    # the two sides y = 0 and y = 2 (the profile)
    F += _stl_face(V, range(m), [], (0, -1, 0))
    F += _stl_face(V, range(m, 2 * m), [], (0, 1, 0))
    # the extruded profile edges: a strip of two triangles each, except the faces with
    # a hole (bottom z = 0, edge 0; base top z = 0.4, edge 2; flange inner x = 0.4,
    # edge 3 + k; back x = 0, edge m - 1)
    base_hole_b = list(range(hb, hb + n))
    base_hole_t = list(range(hb + n, hb + 2 * n))
    fl_hole_o = list(range(hf, hf + n))
    fl_hole_i = list(range(hf + n, hf + 2 * n))
    for e in range(m):
        p, q = e, (e + 1) % m
        d = prof[q] - prof[p]
        nrm = (d[1], 0.0, -d[0])
        quad = [p, q, q + m, p + m]
        if e == 0:
            F += _stl_face(V, quad, [base_hole_b], nrm)
        elif e == 2:
            F += _stl_face(V, quad, [base_hole_t], nrm)
        elif e == 3 + k:
            F += _stl_face(V, quad, [fl_hole_i], nrm)
        elif e == m - 1:
            F += _stl_face(V, quad, [fl_hole_o], nrm)
        else:
            T = [[p, q, q + m], [p, q + m, p + m]]
            F += _orient(V, T, nrm)
    # the hole walls (normals towards the hole's axis)
    for i in range(n):
        j = (i + 1) % n
        am = np.pi * (2 * i + 1) / n
        F += _orient(V, [[hb + i, hb + j, hb + n + j], [hb + i, hb + n + j, hb + n + i]],
                     (-np.cos(am), -np.sin(am), 0.0))
        F += _orient(V, [[hf + i, hf + j, hf + n + j], [hf + i, hf + n + j, hf + n + i]],
                     (0.0, -np.cos(am), -np.sin(am)))
    F = np.asarray(F, np.int64)
    X = V[F]
    vol = float(np.einsum("ij,ij->i", X[:, 0], np.cross(X[:, 1], X[:, 2])).sum() / 6.0)
    return dict(vertices=V, facets=F.tolist()), vol


def _orient(V, T, normal):
    T = np.asarray(T, np.int64)
    nrm = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
    flip = nrm @ np.asarray(normal, float) < 0
    T[flip] = T[flip][:, [0, 2, 1]]
    return T.tolist()
