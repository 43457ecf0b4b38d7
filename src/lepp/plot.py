"""Pictures of meshes: an SVG writer with no dependency, and matplotlib (lazily)."""
import numpy as np

from ._optional import require
from .quality import min_angles


def _color(angle):
    """Red (0 degrees) through yellow to green (60 degrees)."""
    x = min(max(angle / 60.0, 0.0), 1.0)
    if x < 0.5:
        r, g = 1.0, 2 * x
    else:
        r, g = 2 * (1 - x), 1.0
    return f"#{int(255 * r):02x}{int(200 * g):02x}40"


def write_svg(path, points, triangles, segments=None, width=800):
    """Write the mesh as an SVG picture, triangles coloured by their smallest angle."""
    pts = np.asarray(points, np.float64)
    tri = np.asarray(triangles)
    used = pts[np.unique(tri)] if len(tri) else pts
    lo = used.min(axis=0)
    hi = used.max(axis=0)
    span = max(hi[0] - lo[0], hi[1] - lo[1]) or 1.0
    scale = (width - 20) / span
    h = int((hi[1] - lo[1]) * scale) + 20
    w = int((hi[0] - lo[0]) * scale) + 20

    def xy(p):
        return 10 + (p[0] - lo[0]) * scale, h - 10 - (p[1] - lo[1]) * scale

    ang = min_angles(pts, tri)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           f'viewBox="0 0 {w} {h}">', '<rect width="100%" height="100%" fill="white"/>']
    stroke = max(0.2, min(1.0, 200.0 / np.sqrt(max(len(tri), 1))))
    for t, a in zip(tri, ang):
        coords = " ".join(f"{x:.2f},{y:.2f}" for x, y in (xy(pts[v]) for v in t))
        out.append(f'<polygon points="{coords}" fill="{_color(a)}" stroke="#333" '
                   f'stroke-width="{stroke:.2f}"/>')
    if segments is not None:
        for a, b in np.asarray(segments):
            (x0, y0), (x1, y1) = xy(pts[a]), xy(pts[b])
            out.append(f'<line x1="{x0:.2f}" y1="{y0:.2f}" x2="{x1:.2f}" y2="{y1:.2f}" '
                       'stroke="black" stroke-width="2"/>')
    out.append("</svg>")
    with open(path, "w") as fh:
        fh.write("\n".join(out))


def plot(mesh, ax=None, color_by_quality=True):
    """Draw a TriMesh with matplotlib (imported here; without it an ImportError names the
    extra: ``pip install 'lepp[plot]'``); returns the axes."""
    plt = require("matplotlib.pyplot", "lepp.plot")
    PolyCollection = require("matplotlib.collections", "lepp.plot").PolyCollection

    if ax is None:
        _, ax = plt.subplots()
    polys = mesh.points[mesh.triangles]
    colors = None
    if color_by_quality:
        ang = min_angles(mesh.points, mesh.triangles)
        colors = plt.cm.RdYlGn(np.clip(ang / 60.0, 0, 1))
    pc = PolyCollection(polys, facecolors=colors if colors is not None else "none",
                        edgecolors="k", linewidths=0.3)
    ax.add_collection(pc)
    if len(mesh.segments):
        s = mesh.points[mesh.segments]
        for (x0, y0), (x1, y1) in s:
            ax.plot([x0, x1], [y0, y1], "k-", lw=1.2)
    ax.set_aspect("equal")
    ax.autoscale_view()
    return ax
