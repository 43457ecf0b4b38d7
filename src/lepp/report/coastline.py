"""Section 8 of the 2D paper report, its last part: a synthetic coastline
(:func:`lepp.examples.synthetic_coastline`), the sharpest input corners, the largest e each
rule finishes, and where an unfinished run crowds its vertices."""
from __future__ import annotations

import numpy as np

from lepp.examples import ring_interior_angles
from lepp.report.common import E, _f, _lepp, _lstats, _table, _tri, _tstats
from lepp.report.draw import _cascade_figure, _draw_mesh, _legend_classes, _rect


def section_coastline(R, inputs):
    """The synthetic coastline (lepp.examples.synthetic_coastline): pictures, the exempt
    triangles by the mesh's report, the largest e each rule finishes, the cascade."""
    md = []
    ex = inputs["coastline"]
    md.append("### Synthetic coastline\n")
    md.append(f"**This input is synthetic**, not a real coastline: no coastline data set is "
              f"reachable from this machine, so `lepp.examples.synthetic_coastline"
              f"({R.cfg['coast_levels']})` builds one deterministically ({ex['description']}). "
              f"{int((ring_interior_angles(ex['vertices']) < E).sum())} of its corners have an "
              f"interior angle below e; the sharpest is "
              f"{ring_interior_angles(ex['vertices']).min():.2f} degrees.\n")
    good = None
    for var, pt in [("ordered", "midpoint"), ("ordered", "centroid")]:
        if R.bench[("coastline", var, pt)]["pure"]:
            good = (var, pt)
            break
    if good is None:
        good = ("ordered", "centroid")
    m = R.meshes.get(("coastline",) + good) or _lepp(ex, variant=good[0], point=good[1])[0]
    s = _lstats(m, ex)
    T = None
    if R.have_tri:
        T, _ = _tri(ex)
        ts = _tstats(T, ex)
    ncol = 2 if T is not None else 1
    fig, axs = R.figs.new(3.6 * ncol, 8.6, 2, ncol)
    _draw_mesh(axs[0, 0], m.points, m.triangles, m.segments, lw=0.1,
               title=f"lepp {good[0]}, {good[1]}: {s['vertices']} vertices")
    if T is not None:
        _draw_mesh(axs[0, 1], T["vertices"], T["triangles"], T.get("segments", []), lw=0.1,
                   title=f"Triangle: {ts['vertices']} vertices")
    # zoom on the sharpest input corner
    v = np.asarray(ex["vertices"])
    k = int(np.argmin(ring_interior_angles(v)))
    half = 0.015 * float(np.max(v.max(axis=0) - v.min(axis=0)))
    win = ((v[k, 0] - half, v[k, 0] + half), (v[k, 1] - half, v[k, 1] + half))
    _draw_mesh(axs[1, 0], m.points, m.triangles, m.segments, window=win, lw=0.3,
               title="lepp, around the sharpest input corner "
               f"({ring_interior_angles(v)[k]:.1f} deg)")
    if T is not None:
        _draw_mesh(axs[1, 1], T["vertices"], T["triangles"], T.get("segments", []),
                   window=win, lw=0.3, title="Triangle, same window")
    for ax in axs[0]:
        ax.add_patch(_rect(win))
    _legend_classes(fig)
    R.figs.save(fig, "coastline.png", dpi=100)
    md.append("![synthetic coastline](coastline.png)\n")
    md.append("Bottom: the blue square of the top row, around the input vertex with the "
              f"sharpest angle. Triangles with an angle below e that lepp's report does not "
              f"exempt: {s['bad']}; exempt by its report: {s['exempt']} ("
              + (", ".join(f"{c}: {k}" for c, k in s["exempt_by_cause"].items()) or "none")
              + "). " +
              (f"Triangle: {ts['bad']} triangles with an angle below e (it reports no "
               "exempt triangles and does not promise the bound next to small input "
               "angles)" if T is not None else "Triangle not run") + ".\n")
    md.append(f"The picture shows the {good[0]} {good[1]} run"
              + (" because the ordered midpoint run did not finish (below)." if good !=
                 ("ordered", "midpoint") else ".") + " The variant table of section 5 has "
              "every variant on this input.\n")
    # e sweep
    es = R.cfg["coast_es"]
    rows = []
    sweep = {}
    for e in es:
        row = [f"{e:g}"]
        for var, pt in [("ordered", "midpoint"), ("non-ordered", "midpoint"),
                        ("ordered", "centroid")]:
            mm, dt = _lepp(ex, e=e, variant=var, point=pt)
            ss = _lstats(mm, ex, e)
            sweep[(e, var, pt)] = ss
            row.append(f"{ss['vertices']} ({ss['stopped'].split(':')[0]}"
                       + (", fallback" if ss["fallback"] else "") + f", {_f(dt, 2)} s)")
        if R.have_tri:
            TT, dt = _tri(ex, e)
            st2 = _tstats(TT, ex, e)
            row.append(f"{st2['vertices']} ({st2['bad']} bad)")
        rows.append(row)
    md.append("Largest e each rule can finish on this input (vertices, how the run stopped, "
              "time):\n")
    md.append(_table(["e", "ordered midpoint", "non-ordered midpoint", "ordered centroid"]
                     + (["Triangle"] if R.have_tri else []), rows))
    md.append("")
    fin = {k: max([e for e in es if sweep[(e,) + k]["pure"]], default=None)
           for k in [("ordered", "midpoint"), ("non-ordered", "midpoint"), ("ordered", "centroid")]}
    R.coast_sweep = (fin, sweep)
    # the cascade
    mm = R.meshes.get(("coastline", "ordered", "midpoint"))
    sm = R.bench[("coastline", "ordered", "midpoint")]
    if mm is not None and not sm["pure"]:
        md.append(_cascade_figure(
            R, mm, len(ex["vertices"]), "coastline_midpoint_cascade.png",
            f"The ordered midpoint run at e = {E:g} stopped with '{sm['stopped']}'"
            + (f" (fallback: {sm['fallback']})" if sm["fallback"] else "") +
            f" after {sm['vertices']} vertices ({sm['bad']} bad triangles left, "
            f"{sm['seconds']:.2f} s)"))
    fo = fin[("ordered", "midpoint")]
    fc = fin[("ordered", "centroid")]
    meas = (f"on the synthetic coastline ({len(ex['vertices'])} vertices), among e = "
            f"{', '.join(f'{e:g}' for e in es)}: ordered midpoint finishes up to e = {_f(fo, 1)}, "
            f"non-ordered midpoint up to {_f(fin[('non-ordered', 'midpoint')], 1)}, ordered "
            f"centroid up to {_f(fc, 1)}" +
            ("; the others: " + "; ".join(
                f"e = {e:g} {k[0]} {k[1]}: {sweep[(e,) + k]['stopped']}"
                + (" with fallback" if sweep[(e,) + k]["fallback"] else "")
                for e in es for k in [("ordered", "midpoint"), ("non-ordered", "midpoint"),
                                      ("ordered", "centroid")]
                if not sweep[(e,) + k]["pure"]) if any(
                not sweep[(e,) + k]["pure"] for e in es
                for k in [("ordered", "midpoint"), ("non-ordered", "midpoint"),
                          ("ordered", "centroid")]) else "") + ".")
    md.append(R.claim("sec. 3, theorem 1 (realistic input)", "The algorithm reaches smallest "
                      "angles >= 30 degrees on general polygons.", meas,
                      "confirmed" if fo is not None and fo >= E else "qualified", 8))
    R.sections.append("\n".join(md))
