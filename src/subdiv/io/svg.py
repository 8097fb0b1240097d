"""SVG output of refined curves, and of their control polygons on request.

For designers who take curves into a drawing program.  The y axis points up
as in the data (SVG's points down, so the drawing is flipped by a
transform, not by changing coordinates); only x and y are drawn.  Strokes
keep a fixed width whatever the zoom (``vector-effect``).  Write-only.
"""

from __future__ import annotations

import numpy as np

from ..errors import FormatError
from .formats import Document, Format, register_format


def _n(v) -> str:
    return repr(float(v))  # shortest text that reads back as the same float


def _path(points, closed: bool) -> str:
    xy = np.asarray(points, dtype=float)
    cmds = [f"{'M' if i == 0 else 'L'}{_n(x)} {_n(y)}" for i, (x, y) in enumerate(xy[:, :2])]
    return " ".join(cmds) + (" Z" if closed else "")


def write_svg(doc: Document, curves: list, options: dict) -> str:
    """One ``<path>`` per curve; ``options["control"]`` adds the control polygons (dashed) and points.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    >>> svg = write_svg(Document([square], [True]), [square], {"control": True})
    >>> svg.count("<path"), svg.count("<circle"), "Z" in svg  # curve + control polygon, 4 points, closed
    (2, 4, True)
    """
    control = bool(options.get("control"))
    if not curves:
        raise FormatError("nothing to draw: the input has no curves")
    for c in curves:
        if np.asarray(c).ndim != 2 or np.asarray(c).shape[1] < 2:
            raise FormatError("SVG needs 2-D points (x, y); this input has 1 coordinate per point")
    closed = [bool(doc.closed[k]) if k < len(doc.closed) and doc.closed[k] is not None
              else bool(options.get("closed", False)) for k in range(len(curves))]
    drawn = list(curves) + (list(doc.curves) if control else [])
    allxy = np.vstack([np.asarray(c, dtype=float)[:, :2] for c in drawn])
    lo, hi = allxy.min(axis=0), allxy.max(axis=0)
    size = float(max(hi - lo)) or 1.0
    pad = 0.05 * size
    x0, y0 = lo - pad
    w, h = (hi - lo) + 2 * pad
    w, h = (w or size), (h or size)
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{_n(x0)} {_n(-(y0 + h))} {_n(w)} {_n(h)}" '
           f'width="800" height="{800 * h / w:.0f}">',
           '<g transform="scale(1,-1)" fill="none" stroke-linejoin="round" stroke-linecap="round">']
    if control:
        r = size / 200
        out.append('<g class="control" stroke="#999999" stroke-width="1" stroke-dasharray="4 3">')
        for pts, cl in zip(doc.curves, closed):
            out.append(f'<path vector-effect="non-scaling-stroke" d="{_path(pts, cl)}"/>')
        out.append('</g><g class="control-points" fill="#999999" stroke="none">')
        for pts in doc.curves:
            for x, y in np.asarray(pts, dtype=float)[:, :2]:
                out.append(f'<circle cx="{_n(x)}" cy="{_n(y)}" r="{_n(r)}"/>')
        out.append("</g>")
    out.append('<g class="curves" stroke="#1f4e9c" stroke-width="2">')
    for pts, cl in zip(curves, closed):
        out.append(f'<path vector-effect="non-scaling-stroke" d="{_path(pts, cl)}"/>')
    out += ["</g>", "</g>", "</svg>", ""]
    return "\n".join(out)


register_format(".svg", Format("svg", None, write_svg))
