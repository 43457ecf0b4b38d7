"""The notice of a cold kernel cache (issue 11, item 3): functional, no timing.

Each case runs Python in a subprocess, so that numba's in-process state plays no part;
an empty NUMBA_CACHE_DIR is a fresh environment.  The suite runs LEPP_JIT=compile
(tests/conftest.py), where `import lepp` compiles the exact predicates (explicit
signatures), so the notice is due already at import; test_cold_start_auto runs the
default LEPP_JIT=auto (more in tests/test_jit.py).
"""
import os
import subprocess
import sys
import time

NOTICE = "lepp: compiling kernels for first use"


def _run(code, cache_dir=None, **env):
    e = dict(os.environ)
    e.pop("LEPP_NO_COMPILE_NOTICE", None)
    e.pop("LEPP_BACKGROUND_COMPILE", None)
    e["LEPP_PARALLEL_COMPILE"] = "0"
    if cache_dir is not None:
        e["NUMBA_CACHE_DIR"] = str(cache_dir)
    e.update(env)
    r = subprocess.run([sys.executable, "-c", code], env=e, capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stderr
    return r.stderr


def test_notice_on_empty_cache_only(tmp_path):
    code = "import lepp.predicates as p; assert p.orient2d(0., 0., 1., 0., 0., 1.) > 0"
    first = _run(code, tmp_path)
    assert first.count(NOTICE) == 1, first
    line = [ln for ln in first.splitlines() if NOTICE in ln][0]
    assert str(tmp_path) in line and "LEPP_NO_COMPILE_NOTICE" in line
    assert any(os.scandir(tmp_path))            # the kernels went into that cache
    second = _run(code, tmp_path)
    assert NOTICE not in second, second


def test_notice_silenced(tmp_path):
    err = _run("import lepp.predicates", tmp_path, LEPP_NO_COMPILE_NOTICE="1")
    assert NOTICE not in err, err


def test_no_notice_when_warm():
    # the suite's own cache: the first run may compile (and may show the notice),
    # the second loads every kernel a quality mesh uses and must stay silent
    code = ("import lepp, lepp.examples\n"
            "d = lepp.examples.get('square_with_hole')\n"
            "m = lepp.triangulate(d['vertices'], d['segments'], d['holes'], min_angle=30)\n"
            "assert m.complete\n")
    _run(code)
    err = _run(code)
    assert NOTICE not in err, err


def test_cache_is_cold_after_source_change(tmp_path):
    # an upgrade changes the source files: numba's index no longer matches them
    src = tmp_path / "kmod.py"
    src.write_text("from lepp._jit import njit\n\n@njit\ndef k(x):\n    return x + 1\n")
    code = ("import sys; sys.path.insert(0, %r)\n"
            "import kmod\nfrom lepp._jit import cache_is_cold\n"
            "print(cache_is_cold(kmod.k)); kmod.k(1); print(cache_is_cold(kmod.k))\n"
            % str(tmp_path))
    e = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), LEPP_NO_COMPILE_NOTICE="1")

    def run():
        r = subprocess.run([sys.executable, "-c", code], env=e, capture_output=True,
                           text=True, timeout=900)
        assert r.returncode == 0, r.stderr
        return r.stdout.split()
    assert run() == ["True", "False"]
    assert run() == ["False", "False"]
    src.write_text(src.read_text() + "# upgraded\n")   # numba 0.68 stamps by content hash
    assert run() == ["True", "False"]


def test_warmup_record_current():
    # the recorded argument types of the helper's kernels match what the quick start
    # calls them with (after a change of kernel signatures: python -m lepp._warmup --record)
    e = dict(os.environ, LEPP_NO_COMPILE_NOTICE="1")
    r = subprocess.run([sys.executable, "-m", "lepp._warmup", "--check"], env=e,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr


def test_cold_start_auto(tmp_path):
    # LEPP_JIT=auto on an empty cache:
    # B, the quick start: uncompiled, and the background compile starts (its notice);
    # it compiles the kernels (the refinement ones in its helper) and writes the stamp;
    # C, the quick start again: compiled, every kernel loaded from the cache, silent;
    # D, no stamp and the cache taken as cold, a large call: compiled in-process at once
    # (here it loads), nothing in the background
    env = dict(LEPP_JIT="auto", LEPP_PARALLEL_COMPILE="1")
    quick = ("import lepp, lepp.examples, lepp._jit as J\n"
             "d = lepp.examples.get('square_with_hole')\n"
             "m = lepp.triangulate(d['vertices'], d['segments'], d['holes'], min_angle=30)\n"
             "assert m.complete\n")
    b = _run(quick + "assert not J._run['active'] and J._auto['spawned']\n"
             "import sys; print(J.stamp_path('2d'), file=sys.stderr)\n", tmp_path, **env)
    assert b.count(NOTICE) == 1 and "in the background" in b, b
    stamp = b.strip().splitlines()[-1]
    t = time.monotonic()
    while not os.path.exists(stamp):
        assert time.monotonic() - t < 1200, "no stamp"
        time.sleep(1)
    c = _run(quick + "assert J._run['active']\n"
             "from lepp.tri import refine, delaunay, small\n"
             # the quick start takes the fused entry (tri/small.py: small_quality, the
             # CDT and refinement in one), whose cached code holds its callees: it
             # loads, the engine kernels are not compiled
             "for k in (small.small_quality,):\n"
             "    assert sum(k.stats.cache_hits.values()) == 1 and not k.stats.cache_misses\n"
             "for k in (refine.refine_kernel, refine.fill_queue, delaunay.insert_vertices):\n"
             "    assert not k.stats.cache_misses\n",
             tmp_path, **env)
    assert NOTICE not in c, c
    os.remove(stamp)
    _run("import lepp, lepp.examples, lepp._jit as J\n"
         "J.PROBES.clear()\n"
         "d = lepp.examples.get('square_with_hole')\n"
         "m = lepp.triangulate(d['vertices'], d['segments'], d['holes'], min_angle=30,"
         " max_area=5e-4)\n"
         "assert m.complete and J._run['active'] and J._auto['spawned'] is None\n",
         tmp_path, **env)


def test_helpers_wanted_switch(monkeypatch):
    from lepp._jit import helpers_wanted
    monkeypatch.setenv("LEPP_PARALLEL_COMPILE", "1")
    assert helpers_wanted()
    monkeypatch.setenv("LEPP_PARALLEL_COMPILE", "0")
    assert not helpers_wanted()
    monkeypatch.delenv("LEPP_PARALLEL_COMPILE")
    monkeypatch.setattr(os, "getloadavg", lambda: (99.0, 0.0, 0.0))
    assert not helpers_wanted()                 # no idle core: no helper
    monkeypatch.setattr(os, "getloadavg", lambda: (0.0, 0.0, 0.0))
    assert helpers_wanted() == ((os.cpu_count() or 1) >= 2)
