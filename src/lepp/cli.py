"""The `lepp` command: mesh a polygon, report the quality of a mesh, list the examples."""
import argparse
import os
import sys
import time

import numpy as np

from .errors import InputError


def _one_line(exc):
    msg = " ".join(str(exc).split())
    return msg or type(exc).__name__


def _load_input(name):
    """A PSLG dict from an example name or a .poly / .node / .geojson / .json file."""
    from . import examples
    from .io import read

    if name in examples.names():
        return examples.get(name)
    if not os.path.exists(name):
        raise InputError(f"{name}: no such file, and not a bundled example "
                         f"(lepp examples lists them)")
    ext = os.path.splitext(name)[1].lower()
    if ext not in (".poly", ".node", ".geojson", ".json"):
        raise InputError(f"{name}: unknown input format {ext!r} (use .poly, .node, "
                         ".geojson, .json or an example name)")
    try:
        return read(name)
    except (InputError, OSError):
        raise
    except Exception as exc:  # a parser bug or an odd file: still one line, no traceback
        raise InputError(f"{name}: cannot read ({type(exc).__name__}: "
                         f"{_one_line(exc)})") from None


def _check_output(path):
    from .io.meshio_io import known_output

    if path and not known_output(path):
        raise InputError(f"{path}: unknown output format (use .msh, .vtu, .xdmf or another "
                         "meshio format, .node/.ele/.poly, .svg, .png)")


def _write_output(path, mesh):
    from .io import write

    write(mesh, path)


def _print_summary(mesh, seconds, out=None):
    from .quality import summary

    out = sys.stdout if out is None else out

    s = summary(mesh.points, mesh.triangles)
    print(f"vertices   {s['vertices']}", file=out)
    print(f"triangles  {s['triangles']}", file=out)
    print(f"min angle  {s['min_angle']:.2f} degrees", file=out)
    if seconds is not None:
        print(f"time       {seconds:.3f} s", file=out)
    print("smallest angle histogram:", file=out)
    total = max(1, s["triangles"])
    for lo, hi, n in s["histogram"]:
        bar = "#" * int(round(40 * n / total))
        print(f"  [{lo:2.0f}, {hi:2.0f})  {n:8d}  {bar}", file=out)
    if mesh.report:
        keys = [k for k in ("stopped", "still_bad", "fallback", "duplicates",
                            "crossing_vertices", "vertices_outside_domain") if k in mesh.report]
        for k in keys:
            v = mesh.report[k]
            if isinstance(v, (list, dict)):
                v = f"{len(v)} items"
            print(f"{k:10s} {v}", file=out)
        small = mesh.report.get("small_input_angle_triangles")
        if small:
            print(f"small input angles: {len(small)} triangles exempt from the bound", file=out)


def _print_summary3d(mesh, seconds, out=None):
    from .quality import tet_summary

    out = sys.stdout if out is None else out
    s = tet_summary(mesh.points, mesh.tets)
    print(f"vertices       {s['vertices']}", file=out)
    print(f"tetrahedra     {s['tetrahedra']}", file=out)
    print(f"q min          {s['q_min']:.4f} (1st percentile {s['q_p01']:.4f})", file=out)
    print(f"dihedral       {s['min_dihedral']:.2f} to {s['max_dihedral']:.2f} degrees; "
          f"{100 * s['below_10']:.2f} % of tetrahedra below 10", file=out)
    st = mesh.report.get("steiner")
    if st:
        print(f"steiner        {st['segments']} on edges, {st['facets']} on facets, "
              f"{st['interior']} inside", file=out)
    mf = mesh.report.get("merged_facets")
    if mf and mf["count"]:
        print(f"merged         {mf['facets']} coplanar input facets into {mf['count']} "
              "facets (--no-merge: as given)", file=out)
    ex = mesh.report.get("exempt") or {}
    d, f = ex.get("dihedral_angles") or {}, ex.get("facet_angles") or {}
    if d.get("count") or f.get("count") or ex.get("tets") or ex.get("surface_keep"):
        parts = []
        if d.get("count"):
            parts.append(f"{d['count']} input edges below 60 degrees (smallest "
                         f"{d['smallest']:.2f})")
        if f.get("count"):
            parts.append(f"{f['count']} facet angles below 60 (smallest {f['smallest']:.2f})")
        parts.append(f"{ex.get('tets', 0)} tetrahedra exempt")
        if ex.get("surface_keep"):
            parts.append(f"{ex['surface_keep']} targets the kept surface forbids")
        print(f"input angles   {'; '.join(parts)}", file=out)
    if seconds is not None:
        print(f"time           {seconds:.3f} s", file=out)
    print(f"complete       {mesh.complete}", file=out)
    if mesh.report.get("reason"):
        print(f"reason         {_one_line(mesh.report['reason'])}", file=out)
    print("smallest dihedral angle histogram:", file=out)
    total = max(1, s["tetrahedra"])
    for lo, hi, n in s["histogram"]:
        bar = "#" * int(round(40 * n / total))
        print(f"  [{lo:5.1f}, {hi:5.1f})  {n:8d}  {bar}", file=out)


def cmd_mesh3d(args):
    """`lepp mesh` on a 3D input (.off, .stl, .obj, .ply, .smesh, a 3D .poly, a meshio
    surface): the volume mesh of the PLC."""
    import lepp
    from .io.formats3d import read_3d

    for name, flag in (("min_angle", "--min-angle"), ("max_area", "--max-area"),
                       ("max_triangles", "--max-triangles"), ("point", "--point")):
        if getattr(args, name) is not None:
            raise InputError(f"{flag} is a 2D option; {args.input} is a 3D input (use "
                             "--min-dihedral, --min-quality, --max-volume)")
    if args.output and os.path.splitext(args.output)[1].lower() in (".svg", ".png", ".poly"):
        raise InputError(f"{args.output}: a volume mesh is written as .vtu, .xdmf, .msh, "
                         ".node/.ele/.face or another meshio format")
    d = read_3d(args.input)
    d = {k: v for k, v in d.items() if k in ("vertices", "facets", "holes", "regions",
                                              "facet_markers")}
    t0 = time.perf_counter()
    progress = args.progress if args.progress is not None else \
        (not args.quiet and sys.stderr.isatty())
    mesh = lepp.tetrahedralize(
        **d, min_dihedral=args.min_dihedral, min_quality=args.min_quality,
        max_volume=args.max_volume, max_vertices=args.max_vertices,
        variant=args.variant or "ordered", surface=args.surface, optimize=args.optimize,
        merge_coplanar=False if args.no_merge else None, progress=bool(progress))
    dt = time.perf_counter() - t0
    if not args.quiet:
        _print_summary3d(mesh, dt)
    if args.output:
        mesh.write(args.output)
        if not args.quiet:
            print(f"wrote          {args.output}")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        ax = mesh.plot()
        ax.figure.savefig(args.plot)
        plt.close(ax.figure)
        if not args.quiet:
            print(f"wrote          {args.plot}")
    return 0


def cmd_mesh(args):
    import lepp
    from .io.formats3d import is_3d

    if os.path.exists(args.input) and is_3d(args.input):
        return cmd_mesh3d(args)
    for name, flag in (("min_dihedral", "--min-dihedral"), ("min_quality", "--min-quality"),
                       ("max_volume", "--max-volume")):
        if getattr(args, name) is not None:
            raise InputError(f"{flag} is a 3D option; {args.input} is a 2D input")
    if args.no_merge:
        raise InputError(f"--no-merge is a 3D option; {args.input} is a 2D input")
    _check_output(args.output)
    _check_output(args.plot)
    pslg = _load_input(args.input)
    t0 = time.perf_counter()
    mesh = lepp.triangulate(
        pslg["vertices"], pslg.get("segments"), pslg.get("holes"),
        regions=pslg.get("regions"), segment_markers=pslg.get("segment_markers"),
        min_angle=args.min_angle, max_area=args.max_area, max_vertices=args.max_vertices,
        max_triangles=args.max_triangles, variant=args.variant, point=args.point,
        progress=args.progress if args.progress is not None
        else (True if (not args.quiet and sys.stderr.isatty() and
                       (args.min_angle is not None or args.max_area is not None)) else None))
    dt = time.perf_counter() - t0
    if not args.quiet:
        _print_summary(mesh, dt)
    if args.output:
        _write_output(args.output, mesh)
        if not args.quiet:
            print(f"wrote      {args.output}")
    if args.plot:
        _write_output(args.plot, mesh)
        if not args.quiet:
            print(f"wrote      {args.plot}")
    return 0


def cmd_info(args):
    from .io import read

    path = args.mesh
    stem, ext = os.path.splitext(path)
    if ext.lower() == ".node":
        path = stem + ".ele"
    elif ext.lower() in (".poly", ".geojson", ".json"):
        raise InputError(f"{args.mesh}: an input polygon, not a mesh (lepp mesh meshes "
                         "it); give a mesh file or a .node/.ele pair")
    try:
        mesh = read(path)
    except (InputError, OSError):
        raise
    except Exception as exc:
        raise InputError(f"{args.mesh}: cannot read ({type(exc).__name__}: "
                         f"{_one_line(exc)})") from None
    _print_summary(mesh, None)
    if len(mesh.segments):
        marks = np.unique(mesh.segment_markers)
        print(f"segments   {len(mesh.segments)} edges, markers "
              f"{', '.join(str(int(m)) for m in marks[:12])}{' ...' if len(marks) > 12 else ''}")
    if mesh.triangle_attributes is not None:
        vals = np.unique(mesh.triangle_attributes)
        print(f"regions    {len(vals)} attribute values "
              f"{', '.join(f'{v:g}' for v in vals[:12])}{' ...' if len(vals) > 12 else ''}")
    return 0


REPORTS = {"paper-2d": "lepp.report.paper2d", "paper-3d": "lepp.report.paper3d"}


def cmd_report(args):
    import importlib

    modname = REPORTS.get(args.name)
    if modname is None:
        raise InputError(f"unknown report {args.name!r} (available: {', '.join(REPORTS)})")
    short = modname.rsplit(".", 1)[1]
    try:
        mod = importlib.import_module(modname)
    except ModuleNotFoundError as exc:
        if exc.name and (exc.name == "lepp.report" or exc.name.startswith("lepp.report")):
            raise InputError(f"the {args.name} report is not available in this installation "
                             f"({modname} is missing)") from None
        raise InputError(f"the {args.name} report needs {exc.name}, which is not installed "
                         "(pip install lepp[all])") from None
    run = getattr(mod, "run", None)
    if run is None:
        raise InputError(f"lepp.report.{short} has no run(out_dir)")
    os.makedirs(args.out, exist_ok=True)
    result = run(args.out, quick=True) if args.quick else run(args.out)
    if not args.quiet:
        print(f"wrote      {args.out}" if result is None else f"wrote      {result}")
    return 0


def cmd_examples(args):
    from . import examples

    for name in examples.names():
        try:
            d = examples.get(name)
            desc = d.get("description", "")
            print(f"{name:18s} {len(d['vertices']):6d} vertices  {desc}")
        except ImportError as exc:
            print(f"{name:18s} (unavailable: {exc})")
    return 0


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line on stderr, exit status 2."""

    def error(self, message):
        raise _UsageError(f"{self.prog}: error: {' '.join(message.split())}")


class _UsageError(Exception):
    pass


def main(argv=None):
    p = _Parser(prog="lepp", description="LEPP-Delaunay quality meshing")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    m = sub.add_parser("mesh", help="mesh a polygon (.poly, .node, .geojson/.json or an "
                       "example name) or a volume (.off, .stl, .obj, .ply, .smesh, 3D .poly)")
    m.add_argument("input")
    m.add_argument("-o", "--output", help=".msh (gmsh 4.1), .vtu, .xdmf or any meshio "
                   "format, .node/.ele/.poly, .svg, .png")
    m.add_argument("--min-angle", type=float, default=None)
    m.add_argument("--max-area", type=float, default=None)
    m.add_argument("--max-vertices", type=int, default=None)
    m.add_argument("--max-triangles", type=int, default=None)
    m.add_argument("--variant", default=None,
                   choices=["ordered", "non-ordered", "all-triangles"],
                   help="default: ordered")
    m.add_argument("--point", default=None, choices=["midpoint", "centroid", "offcenter"],
                   help="default: midpoint")
    m.add_argument("--min-dihedral", type=float, default=None,
                   help="3D: smallest dihedral angle, degrees")
    m.add_argument("--min-quality", type=float, default=None,
                   help="3D: smallest q = 6 sqrt(2) V / Lmax^3 (the paper's indicator)")
    m.add_argument("--max-volume", type=float, default=None, help="3D: largest tetrahedron")
    m.add_argument("--surface", default="refine", choices=["refine", "keep"],
                   help="3D: refine the surface too, or keep it (no point on facets/edges)")
    m.add_argument("--no-optimize", dest="optimize", action="store_false", default=True,
                   help="3D: the paper's algorithm alone, no sliver removal")
    m.add_argument("--no-merge", action="store_true", default=False,
                   help="3D: mesh every input facet as given (as TetGen's -M); by default "
                   "neighbouring coplanar facets of one marker are merged (not with "
                   "--surface keep)")
    m.add_argument("--plot", help="also write a picture (.svg or .png)")
    m.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help="progress bar on stderr (tqdm if installed; default: when stderr "
                   "is a terminal)")
    m.add_argument("--no-progress", dest="progress", action="store_false")
    m.add_argument("-q", "--quiet", action="store_true")
    m.set_defaults(func=cmd_mesh)
    i = sub.add_parser("info", help="quality of an existing mesh (.node/.ele or any file "
                       "meshio reads)")
    i.add_argument("mesh")
    i.set_defaults(func=cmd_info)
    e = sub.add_parser("examples", help="list the bundled inputs")
    e.set_defaults(func=cmd_examples)
    r = sub.add_parser("report", help="reproduce a report (paper-2d, paper-3d)")
    r.add_argument("name", help="paper-2d or paper-3d")
    r.add_argument("--out", required=True, help="output directory")
    r.add_argument("--quick", action="store_true", help="smaller inputs (a test run)")
    r.add_argument("-q", "--quiet", action="store_true")
    r.set_defaults(func=cmd_report)
    try:
        args = p.parse_args(argv)
    except _UsageError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    except SystemExit as exc:  # --help
        return exc.code if isinstance(exc.code, int) else 0
    try:
        return args.func(args)
    except (InputError, OSError) as exc:
        print(f"lepp: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("lepp: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if os.environ.get("LEPP_DEBUG"):
            raise
        print(f"lepp: internal error: {type(exc).__name__}: {_one_line(exc)} (set "
              "LEPP_DEBUG=1 for the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
