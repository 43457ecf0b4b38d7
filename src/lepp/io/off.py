"""OFF (Object File Format) surfaces: polygon faces.

``OFF`` (or ``COFF``, ``NOFF``, ``CNOFF``: per-vertex colours and normals are read and
dropped), then ``<#vertices> <#faces> [<#edges>]``, one line ``x y z [...]`` per vertex
and one line ``k i1 ... ik [colour]`` per face (0-based indices).  ``#`` starts a
comment.  The header may share its line with the counts ("OFF 8 6 12").
"""
import numpy as np

from ._text import Tokens, result

__all__ = ["read_off", "write_off"]


def read_off(path):
    """A dict for lepp.triangulate_surface / lepp.tetrahedralize (see lepp.io._text)."""
    tk = Tokens(path)
    no, tok = tk.next("the OFF header")
    head = tok[0].upper()
    if not head.endswith("OFF"):
        raise tk.error(no, f"not an OFF file (header {tok[0]!r})")
    if head.startswith("ST") or "4" in head or head.startswith("N") and "D" in head:
        raise tk.error(no, f"{tok[0]!r}: only 3D OFF variants are read")
    rest = tok[1:]
    if not rest:
        no, rest = tk.next("the counts line")
    if len(rest) < 2:
        raise tk.error(no, "expected <#vertices> <#faces> [<#edges>]")
    nv = tk.int(no, rest[0], "number of vertices")
    nf = tk.int(no, rest[1], "number of faces")
    if nv < 0 or nf < 0:
        raise tk.error(no, "negative counts")
    V = np.empty((nv, 3))
    for i in range(nv):
        no, tok = tk.next(f"vertex {i} of {nv}")
        if len(tok) < 3:
            raise tk.error(no, f"vertex {i}: expected x y z")
        V[i] = [tk.float(no, t, f"vertex {i}") for t in tok[:3]]
    F = []
    for f in range(nf):
        no, tok = tk.next(f"face {f} of {nf}")
        k = tk.int(no, tok[0], f"face {f} vertex count")
        if k < 3 or len(tok) < k + 1:
            raise tk.error(no, f"face {f}: expected {k} >= 3 vertex indices")
        idx = [tk.int(no, t, f"face {f} index") for t in tok[1:k + 1]]
        bad = [v for v in idx if v < 0 or v >= nv]
        if bad:
            raise tk.error(no, f"face {f} refers to vertex {bad[0]} outside 0..{nv - 1}")
        F.append(idx)
    return result(V, F)


def write_off(path, points, triangles):
    P = np.asarray(points, np.float64)
    T = np.asarray(triangles, np.int64)
    with open(path, "w", encoding="ascii") as fh:
        fh.write(f"OFF\n{len(P)} {len(T)} 0\n")
        fh.write("".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in P.tolist()))
        fh.write("".join(f"3 {a} {b} {c}\n" for a, b, c in T.tolist()))
    return path
