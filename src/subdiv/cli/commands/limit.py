"""``subdiv limit NAME INPUT --t T ...``: exact-stencil limit points (and tangents) at dyadic parameters."""

import json


def register(sub):
    from ..options import add_scheme_options

    p = sub.add_parser("limit", help="points (and tangents) of the limit curve at given parameters")
    add_scheme_options(p, name_positional=True)
    p.add_argument("--points", "-i", required=True, metavar="FILE",
                   help="control points, one curve (.csv or .json); control point m sits at t = m")
    p.add_argument("--t", nargs="+", required=True, metavar="T",
                   help="parameters; dyadic ones (1/2, 0.375) are exact, others (0.1, 1/3) are "
                        "evaluated at the nearest float, itself a dyadic rational")
    p.add_argument("--open", action="store_true", help="open polyline (parameters must stay inside)")
    p.add_argument("--tangent", action="store_true", help="also print f'(t)")
    p.add_argument("--json", action="store_true", help="JSON output")
    p.set_defaults(func=run)


def _nearest_dyadic(x):
    d = getattr(x, "denominator", 1)
    return x if isinstance(x, float) or d & (d - 1) == 0 else float(x)


def run(args):
    from ...io import read_points
    from ...limit import evaluate
    from ...numbers import parse_number
    from ..options import scheme_from_args

    s = scheme_from_args(args)
    P = read_points(args.points)
    ts = [_nearest_dyadic(parse_number(t)) for t in args.t]
    res = evaluate(P, s, ts, closed=not args.open, derivative=args.tangent)
    pts, tans = res if args.tangent else (res, None)
    if args.json:
        out = [{"t": str(t), "point": [float(x) for x in p]} for t, p in zip(args.t, pts)]
        if tans is not None:
            for o, d in zip(out, tans):
                o["tangent"] = [float(x) for x in d]
        print(json.dumps(out))
        return 0
    for k, (t, p) in enumerate(zip(args.t, pts)):
        line = f"t={t}: " + " ".join(repr(float(x)) for x in p)
        if tans is not None:
            line += "  tangent: " + " ".join(repr(float(x)) for x in tans[k])
        print(line)
    return 0
