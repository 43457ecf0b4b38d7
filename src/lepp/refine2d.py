"""Driver of the LEPP-Delaunay quality algorithms (paper sections 3-7) over the engine.

The kernels (lepp.tri.refine) run in chunks; this loop grows the arrays when they are
nearly full, records the trace, reports progress, honours budgets, and turns Ctrl-C into
an incomplete mesh instead of an exception.
"""
import math
import sys
import time

import numpy as np

from .errors import InputError
from .tri.mesh import SUPER, grow
from .tri import refine as K
from .tri.constrain import legalize_all
from .tri.criteria import EXEMPT_CAUSES, SHELL_ANGLE

_VARIANTS = {"ordered": 0, "non-ordered": 1, "all-triangles": 2}
_POINTS = {"midpoint": 0, "centroid": 1, "offcenter": 2}  # lepp.choose_point's rule codes
_CRITERIA = ("angle", "aspect")
MAX_ANGLE = 34.0           # above this the algorithms are not expected to terminate
PER_TARGET = 200           # insertions spent on one target before it is given up
SAFETY_VERTICES = 50_000_000
STALL_ROUNDS = 8           # all-triangles: rounds without a new fewest-bad count
STALL_WINDOW = 20_000      # queue variants: insertions without a new least work-to-do
                           # (or the mesh size then, if larger) before the safeguard


def _number(name, value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(v):
        raise InputError(f"{name} must be finite, got {value!r}")
    return v


def check_options(min_angle, max_area, variant, point, criterion, max_vertices,
                  max_triangles, max_aspect, size=None):
    """Raise InputError on an option that is not understood (before any work)."""
    if variant not in _VARIANTS:
        raise InputError(f"variant must be one of {sorted(_VARIANTS)}, got {variant!r}")
    if point not in _POINTS:
        raise InputError(f"point must be one of {sorted(_POINTS)}, got {point!r}")
    if criterion not in _CRITERIA:
        raise InputError(f"criterion must be one of {sorted(_CRITERIA)}, got {criterion!r}")
    if min_angle is not None:
        e = _number("min_angle", min_angle)
        if not (0.0 < e <= MAX_ANGLE):
            raise InputError(f"min_angle must be in (0, {MAX_ANGLE}] degrees, got {min_angle}")
    if max_area is not None:
        a = _number("max_area", max_area)
        if not (a > 0.0 and np.isfinite(a)):
            raise InputError(f"max_area must be a positive number, got {max_area}")
    if max_aspect is not None and not (_number("max_aspect", max_aspect) >=
                                       4.0 / math.sqrt(3.0)):
        raise InputError(f"max_aspect must be at least 4/sqrt(3) = 2.309 (the ratio of the "
                         f"30-60-90 triangle that longest-edge bisection makes; a smaller "
                         f"bound cannot be met), got {max_aspect}")
    for name, val in (("max_vertices", max_vertices), ("max_triangles", max_triangles)):
        if val is not None:
            v = _number(name, val)
            if int(v) != v or v < 1:
                raise InputError(f"{name} must be a positive integer, got {val!r}")
    if size is not None and not callable(size):
        raise InputError(f"size must be a callable size(x, y) -> edge length, got {size!r}")


class _Run:
    """Growable arrays of one refinement run."""

    def __init__(self, st, tracing):
        self.st = st
        self.tracing = tracing
        n_tri = st.n_tri
        self.AMAX = np.full(len(st.ALIVE), np.inf)
        self.BIN = np.full(len(st.ALIVE), -1, np.int8)
        self.APEX = np.zeros(len(st.P), np.uint8)
        # VSEG[v]: the input segment (engine marker C) a Steiner vertex lies on, else 0;
        # SEGEND[k]: the two end vertices of the segment with marker k
        self.VSEG = np.zeros(len(st.P), np.int32)
        self.SEGEND = st.seg_ends
        qcap = max(1024, 2 * n_tri)
        self.HK = np.empty(qcap)
        self.HT = np.empty(qcap, np.int32)
        self.HS = np.empty(qcap, np.int64)
        self.AT = np.empty(qcap, np.int32)
        self.AS = np.empty(qcap, np.int64)
        self.CT = np.zeros(16, np.int64)
        self.CT[0] = n_tri
        self.CT[1] = st.n_v
        self.CT[5] = int(st.ALIVE[:n_tri].sum())
        self.hist = np.zeros(4, np.int64)
        tcap = max(1024, 4 * n_tri) if tracing else 1
        self.TK = np.empty(tcap)
        self.TT = np.empty(tcap, np.int32)
        self.TS = np.empty(tcap, np.int64)
        self.TR = np.empty((1024 if tracing else 1, 5))
        self.stack = np.empty(len(st.P) + 16, np.int32)
        self.starbuf = np.empty(4096, np.int32)
        # resolution floor: no edge shorter than 2^-36 of the domain's extent, nor than
        # 2^-40 of the coordinates' magnitude (some 2^12 ulps), is split
        used = st.P[SUPER: st.n_v]
        ext = float(np.max(used.max(axis=0) - used.min(axis=0)))
        mag = float(np.abs(used).max())
        self.min_len2 = max(ext * 2.0 ** -36, mag * 2.0 ** -40) ** 2

    def room(self, n_tri_more, n_v_more):
        st = self.st
        need_t = int(self.CT[0]) + n_tri_more
        if need_t > len(st.ALIVE):
            cap = max(need_t, int(1.5 * len(st.ALIVE)) + 64)
            st.V = grow(st.V, 3 * cap, -1)
            st.TW = grow(st.TW, 3 * cap, -1)
            st.C = grow(st.C, 3 * cap, 0)
            st.ALIVE = grow(st.ALIVE, cap, 0)
            self.AMAX = grow(self.AMAX, cap, np.inf)
            self.BIN = grow(self.BIN, cap, -1)
        need_v = int(self.CT[1]) + n_v_more
        if need_v > len(st.P):
            cap = max(need_v, int(1.5 * len(st.P)) + 64)
            st.P = grow(st.P, cap, 0.0)
            st.VE = grow(st.VE, cap, -1)
            self.APEX = grow(self.APEX, cap, 0)
            self.VSEG = grow(self.VSEG, cap, 0)
            self.stack = np.empty(cap + 16, np.int32)

    def grow_queue(self, min_free):
        if int(self.CT[3]) + min_free > len(self.HK):
            cap = max(2 * len(self.HK), int(self.CT[3]) + min_free)
            # unroll a FIFO ring into the new array (a heap has head 0: order kept)
            idx = (int(self.CT[2]) + np.arange(int(self.CT[3]))) % len(self.HK)
            self.HK = grow(self.HK[idx], cap, 0.0)
            self.HT = grow(self.HT[idx], cap, 0)
            self.HS = grow(self.HS[idx], cap, 0)
            self.CT[2] = 0
        if int(self.CT[11]) + min_free > len(self.AT):
            cap = max(2 * len(self.AT), int(self.CT[11]) + min_free)
            idx = (int(self.CT[10]) + np.arange(int(self.CT[11]))) % len(self.AT)
            self.AT = grow(self.AT[idx], cap, 0)
            self.AS = grow(self.AS[idx], cap, 0)
            self.CT[10] = 0

    def grow_trace(self):
        if not self.tracing:
            return
        if int(self.CT[8]) + 2 > len(self.TR):
            self.TR = grow(self.TR, 2 * len(self.TR), 0.0)
        if int(self.CT[9]) + 64 > len(self.TK):
            cap = 2 * len(self.TK)
            self.TK = grow(self.TK, cap, 0.0)
            self.TT = grow(self.TT, cap, 0)
            self.TS = grow(self.TS, cap, 0)


def _region_areas(st, run, max_area):
    n_tri = st.n_tri
    amax = np.full(n_tri, np.inf if max_area is None else float(max_area))
    if st.regions is not None and st.regions.shape[1] == 4:
        ra = st.regions[:, 3]
        reg = st.region[:n_tri]
        has = reg >= 0
        vals = ra[np.maximum(reg, 0)]
        use = has & (vals > 0) & np.isfinite(vals)
        amax[use] = np.minimum(amax[use], vals[use])
    run.AMAX[:n_tri] = amax


def _corners(st, slots):
    """Corner coordinates (k, 3, 2) of the triangles in the given slots."""
    return st.P[st.V.reshape(-1, 3)[slots]]


def _areas(pts):
    """Areas of triangles given by their counter-clockwise corners (k, 3, 2)."""
    d1 = pts[:, 1] - pts[:, 0]
    d2 = pts[:, 2] - pts[:, 0]
    return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


def _apply_size(st, run, size):
    """Area bound per triangle from the size function at its centroid (equilateral area
    of the target edge length); returns how many triangles are still too large."""
    n_tri = int(run.CT[0])
    alive = np.flatnonzero(st.ALIVE[:n_tri])
    pts = _corners(st, alive)
    cen = pts.mean(axis=1)
    h = np.asarray(size(cen[:, 0], cen[:, 1]), dtype=np.float64)
    if h.shape == ():
        h = np.full(len(alive), float(h))
    if h.shape != (len(alive),) or not np.all(np.isfinite(h)) or np.any(h <= 0):
        raise InputError("size(x, y) must return positive finite edge lengths, one per point")
    bound = math.sqrt(3.0) / 4.0 * h * h
    run.AMAX[alive] = np.minimum(run.AMAX[alive], bound)
    return int(np.sum(_areas(pts) > bound))


def _presize(st, run, max_v, max_t):
    """Allocate once for the triangles the area bounds ask for (about 1.6 triangles per
    bound's area at 30 degrees) instead of growing the arrays step by step; the kernel
    still asks for more room if the estimate is short."""
    n_tri = st.n_tri
    amax = run.AMAX[:n_tri]
    alive = (st.ALIVE[:n_tri] != 0) & np.isfinite(amax) & (amax > 0)
    if not alive.any():
        return
    area = _areas(_corners(st, np.flatnonzero(alive)))
    est = 1.6 * float(np.sum(area / amax[alive])) + int(run.CT[5])
    est = min(est, 2.0 * (max_v - int(run.CT[1])) + int(run.CT[5]), float(max_t), 5e7)
    more_t = int(est) - int(run.CT[0])
    if more_t > 1024:
        run.room(more_t, more_t // 2)
        run.grow_queue(more_t // 8)


def shape_bounds(min_angle, criterion, max_aspect):
    """(sin^2 of the angle bound or -1, the aspect bound or inf, the exemption threshold
    theta in radians or 0, the angle e of the trace bins in degrees or 0).

    ``min_angle=e`` asks for the angle criterion, or with ``criterion="aspect"`` for the
    aspect bound 2 cot(e) (the aspect ratio of the (e, e, 180 - 2e) triangle, the worst
    among triangles whose smallest angle is e: the paper's figure 6); ``max_aspect=R``
    adds the aspect bound R to whatever ``min_angle`` asks.  A triangle is bad when it
    fails any of them.  theta is the corner threshold of tri/criteria.py: e under the
    angle criterion, asin(1/R) under the aspect one, the larger with both."""
    s2b, aspb, theta, e_deg = -1.0, math.inf, 0.0, 0.0
    if min_angle is not None:
        e_deg = float(min_angle)
        if criterion == "aspect":
            if max_aspect is not None:
                raise InputError("criterion='aspect' with min_angle means the aspect bound "
                                 "2 cot(min_angle); max_aspect gives a second aspect bound: "
                                 "pass one of min_angle and max_aspect, or criterion='angle' "
                                 "to ask for both an angle and an aspect bound")
            aspb = 2.0 / math.tan(math.radians(e_deg))
        else:
            s2b = math.sin(math.radians(e_deg)) ** 2
            theta = math.radians(e_deg)
    if max_aspect is not None:
        aspb = float(max_aspect)
    if aspb < math.inf:
        theta = max(theta, math.asin(1.0 / aspb))
        if e_deg == 0.0:
            e_deg = math.degrees(math.asin(1.0 / aspb))
    return s2b, aspb, theta, e_deg


def refine_state(st, *, min_angle=None, max_area=None, size=None, max_vertices=None,
                 max_triangles=None, variant="ordered", point="midpoint", criterion="angle",
                 max_aspect=None, trace=False, progress=False, callback=None):
    """Run the paper's algorithms on a constrained Delaunay state; return a TriMesh."""
    from .mesh2d import to_trimesh

    check_options(min_angle, max_area, variant, point, criterion, max_vertices,
                  max_triangles, max_aspect, size)
    s2b, aspb, ex_rad, e_deg = shape_bounds(min_angle, criterion, max_aspect)
    var = _VARIANTS[variant]
    if var == 0 and _POINTS[point] == 2:
        var = 3  # the off-centre rule's order: smallest bad triangle first (tri/placement.py)
    # the point rule code of lepp.choose_point: 0 midpoint, 1 centroid, 2 + theta off-centre
    centroid = float(_POINTS[point]) + (ex_rad if _POINTS[point] >= 2 else 0.0)
    tracing = bool(trace)
    run = _Run(st, tracing)
    _region_areas(st, run, max_area)
    K.find_apexes(st.P, st.V, st.TW, st.C, st.ALIVE, st.n_tri, math.radians(SHELL_ANGLE),
                  ex_rad, run.APEX)
    max_v = SAFETY_VERTICES + SUPER if max_vertices is None else int(max_vertices) + SUPER
    max_t = np.iinfo(np.int64).max if max_triangles is None else int(max_triangles)
    reason = None
    bar = _progress_bar(progress)
    t_start = time.perf_counter()
    rows_all = []
    size_rounds = 0
    fallback = None
    if size is not None:
        _apply_size(st, run, size)
    _presize(st, run, max_v, max_t)

    def report_progress():
        info = {"vertices": int(run.CT[1]) - SUPER, "triangles": int(run.CT[5]),
                "queued": int(run.CT[3] + run.CT[11]), "inserted": int(run.CT[4]),
                "seconds": time.perf_counter() - t_start}
        if bar is not None:
            bar(info)
        if callback is not None:
            callback(info)

    chunk = 20000 if (callback is None and bar is None) else 5000
    try:
        while True:
            if var in (0, 1, 3):
                reason = _run_queue(st, run, var, centroid, s2b, aspb, ex_rad, e_deg, max_v,
                                    max_t, chunk, report_progress)
                if reason is not None and reason.startswith("stalled") and centroid != 1.0:
                    # safeguard: the midpoint rule fell into a self-similar cascade (a
                    # known behaviour near 30 degrees); finish with the centroid rule
                    fallback = f"{variant}+centroid after the {point} rule stalled"
                    reason = _run_queue(st, run, var, 1.0, s2b, aspb, ex_rad, e_deg,
                                        max_v, max_t, chunk, report_progress)
            else:
                reason = _run_rounds(st, run, centroid, s2b, aspb, ex_rad, e_deg, max_v,
                                     max_t, rows_all, report_progress)
                if reason is not None and reason.startswith("stalled"):
                    # safeguard: the rounds stopped improving (the midpoint rule near 30
                    # degrees); finish the remaining bad triangles worst first
                    fallback = "ordered+centroid after all-triangles rounds stalled"
                    if tracing:
                        run.CT[8] = 0
                    reason = _run_queue(st, run, 0, 1.0, s2b, aspb, ex_rad, e_deg,
                                        max_v, max_t, chunk, report_progress)
                    if tracing:
                        rows_all.extend(map(tuple, run.TR[: int(run.CT[8])]))
            if reason is not None or size is None:
                break
            size_rounds += 1
            st.n_tri = int(run.CT[0])
            if _apply_size(st, run, size) == 0 or size_rounds > 30:
                break
    except KeyboardInterrupt:
        reason = "interrupted"
    st.n_tri = int(run.CT[0])
    st.n_v = int(run.CT[1])
    if bar is not None:
        bar(None)
    # safety net: a constrained Lawson sweep over the whole mesh.  The incremental flips
    # normally leave nothing to do (final_flips = 0); a fuzz case after a stall did
    # (tests/regressions/refine_not_cdt_after_stall_scale_1e-11.json).
    final_flips = legalize_all(st.P, st.V, st.TW, st.C, st.VE, st.ALIVE, st.n_tri)

    # what is still bad, and why
    n_tri = st.n_tri
    out = np.empty(n_tri, np.int32)
    exo = np.empty(n_tri, np.int32)
    cause = np.empty(n_tri, np.int8)
    nbad, nex = K.scan_bad(st.P, st.V, st.TW, st.C, st.ALIVE, run.APEX, run.VSEG, run.SEGEND, run.AMAX, n_tri,
                           s2b, aspb, ex_rad, out, exo, cause)
    amin, h0, h1, h2 = K.quality_summary(st.P, st.V, st.ALIVE, n_tri, e_deg)
    # output id of each slot (slots of dead triangles are dropped); needed only for lists
    alive_ids = (np.cumsum(st.ALIVE[:n_tri], dtype=np.int64) - 1) if (nbad or nex) else None
    ang_ok = amin
    if nex:
        keep = np.ones(n_tri, bool)
        keep[exo[:nex]] = False
        keep &= st.ALIVE[:n_tri] != 0
        ang_ok = K.quality_summary(st.P, st.V, (st.ALIVE[:n_tri] * keep).astype(np.uint8),
                                   n_tri, e_deg)[0]
    rep = {
        "min_angle": float(amin),
        "min_angle_non_exempt": float(ang_ok),
        "inserted": int(run.CT[4]),
        "still_bad": int(nbad),
        "small_input_angle_triangles": [int(alive_ids[t]) for t in exo[:nex]] if nex else [],
        "exempt": {name: int(np.sum(cause[:nex] == code))
                   for code, name in EXEMPT_CAUSES.items()},
        "exempt_triangles": {name: [int(alive_ids[t]) for t in exo[:nex][cause[:nex] == code]]
                             if nex else [] for code, name in EXEMPT_CAUSES.items()},
        "targets_given_up": int(run.CT[6]),
        "final_flips": int(final_flips),
        "seconds": time.perf_counter() - t_start,
    }
    if nbad == 0 and reason in ("budget", None):
        reason = None  # the budget was reached exactly when nothing was left to do
    if reason is None and nbad:
        reason = "stalled: some targets could not be improved"
    if reason is None and run.CT[6] and nbad:
        reason = "stalled"
    rep["stopped"] = reason or "done"
    if fallback:
        rep["fallback"] = fallback
    if nbad:
        rep["bad_triangles"] = [int(alive_ids[t]) for t in out[:min(nbad, 1000)]]
    trace_out = None
    if tracing:
        if var in (0, 1):
            rows = run.TR[: int(run.CT[8])]
        else:
            rows = np.array(rows_all, dtype=np.float64).reshape(-1, 5)
        if not hasattr(run, "v0"):  # nothing was refined
            _start_trace(st, run, e_deg)
        trace_out = {
            "vertices": np.concatenate([[run.v0 - SUPER], rows[:, 0] - SUPER]).astype(np.int64),
            "min_angle": np.concatenate([[run.amin0], rows[:, 1]]),
            "bins": np.vstack([run.hist0[None, :3], rows[:, 2:5]]).astype(np.int64),
            "bin_edges": np.array([0.0, 10.0, 20.0, e_deg]),
        }
    return to_trimesh(st, complete=(nbad == 0 and reason is None), extra_report=rep,
                      trace=trace_out)


def _start_trace(st, run, e_deg):
    n_tri = int(run.CT[0])
    run.v0 = int(run.CT[1])
    amin, h0, h1, h2 = K.quality_summary(st.P, st.V, st.ALIVE, n_tri, e_deg)
    run.amin0 = amin
    run.hist0 = np.array([h0, h1, h2, 0])


def _run_queue(st, run, var, centroid, s2b, aspb, ex_rad, e_deg, max_v, max_t, chunk,
               report_progress):
    ordered = 1 if var == 0 else (2 if var == 3 else 0)  # refine.enqueue's queue order
    n_tri = int(run.CT[0])
    K.fill_queue(st.P, st.V, st.TW, st.C, st.ALIVE, run.APEX, run.VSEG, run.SEGEND, run.AMAX, run.HK, run.HT,
                 run.HS, run.AT, run.AS, run.CT, ordered, n_tri, s2b, aspb, ex_rad)
    while run.CT[7]:
        run.grow_queue(max(len(run.HK), len(run.AT)) + 1)
        K.fill_queue(st.P, st.V, st.TW, st.C, st.ALIVE, run.APEX, run.VSEG, run.SEGEND, run.AMAX, run.HK, run.HT,
                     run.HS, run.AT, run.AS, run.CT, ordered, n_tri, s2b, aspb, ex_rad)
    if run.tracing:
        if not hasattr(run, "v0"):
            _start_trace(st, run, e_deg)
        K.init_trace(st.P, st.V, st.ALIVE, n_tri, e_deg, run.BIN, run.hist, run.TK, run.TT,
                     run.TS, run.CT)
    best = None
    while True:
        code = K.refine_kernel(st.P, st.V, st.TW, st.C, st.VE, st.ALIVE, run.APEX, run.VSEG, run.SEGEND, run.AMAX,
                               run.HK, run.HT, run.HS, run.AT, run.AS, run.CT, var, centroid,
                               s2b, aspb,
                               ex_rad, max_v, max_t, PER_TARGET,
                               chunk if chunk < 20000 else max(chunk, int(run.CT[5])),
                               run.stack, run.starbuf,
                               run.BIN, run.hist, run.TK, run.TT, run.TS, run.TR,
                               run.tracing, run.min_len2, e_deg)
        if code == K.DONE:
            return None
        if code == K.BUDGET:
            return "budget"
        if code == K.PAUSE:
            report_progress()
            n_tri = int(run.CT[0])
            ins = int(run.CT[4])
            work = K.progress_measure(st.P, st.V, st.TW, st.C, st.ALIVE, run.APEX,
                                      run.VSEG, run.SEGEND, run.AMAX, int(run.CT[0]), s2b,
                                      aspb, ex_rad)
            if best is None or _better(work, best[0]):
                best = (_best_of(work, best[0] if best else None), ins, int(run.CT[5]))
            elif ins - best[1] > max(STALL_WINDOW, best[2]):
                return "stalled: the number of bad triangles stopped decreasing"
            continue
        # NEED_ROOM
        run.room(1024, 512)
        overflow = run.CT[7] != 0
        run.grow_queue(1024)
        run.grow_trace()
        if overflow:
            n_tri = int(run.CT[0])
            run.grow_queue(max(len(run.HK), len(run.AT)))
            K.fill_queue(st.P, st.V, st.TW, st.C, st.ALIVE, run.APEX, run.VSEG, run.SEGEND, run.AMAX, run.HK,
                         run.HT, run.HS, run.AT, run.AS, run.CT, ordered, n_tri, s2b, aspb, ex_rad)
            if run.tracing:
                run.grow_trace()
                K.init_trace(st.P, st.V, st.ALIVE, n_tri, e_deg, run.BIN, run.hist, run.TK,
                             run.TT, run.TS, run.CT)
                run.TK = grow(run.TK, max(len(run.TK), 2 * int(run.CT[9]) + 1024), 0.0)
                run.TT = grow(run.TT, len(run.TK), 0)
                run.TS = grow(run.TS, len(run.TK), 0)


def _better(work, best):
    """Some component of the work measure reached a new minimum."""
    return any(w < b for w, b in zip(work, best))


def _best_of(work, best):
    return tuple(work) if best is None else tuple(min(w, b) for w, b in zip(work, best))


def _run_rounds(st, run, centroid, s2b, aspb, ex_rad, e_deg, max_v, max_t, rows,
                report_progress):
    """All-triangles variant: rounds until no bad triangle is left (or a bound)."""
    if run.tracing and not hasattr(run, "v0"):
        _start_trace(st, run, e_deg)
    rounds = 0
    best = None
    while True:
        n_tri = int(run.CT[0])
        out = np.empty(n_tri, np.int32)
        exo = np.empty(n_tri, np.int32)
        cause = np.empty(n_tri, np.int8)
        nbad, _ = K.scan_bad(st.P, st.V, st.TW, st.C, st.ALIVE, run.APEX, run.VSEG, run.SEGEND, run.AMAX, n_tri,
                             s2b, aspb, ex_rad, out, exo, cause)
        if nbad == 0:
            return None
        if run.CT[1] >= max_v or run.CT[5] + 2 > max_t:
            return "budget"
        run.room(2 * nbad + 8, nbad + 8)
        bufs = (np.empty(nbad, np.int64), np.empty(nbad), np.empty(nbad),
                np.empty(nbad, np.int32), np.empty(nbad, np.int32), np.empty(nbad, np.int32))
        work = K.progress_measure(st.P, st.V, st.TW, st.C, st.ALIVE, run.APEX, run.VSEG, run.SEGEND, run.AMAX,
                                  n_tri, s2b, aspb, ex_rad)
        if best is None or _better(work, best[0]):
            best = (_best_of(work, best[0] if best else None), rounds)
        elif rounds - best[1] > STALL_ROUNDS:
            return "stalled: the number of bad triangles stopped decreasing"
        done = K.all_triangles_round(st.P, st.V, st.TW, st.C, st.VE, st.ALIVE, run.APEX,
                                     run.VSEG, run.SEGEND, run.AMAX, run.CT, out, nbad, centroid, max_v, max_t,
                                     run.stack, *bufs, run.min_len2)
        rounds += 1
        if run.tracing:
            amin, h0, h1, h2 = K.quality_summary(st.P, st.V, st.ALIVE, int(run.CT[0]), e_deg)
            rows.append((run.CT[1], amin, h0, h1, h2))
        report_progress()
        if done == 0:
            return "stalled: no point could be inserted"
        if rounds > 10000:
            return "stalled: round limit"


def _progress_bar(progress):
    if not progress:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        tqdm = None
    if tqdm is not None:
        bar = tqdm(unit=" vertices", desc="lepp", leave=False)
        state = {"n": 0}

        def update(info):
            if info is None:
                bar.close()
                return
            bar.update(info["vertices"] - state["n"])
            state["n"] = info["vertices"]
            bar.set_postfix(triangles=info["triangles"], queued=info["queued"])
        return update

    def plain(info):
        if info is None:
            sys.stderr.write("\n")
            return
        sys.stderr.write(f"\rlepp: {info['vertices']} vertices, {info['triangles']} "
                         f"triangles, {info['queued']} queued")
        sys.stderr.flush()
    return plain
