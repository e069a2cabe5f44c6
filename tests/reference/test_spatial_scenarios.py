"""The ``urdf`` robot kind in scenario files (docs/spatial.md, "Scenario keys" and
"The header"): bad tables refused on one line, URDF files found next to the scenario,
the user URDF of tests/data as a scenario, the header's fields, and the built-in
spatial scenarios against a full-knowledge search."""

from __future__ import annotations

import copy
import hashlib
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest

import graspcert
from graspcert.reference.scenario import Scenario, ScenarioError, load, parse
from graspcert.reference.spatial import SpatialArmWorld
from graspcert.reference.urdf import BUILTIN_COVER_PAIRS, builtin_path
from graspcert.traces.io import read_all, schema
from tests.support import ROOT, edited, subprocess_env
from tests.support.oracle import free_component
from tests.support.traces import builtin

XACRO = ROOT / "tests" / "data" / "xacro_arm.urdf"

# a small UR5 scene: 3 points per joint, one box far from the arm
UR5: dict[str, Any] = {
    "name": "u",
    "space": {"lower": [-0.3, -1.2, 0.6, -2.1, -1.8, -0.3],
              "upper": [0.3, -0.6, 1.2, -1.5, -1.2, 0.3], "points": [3, 3, 3, 3, 3, 3]},
    "robot": {"kind": "urdf", "urdf": "ur5",
              "allowed_pairs": [["upper_arm_link", "base_link"],
                                ["forearm_link", "wrist_2_link"]]},
    "obstacles": [{"box": {"lower": [1.0, 1.0, 1.0], "upper": [1.2, 1.2, 1.2]}},
                  {"sphere": {"center": [0.0, 1.5, 0.5], "radius": 0.1}}],
    "sensor": {"radius": 0.3},
    "start": {"q": [0.0, -0.9, 0.9, -1.8, -1.5, 0.0]},
    "targets": {"configurations": [[0.3, -0.6, 1.2, -1.5, -1.2, 0.3]]},
}

# the user URDF: world -> pedestal -> arm_base_link -> 4 joints (2 continuous) -> tool0
XACRO_SC: dict[str, Any] = {
    "name": "x",
    "space": {"lower": [-1.0, -1.0, -1.0, -1.0], "upper": [1.0, 1.0, 1.0, 1.0],
              "points": [5, 5, 5, 5]},
    "robot": {"kind": "urdf", "urdf": "arm.urdf", "tip": "arm_tool0", "tool": [0.0, 0.0, 0.02],
              "fixed_joints": {"gripper_finger_left_joint": 0.01},
              "allowed_pairs": [["arm_camera_link", "gripper_palm"],
                                ["arm_link_4", "gripper_palm"]]},
    "obstacles": [],
    "sensor": {"radius": 0.5},
    "start": {"q": [0.0, 0.0, 0.0, 0.0]},
    "targets": {"configurations": [[1.0, 1.0, 1.0, 1.0]]},
}


_with = edited


def _xacro(tmp_path: Path, sc: dict[str, Any] | None = None) -> Scenario:
    shutil.copy(XACRO, tmp_path / "arm.urdf")
    return parse(sc or XACRO_SC, folder=tmp_path)


# ------------------------------------------------------------ bad tables: one line each

BAD: list[tuple[str, dict[str, Any], str]] = [
    ("no urdf", _with(UR5, ("robot.urdf", None)), "robot.urdf: missing"),
    ("urdf not a string", _with(UR5, ("robot.urdf", 5)), "robot.urdf: expected a built-in arm"),
    ("no such file", _with(UR5, ("robot.urdf", "nope.urdf")),
     "nope.urdf: cannot read the file (No such file or directory)"),
    ("unknown tip", _with(UR5, ("robot.tip", "hand")), "robot.tip: no link named 'hand'"),
    ("unknown base", _with(UR5, ("robot.base", "floor")), "robot.base: no link named 'floor'"),
    ("tip above base", _with(UR5, ("robot.base", "tool0"), ("robot.tip", "base_link")),
     "robot.urdf: tip 'base_link' is not below base 'tool0'"),
    ("planar key", _with(UR5, ("robot.links", [1.0])), "robot.links: unknown key"),
    ("tool of two", _with(UR5, ("robot.tool", [0.0, 0.1])), "robot.tool: expected 3 numbers"),
    ("self_collision", _with(UR5, ("robot.self_collision", "yes")),
     "robot.self_collision: expected true or false"),
    ("pair of unknown", _with(UR5, ("robot.allowed_pairs", [["base_link", "hand"]])),
     "robot.allowed_pairs[0][1]: 'hand' is not a link of the arm's body"),
    ("pair with itself", _with(UR5, ("robot.allowed_pairs", [["tool0", "tool0"]])),
     "robot.allowed_pairs[0]: pairs the link 'tool0' with itself"),
    ("pair of three", _with(UR5, ("robot.allowed_pairs", [["a", "b", "c"]])),
     "robot.allowed_pairs[0]: expected two link names"),
    ("held chain joint", _with(UR5, ("robot.fixed_joints", {"elbow_joint": 0.1})),
     "robot.fixed_joints: 'elbow_joint' is a joint of the chain"),
    ("held unknown joint", _with(UR5, ("robot.fixed_joints", {"nope": 0.1})),
     "robot.fixed_joints: 'nope': no joint of that name"),
    ("held not a number", _with(UR5, ("robot.fixed_joints", {"nope": "x"})),
     "robot.fixed_joints.nope: expected a number"),
    ("points per joint", _with(UR5, ("space.points", [3, 3, 3])),
     "space.points: expected 6 whole numbers (one per joint of the chain: shoulder_pan_joint"),
    ("bounds per joint", _with(UR5, ("space.lower", [0.0, 0.0])),
     "space.lower: expected 6 numbers, got 2"),
    ("below a limit", _with(UR5, ("space.lower.0", -7)),
     "space.lower[0]: -7.0 is below the limit -6.283185307179586 of joint 'shoulder_pan_joint'"),
    ("above a limit", _with(UR5, ("space.upper.5", 6.3)),
     "space.upper[5]: 6.3 is above the limit 6.283185307179586 of joint 'wrist_3_joint'"),
    ("circle", _with(UR5, ("obstacles.0", {"circle": {"center": [0, 0], "radius": 1}})),
     "obstacles[0].circle: not an obstacle of a urdf robot (allowed: box, cylinder, mesh, sphere)"),
    ("ball", _with(UR5, ("obstacles.0", {"ball": {"center": [0, 0, 0], "radius": 1}})),
     "obstacles[0].ball: not an obstacle of a urdf robot"),
    ("flat box", _with(UR5, ("obstacles.0.box.lower", [1.0, 1.0])),
     "obstacles[0].box.lower: expected 3 numbers, got 2"),
    ("inverted box", _with(UR5, ("obstacles.0.box.lower.2", 1.3)),
     "obstacles[0].box.lower[2]: must not exceed upper[2]"),
    ("sphere radius", _with(UR5, ("obstacles.1.sphere.radius", 0)),
     "obstacles[1].sphere.radius: must be > 0"),
    ("sphere centre", _with(UR5, ("obstacles.1.sphere.center", [0, 1])),
     "obstacles[1].sphere.center: expected 3 numbers"),
    ("object in 2-D", _with(UR5, ("targets", {"object": [0.5, 0.0], "tolerance": 0.1})),
     "targets.object: expected 3 numbers, got 2"),
    ("self-collision at the start",
     _with(UR5, ("space", {"lower": [0.0, -1.2, 1.2, -6.0, -3.0, -0.6],
                           "upper": [0.6, -0.6, 2.4, 0.0, 0.0, 0.0],
                           "points": [3, 3, 5, 21, 11, 3]}),
           ("start.q", [0.0, -1.2, 1.8, -5.7, -1.8, -0.3]), ("obstacles", []),
           ("targets", {"configurations": [[0.0, -1.2, 1.8, -5.7, -1.8, -0.3]]})),
     "start.q: the start configuration [0.0, -1.2, 1.8, -5.7, -1.8, -0.3] is forbidden: "
     "links 'forearm_link' and 'wrist_3_link' meet"),
    ("obstacle at the start", _with(UR5, ("obstacles.0.box", {"lower": [-1.0, -1.0, -1.0],
                                                              "upper": [1.0, 1.0, 0.0]})),
     "start.q: the start configuration [0.0, -0.9, 0.9, -1.8, -1.5, 0.0] is forbidden: link '"),
]

CSPACE_SPHERE: dict[str, Any] = {
    "name": "c", "space": {"lower": [0.0, 0.0], "upper": [1.0, 1.0], "points": [11, 11]},
    "robot": {"kind": "cspace"},
    "obstacles": [{"sphere": {"center": [0.5, 0.5, 0.5], "radius": 0.1}}],
    "sensor": {"radius": 0.15}, "start": {"q": [0.0, 0.0]},
    "targets": {"configurations": [[1.0, 1.0]]},
}


@pytest.mark.parametrize(("what", "data", "needle"), BAD, ids=[b[0] for b in BAD])
def test_bad_urdf_scenario_is_one_line(what: str, data: dict[str, Any], needle: str,
                                       tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as e:
        parse(data, folder=tmp_path)
    assert needle in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_3d_obstacles_only_for_urdf() -> None:
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.sphere: not an obstacle of a "
                       r"cspace robot"):
        parse(CSPACE_SPHERE)


@pytest.mark.parametrize(("urdf", "needle"), [
    ("<robot name='r'><link name='a'/>", "robot.urdf: arm.urdf: not readable XML"),
    ("<robot name='r'><link name='a'><collision><geometry><mesh filename='m.stl'/></geometry>"
     "</collision></link><link name='b'/><joint name='j' type='revolute'><parent link='a'/>"
     "<child link='b'/><limit lower='-1' upper='1'/></joint></robot>",
     "robot.urdf: link 'a': mesh m.stl: no file at "),
    ("<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='fixed'>"
     "<parent link='a'/><child link='b'/></joint></robot>",
     "robot.urdf: the chain from 'a' to 'b' has no actuated joint"),
    ("<robot name='r'><link name='a'/><link name='b'/></robot>",
     "robot.base: missing, and arm.urdf has 2 root links ('a', 'b')"),
])
def test_bad_urdf_file_is_one_line(urdf: str, needle: str, tmp_path: Path) -> None:
    (tmp_path / "arm.urdf").write_text(urdf)
    data = _with(XACRO_SC, ("space.points", [3]), ("space.lower", [-1.0]),
                 ("space.upper", [1.0]), ("robot.tip", "b"), ("robot.fixed_joints", None),
                 ("start.q", [0.0]), ("targets.configurations", [[1.0]]))
    with pytest.raises(ScenarioError) as e:
        parse(data, folder=tmp_path)
    assert needle in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_continuous_joint_needs_bounds(tmp_path: Path) -> None:
    data = _with(XACRO_SC, ("space.lower", None))
    with pytest.raises(ScenarioError, match=r"space\.lower: missing, and joint 'arm_joint_1' is "
                       "continuous"):
        _xacro(tmp_path, data)


def test_a_file_needs_a_tip(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match=r"robot\.tip: missing"):
        _xacro(tmp_path, _with(XACRO_SC, ("robot.tip", None)))


# ------------------------------------------------------------ files, defaults, the header


def test_urdf_path_is_relative_to_the_scenario_file(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    folder = tmp_path / "scenes"
    (folder / "arms").mkdir(parents=True)
    shutil.copy(XACRO, folder / "arms" / "cell.urdf")
    src = (ROOT / "tests" / "data" / "xacro_scene.toml").read_text(encoding="utf-8")
    (folder / "s.toml").write_text(src.replace('"xacro_arm.urdf"', '"arms/cell.urdf"'))
    monkeypatch.chdir(tmp_path)  # not the scenario's folder
    sc = load(Path("scenes") / "s.toml")
    assert sc.spec["robot"]["urdf"] == "arms/cell.urdf"
    assert sc.spec["robot"]["urdf_text"] == XACRO.read_text(encoding="utf-8")


def test_user_urdf_as_a_scenario() -> None:
    """tests/data/xacro_scene.toml: comments, fixed joints, package:// meshes, continuous
    joints, a tool frame on a fixed joint, a mimic finger."""
    sc = load(ROOT / "tests" / "data" / "xacro_scene.toml")
    r = sc.spec["robot"]
    assert r["base"] == "world"  # the URDF's root, by default
    assert r["joints"] == ["arm_joint_1", "arm_joint_2", "arm_joint_3", "arm_joint_4"]
    assert isinstance(sc.world, SpatialArmWorld)
    assert sc.world.arm.held == {"gripper_finger_left_joint": 0.015,
                                 "gripper_finger_right_joint": 0.015}
    assert r["fixed_joints"] == {"gripper_finger_left_joint": 0.015}
    assert len(sc.targets) >= 1


def test_header_robot_is_normalised(tmp_path: Path) -> None:
    sc = parse(_with(UR5, ("robot.allowed_pairs",
                           [["wrist_2_link", "forearm_link"], ["upper_arm_link", "base_link"],
                            ["base_link", "upper_arm_link"]])))
    r = sc.spec["robot"]
    assert list(r) == ["kind", "urdf", "urdf_text", "urdf_sha256", "base", "tip", "joints",
                       "tool", "self_collision", "allowed_pairs", "fixed_joints"]
    assert r["urdf_text"] == builtin_path("ur5").read_text(encoding="utf-8")
    assert r["urdf_sha256"] == hashlib.sha256(r["urdf_text"].encode("utf-8")).hexdigest()
    assert (r["base"], r["tip"]) == ("base_link", "tool0")
    assert r["joints"] == [j.name for j in sc.world.arm.joints]  # type: ignore[attr-defined]
    assert r["tool"] == [0.0, 0.0, 0.0] and r["self_collision"] is True
    assert r["allowed_pairs"] == [["base_link", "upper_arm_link"],
                                  ["forearm_link", "wrist_2_link"]]
    assert r["fixed_joints"] == {}
    assert sc.spec["obstacles"] == UR5["obstacles"]
    graspcert.run(sc, tmp_path / "t.jsonl")
    recs = read_all(tmp_path / "t.jsonl")
    validator = jsonschema.Draft202012Validator(schema())
    for rec in recs:
        validator.validate(rec)
    assert recs[0]["scenario"]["robot"] == r


def test_space_defaults_to_the_joint_limits() -> None:
    sc = parse(_with(UR5, ("space", {"points": [3, 3, 3, 3, 3, 3]}),
                     ("start.q", [0.0] * 6), ("robot.allowed_pairs",
                                              [["base_link", "upper_arm_link"],
                                               ["forearm_link", "wrist_2_link"]]),
                     ("sensor.radius", 6.3),
                     ("targets.configurations", [[6.283185307179586] * 6])))
    assert sc.spec["space"]["lower"] == [-6.283185307179586] * 6
    assert sc.spec["space"]["upper"] == [6.283185307179586] * 6


def test_the_header_reruns_to_the_same_trace(tmp_path: Path) -> None:
    """A trace is self-contained: its header's scenario, URDF text included, parses
    again (no file read) and runs to the same bytes."""
    sc = _xacro(tmp_path)
    graspcert.run(sc, tmp_path / "a.jsonl")
    header = read_all(tmp_path / "a.jsonl")[0]
    (tmp_path / "arm.urdf").unlink()
    again = parse(header["scenario"], folder=tmp_path)
    graspcert.run(again, tmp_path / "b.jsonl")
    assert (tmp_path / "a.jsonl").read_bytes() == (tmp_path / "b.jsonl").read_bytes()


@pytest.mark.parametrize(("key", "value", "needle"), [
    ("urdf_sha256", "0" * 64, "robot.urdf_sha256: '000"),
    ("joints", ["a", "b", "c", "d"], "robot.joints: ['a', 'b', 'c', 'd'] are not the chain's"),
    ("urdf_text", 7, "robot.urdf_text: expected the URDF document as a string"),
])
def test_a_header_robot_must_be_consistent(key: str, value: Any, needle: str,
                                           tmp_path: Path) -> None:
    spec = copy.deepcopy(_xacro(tmp_path).spec)
    spec["robot"][key] = value
    with pytest.raises(ScenarioError) as e:
        parse(spec)
    assert needle in str(e.value)


# ------------------------------------------------------------ the command line


def _cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "graspcert", *args], capture_output=True,
                          text=True, cwd=cwd, env=subprocess_env(), timeout=300)


@pytest.mark.parametrize(("line", "needle"), [
    ('urdf = "ur5"', "robot.urdf: "),  # the scene's folder has no file named ur5
    ('tip = "nope"', "robot.tip: no link named 'nope'"),
])
def test_cli_refuses_a_bad_urdf_scenario(line: str, needle: str, tmp_path: Path) -> None:
    src = (ROOT / "tests" / "data" / "xacro_scene.toml").read_text(encoding="utf-8")
    src = src.replace('tip = "arm_tool0"', line) if "tip" in line else src.replace(
        'urdf = "xacro_arm.urdf"', 'urdf = "missing.urdf"')
    (tmp_path / "s.toml").write_text(src)
    shutil.copy(XACRO, tmp_path / "xacro_arm.urdf")
    r = _cli("run", str(tmp_path / "s.toml"), "-o", str(tmp_path / "t.jsonl"))
    # stderr is a pipe: no progress lines, however long the URDF's load takes
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert (needle if "tip" in line else "missing.urdf: cannot read the file") in lines[0]
    assert not (tmp_path / "t.jsonl").exists()


def test_cli_runs_the_user_urdf(tmp_path: Path) -> None:
    r = _cli("run", str(ROOT / "tests" / "data" / "xacro_scene.toml"), "-o",
             str(tmp_path / "t.jsonl"), "--json")
    assert r.returncode == 0, r.stderr
    assert read_all(tmp_path / "t.jsonl")[0]["scenario"]["robot"]["kind"] == "urdf"


# ------------------------------------------------------------ the built-ins


def _claim_agrees_with_full_knowledge(sc: Scenario, claim: str) -> None:
    comp = free_component(sc)
    reachable = any(t in comp for t in sc.targets)
    assert claim == ("grasped" if reachable else "cannot-grasp")


def test_ur5_enclosed_is_proved_with_certificates() -> None:
    """docs/scenarios.md: the crate's wall cuts X in two; each grasp is dropped by
    Procedure2 after a certificate, and a full-knowledge search agrees."""
    sc = graspcert.load_scenario("ur5-enclosed")
    recs = read_all(ROOT / "traces" / "examples" / "ur5-enclosed.jsonl")
    certs = [r for r in recs if r["type"] == "plan" and r["result"] == "unreachable"]
    assert len(certs) == len(sc.targets) >= 1
    assert recs[-1]["claim"] == "cannot-grasp"
    assert all(sc.world.forbidden(np.array(sc.targets)))  # the object is enclosed, too
    _claim_agrees_with_full_knowledge(sc, "cannot-grasp")


def test_self_collision_decides_the_ur5_run(tmp_path: Path) -> None:
    """The same scene without self-collision is one straight run to the target."""
    sc = graspcert.load_scenario("ur5-self-collision")
    _claim_agrees_with_full_knowledge(sc, "cannot-grasp")
    spec = copy.deepcopy(sc.spec)
    spec["robot"]["self_collision"] = False
    off = parse(spec)
    assert off.spec["robot"]["self_collision"] is False
    res = graspcert.run(off, tmp_path / "off.jsonl")
    assert res.claim == "grasped" and res.counts.path_changes == 0
    _claim_agrees_with_full_knowledge(off, "grasped")


def test_panda_shelf_is_large() -> None:
    sc = builtin("panda-shelf")
    assert sc.lattice.dim == 7 and sc.lattice.size >= 16**7
    assert sc.spec["robot"]["urdf"] == "panda" and len(sc.targets) == 40
    assert all(sc.world.grasps(np.array(sc.targets), (0.62, 0.0, 0.43), 0.03))


@pytest.mark.parametrize("arm", ["ur5", "panda"])
def test_builtin_cover_pairs_are_allowed_by_default(arm: str) -> None:
    """A built-in arm with self-collision on and no allowed_pairs can start: the pairs
    its covers make meet at every configuration are allowed (and written to the header);
    without them every configuration would be forbidden."""
    data = {"name": "covers", "space": {"points": [3] * (6 if arm == "ur5" else 7)},
            "robot": {"kind": "urdf", "urdf": arm},
            "sensor": {"radius": 7.0}, "start": {"q": [0.0] * (6 if arm == "ur5" else 7)},
            "targets": {"configurations": [[0.0] * (6 if arm == "ur5" else 7)]}}
    if arm == "panda":  # q = 0 is outside joints 4 and 6: near the arm's "ready" pose
        ready = [0.0, -0.8, 0.0, -2.4, 0.0, 1.5, 0.7]
        data["space"] = {"lower": ready, "upper": [x + 0.1 for x in ready], "points": [3] * 7}
        data["start"]["q"] = ready
        data["targets"]["configurations"] = [ready]
    sc = parse(data)
    pairs = {tuple(p) for p in sc.spec["robot"]["allowed_pairs"]}
    assert pairs == {tuple(sorted(p)) for p in BUILTIN_COVER_PAIRS[arm]}
    bare = SpatialArmWorld(sc.lattice, sc.world.arm)  # type: ignore[attr-defined]
    assert bool(bare.forbidden(np.array([sc.q0]))[0])  # the covers meet without them
