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
import heapq
import time

import numpy as np

from ._codes import FULL, NEED_WORK, PAUSE, BUDGET
from .errors import InputError
from .predicates import orient3d
from .tetmesh import TetMesh
from .tet.mesh import (INF, FIRST, OUT, CT_SIZE, CT_SLOTS, CT_NEED, TetState, new_work, grow,
                       grow_tets, grow_work)
from .tet.delaunay import compact
from .tet import improve as K

Q_EDGES = np.array([0.05, 0.1, 0.2])            # trace classes of q (paper figure 13)
D_EDGES = np.array([10.0, 20.0])                # trace classes of the smallest dihedral


def _faces_of(T4):
    """Faces of tetrahedra (m, 4): (4m, 3) vertex triples, face k opposite vertex k."""
    return T4[:, OUT].reshape(-1, 3)


def _keys(F, n):
    S = np.sort(F, axis=1).astype(np.int64)
    return (S[:, 0] * n + S[:, 1]) * n + S[:, 2]


class Engine3:
    """The improvement state: TetState (with the infinite vertex), work arrays, boundary
    marks, capacities."""

    def __init__(self, X, tets, inside, subfaces, facet_of):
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
        self.W = new_work(cap, 256, 10)
        self.CT = np.zeros(CT_SIZE, np.int64)
        self.CT[CT_SLOTS] = m
        self.B = K.new_boundary(cap, 256)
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
    def result(self):
        """(points, tets, neighbors, faces, face facet ids) with input numbering first:
        vertex v is point v - FIRST; only the inside tetrahedra."""
        S, B = self.S, self.B
        ns = int(self.CT[CT_SLOTS])
        alive = S.ALIVE[:ns].copy()
        keep = (alive == 1) & (B.IN[:ns] == 1)
        vmap = np.arange(len(S.P), dtype=np.int32) - FIRST
        tmp_alive = keep.astype(np.uint8)
        tets, nbr = compact(S.T, S.NB, tmp_alive, ns, vmap)
        # boundary faces of the inside set and faces of internal facets (once, from the
        # tetrahedron of the smaller index), with their facet marks
        slots = np.flatnonzero(keep)
        FMs = B.FM[: 4 * ns].reshape(-1, 4)[slots]
        own = np.arange(len(tets))[:, None]
        ti, k = np.nonzero((nbr < 0) | ((FMs > 0) & (nbr > own)))
        faces = tets[ti[:, None], OUT[k]].astype(np.int32)
        fmark = FMs[ti, k] - 1
        points = S.P[FIRST:self.nv].copy()
        return points, tets, nbr, faces, fmark


def hull_facets(X, tets):
    """The hull faces of a point set's tetrahedralization (outward) and a facet id per
    face: maximal edge-connected sets of exactly coplanar hull faces (exact orient3d)."""
    tets = np.asarray(tets, np.int64)
    F = _faces_of(tets)
    key = _keys(F, len(X))
    u, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    H = F[cnt[inv] == 1]
    # union-find over hull edges between coplanar faces
    parent = np.arange(len(H))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i
    edges = {}
    for f, (a, b, c) in enumerate(H.tolist()):
        for x, y, z in ((a, b, c), (b, c, a), (c, a, b)):
            edges.setdefault((min(x, y), max(x, y)), []).append((f, z))
    for (x, y), lst in edges.items():
        if len(lst) != 2:
            continue
        (f, z), (g, w) = lst
        a, b, c = H[f]
        if orient3d(*X[a], *X[b], *X[c], *X[w]) == 0.0:
            parent[find(f)] = find(g)
    roots = np.array([find(i) for i in range(len(H))])
    _, fid = np.unique(roots, return_inverse=True)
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
                 max_per_target=64, optimize_options=None):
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
    (callable (m, 3) centroids -> (m,) longest-edge bound).  max_vertices: the budget
    (total vertices; default with criteria: 64 per input point plus twice the domain
    volume over max_volume, so that an input whose angles forbid the criteria ends).
    variant "ordered" (worst q first, a heap) or "non-ordered" (a
    queue).  optimize: sliver removal afterwards (tet/optimize.py; the improvement's
    result is then no longer Delaunay).  trace: history of both phases.

    subface_point: "circumcenter" (an encroached subface is split at its circumcentre
    when that lies strictly inside it, else at the midpoint of its longest edge) or
    "midpoint" (always the latter).  max_per_target: insertions per target before it is
    given up (counted in report["exempt"]).

    Returns a TetMesh of the inside tetrahedra (points: all the points, input first,
    then the added ones; faces: the boundary of the domain and the faces of internal
    facets, with face_markers from the facets and their facet ids in
    report["face_facets"]), ``complete`` (no bad tetrahedron left) and ``report``: inserted (and by
    kind: interior, facet, segment points), encroachments (redirected insertions),
    targets, exempt (targets given up: max_per_target insertions or no insertion
    possible), budget_hit, unforced / failed insertions, still_bad, the quality after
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
    eng = Engine3(X, tets, inside, subfaces, subface_facets)
    crit = dict(min_q=float(min_quality or 0.0), min_dih=float(min_dihedral or 0.0),
                max_rho=float(max_radius_edge or 0.0), max_vol=float(max_volume or 0.0))
    any_crit = any(v > 0 for v in crit.values()) or size is not None
    budget = int(max_vertices) if max_vertices is not None else None
    if budget is None and any_crit:
        # where the input forbids the criteria (input dihedral or facet angles below
        # them) the refinement would go on for ever near the sharp feature: a default
        # budget of 64 vertices per input point (plus room for the volume bound)
        budget = 64 * len(X) + int(min(2 ** 30, 2 * _domain_volume(X, tets, inside) /
                                       crit["max_vol"])) if crit["max_vol"] > 0 else 64 * len(X)
    imp = _Improver(eng, crit, size, variant, budget, subface_point, max_per_target, trace)
    if any_crit:
        imp.run()
    t1 = time.perf_counter()
    report = {"n_input": len(X), "variant": variant, "subface_point": subface_point,
              "inserted": imp.inserted, "interior_points": int(imp.stats[0]),
              "facet_points": int(imp.stats[1]), "segment_points": int(imp.stats[2]),
              "encroachments": int(imp.stats[4]), "targets": imp.targets,
              "exempt": imp.exempt, "budget_hit": imp.budget_hit,
              "unforced_insertions": int(imp.stats[3]),
              "failed_insertions": int(imp.stats[5]),
              "redirections_exhausted": int(imp.stats[6]),
              "time_improve": t1 - t0}
    before = imp.scan()
    opt_report = None
    if optimize and any_crit:
        from .tet import optimize as O
        oo = dict(qfloor=crit["min_q"], vmax=crit["max_vol"])
        if crit["min_dih"] > 0:
            oo["target"] = max(18.0, crit["min_dih"])
        oo.update(optimize_options or {})
        opt_report = O.optimize(eng, imp, **oo)
    pts, T, nbr, faces, fmark = eng.result()
    report["time_total"] = time.perf_counter() - t0
    report["after_improvement"] = before
    if opt_report is not None:
        report["optimize"] = opt_report
    still_bad = imp.count_bad()
    report["still_bad"] = still_bad
    complete = still_bad == 0
    fm = facet_markers[np.clip(fmark, 0, max(n_facets - 1, 0))] if n_facets else \
        np.ones(len(faces), np.int32)
    report["face_facets"] = np.asarray(fmark, np.int32)
    return TetMesh(points=pts, tets=T, neighbors=nbr, faces=faces,
                   face_markers=np.asarray(fm, np.int32), complete=complete,
                   report=report, trace=imp.trace_arrays() if trace else None)


class _Improver:
    """The queue of bad tetrahedra and the Backward-LE-Delaunay loop."""

    def __init__(self, eng, crit, size, variant, budget, subface_point, max_per_target,
                 trace):
        self.eng = eng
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
        self.heap = []
        self.seq = 0
        self.trace = []
        self.key = np.zeros(1024)
        self.given_up = set()
        self.stats = np.zeros(8, np.int64)   # kernel counters, see report below

    # ------------------------------------------------------------------ criteria
    def _bad(self, slots):
        eng = self.eng
        n = len(slots)
        if len(self.key) < n:
            self.key = np.zeros(2 * n)
        slots = np.ascontiguousarray(slots, np.int32)
        c = self.crit
        K.badness(eng.S.P, eng.S.T, eng.B.IN, slots, n, c["min_q"], c["min_dih"],
                  c["max_rho"], c["max_vol"], self.key)
        key = self.key[:n].copy()
        if self.size is not None:
            ins = eng.B.IN[slots] == 1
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
        return key

    def push(self, slots):
        key = self._bad(slots)
        T = self.eng.S.T
        for s, k in zip(np.asarray(slots).tolist(), key.tolist()):
            if k >= 0:
                b = 4 * s
                verts = (int(T[b]), int(T[b + 1]), int(T[b + 2]), int(T[b + 3]))
                if verts in self.given_up:
                    continue
                self.seq += 1
                heapq.heappush(self.heap, (k if self.ordered else self.seq, self.seq, s, verts))

    def alive(self, s, verts):
        S = self.eng.S
        return S.ALIVE[s] == 1 and self.eng.tet_verts(s) == verts

    def count_bad(self):
        eng = self.eng
        ns = int(eng.CT[CT_SLOTS])
        slots = np.flatnonzero((eng.S.ALIVE[:ns] == 1) & (eng.B.IN[:ns] == 1))
        return int(np.count_nonzero(self._bad(slots) >= 0))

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
    def run(self):
        eng = self.eng
        ns = int(eng.CT[CT_SLOTS])
        self.push(np.flatnonzero((eng.S.ALIVE[:ns] == 1) & (eng.B.IN[:ns] == 1)))
        self.record("improve")
        OUTT = np.zeros(1 << 16, np.int32)
        STATS = self.stats
        max_v = FIRST + self.budget if self.budget is not None else 2 ** 31 - 2
        mid = 1 if self.midpoint_faces else 0
        every = 1
        last = 0
        while self.heap:
            if eng.nv >= max_v:
                self.budget_hit = True
                break
            _, _, s, verts = heapq.heappop(self.heap)
            if not self.alive(s, verts):
                continue
            self.targets += 1
            left = self.max_per_target
            while True:
                if self.stamp > 2 ** 31 - 2 ** 20:
                    eng.B.VIS[:] = 0
                    self.stamp = 0
                OUTT[0] = 0
                code, nv, used, stamp = K.improve_target(
                    eng.S, eng.W, eng.CT, eng.B, s, verts[0], verts[1], verts[2], verts[3],
                    eng.nv, max_v, left, self.stamp, mid, OUTT, STATS)
                self.inserted += nv - eng.nv
                eng.nv = nv
                self.stamp = stamp
                left -= used
                n = int(OUTT[0])
                if n:
                    self.push(OUTT[1:1 + n].copy())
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
                    continue
                if code == BUDGET:
                    self.budget_hit = True
                break
            if self.alive(s, verts):
                self.exempt += 1
                self.given_up.add(verts)
        self.record("improve")
