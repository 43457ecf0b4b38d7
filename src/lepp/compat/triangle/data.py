"""``triangle.data``: Triangle's file formats read into the ``triangle`` package's dicts,
and its sample inputs.

``loads(node=..., ele=..., poly=..., area=..., edge=..., neigh=...)`` parses the text of
Triangle's .node, .ele, .poly, .area, .edge and .neigh files; ``load(directory, name)``
reads ``name.node``, ``name.ele``, ... from a directory; ``get_data(name)`` returns a
sample input by name (``"A"``, ``"dots"``, ``"ell"``, ``"face"``, ``"la"``, ...).

The samples are Triangle's files, which lepp does not redistribute: ``get_data`` reads
them from the installed ``triangle`` package when it is there.  Without it, the names of
lepp's own examples (``lepp.examples.names()``: ``square40``, ``l_shape``, ``plate``,
``comb``, ...) still work, in the same dict layout.

The dicts are those of the ``triangle`` package: ``vertices`` (n, 2) float64,
``vertex_attributes`` (n, k) float64, ``vertex_markers`` (n, 1) intc, ``triangles``
(t, c) intc, ``triangle_attributes``, ``segments`` (s, 2) intc, ``segment_markers``
(s, 1) intc, ``holes`` (h, 2), ``regions`` (r, 4) rows (x, y, attribute, max_area),
``triangle_max_area`` (t, 1), ``edges``, ``ray_origins``, ``ray_directions``,
``triangle_neighbors``; indices zero-based (files numbered from 1 are shifted).
"""
import os
import re

import numpy as np

__all__ = ["loads", "load", "get_data", "get_data_dir", "show_data"]

_EXTENSIONS = ("node", "ele", "poly", "area", "edge", "neigh")
_COMMENT = re.compile(r"#[^\n]*")


def _tokens(text):
    return _COMMENT.sub("", text).split()


class _Reader:
    """Tokens of one file, consumed from the front."""

    def __init__(self, text):
        self.tok = _tokens(text)
        self.pos = 0

    def left(self):
        return len(self.tok) - self.pos

    def ints(self, k):
        out = [int(float(t)) for t in self.tok[self.pos:self.pos + k]]
        if len(out) < k:
            raise ValueError("the file ends before its header says it does")
        self.pos += k
        return out

    def table(self, rows, cols):
        k = rows * cols
        part = self.tok[self.pos:self.pos + k]
        if len(part) < k:
            raise ValueError(f"the file has {len(part)} numbers where its header asks for "
                             f"{k}")
        self.pos += k
        return np.array(part, dtype=object).reshape(rows, cols)


def _as(table, dtype):
    return np.array(table.astype(np.float64), dtype=dtype)


def loads(node=None, ele=None, poly=None, area=None, edge=None, neigh=None):
    """A dict of arrays from the text of Triangle's files (any of them may be omitted)."""
    data = {}
    state = {"zero": True}

    def vertices(rd):
        n, dim, n_attr, n_mark = rd.ints(4)
        if n == 0:
            return
        v = rd.table(n, 1 + dim + n_attr + n_mark)
        state["zero"] = int(float(v[0, 0])) == 0
        data["vertices"] = _as(v[:, 1:3], np.float64)
        if n_attr:
            data["vertex_attributes"] = _as(v[:, 1 + dim:1 + dim + n_attr], np.float64)
        if n_mark:
            data["vertex_markers"] = _as(v[:, 1 + dim + n_attr:1 + dim + n_attr + n_mark],
                                         np.intc)

    def shift(a):
        return a if state["zero"] else a - 1

    if node:
        vertices(_Reader(node))
    if ele:
        rd = _Reader(ele)
        t, per, n_attr = rd.ints(3)
        if t:
            v = rd.table(t, 1 + per + n_attr)
            data["triangles"] = shift(_as(v[:, 1:1 + per], np.intc))
            if n_attr:
                data["triangle_attributes"] = _as(v[:, 1 + per:], np.float64)
    if poly:
        rd = _Reader(poly)
        vertices(rd)
        s, n_mark = rd.ints(2)
        if s:
            v = rd.table(s, 3 + n_mark)
            data["segments"] = shift(_as(v[:, 1:3], np.intc))
            if n_mark:
                data["segment_markers"] = _as(v[:, 3:3 + n_mark], np.intc)
        if rd.left():
            (h,) = rd.ints(1)
            if h:
                data["holes"] = _as(rd.table(h, 3)[:, 1:3], np.float64)
        if rd.left():
            (r,) = rd.ints(1)
            if r:
                # Triangle's format: index x y attribute max_area.  Files with four
                # numbers a row (index x y value, as Triangle's sample la.poly) are read
                # as the triangle package reads them: (x, y, 0, value).
                if rd.left() >= 5 * r:
                    v = _as(rd.table(r, 5)[:, 1:5], np.float64)
                else:
                    v = _as(rd.table(r, 4)[:, 1:4], np.float64)
                    v = np.column_stack([v[:, :2], np.zeros(r), v[:, 2]])
                data["regions"] = v
    if area:
        rd = _Reader(area)
        (t,) = rd.ints(1)
        if t:
            data["triangle_max_area"] = _as(rd.table(t, 2)[:, 1:2], np.float64)
    if edge:
        lines = [ln.split() for ln in _COMMENT.sub("", edge).splitlines()]
        lines = [ln for ln in lines if ln]
        if lines:
            e, n_mark = (int(x) for x in lines[0][:2])
            if e:
                rows = lines[1:1 + e]
                fin = [r for r in rows if len(r) == 3 + n_mark]
                ray = [r for r in rows if len(r) == 5 + n_mark]
                fin = np.array(fin, dtype=object).reshape(-1, 3 + n_mark)
                ray = np.array(ray, dtype=object).reshape(-1, 5 + n_mark)
                data["edges"] = shift(_as(fin[:, 1:3], np.intc))
                data["ray_origins"] = shift(_as(ray[:, 1:2], np.intc))
                data["ray_directions"] = _as(ray[:, 3:], np.float64)
    if neigh:
        rd = _Reader(neigh)
        t, k = rd.ints(2)
        if t:
            v = _as(rd.table(t, 1 + k)[:, 1:], np.intc)
            data["triangle_neighbors"] = np.where(v < 0, v, shift(v)).astype(np.intc)
    return data


def load(directory, name):
    """The dict of ``name.node``, ``name.ele``, ``name.poly``, ... in `directory` (the
    files that exist)."""
    texts = {}
    for ext in _EXTENSIONS:
        path = os.path.join(directory, f"{name}.{ext}")
        if os.path.exists(path):
            with open(path) as f:
                texts[ext] = f.read()
    return loads(**texts)


def get_data_dir():
    """The sample directory of the installed ``triangle`` package, or None."""
    import importlib.util

    spec = importlib.util.find_spec("triangle")
    if spec is None or not spec.submodule_search_locations:
        return None
    for root in spec.submodule_search_locations:
        path = os.path.join(root, "data")
        if os.path.isdir(path):
            return path
    return None


def _has_sample(directory, name):
    return directory is not None and any(
        os.path.exists(os.path.join(directory, f"{name}.{ext}")) for ext in _EXTENSIONS)


def get_data(name):
    """A sample input by name, as a dict of arrays (see the module docstring).

    Triangle's samples (``A``, ``box``, ``dots``, ``ell``, ``face``, ``la``, ``spiral``,
    ...) come from the installed ``triangle`` package; lepp's examples
    (``lepp.examples.names()``) from lepp.  An unknown name gives ``{}`` when the
    ``triangle`` package is installed (as there) and KeyError otherwise.
    """
    directory = get_data_dir()
    if _has_sample(directory, name):
        return load(directory, name)
    from ... import examples

    if name in examples.names():
        ex = examples.get(name)
        out = {"vertices": np.asarray(ex["vertices"], np.float64)}
        seg = np.asarray(ex.get("segments", np.zeros((0, 2))))
        if len(seg):
            out["segments"] = seg.astype(np.intc).reshape(-1, 2)
            if ex.get("segment_markers") is not None:
                out["segment_markers"] = np.asarray(ex["segment_markers"],
                                                    np.intc).reshape(-1, 1)
        holes = np.asarray(ex.get("holes", np.zeros((0, 2))), np.float64)
        if len(holes):
            out["holes"] = holes.reshape(-1, 2)
        return out
    if directory is not None:
        return {}
    raise KeyError(f"no sample {name!r}: Triangle's samples need the 'triangle' package "
                   f"(pip install triangle); lepp's own: {', '.join(examples.names())}")


def show_data(name):
    """Plot the sample `name` and show it (matplotlib)."""
    from ..._optional import require
    from .plot import plot

    plt = require("matplotlib.pyplot", "lepp.compat.triangle.show_data")

    plot(plt.axes(), **get_data(name))
    plt.show()
