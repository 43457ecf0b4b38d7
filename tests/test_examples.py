"""Well-formedness of the bundled examples, cross-checked against Triangle."""
import math

import numpy as np
import pytest
import triangle

from lepp import examples


def _load(name):
    return examples.get(name)


ALL = examples.names() + ["random200", "square4", "plate1", "comb1"]


def _example(name):
    if name == "random200":
        return examples.random_points(200, seed=3)
    if name == "square4":
        return examples.square(4)
    if name == "plate1":
        return examples.plate_with_holes(n_holes=1, n_per_hole=7)
    if name == "comb1":
        return examples.comb(1)
    return _load(name)


# --- independent geometry used by the checks ------------------------------

def orient(a, b, c):
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def strictly_inside_segment(p, a, b):
    """p lies on segment ab, not at an endpoint."""
    if orient(a, b, p) != 0.0:
        return False
    if tuple(p) == tuple(a) or tuple(p) == tuple(b):
        return False
    return (min(a[0], b[0]) <= p[0] <= max(a[0], b[0])
            and min(a[1], b[1]) <= p[1] <= max(a[1], b[1]))


def rings_of(segments):
    """Closed rings (vertex index lists) of a segment set, dangling chains
    removed."""
    adj = {}
    for a, b in segments.tolist():
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)
    changed = True
    while changed:
        changed = False
        for v in [v for v, nb in adj.items() if len(nb) <= 1]:
            for w in adj.pop(v):
                adj[w].remove(v)
            changed = True
    assert all(len(nb) == 2 for nb in adj.values()), "ring vertices must have degree 2"
    rings, unvisited = [], set(adj)
    while unvisited:
        start = min(unvisited)
        ring = [start]
        prev, cur = None, start
        while True:
            nxt = adj[cur][0] if adj[cur][0] != prev else adj[cur][1]
            if nxt == start:
                break
            ring.append(nxt)
            prev, cur = cur, nxt
        unvisited -= set(ring)
        rings.append(ring)
    return rings


def shoelace(poly):
    s = 0.0
    for i in range(len(poly)):
        x0, y0 = poly[i]
        x1, y1 = poly[(i + 1) % len(poly)]
        s += x0 * y1 - x1 * y0
    return 0.5 * s


def point_in_polygon(p, poly):
    inside = False
    for i in range(len(poly)):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % len(poly)]
        if (y0 > p[1]) != (y1 > p[1]):
            if x0 + (p[1] - y0) * (x1 - x0) / (y1 - y0) > p[0]:
                inside = not inside
    return inside


# --- tests -----------------------------------------------------------------

@pytest.mark.parametrize("name", ALL)
def test_well_formed(name):
    d = _example(name)
    v, s, h = d["vertices"], d["segments"], d["holes"]
    assert v.dtype == np.float64 and v.ndim == 2 and v.shape[1] == 2
    assert s.dtype == np.int64 and s.ndim == 2 and s.shape[1] == 2
    assert h.dtype == np.float64 and h.ndim == 2 and h.shape[1] == 2
    assert np.isfinite(v).all() and np.isfinite(h).all()
    assert isinstance(d["name"], str) and isinstance(d["description"], str)
    assert isinstance(d["area"], float) and d["area"] > 0
    if "segment_markers" in d:
        assert d["segment_markers"].shape == (len(s),)

    # no duplicate vertices
    assert len(np.unique(v, axis=0)) == len(v)
    # segment endpoints are valid, distinct, and segments are not repeated
    if len(s):
        assert s.min() >= 0 and s.max() < len(v)
        assert (s[:, 0] != s[:, 1]).all()
        assert len(np.unique(np.sort(s, axis=1), axis=0)) == len(s)

    # no vertex in the relative interior of a segment (this also catches
    # collinear overlaps and T-junctions between segments)
    for a, b in s.tolist():
        for k in range(len(v)):
            if k != a and k != b:
                assert not strictly_inside_segment(v[k], v[a], v[b]), (name, a, b, k)
    # no two segments cross
    for i in range(len(s)):
        p1, p2 = v[s[i, 0]], v[s[i, 1]]
        for j in range(i + 1, len(s)):
            q1, q2 = v[s[j, 0]], v[s[j, 1]]
            d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
            d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
            assert not (d1 * d2 < 0 and d3 * d4 < 0), (name, i, j)


@pytest.mark.parametrize("name", [n for n in ALL if n != "random200"])
def test_area_and_holes(name):
    d = _example(name)
    v, s, h = d["vertices"], d["segments"], d["holes"]
    polys = [v[r].tolist() for r in rings_of(s)]
    assert polys, "a PSLG example must have at least one closed ring"
    # nesting depth of each ring: even = boundary of domain, odd = hole boundary
    depth = [sum(point_in_polygon(p[0], q) for j, q in enumerate(polys) if j != i)
             for i, p in enumerate(polys)]
    area = sum((-1) ** dep * abs(shoelace(p)) for dep, p in zip(depth, polys))
    assert d["area"] == pytest.approx(area, rel=1e-12, abs=1e-14)
    # every hole seed is inside a hole ring (and inside no other hole)
    for seed in h.tolist():
        containing = [dep for p, dep in zip(polys, depth) if point_in_polygon(seed, p)]
        assert containing and max(containing) % 2 == 1, (name, seed)
    # every odd-depth ring has a seed
    for p, dep in zip(polys, depth):
        if dep % 2 == 1:
            assert any(point_in_polygon(seed, p) for seed in h.tolist()), name


def test_sizes_and_shapes():
    sq = examples.square(40)
    assert len(sq["vertices"]) == 40 and sq["area"] == 1.0
    corners = {(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)}
    assert corners <= set(map(tuple, sq["vertices"].tolist()))
    gaps = np.linalg.norm(sq["vertices"] - np.roll(sq["vertices"], -1, axis=0), axis=1)
    assert np.allclose(gaps, 0.1)
    assert len(examples.square(400)["vertices"]) == 400
    with pytest.raises(ValueError):
        examples.square(42)
    assert len(examples.l_shape()["vertices"]) == 6
    assert examples.l_shape()["area"] == 3.0
    assert len(examples.minimal_polygon()["vertices"]) == 18
    c = examples.comb(8)
    assert len(c["vertices"]) == 4 + 4 * 8
    assert c["area"] == pytest.approx(8 * 0.5 * 0.25 + 8 * 0.05)
    p = examples.plate_with_holes(3, 32)
    assert len(p["vertices"]) == 4 + 3 * 32 and len(p["holes"]) == 3
    hole = examples.square_with_hole()
    assert len(hole["holes"]) == 1 and 20 <= len(hole["vertices"]) - 4 <= 32
    assert hole["area"] == pytest.approx(16 - 12 * math.sin(2 * math.pi / 24))
    ie = examples.interior_edge()
    assert len(ie["holes"]) == 0 and len(ie["segments"]) == len(ie["vertices"]) - 1
    r = examples.random_points(50, seed=1)
    assert r["vertices"].shape == (50, 2) and r["segments"].shape == (0, 2)
    assert ((r["vertices"] >= 0) & (r["vertices"] < 1)).all()
    assert np.array_equal(r["vertices"], examples.random_points(50, seed=1)["vertices"])


def test_lookup():
    names = examples.names()
    for n in ["square40", "square400", "square_with_hole", "l_shape", "plate", "comb",
              "interior_edge", "minimal_polygon", "A"]:
        assert n in names
    assert examples.benchmark_set() == [
        "square40", "square400", "A", "l_shape", "plate", "comb", "interior_edge"]
    assert set(examples.benchmark_set()) <= set(names)
    with pytest.raises(KeyError, match="unknown example"):
        examples.get("nope")
    # fresh copies: mutating one does not affect the next
    a = examples.get("l_shape")
    a["vertices"][0] = 99.0
    assert examples.get("l_shape")["vertices"][0, 0] == 0.0


def test_triangle_A_needs_triangle(monkeypatch):
    import builtins

    real_import = builtins.__import__

    def fake_import(name, *args, **kwargs):
        if name == "triangle" or name.startswith("triangle."):
            raise ImportError("no triangle here")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake_import)
    with pytest.raises(ImportError, match="triangle"):
        examples.triangle_A()


def _triangle_area(name):
    d = _example(name)
    inp = {"vertices": d["vertices"]}
    opts = "Q"
    if len(d["segments"]):
        inp["segments"] = d["segments"]
        opts = "pQ"
    if len(d["holes"]):
        inp["holes"] = d["holes"]
    out = triangle.triangulate(inp, opts)
    p, t = out["vertices"], out["triangles"]
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    signed = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                    - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    return d, out, signed


@pytest.mark.parametrize("name", ALL)
def test_triangle_cross_check(name):
    d, out, signed = _triangle_area(name)
    assert (signed > 0).all()
    assert math.fsum(signed.tolist()) == pytest.approx(d["area"], rel=1e-12)
    # a plain CDT adds no vertices
    assert len(out["vertices"]) == len(d["vertices"])
