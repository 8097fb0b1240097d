"""``subdiv demo [-o DIR]``: refine the papers' examples, write every figure and the report."""


def register(sub):
    p = sub.add_parser("demo", help="refine the papers' examples; write all figures, report.md and report.html")
    p.add_argument("-o", "--output", default="demo-output", metavar="DIR",
                   help="output directory (default: demo-output)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar and no summary line")
    p.set_defaults(func=run)


def run(args):
    import sys
    import time

    from ...progress import Progress
    from ...report.demo import STEPS, build_demo

    start = time.monotonic()
    with Progress(len(STEPS) + 1, "subdiv demo", enabled=False if args.quiet else None) as bar:
        names = build_demo(args.output, progress=bar)
    if not args.quiet:
        figures = sum(n.endswith(".png") for n in names)
        print(f"wrote {len(names)} files to {args.output} ({figures} figures as PNG+SVG, report.md, report.html) "
              f"in {time.monotonic() - start:.1f}s", file=sys.stdout)
    return 0
