"""What makes a triangle bad, and which bad triangles are exempt (the one definition).

Criteria (``badness``), any combination of:

- **angle**: the smallest angle is below e (``s2b`` = sin^2 e; -1 when not asked);
- **aspect**: longest edge / smallest height above R (``aspb``; inf when not asked);
- **area**: twice the area above 2 ``AMAX[t]`` (``max_area``, regional areas, the size
  function); inf when not asked.

A triangle is bad when it fails any criterion it is given.

**Exempt triangles** (cause ``small_input_angle``).  Where two constrained edges meet at a
vertex v of the input PSLG (an input vertex or a vertex made where input segments cross)
and the domain wedge between them, the angle ``w`` at v from one constrained edge to the
next around v, is below the corner threshold theta, every triangle of any mesh with a
corner at v inside that wedge has an angle at v of at most ``w`` < theta: no algorithm can
make it good.  The threshold theta is the smallest corner angle a good triangle can have:

- under the angle criterion, theta = e;
- under the aspect criterion, theta = asin(1 / R): a triangle with an angle phi has
  longest^2 / (2 area) >= 1 / sin(phi) (its two sides at phi are at most the longest edge),
  with equality for the isosceles triangle with apex phi, so a corner below asin(1/R)
  forbids the bound and any larger one allows it;
- with both, the larger of the two.

A triangle that fails the angle or aspect criterion is *exempt* from them, for one of two
causes at a small input angle, or a third under split_segments:

``EXEMPT_INPUT_ANGLE`` (report cause ``"input_angle"``): it has at least one corner below
    theta and every such corner is at a PSLG vertex, inside a wedge narrower than theta.
    No mesh of the domain can make it good.
``EXEMPT_APEX_SHELL`` (report cause ``"apex_shell"``): its shortest edge joins Steiner
    points of two different input segments that share an end vertex (an input vertex or
    a vertex where input segments cross) and make an angle
    below 60 degrees there (Shewchuk's rule for Delaunay refinement near small input
    angles, which Triangle uses; below 60 degrees Ruppert-type refinement is no longer
    guaranteed to terminate, and lepp splits segments there on concentric shells).  Such
    a triangle lies across the wedge near its apex; splitting it only rebuilds it closer
    to the apex, and LEPP insertion then cascades into the apex down to the resolution
    floor.  Measured without this cause: on
    ``tests/regressions/refine_corner_segment_12deg_e30.json`` (a 12 degree wedge,
    min_angle 30) every variant cascaded to 5.8e-11 of the apex and stopped "stalled"
    with 490 to 760 vertices (with it: "done", 19 to 20 vertices); with the cause limited
    to angles below theta, a star of rays at 0, 7, 15, 40, 100, 101.5 and 250 degrees at
    min_angle 25 (a 25 degree wedge, exactly theta) cascaded the same way (799 vertices,
    "stalled"; with the 60 degree rule: "done", 103).  On the fractal coastlines
    (``lepp.examples.synthetic_coastline(8)``, ``(10)``, min_angle 30) this cause exempts 10 and 35
    triangles and saves 11 and 60 vertices.  Another algorithm could grade the wedge
    and fix these triangles, so lepp reports them apart: the ``input_angle`` count is
    exactly the triangles no algorithm can fix.

``EXEMPT_FIXED_SEGMENT`` (report cause ``"fixed_segment"``, only with ``split_segments``
    "interior" or "none", ``Bounds.keep``): segments that take no Steiner point
    (``protected``: the boundary edges of the domain, or every constrained edge).
    Delaunay refinement fixes a bad triangle t by inserting its circumcentre O; t is
    exempt when, walking straight from its centroid G to O (``circumcentre_walk``; G and
    O rounded as ``circumcentre`` says, every test exact), the first constrained or
    boundary edge met is protected (O lies outside the domain or behind a segment that
    may not be split), or no such edge is met and O lies strictly inside the diametral
    circle of a protected edge of the triangle holding O or of its neighbourhood
    (``encroaches_protected``: inserting O would make a sliver against a segment that
    cannot be split; Triangle's -Y rejects such points too).  Another algorithm might
    still improve some of these (with points other than O), so the cause is reported
    apart.  It depends on t's neighbourhood, not on t alone: the driver rebuilds the
    queue when it runs empty (refine2d.KEEP_REFILLS), so that a triangle that lost the
    exemption is targeted.  tri/check.py re-derives it from the output with exact
    rational arithmetic (the walk there: the first of all constrained and boundary edges
    that the segment G-O meets; the diametral test: any protected edge).  Measured at
    30 degrees on benchmarks/devset.py and the coastlines with max_area: every run
    "done", no triangle still bad, the checker passes (docs/compat.md, Y and YY).

Exempt triangles are not targeted and are reported (per triangle and counted by cause);
``complete`` means that no non-exempt triangle fails a criterion.  The area criterion has
no exemption: a triangle in a small wedge can always be split into smaller ones (and
under split_segments one whose circumcentre may not be used gets its centroid).

``APEX[v]`` (set once on the constrained Delaunay triangulation by ``refine.find_apexes``)
is 1 at a PSLG vertex with a wedge below 60 degrees (concentric-shell splits) and 2 where a
wedge is below theta (a small input angle).  Steiner points lie on a segment (wedge 180
degrees) or inside the domain (no wedge), so they are never apexes.  ``VSEG[p]`` is the
input segment (its marker ``C``) that Steiner point p lies on, ``SEGEND[k]`` the end
vertices of the segment with marker k.
"""
import math

from .._jit import njit
from ..predicates import orient2d, incircle
from .mesh import nxt, prv, turn_ccw, turn_cw

SHELL_ANGLE = 60.0  # degrees: input angles below this get concentric shells (and apex_shell)
EXEMPT_NONE = 0
EXEMPT_INPUT_ANGLE = 1
EXEMPT_APEX_SHELL = 2
EXEMPT_FIXED_SEGMENT = 3
EXEMPT_CAUSES = {EXEMPT_INPUT_ANGLE: "input_angle", EXEMPT_APEX_SHELL: "apex_shell",
                 EXEMPT_FIXED_SEGMENT: "fixed_segment"}

# split_segments codes (Bounds.keep): which segments take no Steiner point
KEEP_NONE = 0       # "all": every segment may be split
KEEP_BOUNDARY = 1   # "interior": the edges on the boundary of the domain are kept whole
KEEP_ALL = 2        # "none": every constrained edge is kept whole

# circumcentre_walk outcomes
WALK_INSIDE = 0     # the circumcentre lies strictly inside triangle h // 3
WALK_ON_EDGE = 1    # ... on the free half-edge h
WALK_SPLIT = 2      # the walk meets the splittable constrained half-edge h first
WALK_BLOCKED = 3    # the walk meets the protected half-edge h first
WALK_NONE = -1      # degenerate (no circumcentre, centroid not inside, a vertex on the way)
MAX_WALK = 100000


@njit(refcount=False, inline="always")
def tri_quality(M, t):
    """(sin^2 of the smallest angle, longest^2, twice the area, index of the min corner).

    sin(A) = 2 area / (b c) at the corner A opposite the shortest edge, b and c the two
    edges beside it: no trigonometry.
    """
    P = M.P
    V = M.V
    e = 3 * t
    a = V[e]
    b = V[e + 1]
    c = V[e + 2]
    l0 = (P[b, 0] - P[a, 0]) ** 2 + (P[b, 1] - P[a, 1]) ** 2  # a-b, opposite c
    l1 = (P[c, 0] - P[b, 0]) ** 2 + (P[c, 1] - P[b, 1]) ** 2  # b-c, opposite a
    l2 = (P[a, 0] - P[c, 0]) ** 2 + (P[a, 1] - P[c, 1]) ** 2  # c-a, opposite b
    area2 = (P[b, 0] - P[a, 0]) * (P[c, 1] - P[a, 1]) - (P[b, 1] - P[a, 1]) * (P[c, 0] - P[a, 0])
    if l0 <= l1 and l0 <= l2:
        s2 = area2 * area2 / (l1 * l2)
        corner = 2
    elif l1 <= l2:
        s2 = area2 * area2 / (l0 * l2)
        corner = 0
    else:
        s2 = area2 * area2 / (l0 * l1)
        corner = 1
    lmax = max(l0, max(l1, l2))
    return s2, lmax, area2, corner


@njit(refcount=False, inline="always")
def wedge_vectors(M, t, k):
    """(found, ux, uy, wx, wy): from the vertex v at corner k of t, the vector u to the
    end of the first constrained edge clockwise and w to the first counter-clockwise
    (the walks around v step with mesh.turn_ccw and turn_cw); found False when no
    constrained edge meets v."""
    P, V, TW, C, VE, ALIVE = M
    v = V[3 * t + k]
    start = 3 * t + k
    # counter-clockwise side
    e = start
    while True:
        g = prv(e)  # edge y -> v
        if C[g] != 0 or TW[g] < 0:
            y = V[g]
            break
        e = turn_ccw(TW, e)
        if e == start:
            return False, 0.0, 0.0, 0.0, 0.0  # no constrained edge at v
    e = start
    while True:
        if C[e] != 0 or TW[e] < 0:
            x = V[nxt(e)]
            break
        e = turn_cw(TW, e)
        if e == start:
            return False, 0.0, 0.0, 0.0, 0.0
    return (True, P[x, 0] - P[v, 0], P[x, 1] - P[v, 1], P[y, 0] - P[v, 0],
            P[y, 1] - P[v, 1])


@njit(refcount=False, inline="always")
def vectors_angle(ux, uy, wx, wy):
    """The angle (radians, in (0, 2 pi]) from u counter-clockwise to w."""
    ang = math.atan2(ux * wy - uy * wx, ux * wx + uy * wy)
    if ang <= 0.0:
        ang += 2.0 * math.pi
    return ang


@njit(refcount=False, inline="always")
def angle_at_least(ux, uy, wx, wy, tan_lim):
    """True when vectors_angle(ux, uy, wx, wy) >= lim for sure, lim < pi / 2 and
    tan_lim = tan(lim), without the arctangent: the cross product z = u x w and the dot
    product d as vectors_angle computes them; z < 0 or z == 0 puts the angle at pi or
    beyond (atan2 in [-pi, 0], plus 2 pi; atan2(0, d >= 0) = 0, plus 2 pi), d <= 0 with
    z > 0 at pi / 2 or beyond; with z, d > 0 the angle is atan(z / d), at least lim
    when z > d tan_lim, which is tested with a margin of 1e-9 (relative) that covers
    the roundings of tan, atan2 and the product.  False: compute the angle."""
    z = ux * wy - uy * wx
    d = ux * wx + uy * wy
    if not (z > 0.0):
        return z == z     # not NaN
    if d <= 0.0:
        return True
    return z > d * tan_lim * (1.0 + 1e-9)


@njit(refcount=False)
def wedge_angle(M, t, k):
    """Angle (radians) of the domain wedge at corner k of t between constrained edges
    (2 pi when no constrained edge meets its vertex)."""
    found, ux, uy, wx, wy = wedge_vectors(M, t, k)
    if not found:
        return 2.0 * math.pi
    return vectors_angle(ux, uy, wx, wy)


@njit(refcount=False)
def exempt_shape(M, K, t, ex_rad):
    """Triangle t has a corner below ex_rad, and every such corner is at a PSLG vertex
    inside a wedge narrower than ex_rad (the module's definition)."""
    P = M.P
    V = M.V
    APEX = K.APEX
    if APEX[V[3 * t]] != 2 and APEX[V[3 * t + 1]] != 2 and APEX[V[3 * t + 2]] != 2:
        return False     # no corner at a small input angle: the loop below says False
    nsmall = 0
    sb = math.sin(ex_rad) ** 2
    for k in range(3):
        o = V[3 * t + k]
        u = V[3 * t + (k + 1) % 3]
        w = V[3 * t + (k + 2) % 3]
        ux = P[u, 0] - P[o, 0]
        uy = P[u, 1] - P[o, 1]
        wx = P[w, 0] - P[o, 0]
        wy = P[w, 1] - P[o, 1]
        dot = ux * wx + uy * wy
        cr = ux * wy - uy * wx
        if dot > 0.0 and cr * cr < sb * (ux * ux + uy * uy) * (wx * wx + wy * wy):
            nsmall += 1
            if APEX[o] != 2 or wedge_angle(M, t, k) >= ex_rad:
                return False
    return nsmall > 0


@njit(refcount=False)
def shortest_edge_across_apex(M, K, t):
    """The shortest edge of t joins Steiner points of two different input segments that
    share an end vertex (an apex, APEX != 0) and make an angle below SHELL_ANGLE there."""
    P = M.P
    V = M.V
    APEX = K.APEX
    VSEG = K.VSEG
    SEGEND = K.SEGEND
    e = 3 * t
    # two corners on different input segments, or False whichever edge is shortest
    g0 = VSEG[V[e]]
    g1 = VSEG[V[e + 1]]
    g2 = VSEG[V[e + 2]]
    if not ((g0 > 0 and g1 > 0 and g0 != g1) or (g1 > 0 and g2 > 0 and g1 != g2) or
            (g2 > 0 and g0 > 0 and g2 != g0)):
        return False
    best = 0
    bl = math.inf
    for k in range(3):
        u = V[e + k]
        w = V[e + (k + 1) % 3]
        d = (P[w, 0] - P[u, 0]) ** 2 + (P[w, 1] - P[u, 1]) ** 2
        if d < bl:
            bl = d
            best = k
    su = VSEG[V[e + best]]
    sw = VSEG[V[e + (best + 1) % 3]]
    if su <= 0 or sw <= 0 or su == sw:
        return False
    for i in range(2):
        a = SEGEND[su, i]
        if APEX[a] == 0:
            continue
        if a == SEGEND[sw, 0]:
            bw = SEGEND[sw, 1]
        elif a == SEGEND[sw, 1]:
            bw = SEGEND[sw, 0]
        else:
            continue
        bu = SEGEND[su, 1 - i]
        ux = P[bu, 0] - P[a, 0]
        uy = P[bu, 1] - P[a, 1]
        wx = P[bw, 0] - P[a, 0]
        wy = P[bw, 1] - P[a, 1]
        cr = ux * wy - uy * wx
        # below 60 degrees: dot > 0 and cross^2 < (3/4) |u|^2 |w|^2
        if ux * wx + uy * wy > 0.0 and cr * cr < 0.75 * (ux * ux + uy * uy) * (wx * wx + wy * wy):
            return True
    return False


@njit(refcount=False, inline="always")
def protected(M, e, keep):
    """Half-edge e lies on a segment that takes no Steiner point (split_segments):
    keep KEEP_BOUNDARY protects the boundary of the domain (edges with a triangle on one
    side only: refinement never changes which edges those are, as it never splits them),
    KEEP_ALL every constrained edge as well."""
    if keep == KEEP_NONE:
        return False
    if M.TW[e] < 0:
        return True
    return keep == KEEP_ALL and M.C[e] != 0


@njit(refcount=False, inline="always")
def circumcentre(P, a, b, c):
    """(ox, oy, gx, gy, ok): the circumcentre O and the centroid G of the counter-
    clockwise triangle (a, b, c), rounded exactly as tri/check.py rounds them: a is the
    corner with the smallest vertex index, O = a + ((cy b2 - by c2) / d, (bx c2 - cx b2)
    / d) with (bx, by) = b - a, (cx, cy) = c - a, b2 = |b - a|^2, c2 = |c - a|^2,
    d = 2 (bx cy - by cx); G = ((a + b) + c) / 3.  ok False when d <= 0."""
    ax = P[a, 0]
    ay = P[a, 1]
    bx = P[b, 0] - ax
    by = P[b, 1] - ay
    cx = P[c, 0] - ax
    cy = P[c, 1] - ay
    den = 2.0 * (bx * cy - by * cx)
    gx = (ax + P[b, 0] + P[c, 0]) / 3.0
    gy = (ay + P[b, 1] + P[c, 1]) / 3.0
    if not (den > 0.0):
        return 0.0, 0.0, gx, gy, False
    b2 = bx * bx + by * by
    c2 = cx * cx + cy * cy
    ox = ax + (cy * b2 - by * c2) / den
    oy = ay + (bx * c2 - cx * b2) / den
    return ox, oy, gx, gy, True


@njit(refcount=False)
def circumcentre_walk(M, t, keep):
    """Walk from the centroid G of triangle t straight to its circumcentre O (both as
    ``circumcentre`` rounds them) and say what the walk meets first: (code, h, ox, oy)
    with code WALK_INSIDE (O strictly inside triangle h // 3), WALK_ON_EDGE (O on the
    free half-edge h), WALK_SPLIT (the first constrained or boundary edge met, h, may be
    split), WALK_BLOCKED (it is protected: ``protected(M, h, keep)``) or WALK_NONE
    (degenerate: no circumcentre, G not strictly inside t, the walk passes through a
    vertex -- which a constrained Delaunay mesh rules out: such a vertex would see t's
    interior from inside its circumcircle -- or does not end).  Every test is exact
    (orient2d) on the rounded G and O."""
    P = M.P
    V = M.V
    TW = M.TW
    C = M.C
    k0 = 0
    for k in range(1, 3):
        if V[3 * t + k] < V[3 * t + k0]:
            k0 = k
    a = V[3 * t + k0]
    b = V[3 * t + (k0 + 1) % 3]
    c = V[3 * t + (k0 + 2) % 3]
    ox, oy, gx, gy, ok = circumcentre(P, a, b, c)
    if not ok:
        return WALK_NONE, -1, ox, oy
    for k in range(3):
        x = V[3 * t + k]
        y = V[3 * t + (k + 1) % 3]
        if not (orient2d(P[x, 0], P[x, 1], P[y, 0], P[y, 1], gx, gy) > 0.0):
            return WALK_NONE, -1, ox, oy
    u = t
    entry = -1
    for step in range(MAX_WALK):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for k in range(3):
            x = V[3 * u + k]
            y = V[3 * u + (k + 1) % 3]
            s = orient2d(P[x, 0], P[x, 1], P[y, 0], P[y, 1], ox, oy)
            if k == 0:
                s0 = s
            elif k == 1:
                s1 = s
            else:
                s2 = s
        if s0 >= 0.0 and s1 >= 0.0 and s2 >= 0.0:
            nz = (s0 == 0.0) + (s1 == 0.0) + (s2 == 0.0)
            if nz == 0:
                return WALK_INSIDE, 3 * u, ox, oy
            if nz > 1:
                return WALK_NONE, -1, ox, oy   # O on a vertex
            h = 3 * u + (0 if s0 == 0.0 else (1 if s1 == 0.0 else 2))
            if C[h] != 0 or TW[h] < 0:
                return (WALK_BLOCKED if protected(M, h, keep) else WALK_SPLIT), h, ox, oy
            return WALK_ON_EDGE, h, ox, oy
        out = -1
        for k in range(3):
            h = 3 * u + k
            if h == entry:
                continue
            s = s0 if k == 0 else (s1 if k == 1 else s2)
            if not (s < 0.0):
                continue
            x = V[h]
            y = V[nxt(h)]
            o1 = orient2d(gx, gy, ox, oy, P[x, 0], P[x, 1])
            o2 = orient2d(gx, gy, ox, oy, P[y, 0], P[y, 1])
            if o1 == 0.0 or o2 == 0.0:
                return WALK_NONE, -1, ox, oy   # through a vertex
            if (o1 > 0.0) != (o2 > 0.0):
                out = h
                break
        if out < 0:
            return WALK_NONE, -1, ox, oy
        if C[out] != 0 or TW[out] < 0:
            return (WALK_BLOCKED if protected(M, out, keep) else WALK_SPLIT), out, ox, oy
        entry = TW[out]
        u = entry // 3
    return WALK_NONE, -1, ox, oy


@njit(refcount=False)
def _enc_in(M, w, gx, gy, best, bl, keep, want_protected):
    """Update (best, bl) with the constrained edges of triangle w encroached by (gx, gy):
    the splittable ones, or with want_protected the protected ones (which take no Steiner
    point: criteria.protected)."""
    P = M.P
    V = M.V
    TW = M.TW
    C = M.C
    for k in range(3):
        g = 3 * w + k
        if C[g] == 0 and TW[g] >= 0:
            continue
        if protected(M, g, keep) != want_protected:
            continue
        x = V[g]
        y = V[nxt(g)]
        dot = (P[x, 0] - gx) * (P[y, 0] - gx) + (P[x, 1] - gy) * (P[y, 1] - gy)
        if dot < 0.0:
            lg = (P[y, 0] - P[x, 0]) ** 2 + (P[y, 1] - P[x, 1]) ** 2
            if lg > bl:
                bl = lg
                best = g
    return best, bl


@njit(refcount=False)
def _in_cavity(P, V, w, gx, gy):
    a = V[3 * w]
    b = V[3 * w + 1]
    c = V[3 * w + 2]
    return incircle(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1], gx, gy) > 0.0


@njit(refcount=False)
def encroached_near(M, u, gx, gy, keep, want_protected):
    """The longest constrained edge encroached by (gx, gy) (its diametral circle holds
    the point strictly) among the edges of triangle u, of its neighbours, and of the
    triangles of the point's Delaunay cavity up to CAVITY_DEPTH free edges away from u;
    -1 if none.  Protected edges (split_segments) are not candidates; with
    want_protected only they are."""
    P = M.P
    V = M.V
    TW = M.TW
    C = M.C
    best, bl = _enc_in(M, u, gx, gy, -1, -1.0, keep, want_protected)
    for k1 in range(3):
        h1 = TW[3 * u + k1]
        if h1 < 0:
            continue
        w1 = h1 // 3
        best, bl = _enc_in(M, w1, gx, gy, best, bl, keep, want_protected)
        if C[h1] != 0 or not _in_cavity(P, V, w1, gx, gy):
            continue
        for k2 in range(1, 3):
            h2 = TW[3 * w1 + (h1 % 3 + k2) % 3]
            if h2 < 0:
                continue
            w2 = h2 // 3
            best, bl = _enc_in(M, w2, gx, gy, best, bl, keep, want_protected)
            if C[h2] != 0 or not _in_cavity(P, V, w2, gx, gy):
                continue
            for k3 in range(1, 3):
                h3 = TW[3 * w2 + (h2 % 3 + k3) % 3]
                if h3 >= 0 and C[h3] == 0 and _in_cavity(P, V, h3 // 3, gx, gy):
                    best, bl = _enc_in(M, h3 // 3, gx, gy, best, bl, keep, want_protected)
    return best


@njit(refcount=False)
def encroaches_protected(M, h, on_edge, gx, gy, keep):
    """(gx, gy), in triangle h // 3 (or on its free half-edge h when on_edge), lies
    strictly inside the diametral circle of a protected edge near it (encroached_near's
    neighbourhood, from both sides of h when on_edge): Triangle's -Y rejects such a
    point, as its insertion would make a sliver against a segment it may not split."""
    if encroached_near(M, h // 3, gx, gy, keep, True) >= 0:
        return True
    if on_edge and M.TW[h] >= 0:
        return encroached_near(M, M.TW[h] // 3, gx, gy, keep, True) >= 0
    return False


@njit(refcount=False)
def fixed_by_segment(M, t, keep):
    """The fixed_segment exemption of a bad triangle t (module docstring): the walk from
    its centroid to its circumcentre O meets a protected edge first, or reaches O and O
    encroaches a protected edge near it (encroaches_protected)."""
    code, h, ox, oy = circumcentre_walk(M, t, keep)
    if code == WALK_BLOCKED:
        return True
    if code == WALK_INSIDE or code == WALK_ON_EDGE:
        return encroaches_protected(M, h, code == WALK_ON_EDGE, ox, oy, keep)
    return False


@njit(refcount=False, inline="always")
def maybe_bad(M, K, t, B):
    """False when badness(M, K, t, B) says for sure that t is not bad: the criteria's
    tests with badness's own arithmetic (tri_quality, the aspect ratio as lmax /
    area2, the area against AMAX), before any exemption (which only turns bad into
    not bad).  Inlined where most triangles tested are good (the queue steps, the
    closing scan, the cleanup's check), so that badness, a large function called with
    every array of the mesh, runs only for the few that may be bad."""
    s2, lmax, area2, corner = tri_quality(M, t)
    return maybe_bad_q(K, t, B, s2, lmax, area2)


@njit(refcount=False, inline="always")
def maybe_bad_q(K, t, B, s2, lmax, area2):
    """maybe_bad from t's tri_quality values (s2, lmax, area2) already computed."""
    return s2 < B.s2b or lmax / area2 > B.aspb or 0.5 * area2 > K.AMAX[t]


@njit(refcount=False)
def badness(M, K, t, B):
    """(bad, key, exempt cause: an EXEMPT_* code) of triangle t of mesh M (marks K, the
    criteria B: tri/state.py).  key: smaller is worse (ordered variant): sin^2 of
    the smallest angle under the angle criterion alone, 1 / aspect under the aspect
    criterion alone, the smaller of the two ratios to their bounds under both; shape
    targets come before area-only targets (key >= 2, largest area first)."""
    s2b, aspb, ex_rad, keep = B
    s2, lmax, area2, corner = tri_quality(M, t)
    # aspect ratio = longest edge / smallest height = lmax / (area2 / sqrt(lmax))
    asp = lmax / area2
    qbad = s2 < s2b or asp > aspb
    if s2b < 0.0:
        key = 1.0 / asp
    elif aspb == math.inf:
        key = s2
    else:
        key = min(s2 / s2b, aspb / asp)
    exempt = EXEMPT_NONE
    if qbad and ex_rad > 0.0:
        if exempt_shape(M, K, t, ex_rad):
            exempt = EXEMPT_INPUT_ANGLE
        elif shortest_edge_across_apex(M, K, t):
            exempt = EXEMPT_APEX_SHELL
        elif keep != KEEP_NONE and fixed_by_segment(M, t, keep):
            exempt = EXEMPT_FIXED_SEGMENT
        if exempt != EXEMPT_NONE:
            qbad = False
    abad = 0.5 * area2 > K.AMAX[t]
    if abad and not qbad:
        key = 2.0 + 1.0 / (0.5 * area2)  # after every quality target, largest first
    return qbad or abad, key, exempt
