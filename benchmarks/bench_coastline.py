"""CDT of a long synthetic coastline: lepp vs Triangle's -pQ.

    python benchmarks/bench_coastline.py [--n 1000000] [--repeats 3] [--seed 0]

Input: one closed ring of n vertices around the origin whose radius is a closed random
walk (rough at every scale, like a real coastline; no self-crossings, the ring is
star-shaped), the ring's edges as segments.  Measured: median wall time of warm runs,
the two contenders interleaved; output triangle counts; lepp's mesh through the
independent checker (at n <= 200000, where the exact checker is fast enough).
Prints a markdown table and writes benchmarks/results/coastline.json.
"""
from __future__ import annotations

import argparse

import numpy as np

import _harness as H


def make_ring(n, seed=0):
    rng = np.random.default_rng(int(seed))
    ang = np.sort(rng.uniform(0.0, 2.0 * np.pi, int(n)))
    walk = np.cumsum(rng.standard_normal(int(n)))
    walk -= np.linspace(0.0, walk[-1] - walk[0], int(n))  # close the walk
    walk -= walk.mean()
    r = 1.0 + 0.2 * walk / np.abs(walk).max()
    xy = np.c_[r * np.cos(ang), r * np.sin(ang)]
    seg = np.c_[np.arange(int(n)), np.roll(np.arange(int(n)), -1)]
    return xy, seg


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    import lepp
    import triangle
    xy, seg = make_ring(args.n, args.seed)
    res = H.interleaved({
        "lepp": lambda: lepp.triangulate(xy, seg),
        "Triangle": lambda: triangle.triangulate({"vertices": xy, "segments": seg}, "pQ"),
    }, repeats=args.repeats)
    m = res["lepp"]["result"]
    t = res["Triangle"]["result"]
    check = "not run (n > 200000)"
    if args.n <= 200_000:
        from lepp.tri.check import check_mesh
        check_mesh(m.points, m.triangles, input_vertices=xy, input_segments=seg,
                   segments=m.segments)
        check = "pass"  # check_mesh raises MeshCheckError otherwise
    rows = [["lepp", len(m.triangles), H.fmt(res["lepp"]["median"], ".3f"),
             H.fmt(H.ratio(res["lepp"]["median"], res["Triangle"]["median"]), ".2f"), check],
            ["Triangle", len(t["triangles"]), H.fmt(res["Triangle"]["median"], ".3f"), "1.00",
             "–"]]
    print(f"# CDT of a {args.n}-vertex coastline ring, median of {args.repeats}\n")
    print(H.markdown_table(["contender", "triangles", "median s", "time / Triangle",
                            "check"], rows))
    for name in ("lepp", "Triangle"):
        print(f"{name} times (s): " + ", ".join(f"{x:.3f}" for x in res[name]["times"]))
    print("\nwrote", H.write_json("coastline.json", {"n": args.n, "results": res}))


if __name__ == "__main__":
    main()
