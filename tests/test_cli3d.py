"""`lepp mesh` on 3D inputs: a volume mesh of the PLC, checked, written and summarised."""
import meshio
import numpy as np
import pytest

from lepp.cli import main
from lepp.tet.check import check_plc_tetmesh

BASE = np.array([(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0), (1, 2, 0), (0, 2, 0)], float)
V = np.vstack([BASE, BASE + [0, 0, 0.7]])
F = [[5, 4, 3, 2, 1, 0], [6, 7, 8, 9, 10, 11]] + \
    [[i, (i + 1) % 6, 6 + (i + 1) % 6, 6 + i] for i in range(6)]
VOLUME = 3 * 0.7


@pytest.fixture
def off(tmp_path):
    p = tmp_path / "lblock.off"
    lines = ["OFF", f"{len(V)} {len(F)} 0"] + [" ".join(map(repr, map(float, q))) for q in V]
    lines += [f"{len(r)} " + " ".join(map(str, r)) for r in F]
    p.write_text("\n".join(lines) + "\n")
    return p


def test_mesh_off_to_vtu(off, tmp_path, capsys):
    out = tmp_path / "l.vtu"
    assert main(["mesh", str(off), "--min-dihedral", "15", "--max-volume", "0.005",
                 "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "tetrahedra" in text and "complete       True" in text
    m = meshio.read(out)
    T = m.cells_dict["tetra"]
    check_plc_tetmesh(m.points, T, None, V, F, volume=VOLUME, delaunay=False)
    from lepp.quality import tet_summary
    s = tet_summary(m.points, T)
    assert s["min_dihedral"] >= 15
    dih = float(text.split("dihedral")[1].split()[0])
    assert dih == pytest.approx(s["min_dihedral"], abs=0.01)


def test_mesh_off_paper_algorithm(off, capsys):
    assert main(["mesh", str(off), "--min-quality", "0.2", "--no-optimize", "-q"]) == 0


def test_2d_options_on_3d_input_are_refused(off, capsys):
    assert main(["mesh", str(off), "--min-angle", "20"]) == 2
    assert "2D option" in capsys.readouterr().err


def test_3d_options_on_2d_input_are_refused(capsys):
    assert main(["mesh", "square_with_hole", "--min-dihedral", "15"]) == 2
    assert "3D option" in capsys.readouterr().err


def test_progress_bar_on_stderr_same_mesh(capsys):
    import lepp
    kw = dict(vertices=V, facets=F)
    a = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=0.01)
    assert capsys.readouterr().err == ""
    b = lepp.tetrahedralize(**kw, min_dihedral=15, max_volume=0.01, progress=True)
    err = capsys.readouterr().err
    for phase in ("delaunay", "recover", "improve"):
        assert f"lepp 3D {phase}" in err
    assert err.endswith("\n")
    assert np.array_equal(a.points, b.points) and np.array_equal(a.tets, b.tets)
    assert np.array_equal(a.faces, b.faces)


def test_mesh_progress_flag(off, capsys):
    assert main(["mesh", str(off), "--max-volume", "0.01", "--progress"]) == 0
    cap = capsys.readouterr()
    assert "lepp 3D improve" in cap.err and "lepp 3D" not in cap.out
    assert main(["mesh", str(off), "--max-volume", "0.01"]) == 0
    assert capsys.readouterr().err == ""      # not a terminal: no bar by default


def test_mesh_summary_names_small_input_angles(tmp_path, capsys):
    # a 30-degree wedge: one input edge and two facet corners below 60 degrees
    a = np.radians(30)
    B = [(0, 0), (1, 0), (np.cos(a), np.sin(a))]
    W = [(x, y, z) for z in (0, 0.5) for x, y in B]
    G = [[0, 2, 1], [3, 4, 5], [0, 1, 4, 3], [1, 2, 5, 4], [2, 0, 3, 5]]
    p = tmp_path / "wedge.off"
    p.write_text("OFF\n6 5 0\n" + "".join(" ".join(map(repr, map(float, q))) + "\n" for q in W)
                 + "".join(f"{len(r)} " + " ".join(map(str, r)) + "\n" for r in G))
    assert main(["mesh", str(p), "--min-dihedral", "35"]) == 0
    text = capsys.readouterr().out
    line = [x for x in text.splitlines() if x.startswith("input angles")][0]
    assert "1 input edges below 60 degrees (smallest 30.00)" in line
    assert "2 facet angles below 60" in line and "tetrahedra exempt" in line
    assert "complete       True" in text
