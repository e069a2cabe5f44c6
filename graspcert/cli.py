"""The ``graspcert`` command: run scenarios, list, write and check them, run the demo,
view a trace in Rerun, run campaigns of verified runs, and (``graspcert verify``) hand a
trace to ``graspcert-verify``.

Exit status: 0 done, 2 bad input (one line on stderr naming the problem), 3 a sign the
exact planar-arm geometry left undecided at its precision cap (never seen; one line, and
a run keeps the trace written so far, without its ``end`` record), 130 interrupted by
Ctrl-C or SIGTERM (the trace written so far is kept, without its ``end`` record; a gzip
trace is still a complete gzip file).  ``graspcert verify`` exits as
``graspcert-verify`` does.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import re
import sys
import threading
import time
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from graspcert import scenarios
from graspcert.api import load_scenario, run
from graspcert.reference import __version__
from graspcert.reference.algorithm import Run, RunResult, header_fields
from graspcert.reference.exact_trig import UndecidedSign
from graspcert.reference.planner import PLANNERS
from graspcert.reference.scenario import MEMORY_MODES, TARGET_ORDERS, Scenario, ScenarioError
from graspcert.traces.files import file_text, not_regular
from graspcert.traces.io import Observer, header_record, starts_as_trace
from graspcert.traces.signals import deferred_interrupts


class UsageError(Exception):
    """Bad input from the command line: print one line, exit 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


def _count(k: int, noun: str) -> str:
    return f"{k} {noun}{'' if k == 1 else 's'}"


def _fail(msg: str, as_json: bool = False) -> int:
    print(f"graspcert: error: {msg}", file=sys.stderr)
    if as_json:
        _json_status("BAD-INPUT", 2, msg)
    return 2


def _json_status(status: str, code: int, error: str, **fields: object) -> None:
    """``--json`` when a command stops short: still one object on stdout, with the status
    (BAD-INPUT, UNDECIDED, INTERRUPTED), the exit status and the message of stderr."""
    print(json.dumps({"status": status, "exit": code, "error": error, **fields}))


class _Progress:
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


class _LoadProgress:
    """A progress line on stderr while a scenario loads for more than a second or so
    (thousands of obstacles take seconds): the load's stage, in the style of
    :class:`_Progress`, once a second from a helper thread that ends with the load."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.stage = "starting"
        self.start = time.monotonic()
        self.shown = False
        self._done = threading.Event()
        self._thread: threading.Thread | None = None

    def __call__(self, stage: str) -> None:
        self.stage = stage

    def __enter__(self) -> _LoadProgress:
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


_UNSAFE = re.compile(r"[^A-Za-z0-9._-]")


def safe_name(name: str, fallback: str = "scenario") -> str:
    """A scenario name made into a plain file name for the current folder.

    Letters, digits, ``.``, ``_`` and ``-`` are kept, anything else becomes ``-``; no
    leading ``.`` or ``-`` (no hidden file, no option look-alike), at most 100
    characters, and ``fallback`` when nothing is left.  So ``../x/y`` gives ``x-y``.
    """
    return _UNSAFE.sub("-", name).lstrip(".-")[:100] or fallback


def _given(opt: str, arg: str | None, what: str = "file name") -> Path | None:
    """The path of an option, or None when absent; an empty name is an error."""
    if arg is None:
        return None
    if not arg.strip():
        raise UsageError(f"{opt}: the {what} is empty")
    return Path(arg)


def _default(path: Path, what: str, hint: str) -> str:
    """How a message names a default output path (no option was given for it)."""
    return f"{path} (the default {what}; {hint})"


_RRD_MAGIC = b"RRF"  # a Rerun recording begins RRF0, RRF2, ... (the version after it)


def _ours(path: Path) -> bool:
    """Whether an existing file is one graspcert may write over: empty, a trace (its
    first line a graspcert-trace header), or a Rerun recording."""
    try:
        with path.open("rb") as f:
            head = f.read(len(_RRD_MAGIC))
    except OSError:
        return False
    return not head or head == _RRD_MAGIC or starts_as_trace(path)


def _check_out(path: Path, where: str, force: bool = False) -> Path:
    """A file to be written: not a folder, a named pipe or a device, in a folder that
    exists; an existing file only if :func:`_ours` (or with ``force``).

    ``where`` names it in the message: the option and the path (``-o x.jsonl``), or
    :func:`_default` for a name the command chose.
    """
    why = not_regular(path)
    if why is not None:
        raise UsageError(f"{where}: {why}")
    if not path.parent.is_dir():
        raise UsageError(f"{where}: folder {path.parent} does not exist")
    if path.exists() and not force and not _ours(path):
        raise UsageError(f"{where}: the file exists and is not a graspcert trace or Rerun "
                         "recording; add --force to write over it")
    return path


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def _scenario_file(arg: str) -> Path | None:
    """The file a scenario argument names (as :func:`graspcert.load_scenario` finds it)."""
    p = Path(arg)
    if p.exists():
        return p
    return scenarios.path(arg) if arg in scenarios.names() else None


def _not_a_scenario(label: str, path: Path, sc_file: Path | None) -> None:
    """Refuse to write over the scenario being run or any built-in scenario file."""
    if sc_file is not None and _same_file(path, sc_file):
        raise UsageError(f"{label}: is the scenario file itself")
    for name in scenarios.names():
        if _same_file(path, scenarios.path(name)):
            raise UsageError(f"{label}: is the file of the built-in scenario {name!r}")


def _recording_path(opt: str, arg: str | None, trace: Path,
                    sc_file: Path | None, force: bool) -> Path | None:
    """The .rrd an option names (or None): writable, and neither the trace nor a scenario."""
    save = _given(opt, arg)
    if save is not None:
        _check_out(save, f"{opt} {save}", force)
        if _same_file(save, trace):
            raise UsageError(f"{opt} {save}: is the trace file itself")
        _not_a_scenario(f"{opt} {save}", save, sc_file)
    return save


def _output_path(arg: str | None, sc: Scenario, sc_file: Path | None = None,
                 force: bool = False) -> Path:
    given = _given("-o", arg)
    if given is not None:
        out, where = given, f"-o {given}"
    else:
        out = Path(f"{safe_name(sc.name)}.trace.jsonl")
        where = _default(out, "trace file", "give another with -o FILE")
    _not_a_scenario(where, out, sc_file)
    _check_out(out, where, force)
    return out


def _summary(sc: Scenario, res: RunResult, trace: Path) -> dict[str, object]:
    c = res.counts
    return {
        "status": "DONE",
        "exit": 0,
        "scenario": sc.name,
        "claim": res.claim,
        "grasp": None if res.grasp is None else list(res.grasp),
        "moves": c.moves,
        "path_changes": c.path_changes,
        "sensor_calls": c.sensor_calls,
        "plans": c.plans,
        "algorithm1_calls": c.algorithm1_calls,
        "known_forbidden": res.known_forbidden,
        "targets_left": res.targets_left,
        "events": res.events,
        "trace": str(trace),
    }


def _print_human(sc: Scenario, res: RunResult, trace: Path) -> None:
    c = res.counts
    if res.grasp is not None:
        vals = sc.lattice.values([list(res.grasp)])[0]  # type: ignore[arg-type]
        q = ", ".join(f"{v:.4g}" for v in vals)
        print(f"{sc.name}: grasped at lattice point {list(res.grasp)} (q = [{q}])")
    else:
        print(f"{sc.name}: cannot grasp: every target of B_T was proved forbidden or unreachable")
    print(
        f"  moves {c.moves}, path changes {c.path_changes}, sensor calls {c.sensor_calls}, "
        f"plans {c.plans}, Algorithm 1 calls {c.algorithm1_calls}, "
        f"known forbidden {res.known_forbidden}"
    )
    print(f"  proof trace: {trace} ({res.events} events)")


def _do_run(sc: Scenario, out: Path, as_json: bool, quiet: bool = False,
            observers: Sequence[Observer] = ()) -> int:
    progress = _Progress(enabled=not as_json and not quiet)
    try:
        with deferred_interrupts():  # Ctrl-C never lands inside a record being written
            res = run(sc, out, observers=observers, on_progress=progress)
    except KeyboardInterrupt:
        msg = f"interrupted; the trace so far (no end record) is in {out}"
        print(f"graspcert: {msg}", file=sys.stderr)
        if as_json:
            _json_status("INTERRUPTED", 130, msg, scenario=sc.name, trace=str(out))
        return 130
    except UndecidedSign as e:  # the geometry's precision cap: the run cannot go on
        msg = f"{e}; the run stopped, and the trace so far (no end record) is in {out}"
        print(f"graspcert: error: {msg}", file=sys.stderr)
        if as_json:
            _json_status("UNDECIDED", 3, msg, scenario=sc.name, trace=str(out))
        return 3
    except OSError as e:
        raise UsageError(f"{out}: cannot write the trace ({e.strerror or e})") from None
    if as_json:
        print(json.dumps(_summary(sc, res, out)))
    elif not quiet:
        _print_human(sc, res, out)
    return 0


def _cmd_run(a: argparse.Namespace) -> int:
    if a.dry_run:
        return _cmd_check(argparse.Namespace(scenario=a.scenario, json=a.json))
    t0 = time.monotonic()
    with _LoadProgress(enabled=not a.json) as stage:
        sc = load_scenario(a.scenario, stage)
    took = time.monotonic() - t0
    if took >= 1.0 and not a.json:  # a URDF arm, B_T found by a walk of the joint prefixes
        print(f"  loaded {sc.name} in {took:.1f}s: {sc.lattice.dim} joints, "
              f"{sc.lattice.size:,} lattice points, B_T {len(sc.targets)}", file=sys.stderr)
    sc_file = _scenario_file(a.scenario)
    overrides = {k: v for k, v in (("memory", a.memory), ("target_order", a.order),
                                   ("planner", a.planner)) if v}
    if overrides:
        sc = sc.with_options(**overrides)
    out = _output_path(a.output, sc, sc_file, a.force)
    view = a.view if a.view is not None or a.rrd is None else "save"  # --rrd alone saves
    if a.joints and view is None:
        raise UsageError("--joints: only with --view or --rrd (it picks the joints drawn)")
    if a.slice and view is None:
        raise UsageError("--slice: only with --view or --rrd (it picks the slice drawn)")
    if view is not None:
        return _run_with_view(sc, out, view, a, sc_file)
    return _do_run(sc, out, a.json)


def _cmd_scenarios(a: argparse.Namespace) -> int:
    """One line per built-in, from its file alone: loading a URDF arm and finding its B_T
    takes seconds, and the built-ins are checked by the tests.  ``--show NAME`` prints a
    built-in's file; ``--json`` one JSON object for scripts."""
    if a.show is not None:
        if a.show not in scenarios.names():
            raise UsageError(f"--show: no built-in scenario {a.show!r} (built-ins: "
                             f"{', '.join(scenarios.names())})")
        sys.stdout.write(scenarios.path(a.show).read_text(encoding="utf-8"))
        return 0
    rows = []
    for name in scenarios.names():
        data = tomllib.loads(scenarios.path(name).read_text(encoding="utf-8"))
        first = str(data.get("description", "")).strip().split("\n\n")[0].replace("\n", " ")
        points = data["space"]["points"]
        robot = data["robot"]["kind"]
        rows.append({"name": name, "robot": robot, "arm": data["robot"].get("urdf"),
                     "joints": len(points), "lattice_points": math.prod(points),
                     "description": first, "default": name == scenarios.DEFAULT})
    if a.json:
        print(json.dumps({"scenarios": rows}, separators=(",", ":")))
        return 0
    for r in rows:
        arm = f" ({r['arm']})" if r["arm"] else ""
        print(f"{r['name']:24s} {r['joints']} joints{arm}, {r['lattice_points']:>13,} "
              f"lattice points. {r['description']}")
    return 0


def _cmd_new(a: argparse.Namespace) -> int:
    """``graspcert new FILE --robot KIND``: a commented scenario that runs as it is."""
    from graspcert.authoring import template

    out = Path(a.file)
    if out.suffix != ".toml":
        raise UsageError(f"{out}: a scenario file name ends in .toml")
    if out.exists() and not a.force:
        raise UsageError(f"{out}: exists; give --force to write over it")
    if out.exists() and not out.is_file():
        raise UsageError(f"{out}: exists and is not a regular file")
    name = re.sub(r"[^A-Za-z0-9._-]+", "-", out.stem).strip("-") or "my-scene"
    out.write_text(template(a.robot, name, str(out)), encoding="utf-8")
    print(f"wrote {out} (a {a.robot} scenario); run it with: graspcert run {out}")
    return 0


def _cmd_check(a: argparse.Namespace) -> int:
    """``graspcert check FILE`` (``run --dry-run``): load and validate a scenario, print
    what a run would use and any warning; nothing is run or written."""
    from graspcert.authoring import check

    sc = load_scenario(a.scenario)
    rep = check(sc)
    if a.json:
        print(json.dumps({"status": "VALID", "exit": 0, "scenario": a.scenario,
                          **rep.as_dict()},
                         separators=(",", ":"), ensure_ascii=False))
        return 0
    width = max(len(k) for k, _ in rep.facts)
    print(f"{a.scenario}: a valid scenario")
    for k, v in rep.facts:
        print(f"  {k:<{width}}  {v}")
    for w in rep.warnings:
        print(f"  warning: {w}")
    return 0


def _cmd_demo(a: argparse.Namespace) -> int:
    sc = load_scenario(scenarios.DEFAULT)
    folder = _given("--dir", a.dir, "folder name") or Path("graspcert-demo")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"--dir {folder}: cannot create ({e.strerror or 'error'})") from None
    stem = safe_name(sc.name)
    hint = "choose another folder with --dir"
    out, rrd = folder / f"{stem}.trace.jsonl", folder / f"{stem}.rrd"
    _check_out(out, _default(out, "trace file", hint), a.force)
    _check_out(rrd, _default(rrd, "recording", hint), a.force)
    print(f"graspcert demo: running the default scenario '{sc.name}'")
    code = _do_run(sc, out, as_json=False)
    if code == 0:
        from graspcert import verifier
        from graspcert.traces.io import TraceError
        from graspcert.viewer.record import RecordingError, ViewError, save_rrd

        report = verifier.check(out, world=True)
        verdict = "ACCEPTED" if report.accepted else "REJECTED"
        print(f"  independent verifier: {verdict} ({report.events} events checked; "
              f"graspcert verify {out})")
        if not report.accepted:
            for v in report.violations[:5]:
                print(f"    {v.invariant} at event {v.seq}: {v.message}")
            code = 1

        try:
            save_rrd(out, rrd)
        except (RecordingError, TraceError, ViewError) as e:
            raise UsageError(str(e)) from None
        print(f"  the Rerun recording is in {rrd}; open it with: {_rerun_command()} {rrd}")
        print(f"  (or: graspcert view {out} --spawn, or --serve for a web viewer)")
    return code


# ---------------------------------------------------------------- Rerun viewing


def _rrd_name(trace: Path) -> str:
    name = trace.name
    for ext in (".gz", ".jsonl", ".json"):
        name = name.removesuffix(ext)
    return f"{name.lstrip('.') or 'trace'}.rrd"


def _open_session(app: str, save: Path | None, spawn: bool, serve: bool) -> Any:
    """The recording's sinks; a viewer that cannot start is one line and exit 2."""
    from graspcert.viewer.sinks import GRPC_PORT, Session, SinkError, has_display, port_in_use

    if spawn and not has_display() and not port_in_use(GRPC_PORT):
        raise UsageError("--spawn: no display (DISPLAY/WAYLAND_DISPLAY unset) and no viewer "
                         f"on 127.0.0.1:{GRPC_PORT}; use --save FILE.rrd or --serve")
    try:
        return Session(save=save, spawn=spawn, serve=serve, app=app)
    except SinkError as e:
        raise UsageError(str(e)) from None


def _verify(trace: Path) -> Any:
    """The verifier's report on a trace (``verifier.check``)."""
    try:
        verifier = importlib.import_module("graspcert.verifier")
    except ImportError as e:
        raise UsageError(f"--verify: cannot import the verifier ({e})") from None
    try:
        return verifier.check(trace, world=True)
    except verifier.UnusableTrace as e:
        msg = " ".join(str(e).split())
        if not msg.startswith(str(trace)):
            msg = f"{trace}: {msg}"
        raise UsageError(f"--verify: {msg}") from None


def _rerun_command() -> str:
    """How to start the Rerun viewer from here: ``rerun`` when it is on PATH, else the
    one installed beside this Python (a venv that is not activated)."""
    import shutil

    beside = Path(sys.executable).parent / "rerun"
    found = shutil.which("rerun")
    if found is not None and Path(found).resolve() == beside.resolve():
        return "rerun"
    return str(beside) if beside.exists() else "rerun"


def _looks_like_scenario(path: Path) -> bool:
    """Whether a file that is no trace reads as a scenario: TOML (up to 1 MiB) with a
    ``[space]`` or ``[robot]`` table."""
    try:
        if not_regular(path) is not None or path.stat().st_size > 1 << 20:
            return False
        data = tomllib.loads(file_text(path))
    except (OSError, ValueError, RecursionError):  # FileProblem, TOMLDecodeError too
        return False
    return isinstance(data.get("space"), dict) or isinstance(data.get("robot"), dict)


def _after_view(session: Any, out: Any) -> None:
    if session.save_path is not None:
        print(f"  Rerun recording: {session.save_path}; open it with: {_rerun_command()} "
              f"{session.save_path}", file=out)
    if session.url is not None:
        print(f"  web viewer (127.0.0.1 only): {session.url}  (Ctrl-C stops it)", file=out)


def _cmd_view(a: argparse.Namespace) -> int:
    from graspcert.traces.io import BadLine, TraceError, scan_trace
    from graspcert.viewer import record as tv

    trace = Path(a.trace)
    try:  # lines that are not records are skipped later; no usable header is exit 2
        items = list(scan_trace(trace))
    except TraceError as e:
        if _looks_like_scenario(trace):
            raise UsageError(f"{trace}: looks like a scenario file, not a proof trace; run it "
                             f"with: graspcert run {trace} (then view the trace it writes)") \
                from None
        raise UsageError(str(e)) from None
    header = items[0]
    assert not isinstance(header, BadLine)
    try:
        shape = tv.check_header(header)
    except tv.ViewError as e:
        raise UsageError(f"{trace}: line 1: {e}") from None
    try:
        joints = tv.parse_joints(a.joints, len(shape.sizes)) if a.joints else None
        plane = tv.check_slice(a.slice, len(shape.sizes)) if a.slice else None
    except tv.ViewError as e:
        raise UsageError(str(e)) from None
    report = _verify(trace) if a.verify else None
    save = _recording_path("--save", a.save, trace, None, a.force)
    spawn, serve = a.spawn, a.serve
    if save is None and not spawn and not serve:
        from graspcert.viewer.sinks import has_display

        spawn = has_display()
        if not spawn:
            save = Path(_rrd_name(trace))
            _check_out(save, _default(save, "recording", "give another with --save FILE.rrd"),
                       a.force)
    session = _open_session(tv.app_id(header.get("scenario"), joints, plane), save, spawn, serve)
    try:
        viewer = tv.TraceViewer(session.rec, joints=joints, slice_joints=plane).feed(items)
        viewer.finish()
        if report is not None:
            viewer.mark_report(report)
    except tv.ViewError as e:
        session.close()
        session.stop_server()
        raise UsageError(f"{trace}: {e}") from None
    except BaseException:  # Ctrl-C while drawing: leave no web server behind
        session.stop_server()
        raise
    session.close()
    for w in viewer.warnings[:10]:
        print(f"graspcert: warning: {trace}: {w}", file=sys.stderr)
    if viewer.problems > 10:
        print(f"graspcert: warning: {trace}: {viewer.problems - 10} more WARN lines in the "
              "recording's event log", file=sys.stderr)
    skipped = [i for i in items if isinstance(i, BadLine)]
    unreadable = sum(not b.fatal for b in skipped)
    n_events = len(items) - 1 - len(skipped)
    not_drawn = viewer.problems - len(skipped)
    print(f"{trace}: {n_events - not_drawn} events drawn"
          + (f", {not_drawn} not drawn (malformed)" if not_drawn else "")
          + (f", {unreadable} unreadable line{'s' * (unreadable > 1)} skipped"
             if unreadable else "")
          + ("; the trace is truncated (cut off or corrupt at its end)" if viewer.truncated
             else "" if viewer.ended else "; no end record (the run did not finish)"))
    if report is not None:
        bad = list(report.violations)
        names = ", ".join(sorted({str(v.invariant) for v in bad}))
        print(f"  verifier: {'accepted' if report.accepted else 'REJECTED'}"
              + (f", {_count(len(bad), 'violation')} ({names}) marked on the timeline"
                 if bad else ""))
    if spawn:
        print("  sent to the Rerun viewer on 127.0.0.1")
    _after_view(session, sys.stdout)
    session.serve_until_interrupted()
    return 0


def _run_with_view(sc: Scenario, out: Path, mode: str, a: argparse.Namespace,
                   sc_file: Path | None) -> int:
    """``run --view``: stream the run to a viewer while it happens (a TraceWriter observer)."""
    from graspcert.viewer import record as tv
    from graspcert.viewer.sinks import has_display

    if mode == "auto":
        mode = "spawn" if has_display() else "save"
    save = _recording_path("--rrd", a.rrd, out, sc_file, a.force)
    if mode == "save" and save is None:
        save = out.parent / _rrd_name(out)
        _check_out(save, _default(save, "recording", "give another with --rrd FILE.rrd"),
                   a.force)
    header = header_record(header_fields(sc))  # line 1 of the trace the run will write
    try:
        shape = tv.check_header(header)
        joints = tv.parse_joints(a.joints, len(shape.sizes)) if a.joints else None
        plane = tv.check_slice(a.slice, len(shape.sizes)) if a.slice else None
    except tv.ViewError as e:
        raise UsageError(f"{sc.name}: {e}") from None
    session = _open_session(tv.app_id(header["scenario"], joints, plane), save,
                            mode == "spawn", mode == "serve")
    msg = sys.stderr if a.json else sys.stdout
    if session.url is not None:
        print(f"graspcert: streaming to the web viewer at {session.url}", file=msg)
    viewer = tv.TraceViewer(session.rec, header=header, joints=joints, slice_joints=plane)
    try:
        code = _do_run(sc, out, a.json, observers=[viewer.observe])
        viewer.finish()
    finally:
        session.close()
    if code == 0:
        _after_view(session, msg)
        session.serve_until_interrupted()
    else:
        session.stop_server()
    return code


_FORCE_HELP = "write over an existing file that is not a graspcert trace or Rerun recording"


def build_parser() -> argparse.ArgumentParser:
    summary = " ".join(__doc__.split("\n\n")[0].split()).replace("``", "") if __doc__ else None
    p = _Parser(prog="graspcert", description=summary)
    p.add_argument("--version", action="version", version=f"graspcert {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    r = sub.add_parser("run", help="run the Algorithm on a scenario and write its proof trace")
    r.add_argument("scenario", help="a scenario file, or a built-in name (graspcert scenarios)")
    r.add_argument("-o", "--output", help="trace file (.jsonl, or .jsonl.gz for gzip); "
                   "default <name>.trace.jsonl here, the scenario name made a plain file name")
    r.add_argument("--json", action="store_true", help="print one JSON object with the result")
    r.add_argument("--memory", choices=MEMORY_MODES, help="override options.memory")
    r.add_argument("--order", choices=TARGET_ORDERS, help="override options.target_order")
    r.add_argument("--planner", choices=PLANNERS, help="override options.planner (PI's search)")
    r.add_argument("--view", nargs="?", const="auto", choices=("auto", "spawn", "serve", "save"),
                   help="stream the run to Rerun while it happens: spawn the native viewer, "
                   "serve the web viewer on 127.0.0.1, or save an .rrd (default: spawn when "
                   "there is a display, else save)")
    r.add_argument("--rrd", metavar="FILE.rrd", help="also write the recording here (alone, "
                   "it means --view save; the default for save: next to the trace)")
    r.add_argument("--joints", metavar="I,J[,K]", help="with --view: the joints to draw, as "
                   "for graspcert view --joints")
    r.add_argument("--slice", metavar="I,J", help="with --view: the two joints of the slice "
                   "through the robot, as for graspcert view --slice")
    r.add_argument("--dry-run", action="store_true",
                   help="only check the scenario and print what the run would use "
                   "(as graspcert check)")
    r.add_argument("--force", action="store_true", help=_FORCE_HELP)
    r.set_defaults(func=_cmd_run)
    s = sub.add_parser("scenarios", help="list the built-in scenarios")
    s.add_argument("--show", metavar="NAME", help="print a built-in's scenario file")
    s.add_argument("--json", action="store_true", help="print one JSON object for scripts")
    s.set_defaults(func=_cmd_scenarios)
    n = sub.add_parser("new", help="write a commented scenario template that runs as it is")
    n.add_argument("file", help="the scenario file to write (NAME.toml)")
    n.add_argument("--robot", choices=("cspace", "planar-arm", "urdf"), default="planar-arm",
                   help="the robot kind (default planar-arm)")
    n.add_argument("--force", action="store_true", help="write over an existing file")
    n.set_defaults(func=_cmd_new)
    ck = sub.add_parser("check", help="validate a scenario and print what a run would use")
    ck.add_argument("scenario", help="a scenario file, or a built-in name")
    ck.add_argument("--json", action="store_true", help="print one JSON object")
    ck.set_defaults(func=_cmd_check)
    d = sub.add_parser("demo", help="run the default built-in scenario")
    d.add_argument("--dir", default="graspcert-demo", help="output folder (default graspcert-demo)")
    d.add_argument("--force", action="store_true", help=_FORCE_HELP)
    d.set_defaults(func=_cmd_demo)
    v = sub.add_parser("view", help="show a proof trace in Rerun (docs/viewer.md)")
    v.add_argument("trace", help="a proof trace (.jsonl or .jsonl.gz) from any producer")
    v.add_argument("--save", metavar="FILE.rrd", help="write a Rerun recording (the default, "
                   "as <trace name>.rrd, when there is no display)")
    v.add_argument("--spawn", action="store_true", help="open the native Rerun viewer")
    v.add_argument("--serve", action="store_true",
                   help="serve the web viewer on 127.0.0.1 until Ctrl-C")
    v.add_argument("--verify", action="store_true",
                   help="run the verifier and mark every violation on the timeline")
    v.add_argument("--joints", metavar="I,J[,K]",
                   help="joints to draw for a space of more than 3 (default 0,1,2; for a "
                   "urdf arm the three along which q0 and B_T differ most)")
    v.add_argument("--slice", metavar="I,J",
                   help="for 3 joints or more: the two joints of the slice through the robot's "
                   "configuration, every other joint held at its value (default: the first "
                   "two drawn joints)")
    v.add_argument("--force", action="store_true", help=_FORCE_HELP)
    v.set_defaults(func=_cmd_view)
    c = sub.add_parser("campaign", help="many verified runs from a spec, summarised and "
                       "plotted (docs/campaigns.md)")
    c.add_argument("spec", help="a campaign spec (TOML; docs/campaigns.md)")
    c.add_argument("-o", "--output", required=True, metavar="DIR",
                   help="the campaign's folder (new, or with --resume the one to continue)")
    c.add_argument("--jobs", type=int, metavar="N",
                   help="worker processes (default: the number of cores)")
    c.add_argument("--dask", metavar="ADDRESS", help="run on a Dask cluster: the scheduler's "
                   "address, or 'local' for a LocalCluster here (pip install 'graspcert[dask]')")
    c.add_argument("--resume", action="store_true", help="continue the campaign in DIR: "
                   "runs whose trace and row are there and verify are not made again")
    c.set_defaults(func=_cmd_campaign)
    vf = sub.add_parser("verify", add_help=False,
                        help="check proof traces with the independent verifier "
                        "(graspcert-verify; docs/verifier.md)")
    vf.add_argument("args", nargs=argparse.REMAINDER,
                    help="TRACE... [--json] [--no-world], passed to graspcert-verify")
    vf.set_defaults(func=_cmd_verify)
    return p


def _cmd_campaign(a: argparse.Namespace) -> int:
    """``graspcert campaign SPEC -o DIR``: exit 0 every run verified and ACCEPTED, 1 some
    run crashed, timed out, was invalid or REJECTED, 2 a bad spec or folder, 130
    interrupted (the rows so far are kept; --resume continues)."""
    from graspcert.campaigns import driver
    from graspcert.campaigns.spec import SpecError, load

    try:
        spec = load(a.spec)
        summary = driver.run(spec, Path(a.output), jobs=a.jobs, dask=a.dask,
                             resume=a.resume)
    except (SpecError, driver.CampaignError) as e:
        return _fail(str(e))
    parts = [f"{n} {k}" for k, n in sorted(summary.outcomes.items())]
    kept = f"; {summary.skipped} kept from before" if summary.skipped else ""
    note = "" if summary.plots else " (no plots: pip install 'graspcert[campaign]')"
    print(f"campaign {spec.name}: {summary.total} runs: {', '.join(parts) or 'none'}{kept}; "
          f"{summary.out / 'results.csv'}, {summary.out / 'summary.md'}{note}")
    if summary.interrupted:
        print("graspcert: interrupted; continue with --resume", file=sys.stderr)
    return summary.status


def _cmd_verify(a: argparse.Namespace) -> int:
    """``graspcert verify ARGS``: the verifier's own command line, named ``graspcert verify``."""
    from graspcert.verifier.cli import main as verify_main

    code: int = verify_main(list(a.args), prog="graspcert verify")
    return code


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args[:1] == ["verify"]:  # every option goes to the verifier's own parser
        return _cmd_verify(argparse.Namespace(args=args[1:]))
    parser = build_parser()
    # known even if parsing fails: every --json command prints one object, errors too
    as_json = args[:1] in (["run"], ["check"], ["scenarios"]) and "--json" in args
    try:
        a = parser.parse_args(argv)
        if not getattr(a, "func", None):
            parser.print_help()
            return 2
        code: int = a.func(a)
        return code
    except (UsageError, ScenarioError) as e:
        return _fail(str(e), as_json)
    except UndecidedSign as e:  # while loading (q0, an object's grasps): not bad input
        print(f"graspcert: error: {e}", file=sys.stderr)
        if as_json:
            _json_status("UNDECIDED", 3, str(e))
        return 3
    except OSError as e:
        name = getattr(e, "filename", None)
        return _fail(f"{name}: {e.strerror or e}" if name else str(e.strerror or e), as_json)
    except KeyboardInterrupt:
        print("graspcert: interrupted", file=sys.stderr)
        if as_json:
            _json_status("INTERRUPTED", 130, "interrupted")
        return 130
