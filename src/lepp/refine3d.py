"""The 3D LEPP-Delaunay improvement driver (the paper's section 9, DESIGN.md 2b).

One entry, :func:`improve_tets`, takes a conforming Delaunay tetrahedralization (the
full Delaunay tetrahedralization of its points, a per-tetrahedron inside mark, the
boundary subfaces with facet ids and markers) and improves it by the
3D-Backward-LE-Delaunay-Improvement: while a bad tetrahedron t remains, the midpoint of
the greatest terminal edge of 3D-LEPP(t) is Delaunay-inserted until t is gone.  Boundary
treatment (tet/improve.py): a midpoint on the boundary splits the subsegment or the
subfaces around it; a point that encroaches a subsegment splits it at its midpoint, one
that encroaches a subface splits it at its circumcentre (or at the midpoint of its
longest edge when the circumcentre is not inside it; ``subface_point``); the surface
mesh stays conforming.  Optional sliver removal afterwards (tet/optimize.py).

The Python driver owns the capacities and the queue; the kernels (tet/lepp.py,
tet/improve.py, tet/optimize.py) work in place and return codes.
"""
import sys
import time

import numpy as np

from ._codes import OK, FULL, NEED_WORK, PAUSE, BUDGET, ENCROACHED
from .errors import InputError
from .predicates import orient3d
from .tetmesh import TetMesh
from .tet.mesh import (INF, FIRST, OUT, CT_SIZE, CT_SLOTS, CT_NEED, TetState, new_work, grow,
                       grow_tets, grow_work)
from .tet.delaunay import compact
from .tet import improve as K
from .tet import queue as Q

Q_EDGES = np.array([0.05, 0.1, 0.2])            # trace classes of q (paper figure 13)
D_EDGES = np.array([10.0, 20.0])                # trace classes of the smallest dihedral
FLOOR = 1e-12     # resolution floor / the points' diameter (resolution_floor)
MIN_EXTENT = 1e-45   # mesh3d.MIN_EXTENT (the exact predicates' range; layers: no import)


def _faces_of(T4):
    """Faces of tetrahedra (m, 4): (4m, 3) vertex triples, face k opposite vertex k."""
    return T4[:, OUT].reshape(-1, 3)


def _keys(F, n):
    S = np.sort(F, axis=1).astype(np.int64)
    return (S[:, 0] * n + S[:, 1]) * n + S[:, 2]


class Engine3:
    """The improvement state: TetState (with the infinite vertex), work arrays, boundary
    marks, capacities."""

    def __init__(self, X, tets, inside, subfaces, facet_of, cavity_cap=256):
        X = np.ascontiguousarray(X, np.float64)
        tets = np.asarray(tets, np.int64)
        n = len(X)
        nv = n + FIRST
        # the hull faces of the given tetrahedra close with infinite tetrahedra
        Fv = _faces_of(tets) + FIRST
        key = _keys(Fv, nv)
        order = np.argsort(key, kind="stable")
        ks = key[order]
        dup = np.zeros(len(ks), bool)
        dup[1:] |= ks[1:] == ks[:-1]
        dup[:-1] |= ks[1:] == ks[:-1]
        hull = np.sort(order[~dup])
        H = Fv[hull]                       # outward, counter-clockwise
        inf_t = np.column_stack([H, np.full(len(H), INF, np.int64)])
        T4 = np.concatenate([tets + FIRST, inf_t])
        m = len(T4)
        cap = int(2 * m + 64)
        T = np.full(4 * cap, -1, np.int32)
        T[: 4 * m] = T4.ravel()
        F = _faces_of(T4)
        key = _keys(F, nv)
        order = np.argsort(key, kind="stable")
        ks = key[order]
        if len(ks) % 2 or np.any(ks[0::2] != ks[1::2]):
            raise InputError("the tetrahedra do not form a closed manifold mesh "
                             "(a face in one or more than two tetrahedra)")
        NB = np.full(4 * cap, -1, np.int32)
        NB[order[0::2]] = order[1::2]
        NB[order[1::2]] = order[0::2]
        ALIVE = np.zeros(cap, np.uint8)
        ALIVE[:m] = 1
        vcap = int(2 * nv + 64)
        P = np.zeros((vcap, 3))
        P[FIRST:nv] = X
        VT = np.full(vcap, -1, np.int32)
        VT[T4.ravel()] = np.repeat(np.arange(m, dtype=np.int32), 4)
        ID = np.full(vcap, -1, np.int32)
        ID[FIRST:nv] = np.arange(n)
        self.S = TetState(P=P, T=T, NB=NB, VT=VT, ALIVE=ALIVE,
                          DUP=np.full(vcap, -1, np.int32), ID=ID)
        self.W = new_work(cap, cavity_cap, 10)
        self.CT = np.zeros(CT_SIZE, np.int64)
        self.CT[CT_SLOTS] = m
        self.B = K.new_boundary(cap, cavity_cap)
        # IN: 0 outside, else 1 + the tetrahedron's volume class (improve_tets); a new
        # tetrahedron copies IN from the cavity tetrahedron it replaces, so the class
        # follows the region (cavities cross no subface but those they split)
        self.B.IN[: len(tets)] = np.asarray(inside, np.uint8)
        # subfaces: both sides
        sk = _keys(np.asarray(subfaces, np.int64) + FIRST, nv)
        so = np.argsort(sk)
        pos = np.searchsorted(sk[so], key)
        pos = np.minimum(pos, len(sk) - 1)
        hit = sk[so][pos] == key
        FM = np.zeros(4 * m, np.int32)
        FM[hit] = np.asarray(facet_of, np.int32)[so][pos[hit]] + 1
        if np.count_nonzero(hit) != 2 * len(sk):
            raise InputError("a subface is not a face of the tetrahedralization")
        self.B.FM[: 4 * m] = FM
        self.nv = nv
        self.n_input = n
        self.grown = 0

    # ------------------------------------------------------------------ capacity
    def _grow_tets(self, need):
        self.S, self.W, new = grow_tets(self.S, self.W, need)
        B = self.B
        self.B = B._replace(IN=grow(B.IN, new, 0), FM=grow(B.FM, 4 * new, 0),
                            VIS=grow(B.VIS, new, 0))
        self.grown += 1

    def _grow_work(self):
        self.W, cav = grow_work(self.W, self.CT)
        B = self.B
        self.B = B._replace(OWN=grow(B.OWN, cav, 0), BM=grow(B.BM, cav, 0),
                            NEWT=grow(B.NEWT, cav, 0), RX=grow(B.RX, 24 * cav, 0))
        self.grown += 1

    def grow_vertices(self):
        S = self.S
        new = 2 * len(S.P)
        self.S = S._replace(P=grow(S.P, new, 0.0), VT=grow(S.VT, new, -1),
                            DUP=grow(S.DUP, new, -1), ID=grow(S.ID, new, -1))
        self.grown += 1

    def tet_verts(self, t):
        b = 4 * t
        return tuple(int(x) for x in self.S.T[b:b + 4])

    # ------------------------------------------------------------------ output
    def result(self, tet_faces=False):
        """(points, tets, neighbors, faces, face facet ids) with input numbering first:
        vertex v is point v - FIRST; only the inside tetrahedra.  With tet_faces, also
        (t, 4) int32: the facet id of each face of each tetrahedron (-1: none)."""
        S, B = self.S, self.B
        ns = int(self.CT[CT_SLOTS])
        keep = (S.ALIVE[:ns] == 1) & (B.IN[:ns] != 0)
        vmap = np.arange(len(S.P), dtype=np.int32) - FIRST
        tets, nbr = compact(S.T, S.NB, keep.view(np.uint8), ns, vmap)
        del vmap
        # boundary faces of the inside set and faces of internal facets (once, from the
        # tetrahedron of the smaller index), with their facet marks
        slots = np.flatnonzero(keep)
        del keep
        FF = B.FM[: 4 * ns].reshape(-1, 4)[slots]
        del slots
        FF -= 1
        own = np.arange(len(tets), dtype=np.int32)[:, None]
        ti, k = np.nonzero((nbr < 0) | ((FF >= 0) & (nbr > own)))
        del own
        faces = tets[ti[:, None], OUT[k]]
        fmark = FF[ti, k]
        points = S.P[FIRST:self.nv].copy()
        if tet_faces:
            return points, tets, nbr, faces, fmark, FF
        return points, tets, nbr, faces, fmark


def hull_facets(X, tets):
    """The hull faces of a point set's tetrahedralization (outward) and a facet id per
    face: maximal edge-connected sets of exactly coplanar hull faces (exact orient3d)."""
    tets = np.asarray(tets, np.int64)
    F = _faces_of(tets)
    key = _keys(F, len(X))
    u, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    H = F[cnt[inv] == 1]
    # the two faces at each hull edge (the hull is a closed surface), the vertex of the
    # second one off the edge, and whether it lies in the plane of the first (exact;
    # a float determinant far from zero settles most non-coplanar pairs)
    m = len(H)
    e0 = H.reshape(-1)
    e1 = H[:, [1, 2, 0]].reshape(-1)
    opp = H[:, [2, 0, 1]].reshape(-1)
    ek = np.minimum(e0, e1) * len(X) + np.maximum(e0, e1)
    order = np.argsort(ek, kind="stable")
    es = ek[order]
    first = np.flatnonzero((es[:-1] == es[1:]) &
                           np.r_[True, es[1:-1] != es[:-2]] &
                           np.r_[es[2:] != es[1:-1], True])
    f = order[first] // 3
    g = order[first + 1] // 3
    w = opp[order[first + 1]]
    A, B, C, D = X[H[f, 0]], X[H[f, 1]], X[H[f, 2]], X[w]
    ad, bd, cd = A - D, B - D, C - D
    det = np.einsum("ij,ij->i", ad, np.cross(bd, cd))
    perm = np.einsum("ij,ij->i", np.abs(ad), np.abs(bd)[:, [1, 2, 0]] * np.abs(cd)[:, [2, 0, 1]] +
                     np.abs(bd)[:, [2, 0, 1]] * np.abs(cd)[:, [1, 2, 0]])
    maybe = np.flatnonzero(np.abs(det) <= 1e-12 * perm)
    cop = np.zeros(len(f), bool)
    Xl = X.tolist()
    for i, (a, b, c), d in zip(maybe.tolist(), H[f[maybe]].tolist(), w[maybe].tolist()):
        cop[i] = orient3d(*Xl[a], *Xl[b], *Xl[c], *Xl[d]) == 0.0
    f, g = f[cop], g[cop]
    # connected components: hook the larger root onto the smaller, then jump pointers
    lab = np.arange(m)
    while True:
        lf, lg = lab[f], lab[g]
        diff = lf != lg
        if not diff.any():
            break
        lo = np.minimum(lf[diff], lg[diff])
        np.minimum.at(lab, lf[diff], lo)
        np.minimum.at(lab, lg[diff], lo)
        while True:
            nl = lab[lab]
            if np.array_equal(nl, lab):
                break
            lab = nl
    _, fid = np.unique(lab, return_inverse=True)
    return H, fid.astype(np.int64)


def _domain_volume(X, tets, inside):
    p = X[tets]
    v = np.einsum("ij,ij->i", p[:, 1] - p[:, 0],
                  np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0])) / 6.0
    return float(np.abs(v[np.asarray(inside, bool)]).sum())


def improve_tets(points, tets, inside=None, subfaces=None, subface_facets=None,
                 facet_markers=None, *, min_quality=None, min_dihedral=None,
                 max_radius_edge=None, max_volume=None, size=None, max_vertices=None,
                 variant="ordered", optimize=True, trace=False, subface_point="circumcenter",
                 max_per_target=64, optimize_options=None, tet_max_volume=None,
                 keep_surface=False, small_angles=None, progress=False, _cavity_cap=256):
    """Improve a conforming Delaunay tetrahedralization by 3D LEPP-Delaunay insertion.

    points          float64 (n, 3): the vertices (input first; kept first, in order)
    tets            int (t, 4), positive volume: the *whole* Delaunay tetrahedralization
                    of the points (its union is their convex hull)
    inside          bool (t,): the tetrahedra of the domain (default: all)
    subfaces        int (s, 3): the boundary triangles that must stay mesh faces (facet
                    triangles, internal facets included); default: the hull faces
    subface_facets  int (s,): the input facet of each subface (subfaces of one facet are
                    split together; an edge between facets is a subsegment); default:
                    the hull faces grouped into exactly coplanar connected sets
    facet_markers   int (number of facets,): the marker of each facet (default 1)

    Criteria (a tetrahedron is bad if any holds; None: off): min_quality (q = 6 sqrt(2)
    V / L_max^3 below it), min_dihedral (degrees), max_radius_edge, max_volume, size
    (callable (m, 3) centroids -> (m,) longest-edge bound), tet_max_volume (float (t,):
    a volume bound per given tetrahedron, NaN or <= 0: none; the regions' bounds of
    TetGen's region list: a tetrahedron's bound is the smaller of it and max_volume, and
    a new tetrahedron inherits the bound of the cavity tetrahedron it is built in, i.e.
    of its region, since cavities cross no subface but those they split; sliver removal
    then keeps every volume below the smallest of the bounds).  max_vertices: the budget
    (total vertices; default with criteria: 64 per input point plus twice the domain
    volume over max_volume, so that an input whose angles forbid the criteria ends).
    variant "ordered" (worst q first, a heap) or "non-ordered" (a
    queue).  optimize: sliver removal afterwards (tet/optimize.py; the improvement's
    result is then no longer Delaunay).  trace: history of both phases.

    subface_point: "circumcenter" (an encroached subface is split at its circumcentre
    when that lies strictly inside it, else at the midpoint of its longest edge) or
    "midpoint" (always the latter).  max_per_target: insertions per target before it is
    given up (counted in report["exempt"]).  keep_surface: improve the interior only: no
    point on a subface or subsegment; a target whose point lies on the surface, or
    would remove or encroach a subface or subsegment, is given up (the kernel's
    ENCROACHED), not split.  small_angles: the input's small angles
    (small_input_angles, below); with min_dihedral, a bad tetrahedron whose smallest
    dihedral angle is below it at an edge touching an input edge of a dihedral angle
    below it is exempt (not a target; report["exempt"]["input_angle_tets"]).  Facet
    angles exempt nothing (``_input_exempt`` says why); about a corner of a small facet
    angle on a nearly flat surface, bad tetrahedra within their volume bound are no
    targets (``_protected``: the small-angle cascade), but still count as bad.
    progress: a one-line progress bar on stderr
    (tqdm when installed): vertices and queued targets while improving, then the sliver
    removal passes; it does not change the mesh.  _cavity_cap: the initial cavity
    capacity of the work arrays (for the tests: the mesh does not depend on it).

    Returns a TetMesh of the inside tetrahedra (points: all the points, input first,
    then the added ones; faces: the boundary of the domain and the faces of internal
    facets, with face_markers from the facets and their facet ids in
    report["face_facets"]; report["tet_face_facets"] int32 (t, 4): the facet id of
    each face of each tetrahedron, -1 on none), ``complete`` (no bad tetrahedron left but exempt ones) and
    ``report``: inserted (and by kind: interior, facet, segment points), encroachments
    (redirected insertions), targets, exempt {"given_up": targets given up after
    max_per_target insertions or with no insertion possible (they stay bad: not
    complete), "surface_keep": targets given up because keep_surface forbids the point
    they need, "surface_keep_tets": those still there at the end (exempt: not counted in
    still_bad), "input_angle_tets": bad ones small_angles exempts}, given_up_why (the
    give-ups by the kernel's last answer: "tries" max_per_target insertions used up,
    "failed" no insertion possible (a refused cavity, redirections exhausted),
    "resolution" the edge or subface to split is below the resolution floor (see
    resolution_floor; report["resolution_floor"] counts such refusals), "stalled",
    "budget"; a target split later by the volume fallback stays counted here),
    protected {"corners": protected corners, "skipped": bad tetrahedra not taken as
    targets there, each time one was queued}, budget_hit, unforced / failed
    insertions, refused (the refused first attempts of insertions, {kind: {reason:
    count}}: _refusals), still_bad, min_dihedral {"all", "not_exempt"}: the smallest
    dihedral angle of the result, overall and among the tetrahedra small_angles does
    not exempt (_smallest_dihedrals), the quality after
    the improvement and, with optimize, before and after sliver removal.  With trace:
    arrays vertices, tetrahedra, q_min, min_dihedral, max_dihedral, q_classes and
    dihedral_classes (counts per class, edges Q_EDGES and D_EDGES), phase.

    For boundary recovery's result: pass its points, the whole tetrahedralization,
    its inside mark, its facet subfaces with their facet ids and the facet markers;
    the subsegments follow from the facet ids (an edge where subfaces of different
    facets meet).  Raises InputError when the tetrahedra do not form a closed manifold
    mesh or a subface is not one of their faces.
    """
    t0 = time.perf_counter()
    X = np.ascontiguousarray(np.asarray(points, np.float64))
    tets = np.asarray(tets, np.int64)
    if variant not in ("ordered", "non-ordered"):
        raise InputError(f"variant must be 'ordered' or 'non-ordered', got {variant!r}")
    if subface_point not in ("circumcenter", "midpoint"):
        raise InputError("subface_point must be 'circumcenter' or 'midpoint'")
    if inside is None:
        inside = np.ones(len(tets), bool)
    if subfaces is None:
        subfaces, subface_facets = hull_facets(X, tets)
    elif subface_facets is None:
        subface_facets = np.arange(len(subfaces))
    subface_facets = np.asarray(subface_facets, np.int64)
    n_facets = int(subface_facets.max()) + 1 if len(subface_facets) else 0
    if facet_markers is None:
        facet_markers = np.ones(n_facets, np.int32)
    facet_markers = np.asarray(facet_markers, np.int32)
    labels, vbounds = _volume_classes(inside, tet_max_volume, max_volume, len(tets))
    eng = Engine3(X, tets, labels, subfaces, subface_facets, cavity_cap=_cavity_cap)
    crit = dict(min_q=float(min_quality or 0.0), min_dih=float(min_dihedral or 0.0),
                max_rho=float(max_radius_edge or 0.0), max_vol=float(vbounds[1]))
    pos = vbounds[vbounds > 0]
    if len(vbounds) > 2 and len(pos):
        crit["max_vol"] = float(pos.min())   # for sliver removal; the scan goes by class
    any_crit = any(v > 0 for v in crit.values()) or size is not None
    budget = int(max_vertices) if max_vertices is not None else None
    if budget is None and any_crit:
        # where the input forbids the criteria (input dihedral or facet angles below
        # them) the refinement would go on for ever near the sharp feature: a default
        # budget of 64 vertices per input point (plus room for the volume bound)
        budget = 64 * len(X) + int(min(2 ** 30, 2 * _domain_volume(X, tets, inside) /
                                       crit["max_vol"])) if crit["max_vol"] > 0 else 64 * len(X)
    imp = _Improver(eng, crit, size, variant, budget, subface_point, max_per_target, trace)
    imp.floor2 = resolution_floor(X) ** 2
    imp.keep_surface = bool(keep_surface)
    if len(vbounds) > 2:
        imp.vbounds = vbounds
    imp.set_input_angles(small_angles)
    own_bar = progress is True
    imp.bar = Progress3() if own_bar else (progress or None)
    if any_crit:
        imp.run()
    t1 = time.perf_counter()
    report = {"n_input": len(X), "variant": variant, "subface_point": subface_point,
              "time_improve": t1 - t0}
    imp.counts(report)
    before = imp.scan()
    opt_report = None
    t2 = time.perf_counter()
    if optimize and any_crit:
        from .tet import optimize as O
        oo = dict(qfloor=crit["min_q"], vmax=crit["max_vol"], boundary=not keep_surface,
                  max_vertices=budget)
        if crit["min_dih"] > 0:
            oo["target"] = max(18.0, crit["min_dih"])
        oo.update(optimize_options or {})
        opt_report = O.optimize(eng, imp, before=before, **oo)
        if keep_surface:
            # smoothing raises the smallest angle of a star, and next to tetrahedra the
            # kept surface exempts that may leave others bad: improve those again
            n_bad, n_keep, _ = imp.count_bad()
            if n_bad > n_keep:
                imp.run()
                imp.counts(report)
                opt_report["improved_again"] = n_bad - n_keep
        # the sliver removal's new vertices (inside the domain) count as interior points
        report["inserted"] += opt_report["inserted"]
        report["interior_points"] += opt_report["inserted"]
    if own_bar:
        imp.bar.close()
    report["time_optimize"] = time.perf_counter() - t2
    n_bad, n_keep, n_input = imp.count_bad()
    report["min_dihedral"] = _smallest_dihedrals(imp)
    # the queue and the work arrays are no longer needed: freed before the result is
    # built, and the rest of the engine after it
    imp.heap = None
    del eng.W
    pts, T, nbr, faces, fmark, tff = eng.result(tet_faces=True)
    del eng.S, eng.B
    report["time_total"] = time.perf_counter() - t0
    report["after_improvement"] = before
    if opt_report is not None:
        report["optimize"] = opt_report
    still_bad = n_bad - n_keep
    report["still_bad"] = still_bad
    report["given_up_why"] = dict(imp.give_up_codes)
    report["protected"] = {"corners": 0 if imp.protect is None else len(imp.protect[0]),
                           "skipped": imp.n_protected}
    report["exempt"] = {"given_up": imp.exempt, "surface_keep": len(imp.forbidden),
                        "surface_keep_tets": n_keep, "input_angle_tets": n_input}
    complete = still_bad == 0
    fm = facet_markers[np.clip(fmark, 0, max(n_facets - 1, 0))] if n_facets else \
        np.ones(len(faces), np.int32)
    report["face_facets"] = np.asarray(fmark, np.int32)
    report["tet_face_facets"] = tff
    return TetMesh(points=pts, tets=T, neighbors=nbr, faces=faces,
                   face_markers=np.asarray(fm, np.int32), complete=complete,
                   report=report, trace=imp.trace_arrays() if trace else None)


def _smallest_dihedrals(imp):
    """report["min_dihedral"] of the final mesh (degrees): {"all": the smallest
    dihedral angle of the inside tetrahedra, "not_exempt": the smallest of those the
    input does not exempt (_Improver._input_exempt: with min_dihedral, below it at an
    edge touching an input edge of a dihedral angle below it; report["exempt"]
    ["input_angle_tets"] counts them)}.  The two differ only where such tetrahedra
    hold the smallest angle (bumpy_sphere's input dihedral angles down to 8.5 degrees);
    a ranking by "all" alone mixes what the input forbids with what the mesher left.
    NaN for no tetrahedra (not_exempt: also when every one is exempt)."""
    eng = imp.eng
    ns = int(eng.CT[CT_SLOTS])
    out = np.zeros(4 + len(Q_EDGES) + 1 + len(D_EDGES) + 1)
    K.scan_quality(eng.S.P, eng.S.T, eng.B.IN, eng.S.ALIVE, ns, Q_EDGES, D_EDGES, out)
    smallest = float(out[1]) if out[3] > 0 else float("nan")
    res = {"all": smallest, "not_exempt": smallest}
    d = imp.crit["min_dih"]
    if imp.exempt_geom is None or d <= 0 or not out[3] > 0:
        return res
    slots = np.flatnonzero((eng.S.ALIVE[:ns] == 1) & (eng.B.IN[:ns] != 0)).astype(np.int32)
    key = np.zeros(len(slots))
    K.badness(eng.S.P, eng.S.T, eng.B.IN, slots, len(slots), 0.0, d, 0.0, 0.0, key)
    low = slots[key >= 0]
    ex = low[imp._input_exempt(low)] if len(low) else low
    if len(ex):
        alive = eng.S.ALIVE.copy()
        alive[ex] = 0
        K.scan_quality(eng.S.P, eng.S.T, eng.B.IN, alive, ns, Q_EDGES, D_EDGES, out)
        res["not_exempt"] = float(out[1]) if out[3] > 0 else float("nan")
    return res


def resolution_floor(X):
    """The shortest edge the improvement splits: FLOOR (1e-12) times the diameter of
    the points' bounding box, at least MIN_EXTENT (1e-45, the exact predicates' range,
    mesh3d).  A target whose split needs a shorter edge (or subface) is given up
    (report["given_up_why"]["resolution"]) and stays bad, so ``complete`` is False.

    Why 1e-12: boundary edges are also not split below 1e-6 of their coordinates
    (tet/improve.py _too_short: rounding would put the midpoint visibly off the edge),
    a rule that never binds at the origin: there the cascade towards a small input
    angle went on below the predicates' range (tests/test_tet_floor.py fan_cube(30),
    30 sectors of 3 degrees at the origin, no volume bound, main 615dcf8: 25,068
    vertices within 1e-9 of the diameter of the corner, the closest 1.7e-52 away,
    smallest dihedral 0.00; with the floor: 6,545, 9.1e-13 (sliver removal's moves
    honour the floor too, tet/optimize.py, bsmooth.py, flip.insert_star), 6.62).  1e-12 of the diameter is what the relative
    rule allows at 1e-6 of the diameter from the origin, so on boundary edges the
    floor binds only within about 1e-6 of the diameter from the origin, and on
    interior edges (which had no floor) only in such a cascade; elsewhere the mesh is
    the same (benchmarks/bench_tet_targets.py: lblock, cavity, tunnel, spheroid62,
    torus_2400 unchanged).  It is well above the predicates' range (a new point is at
    least half the floor from the ends of the edge it splits) and below the PLC
    checker's tolerance (1e-9 of the diameter, tet/check.py), whose handling of such
    clusters test_tet_corner_cascade tests.  The 2D engine's floor is 2^-36 (1.5e-11)
    of the extent (mesh2d, tri/refine.py)."""
    X = np.asarray(X, np.float64)
    diam = float(np.sqrt(((X.max(axis=0) - X.min(axis=0)) ** 2).sum())) if len(X) else 0.0
    return max(FLOOR * diam, MIN_EXTENT)


def _in_balls(X, C, grids):
    """bool (b,): the tetrahedra X float64 (b, 4, 3) whose four vertices all lie
    strictly inside one ball (centres C (k, 3), grids = _corner_grids(C, rad)).  Per
    grid, the candidate balls of each tetrahedron are those listed in the cell of its
    vertex 0; each (tetrahedron, candidate) pair is tested with the expressions of a
    loop over the balls, ((X - C[c]) ** 2).sum(axis=2) < rad[c] ** 2 for all four
    vertices, so the result is that loop's, bit for bit."""
    inside = np.zeros(len(X), bool)
    x0 = X[:, 0]
    R2 = grids[0][5] if grids else None
    for g, lo, dims, keys, ids, _ in grids:
        k = _cell_keys(x0, g, lo, dims)
        a = np.searchsorted(keys, k, "left")
        n = np.searchsorted(keys, k, "right") - a
        m = int(n.sum())
        if not m:
            continue
        si = np.repeat(np.arange(len(X)), n)
        ci = ids[np.repeat(a - np.cumsum(n) + n, n) + np.arange(m)]
        hit = (((X[si] - C[ci][:, None]) ** 2).sum(axis=2) < R2[ci][:, None]).all(axis=1)
        inside[si[hit]] = True
    return inside


def _cell_keys(X, g, lo, dims):
    """int64 (m,): the key of the grid cell of each point of X (m, 3) (cell size g,
    origin lo (3,), dims (3,) cells per axis; points beyond the grid fall into the
    cells just outside it, index -1 or dims, which hold no corner)."""
    c = np.clip(np.floor((X - lo) / g), -1.0, dims.astype(np.float64)).astype(np.int64)
    return _key(c, dims)


def _key(c, dims):
    """int64 (m,): the key of the cells c int64 (m, 3), each index in [-1, dims]."""
    c = c + 1
    return c[:, 0] + (dims[0] + 2) * (c[:, 1] + (dims[1] + 2) * c[:, 2])


def _corner_grids(C, rad):
    """The index of _Improver._protected over the corner balls (centres C (k, 3),
    radii rad (k,)): the corners in classes of radii within a factor of 4, per class a
    uniform grid of cells at least as large as its balls (at most 2^20 cells per
    axis), each corner listed in every cell its ball's bounding box, padded for
    rounding, meets (at most 27).  A point strictly inside a ball (squared distance
    below the squared radius, in floating point; then no coordinate difference
    exceeds the radius, since rounding is monotone) lies in one of its cells, since
    the cell index (floor((x - lo) / g), rounded) is monotone in x.  Returns a tuple
    of (cell size, origin (3,), cells per axis int64 (3,), sorted cell keys, corner
    ids, the squared radii of all corners).  The squared radius is rad[c] ** 2 of the
    numpy scalar (libm's pow, which for about 0.1% of values differs in the last bit
    from the array's rad * rad), as the loop over the corners had it."""
    C = np.asarray(C, np.float64)
    rad = np.asarray(rad, np.float64)
    R2 = np.array([rad[c] ** 2 for c in range(len(rad))], np.float64)
    out = []
    cls = np.ceil(np.log2(rad) / 2.0)
    for c in np.unique(cls).tolist():
        sel = np.flatnonzero(cls == c)
        r = rad[sel][:, None] * (1.0 + 1e-9) + 1e-12 * np.abs(C[sel])    # (m, 3)
        lo = (C[sel] - r).min(axis=0)
        ext = float(((C[sel] + r).max(axis=0) - lo).max())
        g = max(float(r.max()), ext * 2.0 ** -20)
        dims = np.floor(((C[sel] + r).max(axis=0) - lo) / g).astype(np.int64) + 1
        a = np.floor((C[sel] - r - lo) / g).astype(np.int64)
        b = np.floor((C[sel] + r - lo) / g).astype(np.int64)
        span = int((b - a).max()) + 1                   # <= 3: the ball fits a cell
        keys, ids = [], []
        for d in np.ndindex(span, span, span):
            cell = a + np.array(d)
            ok = (cell <= b).all(axis=1)
            keys.append(_key(cell[ok], dims))
            ids.append(sel[ok])
        keys = np.concatenate(keys)
        ids = np.concatenate(ids)
        o = np.argsort(keys, kind="stable")
        out.append((g, lo, dims, keys[o], ids[o], R2))
    return tuple(out)


def _volume_classes(inside, tet_max_volume, max_volume, t):
    """(IN labels uint8 (t,), bound per label float64): label 0 outside, 1 + k the
    tetrahedra of volume class k, bound[1 + k] its volume bound (0: none), bound[0] = 0."""
    g = float(max_volume) if max_volume is not None and max_volume > 0 else np.inf
    ins = np.asarray(inside, bool)
    if tet_max_volume is None:
        return ins.astype(np.uint8), np.array([0.0, g if np.isfinite(g) else 0.0])
    b = np.asarray(tet_max_volume, np.float64).reshape(-1)
    if len(b) != t:
        raise InputError(f"tet_max_volume has {len(b)} values for {t} tetrahedra")
    b = np.where(np.isfinite(b) & (b > 0), b, np.inf)
    b = np.minimum(b, g)
    vals, cls = np.unique(b[ins], return_inverse=True)
    if len(vals) > 254:
        raise InputError(f"{len(vals)} different volume bounds: at most 254")
    labels = np.zeros(t, np.uint8)
    labels[ins] = 1 + cls
    bounds = np.concatenate([[0.0], np.where(np.isfinite(vals), vals, 0.0)])
    return labels, bounds


class Progress3:
    """One progress line on stderr for the 3D engine: tqdm when installed, else a plain
    line rewritten in place (as the 2D engine's, refine2d._progress_bar).  show(phase,
    vertices, tets, queued) at most every 0.1 s within a phase (force: now); close() ends
    the line."""

    def __init__(self, stream=None):
        self.stream = sys.stderr if stream is None else stream
        try:
            from tqdm import tqdm
        except ImportError:
            tqdm = None
        self.tq = None if tqdm is None else tqdm(unit=" vertices", desc="lepp 3D",
                                                  leave=False, file=self.stream)
        self.n = 0
        self.last = -1.0
        self.phase = None
        self.shown = False

    def show(self, phase, vertices=None, tets=None, queued=None, force=False):
        now = time.perf_counter()
        if not force and phase == self.phase and now - self.last < 0.1:
            return
        self.last = now
        self.phase = phase
        self.shown = True
        if self.tq is not None:
            self.tq.set_description(f"lepp 3D {phase}", refresh=False)
            if vertices is not None:
                self.tq.update(vertices - self.n)
                self.n = vertices
            post = {k: v for k, v in (("tetrahedra", tets), ("queued", queued))
                    if v is not None}
            self.tq.set_postfix(post)
            return
        parts = [f"{vertices} vertices"] if vertices is not None else []
        if tets is not None:
            parts.append(f"{tets} tetrahedra")
        if queued is not None:
            parts.append(f"{queued} queued")
        self.stream.write(f"\rlepp 3D {phase}: " + ", ".join(parts) + " " * 8)
        self.stream.flush()

    def close(self):
        if self.tq is not None:
            self.tq.close()
        elif self.shown:
            self.stream.write("\n")
            self.stream.flush()


REFUSAL_KINDS = ("interior", "facet_midpoint", "facet_circumcentre", "segment")
REFUSAL_REASONS = ("failed", "required_reached", "unused", "required_c2_not_star",
                   "c2_removal_reached_required", "disconnected", "vertex_swallowed",
                   "pinched_edge", "no_fixed_point", "flat_new_tet", "duplicate", "other")


def _refusals(st):
    """The refused first attempts of boundary and interior insertions (improve.py
    _count_refusal) as {kind: {reason: count}}, nonzero counts only.  Reasons 1..8 are
    exact_cavity's DEGENERATE causes (B.ENC[7]): 1 a tetrahedron or C2 subface that
    had to go was required, 2 (unused), 3 a required C2 subface not star-shaped from
    p, 4 a removal for star-shape reached a required one, 5 the cavity came apart
    around a required tetrahedron, 6 a vertex swallowed and not removable, 7 a pinched
    edge, 8 no fixed point."""
    out = {}
    b = K.REFUSAL_BASE
    for j, kind in enumerate(REFUSAL_KINDS):
        row = {REFUSAL_REASONS[r]: int(st[b + 12 * j + r]) for r in range(12)
               if st[b + 12 * j + r]}
        if row:
            out[kind] = row
    return out


class _Improver:
    """The queue of bad tetrahedra and the Backward-LE-Delaunay loop."""

    def __init__(self, eng, crit, size, variant, budget, subface_point, max_per_target,
                 trace):
        self.eng = eng
        # each tilted facet's own 2D frame, fixed for the run (improve.facet_frames)
        eng.B = eng.B._replace(FR=K.facet_frames(eng.S.P, eng.S.T, eng.B.FM,
                                                 int(eng.CT[CT_SLOTS])))
        self.crit = crit
        self.size = size
        self.ordered = variant == "ordered"
        self.budget = budget
        self.midpoint_faces = subface_point == "midpoint"
        self.max_per_target = int(max_per_target)
        self.tracing = bool(trace)
        self.inserted = 0
        self.targets = 0
        self.exempt = 0
        self.budget_hit = False
        self.stamp = 0
        self.heap = Q.new_heap(1 << 16)     # tet/queue.py: (key, seq) order, lazy deletion
        self.trace = []
        self.key = np.zeros(1024)
        self.given_up = set()
        self.give_up_codes = {"tries": 0, "failed": 0, "stalled": 0, "budget": 0,
                             "resolution": 0}   # why, per target
        self.floor2 = 0.0                    # the resolution floor, squared (improve_tets)
        self.forbidden = set()               # given up: surface="keep" forbids the split
        self.keep_surface = False
        self.stats = np.zeros(K.REFUSAL_BASE + 48, np.int64)   # kernel counters, see report below
        self.vbounds = None                  # volume bound per IN label (regions)
        self.exempt_geom = None              # small input angles (set_input_angles)
        self.n_input_exempt = 0
        self.protect = None                  # (corner points, radii): small facet angles
        self.protect_grid = ()               # their index (_corner_grids)
        self.n_protected = 0
        self.bar = None                      # a Progress3, or None

    def set_input_angles(self, small):
        """The small input angles (small_input_angles): the input edges of a dihedral
        angle below min_dihedral exempt the bad tetrahedra at them (_input_exempt;
        facet angles exempt nothing); the corners of a facet angle below min_dihedral
        between two flat input edges (each edge's facets within FLAT_TURN degrees of
        coplanar; the corner on no input edge of a small dihedral angle) are protected
        (_protected), with a volume bound only.  The corner's other facets may turn: a
        CAD part's box corner has three orthogonal faces, and the 2D cascade happens in
        the fan of thin coplanar triangles on one of them (stl_block_hole at vol/3000:
        still bad 8,544 -> 983, smallest dihedral 1.14 -> 1.51, no point within 0.01 of
        a box corner instead of 9,698; bumpy_sphere 5.04 -> 6.53).  Without
        small["sector_corners"] (older data): all facets at the corner flat."""
        d = self.crit["min_dih"]
        if small is None or d <= 0:
            return
        if "sector_corners" in small:
            # a sector between two flat input edges (each edge's facets within FLAT_TURN
            # of coplanar), whatever the other facets at the corner
            cor = np.asarray(small["sector_corners"], np.int64)
            sel = np.asarray(small["sector_angles"], np.float64) < d
            sel &= np.asarray(small["sector_turn"], np.float64) < FLAT_TURN
            seg_len = np.asarray(small["sector_segment"], np.float64)
        else:
            cor = np.asarray(small["corners"], np.int64)
            sel = np.asarray(small["corner_angles"], np.float64) < d
            sel &= np.asarray(small["corner_turn"], np.float64) < FLAT_TURN
            seg_len = np.asarray(small["corner_segment"], np.float64)
        # corners on an input edge of a small dihedral angle: that rule's (below)
        sharp = [v for a, b, x in small["dihedral"] if x < d for v in (a, b)]
        sel &= ~np.isin(cor, np.asarray(sharp, np.int64))
        vb = self.crit["max_vol"] if self.vbounds is None else \
            float(np.max(self.vbounds, initial=0.0))
        if PROTECT > 0 and sel.any() and vb > 0:
            cv, inv = np.unique(cor[sel], return_inverse=True)
            rad = np.full(len(cv), np.inf)
            np.minimum.at(rad, inv, seg_len[sel])
            # at most the edge of a regular tetrahedron of the volume bound
            h = (6.0 * np.sqrt(2.0) * vb) ** (1.0 / 3.0)
            self.protect = (self.eng.S.P[cv + FIRST].copy(), PROTECT * np.minimum(rad, h))
            self.protect_grid = _corner_grids(*self.protect)
        seg = np.asarray(small["segment_points"], np.float64).reshape(-1, 2, 3)
        seg = seg[np.asarray(small["segment_angles"], np.float64) < d]
        if not len(seg):
            return
        AB = seg[:, 1] - seg[:, 0]
        self.exempt_geom = (seg[:, 0].copy(), AB, (AB ** 2).sum(axis=1))

    def counts(self, report):
        """The insertion counters into report."""
        st = self.stats
        report.update(inserted=self.inserted, interior_points=int(st[0]),
                      facet_points=int(st[1]), segment_points=int(st[2]),
                      encroachments=int(st[4]), targets=self.targets,
                      budget_hit=self.budget_hit, unforced_insertions=int(st[3]),
                      failed_insertions=int(st[5]), redirections_exhausted=int(st[6]),
                      volume_fallbacks=int(st[7]), resolution_floor=int(st[8]),
                      refused=_refusals(st))

    # ------------------------------------------------------------------ criteria
    def _bad(self, slots, targets=True):
        """The badness key of each slot (-1: good or exempt); targets=False: the
        protected corners (_protected) do not hide bad tetrahedra (the final count)."""
        eng = self.eng
        n = len(slots)
        if len(self.key) < n:
            self.key = np.zeros(2 * n)
        slots = np.ascontiguousarray(slots, np.int32)
        c = self.crit
        if self.vbounds is None:
            K.badness(eng.S.P, eng.S.T, eng.B.IN, slots, n, c["min_q"], c["min_dih"],
                      c["max_rho"], c["max_vol"], self.key)
            key = self.key[:n].copy()
        else:
            # one kernel call per volume class (IN label) among the slots
            key = np.full(n, -1.0)
            lab = eng.B.IN[slots]
            for v in np.unique(lab[lab != 0]).tolist():
                idx = np.flatnonzero(lab == v)
                sub = np.ascontiguousarray(slots[idx])
                K.badness(eng.S.P, eng.S.T, eng.B.IN, sub, len(sub), c["min_q"],
                          c["min_dih"], c["max_rho"], float(self.vbounds[v]), self.key)
                key[idx] = self.key[:len(sub)]
        if self.size is not None:
            ins = eng.B.IN[slots] != 0
            idx = np.flatnonzero(ins & (key < 0))
            if len(idx):
                V = eng.S.T.reshape(-1, 4)[slots[idx]]
                pts = eng.S.P[V]
                L = np.linalg.norm(pts[:, [0, 0, 0, 1, 1, 2]] - pts[:, [1, 2, 3, 2, 3, 3]],
                                   axis=2).max(axis=1)
                h = np.asarray(self.size(pts.mean(axis=1)), np.float64).reshape(-1)
                big = L > h
                if big.any():
                    from .quality import tet_q
                    key[idx[big]] = tet_q(eng.S.P, V[big])
        if self.exempt_geom is not None:
            idx = np.flatnonzero(key >= 0)
            if len(idx):
                ex = idx[self._input_exempt(slots[idx])]
                key[ex] = -1.0
                self.n_input_exempt = len(ex)
            else:
                self.n_input_exempt = 0
        if self.protect is not None and targets:
            idx = np.flatnonzero(key >= 0)
            if len(idx):
                ex = idx[self._protected(slots[idx])]
                key[ex] = -1.0
                self.n_protected += len(ex)
        return key

    def _protected(self, slots):
        """Of the bad slots: those not to be targets because they lie within the ball
        about a protected corner (set_input_angles: a facet angle below min_dihedral
        between two input edges whose facets are within FLAT_TURN degrees of
        coplanar) -- all four
        vertices within PROTECT times the shorter of the corner's shortest input segment
        and the edge of a regular tetrahedron of the volume bound -- and are within
        their volume bound.  At such a corner the surface about it is nearly a plane
        and the 2D small-angle cascade happens: a split of one input edge encroaches
        the next one's subsegment, whose split encroaches the first's nearer the corner
        (main: spheroid_2400, whose pole fans have 40 corners of 9 degrees and whose
        first rings have thin quads, spent 57,000 of its 92,000 vertices within 10
        degrees of its poles, points down to 3e-7 from them, and hit its budget).  Not
        an exemption: sliver removal still works on them, and one still bad at the end
        counts (still_bad).  Measured: spheroid_2400 complete at 18.00 degrees with
        74,425 vertices; PROTECT 0.5 or 1.0, only the poles, or every corner whatever
        its facets (bumpy_sphere 7.08 -> 5.87) were worse."""
        C, rad = self.protect
        eng = self.eng
        V = eng.S.T.reshape(-1, 4)[slots]
        inside = _in_balls(eng.S.P[V], C, self.protect_grid)
        if inside.any():
            c = self.crit
            bound = (np.full(len(slots), c["max_vol"]) if self.vbounds is None
                     else self.vbounds[eng.B.IN[slots]])
            i = np.flatnonzero(inside & (bound > 0))
            if len(i):
                from .quality import tet_volumes
                big = tet_volumes(eng.S.P, V[i]) > bound[i]
                inside[i[big]] = False
        return inside

    def _input_exempt(self, slots):
        """Of the bad slots: those the input forbids to be good (exempt, not targets):
        the smallest dihedral angle below min_dihedral, at an edge with an endpoint on
        an input edge whose dihedral angle is below min_dihedral (the 3D counterpart of
        the 2D input_angle rule: a tetrahedron with that input edge as an edge has a
        dihedral angle there of at most the domain's).

        A small facet angle exempts nothing: it does not force a small dihedral angle.
        At a corner v, the dihedral angles of a tetrahedron at its edges through v are
        the angles of the spherical triangle it cuts from the unit sphere around v, and
        the domain's dihedral angles at the input edges through v are the angles of the
        spherical polygon the domain cuts; a facet angle at v is a side of that polygon.
        A short side with angles at its ends of at least min_dihedral (else the input
        edge rule above applies) carries a small spherical triangle with all its angles
        near 60 degrees: a needle tetrahedron along the corner, whose dihedral angles at
        its far edges are near 90.  Measured: a triangular pyramid with 5-degree apex
        corners between ridges (dihedral angles above 60) meets 15 to 25 degrees with
        nothing exempt (tests/test_tet_exempt.py)."""
        from .quality import dihedral_angles, _TE
        A, AB, L2 = self.exempt_geom
        P = self.eng.S.P
        V = self.eng.S.T.reshape(-1, 4)[slots].astype(np.int64)
        D = dihedral_angles(P, V)
        e = np.argmin(D, axis=1)
        low = D[np.arange(len(V)), e] < self.crit["min_dih"]
        ends = np.stack([V[np.arange(len(V)), _TE[e, 0]], V[np.arange(len(V)), _TE[e, 1]]], 1)
        hit = np.zeros(len(V), bool)
        if len(A):
            X = P[ends.reshape(-1)]                          # (2b, 3)
            R = X[:, None, :] - A[None]                      # (2b, k, 3)
            t = np.einsum("ijk,jk->ij", R, AB)
            c2 = (np.cross(R, AB[None]) ** 2).sum(axis=2)
            on = (c2 <= 1e-18 * L2 * L2) & (t >= -1e-9 * L2) & (t <= L2 * (1 + 1e-9))
            hit |= on.any(axis=1).reshape(-1, 2).any(axis=1)
        return low & hit

    def push(self, slots):
        slots = np.ascontiguousarray(slots, np.int32)
        if self.size is None and self.vbounds is None and self.exempt_geom is None and \
                self.protect is None:
            # badness and push in one kernel call
            if len(self.key) < len(slots):
                self.key = np.zeros(2 * len(slots))
            c = self.crit
            while Q.push_bad_tets(self.heap, self.eng.S.P, self.eng.S.T, self.eng.B.IN,
                                  slots, len(slots), c["min_q"], c["min_dih"], c["max_rho"],
                                  c["max_vol"], self.key, self.ordered) == FULL:
                self.heap = Q.grow_heap(self.heap, int(self.heap.HN[0]) + len(slots))
            return
        key = self._bad(slots)
        while Q.push_bad(self.heap, self.eng.S.T, slots, key, len(slots),
                         self.ordered) == FULL:
            self.heap = Q.grow_heap(self.heap, int(self.heap.HN[0]) + len(slots))

    def alive(self, s, verts):
        S = self.eng.S
        return S.ALIVE[s] == 1 and tuple(S.T[4 * s:4 * s + 4].tolist()) == verts

    def count_bad(self):
        """(bad tetrahedra but those the input forbids to be good, of them those exempt
        because surface="keep" forbids their target, bad ones the input exempts)."""
        eng = self.eng
        ns = int(eng.CT[CT_SLOTS])
        slots = np.flatnonzero((eng.S.ALIVE[:ns] == 1) & (eng.B.IN[:ns] != 0))
        bad = slots[self._bad(slots, targets=False) >= 0]
        n_input = self.n_input_exempt if self.exempt_geom is not None else 0
        if not self.forbidden:
            return len(bad), 0, n_input
        V = eng.S.T.reshape(-1, 4)[bad].tolist()
        ex = sum(1 for v in V if tuple(v) in self.forbidden)
        return len(bad), ex, n_input

    # ------------------------------------------------------------------ trace
    def scan(self):
        eng = self.eng
        out = np.zeros(4 + len(Q_EDGES) + 1 + len(D_EDGES) + 1)
        K.scan_quality(eng.S.P, eng.S.T, eng.B.IN, eng.S.ALIVE, int(eng.CT[CT_SLOTS]),
                       Q_EDGES, D_EDGES, out)
        nq = len(Q_EDGES) + 1
        return {"vertices": eng.nv - FIRST, "tetrahedra": int(out[3]), "q_min": out[0],
                "min_dihedral": out[1], "max_dihedral": out[2],
                "q_classes": out[4:4 + nq].astype(int).tolist(),
                "dihedral_classes": out[4 + nq:].astype(int).tolist()}

    def record(self, phase):
        if self.bar is not None:
            self.bar.show(phase, self.eng.nv - FIRST,
                          queued=int(self.heap.HN[0]) if phase == "improve" else None)
        if self.tracing:
            s = self.scan()
            s["phase"] = phase
            self.trace.append(s)

    def trace_arrays(self):
        if not self.trace:
            return {}
        keys = ["vertices", "tetrahedra", "q_min", "min_dihedral", "max_dihedral"]
        out = {k: np.array([r[k] for r in self.trace]) for k in keys}
        out["q_classes"] = np.array([r["q_classes"] for r in self.trace])
        out["dihedral_classes"] = np.array([r["dihedral_classes"] for r in self.trace])
        out["phase"] = np.array([r["phase"] for r in self.trace])
        out["q_class_edges"] = Q_EDGES.copy()
        out["dihedral_class_edges"] = D_EDGES.copy()
        return out

    # ------------------------------------------------------------------ the loop
    def _split_inside(self, s, verts, max_v):
        """A given-up target over its volume bound: split once at a point inside it by
        K.insert_inside (which never removes a subface; refused when a new tetrahedron
        would have a dihedral angle below min_dihedral); True if it was."""
        eng = self.eng
        c = self.crit
        bound = c["max_vol"] if self.vbounds is None else float(self.vbounds[eng.B.IN[s]])
        if not bound > 0 or eng.nv >= max_v or K.tet_measures(eng.S.P, *verts)[4] <= bound:
            return False
        while True:
            if eng.nv >= len(eng.S.P):
                eng.grow_vertices()
            eng.S.ID[eng.nv] = eng.nv - 1
            code = K.insert_inside(eng.S, eng.W, eng.CT, eng.B, eng.nv, s, 32, c["min_dih"])
            if code == FULL:
                eng._grow_tets(int(eng.CT[CT_NEED]))
            elif code == NEED_WORK:
                eng._grow_work()
            else:
                break
        if code != OK:
            return False
        self.push(eng.B.NEWT[:int(eng.CT[CT_NEED])].copy())
        eng.nv += 1
        self.inserted += 1
        self.stats[7] += 1
        return True

    def run(self):
        eng = self.eng
        ns = int(eng.CT[CT_SLOTS])
        self.push(np.flatnonzero((eng.S.ALIVE[:ns] == 1) & (eng.B.IN[:ns] != 0)))
        self.record("improve")
        OUTT = np.zeros(1 << 16, np.int32)
        STATS = self.stats
        max_v = FIRST + self.budget if self.budget is not None else 2 ** 31 - 2
        mid = (1 if self.midpoint_faces else 0) | (2 if self.keep_surface else 0)
        every = 1
        last = 0
        V = np.zeros(4, np.int32)
        later = []      # given-up targets: split at their centroid if over the volume bound
        while True:
            while self.heap.HN[0] > 0:
                if eng.nv >= max_v:
                    self.budget_hit = True
                    break
                s = int(Q.pop_alive(self.heap, eng.S.T, eng.S.ALIVE, V))
                if s < 0:
                    break
                verts = tuple(V.tolist())
                if self.given_up and verts in self.given_up:
                    continue
                self.targets += 1
                if self.bar is not None and not self.targets & 255:
                    self.bar.show("improve", eng.nv - FIRST, queued=int(self.heap.HN[0]))
                left = self.max_per_target
                floor_hits = int(STATS[8])
                while True:
                    if self.stamp > 2 ** 31 - 2 ** 20:
                        eng.B.VIS[:] = 0
                        self.stamp = 0
                    if len(OUTT) < 4 * len(eng.W.CAV) + 1024:
                        # improve_target pauses while OUTT might not hold one more
                        # insertion's tetrahedra (2 len(CAV)): with a cavity capacity of
                        # 32768 or more a fixed 65536 would pause before every insertion
                        # and the loop would spin without progress
                        OUTT = np.zeros(4 * len(eng.W.CAV) + 1024, np.int32)
                    OUTT[0] = 0
                    code, nv, used, stamp = K.improve_target(
                        eng.S, eng.W, eng.CT, eng.B, s, verts[0], verts[1], verts[2], verts[3],
                        eng.nv, max_v, left, self.stamp, mid, OUTT, STATS, self.floor2)
                    self.inserted += nv - eng.nv
                    eng.nv = nv
                    self.stamp = stamp
                    left -= used
                    n = int(OUTT[0])
                    if n:
                        self.push(OUTT[1:1 + n])
                    if self.tracing and self.inserted - last >= every:
                        last = self.inserted
                        self.record("improve")
                        every = max(1, int(eng.CT[CT_SLOTS]) // 4000)
                    if code == FULL:
                        if eng.nv >= len(eng.S.P):
                            eng.grow_vertices()
                        else:
                            eng._grow_tets(int(eng.CT[CT_NEED]))
                        continue
                    if code == NEED_WORK:
                        eng._grow_work()
                        continue
                    if code == PAUSE and left > 0:
                        if used == 0 and n == 0:
                            # no progress possible (cannot happen with OUTT sized above):
                            # give the target up rather than spin
                            code = -1
                            break
                        continue
                    if code == BUDGET:
                        self.budget_hit = True
                    break
                if self.alive(s, verts):
                    if code != BUDGET and code != ENCROACHED:
                        later.append((s, verts))
                    self.given_up.add(verts)
                    if code == ENCROACHED:      # surface="keep" forbids what it needs
                        self.forbidden.add(verts)
                    else:
                        self.exempt += 1
                        why = ("tries" if code == PAUSE else "stalled" if code == -1
                               else "budget" if code == BUDGET
                               else "resolution" if STATS[8] > floor_hits else "failed")
                        self.give_up_codes[why] += 1
            # the queue is empty (or the budget hit): the given-up targets over their
            # volume bound are split once each at a point inside, and the loop goes on
            split = 0
            for s, verts in later:
                if not self.budget_hit and self.alive(s, verts) and \
                        self._split_inside(s, verts, max_v):
                    self.given_up.discard(verts)
                    self.exempt -= 1
                    split += 1
            later = []
            if not split:
                break
        self.record("improve")


# --------------------------------------------------------------------------- small input angles
SMALL_ANGLE = 60.0   # input dihedral and facet angles below this are reported
PROTECT = 1.5        # radius of a protected corner / its shortest input segment
FLAT_TURN = 30.0     # degrees: a protected corner's facets are this close to coplanar


def _turn(e, r0, d):
    """Angles in [0, 2 pi) of the directions d (m, 3) about the unit axes e (m, 3),
    counted from the unit vectors r0 (m, 3) perpendicular to e."""
    d = d - np.einsum("ij,ij->i", d, e)[:, None] * e
    th = np.arctan2(np.einsum("ij,ij->i", d, np.cross(e, r0)), np.einsum("ij,ij->i", d, r0))
    return np.where(th < 0, th + 2 * np.pi, th)


def _frames(e, d0):
    """Unit axes and a unit reference direction perpendicular to each."""
    e = e / np.linalg.norm(e, axis=1)[:, None]
    r = d0 - np.einsum("ij,ij->i", d0, e)[:, None] * e
    return e, r / np.linalg.norm(r, axis=1)[:, None]


def _sectors(g_ray, th_ray, g_item, th_item, w_item):
    """Rays (group, angle) cut the full turn of each group into sectors; items (group,
    angle, weight) fall into one each (every item's group has a ray).  Returns, one row
    per ray in (group, angle) order -- the sector from that ray to the next one --, the
    group, the sum of the items' weights and their number."""
    o = np.lexsort((th_ray, g_ray))
    g = g_ray[o]
    j = np.searchsorted(g * 8.0 + th_ray[o], g_item * 8.0 + th_item, side="right") - 1
    start = np.searchsorted(g, g_item, side="left")
    end = np.searchsorted(g, g_item, side="right")
    wrap = j < start
    j[wrap] = end[wrap] - 1
    return (g, np.bincount(j, weights=w_item, minlength=len(g)),
            np.bincount(j, minlength=len(g)))


def _small_dihedrals(P, T, FF, n):
    """Input edges where the domain's dihedral angle between adjacent facets is below
    SMALL_ANGLE, from a conforming mesh: inside tetrahedra T (m, 4) with their face
    facets FF (m, 4) (-1: none), points P, n PLC vertices.  Around each subsegment (an
    edge of subfaces of two or more facets) the subfaces cut the full turn into sectors;
    the dihedral angles of the tetrahedra in a sector add up to the domain's angle there.
    Returns [(a, b, degrees)] with (a, b) PLC vertices: the pieces of one input edge
    are joined at their Steiner points (an input edge has one angle along it)."""
    from .quality import dihedral_angles, tet_q, _TE, _TO
    rows, ks = np.nonzero(FF >= 0)
    if not len(rows):
        return []
    tri = T[rows[:, None], OUT[ks]]
    fac = FF[rows, ks]
    ea = tri.reshape(-1)
    eb = tri[:, [1, 2, 0]].reshape(-1)
    ec = tri[:, [2, 0, 1]].reshape(-1)
    ef = np.repeat(fac, 3)
    N = np.int64(len(P))
    key = np.minimum(ea, eb) * N + np.maximum(ea, eb)
    uk, inv = np.unique(key, return_inverse=True)
    pairs = np.unique(np.stack([inv, ef], 1), axis=0)
    sub = np.bincount(pairs[:, 0], minlength=len(uk)) >= 2
    if not sub.any():
        return []
    gid = np.full(len(uk), -1)
    gid[sub] = np.arange(int(sub.sum()))
    usub = uk[sub]
    lo, hi = usub // N, usub % N
    g_ray = gid[inv]
    m = g_ray >= 0
    g_ray, opp = g_ray[m], ec[m]
    first = np.unique(g_ray, return_index=True)[1]
    E, R0 = _frames(P[hi] - P[lo], P[opp[first]] - P[lo])
    th_ray = _turn(E[g_ray], R0[g_ray], P[opp] - P[lo[g_ray]])
    # the tetrahedra at those edges: their dihedral angle there and their direction
    a, b = T[:, _TE[:, 0]], T[:, _TE[:, 1]]
    tk = np.minimum(a, b) * N + np.maximum(a, b)
    pos = np.minimum(np.searchsorted(usub, tk), len(usub) - 1)
    hit = usub[pos] == tk
    rows_t = np.flatnonzero(hit.any(axis=1))
    # near-flat tetrahedra that recovery may leave against the surface (dihedral ~0 at
    # a subsegment, alone in a "sector" between two subfaces) are no part of the angle
    flat = tet_q(P, T[rows_t]) < 1e-10
    rows_t = rows_t[~flat]
    Dt = dihedral_angles(P, T[rows_t])
    r, e = np.nonzero(hit[rows_t])
    ti = rows_t[r]
    D = Dt[r, e]
    g_item = pos[ti, e]
    mid = 0.5 * (P[T[ti, _TO[e, 0]]] + P[T[ti, _TO[e, 1]]])
    th_item = _turn(E[g_item], R0[g_item], mid - P[lo[g_item]])
    g, ang, cnt = _sectors(g_ray, th_ray, g_item, th_item, D)
    small = (cnt > 0) & (ang < SMALL_ANGLE)
    if not small.any():
        return []
    best = {}
    for q, x in zip(g[small].tolist(), ang[small].tolist()):
        best[q] = min(x, best.get(q, np.inf))
    # join the pieces of one input edge at their Steiner points (ids >= n)
    parent = {}

    def find(x):
        while parent.get(x, x) != x:
            x = parent[x]
        return x
    edges = [(int(lo[q]), int(hi[q]), x) for q, x in best.items()]
    for u, v, _ in edges:
        for w in (u, v):
            if w >= n:
                ru, rw = find(("e", u, v)), find(("v", w))
                if ru != rw:
                    parent[ru] = rw
    comp = {}
    for u, v, x in edges:
        r = find(("e", u, v))
        c = comp.setdefault(r, [set(), np.inf, None])
        c[0].update(w for w in (u, v) if w < n)
        c[1] = min(c[1], x)
    # a chain not between two PLC vertices is not an input edge's angle (a near-flat
    # tetrahedron of recovery, angle ~0, between two subfaces): left out
    return sorted((*sorted(ends), x) for ends, x, _ in comp.values() if len(ends) == 2)


def _small_facet_angles(plc, sectors=False):
    """Corners of facets whose angle between input segments is below SMALL_ANGLE, from the
    PLC's facet triangulations: at each vertex the segments of a facet cut its plane into
    sectors, and the angles of the facet's triangles there add up to the facet's angle.
    Returns [(facet, vertex, degrees)] in PLC numbering (the smallest per facet corner);
    sectors=True: also every such sector, [(vertex, a, b, degrees)] with (vertex, a) and
    (vertex, b) the input segments bounding it."""
    P = np.asarray(plc.points, np.float64)
    S = np.asarray(plc.segments, np.int64).reshape(-1, 2)
    Tr = np.asarray(plc.triangles, np.int64).reshape(-1, 3)
    if not len(S) or not len(Tr):
        return ([], []) if sectors else []
    n = np.int64(len(P))
    sf = np.asarray(plc.segment_facets, np.int64)
    tf = np.asarray(plc.triangle_facets, np.int64)
    # rays: each segment from both of its ends; groups: (facet, vertex)
    rv = np.concatenate([S[:, 0], S[:, 1]])
    rt = np.concatenate([S[:, 1], S[:, 0]])
    rf = np.concatenate([sf, sf])
    gk = rf * n + rv
    ug, g_ray = np.unique(gk, return_inverse=True)
    # items: the triangle corners, with their angle
    cv = Tr.reshape(-1)
    c1 = Tr[:, [1, 2, 0]].reshape(-1)
    c2 = Tr[:, [2, 0, 1]].reshape(-1)
    cf = np.repeat(tf, 3)
    ck = cf * n + cv
    pos = np.minimum(np.searchsorted(ug, ck), len(ug) - 1)
    ok = ug[pos] == ck
    cv, c1, c2, cf, g_item = cv[ok], c1[ok], c2[ok], cf[ok], pos[ok]
    u, w = P[c1] - P[cv], P[c2] - P[cv]
    ang = np.degrees(np.arctan2(np.linalg.norm(np.cross(u, w), axis=1),
                                np.einsum("ij,ij->i", u, w)))
    gv, gf = ug % n, ug // n
    first = np.unique(g_ray, return_index=True)[1]
    Nrm = np.asarray(plc.normals, np.float64)[gf]
    E, R0 = _frames(Nrm, P[rt[first]] - P[gv])
    th_ray = _turn(E[g_ray], R0[g_ray], P[rt] - P[rv])
    dirs = u / np.linalg.norm(u, axis=1)[:, None] + w / np.linalg.norm(w, axis=1)[:, None]
    th_item = _turn(E[g_item], R0[g_item], dirs)
    g, s, cnt = _sectors(g_ray, th_ray, g_item, th_item, ang)
    small = (cnt > 0) & (s < SMALL_ANGLE)
    best = {}
    for q, x in zip(g[small].tolist(), s[small].tolist()):
        best[q] = min(x, best.get(q, np.inf))
    fa = sorted((int(gf[q]), int(gv[q]), x) for q, x in best.items())
    if not sectors:
        return fa
    # the sector of row j (rays in _sectors' order o) is bounded by ray o[j] and the next
    # ray of its group (the first one after the last)
    o = np.lexsort((th_ray, g_ray))
    nxt = np.arange(1, len(o) + 1)
    last = np.r_[g[1:] != g[:-1], True]
    start = np.searchsorted(g, g, side="left")
    nxt[last] = start[last]
    j = np.flatnonzero(small)
    sec = [(int(gv[g[k]]), int(rt[o[k]]), int(rt[o[nxt[k]]]), float(s[k])) for k in j]
    return fa, sec


def small_input_angles(plc, P, tets, inside, face_facet):
    """The input's small angles (below SMALL_ANGLE degrees) from a conforming mesh of it:
    dihedral angles of the domain between adjacent facets at input edges, and facet
    angles between input segments at facet corners (PLC numbering); the data
    improve_tets takes as small_angles.  sector_*: every facet sector below SMALL_ANGLE
    (its corner, angle, the shortest input segment at the corner, and sector_turn: the
    larger of the two bounding segments' turns, the largest angle between the normals
    of two facets at the segment; 0: coplanar)."""
    T = np.asarray(tets, np.int64)[inside]
    FF = np.asarray(face_facet, np.int64)[inside]
    dih = _small_dihedrals(np.asarray(P, np.float64), T, FF, len(plc.points))
    fa, sec = _small_facet_angles(plc, sectors=True)
    Pp = np.asarray(P, np.float64)
    # the shortest input segment at each corner vertex
    Sg = np.asarray(plc.segments, np.int64).reshape(-1, 2)
    Ls = np.linalg.norm(Pp[Sg[:, 0]] - Pp[Sg[:, 1]], axis=1) if len(Sg) else np.zeros(0)
    short = np.full(len(plc.points), np.inf)
    if len(Sg):
        np.minimum.at(short, Sg[:, 0], Ls)
        np.minimum.at(short, Sg[:, 1], Ls)
    # the largest turn between the normals of two facets at a segment through each
    # vertex (0: the facets about it are coplanar)
    turn = np.zeros(len(plc.points))
    sf = np.asarray(plc.segment_facets, np.int64)
    if len(Sg):
        Nrm = np.asarray(plc.normals, np.float64)
        Nrm = Nrm / np.linalg.norm(Nrm, axis=1)[:, None]
        key = np.minimum(Sg[:, 0], Sg[:, 1]) * len(plc.points) + np.maximum(Sg[:, 0], Sg[:, 1])
        o = np.argsort(key, kind="stable")
        ks = key[o]
        same = np.flatnonzero(ks[1:] == ks[:-1])
        i, j = o[same], o[same + 1]
        c = np.abs(np.einsum("ij,ij->i", Nrm[sf[i]], Nrm[sf[j]]))
        ang = np.degrees(np.arccos(np.clip(c, 0.0, 1.0)))
        for w in (Sg[i, 0], Sg[i, 1]):
            np.maximum.at(turn, w, ang)
        # the largest turn at each input edge (its facets: 0, coplanar)
        ek, einv = np.unique(key, return_inverse=True)
        eturn = np.zeros(len(ek))
        np.maximum.at(eturn, einv[i], ang)
    N = len(plc.points)

    def edge_turn(a, b):
        if not len(Sg):
            return 0.0
        k = min(a, b) * N + max(a, b)
        q = int(np.searchsorted(ek, k))
        return float(eturn[q]) if q < len(ek) and ek[q] == k else 0.0
    return {"dihedral": dih, "facet": fa,
            "sector_corners": np.array([v for v, _, _, _ in sec], np.int64),
            "sector_angles": np.array([x for *_, x in sec], np.float64),
            "sector_turn": np.array([max(edge_turn(v, a), edge_turn(v, b))
                                     for v, a, b, _ in sec], np.float64),
            "sector_segment": np.array([short[v] for v, _, _, _ in sec], np.float64),
            "corner_segment": np.array([short[v] for _, v, _ in fa], np.float64),
            "corner_turn": np.array([turn[v] for _, v, _ in fa], np.float64),
            "segment_points": np.array([[Pp[a], Pp[b]] for a, b, _ in dih]).reshape(-1, 2, 3),
            "segment_angles": np.array([x for _, _, x in dih], np.float64),
            "corners": np.array([v for _, v, _ in fa], np.int64),
            "corner_angles": np.array([x for _, _, x in fa], np.float64)}
