"""Delaunay tetrahedralization of uniform random points: lepp vs scipy (Qhull).

    python benchmarks/bench_delaunay3d.py [--n 1000000] [--repeats 3] [--seed 0]

Measures (see benchmarks/README.md): median wall time of warm runs, the two contenders
interleaved in the same process, and their ratio (target: lepp <= 0.25 x Qhull); the
CPU time of the same runs (the machine may be shared, and CPU time is what each
contender itself spent); peak memory of one call of each in a fresh subprocess; cold
start (import + first small call) with an empty and then a populated numba cache.
Prints a markdown table and writes benchmarks/results/delaunay3d.json.
"""
from __future__ import annotations

import argparse
import sys
import time

import _harness as H


def make_points(n, seed=0):
    import numpy as np
    return np.random.default_rng(int(seed)).random((int(n), 3))


def run_scipy(points):
    from scipy.spatial import Delaunay
    return Delaunay(points)


def run_lepp(points):
    import lepp
    return lepp.tetrahedralize(points)


def n_tets(result):
    if result is None:
        return None
    return len(result.simplices) if hasattr(result, "simplices") else len(result.tets)


def _cpu_timed(fn):
    """fn wrapped to also record the process CPU time of each call."""
    rec = []

    def call():
        c = time.process_time()
        out = fn()
        rec.append(time.process_time() - c)
        return out
    return call, rec


SCIPY_COLD = ("from scipy.spatial import Delaunay",
              "import numpy as np\npts = np.random.default_rng(0).random((100, 3))",
              "Delaunay(pts)")
LEPP_COLD = ("import lepp",
             "import numpy as np\npts = np.random.default_rng(0).random((100, 3))",
             "lepp.tetrahedralize(pts)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="number of points")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs of each")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-memory", action="store_true", help="skip the peak-memory runs")
    ap.add_argument("--no-cold", action="store_true", help="skip the cold-start runs")
    args = ap.parse_args(argv)

    print(f"# Delaunay tetrahedralization of {args.n} uniform random points "
          f"(seed {args.seed}), median of {args.repeats} warm runs", flush=True)
    points = make_points(args.n, args.seed)
    run_lepp(make_points(100, 1))          # compile / load the cache: not timed
    lepp_fn, lepp_cpu = _cpu_timed(lambda: run_lepp(points))
    scipy_fn, scipy_cpu = _cpu_timed(lambda: run_scipy(points))
    timing = H.interleaved({"lepp": lepp_fn, "scipy": scipy_fn}, repeats=args.repeats,
                           warmup=1)
    counts = {k: n_tets(v.get("result")) for k, v in timing.items()}
    for rec in timing.values():
        rec.pop("result", None)
    # the first CPU sample of each is the untimed warm-up run
    cpu = {"lepp": lepp_cpu[1:], "scipy": scipy_cpu[1:]}
    for name in cpu:
        if "error" not in timing[name]:
            timing[name]["cpu_times"] = cpu[name]
            timing[name]["cpu_median"] = H.median(cpu[name])
    lepp_report = run_lepp(points).report

    memory = {}
    if not args.no_memory:
        for name, call in [("scipy", "run_scipy"), ("lepp", "run_lepp")]:
            print(f"measuring peak memory of {name} in a fresh subprocess ...", flush=True)
            memory[name] = H.peak_rss_of({
                "module": "bench_delaunay3d", "setup": "make_points",
                "args": [args.n, args.seed], "warmup_args": [100, 1], "call": call})
            if not memory[name].get("ok"):
                print(f"{name}: memory run failed ({memory[name]['error']})", flush=True)

    cold = {}
    if not args.no_cold:
        print("measuring cold start ...", flush=True)
        cold["scipy"] = H.cold_start(*SCIPY_COLD)
        cold["lepp"] = H.cold_start(*LEPP_COLD)

    def t(name, key="median"):
        return timing.get(name, {}).get(key)

    def mem(name, key):
        rec = memory.get(name, {})
        return rec.get(key) if rec.get("ok") else None

    def cs(name, which):
        rec = cold.get(name, {}).get(which, {})
        return rec.get("total_s") if rec.get("ok") else None

    def na(x, spec):
        return H.fmt(x, spec, none="n/a")

    rows = [
        ["wall time, median (s)", na(t("lepp"), ".3f"), na(t("scipy"), ".3f"),
         na(H.ratio(t("lepp"), t("scipy")), ".3f")],
        ["CPU time, median (s)", na(t("lepp", "cpu_median"), ".3f"),
         na(t("scipy", "cpu_median"), ".3f"),
         na(H.ratio(t("lepp", "cpu_median"), t("scipy", "cpu_median")), ".3f")],
        ["tetrahedra", na(counts.get("lepp"), "d"), na(counts.get("scipy"), "d"),
         "equal" if counts.get("lepp") == counts.get("scipy") else "DIFFERENT"],
    ]
    for key, label in [("delta_mib", "memory of the call (MiB)"),
                       ("peak_mib", "peak RSS of the process (MiB)")]:
        a, b = mem("lepp", key), mem("scipy", key)
        rows.append([label, na(a, ".1f"), na(b, ".1f"), na(H.ratio(a, b), ".2f")])
    for which, label in [("empty_cache", "cold start, empty cache (s)"),
                         ("populated_cache", "cold start, populated cache (s)")]:
        a, b = cs("lepp", which), cs("scipy", which)
        rows.append([label, na(a, ".2f"), na(b, ".2f"), na(H.ratio(a, b), ".2f")])
    print()
    print(H.markdown_table(["measure", "lepp", "scipy (Qhull)", "lepp / scipy"], rows))
    for name in ("lepp", "scipy"):
        if "times" in timing.get(name, {}):
            print(f"{name} wall (s): " + ", ".join(f"{x:.3f}" for x in timing[name]["times"])
                  + " | CPU (s): " + ", ".join(f"{x:.3f}" for x in cpu[name]))
    if "times" in timing.get("lepp", {}) and "times" in timing.get("scipy", {}):
        per = [a / b for a, b in zip(timing["lepp"]["times"], timing["scipy"]["times"])]
        print("per-round wall ratios: " + ", ".join(f"{x:.3f}" for x in per))
    print("lepp report: " + ", ".join(f"{k}={v}" for k, v in lepp_report.items()))
    path = H.write_json("delaunay3d.json", {
        "n": args.n, "seed": args.seed, "repeats": args.repeats, "timing": timing,
        "tets": counts, "memory": memory, "cold_start": cold, "lepp_report": lepp_report,
    })
    print(f"\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
