"""``subdiv batch IN OUT --scheme NAME --levels N``: smooth a large collection on Dask.

Exit codes: 0 every feature done; 3 the run completed but some features
failed (each reported with its index on stderr); 1 nothing was written.
"""

from ...errors import ParameterError
from ..options import add_gis_options, add_scheme_options, gis_settings, parse_params

EXIT_SOME_FAILED = 3


def register(sub):
    p = sub.add_parser("batch", help="smooth a GeoJSON-lines, CSV (WKT) or GeoParquet collection with Dask")
    p.add_argument("input", help="input collection (.geojsonl, .csv with a wkt column, .parquet)")
    p.add_argument("output", help="output path of the same format")
    add_scheme_options(p)
    p.add_argument("--levels", "-n", type=int, default=None, help="number of subdivision steps")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler address (default: a local cluster)")
    p.add_argument("--chunk-size", type=int, default=256, help="features per task (default 256)")
    p.add_argument("--max-in-flight", type=int, default=8, help="tasks on the cluster at once (default 8)")
    p.add_argument("--keep-failed", action="store_true", help="copy failed features unchanged")
    add_gis_options(p)
    p.add_argument("--timeout", type=float, default=600, help="seconds to wait for one chunk (default 600)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args):
    import sys

    from ...batch import smooth_batch
    from ...progress import Progress

    if args.mask is not None:
        raise ParameterError("batch takes a registered scheme (--scheme NAME), not --mask")
    if args.name is None:
        raise ParameterError("no scheme given (--scheme NAME)")
    settings = gis_settings(args)
    with Progress(1, "batch", enabled=False if args.quiet else None) as bar:
        report = smooth_batch(args.input, args.output, args.name, args.levels if args.levels is not None else 0,
                              scheduler=args.scheduler, chunk_size=args.chunk_size,
                              max_in_flight=args.max_in_flight, keep_failed=args.keep_failed, progress=bar,
                              timeout=args.timeout, params=parse_params(args.param), **settings)
    for index, message in report.failed:
        print(f"subdiv: feature {index}: {message}", file=sys.stderr)
    if report.failed:
        print(f"subdiv: {len(report.failed)} of {report.total} features failed; the other {report.ok} were "
              f"written to {args.output}", file=sys.stderr)
        return EXIT_SOME_FAILED
    return 0
