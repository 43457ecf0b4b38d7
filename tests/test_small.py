"""The lean paths for small inputs (issue 11, item 2) give what the general code gave:
segment de-duplication by one integer key against np.unique(axis=0), the range check's
fast path against the full scan, and the room allocated up front for small refinements
(same meshes with it, without it, and with one-entry buffers)."""
import numpy as np
import pytest

import lepp
import lepp._driver as D
import lepp.mesh2d as M
from lepp import options
from test_kernels import digest


# ---------------------------------------------------------------- references (old code)
def _first_rows_ref(seg):
    if len(seg) == 0:
        return np.zeros(0, np.int64)
    _, first = np.unique(np.sort(seg, axis=1), axis=0, return_index=True)
    return np.sort(first)


def _clean_ref(seg, seg_id, rep):
    seg = rep[seg]
    keep = seg[:, 0] != seg[:, 1]
    zero = seg_id[~keep]
    seg, seg_id = seg[keep], seg_id[keep]
    if len(seg):
        first = _first_rows_ref(seg)
        repeated = np.setdiff1d(np.arange(len(seg)), first)
        return seg[first], seg_id[first], zero, seg_id[repeated]
    return seg, seg_id, zero, np.zeros(0, np.int64)


def _segments(rng, n_vertices, k, repeats):
    seg = rng.integers(0, n_vertices, (k, 2))
    if repeats and k > 1:
        rows = rng.integers(0, k, k // 3)
        dst = rng.integers(0, k, k // 3)
        seg[dst] = seg[rows]
        flip = rng.random(k) < 0.5
        seg[flip] = seg[flip][:, ::-1]
    return seg


@pytest.mark.parametrize("seed", range(40))
def test_first_rows_and_cleaning_match_np_unique(seed):
    rng = np.random.default_rng(seed)
    k = int(rng.integers(0, 60))
    n = int(rng.integers(2, 30))
    seg = _segments(rng, n, k, repeats=seed % 2 == 0)
    assert np.array_equal(M._first_rows(seg), _first_rows_ref(seg))
    rep = np.arange(n, dtype=np.int64)
    if seed % 3 == 0:             # some vertices merged into others (duplicates)
        rep[rng.integers(0, n, n // 4)] = rng.integers(0, n, n // 4)
        rep = np.minimum(rep, np.arange(n))
    seg_id = np.arange(k, dtype=np.int64)
    got = M._clean_segments(seg.astype(np.int64), seg_id, rep)
    ref = _clean_ref(seg.astype(np.int64), seg_id, rep)
    for a, b in zip(got, ref):
        assert np.array_equal(a, b)
    seg2, ids2 = M._dedup(seg, seg_id)
    first = _first_rows_ref(seg)
    assert np.array_equal(seg2, seg[first]) and np.array_equal(ids2, seg_id[first])


def test_dedup_rows_renumbers_like_before():
    seg = np.array([[0, 1], [2, 3], [1, 0], [3, 4], [3, 2], [0, 1], [5, 6]])
    ids = np.arange(len(seg))
    rows = np.array([0, 2, 3, 4, 5])
    s, i, r = M._dedup_rows(seg, ids, rows)
    # the repeats of [0, 1] (rows 2 and 5) are dropped; row 4 ([3, 2]) is not among
    # the rows that may repeat [2, 3] (row 1 is not in `rows`), so it stays
    assert s.tolist() == [[0, 1], [2, 3], [3, 4], [3, 2], [5, 6]]
    assert i.tolist() == [0, 1, 3, 4, 6]
    assert r.tolist() == [0, 2, 3]


def _fine_ref(a, s, bits):
    if not len(a):
        return np.zeros(0, bool)
    import math
    lim = math.ldexp(1.0, 53 - bits - s) if 53 - bits - s > -1100 else 0.0
    absa = np.abs(a)
    cand = (absa < lim) & (a != 0.0)
    if not cand.any():
        return np.zeros(len(a), bool)
    rows = np.flatnonzero(cand.any(axis=1))
    lb = options.low_bit_exponent(a[rows]) + s
    bad = np.zeros(len(a), bool)
    bad[rows[(lb < -bits).any(axis=1)]] = True
    return bad


@pytest.mark.parametrize("case", ["plain", "zeros", "tiny", "tiny_and_zeros", "huge_s"])
def test_range_fast_path_matches_full_scan(case):
    rng = np.random.default_rng(7)
    a = rng.random((50, 2))
    s, bits = 0, options.RANGE_BITS
    if case in ("zeros", "tiny_and_zeros"):
        a[[3, 9, 20], [0, 1, 0]] = 0.0
    if case in ("tiny", "tiny_and_zeros"):
        a[[5, 30], [1, 0]] = [3.0 * 2.0 ** -200, 2.0 ** -160]
    if case == "huge_s":
        s = 2000                     # lim underflows to 0: nothing can fail
        a[4, 1] = 0.0
    got = options._fine(a, s, bits)
    assert np.array_equal(got, _fine_ref(a, s, bits))
    if case in ("tiny", "tiny_and_zeros"):
        assert got[5] and not got[30]


def _small_inputs():
    a = np.linspace(0.0, 2.0 * np.pi, 40, endpoint=False)
    ring = np.c_[np.cos(a), np.sin(a)]
    seg = np.c_[np.arange(40), (np.arange(40) + 1) % 40]
    jit = ring * (1.0 + 0.1 * np.random.default_rng(3).uniform(-1, 1, 40))[:, None]
    sq = np.array([[0, 0], [4, 0], [4, 3], [0, 3], [1.5, 1], [2.5, 1], [2.5, 2], [1.5, 2.0]])
    sq_seg = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]])
    return [(ring, seg, None), (jit, seg, None), (sq, sq_seg, [[2.0, 1.5]])]


@pytest.mark.parametrize("opts", [{"min_angle": 30}, {"min_angle": 25, "max_area": 0.05},
                                  {"min_angle": 30, "variant": "all-triangles"},
                                  {"max_area": 0.2, "variant": "non-ordered"}])
def test_small_presizing_changes_no_mesh(monkeypatch, opts):
    for xy, seg, holes in _small_inputs():
        fast = lepp.triangulate(xy, seg, holes, **opts)
        monkeypatch.setattr(D, "SMALL_SLOTS", 0)       # no room up front
        monkeypatch.setattr(D, "SMALL_SPARE", 0)
        plain = lepp.triangulate(xy, seg, holes, **opts)
        monkeypatch.setattr(D, "INITIAL_CAPACITY", 1)  # and one-entry buffers
        tiny = lepp.triangulate(xy, seg, holes, **opts)
        monkeypatch.undo()
        assert digest(fast) == digest(plain) == digest(tiny)
        assert fast.report["inserted"] == plain.report["inserted"] == tiny.report["inserted"]
        assert fast.complete == plain.complete


def test_small_input_errors_unchanged():
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(lepp.InputError, match=r"segments 1 refer to vertices outside 0\.\.2"):
        lepp.triangulate(xy, [[0, 1], [1, 3]])
    with pytest.raises(lepp.InputError, match="segments must hold integer vertex indices"):
        lepp.triangulate(xy, [[0, 1.5]])
    bad = xy.copy()
    bad[1, 0] = np.nan
    with pytest.raises(lepp.InputError, match=r"vertices 1 are not finite"):
        lepp.triangulate(bad)
    with pytest.raises(lepp.InputError, match="do nothing without a refinement criterion"):
        lepp.triangulate(xy, variant="ordered", point="centroid")
    with pytest.raises(lepp.InputError, match="min_angle must be"):
        lepp.triangulate(xy, min_angle=40)
    m = lepp.triangulate(xy, [[0, 1], [1, 0], [1, 2], [2, 0], [2, 2]])
    assert m.report["repeated_segments"] == [1] and m.report["zero_length_segments"] == [4]


# ---------------------------------------------------------------- the fused entries
# tri/small.py runs the whole pipeline of a small clean input in one compiled call; on
# anything else mesh2d.triangulate falls back to the general path.  Both must give the
# same meshes, reports and errors.
def _general(monkeypatch):
    monkeypatch.setattr(M, "_small_path", lambda *a, **k: None)


def _same(a, b):
    assert digest(a) == digest(b)
    assert a.complete == b.complete
    ra = {k: v for k, v in a.report.items() if k not in ("seconds", "cleanup_seconds")}
    rb = {k: v for k, v in b.report.items() if k not in ("seconds", "cleanup_seconds")}
    assert ra == rb
    assert (a.trace is None) == (b.trace is None)
    if a.trace is not None:
        assert all(np.array_equal(a.trace[k], b.trace[k]) for k in b.trace)
    for x, y in ((a.points, b.points), (a.triangles, b.triangles), (a.segments, b.segments),
                 (a.segment_markers, b.segment_markers), (a.neighbors, b.neighbors)):
        assert x.dtype == y.dtype and x.shape == y.shape


def _random_pslg(rng):
    """A random small PSLG: a star-shaped ring (regular, jittered or rectilinear-ish),
    sometimes a hole ring inside it with its seed, sometimes free interior vertices, or
    a plain point cloud (convex hull); scaled and shifted."""
    kind = rng.integers(0, 5)
    n = int(rng.integers(3, 90))
    a = np.sort(rng.uniform(0.0, 2.0 * np.pi, n)) if kind == 1 else \
        np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = 1.0 + (0.0 if kind == 0 else 0.3) * rng.uniform(-1.0, 1.0, n)
    xy = np.c_[r * np.cos(a), r * np.sin(a)]
    if kind == 2:
        xy = np.round(xy * 8.0) / 8.0          # cocircular and collinear runs, maybe repeats
    seg = np.c_[np.arange(n), (np.arange(n) + 1) % n]
    holes = None
    if kind == 3:
        k = int(rng.integers(3, 12))
        b = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
        inner = 0.3 * np.c_[np.cos(b), np.sin(b)]
        seg = np.vstack([seg, n + np.c_[np.arange(k), (np.arange(k) + 1) % k]])
        xy = np.vstack([xy, inner])
        holes = np.array([[0.01, -0.005]])
    if kind == 4:
        xy = rng.random((n, 2))
        seg = None if rng.random() < 0.5 else np.array([[0, 1], [2, 3]])   # may cross
    elif rng.random() < 0.3:
        xy = np.vstack([xy, 0.2 * rng.uniform(-1.0, 1.0, (int(rng.integers(1, 10)), 2))])
    scale = 2.0 ** rng.integers(-30, 30) * rng.uniform(0.5, 2.0)
    xy = xy * scale + rng.uniform(-1.0, 1.0, 2) * scale * 10.0 ** rng.integers(0, 4)
    if holes is not None:
        holes = holes * scale + (xy[n:].mean(axis=0) - 0.0 * holes)
    return xy, seg, holes, scale


_OPTS_Q = [{"min_angle": 30}, {"min_angle": 25}, {"min_angle": 20, "variant": "non-ordered"},
         {"min_angle": 28, "point": "centroid"}, {"min_angle": 30, "point": "offcenter"},
         {"min_angle": 22, "criterion": "aspect"}, {"max_aspect": 3.0},
         {"min_angle": 30, "max_aspect": 10.0},
         {"min_angle": 30, "max_vertices": 60}, {"min_angle": 30, "split_segments": "interior"},
         {"min_angle": 25, "split_segments": "none"}, {"max_area": "rel"},
         {"min_angle": 30, "max_area": "rel", "max_triangles": 500}]
# every quality option with the default cleanup and without it (the paper's algorithms)
_OPTS = [{}] + [o for q in _OPTS_Q for o in (q, dict(q, cleanup=False))]


@pytest.mark.parametrize("seed", range(60))
def test_fused_equals_general_on_random_inputs(monkeypatch, seed):
    rng = np.random.default_rng(1000 + seed)
    xy, seg, holes, scale = _random_pslg(rng)
    markers = None if seg is None or rng.random() < 0.5 else \
        rng.integers(1, 9, len(seg)).astype(np.int32)
    for opts in _OPTS[seed % 3::3] + ([_OPTS[0]] if seed % 3 else []):
        opts = dict(opts)
        if opts.get("max_area") == "rel":
            opts["max_area"] = 0.01 * scale * scale
        taken = {}
        orig = M._small_path

        def spy(*a):
            taken["mesh"] = orig(*a)
            return taken["mesh"]
        monkeypatch.setattr(M, "_small_path", spy)
        try:
            fast = lepp.triangulate(xy, seg, holes, segment_markers=markers, **opts)
        except lepp.InputError as exc:
            fast = exc
        _general(monkeypatch)
        try:
            ref = lepp.triangulate(xy, seg, holes, segment_markers=markers, **opts)
        except lepp.InputError as exc:
            ref = exc
        monkeypatch.undo()
        if isinstance(ref, Exception):
            assert type(fast) is type(ref) and str(fast) == str(ref)
            assert taken["mesh"] is None
            continue
        _same(fast, ref)
        if ref.report.get("duplicates") is None and "crossing_vertices" not in ref.report:
            # clean input: the fused path made it (not the fallback)
            assert taken["mesh"] is not None, opts


def test_fused_path_is_taken_and_falls_back(monkeypatch):
    """Clean inputs take the fused path; what the general path repairs, reports or
    rejects falls back to it (the same result or error)."""
    seen = []
    orig = M._small_path

    def spy(*a):
        r = orig(*a)
        seen.append(r is not None)
        return r
    monkeypatch.setattr(M, "_small_path", spy)
    sq = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0], [1.5, 1.0], [2.5, 1.0],
                   [2.5, 2.0], [1.5, 2.0]])
    ring = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]]
    lepp.triangulate(sq, ring, [[2.0, 1.5]], min_angle=30, cleanup=False)
    lepp.triangulate(sq, ring, np.array([[2.0, 1.5]]))
    lepp.triangulate(sq.tolist(), ring)
    assert seen == [True, True, True]
    seen.clear()
    cases = [
        (np.vstack([sq, sq[:1]]), ring, None, {}),                 # a duplicate vertex
        (sq, ring + [[0, 2], [1, 3]], None, {}),                   # crossing segments
        (sq, ring + [[1, 0]], None, {}),                           # a repeated segment
        (sq, ring, [[9.0, 9.0]], {}),                              # hole seed outside
        (sq, ring, [[1.5, 1.0]], {}),                              # hole seed on a vertex
        (sq, ring, None, {"cleanup": True}),                       # no criterion
        (sq, ring, None, {"min_angle": 30, "variant": "all-triangles"}),
        (sq, ring, None, {"min_angle": 30, "trace": True}),
        (sq, ring, None, {"min_angle": 40}),                       # an option error
        (sq, ring, None, {"variant": "ordered"}),                  # no criterion
        (sq, [[0, 1], [1, 9]], None, {}),                          # index out of range
        (np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), None, None, {}),   # collinear
    ]
    for xy, sg, holes, opts in cases:
        try:
            fast = lepp.triangulate(xy, sg, holes, **opts)
        except lepp.InputError as exc:
            fast = exc
        monkeypatch.setattr(M, "_small_path", lambda *a, **k: None)
        try:
            ref = lepp.triangulate(xy, sg, holes, **opts)
        except lepp.InputError as exc:
            ref = exc
        monkeypatch.setattr(M, "_small_path", spy)
        if isinstance(ref, Exception):
            assert type(fast) is type(ref) and str(fast) == str(ref)
        else:
            _same(fast, ref)
    assert not any(seen)


def test_fused_crossings_vertices_on_segments_repeats(monkeypatch):
    """The fused CDT tests crossings after recovering the segments (CROSSING, or the
    exact sweep when some segment is not one mesh edge) and repeated segments by linked
    lists: crossings at a point and at a vertex inside both segments, and repeats, fall
    back; a vertex on a segment and collinear overlaps give the general path's mesh."""
    taken = []
    orig = M._small_path

    def spy(*a):
        r = orig(*a)
        taken.append(r is not None)
        return r
    sq = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]])
    ring = [[0, 1], [1, 2], [2, 3], [3, 0]]
    centre = np.vstack([sq, [[2.0, 1.5]]])           # on both diagonals
    below = np.vstack([sq, [[2.0, 0.0]]])            # on segment 0-1
    cases = [  # (vertices, segments, fused path taken)
        (sq, ring + [[0, 2], [1, 3]], False),         # crossing at no vertex
        (centre, ring + [[0, 2], [1, 3]], False),     # crossing at vertex 4
        (centre, ring + [[0, 2], [3, 4]], True),      # a T at vertex 4: no crossing
        (below, ring, True),                          # vertex 4 splits segment 0-1
        (below, ring + [[0, 4]], True),               # collinear overlap, no crossing
        (below, ring + [[4, 2], [4, 3]], True),
        (np.vstack([sq, [[5.0, 1.0]]]), ring, True),  # vertex 4 outside the domain
        (sq, ring + [[0, 3]], False),                 # repeat of 3-0, beside 0-1
        (sq, ring + [[2, 1], [1, 2]], False),         # repeats, both orientations
    ]
    for xy, seg, fused in cases:
        taken.clear()
        monkeypatch.setattr(M, "_small_path", spy)
        try:
            fast = lepp.triangulate(xy, seg)
        except lepp.InputError as exc:
            fast = exc
        _general(monkeypatch)
        try:
            ref = lepp.triangulate(xy, seg)
        except lepp.InputError as exc:
            ref = exc
        if isinstance(ref, Exception):
            assert type(fast) is type(ref) and str(fast) == str(ref)
        else:
            _same(fast, ref)
        assert taken == [fused], (xy.tolist(), seg)
        if len(xy) == 5 and xy[4, 0] == 5.0:
            assert fast.report["vertices_outside_domain"] == [4]


def test_fused_takes_int64_segments_uncopied():
    """int64 segments go to the kernel as they are (read, never written); read-only
    arrays are copied (numba would compile another specialisation for them)."""
    a = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
    xy = np.c_[np.cos(a), np.sin(a)]
    seg = np.c_[np.arange(12), (np.arange(12) + 1) % 12].astype(np.int64)
    keep = seg.copy()
    m = lepp.triangulate(xy, seg)
    assert np.array_equal(seg, keep)
    ro = seg.copy()
    ro.flags.writeable = False
    assert digest(lepp.triangulate(xy, ro)) == digest(m)
    assert digest(lepp.triangulate(xy, seg.astype(np.int32))) == digest(m)


def test_fused_large_input_not_taken(monkeypatch):
    from lepp.tri import small
    n = small.MAX_SMALL + 1
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    xy = np.c_[np.cos(a), np.sin(a)]
    called = []
    monkeypatch.setattr(small, "small_cdt", lambda *a: called.append(1))
    m = lepp.triangulate(xy, np.c_[np.arange(n), (np.arange(n) + 1) % n])
    assert len(m.triangles) == n - 2 and not called


def test_fused_grows_its_buffers(monkeypatch):
    """A refinement that outgrows the fused entry's first arrays (a small area bound:
    thousands of triangles) grows them inside the call, and gives the general path's
    mesh."""
    a = np.linspace(0.0, 2.0 * np.pi, 30, endpoint=False)
    xy = np.c_[np.cos(a), np.sin(a)]
    seg = np.c_[np.arange(30), (np.arange(30) + 1) % 30]
    fast = lepp.triangulate(xy, seg, min_angle=30, max_area=2e-4, cleanup=False)
    assert len(fast.triangles) > 8000
    _general(monkeypatch)
    _same(fast, lepp.triangulate(xy, seg, min_angle=30, max_area=2e-4, cleanup=False))


def test_fused_uncompiled_equals_compiled():
    """The fused entries run as Python (NUMBA_DISABLE_JIT=1, as on a cold cache with
    LEPP_JIT=auto) and give the compiled general path's meshes."""
    import os
    import subprocess
    import sys
    code = (
        "import json, sys, numpy as np; sys.path.insert(0, %r); import test_small as T\n"
        "print(json.dumps(T._fused_digests()))" % os.path.dirname(__file__))
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    import json
    python = json.loads(res.stdout.strip().splitlines()[-1])
    orig = M._small_path
    M._small_path = lambda *a, **k: None
    try:
        general = _fused_digests(check_taken=False)
    finally:
        M._small_path = orig
    assert python == general


def _fused_digests(check_taken=True):
    out = []
    for xy, seg, holes in _small_inputs():
        for opts in ({}, {"min_angle": 30}, {"min_angle": 30, "cleanup": False},
                     {"min_angle": 25, "max_area": 0.05, "variant": "non-ordered"}):
            if check_taken:
                assert M._small_path(xy, seg, holes, None, opts.get("min_angle"),
                                     opts.get("max_area"), None, None, None,
                                     opts.get("variant"), None, None, "all") is not None
            m = lepp.triangulate(xy, seg, holes, **opts)
            out.append([digest(m), m.report.get("inserted"), m.complete])
    return out


def test_bench_small_phases_replays_the_fused_call():
    """benchmarks/bench_small.py --phases calls the kernels of small_refine one by one:
    they make the fused call's mesh (insertions, removals, output size: asserted inside
    _phases_of), and its count of the cleanup's tries is at least its removals."""
    import os
    import sys
    import triangle
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
    try:
        import bench_small as BS
    finally:
        sys.path.pop(0)
    for g in (BS.ring(40, 0.1), BS.ring(100, 0.1)):
        times, counts = BS._phases_of(g, triangle, budget=1e-4)
        m = lepp.triangulate(g["vertices"], g["segments"], min_angle=30)
        assert counts["inserted"] == m.report["inserted"]
        assert counts["removed by the cleanup"] == m.report["removed"] > 0
        assert counts["output vertices"] == len(m.points)
        assert counts["output triangles"] == len(m.triangles)
        assert counts["cleanup tries"] > counts["removed by the cleanup"]
        assert all(t > 0 for t in times.values())
