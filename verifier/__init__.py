"""graspcert's independent trace verifier: is this run a correct execution of the paper's
Algorithm, and is its final claim proved?

The producer is untrusted; the verifier reads its proof trace in one streaming pass,
makes local checks only (one function per invariant, in the kernel
:mod:`graspcert.verifier.kernel`; ground truth in :mod:`graspcert.verifier.truth`; the driver in
:mod:`graspcert.verifier.checker`), and never patches or guesses.  It imports nothing from
the producer (``reference``), the trace tools (``traces``), ``graspcert`` or
``scenarios``.

    from graspcert import verifier
    report = verifier.check("run.trace.jsonl")
    if not report.accepted:
        for v in report.violations:
            print(v.invariant, v.seq, v.message)

See docs/verifier.md (use) and docs/invariants.md (what is checked, and why).
"""

from __future__ import annotations

import contextlib
import gc
import gzip
import os
import stat
import zlib
from collections.abc import Iterable, Iterator
from typing import IO

from graspcert.verifier.checker import Checker
from graspcert.verifier.kernel import INVARIANTS
from graspcert.verifier.records import UnusableTrace
from graspcert.verifier.report import Report, Violation

__all__ = ["INVARIANTS", "Report", "UnusableTrace", "Violation", "check", "check_lines"]

GZIP_MAGIC = b"\x1f\x8b"


def check_lines(lines: Iterable[str], *, world: bool = True) -> Report:
    """Check a trace given as its lines (header first).  Raises UnusableTrace."""
    with cycles_paused():
        checker = Checker(world=world)
        for line in lines:
            checker.feed(line)
        report = checker.finish()
        del checker  # freed before the collector resumes (cycles_paused)
    return report


def check(path: str | os.PathLike[str], *, world: bool = True) -> Report:
    """Check a trace file (JSON Lines, or gzip-compressed: detected by its magic bytes).

    Raises :class:`UnusableTrace` when the file cannot be read or is not a trace.
    """
    p = os.fspath(path)
    why = _not_regular(p)
    if why is not None:  # a FIFO would block the open, a device never end
        raise UnusableTrace(f"{p}: {why}")
    try:
        f = open(p, "rb")  # noqa: SIM115 - closed below
    except OSError as e:
        raise UnusableTrace(f"{p}: cannot read the file ({e.strerror or e.__class__.__name__})") \
            from None
    with f:
        try:
            magic = f.read(2)
            f.seek(0)
        except OSError as e:
            raise UnusableTrace(f"{p}: cannot read the file ({e.strerror or 'error'})") from None
        stream: Iterable[bytes] = f
        if magic == GZIP_MAGIC:
            why = _gzip_damage(f)
            if why is not None:
                raise UnusableTrace(f"{p}: {why}")
            f.seek(0)
            stream = gzip.GzipFile(fileobj=f, mode="rb")
        with cycles_paused():
            checker = Checker(world=world)
            _feed(checker, stream)
            report = checker.finish()
            del checker  # freed before the collector resumes (cycles_paused)
    return report


@contextlib.contextmanager
def cycles_paused() -> Iterator[None]:
    """Python's cycle collector paused for the pass, as it was after.  The pass makes no
    reference cycles (reference counting frees each event's objects), but the collector
    would run every few hundred allocations and now and then walk every live object:
    a fifth of the CPU on a trace of long lists (docs/verifier.md).  The callers finish
    and free the pass's state inside the block: every object still alive when the
    collector resumes is one its next collection walks (benchmarks/gc_pause_bench.py)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _gzip_damage(f: IO[bytes]) -> str | None:
    """Why a gzip file cannot be read as a trace, or None.  A damaged byte garbles
    every line after it, which the checks would list one by one, but gzip itself tells
    only at its end (the CRC) or when the deflate stream breaks: so the whole stream is
    decompressed first.  A file cut short is None here: it is read as far as it goes,
    and the trace then lacks its end record."""
    try:
        with gzip.GzipFile(fileobj=f, mode="rb") as z:
            while z.read(1 << 20):
                pass
    except EOFError:
        return None
    except (gzip.BadGzipFile, zlib.error) as e:
        return (f"corrupt gzip data ({e}): a damaged byte garbles every line after it, so "
                "no part of the trace can be trusted")
    except OSError as e:
        return f"cannot read the file ({e.strerror or 'error'})"
    return None


def _not_regular(p: str) -> str | None:
    """Why ``p`` is no file to read, in words, or None (a regular file, a link to one, or
    a name whose open says what is wrong).  The producer's reader has its own copy
    (``traces.io.not_regular``): the verifier shares no code with it."""
    try:
        mode = os.stat(p).st_mode
    except OSError:
        return None
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a directory"
    kind = {stat.S_IFIFO: "a named pipe (FIFO)", stat.S_IFCHR: "a character device",
            stat.S_IFBLK: "a block device", stat.S_IFSOCK: "a socket"}
    return f"{kind.get(stat.S_IFMT(mode), 'not a file')}, not a regular file"


def _feed(checker: Checker, stream: Iterable[bytes]) -> None:
    """Decode line by line; a broken stream or a line that is not UTF-8 is reported."""
    it = iter(stream)
    while True:
        try:
            raw = next(it)
        except StopIteration:
            return
        except (OSError, EOFError, zlib.error) as e:
            checker.broken(f"unreadable ({_why(e)})")
            return
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            checker.undecodable("not UTF-8 text (binary data?)")
            continue
        checker.feed(text)


def _why(e: BaseException) -> str:
    if isinstance(e, gzip.BadGzipFile | zlib.error):
        return "corrupt gzip data"
    if isinstance(e, EOFError):
        return "the gzip stream ends early"
    return str(e) or e.__class__.__name__
