"""Independent invariant checker for tetrahedral meshes.

It shares no code with the 3D engine and imports nothing from lepp (numpy and the
standard library only), so a bug in lepp's predicates or topology cannot hide here.

Exactness.  Every sign (orientation, insphere, which side of a plane) is exact: it is
evaluated in float64 with a generous forward error bound (several times Shewchuk's
stage-A bounds) and, where the float result is within the bound or a coordinate
difference is out of the range the bound assumes, recomputed exactly: the float64
inputs of one evaluation are scaled by one power of two into Python integers (the
dyadic rationals they are) and the determinant is evaluated in integer arithmetic
over numpy object arrays.  The brute-force references use ``fractions.Fraction``.

What the checks give.  (1) every tetrahedron has positive volume (no flat or inverted
one); (2) every face is shared by at most two tetrahedra, from opposite sides, and the
neighbour arrays say so; (3) the faces used once form a closed oriented surface (every
boundary edge in exactly two boundary triangles, in opposite directions); (4) every
input point is a vertex, except exact duplicates, which are merged into a vertex at the
same place; (5) the boundary is convex: no point strictly outside the plane of any
boundary triangle; (6) Delaunay: at every interior face the vertex across is not
strictly inside the circumsphere (by the Delaunay lemma, with (1)-(3) and a convex
boundary, the circumspheres are empty); on small inputs also (7) every circumsphere is
empty of every point and (8) the volume of the tetrahedra equals the exact volume of the
convex hull of the points, computed from scratch (brute force over point triples), which
with (1)-(2) rules out tetrahedra that overlap or leave a hole.
"""
from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np

__all__ = ["TetCheckError", "check_tetmesh", "check_plc_tetmesh", "orient3d_sign", "insphere_sign",
           "hull_volume_exact", "brute_force_delaunay"]

_U = 2.0 ** -53
_ORIENT_BOUND = 32.0 * _U      # Shewchuk's orient3d stage A: (7 + 56u) u
_INSPHERE_BOUND = 128.0 * _U   # Shewchuk's insphere stage A: (16 + 224u) u
_DIFF_LO = 2.0 ** -150         # no product of five differences under- or overflows
_DIFF_HI = 2.0 ** 150
_CHUNK = 1 << 16
_MAX_ITEMS = 5
# outward faces: (OUT[k], k) is an odd permutation, so OUT[k] is counter-clockwise seen
# from outside a positive tetrahedron
_OUT = np.array([[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]])


class TetCheckError(AssertionError):
    """A mesh invariant is violated; ``check`` names it, ``items`` lists offenders."""

    def __init__(self, check, message, items=None):
        self.check = check
        self.items = items
        super().__init__(f"[{check}] {message}")


def _fail(check, what, items, describe=str):
    items = list(items)
    shown = "; ".join(describe(i) for i in items[:_MAX_ITEMS])
    more = f" (and {len(items) - _MAX_ITEMS} more)" if len(items) > _MAX_ITEMS else ""
    raise TetCheckError(check, f"{len(items)} {what}: {shown}{more}", items)


# --------------------------------------------------------------------------- exact signs
def _dyadic(F):
    """Float rows (m, k) -> object rows of Python ints, each row scaled by one power of 2."""
    F = np.ascontiguousarray(F, dtype=np.float64)
    mant, expo = np.frexp(F)
    M = np.ldexp(mant, 53).astype(np.int64)
    E = expo.astype(np.int64) - 53
    zero = M == 0
    big = np.iinfo(np.int64).max
    K = np.where(zero, big, E).min(axis=1, keepdims=True)
    K = np.where(K == big, 0, K)
    S = np.where(zero, 0, E - K)
    return M.astype(object) << S.astype(object)


def _sgn(x):
    return (x > 0).astype(np.int8) - (x < 0).astype(np.int8)


def _det3(ax, ay, az, bx, by, bz, cx, cy, cz):
    return ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)


def _exact_orient(a, b, c, d):
    out = np.empty(len(a), np.int8)
    for s in range(0, len(a), _CHUNK):
        sl = slice(s, s + _CHUNK)
        X = _dyadic(np.concatenate([a[sl], b[sl], c[sl], d[sl]], axis=1))
        A = [X[:, i] for i in range(12)]
        u = [A[3 + i] - A[i] for i in range(3)]
        v = [A[6 + i] - A[i] for i in range(3)]
        w = [A[9 + i] - A[i] for i in range(3)]
        out[sl] = _sgn(_det3(*u, *v, *w))
    return out


def _exact_insphere(a, b, c, d, e):
    out = np.empty(len(a), np.int8)
    for s in range(0, len(a), _CHUNK):
        sl = slice(s, s + _CHUNK)
        X = _dyadic(np.concatenate([a[sl], b[sl], c[sl], d[sl], e[sl]], axis=1))
        rows = [[X[:, 3 * r + i] - X[:, 12 + i] for i in range(3)] for r in range(4)]
        out[sl] = _sgn(_insphere_rows(rows))
    return out


def _insphere_rows(rows):
    """det of the 4 x 4 matrix with rows (x, y, z, x^2 + y^2 + z^2) (relative to e)."""
    lift = [r[0] * r[0] + r[1] * r[1] + r[2] * r[2] for r in rows]
    a, b, c, d = rows
    return (-lift[0] * _det3(*b, *c, *d) + lift[1] * _det3(*a, *c, *d)
            - lift[2] * _det3(*a, *b, *d) + lift[3] * _det3(*a, *b, *c))


def _in_range(*diffs):
    ok = np.ones(diffs[0].shape, bool)
    for x in diffs:
        m = np.abs(x)
        ok &= (m <= _DIFF_HI) & ((m >= _DIFF_LO) | (m == 0))
    return ok


def orient3d_sign(a, b, c, d):
    """Exact sign of det(b - a, c - a, d - a) for rows of (m, 3) arrays: > 0 when
    (a, b, c, d) has positive volume.  Returns (sign int8 (m,), number done exactly)."""
    a, b, c, d = (np.atleast_2d(np.asarray(x, np.float64)) for x in (a, b, c, d))
    with np.errstate(all="ignore"):
        u = b - a
        v = c - a
        w = d - a
        t1 = u[:, 0] * (v[:, 1] * w[:, 2] - v[:, 2] * w[:, 1])
        t2 = u[:, 1] * (v[:, 0] * w[:, 2] - v[:, 2] * w[:, 0])
        t3 = u[:, 2] * (v[:, 0] * w[:, 1] - v[:, 1] * w[:, 0])
        det = t1 - t2 + t3
        perm = (np.abs(u[:, 0]) * (np.abs(v[:, 1] * w[:, 2]) + np.abs(v[:, 2] * w[:, 1]))
                + np.abs(u[:, 1]) * (np.abs(v[:, 0] * w[:, 2]) + np.abs(v[:, 2] * w[:, 0]))
                + np.abs(u[:, 2]) * (np.abs(v[:, 0] * w[:, 1]) + np.abs(v[:, 1] * w[:, 0])))
        sure = (np.abs(det) > _ORIENT_BOUND * perm) & _in_range(u, v, w).all(axis=1)
    sign = _sgn(det)
    amb = np.flatnonzero(~sure)
    if amb.size:
        sign[amb] = _exact_orient(a[amb], b[amb], c[amb], d[amb])
    return sign, int(amb.size)


def insphere_sign(a, b, c, d, e):
    """Exact sign of "e inside the circumsphere of the positive tetrahedron (a, b, c, d)"
    (> 0 inside, 0 on it, < 0 outside) for rows of (m, 3) arrays.  Returns (sign, number
    done exactly)."""
    a, b, c, d, e = (np.atleast_2d(np.asarray(x, np.float64)) for x in (a, b, c, d, e))
    with np.errstate(all="ignore"):
        rows = [[p[:, i] - e[:, i] for i in range(3)] for p in (a, b, c, d)]
        det = _insphere_rows(rows)
        absr = [[np.abs(x) for x in r] for r in rows]
        lift = [r[0] * r[0] + r[1] * r[1] + r[2] * r[2] for r in rows]

        def pdet(p, q, r):
            return (p[0] * (q[1] * r[2] + q[2] * r[1]) + p[1] * (q[0] * r[2] + q[2] * r[0])
                    + p[2] * (q[0] * r[1] + q[1] * r[0]))
        A, B, C, D = absr
        perm = (lift[0] * pdet(B, C, D) + lift[1] * pdet(A, C, D) + lift[2] * pdet(A, B, D)
                + lift[3] * pdet(A, B, C))
        sure = (np.abs(det) > _INSPHERE_BOUND * perm) & _in_range(
            *[x for r in rows for x in r])
    # the 4 x 4 determinant above is > 0 for e inside when det(a-e, b-e, c-e) ... has the
    # orientation of (a, b, c, d) reversed; normalise to "> 0 inside" for positive tets
    sign = -_sgn(det)
    amb = np.flatnonzero(~sure)
    if amb.size:
        sign[amb] = -_exact_insphere(a[amb], b[amb], c[amb], d[amb], e[amb])
    return sign, int(amb.size)


# --------------------------------------------------------------------------- references
def _frac(p):
    return tuple(Fraction(float(x)) for x in p)


def _fsub(p, q):
    return tuple(x - y for x, y in zip(p, q))


def _fcross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _fdot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _hull2_area(pts):
    """Twice the area of the convex hull of 2D rational points (monotone chain)."""
    pts = sorted(set(pts))
    if len(pts) < 3:
        return Fraction(0)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    ring = lower[:-1] + upper[:-1]
    return sum((ring[i][0] * ring[(i + 1) % len(ring)][1]
                - ring[(i + 1) % len(ring)][0] * ring[i][1]) for i in range(len(ring)))


def hull_volume_exact(points):
    """The exact volume (a Fraction) of the convex hull of `points` ((n, 3), small n),
    from scratch: every plane through three points with all points on one side bounds
    the hull; its facet is the 2D hull of the points on it, and the volume is the sum of
    the pyramids from the centroid, (1/3) area x height, in rationals (the facet area is
    measured in the coordinate plane of the normal's largest component)."""
    P = [_frac(p) for p in np.asarray(points, np.float64)]
    P = sorted(set(P))
    n = len(P)
    c = tuple(sum(p[i] for p in P) / n for i in range(3))
    seen = set()
    vol = Fraction(0)
    for i, j, k in itertools.combinations(range(n), 3):
        nv = _fcross(_fsub(P[j], P[i]), _fsub(P[k], P[i]))
        if nv == (0, 0, 0):
            continue
        s = [_fdot(nv, _fsub(p, P[i])) for p in P]
        if all(x >= 0 for x in s):
            nv = tuple(-x for x in nv)
            s = [-x for x in s]
        elif not all(x <= 0 for x in s):
            continue
        on = frozenset(q for q in range(n) if s[q] == 0)
        if on in seen or len(on) == n:
            continue
        seen.add(on)
        ax = max(range(3), key=lambda a: abs(nv[a]))
        keep = [a for a in range(3) if a != ax]
        area2 = _hull2_area([(P[q][keep[0]], P[q][keep[1]]) for q in on])
        height = _fdot(nv, _fsub(P[i], c))  # > 0: the centroid is inside
        vol += area2 / 2 * height / abs(nv[ax]) / 3
    return vol


def _frac_insphere(a, b, c, d, e):
    rows = [_fsub(p, e) for p in (a, b, c, d)]
    m = [[r[0], r[1], r[2], _fdot(r, r)] for r in rows]

    def det(M):
        if len(M) == 1:
            return M[0][0]
        return sum((-1) ** j * M[0][j] * det([row[:j] + row[j + 1:] for row in M[1:]])
                   for j in range(len(M)))
    return -det(m)


def _frac_vol6(a, b, c, d):
    return _fdot(_fcross(_fsub(b, a), _fsub(c, a)), _fsub(d, a))


def brute_force_delaunay(points, tets):
    """Fraction arithmetic: every tetrahedron has positive volume and no point lies
    strictly inside any circumsphere.  Returns the list of (tet, point) violations."""
    P = [_frac(p) for p in np.asarray(points, np.float64)]
    bad = []
    for t, (a, b, c, d) in enumerate(np.asarray(tets).tolist()):
        if _frac_vol6(P[a], P[b], P[c], P[d]) <= 0:
            bad.append((t, -1))
            continue
        for q in range(len(P)):
            if q in (a, b, c, d):
                continue
            if _frac_insphere(P[a], P[b], P[c], P[d], P[q]) > 0:
                bad.append((t, q))
    return bad


# --------------------------------------------------------------------------- the checker
def _face_keys(T):
    """Outward faces of every tet (4t + k order): sorted vertex triples and a parity
    (0 if the outward triple is an even rotation of the sorted triple)."""
    F = T[:, _OUT].reshape(-1, 3).astype(np.int64)
    S = np.sort(F, axis=1)
    # parity of the permutation taking F to S: count inversions of F
    inv = ((F[:, 0] > F[:, 1]).astype(int) + (F[:, 0] > F[:, 2]) + (F[:, 1] > F[:, 2])) % 2
    return F, S, inv


def check_tetmesh(points, tets, neighbors=None, faces=None, *, input_points=None,
                  merged=None, delaunay=True, convex=True, brute_force=None, manifold=True):
    """Check a tetrahedral mesh; raises TetCheckError on the first violated invariant.

    points (n, 3), tets (t, 4) vertex indices; neighbors (t, 4) (across the face opposite
    each vertex, -1 on the boundary) and faces (f, 3) (the boundary triangles, oriented
    outward) are checked against the tets when given.  input_points: the points that must
    all be vertices (default: points); merged: {index: index kept} for exact duplicates.
    delaunay: the local empty-sphere test at every interior face.  convex: no point
    outside any boundary triangle's plane (the boundary of a point set's mesh is its
    convex hull).  brute_force: also checks (7) and (8) of the module docstring (default
    for at most 30 points).  manifold=False (a PLC's mesh, whose boundary may meet itself
    along an edge): the boundary only needs as many boundary triangles using each edge in
    one direction as in the other.  Returns a dict of statistics.
    """
    P = np.ascontiguousarray(np.asarray(points, np.float64))
    T = np.asarray(tets)
    if P.ndim != 2 or P.shape[1] != 3:
        raise TetCheckError("arrays", f"points must be (n, 3), got {P.shape}")
    if T.ndim != 2 or T.shape[1] != 4 or not np.issubdtype(T.dtype, np.integer):
        raise TetCheckError("arrays", f"tets must be an integer (t, 4) array, got {T.shape}")
    T = T.astype(np.int64)
    n, t = len(P), len(T)
    stats = {"tets": t, "exact_evaluations": 0}
    if t == 0:
        raise TetCheckError("arrays", "no tetrahedra")
    if T.min() < 0 or T.max() >= n:
        raise TetCheckError("arrays", "vertex indices out of range")
    rep = np.any(np.sort(T, axis=1)[:, 1:] == np.sort(T, axis=1)[:, :-1], axis=1)
    if rep.any():
        _fail("arrays", "tets with a repeated vertex", np.flatnonzero(rep))

    # (1) orientation
    s, ne = orient3d_sign(P[T[:, 0]], P[T[:, 1]], P[T[:, 2]], P[T[:, 3]])
    stats["exact_evaluations"] += ne
    bad = np.flatnonzero(s <= 0)
    if bad.size:
        _fail("orientation", "tets without positive volume (flat or inverted)", bad,
              lambda i: f"tet {i} = {T[i].tolist()} sign {int(s[i])}")

    # (2) conformity
    F, S, par = _face_keys(T)
    key = (S[:, 0] * n + S[:, 1]) * n + S[:, 2]
    order = np.argsort(key, kind="stable")
    k_sorted = key[order]
    start = np.r_[True, k_sorted[1:] != k_sorted[:-1]]
    grp = np.cumsum(start) - 1
    counts = np.bincount(grp)
    if counts.max() > 2:
        g = np.flatnonzero(counts > 2)
        _fail("conformity", "faces in more than two tets", g,
              lambda i: f"face {S[order[np.flatnonzero(grp == i)[0]]].tolist()}")
    twin = np.full(4 * t, -1, np.int64)
    pair_first = np.flatnonzero(start & np.r_[k_sorted[1:] == k_sorted[:-1], False])
    fa = order[pair_first]
    fb = order[pair_first + 1]
    same = par[fa] == par[fb]
    if same.any():
        _fail("conformity", "faces shared by two tets on the same side", np.flatnonzero(same),
              lambda i: f"tets {fa[i] // 4} and {fb[i] // 4}")
    twin[fa] = fb
    twin[fb] = fa
    if neighbors is not None:
        N = np.asarray(neighbors).astype(np.int64)
        if N.shape != T.shape:
            raise TetCheckError("neighbors", f"shape {N.shape}, tets {T.shape}")
        expect = np.where(twin >= 0, twin // 4, -1).reshape(-1, 4)
        badn = np.flatnonzero((N != expect).ravel())
        if badn.size:
            _fail("neighbors", "wrong neighbours", badn,
                  lambda i: f"neighbors[{i // 4}, {i % 4}] = {N.ravel()[i]}, "
                            f"expected {expect.ravel()[i]}")

    # (3) the boundary is a closed oriented surface
    bf = np.flatnonzero(twin < 0)
    B = F[bf]
    stats["boundary_faces"] = len(B)
    if len(B) == 0:
        raise TetCheckError("boundary", "no boundary faces")
    E = np.concatenate([B[:, [0, 1]], B[:, [1, 2]], B[:, [2, 0]]])
    ek = E[:, 0] * n + E[:, 1]
    rk = E[:, 1] * n + E[:, 0]
    eks = np.sort(ek)
    if not manifold:
        u1, c1 = np.unique(ek, return_counts=True)
        u2, c2 = np.unique(rk, return_counts=True)
        if not (np.array_equal(u1, u2) and np.array_equal(c1, c2)):
            raise TetCheckError("boundary", "boundary edges not used as often in both "
                                "directions")
        miss = np.zeros(0, np.int64)
    elif np.any(eks[1:] == eks[:-1]):
        raise TetCheckError("boundary", "a directed boundary edge is used twice")
    else:
        pos = np.minimum(np.searchsorted(eks, rk), len(eks) - 1)
        miss = np.flatnonzero(eks[pos] != rk)
    if miss.size:
        _fail("boundary", "boundary edges without the opposite boundary triangle", miss,
              lambda i: f"edge {E[i].tolist()}")
    if faces is not None:
        G = np.asarray(faces).astype(np.int64).reshape(-1, 3)

        def canon(X):
            r = np.argmin(X, axis=1)
            idx = (r[:, None] + np.arange(3)) % 3
            return {tuple(x) for x in np.take_along_axis(X, idx, axis=1).tolist()}
        if len(G) != len(B) or canon(G) != canon(B):
            raise TetCheckError("faces", f"{len(G)} faces given, {len(B)} boundary faces "
                                "(as oriented triangles they differ)")

    # (4) vertices
    used = np.zeros(n, bool)
    used[T.ravel()] = True
    n_in = n if input_points is None else len(input_points)
    if input_points is not None:
        Q = np.asarray(input_points, np.float64)
        if not np.array_equal(P[:n_in], Q):
            raise TetCheckError("vertices", "the input points are not kept first, in order")
    merged = {int(k): int(v) for k, v in (merged or {}).items()}
    for i, j in merged.items():
        if used[i] or not used[j] or not np.array_equal(P[i], P[j]):
            raise TetCheckError("vertices", f"duplicate {i} -> {j} is not a merge of equal "
                                "points into a used vertex")
    missing = [i for i in range(n_in) if not used[i] and i not in merged]
    if missing:
        _fail("vertices", "input points not in the mesh", missing)
    U = P[used]
    Us = U[np.lexsort(U.T[::-1])]
    if len(Us) > 1 and np.any(np.all(Us[1:] == Us[:-1], axis=1)):
        raise TetCheckError("vertices", "two vertices of the mesh coincide")
    stats["vertices"] = int(used.sum())

    # (5) convex boundary: no vertex strictly outside any boundary plane
    if convex:
        vid = np.flatnonzero(used)
        total = len(B) * len(vid)
        if total <= 4_000_000:
            fi = np.repeat(np.arange(len(B)), len(vid))
            pi = np.tile(vid, len(B))
        else:  # local convexity across each boundary edge (the vertex of the other face)
            third = np.concatenate([B[:, 2], B[:, 0], B[:, 1]])
            pos2 = np.argsort(ek)[pos]
            fi = np.arange(len(E)) % len(B)
            pi = third[pos2]
        so, ne = orient3d_sign(P[B[fi, 0]], P[B[fi, 1]], P[B[fi, 2]], P[pi])
        stats["exact_evaluations"] += ne
        out = np.flatnonzero(so > 0)
        if out.size:
            _fail("convex", "points outside a boundary triangle", out,
                  lambda i: f"point {pi[i]} outside {B[fi[i]].tolist()}")

    # (6) local Delaunay at every interior face
    if delaunay:
        f = np.flatnonzero(twin >= 0)
        g = twin[f]
        ta, tb = f // 4, g // 4
        opp = T[tb, g % 4]
        si, ne = insphere_sign(P[T[ta, 0]], P[T[ta, 1]], P[T[ta, 2]], P[T[ta, 3]], P[opp])
        stats["exact_evaluations"] += ne
        stats["cospherical_faces"] = int((si == 0).sum()) // 2
        bad = np.flatnonzero(si > 0)
        if bad.size:
            _fail("delaunay", "interior faces not locally Delaunay", bad,
                  lambda i: f"vertex {opp[i]} inside the sphere of tet {ta[i]}")

    # (7), (8) brute force
    if brute_force is None:
        brute_force = n <= 30
    if brute_force:
        if delaunay:
            bad = brute_force_delaunay(P, T)
            if bad:
                _fail("brute_force", "(tet, point) pairs with the point inside", bad)
        Pf = [_frac(p) for p in P]
        vol = sum(_frac_vol6(Pf[a], Pf[b], Pf[c], Pf[d]) for a, b, c, d in T.tolist()) / 6
        hv = hull_volume_exact(P[used] if merged else P[:n_in])
        if vol != hv:
            raise TetCheckError("volume", f"the tets have volume {float(vol)!r}, the convex "
                                f"hull {float(hv)!r}")
        stats["volume"] = vol
    return stats


# --------------------------------------------------------------------------- PLC meshes
def _facet_rings(f):
    """(rings, hole points) of one facet as the PLC input gives it."""
    if isinstance(f, dict):
        rings = [list(map(int, r)) for r in f["polygons"]]
        return rings, np.asarray(f.get("holes", []) or [], np.float64).reshape(-1, 3)
    f = np.asarray(f).reshape(-1)
    if f.size and np.ndim(f) == 1 and not isinstance(f[0], (list, tuple, np.ndarray)):
        return [list(map(int, f))], np.zeros((0, 3))
    return [list(map(int, r)) for r in f], np.zeros((0, 3))


def _ring_area2(Q):
    """Signed area of the 2D polygon Q (k, 2)."""
    x, y = Q[:, 0], Q[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _inside_even_odd(Q, rings2):
    """Points Q (m, 2) inside the rings (list of (k, 2)) by the even-odd rule."""
    inside = np.zeros(len(Q), bool)
    for R in rings2:
        a, b = R, np.roll(R, -1, axis=0)
        for (x1, y1), (x2, y2) in zip(a, b):
            c = (y1 > Q[:, 1]) != (y2 > Q[:, 1])
            with np.errstate(divide="ignore", invalid="ignore"):
                xi = x1 + (Q[:, 1] - y1) * (x2 - x1) / (y2 - y1)
            inside ^= c & (Q[:, 0] < xi)
    return inside


def _window(by, srt, lo, hi):
    """Rows whose low corner lies in [lo, hi] along the axis that keeps fewest (a
    superset of the rows inside the box [lo, hi])."""
    best = None
    for x in range(3):
        a = np.searchsorted(srt[x], lo[x], side="left")
        b = np.searchsorted(srt[x], hi[x], side="right")
        if best is None or b - a < best[2] - best[1]:
            best = (x, a, b)
    x, a, b = best
    return by[x][a:b]


_PAIR_CHUNK = 1 << 20     # (edge, vertex) pairs per piece of _edge_vertices
_SLAB_CHUNK = 1 << 16     # (edge, slab) pairs per batch of _edge_vertices


def _segment_cells(pa, pb, k, sl, base, dims, h, w):
    """Check (11)'s grid cells: for (segment, slab) pairs -- rows of pa, pb (m, 3), each
    segment's dominant axis k (|pb_k - pa_k| largest), slab index sl along k -- the
    cells of slab sl that hold every point within w of the segment whose cell along k
    is sl.  Returns (row, cell key) pairs, each once.

        j ^        slab sl along k, widened by w: the segment's parameters t0 .. t1
          |   |        |        there give its j-range (and i-range) in the slab;
          |   |      __/__      widened by w and by a bound on the rounding of t,
          |   |   __/  |        cut to the segment's box widened by w.  As k is
          |   |  /     |        dominant, the ranges are at most h + 2 w long:
          +---+--------+---> k  about 4 to 9 cells per slab, L / h slabs
    """
    r = np.arange(len(sl))
    I, J = (k + 1) % 3, (k + 2) % 3
    ak, bk = pa[r, k], pb[r, k]
    dk = bk - ak
    z0 = base[k] + sl * h - w
    z1 = base[k] + (sl + 1) * h + w
    eps = np.finfo(np.float64).eps
    with np.errstate(all="ignore"):
        ta = (z0 - ak) / dk
        tb = (z1 - ak) / dk
    t0 = np.clip(np.minimum(ta, tb), 0.0, 1.0)
    t1 = np.clip(np.maximum(ta, tb), 0.0, 1.0)
    c_lo, c_hi = [], []
    for x in (I, J):
        ax, bx = pa[r, x], pb[r, x]
        dx = bx - ax
        xa, xb = ax + t0 * dx, ax + t1 * dx
        err = 8 * eps * ((np.abs(dx) / np.abs(dk)) * (np.abs(z0) + np.abs(z1) + np.abs(ak) +
                                                      np.abs(bk)) + np.abs(ax) + np.abs(bx))
        lo = np.maximum(np.minimum(xa, xb) - w - err, np.minimum(ax, bx) - w)
        hi = np.minimum(np.maximum(xa, xb) + w + err, np.maximum(ax, bx) + w)
        c_lo.append(np.clip(np.floor((lo - base[x]) / h), 0, dims[x] - 1).astype(np.int64))
        c_hi.append(np.clip(np.floor((hi - base[x]) / h), 0, dims[x] - 1).astype(np.int64))
    ni = np.maximum(c_hi[0] - c_lo[0] + 1, 0)
    nj = np.maximum(c_hi[1] - c_lo[1] + 1, 0)
    nc = ni * nj
    rep = np.repeat(r, nc)
    q = np.arange(len(rep)) - np.repeat(np.cumsum(nc) - nc, nc)
    C = np.empty((len(rep), 3), np.int64)
    rr = np.arange(len(rep))
    C[rr, I[rep]] = c_lo[0][rep] + q // nj[rep]
    C[rr, J[rep]] = c_lo[1][rep] + q % nj[rep]
    C[rr, k[rep]] = sl[rep]
    return rep, (C[:, 0] * dims[1] + C[:, 1]) * dims[2] + C[:, 2]


def _median_length(P, E, m=1 << 18):
    """The median length of the mesh edges E (of at most m of them, evenly spaced)."""
    if len(E) == 0:
        return 0.0
    F = E[::max(1, len(E) // m)]
    return float(np.median(np.linalg.norm(P[F[:, 1]] - P[F[:, 0]], axis=1)))


def _pieces(cum, size):
    """Consecutive ranges [s, e) of the items whose running totals are cum, each
    holding about `size` (at least one item)."""
    s = 0
    while s < len(cum):
        done = int(cum[s - 1]) if s else 0
        e = min(len(cum), max(s + 1, int(np.searchsorted(cum, done + size, side="right"))))
        yield s, e
        s = e


def _edge_vertices(P, used, pa, pb, u, tol, h0):
    """Check (11)'s vertices on the input edges pa pb (rows, unit directions u): every
    used vertex (indices `used`) in the box of the edge widened by tol and on it
    (_on_edge), as (edge rows, vertices) chunks.  The candidates come from a uniform
    grid of the used vertices (cell: h0, the caller's median mesh edge length, at least
    1e-5 of the extent; doubled while the edges meet too many cells), in the cells
    along each edge (_segment_cells), so a long edge costs its length in cells, not its
    box's volume.  A point in the widened box within tol of the line is within 5 tol of
    the segment (beyond an end by at most 2 tol / |u_k|, |u_k| >= 1 / sqrt(3) on the
    dominant axis k), so the cells within 5 tol (and rounding) of the segment hold
    every candidate; the cell of a point and the cell bounds come from the same
    monotone expression floor((x - base) / h)."""
    Q = P[used]
    base = np.minimum(Q.min(axis=0), np.minimum(pa, pb).min(axis=0) - tol)
    top = np.maximum(Q.max(axis=0), np.maximum(pa, pb).max(axis=0) + tol)
    span = float((top - base).max())
    eps = np.finfo(np.float64).eps
    w = 5.0 * tol + 64 * eps * max(float(np.abs(base).max()), float(np.abs(top).max()))
    d = pb - pa
    k = np.argmax(np.abs(d), axis=1)
    rows = np.arange(len(d))
    lo_k = np.minimum(pa, pb)[rows, k] - w
    hi_k = np.maximum(pa, pb)[rows, k] + w
    h = max(float(h0), span * 1e-5, w)
    if not (h > 0 and np.isfinite(h)):
        h = 1.0
    budget = 32 * (len(Q) + len(pa)) + (1 << 20)
    while True:   # coarser cells while the edges meet too many
        dims = np.floor((top - base) / h).astype(np.int64) + 1
        s0 = np.clip(np.floor((lo_k - base[k]) / h), 0, dims[k] - 1).astype(np.int64)
        s1 = np.clip(np.floor((hi_k - base[k]) / h), 0, dims[k] - 1).astype(np.int64)
        ns = s1 - s0 + 1
        if int(ns.sum()) <= budget:       # slabs of at most 3 x 3 cells (w << h)
            break
        h *= 2.0
    cell = np.floor((Q - base) / h).astype(np.int64)
    ck = (cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]
    order = np.argsort(ck, kind="stable")
    cks = ck[order]
    blo, bhi = np.minimum(pa, pb) - tol, np.maximum(pa, pb) + tol
    ends = np.cumsum(ns)
    for s, e in _pieces(ends, _SLAB_CHUNK):
        nse = ns[s:e]
        rep = s + np.repeat(np.arange(e - s), nse)
        sl = s0[rep] + np.arange(len(rep)) - np.repeat(np.cumsum(nse) - nse, nse)
        ei, key = _segment_cells(pa[rep], pb[rep], k[rep], sl, base, dims, h, w)
        ei = rep[ei]
        a_all = np.searchsorted(cks, key, side="left")
        cnt_all = np.searchsorted(cks, key, side="right") - a_all
        # (edge, vertex) pairs in pieces of about _PAIR_CHUNK (whole cells)
        cum = np.cumsum(cnt_all)
        for c, d in _pieces(cum, _PAIR_CHUNK):
            a, cnt = a_all[c:d], cnt_all[c:d]
            si = np.repeat(ei[c:d], cnt)
            vi = used[order[np.repeat(a - (np.cumsum(cnt) - cnt), cnt) +
                            np.arange(int(cnt.sum()))]]
            X = P[vi]
            ok = np.all(X >= blo[si], axis=1) & np.all(X <= bhi[si], axis=1)
            si, vi, X = si[ok], vi[ok], X[ok]
            ok = _on_edge(X, pa[si], pb[si], u[si], tol)
            yield si[ok], vi[ok]


def _chain_edges(P, V, E, pairs, mg, tol, diam):
    """A vectorised path of check (11): the input edges (pairs of input indices, the
    first orientation of each (min, max) key) that pass it, as (min, max) keys.  As in
    the per-edge check, the candidate mesh edges of an input edge (a, b) are those with
    both ends in the box of a, b widened by tol and on ab (_on_edge); the ends
    of the candidates, in order along ab, must run from a to b (merged) joined by mesh
    edges.  An edge whose ends along ab are not clearly apart (by 1e-12 of the PLC's
    diameter) or that fails is left to the per-edge check."""
    if len(pairs) == 0:
        return set()
    n = len(P)
    ni = max(len(V), int(pairs.max()) + 1)
    ukey = np.minimum(pairs[:, 0], pairs[:, 1]) * ni + np.maximum(pairs[:, 0], pairs[:, 1])
    _, first = np.unique(ukey, return_index=True)
    pr = pairs[np.sort(first)]
    pa, pb = V[pr[:, 0]], V[pr[:, 1]]
    # the per-edge check's own expressions, edge by edge (bit-identical u and L)
    L = np.empty(len(pr))
    u = np.empty((len(pr), 3))
    with np.errstate(all="ignore"):
        for i in range(len(pr)):
            d = pb[i] - pa[i]
            L[i] = float(np.linalg.norm(d))
            u[i] = d / L[i]
    good = np.isfinite(L) & (L > 0) & np.isfinite(u).all(axis=1)
    pr, pa, pb, L, u = pr[good], pa[good], pb[good], L[good], u[good]
    if len(pr) == 0:
        return set()
    used = np.unique(E)
    ns, nv = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)]
    for si, vi in _edge_vertices(P, used, pa, pb, u, tol, _median_length(P, E)):
        ns.append(si)
        nv.append(vi)
    si = np.concatenate(ns)
    vi = np.concatenate(nv)
    # the vertices near ab with a mesh edge to another one near ab: the candidates' ends
    nk = np.sort(si * n + vi)
    adj_v = np.concatenate([E[:, 0], E[:, 1]])
    adj_w = np.concatenate([E[:, 1], E[:, 0]])
    o = np.argsort(adj_v, kind="stable")
    adj_w = adj_w[o]
    ptr = np.r_[0, np.cumsum(np.bincount(adj_v, minlength=n))]
    deg = ptr[vi + 1] - ptr[vi]
    rep = np.repeat(np.arange(len(vi)), deg)
    w = adj_w[np.repeat(ptr[vi], deg) + np.arange(int(deg.sum())) -
              np.repeat(np.cumsum(deg) - deg, deg)]
    wk = si[rep] * n + w
    pos = np.minimum(np.searchsorted(nk, wk), max(len(nk) - 1, 0))
    hit = nk[pos] == wk if len(nk) else np.zeros(len(wk), bool)
    has = np.zeros(len(vi), bool)
    has[rep[hit]] = True
    si, vi = si[has], vi[has]
    # in order along ab, ties by vertex index (the per-edge check's stable sort)
    tv = ((P[vi] - pa[si]) * u[si]).sum(axis=1)
    o = np.lexsort((vi, tv, si))
    si, vi, tv = si[o], vi[o], tv[o]
    m = len(pr)
    cnt = np.bincount(si, minlength=m)
    ok = cnt >= 2
    first = np.r_[True, si[1:] != si[:-1]] if len(si) else np.zeros(0, bool)
    last = np.r_[si[1:] != si[:-1], True] if len(si) else np.zeros(0, bool)
    ends = np.array([[mg.get(int(x), int(x)) for x in r] for r in pr.tolist()],
                    np.int64).reshape(-1, 2)
    ok[si[first]] &= vi[first] == ends[si[first], 0]
    ok[si[last]] &= vi[last] == ends[si[last], 1]
    # consecutive ends are joined by mesh edges and clearly apart along ab
    same = si[1:] == si[:-1]
    x, y = vi[:-1][same], vi[1:][same]
    ck = np.minimum(x, y) * n + np.maximum(x, y)
    ekey = E[:, 0] * n + E[:, 1]
    pos = np.minimum(np.searchsorted(ekey, ck), len(ekey) - 1)
    link = (ekey[pos] == ck) & (tv[1:][same] - tv[:-1][same] > 1e-12 * diam)
    bad = si[:-1][same][~link]
    ok[bad] = False
    return {(min(a, b), max(a, b)) for a, b in pr[ok].tolist()}


def _edge_loop(P, V, E, pairs, mg, tol):
    """Check (11) one input edge at a time (the reference for _chain_edges, and the
    path for the edges it does not pass): for each pair (a, b) of input indices (once
    per (min, max) key), the mesh edges E (sorted unique rows) with both ends in the
    box of a, b widened by tol and on ab (_on_edge) must form a chain from a to b
    (merged: mg) (_edge_chain).  Returns the failures as (a, b, length of those mesh
    edges, length of ab)."""
    bad = []
    if not len(pairs):
        return bad
    EA, EB = P[E[:, 0]], P[E[:, 1]]
    elen = np.linalg.norm(EB - EA, axis=1)
    elo = np.minimum(EA, EB)
    ehi = np.maximum(EA, EB)
    e_by = [np.argsort(elo[:, x], kind="stable") for x in range(3)]
    elo_sorted = [elo[e_by[x], x] for x in range(3)]
    seen = set()
    for a, b in pairs:
        if (min(a, b), max(a, b)) in seen:
            continue
        seen.add((min(a, b), max(a, b)))
        pa, pb = V[a], V[b]
        u = pb - pa
        L = float(np.linalg.norm(u))
        u = u / L
        blo, bhi = np.minimum(pa, pb) - tol, np.maximum(pa, pb) + tol
        c = _window(e_by, elo_sorted, blo, bhi)
        c = c[np.all(elo[c] >= blo, axis=1) & np.all(ehi[c] <= bhi, axis=1)]
        c = c[_on_edge(EA[c], pa, pb, u, tol) & _on_edge(EB[c], pa, pb, u, tol)]
        # the vertices on the edge, in order along it, are joined by mesh edges
        # (with points placed within rounding of the edge, a flat triangle can
        # hold both the edge and a chain of two subedges)
        if not _edge_chain(P, E, c, pa, pb, u, (mg.get(a, a), mg.get(b, b))):
            bad.append((a, b, float(elen[c].sum()), L))
    return bad


def _edge_chain(P, E, c, pa, pb, u, ends):
    """Check (11) for one input edge (pa pb, unit direction u, end vertices `ends`)
    and its candidate mesh edges E[c]: their vertices, in order along the edge, run
    from one end to the other joined by candidate edges.  The order: by the distance
    from pa in the half nearer pa, then by the distance to pb (from pa, pa + L u would
    round vertices within an ulp of L to pb to one position, ties then broken by
    index)."""
    vs = np.unique(E[c])
    da = (P[vs] - pa) @ u
    db = (pb - P[vs]) @ u
    near_b = db < da
    vs = vs[np.lexsort((vs, np.where(near_b, -db, da), near_b))]
    have = set(map(tuple, E[c].tolist()))
    chain = all((min(x, y), max(x, y)) in have for x, y in zip(vs[:-1], vs[1:]))
    return len(vs) >= 2 and (int(vs[0]), int(vs[-1])) == tuple(ends) and chain


NEAR_END = 1e3    # within NEAR_END * tol of an end of an input edge, see _on_edge
END_ULPS = 64.0


def _on_edge(X, pa, pb, u, tol):
    """Check (11)'s vertices on an input edge pa pb (unit direction u): the points X
    (m, 3) within tol (rel_tol of the PLC's diameter) of its line, and, closer than
    NEAR_END * tol to an end, within END_ULPS ulps of their own scale: the larger of
    their coordinates and their distance to that end (from which the distance to the
    line is then measured).  A refinement cascade towards a small input angle puts
    vertices off the edge but closer to its end than tol (thousands, on an STL part
    refined to 1e-65 about a corner at the origin); taken for vertices on the edge they
    break the chain of a conforming mesh (a false failure), or chain an edge the mesh
    does not have (a false pass).  A point put on the edge by midpoints near an end is
    within an ulp of its scale (measured on that part: at most 0.73 of one).  Further
    from the ends, a vertex off the edge within tol of it would be within 1 / NEAR_END
    radians of the edge seen from its ends.  Not covered: a point placed as
    A + t (B - A) within NEAR_END * tol of B, off the line by about an ulp of A, with
    |A| more than END_ULPS times its distance to B."""
    da = np.linalg.norm(X - pa, axis=1)
    db = np.linalg.norm(X - pb, axis=1)
    near_a = da <= db
    off_a = np.linalg.norm(np.cross(X - pa, u), axis=1)
    off = np.where(near_a, off_a, np.linalg.norm(np.cross(X - pb, u), axis=1))
    d = np.minimum(da, db)
    scale = np.maximum(np.abs(X).max(axis=1), d)
    return (off_a <= tol) & ((d > NEAR_END * tol) |
                             (off <= END_ULPS * np.finfo(np.float64).eps * scale))


_CELL_CHUNK = 1 << 17     # grid columns per batch of check (9)'s fast path


def _facet_columns(X, lo, hi, k, f, r, base, dims, h, pad):
    """Check (9)'s grid cells, step 1: for (facet, row) pairs (f, r) (row r of the grid
    along axis j, facets of dominant normal axis k, i = k + 1, j = k + 2 mod 3), the
    columns along i of that row that the facet's projection (along k) meets, widened by
    pad: (f, r, first column, column count), rows it does not meet dropped.

        j ^  row r, widened by pad       the facet's three edges clipped to the strip
          | +---------------------+ y1   y0 <= y <= y1 give the facet's i-range in it
          | |    .____________    |      (its part in the strip is a convex polygon
          | +---/------------/----+ y0   whose vertices lie on the clipped edges), then
          |    /____________/            the columns, widened by pad
          +---------------------------> i

    A superset: the clipped parameter t is rounded (by much, relative to the strip, for an
    edge nearly along i), so each edge's range is widened by a bound on that rounding
    and then cut to the edge's own range."""
    i, j = (k + 1) % 3, (k + 2) % 3
    y0 = base[j] + r * h - pad
    y1 = base[j] + (r + 1) * h + pad
    rlo = np.full(len(f), np.inf)
    rhi = np.full(len(f), -np.inf)
    eps = np.finfo(np.float64).eps
    with np.errstate(all="ignore"):
        for a, b in ((0, 1), (1, 2), (2, 0)):
            ai, bi, aj, bj = X[f, a, i], X[f, b, i], X[f, a, j], X[f, b, j]
            hit = (np.maximum(aj, bj) >= y0) & (np.minimum(aj, bj) <= y1)
            dj = bj - aj
            flat = dj == 0
            ta = np.where(flat, 0.0, (y0 - aj) / dj)
            tb = np.where(flat, 1.0, (y1 - aj) / dj)
            t0 = np.clip(np.minimum(ta, tb), 0.0, 1.0)
            t1 = np.clip(np.maximum(ta, tb), 0.0, 1.0)
            di = bi - ai
            xa, xb = ai + t0 * di, ai + t1 * di
            err = np.where(flat, 0.0, 8 * eps * (np.abs(di) / np.abs(dj)) *
                           (np.abs(y0) + np.abs(y1) + np.abs(aj) + np.abs(bj)))
            err = np.nan_to_num(err, nan=np.inf) + 8 * eps * (np.abs(ai) + np.abs(bi))
            elo = np.maximum(np.minimum(xa, xb) - err, np.minimum(ai, bi))
            ehi = np.minimum(np.maximum(xa, xb) + err, np.maximum(ai, bi))
            rlo = np.where(hit, np.minimum(rlo, elo), rlo)
            rhi = np.where(hit, np.maximum(rhi, ehi), rhi)
    some = rlo <= rhi
    f, r, rlo, rhi = f[some], r[some], rlo[some], rhi[some]
    c0 = np.clip(np.floor((rlo - pad - base[i]) / h), 0, dims[i] - 1).astype(np.int64)
    c1 = np.clip(np.floor((rhi + pad - base[i]) / h), 0, dims[i] - 1).astype(np.int64)
    return f, r, c0, c1 - c0 + 1


def _facet_cells(X, nrm, lo, hi, k, f, r, c0, nc, base, dims, h, pad, tol):
    """Check (9)'s grid cells, step 2: the columns (f, r, c0 .. c0 + nc - 1) of step 1
    (_facet_columns) expanded to the cells along k that can hold the centroid of a face
    within tol of the facet's plane (a centroid in the column, within tol of the plane
    along its normal, is within tol / |n_k| along k of the plane over the column square:
    k = o_k + s_i (x - o_i) + s_j (y - o_j), |s_i|, |s_j| <= 1 as k is dominant), cut
    to the facet's box; widened by pad.  Returns (facets, cell keys), each pair once."""
    i, j = (k + 1) % 3, (k + 2) % 3
    rep = np.repeat(np.arange(len(f)), nc)
    c = c0[rep] + np.arange(len(rep)) - np.repeat(np.cumsum(nc) - nc, nc)
    f, r = f[rep], r[rep]
    x0, x1 = base[i] + c * h - pad, base[i] + (c + 1) * h + pad
    y0, y1 = base[j] + r * h - pad, base[j] + (r + 1) * h + pad
    n = nrm[f]
    si, sj = -n[:, i] / n[:, k], -n[:, j] / n[:, k]
    o = X[f, 0]
    gx0, gx1 = si * (x0 - o[:, i]), si * (x1 - o[:, i])
    gy0, gy1 = sj * (y0 - o[:, j]), sj * (y1 - o[:, j])
    zpad = 2.0 * tol / np.abs(n[:, k]) + pad
    zlo = np.maximum(o[:, k] + np.minimum(gx0, gx1) + np.minimum(gy0, gy1) - zpad,
                     lo[f, k] - pad)
    zhi = np.minimum(o[:, k] + np.maximum(gx0, gx1) + np.maximum(gy0, gy1) + zpad,
                     hi[f, k] + pad)
    z0 = np.clip(np.floor((zlo - base[k]) / h), 0, dims[k] - 1).astype(np.int64)
    z1 = np.clip(np.floor((zhi - base[k]) / h), 0, dims[k] - 1).astype(np.int64)
    nz = np.where(zlo <= zhi, z1 - z0 + 1, 0)
    rep = np.repeat(np.arange(len(f)), nz)
    z = z0[rep] + np.arange(len(rep)) - np.repeat(np.cumsum(nz) - nz, nz)
    cell = [None, None, None]
    cell[i], cell[j], cell[k] = c[rep], r[rep], z
    return f[rep], (cell[0] * dims[1] + cell[1]) * dims[2] + cell[2]


def _triangle_facets(V, TF, ids, faces, A, B, C, cen, area, on_boundary, covered, tol,
                     diam):
    """A fast path of check (9) for triangle facets (TF, int (m, 3); their facet indices
    `ids`) on the boundary: the boundary faces of the mesh with their three vertices in
    the facet's box and within tol of its plane, whose centroid lies in the facet (within
    1e-9 of its heights), must have its area.  The candidates come from a uniform grid
    of the boundary faces' centroids (cell: the median extent of the boundary faces,
    doubled while the facets meet too many cells): every cell that the facet, widened by
    tol and rounding, meets (_facet_columns, _facet_cells; rows and columns in the plane
    of the normal's two smaller axes), so a long thin facet (an STL fan or cylinder wall)
    costs its cells, not its box's.  A face missed by the grid can only make a facet
    fail here.  Returns the facets that pass (marking their faces `covered`); the caller
    checks the others (degenerate and internal facets, failures) one by one."""
    X = V[TF]                                   # (m, corner, axis)
    X0, X1, X2 = X[:, 0], X[:, 1], X[:, 2]
    nrm = np.cross(X1 - X0, X2 - X0)
    farea = 0.5 * np.linalg.norm(nrm, axis=1)
    with np.errstate(all="ignore"):
        nrm = nrm / (2.0 * farea)[:, None]
    good = (farea > 0) & np.isfinite(nrm).all(axis=1) & np.isfinite(X).all(axis=(1, 2))
    X, ids, nrm, farea = X[good], ids[good], nrm[good], farea[good]
    bf = np.flatnonzero(on_boundary)
    if len(X) == 0 or len(bf) == 0:
        return set()
    X0, X1, X2 = X[:, 0], X[:, 1], X[:, 2]
    lo = X.min(axis=1) - tol
    hi = X.max(axis=1) + tol
    Q = cen[bf]
    eps = np.finfo(np.float64).eps
    pad = 2.0 * tol + 2e-9 * diam + 64 * eps * max(float(np.abs(X).max()),
                                                   float(np.abs(Q).max()))
    base = Q.min(axis=0)
    span = float((Q.max(axis=0) - base).max())
    bl = np.minimum(np.minimum(A[bf], B[bf]), C[bf])
    bh = np.maximum(np.maximum(A[bf], B[bf]), C[bf])
    h = max(float(np.median((bh - bl).max(axis=1))), 4e-6 * span, pad)
    if not (h > 0 and np.isfinite(h)):
        return set()
    kax = np.argmax(np.abs(nrm), axis=1)
    budget = 32 * (len(bf) + len(X)) + (1 << 20)
    while True:   # coarser cells while the facets meet too many
        cell = np.floor((Q - base) / h).astype(np.int64)
        dims = cell.max(axis=0) + 1
        rows, total = [], 0
        for k in range(3):
            j = (k + 2) % 3
            g = np.flatnonzero(kax == k)
            r0 = np.clip(np.floor((lo[g, j] - pad - base[j]) / h), 0, dims[j] - 1)
            r1 = np.clip(np.floor((hi[g, j] + pad - base[j]) / h), 0, dims[j] - 1)
            nr = (r1 - r0 + 1).astype(np.int64)
            rows.append((g, r0.astype(np.int64), nr))
            total += int(nr.sum())
        if total > budget:
            h *= 2.0
            continue
        cols = []
        for k, (g, r0, nr) in enumerate(rows):
            rep = np.repeat(np.arange(len(g)), nr)
            r = r0[rep] + np.arange(len(rep)) - np.repeat(np.cumsum(nr) - nr, nr)
            cols.append(_facet_columns(X, lo, hi, k, g[rep], r, base, dims, h, pad))
            total += int(cols[-1][3].sum())
        if total <= 2 * budget:
            break
        h *= 2.0
    ck = (cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]
    o = np.argsort(ck, kind="stable")
    order, cks = bf[o], ck[o]
    fis, fcs = [], []
    for k, (f, r, c0, nc) in enumerate(cols):
        ends = np.cumsum(nc)
        s = 0
        while s < len(f):
            done = int(ends[s - 1]) if s else 0
            e = min(len(f), max(s + 1, int(np.searchsorted(ends, done + _CELL_CHUNK,
                                                           side="right"))))
            fi, key = _facet_cells(X, nrm, lo, hi, k, f[s:e], r[s:e], c0[s:e], nc[s:e],
                                   base, dims, h, pad, tol)
            s = e
            a = np.searchsorted(cks, key, side="left")
            n = np.searchsorted(cks, key, side="right") - a
            fi = np.repeat(fi, n)
            fc = order[np.repeat(a - (np.cumsum(n) - n), n) + np.arange(int(n.sum()))]
            # its centroid near the plane (implied by the next tests: a cheap first cut),
            # the face's box in the facet's (widened) box, its vertices within tol of
            # the plane
            q = cen[fc]
            keep = np.abs(((q - X0[fi]) * nrm[fi]).sum(1)) <= tol + pad
            fi, fc = fi[keep], fc[keep]
            keep = np.ones(len(fi), bool)
            for Y in (A, B, C):
                Yc = Y[fc]
                keep &= np.all(Yc >= lo[fi], axis=1) & np.all(Yc <= hi[fi], axis=1)
            fi, fc = fi[keep], fc[keep]
            keep = np.ones(len(fi), bool)
            for Y in (A, B, C):
                keep &= np.abs(((Y[fc] - X0[fi]) * nrm[fi]).sum(1)) <= tol
            fi, fc = fi[keep], fc[keep]
            # centroid inside the facet triangle (barycentric signs along the normal)
            q = cen[fc]
            inside = np.ones(len(fi), bool)
            for P0, P1 in ((X0, X1), (X1, X2), (X2, X0)):
                w = (np.cross(P1[fi] - P0[fi], q - P0[fi]) * nrm[fi]).sum(1)
                inside &= w >= -1e-9 * (2.0 * farea[fi])
            fis.append(fi[inside])
            fcs.append(fc[inside])
    fi = np.concatenate(fis) if fis else np.zeros(0, np.int64)
    fc = np.concatenate(fcs) if fcs else np.zeros(0, np.int64)
    got_b = np.bincount(fi, weights=area[fc], minlength=len(X))
    slack = 1e-9 * farea + 1e-12 * diam * diam
    ok = np.abs(got_b - farea) <= slack
    covered[fc[ok[fi]]] = True
    return set(ids[ok].tolist())


def check_plc_tetmesh(points, tets, neighbors, vertices, facets, *, volume=None,
                      holes=None, merged=None, rel_tol=1e-9, delaunay=True,
                      coplanar=None, coplanar_tol=1e-8):
    """Check a tetrahedralization of a PLC; raises TetCheckError on a violation.

    On top of check_tetmesh (orientation, conformity, neighbours, a boundary that closes
    up, every input vertex kept and kept first, local Delaunay at interior faces when
    `delaunay`): (9) every facet (rings of vertex indices, or a dict with "polygons",
    or one row of an (m, 3) array) is covered by mesh faces lying in its plane and in
    its region (even-odd rule over its rings) whose total area equals the facet's (or
    whose boundary faces' area does: a facet planar within rounding may carry a flat
    tetrahedron between two triangulations of itself);
    (10) every boundary face of the mesh lies in such a facet; (11) every ring edge is
    a union of mesh edges along it (the mesh vertices on it, in order, are joined by mesh
    edges from one end to the other); (12) the tets' volume
    equals `volume` when given; (13) no hole seed lies in a tetrahedron.  Points added
    on a facet or edge may be off it by rounding: "in the plane" and "on the line" are
    within rel_tol times the PLC's diameter (near the ends of an edge: and within rounding
    of their own scale, _on_edge).  Returns a dict of statistics.

    ``coplanar``: groups of facet indices (lists of 2+) that the mesher was allowed to
    mesh as one facet each (coplanar neighbours merged, as TetGen does; then an edge
    between two facets of a group need not be a mesh edge).  The checker does not take
    the mesher's merged facet: it rebuilds it from the group's own facets.  A group must
    be coplanar: every vertex of its facets within ``coplanar_tol`` x the group's
    bounding-box diagonal (and rounding) of the plane of its first facet, the one of
    smallest index, as lepp.plc.validate merges (else TetCheckError
    "coplanar"); (9) is then checked for the group as a whole: the mesh faces within
    (rel_tol x the PLC's diameter + that distance) of the group's plane whose centroid
    lies in one of the group's facets must have the sum of the facets' areas; (11)
    skips only the ring edges used by exactly two facets, both in the same group.
    """
    P = np.ascontiguousarray(np.asarray(points, np.float64))
    V = np.asarray(vertices, np.float64).reshape(-1, 3)
    T = np.asarray(tets).astype(np.int64)
    stats = check_tetmesh(P, T, neighbors, input_points=V, merged=merged, convex=False,
                          delaunay=delaunay, brute_force=False, manifold=False)
    diam = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))
    tol = rel_tol * diam
    _, S, _ = _face_keys(T)
    n = len(P)
    key = (S[:, 0] * n + S[:, 1]) * n + S[:, 2]
    _, first, cnt = np.unique(key, return_index=True, return_counts=True)
    del key
    faces = S[first]
    del S, first
    on_boundary = cnt == 1
    A, B, C = P[faces[:, 0]], P[faces[:, 1]], P[faces[:, 2]]
    cen = (A + B + C) / 3.0
    area = 0.5 * np.linalg.norm(np.cross(B - A, C - A), axis=1)
    lo = np.minimum(np.minimum(A, B), C)
    hi = np.maximum(np.maximum(A, B), C)
    covered = np.zeros(len(faces), bool)
    by_lo = lo_sorted = None       # built for the first facet the loop below checks
    if isinstance(facets, np.ndarray) and facets.ndim == 2:
        flist = [list(map(int, r)) for r in facets]
    else:
        flist = list(facets)
    bad_area = []
    groups = [sorted({int(x) for x in g}) for g in (coplanar or [])]
    in_group = {}
    for gi, g in enumerate(groups):
        for x in g:
            if not 0 <= x < len(flist) or x in in_group:
                raise TetCheckError("coplanar", f"coplanar group {gi}: facet {x} is out of "
                                    "range or in two groups")
            in_group[x] = gi
    inner = {}           # group -> its inner edges
    if groups:
        # an edge used by exactly two facets, both of one group, lies inside the group's
        # merged facet: it need not be a union of mesh edges (11)
        users = {}
        for fi, f in enumerate(flist):
            for r in _facet_rings(f)[0]:
                pr = list(zip(r, r[1:] + r[:1])) if len(r) >= 3 else \
                    ([tuple(r)] if len(r) == 2 else [])
                for a, b in pr:
                    users.setdefault((min(a, b), max(a, b)), []).append(fi)
        inner = {e: in_group[fs[0]] for e, fs in users.items()
                 if len(fs) == 2 and fs[0] != fs[1] and fs[0] in in_group and
                 in_group[fs[0]] == in_group.get(fs[1])}
        del users
    tri = [i for i, f in enumerate(flist) if not isinstance(f, dict) and
           np.asarray(f).ndim == 1 and len(f) == 3 and i not in in_group]
    done = set()
    if len(tri) > 50:
        done = _triangle_facets(V, np.array([flist[i] for i in tri], np.int64),
                                np.array(tri), faces, A, B, C, cen, area, on_boundary,
                                covered, tol, diam)
    # the units checked one by one: a facet not in a group, or a whole group
    units = [[fi] for fi in range(len(flist)) if fi not in done and fi not in in_group]
    units += groups
    for unit in units:
        fi = unit[0] if len(unit) == 1 else f"group {unit[:8]}" + ("..." * (len(unit) > 8))
        members = []
        for x in unit:
            rings = [r for r in _facet_rings(flist[x])[0] if len(r) >= 3]
            if rings:
                members.append([V[r] for r in rings])
        if not members:
            continue
        # the plane: that of the first ring of the first facet (of the group's smallest
        # index), through its first vertex
        Q0 = members[0][0]
        nrm = np.cross(Q0, np.roll(Q0, -1, axis=0)).sum(axis=0)
        nrm = nrm / np.linalg.norm(nrm)
        o = Q0[0]
        k = int(np.argmax(np.abs(nrm)))
        ij = [(k + 1) % 3, (k + 2) % 3]
        allv = np.concatenate([Q for R in members for Q in R])
        ftol = tol
        if len(unit) > 1:
            dev = float(np.abs((allv - o) @ nrm).max())
            gdiam = float(np.linalg.norm(allv.max(axis=0) - allv.min(axis=0)))
            if dev > coplanar_tol * gdiam + 8 * _U * float(np.abs(allv).max()):
                raise TetCheckError("coplanar", f"coplanar group {unit[:8]}: a vertex lies "
                                    f"{dev!r} from the plane of its first facet (more "
                                    f"than coplanar_tol={coplanar_tol:g} x {gdiam!r})",
                                    list(unit))
            ftol = tol + dev
        flo, fhi = allv.min(axis=0) - ftol, allv.max(axis=0) + ftol
        if by_lo is None:
            by_lo = [np.argsort(lo[:, x], kind="stable") for x in range(3)]
            lo_sorted = [lo[by_lo[x], x] for x in range(3)]
        cand = _window(by_lo, lo_sorted, flo, fhi)
        cand = cand[np.all(lo[cand] >= flo, axis=1) & np.all(hi[cand] <= fhi, axis=1)]
        d = np.abs(np.stack([(X[cand] - o) @ nrm for X in (A, B, C)], axis=1))
        cand = cand[np.all(d <= ftol, axis=1)]
        # in the union of the unit's facets (each by the even-odd rule over its rings);
        # area: the sum of the facets' areas, each by the even-odd rule (the rings'
        # areas with alternating signs by depth), projected on the dropped axis k
        c2 = cen[cand][:, ij]
        inside = np.zeros(len(cand), bool)
        fa = 0.0
        for R in members:
            R2 = [Q[:, ij] for Q in R]
            inside |= _inside_even_odd(c2, R2)
            for q, Q in enumerate(R2):
                depth = sum(bool(_inside_even_odd(Q[:1], [R2[j]])[0])
                            for j in range(len(R2)) if j != q)
                fa += (-1) ** depth * abs(_ring_area2(Q))
        if len(unit) > 1 and not inside.all():
            # a centroid on an inner edge (a face across it, symmetric about it) may be
            # in neither facet by rounding: within 1e-9 of the edge's length counts
            gi = in_group[unit[0]]
            out = np.flatnonzero(~inside)
            q = c2[out]
            for (a, b), g in inner.items():
                if g != gi:
                    continue
                pa, pb = V[a][ij], V[b][ij]
                u = pb - pa
                L2 = float(u @ u)
                w = q - pa
                t = (w @ u) / L2
                off = np.abs(u[0] * w[:, 1] - u[1] * w[:, 0])
                inside[out[(t >= 0) & (t <= 1) & (off <= 1e-9 * L2)]] = True
        cand = cand[inside]
        fa *= 1.0 / abs(nrm[k])
        # a facet planar only within the tolerance may carry a flat tetrahedron between
        # two triangulations of it (both in its plane); then its boundary faces alone
        # (or, for an internal facet, all its faces) must have its area
        got = float(area[cand].sum())
        got_b = float(area[cand[on_boundary[cand]]].sum())
        slack = 1e-9 * max(fa, 1e-300) + 1e-12 * diam * diam
        if abs(got - fa) > slack and abs(got_b - fa) > slack:
            bad_area.append((fi, got, fa))
        covered[cand] = True
    if bad_area:
        _fail("facets", "facets not covered by mesh faces of the same area", bad_area,
              lambda x: f"facet {x[0]}: faces {x[1]!r}, facet {x[2]!r}")
    stray = np.flatnonzero(on_boundary & ~covered)
    if stray.size:
        _fail("facets", "boundary faces on no facet", stray,
              lambda i: f"face {faces[i].tolist()}")
    del faces, A, B, C, cen, area, lo, hi, covered, on_boundary, by_lo, lo_sorted
    # (11) edges
    # the sorted unique edges (as np.unique(axis=0) of the sorted rows would give them),
    # through one int64 key min * n + max per tet edge and a 1D unique
    ekey = np.unique(np.concatenate([np.minimum(T[:, i], T[:, j]) * np.int64(n) +
                                     np.maximum(T[:, i], T[:, j])
                                     for i, j in ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3),
                                                  (2, 3))]))
    E = np.stack([ekey // n, ekey % n], axis=1)
    del ekey
    mg = {int(k): int(v) for k, v in (merged or {}).items()}
    allpairs = []
    for f in flist:
        for r in _facet_rings(f)[0]:
            if len(r) < 2:
                continue
            allpairs += list(zip(r, r[1:] + r[:1])) if len(r) >= 3 else [tuple(r)]
    if groups:
        allpairs = [(a, b) for a, b in allpairs if (min(a, b), max(a, b)) not in inner]
    # vectorised path (the same test for all edges at once); the per-edge loop
    # (_edge_loop) checks the edges it does not pass and names the failures
    seen = _chain_edges(P, V, E, np.array(allpairs, np.int64).reshape(-1, 2), mg, tol,
                        diam)
    rest = [(a, b) for a, b in allpairs if (min(a, b), max(a, b)) not in seen]
    bad_edge = _edge_loop(P, V, E, rest, mg, tol)
    if bad_edge:
        _fail("edges", "input edges not a union of mesh edges", bad_edge,
              lambda x: f"edge {x[0]}-{x[1]}: mesh edges {x[2]!r} long, edge {x[3]!r}")
    # (12) volume
    X0 = P[T[:, 0]]
    vol = float(np.einsum("ij,ij->i", np.cross(P[T[:, 1]] - X0, P[T[:, 2]] - X0),
                          P[T[:, 3]] - X0).sum() / 6.0)
    stats["volume"] = vol
    if volume is not None and abs(vol - volume) > 1e-9 * abs(volume):
        raise TetCheckError("volume", f"the tets have volume {vol!r}, the PLC {volume!r}")
    # (13) holes
    if holes is not None and len(holes):
        H = np.asarray(holes, np.float64).reshape(-1, 3)
        for h in H:
            # exactly: the seed in a closed tet (no negative orientation; a seed lies
            # inside its hole, so on a kept tet's face it is in the mesh too)
            inside = np.ones(len(T), bool)
            hq = np.broadcast_to(h, (len(T), 3))
            for k in range(4):
                X = [P[T[:, j]] if j != k else hq for j in range(4)]
                sk, _ = orient3d_sign(*X)
                inside &= sk >= 0
            if inside.any():
                raise TetCheckError("holes", f"hole seed {h.tolist()} lies in a tetrahedron")
    stats["facets"] = len(flist)
    return stats
