"""Wavefront OBJ surfaces.

``v x y z [w]`` vertices; ``f i j k ...`` polygon faces whose items may be
``i``, ``i/t``, ``i//n`` or ``i/t/n`` (only i is used; 1-based, negative counts from the
last vertex read); ``g`` / ``o`` start a group: with more than one group, facet
markers number the groups 1, 2, ... in order of appearance.  Other statements (vt,
vn, l, p, usemtl, mtllib, s) are ignored.
"""
import numpy as np

from ._text import Tokens, result

__all__ = ["read_obj", "write_obj"]


def read_obj(path):
    tk = Tokens(path)
    V, F, mk = [], [], []
    current = ""
    groups = {}          # group name -> marker, numbered when its first face is read
    for no, tok in tk.lines:
        w = tok[0]
        if w == "v":
            if len(tok) < 4:
                raise tk.error(no, "expected 'v x y z'")
            V.append([tk.float(no, t, "vertex") for t in tok[1:4]])
        elif w == "f":
            idx = []
            for t in tok[1:]:
                i = tk.int(no, t.split("/")[0], "face index")
                i = len(V) + i if i < 0 else i - 1
                if i < 0 or i >= len(V):
                    raise tk.error(no, f"face index {t!r} refers to no vertex read so far "
                                   f"({len(V)} vertices)")
                idx.append(i)
            if len(idx) < 3:
                raise tk.error(no, "a face needs at least 3 vertices")
            F.append(idx)
            mk.append(groups.setdefault(current, len(groups) + 1))
        elif w in ("g", "o"):
            current = " ".join(tok[1:])
    if not F:
        raise tk.error(0, "no faces")
    many = len(set(mk)) > 1
    return result(np.array(V), F, markers=mk if many else None)


def write_obj(path, points, triangles, markers=None):
    P = np.asarray(points, np.float64)
    T = np.asarray(triangles, np.int64) + 1
    out = ["# written by lepp\n"]
    out.extend(f"v {x!r} {y!r} {z!r}\n" for x, y, z in P.tolist())
    if markers is None:
        out.extend(f"f {a} {b} {c}\n" for a, b, c in T.tolist())
    else:
        mk = np.asarray(markers)
        for m in np.unique(mk):
            out.append(f"g marker{int(m)}\n")
            out.extend(f"f {a} {b} {c}\n" for a, b, c in T[mk == m].tolist())
    with open(path, "w", encoding="ascii") as fh:
        fh.write("".join(out))
    return path
