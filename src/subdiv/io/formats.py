"""File formats by extension, each a reader and a writer of :class:`~subdiv.io.formats.Document`.

A document is a list of curves (float arrays) with an optional closed flag
per curve and whatever the format needs to write the refined curves back in
the same shape (``source``).  New formats (GeoJSON, SVG ...) register
themselves with :func:`register_format`; the modules of this package are
discovered automatically.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..errors import FormatError, PointsError
from .jsontext import loads

MAX_INPUT_BYTES = 512 * 1024 ** 2
FLOAT_MAX_INT = int(sys.float_info.max)  # JSON integers above this have no float64


@dataclass
class Document:
    """What a reader returns: the curves, their closed flags and the source to write back into.

    ``closed`` holds one entry per curve: True/False when the file says so,
    None when the caller decides.  ``source`` is format-specific (e.g. the
    parsed GeoJSON, so a writer can put refined coordinates back in place).

    Examples
    --------
    >>> doc = read_json('{"points": [[0, 0], [1, 0], [1, 1]], "closed": true}', "in.json")
    >>> doc.closed, doc.curves[0].shape
    ([True], (3, 2))
    """

    curves: list
    closed: list = field(default_factory=list)  # per curve: True/False, or None = caller decides
    source: Any = None


@dataclass(frozen=True)
class Format:
    """A file format: its name, a reader ``(text, name) -> Document`` and a writer.

    The writer takes ``(document, refined curves, options)`` and returns the
    file's text or bytes; either side may be None (a read-only or write-only
    format).

    Examples
    --------
    >>> f = format_for("curve.json")
    >>> f.name, f.read is read_json, f.write is write_json
    ('json', True, True)
    """

    name: str
    read: Callable[[str, str], Document] | None
    write: Callable[[Document, list, dict], str | bytes] | None


FORMATS: dict = {}


def register_format(ext: str, fmt: Format) -> None:
    """Make ``fmt`` the reader/writer of files ending in ``ext`` (case-insensitive).

    Parameters
    ----------
    ext : str
        The extension with its dot, e.g. ``".geojson"``.
    fmt : Format
        Name, reader and writer of the format; a later registration of the
        same extension replaces the earlier one.

    Examples
    --------
    >>> register_format(".CSV", FORMATS[".csv"])
    >>> format_for("points.csv").name
    'csv'
    """
    FORMATS[ext.lower()] = fmt


def format_for(path: str, fmt: str | None = None, purpose: str = "read") -> Format:
    """The format named ``fmt``, or the one of ``path``'s extension.

    Examples
    --------
    >>> format_for("points.json").name, format_for("-", "csv").name
    ('json', 'csv')
    >>> format_for("points.xyz")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    subdiv.errors.FormatError: cannot read file 'points.xyz': unknown format (known: ...); use a known extension or --format
    """
    _discover()
    key = (fmt if fmt else os.path.splitext(path)[1]).lower()
    if key and not key.startswith("."):
        key = "." + key
    if key not in FORMATS or getattr(FORMATS[key], purpose) is None:
        valid = ", ".join(sorted(k.lstrip(".") for k, f in FORMATS.items() if getattr(f, purpose)))
        what = f"file {path!r}" if not fmt else f"format {fmt!r}"
        raise FormatError(f"cannot {purpose} {what}: unknown format (known: {valid}); "
                          f"use a known extension or --format")
    return FORMATS[key]


_CHUNK = 1 << 20


def read_bytes_capped(path: str, cap: int = MAX_INPUT_BYTES) -> bytes:
    """All bytes of ``path`` (``"-"`` is stdin), refusing inputs over ``cap``.

    Reads in chunks: ``fh.read(cap + 1)`` would allocate the whole cap up front.
    """
    parts, total = [], 0
    try:
        fh = sys.stdin.buffer if path == "-" else open(path, "rb")
        try:
            while True:
                chunk = fh.read(_CHUNK)
                if not chunk:
                    break
                total += len(chunk)
                if total > cap:
                    raise FormatError(f"{path}: input larger than {cap // 1024 ** 2} MiB")
                parts.append(chunk)
        finally:
            if path != "-":
                fh.close()
    except OSError as exc:
        raise FormatError(f"cannot read {path!r}: {exc.strerror or exc}") from exc
    return b"".join(parts)


def decode_utf8(data: bytes, path: str) -> str:
    """``data`` as text (a UTF-8 byte-order mark is dropped), or :class:`FormatError` naming ``path``.

    Examples
    --------
    >>> decode_utf8(b"\\xef\\xbb\\xbf0,1", "in.csv")
    '0,1'
    >>> decode_utf8(b"\\xff", "in.csv")
    Traceback (most recent call last):
        ...
    subdiv.errors.FormatError: in.csv: not UTF-8 text (invalid start byte at byte 0)
    """
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FormatError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None


def _read_text(path: str) -> str:
    return decode_utf8(read_bytes_capped(path), path)


def read_document(path: str, fmt: str | None = None) -> Document:
    """Read ``path`` (``"-"`` is stdin) with the format of its extension or ``fmt``.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "curve.json")
    >>> _ = open(path, "w").write("[[0, 0], [2, 0], [2, 2]]")
    >>> read_document(path).curves[0].tolist()
    [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]
    """
    f = format_for(path, fmt if fmt or path != "-" else "csv", "read")
    return f.read(_read_text(path), path)


def write_document(path: str, doc: Document, curves: list, fmt: str | None = None, **options) -> None:
    """Serialise refined ``curves`` in the format of ``path`` and write it atomically.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> path = os.path.join(tempfile.mkdtemp(), "out.csv")
    >>> write_document(path, Document([]), [np.array([[0.5, 1.0], [2.0, 3.0]])])
    >>> open(path).read().split()
    ['0.5,1.0', '2.0,3.0']
    """
    from .atomic import write_text_atomic

    f = format_for(path, fmt if fmt or path != "-" else "csv", "write")
    write_text_atomic(path, f.write(doc, curves, options))


# -- CSV ---------------------------------------------------------------------
def _number(cell: str, where: str) -> float:
    try:
        v = float(cell)
    except ValueError:
        raise FormatError(f"{where}: not a number: {cell.strip()!r}") from None
    if not math.isfinite(v):
        raise PointsError(f"{where}: NaN or infinite coordinate {cell.strip()!r}")
    return v


def read_csv(text: str, name: str) -> Document:
    """``x,y[,z...]`` per line; an optional header line; ``#`` comments and blank lines ignored.

    Examples
    --------
    >>> read_csv("x,y\\n0,0\\n# a comment\\n1,2\\n", "in.csv").curves[0].tolist()
    [[0.0, 0.0], [1.0, 2.0]]
    """
    rows = []
    width = None
    reader = csv.reader(io.StringIO(text))
    try:
        for lineno, row in enumerate(reader, start=1):
            cells = [c.strip() for c in row]
            if not cells or all(c == "" for c in cells) or cells[0].startswith("#"):
                continue
            if not rows and width is None and not _looks_numeric(cells[0]):
                width = len(cells)  # header
                continue
            if width is None:
                width = len(cells)
            if len(cells) != width:
                raise FormatError(f"{name}, line {lineno}: {len(cells)} values, expected {width} "
                                  f"(every point needs the same number of coordinates)")
            rows.append([_number(c, f"{name}, line {lineno}") for c in cells])
    except csv.Error as exc:
        raise FormatError(f"{name}: malformed CSV: {exc}") from exc
    if not rows:
        raise PointsError(f"{name}: no points found")
    return Document([np.array(rows, dtype=np.float64)], [None])


def _looks_numeric(cell: str) -> bool:
    try:
        float(cell)
        return True
    except ValueError:
        return False


def _fmt(v: float) -> str:
    return repr(float(v))


def write_csv(doc: Document, curves: list, options: dict) -> str:
    """One curve as ``x,y[,z...]`` lines (CSV holds a single curve).

    Examples
    --------
    >>> import numpy as np
    >>> write_csv(Document([]), [np.array([[0.5, 1.0], [2.0, 3.0]])], {})
    '0.5,1.0\\n2.0,3.0\\n'
    """
    if len(curves) != 1:
        raise FormatError(f"CSV holds one curve; this input has {len(curves)} (use JSON or GeoJSON)")
    out = io.StringIO()
    for p in np.atleast_2d(curves[0].reshape(len(curves[0]), -1)):
        out.write(",".join(_fmt(v) for v in p) + "\n")
    return out.getvalue()


# -- JSON --------------------------------------------------------------------
def _points_from_json(data, where: str) -> np.ndarray:
    if not isinstance(data, list) or not data:
        raise PointsError(f"{where}: expected a non-empty list of points")
    width = None
    for i, p in enumerate(data):
        if not isinstance(p, list) or not p:
            raise FormatError(f"{where}: point {i} is not a list of coordinates")
        if width is None:
            width = len(p)
        if len(p) != width:
            raise PointsError(f"{where}: point {i} has {len(p)} coordinates, expected {width}")
        for v in p:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise FormatError(f"{where}: point {i} has a non-numeric coordinate {v!r}")
            if isinstance(v, int) and abs(v) > FLOAT_MAX_INT:
                raise PointsError(f"{where}: point {i} has a coordinate too large for float64")
            if not math.isfinite(v):
                raise PointsError(f"{where}: point {i} has a NaN or infinite coordinate")
    try:
        return np.array(data, dtype=np.float64)
    except OverflowError:
        raise PointsError(f"{where}: coordinate too large for float64") from None


def read_json(text: str, name: str) -> Document:
    """A list of points ``[[x, y], ...]``, or ``{"points": [...], "closed": bool}``.

    Examples
    --------
    >>> read_json("[[0, 0], [1, 0]]", "in.json").curves[0].tolist()
    [[0.0, 0.0], [1.0, 0.0]]
    >>> read_json('{"points": [[0, 0]], "closed": "yes"}', "in.json")
    Traceback (most recent call last):
        ...
    subdiv.errors.FormatError: in.json: 'closed' must be true or false
    """
    data = loads(text, FormatError, name, parse_constant=float)
    closed = None
    if isinstance(data, dict):
        if "points" not in data:
            raise FormatError(f"{name}: JSON object needs a 'points' list")
        closed = data.get("closed")
        if closed is not None and not isinstance(closed, bool):
            raise FormatError(f"{name}: 'closed' must be true or false")
        data = data["points"]
    return Document([_points_from_json(data, name)], [closed])


def write_json(doc: Document, curves: list, options: dict) -> str:
    """One curve as a list of points, several as a list of such lists.

    Examples
    --------
    >>> import numpy as np
    >>> write_json(Document([]), [np.array([[0.5, 1.0], [2.0, 3.0]])], {})
    '[[0.5, 1.0], [2.0, 3.0]]\\n'
    """
    lists = [c.reshape(len(c), -1).tolist() for c in curves]
    return json.dumps(lists[0] if len(lists) == 1 else lists) + "\n"


register_format(".csv", Format("csv", read_csv, write_csv))
register_format(".txt", Format("csv", read_csv, write_csv))
register_format(".json", Format("json", read_json, write_json))

_discovered = False


def _discover() -> None:
    global _discovered
    if not _discovered:
        _discovered = True
        import importlib
        import pkgutil

        from .. import io as pkg

        for info in pkgutil.iter_modules(pkg.__path__):
            if info.name not in ("formats", "atomic"):
                importlib.import_module(f"{pkg.__name__}.{info.name}")
