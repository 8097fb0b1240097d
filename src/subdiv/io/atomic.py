"""Write-then-rename, so that output files are complete or absent."""

from __future__ import annotations

import os
import sys
import tempfile

from ..errors import FormatError


def current_umask() -> int:
    """The process umask, read without changing it (``os.umask`` can only set it)."""
    # Reading it from /proc avoids the process-wide umask(0) window that would race other threads.
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _cannot_write(path: str, exc: OSError) -> FormatError:
    return FormatError(f"cannot write {path!r}: {exc.strerror or exc}")


def _abandon(tmp: str, path: str, exc: BaseException) -> None:
    """Remove ``tmp`` after a failure; an OSError becomes the one-line FormatError (others propagate)."""
    discard(tmp)
    if isinstance(exc, OSError):
        raise _cannot_write(path, exc) from None


def write_text_atomic(path: str, text: str | bytes) -> None:
    """Write ``text`` to ``path`` (``"-"`` is stdout) all at once.

    The data goes to a temporary file in the target directory, which is
    renamed over ``path`` only once it is completely written.

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> write_text_atomic(os.path.join(d, "out.txt"), "hello\\n")
    >>> os.listdir(d), open(os.path.join(d, "out.txt")).read()
    (['out.txt'], 'hello\\n')
    """
    if path == "-":
        if isinstance(text, bytes):
            sys.stdout.buffer.write(text)
        else:
            sys.stdout.write(text)
        sys.stdout.flush()
        return
    fd, tmp = temporary_beside(path)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(text.encode("utf-8") if isinstance(text, str) else text)
    except BaseException as exc:
        _abandon(tmp, path, exc)  # disk full ...
        raise
    publish(tmp, path)


def temporary_beside(path: str, suffix: str = ".tmp") -> tuple:
    """An open descriptor and the name of an empty private file in ``path``'s directory.

    Being beside ``path`` (same file system) is what makes :func:`publish` a
    single atomic rename.

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> fd, tmp = temporary_beside(os.path.join(d, "out.csv"))
    >>> os.close(fd)
    >>> os.path.dirname(tmp) == d, os.path.basename(tmp).startswith(".subdiv-")
    (True, True)
    >>> temporary_beside(os.path.join(d, "missing", "out.csv"))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    subdiv.errors.FormatError: cannot write '...out.csv': No such file or directory
    """
    directory = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix=".subdiv-", suffix=suffix, dir=directory)
    except OSError as exc:
        raise _cannot_write(path, exc) from None
    return fd, tmp


def publish(tmp: str, path: str) -> None:
    """Rename the finished ``tmp`` over ``path``; on failure ``tmp`` is removed.

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> fd, tmp = temporary_beside(os.path.join(d, "out.txt"))
    >>> os.close(fd)
    >>> publish(tmp, os.path.join(d, "out.txt"))
    >>> os.listdir(d)
    ['out.txt']
    """
    try:
        # mkstemp makes private files; outputs get the permissions open() would give them
        os.chmod(tmp, 0o666 & ~current_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        _abandon(tmp, path, exc)  # the target is a directory, read-only ...
        raise


def discard(tmp: str) -> None:
    """Remove a temporary file that will not be published; a missing one is fine.

    Examples
    --------
    >>> discard("/nonexistent/.subdiv-x.tmp")
    """
    try:
        os.unlink(tmp)
    except OSError:
        pass
