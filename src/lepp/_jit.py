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

When the kernels are compiled is decided here too (section "LEPP_JIT=auto" below).
Environment variables:

``LEPP_JIT``
    ``auto`` (default): the kernels run uncompiled until numba's cache holds them (a
    detached background process fills it), or until a call is too large for that;
    ``compile``: numba dispatchers from import on, compiled in-process on first use
    (the test suite sets it, tests/conftest.py); ``python``: never compiled.
``LEPP_BACKGROUND_COMPILE``
    ``0``: no background compile (small calls on a cold cache run uncompiled; a large
    call, or 10 s of uncompiled calls, compiles in-process).
``LEPP_PARALLEL_COMPILE``
    ``1``/``0``: a helper process compiles the refinement kernels beside an in-process
    compile, always / never (unset: when a core is idle; the background compile
    sets 1).
``LEPP_NO_COMPILE_NOTICE``
    non-empty and not ``0``: no notice on stderr.
``NUMBA_DISABLE_JIT=1``
    numba's switch: the kernels are Python functions, nothing else happens.
"""
import os
import sys
import threading
import time

import numba
from numba.core import types as _types

_OPTIONS = dict(cache=True, fastmath=False, nogil=True, error_model="numpy")  # njit is nopython; no raise on 0-division

MODE_ENV = "LEPP_JIT"   # "auto" (default): see activate / entry; "compile": dispatchers
                        # at import (numba compiles on first use, as before);
                        # "python": never compiled (the kernels run as Python)


def _mode():
    if numba.config.DISABLE_JIT:      # numba.njit returns the Python function anyway
        return "compile"
    v = os.environ.get(MODE_ENV, "").strip().lower()
    return v if v in ("compile", "python") else "auto"


_REGISTRY = {}           # kernel Python function -> (numba options, explicit signatures)
_run = {"mode": _mode(), "active": False}
_run["active"] = _run["mode"] == "compile"


def njit(*args, refcount=True, **kwargs):
    """``numba.njit`` with lepp's fixed options (``inline`` etc. may be added).

    Before :func:`activate` (the default ``LEPP_JIT=auto``) the decorated Python
    function is registered and returned as it is; afterwards (and always with
    ``LEPP_JIT=compile``) a numba dispatcher is returned."""
    opts = dict(_OPTIONS)
    opts.update(kwargs)
    # always explicit: a callee without the flag would inherit its caller's
    opts["_nrt"] = bool(refcount)
    if len(args) == 1 and callable(args[0]):
        return _kernel(args[0], opts, None)
    if args and not callable(args[0]):   # explicit signatures: compiled eagerly
        sigs = args[0] if isinstance(args[0], (list, tuple)) else [args[0]]
        return lambda f: _kernel(f, opts, list(sigs))
    return lambda f: _kernel(f, opts, None)


def _dispatcher(f, opts, sigs):
    """The numba dispatcher of `f` (not compiled yet: see _compile_eager)."""
    disp = numba.njit(**opts)(f)
    if not isinstance(disp, numba.core.dispatcher.Dispatcher):
        return disp                     # NUMBA_DISABLE_JIT: the Python function
    return _one_compilation(disp)


def _compile_eager(disp, sigs):
    """Explicit signatures: compile (or load) them now, and nothing else later."""
    if not isinstance(disp, numba.core.dispatcher.Dispatcher):
        return
    if not _state["noticed"]:
        _notice_if_cold(disp)
    for sig in sigs:
        disp.compile(sig)
    disp.disable_compile()


def _kernel(f, opts, sigs):
    if "probe" not in _run or (f.__module__.startswith("lepp.predicates")
                               and not _run["probe"].__module__.startswith("lepp.predicates")):
        _run["probe"] = f    # a kernel whose cache directory holds the stamps
    _CODES.add(f.__code__)
    with _lock:
        if not _run["active"]:
            _REGISTRY[f] = (opts, sigs)
            return f
    disp = _dispatcher(f, opts, sigs)
    if sigs:
        _compile_eager(disp, sigs)
    return disp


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
               "lepp.tri.refine.scan_bad", "lepp.tri.refine.quality_summary",
               "lepp.tri.thin.scratch", "lepp.tri.thin.thin", "lepp.tri.thin.compact_vertices",
               # the fused small-input quality mesh (tri/small.py: its CDT and
               # refinement), which calls the above: last, so that it loads them from
               # the cache the helper has just filled
               "lepp.tri.small.small_quality"],
}
_state = {"noticed": False, "decided": False, "procs": [], "started": 0}
_lock = threading.RLock()   # first calls from several threads: one notice, one helper;
                            # activation


def _env_on(var, default="0"):
    return os.environ.get(var, default) not in ("", "0")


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
    sys.stderr.write(f"lepp: compiling kernels for first use (about {cold_seconds()} s, "
                     f"once; cached in {_where(disp._cache.cache_path)}; {NOTICE_ENV}=1 "
                     "silences this)\n")
    sys.stderr.flush()


def _where(path=None):
    where = numba.config.CACHE_DIR or path or stamp_dir()
    if os.path.basename(where) == "__pycache__":   # in-tree: beside each module
        where = os.path.dirname(os.path.dirname(where))
    return where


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


# ---------------------------------------------------------------------------
# LEPP_JIT=auto: uncompiled kernels while the cache is cold
# ---------------------------------------------------------------------------
# The kernels are plain Python that numba compiles; uncompiled they compute the same
# meshes (tests/test_nojit.py, tests/test_jit.py), some 50 to 200 times slower, which on
# a small input is milliseconds against the 30 s of CPU the first compilation costs.  So
# `njit` only registers each kernel (module globals hold the Python functions) until
# `activate` makes the numba dispatchers and rebinds every module global that holds a
# registered function (the `from x import f` copies too) to its dispatcher; a dispatcher
# compiled later resolves its callees through those globals, which then hold
# dispatchers.  Each public entry point is wrapped by `entry(part)`, whose first call
# decides, with the work the call asks for:
#  - the cache is warm for that part (a stamp, below): activate; every kernel then loads
#    from numba's cache on its first call;
#  - cold and small work: stay uncompiled and start, once, a detached background process
#    (`python -m lepp._warmup --background PART...`) that compiles the part's kernels into
#    the cache, and writes the stamp when done; later calls (this process's, once the
#    stamp is there, or the next process's) activate;
#  - cold and large work (or this process has run `PROCESS_BUDGET` s uncompiled with no
#    background compile coming): wait for a background compile if one runs, then
#    activate and compile what is missing in-process (the notice above).
# The stamp of a part, `lepp-<part>.stamp` in numba's cache directory of lepp's kernels,
# holds `cache_key()`: a hash of lepp's source files (all of them: numba keeps a kernel's
# cache only while its file is unchanged), the Python, numba, llvmlite and numpy
# versions and the host CPU; a stale stamp is a cold cache ("the first run after an
# upgrade").  A cache filled without a stamp (LEPP_JIT=compile, a large call) counts as
# warm when numba's index of the part's first kernel is valid and no background compile
# runs.  One background compile at a time: it holds an exclusive lock on
# `lepp-compile.lock` there.

BACKGROUND_ENV = "LEPP_BACKGROUND_COMPILE"   # "0": never a background compile
PARTS = {"2d": ("2d",), "surface": ("2d", "surface"), "3d": ("3d",),
         "refine": ("2d",)}     # lepp.refine: compiled always (its kernels are not in a
                                # background workload; a stamp-warm 2-D cache activates)
# largest work run uncompiled on a cold cache, in output vertices (2-D, surface) or
# points (3-D): uncompiled, 0.2 ms per refined 2-D vertex, 0.1 ms per Delaunay vertex
# and 1.2 ms per 3-D point (docs/benchmarks.md, cold start), so about 4 s at the limit
SMALL_WORK = {"2d": 20000, "surface": 10000, "3d": 3000}
CALL_BUDGET = 3.0       # s: an uncompiled call still running at a checkpoint goes compiled
PROCESS_BUDGET = 10.0   # s of uncompiled calls, with no background compile coming
SPAWN_GRACE = 15.0      # s: a background compile just started may not hold its lock yet
_auto = {"key": None, "dir": None, "warm": set(), "checked": None, "asked": set(),
         "spawned": None, "seconds": 0.0, "noticed_bg": False, "proc": None}
_tl = threading.local()   # depth and start time of the entry call running uncompiled
_CODES = set()            # code objects of the registered kernels


def activate():
    """Make every kernel a numba dispatcher and rebind every module global that holds
    a kernel's Python function to it (a no-op once done; with NUMBA_DISABLE_JIT the
    functions stay Python).  Kernels then compile, or load from numba's cache, on their
    first call; explicit-signature kernels (the predicates) at once."""
    with _lock:
        if _run["active"]:
            return
        _run["active"] = True
        made = {f: _dispatcher(f, opts, sigs) for f, (opts, sigs) in _REGISTRY.items()}
        _rebind(made)
        for f, (opts, sigs) in _REGISTRY.items():
            if sigs:
                _compile_eager(made[f], sigs)


def _rebind(made):
    fn_type = type(_rebind)
    for mod in list(sys.modules.values()):
        try:
            d = vars(mod)
            for k, v in list(d.items()):
                if type(v) is fn_type and v in made:
                    d[k] = made[v]
        except Exception:     # an odd module object: nothing of lepp's in it
            continue


def entry(part):
    """Decorator of a public entry point (`part` one of PARTS): the first call decides
    whether the kernels run compiled (see above).  Nested entry calls follow the outer
    call's decision."""
    import functools

    def deco(fn):
        @functools.wraps(fn)
        def call(*args, **kwargs):
            if _run["active"] or getattr(_tl, "depth", 0) or _run["mode"] == "compile":
                return fn(*args, **kwargs)
            return _uncompiled_or_not(part, fn, args, kwargs)
        return call
    return deco


def _uncompiled_or_not(part, fn, args, kwargs):
    import numpy as np
    if _run["mode"] == "auto":
        ready(part, _work(part, args, kwargs))
        if _run["active"]:
            return fn(*args, **kwargs)
    t0 = time.perf_counter()
    _tl.depth, _tl.t0 = 1, t0
    try:
        # compiled kernels (error_model="numpy") give inf or nan silently
        with np.errstate(all="ignore"):
            return fn(*args, **kwargs)
    except Exception as exc:
        if _run["mode"] != "auto" or not _raised_in_kernel(exc):
            raise
    finally:
        _tl.depth = 0
        _auto["seconds"] += time.perf_counter() - t0
    # an uncompiled kernel raised where compiled code does not (Python's unbounded ints,
    # a Python float divided by zero): the compiled kernels decide
    _go_compiled()
    return fn(*args, **kwargs)


def _raised_in_kernel(exc):
    tb = exc.__traceback__
    while tb is not None:
        if tb.tb_frame.f_code in _CODES:
            return True
        tb = tb.tb_next
    return False


def checkpoint():
    """Called by long driver loops between two kernel calls (refine2d, at each pause):
    an entry call that has run CALL_BUDGET s uncompiled goes on compiled (the kernels'
    state is in arrays, the same for both)."""
    if _run["active"] or not getattr(_tl, "depth", 0) or _run["mode"] != "auto":
        return
    if time.perf_counter() - _tl.t0 > CALL_BUDGET:
        _go_compiled()


def ready(part="2d", work=0):
    """Activate the kernels if the cache is warm for `part`, or if `work` is too large to
    run uncompiled; else start the background compile (once).  LEPP_JIT=auto only."""
    if _run["active"] or _run["mode"] != "auto":
        return
    with _lock:
        if _run["active"]:
            return
        need = PARTS.get(part, (part,))
        try:
            warm = _warm(need)
        except Exception:     # no cache directory numba can use: as LEPP_JIT=compile
            warm = True
        if warm:
            activate()
        elif work > SMALL_WORK.get(part, 0) or (_auto["seconds"] > PROCESS_BUDGET
                                               and not _background_coming()):
            _go_compiled()
        else:
            _start_background(need)


def _work(part, args, kwargs):
    """The size of a call, in output vertices (2-D, surface) or points (3-D): a rough
    estimate from the input size and the options (a checkpoint catches what it misses)."""
    try:
        import numpy as np
        x = args[0] if args else kwargs.get("vertices", kwargs.get("points"))
        if x is None and kwargs.get("plc") is not None:
            x = kwargs["plc"].points
        if part == "refine":
            return 1 << 62
        X = np.asarray(x, dtype=np.float64)
        n = len(X)
        if part == "3d":
            # the quality improvement's kernels are far slower uncompiled than the
            # Delaunay kernels, and its output size is not known in advance
            if any(kwargs.get(k) is not None for k in ("min_quality", "min_dihedral",
                                                       "max_radius_edge", "max_volume",
                                                       "size")):
                return 1 << 62
            return n
        refine = any(kwargs.get(k) is not None
                     for k in ("min_angle", "max_area", "size", "max_aspect"))
        est = n * (12 if refine or kwargs.get("regions") is not None else 1)
        a = kwargs.get("max_area")
        if a is not None and float(a) > 0 and n:
            ext = np.ptp(X, axis=0)
            area = float(np.prod(ext)) if part == "2d" else 2.0 * float(
                ext[0] * ext[1] + ext[1] * ext[2] + ext[0] * ext[2])
            est += area / float(a)
        cap = kwargs.get("max_vertices")
        return min(est, int(cap) + n) if cap is not None else est
    except Exception:        # odd input: the entry point will say what is wrong
        return 0


def cache_key():
    """The hash that a stamp must hold: lepp's sources, the versions, the host CPU."""
    if _auto["key"] is None:
        import hashlib
        import llvmlite
        import llvmlite.binding as llvm
        import numpy as np
        h = hashlib.sha256(repr((sys.version, numba.__version__, llvmlite.__version__,
                                 np.__version__, llvm.get_host_cpu_name(),
                                 llvm.get_host_cpu_features().flatten())).encode())
        root = os.path.dirname(os.path.abspath(__file__))
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
            for name in sorted(filenames):
                if name.endswith(".py"):
                    path = os.path.join(dirpath, name)
                    h.update(os.path.relpath(path, root).encode() + b"\0")
                    with open(path, "rb") as f:
                        h.update(f.read())
        _auto["key"] = h.hexdigest()
    return _auto["key"]


def stamp_dir():
    """numba's cache directory of lepp's first kernel module (beside it, in-tree, or
    under NUMBA_CACHE_DIR or numba's user-wide directory)."""
    if _auto["dir"] is None:
        from numba.core.caching import FunctionCache
        _auto["dir"] = FunctionCache(_run["probe"]).cache_path
    return _auto["dir"]


def stamp_path(part):
    return os.path.join(stamp_dir(), f"lepp-{part}.stamp")


def write_stamp(part, text):
    path = stamp_path(part)
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _read_stamp(part):
    try:
        with open(stamp_path(part)) as f:
            return f.read()
    except OSError:
        return None


def _warm(need):
    """Whether the cache is warm for every part in `need`: its stamp is current, or (a
    cache filled by compiling in-process: LEPP_JIT=compile, a large call) no background
    compile runs and numba's index of the part's first kernel (PROBES) is valid."""
    warm = _auto["warm"]
    if all(p in warm for p in need):
        return True
    now = time.monotonic()
    if _auto["checked"] is not None and now - _auto["checked"] < 0.5:
        return False                  # looked less than half a second ago
    _auto["checked"] = now
    key = cache_key()
    running = None
    for p in need:
        if p in warm:
            continue
        if _read_stamp(p) == key:
            warm.add(p)
            continue
        if running is None:
            running = _background_running()
        if not running and _probe_cached(p):
            warm.add(p)
    return all(p in warm for p in need)


# the first kernel each part calls from Python (always called): its index decides
PROBES = {"2d": "lepp.tri.delaunay.insert_vertices", "3d": "lepp.tet.delaunay.insert_points",
          "surface": "lepp.plc.intersect.candidate_pairs"}


def _probe_cached(part):
    name = PROBES.get(part)
    f = next((f for f in _REGISTRY if f"{f.__module__}.{f.__qualname__}" == name), None)
    if f is None:
        return False
    from numba.core.caching import FunctionCache
    try:
        return bool(FunctionCache(f)._cache_file._load_index())
    except Exception:          # unreadable: numba would compile
        return False


def lock_path():
    return os.path.join(stamp_dir(), "lepp-compile.lock")


def try_lock(path=None, block=False):
    """An exclusive lock on `path` (default lock_path()): the open descriptor, or None
    when another process holds it (block=False)."""
    fd = os.open(path or lock_path(), os.O_RDWR | os.O_CREAT, 0o644)
    try:
        if os.name == "nt":
            import msvcrt
            msvcrt.locking(fd, msvcrt.LK_LOCK if block else msvcrt.LK_NBLCK, 1)
        else:
            import fcntl
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if block else fcntl.LOCK_NB))
    except OSError:
        os.close(fd)
        return None
    return fd


def unlock(fd):
    if os.name == "nt":
        import msvcrt
        try:
            os.lseek(fd, 0, 0)
            msvcrt.locking(fd, msvcrt.LK_UNLCK, 1)
        except OSError:
            pass
    os.close(fd)          # flock: closing the descriptor releases the lock


def _background_running():
    try:
        fd = try_lock()
    except OSError:           # no lock file possible: no background compile either
        return False
    if fd is None:
        return True
    unlock(fd)
    return False


def _background_coming():
    """A background compile holds the lock, or this process started one moments ago
    (that has not taken the lock yet, nor finished)."""
    if _background_running():
        return True
    sp = _auto["spawned"]
    if sp is None or time.monotonic() - sp > SPAWN_GRACE:
        return False
    key = cache_key()
    return _read_stamp("failed") != key and any(_read_stamp(p) != key for p in _auto["asked"])


def _start_background(need):
    missing = [p for p in need if p not in _auto["warm"]]
    if all(p in _auto["asked"] for p in missing) or not _env_on(BACKGROUND_ENV, "1") \
            or getattr(sys, "frozen", False) or not sys.executable:
        return
    try:
        if _read_stamp("failed") == cache_key() or _background_running():
            return            # it failed for these sources; or one runs: asked again later
        _spawn(missing)
    except OSError:
        return
    _auto["asked"].update(missing)
    _auto["spawned"] = time.monotonic()
    _notice_background()


def _spawn(parts):
    import subprocess
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = dict(os.environ, **{MODE_ENV: "auto", NOTICE_ENV: "1", BACKGROUND_ENV: "0"})
    env.setdefault(PARALLEL_ENV, "1")       # the caller is done: both cores are free
    env["PYTHONPATH"] = os.pathsep.join([src] + [p for p in [env.get("PYTHONPATH")] if p])
    if numba.config.CACHE_DIR:
        env["NUMBA_CACHE_DIR"] = numba.config.CACHE_DIR
    cmd = [sys.executable, "-m", "lepp._warmup", "--background", *parts]
    null = subprocess.DEVNULL
    if os.name == "posix":
        # a shell that starts the compile in the background and exits at once: the
        # compile is then nobody's child (no zombie, survives this process), in its own
        # session (no terminal, no hang-up signal), with no terminal output
        subprocess.run(["/bin/sh", "-c", '"$@" </dev/null >/dev/null 2>&1 &', "lepp"] + cmd,
                       env=env, stdin=null, stdout=null, stderr=null, start_new_session=True,
                       close_fds=True, check=False)
    else:
        flags = (getattr(subprocess, "DETACHED_PROCESS", 0)
                 | getattr(subprocess, "CREATE_NEW_PROCESS_GROUP", 0)
                 | getattr(subprocess, "CREATE_NO_WINDOW", 0))
        _auto["proc"] = subprocess.Popen(cmd, env=env, stdin=null, stdout=null, stderr=null,
                                         creationflags=flags, close_fds=True)


def _notice_background():
    if _auto["noticed_bg"] or _env_on(NOTICE_ENV):
        return
    _auto["noticed_bg"] = True
    sys.stderr.write(f"lepp: compiling kernels for first use in the background (about "
                     f"{cold_seconds()} s, once; small inputs run uncompiled meanwhile; "
                     f"cached in {_where()}; {NOTICE_ENV}=1 silences this)\n")
    sys.stderr.flush()


def _go_compiled():
    """Activate; first wait for a background compile that is running (it is ahead)."""
    with _lock:
        if _run["active"]:
            return
        if _background_coming():
            if not _env_on(NOTICE_ENV):
                sys.stderr.write("lepp: waiting for the background compile of the kernels "
                                 f"(cached in {_where()})\n")
                sys.stderr.flush()
            while not _background_running() and _background_coming():
                time.sleep(0.05)    # just started: not holding its lock yet
            try:
                fd = try_lock(block=True)
                if fd is not None:
                    unlock(fd)
            except OSError:
                pass
        activate()
