"""Vertex counts of lepp's quality meshes against Triangle's on the development set.

    python benchmarks/bench_vertices.py [--angles 20 25 28 30] [--cases coast8 ...]
        [--variants ordered ...] [--points midpoint ...] [--cleanup on off]
        [--budget 20] [--check]

For every input of benchmarks/devset.py and every angle e: Triangle's
``triangle.triangulate(d, 'pq<e>')`` and lepp's ``triangulate(..., min_angle=e,
variant=v, point=p)`` for every variant and every point rule lepp accepts (the keys of
``lepp.refine2d._POINTS``), with and without the cleanup after refinement
(``cleanup=True``, the default, and ``cleanup=False``, the paper's algorithms alone;
``--cleanup``), in the same run.  Counted: the vertices used by the output
triangles (an input vertex inside a hole, which both keep in their vertex arrays, is not
counted).  Reported: the ratio lepp / Triangle per input, the geometric mean per
variant, point rule and angle, the worst single input with more than 100 boundary
vertices (input vertices on segments), and whether every run finished "done"
(``m.report["stopped"]``; ``m.complete``).  Each lepp run has the budget
``max_vertices = budget x Triangle's count`` (default 20) so that a runaway run ends
(it is then "budget", not done).  ``--check`` also runs the independent shape checker
(``lepp.tri.check.check_shape``) on every lepp mesh: every triangle not exempt has all
its angles >= e, and every exemption is justified.

Writes benchmarks/results/vertices.json (per run: counts, ratio, stop reason, smallest
non-exempt angle, exempt counts, seconds, vertices removed by the cleanup and the
seconds it took).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _harness as H  # noqa: E402
import devset  # noqa: E402

VARIANTS = ("ordered", "non-ordered", "all-triangles")
ANGLES = (20.0, 25.0, 28.0, 30.0)


def used_vertices(tris):
    return int(len(np.unique(np.asarray(tris).reshape(-1))))


def run_triangle(d, e):
    import triangle
    t = {"vertices": d["vertices"], "segments": d["segments"]}
    if len(d["holes"]):
        t["holes"] = d["holes"]
    t0 = time.perf_counter()
    T = triangle.triangulate(t, f"pq{e:g}")
    if "triangles" not in T:
        raise RuntimeError(f"Triangle returned no triangles for {d['name']}")
    return used_vertices(T["triangles"]), time.perf_counter() - t0


def run_lepp(d, e, variant, point, budget, check, cleanup=True):
    import lepp
    t0 = time.perf_counter()
    m = lepp.triangulate(d["vertices"], d["segments"], d["holes"] if len(d["holes"]) else None,
                         min_angle=e, variant=variant, point=point, max_vertices=budget,
                         cleanup=cleanup)
    sec = time.perf_counter() - t0
    rep = m.report
    row = {"vertices": used_vertices(m.triangles), "stopped": rep.get("stopped"),
           "complete": bool(m.complete), "seconds": sec,
           "removed": rep.get("removed"), "cleanup_seconds": rep.get("cleanup_seconds"),
           "min_angle_non_exempt": rep.get("min_angle_non_exempt"),
           "exempt": rep.get("exempt"), "fallback": rep.get("fallback")}
    if check and rep.get("stopped") != "done":
        row["check"] = "ok"   # a run that did not finish promises nothing (shown as not done)
    elif check:
        from lepp.tri.check import check_shape
        try:
            r = check_shape(m.points, m.triangles, d["vertices"], d["segments"],
                            rep.get("exempt_triangles"), min_angle=e,
                            segments=m.segments)
            row["check"] = "ok" if r["min_angle_non_exempt"] >= e - 1e-6 else "angle"
        except Exception as exc:  # the checker's verdict, not a crash of the benchmark
            row["check"] = f"{type(exc).__name__}: {str(exc)[:80]}"
    return row


def main(argv=None):
    import lepp.refine2d as R
    ap = argparse.ArgumentParser()
    ap.add_argument("--angles", type=float, nargs="+", default=list(ANGLES))
    ap.add_argument("--cases", nargs="+", default=None)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS))
    ap.add_argument("--points", nargs="+", default=list(R._POINTS))
    ap.add_argument("--cleanup", nargs="+", choices=("on", "off"), default=["off", "on"])
    ap.add_argument("--budget", type=float, default=20.0)
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--out", default=str(H.RESULTS_DIR / "vertices.json"))
    args = ap.parse_args(argv)
    data = devset.inputs(args.cases)
    combos = [(v, p, c == "on") for v in args.variants for p in args.points
              for c in args.cleanup]
    rows = []
    t_start = time.perf_counter()
    for d in data:
        nb = devset.boundary_vertices(d)
        for e in args.angles:
            tv, tsec = run_triangle(d, e)
            for v, p, c in combos:
                r = run_lepp(d, e, v, p, int(args.budget * tv) + 100, args.check, c)
                r.update(case=d["name"], angle=e, variant=v, point=p, cleanup=c, triangle=tv,
                         triangle_seconds=tsec, boundary=nb, ratio=r["vertices"] / tv)
                rows.append(r)
            print(f"  {d['name']:22s} e={e:g}: Triangle {tv}, " +
                  ", ".join(f"{_label(v, p, c)} {r['ratio']:.3f}" +
                            ("" if r["stopped"] == "done" else f" ({r['stopped']})")
                            for (v, p, c), r in zip(combos, rows[-len(combos):])),
                  file=sys.stderr, flush=True)
    total = time.perf_counter() - t_start
    print(tables(rows, combos, args.angles))
    print(f"\n{len(data)} inputs, {len(rows)} lepp runs, {total:.0f} s")
    out = Path(args.out)
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps({"rows": rows, "git": _git(), "seconds": total}, indent=1,
                              default=str))


def _git():
    import subprocess
    try:
        head = subprocess.run(["git", "-C", str(H.REPO), "rev-parse", "HEAD"],
                              capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(H.REPO), "status", "--porcelain", "src"],
                               capture_output=True, text=True).stdout.strip()
        return {"head": head, "dirty_src": dirty}
    except OSError:
        return None


def _label(v, p, c):
    return f"{v[:3]}/{p[:3]}" + ("+clean" if c else "")


def tables(rows, combos, angles):
    md = []
    cases = list(dict.fromkeys(r["case"] for r in rows))
    by = {(r["case"], r["angle"], r["variant"], r["point"], r.get("cleanup", False)): r
          for r in rows}
    md.append("### Summary: geometric mean of lepp / Triangle vertices; worst input with "
              "> 100 boundary vertices; runs not done; cleanup's share of the lepp time\n")
    md.append("| variant | point | cleanup | " + " | ".join(f"e={e:g}" for e in angles) + " |")
    md.append("|---|---|---|" + "---|" * len(angles))
    for v, p, cl in combos:
        cells = []
        for e in angles:
            rs = [by[(c, e, v, p, cl)] for c in cases if (c, e, v, p, cl) in by]
            gm = math.exp(sum(math.log(r["ratio"]) for r in rs) / len(rs))
            big = [r for r in rs if r["boundary"] > 100]
            worst = max(big, key=lambda r: r["ratio"]) if big else None
            nd = sum(r["stopped"] != "done" for r in rs)
            bad = sum(r.get("check", "ok") != "ok" for r in rs)
            cell = f"**{gm:.3f}**"
            if worst is not None:
                cell += f"; max {worst['ratio']:.3f} ({worst['case']})"
            cell += f"; {'all done' if nd == 0 else f'{nd} not done'}"
            if bad:
                cell += f"; {bad} failed check"
            if cl:
                tc = sum(r.get("cleanup_seconds") or 0.0 for r in rs)
                tt = sum(r["seconds"] for r in rs)
                cell += f"; cleanup {100 * tc / tt:.0f}% of {tt:.2f} s"
            cells.append(cell)
        md.append(f"| {v} | {p} | {'on' if cl else 'off'} | " + " | ".join(cells) + " |")
    md.append("")
    for e in angles:
        md.append(f"### e = {e:g}: lepp / Triangle vertices per input\n")
        md.append("| input | boundary | Triangle | " +
                  " | ".join(_label(v, p, cl) for v, p, cl in combos) + " |")
        md.append("|---|---|---|" + "---|" * len(combos))
        for c in cases:
            r0 = next((by[(c, e, v, p, cl)] for v, p, cl in combos if (c, e, v, p, cl) in by),
                      None)
            if r0 is None:
                continue
            cells = []
            for v, p, cl in combos:
                r = by.get((c, e, v, p, cl))
                s = f"{r['ratio']:.3f}"
                if r["stopped"] != "done":
                    s += f" ({r['stopped'].split(':')[0]})"
                if r.get("check", "ok") != "ok":
                    s += " CHECK"
                cells.append(s)
            md.append(f"| {c} | {r0['boundary']} | {r0['triangle']} | " + " | ".join(cells) + " |")
        md.append("")
    return "\n".join(md)


if __name__ == "__main__":
    main()
