"""What the benchmark scripts share: CPU timing (compare CPU seconds, not wall time), the
machine line of a results file, and printing and writing a results file."""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

# CPU seconds (time.process_time) count every thread of the process, and OpenBLAS's idle
# workers spin for a while after each call (a 300 x 300 product followed by 50 ms of
# waiting costs some 100 ms of CPU on this 2-core machine, 50 ms with one thread),
# charged to whatever is timed next.  One BLAS thread, unless the caller's environment
# says otherwise: it must be set before NumPy loads, so a script imports this module
# before anything that imports NumPy (graspcert does).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def best(fn: Callable[[], Any], repeat: int) -> float:
    """The least CPU time (``time.process_time``) of ``repeat`` calls of ``fn``."""
    times = []
    for _ in range(repeat):
        t = time.process_time()
        fn()
        times.append(time.process_time() - t)
    return min(times)


def times_of_each(fns: dict[str, Callable[[], Any]], repeat: int,
                  block: int = 1) -> dict[str, list[float]]:
    """The CPU time of every call of each function over ``repeat`` rounds, the functions
    called in turn within a round: on a shared machine whose load drifts, each side
    meets the same conditions (a side timed in one block and the other in the next may
    not).  ``block`` > 1 calls each function that many times in a row within its turn
    (each call timed): a call of a few milliseconds that follows the other side's call
    starts with the caches that side filled, and pays for it more, in proportion, the
    shorter it is."""
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            for _ in range(block):
                t = time.process_time()
                fn()
                times[k].append(time.process_time() - t)
    return times


def best_of_each(fns: dict[str, Callable[[], Any]], repeat: int,
                 block: int = 1) -> dict[str, float]:
    """The least CPU time of one call of each function (:func:`times_of_each`)."""
    return {k: min(v) for k, v in times_of_each(fns, repeat, block).items()}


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


def tree(root: Path) -> Path:
    """The installed layout of the checkout at ``root`` (its own scripts/tree.py)."""
    subprocess.run([sys.executable, str(root / "scripts" / "tree.py")], check=True,
                   capture_output=True)
    return root / "build" / "tree"


def old_new_args(doc: str | None, out: Path, root: Path) -> argparse.Namespace:
    """The command line of a benchmark that compares a git revision with this tree:
    ``--old REV`` (required), ``--repeat N`` (default 5), ``--write`` (write ``out``)."""
    ap = argparse.ArgumentParser(description=(doc or "").split("\n", 1)[0])
    ap.add_argument("--old", required=True, help="the git revision to compare with")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--write", action="store_true", help=f"write {out.relative_to(root)}")
    return ap.parse_args()


def known_revision(repo: Path, rev: str, flag: str = "--old") -> str:
    """``rev`` if it names a commit of ``repo``; else one line on stderr and exit 2."""
    r = subprocess.run(["git", "-C", str(repo), "rev-parse", "--verify", "--quiet",
                        f"{rev}^{{commit}}"], capture_output=True, text=True, check=False)
    if r.returncode != 0:
        print(f"{Path(sys.argv[0]).name}: {flag} {rev!r}: not a commit of this "
              "repository", file=sys.stderr)
        raise SystemExit(2)
    return rev


@contextmanager
def old_checkout(repo: Path, rev: str, folder: Path) -> Iterator[Path]:
    """The repository at ``rev`` as a temporary git worktree in ``folder``, removed after."""
    known_revision(repo, rev)
    root = folder / "old"
    subprocess.run(["git", "-C", str(repo), "worktree", "add", "-q", "--detach", str(root),
                    rev], check=True)
    try:
        yield root
    finally:
        subprocess.run(["git", "-C", str(repo), "worktree", "remove", "--force", str(root)],
                       check=False)
