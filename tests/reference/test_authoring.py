"""Writing a scenario (graspcert/authoring.py): ``graspcert new``, ``check``, ``run
--dry-run``, ``scenarios --show`` and ``scenarios --json`` (docs/scenarios.md,
the templates).

Each template must run as it is and its trace must be ACCEPTED; the check must report
what a run would use without running; the built-ins must print as their files.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from graspcert import scenarios, verifier
from graspcert.authoring import TEMPLATES
from graspcert.cli import main


@pytest.mark.parametrize("kind", sorted(TEMPLATES))
def test_every_template_runs_as_it_is(kind: str, tmp_path: Path,
                                      monkeypatch: pytest.MonkeyPatch,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["new", "my scene.toml", "--robot", kind]) == 0
    text = Path("my scene.toml").read_text(encoding="utf-8")
    assert 'name = "my-scene"' in text and "#" in text  # commented
    assert main(["check", "my scene.toml"]) == 0
    out = capsys.readouterr().out
    assert "a valid scenario" in out and "lattice" in out and "B_T" in out
    assert not list(tmp_path.glob("*.jsonl"))  # a check runs nothing
    assert main(["run", "my scene.toml", "-o", "t.jsonl"]) == 0
    assert verifier.check(tmp_path / "t.jsonl").accepted


def test_new_never_writes_over_a_file_unless_forced(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    Path("mine.toml").write_text("keep me", encoding="utf-8")
    assert main(["new", "mine.toml"]) == 2
    assert "exists; give --force" in capsys.readouterr().err
    assert Path("mine.toml").read_text(encoding="utf-8") == "keep me"
    assert main(["new", "mine.toml", "--force", "--robot", "cspace"]) == 0
    assert "kind = \"cspace\"" in Path("mine.toml").read_text(encoding="utf-8")
    assert main(["new", "mine.txt"]) == 2
    assert "ends in .toml" in capsys.readouterr().err


def test_check_json_and_dry_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["check", "two-link-detour", "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["status"] == "VALID" and obj["facts"]["joints"] == "2"
    assert obj["facts"]["B_T"] == "4 targets"
    assert any("boundary of X" in w for w in obj["warnings"])  # its grasps lie on a limit
    assert main(["run", "two-link-reach", "--dry-run"]) == 0
    assert "a valid scenario" in capsys.readouterr().out
    assert not list(tmp_path.iterdir())  # nothing written


def test_check_warns_when_the_start_is_a_target(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    text = TEMPLATES["cspace"].format(name="s", file="s.toml").replace(
        "configurations = [[9.0, 5.0], [9.0, 6.0]]", "configurations = [[1.0, 5.0]]")
    f = tmp_path / "s.toml"
    f.write_text(text, encoding="utf-8")
    assert main(["check", str(f)]) == 0
    assert "the start is itself a target" in capsys.readouterr().out


def test_scenarios_show_and_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios", "--show", "walled-target"]) == 0
    assert capsys.readouterr().out == scenarios.path("walled-target").read_text("utf-8")
    assert main(["scenarios", "--show", "nope"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no built-in scenario 'nope'" in err
    assert main(["scenarios", "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in obj["scenarios"]] == scenarios.names()
    default = [r["name"] for r in obj["scenarios"] if r["default"]]
    assert default == [scenarios.DEFAULT]
    ur5 = next(r for r in obj["scenarios"] if r["name"] == "ur5-enclosed")
    assert ur5["arm"] == "ur5" and ur5["joints"] == 6 and ur5["lattice_points"] == 3900


def test_help_has_no_raw_markup(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "``" not in out and "campaign" in out and "check" in out


def test_the_rerun_command_offered_works_without_an_activated_venv() -> None:
    """The demo and view print how to open a recording: a command that exists."""
    import shutil

    from graspcert.cli.view import rerun_command

    cmd = rerun_command()
    assert Path(cmd).is_file() if "/" in cmd else shutil.which(cmd) is not None


def test_check_json_on_bad_input_is_one_object(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(tmp_path / "missing.toml"), "--json"]) == 2
    obj = json.loads(capsys.readouterr().out)
    assert obj["status"] == "BAD-INPUT" and obj["exit"] == 2 and "missing.toml" in obj["error"]


def test_the_cspace_template_says_truly_what_a_start_must_be(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    """Its comment said values were "snapped to the nearest lattice point", which the
    loader refuses to do (issue 22): a start must be a lattice value."""
    monkeypatch.chdir(tmp_path)
    assert main(["new", "c.toml", "--robot", "cspace"]) == 0
    text = Path("c.toml").read_text(encoding="utf-8")
    assert "snapped" not in text and "each a lattice value (lower + k * step)" in text
    Path("off.toml").write_text(text.replace("q = [1.0, 5.0]", "q = [1.05, 5.0]"), "utf-8")
    capsys.readouterr()
    assert main(["check", "off.toml"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "start.q" in err


def test_the_huge_lattice_warning_is_true_of_the_robot_kind(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A planar arm's object target scans the lattice for grasps, and check warns of it
    on a huge lattice; a urdf arm's B_T is a pruned walk, and check says nothing of a
    search (issue 22: panda-shelf was warned of searching 268 million points)."""
    from graspcert import authoring, load_scenario

    monkeypatch.setattr(authoring, "HUGE_OBJECT_LATTICE", 100)  # both lattices are huge
    planar = load_scenario("two-link-reach")
    assert "object" in planar.spec["targets"]
    assert any("scans every point" in w for w in authoring.check(planar).warnings)
    urdf = load_scenario("panda-shelf")
    assert "object" in urdf.spec["targets"]
    assert not any("scan" in w or "search" in w for w in authoring.check(urdf).warnings)


def _planar(**over: object) -> dict[str, object]:
    data: dict[str, object] = {
        "name": "w", "space": {"lower": [-3.0, -3.0], "upper": [3.0, 3.0], "points": [61, 61]},
        "robot": {"kind": "planar-arm", "links": [1.0, 1.0]},
        "obstacles": [{"circle": {"center": [1.5, 1.5], "radius": 0.2}}],
        "sensor": {"radius": 0.15}, "start": {"q": [0.0, 0.0]},
        "targets": {"configurations": [[1.0, 1.0]]}}
    data.update(over)
    return data


@pytest.mark.parametrize(("data", "warned"), [
    (_planar(space={"lower": [-180.0, -180.0], "upper": [180.0, 180.0], "points": [7, 7]},
             sensor={"radius": 61.0}, targets={"configurations": [[60.0, 60.0]]}),
     "joint 0 spans [-180, 180], beyond ±2π"),
    (_planar(obstacles=[{"circle": {"center": [1000.0, 0.0], "radius": 1.0}}]),
     "obstacle 0 lies 999 from the base, beyond the arm's reach of 2"),
    (_planar(obstacles=[{"polygon": [[500.0, 0.0], [510.0, 0.0], [505.0, 8.0]]}]),
     "obstacle 0 lies 500 from the base, beyond the arm's reach of 2"),
    ({"name": "c", "space": {"lower": [0.0, 0.0], "upper": [2.0, 2.0], "points": [3, 3]},
      "robot": {"kind": "cspace"}, "sensor": {"radius": 10.0}, "start": {"q": [0.0, 0.0]},
      "obstacles": [{"box": {"lower": [5.0, 5.0], "upper": [6.0, 6.0]}}],
      "targets": {"configurations": [[2.0, 2.0]]}},
     "the sensor ball holds 25 offsets, more than the 9 points of X"),
    ({"name": "c", "space": {"lower": [0.0, 0.0], "upper": [2.0, 2.0], "points": [3, 3]},
      "robot": {"kind": "cspace"}, "sensor": {"radius": 1.0}, "start": {"q": [0.0, 0.0]},
      "obstacles": [{"box": {"lower": [5.0, 5.0], "upper": [6.0, 6.0]}}],
      "targets": {"configurations": [[2.0, 2.0]]}},
     "obstacle 0 (a box) lies outside X"),
])
def test_check_warns_where_a_unit_is_probably_wrong(data: dict[str, object],
                                                    warned: str) -> None:
    """Issue 22: degrees for radians, a ball larger than X, an obstacle out of reach."""
    from graspcert.authoring import check
    from graspcert.reference.scenario import parse

    warnings = check(parse(data)).warnings
    assert any(warned in w for w in warnings), warnings


@pytest.mark.parametrize("name", [n for n in scenarios.names()
                                  if n not in ("panda-shelf", "panda-vendor-shelf",
                                               "ur5-vendor-wall")])
def test_no_built_in_is_warned_of_a_unit(name: str) -> None:
    from graspcert import load_scenario
    from graspcert.authoring import unit_warnings

    assert unit_warnings(load_scenario(name)) == []


@pytest.mark.parametrize(("obstacle", "warned"), [
    ({"box": {"lower": [400.0, -100.0, 0.0], "upper": [500.0, 100.0, 300.0]}},
     "obstacle 0 (a box) lies 400 m from the base, beyond the"),
    ({"sphere": {"center": [0.0, 0.0, 2000.0], "radius": 50.0}},
     "obstacle 0 (a sphere) lies 1950 m from the base, beyond the"),
    ({"cylinder": {"radius": 30.0, "length": 80.0, "pose": {
        "position": [0.0, 300.0, 400.0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}}},
     "obstacle 0 (a cylinder) lies 450 m from the base, beyond the"),
    ({"mesh": {"file": str(scenarios.path("ur5-bottles").parent / "ur5-bottles-stone.obj"),
               "pose": {"position": [0.0, 0.0, 900.09], "quaternion": {
                   "w": 1, "x": 0, "y": 0, "z": 0}}}},
     "obstacle 0 (a mesh) lies 900 m from the base, beyond the"),
])
def test_check_warns_of_a_urdf_obstacle_out_of_reach(obstacle: dict[str, object],
                                                     warned: str) -> None:
    """Issue 22: millimetres in a metres world, for a urdf arm too."""
    import tomllib

    from graspcert.authoring import check, template
    from graspcert.reference.scenario import parse

    data = tomllib.loads(template("urdf", "x", "x.toml"))
    data["obstacles"] = [obstacle]
    warnings = check(parse(data)).warnings
    assert any(warned in w and "millimetres" in w for w in warnings), warnings


def test_a_urdf_arms_reach_holds_the_tip() -> None:
    """arm_reach is over the truth: at no lattice configuration (400 drawn) is the tip
    link's origin farther from the base, by the verifier's own kinematics; so the
    warning above does not fire for an obstacle the arm's end could meet."""
    import numpy as np

    from graspcert import load_scenario
    from graspcert.reference.scenario_robots import as_spatial
    from graspcert.reference.spatial_bounds import arm_reach
    from graspcert.reference.urdf import BUILTIN_ARMS, builtin_path
    from graspcert.verifier.world.urdf_reader import parse_urdf

    world = as_spatial(load_scenario("ur5-enclosed").world)
    assert world is not None
    reach = arm_reach(world.lattice, world.arm, world.tool)
    _, base, tip = BUILTIN_ARMS["ur5"]
    arm = parse_urdf(builtin_path("ur5").read_bytes(), base, tip)
    rng = np.random.default_rng(7)
    lat = world.lattice
    pts = np.stack([rng.integers(0, n, 400) for n in lat.points], axis=1)
    _, pos = arm.tip_frame(lat.values(pts))
    assert float(np.linalg.norm(pos, axis=1).max()) <= reach
    assert reach < 3.0  # and not absurdly loose for a UR5 (about 1 m of reach)
