"""Quality tetrahedra on PLCs (CAD-like and curved): lepp against TetGen and gmsh, with peak memory.

    python benchmarks/bench_tet_peers.py [--inputs lblock,cavity,...] [--tets 50000]
                                         [--min-dihedral 15] [--repeat 1]

Inputs: PLCs of tests/plc3d_shapes.py (L-block, box with a cavity, Schoenhardt's prism,
bumpy sphere), a triangulated spheroid (tests/plc3d_shapes.big_surface) and a torus
(tests/test_tet_plc_large.torus).  Every contender runs in its own subprocess (so a crash is
a row, and the peak resident memory ``ru_maxrss`` of that process is its own):

- TetGen ``-pq1.414a<V>`` (V chosen by one calibration run so that it makes about --tets
  tetrahedra) and ``-pq1.414/<angle>a<V>`` (TetGen's own dihedral bound);
- gmsh HXT (``Mesh.Algorithm3D = 10``, default optimisation) on the facets meshed by
  lepp.triangulate_surface to triangles of the size of a face of a regular tetrahedron of
  volume V (gmsh keeps a discrete surface as given; TetGen and lepp refine theirs), with
  ``Mesh.MeshSizeMax`` that tetrahedron's edge;
- lepp ``tetrahedralize(vertices, facets, holes, max_volume=V, min_dihedral=<angle>)``.

Per run: vertices, tetrahedra, seconds (median of --repeat warm runs, the kernels compiled
by a first run), tetrahedra per second, q_min and its 1st percentile, smallest and largest
dihedral angle, share of tetrahedra with a dihedral angle below 10 degrees, peak memory of
the process (MiB; includes the interpreter and the imported packages), and for lepp whether
the result is complete and passes the independent PLC checker (tet/check.py).  Writes
benchmarks/results/tet_peers.json.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
sys.path.insert(0, str(HERE))

CHILD = r"""
import json, resource, sys, time
import numpy as np
sys.path[:0] = json.loads(sys.argv[3])
who, path = sys.argv[1], sys.argv[2]
d = dict(np.load(path, allow_pickle=True))
spec = json.loads(str(d["spec"]))
V, T, holes = d["v"], d["f"].astype(np.int64), d["holes"].reshape(-1, 3)
vol, angle, repeat = spec["vol"], spec["angle"], spec["repeat"]
out = {}
def timed(fn):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter(); r = fn(); ts.append(time.perf_counter() - t)
    return r, float(np.median(ts))
if who.startswith("tetgen"):
    import tetgen
    sw = spec["switches"]
    def run():
        tg = tetgen.TetGen(V, T.astype(np.int32))
        for h in holes:
            tg.add_hole(h)
        return tg.tetrahedralize(switches=sw + "Q")[:2]
    (X, E), dt = timed(run)
    X, E = np.asarray(X, float), np.asarray(E, np.int64)
elif who == "gmsh":
    import gmsh
    import lepp
    # gmsh keeps a discrete surface as it is given: give it the facets meshed to the size
    kw = dict(np.load(spec["plc"], allow_pickle=True))["kw"].item()
    srf = lepp.triangulate_surface(kw["vertices"], kw["facets"], min_angle=25,
                                   max_area=spec["edge"] ** 2 * 3 ** 0.5 / 4)
    V, T = np.asarray(srf.points, float), np.asarray(srf.triangles, np.int64)
    def run():
        gmsh.initialize()
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("v")
        gmsh.model.addDiscreteEntity(2, 1)
        gmsh.model.mesh.addNodes(2, 1, np.arange(1, len(V) + 1), V.ravel())
        gmsh.model.mesh.addElementsByType(1, 2, [], (T + 1).ravel())
        loop = gmsh.model.geo.addSurfaceLoop([1])
        gmsh.model.geo.addVolume([loop])
        gmsh.model.geo.synchronize()
        gmsh.option.setNumber("Mesh.Algorithm3D", 10)
        gmsh.option.setNumber("Mesh.MeshSizeMax", spec["edge"])
        gmsh.model.mesh.generate(3)
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        _, en = gmsh.model.mesh.getElementsByType(4)
        gmsh.finalize()
        X = np.zeros((int(tags.max()) + 1, 3)); X[tags.astype(np.int64)] = xyz.reshape(-1, 3)
        return X, en.reshape(-1, 4).astype(np.int64)
    (X, E), dt = timed(run)
    used = np.unique(E); remap = -np.ones(len(X), np.int64); remap[used] = np.arange(len(used))
    X, E = X[used], remap[E]
    p = X[E]
    neg = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0]) < 0
    E[neg] = E[neg][:, [1, 0, 2, 3]]
else:
    import lepp
    kw = dict(np.load(spec["plc"], allow_pickle=True))["kw"].item()
    lepp.tetrahedralize(**kw, max_volume=vol * 50, min_dihedral=angle)   # compile, excluded
    m, dt = timed(lambda: lepp.tetrahedralize(**kw, max_volume=vol, min_dihedral=angle,
                                              max_vertices=2_000_000))
    X, E = m.points, m.tets
    out["complete"] = bool(m.complete)
    from lepp.tet.check import check_plc_tetmesh
    try:
        check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                          volume=spec["volume"], holes=kw.get("holes"), delaunay=False)
        out["checker"] = "pass"
    except Exception as e:   # the checker's verdict is a result, not a crash
        out["checker"] = "FAIL: " + str(e)[:80]
from lepp.quality import tet_summary
s = tet_summary(X, E)
out.update({k: (float(s[k]) if not isinstance(s[k], (int, np.integer)) else int(s[k]))
            for k in ("vertices", "tetrahedra", "q_min", "q_p01", "min_dihedral",
                      "max_dihedral", "below_10")})
out["seconds"] = dt
out["peak_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
print("RESULT " + json.dumps(out))
"""


def cases():
    import plc3d_shapes as Z
    from test_tet_plc_large import torus
    out = {
        "lblock": Z.lblock,
        "cavity": Z.box_with_cavity,
        "schoenhardt": Z.schoenhardt,
        "bumpy_sphere": lambda: Z.bumpy_sphere(level=2),
        "spheroid_2400": lambda: Z.big_surface(40, 31),
    }

    def tor():
        P, F, vol = torus(60, 20)
        return dict(vertices=P, facets=F), vol
    out["torus_2400"] = tor
    return out


def child(who, data, paths, timeout=1800):
    try:
        r = subprocess.run([sys.executable, "-c", CHILD, who, data, json.dumps(paths)],
                           capture_output=True, text=True, timeout=timeout,
                           env=dict(os.environ, LEPP_JIT="compile"))
    except subprocess.TimeoutExpired:
        return {"error": "timeout"}
    for line in r.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    return {"error": f"exit {r.returncode}: " + (r.stderr.strip().splitlines() or [""])[-1][:80]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--inputs", default=None, help="comma list (default: all)")
    ap.add_argument("--tets", type=int, default=50_000)
    ap.add_argument("--min-dihedral", type=float, default=15.0)
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    import _harness as H
    from lepp.plc import validate
    paths = [str(HERE.parent / "tests"), str(HERE.parent / "src")]
    todo = cases()
    names = a.inputs.split(",") if a.inputs else list(todo)
    rows = []
    tmp = tempfile.mkdtemp(prefix="bench_tet_peers_")
    for name in names:
        kw, volume = todo[name]()
        plc = validate(kw["vertices"], kw["facets"])
        holes = np.asarray(kw.get("holes") or [], float).reshape(-1, 3)
        plc_path = os.path.join(tmp, name + "_plc.npz")
        np.savez(plc_path, kw=np.array(kw, dtype=object))
        data = os.path.join(tmp, name + ".npz")

        def spec(**s):
            base = dict(vol=vol, volume=volume, angle=a.min_dihedral, repeat=a.repeat, plc=plc_path,
                        edge=(vol * 6 * np.sqrt(2)) ** (1 / 3))
            base.update(s)
            np.savez(data, v=np.asarray(plc.points, float), f=np.asarray(plc.triangles),
                     holes=holes, spec=json.dumps(base))
            return data
        vol = volume / a.tets * 1.5
        r = child("tetgen", spec(switches=f"pq1.414a{vol:.6g}", repeat=1), paths)
        if "tetrahedra" in r:
            vol *= r["tetrahedra"] / a.tets
        runs = [("tetgen -pq1.414a", "tetgen", dict(switches=f"pq1.414a{vol:.6g}")),
                (f"tetgen -pq1.414/{a.min_dihedral:g}a", "tetgen",
                 dict(switches=f"pq1.414/{a.min_dihedral:g}a{vol:.6g}")),
                ("gmsh HXT", "gmsh", {}),
                (f"lepp min_dihedral {a.min_dihedral:g}", "lepp", {})]
        for label, who, s in runs:
            r = child(who, spec(**s), paths)
            r.update(input=name, who=label, facets=len(kw["facets"]), volume_bound=vol)
            rows.append(r)
            print(name, label, {k: r.get(k) for k in ("tetrahedra", "seconds",
                  "min_dihedral", "peak_mib", "complete", "checker", "error")}, flush=True)
    head = ["input", "who", "vertices", "tets", "s", "tets/s", "q_min", "q 1%", "min dih",
            "max dih", "< 10 deg", "peak MiB", "complete / checker"]
    table = []
    for r in rows:
        if "error" in r:
            table.append([r["input"], r["who"], r["error"]] + [""] * 10)
            continue
        table.append([r["input"], r["who"], r["vertices"], r["tetrahedra"],
                      H.fmt(r["seconds"]), f"{r['tetrahedra'] / r['seconds']:.0f}",
                      H.fmt(r["q_min"]), H.fmt(r["q_p01"]), f"{r['min_dihedral']:.2f}",
                      f"{r['max_dihedral']:.1f}", f"{100 * r['below_10']:.3f}%",
                      f"{r['peak_mib']:.0f}",
                      f"{r['complete']} / {r['checker']}" if "complete" in r else "-"])
    print(H.markdown_table(head, table))
    res = HERE / "results"
    res.mkdir(exist_ok=True)
    (res / "tet_peers.json").write_text(json.dumps({"machine": H.machine_info(), "runs": rows},
                                                   indent=1, default=str))


if __name__ == "__main__":
    main()
