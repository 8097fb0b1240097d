"""``subdiv refine INPUT -o OUTPUT``: refine curves read from a file."""

from ..options import add_scheme_options, scheme_from_args


def register(sub):
    p = sub.add_parser("refine", help="refine the control points of a file")
    p.add_argument("input", help="input file (.csv, .json, ...); '-' reads CSV from stdin")
    p.add_argument("-o", "--output", required=True, help="output file; '-' writes to stdout")
    add_scheme_options(p)
    p.add_argument("--levels", "-n", type=int, required=True, help="number of subdivision steps")
    p.add_argument("--open", action="store_true", help="treat the points as an open polyline")
    p.add_argument("--boundary", default=None, help="open-curve ends: reflect (default) or trim")
    p.add_argument("--format", default=None, help="input format if not given by the extension")
    p.add_argument("--output-format", default=None, help="output format if not given by the extension")
    p.set_defaults(func=run)


def run(args):
    from ...io import read_document, write_document

    s = scheme_from_args(args)
    doc = read_document(args.input, args.format)
    refined = []
    for pts, closed in zip(doc.curves, doc.closed):
        refined.append(s.refine(pts, args.levels, closed=(not args.open) if closed is None else closed,
                                boundary=args.boundary))
    write_document(args.output, doc, refined, args.output_format)
    return 0
