"""lepp.tetrahedralize: validate the input, drive the 3D kernels, build the TetMesh.

The Python driver owns capacities; the kernels (lepp.tet) work in place on flat arrays,
return result codes and resume where they stopped.
"""
import numpy as np

from ._codes import OK, FULL, NEED_WORK, DEGENERATE
from .errors import InputError
from ._jit import entry
from .options import few, point_array
from .tetmesh import TetMesh
from .tet.mesh import (FIRST, OUT, CT_SIZE, CT_SLOTS, CT_POS, CT_INSERTED, CT_DUPLICATES,
                       CT_WALK, CT_CAVITY, CT_SCANS, CT_NEED, new_state, new_work, grow_tets,
                       grow_work)
from .tet.geometry import vol6
from .tet.topology import init_simplex
from .tet.delaunay import (insertion_order, first_simplex, insert_points, compact)

# Exactness range of the predicates: insphere multiplies five coordinate differences,
# which must neither overflow nor underflow float64 (Shewchuk: about [1e-45, 1e60]).
MAX_COORD = 1e60
MIN_EXTENT = 1e-45


def _as_points(points):
    X = point_array(points, 3, "points")
    if len(X) < 4:
        raise InputError(f"need at least 4 points that are not coplanar, got {len(X)} points")
    big = np.abs(X).max()
    if big > MAX_COORD:
        raise InputError(f"coordinates up to {big:.3g} are too large to be meshed exactly "
                         f"(the exact predicates need |x| <= {MAX_COORD:g}); rescale the input")
    ext = float((X.max(axis=0) - X.min(axis=0)).max())
    if 0.0 < ext < MIN_EXTENT:
        raise InputError(f"the points span only {ext:.3g}: too small to be meshed exactly "
                         f"(the exact predicates need an extent >= {MIN_EXTENT:g}); rescale "
                         "the input")
    return np.ascontiguousarray(X)


class _Delaunay3:
    """The engine state while vertices are inserted; owns the capacity of every array.

    ``insert(order)`` calls the insertion kernel until it has inserted every vertex of
    `order` (internal ids), growing the tetrahedron arrays on FULL and the work arrays
    on NEED_WORK; the kernel resumes at CT[CT_POS].  The result does not depend on the
    capacities (tests/test_tet_delaunay.py builds with tiny ones).
    """

    def __init__(self, X, order, tets_cap=None, cavity_cap=256, hash_bits=10):
        """X (n, 3) the points, `order` their insertion order (input indices): vertex
        FIRST + i is X[order[i]]."""
        n = len(X) + FIRST
        if tets_cap is None:
            tets_cap = int(6.8 * len(X)) + 64   # uniform random points: about 6.5 n
        self.S = new_state(n, max(int(tets_cap), 5))
        self.S.P[FIRST:] = X[order]
        self.S.ID[FIRST:] = order
        self.W = new_work(len(self.S.ALIVE), max(int(cavity_cap), 1), max(int(hash_bits), 1))
        self.CT = np.zeros(CT_SIZE, np.int64)
        self.grown = 0

    def start(self, order):
        """The first tetrahedron from the first four affinely independent vertices of
        `order`; returns `order` without them."""
        pos = np.zeros(4, np.int64)
        if first_simplex(self.S.P, order, pos) == DEGENERATE:
            raise InputError("all points are coplanar (or collinear, or coincide): "
                             "they bound no volume")
        a, b, c, d = (int(order[i]) for i in pos)
        if vol6(self.S.P, a, b, c, d) < 0.0:
            a, b = b, a
        init_simplex(self.S, self.W, self.CT, a, b, c, d)
        return np.delete(order, pos)

    def insert(self, order):
        order = np.ascontiguousarray(order, dtype=np.int32)
        self.CT[CT_POS] = 0
        while True:
            code = insert_points(self.S, self.W, self.CT, order)
            if code == OK:
                return
            if code == FULL:
                self._grow_tets(int(self.CT[CT_NEED]))
            elif code == NEED_WORK:
                self._grow_work()
            else:
                raise RuntimeError(f"lepp internal error: tetrahedralization failed "
                                   f"(code {code} at vertex {int(order[self.CT[CT_POS]])})")
            self.grown += 1

    def _grow_tets(self, need):
        self.S, self.W, _ = grow_tets(self.S, self.W, need)

    def _grow_work(self):
        self.W, _ = grow_work(self.W, self.CT)

    def result(self):
        """(tets, neighbors, faces) with input numbering, and the counters."""
        S, CT = self.S, self.CT
        vmap = S.ID
        tets, nbr = compact(S.T, S.NB, S.ALIVE, int(CT[CT_SLOTS]), vmap)
        ti, k = np.nonzero(nbr < 0)
        faces = tets[ti[:, None], OUT[k]].astype(np.int32)
        return tets, nbr, faces


@entry("3d")   # compiled, or uncompiled on a cold cache (lepp/_jit.py)
def tetrahedralize(points=None, facets=None, *, holes=None, regions=None, facet_markers=None,
                   min_quality=None, min_dihedral=None, max_radius_edge=None,
                   max_volume=None, size=None, max_vertices=None, variant="ordered",
                   optimize=True, trace=False, surface="refine", max_steiner=None,
                   planar_tol=1e-8, progress=False, _capacity=None, vertices=None):
    """The Delaunay tetrahedralization of a point set, or a conforming Delaunay
    tetrahedralization of a PLC.

    points    (n, 3) array of finite numbers, n >= 4, not all coplanar (``vertices`` is
              an alias, so that ``tetrahedralize(**lepp.read(path))`` works).
    facets    None: the point set's Delaunay tetrahedralization (its convex hull).
              Otherwise the PLC's facets (DESIGN.md 2b: rings of vertex indices, dicts
              {"polygons": [...], "holes": [...]}, or an (m, 3) triangle array), with
              ``holes`` (volume hole seeds), ``regions`` (x, y, z, attribute[,
              max_volume]) and ``facet_markers``; validated by lepp.plc.validate.  A
              region's max_volume (NaN: none) bounds its tetrahedra (the smaller of it
              and max_volume where both are given) and, like a criterion, asks for the
              quality improvement (as a regional area bound does in 2D).
    min_quality, min_dihedral, max_radius_edge, max_volume, size, max_vertices,
    variant, optimize, trace: quality improvement of the result by the 3D
              LEPP-Delaunay algorithm and sliver removal (lepp.refine3d.improve_tets,
              which documents them); all criteria None: the Delaunay tetrahedralization
              (point set) or the conforming Delaunay tetrahedralization (PLC).
    surface   "refine" (default): Steiner points may be placed on the input edges and
              facets (lepp/tet/recover.py); "keep": no point is added on the surface,
              and the result is complete only if the Delaunay tetrahedralization of the
              vertices already conforms (otherwise ``report["missing_facets"]`` names
              what is not recovered).  With a criterion, "keep" improves the interior
              only: a target whose point would lie on, split or encroach the surface is
              given up and counted in ``report["exempt"]["surface_keep"]`` (what the
              fixed surface forbids); the surface triangles stay those of the input.
    max_steiner  the Steiner point budget (default 20 n + 10000); exceeding it gives
              ``complete=False`` and ``report["reason"]``.
    progress  a one-line progress bar on stderr (tqdm when installed, else a plain line):
              the Delaunay tetrahedralization, boundary recovery, then the improvement
              (vertices, targets queued) and sliver removal (passes).  It does not
              change the mesh.
    _capacity (tets, cavity, hash_bits): initial array sizes, for the tests.

    Returns a :class:`lepp.TetMesh`: ``points`` the input as float64 (duplicates kept,
    unreferenced, and listed in ``report["duplicates"]`` as {index: index kept}), then
    the Steiner points; ``tets`` (t, 4) of positive volume, ``neighbors`` (t, 4) across
    the face opposite each vertex (-1 on the boundary), ``faces`` (f, 3) the hull
    triangles counter-clockwise seen from outside (point set), or every mesh face on a
    facet (PLC: boundary faces oriented outward, faces of internal facets as seen from
    their first tetrahedron) with ``face_markers`` the facet markers and ``face_facets``
    in the report.  Every decision is exact; ties among cospherical points are broken
    by a symbolic perturbation (lepp/tet/geometry.py), so no tetrahedron is flat.  The
    same input gives the same mesh, bit for bit.

    A PLC's ``report["exempt"]`` says what the input forbids: ``dihedral_angles``
    {count, smallest, edges [(i, j, degrees)]}, the input edges where the domain's
    dihedral angle between adjacent facets is below 60 degrees, ``facet_angles`` {count,
    smallest, corners [(input facet, vertex, degrees)]}, the angles below 60 degrees
    between input segments of a facet, ``tets`` the bad tetrahedra exempt because of
    them (with min_dihedral: the smallest dihedral angle below it at an edge touching an
    input edge or corner whose angle is below it; they are not improved and do not make
    the result incomplete), and ``surface_keep`` (targets surface="keep" gave up).

    Raises InputError for fewer than 4 points, non-finite or out-of-range coordinates,
    points that are all coplanar, or an invalid PLC (lepp.plc.validate).
    """
    quality = dict(min_quality=min_quality, min_dihedral=min_dihedral,
                   max_radius_edge=max_radius_edge, max_volume=max_volume, size=size,
                   max_vertices=max_vertices, variant=variant, optimize=optimize,
                   trace=trace)
    if vertices is not None:
        if points is not None:
            raise InputError("give points or vertices, not both")
        points = vertices
    if not progress:
        return _tetrahedralize(points, facets, holes, regions, facet_markers, surface,
                               max_steiner, planar_tol, _capacity, quality)
    from .refine3d import Progress3
    bar = Progress3()
    quality["progress"] = bar
    try:
        return _tetrahedralize(points, facets, holes, regions, facet_markers, surface,
                               max_steiner, planar_tol, _capacity, quality)
    finally:
        bar.close()


def _tetrahedralize(points, facets, holes, regions, facet_markers, surface, max_steiner,
                    planar_tol, _capacity, quality):
    bar = quality.get("progress") or None
    if facets is not None:
        return _tetrahedralize_plc(points, facets, holes=holes, regions=regions,
                                   facet_markers=facet_markers, surface=surface,
                                   max_steiner=max_steiner, planar_tol=planar_tol,
                                   _capacity=_capacity, quality=quality)
    if holes is not None or regions is not None or facet_markers is not None:
        raise InputError("holes, regions and facet_markers need facets")
    X = _as_points(points)
    n = len(X)
    cap = tuple(_capacity) if _capacity is not None else ()
    if bar is not None:
        bar.show("delaunay", n, force=True)
    order = insertion_order(X)
    eng = _Delaunay3(X, order, *cap)
    rest = eng.start(np.arange(FIRST, FIRST + n, dtype=np.int64))
    eng.insert(rest)
    tets, nbr, faces = eng.result()
    CT = eng.CT
    report = {"n_input": n, "n_tets": len(tets), "n_hull_faces": len(faces),
              "inserted": int(CT[CT_INSERTED]) + 4,
              "walk_steps": int(CT[CT_WALK]), "cavity_tets": int(CT[CT_CAVITY]),
              "walk_scans": int(CT[CT_SCANS]), "regrown": eng.grown}
    if int(CT[CT_DUPLICATES]):
        # a duplicate of a duplicate cannot happen: duplicates are never inserted
        d = np.flatnonzero(eng.S.DUP >= 0)
        ID = eng.S.ID
        report["duplicates"] = dict(sorted((int(ID[v]), int(ID[eng.S.DUP[v]])) for v in d))
    if _wants_improvement(quality):
        from .refine3d import improve_tets
        m = improve_tets(X, tets, **quality)
        m.report.update(delaunay=report)
        return m
    return TetMesh(points=X, tets=tets, neighbors=nbr, faces=faces,
                   face_markers=np.ones(len(faces), np.int32), report=report)


def _wants_improvement(quality):
    return any(quality[c] is not None for c in ("min_quality", "min_dihedral",
                                                 "max_radius_edge", "max_volume", "size"))


def _tetrahedralize_plc(vertices, facets, *, holes, regions, facet_markers, surface,
                        max_steiner, planar_tol, _capacity, quality):
    """tetrahedralize with facets: validate, Delaunay of the vertices, recovery
    (tet/recover.Conformer), carving (tet/recover.carve)."""
    import time
    from .plc import validate
    from .tet.recover import Conformer, carve
    if surface not in ("refine", "keep"):
        raise InputError(f"surface must be 'refine' or 'keep', got {surface!r}")
    t0 = time.perf_counter()
    plc = validate(vertices, facets, facet_markers=facet_markers, holes=holes,
                   regions=regions, planar_tol=planar_tol)
    t1 = time.perf_counter()
    V_in = np.asarray(vertices, np.float64).reshape(-1, 3)
    n_in = len(V_in)
    X = _as_points(plc.points)
    n = len(X)
    from .tet.recover import MAX_IDS
    if n >= MAX_IDS:
        raise InputError(f"a PLC of {n} vertices: boundary recovery takes at most "
                         f"{MAX_IDS - 1} vertices (with its Steiner points)")
    if max_steiner is None:
        max_steiner = 20 * n + 10000
    if max_steiner < 0:
        raise InputError(f"max_steiner must be >= 0, got {max_steiner}")
    cap = tuple(_capacity) if _capacity is not None else ()
    bar = quality.get("progress") or None
    if bar is not None:
        bar.show("delaunay", n, force=True)
    order = insertion_order(X)
    eng = _Delaunay3(X, order, *cap)
    rest = eng.start(np.arange(FIRST, FIRST + n, dtype=np.int64))
    eng.insert(rest)
    t2 = time.perf_counter()
    if bar is not None:
        bar.show("recovery", n, force=True)
    from .mesh2d import triangulate
    con = Conformer(plc, eng, max_steiner, triangulate, keep=(surface == "keep"))
    tets, nbr = con.run()
    t3 = time.perf_counter()
    P = con.points()
    if bar is not None:
        bar.show("recovered", len(P), force=True)
    label, face_facet = carve(plc, P, tets, nbr, con.subfaces)
    keep = label != -1
    t4 = time.perf_counter()
    improved = None
    # regional volume bounds (TetGen's region list with volume constraints)
    reg_vol = None
    if len(plc.regions):
        rv = plc.regions[:, 4]
        if np.any(np.isfinite(rv) & (rv > 0)):
            reg_vol = np.where(label >= 0, rv[np.maximum(label, 0)], np.nan)
    small = small_input_angles(plc, P, tets, keep, face_facet)
    if _wants_improvement(quality) or reg_vol is not None:
        if con.reason is not None:
            raise InputError(f"boundary recovery is incomplete ({con.reason}); the "
                             "quality improvement needs a conforming mesh")
        improved = _improve_plc(plc, P, tets, keep, face_facet, quality, reg_vol,
                                keep_surface=(surface == "keep"), small_angles=small)
        # the improved mesh, in PLC numbering; carved already (inside tetrahedra only)
        P, tets, nbr = improved.points, improved.tets.astype(np.int64), improved.neighbors
        sub = {}
        for f, tri in zip(improved.report["face_facets"].tolist(), improved.faces):
            sub.setdefault(f, []).append(tri)
        sub = {f: np.asarray(G, np.int64) for f, G in sub.items()}
        label, face_facet = carve(plc._replace(holes=np.zeros((0, 3))), P, tets, nbr, sub)
        keep = label != -1
    # output numbering: PLC point i -> its first input index; Steiner points after the input
    first = np.empty(n, np.int64)
    vm = np.asarray(plc.vertex_map, np.int64)
    first[vm[::-1]] = np.arange(n_in - 1, -1, -1)
    out_id = np.concatenate([first, np.arange(n_in, n_in + len(P) - n)])
    points_out = np.concatenate([V_in, P[n:]]) if len(P) > n else V_in.copy()
    newi = np.full(len(tets), -1, np.int64)
    newi[keep] = np.arange(int(keep.sum()))
    T = out_id[tets[keep]].astype(np.int32)
    NBk = np.asarray(nbr, np.int64)[keep]
    NBo = np.where(NBk >= 0, newi[np.maximum(NBk, 0)], -1).astype(np.int32)
    # faces on facets: each once, from a kept tetrahedron (outward); boundary first seen
    ff = face_facet[keep]
    rows, ks = np.nonzero(ff >= 0)
    tk = tets[keep][rows[:, None], OUT[ks]]
    from .tet.recover import face_keys
    key = face_keys(tk)
    o = np.lexsort((ks, rows, key))
    key, rows, ks, tk = key[o], rows[o], ks[o], tk[o]
    firstk = np.ones(len(key), bool)
    firstk[1:] = key[1:] != key[:-1]
    faces = out_id[tk[firstk]].astype(np.int32)
    fac = ff[rows[firstk], ks[firstk]]
    markers = np.asarray(plc.facet_markers, np.int64)[fac].astype(np.int32)
    attrs = None
    lab = label[keep]
    reg_report = None
    if len(plc.regions):
        attrs = np.where(lab >= 0, plc.regions[np.maximum(lab, 0), 3], 0.0)
        reg_report = [{"seed": plc.regions[r, :3].tolist(), "attribute": float(plc.regions[r, 3]),
                       "max_volume": (None if plc.regions.shape[1] < 5 or
                                      not np.isfinite(plc.regions[r, 4])
                                      else float(plc.regions[r, 4])),
                       "tets": int(np.sum(lab == r))} for r in range(len(plc.regions))]
    kinds = np.array(con.steiner_kind, np.int64)
    complete = con.reason is None
    report = {"n_input": n_in, "n_tets": len(T), "n_faces": len(faces),
              "steiner": {"segments": int(np.sum(kinds == 0)), "facets": int(np.sum(kinds == 1)),
                          "interior": 0},
              "rounds": con.rounds, "face_facets": fac.astype(np.int32),
              "seconds": {"validate": t1 - t0, "delaunay": t2 - t1, "recover": t3 - t2,
                          "carve": t4 - t3}}
    if plc.report.get("duplicates"):
        report["duplicates"] = dict(plc.report["duplicates"])
    inf = np.asarray(plc.input_facets, np.int64)

    def in_facet(f):
        i = np.flatnonzero(inf == f)
        return int(i[0]) if len(i) else int(f)
    dih, fa = small["dihedral"], small["facet"]
    report["exempt"] = {
        "dihedral_angles": {"count": len(dih), "smallest": min((x for *_, x in dih),
                                                               default=None),
                            "edges": [(int(out_id[a]), int(out_id[b]), x) for a, b, x in dih]},
        "facet_angles": {"count": len(fa), "smallest": min((x for *_, x in fa), default=None),
                         "corners": [(in_facet(f), int(out_id[v]), x) for f, v, x in fa]},
        "tets": 0, "surface_keep": 0}
    if reg_report is not None:
        report["regions"] = reg_report
    if not complete:
        report["reason"] = con.reason
        report["missing_segments"] = [(int(first[a]), int(first[b]))
                                      for a, b in con.missing_segments]
        report["missing_facets"] = [int(np.flatnonzero(plc.input_facets == f)[0])
                                    if np.any(plc.input_facets == f) else int(f)
                                    for f in con.missing_facets]
    trace_out = None
    if improved is not None:
        imp = dict(improved.report)
        imp.pop("face_facets", None)
        report["improvement"] = imp
        report["exempt"]["surface_keep"] = int(imp["exempt"]["surface_keep"])
        report["exempt"]["tets"] = int(imp["exempt"]["input_angle_tets"])
        report["steiner"]["interior"] = int(imp.get("interior_points", 0))
        report["steiner"]["facets"] += int(imp.get("facet_points", 0))
        report["steiner"]["segments"] += int(imp.get("segment_points", 0))
        complete = complete and improved.complete
        if not improved.complete:
            report["reason"] = (f"{imp.get('still_bad')} tetrahedra still fail the quality "
                                f"criteria (budget hit: {imp.get('budget_hit')}, targets "
                                f"given up: {imp['exempt']['given_up']})")
        trace_out = improved.trace
        # the improvement must keep the PLC; where rounding on facets and edges that are
        # not axis-parallel defeats it, say so instead of returning a mesh that looks right
        from .tet.check import check_plc_tetmesh, TetCheckError
        try:
            check_plc_tetmesh(points_out, T, NBo, V_in, facets, holes=holes,
                              merged=report.get("duplicates"), delaunay=False)
        except TetCheckError as e:
            complete = False
            report["reason"] = f"the quality improvement lost conformity to the PLC: {e}"
            report["conformity_lost"] = True
    return TetMesh(points=points_out, tets=T, neighbors=NBo, faces=faces,
                   face_markers=markers, tet_attributes=attrs, complete=complete,
                   report=report, trace=trace_out)


def _improve_plc(plc, P, tets, inside, face_facet, quality, reg_vol=None,
                 keep_surface=False, small_angles=None):
    """The 3D LEPP-Delaunay improvement (lepp.refine3d) of a conforming Delaunay
    tetrahedralization: the whole tetrahedralization, its inside mark and the facet
    faces (each once) with their facet ids; reg_vol (t,) the volume bound of each
    tetrahedron's region (NaN: none) or None."""
    from .refine3d import improve_tets
    from .tet.recover import face_keys
    # the facet faces the domain sees: on the boundary of the inside tetrahedra or
    # between two of them (not those seen only from removed flat pockets in a facet)
    seen = (face_facet >= 0) & inside[:, None]
    rows, ks = np.nonzero(seen)
    tk = tets[rows[:, None], OUT[ks]]
    key = face_keys(tk)
    o = np.lexsort((ks, rows, key))
    key, rows, ks, tk = key[o], rows[o], ks[o], tk[o]
    first = np.ones(len(key), bool)
    first[1:] = key[1:] != key[:-1]
    return improve_tets(P, tets, inside, tk[first], face_facet[rows[first], ks[first]],
                        np.asarray(plc.facet_markers, np.int32), tet_max_volume=reg_vol,
                        keep_surface=keep_surface, small_angles=small_angles, **quality)


# --------------------------------------------------------------------------- small input angles
SMALL_ANGLE = 60.0   # input dihedral and facet angles below this are reported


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


def _small_facet_angles(plc):
    """Corners of facets whose angle between input segments is below SMALL_ANGLE, from the
    PLC's facet triangulations: at each vertex the segments of a facet cut its plane into
    sectors, and the angles of the facet's triangles there add up to the facet's angle.
    Returns [(facet, vertex, degrees)] in PLC numbering."""
    P = np.asarray(plc.points, np.float64)
    S = np.asarray(plc.segments, np.int64).reshape(-1, 2)
    Tr = np.asarray(plc.triangles, np.int64).reshape(-1, 3)
    if not len(S) or not len(Tr):
        return []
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
    return sorted((int(gf[q]), int(gv[q]), x) for q, x in best.items())


def small_input_angles(plc, P, tets, inside, face_facet):
    """The input's small angles (below SMALL_ANGLE degrees) from a conforming mesh of it:
    dihedral angles of the domain between adjacent facets at input edges, and facet
    angles between input segments at facet corners (PLC numbering); the data
    refine3d.improve_tets takes as small_angles."""
    T = np.asarray(tets, np.int64)[inside]
    FF = np.asarray(face_facet, np.int64)[inside]
    dih = _small_dihedrals(np.asarray(P, np.float64), T, FF, len(plc.points))
    fa = _small_facet_angles(plc)
    Pp = np.asarray(P, np.float64)
    return {"dihedral": dih, "facet": fa,
            "segment_points": np.array([[Pp[a], Pp[b]] for a, b, _ in dih]).reshape(-1, 2, 3),
            "segment_angles": np.array([x for _, _, x in dih], np.float64),
            "corners": np.array([v for _, v, _ in fa], np.int64),
            "corner_angles": np.array([x for _, _, x in fa], np.float64)}
