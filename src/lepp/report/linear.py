"""Section 4 of the 2D paper report: interior vertices against boundary vertices on the
square (the paper's linear law)."""
from __future__ import annotations

import numpy as np

from lepp import examples
from lepp.report.common import E, LINEAR_E2, R2_MIN, _f, _lepp, _lstats, _table, _tri, _tstats
from lepp.report.draw import _cascade_figure


def section_linear(R):
    ns = R.cfg["linear_ns"]
    md = ["## 4. Interior vertices against boundary vertices (linear law)\n",
          f"Inputs: `examples.square(n)` for n = {', '.join(map(str, ns))}; e = {E:g} (and "
          f"{LINEAR_E2:g} for one series). Interior vertices are the inserted vertices not on "
          "the boundary; the boundary treatment may also insert boundary vertices (given in "
          "brackets). Least-squares line interior = a n + b over the runs that finished with "
          "the algorithm itself (no fallback, no cap), coefficient of determination R^2, "
          "residuals, and the exponent of a power law fitted in log-log. Runs that did not "
          "finish are marked and left out of the fit.\n"]
    series = {"lepp ordered, midpoint": ("ordered", "midpoint", E),
              "lepp non-ordered, midpoint": ("non-ordered", "midpoint", E),
              "lepp ordered, centroid": ("ordered", "centroid", E),
              f"lepp ordered, midpoint, e={LINEAR_E2:g}": ("ordered", "midpoint", LINEAR_E2)}
    keys = list(series) + (["Triangle"] if R.have_tri else [])
    data = {k: [] for k in keys}
    worst = None
    for n in ns:
        ex = examples.square(n)
        for k, (var, pt, e) in series.items():
            m, dt = _lepp(ex, e=e, variant=var, point=pt)
            s = _lstats(m, ex, e)
            s["seconds"] = dt
            data[k].append(s)
            if (var, pt, e) == ("ordered", "midpoint", E):
                ratio = s["vertices"] / n
                if worst is None or ratio > worst[0]:
                    worst = (ratio, n, m, s)
        if R.have_tri:
            T, _ = _tri(ex)
            s = _tstats(T, ex)
            s["pure"] = True
            s["stopped"] = "done"
            data["Triangle"].append(s)
    x_all = np.array(ns, float)
    fits = {}
    for k in keys:
        ok = np.array([d["pure"] for d in data[k]])
        y_all = np.array([d["inserted_interior"] for d in data[k]], float)
        x, y = x_all[ok], y_all[ok]
        if len(x) >= 3:
            a, b = np.polyfit(x, y, 1)
            res = y - (a * x + b)
            r2 = 1.0 - float((res ** 2).sum()) / float(((y - y.mean()) ** 2).sum())
            p = np.polyfit(np.log(x), np.log(np.maximum(y, 1.0)), 1)[0]
        else:
            a = b = r2 = p = float("nan")
            res = np.full(len(x), np.nan)
        full_res = np.full(len(x_all), np.nan)
        full_res[ok] = res
        fits[k] = dict(a=a, b=b, r2=r2, res=full_res, p=p, ok=ok, y=y_all,
                       bad=[int(n) for n, o in zip(ns, ok) if not o])
    fig, axs = R.figs.new(8.0, 3.6, 1, 2)
    cols = dict(zip(keys, ["#1f77b4", "#9467bd", "#2ca02c", "#17becf", "#d62728"]))
    top = max([float(np.nanmax(np.where(f["ok"], f["y"], np.nan))) for f in fits.values()
               if f["ok"].any()] + [1.0])
    for k, f in fits.items():
        ok = f["ok"]
        lab = f"{k}: {f['a']:.2f} n {f['b']:+.0f}" if np.isfinite(f["a"]) else k
        axs[0, 0].plot(x_all[ok], f["y"][ok], "o", ms=3, color=cols[k], label=lab)
        if (~ok).any():
            axs[0, 0].plot(x_all[~ok], np.full((~ok).sum(), 1.08 * top), "x", ms=5,
                           color=cols[k])
        if np.isfinite(f["a"]):
            axs[0, 0].plot(x_all, f["a"] * x_all + f["b"], "-", lw=0.7, color=cols[k])
        axs[0, 1].plot(x_all[ok], f["res"][ok], "o-", ms=3, lw=0.7, color=cols[k])
    axs[0, 0].set_ylim(0, 1.15 * top)
    axs[0, 0].set_xlabel("boundary vertices n")
    axs[0, 0].set_ylabel("interior vertices inserted")
    if any((~f["ok"]).any() for f in fits.values()):
        axs[0, 0].set_title("x at the top: run did not finish (off scale)", fontsize=8)
    axs[0, 0].legend(fontsize=6.5)
    axs[0, 1].axhline(0, color="grey", lw=0.6)
    axs[0, 1].set_xlabel("boundary vertices n")
    axs[0, 1].set_ylabel("residual of the line fit")
    R.figs.save(fig, "linear_law.png")
    md.append("![interior vertices against boundary vertices](linear_law.png)\n")
    md.append(_table(["series", "runs fitted", "slope a", "intercept b", "R^2",
                      "largest |residual|", "largest |residual| / value", "log-log exponent",
                      "n that did not finish"],
                     [[k, int(f["ok"].sum()), _f(f["a"], 3), _f(f["b"], 1), _f(f["r2"], 5),
                       _f(float(np.nanmax(np.abs(f["res"]))) if f["ok"].any() else None, 1),
                       _f(float(np.nanmax(np.abs(f["res"]) / np.maximum(f["y"], 1)))
                          if f["ok"].any() else None, 3),
                       _f(f["p"], 3), ", ".join(map(str, f["bad"])) or "-"]
                      for k, f in fits.items()]))
    md.append("")

    def cell(k, i):
        d = data[k][i]
        txt = f"{d['inserted_interior']} ({d['inserted_boundary']})"
        if not d["pure"]:
            why = d["stopped"].split(":")[0]
            txt += f" **{why}" + (", fallback" if d.get("fallback") else "") + "**"
        return txt
    md.append(_table(["n"] + [f"{k}: interior (boundary)" for k in keys],
                     [[n] + [cell(k, i) for k in keys] for i, n in enumerate(ns)]))
    md.append("")
    f0 = fits["lepp ordered, midpoint"]
    n_ok = int(f0["ok"].sum())
    ok = n_ok == len(ns) and f0["r2"] >= R2_MIN
    meas = (f"ordered midpoint at e = {E:g} finished {n_ok} of {len(ns)} squares" +
            (f" (not: n = {', '.join(map(str, f0['bad']))})" if f0["bad"] else "") +
            (f"; over those, interior = {f0['a']:.3f} n {f0['b']:+.1f}, R^2 = {f0['r2']:.5f}, "
             f"log-log exponent {f0['p']:.3f}" if np.isfinite(f0["a"]) else "") +
            f" (criteria: every run finishes and R^2 >= {R2_MIN:g}; a line with a negative "
            "intercept has a log-log exponent above 1, so the exponent is reported, not "
            "judged). ")
    meas += "; ".join(f"{k}: {int(f['ok'].sum())} of {len(ns)} finished, "
                      + (f"{f['a']:.3f} n {f['b']:+.1f}, R^2 = {f['r2']:.5f}, exponent "
                         f"{f['p']:.3f}" if np.isfinite(f["a"]) else "no fit")
                      for k, f in fits.items() if k != "lepp ordered, midpoint") + "."
    lin_ok = [k for k, f in fits.items() if f["ok"].all() and f["r2"] >= R2_MIN]
    verdict = "confirmed" if ok else ("qualified" if lin_ok or
                                      (np.isfinite(f0["r2"]) and f0["r2"] >= R2_MIN) else
                                      "refuted")
    meas += (" Linear within the criteria: " + (", ".join(lin_ok) if lin_ok else "none")
             + ".")
    md.append(R.claim("sec. 8", "The number of interior vertices inserted is approximately "
                      "a linear function of the number of (uniform) boundary vertices.", meas,
                      verdict, 4))
    if worst is not None and not worst[3]["pure"]:
        ratio, n, m, s = worst
        md.append("### Where an unfinished run goes\n")
        md.append(_cascade_figure(
            R, m, n, "square_midpoint_cascade.png",
            f"The ordered midpoint run on `square({n})` stopped with '{s['stopped']}'"
            + (f" (fallback: {s['fallback']})" if s["fallback"] else "") +
            f" after {s['vertices']} vertices and {s['seconds']:.1f} s, {s['bad']} bad "
            "triangles left"))
    R.linear = (ns, data, fits)
    R.sections.append("\n".join(md))
