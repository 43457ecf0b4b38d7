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
from ._jit import checkpoint
from .options import check_options
from .tri.mesh import SUPER, grow
from . import _driver as _drv
from .tri import refine as K
from .tri.state import Bounds, RoundPoints
from .tri.delaunay import legalize_all, lawson, count_inverted
from ._codes import OK, FULL, BUDGET, PAUSE, LAWSON_STAR
from .tri.criteria import EXEMPT_CAUSES, SHELL_ANGLE

_VARIANTS = {"ordered": 0, "non-ordered": 1, "all-triangles": 2}
_POINTS = {"midpoint": 0, "centroid": 1, "offcenter": 2}  # lepp.choose_point rule codes
_CRITERIA = ("angle", "aspect")
# split_segments -> Bounds.keep (tri/criteria.py KEEP_*): which segments take no Steiner point
SPLIT_SEGMENTS = {"all": 0, "interior": 1, "none": 2}
PER_TARGET = 200           # insertions spent on one target before it is given up
SAFETY_VERTICES = 50_000_000
_INT64_MAX = int(np.iinfo(np.int64).max)
KEEP_REFILLS = 100         # split_segments: queue rebuilds after the queue ran empty
STALL_ROUNDS = 8           # all-triangles: rounds without a new fewest-bad count
STALL_WINDOW = 20_000      # queue variants: insertions without a new least work-to-do
                           # (or the mesh size then, if larger) before the safeguard


def _region_areas(st, max_area):
    """Area bound of every slot from max_area and the regional bounds; returns whether
    any slot has one (AMAX starts at inf: without a bound nothing is written)."""
    regional = st.regions is not None and st.regions.shape[1] == 4
    if max_area is None and not regional:
        return False
    n_tri = st.n_tri
    amax = np.full(n_tri, np.inf if max_area is None else float(max_area))
    if st.regions is not None and st.regions.shape[1] == 4:
        ra = st.regions[:, 3]
        reg = st.region[:n_tri]
        has = reg >= 0
        vals = ra[np.maximum(reg, 0)]
        use = has & (vals > 0) & np.isfinite(vals)
        amax[use] = np.minimum(amax[use], vals[use])
    st.AMAX[:n_tri] = amax
    return True


def _corners(st, slots):
    """Corner coordinates (k, 3, 2) of the triangles in the given slots."""
    return st.P[st.V.reshape(-1, 3)[slots]]


def _areas(pts):
    """Areas of triangles given by their counter-clockwise corners (k, 3, 2)."""
    d1 = pts[:, 1] - pts[:, 0]
    d2 = pts[:, 2] - pts[:, 0]
    return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


def _apply_size(st, size):
    """Area bound per triangle from the size function at its centroid (equilateral area
    of the target edge length); returns how many triangles are still too large."""
    n_tri = int(st.CT[K.N_TRI])
    alive = np.flatnonzero(st.ALIVE[:n_tri])
    pts = _corners(st, alive)
    cen = pts.mean(axis=1)
    h = np.asarray(size(cen[:, 0], cen[:, 1]), dtype=np.float64)
    if h.shape == ():
        h = np.full(len(alive), float(h))
    if h.shape != (len(alive),) or not np.all(np.isfinite(h)) or np.any(h <= 0):
        raise InputError("size(x, y) must return positive finite edge lengths, one per point")
    bound = math.sqrt(3.0) / 4.0 * h * h
    st.AMAX[alive] = np.minimum(st.AMAX[alive], bound)
    return int(np.sum(_areas(pts) > bound))


def _presize(st, max_v, max_t):
    """Allocate once for the triangles the area bounds ask for (about 1.6 triangles per
    bound's area at 30 degrees) instead of growing the arrays step by step; the kernel
    still asks for more room if the estimate is short."""
    if _drv.tiny_buffers():
        return  # the tests' tiny buffers: grow step by step
    n_tri = st.n_tri
    amax = st.AMAX[:n_tri]
    alive = (st.ALIVE[:n_tri] != 0) & np.isfinite(amax) & (amax > 0)
    if not alive.any():
        return
    area = _areas(_corners(st, np.flatnonzero(alive)))
    CT = st.CT
    est = 1.6 * float(np.sum(area / amax[alive])) + int(CT[K.N_ALIVE])
    est = min(est, 2.0 * (max_v - int(CT[K.N_V])) + int(CT[K.N_ALIVE]), float(max_t), 5e7)
    more_t = int(est) - int(CT[K.N_TRI])
    if more_t > 1024:
        st.room(more_t, more_t // 2)
        st.grow_queue(more_t // 8)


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


def check_split_segments(split_segments):
    """The Bounds.keep code of `split_segments`, or InputError."""
    if not isinstance(split_segments, str) or split_segments not in SPLIT_SEGMENTS:
        raise InputError(f"split_segments must be one of {sorted(SPLIT_SEGMENTS)}, got "
                         f"{split_segments!r}")
    return SPLIT_SEGMENTS[split_segments]


def refine_state(st, *, min_angle=None, max_area=None, size=None, max_vertices=None,
                 max_triangles=None, variant="ordered", point="midpoint", criterion="angle",
                 max_aspect=None, trace=False, progress=False, callback=None,
                 split_segments="all", cleanup=True, checked=False):
    """Run the paper's algorithms on the driver state of build_cdt (an Engine); return a
    TriMesh.  ``cleanup``: then remove the Steiner vertices whose removal keeps every
    criterion (tri/thin.py; not under split_segments).  ``checked=True``: the options
    were checked already (triangulate)."""
    from .mesh2d import to_trimesh

    if not checked:
        check_options(min_angle, max_area, variant, point, criterion, max_vertices,
                      max_triangles, max_aspect, size)
    s2b, aspb, ex_rad, e_deg = shape_bounds(min_angle, criterion, max_aspect)
    B = Bounds(float(s2b), float(aspb), float(ex_rad), check_split_segments(split_segments))
    var = _VARIANTS[variant]
    if var == 0 and _POINTS[point] == 2:
        var = 3  # ordered + off-centre: the queue by placement.size_key (tri/placement.py)
    # the point rule code of lepp.choose_point: 0 midpoint, 1 centroid, 2 + theta off-centre
    centroid = float(_POINTS[point]) + (ex_rad if _POINTS[point] == 2 else 0.0)
    tracing = bool(trace)
    n_v0 = st.n_v          # vertices before refinement: never removed by the cleanup
    st.start_refinement(tracing)
    areas = _region_areas(st, max_area)
    K.find_apexes(st.mesh, st.n_tri, math.radians(SHELL_ANGLE), ex_rad, st.APEX)
    max_v = SAFETY_VERTICES + SUPER if max_vertices is None else int(max_vertices) + SUPER
    max_t = _INT64_MAX if max_triangles is None else int(max_triangles)
    reason = None
    bar = _progress_bar(progress)
    t_start = time.perf_counter()
    rows_all = []
    size_rounds = 0
    fallback = None
    if size is not None:
        _apply_size(st, size)
    if areas or size is not None:   # without an area bound there is nothing to presize for
        _presize(st, max_v, max_t)

    def report_progress():
        info = {"vertices": int(st.CT[K.N_V]) - SUPER, "triangles": int(st.CT[K.N_ALIVE]),
                "queued": int(st.CT[K.Q_SIZE] + st.CT[K.A_SIZE]), "inserted": int(st.CT[K.N_INSERTED]),
                "seconds": time.perf_counter() - t_start}
        if bar is not None:
            bar(info)
        if callback is not None:
            callback(info)

    chunk = 20000 if (callback is None and bar is None) else 5000
    try:
        while True:
            if var in (0, 1, 3):
                reason = _run_queue(st, var, centroid, B, e_deg, max_v, max_t, chunk,
                                    report_progress)
                if reason is not None and reason.startswith("stalled") and centroid != 1.0:
                    # safeguard: the midpoint rule fell into a self-similar cascade (a
                    # known behaviour near 30 degrees); finish with the centroid rule
                    fallback = f"{variant}+centroid after the {point} rule stalled"
                    reason = _run_queue(st, var, 1.0, B, e_deg, max_v, max_t, chunk,
                                        report_progress)
            else:
                reason = _run_rounds(st, centroid, B, e_deg, max_v, max_t, rows_all,
                                     report_progress)
                if reason is not None and reason.startswith("stalled"):
                    # safeguard: the rounds stopped improving (the midpoint rule near 30
                    # degrees); finish the remaining bad triangles worst first
                    fallback = "ordered+centroid after all-triangles rounds stalled"
                    if tracing:
                        st.CT[K.TR_ROWS] = 0
                    reason = _run_queue(st, 0, 1.0, B, e_deg, max_v, max_t, chunk,
                                        report_progress)
                    if tracing:
                        rows_all.extend(map(tuple, st.TR[: int(st.CT[K.TR_ROWS])]))
            if reason is not None or size is None:
                break
            size_rounds += 1
            st.n_tri = int(st.CT[K.N_TRI])
            if _apply_size(st, size) == 0 or size_rounds > 30:
                break
    except KeyboardInterrupt:
        reason = "interrupted"
    st.end_refinement()
    if bar is not None:
        bar(None)
    removed, t_clean = 0, 0.0
    # not after a budget (the mesh is the best for that budget, not a finished one) or
    # Ctrl-C, nor under split_segments (tri/thin.py says why)
    if cleanup and B.keep == 0 and reason not in ("budget", "interrupted"):
        removed, t_clean = _cleanup(st, B, n_v0)
    # safety net: a constrained Lawson sweep over the whole mesh.  The incremental flips
    # normally leave nothing to do (final_flips = 0); a fuzz case after a stall did
    # (tests/regressions/refine_not_cdt_after_stall_scale_1e-11.json).
    final_flips = _legalize_all(st)
    if count_inverted(st.mesh, st.n_tri):
        raise _drv.internal_error("refinement left inverted triangles", 0)

    # what is still bad, and why
    n_tri = st.n_tri
    out = np.empty(n_tri, np.int32)
    exo = np.empty(n_tri, np.int32)
    cause = np.empty(n_tri, np.int8)
    nbad, nex = K.scan_bad(st.mesh, st.marks, n_tri, B, out, exo, cause)
    amin, h0, h1, h2 = K.quality_summary(st.mesh, n_tri, e_deg)
    # output id of each slot (slots of dead triangles are dropped); needed only for lists
    alive_ids = (np.cumsum(st.ALIVE[:n_tri], dtype=np.int64) - 1) if (nbad or nex) else None
    ang_ok = amin
    if nex:
        keep = np.ones(n_tri, bool)
        keep[exo[:nex]] = False
        keep &= st.ALIVE[:n_tri] != 0
        ang_ok = K.quality_summary(
            st.mesh._replace(ALIVE=(st.ALIVE[:n_tri] * keep).astype(np.uint8)), n_tri,
            e_deg)[0]
    rep = {
        "min_angle": float(amin),
        "min_angle_non_exempt": float(ang_ok),
        "inserted": int(st.CT[K.N_INSERTED]),
        "still_bad": int(nbad),
        "small_input_angle_triangles": [int(alive_ids[t]) for t in exo[:nex]] if nex else [],
        "exempt": {name: int(np.sum(cause[:nex] == code)) if nex else 0
                   for code, name in EXEMPT_CAUSES.items()},
        "exempt_triangles": {name: [int(alive_ids[t]) for t in exo[:nex][cause[:nex] == code]]
                             if nex else [] for code, name in EXEMPT_CAUSES.items()},
        "targets_given_up": int(st.CT[K.N_GIVEN_UP]),
        "final_flips": int(final_flips),
        "removed": int(removed),
        "cleanup_seconds": t_clean,
        "seconds": time.perf_counter() - t_start,
    }
    if nbad == 0 and reason in ("budget", None):
        reason = None  # the budget was reached exactly when nothing was left to do
    if reason is None and nbad:
        reason = "stalled: some targets could not be improved"
    if reason is None and st.CT[K.N_GIVEN_UP] and nbad:
        reason = "stalled"
    rep["stopped"] = reason or "done"
    if fallback:
        rep["fallback"] = fallback
    if nbad:
        rep["bad_triangles"] = [int(alive_ids[t]) for t in out[:min(nbad, 1000)]]
    trace_out = None
    if tracing:
        if var in (0, 1):
            rows = st.TR[: int(st.CT[K.TR_ROWS])]
        else:
            rows = np.array(rows_all, dtype=np.float64).reshape(-1, 5)
        if st.v0 is None:  # nothing was refined
            _start_trace(st, e_deg)
        if removed:        # one more row: the mesh after the cleanup
            rows = np.vstack([rows, [[st.n_v, amin, h0, h1, h2]]])
        trace_out = {
            "vertices": np.concatenate([[st.v0 - SUPER], rows[:, 0] - SUPER]).astype(np.int64),
            "min_angle": np.concatenate([[st.amin0], rows[:, 1]]),
            "bins": np.vstack([st.hist0[None, :3], rows[:, 2:5]]).astype(np.int64),
            "bin_edges": np.array([0.0, 10.0, 20.0, e_deg]),
        }
    return to_trimesh(st, complete=(nbad == 0 and reason is None), extra_report=rep,
                      trace=trace_out)


def _cleanup(st, B, n_v0):
    """The cleanup after refinement (tri/thin.py): remove Steiner vertices whose removal
    keeps every criterion, then renumber the vertices.  Returns (removed, seconds)."""
    from .tri import thin
    t0 = time.perf_counter()
    n_v = st.n_v
    if n_v <= n_v0:
        return 0, 0.0
    S = thin.scratch(n_v)
    removed, lost = thin.thin(st.mesh, st.marks, B, S, n_v0, n_v, thin.MAX_PASSES)
    if removed:
        st.n_v = int(thin.compact_vertices(st.mesh, st.marks, n_v0, n_v, st.n_tri,
                                           np.empty(n_v, np.int32)))
        st.CT[K.N_V] = st.n_v
        st.CT[K.N_ALIVE] -= lost
    return int(removed), time.perf_counter() - t0


def _legalize_all(st):
    """The final constrained Lawson pass over the whole mesh (delaunay.legalize_all),
    growing its stack until done; returns the number of flips."""
    stack = np.empty(_drv.initial_capacity(3 * st.n_tri + 16), np.int32)
    code, ns, flips = legalize_all(st.mesh, st.n_tri, stack)
    total = flips
    while code == FULL:
        stack = grow(stack, 2 * len(stack), 0)
        if ns == 0:
            code, ns, flips = legalize_all(st.mesh, st.n_tri, stack)
        else:
            code, ns, flips = lawson(st.mesh, stack, ns, LAWSON_STAR)
        total += flips
    if code != OK:
        raise _drv.internal_error("the final Lawson pass failed", code)
    return total


def _start_trace(st, e_deg):
    st.v0 = int(st.CT[K.N_V])
    amin, h0, h1, h2 = K.quality_summary(st.mesh, int(st.CT[K.N_TRI]), e_deg)
    st.amin0 = amin
    st.hist0 = np.array([h0, h1, h2, 0])


def _fill_queue(st, ordered, B):
    """(Re)build the queues of bad triangles, growing them until they hold all."""
    n_tri = int(st.CT[K.N_TRI])
    K.fill_queue(st.mesh, st.marks, st.queues, st.CT, ordered, n_tri, B)
    while st.CT[K.Q_OVERFLOW]:
        st.grow_queue(max(len(st.HK), len(st.AT)) + 1)
        K.fill_queue(st.mesh, st.marks, st.queues, st.CT, ordered, n_tri, B)


def _run_queue(st, var, centroid, B, e_deg, max_v, max_t, chunk, report_progress):
    ordered = 1 if var == 0 else (2 if var == 3 else 0)  # refine.enqueue's queue order
    n_tri = int(st.CT[K.N_TRI])
    _fill_queue(st, ordered, B)
    if st.tracing:
        if st.v0 is None:
            _start_trace(st, e_deg)
        if len(st.TK) < n_tri + 64:   # init_trace pushes every alive triangle
            st.grow_trace(n_tri + 64)
        K.init_trace(st.mesh, st.marks, st.trace, st.CT, n_tri, e_deg)
    best = None
    # pause for the stall check every `every` insertions: at least as many as there are
    # triangles when the check last ran (the check costs one pass over the mesh).  Fixed
    # between pauses: recomputed from the live triangle count, it outgrew the insertions
    # since the pause (two triangles per insertion) and the check never ran
    every = chunk if chunk < 20000 else max(chunk, int(st.CT[K.N_ALIVE]))
    refills = 0
    while True:
        code = K.refine_kernel(st.mesh, st.marks, st.queues, st.trace, st.CT, B, var,
                               centroid, max_v, max_t, PER_TARGET, every,
                               st.stack, st.starbuf, st.tracing, st.min_len2, e_deg)
        if code == OK and B.keep and refills < KEEP_REFILLS:
            # split_segments: the fixed_segment exemption depends on a triangle's
            # neighbourhood (criteria.fixed_by_segment), so an exempt triangle outside
            # the star of a new point can lose it; queue whatever is bad now
            refills += 1
            _fill_queue(st, ordered, B)
            if st.CT[K.Q_SIZE] or st.CT[K.A_SIZE]:
                continue
        if code == OK:
            return None
        if code == BUDGET:
            return "budget"
        if code == PAUSE:
            report_progress()
            checkpoint()   # a long uncompiled call goes on compiled (lepp/_jit.py)
            if chunk >= 20000:
                every = max(chunk, int(st.CT[K.N_ALIVE]))
            ins = int(st.CT[K.N_INSERTED])
            work = K.progress_measure(st.mesh, st.marks, int(st.CT[K.N_TRI]), B)
            if best is None or _better(work, best[0]):
                best = (_best_of(work, best[0] if best else None), ins, int(st.CT[K.N_ALIVE]))
            elif ins - best[1] > max(STALL_WINDOW, best[2]):
                return "stalled: the number of bad triangles stopped decreasing"
            continue
        if code == FULL:
            st.grow_for()
            continue
        raise _drv.internal_error("refinement failed", code)


def _better(work, best):
    """Some component of the work measure reached a new minimum."""
    return any(w < b for w, b in zip(work, best))


def _best_of(work, best):
    return tuple(work) if best is None else tuple(min(w, b) for w, b in zip(work, best))


def _run_rounds(st, centroid, B, e_deg, max_v, max_t, rows, report_progress):
    """All-triangles variant: rounds until no bad triangle is left (or a bound)."""
    if st.tracing and st.v0 is None:
        _start_trace(st, e_deg)
    rounds = 0
    best = None
    while True:
        n_tri = int(st.CT[K.N_TRI])
        out = np.empty(n_tri, np.int32)
        exo = np.empty(n_tri, np.int32)
        cause = np.empty(n_tri, np.int8)
        nbad, _ = K.scan_bad(st.mesh, st.marks, n_tri, B, out, exo, cause)
        if nbad == 0:
            return None
        if st.CT[K.N_V] >= max_v or st.CT[K.N_ALIVE] + 2 > max_t:
            return "budget"
        st.room(2 * nbad + 8, nbad + 8)
        RP = RoundPoints(np.empty(nbad, np.int64), np.empty(nbad), np.empty(nbad),
                         np.empty(nbad, np.int32), np.empty(nbad, np.int32),
                         np.empty(nbad, np.int32))
        work = K.progress_measure(st.mesh, st.marks, n_tri, B)
        if best is None or _better(work, best[0]):
            best = (_best_of(work, best[0] if best else None), rounds)
        elif rounds - best[1] > STALL_ROUNDS:
            return "stalled: the number of bad triangles stopped decreasing"
        K.round_points(st.mesh, st.APEX, out, nbad, centroid, B.keep, RP)
        i, done = 0, 0
        while True:
            code, i, d = K.round_insert(st.mesh, st.marks, st.CT, nbad, max_v, max_t, st.stack,
                                        RP, st.min_len2, i)
            done += d
            if code == OK:
                break
            if code != FULL:
                raise _drv.internal_error("an all-triangles round failed", code)
            st.grow_for()
        rounds += 1
        if st.tracing:
            amin, h0, h1, h2 = K.quality_summary(st.mesh, int(st.CT[K.N_TRI]), e_deg)
            rows.append((st.CT[K.N_V], amin, h0, h1, h2))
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
