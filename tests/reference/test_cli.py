"""The command line: results, JSON output, and bad input (one line, exit 2)."""

from __future__ import annotations

import errno
import io
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from graspcert import scenarios
from tests.support import EXAMPLES, subprocess_env

GOOD = """
name = "t"
[space]
lower = [0.0, 0.0]
upper = [1.0, 1.0]
points = [11, 11]
[robot]
kind = "cspace"
[[obstacles]]
box = { lower = [0.4, 0.0], upper = [0.5, 0.8] }
[sensor]
radius = 0.15
[start]
q = [0.0, 0.0]
[targets]
configurations = [[1.0, 0.0]]
"""


def cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "graspcert", *args], capture_output=True,
                          text=True, cwd=cwd, env=subprocess_env(), timeout=120)


def test_run_json(tmp_path: Path) -> None:
    (tmp_path / "s.toml").write_text(GOOD)
    r = cli("run", str(tmp_path / "s.toml"), "-o", str(tmp_path / "t.jsonl"), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["claim"] == "grasped" and out["grasp"] == [10, 0]
    for key in ("moves", "path_changes", "sensor_calls", "plans", "trace"):
        assert key in out
    assert out["path_changes"] >= 1
    assert Path(out["trace"]).exists()


def test_run_human_summary_and_options(tmp_path: Path) -> None:
    r = cli("run", "sealed-start", "-o", str(tmp_path / "t.jsonl.gz"), "--memory", "per-call",
            "--order", "nearest")
    assert r.returncode == 0, r.stderr
    assert "cannot grasp" in r.stdout and "proof trace" in r.stdout
    assert (tmp_path / "t.jsonl.gz").read_bytes()[:2] == b"\x1f\x8b"


def test_scenarios_lists_every_builtin() -> None:
    r = cli("scenarios")
    assert r.returncode == 0
    for name in scenarios.names():
        assert name in r.stdout


def test_version() -> None:
    r = cli("--version")
    assert r.returncode == 0 and r.stdout.startswith("graspcert ")


def test_demo_writes_the_default_trace(tmp_path: Path) -> None:
    r = cli("demo", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "graspcert-demo" / f"{scenarios.DEFAULT}.trace.jsonl").exists()
    assert "grasped" in r.stdout


BAD = [
    ("unknown key", GOOD.replace("[sensor]", "[sensor]\nrange = 2"), "sensor.range: unknown key"),
    ("unknown top-level", GOOD + "\ncolour = 1\n", "colour: unknown key"),
    ("wrong length", GOOD.replace("upper = [1.0, 1.0]", "upper = [1.0]"),
     "space.upper: expected 2"),
    ("lower >= upper", GOOD.replace("upper = [1.0, 1.0]", "upper = [1.0, 0.0]"),
     "space.lower[1]: must be below"),
    ("one point", GOOD.replace("points = [11, 11]", "points = [11, 1]"),
     "space.points[1]: needs at least 2"),
    ("start off lattice", GOOD.replace("q = [0.0, 0.0]", "q = [0.05, 0.0]"),
     "start.q[0]: 0.05 is not a lattice value; nearest are 0 and 0.1"),
    ("target off lattice", GOOD.replace("[[1.0, 0.0]]", "[[1.0, 0.33]]"),
     "targets.configurations[0][1]: 0.33 is not a lattice value; nearest are 0.3 and 0.4"),
    ("start outside X", GOOD.replace("q = [0.0, 0.0]", "q = [-0.5, 0.0]"),
     "start.q[0]: -0.5 is outside X"),
    ("start forbidden", GOOD.replace("q = [0.0, 0.0]", "q = [0.4, 0.0]"),
     "start.q: the start configuration [0.4, 0.0] is forbidden"),
    ("radius below a move", GOOD.replace("radius = 0.15", "radius = 0.05"),
     "sensor.radius: 0.05 is less than one lattice move"),
    ("empty B_T", GOOD.replace("[[1.0, 0.0]]", "[]"), "targets: the target list B_T is empty"),
    ("repeated target", GOOD.replace("[[1.0, 0.0]]", "[[1.0, 0.0], [1.0, 0.0]]"),
     "targets.configurations[1]: repeats"),
    ("not toml", "name = ", "not valid TOML"),
    ("wrong type", GOOD.replace("radius = 0.15", 'radius = "big"'),
     "sensor.radius: expected a number"),
    ("missing table", GOOD.replace("[sensor]\nradius = 0.15\n", ""), "[sensor]: missing table"),
    ("bad kind", GOOD.replace('kind = "cspace"', 'kind = "hexapod"'),
     "robot.kind: expected one of"),
    ("arm obstacle in cspace", GOOD.replace("box = { lower = [0.4, 0.0], upper = [0.5, 0.8] }",
                                            "circle = { center = [0.4, 0.0], radius = 0.1 }"),
     "obstacles[0].circle: not an obstacle of a cspace robot"),
    ("bad memory option", GOOD + '\n[options]\nmemory = "forever"\n', "options.memory: expected"),
]


@pytest.mark.parametrize(("case", "text", "needle"), BAD, ids=[b[0] for b in BAD])
def test_bad_scenario_one_line_exit_2(case: str, text: str, needle: str, tmp_path: Path) -> None:
    (tmp_path / "s.toml").write_text(text)
    out = tmp_path / "keep.jsonl"
    out.write_text("precious\n")
    r = cli("run", str(tmp_path / "s.toml"), "-o", str(out))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert needle in lines[0], lines[0]
    assert out.read_text() == "precious\n", "a refused run must not touch the output"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["run", "/nonexistent/s.toml"], "no such file or built-in scenario"),
        (["run", "no-such-builtin"], "no such file or built-in scenario"),
        (["run", "two-link-reach", "-o", "/nonexistent/dir/t.jsonl"], "does not exist"),
        (["run"], "the following arguments are required"),
        (["frobnicate"], "invalid choice"),
        (["run", "two-link-reach", "--memory", "sometimes"], "invalid choice"),
    ],
)
def test_bad_command_line_one_line_exit_2(args: list[str], needle: str) -> None:
    r = cli(*args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], r.stderr


def test_unreadable_scenario_file(tmp_path: Path) -> None:
    p = tmp_path / "s.toml"
    p.write_bytes(b"\xff\xfe\x00binary")
    r = cli("run", str(p))
    assert r.returncode == 2 and "cannot read the file" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


# ------------------------------------------------------------------ output paths (review)


EXAMPLE = EXAMPLES / "two-link-reach.jsonl"


def named(text: str, name: str) -> str:
    return text.replace('name = "t"', f"name = {json.dumps(name)}")


@pytest.mark.parametrize(("name", "expected"), [
    ("/tmp/x/abs", "tmp-x-abs.trace.jsonl"),
    ("../../x/y", "x-y.trace.jsonl"),
    ("...", "scenario.trace.jsonl"),
    ("two link: détour", "two-link--d-tour.trace.jsonl"),
])
def test_default_trace_name_is_a_plain_file_here(name: str, expected: str,
                                                 tmp_path: Path) -> None:
    """Review item 4: the scenario name was used as a path (absolute, or with ..)."""
    here = tmp_path / "a" / "b"
    here.mkdir(parents=True)
    (tmp_path / "s.toml").write_text(named(GOOD, name))
    r = cli("run", str(tmp_path / "s.toml"), "--json", "--view", "save", cwd=here)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["trace"] == expected
    stem = expected.removesuffix(".jsonl")
    assert sorted(p.name for p in here.iterdir()) == sorted([expected, f"{stem}.rrd"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "s.toml"]


def test_default_trace_name_errors_do_not_mention_an_absent_option(tmp_path: Path) -> None:
    (tmp_path / "s.toml").write_text(named(GOOD, "x"))
    (tmp_path / "x.trace.jsonl").mkdir()
    r = cli("run", str(tmp_path / "s.toml"), cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr == ("graspcert: error: x.trace.jsonl (the default trace file; give another "
                        "with -o FILE): is a directory\n")


def test_output_cannot_be_a_builtin_scenario(tmp_path: Path) -> None:
    """Review item 5: -o could replace a built-in scenario file with a trace."""
    builtin = scenarios.path("two-link-reach")
    before = builtin.read_bytes()
    try:
        roundabout = builtin.parent / ".." / builtin.parent.name / builtin.name
        for args in (["two-link-reach", "-o", str(roundabout)],
                     ["two-link-detour", "-o", str(builtin)],
                     ["two-link-detour", "-o", str(tmp_path / "t.jsonl"), "--rrd", str(builtin)],
                     ["view", str(EXAMPLE), "--save", str(builtin)]):
            r = cli(*(args if args[0] == "view" else ["run", *args]))
            assert r.returncode == 2, r.stderr
            assert r.stderr.count("\n") == 1 and "scenario" in r.stderr, r.stderr
            assert builtin.read_bytes() == before
    finally:  # put it back only if it was changed: other tests (xdist workers) read it
        if builtin.read_bytes() != before:
            builtin.write_bytes(before)


def test_output_cannot_be_the_scenario_file(tmp_path: Path) -> None:
    (tmp_path / "s.toml").write_text(GOOD)
    r = cli("run", "s.toml", "-o", str(tmp_path / "s.toml"), cwd=tmp_path)
    assert r.returncode == 2 and "is the scenario file itself" in r.stderr
    assert (tmp_path / "s.toml").read_text() == GOOD


def test_rrd_alone_means_view_save(tmp_path: Path) -> None:
    r = cli("run", "two-link-reach", "-o", "t.jsonl", "--rrd", "z.rrd", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "z.rrd").stat().st_size > 0 and "z.rrd" in r.stdout


@pytest.mark.parametrize("args", [
    ["run", "two-link-reach", "-o", ""],
    ["run", "two-link-reach", "-o", "t.jsonl", "--rrd", ""],
    ["view", str(EXAMPLE), "--save", ""],
    ["demo", "--dir", ""],
])
def test_empty_file_names_are_refused(args: list[str], tmp_path: Path) -> None:
    r = cli(*args, cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "name is empty" in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []


def test_write_error_names_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    """A disk that fills during the run (``/dev/full`` itself is refused: a device)."""
    from graspcert import cli as gc
    from graspcert.cli import running

    def full(*args: object, **kwargs: object) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(running, "run", full)
    out = tmp_path / "t.jsonl"
    assert gc.main(["run", "two-link-reach", "-o", str(out)]) == 2
    assert capsys.readouterr().err == (f"graspcert: error: {out}: cannot write the trace "
                                       f"({os.strerror(errno.ENOSPC)})\n")


def test_verify_is_labelled_graspcert_verify() -> None:
    r = cli("verify", "--help")
    assert r.returncode == 0 and r.stdout.startswith("usage: graspcert verify ")
    r = cli("verify")
    assert r.returncode == 2 and r.stderr.startswith("graspcert verify: error: ")
    assert "graspcert-verify" not in r.stderr


def test_sigint_closes_the_gzip_trace_cleanly(tmp_path: Path) -> None:
    """Review item 3: Ctrl-C mid-run left a corrupt gzip stream; now a clean, shorter one.

    six-joint-giga with the A* planner: a run of seconds and a 100 kB trace (with the
    default planner it ends in a fraction of a second, before 20 kB, and this skipped)."""
    import gzip
    import signal
    import time

    out = tmp_path / "int.jsonl.gz"
    p = subprocess.Popen([sys.executable, "-m", "graspcert", "run", "six-joint-giga", "-o",
                          str(out), "--planner", "astar"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=subprocess_env())
    deadline = time.monotonic() + 60
    while (not out.exists() or out.stat().st_size < 20_000) and time.monotonic() < deadline:
        if p.poll() is not None:
            break
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    if p.returncode == 0:
        pytest.skip("the run finished before the interrupt")
    assert p.returncode == 130, err
    assert err.strip().splitlines()[-1] == (f"graspcert: interrupted; the trace so far (no end "
                                            f"record) is in {out}"), err
    assert "Traceback" not in err
    with gzip.open(out, "rt") as f:  # a complete gzip stream: no error at its end
        records = [json.loads(line) for line in f]
    assert records[0]["type"] == "header" and records[-1]["type"] != "end"
    assert [r["seq"] for r in records[1:]] == list(range(1, len(records)))


def test_keyboard_interrupt_outside_a_run_is_one_line(monkeypatch: pytest.MonkeyPatch,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    from graspcert import cli as gc
    from graspcert.cli import runs

    def interrupted(a: object) -> int:
        raise KeyboardInterrupt

    monkeypatch.setattr(runs, "cmd_scenarios", interrupted)
    try:
        code = gc.main(["scenarios"])
    except KeyboardInterrupt:
        pytest.fail("KeyboardInterrupt escaped main()")
    assert code == 130
    assert capsys.readouterr().err == "graspcert: interrupted\n"


def test_interrupt_inside_a_record_waits_for_the_record(tmp_path: Path) -> None:
    """A SIGINT that lands in the middle of writing a record (as in a gzip write, where it
    broke the stream) is held until the record is written, then raised."""
    import gzip
    import signal

    from graspcert.traces.io import TraceWriter
    from graspcert.traces.signals import deferred_interrupts

    out = tmp_path / "t.jsonl.gz"
    writer = TraceWriter(out)
    real: Any = writer._out

    class Interrupted:
        def write(self, s: str) -> int:
            real.write(s[: len(s) // 2])
            os.kill(os.getpid(), signal.SIGINT)  # its handler runs at the next bytecode
            return int(real.write(s[len(s) // 2 :]))

        def flush(self) -> None:
            real.flush()

        def close(self) -> None:
            real.close()

    writer._out = Interrupted()  # type: ignore[assignment]
    # the handler before: Python's default, or SIG_IGN in a process started in the
    # background by a shell without job control (which ignores SIGINT for it)
    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt), deferred_interrupts():
        writer.header({"q0": [1, 2]})
    assert signal.getsignal(signal.SIGINT) is before  # restored
    writer.close()
    with gzip.open(out, "rt") as f:
        lines = f.read().splitlines()
    assert [json.loads(ln)["q0"] for ln in lines] == [[1, 2]]


def test_start_up_stays_light(tmp_path: Path) -> None:
    """``graspcert --version`` and a small run import none of Rerun, the URDF reader,
    matplotlib, Dask, the verifier, the viewer or the campaigns (graspcert/cli/ imports
    them inside the commands that use them); ``--version`` not even a command's module,
    numpy or flint (the parser imports each command's handler when it runs); a planar
    arm's run not the urdf kind's scenario keys, world or meshes."""
    heavy = ("rerun", "yourdfpy", "trimesh", "matplotlib", "dask", "distributed",
             "graspcert.verifier", "graspcert.viewer", "graspcert.campaigns")
    code = ("import sys\nfrom graspcert.cli import main\n"
            "try:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
            "print(' '.join(sys.modules), file=sys.stderr)")
    for args in (["--version"], ["run", "two-link-reach", "-o", str(tmp_path / "t.jsonl")]):
        r = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                           env=subprocess_env(), timeout=120)
        loaded = r.stderr.split()
        assert r.returncode == 0, r.stderr
        assert not [m for m in loaded if m.split(".")[0] in heavy or m.startswith(heavy)], args
        if args == ["--version"]:  # the parser alone: no command, no numpy, no flint
            assert not [m for m in loaded if m.split(".")[0] in ("numpy", "flint", "networkx")
                        or m in ("graspcert.cli.runs", "graspcert.reference.algorithm",
                                 "graspcert.reference.scenario")], loaded
        else:  # a planar arm's run: none of the urdf kind's machinery either
            assert "graspcert.cli.runs" in loaded, r.stderr
            urdf_kind = [m for m in loaded if m in (
                "graspcert.reference.spatial", "graspcert.reference.urdf",
                "graspcert.reference.scenario_urdf", "graspcert.reference.scenario_srdf",
                "graspcert.reference.meshes", "graspcert.reference.spatial_bodies")]
            assert not urdf_kind, urdf_kind


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize(("stderr", "args", "expected"), [
    (_Terminal, [], True),
    (_Terminal, ["--json"], False),  # one JSON object for a script: no progress either
    (io.StringIO, [], False),  # a log file or a pipe: the messages alone
])
def test_progress_lines_only_on_a_terminal(stderr: type[io.StringIO], args: list[str],
                                           expected: bool, tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """The load's and the run's progress lines (graspcert/cli/progress.py) are for
    someone watching: whether they come must not depend on how long the load takes, so
    a test or a script reading stderr from a pipe sees the same lines on any machine."""
    from graspcert import cli as gc
    from graspcert.cli import progress

    seen: list[tuple[str, bool]] = []
    for cls in (progress.LoadProgress, progress.Progress):
        def init(self: object, enabled: bool, _init: Any = cls.__init__) -> None:
            seen.append((type(self).__name__, enabled))
            _init(self, enabled)
        monkeypatch.setattr(cls, "__init__", init)
    monkeypatch.setattr(sys, "stderr", stderr())
    assert gc.main(["run", "two-link-reach", "-o", str(tmp_path / "t.jsonl"), *args]) == 0
    assert seen == [("LoadProgress", expected), ("Progress", expected)]


def test_progress_is_off_when_stderr_cannot_say(monkeypatch: pytest.MonkeyPatch) -> None:
    from graspcert.cli.progress import shown

    closed = io.StringIO()
    closed.close()  # isatty() raises ValueError
    for stream in (closed, None, object()):
        monkeypatch.setattr(sys, "stderr", stream)
        assert not shown(as_json=False)


def test_a_urdf_run_without_the_extra_says_so_in_one_line(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """Without the urdf extra (lxml and yourdfpy not installed), a urdf scenario is one
    line naming the extra, exit 2, not a traceback (found trying the README without it)."""
    import sys

    monkeypatch.setitem(sys.modules, "lxml", None)  # import lxml now raises ImportError
    monkeypatch.setitem(sys.modules, "yourdfpy", None)
    from graspcert.cli import main

    assert main(["check", "ur5-enclosed"]) == 2
    err = capsys.readouterr().err.strip()
    assert "pip install 'graspcert[urdf]'" in err and len(err.splitlines()) == 1, err
