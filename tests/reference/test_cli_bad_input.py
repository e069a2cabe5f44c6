"""Bad input that once slipped through the command line: deep nesting, named pipes
and devices, writing over a file that is not ours, ``--json`` on error, and the words of
the messages.  Every case is one line on stderr and exit 2, never a hang or a traceback.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from graspcert import scenarios
from tests.support import EXAMPLES, subprocess_env

TRACE = EXAMPLES / "two-link-reach.jsonl"
DEEP = "[" * 600 + "]" * 600
SPEC = 'name = "c"\nscenarios = ["two-link-reach"]\n'


def cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """The command in a child; a hang is a TimeoutExpired, so a failure, not a stall."""
    return subprocess.run([sys.executable, "-m", "graspcert", *args], capture_output=True,
                          text=True, cwd=cwd, env=subprocess_env(), timeout=60)


def one_line_2(r: subprocess.CompletedProcess[str], needle: str) -> str:
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, r.stderr[-2000:]
    assert len(lines) == 1 and needle in lines[0], r.stderr[-2000:]
    assert "Error" not in lines[0] and "Traceback" not in r.stderr
    return lines[0]


# ------------------------------------------------------------------ deep nesting


def test_deep_toml_scenario(tmp_path: Path) -> None:
    (tmp_path / "deep.toml").write_text(f'name = "d"\nx = {DEEP}\n')
    line = one_line_2(cli("run", str(tmp_path / "deep.toml")), "nested too deeply")
    assert "deep.toml" in line


def test_deep_campaign_spec_and_deep_scenario_in_a_spec(tmp_path: Path) -> None:
    (tmp_path / "deep.toml").write_text(f'{SPEC}x = {DEEP}\n')
    one_line_2(cli("campaign", "deep.toml", "-o", "out", cwd=tmp_path), "nested too deeply")
    (tmp_path / "scene.toml").write_text(f'name = "d"\nx = {DEEP}\n')
    (tmp_path / "spec.toml").write_text('name = "c"\nscenarios = ["scene.toml"]\n')
    line = one_line_2(cli("campaign", "spec.toml", "-o", "out2", cwd=tmp_path),
                      "nested too deeply")
    assert "scene.toml" in line


@pytest.mark.parametrize("command", [["verify"], ["view", "--save", "x.rrd"]])
def test_deep_json_line_one_after_the_header(tmp_path: Path, command: list[str]) -> None:
    lines = TRACE.read_text().splitlines()
    deep = tmp_path / "deep.jsonl"
    deep.write_text(lines[0][:-1] + ',"x":' + "[" * 5000 + "]" * 5000 + "}\n")
    r = cli(command[0], str(deep), *command[1:], cwd=tmp_path)
    one_line_2(r, "nested too deeply")


def test_campaign_counts_skip_a_deep_line(tmp_path: Path) -> None:
    from graspcert.campaigns.worker import count

    t = tmp_path / "t.jsonl"
    t.write_text(TRACE.read_text() + "[" * 100_000 + "]" * 100_000 + "\n")
    assert count(t) == count(TRACE)


# ------------------------------------------------------------------ not regular files


@pytest.fixture
def fifo(tmp_path: Path) -> Path:
    p = tmp_path / "pipe"
    os.mkfifo(p)
    return p


@pytest.mark.parametrize("command", [
    ["run", "{}"], ["verify", "{}"], ["view", "{}", "--save", "x.rrd"],
    ["campaign", "{}", "-o", "out"],
])
def test_a_fifo_or_dev_zero_as_input_is_refused(tmp_path: Path, fifo: Path,
                                                command: list[str]) -> None:
    for path, kind in ((fifo, "named pipe"), (Path("/dev/zero"), "character device")):
        r = cli(*(str(path) if w == "{}" else w for w in command), cwd=tmp_path)
        line = one_line_2(r, "not a regular file")
        assert kind in line and str(path) in line


@pytest.mark.parametrize("command", [
    ["run", "two-link-reach", "-o", "{}"], ["run", "two-link-reach", "--rrd", "{}"],
    ["view", str(TRACE), "--save", "{}"],
])
def test_a_fifo_or_device_as_output_is_refused(tmp_path: Path, fifo: Path,
                                               command: list[str]) -> None:
    for path in (fifo, Path("/dev/null")):
        r = cli(*(str(path) if w == "{}" else w for w in command), cwd=tmp_path)
        assert str(path) in one_line_2(r, "not a regular file")


def test_a_folder_is_named_in_words(tmp_path: Path) -> None:
    for command in (["run"], ["view"], ["verify"]):
        one_line_2(cli(*command, str(tmp_path)), "is a directory")


def test_a_symlink_to_a_regular_file_is_read(tmp_path: Path) -> None:
    (tmp_path / "scene.toml").symlink_to(scenarios.path("two-link-reach"))
    (tmp_path / "trace.jsonl").symlink_to(TRACE)
    r = cli("run", "scene.toml", "-o", "out.jsonl", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert cli("verify", "trace.jsonl", cwd=tmp_path).returncode == 0


# ------------------------------------------------------------------ writing over a file


def test_an_output_that_is_not_ours_needs_force(tmp_path: Path) -> None:
    scene = tmp_path / "out.toml"
    shutil.copy(scenarios.path("two-link-detour"), scene)
    before = scene.read_bytes()
    r = cli("run", "two-link-detour", "-o", str(scene))
    assert "--force" in one_line_2(r, "not a graspcert trace or Rerun recording")
    assert scene.read_bytes() == before
    r = cli("run", "two-link-detour", "-o", str(scene), "--force")
    assert r.returncode == 0, r.stderr
    assert scene.read_text().startswith('{"type":"header"')


def test_an_empty_file_a_trace_and_a_recording_are_written_over(tmp_path: Path) -> None:
    (tmp_path / "empty.jsonl").write_bytes(b"")
    r = cli("run", "two-link-reach", "-o", "empty.jsonl", "--rrd", "t.rrd", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = cli("run", "two-link-reach", "-o", "empty.jsonl", "--rrd", "t.rrd", cwd=tmp_path)
    assert r.returncode == 0, r.stderr  # now a trace and a recording: written over
    gz = tmp_path / "t.jsonl.gz"
    assert cli("run", "two-link-reach", "-o", str(gz)).returncode == 0
    assert cli("run", "two-link-reach", "-o", str(gz)).returncode == 0


def test_recordings_and_the_demo_follow_the_rule(tmp_path: Path) -> None:
    (tmp_path / "notes.rrd").write_text("my notes\n")
    r = cli("view", str(TRACE), "--save", "notes.rrd", cwd=tmp_path)
    one_line_2(r, "not a graspcert trace or Rerun recording")
    r = cli("run", "two-link-reach", "-o", "t.jsonl", "--rrd", "notes.rrd", cwd=tmp_path)
    one_line_2(r, "not a graspcert trace or Rerun recording")
    assert not (tmp_path / "t.jsonl").exists()
    assert (tmp_path / "notes.rrd").read_text() == "my notes\n"
    demo = tmp_path / "demo"
    demo.mkdir()
    (demo / "two-link-detour.trace.jsonl").write_text("mine\n")
    one_line_2(cli("demo", "--dir", str(demo)), "add --force")


# ------------------------------------------------------------------ --json on error


@pytest.mark.parametrize("args", [
    ["run", "missing.toml", "--json"], ["run", "two-link-reach", "--json", "--memory", "x"],
    ["run", "two-link-reach", "--json", "-o", "/dev/null"],
])
def test_run_json_prints_one_object_on_error(tmp_path: Path, args: list[str]) -> None:
    r = cli(*args, cwd=tmp_path)
    line = one_line_2(r, "graspcert: error: ")
    out = json.loads(r.stdout)
    assert r.stdout.count("\n") == 1
    assert out["status"] == "BAD-INPUT" and out["exit"] == 2
    assert line == f"graspcert: error: {out['error']}"


def test_run_json_status_when_done(tmp_path: Path) -> None:
    r = cli("run", "two-link-reach", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["status"] == "DONE" and out["exit"] == 0


def test_verify_json_prints_one_object_on_a_bad_command_line() -> None:
    r = cli("verify", "--json", "--no-such-option", str(TRACE))
    assert r.returncode == 2
    out = json.loads(r.stdout)
    assert out["status"] == "USAGE-ERROR" and "--no-such-option" in out["error"]


# ------------------------------------------------------------------ the words


def test_view_of_a_scenario_suggests_run(tmp_path: Path) -> None:
    scene = tmp_path / "my-scene.toml"
    shutil.copy(scenarios.path("two-link-detour"), scene)
    line = one_line_2(cli("view", str(scene)), "looks like a scenario")
    assert f"graspcert run {scene}" in line


def test_an_empty_name_is_called_empty(tmp_path: Path) -> None:
    text = scenarios.path("two-link-reach").read_text()
    lines = [ln for ln in text.splitlines() if not ln.startswith("name =")]
    (tmp_path / "s.toml").write_text('name = ""\n' + "\n".join(lines) + "\n")
    line = one_line_2(cli("run", str(tmp_path / "s.toml")), "name: is empty")
    assert "missing" not in line


@pytest.mark.parametrize(("robot", "obstacle", "q", "named"), [
    ({"kind": "cspace"}, {"ball": {"center": [0.5, 0.5], "radius": 0.2}}, [0.5, 0.5],
     "inside the obstacle ball = { center = [0.5, 0.5], radius = 0.2 }"),
    ({"kind": "cspace"}, {"box": {"lower": [0.4, 0.0], "upper": [0.5, 0.8]}}, [0.4, 0.0],
     "inside the obstacle box = { lower = [0.4, 0.0], upper = [0.5, 0.8] }"),
    ({"kind": "planar-arm", "links": [1.0, 1.0]},
     {"circle": {"center": [1.5, 0.0], "radius": 0.2}}, [0.0, 0.0],
     "inside the obstacle circle = { center = [1.5, 0.0], radius = 0.2 }"),
])
def test_a_forbidden_start_names_its_obstacle(robot: dict[str, object],
                                              obstacle: dict[str, object], q: list[float],
                                              named: str) -> None:
    """For every robot kind the refusal says what holds the start (issue 22; a urdf arm
    names the link pairs that meet, tests/reference/test_spatial_scenarios.py)."""
    from graspcert.reference.scenario import ScenarioError, parse

    far = ({"ball": {"center": [0.9, 0.9], "radius": 0.05}} if robot["kind"] == "cspace"
           else {"circle": {"center": [-1.5, 0.0], "radius": 0.1}})
    data = {"name": "t", "space": {"lower": [0.0, 0.0] if robot["kind"] == "cspace"
                                   else [-1.0, -1.0], "upper": [1.0, 1.0],
                                   "points": [11, 11] if robot["kind"] == "cspace" else [21, 21]},
            "robot": robot, "obstacles": [far, obstacle], "sensor": {"radius": 0.15},
            "start": {"q": q}, "targets": {"configurations": [[1.0, 1.0]]}}
    with pytest.raises(ScenarioError) as e:
        parse(data)
    assert str(e.value) == f"start.q: the start configuration {q} is forbidden: {named}"
