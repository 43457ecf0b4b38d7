"""Boundary insertions on rotated facets (issue 14): a facet that is planar only within
rounding has flat tetrahedra outside the domain between its subfaces and the hull.  A
circumcentre put in one subface used to answer ENCROACHED for the other subface of such
a flat tetrahedron (the new tetrahedron on it not positive by rounding), whose split
met the first subface the same way: a cycle of 32 redirections, the target given up.

Figures measured at bench_tet_targets' settings (min_dihedral 15, max_volume = volume /
3000): before, rotated_lblock 3.96 degrees (96 exhausted redirection chains, 316 targets
given up), rotated_tunnel 1.82; after, 10.73 (45, 187) and 5.51.  Neither is complete
yet: the remaining give-ups are edge-midpoint and segment points (see the report).

A given-up target over max_volume is then split once at a point inside it
(improve.insert_inside): rotated_lblock ended complete (19 tetrahedra over the bound
before); with the facet frames of session 10 one tetrahedron stays over it.
"""
import numpy as np
import pytest

import lepp
import plc3d_shapes as Z
from lepp.quality import tet_summary
from lepp.tet.check import check_plc_tetmesh


def _run(shape):
    kw, vol = shape()
    m = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=vol / 3000)
    check_plc_tetmesh(m.points, m.tets, m.neighbors, kw["vertices"], kw["facets"],
                      volume=vol, holes=kw.get("holes"), delaunay=False)
    return m, tet_summary(m.points, m.tets)["min_dihedral"]


def test_rotated_lblock_no_subface_cycle():
    m, md = _run(Z.rotated_lblock)
    imp = m.report["improvement"]
    # measured 10.73 (3.96 before the change)
    assert md >= 10.0
    # measured 45 chains of 32 redirections (96 before), 187 targets given up (316);
    # with the facet frames (session 10) 14 chains but 473 targets given up on this one
    # rotation (560 failed insertions against 142), while over bench_tet_ensemble's five
    # rotated copies of the L-block the median rose from 15.29 to 18.00 degrees
    assert imp["redirections_exhausted"] <= 60
    assert imp["exempt"]["given_up"] <= 600
    assert not imp["budget_hit"]


def test_rotated_tunnel_better():
    m, md = _run(Z.rotated_tunnel)
    # measured 5.51 (1.82 before the change)
    assert md >= 5.0


@pytest.mark.parametrize("shape", [Z.lblock, Z.tunnel_block])
def test_axis_parallel_still_complete(shape):
    # axis-parallel facets have no flat outside tetrahedra: still complete, 18 degrees
    m, md = _run(shape)
    assert m.complete
    assert md >= 18.0


def test_rotated_lblock_volume_fallback():
    # the targets over max_volume whose insertions are given up (19 tetrahedra left
    # over the bound before, incomplete) are split once each at a point inside them
    # (improve.insert_inside, no subface removed): measured complete, 18.00 degrees,
    # 18 fallbacks; with the facet frames (session 10) 103 fallbacks and one
    # tetrahedron left 1.28 times over the bound, 18.01 degrees: not complete
    m, md = _run(Z.rotated_lblock)
    imp = m.report["improvement"]
    assert imp["volume_fallbacks"] > 0
    assert imp["still_bad"] <= 3
    assert m.complete == (imp["still_bad"] == 0)
    assert md >= 17.5
