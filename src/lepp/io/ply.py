"""PLY (Stanford polygon) surfaces: ASCII, binary little- and big-endian.

The header: ``ply``, ``format ascii|binary_little_endian|binary_big_endian 1.0``,
``element <name> <count>`` followed by its ``property <type> <name>`` or
``property list <count type> <item type> <name>`` lines, ``end_header``.  The reader
takes x, y, z of element ``vertex`` and the list ``vertex_indices`` (or
``vertex_index``) of element ``face``; other elements and properties are skipped.
A face property ``marker`` (an integer), if present, gives facet markers.
"""
import os

import numpy as np

from ..errors import InputError
from ._text import result

__all__ = ["read_ply", "write_ply"]

_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
          "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
          "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4", "double": "f8",
          "float64": "f8"}


def _header(path, data):
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise InputError(f"{path}: not a PLY file (no 'ply' ... 'end_header')")
    nl = data.find(b"\n", end)
    body = nl + 1 if nl >= 0 else len(data)
    fmt = None
    elements = []
    for no, line in enumerate(data[:end].decode("ascii", "replace").splitlines(), 1):
        tok = line.split()
        if not tok or tok[0] in ("ply", "comment", "obj_info"):
            continue
        if tok[0] == "format":
            fmt = tok[1]
            if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
                raise InputError(f"{path}, line {no}: unknown PLY format {fmt!r}")
        elif tok[0] == "element":
            elements.append([tok[1], int(tok[2]), []])
        elif tok[0] == "property":
            if not elements:
                raise InputError(f"{path}, line {no}: a property before any element")
            try:
                if tok[1] == "list":
                    elements[-1][2].append((tok[4], _TYPES[tok[2]], _TYPES[tok[3]]))
                else:
                    elements[-1][2].append((tok[2], _TYPES[tok[1]], None))
            except (KeyError, IndexError):
                raise InputError(f"{path}, line {no}: bad property line {line!r}") from None
    if fmt is None:
        raise InputError(f"{path}: the PLY header has no format line")
    return fmt, elements, body


def read_ply(path):
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise InputError(f"{path}: cannot read file ({exc.strerror})") from None
    fmt, elements, body = _header(path, data)
    out = {}
    if fmt == "ascii":
        tokens = data[body:].split()
        pos = 0
        for name, count, props in elements:
            rows = []
            for r in range(count):
                row = {}
                for pname, t, item in props:
                    if pos >= len(tokens):
                        raise InputError(f"{path}: the file ends inside element {name!r}")
                    if item is None:
                        row[pname] = float(tokens[pos])
                        pos += 1
                    else:
                        k = int(tokens[pos])
                        row[pname] = [int(float(x)) for x in tokens[pos + 1:pos + 1 + k]]
                        pos += 1 + k
                rows.append(row)
            out[name] = rows
    else:
        end = "<" if fmt == "binary_little_endian" else ">"
        pos = body
        for name, count, props in elements:
            if all(item is None for _, _, item in props):
                dt = np.dtype([(p, end + t) for p, t, _ in props])
                arr = np.frombuffer(data, dt, count=count, offset=pos)
                pos += dt.itemsize * count
                out[name] = [{p: arr[p][r] for p, _, _ in props} for r in range(count)] \
                    if name != "vertex" else arr
                continue
            rows = []
            for r in range(count):
                row = {}
                for pname, t, item in props:
                    if item is None:
                        v = np.frombuffer(data, end + t, 1, pos)[0]
                        pos += np.dtype(t).itemsize
                        row[pname] = v
                    else:
                        k = int(np.frombuffer(data, end + t, 1, pos)[0])
                        pos += np.dtype(t).itemsize
                        row[pname] = np.frombuffer(data, end + item, k, pos).tolist()
                        pos += np.dtype(item).itemsize * k
                rows.append(row)
            out[name] = rows
    if "vertex" not in out or "face" not in out:
        raise InputError(f"{path}: a PLY surface needs 'vertex' and 'face' elements")
    vx = out["vertex"]
    if isinstance(vx, np.ndarray):
        V = np.column_stack([vx["x"], vx["y"], vx["z"]]).astype(np.float64)
    else:
        V = np.array([[r["x"], r["y"], r["z"]] for r in vx], np.float64)
    F, mk = [], []
    for f, row in enumerate(out["face"]):
        idx = row.get("vertex_indices", row.get("vertex_index"))
        if idx is None:
            raise InputError(f"{path}: face {f} has no vertex_indices list")
        idx = [int(i) for i in idx]
        if len(idx) < 3 or min(idx) < 0 or max(idx) >= len(V):
            raise InputError(f"{path}: face {f} has bad vertex indices {idx}")
        F.append(idx)
        if "marker" in row:
            mk.append(int(row["marker"]))
    if not np.all(np.isfinite(V)):
        raise InputError(f"{path}: non-finite vertex coordinates")
    return result(V, F, markers=mk if len(mk) == len(F) and mk else None)


def write_ply(path, points, triangles, markers=None, ascii=False):
    P = np.asarray(points, np.float64)
    T = np.asarray(triangles, np.int64)
    head = ["ply", f"format {'ascii' if ascii else 'binary_little_endian'} 1.0",
            "comment written by lepp", f"element vertex {len(P)}", "property double x",
            "property double y", "property double z", f"element face {len(T)}",
            "property list uchar int vertex_indices"]
    if markers is not None:
        head.append("property int marker")
    head.append("end_header")
    with open(path, "wb") as fh:
        fh.write(("\n".join(head) + "\n").encode("ascii"))
        if ascii:
            lines = [f"{x!r} {y!r} {z!r}" for x, y, z in P.tolist()]
            mk = [None] * len(T) if markers is None else np.asarray(markers).tolist()
            lines += [f"3 {a} {b} {c}" + ("" if m is None else f" {int(m)}")
                      for (a, b, c), m in zip(T.tolist(), mk)]
            fh.write(("\n".join(lines) + "\n").encode("ascii"))
        else:
            fh.write(P.astype("<f8").tobytes())
            fields = [("n", "u1"), ("v", "<i4", 3)]
            if markers is not None:
                fields.append(("m", "<i4"))
            rec = np.zeros(len(T), np.dtype(fields))
            rec["n"] = 3
            rec["v"] = T
            if markers is not None:
                rec["m"] = markers
            fh.write(rec.tobytes())
    return path
