"""Programs written for the ``triangle`` package (tests/compat_programs/), each run twice:
on the real ``triangle`` package and on lepp.compat.triangle, unchanged apart from the
import lines (``import triangle`` becomes ``import lepp.compat.triangle as triangle``,
``from triangle...`` becomes ``from lepp.compat.triangle...``).  A program marked
``# run-with: sys.modules`` is not rewritten: it uses a library (meshlib.py) that does
``import triangle`` itself, and runs with ``sys.modules["triangle"]`` set to the package
under test.

Each program makes its own checks, as its authors would (an FEM error bound, the area of
a lake, exact quadrature on 6-node triangles, Voronoi equidistance, ...).  Then the two
runs are compared: every triangle dict the program keeps at module level must have the
same keys in the same order, dtypes and column counts, the same sets of marker and
attribute values, the same covered area; every array the same dtype and trailing shape.
The meshes themselves differ (lepp's are not Triangle's).
"""
import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import triangle as real_triangle

import lepp.compat.triangle as lepp_triangle

HERE = Path(__file__).resolve().parent / "compat_programs"
PROGRAMS = sorted(p.name for p in HERE.glob("*.py") if p.name != "meshlib.py")
SYS_MODULES = "# run-with: sys.modules"

_REWRITES = [
    (re.compile(r"^(\s*)import triangle as (\w+)", re.M), r"\1import lepp.compat.triangle as \2"),
    (re.compile(r"^(\s*)import triangle\.(\w+)", re.M),
     r"\1import lepp.compat.triangle.\2; import lepp.compat.triangle as triangle"),
    (re.compile(r"^(\s*)import triangle\b", re.M), r"\1import lepp.compat.triangle as triangle"),
    (re.compile(r"^(\s*)from triangle(\.\w+)? import", re.M), r"\1from lepp.compat.triangle\2 import"),
]


def rewrite(src):
    """The program with its triangle imports pointed at lepp.compat.triangle."""
    for pat, rep in _REWRITES:
        src = pat.sub(rep, src)
    return src


def run(name, backend, monkeypatch):
    """Execute a program as __main__; returns its module namespace."""
    import matplotlib
    matplotlib.use("Agg")
    path = HERE / name
    src = path.read_text()
    monkeypatch.syspath_prepend(str(HERE))
    monkeypatch.delitem(sys.modules, "meshlib", raising=False)
    if SYS_MODULES in src:
        pkg = lepp_triangle if backend == "lepp" else real_triangle
        monkeypatch.setitem(sys.modules, "triangle", pkg)
        for sub in ("plot", "data", "tri"):
            monkeypatch.setitem(sys.modules, f"triangle.{sub}",
                                sys.modules[f"{pkg.__name__}.{sub}"])
    elif backend == "lepp":
        src = rewrite(src)
        assert "lepp.compat.triangle" in src
    ns = {"__name__": "__main__", "__file__": str(path)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")      # e.g. 'pa1e-05' (lepp says how it reads it)
        exec(compile(src, str(path), "exec"), ns)
    import matplotlib.pyplot as plt
    plt.close("all")
    return ns


def triangle_dicts(ns):
    """name -> triangle dict for every module-level dict with 'vertices' (also in the
    attributes of module-level objects, one level down)."""
    out = {}
    for k, v in ns.items():
        if k.startswith("_"):
            continue
        if isinstance(v, dict) and "vertices" in v:
            out[k] = v
        elif hasattr(v, "__dict__") and not isinstance(v, type) and \
                type(v).__module__ in ("meshlib", "__main__"):
            for a, w in vars(v).items():
                if isinstance(w, dict) and "vertices" in w:
                    out[f"{k}.{a}"] = w
    return out


def area(d):
    P, T = np.asarray(d["vertices"]), np.asarray(d["triangles"])[:, :3].astype(np.int64)
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) -
                  (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def values(a):
    return set(np.unique(np.asarray(a)).tolist())


def compare(name, theirs, mine):
    dt, dm = triangle_dicts(theirs), triangle_dicts(mine)
    assert set(dt) == set(dm), name
    assert dt, f"{name} keeps no triangle dict to compare"
    for k in dt:
        a, b = dt[k], dm[k]
        assert list(a) == list(b), (name, k, list(a), list(b))
        for key in a:
            x, y = np.asarray(a[key]), np.asarray(b[key])
            assert x.dtype == y.dtype, (name, k, key, x.dtype, y.dtype)
            assert x.ndim == y.ndim and x.shape[1:] == y.shape[1:], (name, k, key)
        for key in ("segment_markers", "edge_markers"):
            if key in a:
                assert values(a[key]) == values(b[key]), (name, k, key)
        if "triangle_attributes" in a:
            # region attributes; with 'r' Triangle averages them where it re-forms
            # triangles, so lepp's values lie in Triangle's range
            lo, hi = np.min(a["triangle_attributes"]), np.max(a["triangle_attributes"])
            assert all(lo <= v <= hi for v in values(b["triangle_attributes"])), (name, k)
        if "vertex_markers" in a:
            # the same marker values, except where Triangle marks an input vertex that
            # lepp's mesh leaves unused (duplicates)
            assert values(b["vertex_markers"]) <= values(a["vertex_markers"]) | {0}, \
                (name, k)
        if "triangles" in a:
            T = np.asarray(b["triangles"])
            assert T.min() >= 0 and T.max() < len(b["vertices"]), (name, k)
            A = area(b)
            assert np.all(A > 0), (name, k, "lepp triangles must be counter-clockwise")
            assert A.sum() == pytest.approx(area(a).sum(), rel=1e-9), (name, k)
    for k, v in theirs.items():
        if isinstance(v, np.ndarray) and not k.startswith("_") and k in mine:
            w = mine[k]
            assert isinstance(w, np.ndarray), (name, k)
            assert v.dtype == w.dtype and v.shape[1:] == w.shape[1:], (name, k, v.dtype,
                                                                       w.dtype)


def test_there_are_enough_programs():
    assert len(PROGRAMS) >= 8
    assert any(SYS_MODULES in (HERE / p).read_text() for p in PROGRAMS)
    import_lines = [ln for p in PROGRAMS for ln in (HERE / p).read_text().splitlines()
                    if re.match(r"\s*(import|from) triangle", ln)]
    assert import_lines


@pytest.mark.parametrize("name", PROGRAMS)
def test_program_runs_on_both_and_gives_the_same_structure(name, monkeypatch):
    theirs = run(name, "triangle", monkeypatch)
    mine = run(name, "lepp", monkeypatch)
    compare(name, theirs, mine)


def test_rewrite_touches_only_the_imports():
    src = ("import triangle as tr\nimport triangle\nimport triangle.plot\n"
           "from triangle import data\nfrom triangle.plot import compare\n"
           "x = triangle.triangulate(d, 'p')  # import triangle here stays\n")
    out = rewrite(src).splitlines()
    assert out[0] == "import lepp.compat.triangle as tr"
    assert out[1] == "import lepp.compat.triangle as triangle"
    assert out[2].startswith("import lepp.compat.triangle.plot")
    assert out[3] == "from lepp.compat.triangle import data"
    assert out[4] == "from lepp.compat.triangle.plot import compare"
    assert out[5] == src.splitlines()[5]
