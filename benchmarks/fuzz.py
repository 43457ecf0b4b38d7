"""Fuzz lepp.triangulate for a given number of minutes (not part of the test suite).

    python benchmarks/fuzz.py --minutes 5 [--seed 1] [--out tests/regressions]
    python benchmarks/fuzz.py --cases 10000 --minutes 600 [--seed 1]

Each case is a random PSLG (star polygons with holes and interior segments, point clouds
with duplicates, grid-snapped rings, segment soups, near-duplicate points a few ulps
apart, islands inside holes, spikes down to 1e-6 degrees, combs with teeth and gaps
down to 1e-4 of their height, midpoint-displacement coastlines of up to 256 vertices with
lakes; scaled by 1e-12..1e12, one case in ten by 1e-300..1e300, and
shifted up to 1e7 times the scale), meshed as a CDT and with a random refinement option
set (min_angle 20..30, sometimes with max_aspect as well, every variant and point rule).  A case passes when lepp raises lepp.InputError or returns a mesh that the
independent checker accepts (conftest.assert_valid_loose, as the regression runner:
orientation, conformity, constrained Delaunay, boundary on input segments, kept input
vertices present; for completed refinements the exemption contract judged by the
independent checker (conftest.assert_exemptions: every non-exempt triangle meets every
shape criterion, every exempt one is at a small input angle), and a final Lawson sweep of the refinement that flipped nothing) within
the time limit.  Any other outcome is written
as a JSON fixture in the format of tests/regressions/ (marked failing, with the error),
so that it becomes a named regression test.  Prints the counts and the time.
"""
import argparse
import copy
import hashlib
import json
import os
import signal
import sys
import time
import traceback

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
sys.path.insert(0, os.path.join(HERE, "..", "src"))

import lepp  # noqa: E402
from conftest import assert_exemptions, assert_valid_loose, effective_pslg  # noqa: E402

VARIANTS = ["ordered", "non-ordered", "all-triangles"]
POINTS = ["midpoint", "centroid"]


class Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise Timeout()


def star(rng, n, r0, r1, cx=0.0, cy=0.0):
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    rad = rng.uniform(r0, r1, n)
    return np.c_[cx + rad * np.cos(ang), cy + rad * np.sin(ang)]


def ring_segments(start, k):
    ids = np.arange(start, start + k)
    return np.c_[ids, np.roll(ids, -1)]


def gen_case(rng):
    kind = rng.integers(0, 9)
    holes = []
    if kind == 0:  # star polygon with star holes and an interior segment
        outer = star(rng, int(rng.integers(3, 40)), 0.5, 1.0)
        v = [outer]
        s = [ring_segments(0, len(outer))]
        n = len(outer)
        for _ in range(int(rng.integers(0, 3))):
            c = rng.uniform(-0.15, 0.15, 2)
            h = star(rng, int(rng.integers(3, 12)), 0.05, 0.12, *c)
            v.append(h)
            s.append(ring_segments(n, len(h)))
            holes.append(c.tolist())
            n += len(h)
            break
        if rng.random() < 0.5:
            p = rng.uniform(-0.4, 0.4, (2, 2)) * np.array([1, 1])
            p[:, 1] += 0.3
            v.append(p)
            s.append(np.array([[n, n + 1]]))
        vert = np.vstack(v)
        seg = np.vstack(s)
    elif kind == 1:  # point cloud with duplicates
        vert = rng.random((int(rng.integers(3, 200)), 2))
        dup = rng.integers(0, len(vert), int(rng.integers(0, 10)))
        vert = np.vstack([vert, vert[dup]])
        seg = np.zeros((0, 2), int)
    elif kind == 2:  # grid-snapped ring (collinear runs, repeated points)
        ring = np.round(star(rng, int(rng.integers(4, 30)), 0.3, 1.0) * 4) / 4
        vert = ring
        seg = ring_segments(0, len(ring))
    elif kind == 3:  # segment soup inside a box
        box = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
        k = int(rng.integers(1, 8))
        pts = rng.uniform(-0.9, 0.9, (2 * k, 2))
        vert = np.vstack([box, pts])
        seg = np.vstack([ring_segments(0, 4), np.arange(4, 4 + 2 * k).reshape(-1, 2)])
    elif kind == 5:  # near-duplicates: a ring with points a few ulps apart
        ring = star(rng, int(rng.integers(3, 20)), 0.5, 1.0)
        k = int(rng.integers(1, 5))
        extra = ring[rng.integers(0, len(ring), k)]
        extra = extra + rng.integers(-4, 5, extra.shape) * np.spacing(np.abs(extra) + 1e-300)
        vert = np.vstack([ring, extra])
        seg = ring_segments(0, len(ring))
    elif kind == 6:  # an island inside a hole
        outer = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
        hole = star(rng, int(rng.integers(3, 12)), 0.5, 0.8)
        island = star(rng, int(rng.integers(3, 8)), 0.1, 0.3)
        vert = np.vstack([outer, hole, island])
        seg = np.vstack([ring_segments(0, 4), ring_segments(4, len(hole)),
                         ring_segments(4 + len(hole), len(island))])
        holes.append([0.0, 0.4])  # between island (r <= 0.3) and hole ring (r >= 0.5)
    elif kind == 7:  # a comb: thin teeth and thin gaps, down to 1e-4 of its height
        n = int(rng.integers(2, 12))
        w = 10 ** rng.uniform(-4, -1)
        g = 10 ** rng.uniform(-4, -1)
        pts = [(0.0, 0.0)]
        x = 0.0
        for i in range(n):
            pts += [(x, 1.0), (x + w, 1.0)]
            if i < n - 1:
                pts += [(x + w, 0.1), (x + w + g, 0.1)]
            x += w + g
        pts.append((x - g, 0.0))
        vert = np.array(pts)
        seg = ring_segments(0, len(vert))
    elif kind == 8:  # a coastline: midpoint displacement of a square, with a lake
        ring = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
        rough = rng.uniform(0.05, 0.4)
        for _ in range(int(rng.integers(2, 7))):
            nxt_ = np.roll(ring, -1, axis=0)
            mid = 0.5 * (ring + nxt_)
            d = nxt_ - ring
            normal = np.c_[-d[:, 1], d[:, 0]]
            mid = mid + normal * rng.uniform(-rough, rough, (len(mid), 1))
            ring = np.stack([ring, mid], axis=1).reshape(-1, 2)
        vert = ring
        seg = ring_segments(0, len(ring))
        if rng.random() < 0.5:
            lake = star(rng, int(rng.integers(3, 10)), 0.02, 0.06, 0.5, 0.5)
            vert = np.vstack([ring, lake])
            seg = np.vstack([seg, ring_segments(len(ring), len(lake))])
            holes.append([0.5, 0.5])
    else:  # a spike of a small angle, down to 1e-6 degrees
        a = np.radians(10 ** rng.uniform(-6, 1.3))
        vert = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, np.tan(a)]])
        seg = ring_segments(0, 5)
    r = rng.random()
    scale = 10 ** rng.uniform(-12, 12) if r < 0.3 else 10 ** rng.uniform(-300, 300) \
        if r < 0.4 else 1.0
    shift = 10 ** rng.uniform(0, 7) * scale if rng.random() < 0.2 else 0.0
    vert = vert * scale + shift
    holes = (np.array(holes) * scale + shift).tolist() if holes else []
    return vert, seg, holes, kind == 3


def _unit_scale(m, vert, holes):
    vert = np.asarray(vert, np.float64)
    ext = float(np.max(np.ptp(vert, axis=0))) if len(vert) else 0.0
    if not (ext > 0 and np.isfinite(ext)) or 2.0 ** -8 <= ext <= 2.0 ** 8:
        return m, vert, holes
    k = -int(np.frexp(ext)[1])
    m = copy.copy(m)
    m.points = np.ldexp(m.points, k)
    vert = np.ldexp(vert, k)
    holes = np.ldexp(np.asarray(holes, np.float64), k).tolist() if len(holes) else holes
    return m, vert, holes


def run_one(vert, seg, holes, opts, limit, loose=False):  # noqa: ARG001
    pslg = {"vertices": vert, "segments": seg, "holes": np.array(holes).reshape(-1, 2)}
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, limit)
    try:
        try:
            m = lepp.triangulate(vert, seg if len(seg) else None, holes or None, **opts)
        except lepp.InputError:
            return "input_error", None
        # the checkers compute in floats: judge the mesh and the input scaled by the same
        # power of two to an extent of about 1 (exact, barring subnormals), so that cases
        # at 1e-300 or 1e300 are judged like the unit-scale ones
        m, vert, holes = _unit_scale(m, vert, holes)
        pslg = {"vertices": vert, "segments": seg, "holes": np.array(holes).reshape(-1, 2)}
        refined = bool(opts)
        e = opts.get("min_angle")
        ok_angle = e if (refined and m.complete) else None
        # the checks of the regression runner (tests/conftest.run_regression_case): a
        # valid constrained Delaunay mesh bounded by input segments, every kept input
        # vertex present; the stricter segment-chain walk of assert_valid gives false
        # alarms at crossing angles near 1 degree (see tests/regressions/README.md)
        assert_valid_loose(m, vert, seg)
        # the final sweep of a refinement repairs what the incremental flips left; that
        # it had anything to repair is a finding of its own
        assert m.report.get("final_flips", 0) == 0, \
            f"the final Lawson sweep flipped {m.report['final_flips']} edges"
        if ok_angle is not None:
            V, S, _ = effective_pslg({k: v for k, v in pslg.items() if len(v)})
            assert_exemptions(m, V, S, min_angle=ok_angle, max_aspect=opts.get("max_aspect"))
        return "ok", None
    except Timeout:
        return "timeout", f"no result within {limit} s"
    except Exception as exc:  # noqa: BLE001 - everything else is a finding
        return "fail", f"{type(exc).__name__}: {str(exc)[:500]}\n{traceback.format_exc()[-1500:]}"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=5.0)
    ap.add_argument("--cases", type=int, default=0, help="stop after this many cases "
                    "(0: only the time limit)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--limit", type=float, default=60.0, help="seconds per case")
    ap.add_argument("--out", default=os.path.join(HERE, "..", "tests", "regressions"))
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    os.makedirs(args.out, exist_ok=True)
    t0 = time.time()
    counts = {"ok": 0, "input_error": 0, "fail": 0, "timeout": 0}
    n = 0
    while time.time() - t0 < 60 * args.minutes and not (args.cases and n >= args.cases):
        vert, seg, holes, loose = gen_case(rng)
        runs = [{}]
        e = float(rng.uniform(20, 30))
        ref = {"min_angle": e, "variant": VARIANTS[rng.integers(3)],
               "point": POINTS[rng.integers(2)], "max_vertices": 20000}
        if rng.random() < 0.2:
            ref["max_aspect"] = float(rng.uniform(2.5, 8.0))
        runs.append(ref)
        for opts in runs:
            n += 1
            status, err = run_one(vert, seg, holes, opts, args.limit, loose)
            counts[status] += 1
            if status in ("fail", "timeout"):
                key = hashlib.sha1(json.dumps([vert.tolist(), seg.tolist(), holes,
                                               opts]).encode()).hexdigest()[:10]
                kind = "refine" if opts else "cdt"
                name = f"fuzz_{kind}_{key}"
                case = {"name": name, "kind": kind,
                        "description": f"found by benchmarks/fuzz.py (seed {args.seed}): {err}",
                        "vertices": vert.tolist(), "segments": seg.tolist(), "holes": holes,
                        "options": {k: v for k, v in opts.items()
                                    if k not in ("variant", "point")},
                        "expect": {"valid": True}, "bug": f"fuzz finding: {err[:200]}"}
                if opts:
                    combo = [opts["variant"], opts["point"]]
                    case["combos"] = [combo]
                    case["failing"] = [combo]
                else:
                    case["failing"] = True
                with open(os.path.join(args.out, name + ".json"), "w") as f:
                    json.dump(case, f, indent=1)
                print(f"{status}: {name}: {err.splitlines()[0] if err else ''}", flush=True)
    dt = time.time() - t0
    print(f"{n} cases in {dt:.0f} s: " + ", ".join(f"{k} {v}" for k, v in counts.items()))


if __name__ == "__main__":
    main()
