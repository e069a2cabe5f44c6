"""The commands that draw a proof trace in Rerun: ``view`` (a trace from any producer),
``demo`` (the default built-in run, checked and recorded) and ``run --view`` (a run
streamed to the viewer while it happens).

Rerun, the viewer and the verifier are imported inside the functions that use them, on
purpose: this module is imported by every ``graspcert`` command (the parser names its
commands), and ``graspcert --version`` or a plain run must not pay for them.
"""

from __future__ import annotations

import argparse
import importlib
import shutil
import sys
import tomllib
from pathlib import Path
from typing import Any

from graspcert import scenarios
from graspcert.api import load_scenario
from graspcert.cli.policy import (
    UsageError,
    check_out,
    default_path,
    given,
    not_a_scenario,
    plural,
    safe_name,
    same_file,
)
from graspcert.cli.running import do_run
from graspcert.reference.algorithm import header_fields
from graspcert.reference.scenario import Scenario
from graspcert.traces.files import file_text, not_regular
from graspcert.traces.io import BadLine, TraceError, header_record, scan_trace


def rrd_name(trace: Path) -> str:
    """The default recording's file name for a trace: its name, ``.rrd`` for the ends."""
    name = trace.name
    for ext in (".gz", ".jsonl", ".json"):
        name = name.removesuffix(ext)
    return f"{name.lstrip('.') or 'trace'}.rrd"


def recording_path(opt: str, arg: str | None, trace: Path,
                   sc_file: Path | None, force: bool) -> Path | None:
    """The .rrd an option names (or None): writable, and neither the trace nor a scenario."""
    save = given(opt, arg)
    if save is not None:
        check_out(save, f"{opt} {save}", force)
        if same_file(save, trace):
            raise UsageError(f"{opt} {save}: is the trace file itself")
        not_a_scenario(f"{opt} {save}", save, sc_file)
    return save


def open_session(app: str, save: Path | None, spawn: bool, serve: bool) -> Any:
    """The recording's sinks; a viewer that cannot start is one line and exit 2."""
    from graspcert.viewer.sinks import GRPC_PORT, Session, SinkError, has_display, port_in_use

    if spawn and not has_display() and not port_in_use(GRPC_PORT):
        raise UsageError("--spawn: no display (DISPLAY/WAYLAND_DISPLAY unset) and no viewer "
                         f"on 127.0.0.1:{GRPC_PORT}; use --save FILE.rrd or --serve")
    try:
        return Session(save=save, spawn=spawn, serve=serve, app=app)
    except SinkError as e:
        raise UsageError(str(e)) from None


def verify_report(trace: Path) -> Any:
    """The verifier's report on a trace (``verifier.check``), for ``view --verify``; the
    verifier is looked up by name when asked for (the tests put a stand-in there)."""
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


def rerun_command() -> str:
    """How to start the Rerun viewer from here: ``rerun`` when it is on PATH, else the
    one installed beside this Python (a venv that is not activated)."""
    beside = Path(sys.executable).parent / "rerun"
    found = shutil.which("rerun")
    if found is not None and Path(found).resolve() == beside.resolve():
        return "rerun"
    return str(beside) if beside.exists() else "rerun"


def looks_like_scenario(path: Path) -> bool:
    """Whether a file that is no trace reads as a scenario: TOML (up to 1 MiB) with a
    ``[space]`` or ``[robot]`` table."""
    try:
        if not_regular(path) is not None or path.stat().st_size > 1 << 20:
            return False
        data = tomllib.loads(file_text(path))
    except (OSError, ValueError, RecursionError):  # FileProblem, TOMLDecodeError too
        return False
    return isinstance(data.get("space"), dict) or isinstance(data.get("robot"), dict)


def after_view(session: Any, out: Any) -> None:
    if session.save_path is not None:
        print(f"  Rerun recording: {session.save_path}; open it with: {rerun_command()} "
              f"{session.save_path}", file=out)
    if session.url is not None:
        print(f"  web viewer (127.0.0.1 only): {session.url}  (Ctrl-C stops it)", file=out)


def cmd_view(a: argparse.Namespace) -> int:
    from graspcert.viewer import record as tv

    trace = Path(a.trace)
    try:  # lines that are not records are skipped later; no usable header is exit 2
        items = list(scan_trace(trace))
    except TraceError as e:
        if looks_like_scenario(trace):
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
    report = verify_report(trace) if a.verify else None
    save = recording_path("--save", a.save, trace, None, a.force)
    spawn, serve = a.spawn, a.serve
    if save is None and not spawn and not serve:
        from graspcert.viewer.sinks import has_display

        spawn = has_display()
        if not spawn:
            save = Path(rrd_name(trace))
            check_out(save, default_path(save, "recording", "give another with --save FILE.rrd"),
                      a.force)
    session = open_session(tv.app_id(header.get("scenario"), joints, plane), save, spawn, serve)
    try:
        viewer = tv.TraceViewer(session.rec, joints=joints, slice_joints=plane,
                                blueprint=False).feed(items)
        viewer.finish()
        viewer.send_layout()  # once, sized to the whole trace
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
              + (f", {plural(len(bad), 'violation')} ({names}) marked on the timeline"
                 if bad else ""))
    if spawn:
        print("  sent to the Rerun viewer on 127.0.0.1")
    after_view(session, sys.stdout)
    session.serve_until_interrupted()
    return 0


def run_with_view(sc: Scenario, out: Path, mode: str, a: argparse.Namespace,
                  sc_file: Path | None) -> int:
    """``run --view``: stream the run to a viewer while it happens (a TraceWriter observer)."""
    from graspcert.viewer import record as tv
    from graspcert.viewer.sinks import has_display

    if mode == "auto":
        mode = "spawn" if has_display() else "save"
    save = recording_path("--rrd", a.rrd, out, sc_file, a.force)
    if mode == "save" and save is None:
        save = out.parent / rrd_name(out)
        check_out(save, default_path(save, "recording", "give another with --rrd FILE.rrd"),
                  a.force)
    header = header_record(header_fields(sc))  # line 1 of the trace the run will write
    try:
        shape = tv.check_header(header)
        joints = tv.parse_joints(a.joints, len(shape.sizes)) if a.joints else None
        plane = tv.check_slice(a.slice, len(shape.sizes)) if a.slice else None
    except tv.ViewError as e:
        raise UsageError(f"{sc.name}: {e}") from None
    session = open_session(tv.app_id(header["scenario"], joints, plane), save,
                           mode == "spawn", mode == "serve")
    msg = sys.stderr if a.json else sys.stdout
    if session.url is not None:
        print(f"graspcert: streaming to the web viewer at {session.url}", file=msg)
    viewer = tv.TraceViewer(session.rec, header=header, joints=joints, slice_joints=plane)
    try:
        code = do_run(sc, out, a.json, observers=[viewer.observe])
        viewer.finish()
    finally:
        session.close()
    if code == 0:
        after_view(session, msg)
        session.serve_until_interrupted()
    else:
        session.stop_server()
    return code


def cmd_demo(a: argparse.Namespace) -> int:
    """``graspcert demo``: run the default built-in, check its trace with the verifier and
    write its Rerun recording, both in ``--dir``."""
    sc = load_scenario(scenarios.DEFAULT)
    folder = given("--dir", a.dir, "folder name") or Path("graspcert-demo")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"--dir {folder}: cannot create ({e.strerror or 'error'})") from None
    stem = safe_name(sc.name)
    hint = "choose another folder with --dir"
    out, rrd = folder / f"{stem}.trace.jsonl", folder / f"{stem}.rrd"
    check_out(out, default_path(out, "trace file", hint), a.force)
    check_out(rrd, default_path(rrd, "recording", hint), a.force)
    print(f"graspcert demo: running the default scenario '{sc.name}'")
    code = do_run(sc, out, as_json=False)
    if code == 0:
        from graspcert import verifier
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
        print(f"  the Rerun recording is in {rrd}; open it with: {rerun_command()} {rrd}")
        print(f"  (or: graspcert view {out} --spawn, or --serve for a web viewer)")
    return code
