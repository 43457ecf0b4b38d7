"""Sentinels and result codes shared by the kernels (kept in one place)."""

NONE = -1          # no triangle / no half-edge / no vertex

# result codes returned by kernels (never exceptions)
OK = 0
FULL = 1           # arrays nearly full: the driver must grow them and resume
DUPLICATE = 2      # point coincides with an existing vertex
ON_EDGE = 3        # point lies on an edge
OUTSIDE = 4        # point lies outside the triangulated region
CROSSING = 5       # a segment crosses a constrained edge
COLLINEAR_VERTEX = 6  # a segment passes through a vertex
FAILED = 7         # internal failure (should never happen; reported, not raised)

# 3D engine (tet/): OK, FULL, DUPLICATE and FAILED as above, and
NEED_WORK = 8      # a cavity outgrew the work arrays: the driver grows them and resumes
DEGENERATE = 9     # no four affinely independent vertices (all coplanar): nothing to build
