"""Section 2 and 3 of the 2D paper report: the history of one run (the paper's figures 7
and 8), the smallest angle and the triangles per smallest-angle class after each insertion."""
from __future__ import annotations

import numpy as np

from lepp import examples
from lepp.quality import triangle_angles
from lepp.report.common import (ANGLE_TOL, BIN_NAMES, DROP_TOL, E, OVERLAP_TOL, PAPER_PLATEAU, _f,
                                _lepp, _table, _tri_history)
from lepp.report.stats import angle_class_counts


def _trace_stats(x, y, plateau=PAPER_PLATEAU):
    """Figure 7 statistics of a min-angle history y(x)."""
    x = np.asarray(x)
    y = np.asarray(y, float)
    runmax = np.maximum.accumulate(y)
    hit = np.flatnonzero(y >= plateau)
    s = {"final": float(y[-1]), "max_drop_total": float((runmax - y).max()),
         "n_down_total": int((np.diff(y) < -1e-12).sum()), "n": len(y)}
    if len(hit):
        i = int(hit[0])
        s.update(reach=int(x[i]), max_drop_before=float((runmax[:i + 1] - y[:i + 1]).max()),
                 n_down_before=int((np.diff(y[:i + 1]) < -1e-12).sum()),
                 min_after=float(y[i:].min()), max_after=float(y[i:].max()),
                 n_down_after=int((np.diff(y[i:]) < -1e-12).sum()), steps_after=len(y) - i - 1)
    else:
        s["reach"] = None
    return s


def _clear_points(x, bins):
    """For each angle class, the vertex count from which it stays empty (None: never)."""
    x = np.asarray(x)
    out = []
    for b in range(bins.shape[1]):
        nz = np.flatnonzero(bins[:, b] > 0)
        if not len(nz):
            out.append(int(x[0]))
        elif nz[-1] == len(x) - 1:
            out.append(None)
        else:
            out.append(int(x[nz[-1] + 1]))
    return out


def _class_centres(x, bins):
    """Count-weighted mean position of each class over a history, and the share of the
    history during which classes 0 and 2 are both non-empty."""
    x = np.asarray(x, float)
    w = np.asarray(bins, float)
    cen = [float((x * w[:, b]).sum() / w[:, b].sum()) if w[:, b].sum() > 0 else float("nan")
           for b in range(w.shape[1])]
    both = (w[:, 0] > 0) & (w[:, 2] > 0)
    return cen, float(both.mean())


def section_trace(R):
    """Figures 7 and 8: the history of one run."""
    cfg = R.cfg
    n = cfg["sq_n"]
    ex = examples.square(n)
    md = ["## 2. Minimum angle through the run (figure 7)\n",
          f"Input: the unit square with {n} uniformly spaced boundary vertices "
          f"(`examples.square({n})`), e = {E:g}, `trace=True`. The trace holds one row per "
          "insertion (the vertex count and the smallest angle of the whole mesh after it).\n"]
    runs = {}
    for var in ("ordered", "non-ordered", "all-triangles"):
        for pt in ("midpoint", "centroid"):
            m, dt = _lepp(ex, variant=var, point=pt, trace=True)
            runs[(var, pt)] = (m, dt)
    R.meshes["trace_runs"] = runs
    m0 = runs[("ordered", "midpoint")][0]
    tr = m0.trace
    st = _trace_stats(tr["vertices"], tr["min_angle"])
    # the trace checked against meshes stopped by max_vertices (the same run, cut short)
    checks = np.unique(np.linspace(tr["vertices"][1], tr["vertices"][-1], 6).astype(int))
    dev_a = 0.0
    dev_b = 0
    for v in checks:
        mv, _ = _lepp(ex, variant="ordered", max_vertices=int(v))
        i = int(np.searchsorted(tr["vertices"], mv.n_vertices))
        a = triangle_angles(mv.points, mv.triangles).min(axis=1)
        h = angle_class_counts(a, E)
        dev_a = max(dev_a, abs(float(tr["min_angle"][i]) - float(a.min())))
        dev_b = max(dev_b, int(np.abs(tr["bins"][i] - h).max()))
    th = _tri_history(R, ex, samples=cfg["trace_tri_samples"])
    fig, axs = R.figs.new(7.0, 3.6)
    ax = axs[0, 0]
    ax.plot(tr["vertices"], tr["min_angle"], "-", lw=0.9, color="#1f77b4",
            label="lepp ordered, midpoint (paper)")
    mc = runs[("ordered", "centroid")][0]
    ax.plot(mc.trace["vertices"], mc.trace["min_angle"], "-", lw=0.9, color="#2ca02c",
            label="lepp ordered, centroid")
    if th is not None:
        ax.plot(th[0], th[1], "-", lw=0.9, color="#d62728",
                label=f"Triangle pq{E:g} (one run per Steiner count, S switch)")
    ax.axhline(PAPER_PLATEAU, color="grey", lw=0.6, ls=":")
    ax.axhline(E, color="grey", lw=0.6, ls="--")
    ax.set_xlabel("vertices")
    ax.set_ylabel("smallest angle in the mesh (degrees)")
    ax.set_title(f"square, {n} boundary vertices, e = {E:g}", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    R.figs.save(fig, "fig7_min_angle.png")
    md.append("![min angle against vertices](fig7_min_angle.png)\n")
    def half(x, y):
        x = np.asarray(x)
        i = int(np.searchsorted(x, x[0] + (x[-1] - x[0]) / 2.0))
        return _f(float(np.asarray(y)[min(i, len(y) - 1)]))
    md.append(_table(["run", "vertices at the end", "smallest angle at the end",
                      "smallest angle halfway (in vertices added)",
                      f"first vertex count with angle >= {PAPER_PLATEAU:g}",
                      "largest drop below the running maximum before it",
                      "decreasing steps before it", "range after it", "steps after it"],
                     [[f"lepp {var}, {pt}",
                       runs[(var, pt)][0].trace["vertices"][-1],
                       _f(runs[(var, pt)][0].trace["min_angle"][-1]),
                       half(runs[(var, pt)][0].trace["vertices"],
                            runs[(var, pt)][0].trace["min_angle"]),
                       _f(s.get("reach")), _f(s.get("max_drop_before")),
                       _f(s.get("n_down_before")),
                       f"[{_f(s.get('min_after'))}, {_f(s.get('max_after'))}]",
                       _f(s.get("steps_after"))]
                      for (var, pt) in [("ordered", "midpoint"), ("ordered", "centroid"),
                                        ("non-ordered", "midpoint")]
                      for s in [_trace_stats(runs[(var, pt)][0].trace["vertices"],
                                             runs[(var, pt)][0].trace["min_angle"])]]
                     + ([[f"Triangle ({len(th[0])} runs with S = 0, 1, ...)", th[0][-1], _f(th[1][-1]),
                          half(th[0], th[1]), _f(ts.get("reach")), _f(ts.get("max_drop_before")),
                          _f(ts.get("n_down_before")),
                          f"[{_f(ts.get('min_after'))}, {_f(ts.get('max_after'))}]",
                          _f(ts.get("steps_after"))]
                         for ts in [_trace_stats(th[0], th[1])]] if th is not None else [])))
    md.append("")
    md.append(f"Trace check: the trace was compared with {len(checks)} runs stopped by "
              f"`max_vertices` at vertex counts {', '.join(str(int(c)) for c in checks)}; "
              f"largest difference in the smallest angle {dev_a:.3g} degrees, in the class "
              f"counts {dev_b} triangles.\n")
    if st["reach"] is not None:
        ok = (st["max_drop_before"] <= DROP_TOL and st["min_after"] >= PAPER_PLATEAU - DROP_TOL
              and st["final"] >= E - ANGLE_TOL)
        meas = (f"ordered midpoint on the {n}-vertex square: the smallest angle first reaches "
                f"{PAPER_PLATEAU:g} degrees at {st['reach']} vertices; before that it never "
                f"falls more than {st['max_drop_before']:.2f} degrees below its running "
                f"maximum ({st['n_down_before']} decreasing steps of {st['reach'] - int(tr['vertices'][0])}); "
                f"afterwards it stays in [{st['min_after']:.2f}, {st['max_after']:.2f}] "
                f"({st['n_down_after']} decreasing steps of {st['steps_after']}) and ends at "
                f"{st['final']:.2f} degrees with {int(tr['vertices'][-1])} vertices. "
                f"Tolerance for 'essentially increasing' and 'slightly oscillatory': "
                f"{DROP_TOL:g} degrees.")
        verdict = "confirmed" if ok else "qualified"
    else:
        meas = (f"the smallest angle never reaches {PAPER_PLATEAU:g} degrees (final "
                f"{st['final']:.2f}).")
        verdict = "refuted"
    md.append(R.claim("sec. 8, fig. 7", "The minimum angle is an essentially increasing "
                      "function of the mesh size until about 28 degrees, then slightly "
                      "oscillatory between 28 and 30 degrees.", meas, verdict, 2))
    if th is not None:
        ts = _trace_stats(th[0], th[1])
        better = st["max_drop_total"] < ts["max_drop_total"]
        meas = (f"largest drop of the smallest angle below its running maximum over the whole "
                f"run: lepp ordered midpoint {st['max_drop_total']:.2f} degrees "
                f"({st['n_down_total']} decreasing steps of {st['n'] - 1} insertions); Triangle "
                f"{ts['max_drop_total']:.2f} degrees ({ts['n_down_total']} decreasing steps of "
                f"{ts['n'] - 1}; its history is one run per number k of Steiner points, "
                "Triangle's S switch). Triangle is Shewchuk's refinement of Ruppert's "
                "algorithm, not Ruppert's 1995 code.")
        md.append(R.claim("sec. 8", "This compares advantageously with Ruppert's algorithm, "
                          "which shows a highly oscillatory behaviour.", meas,
                          "confirmed" if better else "refuted", 2))
    else:
        md.append("(Triangle is not installed: the comparison with a circumcentre-type "
                  "refinement is left out.)\n")
    R.sections.append("\n".join(md))

    # ------------------------------------------------------------------ figure 8
    md = ["## 3. Triangles by smallest-angle class through the run (figure 8)\n",
          f"Same input. Counts of triangles whose smallest angle lies in [0,10), [10,20) and "
          f"[20,{E:g}) degrees after each insertion (all-triangles: after each round).\n"]
    panels = [("ordered", "midpoint"), ("non-ordered", "midpoint"), ("all-triangles", "midpoint"),
              ("ordered", "centroid")]
    fig, axs = R.figs.new(8.0, 6.0, 2, 3 if th is not None else 2)
    axs_flat = [axs[0, 0], axs[0, 1], axs[1, 0], axs[1, 1]]
    if th is not None:
        axs_flat.append(axs[0, 2])
        axs[1, 2].axis("off")
    rows = []
    orders = {}
    colors = ["#d7191c", "#fdae61", "#2b83ba"]
    for ax, (var, pt) in zip(axs_flat, panels):
        m = runs[(var, pt)][0]
        t = m.trace
        for b in range(3):
            ax.plot(t["vertices"], t["bins"][:, b], lw=0.9, color=colors[b],
                    label=BIN_NAMES[b].replace("e", f"{E:g}"))
        ax.set_title(f"lepp {var}, {pt}", fontsize=9)
        ax.set_xlabel("vertices", fontsize=8)
        ax.tick_params(labelsize=7)
        cp = _clear_points(t["vertices"], t["bins"])
        cen, ovl = _class_centres(t["vertices"], t["bins"])
        inorder = (all(c is not None for c in cp) and cp[0] <= cp[1] <= cp[2]
                   and cen[0] < cen[1] < cen[2])
        orders[(var, pt)] = (cp, inorder, cen, ovl)
        fb = m.report.get("fallback")
        rows.append([f"lepp {var}, {pt}" + (" (fallback: " + fb + ")" if fb else ""),
                     len(t["vertices"]) - 1] + [_f(c) for c in cp] + [_f(c, 0) for c in cen]
                    + [f"{100 * ovl:.0f} %"] + ["yes" if inorder else "no"])
    if th is not None:
        ax = axs_flat[4]
        for b in range(3):
            ax.plot(th[0], th[2][:, b], "-", lw=0.9, color=colors[b])
        ax.set_title("Triangle (one run per Steiner count)", fontsize=9)
        ax.set_xlabel("vertices", fontsize=8)
        ax.tick_params(labelsize=7)
        cp = _clear_points(th[0], th[2])
        inorder = all(c is not None for c in cp) and cp[0] <= cp[1] <= cp[2]
        cen, ovl = _class_centres(th[0], th[2])
        inorder = inorder and cen[0] < cen[1] < cen[2]
        orders["triangle"] = (cp, inorder, cen, ovl)
        rows.append(["Triangle (one run per Steiner count)", len(th[0])] + [_f(c) for c in cp]
                    + [_f(c, 0) for c in cen] + [f"{100 * ovl:.0f} %"]
                    + ["yes" if inorder else "no"])
    axs_flat[0].set_ylabel("triangles", fontsize=8)
    axs_flat[0].legend(fontsize=7)
    R.figs.save(fig, "fig8_angle_classes.png")
    md.append("![triangles per class](fig8_angle_classes.png)\n")
    md.append(_table(["run", "trace rows"] +
                     [f"empty for good from (vertices) {b.replace('e', f'{E:g}')}" for b in BIN_NAMES]
                     + [f"centre of {b.replace('e', f'{E:g}')} (vertices)" for b in BIN_NAMES]
                     + [f"overlap of [0,10) and [20,{E:g})", "in increasing order"], rows))
    md.append("")
    md.append("'Centre' is the count-weighted mean vertex count of a class over the run; "
              "'overlap' the share of the run during which both the worst and the mildest "
              "class hold triangles. 'In increasing order': the classes empty for good, and "
              "their centres lie, in increasing order.\n")
    md.append("")
    cpo, oko, ceno, ovlo = orders[("ordered", "midpoint")]
    meas = (f"ordered midpoint: the class [0,10) is empty for good from {_f(cpo[0])} vertices, "
            f"[10,20) from {_f(cpo[1])}, [20,{E:g}) from {_f(cpo[2])}; class centres at "
            f"{ceno[0]:.0f}, {ceno[1]:.0f}, {ceno[2]:.0f} vertices; the worst and mildest "
            f"classes coexist during {100 * ovlo:.0f} % of the run.")
    if "triangle" in orders:
        ct = orders["triangle"]
        meas += (f" For comparison Triangle: empty from {_f(ct[0][0])}, {_f(ct[0][1])}, "
                 f"{_f(ct[0][2])}; centres {ct[2][0]:.0f}, {ct[2][1]:.0f}, {ct[2][2]:.0f}; "
                 f"overlap {100 * ct[3]:.0f} %.")
    md.append(R.claim("sec. 8, fig. 8", "The algorithm eliminates, in increasing order, the "
                      "smallest-angled triangles of the mesh.", meas,
                      "confirmed" if oko else "refuted", 3))
    others = [(k, orders[k]) for k in [("non-ordered", "midpoint"), ("all-triangles", "midpoint")]]
    fbm = runs[("all-triangles", "midpoint")][0].report.get("fallback")
    meas = "; ".join(f"{k[0]}: [0,10) empty from {_f(v[0][0])}, [10,20) from {_f(v[0][1])}, "
                     f"[20,{E:g}) from {_f(v[0][2])} vertices, centres {v[2][0]:.0f}, "
                     f"{v[2][1]:.0f}, {v[2][2]:.0f}, overlap {100 * v[3]:.0f} %"
                     for k, v in others)
    if fbm:
        meas += (f". The all-triangles midpoint run did not finish by rounds: lepp reported "
                 f"the fallback '{fbm}', so the end of its history is the ordered centroid "
                 "variant, one row per insertion")
    allok = all(v[1] for _, v in others)
    spread = [k[0] for k, v in others if v[3] > ovlo + OVERLAP_TOL]
    if spread:
        meas += (f". The classes of {' and '.join(spread)} overlap more than "
                 f"{100 * OVERLAP_TOL:.0f} percentage points longer than the ordered run's: "
                 "the order of elimination holds, its separation does not")
    meas += "."
    md.append(R.claim("sec. 8", "The same kind of behaviour holds for the non-ordered and "
                      "the all-triangles algorithms.", meas,
                      ("qualified" if (fbm or spread) else "confirmed") if allok else "refuted",
                      3))
    R.sections.append("\n".join(md))
