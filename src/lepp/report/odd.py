"""Section 9 of the 2D paper report: odd behaviour noticed during the run."""
from __future__ import annotations

from lepp.report.aspect import _aspect_repro
from lepp.report.common import E


def section_odd(R):
    md = ["## 9. Odd behaviour noticed in this run\n"]
    items = []
    if getattr(R, "aspect_violation", None):
        above, still, amax, bound = R.aspect_violation
        ra, rb = _aspect_repro()
        items.append(
            f"**The aspect-ratio bound is not enforced.** With `criterion=\"aspect\", "
            f"min_angle={E:g}` on the square, {above} triangles have aspect ratio above "
            f"{bound:.4f} (largest {amax:.3f}) while `report['still_bad']` is {still}; the "
            "output meets the angle bound e instead. A triangle that is bad by aspect ratio "
            "but has no angle below e seems to be taken as 'exempt' (\"every small corner lies "
            "in a small input angle\" holds vacuously when it has no small corner). "
            f"Reproducer (this run printed `{ra} {rb}`):\n\n"
            "```python\nimport numpy as np, lepp\nfrom lepp import examples\n"
            "ex = examples.square(40)\n"
            "m = lepp.triangulate(ex['vertices'], ex['segments'], min_angle=30, "
            "criterion='aspect')\n"
            "P = m.points[m.triangles]\n"
            "l2 = np.stack([((P[:, (k+1) % 3] - P[:, k])**2).sum(1) for k in range(3)], 1)\n"
            "d1, d2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]\n"
            "asp = l2.max(1) / np.abs(d1[:, 0]*d2[:, 1] - d1[:, 1]*d2[:, 0])\n"
            "print((asp > 2).sum(), m.report['still_bad'])\n```\n")
    if R.budget_overshoot:
        worst = max(R.budget_overshoot, key=lambda o: o[4] - o[3])
        name, var, pt, B, got = worst
        call = (f"lepp.triangulate(ex['vertices'], ex['segments'], ex['holes'], "
                f"min_angle={E:g}, variant='{var}', point='{pt}', max_triangles={B})")
        items.append(
            f"**`max_triangles` can be exceeded.** {len(R.budget_overshoot)} budget runs "
            f"returned more triangles than allowed; the largest excess is {got - B} "
            f"({name}, {var} {pt}: max_triangles={B} gave {got}). The budget seems to be "
            "tested before an insertion, which can add two triangles. Reproducer: `" + call +
            "` with `ex` the " + name + " input of the report.\n")
    if R.budget_incomplete:
        items.append(
            f"**`complete=False` with nothing bad.** {len(R.budget_incomplete)} budget runs "
            "report `stopped='budget'`, `complete=False` and `still_bad=0` at once (the budget "
            "was reached by the insertion that fixed the last bad triangle; the mesh is the "
            "complete one), e.g. " +
            ", ".join(f"{n} {v} {p} max_triangles={b}" for n, v, p, b in R.budget_incomplete[:3])
            + ".\n")
    runs = [(n, v, p, 30.0, s) for (n, v, p), s in R.bench.items() if p]
    if getattr(R, "linear", None):
        ns, data, _ = R.linear
        for k, lst in data.items():
            if k == "Triangle":
                continue
            for n, s in zip(ns, lst):
                runs.append((f"square{n}", k.replace("lepp ", ""), "", None, s))
    fbs = {}
    for n, v, p, _, s in runs:
        if s.get("fallback"):
            fbs.setdefault(s["fallback"], []).append(f"{n} {v} {p}".strip())
    for text, who in fbs.items():
        items.append(f"**Fallback '{text}'** was needed in {len(who)} runs: "
                     + ", ".join(who[:12]) + (", ..." if len(who) > 12 else "")
                     + ". These are counted as not finished by the algorithm itself. "
                     "An all-triangles trace then mixes one row per round with one row per "
                     "insertion of the fallback.\n")
    stalls = [(n, v, p, s) for n, v, p, _, s in runs if s["stopped"] != "done"]
    if stalls:
        items.append(
            f"**{len(stalls)} runs did not finish.** " + "; ".join(
                f"{n} {v} {p}".strip() + f": '{s['stopped']}' after {s['vertices']} vertices, "
                f"{s['bad']} bad triangles left" for n, v, p, s in stalls[:10]) +
            (" ..." if len(stalls) > 10 else "") + ".\n")
    mism = [(n, v, p, s) for n, v, p, _, s in runs
            if s.get("report_inserted") is not None and s["report_inserted"] != s["inserted"]]
    if mism:
        items.append("**`report['inserted']` differs from the vertices added** in " + "; ".join(
            f"{n} {v} {p}: report {s['report_inserted']}, counted {s['inserted']}"
            for n, v, p, s in mism[:5]) + ".\n")
    exm = [(n, v, p, s) for n, v, p, _, s in runs
           if s["exempt"] and s.get("report_min_angle") is not None]
    if exm:
        n, v, p, s = exm[0]
        items.append(f"`report['min_angle']` is over all triangles, including those at small "
                     f"input angles (e.g. {n}: {s['report_min_angle']:.4f} degrees, while the "
                     f"smallest angle outside the {s['exempt']} exempt triangles is {s['min_free']:.2f}); "
                     "this is by design but easy to misread.\n")
    items.append(f"Cold start: the first triangulate call of this process took "
                 f"{R.cold:.2f} s (numba compilation, or loading its on-disk cache).\n")
    md += [f"{i + 1}. {t}" for i, t in enumerate(items)]
    R.sections.append("\n".join(md))
