"""Section 8 of the 2D paper report: meshes of polygons given by their minimal vertices
(the paper's figures 3-5)."""
from __future__ import annotations

from lepp import examples
from lepp.report.common import (AREA_DIV, E, _f, _lepp, _lstats, _table, _tri, _tri_switches,
                                _tstats)
from lepp.report.draw import _draw_input, _draw_mesh, _legend_classes


def section_pictures(R, inputs):
    md = ["## 8. Meshes of polygons given by their minimal vertices (figures 3-5) and a "
          "synthetic coastline\n",
          f"Ordered variant, midpoint rule (the paper's), e = {E:g}, unless said otherwise; "
          "Triangle on the same input and angle beside it. Triangles are coloured by their "
          f"smallest angle: red < 10, orange [10, 20), yellow [20, {E:g}), green >= {E:g}.\n"]
    cases = []
    # figure 3
    ex = examples.minimal_polygon()
    cases.append(("minimal_polygon", ex, {}, "fig3_minimal_polygon.png", "sec. 8, fig. 3",
                  "For a polygon given by its minimum number of vertices (18), the algorithm "
                  "inserted the remaining vertices on the boundary."))
    exl = examples.l_shape()
    amax = exl["area"] / AREA_DIV
    cases.append(("l_shape", exl, {"max_area": amax}, "fig4_l_shape.png", "sec. 8, fig. 4",
                  "(Figure 4, another polygon with minimal vertices:) most of the vertices "
                  "inserted are interior vertices."))
    exi = examples.interior_edge()
    cases.append(("interior_edge", exi, {}, "fig5_interior_edge.png", "sec. 8, fig. 5",
                  "An interior edge is respected by the triangulation."))
    for name, ex, kw, png, where, claim in cases:
        m, _ = _lepp(ex, variant="ordered", **kw)
        s = _lstats(m, ex)
        T = None
        if R.have_tri:
            T, _ = _tri(ex, max_area=kw.get("max_area"))
            ts = _tstats(T, ex)
        fig, axs = R.figs.new(9.0 if T is not None else 6.0, 4.0, 1, 3 if T is not None else 2)
        _draw_input(axs[0, 0], ex, f"input: {len(ex['vertices'])} vertices")
        _draw_mesh(axs[0, 1], m.points, m.triangles, m.segments, lw=0.4,
                   title=f"lepp: {s['vertices']} vertices, min {s['min_angle']:.1f}")
        if T is not None:
            _draw_mesh(axs[0, 2], T["vertices"], T["triangles"], T.get("segments", []), lw=0.4,
                       title=f"Triangle: {ts['vertices']} vertices, min {ts['min_angle']:.1f}")
        _legend_classes(fig)
        R.figs.save(fig, png)
        extra = f", max_area = {amax:.6g} (domain area / {AREA_DIV})" if kw else ""
        md.append(f"### {name}{extra}\n")
        md.append(f"![{name}]({png})\n")
        rows = [["lepp ordered, midpoint", s["vertices"], s["triangles"], _f(s["min_angle"]),
                 s["inserted_boundary"], s["inserted_interior"], s["stopped"]]]
        if T is not None:
            rows.append([f"Triangle {_tri_switches(E, kw.get('max_area'))}", ts["vertices"],
                         ts["triangles"], _f(ts["min_angle"]), ts["inserted_boundary"],
                         ts["inserted_interior"], "-"])
        md.append(_table(["run", "vertices", "triangles", "min angle",
                          "inserted on segments", "inserted inside", "stopped"], rows))
        md.append("")
        if name == "minimal_polygon":
            ok = s["inserted_boundary"] >= s["inserted_interior"]
            meas = (f"{len(ex['vertices'])} input vertices; lepp inserted {s['inserted']} "
                    f"vertices: {s['inserted_boundary']} on the boundary, "
                    f"{s['inserted_interior']} inside" +
                    (f" (Triangle: {ts['inserted_boundary']} on the boundary, "
                     f"{ts['inserted_interior']} inside)" if T is not None else "") + ".")
            md.append(R.claim(where, claim, meas, "confirmed" if ok else "qualified", 8))
        elif name == "l_shape":
            ok = s["inserted_interior"] > s["inserted_boundary"]
            meas = (f"the L-shape (6 corners) with an area bound (the paper's figure 4 geometry "
                    f"is not given): {s['inserted_interior']} interior and "
                    f"{s['inserted_boundary']} boundary vertices inserted" +
                    (f" (Triangle: {ts['inserted_interior']} and {ts['inserted_boundary']})"
                     if T is not None else "") + ". Without the area bound lepp inserts " +
                    f"{_lstats(_lepp(ex)[0], ex)['inserted']} vertices (all angles are 45 "
                    "degrees already).")
            md.append(R.claim(where, claim, meas, "confirmed" if ok else "refuted", 8))
        else:
            from lepp.tri.check import check_mesh
            try:
                check_mesh(m.points, m.triangles, input_vertices=ex["vertices"],
                           input_segments=ex["segments"], segments=m.segments,
                           area=ex["area"], min_angle=E, collinear_tol=1e-12,
                           angle_exempt=m.report.get("small_input_angle_triangles", []))
                ok, why = True, "the independent checker (lepp.tri.check) finds every input " \
                                "segment covered by mesh edges, the constrained Delaunay " \
                                f"property, the domain area and every angle >= {E:g}"
            except Exception as exc:    # MeshCheckError
                ok, why = False, f"the independent checker reports: {exc}"
            n_int = int(sum(1 for mk in ex["segment_markers"] if mk == 0))
            meas = (f"{n_int} interior segments; {why}; {s['vertices']} vertices, smallest "
                    f"angle {s['min_angle']:.2f}.")
            md.append(R.claim(where, claim, meas, "confirmed" if ok else "refuted", 8))
    R.sections.append("\n".join(md))
