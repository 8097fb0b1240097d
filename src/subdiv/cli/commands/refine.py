"""``subdiv refine INPUT -o OUTPUT``: refine curves read from a file.

CSV and JSON curves are refined as before.  GeoJSON input, or any of the GIS
options, goes through :func:`subdiv.gis.smooth_coords` (the numpy layer of
``subdiv.gis.smooth``), so the CLI, the Python API and ``subdiv batch`` give
identical coordinates.
"""

from ...errors import ParameterError, SubdivError
from ..options import add_gis_options, add_scheme_options, gis_settings, parse_corners, scheme_from_args


def register(sub):
    p = sub.add_parser("refine", help="refine the control points of a file")
    p.add_argument("input", help="input file (.csv, .json, .geojson, .geojsonl ...); '-' reads CSV from stdin")
    p.add_argument("-o", "--output", required=True,
                   help="output file (.csv, .json, .geojson, .geojsonl, .svg); '-' writes to stdout")
    add_scheme_options(p)
    p.add_argument("--levels", "-n", type=int, default=None,
                   help="number of subdivision steps (required unless --max-segment is given)")
    p.add_argument("--open", action="store_true", help="treat the points as an open polyline")
    p.add_argument("--boundary", default=None, help="open-curve ends: reflect (default) or trim")
    p.add_argument("--format", default=None, help="input format if not given by the extension")
    p.add_argument("--output-format", default=None, help="output format if not given by the extension")
    g = add_gis_options(p)
    g.add_argument("--coverage", action="store_true",
                   help="GeoJSON polygons form a coverage: smooth shared boundaries once (needs shapely)")
    p.add_argument("--svg-control", action="store_true", help="SVG output: also draw the control polygons")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar or area report")
    p.set_defaults(func=run)


def _gis_requested(args) -> bool:
    return (args.fixed_ends is not None or args.corners is not None or args.preserve_area
            or args.max_segment is not None or args.vertices is not None or args.coverage)


def run(args):
    from ...io import read_document, write_document
    from ...io.geojson import GeoJSONSource

    settings = gis_settings(args)
    s = scheme_from_args(args)
    doc = read_document(args.input, args.format)
    geo = isinstance(doc.source, GeoJSONSource)
    options = {"control": args.svg_control}
    if not geo and not _gis_requested(args):
        refined = []
        # The writers (GeoJSON, SVG) need to know what the curves turned out to be.
        doc.closed = [(not args.open) if c is None else c for c in doc.closed]
        for pts, closed in zip(doc.curves, doc.closed):
            refined.append(s.refine(pts, args.levels, closed=closed, boundary=args.boundary))
        write_document(args.output, doc, refined, args.output_format, **options)
        return 0
    if args.boundary is not None:
        raise ParameterError("--boundary is for plain curves; with GIS options use --fixed-ends/--no-fixed-ends")
    if args.coverage:
        refined = _coverage(args, s, doc)
    else:
        refined = _smooth_curves(args, s, doc, settings)
    if geo:
        _check_polygons(doc, refined)
    if not args.quiet and not args.preserve_area:
        _report_area(doc, refined)
    write_document(args.output, doc, refined, args.output_format, **options)
    return 0


def _where(doc, k):
    w = getattr(doc.source, "where", None)
    return w[k] if w else f"curve {k}"


def _smooth_curves(args, s, doc, settings):
    from ...gis.curves import smooth_coords
    from ...progress import Progress

    refined = []
    with Progress(len(doc.curves), "refine", enabled=False if args.quiet else None) as bar:
        doc.closed = [(not args.open) if c is None else c for c in doc.closed]
        for k, (pts, closed) in enumerate(zip(doc.curves, doc.closed)):
            try:
                refined.append(smooth_coords(pts, s, args.levels if args.levels is not None else 0, closed=closed,
                                             **settings))
            except SubdivError as exc:
                raise type(exc)(f"{_where(doc, k)}: {exc}") from exc
            bar.advance()
    return refined


def _shapely():
    try:
        from shapely import geometry
    except ImportError:
        raise ParameterError("this needs shapely: pip install 'subdiv[gis]'") from None
    return geometry


def _features(doc):
    return _features_of(doc.source.top)


def _coverage(args, s, doc):
    from ...gis import smooth_coverage
    from ...io.geojson import GeoJSONSource

    if not isinstance(doc.source, GeoJSONSource):
        raise ParameterError("--coverage needs GeoJSON polygons as input")
    if args.vertices is not None:
        raise ParameterError("--coverage chooses levels per arc from --max-segment; --vertices does not apply")
    if args.corners is not None and "," in args.corners:
        raise ParameterError("--coverage takes --corners as an angle, not vertex indices")
    sg = _shapely()
    geoms = []
    for i, g in enumerate(_features(doc)):
        if g is None or g.get("type") not in ("Polygon", "MultiPolygon"):
            raise ParameterError(f"--coverage needs Polygon or MultiPolygon features; feature {i} is "
                                 f"{None if g is None else g.get('type')}")
        geoms.append(sg.shape(g))
    out = smooth_coverage(geoms, s, args.levels if args.levels is not None else 0,
                          corners=parse_corners(args.corners), max_segment=args.max_segment)
    import numpy as np

    curves = []
    for g in out:
        for part in (g.geoms if g.geom_type == "MultiPolygon" else [g]):
            for ring in [part.exterior, *part.interiors]:
                curves.append(np.asarray(ring.coords)[:-1])
    return curves


def _check_polygons(doc, refined):
    """Never write an invalid polygon silently (needs shapely; skipped with a note without it)."""
    import sys

    try:
        from shapely import geometry as sg
    except ImportError:
        print("subdiv: note: shapely is not installed, polygon validity not checked", file=sys.stderr)
        return
    from ...gis.validity import check_output
    from ...io.geojson import rebuild

    obj = rebuild(doc, refined)[1]
    geoms = _features_of(obj)
    for i, g in enumerate(geoms):
        if g is not None and g.get("type") in ("Polygon", "MultiPolygon"):
            check_output(sg.shape(g), f"feature {i}: ")


def _features_of(top):
    if top.get("type") == "FeatureCollection":
        return [f["geometry"] for f in top["features"]]
    return [top["geometry"] if top.get("type") == "Feature" else top]


def _report_area(doc, refined):
    import sys

    from ...gis.curves import signed_area

    changes = []
    for k, (a, b, closed) in enumerate(zip(doc.curves, refined, doc.closed)):
        if closed and a.shape[1] >= 2:
            a0 = signed_area(a)
            if a0:
                changes.append((signed_area(b) / a0 - 1, k))
    if changes:
        worst, k = max(changes, key=lambda c: abs(c[0]))
        print(f"subdiv: area change of {len(changes)} closed curve(s): largest {100 * worst:+.3f}% "
              f"({_where(doc, k)}); --preserve-area keeps areas", file=sys.stderr)
