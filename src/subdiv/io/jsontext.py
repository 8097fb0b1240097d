"""JSON decoding whose every failure is one specific :class:`~subdiv.errors.SubdivError`.

Curve files, GeoJSON, grid files and the web API all read JSON from users;
they differ only in which error class they raise, what they name, and which
``json.loads`` hooks they pass.  ``json.loads`` can fail in three ways that
escape a plain ``except JSONDecodeError``: deep nesting (``RecursionError``)
and Python's integer digit limit or a raising hook (plain ``ValueError``).
Catching them here once keeps the four readers' messages identical.
"""

from __future__ import annotations

import json

__all__ = ["loads"]


def loads(text: str, error: type, where: str | None = None, **hooks):
    """``json.loads(text, **hooks)``, with failures raised as ``error("[where: ]malformed JSON: ...")``.

    Parameters
    ----------
    text : str
        The JSON document.
    error : type
        The :class:`~subdiv.errors.SubdivError` subclass to raise.
    where : str, optional
        What to name in the message (a file name); omitted when ``None``.
    **hooks
        Passed to :func:`json.loads` (``parse_float``, ``parse_constant``).

    Examples
    --------
    >>> from subdiv.errors import FormatError
    >>> loads('{"a": [1, 2.5]}', FormatError, "in.json")
    {'a': [1, 2.5]}
    >>> loads("[1,", FormatError, "in.json")
    Traceback (most recent call last):
        ...
    subdiv.errors.FormatError: in.json: malformed JSON: Expecting value (line 1, column 4)
    """
    prefix = "" if where is None else f"{where}: "
    try:
        return json.loads(text, **hooks)
    except json.JSONDecodeError as exc:
        raise error(f"{prefix}malformed JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})") from None
    except RecursionError:
        raise error(f"{prefix}malformed JSON: nested too deeply") from None
    except ValueError as exc:  # Python's 4300-digit integer limit, or a hook that refuses a value
        raise error(f"{prefix}malformed JSON: {exc}") from None
