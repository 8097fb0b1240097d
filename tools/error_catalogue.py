"""Regenerate the "Every message" section of docs/errors.md from the raise statements in src/subdiv.

Usage: ``python tools/error_catalogue.py`` rewrites the section; ``--check`` exits 1 if it is stale
(tests/test_error_catalogue.py runs the check, so the catalogue cannot drift from the code).
"""

from __future__ import annotations

import ast
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
DOC = ROOT / "docs" / "errors.md"
MARK = "## Every message, by type and module"
TYPES = ["UnknownSchemeError", "ParameterError", "MaskError", "PointsError", "LevelsError",
         "ResourceLimitError", "FormatError", "GeometryError", "RequestError", "SubdivError"]


def _text(node) -> str | None:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        parts = []
        for v in node.values:
            if isinstance(v, ast.Constant):
                parts.append(str(v.value))
            else:
                expr = ast.unparse(v.value)
                parts.append("{" + (expr if len(expr) <= 30 else "…") + "}")
        return "".join(parts)
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        a, b = _text(node.left), _text(node.right)
        return None if a is None or b is None else a + b
    return None


def collect() -> dict:
    found = defaultdict(lambda: defaultdict(set))
    for path in sorted(SRC.rglob("*.py")):
        tree = ast.parse(path.read_text(), str(path))
        for node in ast.walk(tree):
            if not isinstance(node, ast.Raise) or not isinstance(node.exc, ast.Call):
                continue
            f = node.exc.func
            name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else None
            if name not in TYPES or not node.exc.args:
                continue
            msg = _text(node.exc.args[0])
            if msg:
                found[name][path.relative_to(SRC).as_posix()].add(" ".join(msg.split()))
    return found


def render(found: dict) -> str:
    total = sum(len(m) for mods in found.values() for m in mods.values())
    out = [MARK, "",
           "Generated from the `raise` statements in `src/subdiv` by `tools/error_catalogue.py`;",
           f"`{{...}}` marks a value filled in at run time. {total} distinct messages; the classes and",
           "their messages are checked by the fuzz suites (docs/reliability.md), each class above must",
           "stay in this file (`tests/test_fuzz_corpus.py`), and `tests/test_error_catalogue.py` fails",
           "when this list is out of date.", ""]
    for t in TYPES:
        if t not in found:
            continue
        n = sum(len(m) for m in found[t].values())
        out += [f"### {t} ({n})", ""]
        for mod in sorted(found[t]):
            out.append(f"- `{mod}`")
            out += [f"  - `{m.replace('`', chr(39))}`" for m in sorted(found[t][mod])]
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def main(argv) -> int:
    text = DOC.read_text()
    head = text.split(MARK)[0]
    new = head + render(collect())
    if "--check" in argv:
        return 0 if new == text else 1
    DOC.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
