"""A drop-in for the ``triangle`` package (the Python wrapper of J. R. Shewchuk's
Triangle), made by lepp::

    import lepp.compat.triangle as triangle      # instead of: import triangle

    t = triangle.triangulate({"vertices": v, "segments": s, "holes": h}, "pq30a0.01")
    triangle.compare(plt, d, t)

The same public names as the ``triangle`` package: ``triangulate``, ``delaunay``,
``convex_hull``, ``voronoi`` (module ``tri``), ``loads``, ``load``, ``get_data``,
``show_data`` (module ``data``), ``plot``, ``compare``, ``comparev`` (module ``plot``;
as there, the name ``plot`` in this package is the function, and
``import lepp.compat.triangle.plot`` loads the module).  A library that does
``import triangle`` itself can be given this package with
``sys.modules["triangle"] = lepp.compat.triangle`` (see docs/compat.md).

docs/compat.md lists every switch and what differs from Triangle.
"""
from ._switches import parse_switches, SUPPORTED, IGNORED, UNSUPPORTED, DEFAULT_MIN_ANGLE
from ._helpers import _Locator
from .data import loads, load, get_data, show_data
from .plot import plot, compare, comparev
from .tri import triangulate, delaunay, convex_hull, voronoi, TriangulationError

def _version():
    from importlib import metadata
    try:
        return metadata.version("lepp")
    except metadata.PackageNotFoundError:  # pragma: no cover - a source checkout
        return "unknown"


__version__ = _version()    # lepp's version (the triangle package's is a date)

__all__ = ["triangulate", "delaunay", "convex_hull", "voronoi", "loads", "load",
           "get_data", "show_data", "plot", "compare", "comparev", "parse_switches",
           "SUPPORTED", "IGNORED", "UNSUPPORTED", "TriangulationError"]
