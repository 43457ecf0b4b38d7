"""The compiled kernels compute what their Python source says.

The same small runs with numba's JIT switched off (NUMBA_DISABLE_JIT=1, in a subprocess:
the kernels then run as plain Python on numpy) and compiled must give bit-identical
meshes.  This guards the compilation options of lepp._jit (no reference counting in
non-allocating kernels, integer widening of calls between kernels) and covers the kernels'
Python source, as DESIGN.md section 7 asks.
"""
import hashlib
import json
import os
import subprocess
import sys

import lepp
from lepp import examples

CASES = [
    # (example, options)
    ("square_with_hole", {}),
    ("square_with_hole", {"min_angle": 30}),
    ("square_with_hole", {"min_angle": 28, "variant": "non-ordered", "point": "centroid"}),
    ("interior_edge", {"min_angle": 25, "variant": "all-triangles"}),
    ("l_shape", {"min_angle": 30, "max_area": 0.01}),
    ("plate", {"min_angle": 20, "criterion": "aspect"}),
    ("comb", {"min_angle": 28, "max_vertices": 400}),
]
SOUP = {  # crossing and overlapping segments, a duplicate vertex, a vertex on a segment
    "vertices": [[0, 0], [4, 0], [4, 3], [0, 3], [0, 0], [2, 1.5], [4, 1.5], [1, 3], [3, 0]],
    "segments": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3], [5, 6], [7, 8]],
}


def _digest(m):
    h = hashlib.sha256()
    for a in (m.points, m.triangles, m.segments, m.segment_markers):
        h.update(a.tobytes())
    return h.hexdigest()


def run_all():
    out = []
    for name, opts in CASES:
        d = examples.get(name)
        m = lepp.triangulate(d["vertices"], d.get("segments"), d.get("holes"), **opts)
        out.append(_digest(m))
    m = lepp.triangulate(SOUP["vertices"], SOUP["segments"], min_angle=25)
    out.append(_digest(m))
    return out


def test_compiled_equals_python():
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    code = ("import json, sys; sys.path.insert(0, %r); import test_nojit; "
            "print(json.dumps(test_nojit.run_all()))" % os.path.dirname(__file__))
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    python = json.loads(res.stdout.strip().splitlines()[-1])
    compiled = run_all()
    assert compiled == python
