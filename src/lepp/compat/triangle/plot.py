"""``triangle.plot``: draw the ``triangle`` package's dicts on matplotlib axes.

``plot(ax, **d)`` draws whatever the dict holds: vertices (black dots; with a ``labels``
keyword their indices, with ``markers`` their markers), segments (thick red), triangles
(black wire frame), holes (red crosses), edges and Voronoi rays (thin black), regions (blue
stars and attributes) and triangle attributes (magenta, at the centroids), and hides the
axes.  ``compare(plt, A, B)`` and ``comparev(plt, A, B)`` draw two dicts side by side or
one above the other in a new figure, on the same scale.  The functions only call methods
of the axes (and of ``plt`` for ``compare``), so matplotlib is imported by the caller.
"""
import numpy as np

__all__ = ["plot", "compare", "comparev", "vertices", "segments", "triangles", "holes",
           "edges", "regions", "triangle_attributes"]


def _polyline(points, pairs):
    """x and y of line pieces joined by NaN gaps, for one ``ax.plot`` call."""
    pairs = np.asarray(pairs, np.int64).reshape(-1, 2)
    xy = np.full((len(pairs), 3, 2), np.nan)
    xy[:, 0] = points[pairs[:, 0]]
    xy[:, 1] = points[pairs[:, 1]]
    xy = xy.reshape(-1, 2)
    return xy[:, 0], xy[:, 1]


def vertices(ax, **kw):
    """Black dots at the vertices; their numbers with ``labels``, markers with ``markers``."""
    v = np.asarray(kw["vertices"], np.float64).reshape(-1, 2)
    ax.scatter(v[:, 0], v[:, 1], color="k")
    if "labels" in kw:
        for i, (x, y) in enumerate(v):
            ax.text(x, y, str(i))
    if "markers" in kw and "vertex_markers" in kw:
        for (x, y), m in zip(v, np.asarray(kw["vertex_markers"]).reshape(len(v), -1)):
            ax.text(x, y, str(m))


def segments(ax, **kw):
    """The segments, thick and red, under everything else."""
    v = np.asarray(kw["vertices"], np.float64)
    x, y = _polyline(v, kw["segments"])
    ax.plot(x, y, color="r", linewidth=3, zorder=0)


def triangles(ax, **kw):
    """The triangles' edges (first three columns: corners), black with dots."""
    v = np.asarray(kw["vertices"], np.float64)
    t = np.asarray(kw["triangles"]).reshape(len(kw["triangles"]), -1)[:, :3]
    ax.triplot(v[:, 0], v[:, 1], t, "ko-")


def holes(ax, **kw):
    """Red crosses at the hole seeds."""
    h = np.asarray(kw["holes"], np.float64).reshape(-1, 2)
    ax.scatter(h[:, 0], h[:, 1], marker="x", color="r")


def edges(ax, **kw):
    """Edges, thin and black; with ``ray_origins`` and ``ray_directions`` also the
    infinite Voronoi edges, cut at the current view."""
    v = np.asarray(kw["vertices"], np.float64)
    x, y = _polyline(v, kw["edges"])
    ax.plot(x, y, color="k", linewidth=0.5)
    if "ray_origins" not in kw or "ray_directions" not in kw:
        return
    view = ax.axis()
    start = v[np.asarray(kw["ray_origins"], np.int64).reshape(-1)]
    d = np.asarray(kw["ray_directions"], np.float64).reshape(-1, 2)
    far = np.vstack([start, start + 100.0 * d])
    pairs = np.column_stack([np.arange(len(start)), len(start) + np.arange(len(start))])
    x, y = _polyline(far, pairs)
    ax.plot(x, y, color="k", linewidth=0.5)
    ax.axis(view)                       # a long ray must not rescale the view


def regions(ax, **kw):
    """Blue stars at the region seeds, labelled with their attribute."""
    r = np.asarray(kw["regions"], np.float64)
    r = r.reshape(len(r), -1)
    ax.scatter(r[:, 0], r[:, 1], marker="*", color="b")
    for row in r:
        ax.text(row[0], row[1], f" {row[2]:g}", color="b", va="center")


def triangle_attributes(ax, **kw):
    """Magenta dots at the centroids, labelled with the (first) triangle attribute."""
    v = np.asarray(kw["vertices"], np.float64)
    t = np.asarray(kw["triangles"]).reshape(len(kw["triangles"]), -1)[:, :3]
    a = np.asarray(kw["triangle_attributes"], np.float64).reshape(len(t), -1)[:, 0]
    c = v[t].mean(axis=1)
    ax.scatter(c[:, 0], c[:, 1], marker=".", color="m", zorder=1)
    for (x, y), val in zip(c, a):
        ax.text(x, y, f" {val:g}", color="m", zorder=1, va="center")


def plot(ax, **kw):
    """Draw a ``triangle`` dict (input or output) on the axes `ax`, equal aspect, axes
    hidden."""
    ax.set_aspect("equal")
    vertices(ax, **kw)
    for key, draw in (("segments", segments), ("triangles", triangles), ("holes", holes),
                      ("edges", edges), ("regions", regions),
                      ("triangle_attributes", triangle_attributes)):
        if key in kw:
            draw(ax, **kw)
    ax.get_xaxis().set_visible(False)
    ax.get_yaxis().set_visible(False)


def _pair(plt, A, B, figsize, grid, share):
    plt.figure(figsize=figsize)
    ax1 = plt.subplot(grid + 1)
    plot(ax1, **A)
    view = ax1.axis()
    ax2 = plt.subplot(grid + 2, **{share: ax1})
    plot(ax2, **B)
    ax2.axis(view)
    plt.tight_layout()


def compare(plt, A, B, figsize=(6, 3)):
    """A new figure with A on the left and B on the right, at the scale of A."""
    _pair(plt, A, B, figsize, 120, "sharey")


def comparev(plt, A, B, figsize=(3, 6)):
    """A new figure with A above B, at the scale of A."""
    _pair(plt, A, B, figsize, 210, "sharex")
