"""TetGen's PLC files: .poly (3D) and .smesh.

Both start with a node section ``<#points> 3 <#attributes> <#markers 0|1>`` and one
line ``<i> x y z [attributes] [marker]`` per point (a count of 0: the points are in
the .node file of the same name).  Then

* .poly: ``<#facets> <#markers 0|1>``, and per facet ``<#polygons> [<#holes>]
  [<marker>]``, its polygons ``k i1 ... ik`` (one per line) and its holes
  ``<j> x y z``;
* .smesh: ``<#facets> <#markers 0|1>`` and one line per facet ``k i1 ... ik [marker]``;

then ``<#holes>`` and ``<j> x y z`` lines (volume holes), then optionally
``<#regions>`` and ``<j> x y z <attribute> [<max volume>]`` lines.  Indices start at
the first point's number (0 or 1); ``#`` starts a comment.
"""
import os

import numpy as np

from ._text import Tokens, result

__all__ = ["read_smesh", "read_poly3", "poly_dimension"]


def poly_dimension(path):
    """The dimension field of a .poly file's first line (2 or 3), or None."""
    try:
        tk = Tokens(path)
    except Exception:
        return None
    if not tk.lines or len(tk.lines[0][1]) < 2:
        return None
    try:
        return int(tk.lines[0][1][1])
    except ValueError:
        return None


def _nodes(tk, path):
    no, tok = tk.next("the point header")
    n = tk.int(no, tok[0], "number of points")
    dim = tk.int(no, tok[1], "dimension") if len(tok) > 1 else 3
    na = tk.int(no, tok[2], "attributes") if len(tok) > 2 else 0
    nm = tk.int(no, tok[3], "markers") if len(tok) > 3 else 0
    if dim != 3:
        raise tk.error(no, f"dimension must be 3, not {dim}")
    if n == 0:
        node = os.path.splitext(path)[0] + ".node"
        if not os.path.exists(node):
            raise tk.error(no, f"no points here and no {node}")
        return _nodes(Tokens(node), node)
    V = np.empty((n, 3))
    base = None
    for i in range(n):
        no, tok = tk.next(f"point {i} of {n}")
        if len(tok) < 4 + na + nm:
            raise tk.error(no, f"point line: expected {4 + na + nm} values")
        num = tk.int(no, tok[0], "point number")
        if base is None:
            if num not in (0, 1):
                raise tk.error(no, f"the first point must be numbered 0 or 1, not {num}")
            base = num
        elif num != base + i:
            raise tk.error(no, f"points must be numbered consecutively: expected {base + i}")
        V[i] = [tk.float(no, t, "coordinate") for t in tok[1:4]]
    return V, base


def _index_list(tk, no, tok, k, base, n, what):
    if len(tok) < k:
        raise tk.error(no, f"{what}: expected {k} indices")
    idx = [tk.int(no, t, what) - base for t in tok[:k]]
    bad = [v + base for v in idx if v < 0 or v >= n]
    if bad:
        raise tk.error(no, f"{what} refers to point {bad[0]}, which does not exist")
    return idx


def _tail(tk):
    holes, regions = [], []
    if tk.at_end():
        return holes, regions
    no, tok = tk.next("the number of holes")
    for _ in range(tk.int(no, tok[0], "number of holes")):
        no, tok = tk.next("a hole")
        if len(tok) < 4:
            raise tk.error(no, "hole: expected <j> x y z")
        holes.append([tk.float(no, t, "hole") for t in tok[1:4]])
    if tk.at_end():
        return holes, regions
    no, tok = tk.next("the number of regions")
    for _ in range(tk.int(no, tok[0], "number of regions")):
        no, tok = tk.next("a region")
        if len(tok) < 5:
            raise tk.error(no, "region: expected <j> x y z attribute [max volume]")
        r = [tk.float(no, t, "region") for t in tok[1:6]]
        if len(r) == 4:
            r.append(np.nan)
        elif r[4] <= 0:
            r[4] = np.nan    # TetGen: a non-positive bound means none
        regions.append(r)
    return holes, regions


def read_smesh(path):
    path = os.fspath(path)
    tk = Tokens(path)
    V, base = _nodes(tk, path)
    no, tok = tk.next("the facet header")
    nf = tk.int(no, tok[0], "number of facets")
    hm = tk.int(no, tok[1], "markers") if len(tok) > 1 else 0
    F, mk = [], []
    for f in range(nf):
        no, tok = tk.next(f"facet {f} of {nf}")
        k = tk.int(no, tok[0], "facet vertex count")
        F.append(_index_list(tk, no, tok[1:], k, base, len(V), f"facet {f}"))
        if hm:
            mk.append(tk.int(no, tok[1 + k], "facet marker") if len(tok) > 1 + k else 0)
    holes, regions = _tail(tk)
    return result(V, F, mk if hm else None, holes, regions)


def read_poly3(path):
    path = os.fspath(path)
    tk = Tokens(path)
    V, base = _nodes(tk, path)
    no, tok = tk.next("the facet header")
    nf = tk.int(no, tok[0], "number of facets")
    hm = tk.int(no, tok[1], "markers") if len(tok) > 1 else 0
    F, mk = [], []
    for f in range(nf):
        no, tok = tk.next(f"facet {f} of {nf}")
        npoly = tk.int(no, tok[0], "number of polygons")
        nh = tk.int(no, tok[1], "number of facet holes") if len(tok) > 1 else 0
        if hm:
            mk.append(tk.int(no, tok[2], "facet marker") if len(tok) > 2 else 0)
        rings = []
        for p in range(npoly):
            no, tok = tk.next(f"polygon {p} of facet {f}")
            k = tk.int(no, tok[0], "polygon vertex count")
            rings.append(_index_list(tk, no, tok[1:], k, base, len(V), f"facet {f}"))
        fh = []
        for h in range(nh):
            no, tok = tk.next(f"hole {h} of facet {f}")
            if len(tok) < 4:
                raise tk.error(no, "facet hole: expected <j> x y z")
            fh.append([tk.float(no, t, "facet hole") for t in tok[1:4]])
        if len(rings) == 1 and not fh:
            F.append(rings[0])
        else:
            F.append({"polygons": rings, "holes": fh})
    holes, regions = _tail(tk)
    return result(V, F, mk if hm else None, holes, regions)
