"""Compile kernels into numba's on-disk cache in helper processes (issue 11, item 3).

On a cold cache the first mesh spends nearly all its time compiling (docs/benchmarks.md,
cold start).  numba compiles in one thread, so :mod:`lepp._jit`, at the first call from
Python of an engine kernel whose cache is cold, starts one helper process per group in
:data:`lepp._jit.HELPER_GROUPS` (``python -m lepp._warmup GROUP``).  A helper compiles
its kernels, with the argument types recorded in ``_warmup_signatures.pickle``, into the
same cache, printing ``done NAME`` after each; the parent compiles the other kernels
meanwhile and, when it reaches a helper's kernel, waits for that line and loads the
kernel from the cache.  If a helper fails or its types do not match the call (a stale
record), the parent compiles as usual: the record only decides what is done in
parallel, never what runs.

The record holds numba types (pickled, as numba's own cache index does) of the kernels
of the groups, taken from the quick start's workload: ``python -m lepp._warmup --record``
rewrites it, ``--check`` compares it with a fresh run (tests/test_coldstart.py).

``python -m lepp._warmup --background PART...`` is the background compile of
:mod:`lepp._jit` (LEPP_JIT=auto): started detached by the first call on a cold cache, it
takes the lock (or exits at once if another holds it), runs each part's workload
compiled (:data:`WORKLOADS`; the refinement kernels in a helper process as above), and
writes the part's stamp after it; on a failure it writes the ``failed`` stamp, so that
no process starts it again for these sources.
"""
import importlib
import os
import pickle
import sys

from . import _jit
from ._jit import HELPER_GROUPS

RECORD = os.path.join(os.path.dirname(os.path.abspath(__file__)), "_warmup_signatures.pickle")


def _dispatcher(name):
    mod, _, fn = name.rpartition(".")
    return getattr(importlib.import_module(mod), fn)


def _workload():
    """The quick start: CDT and quality mesh at 30 degrees of square_with_hole."""
    import lepp
    import lepp.examples
    d = lepp.examples.get("square_with_hole")
    lepp.triangulate(d["vertices"], d["segments"], d["holes"])
    lepp.triangulate(d["vertices"], d["segments"], d["holes"], min_angle=30)


def _workload_2d():
    """The quick start, then the options that reach other kernels or types: the
    variants, point rules, criteria, area bounds, regions, budgets, trace and crossing
    segments (each mesh small)."""
    import lepp
    import lepp.examples as ex
    _workload()
    sq = ex.get("square_with_hole")
    runs = [(sq, {"min_angle": 28, "variant": "non-ordered", "point": "centroid"}),
            (sq, {"min_angle": 25, "variant": "all-triangles", "trace": True}),
            (sq, {"min_angle": 30, "point": "offcenter", "trace": True}),
            (sq, {"min_angle": 20, "criterion": "aspect"}),
            (sq, {"min_angle": 25, "max_area": 0.05, "max_vertices": 200}),
            (sq, {"size": lambda x, y: 0.2 + 0.0 * x}),
            (ex.get("interior_edge"), {"min_angle": 25}),
            (ex.get("l_shape"), {"min_angle": 30, "max_area": 0.01,
                                 "regions": [[0.25, 0.25, 1.0, 0.005]]})]
    for d, opts in runs:
        lepp.triangulate(d["vertices"], d.get("segments"), d.get("holes"), **opts)
    soup = [[0, 0], [4, 0], [4, 3], [0, 3], [0, 0], [2, 1.5], [4, 1.5], [1, 3], [3, 0]]
    lepp.triangulate(soup, [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3], [5, 6], [7, 8]],
                     min_angle=25)
    lepp.triangulate([[0, 0], [1, 0], [0.3, 0.7], [0.5, 0.2], [0.2, 0.4]])


def _cube():
    V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
    F = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    return V, F


def _workload_surface():
    import lepp
    V, F = _cube()
    lepp.triangulate_surface(V, F, min_angle=25)
    lepp.triangulate_surface(V, F, min_angle=30, max_area=0.05)


def _workload_3d():
    import numpy as np
    import lepp
    rng = np.random.default_rng(0)
    X = rng.random((60, 3))
    lepp.tetrahedralize(X)
    lepp.tetrahedralize(np.vstack([X, X[:3]]))                       # duplicates
    g = np.arange(3, dtype=np.float64)                                # cospherical, coplanar
    lepp.tetrahedralize(np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3))


WORKLOADS = {"2d": _workload_2d, "surface": _workload_surface, "3d": _workload_3d}


def background(parts):
    """The background compile (see the module docstring); returns the exit status."""
    try:
        fd = _jit.try_lock()
    except OSError:
        return 1
    if fd is None:                 # another background compile runs
        return 0
    key = _jit.cache_key()
    try:
        _jit.activate()
        for part in parts:
            if part in WORKLOADS:
                WORKLOADS[part]()
                _jit.write_stamp(part, key)
    except BaseException:
        try:
            _jit.write_stamp("failed", key)
        except OSError:
            pass
        return 1
    finally:
        _jit.unlock(fd)
    return 0


def current_signatures():
    """{kernel name: [argument types, ...]} of the helper groups' kernels after the
    workload has run in this process: once as it runs (small inputs: the fused entries
    of tri/small.py, whose callees do not list the types they were compiled for when
    the entry loads from the cache), once through the general drivers (every kernel
    called from Python)."""
    import lepp                       # (the layer rule: root, not mesh2d itself)
    m2 = sys.modules["lepp.mesh2d"]
    _workload()
    fused = m2._small_path
    m2._small_path = lambda *a, **k: None
    try:
        _workload()
    finally:
        m2._small_path = fused
    out = {}
    for names in HELPER_GROUPS.values():
        for name in names:
            out[name] = list(_dispatcher(name).signatures)
    return out


def load_record():
    try:
        with open(RECORD, "rb") as f:
            return pickle.load(f)
    except Exception:          # missing or unreadable (another numba): nothing in parallel
        return {}


def _say(line):
    try:
        print(line, flush=True)
    except (BrokenPipeError, OSError):   # the parent has gone: the cache is still worth it
        pass


def compile_group(group):
    """Compile the kernels of `group` with their recorded types; one line per kernel."""
    rec = load_record()
    for name in HELPER_GROUPS[group]:
        try:
            disp = _dispatcher(name)
            for sig in rec.get(name, ()):
                disp.compile(tuple(sig))
        except Exception as exc:   # the parent compiles what is missing
            _say(f"failed {name} {type(exc).__name__}")
        _say(f"done {name}")


def main(argv):
    if argv[:1] == ["--background"]:
        return background(argv[1:])
    _jit.activate()
    if argv[:1] == ["--record"]:
        with open(RECORD, "wb") as f:
            pickle.dump(current_signatures(), f, protocol=4)
        return 0
    if argv[:1] == ["--check"]:
        now, rec = current_signatures(), load_record()
        stale = sorted(k for k in now if now[k] != rec.get(k))
        if stale:
            print("stale record (run python -m lepp._warmup --record): " + ", ".join(stale))
            return 1
        return 0
    for group in argv:
        compile_group(group)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
