"""``subdiv analyze NAME``: the exact analysis report of a scheme (Markdown or JSON)."""

import json

from ..options import add_scheme_options, scheme_from_args


def register(sub):
    p = sub.add_parser("analyze", help="prove smoothness, reproduction and support of a scheme exactly")
    add_scheme_options(p, name_positional=True)
    p.add_argument("--max-L", type=int, default=8, dest="max_L",
                   help="largest L tried in ||(S_(n+1)/2)^L|| < 1 (default 8)")
    p.add_argument("--levels", type=int, default=4, help="levels reported for non-stationary schemes")
    p.add_argument("--json", action="store_true", help="JSON report (exact numbers as strings)")
    p.set_defaults(func=run)


def run(args):
    from ...analysis import analyze

    report = analyze(scheme_from_args(args), max_L=args.max_L, levels=args.levels)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        print(report.to_markdown(), end="")
    return 0
