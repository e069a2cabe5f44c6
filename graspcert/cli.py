"""The ``graspcert`` command: run scenarios, list them, run the demo.

Exit status: 0 done, 2 bad input (one line on stderr naming the problem), 130
interrupted (the trace written so far is kept, without its ``end`` record).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import NoReturn

import scenarios
from graspcert import __version__, load_scenario, run
from reference.algorithm import Run, RunResult
from reference.scenario import MEMORY_MODES, TARGET_ORDERS, Scenario, ScenarioError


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


def _do_run(sc: Scenario, out: Path, as_json: bool, quiet: bool = False) -> int:
    progress = _Progress(enabled=not as_json and not quiet)
    try:
        res = run(sc, out, on_progress=progress)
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
        print(f"  the proof trace is in {out}")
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
    r.set_defaults(func=_cmd_run)
    s = sub.add_parser("scenarios", help="list the built-in scenarios")
    s.set_defaults(func=_cmd_scenarios)
    d = sub.add_parser("demo", help="run the default built-in scenario")
    d.add_argument("--dir", default="graspcert-demo", help="output folder (default graspcert-demo)")
    d.set_defaults(func=_cmd_demo)
    return p


def main(argv: list[str] | None = None) -> int:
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
