"""Generated reports that set lepp's measured behaviour beside the paper's claims.

``lepp.report.paper2d.run(out_dir)`` regenerates the 2D report (markdown and PNG
figures); it needs matplotlib (``pip install lepp[plot]``) and compares with Shewchuk's
Triangle when the ``triangle`` package is installed.  One module per experiment
(``trace``, ``linear``, ``variants``, ``budget``, ``aspect``, ``pictures``,
``coastline``, ``odd``), what they share (``common``, ``draw``), and ``stats``: the
statistics shared with the benchmarks.  Nothing in the core imports this package.
"""

__all__ = ["paper2d", "stats"]
