"""Section 5 of the 2D paper report: the three variants and two point rules on the benchmark
set, against Triangle; the claims on ordered vs non-ordered, size, theorem 1 and all-triangles."""
from __future__ import annotations

from lepp.report.common import (ANGLE_TOL, CONFIGS, E, EXEMPT_NOTE, REL_TOL, SIZE_TOL, _f, _lepp,
                                _lstats, _table, _tri, _tri_switches, _tstats)
from lepp.report.stats import geometric_mean


def _gmean(x):
    return geometric_mean(x, empty=float("nan"))


def section_variants(R, inputs):
    reps = R.cfg["repeats"]
    md = ["## 5. Variants and point rules on the benchmark set\n",
          f"Every input at e = {E:g}: the three orders of the paper (ordered, non-ordered, "
          "all-triangles) with the paper's midpoint rule and with the terminal-centroid rule, "
          "and Triangle (`pq30`) on the same input. Times are the best of "
          f"{reps} warm calls (numba compiled beforehand; one call when a call takes over "
          "0.5 s). 'min angle' is over all triangles; 'outside exempt triangles' leaves out "
          "the triangles the mesh's report exempts from the bound (at a small input angle; "
          f"{EXEMPT_NOTE}); 'bad' counts the other triangles with an angle below e, "
          "'exempt' the exempt ones. "
          "'vs Triangle' is the ratio of vertex counts.\n"]
    res = {}
    for name, ex in inputs.items():
        rows = []
        T, tt = _tri(ex, repeats=reps)
        ts = _tstats(T, ex) if T is not None else None
        for var, pt in CONFIGS:
            m, dt = _lepp(ex, repeats=reps, variant=var, point=pt)
            s = _lstats(m, ex)
            s["seconds"] = dt
            res[(name, var, pt)] = s
            if name == "coastline" and (var, pt) in (("ordered", "midpoint"),
                                                    ("ordered", "centroid")):
                R.meshes[("coastline", var, pt)] = m
            stop = s["stopped"] + (f"; fallback: {s['fallback']}" if s["fallback"] else "")
            rows.append([var, pt, s["vertices"], s["triangles"], _f(s["min_angle"]),
                         _f(s["min_free"]), s["bad"], s["exempt"], _f(1e3 * dt, 1),
                         _f(s["vertices"] / ts["vertices"], 3) if ts else "-", stop])
        if ts is not None:
            res[(name, "triangle", "")] = dict(ts, seconds=tt)
            rows.append(["Triangle", _tri_switches(E), ts["vertices"], ts["triangles"],
                         _f(ts["min_angle"]), _f(ts["min_free"]), ts["bad"], "-", _f(1e3 * tt, 1),
                         "1", "-"])
        md.append(f"### {name}: {ex['description']}\n")
        md.append(f"{len(ex['vertices'])} input vertices, {len(ex['segments'])} segments.\n")
        md.append(_table(["variant", "point", "vertices", "triangles", "min angle",
                          "min angle outside exempt triangles", "bad", "exempt", "time (ms)",
                          "vs Triangle", "stopped"], rows))
        md.append("")
    R.bench = res
    names = list(inputs)
    # ------------------------------------------------ ordered vs non-ordered
    lines = []
    worst = 0.0
    within = 0
    total = 0
    for pt in ("midpoint", "centroid"):
        for name in names:
            o = res[(name, "ordered", pt)]
            u = res[(name, "non-ordered", pt)]
            if not (o["pure"] and u["pure"]):
                lines.append(f"{name}/{pt}: ordered {o['stopped']}"
                             + (" with fallback" if o["fallback"] else "")
                             + f", non-ordered {u['stopped']}"
                             + (" with fallback" if u["fallback"] else "")
                             + f" ({o['vertices']} vs {u['vertices']} vertices)")
                total += 1
                continue
            r = u["vertices"] / o["vertices"]
            total += 1
            if abs(r - 1.0) <= REL_TOL:
                within += 1
            worst = max(worst, abs(r - 1.0))
    ratios = {pt: [res[(n, "non-ordered", pt)]["vertices"] / res[(n, "ordered", pt)]["vertices"]
                   for n in names] for pt in ("midpoint", "centroid")}
    dmin = {pt: [res[(n, "non-ordered", pt)]["min_free"] - res[(n, "ordered", pt)]["min_free"]
                 for n in names] for pt in ("midpoint", "centroid")}
    meas = (f"non-ordered / ordered vertex count over the {len(names)} inputs: midpoint "
            f"{min(ratios['midpoint']):.3f} to {max(ratios['midpoint']):.3f} (geometric mean "
            f"{_gmean(ratios['midpoint']):.3f}), centroid {min(ratios['centroid']):.3f} to "
            f"{max(ratios['centroid']):.3f} (geometric mean {_gmean(ratios['centroid']):.3f}); "
            f"{within} of {total} input/point pairs are within "
            f"{100 * REL_TOL:g} % ; smallest-angle differences (non-ordered minus ordered, away "
            f"from exempt triangles): midpoint {min(dmin['midpoint']):+.2f} to "
            f"{max(dmin['midpoint']):+.2f}, centroid {min(dmin['centroid']):+.2f} to "
            f"{max(dmin['centroid']):+.2f} degrees.")
    if lines:
        meas += " Not both finished by themselves: " + "; ".join(lines) + "."
    md.append(R.claim("sec. 6, remark 1", "No relevant differences in the size and quality "
                      "of the output between the ordered and non-ordered algorithms for the "
                      "same e.", meas,
                      "confirmed" if within == total else
                      ("qualified" if within >= total / 2 else "refuted"), 5))
    # ------------------------------------------------ size against Triangle
    if R.have_tri:
        gm = {}
        for var, pt in CONFIGS:
            r = [res[(n, var, pt)]["vertices"] / res[(n, "triangle", "")]["vertices"]
                 for n in names if res[(n, var, pt)]["pure"]]
            gm[(var, pt)] = (_gmean(r), len(r))
        g0 = gm[("ordered", "midpoint")][0]
        best = min(gm, key=lambda k: gm[k][0])
        meas = ("geometric mean of lepp / Triangle vertex counts over the inputs each variant "
                "finished by itself: " + "; ".join(f"{v} {p} {g:.3f} ({c} inputs)"
                                         for (v, p), (g, c) in gm.items())
                + f". The paper's algorithm (ordered, midpoint) is at {g0:.3f}; the best "
                  f"variant is {best[0]} {best[1]} at {gm[best][0]:.3f}. Tolerance for "
                  f"'analogous': {100 * SIZE_TOL:g} %.")
        verdict = ("confirmed" if abs(g0 - 1.0) <= SIZE_TOL else
                   ("qualified" if abs(gm[best][0] - 1.0) <= SIZE_TOL or gm[best][0] < 1 else
                    "refuted"))
        md.append(R.claim("sec. 3 and 8", "The LEPP triangulations are of analogous size and "
                          "quality as those of the circumcentre algorithm (Ruppert): size-optimal "
                          "in practice.", meas, verdict, 5))
    # ------------------------------------------------ theorem 1
    fails = []
    okc = 0
    cnt = 0
    for name in names:
        for var, pt in CONFIGS:
            s = res[(name, var, pt)]
            cnt += 1
            if s["pure"] and s["min_free"] >= E - ANGLE_TOL:
                okc += 1
            else:
                fails.append(f"{name} {var} {pt}: {s['stopped']}"
                             + (f" after the fallback '{s['fallback']}'" if s["fallback"] else "")
                             + f", {s['vertices']} vertices, {s['bad']} bad, smallest angle "
                             f"outside exempt triangles {s['min_free']:.2f}")
    meas = (f"{okc} of {cnt} runs (inputs x variants x point rules) finish by themselves (no "
            f"fallback) with every angle outside exempt triangles >= {E:g} degrees." +
            (" The others: " + "; ".join(fails) + "." if fails else ""))
    md.append(R.claim("sec. 3, theorem 1", "Repeated Backward-LE-Delaunay-Improvement of the "
                      "triangles with smallest angle below 30 degrees produces a triangulation "
                      "with smallest angle >= 30 degrees.", meas,
                      "confirmed" if not fails else
                      ("qualified" if okc > cnt / 2 else "refuted"), 5))
    # ------------------------------------------------ all-triangles
    fb = [n for n in names if res[(n, "all-triangles", "midpoint")]["fallback"]]
    meas = (f"all-triangles with the midpoint rule finished by rounds alone on "
            f"{len(names) - len(fb)} of {len(names)} inputs; on " +
            (", ".join(fb) if fb else "none") +
            " the rounds stopped improving and lepp finished with its ordered centroid "
            "safeguard. With the centroid rule: " +
            ", ".join(f"{n} {res[(n, 'all-triangles', 'centroid')]['stopped']}" for n in names)
            + ".")
    md.append(R.claim("sec. 7", "The all-triangles algorithm (all current bad triangles "
                      "processed together, round by round) produces quality triangulations.",
                      meas, "confirmed" if not fb else "qualified", 5))
    R.sections.append("\n".join(md))
