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
"""
import importlib
import os
import pickle
import sys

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


def current_signatures():
    """{kernel name: [argument types, ...]} of the helper groups' kernels after the
    workload has run in this process."""
    _workload()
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
