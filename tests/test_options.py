"""Options of lepp.triangulate (issue 10, item 6): ignored or conflicting options are
InputErrors naming them; defaults are the documented ones; missing optional
dependencies are ImportErrors naming the extra; TriMesh.from_arrays validates."""
import sys

import numpy as np
import pytest

import lepp
from lepp import InputError, TriMesh, examples
from lepp import options, refine2d
from lepp._optional import require

SQ = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.3, 0.6]], float)

REFINE_ONLY = {"variant": "ordered", "point": "midpoint", "criterion": "angle",
               "max_vertices": 100, "max_triangles": 100, "trace": True,
               "progress": True, "callback": lambda info: None}


# --------------------------------------------------------------------------- ignored
@pytest.mark.parametrize("name", sorted(REFINE_ONLY))
def test_refinement_option_without_criterion_is_named(name):
    with pytest.raises(InputError, match=rf"^{name} does nothing without a refinement "
                                         "criterion") as exc:
        lepp.triangulate(SQ, **{name: REFINE_ONLY[name]})
    assert exc.value.items == [name]


def test_several_ignored_options_are_all_named():
    with pytest.raises(InputError, match=r"^variant, max_triangles, trace do nothing") as exc:
        lepp.triangulate(SQ, variant="non-ordered", max_triangles=10, trace=True)
    assert exc.value.items == ["variant", "max_triangles", "trace"]


def test_false_trace_and_progress_ask_for_nothing():
    m = lepp.triangulate(SQ, trace=False, progress=False)
    assert m.trace is None and m.complete


@pytest.mark.parametrize("criterion", [{"min_angle": 25}, {"max_area": 0.1},
                                       {"max_aspect": 4.0},
                                       {"size": lambda x, y: 0.3 + 0 * x}])
def test_refinement_options_accepted_with_any_criterion(criterion):
    kw = dict(REFINE_ONLY, progress=False)
    m = lepp.triangulate(SQ, **criterion, **kw)
    assert m.trace is not None
    assert len(m.points) <= 100 and len(m.triangles) <= 100


def test_regional_area_bound_is_a_criterion():
    regions = [[0.5, 0.5, 3.0, 0.01]]
    m = lepp.triangulate(SQ, regions=regions, variant="non-ordered", trace=True)
    assert m.trace is not None
    assert np.all(m.triangle_attributes == 3.0)
    # a region row without a positive area is not a bound: variant is ignored there
    for area in (-1.0, 0.0, np.inf):
        with pytest.raises(InputError, match="^variant does nothing"):
            lepp.triangulate(SQ, regions=[[0.5, 0.5, 3.0, area]], variant="non-ordered")
    with pytest.raises(InputError, match="^variant does nothing"):
        lepp.triangulate(SQ, regions=[[0.5, 0.5, 3.0]], variant="non-ordered")


def test_effective_defaults_are_the_documented_ones():
    V = examples.get("square40")
    args = (V["vertices"], V["segments"])
    plain = lepp.triangulate(*args, min_angle=30)
    explicit = lepp.triangulate(*args, min_angle=30, **{
        k: v for k, v in options.DEFAULTS.items()})
    assert options.DEFAULTS["variant"] == "ordered"
    assert options.DEFAULTS["point"] == "midpoint"
    assert options.DEFAULTS["criterion"] == "angle"
    assert np.array_equal(plain.points, explicit.points)
    assert np.array_equal(plain.triangles, explicit.triangles)


# --------------------------------------------------------------------------- values
def test_min_angle_range():
    for ok in (1e-3, 30, 30.5, 34):
        m = lepp.triangulate(SQ, min_angle=ok, max_vertices=2000)
        assert m.report["stopped"] in ("done", "budget") or \
            m.report["stopped"].startswith("stalled")
    for bad in (0, -5, 34.0001, 45, float("nan"), "thirty"):
        with pytest.raises(InputError, match="min_angle"):
            lepp.triangulate(SQ, min_angle=bad)
    with pytest.raises(InputError, match=r"<= 30: the paper's range"):
        lepp.triangulate(SQ, min_angle=40)


@pytest.mark.parametrize("kw, match", [
    ({"min_angle": 20, "variant": "fastest"}, "variant must be one of"),
    ({"min_angle": 20, "point": "circumcenter"}, "point must be one of"),
    ({"min_angle": 20, "criterion": "radius"}, "criterion must be one of"),
    ({"min_angle": 20, "max_vertices": 0}, "max_vertices must be a positive integer"),
    ({"min_angle": 20, "max_triangles": 2.5}, "max_triangles must be a positive integer"),
    ({"max_area": -1}, "max_area must be a positive"),
    ({"max_aspect": 2.0}, "max_aspect must be at least"),
    ({"size": 0.3}, "size must be a callable"),
    ({"min_angle": 20, "callback": 3}, "callback must be callable"),
])
def test_bad_option_values(kw, match):
    with pytest.raises(InputError, match=match):
        lepp.triangulate(SQ, **kw)


def test_max_aspect_and_min_angle_both_reach_the_refinement(monkeypatch):
    seen = {}
    real = refine2d.refine_state

    def spy(st, **kw):
        seen.update(kw)
        return real(st, **kw)

    monkeypatch.setattr(refine2d, "refine_state", spy)
    # the general driver (a small input takes the fused path, tri/small.py, which
    # tests/test_small.py compares with it)
    monkeypatch.setattr(lepp.mesh2d, "_small_path", lambda *a, **k: None)
    lepp.triangulate(SQ, min_angle=30, max_aspect=10)
    assert seen["min_angle"] == 30 and seen["max_aspect"] == 10


# --------------------------------------------------------------------------- imports
@pytest.mark.parametrize("module, extra", [("matplotlib", "plot"), ("meshio", "io"),
                                           ("h5py", "xdmf"), ("tqdm", "progress")])
def test_missing_dependency_names_the_extra(monkeypatch, module, extra):
    monkeypatch.setitem(sys.modules, module, None)      # import fails
    with pytest.raises(ImportError, match=rf"pip install 'lepp\[{extra}\]'") as exc:
        require(module, "this test")
    assert exc.value.name == module
    assert "this test needs " + module in str(exc.value)


def test_missing_matplotlib_for_plot_and_png(monkeypatch, tmp_path):
    m = lepp.triangulate(SQ)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(ImportError, match=r"lepp\[plot\]"):
        m.plot()
    with pytest.raises(ImportError, match=r"writing \.png .*lepp\[plot\]"):
        m.write(tmp_path / "m.png")
    m.write(tmp_path / "m.svg")                         # needs nothing


def test_missing_meshio_and_h5py(monkeypatch, tmp_path):
    m = lepp.triangulate(SQ)
    monkeypatch.setitem(sys.modules, "meshio", None)
    with pytest.raises(ImportError, match=r"writing \.vtu needs meshio.*lepp\[io\]"):
        m.write(tmp_path / "m.vtu")
    with pytest.raises(ImportError, match=r"to_meshio needs meshio.*lepp\[io\]"):
        m.to_meshio()
    m.write(tmp_path / "m.msh")                         # lepp's own gmsh writer
    (tmp_path / "x.vtu").write_text("")
    with pytest.raises(ImportError, match=r"reading \.vtu needs meshio"):
        lepp.read(tmp_path / "x.vtu")
    monkeypatch.undo()
    import meshio  # noqa: F401  (the test extra installs it)
    monkeypatch.setitem(sys.modules, "h5py", None)
    with pytest.raises(ImportError, match=r"writing \.xdmf needs h5py.*lepp\[xdmf\]"):
        m.write(tmp_path / "m.xdmf")


def test_progress_without_tqdm_falls_back_to_a_plain_line(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    m = lepp.triangulate(SQ, min_angle=30, progress=True)
    assert m.complete
    assert capsys.readouterr().err == "\n"      # the plain line's closing newline


# --------------------------------------------------------------------------- from_arrays
P4 = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
T2 = np.array([[0, 1, 2], [0, 2, 3]])


def test_from_arrays_valid_mesh_and_neighbours():
    m = TriMesh.from_arrays(P4, T2, segments=[[0, 1]], segment_markers=[7])
    assert m.neighbors.tolist() == [[-1, 1, -1], [-1, -1, 0]]
    assert m.triangles.dtype == np.int32 and m.points.dtype == np.float64
    again = TriMesh.from_arrays(P4, T2, neighbors=m.neighbors)
    assert np.array_equal(again.neighbors, m.neighbors)
    # z dropped, integral floats accepted as indices
    m3 = TriMesh.from_arrays(np.c_[P4, np.ones(4)], T2.astype(float))
    assert m3.points.shape == (4, 2) and np.array_equal(m3.triangles, T2)


@pytest.mark.parametrize("kw, match, items", [
    ({"points": np.zeros((4, 4))}, r"points must have shape", None),
    ({"points": [["a", "b"]] * 4}, r"points must hold real numbers", None),
    ({"points": np.where(np.eye(4, 2) == 1, np.nan, P4)}, r"points 0, 1 are not finite",
     [0, 1]),
    ({"triangles": [[0, 1, 2, 3]]}, r"triangles must have shape \(k, 3\)", None),
    ({"triangles": [[0, 1, 2], [0, 2, 4]]}, r"triangles 1 refer to indices outside 0..3",
     [1]),
    ({"triangles": [[0, 1, 2], [0, 2.5, 3]]}, r"triangles 1 are not integers", [1]),
    ({"triangles": [[0, 1, 1]]}, r"triangles 0 repeat a vertex", [0]),
    ({"triangles": [[0, 2, 1], [0, 2, 3]]}, r"triangles 0 are clockwise", [0]),
    ({"points": [[0, 0], [1, 1], [2, 2], [0, 1]], "triangles": [[0, 1, 2], [0, 2, 3]]},
     r"triangles 0 are degenerate", [0]),
    ({"triangles": [[0, 1, 2], [0, 1, 2]]}, r"triangles 0 and 1 both have the edge 0 -> 1",
     [0, 1]),
    ({"neighbors": [[-1, 1, -1], [-1, -1, -1]]}, r"neighbors of triangles 1 do not match",
     [1]),
    ({"neighbors": [[-1, 1, -1], [-1, -1, 5]]}, r"neighbors 1 refer to indices outside",
     [1]),
    ({"segments": [[0, 9]]}, r"segments 0 refer to indices outside 0..3", [0]),
    ({"segments": [[2, 2]]}, r"segments 0 have zero length", [0]),
    ({"segments": [[0, 1]], "segment_markers": [1, 2]}, r"2 segment markers for 1", None),
    ({"triangle_attributes": [1.0]}, r"1 triangle attributes for 2 triangles", None),
])
def test_from_arrays_names_what_is_wrong(kw, match, items):
    args = dict(points=P4, triangles=T2)
    args.update(kw)
    with pytest.raises(InputError, match=match) as exc:
        TriMesh.from_arrays(**args)
    if items is not None:
        assert list(exc.value.items) == items


def test_from_arrays_orientation_is_exact_and_can_be_fixed():
    # nearly collinear but counter-clockwise by one ulp: the float filter is unsure
    P = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0 + 2 ** -51]])
    assert TriMesh.from_arrays(P, [[0, 1, 2]]).triangles.tolist() == [[0, 1, 2]]
    with pytest.raises(InputError, match="clockwise"):
        TriMesh.from_arrays(P, [[0, 2, 1]])
    fixed = TriMesh.from_arrays(P, [[0, 2, 1]], orient="fix")
    assert fixed.triangles.tolist() == [[0, 1, 2]]
    # huge coordinates: the orientation test does not overflow
    big = TriMesh.from_arrays(P4 * 1e308, T2)
    assert len(big.triangles) == 2


def test_from_arrays_accepts_what_triangulate_makes():
    m = lepp.triangulate(examples.get("comb")["vertices"],
                         examples.get("comb")["segments"], min_angle=25)
    again = TriMesh.from_arrays(m.points, m.triangles, m.segments, m.segment_markers,
                                neighbors=m.neighbors)
    assert np.array_equal(again.neighbors, m.neighbors)


def test_min_angle_with_max_aspect_applies_both():
    ex = examples.get("square40")
    m = lepp.triangulate(ex["vertices"], ex["segments"], min_angle=30, max_aspect=3.0)
    assert m.complete
    pts = m.points[m.triangles]
    edges = np.stack([pts[:, 1] - pts[:, 0], pts[:, 2] - pts[:, 1], pts[:, 0] - pts[:, 2]],
                     axis=1)
    longest = np.sqrt((edges ** 2).sum(axis=2)).max(axis=1)
    area2 = np.abs(edges[:, 0, 0] * edges[:, 1, 1] - edges[:, 0, 1] * edges[:, 1, 0])
    aspect = longest ** 2 / area2                      # longest edge / smallest height
    assert aspect.max() <= 3.0 * (1 + 1e-12)
    from lepp.quality import min_angles
    assert min_angles(m.points, m.triangles).min() >= 30 - 1e-9
    with pytest.raises(InputError, match="criterion='aspect' with min_angle"):
        lepp.triangulate(SQ, min_angle=30, max_aspect=3.0, criterion="aspect")
