"""benchmarks/bench_tet_ensemble.py: its perturbed copies pose the same problem (same
facets, vertices moved by one similarity, the volume scaled by s^3) and its core runs."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "benchmarks"))
import bench_tet_ensemble as E  # noqa: E402


def _rings(f):
    if isinstance(f, dict):
        return [list(r) for r in f["polygons"]]
    return [list(f)] if np.ndim(f[0]) == 0 else [list(r) for r in f]


def _same_cycle(a, b):
    """b is a cyclic shift of a (same orientation)."""
    return len(a) == len(b) and any(a[k:] + a[:k] == b for k in range(len(a)))


def _plc_volume(V, F):
    """|sum over facets of the fan volumes|: the divergence theorem, for consistently
    oriented ring facets."""
    vol = 0.0
    for f in F:
        for r in _rings(f):
            p = V[r]
            for k in range(1, len(r) - 1):
                vol += np.dot(p[0], np.cross(p[k], p[k + 1])) / 6.0
    return abs(vol)


def test_perturbed_copies_pose_the_same_problem():
    for name in ("lblock", "schoenhardt", "tunnel", "two_regions", "cavity", "spheroid62"):
        kw, vol = E.base_input(name)
        key = "points" if name == "spheroid62" else "vertices"
        V0 = np.asarray(kw[key], float)
        kw2, vol2, info = E.perturb(kw, vol, E.copy_rng(0, name, 1))
        R, s, t, perm = info["R"], info["s"], info["t"], info["perm"]
        assert np.allclose(R @ R.T, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0)
        assert not np.allclose(R, np.eye(3)) and 0.25 <= s <= 4 and 0.8 <= info["factor"] <= 1.25
        assert sorted(perm) == list(range(len(V0))) and (perm != np.arange(len(V0))).any()
        V = np.asarray(kw2[key], float)
        assert V.shape == V0.shape
        assert np.allclose(V, s * V0[perm] @ R.T + t, rtol=0, atol=1e-12 * s * np.abs(V0).max()
                           + 1e-12 * np.abs(t).max())
        if vol is None:
            continue
        assert np.isclose(vol2, vol * s ** 3, rtol=1e-14)
        F0, F = kw["facets"], kw2["facets"]
        order = info["facet_order"]
        assert len(F) == len(F0) and sorted(order) == list(range(len(F0)))
        for j, f in enumerate(F):
            old = _rings(F0[order[j]])
            new = [[int(perm[v]) for v in r] for r in _rings(f)]   # back to old indices
            assert len(new) == len(old) and all(_same_cycle(a, b) for a, b in zip(old, new))
            if isinstance(f, dict) and f.get("holes"):
                h0 = np.asarray(F0[order[j]]["holes"], float)
                assert np.allclose(f["holes"], s * h0 @ R.T + t)
        if "facet_markers" in kw:
            assert kw2["facet_markers"] == [kw["facet_markers"][j] for j in order]
        if "holes" in kw:
            assert np.allclose(kw2["holes"], s * np.asarray(kw["holes"], float) @ R.T + t)
        if "regions" in kw:
            for r0, r in zip(kw["regions"], kw2["regions"]):
                assert np.allclose(r[:3], s * np.asarray(r0[:3], float) @ R.T + t)
                assert np.isclose(r[4], r0[4] * s ** 3 * info["factor"])
        if name in ("lblock", "schoenhardt"):      # ring facets, oriented consistently
            assert np.isclose(_plc_volume(V0, F0), vol, rtol=1e-12)
            assert np.isclose(_plc_volume(V, F), vol2, rtol=1e-9)
    # the same seed, the same copy; another copy, another draw
    a = E.perturb(*E.base_input("lblock"), E.copy_rng(3, "lblock", 0))
    b = E.perturb(*E.base_input("lblock"), E.copy_rng(3, "lblock", 0))
    c = E.perturb(*E.base_input("lblock"), E.copy_rng(3, "lblock", 1))
    assert np.array_equal(a[0]["vertices"], b[0]["vertices"]) and a[0]["facets"] == b[0]["facets"]
    assert not np.array_equal(a[0]["vertices"], c[0]["vertices"])
    d = E.perturb(*E.base_input("lblock"), E.copy_rng(3, "lblock", 0), rotate=False)
    assert np.array_equal(d[2]["R"], np.eye(3))


def test_ensemble_core_on_a_small_input():
    recs = E.run_input("hex_prism", n=2, seed=0, divisor=300.0)
    assert [r["copy"] for r in recs] == [0, 1] and recs[0]["scale"] != recs[1]["scale"]
    for r in recs:
        # the checker got the scaled exact volume: a wrong copy fails it
        assert r["check"] == "pass", r["check"]
        assert 0 < r["min_dihedral"] < 90 and r["vertices"] >= 12 and r["tets"] > 0
        assert set(r["given_up_why"]) == set(E.GIVE_UP) and r["seconds"] > 0
        assert isinstance(r["complete"], bool) and r["failed_insertions"] >= 0
    s = E.summarize(recs)
    md = sorted(r["min_dihedral"] for r in recs)
    assert s["runs"] == 2 and s["complete"] == sum(r["complete"] for r in recs)
    assert (s["min_dihedral_min"], s["min_dihedral_max"]) == (md[0], md[1])
    assert np.isclose(s["min_dihedral_median"], (md[0] + md[1]) / 2)
    assert s["check_failures"] == 0
    line = E.row("hex_prism", s)
    assert line.count("|") == E.HEADER.split("\n")[0].count("|")
    assert line.startswith("| hex_prism | %d/2 |" % s["complete"])
    # a run that raised (no mesh) counts in runs and raised only
    fake = dict(recs[0], raised=True, complete=False, min_dihedral=float("nan"), check="-",
                vertices=0)
    s2 = E.summarize(recs + [fake])
    assert (s2["runs"], s2["raised"], s2["complete"]) == (3, 1, s["complete"])
    assert s2["min_dihedral_min"] == s["min_dihedral_min"] and s2["check_failures"] == 0
    assert s2["vertices_median"] == s["vertices_median"]
    assert E.row("hex_prism", s2).endswith("| 0 (1 raised) |")
