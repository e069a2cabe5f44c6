"""One run of a campaign, in a worker process: produce, verify, count.

:func:`execute` is what a process pool or a Dask worker calls.  It shares nothing with
the campaign's folder: it works in a temporary folder of its own and sends back the
row and the trace's bytes (gzip), which the driver writes (docs/campaigns.md,
"Beyond one machine").  Every way a run can go wrong becomes the row's ``outcome``,
never an exception out of here:

* ``ok``: the trace was verified and ACCEPTED;
* ``rejected``: the verifier REJECTED the trace, or it is not a usable trace;
* ``crashed``: the producer raised, or the external command failed or wrote no trace;
* ``timeout``: the run took longer than the spec's ``timeout`` (wall seconds);
* ``invalid``: the scenario (with the grid's values) is not a valid scenario.

The counts of the row are taken from the trace's events (any producer's), not from the
producer's own totals.
"""

from __future__ import annotations

import contextlib
import gzip
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any

from graspcert.campaigns.spec import RunSpec
from graspcert.campaigns.text import clip
from graspcert.campaigns.toml_out import dumps

COUNT_FIELDS = ("moves", "path_changes", "sensor_calls", "plans", "known_forbidden", "targets")


@dataclass(frozen=True)
class RunOutput:
    """What a worker sends back: the row and the trace (gzip bytes, or None)."""

    row: dict[str, Any]
    trace: bytes | None


class _Timeout(Exception):
    """The run passed its wall-time budget."""


def _one_line(e: BaseException) -> str:
    text = clip(str(e), 300)
    return f"{e.__class__.__name__}: {text}" if text else e.__class__.__name__


@contextlib.contextmanager
def _alarm(seconds: float) -> Iterator[None]:
    """Raise :class:`_Timeout` after ``seconds`` of wall time, where signals can be used
    (the main thread: a process-pool worker); elsewhere (a Dask worker's thread) the
    run's own progress check (:func:`_reference`) is the only clock."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def fire(signum: int, frame: FrameType | None) -> None:
        raise _Timeout

    old = signal.signal(signal.SIGALRM, fire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _reference(task: RunSpec, sc: Any, trace: Path) -> float:
    """Run the reference in this process; returns its CPU seconds (this thread's)."""
    from graspcert.reference.algorithm import run
    from graspcert.traces.io import TraceWriter

    t0, w0 = time.thread_time(), time.monotonic()

    def check(_run: object) -> None:  # at every path change
        if time.monotonic() - w0 > task.timeout:
            raise _Timeout

    with _alarm(task.timeout), TraceWriter(trace) as writer:
        run(sc, writer, on_progress=check)
    return time.thread_time() - t0


def die_with_parent() -> None:
    """In an external producer, before it starts (Linux): the kernel kills it when the
    worker that started it dies, as when an interrupted campaign ends its workers.
    Elsewhere a producer may outlive a worker ended mid-run."""
    if sys.platform.startswith("linux"):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def _external(task: RunSpec, sc: Any, folder: Path, trace: Path) -> tuple[float, str | None]:
    """Run the spec's ``[producer]`` command on the scenario as run (a TOML file);
    returns (the child's CPU seconds, an error line or None)."""
    assert task.producer is not None
    scen = folder / "scenario.toml"
    scen.write_text(dumps(sc.spec), encoding="utf-8")
    words = [w.format(scenario=str(scen), trace=str(trace)) for w in task.producer]
    try:
        proc = subprocess.Popen(words, cwd=folder, stdin=subprocess.DEVNULL,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                preexec_fn=die_with_parent)
    except OSError as e:
        return 0.0, f"cannot start {words[0]!r}: {e.strerror or e.__class__.__name__}"
    deadline = time.monotonic() + task.timeout
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.monotonic() > deadline:
            proc.kill()
            os.wait4(proc.pid, 0)
            raise _Timeout
        time.sleep(0.005)
    proc.returncode = os.waitstatus_to_exitcode(status)
    err = proc.stderr.read().decode("utf-8", "replace") if proc.stderr else ""
    if proc.stderr:
        proc.stderr.close()
    cpu = usage.ru_utime + usage.ru_stime
    if proc.returncode != 0:
        last = err.strip().splitlines()[-1:] or [""]
        return cpu, f"exit status {proc.returncode}" + (f": {clip(last[0], 200)}" if last[0]
                                                         else "")
    if not trace.is_file():
        return cpu, "the producer wrote no trace"
    return cpu, None


def count(path: Path) -> dict[str, Any]:
    """The row's counts and claim, from a trace's records (lines that do not parse are
    skipped: the verifier has the last word on the trace)."""
    moves = changes = senses = plans = 0
    targets: int | None = None
    claim: str | None = None
    forbidden: set[tuple[int, ...]] = set()
    with open(path, "rb") as raw:
        gz = raw.read(2) == b"\x1f\x8b"
    with (gzip.open(path, "rt", encoding="utf-8") if gz
          else open(path, encoding="utf-8")) as f:
        for line in f:
            try:
                r = json.loads(line)
            except (ValueError, RecursionError):  # RecursionError: nested too deeply
                continue
            if not isinstance(r, dict):
                continue
            kind = r.get("type")
            try:
                if kind == "header":
                    targets = len(r.get("targets") or [])
                elif kind == "moves":
                    moves += len(r.get("points") or [])
                elif kind == "blocked":
                    changes += 1
                elif kind == "sense":
                    senses += 1
                    forbidden.update(tuple(p) for p in r.get("forbidden") or [])
                elif kind == "plan":
                    plans += 1
                elif kind == "end":
                    c = r.get("claim")
                    claim = c if isinstance(c, str) else None
            except TypeError:
                continue
    return {"claim": claim, "moves": moves, "path_changes": changes, "sensor_calls": senses,
            "plans": plans, "known_forbidden": len(forbidden), "targets": targets}


def verify_trace(path: Path) -> tuple[str, str | None, str | None, float]:
    """(verdict, first violated invariant, its message, CPU s) by the independent
    verifier."""
    from graspcert.verifier import UnusableTrace, check

    t0 = time.thread_time()
    try:
        rep = check(path)
    except UnusableTrace as e:
        return "UNUSABLE", None, clip(str(e), 300), time.thread_time() - t0
    dt = time.thread_time() - t0
    if rep.accepted:
        return "ACCEPTED", None, None, dt
    v = rep.violations[0]
    where = "header" if v.seq is None else f"seq {v.seq}"
    return "REJECTED", v.invariant, clip(f"{v.invariant} at {where}: {v.message}", 300), dt


def blank_row(task: RunSpec) -> dict[str, Any]:
    """The row's fields that do not depend on how the run went."""
    return {"run": task.run, "scenario": task.data.get("name"), "source": task.source,
            "family": task.family, "seed": task.seed, "index": task.index, **task.grid,
            "outcome": None, "claim": None, "verdict": None, "invariant": None, "error": None,
            **dict.fromkeys(COUNT_FIELDS), "cpu_s": None, "verify_cpu_s": None,
            "trace_bytes": None, "omniscient": None, "breadth_first": None, "trace": None}


def execute(task: RunSpec) -> RunOutput:
    """Produce, verify and count one run (see the module's docstring)."""
    from graspcert.reference.scenario import ScenarioError, parse

    row = blank_row(task)
    try:
        sc = parse(task.data, folder=task.folder)
    except ScenarioError as e:
        row.update(outcome="invalid", error=clip(str(e), 300))
        return RunOutput(row, None)
    except Exception as e:  # a bug while reading the scenario: the campaign goes on
        row.update(outcome="crashed", error=_one_line(e))
        return RunOutput(row, None)
    with tempfile.TemporaryDirectory(prefix="graspcert-run-") as d:
        folder = Path(d)
        trace = folder / ("trace.jsonl" if task.producer else "trace.jsonl.gz")
        try:
            if task.producer is None:
                row["cpu_s"] = round(_reference(task, sc, trace), 4)
            else:
                cpu, err = _external(task, sc, folder, trace)
                row["cpu_s"] = round(cpu, 4)
                if err is not None:
                    row.update(outcome="crashed", error=err)
                    return RunOutput(row, None)
        except _Timeout:
            row.update(outcome="timeout", error=f"over {task.timeout:g} s")
            return RunOutput(row, None)
        except Exception as e:
            row.update(outcome="crashed", error=_one_line(e))
            return RunOutput(row, None)
        verdict, invariant, message, vcpu = verify_trace(trace)
        row.update(verdict=verdict, invariant=invariant, verify_cpu_s=round(vcpu, 4),
                   outcome="ok" if verdict == "ACCEPTED" else "rejected", error=message)
        row.update(count(trace))
        data = trace.read_bytes()
        if data[:2] != b"\x1f\x8b":
            data = gzip.compress(data, mtime=0)
        row["trace_bytes"] = len(data)
    _baselines(task, sc, row)
    return RunOutput(row, data)


def _baselines(task: RunSpec, sc: Any, row: dict[str, Any]) -> None:
    if not (task.omniscient or task.breadth_first):
        return
    from graspcert.campaigns import baselines

    if task.omniscient:
        row["omniscient"] = baselines.omniscient(sc).moves
    if task.breadth_first:
        row["breadth_first"] = baselines.breadth_first(sc).moves
