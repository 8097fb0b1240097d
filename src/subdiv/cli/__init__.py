"""The ``subdiv`` command line.

Each module of :mod:`subdiv.cli.commands` adds one sub-command through its
``register(subparsers)`` function and is discovered automatically, so the
front ends stay independent.  Modules import heavy libraries inside their
handlers so that ``subdiv --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

from ..errors import SubdivError

EXIT_USAGE = 2
EXIT_ERROR = 1
EXIT_INTERNAL = 70


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, like every other error
        self.exit(EXIT_USAGE, f"subdiv: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__
    from . import commands

    parser = _Parser(prog="subdiv", description="Binary subdivision curves: design, refine, analyse.")
    parser.add_argument("--version", action="version", version=f"subdiv {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if not info.name.startswith("_"):
            importlib.import_module(f"{commands.__name__}.{info.name}").register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.func(args)
        return int(code or 0)
    except SubdivError as exc:
        print(f"subdiv: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("subdiv: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # never a traceback for users; SUBDIV_DEBUG=1 shows it
        if os.environ.get("SUBDIV_DEBUG"):
            raise
        print(f"subdiv: internal error: {type(exc).__name__}: {exc} (set SUBDIV_DEBUG=1 for details)",
              file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
