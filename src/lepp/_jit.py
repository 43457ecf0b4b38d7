"""The one compilation decorator of lepp.

Every kernel goes through :func:`njit`: nopython mode, cached on disk, and
fastmath *off* -- the exact predicates rely on IEEE-754 round-to-nearest
arithmetic that is neither reassociated nor contracted into fused
multiply-adds.

``refcount=False`` compiles a function without numba's reference counting
(numba's ``_nrt=False`` flag).  numba otherwise increments and decrements,
atomically, the reference count of every array argument on each call; in the
refinement kernels, whose small helpers take up to twenty arrays and run
millions of times, those atomic operations took about 65% of the run time
(measured with ``perf``).  A function compiled this way must neither allocate
an array nor return one (numba refuses the first at compile time; the second
would hand out an array nobody owns), so it is used only for functions that
read and write the arrays they are given and return scalars.  The flag is
always set explicitly, as numba compiles a callee that leaves it unset with
its caller's setting (an allocating callee of such a function would fail).
"""
import os
import sys
import threading

import numba
from numba.core import types as _types

_OPTIONS = dict(cache=True, fastmath=False, nogil=True, error_model="numpy")  # njit is nopython; no raise on 0-division


def njit(*args, refcount=True, **kwargs):
    """``numba.njit`` with lepp's fixed options (``inline`` etc. may be added)."""
    opts = dict(_OPTIONS)
    opts.update(kwargs)
    # always explicit: a callee without the flag would inherit its caller's
    opts["_nrt"] = bool(refcount)
    if len(args) == 1 and callable(args[0]):
        return _one_compilation(numba.njit(**opts)(args[0]))
    if args and not callable(args[0]):   # explicit signatures: compiled eagerly here
        sigs = args[0] if isinstance(args[0], (list, tuple)) else [args[0]]

        def eager(f):
            disp = numba.njit(**opts)(f)
            if not isinstance(disp, numba.core.dispatcher.Dispatcher):
                return disp             # NUMBA_DISABLE_JIT: the Python function
            if not _state["noticed"]:
                _notice_if_cold(disp)
            for sig in sigs:
                disp.compile(sig)
            disp.disable_compile()
            return _one_compilation(disp)
        return eager
    return lambda f: _one_compilation(numba.njit(**opts)(f))


def _widen(ty):
    ty = _types.unliteral(ty)
    if isinstance(ty, _types.Integer) and ty.signed:
        return _types.int64
    return ty


def _one_compilation(disp):
    """Compile `disp` once for every jitted caller: numba specialises a callee on each
    literal constant and on each integer width it is called with (a kernel reached with
    an int32 index read from an array and an int64 from a loop compiles twice, with its
    whole call tree).  Calls from compiled code are typed with literals dropped and
    signed integers widened to int64 (value-preserving; the call site converts), which
    took a fifth off the cold start.  Calls from Python are not affected."""
    _watch_first_call(disp)
    orig = getattr(disp, "get_call_template", None)
    if orig is None:  # a numba without the hook: plain behaviour
        return disp

    def get_call_template(args, kws):
        return orig(tuple(_widen(a) for a in args), {k: _widen(v) for k, v in kws.items()})

    disp.get_call_template = get_call_template
    return disp


# ---------------------------------------------------------------------------
# A cold cache: the notice, and helper processes that compile in parallel
# ---------------------------------------------------------------------------
# numba compiles a kernel on its first call in a process, or loads it from the on-disk
# cache; the cache of a kernel is valid while its index file (<kernel>.nbi) records the
# current hash of the kernel's source file (numba 0.68).  The first call from Python of
# each kernel goes through the dispatcher's `_compile_for_args`, whether it will compile
# or load (calls from compiled code never pass there).  There:
#  - until the notice has been shown, the index of that kernel is read (a few hundred
#    bytes; explicit-signature kernels are looked at before their eager compilation);
#    if it holds nothing valid, one line goes to stderr, once per process;
#  - at the first engine (lepp.tri) kernel called, if its cache is cold and a core is
#    idle (helpers_wanted), one helper process per group of HELPER_GROUPS starts
#    (lepp/_warmup.py) and compiles that
#    group's kernels into the same cache while this process compiles the others; a
#    helper's kernel, when called here, first waits for the helper to report it done,
#    then loads from the cache (or compiles, if the helper failed).

NOTICE_ENV = "LEPP_NO_COMPILE_NOTICE"   # non-empty and not "0": no notice
PARALLEL_ENV = "LEPP_PARALLEL_COMPILE"   # "0": never a helper, "1": always; unset: when
                                         # the load average leaves a core idle
COLD_CPU_SECONDS = 30   # CPU time of the quick start's cold first mesh in one process,
                        # measured 28 to 35 s (docs/benchmarks.md, cold start)
# kernels compiled by a helper: the refinement kernels, which the quick start reaches
# after the CDT (a second helper for segment_crossings made the parent wait for it on
# the busy test machine; docs/benchmarks.md)
HELPER_GROUPS = {
    "refine": ["lepp.tri.refine.find_apexes", "lepp.tri.refine.fill_queue",
               "lepp.tri.refine.refine_kernel", "lepp.tri.delaunay.legalize_all",
               "lepp.tri.refine.scan_bad", "lepp.tri.refine.quality_summary"],
}
_state = {"noticed": False, "decided": False, "procs": [], "started": 0}
_lock = threading.Lock()   # first calls from several threads: one notice, one helper


def _env_on(var):
    return os.environ.get(var, "0") not in ("", "0")


def name_of(disp):
    return disp.py_func.__module__ + "." + disp.py_func.__qualname__


def cache_is_cold(disp):
    """True when `disp` has no valid entry in numba's on-disk cache (nothing cached, or
    its source changed since: numba then recompiles).  False when caching is off."""
    cache = getattr(disp, "_cache", None)
    index = getattr(cache, "_cache_file", None)
    if index is None:          # caching disabled (NullCache): there is nothing to warm
        return False
    try:
        return not index._load_index()
    except Exception:          # an unreadable index: numba will recompile
        return True


def cold_seconds():
    """The wall time the cold first mesh may take here: its CPU time, stretched by the
    load of the machine (runnable processes per core, from the load average)."""
    try:
        stretch = max(1.0, (os.getloadavg()[0] + 1.0) / (os.cpu_count() or 1))
    except (OSError, AttributeError):   # no load average on this system
        stretch = 1.0
    return int(5 * round(COLD_CPU_SECONDS * stretch / 5)) or 5


def _notice_if_cold(disp):
    if _state["noticed"] or not cache_is_cold(disp):
        return
    _state["noticed"] = True
    if _env_on(NOTICE_ENV):
        return
    where = numba.config.CACHE_DIR or getattr(disp._cache, "_cache_path", "numba's cache")
    if os.path.basename(where) == "__pycache__":   # in-tree: beside each module
        where = os.path.dirname(os.path.dirname(where))
    sys.stderr.write(f"lepp: compiling kernels for first use (about {cold_seconds()} s, "
                     f"once; cached in {where}; {NOTICE_ENV}=1 silences this)\n")
    sys.stderr.flush()


def helpers_wanted():
    """Whether a helper process should compile in parallel: LEPP_PARALLEL_COMPILE "1"
    yes, "0" no; unset, only if a core is idle (1-minute load average at most the number
    of cores less 1.5): on this project's busy 2-core machine a helper competing for the
    same cores made the first mesh slower, not faster (docs/benchmarks.md)."""
    v = os.environ.get(PARALLEL_ENV, "").strip()
    if v in ("0", "1"):
        return v == "1"
    try:
        return os.getloadavg()[0] <= (os.cpu_count() or 1) - 1.5
    except (OSError, AttributeError):
        return False


def _start_helpers():
    import subprocess                 # only on a cold cache
    if not helpers_wanted() or getattr(sys, "frozen", False) or not sys.executable:
        return
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = dict(os.environ, **{NOTICE_ENV: "1", PARALLEL_ENV: "0"})
    env["PYTHONPATH"] = os.pathsep.join([src] + [p for p in [env.get("PYTHONPATH")] if p])
    if numba.config.CACHE_DIR:
        env["NUMBA_CACHE_DIR"] = numba.config.CACHE_DIR
    for group, names in HELPER_GROUPS.items():
        try:
            proc = subprocess.Popen([sys.executable, "-m", "lepp._warmup", group], env=env,
                                    stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                    stderr=subprocess.DEVNULL, text=True)
        except OSError:
            continue
        _state["procs"].append((proc, set(names), set()))
        _state["started"] += 1


def _wait_for(name):
    """Wait until no helper still owes `name` (its "done" line, or its exit)."""
    for proc, names, done in _state["procs"]:
        while name in names and name not in done:
            line = proc.stdout.readline()
            if not line:               # exited: whatever is missing compiles here
                proc.wait()
                done.update(names)
                break
            if line.startswith("done "):
                done.add(line.split()[1])
    if all(proc.poll() is not None for proc, _, _ in _state["procs"]):
        for proc, _, _ in _state["procs"]:
            proc.stdout.close()
        _state["procs"] = []


def _watch_first_call(disp):
    """The cold-cache hooks on the first call of `disp` from Python (see above)."""
    orig = getattr(disp, "_compile_for_args", None)
    if orig is None:
        return
    name = name_of(disp)
    engine = name.startswith("lepp.tri.")

    def _compile_for_args(*args, **kws):
        with _lock:
            if not _state["noticed"]:
                _notice_if_cold(disp)
            if engine and not _state["decided"]:
                _state["decided"] = True
                if cache_is_cold(disp):
                    _start_helpers()
            if _state["procs"]:
                _wait_for(name)
        return orig(*args, **kws)

    disp._compile_for_args = _compile_for_args
