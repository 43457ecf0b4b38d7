"""Drawing for the 2D paper report: meshes coloured by smallest-angle class, input
polygons, and the zoom on where an unfinished run crowds its vertices.  matplotlib is
imported inside the functions."""
from __future__ import annotations

import numpy as np

from lepp.quality import triangle_angles
from lepp.report.common import ANGLE_TOL, E


_BIN_COLORS = ["#d7191c", "#fdae61", "#ffffbf", "#a6d96a"]


def _draw_mesh(ax, points, triangles, segments, e=E, window=None, title=None, lw=0.25):
    """Triangles coloured by smallest-angle class ([0,10), [10,20), [20,e), >= e)."""
    from matplotlib.collections import PolyCollection, LineCollection
    points = np.asarray(points)
    T = np.asarray(triangles)
    if window is not None:
        (x0, x1), (y0, y1) = window
        P = points[T]
        keep = ((P[:, :, 0].max(axis=1) >= x0) & (P[:, :, 0].min(axis=1) <= x1) &
                (P[:, :, 1].max(axis=1) >= y0) & (P[:, :, 1].min(axis=1) <= y1))
        T = T[keep]
    ang = triangle_angles(points, T).min(axis=1) if len(T) else np.zeros(0)
    cls = np.digitize(ang, [10.0, 20.0, e - ANGLE_TOL])
    colors = np.array(_BIN_COLORS)[cls]
    ax.add_collection(PolyCollection(points[T], facecolors=colors, edgecolors="#333333",
                                     linewidths=lw))
    seg = np.asarray(segments).reshape(-1, 2)
    if len(seg):
        ax.add_collection(LineCollection(points[seg], colors="k", linewidths=1.0))
    ax.set_aspect("equal")
    if window is not None:
        ax.set_xlim(*window[0])
        ax.set_ylim(*window[1])
    else:
        ax.autoscale_view()
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


def _rect(window):
    from matplotlib.patches import Rectangle
    (x0, x1), (y0, y1) = window
    return Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="#0050ff", lw=1.0)


def _draw_input(ax, ex, title=None):
    from matplotlib.collections import LineCollection
    v = np.asarray(ex["vertices"])
    s = np.asarray(ex["segments"]).reshape(-1, 2)
    ax.add_collection(LineCollection(v[s], colors="k", linewidths=1.0))
    if len(v) <= 200:
        ax.plot(v[:, 0], v[:, 1], "o", ms=2.5, color="#2b83ba")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


def _legend_classes(fig, e=E):
    from matplotlib.patches import Patch
    labels = ["min angle < 10", "[10, 20)", f"[20, {e:g})", f">= {e:g}"]
    fig.legend(handles=[Patch(facecolor=c, edgecolor="#333333", label=l)
                        for c, l in zip(_BIN_COLORS, labels)],
               loc="outside lower center", ncol=4, fontsize=8, frameon=False)


def _hotspot(mesh, n_input, bins=40):
    """Where the inserted vertices crowd: (centre, share of them in the busiest cell of a
    bins x bins grid over the mesh, the cell width)."""
    used = np.unique(mesh.triangles)
    new = mesh.points[used[used >= n_input]]
    if len(new) == 0:
        return None, 0.0, 0.0
    lo = mesh.points[used].min(axis=0)
    hi = mesh.points[used].max(axis=0)
    H, xe, ye = np.histogram2d(new[:, 0], new[:, 1], bins=bins,
                               range=[[lo[0], hi[0]], [lo[1], hi[1]]])
    i, j = np.unravel_index(int(np.argmax(H)), H.shape)
    cell = new[(new[:, 0] >= xe[i]) & (new[:, 0] <= xe[i + 1]) &
               (new[:, 1] >= ye[j]) & (new[:, 1] <= ye[j + 1])]
    return np.median(cell, axis=0), float(H.max()) / len(new), float(xe[1] - xe[0])


def _cascade_figure(R, mesh, n_input, png, what):
    """Three nested windows around the busiest cell; returns a markdown paragraph."""
    c, frac, width = _hotspot(mesh, n_input)
    if c is None:
        return ""
    used = np.unique(mesh.triangles)
    ext = float(np.max(mesh.points[used].max(axis=0) - mesh.points[used].min(axis=0)))
    fig, axs = R.figs.new(9.0, 3.3, 1, 3)
    spans = [0.05 * ext, 0.004 * ext, 0.0003 * ext]
    for ax, sp in zip(axs[0], spans):
        _draw_mesh(ax, mesh.points, mesh.triangles, mesh.segments,
                   window=((c[0] - sp, c[0] + sp), (c[1] - sp, c[1] + sp)), lw=0.3,
                   title=f"window {2 * sp / ext:.2g} of the domain wide")
    _legend_classes(fig)
    R.figs.save(fig, png)
    inp = mesh.points[:n_input]
    dmin = float(np.min(np.hypot(inp[:, 0] - c[0], inp[:, 1] - c[1])))
    return (f"{what}: {100 * frac:.1f} % of its inserted vertices lie in one cell (width "
            f"{width / ext:.3g} of the domain) of a 40 x 40 grid, around the point "
            f"({c[0]:.5f}, {c[1]:.5f}), at distance {dmin / ext:.3g} of the domain's width "
            "from the nearest input vertex. The windows below zoom on it.\n\n"
            f"![cascade]({png})\n")
