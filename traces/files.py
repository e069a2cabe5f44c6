"""Which files graspcert reads or writes at all, and reading a text file in words.

Every file graspcert reads (scenario, URDF, trace, campaign spec) or writes must be a
regular file or a symbolic link to one: :func:`not_regular` says why a folder, a named
pipe or a device is not (reading one may block or never end), before it is opened.
:func:`file_text` reads the text inputs (scenario, campaign spec, URDF) with that check
and read errors in words.  Traces themselves are read and written by :mod:`.io` only.
The verifier has its own copy of the check (it shares no code with this package).
Only the standard library.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path


def not_regular(path: str | Path) -> str | None:
    """Why ``path`` is no file to read or write, in words (a folder, a named pipe, a
    device: reading one may block or never end), or None for a regular file, a symbolic
    link to one, or a name that does not exist (opening it says why)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a directory"
    kind = ("a named pipe (FIFO)" if stat.S_ISFIFO(mode) else "a character device"
            if stat.S_ISCHR(mode) else "a block device" if stat.S_ISBLK(mode)
            else "a socket" if stat.S_ISSOCK(mode) else "not a file")
    return f"{kind}, not a regular file"


class FileProblem(ValueError):
    """A file that cannot be read as text; the message says why in words, without the path."""


def file_text(path: str | Path) -> str:
    """The UTF-8 text of a regular file (scenario, campaign spec, URDF).

    Raises :class:`FileProblem` for a folder, a named pipe or a device (refused before
    opening: reading one may block or never end), a file that cannot be read, or text
    that is not UTF-8.
    """
    why = not_regular(path)
    if why is not None:
        raise FileProblem(why)
    try:
        return Path(path).read_bytes().decode("utf-8")  # as written: no newline translation
    except OSError as e:
        raise FileProblem(f"cannot read the file ({e.strerror or 'read error'})") from None
    except UnicodeDecodeError:
        raise FileProblem("cannot read the file (not UTF-8 text)") from None
