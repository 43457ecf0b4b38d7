"""TetMesh output: meshio (VTU) and TetGen's .node / .ele / .face files, read back."""
import numpy as np
import pytest

import lepp


@pytest.fixture(scope="module")
def mesh():
    rng = np.random.default_rng(0)
    return lepp.tetrahedralize(rng.random((300, 3)))


def test_to_meshio_and_vtu_round_trip(mesh, tmp_path):
    import meshio
    m = mesh.to_meshio()
    assert m.cells[0].type == "tetra"
    path = tmp_path / "m.vtu"
    mesh.write(path)
    back = meshio.read(path)
    assert np.array_equal(back.points, mesh.points)
    assert np.array_equal(back.cells_dict["tetra"], mesh.tets)


def _read_table(path):
    rows = [ln.split() for ln in path.read_text().splitlines() if ln.strip()]
    return rows[0], rows[1:]


@pytest.mark.parametrize("first", [0, 1])
def test_tetgen_files(mesh, tmp_path, first):
    paths = mesh.write(tmp_path / "m.ele", first=first)
    assert [p[-4:] for p in paths] == ["node", ".ele", "face"]
    head, rows = _read_table(tmp_path / "m.node")
    assert head == [str(len(mesh.points)), "3", "0", "0"]
    P = np.array([[float(x) for x in r[1:]] for r in rows])
    assert [int(r[0]) for r in rows] == list(range(first, first + len(mesh.points)))
    assert np.array_equal(P, mesh.points)          # repr round-trips float64 exactly
    head, rows = _read_table(tmp_path / "m.ele")
    assert head == [str(len(mesh.tets)), "4", "0"]
    T = np.array([[int(x) for x in r[1:5]] for r in rows]) - first
    assert np.array_equal(T, mesh.tets)
    head, rows = _read_table(tmp_path / "m.face")
    assert head == [str(len(mesh.faces)), "1"]
    F = np.array([[int(x) for x in r[1:4]] for r in rows]) - first
    assert np.array_equal(F, mesh.faces)
    assert all(r[4] == "1" for r in rows)


def test_repr_and_volumes(mesh):
    assert "TetMesh(300 points" in repr(mesh)
    v = mesh.volumes()
    assert v.min() > 0
    assert mesh.n_vertices == 300
