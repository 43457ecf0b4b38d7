"""lepp.tetrahedralize: validate the input, drive the 3D kernels, build the TetMesh.

The Python driver owns capacities; the kernels (lepp.tet) work in place on flat arrays,
return result codes and resume where they stopped.
"""
from typing import NamedTuple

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
FACET_CORNERS = 16   # report["exempt"]["facet_angles"]["corners"]: the smallest ones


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
                   planar_tol=1e-8, merge_coplanar=None, progress=False, _capacity=None,
                   vertices=None):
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
    planar_tol  a facet's vertices must lie within planar_tol x its bounding-box
              diagonal of its plane (lepp.plc.validate; relative, as TetGen's -T).
    merge_coplanar  (a PLC only) None (default): True with surface="refine", False with
              "keep".  True or a relative tolerance (True: planar_tol): neighbouring
              facets (single rings without holes, the same marker, sharing an edge of
              exactly two facets) are meshed as one facet when every vertex of the group
              lies within tolerance x the group's bounding-box diagonal of the plane of
              its first facet (lepp.plc.validate), as TetGen does unless -M.  With the
              default 1e-8 that is an angle of about 1e-8 radians (6e-7 degrees) between
              neighbours: faces rounded after a rotation merge (their vertices are off
              by about 1e-16 of the size), a bend of 179 degrees (1 degree: 0.017 of the
              size) never.  A tolerance well above rounding merges facets that are not
              flat: points added on such a facet lie on its plane, not on the user's
              facets, and the final check may report the conformity lost.  A
              triangulated flat face (an STL export) then loses its thin fan triangles,
              which would otherwise bound the dihedral angles reachable (their edges are
              input edges); the diagonals of the user's triangulation are not mesh
              edges, its vertices stay.  Facets of different markers never merge, so
              face markers are kept.  False: every facet as given (TetGen's -M).  With
              surface="keep" the user's triangles are the surface: asking for both is an
              InputError.  ``report["merged_facets"]`` {count (groups), facets (input
              facets in them), groups [[input facet, ...], ...] sorted; absent when
              merging is off}: each group is named by its smallest input facet, and
              every facet id the report gives (``face_facets``, ``missing_facets``, the
              exempt ``corners``) is an input facet id, for a merged facet that smallest
              member.  The final conformity check (tet/check.py, ``coplanar``) rebuilds
              each merged facet from its group of the user's facets.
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
    dihedral angle between adjacent facets is below 60 degrees, ``tets`` the bad
    tetrahedra exempt because of them (with min_dihedral: the smallest dihedral angle
    below it at an edge touching an input edge whose dihedral angle is below it; they
    are not improved and do not make the result incomplete), and ``surface_keep``
    (targets surface="keep" gave up).  ``facet_angles`` {count, smallest, corners
    [(input facet, vertex, degrees)]: the FACET_CORNERS smallest, by angle} describes
    the angles below 60 degrees between input segments of a facet (nearly every corner
    of a triangulated surface); it exempts nothing, since a small facet angle does not
    force a small dihedral angle (refine3d._Improver._input_exempt).

    After an improvement the mesh is checked against the PLC (lepp.tet.check,
    independent of the mesher).  Should that fail, the result is the conforming
    tetrahedralization the improvement started from, with ``complete=False``,
    ``report["conformity_lost"]``, ``report["returned"] == "recovered"`` and the reason;
    ``report["improvement"]`` and the trace then describe the mesh dropped.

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
    if surface == "keep" and merge_coplanar is not None and merge_coplanar is not False:
        raise InputError("merge_coplanar with surface='keep': the kept surface is the "
                         "input's facets as given (merging would drop their edges)")
    if merge_coplanar is None:
        merge_coplanar = surface == "refine"
    if not (isinstance(merge_coplanar, (bool, np.bool_)) or
            (isinstance(merge_coplanar, (int, float, np.floating, np.integer)) and
             np.isfinite(merge_coplanar) and merge_coplanar > 0)):
        raise InputError(f"merge_coplanar must be None, True, False or a tolerance > 0, "
                         f"got {merge_coplanar!r}")
    if not isinstance(merge_coplanar, (bool, np.bool_)):
        merge_coplanar = float(merge_coplanar)
    else:
        merge_coplanar = bool(merge_coplanar)
    planar = (planar_tol, merge_coplanar)
    if not progress:
        return _tetrahedralize(points, facets, holes, regions, facet_markers, surface,
                               max_steiner, planar, _capacity, quality)
    from .refine3d import Progress3
    bar = Progress3()
    quality["progress"] = bar
    try:
        return _tetrahedralize(points, facets, holes, regions, facet_markers, surface,
                               max_steiner, planar, _capacity, quality)
    finally:
        bar.close()


def _tetrahedralize(points, facets, holes, regions, facet_markers, surface, max_steiner,
                    planar, _capacity, quality):
    bar = quality.get("progress") or None
    if facets is not None:
        return _tetrahedralize_plc(points, facets, holes=holes, regions=regions,
                                   facet_markers=facet_markers, surface=surface,
                                   max_steiner=max_steiner, planar_tol=planar[0],
                                   merge_coplanar=planar[1], _capacity=_capacity,
                                   quality=quality)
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
        m.report.pop("tet_face_facets")
        m.report.update(delaunay=report)
        return m
    return TetMesh(points=X, tets=tets, neighbors=nbr, faces=faces,
                   face_markers=np.ones(len(faces), np.int32), report=report)


def _wants_improvement(quality):
    return any(quality[c] is not None for c in ("min_quality", "min_dihedral",
                                                 "max_radius_edge", "max_volume", "size"))


def _tetrahedralize_plc(vertices, facets, *, holes, regions, facet_markers, surface,
                        max_steiner, planar_tol, _capacity, quality, merge_coplanar=False):
    """tetrahedralize with facets: validate, Delaunay of the vertices, recovery
    (tet/recover.Conformer), carving (tet/recover.carve)."""
    import time
    from .plc import validate
    from .tet.recover import Conformer, carve_flat, label_tets
    if surface not in ("refine", "keep"):
        raise InputError(f"surface must be 'refine' or 'keep', got {surface!r}")
    t0 = time.perf_counter()
    plc = validate(vertices, facets, facet_markers=facet_markers, holes=holes,
                   regions=regions, planar_tol=planar_tol, merge_coplanar=merge_coplanar)
    # every facet id reported is an input facet id: a merged facet is named by its
    # smallest member (lepp.plc.validate's input_facets: input facet -> PLC facet)
    inf = np.asarray(plc.input_facets, np.int64)
    first_in = np.full(plc.n_facets, -1, np.int64)
    first_in[inf[::-1]] = np.arange(len(inf) - 1, -1, -1)
    groups = sorted(sorted(g) for g in plc.report.get("merged_facets", {}).values())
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
    # carving, and tetrahedra flat on a facet taken out of the domain (recover.carve_flat)
    label, face_facet, _, flat = (con.carved if con.carved is not None
                                  else carve_flat(con, P, tets, nbr))
    flat = dict(flat)
    flat.pop("internal_tets")
    keep = label != -1
    t4 = time.perf_counter()
    improved = None
    # regional volume bounds (TetGen's region list with volume constraints)
    reg_vol = None
    if len(plc.regions):
        rv = plc.regions[:, 4]
        if np.any(np.isfinite(rv) & (rv > 0)):
            reg_vol = np.where(label >= 0, rv[np.maximum(label, 0)], np.nan)
    from .refine3d import small_input_angles
    small = small_input_angles(plc, P, tets, keep, face_facet)
    if _wants_improvement(quality) or reg_vol is not None:
        if con.reason is not None:
            raise InputError(f"boundary recovery is incomplete ({con.reason}); the "
                             "quality improvement needs a conforming mesh")
        recovered = (P, tets, nbr, face_facet, label)   # the fallback (see the check)
        improved = _improve_plc(plc, P, tets, keep, face_facet, quality, reg_vol,
                                keep_surface=(surface == "keep"), small_angles=small)
        # the improved mesh, in PLC numbering; carved already (inside tetrahedra only),
        # the facet of each tetrahedron face from the improvement's facet marks: only
        # the regions are labelled again (recover.label_tets)
        P, tets, nbr = improved.points, improved.tets, improved.neighbors
        face_facet = improved.report.pop("tet_face_facets")
        label = label_tets(plc._replace(holes=np.zeros((0, 3))), P, tets, nbr, face_facet)
    # output numbering: PLC point i -> its first input index; Steiner points after the input
    first = np.empty(n, np.int64)
    vm = np.asarray(plc.vertex_map, np.int64)
    first[vm[::-1]] = np.arange(n_in - 1, -1, -1)
    out = _outputs(plc, P, tets, nbr, face_facet, label, V_in, first)
    points_out, T, NBo, faces, fac = out.points, out.tets, out.neighbors, out.faces, out.facets
    out_id = out.out_id
    kinds = np.array(con.steiner_kind, np.int64)
    complete = con.reason is None
    report = {"n_input": n_in, "n_tets": len(T), "n_faces": len(faces),
              "steiner": {"segments": int(np.sum(kinds == 0)), "facets": int(np.sum(kinds == 1)),
                          "interior": int(np.sum(kinds == 2))},
              "rounds": con.rounds, "face_facets": first_in[fac].astype(np.int32),
              "flat_tets": flat,
              "seconds": {"validate": t1 - t0, "delaunay": t2 - t1, "recover": t3 - t2,
                          "carve": t4 - t3}}
    if plc.report.get("duplicates"):
        report["duplicates"] = dict(plc.report["duplicates"])
    if merge_coplanar is not False:
        report["merged_facets"] = {"count": len(groups),
                                   "facets": int(sum(len(g) for g in groups)),
                                   "groups": groups}

    def in_facet(f):
        return int(first_in[f])
    dih, fa = small["dihedral"], small["facet"]
    report["exempt"] = {
        "dihedral_angles": {"count": len(dih), "smallest": min((x for *_, x in dih),
                                                               default=None),
                            "edges": [(int(out_id[a]), int(out_id[b]), x) for a, b, x in dih]},
        "facet_angles": {"count": len(fa), "smallest": min((x for *_, x in fa), default=None),
                         "corners": [(in_facet(f), int(out_id[v]), x) for f, v, x in
                                     sorted(fa, key=lambda c: (c[2], c[0], c[1]))[:FACET_CORNERS]]},
        "tets": 0, "surface_keep": 0}
    if out.regions is not None:
        report["regions"] = out.regions
    if not complete:
        report["reason"] = con.reason
        report["missing_segments"] = [(int(first[a]), int(first[b]))
                                      for a, b in con.missing_segments]
        report["missing_facets"] = [in_facet(f) for f in con.missing_facets]
    trace_out = None
    if improved is not None:
        imp = dict(improved.report)
        imp.pop("face_facets", None)
        report["improvement"] = imp
        report["exempt"]["surface_keep"] = int(imp["exempt"]["surface_keep"])
        report["exempt"]["tets"] = int(imp["exempt"]["input_angle_tets"])
        report["steiner"]["interior"] += int(imp.get("interior_points", 0))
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
            # against the merged PLC: the checker rebuilds each merged facet from the
            # user's facets of its group (tet/check.py, ``coplanar``)
            check_plc_tetmesh(points_out, T, NBo, V_in, facets, holes=holes,
                              merged=report.get("duplicates"), delaunay=False,
                              coplanar=groups,
                              coplanar_tol=_merge_tol(merge_coplanar, planar_tol))
        except TetCheckError as e:
            # return the conforming tetrahedralization the improvement started from (the
            # improvement's report and trace stay: they describe the mesh dropped)
            complete = False
            report["conformity_lost"] = True
            lost = f"the quality improvement lost conformity to the PLC: {e}"
            fb = _outputs(plc, *recovered, V_in, first)
            try:
                check_plc_tetmesh(fb.points, fb.tets, fb.neighbors, V_in, facets,
                                  holes=holes, merged=report.get("duplicates"),
                                  delaunay=False, coplanar=groups,
                                  coplanar_tol=_merge_tol(merge_coplanar, planar_tol))
            except TetCheckError as e2:
                report["reason"] = (f"{lost}; the mesh before the improvement fails the "
                                    f"check too ({e2}): the improved mesh is returned")
            else:
                out = fb
                report["reason"] = (f"{lost}; the conforming mesh before the improvement "
                                    "is returned (report['improvement'] describes the "
                                    "mesh dropped)")
                report["returned"] = "recovered"
                report["n_tets"], report["n_faces"] = len(fb.tets), len(fb.faces)
                report["face_facets"] = first_in[fb.facets].astype(np.int32)
                report["steiner"] = {k: int(np.sum(kinds == c)) for c, k in
                                     enumerate(("segments", "facets", "interior"))}
                report["exempt"]["tets"] = report["exempt"]["surface_keep"] = 0
                if fb.regions is not None:
                    report["regions"] = fb.regions
    return TetMesh(points=out.points, tets=out.tets, neighbors=out.neighbors,
                   faces=out.faces, face_markers=out.markers, tet_attributes=out.attrs,
                   complete=complete, report=report, trace=trace_out)


class _Out(NamedTuple):
    """The output arrays of a carved tetrahedralization (see _outputs)."""
    points: np.ndarray      # float64 (m, 3): the input vertices, then the Steiner points
    tets: np.ndarray        # int32 (t, 4), output numbering
    neighbors: np.ndarray   # int32 (t, 4), -1 on the boundary
    faces: np.ndarray       # int32 (f, 3): the faces on facets, each once
    facets: np.ndarray      # int64 (f,): each face's PLC facet
    markers: np.ndarray     # int32 (f,)
    attrs: object           # float64 (t,) region attributes, or None without regions
    regions: object         # the report's list of regions, or None
    out_id: np.ndarray      # PLC point -> output vertex


def _outputs(plc, P, tets, nbr, face_facet, label, V_in, first):
    """The output arrays of the tetrahedra with label != -1 of (P, tets, nbr), PLC
    numbering: `first` maps PLC points to their first input row; Steiner points follow
    the input vertices."""
    n, n_in = len(plc.points), len(V_in)
    keep = label != -1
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
    return _Out(points_out, T, NBo, faces, fac, markers, attrs, reg_report, out_id)


def _merge_tol(merge_coplanar, planar_tol):
    """The relative tolerance lepp.plc.validate merged with."""
    return planar_tol if merge_coplanar is True else float(merge_coplanar)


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
                        keep_surface=keep_surface, small_angles=small_angles,
                        optimize_options={"fixed_points": len(plc.points),
                                          "volume_yields_below":
                                          float(quality.get("min_dihedral") or 0.0)},
                        **quality)

