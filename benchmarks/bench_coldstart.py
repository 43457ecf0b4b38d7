"""Cold start of lepp's first mesh (issue 11, item 3), measured in fresh subprocesses.

The workload is the quick start's: ``import lepp``, the CDT of
``lepp.examples.get("square_with_hole")`` and its quality mesh at min_angle 30.  Three
starts, each a new Python process:

* **cold**: an empty ``NUMBA_CACHE_DIR`` (a fresh environment);
* **cached**: the same cache directory again;
* **upgrade**: every kernel source file's *content* changed (a comment appended: numba
  0.68 stamps its cache by a hash of the source file), same cache directory.

The source tree is copied to a temporary directory first (the upgrade edits the copy,
never the working tree).  For every start: wall time of import / CDT / refinement, the
process's CPU time, the load average before and after, the number of kernels compiled
and whether the notice appeared; for the cold start also the compile time per kernel
(numba's ``numba:compile`` events: total including callees and self time, so the self
times add up to the whole).  The machine is shared: report the load with the figures.

    python benchmarks/bench_coldstart.py [--src PATH] [--json OUT]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent

CHILD = r'''
import json, os, resource, sys, time
from numba.core import event
stack, rows = [], []
class L(event.Listener):
    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        stack.append([f.__module__ + "." + f.__qualname__, time.perf_counter(), 0.0])
    def on_end(self, ev):
        name, t0, child = stack.pop()
        tot = time.perf_counter() - t0
        if stack:
            stack[-1][2] += tot
        rows.append((name, tot, tot - child, len(stack)))
event.register("numba:compile", L())
load0 = os.getloadavg()[0]
t0 = time.perf_counter()
import lepp, lepp.examples
t1 = time.perf_counter()
d = lepp.examples.get("square_with_hole")
m = lepp.triangulate(d["vertices"], d["segments"], d["holes"])
t2 = time.perf_counter()
q = lepp.triangulate(d["vertices"], d["segments"], d["holes"], min_angle=30)
t3 = time.perf_counter()
ru = resource.getrusage(resource.RUSAGE_SELF)
rc = resource.getrusage(resource.RUSAGE_CHILDREN)   # helper processes (waited for)
print(json.dumps({"import": t1 - t0, "cdt": t2 - t1, "refine": t3 - t2, "total": t3 - t0,
                  "cpu": ru.ru_utime + ru.ru_stime,
                  "cpu_helpers": rc.ru_utime + rc.ru_stime, "load_before": load0,
                  "load_after": os.getloadavg()[0], "compiles": rows,
                  "complete": bool(q.complete), "triangles": int(len(q.triangles))}))
'''

NOTICE = "lepp: compiling kernels for first use"


def run_once(src, cache):
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(cache))
    env.pop("LEPP_NO_COMPILE_NOTICE", None)
    r = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True)
    if r.returncode:
        raise RuntimeError(r.stderr)
    out = json.loads(r.stdout.strip().splitlines()[-1])
    out["notice"] = NOTICE in r.stderr
    return out


def upgrade(src):
    """Change the content of every kernel source file under src/lepp."""
    n = 0
    for p in (Path(src) / "lepp").rglob("*.py"):
        text = p.read_text()
        if "njit" in text:
            p.write_text(text + "\n# upgraded\n")
            n += 1
    return n


def per_kernel(rows):
    agg = {}
    for name, tot, self_, depth in rows:
        a = agg.setdefault(name, [0, 0.0, 0.0, depth == 0])
        a[0] += 1
        a[1] += tot
        a[2] += self_
        a[3] = a[3] or depth == 0
    return sorted(agg.items(), key=lambda kv: -kv[1][2])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--src", default=str(REPO / "src"), help="the src directory to measure")
    ap.add_argument("--json", default=None)
    ap.add_argument("--no-upgrade", action="store_true")
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="lepp-cold-"))
    try:
        src = tmp / "src"
        shutil.copytree(a.src, src, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
        cache = tmp / "cache"
        cache.mkdir()
        res = {"cold": run_once(src, cache), "cached": run_once(src, cache)}
        if not a.no_upgrade:
            res["upgraded_files"] = upgrade(src)
            res["upgrade"] = run_once(src, cache)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{'start':8} {'import':>7} {'CDT':>7} {'refine':>7} {'total':>7} {'CPU':>7} "
          f"{'helpers':>7} {'load':>9} {'kernels':>7} notice")
    for k in ("cold", "cached", "upgrade"):
        if k not in res:
            continue
        r = res[k]
        print(f"{k:8} {r['import']:7.2f} {r['cdt']:7.2f} {r['refine']:7.2f} {r['total']:7.2f} "
              f"{r['cpu']:7.2f} {r.get('cpu_helpers', 0.0):7.2f} {r['load_before']:4.1f}-{r['load_after']:<4.1f} "
              f"{len(r['compiles']):7d} {'yes' if r['notice'] else 'no'}")
    print("\ncold start, compile time per function (s; total includes callees; "
          "* = called from Python):")
    for name, (n, tot, self_, top) in per_kernel(res["cold"]["compiles"]):
        if self_ >= 0.3 or top:
            print(f"  {self_:6.2f} self {tot:6.2f} total x{n} {'*' if top else ' '} {name}")
    print(f"  sum of self times {sum(r[2] for r in res['cold']['compiles']):.2f} s over "
          f"{len(res['cold']['compiles'])} compilations")
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
