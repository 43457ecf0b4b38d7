"""The 2D report: the claims of Rivara's paper (sections 2-8) beside what lepp measures.

``run(out_dir)`` reruns every experiment, writes ``paper-2d.md`` and its PNG figures into
``out_dir`` and returns the path of the markdown file.  Every number in the text is
computed during the run.  ``run(out_dir, quick=True)`` does the same on smaller inputs
(for the tests).  Shewchuk's Triangle (the ``triangle`` package) is the peer when it is
installed; without it the comparisons are left out and the report says so.

From the shell::

    python -m lepp.report.paper2d --out docs/paper-2d [--quick]

matplotlib is needed for the figures (``pip install lepp[plot]``); it is imported inside
the functions that draw.

This module is the driver: one module per experiment does the work (``trace``: figures 7
and 8; ``linear``: the linear law; ``variants``; ``budget``; ``aspect``: figure 6;
``pictures``: figures 3-5; ``coastline``; ``odd``), on what they share (``common``,
``draw``) and the statistics shared with the benchmarks (``stats``).
"""
from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time

import numpy as np

import lepp
from lepp import examples
from lepp.examples import synthetic_coastline
from lepp.report.aspect import section_aspect
from lepp.report.budget import section_budget
from lepp.report.coastline import section_coastline
from lepp.report.common import CONFIGS, E, _Report, _lepp, _table, _tri_switches
from lepp.report.linear import section_linear
from lepp.report.odd import section_odd
from lepp.report.pictures import section_pictures
from lepp.report.trace import section_trace
from lepp.report.variants import section_variants

__all__ = ["run", "main"]


def _inputs(cfg, have_tri):
    out = {}
    for name in cfg["bench"]:
        if name == "A" and not have_tri:
            continue
        out[name] = examples.get(name)
    out["coastline"] = synthetic_coastline(cfg["coast_levels"])
    return out


def _warm_up(R):
    """Compile (or load from numba's cache) every kernel; returns the first call's time."""
    ex = examples.square(40)
    t = time.perf_counter()
    _lepp(ex, variant="ordered", trace=True)
    first = time.perf_counter() - t
    for var, pt in CONFIGS:
        _lepp(ex, variant=var, point=pt, trace=True)
        _lepp(ex, variant=var, point=pt, max_triangles=60)
    _lepp(ex, criterion="aspect")
    lepp.triangulate(ex["vertices"], ex["segments"])
    return first


def _config(quick):
    if quick:
        return {"quick": True, "sq_n": 80, "linear_ns": [40, 80, 120, 160, 200],
                "bench": ["square40", "A", "l_shape", "interior_edge", "minimal_polygon"],
                "coast_levels": 4, "repeats": 1, "n_budgets": 4, "tri_samples": 12,
                "trace_tri_samples": None,
                "coast_es": [25.0, 30.0]}
    return {"quick": False, "sq_n": 400, "linear_ns": list(range(40, 801, 40)),
            "bench": examples.benchmark_set() + ["minimal_polygon"],
            "coast_levels": 8, "repeats": 3, "n_budgets": 10, "tri_samples": 40,
            "trace_tri_samples": None,
            "coast_es": [20.0, 25.0, 27.0, 28.0, 29.0, 30.0]}


def _versions(have_tri):
    out = {"python": platform.python_version(), "numpy": np.__version__,
           "lepp": getattr(lepp, "__version__", "?")}
    try:
        import numba
        out["numba"] = numba.__version__
    except ImportError:
        pass
    try:
        import matplotlib
        out["matplotlib"] = matplotlib.__version__
    except ImportError:
        pass
    if have_tri:
        try:
            from importlib.metadata import version
            out["triangle"] = version("triangle")
        except Exception:
            out["triangle"] = "?"
    try:
        here = os.path.dirname(os.path.abspath(__file__))
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here,
                             capture_output=True, text=True, timeout=5)
        if rev.returncode == 0:
            out["git"] = rev.stdout.strip()
            st = subprocess.run(["git", "status", "--porcelain", "--", "."], cwd=here + "/..",
                                capture_output=True, text=True, timeout=5)
            dirty = [ln for ln in st.stdout.splitlines() if "report/" not in ln]
            if dirty:
                out["git"] += f" (+ {len(dirty)} uncommitted changes in src/lepp)"
    except Exception:
        pass
    return out


def run(out_dir, quick=False, log=None):
    """Regenerate the report into out_dir; returns the path of paper-2d.md."""
    t_all = time.perf_counter()
    log = log or (lambda msg: None)
    os.makedirs(out_dir, exist_ok=True)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise ImportError("the report draws its figures with matplotlib: "
                          "pip install lepp[plot]") from None
    try:
        import triangle  # noqa: F401
        have_tri = True
    except ImportError:
        have_tri = False
    cfg = _config(quick)
    R = _Report(out_dir, cfg, have_tri, log)
    t = time.perf_counter()
    R.cold = _warm_up(R)
    R.section_seconds["warm-up"] = time.perf_counter() - t
    inputs = _inputs(cfg, have_tri)
    steps = [("figures 7 and 8", lambda: section_trace(R)),
             ("linear law", lambda: section_linear(R)),
             ("variants", lambda: section_variants(R, inputs)),
             ("budget", lambda: section_budget(R, inputs)),
             ("aspect ratio", lambda: section_aspect(R)),
             ("pictures", lambda: section_pictures(R, inputs)),
             ("coastline", lambda: section_coastline(R, inputs)),
             ("odd behaviour", lambda: section_odd(R))]
    for name, fn in steps:
        log(f"report: {name} ...")
        t = time.perf_counter()
        fn()
        R.section_seconds[name] = time.perf_counter() - t
    total = time.perf_counter() - t_all
    md_path = os.path.join(out_dir, "paper-2d.md")
    with open(md_path, "w") as fh:
        fh.write(_assemble(R, total))
    return md_path


def _assemble(R, total):
    cfg = R.cfg
    v = _versions(R.have_tri)
    head = ["# lepp against Rivara's paper: 2D (sections 2-8)\n",
            "Generated by `lepp.report.paper2d.run` (`python -m lepp.report.paper2d --out DIR`"
            + (", quick mode: smaller inputs" if cfg["quick"] else "") + "). Every number below "
            "is computed by that run; nothing is typed in by hand. The paper is Rivara, \"New "
            "LEPP-algorithms for quality polygon and volume triangulation: implementation "
            "issues and practical behavior\".\n",
            "## 1. Setup\n",
            "- versions: " + ", ".join(f"{k} {val}" for k, val in v.items()),
            f"- machine: {platform.machine()}, {os.cpu_count()} logical CPUs, {platform.system()}",
            "- peer: " + ("Shewchuk's Triangle through the `triangle` package, switches "
                           f"`{_tri_switches(E)}` (plus `a` for area bounds, `S` to stop after "
                           "k Steiner points)" if R.have_tri else
                           "**Triangle is not installed: every comparison with it is left out**"),
            f"- e = {E:g} degrees throughout unless said otherwise; lepp defaults otherwise.",
            f"- wall time of the whole report: {total:.1f} s (" + ", ".join(
                f"{k} {s:.1f} s" for k, s in R.section_seconds.items()) + ")",
            f"- figures: {len(R.figs.sizes)} PNG files, largest "
            f"{max(R.figs.sizes.values()) / 1024:.0f} KiB" if R.figs.sizes else "",
            ""]
    summ = ["## Summary: the paper's claims and what was measured\n",
            _table(["#", "where", "claim", "verdict", "details"],
                   [[i + 1, c["where"], c["claim"], f"**{c['verdict']}**", f"section {c['section']}"]
                    for i, c in enumerate(R.claims)]),
            "",
            "Verdicts: *confirmed* (the measurement agrees within the stated tolerance), "
            "*qualified* (agrees only in part, or only with a safeguard or another point rule), "
            "*refuted* (the measurement contradicts it).\n"]
    return "\n".join(head[:2] + summ + head[2:] + R.sections) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m lepp.report.paper2d",
                                 description="Regenerate the 2D paper report.")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--quick", action="store_true", help="smaller inputs (a test run)")
    args = ap.parse_args(argv)
    t = time.perf_counter()
    path = run(args.out, quick=args.quick, log=lambda m: print(m, file=sys.stderr, flush=True))
    print(f"{path} ({time.perf_counter() - t:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
