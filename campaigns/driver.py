"""A campaign's run: the runs of a spec on a process pool or a Dask cluster.

The driver is the only part that writes the campaign's folder ``DIR``:

* ``DIR/spec.toml``: the spec as given;
* ``DIR/traces/<run>.jsonl.gz``: each run's proof trace, written when the run comes
  back (atomically: a file under its final name is whole);
* ``DIR/journal.jsonl``: one row per finished run, appended and flushed as it comes
  back, in completion order; ``--resume`` reads it;
* at the end, ``DIR/results.csv`` and ``DIR/results.jsonl`` (the rows in run order),
  ``DIR/summary.md`` and ``DIR/plots/`` (:mod:`graspcert.campaigns.report`).

Workers never touch ``DIR``: a run's trace comes back as bytes with its row
(:class:`graspcert.campaigns.worker.RunOutput`), so Dask workers need no shared file
system.  At most ``2 * jobs`` runs are in flight, so the driver's memory is bounded by
that, not by the campaign's length.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import itertools
import json
import multiprocessing
import os
import signal
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from graspcert.campaigns.spec import RunSpec, Spec, expand
from graspcert.campaigns.text import clip
from graspcert.campaigns.worker import COUNT_FIELDS, RunOutput, execute

FAILED = ("crashed", "timeout", "invalid")


class CampaignError(ValueError):
    """A campaign that cannot start (its folder, its executor); one line."""


def columns(grid_keys: Sequence[str]) -> list[str]:
    """results.csv's columns, in order."""
    return ["run", "scenario", "source", "family", "seed", "index", *grid_keys, "outcome",
            "claim", "verdict", "invariant", "error", *COUNT_FIELDS, "cpu_s", "verify_cpu_s",
            "trace_bytes", "omniscient", "breadth_first", "trace"]


# ---------------------------------------------------------------------- progress


@dataclass
class Progress:
    """The terminal's progress line: runs done, failed, rejected, rate, time left.

    On a terminal one line is redrawn (at most ten times a second); otherwise a line is
    printed at every tenth of the campaign.
    """

    total: int
    stream: IO[str] = field(default_factory=lambda: sys.stderr)
    skipped: int = 0
    done: int = 0
    failed: int = 0
    rejected: int = 0
    _t0: float = field(default_factory=time.monotonic)
    _shown: float = 0.0
    _tenth: int = 0
    _closed: bool = False

    @property
    def tty(self) -> bool:
        return bool(getattr(self.stream, "isatty", lambda: False)())

    def add(self, row: dict[str, Any]) -> None:
        self.done += 1
        if row.get("outcome") in FAILED:
            self.failed += 1
        elif row.get("outcome") == "rejected":
            self.rejected += 1
        now = time.monotonic()
        if self.tty:
            if now - self._shown >= 0.1 or self.done + self.skipped == self.total:
                self._shown = now
                self.stream.write("\r" + self.line(now) + "\x1b[K")
                self.stream.flush()
        elif (self.done + self.skipped) * 10 // max(1, self.total) > self._tenth:
            self._tenth = (self.done + self.skipped) * 10 // max(1, self.total)
            print(self.line(now), file=self.stream, flush=True)

    def line(self, now: float | None = None) -> str:
        now = time.monotonic() if now is None else now
        finished = self.done + self.skipped
        width = 24
        fill = width * finished // max(1, self.total)
        rate = self.done / max(1e-9, now - self._t0)
        left = (self.total - finished) / rate if rate > 0 else float("inf")
        eta = "?" if left == float("inf") else _duration(left)
        parts = [f"{finished}/{self.total} [{'#' * fill}{'.' * (width - fill)}]",
                 f"{self.failed} failed", f"{self.rejected} rejected",
                 f"{rate:.1f} runs/s", f"{eta} left"]
        return " · ".join(parts)

    def close(self) -> None:
        if self.tty and (self.done or self.skipped) and not self._closed:
            self.stream.write("\n")
            self.stream.flush()
        self._closed = True


def _duration(s: float) -> str:
    if s < 60:
        return f"{s:.0f} s"
    if s < 3600:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


# ---------------------------------------------------------------------- the folder


def _prepare(out: Path, resume: bool) -> None:
    if out.exists() and not out.is_dir():
        raise CampaignError(f"{out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not resume:
        raise CampaignError(f"{out}: the folder exists and is not empty; add --resume to "
                            "continue that campaign, or give another -o")
    if resume and out.is_dir() and any(out.iterdir()) and not (out / "spec.toml").is_file():
        raise CampaignError(f"{out}: not a campaign folder (no spec.toml); nothing resumed")
    (out / "traces").mkdir(parents=True, exist_ok=True)


def _journal_rows(path: Path) -> Iterator[dict[str, Any]]:
    """The rows of a journal; a last line cut short by a kill is left out."""
    if not path.is_file():
        return
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.endswith("\n"):
                return
            try:
                row = json.loads(line)
            except (ValueError, RecursionError):  # RecursionError: nested too deeply
                continue
            if isinstance(row, dict) and isinstance(row.get("run"), str):
                yield row


def _still_good(out: Path, row: dict[str, Any]) -> bool:
    """A journal row whose run need not be made again: its trace is there and the
    verifier gives it the same verdict (runs that failed, with no trace, are run
    again)."""
    from graspcert.campaigns.worker import verify_trace

    if row.get("outcome") not in ("ok", "rejected") or not row.get("trace"):
        return False
    path = out / row["trace"]
    if not path.is_file():
        return False
    verdict, invariant, _, _ = verify_trace(path)
    return verdict == row.get("verdict") and invariant == row.get("invariant")


def _cut_partial_line(path: Path) -> None:
    """Drop a last journal line cut short by a kill, so that rows appended now start on
    a line of their own."""
    if not path.is_file():
        return
    with open(path, "rb+") as f:
        data = f.read()
        if data and not data.endswith(b"\n"):
            f.truncate(data.rfind(b"\n") + 1)


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".part")
    tmp.write_bytes(data)
    os.replace(tmp, path)


# ---------------------------------------------------------------------- executors


Submit = Callable[[RunSpec], Any]


def _local(jobs: int) -> cf.ProcessPoolExecutor:
    return cf.ProcessPoolExecutor(max_workers=jobs, initializer=_worker_start,
                                  mp_context=multiprocessing.get_context("spawn"))


def _worker_start() -> None:
    """A worker leaves Ctrl-C to the driver (a terminal sends it to the whole process
    group): the driver ends the workers when it stops, with no traceback from each; an
    external producer a worker started dies with it (``worker.die_with_parent``)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _say_stopping(prog: Progress) -> None:
    """Say at once that an interrupted campaign is stopping, and what it keeps."""
    prog.close()
    print(f"graspcert: stopping (interrupted): the {prog.done} runs finished are kept, the "
          "runs in flight are stopped", file=prog.stream, flush=True)


def _stop_now(pool: cf.ProcessPoolExecutor) -> None:
    """Cancel the runs not started and end the ones in flight at once: a run may take
    minutes, and an interrupted campaign keeps only finished runs.  (The executor has
    no public way to end its workers before Python 3.14, hence ``_processes``.)"""
    procs = list((getattr(pool, "_processes", None) or {}).values())  # shutdown drops it
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        proc.terminate()
    for proc in procs:
        proc.join(timeout=1)
        if proc.exitcode is None:
            proc.kill()
            proc.join(timeout=1)


def _completions_local(pool: cf.ProcessPoolExecutor, todo: Sequence[RunSpec],
                       in_flight: int) -> Iterator[tuple[RunSpec, RunOutput | BaseException]]:
    it = iter(todo)
    running: dict[cf.Future[RunOutput], RunSpec] = {}
    for task in it:
        running[pool.submit(execute, task)] = task
        if len(running) >= in_flight:
            break
    while running:
        done, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
        for fut in sorted(done, key=lambda f: running[f].run):
            task = running.pop(fut)
            try:
                yield task, fut.result()
            except BaseException as e:  # the worker died (a crash of the interpreter)
                yield task, e
            nxt = next(it, None)
            if nxt is not None:
                running[pool.submit(execute, nxt)] = nxt


def _completions_dask(client: Any, todo: Sequence[RunSpec], in_flight: int,
                      ) -> Iterator[tuple[RunSpec, RunOutput | BaseException]]:
    from distributed import as_completed

    it = iter(todo)
    tasks: dict[str, RunSpec] = {}

    def submit(task: RunSpec) -> Any:
        fut = client.submit(execute, task, pure=False, key=f"graspcert-run-{task.run}-"
                            f"{task.key}")
        tasks[fut.key] = task
        return fut

    first = [submit(t) for t in itertools.islice(it, in_flight)]
    seq = as_completed(first)  # type: ignore[no-untyped-call]
    for fut in seq:
        task = tasks.pop(fut.key)
        try:
            yield task, fut.result()
        except BaseException as e:
            yield task, e
        fut.release()
        nxt = next(it, None)
        if nxt is not None:
            seq.add(submit(nxt))  # type: ignore[no-untyped-call]


def _dask_client(address: str, jobs: int) -> tuple[Any, Any]:
    """(client, cluster or None): ``local`` starts a LocalCluster of ``jobs`` worker
    processes on this machine; anything else is the scheduler's address."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise CampaignError("--dask needs dask.distributed: pip install "
                            "'graspcert[dask]'") from None
    try:
        if address == "local":
            cluster = LocalCluster(  # type: ignore[no-untyped-call]
                n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None)
            return Client(cluster), cluster  # type: ignore[no-untyped-call]
        return Client(address, timeout=30), None  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError) as e:
        raise CampaignError(f"--dask {address}: cannot reach the scheduler "
                            f"({clip(str(e), 200)})") from None


# ---------------------------------------------------------------------- the campaign


@dataclass
class Summary:
    """What a campaign did: for the command's last line and its exit status."""

    total: int
    skipped: int
    outcomes: Counter[str]
    out: Path
    plots: bool
    interrupted: bool = False

    @property
    def status(self) -> int:
        if self.interrupted:
            return 130
        return 0 if set(self.outcomes) <= {"ok"} else 1


def run(spec: Spec, out: Path, *, jobs: int | None = None, dask: str | None = None,
        resume: bool = False, progress: Progress | None = None) -> Summary:
    """Run a campaign into ``out`` (docs/campaigns.md)."""
    if jobs is None:
        jobs = os.cpu_count() or 1
    if jobs < 1:
        raise CampaignError(f"--jobs: expected at least 1, got {jobs}")
    runs = expand(spec)
    _prepare(out, resume)
    (out / "spec.toml").write_text(spec.text, encoding="utf-8")
    by_id = {r.run: r for r in runs}
    kept: dict[str, dict[str, Any]] = {}
    if resume:
        for row in _journal_rows(out / "journal.jsonl"):
            task = by_id.get(row["run"])
            if task is not None and row.get("key") == task.key:
                kept[task.run] = row
        kept = {k: r for k, r in kept.items() if _still_good(out, r)}
    todo = [r for r in runs if r.run not in kept]
    prog = progress or Progress(len(runs))
    prog.total, prog.skipped = len(runs), len(kept)
    interrupted = False
    _cut_partial_line(out / "journal.jsonl")
    with open(out / "journal.jsonl", "a", encoding="utf-8") as journal:
        def record(task: RunSpec, res: RunOutput | BaseException) -> None:
            if isinstance(res, BaseException):
                from graspcert.campaigns.worker import blank_row

                row = blank_row(task)
                row.update(outcome="crashed", error="the worker died: "
                           + clip(str(res), 200))
                res = RunOutput(row, None)
            row = dict(res.row)
            if res.trace is not None:
                rel = f"traces/{task.run}.jsonl.gz"
                _write_atomic(out / rel, res.trace)
                row["trace"] = rel
            row["key"] = task.key
            journal.write(json.dumps(row, separators=(",", ":")) + "\n")
            journal.flush()
            prog.add(row)

        client = cluster = None
        try:
            if todo and dask is not None:
                client, cluster = _dask_client(dask, jobs)
                for task, res in _completions_dask(client, todo, 2 * jobs):
                    record(task, res)
            elif todo:
                pool = _local(jobs)
                try:
                    for task, res in _completions_local(pool, todo, 2 * jobs):
                        record(task, res)
                except KeyboardInterrupt:
                    _say_stopping(prog)
                    interrupted = True
                    _stop_now(pool)
                    raise
                pool.shutdown(wait=True)
        except KeyboardInterrupt:
            if not interrupted:  # the Dask path, or before the pool
                _say_stopping(prog)
            interrupted = True
        finally:
            if client is not None:
                client.close()
            if cluster is not None:
                cluster.close()
            prog.close()
    rows = _final_rows(out, runs)
    write_results(out, rows, spec.grid_keys)
    plots = _report(out, rows, spec, len(runs) if interrupted else None)
    outcomes = Counter(str(r.get("outcome")) for r in rows)
    if len(rows) < len(runs):
        outcomes["not run"] = len(runs) - len(rows)
    return Summary(len(runs), len(kept), outcomes, out, plots, interrupted)


def _final_rows(out: Path, runs: Sequence[RunSpec]) -> list[dict[str, Any]]:
    """The latest journal row of every run of this spec, in run order."""
    keys = {r.run: r.key for r in runs}
    latest: dict[str, dict[str, Any]] = {}
    for row in _journal_rows(out / "journal.jsonl"):
        if keys.get(row["run"]) == row.get("key"):
            latest[row["run"]] = row
    return [latest[r.run] for r in runs if r.run in latest]


def write_results(out: Path, rows: Sequence[dict[str, Any]], grid_keys: Sequence[str]) -> None:
    """results.csv and results.jsonl, one row per run in run order (blank = not known)."""
    cols = columns(grid_keys)
    tmp = out / "results.csv.part"
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for r in rows:
            w.writerow(["" if r.get(c) is None else _cell(r.get(c)) for c in cols])
    os.replace(tmp, out / "results.csv")
    tmp = out / "results.jsonl.part"
    with open(tmp, "w", encoding="utf-8") as f:
        for r in rows:
            f.write(json.dumps({c: r.get(c) for c in cols}, separators=(",", ":")) + "\n")
    os.replace(tmp, out / "results.jsonl")


def _cell(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list | dict):
        return json.dumps(v, separators=(",", ":"))
    return str(v)


def _report(out: Path, rows: Sequence[dict[str, Any]], spec: Spec,
            interrupted_of: int | None = None) -> bool:
    """summary.md and plots/; False when matplotlib is missing (the summary then says
    so and has no plots) or the campaign was interrupted (``interrupted_of``: its number
    of runs; the summary then says it is partial, and the plots wait for --resume)."""
    import importlib.util

    from graspcert.campaigns import report

    plots = interrupted_of is None and importlib.util.find_spec("matplotlib") is not None
    report.write_report(rows, spec.grid_keys, out, spec.name, plots=plots,
                        partial_of=interrupted_of)
    return plots
