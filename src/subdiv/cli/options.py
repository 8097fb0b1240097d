"""Options shared by several sub-commands (scheme selection, output)."""

from __future__ import annotations

from ..errors import ParameterError


def add_scheme_options(p, required: bool = True, name_positional: bool = False) -> None:
    if name_positional:
        p.add_argument("name", nargs="?", metavar="NAME", help="scheme name (see 'subdiv schemes')")
    else:
        p.add_argument("--scheme", dest="name", default=None,
                       help="scheme name (see 'subdiv schemes')")
    p.add_argument("--param", "-p", action="append", default=[], metavar="K=V",
                   help="scheme parameter, e.g. w=1/16 or alpha=pi/6 (repeatable)")
    p.add_argument("--mask", default=None, metavar="TEXT",
                   help="a custom mask: 'c0,c1,...@start' or 'even: ... @e0; odd: ... @o0'")


def parse_params(items) -> dict:
    params = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ParameterError(f"--param expects K=V, got {item!r}")
        if key in params:
            raise ParameterError(f"parameter {key!r} given twice")
        params[key] = value.strip()
    return params


def scheme_from_args(args):
    """The scheme named on the command line (``--mask`` implies ``custom``)."""
    from .. import scheme

    params = parse_params(args.param)
    if args.mask is not None:
        if args.name not in (None, "custom"):
            raise ParameterError(f"--mask gives a custom mask; it cannot be combined with scheme {args.name!r}")
        params["mask"] = args.mask
        return scheme("custom", **params)
    if args.name is None:
        raise ParameterError("no scheme given (name a scheme or pass --mask)")
    return scheme(args.name, **params)
