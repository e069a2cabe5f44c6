"""The command line: results, JSON output, and bad input (one line, exit 2)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import scenarios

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
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parent.parent)}
    return subprocess.run([sys.executable, "-m", "graspcert", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=120)


def test_run_json(tmp_path: Path) -> None:
    (tmp_path / "s.toml").write_text(GOOD)
    r = cli("run", str(tmp_path / "s.toml"), "-o", str(tmp_path / "t.jsonl"), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["result"] == "grasped" and out["grasp"] == [10, 0]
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
