"""Reading and writing proof traces: the one place where trace files are touched.

A trace is JSON Lines (gzip when the file name ends in ``.gz``): one header record,
then one event per line with a contiguous ``seq`` starting at 1, the last of type
``end``.  The format is specified by ``traces/trace.schema.json`` and documented in
``docs/trace-format.md``.  Writing is streamed and flushed per record, so a run
that stops early leaves a visibly truncated trace (no ``end``) rather than nothing;
under :func:`.signals.deferred_interrupts` a Ctrl-C never lands in the middle of a
record, so an interrupted gzip trace is still a well-formed gzip file.  Which files may
be read or written at all (no folder, named pipe or device) is :mod:`.files`.
"""

from __future__ import annotations

import gzip
import io
import json
import re
import zlib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import IO, Any

from graspcert.traces.files import not_regular
from graspcert.traces.signals import whole_record

FORMAT = "graspcert-trace"
VERSION = 1

Record = dict[str, Any]
Observer = Callable[[Record], None]


class TraceError(ValueError):
    """A trace file that cannot be read as a trace; the message names the line."""


def schema() -> dict[str, Any]:
    """The JSON Schema of one trace record (header or event)."""
    here = resources.files(__package__ or "graspcert.traces")
    text = here.joinpath("trace.schema.json").read_text("utf-8")
    out: dict[str, Any] = json.loads(text)
    return out


def encode(record: Record) -> str:
    """The canonical one-line encoding: key order as built, no spaces."""
    return json.dumps(record, separators=(",", ":"), ensure_ascii=True, allow_nan=False)


def _open_write(path: Path) -> IO[str]:
    if path.name.endswith(".gz"):
        raw = open(path, "wb")  # noqa: SIM115 - closed by the wrapper
        gz = gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0)
        return io.TextIOWrapper(gz, encoding="utf-8", newline="\n")
    return open(path, "w", encoding="utf-8", newline="\n")


def header_record(fields: Record) -> Record:
    """The header record (line 1 of a trace) that :meth:`TraceWriter.header` writes."""
    return {"type": "header", "format": FORMAT, "version": VERSION, **fields}


class TraceWriter:
    """Streams records to a file (or nowhere) and to observers, numbering events."""

    def __init__(self, path: str | Path | None = None, observers: Sequence[Observer] = ()):
        self.path = Path(path) if path is not None else None
        self._out: IO[str] | None = _open_write(self.path) if self.path is not None else None
        self._observers = list(observers)
        self.seq = 0

    def header(self, fields: Record) -> None:
        self._write(header_record(fields))

    def emit(self, kind: str, **fields: Any) -> None:
        """One event: ``{"seq": n, "type": kind, ...fields}``."""
        self.seq += 1
        self._write({"seq": self.seq, "type": kind, **fields})

    def _write(self, record: Record) -> None:
        if self._out is not None:
            line = encode(record) + "\n"
            with whole_record():
                self._out.write(line)
                self._out.flush()
        for obs in self._observers:
            obs(record)

    def close(self) -> None:
        if self._out is not None:
            out, self._out = self._out, None
            with whole_record():
                out.close()

    def __enter__(self) -> TraceWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# ------------------------------------------------------------------ reading


@dataclass(frozen=True)
class BadLine:
    """A line of a trace file that is not a record.

    ``fatal``: nothing after it can be read (a corrupt or truncated gzip stream, a read
    error, an incomplete last line): the trace is truncated there.
    """

    line: int
    reason: str
    fatal: bool = False


class _Unreadable(Exception):
    """The byte stream cannot go on (the reason is the message)."""


_CHUNK = 1 << 16


def _gzip_fault(e: zlib.error) -> str:
    if "check" in str(e):  # "incorrect data check", "incorrect length check"
        return "unreadable (the gzip checksum does not match: the file is damaged)"
    return "unreadable (corrupt gzip data)"


def _gunzip(f: IO[bytes]) -> Iterator[bytes]:
    """The decompressed bytes of a gzip file, as far as they can be decompressed.

    Unlike :mod:`gzip`, this gives every byte before a corrupt or truncated end (an
    interrupted or killed writer), then raises :class:`_Unreadable`.
    """
    d = zlib.decompressobj(wbits=31)
    started = False  # input given to the current gzip member
    while True:
        try:
            raw = f.read(_CHUNK)
        except OSError as e:
            raise _Unreadable(f"unreadable ({e.strerror or e.__class__.__name__})") from None
        if not raw:
            break
        while raw:
            started = True
            before = d.copy()
            try:
                out = d.decompress(raw)
            except zlib.error:  # again byte by byte, to give all that comes before the fault
                d = before
                for i in range(len(raw)):
                    try:
                        out = d.decompress(raw[i : i + 1])
                    except zlib.error as e:
                        raise _Unreadable(_gzip_fault(e)) from None
                    if out:
                        yield out
                raise _Unreadable("unreadable (corrupt gzip data)") from None
            if out:
                yield out
            if d.eof:  # a member ended; another may follow
                raw = d.unused_data
                d = zlib.decompressobj(wbits=31)
                started = False
            else:
                raw = b""
    if started:
        tail = d.flush()
        if tail:
            yield tail
        raise _Unreadable("unreadable (the gzip data ends early: the file is truncated)")


def _raw_lines(f: IO[bytes], gz: bool) -> Iterator[bytes]:
    """The lines of the file, each with its ``\\n`` (the last one may lack it)."""
    if not gz:
        try:
            yield from f
        except OSError as e:
            raise _Unreadable(f"unreadable ({e.strerror or e.__class__.__name__})") from None
        return
    buf = b""
    for chunk in _gunzip(f):
        buf += chunk
        if b"\n" not in chunk:
            continue
        *lines, buf = buf.split(b"\n")
        for ln in lines:
            yield ln + b"\n"
    if buf:
        yield buf


_HEADER_START = re.compile(rb'\s*\{[^\n]*"format"\s*:\s*"' + FORMAT.encode() + rb'"')


def starts_as_trace(path: str | Path, limit: int = _CHUNK) -> bool:
    """Whether a regular file begins as a trace: its first line (plain or gzip) opens a
    JSON object naming ``"format": "graspcert-trace"`` within ``limit`` bytes.  A
    truncated or damaged trace still counts; nothing more than ``limit`` is read."""
    try:
        with open(path, "rb") as f:
            gz = f.read(2) == b"\x1f\x8b"
            f.seek(0)
            head = b""
            chunks = _gunzip(f) if gz else iter(lambda: f.read(limit), b"")
            try:
                for chunk in chunks:
                    head += chunk
                    if len(head) >= limit or b"\n" in head:
                        break
            except _Unreadable:
                pass
    except OSError:
        return False
    return _HEADER_START.match(head[:limit]) is not None


def _parse(raw: bytes) -> Record | str:
    """A record, or the reason the line is not one."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return "unreadable (binary or not UTF-8)"
    try:
        rec = json.loads(text)
    except RecursionError:
        return "not valid JSON (nested too deeply)"
    except json.JSONDecodeError:
        return "not valid JSON"
    except ValueError:  # e.g. an integer of more than sys.get_int_max_str_digits() digits
        return "not valid JSON (a number too long to read)"
    if not isinstance(rec, dict):
        return "not a JSON object"
    return rec


def scan_trace(path: str | Path) -> Iterator[Record | BadLine]:
    """Yield the records of a trace file in order (header first), and a :class:`BadLine`
    for each line that is not a record, going on after it when it can.

    Raises :class:`TraceError` when the file cannot be opened, holds no record, or its
    first line is not a trace header (there is then nothing to read).  Checks no
    semantics (that is the verifier's job).
    """
    p = Path(path)
    why = not_regular(p)
    if why is not None:  # a FIFO or a device would block, or never end
        raise TraceError(f"{p}: {why}")
    try:
        f = open(p, "rb")  # noqa: SIM115 - closed below
    except OSError as e:
        raise TraceError(f"{p}: cannot read the file ({e.strerror or 'error'})") from None
    with f:
        try:
            gz = f.read(2) == b"\x1f\x8b"
            f.seek(0)
        except OSError as e:
            raise TraceError(f"{p}: cannot read the file ({e.strerror or 'error'})") from None
        line_no = 0
        header = False
        lines = _raw_lines(f, gz)
        while True:
            try:
                raw = next(lines, None)
            except _Unreadable as e:
                if not header:
                    raise TraceError(f"{p}: line {line_no + 1}: {e}") from None
                yield BadLine(line_no + 1, str(e), fatal=True)
                return
            if raw is None:
                break
            line_no += 1
            if not raw.strip():
                continue
            rec = _parse(raw)
            if not header:
                if isinstance(rec, str):
                    raise TraceError(f"{p}: line {line_no}: {rec}")
                if rec.get("type") != "header" or rec.get("format") != FORMAT:
                    raise TraceError(f"{p}: line {line_no}: not a {FORMAT} header")
                header = True
            if isinstance(rec, str):
                if not raw.endswith(b"\n"):  # an unfinished last line: a cut-off file
                    yield BadLine(line_no, f"{rec}: an incomplete last line (the file is "
                                  "truncated)", fatal=True)
                    return
                yield BadLine(line_no, rec)
                continue
            yield rec
        if not header:
            raise TraceError(f"{p}: empty file, not a trace")


def read_trace(path: str | Path) -> Iterator[Record]:
    """Yield the records of a trace file in order (header first).

    Raises :class:`TraceError` naming the line for anything that is not a JSON
    object per line; it checks no semantics (that is the verifier's job).
    :func:`scan_trace` reads on past such lines instead.
    """
    p = Path(path)
    for item in scan_trace(p):
        if isinstance(item, BadLine):
            raise TraceError(f"{p}: line {item.line}: {item.reason}")
        yield item


def read_all(path: str | Path) -> list[Record]:
    return list(read_trace(path))


def write_all(path: str | Path, records: Sequence[Record]) -> None:
    """Write records verbatim (used by tests and tools that rewrite traces)."""
    p = Path(path)
    with _open_write(p) as out:
        for r in records:
            out.write(encode(r) + "\n")


def iter_events(records: Sequence[Record] | Iterator[Record]) -> Iterator[Record]:
    for r in records:
        if r.get("type") != "header":
            yield r
