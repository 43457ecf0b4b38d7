"""The geometric decisions of the 3D engine: exact orientation and a perturbed insphere.

Everything is decided by the exact adaptive predicates (lepp.predicates), on vertex ids
of the state arrays.  Conventions::

    vol6(a, b, c, d) = det(b - a, c - a, d - a)      > 0: (a, b, c, d) has positive volume
                     = orient3d(b, a, c, d)            (Shewchuk's orient3d is det(a-d, b-d, c-d))

Symbolic perturbation (no flat tetrahedra, ever).  Cospherical points (a cubic grid,
points on a sphere) make the Delaunay tetrahedralization ambiguous; the engine resolves
every tie as if each vertex v were lifted to ``|v|^2 + eps^(N - ID[v])`` for an
infinitesimal eps > 0, ID[v] the input index of v (the vertex later in the input moves
most; the engine numbers vertices in insertion order for memory locality, ID keeps the
perturbation a function of the input alone), the weighted (regular) triangulation
of Edelsbrunner and Muecke's simulation of simplicity, applied to the lifting only.  The
point coordinates are not perturbed, and a regular triangulation is a triangulation:
every cell has four affinely independent vertices.  Writing the insphere determinant of
(A, B, C, D, E) as the 5 x 5 determinant with rows (x, y, z, w, 1), w the lifted
coordinate, it is linear in the w column, so

    perturbed = insphere(A..E) + sum_r eps^(N - ID_r) (-1)^r orient3d(the other four rows)

(r = 1..5 the row; the cofactor of row r, column 4 is (-1)^(r+4) times the minor, and
the minor with rows (x, y, z, 1) is orient3d).  Its sign is that of the first nonzero
term in decreasing order of id; the term of E is -orient3d(A, B, C, D) != 0, so the
loop always ends.  tests/test_tet_predicates.py checks this against the explicit
perturbation in rational arithmetic.

Infinite tetrahedra (a, b, c, INF), stored positively (INF replaced by a point beyond the
hull triangle gives positive volume): p conflicts with one when p is strictly beyond its
hull triangle; when p lies in the plane of that triangle, exactly when p conflicts with
the finite tetrahedron across it (the circumsphere of that tetrahedron meets the plane in
the circumcircle of (a, b, c), and the perturbed decision does not depend on the fourth
vertex, whose cofactor is zero).  The two sides of a hull triangle thus always agree for
a coplanar p, so no cavity boundary face is ever coplanar with p.
"""
from .._jit import njit
from ..predicates import orient3d, insphere
from .mesh import INF


@njit(refcount=False)
def vol6(P, a, b, c, d):
    """Exact sign (and approximate value) of det(b - a, c - a, d - a)."""
    return orient3d(P[b, 0], P[b, 1], P[b, 2], P[a, 0], P[a, 1], P[a, 2],
                    P[c, 0], P[c, 1], P[c, 2], P[d, 0], P[d, 1], P[d, 2])


@njit(refcount=False)
def _o3(P, a, b, c, d):
    return orient3d(P[a, 0], P[a, 1], P[a, 2], P[b, 0], P[b, 1], P[b, 2],
                    P[c, 0], P[c, 1], P[c, 2], P[d, 0], P[d, 1], P[d, 2])


@njit(refcount=False)
def _perturbed(P, ID, r1, r2, r3, r4, r5):
    """Sign (+1 / -1) of the perturbed insphere(r1..r5) when the exact one is zero;
    orient3d(r1, r2, r3, r4) > 0 is required."""
    # rows in decreasing order of vertex id: at most 5 rounds, each picks the largest
    # id not yet tried (ids within one call are distinct)
    done = 0  # bit mask of rows tried
    for _ in range(5):
        best = -1
        bid = -1
        for r in range(5):
            if done & (1 << r):
                continue
            v = ID[r1 if r == 0 else r2 if r == 1 else r3 if r == 2 else r4 if r == 3 else r5]
            if v > bid:
                bid = v
                best = r
        done |= 1 << best
        if best == 0:
            m = _o3(P, r2, r3, r4, r5)
        elif best == 1:
            m = _o3(P, r1, r3, r4, r5)
        elif best == 2:
            m = _o3(P, r1, r2, r4, r5)
        elif best == 3:
            m = _o3(P, r1, r2, r3, r5)
        else:
            m = _o3(P, r1, r2, r3, r4)
        if m != 0.0:
            # (-1)^row with rows numbered from 1: best = 0 is row 1, odd
            if best % 2 == 0:
                m = -m
            return 1 if m > 0.0 else -1
    return -1  # unreachable: the row of r5 has orient3d(r1..r4) != 0


@njit(refcount=False)
def in_sphere(P, ID, a, b, c, d, e):
    """+1 if e is inside the circumsphere of the positive tetrahedron (a, b, c, d), -1 if
    outside, ties broken by the symbolic perturbation (never 0)."""
    # Shewchuk's insphere wants orient3d(first four) > 0: (b, a, c, d)
    s = insphere(P[b, 0], P[b, 1], P[b, 2], P[a, 0], P[a, 1], P[a, 2],
                 P[c, 0], P[c, 1], P[c, 2], P[d, 0], P[d, 1], P[d, 2],
                 P[e, 0], P[e, 1], P[e, 2])
    if s > 0.0:
        return 1
    if s < 0.0:
        return -1
    return _perturbed(P, ID, b, a, c, d, e)


@njit(refcount=False)
def conflict(P, ID, T, NB, t, p):
    """True if vertex p is in conflict with tetrahedron t (its perturbed circumsphere
    contains p; for an infinite one, see the module docstring)."""
    b = 4 * t
    v0 = T[b]
    v1 = T[b + 1]
    v2 = T[b + 2]
    v3 = T[b + 3]
    if v0 != INF and v1 != INF and v2 != INF and v3 != INF:
        return in_sphere(P, ID, v0, v1, v2, v3, p) > 0
    if v0 == INF:
        o = vol6(P, p, v1, v2, v3)
        k = 0
    elif v1 == INF:
        o = vol6(P, v0, p, v2, v3)
        k = 1
    elif v2 == INF:
        o = vol6(P, v0, v1, p, v3)
        k = 2
    else:
        o = vol6(P, v0, v1, v2, p)
        k = 3
    if o > 0.0:
        return True
    if o < 0.0:
        return False
    u = 4 * (NB[b + k] >> 2)
    return in_sphere(P, ID, T[u], T[u + 1], T[u + 2], T[u + 3], p) > 0
