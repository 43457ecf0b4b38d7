"""Small helpers shared by the benchmark scripts.

* :func:`median_time` / :func:`interleaved` -- wall-clock medians of warm runs;
* :func:`peak_rss_of` -- peak resident memory of one call, measured in a fresh
  subprocess so that nothing from this process (arrays, JIT state, allocator
  caches) is counted;
* :func:`cold_start` -- ``import`` + first call in fresh subprocesses, first
  with an empty numba cache directory, then with that directory populated.

The statistics (medians of timings, geometric means of ratios, the smallest angle) are
:mod:`lepp.report.stats`, shared with the paper report, re-exported here as
:func:`median`, :func:`geometric_mean` and :func:`min_angle`.

:func:`load_lepp` returns the error instead of raising it when ``lepp.triangulate`` is
missing, and the callers print it in the lepp rows.  (Importing the shared statistics
needs the lepp package to import.)
"""
from __future__ import annotations

import gc
import importlib.util
import json
import os
import platform
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

BENCH_DIR = Path(__file__).resolve().parent
REPO = BENCH_DIR.parent
SRC = REPO / "src"
RESULTS_DIR = BENCH_DIR / "results"

# Use the working tree's lepp when no lepp is installed (pip install -e . makes
# the two the same thing anyway).
_USE_SRC = importlib.util.find_spec("lepp") is None
if _USE_SRC and str(SRC) not in sys.path:
    sys.path.insert(0, str(SRC))

from lepp.report.stats import geometric_mean, median, min_angle  # noqa: E402,F401  (shared)


# ---------------------------------------------------------------------------
# lepp, if it is there
# ---------------------------------------------------------------------------

def load_lepp():
    """``(lepp.triangulate, None)``, or ``(None, "ImportError: ...")`` while lepp
    (or its ``triangulate``) does not exist yet."""
    try:
        import lepp
        return lepp.triangulate, None
    except (ImportError, AttributeError) as exc:
        return None, f"{type(exc).__name__}: {exc}"


def describe_error(exc):
    return f"{type(exc).__name__}: {exc}"


# ---------------------------------------------------------------------------
# timing
# ---------------------------------------------------------------------------

def _time_once(fn, number):
    gc.collect()
    t0 = time.perf_counter()
    for _ in range(number):
        result = fn()
    return (time.perf_counter() - t0) / number, result


def autorange(fn, min_time=0.05, max_number=10_000):
    """The number of consecutive calls of ``fn`` that take at least
    ``min_time`` seconds (1 for anything slow), for timing tiny inputs."""
    number = 1
    while True:
        t, _ = _time_once(fn, number)
        if t * number >= min_time or number >= max_number:
            return number
        number = min(max_number, max(number * 2, int(number * min_time / max(t * number, 1e-9))))


def median_time(fn, repeats=5, warmup=1, number=1):
    """Run ``fn()`` ``warmup`` times untimed, then ``repeats`` timed times.

    Each sample is the mean over ``number`` back-to-back calls (use
    :func:`autorange` for sub-millisecond calls).  Returns
    ``(median seconds, list of all samples)``.
    """
    for _ in range(warmup):
        fn()
    times = [_time_once(fn, number)[0] for _ in range(repeats)]
    return median(times), times


def interleaved(fns, repeats=5, warmup=1, number=None):
    """Time several contenders in alternation: round r runs each of
    ``fns`` (a dict name -> zero-argument callable) once, in forward order on
    even rounds and in reverse order on odd ones, so slow drifts of the
    machine hit everybody alike.

    ``number`` is a dict name -> calls per sample (default 1 each).  Returns
    ``{name: {"median": s, "times": [...], "number": k, "result": last result}}``;
    a contender that raises is dropped and reported as ``{"error": "..."}``.
    """
    number = number or {}
    out = {name: {"times": [], "number": number.get(name, 1)} for name in fns}
    live = dict(fns)

    def run(name, timed):
        try:
            t, result = _time_once(live[name], out[name]["number"] if timed else 1)
        except Exception as exc:   # a contender's failure must not stop the others
            out[name] = {"error": describe_error(exc)}
            del live[name]
            return
        out[name]["result"] = result
        if timed:
            out[name]["times"].append(t)

    for _ in range(warmup):
        for name in list(live):
            run(name, timed=False)
    for r in range(repeats):
        order = list(live) if r % 2 == 0 else list(reversed(list(live)))
        for name in order:
            if name in live:
                run(name, timed=True)
    for name, rec in out.items():
        if "error" not in rec:
            rec["median"] = median(rec["times"])
    return out


# ---------------------------------------------------------------------------
# subprocesses
# ---------------------------------------------------------------------------

def subprocess_env(extra=None):
    """Environment for a child Python that imports the same lepp as we do
    and can import the benchmark modules."""
    env = dict(os.environ)
    paths = [str(BENCH_DIR)]
    if _USE_SRC:
        paths.insert(0, str(SRC))
    if env.get("PYTHONPATH"):
        paths.append(env["PYTHONPATH"])
    env["PYTHONPATH"] = os.pathsep.join(paths)
    if extra:
        env.update(extra)
    return env


_MARK = "@@BENCH-RESULT@@"


def _run_child(code, args=(), env=None, timeout=1800):
    """Run ``python -c code args...``; the child prints one line
    ``_MARK + json``.  Returns that dict, or ``{"ok": False, "error": ...}``."""
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(
            [sys.executable, "-c", code, *args], env=env or subprocess_env(),
            capture_output=True, text=True, timeout=timeout, cwd=str(REPO))
    except subprocess.TimeoutExpired:
        return {"ok": False, "error": f"timed out after {timeout} s"}
    wall = time.perf_counter() - t0
    for line in reversed(proc.stdout.splitlines()):
        if line.startswith(_MARK):
            out = json.loads(line[len(_MARK):])
            out["process_wall_s"] = wall
            return out
    tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
    return {"ok": False, "error": f"child exited with code {proc.returncode}: {tail}"}


_PEAK_CHILD = textwrap.dedent(r"""
    import gc, importlib, json, resource, sys, time

    MARK = %r
    KIB = 1 if sys.platform.startswith("linux") else 1 / 1024  # ru_maxrss unit

    def status(field):
        # this process's own memory counters (Linux); None elsewhere
        try:
            with open("/proc/self/status") as f:
                for line in f:
                    if line.startswith(field + ":"):
                        return int(line.split()[1])  # kB
        except OSError:
            return None

    def ru_maxrss():
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * KIB

    def reset_hwm():
        try:
            with open("/proc/self/clear_refs", "w") as f:
                f.write("5")
            return True
        except OSError:
            return False

    spec = json.loads(sys.argv[1])
    try:
        mod = importlib.import_module(spec["module"])
        setup, call = getattr(mod, spec["setup"]), getattr(mod, spec["call"])
        small = setup(*spec.get("warmup_args", []))
        call(small)                      # imports, JIT compilation or cache load
        del small
        data = setup(*spec.get("args", []))
        gc.collect()
        base_ru = ru_maxrss()
        hwm_before, rss_before = status("VmHWM"), status("VmRSS")
        did_reset = reset_hwm()
        t0 = time.perf_counter()
        result = call(data)
        elapsed = time.perf_counter() - t0
        peak_ru = ru_maxrss()
        hwm_after = status("VmHWM")
        out = dict(ok=True, seconds=elapsed, ru_maxrss_baseline_kib=base_ru,
                   ru_maxrss_peak_kib=peak_ru, vm_hwm_before_kib=hwm_before,
                   vm_rss_before_kib=rss_before, vm_hwm_after_kib=hwm_after,
                   hwm_reset=did_reset)
    except BaseException as exc:
        out = dict(ok=False, error="%%s: %%s" %% (type(exc).__name__, exc))
    print(MARK + json.dumps(out), flush=True)
""") % _MARK


def peak_rss_of(spec, timeout=1800):
    """Peak resident memory of one call, in a fresh subprocess.

    ``spec`` is a dict naming plain functions of an importable module (the
    benchmark scripts' directory is on the child's path)::

        {"module": "bench_delaunay", "setup": "make_points", "args": [1000000, 0],
         "warmup_args": [1000, 0], "call": "run_triangle"}

    The child imports the module, builds a small input with
    ``setup(*warmup_args)`` and calls ``call`` on it (so imports and JIT
    compilation are done), builds the real input with ``setup(*args)``, takes
    the baseline, then runs ``call`` on it once and takes the peak.

    Returns a dict with (MiB):

    ``peak_mib``
        peak RSS of the whole child (interpreter, libraries, input, call).
    ``baseline_mib``
        high-water mark before the measured call (after imports, warm-up and
        input construction).
    ``delta_mib``
        memory the call needed on top of what was resident before it.  On
        Linux the high-water mark is reset just before the call
        (``/proc/self/clear_refs``), so this is exact: peak during the call
        minus RSS before it.  Elsewhere it is ``peak - baseline`` of
        ``ru_maxrss``, which is only a lower bound (zero when the call stays
        under an earlier peak).
    ``method``
        which of the two was used; also ``seconds`` (of the measured call) and
        the raw counters.

    Linux note: a child's ``ru_maxrss`` starts at the *parent's* high-water
    mark (it is carried over across fork + exec), so a benchmark parent that
    holds a million points would inflate it; the per-process ``VmHWM`` of
    ``/proc/self/status`` is used instead whenever it exists.
    """
    out = _run_child(_PEAK_CHILD, [json.dumps(spec)], timeout=timeout)
    if not out.get("ok"):
        return out
    mib = 1 / 1024
    if out["vm_hwm_after_kib"] is not None:
        peak = max(out["vm_hwm_before_kib"], out["vm_hwm_after_kib"])
        out["peak_mib"] = peak * mib
        out["baseline_mib"] = out["vm_hwm_before_kib"] * mib
        if out["hwm_reset"]:
            out["delta_mib"] = (out["vm_hwm_after_kib"] - out["vm_rss_before_kib"]) * mib
            out["method"] = "VmHWM reset before the call; delta = peak - RSS before"
        else:
            out["delta_mib"] = (peak - out["vm_hwm_before_kib"]) * mib
            out["method"] = "VmHWM high-water; delta = peak - baseline (lower bound)"
    else:
        out["peak_mib"] = out["ru_maxrss_peak_kib"] * mib
        out["baseline_mib"] = out["ru_maxrss_baseline_kib"] * mib
        out["delta_mib"] = (out["ru_maxrss_peak_kib"] - out["ru_maxrss_baseline_kib"]) * mib
        out["method"] = "ru_maxrss high-water; delta = peak - baseline (lower bound)"
    return out


_COLD_CHILD = textwrap.dedent(r"""
    import json, sys, time
    MARK = %r
    t0 = time.perf_counter()
    try:
        exec(sys.argv[1])
        t1 = time.perf_counter()
        exec(sys.argv[2])          # build the small input (not timed)
        t2 = time.perf_counter()
        exec(sys.argv[3])
        t3 = time.perf_counter()
        out = dict(ok=True, import_s=t1 - t0, first_call_s=t3 - t2,
                   total_s=(t1 - t0) + (t3 - t2))
    except BaseException as exc:
        out = dict(ok=False, error="%%s: %%s" %% (type(exc).__name__, exc))
    print(MARK + json.dumps(out), flush=True)
""") % _MARK

LEPP_IMPORT = "import lepp"
LEPP_SETUP = ("import numpy as np\n"
              "pts = np.random.default_rng(0).random((100, 2))")
LEPP_CALL = "lepp.triangulate(pts)"


def cold_start(import_stmt=LEPP_IMPORT, setup_stmt=LEPP_SETUP, call_stmt=LEPP_CALL,
               timeout=1800):
    """Time ``import`` + first (small) call in two fresh subprocesses that
    share a new, initially empty ``NUMBA_CACHE_DIR``: the first run compiles
    everything (empty cache), the second loads it (populated cache).

    Returns ``{"empty_cache": {...}, "populated_cache": {...},
    "cache_files": n}`` where each run has ``import_s``, ``first_call_s``,
    ``total_s`` (import + first call) and ``process_wall_s`` (including
    interpreter start-up), or ``ok: False`` and ``error``.
    """
    with tempfile.TemporaryDirectory(prefix="lepp-numba-cache-") as cache:
        env = subprocess_env({"NUMBA_CACHE_DIR": cache})
        args = [import_stmt, setup_stmt, call_stmt]
        first = _run_child(_COLD_CHILD, args, env=env, timeout=timeout)
        n_files = sum(len(files) for _, _, files in os.walk(cache))
        second = _run_child(_COLD_CHILD, args, env=env, timeout=timeout)
    return {"empty_cache": first, "populated_cache": second, "cache_files": n_files}


# ---------------------------------------------------------------------------
# reporting
# ---------------------------------------------------------------------------

def _version(module):
    try:
        return importlib.import_module(module).__version__
    except Exception:
        return None


def machine_info():
    """Where and with what the numbers were taken."""
    try:
        commit = subprocess.run(
            ["git", "-C", str(REPO), "describe", "--always", "--dirty"],
            capture_output=True, text=True, timeout=10).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        commit = None
    cpu = platform.processor() or None
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "platform": platform.platform(),
        "cpu": cpu,
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": _version("numpy"),
        "numba": _version("numba"),
        "triangle": _version("triangle"),
        "lepp_commit": commit,
    }


def ratio(a, b):
    """a / b, or None when either is missing."""
    if a is None or b is None or b == 0:
        return None
    return a / b


def fmt(x, spec=".3g", none="–"):
    return none if x is None else format(x, spec)


def markdown_table(header, rows):
    lines = ["| " + " | ".join(header) + " |",
             "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items() if k != "result"}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if hasattr(obj, "item") and getattr(obj, "ndim", None) == 0:
        return obj.item()
    return obj


def write_json(name, data):
    """Write ``data`` (with machine info) to ``benchmarks/results/<name>``."""
    RESULTS_DIR.mkdir(parents=True, exist_ok=True)
    path = RESULTS_DIR / name
    payload = {"machine": machine_info(), **_jsonable(data)}
    path.write_text(json.dumps(payload, indent=2) + "\n")
    return path
