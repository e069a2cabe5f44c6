"""Interrupts that keep whole records: SIGINT and SIGTERM held while a record is written.

A run under :func:`deferred_interrupts` turns Ctrl-C (and SIGTERM) into
KeyboardInterrupt, except while a :class:`~graspcert.traces.io.TraceWriter` writes a
record or closes its file (:func:`whole_record`): then the interrupt waits until the
file holds whole records, so an interrupted trace is a clean prefix and an interrupted
gzip trace is still a well-formed gzip file.  Only the standard library.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType


class _Gate:
    """The SIGINT / SIGTERM handler :func:`deferred_interrupts` installs.

    It raises KeyboardInterrupt at once, except while a record is written
    (:meth:`hold`): then the interrupt waits until the record is whole.  Python runs
    signal handlers in the main thread only, between bytecodes, so a counter is enough.
    """

    def __init__(self) -> None:
        self.writing = 0
        self.pending = False

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        if self.writing:
            self.pending = True
        else:
            raise KeyboardInterrupt

    @contextlib.contextmanager
    def hold(self) -> Iterator[None]:
        self.writing += 1
        try:
            yield
        finally:
            self.writing -= 1
            if self.pending and not self.writing:
                self.pending = False
                raise KeyboardInterrupt


def whole_record() -> contextlib.AbstractContextManager[None]:
    """Hold interrupts for one record, when the handler installed is a :class:`_Gate`
    (the process's signal table is the only place the gate is kept)."""
    handler = signal.getsignal(signal.SIGINT)
    return handler.hold() if isinstance(handler, _Gate) else contextlib.nullcontext()


@contextlib.contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Turn SIGINT and SIGTERM into KeyboardInterrupt, never inside a record being written.

    Only in the main thread (where Python runs signal handlers); elsewhere it does
    nothing.  The handlers found are restored on the way out.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    gate = _Gate()
    old = [(sig, signal.signal(sig, gate)) for sig in (signal.SIGINT, signal.SIGTERM)]
    try:
        yield
    finally:
        for sig, handler_before in old:
            signal.signal(sig, handler_before)
