"""The paper report (lepp.report.paper2d) in its quick mode: files, sections, verdicts; the
statistics it shares with the benchmarks (lepp.report.stats); the synthetic coastline."""
import os
import re
import sys

import matplotlib  # noqa: F401  (the report draws with it; the test extra installs it)
import numpy as np
import pytest

import lepp
from lepp import examples
from lepp.report import common, paper2d, stats

SECTIONS = [
    "## Summary: the paper's claims and what was measured",
    "## 1. Setup",
    "## 2. Minimum angle through the run (figure 7)",
    "## 3. Triangles by smallest-angle class through the run (figure 8)",
    "## 4. Interior vertices against boundary vertices (linear law)",
    "## 5. Variants and point rules on the benchmark set",
    "## 6. Quality against a triangle budget",
    "## 7. Aspect-ratio criterion (figure 6)",
    "## 8. Meshes of polygons given by their minimal vertices",
    "### Synthetic coastline",
    "## 9. Odd behaviour noticed in this run",
]
VERDICTS = {"confirmed", "qualified", "refuted"}


def _check_report(path, with_triangle):
    assert os.path.basename(path) == "paper-2d.md"
    assert os.path.isfile(path)
    text = open(path).read()
    pos = [text.find(s) for s in SECTIONS]
    assert all(p >= 0 for p in pos), [s for s, p in zip(SECTIONS, pos) if p < 0]
    assert pos == sorted(pos), "sections out of order"
    # every figure linked from the markdown exists, is a PNG and is modest in size
    figs = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(figs) >= 9
    for f in figs:
        full = os.path.join(os.path.dirname(path), f)
        assert os.path.isfile(full), f
        with open(full, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n", f
        assert os.path.getsize(full) < 250_000, f
    # each claim carries a verdict, and the summary table lists them all
    verdicts = re.findall(r"\*\*Verdict: (\w+)\.\*\*", text)
    assert len(verdicts) >= 12
    assert set(verdicts) <= VERDICTS
    summary = text[pos[0]:pos[1]]
    assert len(re.findall(r"^\| \d+ \|", summary, flags=re.M)) == len(verdicts)
    assert "synthetic" in text and "not a real coastline" in text
    assert "nan" not in text.lower().replace("nanmax", "")
    if with_triangle:
        assert "Triangle is not installed" not in text
        assert "| Triangle | pq30Q |" in text
    else:
        assert "Triangle is not installed" in text
        assert "| Triangle | pq30Q |" not in text
    return text


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper2d")
    return paper2d.run(str(out), quick=True)


def test_quick_report_with_triangle(quick_report):
    text = _check_report(quick_report, with_triangle=True)
    # the comparison parts are there
    assert "Triangle (one run per Steiner count)" in text
    assert "vs Triangle" in text


def test_quick_report_without_triangle(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "triangle", None)      # import triangle -> ImportError
    assert paper2d.main(["--out", str(tmp_path), "--quick"]) == 0
    path = os.path.join(str(tmp_path), "paper-2d.md")
    assert path in capsys.readouterr().out
    _check_report(path, with_triangle=False)


def test_synthetic_coastline_is_deterministic_and_simple():
    a = examples.synthetic_coastline(4)
    b = examples.synthetic_coastline(4)
    assert np.array_equal(a["vertices"], b["vertices"])
    v = a["vertices"]
    assert len(v) > 100
    assert not examples._crossing_edges(v).any()
    assert a["area"] > 0
    assert examples._ring_angles(v).min() >= examples.COAST_MIN_ANGLE
    assert "synthetic" in a["description"]
    assert np.array_equal(a["segments"][:, 1], (a["segments"][:, 0] + 1) % len(v))


def _square_with_spur(deg):
    """The square [0,2]^2 with an interior segment from the corner (0, 0) at `deg` degrees
    to the bottom side: below 30 degrees an input angle no method can fix."""
    c, sn = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    v = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [1.5 * c, 1.5 * sn]], float)
    seg = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [0, 4]])
    return {"vertices": v, "segments": seg, "holes": np.zeros((0, 2))}


@pytest.mark.parametrize("deg", [10.0, 50.0])
def test_report_counts_exempt_triangles_from_the_mesh_report(deg):
    """The report's statistics take the exempt triangles from the mesh's report, not from
    a rule of their own: the count, the bad triangles and the smallest angle outside the
    exempt ones agree with report["small_input_angle_triangles"], report["exempt"] and
    the report's min_angle_non_exempt."""
    ex = _square_with_spur(deg)
    m = lepp.triangulate(ex["vertices"], ex["segments"], min_angle=30)
    rep = m.report
    s = common._lstats(m, ex, 30.0)
    ids = rep["small_input_angle_triangles"]
    assert s["exempt"] == len(ids)
    assert (deg < 30) == (len(ids) > 0)
    assert s["exempt_by_cause"] == {k: v for k, v in rep["exempt"].items() if v}
    assert s["bad"] == 0 if m.complete else s["bad"] > 0
    ang = lepp.quality.min_angles(m.points, m.triangles)
    keep = np.ones(len(ang), bool)
    keep[ids] = False
    assert s["min_free"] == pytest.approx(float(ang[keep].min()))
    assert s["min_free"] == pytest.approx(rep["min_angle_non_exempt"])
    # Triangle's output has no report: every triangle is held to the bound
    t = stats.mesh_stats(m.points, m.triangles, m.segments, len(ex["vertices"]), 30.0)
    assert t["exempt"] == 0
    assert t["bad"] == int((ang < 30.0 - stats.ANGLE_TOL).sum())
    assert t["min_free"] == pytest.approx(float(ang.min()))


def test_shared_statistics():
    assert stats.median([3.0, 1.0, 2.0]) == 2.0
    assert stats.geometric_mean([2.0, 8.0]) == pytest.approx(4.0)
    assert stats.geometric_mean([None, 0.0, -1.0, float("nan"), 9.0]) == pytest.approx(9.0)
    assert stats.geometric_mean([]) is None
    assert np.isnan(stats.geometric_mean([], empty=float("nan")))
    assert stats.angle_class_counts([5.0, 15.0, 25.0, 29.9, 30.0, 45.0], 30.0).tolist() == \
        [1, 1, 2]
    # the equilateral triangle: aspect ratio (longest edge / smallest height) 2/sqrt(3)
    P = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3) / 2]])
    assert stats.aspect_ratios(P, [[0, 1, 2]])[0] == pytest.approx(2 / np.sqrt(3))
    assert stats.min_angle(P, [[0, 1, 2]]) == pytest.approx(60.0)
    assert stats.min_angle(P, np.zeros((0, 3), int)) is None
