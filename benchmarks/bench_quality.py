"""Quality meshes of the benchmark-set examples: lepp's six variant x point
combinations against Triangle's -pq<e>Q, for several minimum angles.

    python benchmarks/bench_quality.py [--angles 20 25 28 30] [--repeats 3]
                                       [--cases square40 A ...]

For each angle e and each case: Triangle's output vertex count and smallest
angle for ``pq<e>Q``; for every lepp combination (variant ordered /
non-ordered / all-triangles x point midpoint / centroid) its vertex count,
smallest angle, ``report["stopped"]`` and the verdict of
``lepp.tri.check.check_mesh`` (with ``min_angle=e``); the vertex-count
ratio lepp / Triangle per case and its geometric mean over the set per
combination and angle.  Wall times (median of ``--repeats`` warm samples,
all seven contenders interleaved; each sample averages enough back-to-back
calls to last >= 50 ms) are shown side by side, with the same ratios and
geometric means.  Prints markdown tables (one per angle, then the
summaries) and writes benchmarks/results/quality.json.
"""
from __future__ import annotations

import argparse
import hashlib
import subprocess
import sys

import _harness as H
from bench_cdt import load_checker, triangle_input

VARIANTS = ("ordered", "non-ordered", "all-triangles")
POINTS = ("midpoint", "centroid")
COMBOS = [(v, p) for v in VARIANTS for p in POINTS]
DEFAULT_ANGLES = (20.0, 25.0, 28.0, 30.0)


def combo_name(variant, point):
    return f"{variant}+{point}"


def angle_switch(e):
    """``e`` in a form Triangle's switch parser reads (no exponent)."""
    return format(float(e), "f").rstrip("0").rstrip(".")


def min_angle_deg(points, triangles):
    """Smallest interior angle (degrees) of a triangle mesh (the same formula for both
    meshes: lepp.report.stats.min_angle, shared with the paper report)."""
    return H.min_angle(points, triangles)


def run_triangle(pslg, e, area=None):
    import triangle
    opts = f"pq{angle_switch(e)}"
    if area is not None:
        opts += f"a{format(float(area), '.12f')}"
    return triangle.triangulate(triangle_input(pslg), opts + "Q")


def run_lepp(triangulate, pslg, e, variant, point, area=None, **kw):
    segments = pslg["segments"] if len(pslg["segments"]) else None
    holes = pslg["holes"] if len(pslg["holes"]) else None
    return triangulate(pslg["vertices"], segments, holes, min_angle=e, max_area=area,
                       variant=variant, point=point, **kw)


def check_lepp(check_mesh, mesh, pslg, e):
    """``(passed, detail)`` of check_mesh with the angle bound ``e``."""
    try:
        check_mesh(mesh.points, mesh.triangles, input_vertices=pslg["vertices"],
                   input_segments=pslg["segments"], segments=mesh.segments,
                   area=pslg["area"], min_angle=e,
                   angle_exempt=mesh.report.get("small_input_angle_triangles"),
                   collinear_tol=1e-12)
    except Exception as exc:
        return False, H.describe_error(exc)[:300]
    return True, ""


def source_state():
    """HEAD plus what is uncommitted under src/ (others edit it in parallel, so
    ``git describe --dirty`` alone does not say which code was measured)."""
    def git(*a):
        try:
            return subprocess.run(["git", "-C", str(H.REPO), *a], capture_output=True,
                                  text=True, timeout=30).stdout
        except (OSError, subprocess.SubprocessError):
            return ""
    diff = git("diff", "HEAD", "--", "src")
    return {"head": git("rev-parse", "HEAD").strip() or None,
            "src_modified": git("diff", "HEAD", "--name-only", "--", "src").split(),
            "src_untracked": git("ls-files", "--others", "--exclude-standard", "--",
                                 "src").split(),
            "src_diff_sha1": hashlib.sha1(diff.encode()).hexdigest() if diff else None}


geomean = H.geometric_mean


def measure_case(triangulate, check_mesh, pslg, e, repeats):
    """All contenders on one case at one angle."""
    fns = {"triangle": lambda: run_triangle(pslg, e)}
    if triangulate is not None:
        for v, p in COMBOS:
            fns[combo_name(v, p)] = (lambda v=v, p=p: run_lepp(triangulate, pslg, e, v, p))
    number = {}
    for k, fn in fns.items():
        try:
            fn()                      # warm up (JIT) before calibrating
            number[k] = H.autorange(fn)
        except Exception:
            number[k] = 1             # interleaved() records the error
    timing = H.interleaved(fns, repeats=repeats, warmup=1, number=number)

    rec = {}
    tr = timing["triangle"]
    if "error" in tr:
        rec["triangle"] = {"error": tr["error"]}
    else:
        out = tr["result"]
        rec["triangle"] = {
            "vertices": len(out["vertices"]), "triangles": len(out["triangles"]),
            "min_angle": min_angle_deg(out["vertices"], out["triangles"]),
            "median_s": tr["median"], "times_s": tr["times"],
            "calls_per_sample": tr["number"]}
    t_tri = rec["triangle"]
    rec["lepp"] = {}
    for v, p in COMBOS:
        name = combo_name(v, p)
        res = timing.get(name)
        if res is None:
            continue
        if "error" in res:
            rec["lepp"][name] = {"error": res["error"]}
            continue
        m = res["result"]
        r = {"vertices": len(m.points), "vertices_used": m.n_vertices,
             "triangles": len(m.triangles),
             "min_angle": m.report.get("min_angle"),
             "min_angle_measured": min_angle_deg(m.points, m.triangles),
             "stopped": m.report.get("stopped"), "complete": bool(m.complete),
             "still_bad": m.report.get("still_bad"),
             "small_input_angle_triangles": len(m.report.get("small_input_angle_triangles", [])),
             "median_s": res["median"], "times_s": res["times"],
             "calls_per_sample": res["number"]}
        if m.report.get("fallback"):
            r["fallback"] = m.report["fallback"]
        if check_mesh is not None:
            passed, detail = check_lepp(check_mesh, m, pslg, e)
            r["check"] = {"passed": passed, "detail": detail}
        r["vertex_ratio"] = H.ratio(r["vertices"], t_tri.get("vertices"))
        r["time_ratio"] = H.ratio(r["median_s"], t_tri.get("median_s"))
        rec["lepp"][name] = r
    return rec


def angle_table(res_e, lepp_err):
    rows = []
    for case, rec in res_e.items():
        tr = rec["triangle"]
        tms = tr.get("median_s")
        for v, p in COMBOS:
            name = combo_name(v, p)
            lp = rec["lepp"].get(name, {"error": lepp_err or "not run"})
            if "error" in lp:
                rows.append([case, name, H.fmt(tr.get("vertices"), "d", "n/a"), "n/a", "n/a",
                             H.fmt(tr.get("min_angle"), ".2f", "n/a"), "n/a",
                             "n/a", "n/a", H.fmt(None if tms is None else tms * 1e3, ".3g"),
                             "n/a", "n/a"])
                continue
            chk = lp.get("check")
            check = "not run" if chk is None else ("pass" if chk["passed"] else "FAIL")
            stopped = lp["stopped"]
            if lp.get("fallback"):
                stopped += " (fallback: " + lp["fallback"] + ")"
            rows.append([
                case, name, H.fmt(tr.get("vertices"), "d", "n/a"), lp["vertices"],
                H.fmt(lp["vertex_ratio"], ".3f", "n/a"),
                H.fmt(tr.get("min_angle"), ".2f", "n/a"), H.fmt(lp["min_angle"], ".2f"),
                stopped, check,
                H.fmt(None if tms is None else tms * 1e3, ".3g", "n/a"),
                H.fmt(lp["median_s"] * 1e3, ".3g"),
                H.fmt(lp["time_ratio"], ".2f", "n/a")])
    return H.markdown_table(
        ["case", "lepp variant+point", "Triangle verts", "lepp verts", "verts lepp/Tri",
         "Triangle min angle", "lepp min angle", "lepp stopped", "check",
         "Triangle ms", "lepp ms", "time lepp/Tri"], rows)


def summarise(results):
    """Geometric means per angle and combination."""
    summary = {}
    for e_key, res_e in results.items():
        summary[e_key] = {}
        for v, p in COMBOS:
            name = combo_name(v, p)
            recs = [rec["lepp"].get(name, {}) for rec in res_e.values()]
            recs = [r for r in recs if "error" not in r and r]
            summary[e_key][name] = {
                "cases": len(recs),
                "geomean_vertex_ratio": geomean([r["vertex_ratio"] for r in recs]),
                "geomean_time_ratio": geomean([r["time_ratio"] for r in recs]),
                "not_done": [c for c, rec in res_e.items()
                             if rec["lepp"].get(name, {}).get("stopped", "done") != "done"],
                "check_failed": [c for c, rec in res_e.items()
                                 if not rec["lepp"].get(name, {}).get("check",
                                                                      {"passed": True})["passed"]],
                "below_angle": [c for c, rec in res_e.items()
                                if (rec["lepp"].get(name, {}).get("min_angle") or 1e9)
                                < float(e_key)],
            }
    return summary


def summary_tables(summary):
    e_keys = list(summary)
    head = ["lepp variant+point"] + [f"e={k}" for k in e_keys]
    out = []
    for field, title, spec in (("geomean_vertex_ratio", "vertex count lepp / Triangle", ".3f"),
                               ("geomean_time_ratio", "wall time lepp / Triangle", ".2f")):
        rows = []
        for v, p in COMBOS:
            name = combo_name(v, p)
            rows.append([name] + [H.fmt(summary[k][name][field], spec, "n/a") for k in e_keys])
        out.append(f"## Geometric mean over the set of {title}\n\n"
                   + H.markdown_table(head, rows))
    rows = []
    for v, p in COMBOS:
        name = combo_name(v, p)
        cells = []
        for k in e_keys:
            s = summary[k][name]
            bits = []
            if s["not_done"]:
                bits.append("not done: " + ", ".join(s["not_done"]))
            if s["check_failed"]:
                bits.append("check FAIL: " + ", ".join(s["check_failed"]))
            if s["below_angle"]:
                bits.append("min angle < e: " + ", ".join(s["below_angle"]))
            cells.append("; ".join(bits) or "all done, all pass")
        rows.append([name] + cells)
    out.append("## Cases that did not finish or failed the check\n\n"
               + H.markdown_table(head, rows))
    return "\n\n".join(out)


def main(argv=None):
    from lepp import examples

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--angles", type=float, nargs="+", default=list(DEFAULT_ANGLES),
                    help="minimum angles in degrees (default 20 25 28 30)")
    ap.add_argument("--repeats", type=int, default=3, help="timed samples of each")
    ap.add_argument("--cases", nargs="*", default=None,
                    help="example names (default: the benchmark set)")
    args = ap.parse_args(argv)
    cases = args.cases or examples.benchmark_set()

    triangulate, lepp_err = H.load_lepp()
    check_mesh, check_err = load_checker()
    print(f"# Quality meshes of the benchmark set, median of {args.repeats} samples",
          flush=True)
    if lepp_err:
        print(f"lepp: not available ({lepp_err})", flush=True)
    if check_mesh is None:
        print(f"check: lepp.tri.check.check_mesh not available ({check_err})", flush=True)

    source_at_start = source_state()
    inputs = {}
    for name in cases:
        pslg = examples.get(name)
        inputs[name] = {"input_vertices": len(pslg["vertices"]),
                        "input_segments": len(pslg["segments"]),
                        "holes": len(pslg["holes"]), "area": pslg["area"]}
    results = {}
    for e in args.angles:
        e_key = format(e, "g")
        results[e_key] = {}
        for name in cases:
            pslg = examples.get(name)
            results[e_key][name] = measure_case(triangulate, check_mesh, pslg, e,
                                                args.repeats)
            print(f"e={e_key} {name}: done", flush=True)

    for e_key, res_e in results.items():
        print(f"\n## e = {e_key} degrees (Triangle -pq{angle_switch(float(e_key))}Q)\n")
        print(angle_table(res_e, lepp_err))
    summary = summarise(results)
    print()
    print(summary_tables(summary))
    for e_key, res_e in results.items():
        for case, rec in res_e.items():
            for name, lp in rec["lepp"].items():
                chk = lp.get("check")
                if chk and not chk["passed"]:
                    print(f"check failed, e={e_key} {case} {name}: {chk['detail']}")

    path = H.write_json("quality.json", {
        "repeats": args.repeats, "angles": args.angles, "lepp_error": lepp_err,
        "check_error": check_err, "source_at_start": source_at_start,
        "source_at_end": source_state(), "inputs": inputs,
        "results": results, "summary": summary})
    print(f"\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
