"""A tiny document model (headings, paragraphs, tables, figures) rendered as Markdown and as one HTML page.

The HTML page is self-contained: PNG figures are embedded as base64 data
URIs, so the file can be mailed or opened anywhere.  The Markdown file links
the PNGs by relative path, so it works next to the figures it was written
with.  Text is plain; `backticks` become code in both outputs.
"""

from __future__ import annotations

import base64
import html
import os
import re
from dataclasses import dataclass, field

__all__ = ["Document", "Table"]


@dataclass
class Table:
    """A table: column headers and rows of cells (converted with ``str``)."""

    headers: list
    rows: list
    caption: str = ""


@dataclass
class Document:
    """An ordered list of blocks; see :meth:`heading`, :meth:`para`, :meth:`table`, :meth:`figure`.

    Examples
    --------
    >>> d = Document("Demo")
    >>> d.heading("Numbers"); d.table(["n", "n^2"], [[2, 4], [3, 9]])
    >>> print(d.to_markdown().splitlines()[4])
    | n | n^2 |
    """

    title: str
    blocks: list = field(default_factory=list)

    def heading(self, text: str, level: int = 2) -> None:
        self.blocks.append(("heading", level, text))

    def para(self, text: str) -> None:
        self.blocks.append(("para", text))

    def unavailable(self, what: str, why: str) -> None:
        """A clearly marked placeholder for a part whose code is not available."""
        self.blocks.append(("unavailable", what, why))

    def table(self, headers, rows, caption: str = "") -> None:
        self.blocks.append(("table", Table(list(headers), [list(r) for r in rows], caption)))

    def figure(self, path: str, caption: str) -> None:
        """A PNG figure; ``path`` relative to the report's directory."""
        self.blocks.append(("figure", path, caption))

    def tables(self) -> list:
        return [b[1] for b in self.blocks if b[0] == "table"]

    # -- Markdown -------------------------------------------------------------------
    def to_markdown(self) -> str:
        out = [f"# {self.title}", ""]
        for b in self.blocks:
            kind = b[0]
            if kind == "heading":
                out += ["#" * b[1] + " " + b[2], ""]
            elif kind == "para":
                out += [b[1], ""]
            elif kind == "unavailable":
                out += [f"> **Not available:** {b[1]} — {b[2]}", ""]
            elif kind == "table":
                t = b[1]
                if t.caption:
                    out += [f"*{t.caption}*", ""]
                out.append("| " + " | ".join(_md_cell(h) for h in t.headers) + " |")
                out.append("|" + "---|" * len(t.headers))
                out += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in t.rows]
                out.append("")
            elif kind == "figure":
                out += [f"![{b[2]}]({b[1]})", "", f"*{b[2]}*", ""]
        return "\n".join(out).rstrip() + "\n"

    # -- HTML -------------------------------------------------------------------------
    def to_html(self, base_dir: str) -> str:
        """One HTML page; figures are read from ``base_dir`` and embedded."""
        body = [f"<h1>{_inline(self.title)}</h1>"]
        for b in self.blocks:
            kind = b[0]
            if kind == "heading":
                body.append(f"<h{b[1]}>{_inline(b[2])}</h{b[1]}>")
            elif kind == "para":
                body.append(f"<p>{_inline(b[1])}</p>")
            elif kind == "unavailable":
                body.append(f'<p class="na"><strong>Not available:</strong> {_inline(b[1])} — {_inline(b[2])}</p>')
            elif kind == "table":
                t = b[1]
                cap = f"<caption>{_inline(t.caption)}</caption>" if t.caption else ""
                head = "".join(f"<th>{_inline(str(h))}</th>" for h in t.headers)
                rows = "".join("<tr>" + "".join(f"<td>{_inline(str(c))}</td>" for c in r) + "</tr>" for r in t.rows)
                body.append(f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
            elif kind == "figure":
                with open(os.path.join(base_dir, b[1]), "rb") as fh:
                    data = base64.b64encode(fh.read()).decode("ascii")
                body.append(f'<figure><img alt="{html.escape(b[2])}" src="data:image/png;base64,{data}">'
                            f"<figcaption>{_inline(b[2])}</figcaption></figure>")
        return _PAGE.format(title=html.escape(self.title), body="\n".join(body))


def _md_cell(c) -> str:
    return str(c).replace("|", "\\|").replace("\n", " ")


def _inline(text: str) -> str:
    parts = re.split(r"`([^`]*)`", str(text))
    return "".join(f"<code>{html.escape(p)}</code>" if i % 2 else html.escape(p) for i, p in enumerate(parts))


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 70rem; margin: 2rem auto; padding: 0 1rem; line-height: 1.45; }}
table {{ border-collapse: collapse; margin: 1rem 0; font-size: 0.9rem; }}
th, td {{ border: 1px solid #bbb; padding: 0.25rem 0.5rem; text-align: left; vertical-align: top; }}
th {{ background: #eef; }}
caption {{ caption-side: top; font-style: italic; text-align: left; padding-bottom: 0.3rem; }}
figure {{ margin: 1.5rem 0; }}
img {{ max-width: 100%; height: auto; border: 1px solid #ddd; }}
figcaption {{ font-style: italic; font-size: 0.9rem; }}
.na {{ background: #fff3cd; border-left: 4px solid #e0a800; padding: 0.5rem; }}
code {{ background: #f4f4f4; padding: 0 0.2rem; }}
</style>
</head>
<body>
{body}
</body>
</html>
"""
