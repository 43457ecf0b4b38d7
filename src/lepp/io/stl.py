"""STL surfaces, ASCII and binary.

Binary: an 80-byte header, a little-endian uint32 triangle count, then per triangle 12
float32 (normal, three vertices) and a uint16 attribute: exactly 84 + 50 n bytes, which
is how a binary file is told from an ASCII one (some binary files start with "solid"
too).  ASCII: ``solid [name]``, then ``facet normal nx ny nz``, ``outer loop``, three
``vertex x y z``, ``endloop``, ``endfacet``; ``endsolid``.  Several solids in one ASCII
file give facet markers 1, 2, ...

STL repeats every vertex in each triangle; the reader merges exactly equal vertices
(float32 values converted exactly to float64), so the result has shared edges.  The
normals in the file are ignored: the orientation is the vertex order.
"""
import os
import struct

import numpy as np

from ..errors import InputError
from ._text import result

__all__ = ["read_stl", "write_stl"]


def _merged(X):
    V, inv = np.unique(X, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    # vertices in order of first appearance
    first = np.full(len(V), len(inv))
    np.minimum.at(first, inv, np.arange(len(inv)))
    order = np.argsort(first, kind="stable")
    rank = np.empty(len(V), np.int64)
    rank[order] = np.arange(len(V))
    return V[order], rank[inv].reshape(-1, 3)


def read_stl(path):
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise InputError(f"{path}: cannot read file ({exc.strerror})") from None
    if len(data) >= 84:
        n = struct.unpack_from("<I", data, 80)[0]
        if len(data) == 84 + 50 * n:
            rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                      ("a", "<u2")]), count=n, offset=84)
            X = rec["v"].reshape(-1, 3).astype(np.float64)
            if not np.all(np.isfinite(X)):
                bad = int(np.flatnonzero(~np.isfinite(X).all(axis=1))[0] // 3)
                raise InputError(f"{path}: triangle {bad} has non-finite coordinates")
            V, T = _merged(X)
            return result(V, T)
    return _read_ascii(path, data)


def _read_ascii(path, data):
    text = data.decode("ascii", errors="replace")
    if not text.lstrip().lower().startswith("solid"):
        raise InputError(f"{path}: neither a binary STL (size {len(data)} is not 84 + 50 n)"
                         " nor an ASCII STL (no 'solid')")
    X, mk = [], []
    solid = 0
    loop = []
    for no, line in enumerate(text.splitlines(), 1):
        tok = line.split()
        if not tok:
            continue
        w = tok[0].lower()
        if w == "solid":
            solid += 1
        elif w == "vertex":
            if len(tok) < 4:
                raise InputError(f"{path}, line {no}: expected 'vertex x y z'")
            try:
                v = [float(t) for t in tok[1:4]]
            except ValueError:
                raise InputError(f"{path}, line {no}: bad vertex coordinates") from None
            if not np.all(np.isfinite(v)):
                raise InputError(f"{path}, line {no}: non-finite vertex")
            loop.append(v)
        elif w == "endloop":
            if len(loop) != 3:
                raise InputError(f"{path}, line {no}: a facet with {len(loop)} vertices "
                                 "(STL facets are triangles)")
            X.extend(loop)
            mk.append(solid)
            loop = []
    if not X:
        raise InputError(f"{path}: no facets")
    V, T = _merged(np.array(X, np.float64))
    return result(V, T, markers=mk if solid > 1 else None)


def write_stl(path, points, triangles, ascii=False, name="lepp"):
    P = np.asarray(points, np.float64)
    T = np.asarray(triangles, np.int64).reshape(-1, 3)
    Q = P[T]
    N = np.cross(Q[:, 1] - Q[:, 0], Q[:, 2] - Q[:, 0])
    ln = np.linalg.norm(N, axis=1)
    N = N / np.where(ln > 0, ln, 1.0)[:, None]
    if ascii:
        out = [f"solid {name}\n"]
        for n, q in zip(N.tolist(), Q.tolist()):
            out.append(f"facet normal {n[0]!r} {n[1]!r} {n[2]!r}\n outer loop\n")
            out.extend(f"  vertex {x!r} {y!r} {z!r}\n" for x, y, z in q)
            out.append(" endloop\nendfacet\n")
        out.append(f"endsolid {name}\n")
        with open(path, "w", encoding="ascii") as fh:
            fh.write("".join(out))
        return path
    rec = np.zeros(len(T), dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                           ("a", "<u2")]))
    rec["n"] = N
    rec["v"] = Q
    with open(path, "wb") as fh:
        fh.write(f"binary STL written by lepp ({name})".encode().ljust(80, b" ")[:80])
        fh.write(struct.pack("<I", len(T)))
        fh.write(rec.tobytes())
    return path
