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
