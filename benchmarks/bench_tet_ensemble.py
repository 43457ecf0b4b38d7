"""Ensembles of perturbed copies of bench_tet_targets.py's inputs (issue 14).

    python benchmarks/bench_tet_ensemble.py [--inputs a,b] [--n 5] [--seed 0] [--quick]
        [--min-dihedral 15] [--no-merge] [--no-rotate] [--volume-divisor 3000]
        [--copy K] [--base] [--verbose [--worst K]] [--json OUT]

A single run of one input is not robust: a change of about 1e-15 in one subface
circumcentre can move a row of bench_tet_targets.py from 18 degrees to 0.14.  Here each
input runs as N copies that pose the same problem: a random rotation, a uniform scale
(log-uniform in [1/4, 4]) and shift (up to twice the scaled diameter per coordinate), a
random order of the vertices and of the facets (facet markers follow), each facet ring
started at a random vertex (its orientation kept), hole and region points moved with the
vertices, and max_volume = volume / 3000 (as bench_tet_targets) times s^3 and a factor
log-uniform in [0.8, 1.25] (region volume bounds scaled the same).  Copy k of an input
draws from numpy's generator seeded with (seed, crc32(name), k), so it does not depend
on which other inputs run; --copy K runs that copy alone (to rerun a bad one).
--no-rotate keeps the axes (scale, shift, orders and factor only: a facet in a coordinate
plane stays exactly planar, a rotated one is planar only within rounding).  --base also
runs each input as given (a row of its own, outside the statistics; with --n 0 only that).
spheroid62 is the paper's 62 points (the domain is their hull, no volume bound: the
factor is unused).

Every PLC result goes through the independent checker (check_plc_tetmesh,
delaunay=False, against the merged coplanar groups and the scaled exact volume);
spheroid62 through check_tetmesh (delaunay=False, convex=False: points added on a hull
triangle are off its plane by rounding, and the exact convexity test fails already on
the input as given).  A run that raises InputError (boundary recovery out of Steiner
points) is recorded as raised, without a mesh.  Per input one line: copies complete / N,
smallest dihedral median / min / max (over every tetrahedron, then over those the input
does not exempt: report["improvement"]["min_dihedral"]["not_exempt"]; exempt: below
min_dihedral at an input edge of a smaller dihedral angle; with the median of the copies'
exempt tetrahedra), vertices and seconds medians, medians of
report["improvement"]'s failed_insertions, redirections_exhausted and given_up_why (by
reason), copies with the vertex budget hit, checker failures (runs raised); then an
"all" line.  --worst K (with --verbose): after each copy's line its K worst
tetrahedra, with the origin and place of their vertices (worst_tets).  Run in one
process; a warm numba cache is assumed (else the first copy compiles).
"""
import argparse
import json
import os
import subprocess
import sys
import time
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [HERE] + [os.path.normpath(os.path.join(HERE, "..", d)) for d in ("tests", "src")]
import numpy as np

import lepp
import bench_tet_targets as BT
from lepp.quality import tet_summary
from lepp.report import solids
from lepp.tet.check import check_plc_tetmesh, check_tetmesh

NAMES = list(BT.cases) + ["spheroid62"]
SLOW = ("spheroid_2400", "torus_2400", "stl_block_hole", "stl_bracket", "bumpy_sphere")
QUICK = [n for n in NAMES if n not in SLOW]
VOLUME_DIVISOR = 3000.0          # bench_tet_targets' max_volume = volume / 3000
GIVE_UP = ("tries", "failed", "stalled", "budget", "resolution")


def base_input(name):
    """(tetrahedralize keyword arguments, exact volume or None) of one input."""
    if name == "spheroid62":
        return dict(points=solids.spheroid_points()), None
    return BT.cases[name]()


def copy_rng(seed, name, k):
    return np.random.default_rng([int(seed), zlib.crc32(name.encode()), int(k)])


def random_rotation(rng):
    """A rotation matrix (det +1) drawn uniformly (QR of a Gaussian matrix, signs fixed)."""
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


def _is_ring(f):
    return len(f) > 0 and np.ndim(f[0]) == 0


def perturb(kw, vol, rng, rotate=True):
    """A copy of the input posing the same problem.  Returns (kw, volume, info): info
    holds the rotation R, scale s, shift t (x -> s R x + t), the vertex order perm (new
    vertex i is old vertex perm[i]), the facet order (new facet j is old facet
    facet_order[j]) and the max_volume factor."""
    key = "points" if "points" in kw else "vertices"
    V = np.asarray(kw[key], np.float64)
    R = random_rotation(rng) if rotate else np.eye(3)
    s = float(np.exp(rng.uniform(np.log(0.25), np.log(4.0))))
    diam = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))
    t = rng.uniform(-2.0, 2.0, 3) * s * diam
    factor = float(np.exp(rng.uniform(np.log(0.8), np.log(1.25))))

    def move(X):
        return np.asarray(X, np.float64).reshape(-1, 3) @ R.T * s + t

    perm = rng.permutation(len(V))
    inv = np.empty(len(V), np.int64)
    inv[perm] = np.arange(len(V))
    out = {key: move(V)[perm]}
    info = dict(R=R, s=s, t=t, perm=perm, factor=factor, facet_order=None)
    if "facets" in kw:
        F = kw["facets"]
        F = F.tolist() if isinstance(F, np.ndarray) else list(F)

        def ring(r):
            r = [int(inv[v]) for v in r]
            c = int(rng.integers(len(r)))
            return r[c:] + r[:c]

        def facet(f):
            if isinstance(f, dict):
                g = dict(f, polygons=[ring(r) for r in f["polygons"]])
                if f.get("holes") is not None and len(f["holes"]):
                    g["holes"] = move(f["holes"]).tolist()
                return g
            f = list(f)
            return ring(f) if _is_ring(f) else [ring(r) for r in f]
        order = rng.permutation(len(F))
        out["facets"] = [facet(F[j]) for j in order]
        info["facet_order"] = order
        if kw.get("facet_markers") is not None:
            out["facet_markers"] = [kw["facet_markers"][j] for j in order]
    if kw.get("holes") is not None:
        out["holes"] = move(kw["holes"]).tolist()
    if kw.get("regions") is not None:
        regs = []
        for r in kw["regions"]:
            r = [float(x) for x in r]
            r[:3] = move(r[:3])[0].tolist()
            if len(r) > 4 and r[4] > 0:
                r[4] *= s ** 3 * factor
            regs.append(r)
        out["regions"] = regs
    return out, (None if vol is None else vol * s ** 3), info


def run_copy(name, kw, vol, factor, min_dihedral=15.0, merge=None, divisor=VOLUME_DIVISOR,
             worst=0):
    """One tetrahedralize call and its check; a dict of plain numbers and strings (with
    worst > 0 also "worst": worst_tets of the mesh)."""
    t0 = time.perf_counter()
    try:
        if vol is None:
            m = lepp.tetrahedralize(kw["points"], min_dihedral=min_dihedral)
        else:
            m = lepp.tetrahedralize(**kw, min_dihedral=min_dihedral,
                                    max_volume=vol / divisor * factor, merge_coplanar=merge)
    except lepp.InputError as e:
        # e.g. boundary recovery out of Steiner points: no mesh (counted as "raised")
        return dict(name=name, complete=False, min_dihedral=float("nan"), q_min=float("nan"),
                    min_dihedral_not_exempt=float("nan"), exempt_tets=0, vertices=0, tets=0,
                    seconds=time.perf_counter() - t0, check="-",
                    failed_insertions=0, redirections_exhausted=0,
                    given_up_why={k: 0 for k in GIVE_UP}, still_bad=0, budget_hit=False,
                    reason="raised InputError: " + str(e)[:300], raised=True, worst=[])
    dt = time.perf_counter() - t0
    try:
        if vol is None:
            check_tetmesh(m.points, m.tets, m.neighbors, input_points=kw["points"],
                          delaunay=False, convex=False)
        else:
            groups = (m.report.get("merged_facets") or {}).get("groups")
            check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                              volume=vol, holes=kw.get("holes"), delaunay=False,
                              coplanar=groups)
        chk = "pass"
    except Exception as e:           # a failed check is a result, not a crash
        chk = "FAIL " + str(e)[:200]
    if len(m.tets):
        sm = tet_summary(m.points, m.tets)
        md, q = float(sm["min_dihedral"]), float(sm["q_min"])
    else:
        md = q = float("nan")
    imp = m.report.get("improvement") or {}
    gu = imp.get("given_up_why") or {}
    # the smallest angle among the tetrahedra the input does not exempt (refine3d
    # _smallest_dihedrals); without exempt ones it is md.  The report's figure is the
    # improvement's mesh: when conformity was lost the mesh returned is another
    nx = (imp.get("min_dihedral") or {}).get("not_exempt", md)
    n_ex = int((m.report.get("exempt") or {}).get("tets", 0))
    if m.report.get("returned") == "recovered" or not n_ex:
        nx = md
    return dict(name=name, complete=bool(m.complete), min_dihedral=md, q_min=q,
                min_dihedral_not_exempt=float(nx), exempt_tets=n_ex,
                vertices=int(len(m.points)), tets=int(len(m.tets)), seconds=dt, check=chk,
                failed_insertions=int(imp.get("failed_insertions", 0)),
                redirections_exhausted=int(imp.get("redirections_exhausted", 0)),
                given_up_why={k: int(gu.get(k, 0)) for k in GIVE_UP},
                still_bad=int(imp.get("still_bad", 0)),
                budget_hit=bool(imp.get("budget_hit", False)),
                reason=str(m.report.get("reason", "") or ""), raised=False,
                worst=worst_tets(m, worst) if worst > 0 else [])


def worst_tets(m, k=5):
    """The k tetrahedra of smallest dihedral angle of a tetrahedralize result, worst
    first, each a dict of plain values: min_dihedral (degrees) and the edge holding it
    (output vertex ids, length), shortest and longest edge, volume; per vertex its
    origin -- "input", "recovery" (boundary recovery's Steiner points), "improvement"
    (LEPP insertion, its boundary splits and volume fallbacks) or "sliver" (sliver
    removal's new vertices, the last report["improvement"]["optimize"]["inserted"]) --
    and place: "interior", "facet", "edge" (on faces of two input facets) or "corner"
    (three or more); "facets": the input facets of its boundary faces (a merged facet
    named by its smallest member, report["face_facets"]); "recovered_subfaces": those of
    its boundary faces whose three vertices are input or recovery points (a subface of
    boundary recovery the improvement never split)."""
    from lepp.quality import dihedral_angles, tet_volumes, _TE
    P, T = m.points, np.asarray(m.tets, np.int64)
    if not len(T):
        return []
    rep = m.report
    n_in = int(rep.get("n_input", 0))
    imp = rep.get("improvement") or {}
    st = rep.get("steiner") or {}
    if rep.get("returned") == "recovered" or not imp:
        n_rec = len(P) if st else n_in
        n_sliver = 0
    else:
        added = sum(int(imp.get(x, 0)) for x in ("interior_points", "facet_points",
                                                  "segment_points"))
        n_rec = n_in + max(0, sum(int(v) for v in st.values()) - added)
        n_sliver = int((imp.get("optimize") or {}).get("inserted", 0))
    faces = np.asarray(m.faces, np.int64).reshape(-1, 3)
    ff = np.asarray(rep.get("face_facets", np.zeros(len(faces))), np.int64)
    vf = {}
    for f, j in zip(faces.tolist(), ff.tolist()):
        for v in f:
            vf.setdefault(v, set()).add(j)
    face_of = {tuple(sorted(f)): j for f, j in zip(faces.tolist(), ff.tolist())}
    D = dihedral_angles(P, T)
    md = D.min(axis=1)
    vols = tet_volumes(P, T)
    out = []
    for i in np.argsort(md, kind="stable")[:k].tolist():
        t = T[i]
        e = int(np.argmin(D[i]))
        a, b = (int(x) for x in t[_TE[e]])
        L = np.linalg.norm(P[t[_TE[:, 0]]] - P[t[_TE[:, 1]]], axis=1)
        verts = []
        for v in t.tolist():
            origin = ("input" if v < n_in else "recovery" if v < n_rec else
                      "sliver" if v >= len(P) - n_sliver else "improvement")
            nf = len(vf.get(v, ()))
            place = ("interior", "facet", "edge")[nf] if nf < 3 else "corner"
            verts.append(dict(vertex=v, origin=origin, place=place))
        bf = [face_of[key] for key in (tuple(sorted(np.delete(t, q).tolist()))
                                       for q in range(4)) if key in face_of]
        rec = sum(1 for q in range(4) if tuple(sorted(np.delete(t, q).tolist())) in face_of
                  and all(v < n_rec for v in np.delete(t, q).tolist()))
        out.append(dict(tet=int(i), min_dihedral=float(md[i]), edge=[a, b],
                        edge_length=float(np.linalg.norm(P[a] - P[b])),
                        shortest=float(L.min()), longest=float(L.max()),
                        volume=float(vols[i]), vertices=verts, facets=bf,
                        recovered_subfaces=rec))
    return out


def _worst_line(w):
    kinds = " ".join(f"{v['origin']}/{v['place']}" for v in w["vertices"])
    return (f"    tet {w['tet']}: {w['min_dihedral']:.3f} deg at edge {w['edge']} "
            f"(length {w['edge_length']:.3g}; edges {w['shortest']:.3g}..{w['longest']:.3g}, "
            f"volume {w['volume']:.3g}); vertices {kinds}; facets {w['facets']}, "
            f"recovered subfaces {w['recovered_subfaces']}")


def run_input(name, n=5, seed=0, min_dihedral=15.0, merge=None, rotate=True, copies=None,
              progress=None, divisor=VOLUME_DIVISOR, worst=0):
    """The records of copies 0 .. n-1 (or `copies`) of one input."""
    recs = []
    for k in (range(n) if copies is None else copies):
        kw0, vol0 = base_input(name)
        kw, vol, info = perturb(kw0, vol0, copy_rng(seed, name, k), rotate=rotate)
        r = run_copy(name, kw, vol, info["factor"], min_dihedral, merge, divisor, worst)
        r.update(copy=int(k), scale=info["s"], factor=info["factor"],
                 shift=[float(x) for x in info["t"]],
                 rotation=[[float(x) for x in row] for row in info["R"]])
        recs.append(r)
        if progress:
            progress(r)
    return recs


def summarize(recs):
    """Per-input (or overall) statistics of a list of records; the runs that raised
    (no mesh) count in runs and raised only."""
    ok = [r for r in recs if not r.get("raised")] or [dict(recs[0], min_dihedral=np.nan)]
    md = np.array([r["min_dihedral"] for r in ok], float)
    nx = np.array([r.get("min_dihedral_not_exempt", r["min_dihedral"]) for r in ok], float)
    med = lambda key: float(np.median([r[key] for r in ok]))   # noqa: E731
    return dict(runs=len(recs), complete=sum(r["complete"] for r in recs),
                min_dihedral_median=float(np.median(md)), min_dihedral_min=float(md.min()),
                min_dihedral_max=float(md.max()),
                not_exempt_median=float(np.median(nx)), not_exempt_min=float(nx.min()),
                not_exempt_max=float(nx.max()),
                exempt_tets_median=float(np.median([r.get("exempt_tets", 0) for r in ok])),
                vertices_median=med("vertices"),
                seconds_median=float(np.median([r["seconds"] for r in recs])),
                seconds_total=float(sum(r["seconds"] for r in recs)),
                failed_insertions_median=med("failed_insertions"),
                redirections_exhausted_median=med("redirections_exhausted"),
                given_up_why_median={k: float(np.median([r["given_up_why"][k] for r in ok]))
                                     for k in GIVE_UP},
                budget_hit=sum(r["budget_hit"] for r in recs),
                check_failures=sum(r["check"] != "pass" for r in recs if not r.get("raised")),
                raised=sum(bool(r.get("raised")) for r in recs))


HEADER = ("| input | complete | min dihedral med / min / max | not exempt: min dihedral "
          "med / min / max (exempt tets med) | verts med | s med | "
          "failed ins. med | redir. exh. med | given up med (tries/failed/stalled/budget/"
          "resolution) | budget hit | check fail (raised) |\n" + "|---" * 11 + "|")


def row(name, s):
    g = "/".join(f"{s['given_up_why_median'][k]:g}" for k in GIVE_UP)
    verts = f"{s['vertices_median']:,.0f}" if name != "all" else "-"
    return (f"| {name} | {s['complete']}/{s['runs']} | {s['min_dihedral_median']:.2f} / "
            f"{s['min_dihedral_min']:.2f} / {s['min_dihedral_max']:.2f} | "
            f"{s['not_exempt_median']:.2f} / {s['not_exempt_min']:.2f} / "
            f"{s['not_exempt_max']:.2f} ({s['exempt_tets_median']:g}) | {verts} | "
            f"{s['seconds_median']:.1f} | {s['failed_insertions_median']:g} | "
            f"{s['redirections_exhausted_median']:g} | {g} | {s['budget_hit']} | "
            f"{s['check_failures']}" + (f" ({s['raised']} raised)" if s["raised"] else "") + " |")


def _git_head():
    try:
        return subprocess.run(["git", "-C", HERE, "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--inputs", default=None, help="comma-separated; default: all")
    ap.add_argument("--n", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="the small inputs only")
    ap.add_argument("--min-dihedral", type=float, default=15.0)
    ap.add_argument("--no-merge", action="store_true", help="merge_coplanar=False")
    ap.add_argument("--no-rotate", action="store_true")
    ap.add_argument("--volume-divisor", type=float, default=VOLUME_DIVISOR,
                    help="max_volume = volume / this (x s^3 x factor)")
    ap.add_argument("--copy", default=None, help="run only these copies (K or K,L,..)")
    ap.add_argument("--base", action="store_true",
                    help="also run each input as given (its own row, not in the statistics)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--verbose", action="store_true", help="one line per copy")
    ap.add_argument("--worst", type=int, default=0,
                    help="with --verbose: the K worst tetrahedra of each copy (worst_tets)")
    a = ap.parse_args(argv)
    names = a.inputs.split(",") if a.inputs else (QUICK if a.quick else NAMES)
    for nm in names:
        if nm not in NAMES:
            ap.error(f"unknown input {nm!r}; known: {', '.join(NAMES)}")
    merge = False if a.no_merge else None
    copies = None if a.copy is None else [int(k) for k in a.copy.split(",")]

    def show(r):
        if a.verbose:
            print(f"  {r['name']} copy {r['copy']}: min_dih {r['min_dihedral']:.2f} not exempt "
                  f"{r['min_dihedral_not_exempt']:.2f} ({r['exempt_tets']} exempt) complete "
                  f"{r['complete']} verts {r['vertices']} {r['seconds']:.1f}s failed "
                  f"{r['failed_insertions']} redir {r['redirections_exhausted']} given_up "
                  f"{r['given_up_why']} still_bad {r['still_bad']} check {r['check'][:60]} "
                  f"{r['reason'][:60]}", flush=True)
            for w in r.get("worst", []):
                print(_worst_line(w), flush=True)
    print(f"# bench_tet_ensemble: n={a.n} seed={a.seed} min_dihedral={a.min_dihedral} "
          f"merge={'no' if a.no_merge else 'default'} rotate={not a.no_rotate} "
          f"max_volume=volume/{a.volume_divisor:g} "
          f"git {_git_head()}", flush=True)
    print(HEADER, flush=True)
    allrecs, per = [], {}
    for nm in names:
        if a.base:
            kw0, vol0 = base_input(nm)
            b = run_copy(nm, kw0, vol0, 1.0, a.min_dihedral, merge, a.volume_divisor,
                         a.worst)
            b["copy"] = "as given"
            show(b)
            print(row(nm + " (as given)", summarize([b])), flush=True)
        if a.n <= 0:
            per[nm] = dict(base=b)
            continue
        recs = run_input(nm, a.n, a.seed, a.min_dihedral, merge, not a.no_rotate, copies,
                         progress=show, divisor=a.volume_divisor, worst=a.worst)
        per[nm] = dict(summary=summarize(recs), runs=recs, base=b if a.base else None)
        allrecs += recs
        print(row(nm, per[nm]["summary"]), flush=True)
        if a.json:           # after every input: a crash keeps what was measured
            _dump(a, per, None)
    tot = summarize(allrecs) if allrecs else None
    if tot:
        print(row("all", tot), flush=True)
    if a.json:
        _dump(a, per, tot)
    return per, tot


def _dump(a, per, tot):
    with open(a.json, "w") as fh:
        json.dump(dict(args=vars(a), git=_git_head(), inputs=per, all=tot), fh, indent=1)


if __name__ == "__main__":
    main()
