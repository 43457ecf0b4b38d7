"""lepp.compat.triangle against the installed ``triangle`` package: the whole public API
(names, signatures, import forms), the sample data, delaunay / convex_hull / voronoi,
6-node triangles, degenerate input, the order of output segments, and plotting."""
import inspect
import os
import warnings

import numpy as np
import pytest

import triangle as tr

import lepp.compat.triangle as lt
from lepp.quadratic import to_quadratic
from lepp.tri.check import check_mesh

# every sample name: each file name without its extension (A, A.1, box.3, dots.1.v, ...)
SAMPLES = sorted({f.rsplit(".", 1)[0] for f in os.listdir(tr.data.get_data_dir())})


def layout(d):
    return [(k, np.asarray(v).dtype.str, np.asarray(v).shape[1:]) for k, v in d.items()]


# --------------------------------------------------------------------------- names
def test_public_names_and_signatures_match_the_triangle_package():
    for name in ("triangulate", "delaunay", "convex_hull", "voronoi", "get_data", "load",
                 "loads", "show_data", "plot", "compare", "comparev"):
        mine, theirs = getattr(lt, name), getattr(tr, name)
        assert callable(mine), name
        assert list(inspect.signature(mine).parameters) == \
            list(inspect.signature(theirs).parameters), name
        for p, q in zip(inspect.signature(mine).parameters.values(),
                        inspect.signature(theirs).parameters.values()):
            assert p.default == q.default and p.kind == q.kind, (name, p, q)


def test_import_forms_behave_like_the_triangle_package():
    import importlib
    import lepp.compat.triangle.plot as tp          # as there: the name is the function
    import triangle.plot as rp
    assert callable(tp) and callable(rp)
    assert tp is lt.plot
    from lepp.compat.triangle import data, tri       # noqa: F401 - the modules
    assert inspect.ismodule(data) and data.get_data is lt.get_data
    mod = importlib.import_module("lepp.compat.triangle.plot")
    assert inspect.ismodule(mod) and mod.compare is lt.compare
    assert inspect.ismodule(lt.tri) and lt.tri.triangulate is lt.triangulate


# --------------------------------------------------------------------------- data
@pytest.mark.parametrize("name", SAMPLES)
def test_get_data_is_the_triangle_packages_sample(name):
    a, b = tr.get_data(name), lt.get_data(name)
    assert list(a) == list(b)
    for k in a:
        if name == "la.1" and k == "regions":
            # la.1.poly has Triangle's five numbers a region (index x y attribute area);
            # the triangle package reads four a row and mixes the rows up; lepp reads them
            assert b[k].tolist()[0] == [6.0, -0.2, 0.05, 0.05] and len(b[k]) == 6
            assert a[k].tolist()[1] == [2.0, 25.0, 0.0, -0.1]      # theirs: shifted
            continue
        assert a[k].dtype == b[k].dtype and np.array_equal(a[k], b[k]), k


def test_loads_reads_one_based_files_and_five_number_regions():
    node = "# a comment\n4 2 1 1\n1 0 0 5.0 1\n2 1 0 6.0 1\n3 1 1 7.0 2\n4 0 1 8.0 0\n"
    poly = ("0 2 0 1\n4 1\n1 1 2 7\n2 2 3 7\n3 3 4 8\n4 4 1 0\n1\n1 0.5 0.5\n"
            "1\n1 0.2 0.2 3.0 0.01\n")
    ele = "2 3 0\n1 1 2 3\n2 1 3 4\n"
    for mine, theirs in ((lt.loads(node=node, ele=ele), tr.loads(node=node, ele=ele)),):
        assert layout(mine) == layout(theirs)
        for k in mine:
            assert np.array_equal(mine[k], theirs[k]), k
    d = lt.loads(node=node, poly=poly)
    assert d["segments"].tolist() == [[0, 1], [1, 2], [2, 3], [3, 0]]
    assert d["segment_markers"].ravel().tolist() == [7, 7, 8, 0]
    assert d["holes"].tolist() == [[0.5, 0.5]]
    # Triangle's format: x y attribute max_area (the triangle package reads 4 numbers)
    assert d["regions"].tolist() == [[0.2, 0.2, 3.0, 0.01]]


def test_get_data_falls_back_to_lepp_examples(monkeypatch):
    d = lt.get_data("l_shape")
    assert d["vertices"].dtype == np.float64 and d["segments"].dtype == np.intc
    out = lt.triangulate(d, "pq")
    assert "triangles" in out
    assert lt.get_data("no such sample") == {}            # as the triangle package
    monkeypatch.setattr(lt.data, "get_data_dir", lambda: None)   # triangle not installed
    assert len(lt.get_data("plate")["holes"]) == 3
    with pytest.raises(KeyError, match="triangle"):
        lt.get_data("face")


# --------------------------------------------------------------------------- functions
def general_points(n=60, seed=3):
    return np.random.default_rng(seed).random((n, 2))


def test_delaunay_is_the_delaunay_triangulation():
    pts = general_points()
    T = lt.delaunay(pts)
    ref = tr.delaunay(pts)
    assert T.dtype == ref.dtype and T.shape == ref.shape
    # points in general position: the Delaunay triangulation is unique
    assert {tuple(sorted(t)) for t in T.tolist()} == {tuple(sorted(t)) for t in ref.tolist()}
    check_mesh(pts, T.astype(np.int64), delaunay=True)
    assert lt.delaunay([[0, 0], [1, 1], [2, 2]]).shape == (0, 3)


def test_convex_hull_edges():
    pts = np.vstack([general_points(), [[-1, -1], [2, -1], [2, 2], [-1, 2], [0.5, -1]]])
    H, ref = lt.convex_hull(pts), tr.convex_hull(pts)
    assert H.dtype == ref.dtype and H.shape == ref.shape
    assert {tuple(sorted(e)) for e in H.tolist()} == {tuple(sorted(e)) for e in ref.tolist()}


def test_voronoi_is_triangles_voronoi():
    pts = general_points(40, seed=5)
    mine, theirs = lt.voronoi(pts), tr.voronoi(pts)
    for a, b in zip(mine, theirs):
        assert a.dtype == b.dtype and a.shape == b.shape
    P, E, ro, rd = mine
    Q, F, so, sd = theirs

    def edge_set(V, E):
        return {tuple(sorted((tuple(np.round(V[i], 9)), tuple(np.round(V[j], 9)))))
                for i, j in E.tolist()}

    def ray_set(V, o, d):
        return {(tuple(np.round(V[i], 9)), tuple(np.round(v, 9))) for i, v in zip(o, d)}
    assert edge_set(P, E) == edge_set(Q, F)
    assert ray_set(P, ro, rd) == ray_set(Q, so, sd)
    # the docstring's example
    p, e, o, d = lt.voronoi([[0, 0], [0, 1], [0.5, 0.5], [1, 1], [1, 0]])
    assert sorted(p.tolist()) == [[0.0, 0.5], [0.5, 0.0], [0.5, 1.0], [1.0, 0.5]]
    assert len(e) == 4 and len(o) == 4
    assert sorted(d.tolist()) == [[-1.0, 0.0], [0.0, -1.0], [0.0, 1.0], [1.0, 0.0]]


# --------------------------------------------------------------------------- o2
def test_to_quadratic_is_triangles_o2_on_the_same_mesh():
    for name, opts in (("A", "pq"), ("face", "pqa50"), ("la", "pqa")):
        d = tr.get_data(name)
        lin, quad = tr.triangulate(d, opts), tr.triangulate(d, opts + "o2")
        P, T6 = to_quadratic(lin["vertices"], lin["triangles"])
        assert np.array_equal(P, quad["vertices"]) and np.array_equal(T6, quad["triangles"])
        assert T6.dtype == lin["triangles"].dtype


def test_to_quadratic_shares_midpoints():
    pts = general_points(30)
    T = lt.delaunay(pts)
    P, T6, E = to_quadratic(pts, T, return_edges=True)
    n = len(pts)
    assert np.allclose(P[n:], 0.5 * (P[E[:, 0]] + P[E[:, 1]]))
    for k, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):
        assert np.allclose(P[T6[:, 3 + k]], 0.5 * (P[T6[:, i]] + P[T6[:, j]]))
    n_edges = len({tuple(sorted(e)) for t in T.tolist() for e in
                   ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))})
    assert len(P) - n == n_edges and len(np.unique(T6[:, 3:])) == n_edges
    with pytest.raises(ValueError):
        to_quadratic(pts, [[0, 1, n]])


def test_o2_output():
    d = tr.get_data("A")
    out = lt.triangulate(d, "pq30o2")
    ref = tr.triangulate(d, "pq30o2")
    assert layout(out) == layout(ref)
    P, T6, vm = out["vertices"], out["triangles"], out["vertex_markers"].ravel()
    assert T6.shape[1] == 6
    assert np.allclose(P[T6[:, 3]], 0.5 * (P[T6[:, 1]] + P[T6[:, 2]]))
    # a midpoint on a segment carries its marker; one inside gets 0
    S, sm = out["segments"], out["segment_markers"].ravel()
    mids = {tuple(np.round(0.5 * (P[a] + P[b]), 12)): m for (a, b), m in zip(S.tolist(), sm)}
    n_lin = len(np.unique(T6[:, :3]))
    for i in range(n_lin, len(P)):
        assert vm[i] == mids.get(tuple(np.round(P[i], 12)), 0)
    va = out["vertex_attributes"]
    assert np.allclose(va[T6[:, 5]], 0.5 * (va[T6[:, 0]] + va[T6[:, 1]]))


# --------------------------------------------------------------------------- degenerate
@pytest.mark.parametrize("pts", [[[0, 0], [1, 1], [2, 2], [3, 3]],
                                 [[0, 0], [1, 0], [1, 0]],
                                 [[0, 0], [1, 0], [0, 1], [1, 0]]])
@pytest.mark.parametrize("opts", ["", "p", "j", "pj"])
def test_degenerate_input_gives_what_triangle_gives(pts, opts):
    d = {"vertices": pts}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mine = lt.triangulate(d, opts)
    theirs = tr.triangulate(d, opts)
    assert layout(mine) == layout(theirs)
    for k in ("vertices",):
        if k in theirs:
            assert np.array_equal(mine[k], theirs[k])
    if "triangles" in theirs:
        assert len(mine["triangles"]) == len(theirs["triangles"])


def test_collinear_with_switches_that_crash_triangle():
    d = {"vertices": [[0, 0], [1, 1], [2, 2], [3, 3]]}
    for opts in ("c", "q", "a0.1", "pc", "Qe"):    # Triangle segfaults on c, q and a
        out = lt.triangulate(d, opts + "Q")
        assert "triangles" not in out and len(out["vertices"]) == 4


@pytest.mark.parametrize("pts", [[], [[0, 0]], [[0, 0], [1, 1]]])
def test_fewer_than_three_vertices_raise_value_error(pts):
    for f in (tr.triangulate, lt.triangulate):
        with pytest.raises(ValueError, match="three vertices"):
            f({"vertices": np.array(pts, float).reshape(-1, 2)}, "")


def test_refine_without_triangles_raises_runtime_error_like_triangle():
    d = {"vertices": [[0, 0], [1, 0], [0, 1]]}
    with pytest.raises(RuntimeError):
        tr.triangulate(d, "r")
    with pytest.raises(RuntimeError):
        lt.triangulate(d, "r")


# --------------------------------------------------------------------------- segments
def test_output_segments_follow_the_input_segments():
    d = tr.get_data("A")
    S_in = d["segments"].astype(np.int64)
    only = lt.triangulate(d, "p")
    assert np.array_equal(only["segments"], S_in)          # nothing split: the input
    out = lt.triangulate(d, "pq33a0.5")
    P, S = out["vertices"], out["segments"].astype(np.int64)
    k = 0
    for a, b in S_in.tolist():
        # the subsegments of (a, b): a chain from a to b, in order, in its direction
        assert S[k, 0] == a
        while S[k, 1] != b:
            assert S[k + 1, 0] == S[k, 1]
            k += 1
        k += 1
    assert k == len(S)
    # and the chain lies on the segment (collinear, inside it)
    assert len(S) > len(S_in)


def test_c_without_p_and_rc_return_segments_like_triangle():
    pts = general_points(20)
    for opts in ("c", "cq"):
        mine, theirs = lt.triangulate({"vertices": pts}, opts), \
            tr.triangulate({"vertices": pts}, opts)
        assert layout(mine) == layout(theirs)
    base = lt.triangulate({"vertices": pts}, "")
    d = {"vertices": base["vertices"], "triangles": base["triangles"]}
    for opts in ("r", "rc", "rcq"):
        assert layout(lt.triangulate(d, opts)) == layout(tr.triangulate(d, opts))


# --------------------------------------------------------------------------- plot
def test_plot_compare_and_comparev_draw(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    d = tr.get_data("la")
    t = lt.triangulate(d, "pqa")
    t_ae = lt.triangulate(dict(d, regions=d["regions"]), "pqAae")
    ax = plt.axes()
    lt.plot(ax, **t_ae)
    assert len(ax.lines) >= 2 and len(ax.collections) >= 1      # edges, dots
    x0, x1, y0, y1 = ax.axis()
    P = t["vertices"]
    assert x0 <= P[:, 0].min() and x1 >= P[:, 0].max()
    assert not ax.get_xaxis().get_visible()
    plt.close("all")
    lt.compare(plt, d, t)
    fig = plt.gcf()
    assert len(fig.axes) == 2
    fig.savefig(tmp_path / "compare.png")
    plt.close("all")
    lt.comparev(plt, d, t)
    assert len(plt.gcf().axes) == 2
    plt.close("all")
    v = lt.voronoi(general_points(20))
    ax = plt.axes()
    lt.plot(ax, vertices=v[0], edges=v[1], ray_origins=v[2], ray_directions=v[3])
    plt.close("all")
    ax = plt.axes()
    lt.plot(ax, labels=True, markers=True, **lt.triangulate(tr.get_data("box"), "pq"))
    assert len(ax.texts) > 0
    plt.close("all")
