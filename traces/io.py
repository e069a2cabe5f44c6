"""Reading and writing proof traces: the one place where trace files are touched.

A trace is JSON Lines (gzip when the file name ends in ``.gz``): one header record,
then one event per line with a contiguous ``seq`` starting at 1, the last of type
``end``.  The format is specified by ``traces/trace.schema.json`` and documented in
``docs/trace-format.md``.  Writing is streamed and flushed per record, so a run
that stops early leaves a visibly truncated trace (no ``end``) rather than nothing.
"""

from __future__ import annotations

import gzip
import io
import json
from collections.abc import Callable, Iterator, Sequence
from importlib import resources
from pathlib import Path
from typing import IO, Any

FORMAT = "graspcert-trace"
VERSION = 1

Record = dict[str, Any]
Observer = Callable[[Record], None]


class TraceError(ValueError):
    """A trace file that cannot be read as a trace; the message names the line."""


def schema() -> dict[str, Any]:
    """The JSON Schema of one trace record (header or event)."""
    text = resources.files("traces").joinpath("trace.schema.json").read_text("utf-8")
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


class TraceWriter:
    """Streams records to a file (or nowhere) and to observers, numbering events."""

    def __init__(self, path: str | Path | None = None, observers: Sequence[Observer] = ()):
        self.path = Path(path) if path is not None else None
        self._out: IO[str] | None = _open_write(self.path) if self.path is not None else None
        self._observers = list(observers)
        self.seq = 0

    def header(self, fields: Record) -> None:
        self._write({"type": "header", "format": FORMAT, "version": VERSION, **fields})

    def emit(self, kind: str, **fields: Any) -> None:
        """One event: ``{"seq": n, "type": kind, ...fields}``."""
        self.seq += 1
        self._write({"seq": self.seq, "type": kind, **fields})

    def _write(self, record: Record) -> None:
        if self._out is not None:
            self._out.write(encode(record) + "\n")
            self._out.flush()
        for obs in self._observers:
            obs(record)

    def close(self) -> None:
        if self._out is not None:
            self._out.close()
            self._out = None

    def __enter__(self) -> TraceWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _open_read(path: Path) -> IO[str]:
    with open(path, "rb") as f:
        magic = f.read(2)
    if magic == b"\x1f\x8b":
        return io.TextIOWrapper(gzip.open(path, "rb"), encoding="utf-8")
    return open(path, encoding="utf-8")


def read_trace(path: str | Path) -> Iterator[Record]:
    """Yield the records of a trace file in order (header first).

    Raises :class:`TraceError` naming the line for anything that is not a JSON
    object per line; it checks no semantics (that is the verifier's job).
    """
    p = Path(path)
    try:
        f = _open_read(p)
    except OSError as e:
        raise TraceError(f"{p}: cannot read the file ({e.__class__.__name__})") from None
    with f:
        line_no = 0
        try:
            for line_no, line in enumerate(f, start=1):
                if not line.strip():
                    continue
                try:
                    rec = json.loads(line)
                except (json.JSONDecodeError, RecursionError):
                    raise TraceError(f"{p}: line {line_no}: not valid JSON") from None
                if not isinstance(rec, dict):
                    raise TraceError(f"{p}: line {line_no}: not a JSON object")
                if line_no == 1 and (rec.get("type") != "header" or rec.get("format") != FORMAT):
                    raise TraceError(f"{p}: line 1: not a {FORMAT} header")
                yield rec
        except (UnicodeDecodeError, EOFError, gzip.BadGzipFile, OSError):
            raise TraceError(f"{p}: line {line_no + 1}: unreadable (binary or corrupt)") from None
        if line_no == 0:
            raise TraceError(f"{p}: empty file, not a trace")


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
