"""The progress lines on stderr of a load or a run longer than a second or so.

They are for someone watching a terminal, so they are shown only when stderr is one
(and not with ``--json``): a log file, a pipe or a script then reads the messages alone,
the same lines on any machine however long the load or the run takes.
"""

from __future__ import annotations

import sys
import threading
import time

from graspcert.reference.algorithm import Run


def shown(as_json: bool) -> bool:
    """Whether the progress lines are shown: stderr is a terminal and the output is not
    ``--json``."""
    if as_json:
        return False
    try:
        return sys.stderr is not None and sys.stderr.isatty()
    except (AttributeError, ValueError):  # a stand-in without isatty, or closed
        return False


class Progress:
    """A progress line on stderr for runs longer than a second or so."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.start = time.monotonic()
        self.last = self.start
        self.shown = False

    def __call__(self, r: Run) -> None:
        now = time.monotonic()
        if not self.enabled or now - self.start < 1.5 or now - self.last < 1.0:
            return
        self.last = now
        self.shown = True
        c = r.counts
        print(
            f"  … {now - self.start:5.1f}s  moves {c.moves}  path changes {c.path_changes}"
            f"  plans {c.plans}  known forbidden {len(r.learned)}  B_T {len(r.targets)}",
            file=sys.stderr,
        )


class LoadProgress:
    """A progress line on stderr while a scenario loads for more than a second or so
    (thousands of obstacles take seconds): the load's stage, in the style of
    :class:`Progress`, once a second from a helper thread that ends with the load."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.stage = "starting"
        self.start = time.monotonic()
        self.shown = False
        self._done = threading.Event()
        self._thread: threading.Thread | None = None

    def __call__(self, stage: str) -> None:
        self.stage = stage

    def __enter__(self) -> LoadProgress:
        if self.enabled:
            self._thread = threading.Thread(target=self._tick, daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._done.set()
        if self._thread is not None:
            self._thread.join()

    def _tick(self) -> None:
        if self._done.wait(1.5):
            return
        while True:
            print(f"  … {time.monotonic() - self.start:5.1f}s  loading: {self.stage}",
                  file=sys.stderr, flush=True)
            self.shown = True
            if self._done.wait(1.0):
                return
