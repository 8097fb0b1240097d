"""``subdiv schemes``: list the registry."""

import json


def register(sub):
    p = sub.add_parser("schemes", help="list the available schemes and their parameters")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


def run(args):
    from ... import schemes

    items = schemes()
    if args.json:
        print(json.dumps(items, indent=2))
        return 0
    width = max(len(s["name"]) for s in items)
    for s in items:
        params = ", ".join(f"{p['name']}={p['default']}" for p in s["params"] if p["default"] != "None")
        print(f"{s['name']:<{width}}  {s['summary']}" + (f"  [{params}]" if params else ""))
    return 0
