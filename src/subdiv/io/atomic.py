"""Write-then-rename, so that output files are complete or absent."""

from __future__ import annotations

import os
import sys
import tempfile


def _umask() -> int:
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
    from ..errors import FormatError

    directory = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix=".subdiv-", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise FormatError(f"cannot write {path!r}: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(text.encode("utf-8") if isinstance(text, str) else text)
        # mkstemp makes private files; outputs get the permissions open() would give them
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):  # disk full, target is a directory ...
            raise FormatError(f"cannot write {path!r}: {exc.strerror or exc}") from None
        raise
