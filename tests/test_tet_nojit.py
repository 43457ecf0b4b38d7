"""The compiled 3D kernels compute what their Python source says: the same small runs
with numba's JIT switched off (NUMBA_DISABLE_JIT=1, in a subprocess) and compiled give
bit-identical meshes (and the kernels' Python source is exercised)."""
import hashlib
import itertools
import json
import os
import subprocess
import sys

import numpy as np

import lepp


def _cases():
    rng = np.random.default_rng(0)
    g = np.arange(3, dtype=np.float64)
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    sphere = np.array([p for p in itertools.product(range(-3, 4), repeat=3)
                       if sum(x * x for x in p) == 9], np.float64)
    rand = rng.random((80, 3))
    dup = np.vstack([rand[:30], rand[[3, 3, 7]]])
    return [rand, grid, sphere, dup]


def run_all(tiny=False):
    out = []
    for X in _cases():
        m = lepp.tetrahedralize(X, _capacity=(5, 1, 1) if tiny else None)
        h = hashlib.sha256()
        for a in (m.tets, m.neighbors, m.faces):
            h.update(np.ascontiguousarray(a).tobytes())
        h.update(json.dumps(m.report.get("duplicates", {})).encode())
        out.append(h.hexdigest())
    return out


def test_compiled_equals_python():
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    code = ("import json, sys; sys.path.insert(0, %r); import test_tet_nojit as t; "
            "print(json.dumps(t.run_all(tiny=True)))" % os.path.dirname(__file__))
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    python = json.loads(res.stdout.strip().splitlines()[-1])
    assert python == run_all()
