"""Section 6 of the 2D paper report: quality against a triangle budget (`max_triangles`),
Triangle stopped by its S switch within the same budget."""
from __future__ import annotations

import numpy as np

import lepp
from lepp import examples
from lepp.report.common import (BUDGET_CONFIGS, DROP_TOL, E, EXEMPT_NOTE, _f, _lepp, _lstats,
                                _table, _tri, _tri_history, _tstats)


def _tri_within(ex, B, th):
    """Triangle stopped (S switch) at the largest Steiner count whose mesh has at most B
    triangles (B None: unbounded).  Uses the sampled history th to start the search."""
    ks = th[4]
    tris = np.array([s["triangles"] for s in th[3]])
    if B is None or tris[-1] <= B:
        k = int(th[4][-1])
        T, _ = _tri(ex, steiner=None if B is None else k)
    else:
        i = max(0, int(np.searchsorted(tris, B, side="right")) - 1)
        lo, hi = int(ks[i]), int(ks[min(i + 1, len(ks) - 1)])
        while hi - lo > 1:                      # largest k with at most B triangles
            mid = (lo + hi) // 2
            T, _ = _tri(ex, steiner=mid)
            if len(T["triangles"]) <= B:
                lo = mid
            else:
                hi = mid
        k = lo
        T, _ = _tri(ex, steiner=k)
    s = _tstats(T, ex)
    s["k"] = "unlimited" if B is None else k
    return s


def _budgets(lo, hi, k):
    return sorted(set(int(round(v)) for v in np.geomspace(lo, hi, k)))


def section_budget(R, inputs):
    md = ["## 6. Quality against a triangle budget\n",
          "`max_triangles` from just above the constrained Delaunay triangulation to beyond "
          "the unbounded run, then unbounded. Smallest angle outside exempt triangles "
          f"({EXEMPT_NOTE}), and the share of bad (not exempt, an angle below e) "
          "triangles. Triangle has no triangle budget; its column and "
          "curve come from the S switch (at most k Steiner points): the largest k whose mesh "
          "stays within the budget.\n"]
    cases = [f"square{R.cfg['sq_n']}", "coastline"]
    exs = {cases[0]: examples.square(R.cfg["sq_n"]), cases[1]: inputs["coastline"]}
    fig, axs = R.figs.new(8.0, 6.0, 2, 2)
    cols = {("ordered", "midpoint"): "#1f77b4", ("non-ordered", "midpoint"): "#9467bd",
            ("all-triangles", "midpoint"): "#ff7f0e", ("ordered", "centroid"): "#2ca02c"}
    verdict_data = []
    overs = []
    incomplete_ok = []
    for ci, name in enumerate(cases):
        ex = exs[name]
        cdt = lepp.triangulate(ex["vertices"], ex["segments"])
        m_c, _ = _lepp(ex, variant="ordered", point="centroid")
        top = len(m_c.triangles)
        if R.have_tri:
            T, _ = _tri(ex)
            top = max(top, len(T["triangles"]))
        budgets = _budgets(1.1 * len(cdt.triangles), 1.3 * top, R.cfg["n_budgets"])
        table = {}
        for var, pt in BUDGET_CONFIGS:
            for B in budgets + [None]:
                m, _ = _lepp(ex, variant=var, point=pt, max_triangles=B)
                s = _lstats(m, ex)
                table[(var, pt, B)] = s
                if B is not None and s["triangles"] > B:
                    overs.append((name, var, pt, B, s["triangles"]))
                if s["stopped"] == "budget" and s["still_bad"] == 0 and not s["complete"]:
                    incomplete_ok.append((name, var, pt, B))
        # the budget right at the unbounded run's size, and one below it
        full = table[("ordered", "midpoint", None)]["triangles"]
        for B in (full - 1, full):
            m, _ = _lepp(ex, variant="ordered", max_triangles=B)
            sb = _lstats(m, ex)
            if sb["triangles"] > B:
                overs.append((name, "ordered", "midpoint", B, sb["triangles"]))
            if sb["stopped"] == "budget" and sb["still_bad"] == 0 and not sb["complete"]:
                incomplete_ok.append((name, "ordered", "midpoint", B))
        th = None
        if R.have_tri:
            th = _tri_history(R, ex, samples=R.cfg["tri_samples"], full_stats=True)
        rows = []
        for B in budgets + [None]:
            row = [B if B is not None else "unbounded"]
            for var, pt in BUDGET_CONFIGS:
                s = table[(var, pt, B)]
                row.append(f"{s['triangles']}: {_f(s['min_free'])} / {100 * s['bad_frac']:.1f} %")
            if th is not None:
                ts = _tri_within(ex, B, th)
                row.append(f"{ts['triangles']}: {_f(ts['min_free'])} / "
                           f"{100 * ts['bad_frac']:.1f} % (S {ts['k']})")
            rows.append(row)
        ax, ax2 = axs[0, ci], axs[1, ci]
        for var, pt in BUDGET_CONFIGS:
            ax.plot(budgets, [table[(var, pt, B)]["min_free"] for B in budgets], "o-", ms=3,
                    lw=0.8, color=cols[(var, pt)], label=f"{var}, {pt}")
            ax2.plot(budgets, [100 * table[(var, pt, B)]["bad_frac"] for B in budgets], "o-",
                     ms=3, lw=0.8, color=cols[(var, pt)])
        if th is not None:
            tt = np.array([s["triangles"] for s in th[3]])
            ax.plot(tt, th[1], "-", lw=0.8, color="#d62728", label="Triangle (S sampled)")
            ax2.plot(tt, [100 * s["bad_frac"] for s in th[3]], "-", lw=0.8, color="#d62728")
        for a in (ax, ax2):
            a.set_xscale("log")
            a.tick_params(labelsize=7)
        ax.axhline(E, color="grey", lw=0.6, ls="--")
        ax.set_title(f"{name}", fontsize=9)
        ax.set_ylabel("smallest angle (deg)", fontsize=8)
        ax2.set_ylabel("bad triangles (%)", fontsize=8)
        ax2.set_xlabel("max_triangles", fontsize=8)
        if ci == 0:
            ax.legend(fontsize=6.5)
        md.append(f"### {name}\n")
        md.append(f"Constrained Delaunay triangulation: {len(cdt.triangles)} triangles. "
                  "Cells: triangles produced: smallest angle / bad share.\n")
        md.append(_table(["max_triangles"] + [f"{v}, {p}" for v, p in BUDGET_CONFIGS]
                         + (["Triangle, stopped by S within the budget"]
                            if th is not None else []), rows))
        md.append("")
        verdict_data.append((name, budgets, table))
    R.figs.save(fig, "budget.png")
    md.insert(2, "![smallest angle against the triangle budget](budget.png)\n")
    # verdicts
    win = tie = loss = 0
    at_win = at_loss = 0
    at_close = 0
    nb = 0
    share_lower = 0
    share_diff = []
    details = []
    for name, budgets, table in verdict_data:
        for B in budgets:
            if not all(table[(v, p, B)]["stopped"] == "budget" for v, p in BUDGET_CONFIGS[:3]):
                continue    # a run finished under this budget: not a budget comparison
            o = table[("ordered", "midpoint", B)]["min_free"]
            u = table[("non-ordered", "midpoint", B)]["min_free"]
            a = table[("all-triangles", "midpoint", B)]["min_free"]
            nb += 1
            bo = table[("ordered", "midpoint", B)]["bad_frac"]
            bu = table[("non-ordered", "midpoint", B)]["bad_frac"]
            share_lower += bo < bu
            share_diff.append(100 * (bo - bu))
            if o > u + 1e-9:
                win += 1
            elif abs(o - u) <= 1e-9:
                tie += 1
            else:
                loss += 1
                details.append(f"{name} at {B}: ordered {o:.2f} < non-ordered {u:.2f}")
            if a >= o - DROP_TOL:
                at_close += 1
            if a > o + 1e-9:
                at_win += 1
            elif a < o - 1e-9:
                at_loss += 1
    meas = (f"over the {nb} budgets on {', '.join(c for c in cases)} at which the three midpoint "
            "runs were all stopped by the budget: ordered midpoint "
            f"has the larger smallest angle {win} times, equal {tie}, smaller {loss} times "
            "than non-ordered midpoint" + (" (" + "; ".join(details[:6]) + ")" if details else "")
            + f". By the other measure, the share of bad triangles, ordered is lower only "
              f"{share_lower} of {nb} times (ordered minus non-ordered: "
              f"{min(share_diff, default=float('nan')):+.1f} to "
              f"{max(share_diff, default=float('nan')):+.1f} percentage points): the ordered "
              "variant buys the best worst angle, not fewer bad triangles.")
    md.append(R.claim("sec. 6, remark 2", "The ordered algorithm can be parameterised to "
                      "produce the best mesh for a maximum number of allowable triangles.",
                      meas, "confirmed" if loss == 0 else
                      ("qualified" if win > loss else "refuted"), 6))
    meas = (f"all-triangles midpoint against ordered midpoint at the same {nb} budgets: larger "
            f"smallest angle {at_win} times, smaller {at_loss} times, within {DROP_TOL:g} "
            f"degrees or better {at_close} times.")
    md.append(R.claim("sec. 7", "The all-triangles algorithm also tends to produce the best "
                      "mesh for a maximum number of allowable triangles.", meas,
                      "confirmed" if at_close >= 0.75 * nb else
                      ("qualified" if at_close >= 0.5 * nb else "refuted"), 6))
    R.budget_overshoot = overs
    R.budget_incomplete = incomplete_ok
    R.sections.append("\n".join(md))
