"""The ``graspcert`` command: run scenarios, list them, run the demo.

Exit status: 0 done, 2 bad input (one line on stderr naming the problem), 130
interrupted (the trace written so far is kept, without its ``end`` record).
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import scenarios
from graspcert import __version__, load_scenario, run
from reference.algorithm import Run, RunResult
from reference.scenario import MEMORY_MODES, TARGET_ORDERS, Scenario, ScenarioError
from traces.io import Observer


class UsageError(Exception):
    """Bad input from the command line: print one line, exit 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


def _fail(msg: str) -> int:
    print(f"graspcert: error: {msg}", file=sys.stderr)
    return 2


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


def _output_path(arg: str | None, sc: Scenario) -> Path:
    out = Path(arg) if arg else Path(f"{sc.name}.trace.jsonl")
    if out.is_dir():
        raise UsageError(f"-o {out}: is a directory")
    if not out.parent.exists():
        raise UsageError(f"-o {out}: folder {out.parent} does not exist")
    return out


def _summary(sc: Scenario, res: RunResult, trace: Path) -> dict[str, object]:
    c = res.counts
    return {
        "scenario": sc.name,
        "result": res.claim,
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
        res = run(sc, out, observers=observers, on_progress=progress)
    except KeyboardInterrupt:
        print(f"graspcert: interrupted; the trace so far (no end record) is in {out}",
              file=sys.stderr)
        return 130
    if as_json:
        print(json.dumps(_summary(sc, res, out)))
    elif not quiet:
        _print_human(sc, res, out)
    return 0


def _cmd_run(a: argparse.Namespace) -> int:
    sc = load_scenario(a.scenario)
    overrides = {k: v for k, v in (("memory", a.memory), ("target_order", a.order)) if v}
    if overrides:
        sc = sc.with_options(**overrides)
    out = _output_path(a.output, sc)
    if Path(a.scenario).exists() and out.resolve() == Path(a.scenario).resolve():
        raise UsageError(f"-o {out}: is the scenario file itself")
    if a.view is not None:
        return _run_with_view(sc, out, a)
    return _do_run(sc, out, a.json)


def _cmd_scenarios(a: argparse.Namespace) -> int:
    for name in scenarios.names():
        sc = load_scenario(name)
        first = sc.spec["description"].strip().split("\n\n")[0].replace("\n", " ")
        print(f"{name:24s} {sc.lattice.dim} joints, {sc.lattice.size:>13,} lattice points. {first}")
    return 0


def _cmd_demo(a: argparse.Namespace) -> int:
    sc = load_scenario(scenarios.DEFAULT)
    folder = Path(a.dir)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"--dir {folder}: cannot create ({e.__class__.__name__})") from None
    out = folder / f"{sc.name}.trace.jsonl"
    print(f"graspcert demo: running the default scenario '{sc.name}'")
    code = _do_run(sc, out, as_json=False)
    if code == 0:
        import verifier
        from traces.view import save_rrd

        report = verifier.check(out, world=True)
        verdict = "ACCEPTED" if report.accepted else "REJECTED"
        print(f"  independent verifier: {verdict} ({report.events} events checked; "
              f"graspcert verify {out})")
        if not report.accepted:
            for v in report.violations[:5]:
                print(f"    {v.invariant} at event {v.seq}: {v.message}")
            code = 1

        rrd = folder / f"{sc.name}.rrd"
        save_rrd(out, rrd)
        print(f"  the Rerun recording is in {rrd}; open it with: rerun {rrd}")
        print(f"  (or: graspcert view {out} --spawn, or --serve for a web viewer)")
    return code


# ---------------------------------------------------------------- Rerun viewing


def _check_rrd(opt: str, path: Path) -> Path:
    if path.is_dir():
        raise UsageError(f"{opt} {path}: is a directory")
    if not path.parent.exists():
        raise UsageError(f"{opt} {path}: folder {path.parent} does not exist")
    return path


def _rrd_name(trace: Path) -> str:
    name = trace.name
    for ext in (".gz", ".jsonl", ".json"):
        name = name.removesuffix(ext)
    return f"{name}.rrd"


def _open_session(app: str, save: Path | None, spawn: bool, serve: bool) -> Any:
    """The recording's sinks; a viewer that cannot start is one line and exit 2."""
    from traces.view_sinks import GRPC_PORT, Session, SinkError, has_display, port_in_use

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
        verifier = importlib.import_module("verifier")
    except ImportError as e:
        raise UsageError(f"--verify: cannot import the verifier ({e})") from None
    try:
        return verifier.check(trace, world=True)
    except verifier.UnusableTrace as e:
        raise UsageError(f"--verify: {e}") from None


def _after_view(session: Any, out: Any) -> None:
    if session.save_path is not None:
        print(f"  Rerun recording: {session.save_path}; open it with: rerun {session.save_path}",
              file=out)
    if session.url is not None:
        print(f"  web viewer (127.0.0.1 only): {session.url}  (Ctrl-C stops it)", file=out)


def _cmd_view(a: argparse.Namespace) -> int:
    from traces import view as tv
    from traces.io import TraceError, read_all

    trace = Path(a.trace)
    try:
        records = read_all(trace)
    except TraceError as e:
        raise UsageError(str(e)) from None
    header = records[0]
    try:
        n = len(header["q0"])
        joints = tv.parse_joints(a.joints, n) if a.joints else None
    except (KeyError, TypeError) as e:
        raise UsageError(f"{trace}: line 1: the header has no usable q0 ({e})") from None
    except tv.ViewError as e:
        raise UsageError(str(e)) from None
    report = _verify(trace) if a.verify else None
    save = _check_rrd("--save", Path(a.save)) if a.save else None
    if save is not None and save.resolve() == trace.resolve():
        raise UsageError(f"--save {save}: is the trace itself")
    spawn, serve = a.spawn, a.serve
    if save is None and not spawn and not serve:
        from traces.view_sinks import has_display

        spawn = has_display()
        save = None if spawn else Path(_rrd_name(trace))
    session = _open_session(tv.app_id(header.get("scenario"), joints), save, spawn, serve)
    try:
        viewer = tv.TraceViewer(session.rec, joints=joints).feed(records)
        if report is not None:
            viewer.mark_report(report)
    except tv.ViewError as e:
        session.close()
        session.stop_server()
        raise UsageError(f"{trace}: {e}") from None
    session.close()
    print(f"{trace}: {len(records) - 1} events drawn")
    if report is not None:
        bad = list(report.violations)
        names = ", ".join(sorted({str(v.invariant) for v in bad}))
        print(f"  verifier: {'accepted' if report.accepted else 'REJECTED'}"
              + (f", {len(bad)} violations ({names}) marked on the timeline" if bad else ""))
    if spawn:
        print("  sent to the Rerun viewer on 127.0.0.1")
    _after_view(session, sys.stdout)
    session.serve_until_interrupted()
    return 0


def _run_with_view(sc: Scenario, out: Path, a: argparse.Namespace) -> int:
    """``run --view``: stream the run to a viewer while it happens (a TraceWriter observer)."""
    from traces import view as tv
    from traces.view_sinks import has_display

    mode = a.view
    if mode == "auto":
        mode = "spawn" if has_display() else "save"
    save = _check_rrd("--rrd", Path(a.rrd)) if a.rrd else None
    if save is not None and save.resolve() == out.resolve():
        raise UsageError(f"--rrd {save}: is the trace file itself")
    if mode == "save" and save is None:
        save = out.parent / _rrd_name(out)
    session = _open_session(tv.app_id(sc.spec), save, mode == "spawn", mode == "serve")
    msg = sys.stderr if a.json else sys.stdout
    if session.url is not None:
        print(f"graspcert: streaming to the web viewer at {session.url}", file=msg)
    viewer = tv.TraceViewer(session.rec, scenario=sc)
    try:
        code = _do_run(sc, out, a.json, observers=[viewer.observe])
    finally:
        session.close()
    if code == 0:
        _after_view(session, msg)
        session.serve_until_interrupted()
    else:
        session.stop_server()
    return code


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="graspcert", description=__doc__.split("\n")[0] if __doc__ else None)
    p.add_argument("--version", action="version", version=f"graspcert {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    r = sub.add_parser("run", help="run the Algorithm on a scenario and write its proof trace")
    r.add_argument("scenario", help="a scenario file, or a built-in name (graspcert scenarios)")
    r.add_argument("-o", "--output", help="trace file (.jsonl, or .jsonl.gz for gzip); "
                   "default <name>.trace.jsonl")
    r.add_argument("--json", action="store_true", help="print one JSON object with the result")
    r.add_argument("--memory", choices=MEMORY_MODES, help="override options.memory")
    r.add_argument("--order", choices=TARGET_ORDERS, help="override options.target_order")
    r.add_argument("--view", nargs="?", const="auto", choices=("auto", "spawn", "serve", "save"),
                   help="stream the run to Rerun while it happens: spawn the native viewer, "
                   "serve the web viewer on 127.0.0.1, or save an .rrd (default: spawn when "
                   "there is a display, else save)")
    r.add_argument("--rrd", metavar="FILE.rrd", help="with --view: also write the recording "
                   "here (default for save: next to the trace)")
    r.set_defaults(func=_cmd_run)
    s = sub.add_parser("scenarios", help="list the built-in scenarios")
    s.set_defaults(func=_cmd_scenarios)
    d = sub.add_parser("demo", help="run the default built-in scenario")
    d.add_argument("--dir", default="graspcert-demo", help="output folder (default graspcert-demo)")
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
                   help="joints to draw for a space of more than 3 (default 0,1,2)")
    v.set_defaults(func=_cmd_view)
    vf = sub.add_parser("verify", add_help=False,
                        help="check proof traces with the independent verifier "
                        "(graspcert-verify; docs/verifier.md)")
    vf.add_argument("args", nargs=argparse.REMAINDER,
                    help="TRACE... [--json] [--no-world], passed to graspcert-verify")
    vf.set_defaults(func=_cmd_verify)
    return p


def _cmd_verify(a: argparse.Namespace) -> int:
    """``graspcert verify ARGS``: the verifier's own command line, unchanged."""
    from verifier.cli import main as verify_main

    code: int = verify_main(list(a.args))
    return code


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args[:1] == ["verify"]:  # every option goes to the verifier's own parser
        return _cmd_verify(argparse.Namespace(args=args[1:]))
    parser = build_parser()
    try:
        a = parser.parse_args(argv)
        if not getattr(a, "func", None):
            parser.print_help()
            return 2
        code: int = a.func(a)
        return code
    except UsageError as e:
        return _fail(str(e))
    except ScenarioError as e:
        return _fail(str(e))
    except OSError as e:
        return _fail(f"{getattr(e, 'filename', '') or ''}: {e.strerror or e}")
