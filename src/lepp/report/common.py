"""What every section of the 2D paper report shares: its constants, the lepp and Triangle
runs (timed the same way), the per-mesh statistics, the text helpers and the report's
state (:class:`_Report`).

The statistics themselves are :mod:`lepp.report.stats` (shared with the benchmarks); the
triangles a lepp mesh exempts from the angle bound are those its report lists
(``report["small_input_angle_triangles"]``, counted by cause from ``report["exempt"]``
when the mesh has it): the report has no notion of exemption of its own.  Triangle's
output carries no such list, so every one of its triangles is held to the bound.
"""
from __future__ import annotations

import io
import os
import time

import numpy as np

import lepp
from lepp.quality import triangle_angles
from lepp.report.stats import ANGLE_TOL, angle_class_counts, mesh_stats  # noqa: F401 (ANGLE_TOL re-exported)

E = 30.0                       # the paper's tolerance e (degrees)
PAPER_PLATEAU = 28.0           # figure 7: "increasing until approximately 28 degrees"
DROP_TOL = 2.0                 # degrees: a drop this small still counts as "essentially increasing"
REL_TOL = 0.10                 # "no relevant difference": vertex counts within 10 %
SIZE_TOL = 0.15                # "analogous size": geometric-mean vertex ratio within 15 %
R2_MIN = 0.99                  # linear law: R^2 at least this
OVERLAP_TOL = 0.25             # figure 8: "same kind" if classes overlap at most this much longer
AREA_DIV = 300                 # l_shape picture: max_area = domain area / AREA_DIV
VERTEX_CAP = 300_000           # safety cap (max_vertices) on every lepp run of the report
LINEAR_E2 = 28.0               # second angle for the linear-law sweep
CONFIGS = [("ordered", "midpoint"), ("non-ordered", "midpoint"), ("all-triangles", "midpoint"),
           ("ordered", "centroid"), ("non-ordered", "centroid"), ("all-triangles", "centroid")]
BUDGET_CONFIGS = [("ordered", "midpoint"), ("non-ordered", "midpoint"),
                  ("all-triangles", "midpoint"), ("ordered", "centroid")]
BIN_NAMES = ["[0,10)", "[10,20)", "[20,e)"]
EXEMPT_NOTE = ("lepp's exempt triangles are those its report lists "
               "(`report[\"small_input_angle_triangles\"]`); Triangle reports none, so all "
               "of its triangles count")


def exempt_of(mesh):
    """(exempt triangle ids, {cause: count}) as the mesh's report gives them."""
    ids = [int(t) for t in mesh.report.get("small_input_angle_triangles", [])]
    causes = mesh.report.get("exempt", {})
    return ids, {str(k): int(v) for k, v in dict(causes).items() if v}


def _lepp(ex, e=E, repeats=1, **kw):
    """(mesh, seconds): the fastest of `repeats` calls (one call when it is slow)."""
    best = None
    mesh = None
    if kw.get("max_vertices") is None:
        kw["max_vertices"] = VERTEX_CAP
    for i in range(max(1, repeats)):
        t = time.perf_counter()
        mesh = lepp.triangulate(ex["vertices"], ex["segments"],
                                ex["holes"] if len(ex["holes"]) else None, min_angle=e, **kw)
        dt = time.perf_counter() - t
        best = dt if best is None else min(best, dt)
        if dt > 0.5:
            break
    return mesh, best


def _tri_switches(e, max_area=None, steiner=None):
    s = f"pq{e:g}"
    if max_area is not None:
        s += f"a{max_area:.17g}"
    if steiner is not None:
        s += f"S{int(steiner)}"
    return s + "Q"


def _tri(ex, e=E, repeats=1, max_area=None, steiner=None):
    """(Triangle's output dict, seconds), or (None, None) without the triangle package."""
    try:
        import triangle
    except ImportError:
        return None, None
    d = {"vertices": np.asarray(ex["vertices"], np.float64),
         "segments": np.asarray(ex["segments"], np.int32)}
    if len(ex["holes"]):
        d["holes"] = np.asarray(ex["holes"], np.float64)
    sw = _tri_switches(e, max_area, steiner)
    best = None
    out = None
    for _ in range(max(1, repeats)):
        t = time.perf_counter()
        out = triangle.triangulate(d, sw)
        dt = time.perf_counter() - t
        best = dt if best is None else min(best, dt)
        if dt > 0.5:
            break
    return out, best


def _lstats(mesh, ex, e=E):
    """Statistics of a lepp mesh, its exempt triangles taken from its report."""
    ids, causes = exempt_of(mesh)
    s = mesh_stats(mesh.points, mesh.triangles, mesh.segments, len(ex["vertices"]), e,
                   exempt=ids)
    s["exempt_by_cause"] = causes
    s["stopped"] = mesh.report.get("stopped", "")
    if s["stopped"] == "budget" and s["vertices"] >= VERTEX_CAP:
        s["stopped"] = f"budget: the report's cap of {VERTEX_CAP} vertices"
    s["fallback"] = mesh.report.get("fallback")
    s["pure"] = s["stopped"] == "done" and not s["fallback"]
    s["complete"] = bool(mesh.complete)
    s["report_min_angle"] = mesh.report.get("min_angle")
    s["report_inserted"] = mesh.report.get("inserted")
    s["still_bad"] = mesh.report.get("still_bad")
    return s


def _tstats(T, ex, e=E):
    """Statistics of Triangle's output: it lists no exempt triangle."""
    return mesh_stats(T["vertices"], T["triangles"], T.get("segments", np.zeros((0, 2))),
                  len(ex["vertices"]), e)


def _f(x, nd=2):
    if x is None:
        return "-"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if not np.isfinite(x):
        return "-"
    return f"{x:.{nd}f}"


def _table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(out)


class _Report:
    def __init__(self, out_dir, cfg, have_tri, log):
        self.out_dir = out_dir
        self.cfg = cfg
        self.have_tri = have_tri
        self.log = log
        self.figs = _Figs(out_dir)
        self.claims = []
        self.odd = []
        self.sections = []
        self.meshes = {}
        self.section_seconds = {}

    def claim(self, where, claim, measured, verdict, section):
        self.claims.append({"where": where, "claim": claim, "measured": measured,
                            "verdict": verdict, "section": section})
        return f"**Claim ({where}).** {claim}\n\n**Measured.** {measured}\n\n**Verdict: {verdict}.**\n"


def _tri_history(R, ex, e=E, samples=None, full_stats=False):
    """Triangle's run sampled with the S switch (at most k Steiner points: the same
    deterministic run stopped early), at every k when samples is None.  Returns
    (vertices, smallest angle, class counts (k, 3), stats or None)."""
    if not R.have_tri:
        return None
    T, _ = _tri(ex, e)
    nv, nt = len(T["vertices"]), len(T["triangles"])
    # Triangle may delete Steiner points it inserted (encroaching ones), so the number of
    # insertions can exceed the vertices it adds: find an S that reproduces the full run
    total = nv - len(ex["vertices"])
    for _ in range(60):
        Tk, _ = _tri(ex, e, steiner=total)
        if len(Tk["vertices"]) == nv and len(Tk["triangles"]) == nt:
            break
        total = int(total * 1.05) + 1
    if samples is None:
        ks = np.arange(total + 1)
    else:
        ks = np.unique(np.round(np.linspace(0, total, samples)).astype(int))
    xs, ys, bins, st = [], [], [], []
    for k in ks:
        T, _ = _tri(ex, e, steiner=k)
        a = triangle_angles(T["vertices"], T["triangles"]).min(axis=1)
        if full_stats:
            s = _tstats(T, ex, e)
            st.append(s)
            ys.append(s["min_free"])
        else:
            ys.append(float(a.min()))
        xs.append(len(T["vertices"]))
        bins.append(angle_class_counts(a, e))
    return np.array(xs), np.array(ys), np.array(bins), (st if full_stats else None), ks


class _Figs:
    def __init__(self, out_dir):
        self.out_dir = out_dir
        self.sizes = {}

    def new(self, w, h, nrows=1, ncols=1, **kw):
        from matplotlib.figure import Figure
        fig = Figure(figsize=(w, h), layout="constrained")
        axs = fig.subplots(nrows, ncols, squeeze=False, **kw)
        return fig, axs

    def save(self, fig, name, dpi=90):
        """Write a PNG with an adaptive palette (small files); returns the file name."""
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        path = os.path.join(self.out_dir, name)
        try:
            from PIL import Image
            buf.seek(0)
            im = Image.open(buf).convert("RGB")
            im = im.quantize(colors=255, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
            im.save(path, optimize=True)
        except Exception:           # pillow missing or too old: keep matplotlib's PNG
            with open(path, "wb") as fh:
                fh.write(buf.getvalue())
        self.sizes[name] = os.path.getsize(path)
        return name
