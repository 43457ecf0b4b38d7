"""3D inputs and surface outputs: the dispatch behind lepp.read and SurfaceMesh.write.

``read_3d(path)``: .off, .stl, .obj, .ply, .smesh, and .poly files whose point section
says dimension 3, as a dict {vertices, facets[, facet_markers, holes, regions]} for
``lepp.triangulate_surface(**d)`` or ``lepp.tetrahedralize(**d)``.
``from_meshio_surface(m)``: the same dict from a meshio mesh's triangle, quad and
polygon cells (lepp.read uses it for meshio files with 3D surface cells and no volume
cells; cell data "marker" gives facet markers).
``write_surface(mesh, path)``: by extension .stl (binary, ``ascii=True`` for text),
.obj, .ply (binary little-endian, ``ascii=True``), .off, else meshio (.vtu, ...).
"""
import os

import numpy as np

from ..errors import InputError
from ._text import result

THREE_D = (".off", ".stl", ".obj", ".ply", ".smesh")


def is_3d(path):
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext in THREE_D:
        return True
    if ext == ".poly":
        from .smesh import poly_dimension
        return poly_dimension(path) == 3
    return False


def read_3d(path):
    path = os.fspath(path)
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    ext = os.path.splitext(path)[1].lower()
    if ext == ".off":
        from .off import read_off
        return read_off(path)
    if ext == ".stl":
        from .stl import read_stl
        return read_stl(path)
    if ext == ".obj":
        from .obj import read_obj
        return read_obj(path)
    if ext == ".ply":
        from .ply import read_ply
        return read_ply(path)
    if ext == ".smesh":
        from .smesh import read_smesh
        return read_smesh(path)
    from .smesh import read_poly3
    return read_poly3(path)


_SURF = ("triangle", "quad", "polygon")
_VOL = ("tetra", "hexahedron", "wedge", "pyramid", "tetra10", "hexahedron20")


def meshio_is_surface(m):
    types = [b.type for b in m.cells]
    P = np.asarray(m.points)
    return (P.ndim == 2 and P.shape[1] == 3 and float(np.ptp(P[:, 2])) > 0
            and any(t in _SURF or t.startswith("polygon") for t in types)
            and not any(t in _VOL for t in types))


def from_meshio_surface(m):
    F, mk = [], []
    have = "marker" in (m.cell_data or {})
    for i, b in enumerate(m.cells):
        if b.type in _SURF or b.type.startswith("polygon"):
            data = np.asarray(b.data, np.int64)
            F.extend(data.tolist())
            if have:
                mk.extend(np.asarray(m.cell_data["marker"][i]).reshape(-1).tolist())
    return result(np.asarray(m.points, np.float64), F, mk if have else None)


def write_surface(mesh, path, *, ascii=False, **kwargs):
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    P, T = mesh.points, mesh.triangles
    if ext == ".stl":
        from .stl import write_stl
        return write_stl(path, P, T, ascii=ascii)
    if ext == ".obj":
        from .obj import write_obj
        return write_obj(path, P, T, markers=mesh.facet_markers)
    if ext == ".ply":
        from .ply import write_ply
        return write_ply(path, P, T, markers=mesh.facet_markers, ascii=ascii)
    if ext == ".off":
        from .off import write_off
        return write_off(path, P, T)
    try:
        import meshio
    except ImportError:
        raise InputError(f"writing {ext} needs meshio (pip install lepp[io]); built in: "
                         ".stl, .obj, .ply, .off") from None
    try:
        meshio.write(path, mesh.to_meshio(), **kwargs)
    except Exception as exc:
        raise InputError(f"{path}: meshio cannot write it ({' '.join(str(exc).split())})"
                         ) from None
    return path
