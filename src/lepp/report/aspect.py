"""Section 7 of the 2D paper report: the aspect-ratio criterion (the paper's figure 6)."""
from __future__ import annotations

import math

import numpy as np

import lepp
from lepp import examples
from lepp.report.common import E, _f, _lepp, _lstats, _table, _tri, _tri_switches, _tstats
from lepp.report.draw import _draw_mesh, _legend_classes
from lepp.report.stats import aspect_ratios


def section_aspect(R):
    n = R.cfg["sq_n"]
    ex = examples.square(n)
    bound = 2.0 / math.tan(math.radians(E))
    strict = 2.5
    md = ["## 7. Aspect-ratio criterion (figure 6)\n",
          f"Input: `examples.square({n})`. The criterion is longest edge / smallest height. "
          f"`criterion=\"aspect\"` with `min_angle={E:g}` means the bound 2 cot({E:g} deg) "
          f"= {bound:.4f}, the largest ratio among triangles whose smallest angle is {E:g} "
          f"(the {E:g}-{E:g}-{180 - 2 * E:g} triangle), so every mesh that meets the angle "
          f"bound meets it. `max_aspect={strict:g}` is a stricter bound (lepp refuses bounds "
          "below 4/sqrt(3) = 2.309, the ratio of the 30-60-90 triangle that longest-edge "
          "bisection makes).\n"]
    rows = []
    data = {}
    runs = [(f"aspect <= {bound:.3f}", bound, dict(criterion="aspect")),
            (f"max_aspect={strict:g}", strict, dict(e=None, max_aspect=strict))]
    verdict_ok = True
    for label, b, kw in runs:
        for var in ("ordered", "non-ordered", "all-triangles"):
            m, dt = _lepp(ex, variant=var, **kw)
            asp = aspect_ratios(m.points, m.triangles)
            s = _lstats(m, ex)
            data[(label, var)] = (m, asp, s, b)
            above = int((asp > b * (1 + 1e-12)).sum())
            verdict_ok &= above == 0 and s["stopped"] == "done"
            rows.append([f"lepp {var}, {label}", s["vertices"], s["triangles"],
                         _f(s["min_angle"]), _f(asp.max(), 3), above, s["still_bad"],
                         s["stopped"] + (f"; fallback: {s['fallback']}" if s["fallback"]
                                         else "")])
    ma, _ = _lepp(ex, variant="ordered")
    aa = aspect_ratios(ma.points, ma.triangles)
    sa = _lstats(ma, ex)
    rows.append(["lepp ordered, angle criterion", sa["vertices"], sa["triangles"],
                 _f(sa["min_angle"]), _f(aa.max(), 3), int((aa > bound * (1 + 1e-12)).sum()),
                 sa["still_bad"], sa["stopped"]])
    T = None
    if R.have_tri:
        T, _ = _tri(ex)
        at = aspect_ratios(T["vertices"], T["triangles"])
        st = _tstats(T, ex)
        rows.append([f"Triangle {_tri_switches(E)} (no aspect criterion)", st["vertices"],
                     st["triangles"], _f(st["min_angle"]), _f(at.max(), 3),
                     int((at > bound * (1 + 1e-12)).sum()), "-", "-"])
    md.append(_table(["run", "vertices", "triangles", "min angle", "largest aspect ratio",
                      "triangles above the run's bound (angle and Triangle rows: above "
                      f"{bound:.3f})", "report still_bad", "stopped"], rows))
    md.append("")
    m, asp, s, b = data[(runs[1][0], "ordered")]
    fig, axs = R.figs.new(8.0, 4.0, 1, 2)
    _draw_mesh(axs[0, 0], m.points, m.triangles, m.segments, title=f"lepp ordered, aspect "
               f"<= {b:.3g}: {s['vertices']} vertices")
    bins = np.linspace(1.0, max(4.0, float(max(asp.max(), aa.max())) * 1.05), 40)
    axs[0, 1].hist(asp, bins=bins, histtype="step", color="#1f77b4",
                   label=f"lepp aspect <= {b:g}")
    axs[0, 1].hist(aa, bins=bins, histtype="step", color="#2ca02c", label="lepp angle 30")
    if T is not None:
        axs[0, 1].hist(at, bins=bins, histtype="step", color="#d62728", label="Triangle")
    axs[0, 1].axvline(b, color="grey", ls="--", lw=0.7)
    axs[0, 1].set_xlabel("aspect ratio (longest edge / smallest height)")
    axs[0, 1].set_ylabel("triangles")
    axs[0, 1].legend(fontsize=7)
    _legend_classes(fig)
    R.figs.save(fig, "fig6_aspect.png", dpi=85)
    md.append("![aspect ratio criterion](fig6_aspect.png)\n")
    parts = []
    for label, b, kw in runs:
        m_, asp_, s_, _ = data[(label, "ordered")]
        parts.append(f"{label}: ordered {s_['vertices']} vertices, largest ratio "
                     f"{asp_.max():.3f}, {int((asp_ > b * (1 + 1e-12)).sum())} triangles "
                     f"above the bound, stopped '{s_['stopped']}'")
    meas = "; ".join(parts) + (f". The angle criterion on the same input gives "
                               f"{sa['vertices']} vertices and largest ratio {aa.max():.3f}.")
    R.aspect_violation = None
    md.append(R.claim("sec. 8, fig. 6", "With the aspect-ratio criterion (longest edge over "
                      "smallest height) the algorithm meshes the square with 400 uniform "
                      "boundary vertices to the required quality.", meas,
                      "confirmed" if verdict_ok else "refuted", 7))
    R.sections.append("\n".join(md))


def _aspect_repro(n=40):
    """The aspect-criterion reproducer of section 9, run: (triangles above 2, still_bad)."""
    ex = examples.square(n)
    m = lepp.triangulate(ex["vertices"], ex["segments"], min_angle=30, criterion="aspect")
    asp = aspect_ratios(m.points, m.triangles)
    return int((asp > 2.0 * (1 + 1e-12)).sum()), m.report.get("still_bad")
