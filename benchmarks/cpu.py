"""What the benchmark scripts share: CPU timing (compare CPU seconds, not wall time), the
machine line of a results file, and printing and writing a results file."""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any


def best(fn: Callable[[], Any], repeat: int) -> float:
    """The least CPU time (``time.process_time``) of ``repeat`` calls of ``fn``."""
    times = []
    for _ in range(repeat):
        t = time.process_time()
        fn()
        times.append(time.process_time() - t)
    return min(times)


def machine() -> str:
    """The results files' line naming the machine, the CPUs and Python."""
    return (f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python "
            f"{platform.python_version()}, {platform.system()} {platform.release()}.")


def publish(lines: list[str], out: Path, write: bool) -> None:
    """Print a results table and, when ``write``, write it to ``out``."""
    text = "\n".join(lines) + "\n"
    print(text)
    if write:
        out.write_text(text, "utf-8")
        print(f"wrote {out}")
