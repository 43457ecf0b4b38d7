"""The STL-like L-bracket (plc3d_shapes.stl_bracket, issue 14) and the report's smallest
dihedral angle: report["improvement"]["min_dihedral"] {"all", "not_exempt"}, overall and
among the tetrahedra the input does not exempt (refine3d._smallest_dihedrals).

The bracket's input dihedral angles are 90 degrees and more and, once its 1,120
triangles merge into 281 facets, no facet angle is below 60 degrees: nothing is exempt,
so its smallest dihedral angle is the mesher's alone (as given and in the rotated copies
of bench_tet_ensemble.py, whose 0.1-3 degrees come from refused boundary insertions,
not from the input)."""
import os
import sys

import numpy as np
import pytest

import lepp
from lepp.quality import dihedral_angles, tet_summary, _TE

import plc3d_shapes as Z
from test_tet_exempt import wedge

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "benchmarks"))
import bench_tet_ensemble as E  # noqa: E402


@pytest.mark.parametrize("copy", [None, 3])
def test_bracket_input_forbids_nothing(copy):
    kw, vol = Z.stl_bracket()
    if copy is not None:      # the ensemble's rotated copy 3 (planar within rounding)
        kw, vol, _ = E.perturb(kw, vol, E.copy_rng(0, "stl_bracket", copy))
    m = lepp.tetrahedralize(**kw)
    assert m.report["merged_facets"]["count"] == 281
    ex = m.report["exempt"]
    assert ex["dihedral_angles"]["count"] == 0 and ex["dihedral_angles"]["smallest"] is None
    assert ex["facet_angles"]["count"] == 0 and ex["tets"] == 0


def test_bracket_unmerged_facet_angles_are_its_fans():
    # as 1,120 facets the thin fan triangles of the flat faces are facet angles below
    # 60 degrees (reported, exempting nothing); the dihedral angles stay >= 90
    kw, vol = Z.stl_bracket()
    from lepp.plc import validate
    from lepp.refine3d import _small_facet_angles
    plc = validate(kw["vertices"], kw["facets"], merge_coplanar=False)
    fa = _small_facet_angles(plc)
    assert len(fa) > 100 and min(x for *_, x in fa) < 5


def test_bracket_report_smallest_angle_is_the_meshes():
    kw, vol = Z.stl_bracket()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300, max_vertices=2000)
    md = m.report["improvement"]["min_dihedral"]
    assert md["all"] == pytest.approx(tet_summary(m.points, m.tets)["min_dihedral"], abs=1e-9)
    assert md["not_exempt"] == md["all"] and m.report["exempt"]["tets"] == 0


@pytest.mark.parametrize("deg,crit", [(10.0, 15.0), (30.0, 35.0), (30.0, 25.0)])
def test_not_exempt_smallest_angle_leaves_out_the_input_edge(deg, crit):
    # the wedge's edge 0-3 (x = y = 0) has the input dihedral angle deg: below crit, the
    # tetrahedra whose smallest angle is below crit at an edge touching it are exempt
    kw, vol = wedge(deg)
    m = lepp.tetrahedralize(**kw, min_dihedral=crit, max_vertices=2000)
    md = m.report["improvement"]["min_dihedral"]
    D = dihedral_angles(m.points, m.tets)
    e = np.argmin(D, axis=1)
    dmin = D[np.arange(len(D)), e]
    ends = m.points[m.tets[np.arange(len(D))[:, None], _TE[e]]]
    at_edge = np.any(np.hypot(ends[..., 0], ends[..., 1]) < 1e-12, axis=1)
    exempt = (dmin < crit) & at_edge & (deg < crit)
    assert int(exempt.sum()) == m.report["exempt"]["tets"]
    assert md["all"] == pytest.approx(dmin.min(), abs=1e-9)
    assert md["not_exempt"] == pytest.approx(dmin[~exempt].min(), abs=1e-9)
    if deg < crit:
        assert exempt.any() and md["all"] <= deg + 1e-9 < md["not_exempt"]
    else:
        assert md["not_exempt"] == md["all"]


def test_ensemble_row_has_both_smallest_angles():
    kw, vol = wedge(10.0)
    r = E.run_copy("wedge", kw, vol, 1.0, min_dihedral=15.0, divisor=30.0)
    assert r["check"] == "pass" and r["exempt_tets"] > 0
    assert r["min_dihedral"] <= 10 + 1e-9 < r["min_dihedral_not_exempt"]
    s = E.summarize([r])
    assert (s["not_exempt_min"], s["exempt_tets_median"]) == (r["min_dihedral_not_exempt"],
                                                               r["exempt_tets"])
    line = E.row("wedge", s)
    assert line.count("|") == E.HEADER.split("\n")[0].count("|")
    assert f"| {r['min_dihedral_not_exempt']:.2f} / " in line


def test_worst_tets_names_origin_and_place():
    kw, vol = Z.stl_bracket()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 300, max_vertices=2000)
    W = E.worst_tets(m, 4)
    D = dihedral_angles(m.points, m.tets).min(axis=1)
    assert [w["tet"] for w in W] == np.argsort(D, kind="stable")[:4].tolist()
    assert W[0]["min_dihedral"] == pytest.approx(D.min(), abs=1e-12)
    n_in = len(kw["vertices"])
    n_rec = n_in + sum(m.report["steiner"].values()) - sum(
        m.report["improvement"][k] for k in ("interior_points", "facet_points",
                                            "segment_points"))
    on = set(np.asarray(m.faces).ravel().tolist())
    for w in W:
        assert w["shortest"] <= w["edge_length"] <= w["longest"]
        for v in w["vertices"]:
            x = v["vertex"]
            assert v["origin"] == ("input" if x < n_in else "recovery" if x < n_rec
                                   else v["origin"])
            assert v["origin"] in ("input", "recovery", "improvement", "sliver")
            assert (v["place"] == "interior") == (x not in on)
            if v["origin"] == "input":    # every input vertex of the bracket is a corner
                assert v["place"] == "corner"
        assert 0 <= w["recovered_subfaces"] <= len(w["facets"]) <= 4
    # as given, the bracket's recovery adds 17 Steiner points (tests/test_tet_coplanar.py)
    assert n_rec - n_in == 17
