"""A small progress bar for long CLI work.

It draws on stderr only when stderr is a terminal and the user did not ask
for quiet; piped or CI output stays clean.  No dependency: the bar is a
single line rewritten with ``\\r``.
"""

from __future__ import annotations

import sys
import time


class Progress:
    """``with Progress(total, "demo") as bar: ... bar.advance()``.

    Parameters
    ----------
    total : int
        Number of steps.
    label : str
        Shown before the bar.
    enabled : bool, optional
        Force on or off; default: on iff stderr is a terminal.
    stream : file, optional
        Where to draw (default ``sys.stderr``).

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> with Progress(3, "demo", enabled=True, stream=out) as bar:
    ...     bar.advance()
    ...     bar.advance(5)  # clamped to the total
    >>> bar.done, "3/3" in out.getvalue(), out.getvalue().endswith("\\n")
    (3, True, True)
    """

    def __init__(self, total: int, label: str = "", enabled: bool | None = None, stream=None):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = enabled
        self.done = 0
        self._last = 0.0
        self._start = time.monotonic()

    def __enter__(self):
        self._draw(force=True)
        return self

    def __exit__(self, *exc):
        if self.enabled:
            self._draw(force=True)
            self.stream.write("\n")
            self.stream.flush()
        return False

    def advance(self, steps: int = 1, note: str = "") -> None:
        """Count ``steps`` more done (at most the total) and redraw, at most 20 times a second.

        Examples
        --------
        >>> bar = Progress(10, enabled=False)
        >>> bar.advance(4); bar.done
        4
        """
        self.done = min(self.done + steps, self.total)
        self._draw(note=note)

    def _draw(self, force: bool = False, note: str = "") -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last < 0.05 and self.done < self.total:
            return
        self._last = now
        width = 30
        filled = int(width * self.done / self.total)
        bar = "#" * filled + "-" * (width - filled)
        elapsed = now - self._start
        text = f"\r{self.label} [{bar}] {self.done}/{self.total} {elapsed:5.1f}s {note[:40]:<40}"
        self.stream.write(text)
        self.stream.flush()
