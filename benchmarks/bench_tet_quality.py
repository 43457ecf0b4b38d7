"""Tetrahedral quality meshing: lepp (3D LEPP-Delaunay + sliver removal) vs TetGen 1.6.

    python benchmarks/bench_tet_quality.py [--inputs plate,cube] [--tets 200000]
                                           [--min-dihedral 15] [--repeats 1]

The inputs are convex boxes whose surface is meshed by lepp.triangulate_surface (the
paper's plate, 2 x 1 x 0.2, and the unit cube); lepp takes the surface points (the
domain is their hull), TetGen the same surface triangles as a PLC.  The volume bound V
is chosen so that TetGen's ``-pq1.414aV`` gives about --tets tetrahedra; lepp runs with
max_volume=V and min_dihedral.  Both are warm (a small run first).  Reported per run:
vertices, tetrahedra, wall time, tetrahedra per second, q_min and its 1st percentile,
smallest and largest dihedral angle, share of tetrahedra with a dihedral angle below
10 degrees, lepp's time split (improvement, sliver removal) and its tetrahedra per second
over TetGen's in the same run.  With --repeats N every timing is the median of N runs (the
mesh is the same each time).  Writes benchmarks/results/tet_quality.json.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import _harness as H

BOXES = {"plate": (2.0, 1.0, 0.2), "cube": (1.0, 1.0, 1.0)}


def box_surface(dims, max_area):
    import lepp
    a, b, c = dims
    V = np.array([[0, 0, 0], [a, 0, 0], [a, b, 0], [0, b, 0],
                  [0, 0, c], [a, 0, c], [a, b, c], [0, b, c]], float)
    F = [[3, 2, 1, 0], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    s = lepp.triangulate_surface(V, F, min_angle=25, max_area=max_area, variant="non-ordered")
    return s.points, s.triangles


def stats(points, tets):
    from lepp.quality import tet_summary
    s = tet_summary(points, tets)
    return {k: s[k] for k in ("vertices", "tetrahedra", "q_min", "q_p01", "min_dihedral",
                              "max_dihedral", "below_10")}


def run_tetgen(P, F, vol):
    import tetgen
    t = time.perf_counter()
    g = tetgen.TetGen(np.asarray(P, float), np.asarray(F, np.int32))
    nodes, elem, *_ = g.tetrahedralize(switches=f"pq1.414a{vol:.6g}Q")
    dt = time.perf_counter() - t
    return nodes, elem, dt


def run_lepp(P, vol, min_dihedral, optimize=True):
    import lepp
    t = time.perf_counter()
    m = lepp.tetrahedralize(P, max_volume=vol, min_dihedral=min_dihedral, optimize=optimize,
                            max_vertices=10 * len(P) + 2_000_000)
    dt = time.perf_counter() - t
    return m, dt


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--inputs", default="plate,cube")
    ap.add_argument("--tets", type=int, default=200_000)
    ap.add_argument("--min-dihedral", type=float, default=15.0)
    ap.add_argument("--surface-area", type=float, default=None,
                    help="max triangle area of the surface mesh (default: from --tets)")
    ap.add_argument("--repeats", type=int, default=1, help="timings: median of N runs")
    args = ap.parse_args()
    rows = []
    out = {"machine": H.machine_info(), "runs": []}
    # warm-up (numba compilation, excluded): big enough that the sliver removal flips
    # and smooths (every kernel of the timed runs compiled here)
    P, F = box_surface((1, 1, 1), 0.05)
    for opt in (False, True):
        run_lepp(P, 0.001, args.min_dihedral, optimize=opt)
    for name in args.inputs.split(","):
        dims = BOXES[name]
        volume = dims[0] * dims[1] * dims[2]
        # a regular tetrahedralization has about 6 V / (edge^3 / 6 sqrt 2) tets per volume;
        # TetGen's a<V> is a bound: aim its tets at --tets by one calibration run
        vol = volume / args.tets * 1.5
        edge = (vol * 6 * np.sqrt(2)) ** (1 / 3)
        area = args.surface_area or edge * edge * np.sqrt(3) / 4
        P, F = box_surface(dims, area)
        nodes, elem, dt = run_tetgen(P, F, vol)
        vol *= len(elem) / args.tets
        dts = [run_tetgen(P, F, vol)[2] for _ in range(args.repeats - 1)]
        nodes, elem, dt = run_tetgen(P, F, vol)
        dt = float(np.median(dts + [dt]))
        tg_rate = len(elem) / dt
        st = stats(nodes, elem)
        st.update(who="tetgen -pq1.414a", input=name, seconds=dt, volume_bound=vol,
                  tets_per_s=len(elem) / dt, surface_vertices=len(P))
        rows.append(st)
        for opt in (False, True):
            runs = [run_lepp(P, vol, args.min_dihedral, optimize=opt)
                    for _ in range(args.repeats)]
            m = runs[-1][0]
            dt = float(np.median([r[1] for r in runs]))
            t_opt = float(np.median([r[0].report.get("time_optimize", np.nan) for r in runs]))
            st = stats(m.points, m.tets)
            st.update(who=f"lepp min_dihedral {args.min_dihedral:g}" + ("" if opt else
                      ", optimize=False"), input=name, seconds=dt, volume_bound=vol,
                      tets_per_s=len(m.tets) / dt, surface_vertices=len(P),
                      complete=bool(m.complete), optimize_s=t_opt,
                      vs_tetgen=len(m.tets) / dt / tg_rate,
                      optimize_report={k: v for k, v in m.report.get("optimize", {}).items()
                                       if k in ("passes", "moves")})
            rows.append(st)
        print(f"{name}: surface {len(P)} vertices, volume bound {vol:.3g}", flush=True)
    head = ["input", "who", "vertices", "tets", "s", "of it sliver removal", "tets/s",
            "vs TetGen", "q_min", "q 1%", "min dih", "max dih", "< 10 deg", "complete"]
    table = [[r["input"], r["who"], r["vertices"], r["tetrahedra"], H.fmt(r["seconds"]),
              H.fmt(r["optimize_s"]) if "optimize_s" in r else "-",
              f"{r['tets_per_s']:.0f}",
              f"{r['vs_tetgen']:.2f}x" if "vs_tetgen" in r else "-",
              H.fmt(r["q_min"]), H.fmt(r["q_p01"]),
              f"{r['min_dihedral']:.2f}", f"{r['max_dihedral']:.1f}",
              f"{100 * r['below_10']:.3f}%", str(r.get("complete", "-"))] for r in rows]
    print(H.markdown_table(head, table))
    out["runs"] = rows
    res = Path(__file__).resolve().parent / "results"
    res.mkdir(exist_ok=True)
    (res / "tet_quality.json").write_text(json.dumps(H._jsonable(out), indent=1))


if __name__ == "__main__":
    main()
