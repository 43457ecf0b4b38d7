"""Triangle's .node / .poly / .ele formats."""
import os
import textwrap

import numpy as np
import pytest

from lepp import examples
from lepp.io import (
    InputError,
    read_ele,
    read_node,
    read_poly,
    write_ele,
    write_node,
    write_poly,
)


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).lstrip("\n"))
    return path


def test_input_error_is_a_value_error():
    assert issubclass(InputError, ValueError)


@pytest.mark.parametrize("base", [0, 1])
def test_poly_round_trip(tmp_path, base):
    pslg = examples.plate_with_holes(n_holes=2, n_per_hole=9)
    n = len(pslg["vertices"])
    pslg["vertex_markers"] = np.arange(n) % 3
    pslg["vertex_attributes"] = np.column_stack([np.linspace(0, 1, n), np.full(n, 1 / 3)])
    pslg["regions"] = np.array([[0.5, 0.5, 7.0, 0.01], [9.5, 3.5, -2.0, -1.0]])
    path = tmp_path / "plate.poly"
    write_poly(path, pslg, base=base)
    back = read_poly(path)
    assert back["name"] == "plate"
    for key in ["vertices", "segments", "holes", "segment_markers", "vertex_markers",
                "vertex_attributes", "regions"]:
        assert back[key].dtype == np.asarray(pslg[key]).dtype or key == "vertex_markers"
        np.testing.assert_array_equal(back[key], pslg[key], err_msg=key)
    assert back["segments"].dtype == np.int64 and back["vertices"].dtype == np.float64


def test_poly_round_trip_minimal(tmp_path):
    pslg = examples.l_shape()
    del pslg["segment_markers"]
    write_poly(tmp_path / "l.poly", pslg)
    back = read_poly(tmp_path / "l.poly")
    np.testing.assert_array_equal(back["vertices"], pslg["vertices"])
    np.testing.assert_array_equal(back["segments"], pslg["segments"])
    assert back["holes"].shape == (0, 2)
    for key in ["segment_markers", "vertex_markers", "vertex_attributes", "regions"]:
        assert key not in back


def test_poly_no_segments(tmp_path):
    pts = examples.random_points(10)["vertices"]
    write_poly(tmp_path / "pts.poly", {"vertices": pts})
    back = read_poly(tmp_path / "pts.poly")
    np.testing.assert_array_equal(back["vertices"], pts)
    assert back["segments"].shape == (0, 2) and back["holes"].shape == (0, 2)


@pytest.mark.parametrize("base", [0, 1])
def test_node_ele_round_trip(tmp_path, base):
    pts = examples.random_points(30, seed=2)["vertices"]
    markers = (np.arange(30) % 2).astype(np.int64)
    write_node(tmp_path / "m.node", pts, markers=markers, base=base)
    node = read_node(tmp_path / "m.node")
    np.testing.assert_array_equal(node["vertices"], pts)
    np.testing.assert_array_equal(node["vertex_markers"], markers)
    assert "vertex_attributes" not in node
    tris = np.array([[0, 1, 2], [2, 1, 29], [5, 6, 7]])
    attrs = np.array([[1.5], [2.0], [-3.25]])
    write_ele(tmp_path / "m.ele", tris, attributes=attrs, base=base)
    ele = read_ele(tmp_path / "m.ele")   # base from the sibling m.node
    np.testing.assert_array_equal(ele["triangles"], tris)
    np.testing.assert_array_equal(ele["triangle_attributes"], attrs)
    # without a sibling .node, the base comes from the first triangle number
    os.remove(tmp_path / "m.node")
    np.testing.assert_array_equal(read_ele(tmp_path / "m.ele")["triangles"], tris)
    np.testing.assert_array_equal(read_ele(tmp_path / "m.ele", base=base)["triangles"], tris)


def test_one_based_with_comments(tmp_path):
    path = _write(tmp_path, "box.poly", """
        # A box with a hole, 1-based, comments and blank lines everywhere.

        8 2 1 1   # vertices: dim 2, 1 attribute, markers
        1 0 0 10.0 1
        2 3 0 11 1
           # a comment line between vertices
        3 3 3 12 1
        4 0 3 13 1
        5 1 1 14 0
        6 2 1 15 0

        7 2 2 16 0
        8 1 2 17 0
        8 1
        1 1 2 5
        2 2 3 5
        3 3 4 5
        4 4 1 5
        5 5 6 6
        6 6 7 6
        7 7 8 6
        8 8 5 6
        1
        1 1.5 1.5     # the hole
        2
        1 0.5 0.5 3 0.1
        2 2.5 2.5 4      # max area missing: Triangle reuses the attribute
        """)
    d = read_poly(path)
    assert d["vertices"].shape == (8, 2)
    np.testing.assert_array_equal(d["vertices"][1], [3.0, 0.0])
    np.testing.assert_array_equal(d["vertex_attributes"][:, 0], np.arange(10, 18))
    np.testing.assert_array_equal(d["vertex_markers"], [1, 1, 1, 1, 0, 0, 0, 0])
    np.testing.assert_array_equal(d["segments"][0], [0, 1])
    np.testing.assert_array_equal(d["segments"][7], [7, 4])
    np.testing.assert_array_equal(d["segment_markers"], [5] * 4 + [6] * 4)
    np.testing.assert_array_equal(d["holes"], [[1.5, 1.5]])
    np.testing.assert_array_equal(d["regions"], [[0.5, 0.5, 3, 0.1], [2.5, 2.5, 4, 4]])


def test_vertices_in_sibling_node(tmp_path):
    _write(tmp_path, "sq.node", """
        # 0-based node file
        4 2 0 1
        0 0.0 0.0 1
        1 1.0 0.0 1
        2 1.0 1.0 1
        3 0.0 1.0 1
        """)
    path = _write(tmp_path, "sq.poly", """
        0 2 0 0   # vertices are in sq.node
        4 0
        0 0 1
        1 1 2
        2 2 3
        3 3 0
        0
        """)
    d = read_poly(path)
    np.testing.assert_array_equal(d["vertices"], [[0, 0], [1, 0], [1, 1], [0, 1]])
    np.testing.assert_array_equal(d["vertex_markers"], [1, 1, 1, 1])
    np.testing.assert_array_equal(d["segments"], [[0, 1], [1, 2], [2, 3], [3, 0]])
    assert "segment_markers" not in d and d["holes"].shape == (0, 2)


def test_missing_sibling_node(tmp_path):
    path = _write(tmp_path, "lonely.poly", "0 2 0 0\n0 0\n0\n")
    with pytest.raises(InputError, match=r"lonely\.poly.*lonely\.node"):
        read_poly(path)


def test_reads_triangle_A_like_triangle_does():
    import triangle
    from triangle.data import get_data_dir

    ours = read_poly(os.path.join(get_data_dir(), "A.poly"))
    theirs = triangle.get_data("A")
    np.testing.assert_array_equal(ours["vertices"], theirs["vertices"])
    np.testing.assert_array_equal(ours["segments"], theirs["segments"])
    np.testing.assert_array_equal(ours["holes"], theirs["holes"])
    np.testing.assert_array_equal(ours["vertex_attributes"], theirs["vertex_attributes"])


GOOD_HEAD = "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n"

MALFORMED = [
    # (text, expected line number, fragment of the message)
    ("3 2 0 0\n1 0 0\n2 1 zero\n3 0 1\n3 0\n1 1 2\n2 2 3\n3 3 1\n0\n", 3, "not a number"),
    ("3 2 0 0\n1 0 0\n2 1\n3 0 1\n3 0\n1 1 2\n2 2 3\n3 3 1\n0\n", 3, "expected 3 values"),
    ("3 3 0 0\n1 0 0 0\n", 1, "dimension"),
    ("3 2 0 2\n", 1, "boundary markers"),
    ("3 2 0 0\n1 0 0\n3 1 0\n", 3, "consecutively"),
    ("3 2 0 0\n5 0 0\n", 2, "numbered 0 or 1"),
    (GOOD_HEAD + "3 0\n1 1 2\n2 2 4\n3 3 1\n0\n", 7, "does not name a vertex"),
    (GOOD_HEAD + "3 0\n1 1 2\n2 2.5 3\n3 3 1\n0\n", 7, "not an integer"),
    (GOOD_HEAD + "3 0\n1 1 2\n", 6, "end of file"),
    (GOOD_HEAD + "3 0\n1 1 2\n2 2 3\n3 3 1\n1\n1 0.2\n", 10, "hole line"),
    (GOOD_HEAD + "3 0\n1 1 2\n2 2 3\n3 3 1\n0\n1\n1 0.2 0.2\n", 11, "region line"),
    (GOOD_HEAD + "3 0\n1 1 2\n2 2 3\n3 3 1\n0\n0\nextra\n", 11, "after the region"),
    ("3 2 0 0\n1 0 0\n2 inf 0\n", 3, "finite"),
]


@pytest.mark.parametrize("text,line,fragment", MALFORMED)
def test_malformed_poly(tmp_path, text, line, fragment):
    path = tmp_path / "bad.poly"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        read_poly(path)
    message = str(info.value)
    assert "bad.poly" in message
    assert f"line {line}:" in message
    assert fragment in message


def test_malformed_node_and_ele(tmp_path):
    node = _write(tmp_path, "x.node", "2 2 0 1\n0 0 0 1\n1 1 0 b\n")
    with pytest.raises(InputError, match=r"x\.node, line 3: .*integer"):
        read_node(node)
    ele = _write(tmp_path, "y.ele", "# header next\n1 4 0\n1 1 2 3 4\n")
    with pytest.raises(InputError, match=r"y\.ele, line 2: nodes per triangle"):
        read_ele(ele)
    ele = _write(tmp_path, "z.ele", "1 3 0\n1 1 2\n")
    with pytest.raises(InputError, match=r"z\.ele, line 2: .*expected 4 values"):
        read_ele(ele)
    # node index beyond the sibling .node's vertices
    _write(tmp_path, "w.node", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n")
    ele = _write(tmp_path, "w.ele", "1 3 0\n1 1 2 4\n")
    with pytest.raises(InputError, match=r"w\.ele, line 2: .*does not name a vertex"):
        read_ele(ele)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        read_poly(tmp_path / "nothere.poly")


def test_empty_file(tmp_path):
    path = _write(tmp_path, "empty.node", "# nothing but a comment\n\n")
    with pytest.raises(InputError, match=r"empty\.node, line 2: unexpected end of file"):
        read_node(path)
