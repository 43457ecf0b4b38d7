"""Smallest dihedral angle of lepp's improvement per test input (issue 14's target list).

    python benchmarks/bench_tet_targets.py [name,name,...] [min_dihedral] [--no-merge]

PLCs of tests/plc3d_shapes.py (stl_block_hole: an STL-like CAD part of 208 triangle
facets; stl_bracket: an L-bracket of 1,120, two round holes of 128 sides, a fillet of
thin strips) with max_volume = volume / 3000, a triangulated spheroid of
2,400 facets, a torus of 2,400 facets, and the paper's 62-point spheroid (its hull);
min_dih over every tetrahedron and not_exempt over those the input does not exempt
(report["exempt"]["tets"] of them: below min_dihedral at an input edge of a smaller
dihedral angle); each result through the independent PLC checker (tet/check.py,
delaunay=False; the coplanar facets lepp merged, report["merged_facets"], checked as one
facet each).
--no-merge: every facet as given (merge_coplanar=False, TetGen's -M).
Single runs; the first includes numba compilation.
"""
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [os.path.join(HERE, "..", "tests"), os.path.join(HERE, "..", "src")]
import lepp
import plc3d_shapes as Z
from test_tet_plc_large import torus
from lepp.tet.check import check_plc_tetmesh
from lepp.report import solids
from lepp.quality import tet_summary

def tor():
    P, F, v = torus(60, 20); return dict(vertices=P, facets=F), v
def sph_surface():
    return Z.big_surface(40, 31)
cases = {"lblock": Z.lblock, "cavity": Z.box_with_cavity, "two_regions": Z.two_regions,
         "tunnel": Z.tunnel_block, "schoenhardt": Z.schoenhardt,
         "rotated_lblock": Z.rotated_lblock, "rotated_tunnel": Z.rotated_tunnel,
         "hex_prism": Z.hex_prism, "bumpy_sphere": Z.bumpy_sphere,
         "spheroid_2400": sph_surface, "torus_2400": tor, "stl_block_hole": Z.stl_block_hole,
         "stl_bracket": Z.stl_bracket}


def main():
    argv = [a for a in sys.argv[1:] if a != "--no-merge"]
    merge = None if len(argv) == len(sys.argv) - 1 else False
    names = argv[0].split(",") if len(argv) > 0 else list(cases) + ["spheroid62"]
    ang = float(argv[1]) if len(argv) > 1 else 15.0
    for name in names:
        t = time.perf_counter()
        if name == "spheroid62":
            m = lepp.tetrahedralize(solids.spheroid_points(), min_dihedral=ang)
            chk = "-"
        else:
            kw, vol = cases[name]()
            m = lepp.tetrahedralize(**kw, min_dihedral=ang, max_volume=vol / 3000,
                                    merge_coplanar=merge)
            groups = (m.report.get("merged_facets") or {}).get("groups")
            try:
                check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                                  volume=vol, holes=kw.get("holes"), delaunay=False,
                                  coplanar=groups)
                chk = "pass"
            except Exception as e:
                chk = "FAIL " + str(e)[:60]
        dt = time.perf_counter() - t
        if len(m.tets):
            s = tet_summary(m.points, m.tets)
            md, q = s["min_dihedral"], s["q_min"]
        else:
            md = q = float("nan")
        # the smallest dihedral angle among the tetrahedra the input does not exempt
        # (report["improvement"]["min_dihedral"]; exempt: report["exempt"]["tets"])
        n_ex = int(m.report.get("exempt", {}).get("tets", 0))
        nx = m.report.get("improvement", {}).get("min_dihedral", {}).get("not_exempt", md) \
            if n_ex and m.report.get("returned") != "recovered" else md
        print(f"{name:16s} tets {len(m.tets):7d} verts {len(m.points):6d} min_dih {md:6.2f} "
              f"not_exempt {nx:6.2f} ({n_ex} exempt) q_min {q:.4f} "
              f"complete {m.complete} check {chk} {dt:.2f}s reason {m.report.get('reason', '')!s:.80}", flush=True)


if __name__ == "__main__":
    main()
